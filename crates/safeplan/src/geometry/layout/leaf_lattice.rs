//! Leaf lattices: the finest covering of one box or capsule is a regular grid of equal balls
//! (`cover.rs` halves every piece the same way), so the leaf nearest to a point is found in
//! O(1), axis by axis, instead of by descending the hierarchy: squared distance is separable in
//! the grid's own frame, and the nearest grid coordinate along an axis is the point's
//! coordinate rounded and clamped to the grid.
//!
//! The distance is measured in the grid's frame to the nearest ideal grid point, less the
//! largest leaf radius: no leaf is loaded. It equals brute force (the smallest surface distance
//! to the stored leaves) to within `LATTICE_TOLERANCE`, since a lattice is kept only when every
//! leaf centre lies within that of its ideal grid point and every radius within that of the
//! largest, in an orthonormal frame (measured: ~1e-16 m for generated coverings). Near
//! contact (`query::compare_lattice`) a grid comparison is measured again against the stored
//! leaves (`exact_distance`), as brute force measures, so that the collision flag agrees bit
//! for bit.
//!
//! A robot link's leaves on one line (a capsule's, or one ball: `LeafLine`) are stepped through
//! an object's grid two at a time, without a branch per leaf. Trees whose leaves are not grids
//! (explicit spheres, several primitives whose grids do not tile) keep the tree walks.

use super::link_capsule::LinkCapsule;
use crate::geometry::build::distance_ball_ball::ball_distance;
use crate::geometry::build::shape::Shape;
use crate::math::{add, cross, dot, norm, scale, sub, Mat3, Vec3, IDENTITY};

/// 2^52: adding and removing it rounds a number in [0, 2^52) to the nearest integer.
const ROUND: f64 = 4_503_599_627_370_496.0;

/// Largest distance [m] of a leaf centre from its ideal grid point, and of a leaf radius from
/// the largest, for the grid to be used (ours: far above the rounding of generated coverings,
/// ~1e-16 m; with the frame's rounding, the query stays within 1e-12 m of brute force).
pub(crate) const LATTICE_TOLERANCE: f64 = 1e-13;

/// The leaves of one primitive's covering as a grid of `counts` equal balls: leaf (i, j, k) is
/// centred at `origin + i s0 e0 + j s1 e1 + k s2 e2`, with `e` the rows of `rotation`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LeafLattice {
    /// Rows: the grid's unit axes in the owner frame (lattice_from_owner rotation).
    pub(crate) rotation: Mat3,
    /// Centre of leaf (0, 0, 0), owner frame [m].
    pub(crate) origin: Vec3,
    /// Spacing of the leaf centres [m] per axis, and its inverse [1/m]; 0 along an axis of
    /// one leaf.
    spacing: Vec3,
    inverse_spacing: Vec3,
    /// counts - 1 per axis: the largest grid coordinate.
    top: Vec3,
    /// Extent of the leaf centres along each axis [m]: (counts - 1) x spacing.
    extent: Vec3,
    /// Leaves per step along each axis, in `leaves` (exact in f64).
    stride: Vec3,
    /// Largest leaf radius [m] (they are equal up to rounding).
    pub radius: f64,
    /// Level of the leaves in their hierarchy.
    pub level: u32,
    /// True when the grid's axes are the owner's (up to order and sign): the box of its leaf
    /// centres is then the axis-aligned one (`SphereTree::center_box`).
    pub axis_aligned: bool,
    /// True when the grid's axes are the owner's, in order: no rotation into its frame.
    pub(crate) identity: bool,
    /// Leaf centres (owner frame) [m] and radii [m], `[x, y, z, r]`, in grid order.
    leaves: Vec<[f64; 4]>,
}

