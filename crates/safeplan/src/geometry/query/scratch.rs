//! The reusable buffers of the distance queries (posed centres, the root stage, the search
//! stacks), so that the hot query never allocates once warmed up.

use super::compare_solid::SolidTask;
use super::descend::{Posed, Task};
use super::descend_blocks::NodeTask;
use super::root_stage::{ObjectRoots, RootStage};
use crate::geometry::build::sphere_tree::SphereTree;
use crate::geometry::layout::robot_geometry::RobotGeometry;
use crate::math::{Pose, Vec3};

/// Reusable buffers of the distance queries (the posed robot balls, the search stack), so
/// the hot query never allocates once warmed up. One per thread.
#[derive(Debug, Clone, Default)]
pub struct DistanceScratch {
    pub(crate) posed: Vec<Vec3>,
    pub(crate) stamp: Vec<u32>,
    /// World centres [m] of the leaves of every link, depth first (`leaf_block`), valid for
    /// link l where `leaf_stamp[l] == epoch`.
    pub(crate) leaf_posed: Vec<Vec3>,
    pub(crate) leaf_stamp: Vec<u32>,
    pub(crate) epoch: u32,
    pub(crate) roots: RootStage,
    /// The objects of the environment of the current `robot_distance` call.
    pub(crate) objects: ObjectRoots,
    /// (bound [m], link i, link j) of the self-distance pairs.
    pub(crate) pairs: Vec<(f64, usize, usize)>,
    /// (bound / scale, bound [m], pair index) of `self_clearance_scaled`.
    pub(crate) scaled: Vec<(f64, f64, usize)>,
    /// World centres [m] of each link's root ball, of `self_motion_ends`.
    pub(crate) root_centres: Vec<Vec3>,
    pub(crate) buffers: Buffers,
}

impl DistanceScratch {
    /// Buffers sized for `geometry`.
    pub fn new(geometry: &RobotGeometry) -> DistanceScratch {
        let mut s = DistanceScratch::default();
        s.begin(geometry);
        s
    }

    /// Starts a query: sizes the buffers (allocates only for a new geometry) and invalidates
    /// every posed centre of the previous query.
    pub(crate) fn begin(&mut self, geometry: &RobotGeometry) {
        let n = geometry.node_count();
        let leaves = geometry.leaf_count();
        if self.posed.len() != n
            || self.leaf_posed.len() != leaves
            || self.leaf_stamp.len() != geometry.links.len()
        {
            self.posed = vec![[0.0; 3]; n];
            self.stamp = vec![0; n];
            self.leaf_posed = vec![[0.0; 3]; leaves];
            self.leaf_stamp = vec![0; geometry.links.len()];
            self.epoch = 0;
        }
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.stamp.fill(0);
            self.leaf_stamp.fill(0);
            self.epoch = 1;
        }
        self.roots.clear();
        self.pairs.clear();
        self.scaled.clear();
    }
}

/// The posed view of link `link`'s hierarchy within the scratch buffers.
pub(crate) fn posed_link<'a>(
    geometry: &'a RobotGeometry,
    tree: &'a SphereTree,
    link: usize,
    pose: &'a Pose,
    posed: &'a mut [Vec3],
    stamp: &'a mut [u32],
    epoch: u32,
) -> Posed<'a> {
    let range = geometry.offset(link)..geometry.offset(link) + tree.nodes().len();
    Posed { nodes: tree.nodes(), pose, posed: &mut posed[range.clone()], stamp: &mut stamp[range], epoch }
}

/// Reusable stacks of the descents.
#[derive(Debug, Clone, Default)]
pub(crate) struct Buffers {
    /// The stack of node pairs of `descend::descend`.
    pub stack: Vec<Task>,
    /// The stack of object nodes of `descend_blocks::descend_to_blocks`.
    pub nodes: Vec<NodeTask>,
    /// The stack of link nodes of `compare_solid::descend_to_solid`.
    pub solid: Vec<SolidTask>,
}
