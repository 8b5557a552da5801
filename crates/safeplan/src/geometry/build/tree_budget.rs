//! The size of sphere hierarchies, counted before they are built, and the refusal past the
//! caps of `crate::limits` (`MAX_TREE_BALLS`, `MAX_TREE_BYTES`): a hostile `levels` or a
//! thousand primitives get a clear error instead of gigabytes.

use super::cover::{splits_further, Piece};
use super::shape::Shape;
use super::tree_settings::TreeSettings;
use crate::error::{Error, Result};
use crate::limits::{BYTES_PER_BALL, MAX_SCENE_BALLS, MAX_TREE_BALLS, MAX_TREE_BYTES};

/// Balls counted so far for hierarchies that are built together (one object, every link of a
/// robot, or every object of a scene); refuses a charge that takes the total past its caps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TreeBudget {
    /// Balls charged so far.
    pub balls: u64,
    /// Most balls allowed in all.
    pub max_balls: u64,
    /// Most estimated memory allowed in all [bytes].
    pub max_bytes: u64,
}

impl Default for TreeBudget {
    fn default() -> TreeBudget {
        TreeBudget { balls: 0, max_balls: MAX_TREE_BALLS, max_bytes: MAX_TREE_BYTES }
    }
}

impl TreeBudget {
    /// An empty budget for one hierarchy (`MAX_TREE_BALLS`, `MAX_TREE_BYTES`).
    pub fn new() -> TreeBudget {
        TreeBudget::default()
    }

    /// An empty budget for all of a scene's obstacles and people (`MAX_SCENE_BALLS`).
    pub fn scene() -> TreeBudget {
        TreeBudget {
            balls: 0,
            max_balls: MAX_SCENE_BALLS,
            max_bytes: MAX_SCENE_BALLS.saturating_mul(BYTES_PER_BALL),
        }
    }

    /// Charges the hierarchy of `shapes` at `settings` (`SphereTree::from_shapes`); `what`
    /// names it in the error, whose field is `levels`.
    pub fn charge_shapes(&mut self, what: &str, shapes: &[Shape], settings: &TreeSettings) -> Result<()> {
        self.charge(shape_balls(shapes, settings.levels), "levels", settings.levels, what)
    }

    /// Charges a hierarchy over `count` explicit balls (`SphereTree::from_spheres`).
    pub fn charge_spheres(&mut self, what: &str, count: usize) -> Result<()> {
        self.charge((count as u64).saturating_mul(2), "spheres", format!("{count} spheres"), what)
    }

    fn charge(&mut self, balls: u64, field: &str, value: impl ToString, what: &str) -> Result<()> {
        let total = self.balls.saturating_add(balls);
        let bytes = total.saturating_mul(BYTES_PER_BALL);
        if total > self.max_balls || bytes > self.max_bytes {
            let caps = if self.max_balls == MAX_SCENE_BALLS {
                "MAX_SCENE_BALLS"
            } else {
                "MAX_TREE_BALLS, MAX_TREE_BYTES"
            };
            return Err(Error::input(
                field,
                value,
                format!(
                    "{what} would take about {total} balls and {} MiB, past the caps of {} balls and \
                     {} MiB ({caps}), ours; use fewer levels or fewer, smaller primitives",
                    bytes >> 20,
                    self.max_balls,
                    self.max_bytes >> 20
                ),
            ));
        }
        self.balls = total;
        Ok(())
    }
}

/// Balls of `SphereTree::from_shapes(shapes)` at `levels`: each primitive's count, less the
/// roots that `merge` replaces by their children, plus the common root.
///
/// ```
/// use safeplan::geometry::{tree_budget::shape_balls, Shape, SphereTree, TreeSettings};
/// use safeplan::math::Pose;
/// let cube = Shape::Cuboid { pose: Pose::IDENTITY, half_extents: [0.5; 3] };
/// assert_eq!(shape_balls(&[cube.clone()], 3), 1 + 8 + 64);
/// let tree = SphereTree::from_shape(&cube, &TreeSettings { levels: 3, ..Default::default() }).unwrap();
/// assert_eq!(tree.nodes().len(), 73);
/// ```
pub fn shape_balls(shapes: &[Shape], levels: usize) -> u64 {
    let counts: Vec<(u64, bool)> =
        shapes.iter().map(|s| piece_balls(&Piece::from_shape(s), levels)).collect();
    if counts.len() == 1 {
        return counts[0].0;
    }
    counts.iter().fold(1u64, |acc, &(n, split)| acc.saturating_add(n - u64::from(split)))
}

/// Balls of the hierarchy of one piece, and whether its root has children. Exact without
/// building it: the pieces of one level all have the same size, so one stands for all (for a
/// cylinder an upper bound: its cells outside the disc are counted, then dropped).
fn piece_balls(piece: &Piece, levels: usize) -> (u64, bool) {
    let (mut total, mut count, mut piece, mut level) = (0u64, 1u64, piece.clone(), 0);
    loop {
        total = total.saturating_add(count);
        if !splits_further(&piece, level, levels) {
            break;
        }
        let children = piece.split_all();
        let Some(first) = children.first() else { break };
        count = count.saturating_mul(children.len() as u64);
        piece = first.clone();
        level += 1;
    }
    (total, total > 1)
}