impl LeafLattice {
    /// The lattice of `leaves` (centre [m], radius [m], level), the finest covering of
    /// `shape`, when they form a regular grid of equal balls in the shape's frame; else None.
    pub fn detect(shape: &Shape, leaves: &[(Vec3, f64, u32)]) -> Option<LeafLattice> {
        let (&(first, radius, level), _) = leaves.split_first()?;
        // Radii equal up to rounding (halved pieces differ in the last bits): the distance is
        // measured with the largest, within `LATTICE_TOLERANCE` of each leaf's own.
        if leaves.iter().any(|&(_, r, l)| (r - radius).abs() > LATTICE_TOLERANCE || l != level) {
            return None;
        }
        let rotation = frame(shape)?;
        let local: Vec<Vec3> = leaves.iter().map(|(c, ..)| mat_rows(&rotation, sub(*c, first))).collect();
        let tol = LATTICE_TOLERANCE;
        let mut lo = [0.0; 3];
        let mut counts = [1usize; 3];
        let mut spacing = [0.0; 3];
        for k in 0..3 {
            let mut values: Vec<f64> = local.iter().map(|p| p[k]).collect();
            values.sort_by(f64::total_cmp);
            let mut distinct: Vec<f64> = Vec::new();
            for v in values {
                if distinct.last().is_none_or(|last| v - last > 1e3 * tol) {
                    distinct.push(v);
                }
            }
            lo[k] = distinct[0];
            counts[k] = distinct.len();
            if distinct.len() > 1 {
                spacing[k] = (distinct[distinct.len() - 1] - distinct[0]) / (distinct.len() - 1) as f64;
            }
        }
        if counts.iter().product::<usize>() != leaves.len() {
            return None;
        }
        // The grid's corner leaf: (0, 0, 0).
        let corner =
            leaves.iter().zip(&local).find(|(_, p)| (0..3).all(|k| (p[k] - lo[k]).abs() <= 1e3 * tol))?;
        let origin = corner.0 .0;
        let stride = [counts[1] * counts[2], counts[2], 1];
        let n = leaves.len();
        let mut grid = vec![[f64::NAN; 4]; n];
        for &(c, r, _) in leaves {
            let p = mat_rows(&rotation, sub(c, origin));
            let mut index = 0;
            for k in 0..3 {
                let i = if spacing[k] > 0.0 { (p[k] / spacing[k]).round() } else { 0.0 };
                if !(0.0..counts[k] as f64).contains(&i) || (p[k] - i * spacing[k]).abs() > tol {
                    return None;
                }
                index += i as usize * stride[k];
            }
            if !grid[index][0].is_nan() {
                return None;
            }
            grid[index] = [c[0], c[1], c[2], r];
        }
        let radius = grid.iter().map(|l| l[3]).fold(0.0, f64::max);
        let inverse_spacing = [0, 1, 2].map(|k| if spacing[k] > 0.0 { 1.0 / spacing[k] } else { 0.0 });
        let top = counts.map(|c| (c - 1) as f64);
        let stride = stride.map(|s| s as f64);
        let axis_aligned = rotation.iter().all(|row| row.iter().filter(|v| **v != 0.0).count() == 1);
        let identity = rotation == IDENTITY;
        let extent = [0, 1, 2].map(|k| (counts[k] - 1) as f64 * spacing[k]);
        Some(LeafLattice {
            rotation,
            origin,
            spacing,
            inverse_spacing,
            top,
            extent,
            stride,
            radius,
            level,
            axis_aligned,
            identity,
            leaves: grid,
        })
    }

    /// Squared distance [m^2] from the point at `local` [m] in the grid's frame (from the
    /// centre of leaf (0, 0, 0)) to the nearest grid point: per axis, the coordinate clamped to
    /// the grid and rounded to a grid step (by adding and removing 2^52: no libm call).
    #[inline]
    pub(crate) fn nearest_squared(&self, local: Vec3) -> f64 {
        let mut d2 = 0.0;
        for (k, p) in local.into_iter().enumerate() {
            let e = self.axis_gap(k, p);
            d2 += e * e;
        }
        d2
    }

    /// Offset [m] of the grid coordinate `p` [m] along axis `k` from the nearest grid step.
    #[inline(always)]
    pub(crate) fn axis_gap(&self, k: usize, p: f64) -> f64 {
        let u = p * self.inverse_spacing[k];
        let u = if u > 0.0 { u } else { 0.0 };
        let u = if u < self.top[k] { u } else { self.top[k] };
        p - ((u + ROUND) - ROUND) * self.spacing[k]
    }

