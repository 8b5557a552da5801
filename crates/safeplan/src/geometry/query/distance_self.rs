//! Self-distance: the minimum distance between non-adjacent links of the robot (a separate
//! query with its own switch in the planner).

use super::descend::{descend, Posed, Task, View};
use super::distance::{finish, Distance};
use super::scratch::{posed_link, DistanceScratch};
use super::search::Search;
use crate::geometry::build::distance_ball_ball::ball_distance;
use crate::geometry::layout::environment::ObjectRef;
use crate::geometry::layout::robot_geometry::RobotGeometry;
use crate::math::{Pose, Vec3};

/// Minimum distance between the link pairs of `geometry.self_pairs`, posed at `link_poses`
/// (`&frames.links[1..]`). `link` is the lower link of the pair, `object` is
/// `ObjectRef::Link(other)`.
pub fn self_distance(
    geometry: &RobotGeometry,
    link_poses: &[Pose],
    scratch: &mut DistanceScratch,
) -> Distance {
    self_distance_below(geometry, link_poses, f64::INFINITY, scratch)
}

/// True when finest balls of a checked link pair overlap: `self_distance(..).collision`, with
/// every pair that does not overlap pruned at once (a search below 0).
pub fn self_collides(geometry: &RobotGeometry, link_poses: &[Pose], scratch: &mut DistanceScratch) -> bool {
    self_distance_below(geometry, link_poses, 0.0, scratch).collision
}

/// `self_distance` when only a distance below `cap` [m] matters (as `robot_distance_below`).
fn self_distance_below(
    geometry: &RobotGeometry,
    link_poses: &[Pose],
    cap: f64,
    scratch: &mut DistanceScratch,
) -> Distance {
    scratch.begin(geometry);
    let DistanceScratch { posed, stamp, epoch, pairs, buffers, .. } = scratch;
    let mut query =
        PairQuery { geometry, poses: link_poses, posed, stamp, epoch: *epoch, stack: &mut buffers.stack };
    for &(i, j) in &geometry.self_pairs {
        if let Some(bound) = query.root_bound((i, j)) {
            pairs.push((bound, i, j));
        }
    }
    pairs.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
    let mut search = Search::below(cap);
    let mut closest = Distance::NOTHING;
    for &(bound, i, j) in pairs.iter() {
        if bound >= search.best {
            break;
        }
        if query.descend((i, j), bound, &mut search) == Some(true) {
            closest.link = i;
            closest.object = ObjectRef::Link(j);
        }
        if search.collided() {
            break;
        }
    }
    finish(closest, &search)
}

/// The smallest `distance / scale[p]` over the checked pairs (`geometry.self_pairs[p]`, in that
/// order) whose `scale[p]` is > 0, at most `cap`; -1 when finest balls of such a pair overlap.
/// Pairs of scale 0 are skipped. With `scale[p]` a bound [m] on how far any ball of one link of
/// pair p moves relative to the other link over a motion, the result σ at both ends of a piece
/// [t0, t1] of that motion certifies the piece free of self-collision when σ0 + σ1 > t1 - t0
/// (each pair's distance changes by at most `scale[p]` times the fraction of the motion).
/// Cheap when only a small `cap` matters: a pair whose root balls are `cap * scale[p]` apart
/// is pruned at once, the others are descended nearest first with the best ratio so far as
/// their cap.
pub fn self_clearance_scaled(
    geometry: &RobotGeometry,
    link_poses: &[Pose],
    scale: &[f64],
    cap: f64,
    scratch: &mut DistanceScratch,
) -> f64 {
    scratch.begin(geometry);
    let DistanceScratch { posed, stamp, epoch, scaled, buffers, .. } = scratch;
    let mut query =
        PairQuery { geometry, poses: link_poses, posed, stamp, epoch: *epoch, stack: &mut buffers.stack };
    for (p, (&pair, &s)) in geometry.self_pairs.iter().zip(scale).enumerate() {
        if s <= 0.0 {
            continue;
        }
        let Some(bound) = query.root_bound(pair) else { continue };
        if bound < cap * s {
            scaled.push((bound / s, bound, p));
        }
    }
    scaled.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
    let mut best = cap;
    for &(ratio, bound, p) in scaled.iter() {
        if ratio >= best {
            break;
        }
        let mut search = Search::below(best * scale[p]);
        query.descend(geometry.self_pairs[p], bound, &mut search);
        if search.collided() {
            return -1.0;
        }
        best = best.min(search.best / scale[p]);
    }
    best
}

/// The self-collision check of the two ends of a straight motion a -> b, pair by pair, with
/// `bounds[p]` the bound [m] on pair p's relative motion over it (as `self_clearance_scaled`'s
/// `scale`): a pair whose root balls, or else finest balls, are farther apart at the two ends
/// together than its bound is certified free over the whole motion and its bound set to 0 (so
/// later queries of the motion skip it). `None` when a pair collides at either end; else
/// (σa, σb), the smallest distance / bound at each end over the pairs left (at most 1 + 1e-3:
/// enough to tell). Cheap: only pairs whose root balls are close at both ends are descended,
/// each end only up to what certifies the pair with the other.
pub fn self_motion_ends(
    geometry: &RobotGeometry,
    poses: (&[Pose], &[Pose]),
    bounds: &mut [f64],
    scratches: (&mut DistanceScratch, &mut DistanceScratch),
) -> Option<(f64, f64)> {
    self_motion_ends_from(geometry, poses, bounds, scratches, false)
}

