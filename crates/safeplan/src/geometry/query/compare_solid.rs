//! A link's balls against an obstacle's primitive measured exactly (`layout::solid`): the
//! finest balls of a small link one by one, a larger link's hierarchy descended, each node
//! bounded by its exact distance to the primitive (a lower bound of its leaves', which it
//! contains). The first overlap ends the comparison.

use super::descend::View;
use super::descend_blocks::Rows;
use super::search::{sort_descending, Search};
use crate::geometry::build::distance_ball_shape::ball_shape_distance;
use crate::geometry::layout::solid::Solid;
use crate::math::Vec3;

/// A link node waiting to be measured against a solid, with its exact distance [m].
#[derive(Debug, Clone, Copy)]
pub(crate) struct SolidTask {
    node: u32,
    lower_bound: f64,
}

/// True when the ball (`c`, `radius`) may be nearer `solid` than `best` [m]: its centre is
/// within `best + radius` of the solid's box (squared, no square root).
#[inline]
fn may_beat(c: Vec3, radius: f64, solid: &Solid, best: f64) -> bool {
    let reach = best + radius;
    if reach <= 0.0 {
        return false;
    }
    let mut d2 = 0.0;
    for k in 0..3 {
        let below = solid.lo[k] - c[k];
        let above = c[k] - solid.hi[k];
        let gap = if below > above { below } else { above };
        let gap = if gap > 0.0 { gap } else { 0.0 };
        d2 += gap * gap;
    }
    d2 < reach * reach
}

/// Lowers `search.best` to the smallest exact distance between a row ball and `solid` where
/// that is below it; returns true when it did.
pub(crate) fn rows_to_solid(rows: &Rows, solid: &Solid, search: &mut Search) -> bool {
    let mut improved = false;
    for (i, c) in rows.centers.iter().enumerate() {
        let radius = rows.radius[i];
        if !may_beat(*c, radius, solid, search.best) {
            continue;
        }
        let d = ball_shape_distance(*c, radius, &solid.shape);
        if d < search.best {
            search.best = d;
            search.best_level = rows.level[i].max(solid.level) as usize;
            improved = true;
            if search.collided() {
                return true;
            }
        }
    }
    improved
}

/// Descends the link hierarchy `link` from its root (whose bound is `root_bound` [m]) against
/// `solid`, nearest node first; returns true when it lowered `search.best`.
pub(crate) fn descend_to_solid<V: View>(
    link: &mut V,
    solid: &Solid,
    root_bound: f64,
    search: &mut Search,
    stack: &mut Vec<SolidTask>,
) -> bool {
    let mut improved = false;
    stack.clear();
    // Every task's bound is its node's exact distance, the root's too: a leaf's bound is its
    // answer. `root_bound` (the root stage's) only decides whether to start.
    if root_bound >= search.best {
        return false;
    }
    let root = *link.node(0);
    let d = ball_shape_distance(link.center(0), root.radius, &solid.shape);
    stack.push(SolidTask { node: 0, lower_bound: d });
    while let Some(task) = stack.pop() {
        if task.lower_bound >= search.best {
            continue;
        }
        let node = *link.node(task.node as usize);
        if node.is_leaf() {
            search.best = task.lower_bound;
            search.best_level = node.level.max(solid.level) as usize;
            improved = true;
            if search.collided() {
                return true;
            }
            continue;
        }
        if task.lower_bound < 0.0 {
            search.clear_level = search.clear_level.max(node.level as usize + 1);
        }
        let base = stack.len();
        for c in node.children() {
            let child = *link.node(c);
            let center = link.center(c);
            if !may_beat(center, child.radius, solid, search.best) {
                continue;
            }
            let d = ball_shape_distance(center, child.radius, &solid.shape);
            if d < search.best {
                stack.push(SolidTask { node: c as u32, lower_bound: d });
            }
        }
        sort_descending(&mut stack[base..], |t| t.lower_bound);
    }
    improved
}