    /// The smallest surface distance [m] from the ball (`c` [m], owner frame, `radius` [m])
    /// to a stored leaf, formed as brute force forms it (`ball_distance`, the ball first): over
    /// the leaves within one grid step of the nearest grid point, which hold every leaf that
    /// can be nearest (the others are a whole spacing, less `LATTICE_TOLERANCE`, farther).
    pub fn exact_distance(&self, c: Vec3, radius: f64) -> f64 {
        let local = mat_rows(&self.rotation, sub(c, self.origin));
        let mut range = [(0usize, 0usize); 3];
        for k in 0..3 {
            let u = (local[k] * self.inverse_spacing[k]).clamp(0.0, self.top[k]).round() as usize;
            range[k] = (u.saturating_sub(1), (u + 1).min(self.top[k] as usize));
        }
        let stride = self.stride.map(|s| s as usize);
        let mut nearest = f64::INFINITY;
        for i in range[0].0..=range[0].1 {
            for j in range[1].0..=range[1].1 {
                for k in range[2].0..=range[2].1 {
                    let Some(&[x, y, z, r]) = self.leaves.get(i * stride[0] + j * stride[1] + k * stride[2])
                    else {
                        continue;
                    };
                    nearest = nearest.min(ball_distance(c, radius, [x, y, z], r));
                }
            }
        }
        nearest
    }

    /// Index (grid order) of the leaf whose centre is nearest to `p` [m] (owner frame).
    #[cfg(test)]
    fn nearest(&self, p: Vec3) -> usize {
        let local = mat_rows(&self.rotation, sub(p, self.origin));
        let mut index = 0.0;
        for k in 0..3 {
            let u = (local[k] * self.inverse_spacing[k]).clamp(0.0, self.top[k]).round();
            index += u * self.stride[k];
        }
        index as usize
    }

    /// Lower bound [m] of the surface distance between any ball inside `capsule` (world =
    /// owner frame) and any leaf: the gap between the box around the capsule's axis and the
    /// box of the leaf centres, in the grid's frame, less both radii.
    #[inline]
    pub fn capsule_bound(&self, capsule: &LinkCapsule) -> f64 {
        let a = mat_rows(&self.rotation, sub(capsule.a, self.origin));
        let axis = mat_rows(&self.rotation, capsule.axis);
        let mut d2 = 0.0;
        for k in 0..3 {
            let (p, q) = (a[k], a[k] + axis[k]);
            let (lo, hi) = if p < q { (p, q) } else { (q, p) };
            let below = -hi;
            let above = lo - self.extent[k];
            let gap = if below > above { below } else { above };
            let gap = if gap > 0.0 { gap } else { 0.0 };
            d2 += gap * gap;
        }
        d2.sqrt() - capsule.radius - self.radius
    }
}

/// The leaves of a link's primitive on one line (a capsule's, or a single ball): leaf j is
/// centred at `origin + j step` (link frame), so a posed line costs two transforms, not one
/// per leaf, and its leaves' grid coordinates in an obstacle's lattice step evenly too. When
/// the line runs from one end of the link's capsule axis to the other (`on_capsule`), the
/// posed capsule gives it without a transform.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LeafLine {
    /// Centre of the first leaf [m] (link frame).
    pub(crate) origin: Vec3,
    /// From one leaf centre to the next [m] (link frame); zero for one leaf.
    pub(crate) step: Vec3,
    /// Leaf radii [m], in order along the line.
    pub(crate) radii: Vec<f64>,
    /// The stored leaf centres [m] (link frame), in the same order: the exact re-measure near
    /// contact (`query::compare_lattice`) poses them as brute force does.
    pub(crate) centers: Vec<Vec3>,
    /// Level of the leaves in their hierarchy.
    pub level: u32,
    /// True when leaf 0 is at the capsule axis's first end and the last leaf at its second
    /// (to `LATTICE_TOLERANCE`): leaf j is then at `a + j / (n - 1) axis`.
    pub(crate) on_capsule: bool,
    /// 1 / (number of leaves - 1); 1 for one leaf.
    pub(crate) inverse_steps: f64,
}

