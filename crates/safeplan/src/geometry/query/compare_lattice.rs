//! A link's finest balls against an object's grid of finest balls (`layout::leaf_lattice`):
//! one grid lookup per link ball, or, for a link whose leaves are on one line, the line
//! stepped through the grid two balls at a time. Near contact (`EXACT_BELOW`) the grid measure
//! is taken again against the stored leaves, as brute force measures, so that the collision
//! flag agrees with brute force bit for bit.

use super::descend_blocks::Rows;
use super::search::Search;
use crate::geometry::layout::leaf_lattice::{mat_rows, LeafLattice, LeafLine};
use crate::geometry::layout::link_capsule::LinkCapsule;
use crate::math::{add, mat_vec, scale, sub, Pose};

/// Distances [m] from contact within which a grid comparison is measured again exactly,
/// against the stored leaves (ours: far above the grid measure's error, ~1e-13 m, so that
/// outside it the sign is right; so near contact is rare that the cost does not show): the
/// collision flag then agrees with brute force bit for bit.
const EXACT_BELOW: f64 = 1e-9;

/// Lanes of the row loops (ours: one SSE2 register; rows go two at a time).
const ROW_LANES: usize = 2;

/// Lowers `search.best` to the smallest surface distance between a leaf of `line`, posed by
/// `pose` (its capsule posed as `capsule`), and a leaf of `lattice` where that is below it;
/// returns true when it did. As `compare_lattice`, with the line's grid coordinates stepped
/// rather than transformed, two rows at a time.
#[inline(never)] // out of the query loop: inlined there, it cost the unmasked query 1 % more instructions
pub(crate) fn compare_line(
    line: &LeafLine,
    pose: &Pose,
    capsule: &LinkCapsule,
    lattice: &LeafLattice,
    search: &mut Search,
) -> bool {
    let n = line.radii.len();
    let (c0, step) = if line.on_capsule {
        (capsule.a, scale(line.inverse_steps, capsule.axis))
    } else {
        (pose.transform_point(line.origin), mat_vec(&pose.rotation, line.step))
    };
    let (local0, local_step) = if lattice.identity {
        (sub(c0, lattice.origin), step)
    } else {
        (mat_rows(&lattice.rotation, sub(c0, lattice.origin)), mat_rows(&lattice.rotation, step))
    };
    // Leaf j of the line in the grid's frame [m].
    let local_at = |j: usize| add(local0, scale(j as f64, local_step));
    // Every row's distance, and their minimum without a branch per row (which rows come
    // nearest is not predictable); nothing is loaded but the row radii.
    let mut nearest = [f64::INFINITY; ROW_LANES];
    let pairs = line.radii.chunks_exact(ROW_LANES);
    let tail = pairs.remainder();
    for (m, radii) in pairs.enumerate() {
        let mut d2 = [0.0; ROW_LANES];
        for k in 0..3 {
            for l in 0..ROW_LANES {
                let p = local0[k] + (ROW_LANES * m + l) as f64 * local_step[k];
                d2[l] += lattice.axis_gap(k, p) * lattice.axis_gap(k, p);
            }
        }
        for l in 0..ROW_LANES {
            let distance = d2[l].sqrt() - radii[l] - lattice.radius;
            nearest[l] = if distance < nearest[l] { distance } else { nearest[l] };
        }
    }
    let mut nearest = if nearest[1] < nearest[0] { nearest[1] } else { nearest[0] };
    for (j, &row_radius) in (n - tail.len()..).zip(tail) {
        let distance = lattice.nearest_squared(local_at(j)).sqrt() - row_radius - lattice.radius;
        nearest = if distance < nearest { distance } else { nearest };
    }
    if nearest.abs() < EXACT_BELOW {
        // Near contact the sign decides the collision flag: the rows near contact are measured
        // again as brute force measures, so that the two agree there bit for bit (rare: the
        // others are farther than `EXACT_BELOW` from contact, so cannot be the nearest).
        nearest = f64::INFINITY;
        for (j, (c, &r)) in line.centers.iter().zip(&line.radii).enumerate() {
            let mut distance = lattice.nearest_squared(local_at(j)).sqrt() - r - lattice.radius;
            if distance.abs() < EXACT_BELOW {
                distance = lattice.exact_distance(pose.transform_point(*c), r);
            }
            nearest = nearest.min(distance);
        }
    }
    if nearest < search.best {
        search.best = nearest;
        search.best_level = line.level.max(lattice.level) as usize;
        return true;
    }
    false
}

/// Lowers `search.best` to the smallest surface distance between a row ball and a leaf of
/// `lattice` where that is below it; returns true when it did. One grid lookup per row.
pub(crate) fn compare_lattice(rows: &Rows, lattice: &LeafLattice, search: &mut Search) -> bool {
    let mut nearest = f64::INFINITY;
    let mut level = 0;
    for (i, c) in rows.centers.iter().enumerate() {
        let local = mat_rows(&lattice.rotation, sub(*c, lattice.origin));
        let mut distance = lattice.nearest_squared(local).sqrt() - rows.radius[i] - lattice.radius;
        if distance.abs() < EXACT_BELOW {
            // Near contact: measured again as brute force measures (see `compare_line`).
            distance = lattice.exact_distance(*c, rows.radius[i]);
        }
        if distance < nearest {
            nearest = distance;
            level = rows.level[i];
        }
    }
    if nearest < search.best {
        search.best = nearest;
        search.best_level = level.max(lattice.level) as usize;
        return true;
    }
    false
}