/// `self_motion_ends`, with `scratch_a` still holding the query of the last call when
/// `a_kept` (that call's `poses_a` were these, value for value: its root centres and posed
/// balls are these poses' own, so they are not computed again). The grid search checks the
/// edges from one node to each of its neighbours in a row.
pub fn self_motion_ends_from(
    geometry: &RobotGeometry,
    (poses_a, poses_b): (&[Pose], &[Pose]),
    bounds: &mut [f64],
    (scratch_a, scratch_b): (&mut DistanceScratch, &mut DistanceScratch),
    a_kept: bool,
) -> Option<(f64, f64)> {
    const CAP: f64 = 1.0 + 1e-3;
    if !a_kept {
        root_centres(geometry, poses_a, scratch_a);
    }
    root_centres(geometry, poses_b, scratch_b);
    let (mut sa, mut sb) = (CAP, CAP);
    for (&(i, j), bound) in geometry.self_pairs.iter().zip(bounds.iter_mut()) {
        if *bound <= 0.0 {
            continue;
        }
        let (Some(ti), Some(tj)) = (&geometry.links[i], &geometry.links[j]) else { continue };
        let (ri, rj) = (ti.root().radius, tj.root().radius);
        let ra = ball_distance(scratch_a.root_centres[i], ri, scratch_a.root_centres[j], rj);
        let rb = ball_distance(scratch_b.root_centres[i], ri, scratch_b.root_centres[j], rj);
        if ra + rb > *bound {
            *bound = 0.0;
            continue;
        }
        let da = pair_distance(geometry, poses_a, (i, j), ra, CAP * *bound, scratch_a);
        if da < 0.0 {
            return None;
        }
        let db =
            pair_distance(geometry, poses_b, (i, j), rb, (*bound - da).max(0.0) + 1e-3 * *bound, scratch_b);
        if db < 0.0 {
            return None;
        }
        if da + db > *bound {
            *bound = 0.0;
            continue;
        }
        sa = sa.min(da / *bound);
        sb = sb.min(db / *bound);
    }
    Some((sa, sb))
}

/// Starts a query at `poses` and poses each link's root ball into `scratch.root_centres`
/// (left as is for links without geometry).
fn root_centres(geometry: &RobotGeometry, poses: &[Pose], scratch: &mut DistanceScratch) {
    scratch.begin(geometry);
    let DistanceScratch { posed, stamp, epoch, root_centres, .. } = scratch;
    root_centres.resize(geometry.links.len(), [0.0; 3]);
    for (l, tree) in geometry.links.iter().enumerate() {
        if let Some(t) = tree {
            root_centres[l] = posed_link(geometry, t, l, &poses[l], posed, stamp, *epoch).center(0);
        }
    }
}

/// The finest-ball distance of links i < j [m], below `cap` only (at most `cap`; negative when
/// they overlap), within the current query; `root` is their `PairQuery::root_bound`.
fn pair_distance(
    geometry: &RobotGeometry,
    poses: &[Pose],
    pair: (usize, usize),
    root: f64,
    cap: f64,
    scratch: &mut DistanceScratch,
) -> f64 {
    let DistanceScratch { posed, stamp, epoch, buffers, .. } = scratch;
    let mut query = PairQuery { geometry, poses, posed, stamp, epoch: *epoch, stack: &mut buffers.stack };
    let mut search = Search::below(cap);
    match query.descend(pair, root, &mut search) {
        None => f64::INFINITY,
        Some(_) if search.collided() => -1.0,
        Some(_) => search.best,
    }
}

/// The posed link hierarchies of one query (the scratch's posed centres, borrowed apart from
/// its pair lists) and its descent stack: how every self query bounds and descends a pair.
/// Its two steps are inlined: as calls they cost 3% more instructions over the self queries
/// (`examples/bench_self_distance.rs` under callgrind).
struct PairQuery<'a> {
    geometry: &'a RobotGeometry,
    /// `&frames.links[1..]`.
    poses: &'a [Pose],
    posed: &'a mut [Vec3],
    stamp: &'a mut [u32],
    epoch: u32,
    stack: &'a mut Vec<Task>,
}

impl PairQuery<'_> {
    /// The bound [m] that the root balls of links i and j give on their finest-ball distance
    /// (posing the two roots); `None` when either link has no geometry.
    #[inline(always)]
    fn root_bound(&mut self, (i, j): (usize, usize)) -> Option<f64> {
        let g = self.geometry;
        let (Some(ti), Some(tj)) = (&g.links[i], &g.links[j]) else { return None };
        let ci = posed_link(g, ti, i, &self.poses[i], self.posed, self.stamp, self.epoch).center(0);
        let cj = posed_link(g, tj, j, &self.poses[j], self.posed, self.stamp, self.epoch).center(0);
        Some(ball_distance(ci, ti.root().radius, cj, tj.root().radius))
    }

    /// Descends the hierarchies of links i < j from `root` (their `root_bound`) within
    /// `search`: whether it improved `search.best`; `None` when either link has no geometry.
    #[inline(always)]
    fn descend(&mut self, (i, j): (usize, usize), root: f64, search: &mut Search) -> Option<bool> {
        let g = self.geometry;
        let (Some(ti), Some(tj)) = (&g.links[i], &g.links[j]) else { return None };
        // Link i < j: their node ranges are disjoint, with i's below j's.
        let split = g.offset(j);
        let (posed_lo, posed_hi) = self.posed.split_at_mut(split);
        let (stamp_lo, stamp_hi) = self.stamp.split_at_mut(split);
        let mut a = posed_link(g, ti, i, &self.poses[i], posed_lo, stamp_lo, self.epoch);
        let end = tj.nodes().len();
        let mut b = Posed {
            nodes: tj.nodes(),
            pose: &self.poses[j],
            posed: &mut posed_hi[..end],
            stamp: &mut stamp_hi[..end],
            epoch: self.epoch,
        };
        Some(descend(&mut a, &mut b, root, search, self.stack))
    }
}