impl LeafLattice {
    /// The lattice as a line, when at most one axis has more than one leaf.
    pub fn line(&self) -> Option<LeafLine> {
        if self.top.iter().filter(|t| **t > 0.0).count() > 1 {
            return None;
        }
        let first = self.leaves.first()?;
        let last = self.leaves.last()?;
        let steps = (self.leaves.len() - 1).max(1) as f64;
        let step = [0, 1, 2].map(|k| (last[k] - first[k]) / steps);
        // Every leaf on its line point, as the lattice's leaves are on their grid points.
        for (j, leaf) in self.leaves.iter().enumerate() {
            if (0..3).any(|k| (first[k] + j as f64 * step[k] - leaf[k]).abs() > LATTICE_TOLERANCE) {
                return None;
            }
        }
        let radii = self.leaves.iter().map(|l| l[3]).collect();
        let centers = self.leaves.iter().map(|l| [l[0], l[1], l[2]]).collect();
        let origin = [first[0], first[1], first[2]];
        let inverse_steps = 1.0 / steps;
        Some(LeafLine { origin, step, radii, centers, level: self.level, on_capsule: false, inverse_steps })
    }
}

impl LeafLine {
    /// The line laid along `capsule` (link frame) when its ends are the capsule axis's ends,
    /// in either order (to `LATTICE_TOLERANCE`); else unchanged.
    pub fn along(mut self, capsule: &LinkCapsule) -> LeafLine {
        let n = self.radii.len();
        let last = add(self.origin, scale((n.max(1) - 1) as f64, self.step));
        let b = add(capsule.a, capsule.axis);
        let near = |p: Vec3, q: Vec3| (0..3).all(|k| (p[k] - q[k]).abs() <= LATTICE_TOLERANCE);
        if near(self.origin, capsule.a) && near(last, b) {
            self.on_capsule = true;
        } else if near(last, capsule.a) && near(self.origin, b) {
            self.radii.reverse();
            self.centers.reverse();
            (self.origin, self.step) = (last, scale(-1.0, self.step));
            self.on_capsule = true;
        }
        self
    }
}

/// The orthonormal frame of a primitive's covering, as rows: the box axes; the capsule axis
/// and two normals; any for a ball. None when a box's rotation is not orthonormal to 1e-12.
fn frame(shape: &Shape) -> Option<Mat3> {
    match shape {
        // Its cells outside the disc are dropped: not a full grid, the tree walks.
        Shape::Cylinder { .. } => None,
        Shape::Sphere { .. } => Some(IDENTITY),
        Shape::Capsule { a, b, .. } => {
            let axis = sub(*b, *a);
            let length = norm(axis);
            if length == 0.0 {
                return Some(IDENTITY);
            }
            let u = scale(1.0 / length, axis);
            let helper = if u[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
            let v = cross(u, helper);
            let v = scale(1.0 / norm(v), v);
            let w = cross(u, v);
            Some([u, v, w])
        }
        Shape::Cuboid { pose, .. } => {
            let r = &pose.rotation;
            let columns = [0, 1, 2].map(|k| [r[0][k], r[1][k], r[2][k]]);
            for i in 0..3 {
                for j in 0..3 {
                    let expected = if i == j { 1.0 } else { 0.0 };
                    if (dot(columns[i], columns[j]) - expected).abs() > 1e-12 {
                        return None;
                    }
                }
            }
            // The box's own axes, made orthonormal to rounding (Gram-Schmidt): distances in the
            // grid's frame are then the world's also far from the origin; the leaves, placed
            // by the given rotation, are checked against this grid in `detect`.
            let u = scale(1.0 / norm(columns[0]), columns[0]);
            let v = sub(columns[1], scale(dot(columns[1], u), u));
            let v = scale(1.0 / norm(v), v);
            let w = cross(u, v);
            let w = if dot(w, columns[2]) < 0.0 { scale(-1.0, w) } else { w };
            Some([u, v, w])
        }
    }
}

/// `m v` for `m` given by rows.
#[inline]
pub(crate) fn mat_rows(m: &Mat3, v: Vec3) -> Vec3 {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::build::sphere_tree::SphereTree;
    use crate::geometry::build::tree_settings::TreeSettings;
    use crate::math::{rpy, Pose};

    fn leaves(tree: &SphereTree) -> Vec<(Vec3, f64, u32)> {
        tree.leaves().map(|n| (n.center, n.radius, n.level)).collect()
    }

    #[test]
    fn boxes_and_capsules_cover_themselves_with_lattices() {
        let settings = TreeSettings::default();
        let shapes = [
            Shape::Cuboid {
                pose: Pose::new(rpy(0.3, -0.2, 1.1), [0.5, -0.6, -0.4]),
                half_extents: [0.3, 0.3, 0.28],
            },
            Shape::Cuboid { pose: Pose::IDENTITY, half_extents: [0.55, 0.7, 0.02] },
            Shape::Capsule { a: [0.1, 0.2, 0.3], b: [-0.4, 0.5, 0.0], radius: 0.07 },
            Shape::Sphere { center: [0.0, 0.0, 1.0], radius: 0.2 },
        ];
        for s in &shapes {
            let tree = SphereTree::from_shape(s, &settings).unwrap();
            let lattice = LeafLattice::detect(s, &leaves(&tree)).unwrap_or_else(|| panic!("{s:?}"));
            assert_eq!(lattice.leaves.len(), tree.leaves().count());
        }
    }

    #[test]
    fn the_lattice_finds_the_nearest_leaf_as_brute_force_does() {
        let s = Shape::Cuboid {
            pose: Pose::new(rpy(0.3, -0.2, 1.1), [0.5, -0.6, -0.4]),
            half_extents: [0.3, 0.2, 0.28],
        };
        let tree = SphereTree::from_shape(&s, &TreeSettings::default()).unwrap();
        let lattice = LeafLattice::detect(&s, &leaves(&tree)).unwrap();
        let mut rng = crate::math::Lcg(7);
        for _ in 0..2000 {
            let p =
                [0.5 + 2.0 * rng.unit() - 1.0, -0.6 + 2.0 * rng.unit() - 1.0, -0.4 + 2.0 * rng.unit() - 1.0];
            let brute = tree
                .leaves()
                .map(|n| ball_distance(p, 0.05, n.center, n.radius))
                .fold(f64::INFINITY, f64::min);
            let j = lattice.nearest(p);
            let [x, y, z, r] = lattice.leaves[j];
            let found = ball_distance(p, 0.05, [x, y, z], r);
            assert!((found - brute).abs() <= 2.0 * LATTICE_TOLERANCE, "{p:?}: {found} vs {brute}");
            let local = mat_rows(&lattice.rotation, sub(p, lattice.origin));
            let measured = lattice.nearest_squared(local).sqrt() - 0.05 - lattice.radius;
            assert!((measured - brute).abs() <= 1e-12, "{p:?}: {measured} vs {brute}");
        }
    }

    #[test]
    fn a_capsule_s_leaves_are_a_line_and_a_box_s_are_not() {
        let settings = TreeSettings::default();
        let capsule = Shape::Capsule { a: [0.1, 0.2, 0.3], b: [-0.4, 0.5, 0.0], radius: 0.07 };
        let tree = SphereTree::from_shape(&capsule, &settings).unwrap();
        let line = LeafLattice::detect(&capsule, &leaves(&tree)).unwrap().line().unwrap();
        assert_eq!(line.radii.len(), 8);
        for (c, ..) in leaves(&tree) {
            let on_line = (0..8)
                .any(|j| (0..3).all(|k| (line.origin[k] + j as f64 * line.step[k] - c[k]).abs() < 1e-12));
            assert!(on_line, "{c:?}");
        }
        let slab = Shape::Cuboid { pose: Pose::IDENTITY, half_extents: [0.55, 0.7, 0.02] };
        let tree = SphereTree::from_shape(&slab, &settings).unwrap();
        assert!(LeafLattice::detect(&slab, &leaves(&tree)).unwrap().line().is_none());
    }

    #[test]
    fn unequal_or_irregular_leaves_are_not_a_lattice() {
        let s = Shape::Sphere { center: [0.0; 3], radius: 1.0 };
        let balls = [([0.0; 3], 0.1, 1), ([0.1, 0.0, 0.0], 0.2, 1)];
        assert!(LeafLattice::detect(&s, &balls).is_none());
        let balls = [([0.0; 3], 0.1, 1), ([0.1, 0.0, 0.0], 0.1, 2)];
        assert!(LeafLattice::detect(&s, &balls).is_none());
        let balls = [([0.0; 3], 0.1, 1), ([0.1, 0.0, 0.0], 0.1, 1), ([0.3, 0.0, 0.0], 0.1, 1)];
        assert!(LeafLattice::detect(&s, &balls).is_none());
        let balls = [([0.0; 3], 0.1, 1), ([0.1, 0.0, 0.0], 0.1, 1), ([0.0, 0.1, 0.0], 0.1, 1)];
        assert!(LeafLattice::detect(&s, &balls).is_none());
    }
}
