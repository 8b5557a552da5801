//! The robot's sphere hierarchies: one per link, in the link frame.

use super::leaf_lattice::LeafLine;
use super::link_capsule::LinkCapsule;
use super::self_pairs::checked_pairs;
use super::tree_layout::TreeLayout;
use crate::error::{Error, Result};
use crate::geometry::build::shape::Shape;
use crate::geometry::build::sphere_tree::SphereTree;
use crate::geometry::build::tree_budget::TreeBudget;
use crate::geometry::build::tree_settings::TreeSettings;
use crate::math::{dot, norm, scale, sub, Vec3};
use crate::robot::model::Robot;

/// Segments shorter than this are not turned into capsules [m] (ours: below any link length).
const MIN_SEGMENT: f64 = 1e-6;

/// Sphere hierarchies of every link of a robot, in link frames. A link's hierarchy comes from
/// its collision primitives (`Link::collision`: the built-ins' capsules and spheres, URDF
/// `<collision>` primitives) or, when it has none, from capsules of `link_radius` along the
/// link's kinematic segments (joint axis point, DH corner, link origin, next joint).
#[derive(Debug, Clone, PartialEq)]
pub struct RobotGeometry {
    /// One hierarchy per link (index as in `Robot::links`); `None` for a link without geometry.
    pub links: Vec<Option<SphereTree>>,
    /// Link names, as in `Robot::links`.
    pub link_names: Vec<String>,
    /// Link pairs (i < j) checked by `self_distance`: not adjacent (j > i + 1), both with
    /// geometry, apart at the home configuration (pairs in contact there, such as the links
    /// of a spherical wrist, are taken as touching by design, as MoveIt's setup assistant
    /// disables "default" collisions), not in contact in nearly every seeded sample
    /// ("always"), and not allowed by the model (`Robot::allowed_self_pairs`, from an SRDF);
    /// see `self_pairs.rs`.
    pub self_pairs: Vec<(usize, usize)>,
    pub(crate) offsets: Vec<usize>,
    /// Index of each link's first leaf in a flat array of all leaves (one past the last at the end).
    pub(crate) leaf_offsets: Vec<usize>,
    /// The layout of each link's hierarchy (`None`: no geometry).
    pub(crate) layouts: Vec<Option<TreeLayout>>,
    /// A capsule around each link's leaves (link frame), the first bound of its pairs.
    pub(crate) capsules: Vec<Option<LinkCapsule>>,
    /// Each link's leaves as lines, one per primitive (`leaf_lattice`), when every
    /// primitive's leaves are on one; empty otherwise.
    pub(crate) lines: Vec<Vec<LeafLine>>,
}

impl RobotGeometry {
    /// Hierarchies from each link's collision primitives, or from capsules along the link.
    ///
    /// ```
    /// use safeplan::geometry::{RobotGeometry, TreeSettings};
    /// let robot = safeplan::robot::builtin::puma560().unwrap();
    /// let geometry = RobotGeometry::from_robot(&robot, &TreeSettings::default()).unwrap();
    /// assert_eq!(geometry.links.len(), 6);
    /// ```
    pub fn from_robot(robot: &Robot, settings: &TreeSettings) -> Result<RobotGeometry> {
        settings.validate()?;
        let shapes: Vec<Vec<Shape>> =
            (0..robot.dof()).map(|i| link_shapes(robot, i, settings.link_radius)).collect();
        // Every link's hierarchy counted before any is built: one budget for the robot.
        let mut budget = TreeBudget::new();
        for s in shapes.iter().filter(|s| !s.is_empty()) {
            budget.charge_shapes(&format!("the hierarchies of robot '{}'", robot.name), s, settings)?;
        }
        let trees = shapes
            .iter()
            .zip(&robot.links)
            .map(|(s, link)| {
                if s.is_empty() {
                    return Ok(None);
                }
                SphereTree::from_shapes(s, settings).map(Some).map_err(|e| rename(e, &link.name))
            })
            .collect::<Result<Vec<_>>>()?;
        RobotGeometry::from_trees(robot, trees)
    }

    /// Hierarchies given explicitly, one entry per link (`None`: no geometry).
    pub fn from_trees(robot: &Robot, links: Vec<Option<SphereTree>>) -> Result<RobotGeometry> {
        if links.len() != robot.dof() {
            return Err(Error::scene(
                "links",
                links.len(),
                format!("expected one entry per link ({})", robot.dof()),
            ));
        }
        let mut offsets = Vec::with_capacity(links.len() + 1);
        let mut total = 0;
        for t in &links {
            offsets.push(total);
            total += t.as_ref().map_or(0, |t| t.nodes().len());
        }
        offsets.push(total);
        let layouts: Vec<Option<TreeLayout>> = links.iter().map(|t| t.as_ref().map(TreeLayout::of)).collect();
        let mut leaf_offsets = Vec::with_capacity(links.len() + 1);
        let mut leaves = 0;
        for l in &layouts {
            leaf_offsets.push(leaves);
            leaves += l.as_ref().map_or(0, |l| l.blocks.x.len());
        }
        leaf_offsets.push(leaves);
        let link_names = robot.links.iter().map(|l| l.name.clone()).collect();
        let capsules: Vec<Option<LinkCapsule>> =
            links.iter().map(|t| t.as_ref().map(LinkCapsule::enclosing)).collect();
        let lines = layouts
            .iter()
            .zip(&capsules)
            .map(|(l, c)| match (l, c) {
                (Some(l), Some(c)) => lines_of(l, c),
                _ => Vec::new(),
            })
            .collect();
        let self_pairs = checked_pairs(&links, robot);
        Ok(RobotGeometry { links, link_names, self_pairs, offsets, leaf_offsets, layouts, capsules, lines })
    }

    /// Hierarchies over explicit balls per link (centre [m] in the link frame, radius [m]),
    /// as spherized URDFs give them; an empty list leaves a link without geometry.
    pub fn from_link_spheres(robot: &Robot, spheres: Vec<Vec<(Vec3, f64)>>) -> Result<RobotGeometry> {
        let mut budget = TreeBudget::new();
        for s in &spheres {
            budget.charge_spheres("link_spheres", s.len())?;
        }
        let trees = spheres
            .into_iter()
            .enumerate()
            .map(|(i, s)| {
                if s.is_empty() {
                    Ok(None)
                } else {
                    SphereTree::from_spheres(s)
                        .map(Some)
                        .map_err(|e| rename(e, &format!("link_spheres[{i}]")))
                }
            })
            .collect::<Result<Vec<_>>>()?;
        RobotGeometry::from_trees(robot, trees)
    }

    /// Number of nodes of all hierarchies together.
    pub fn node_count(&self) -> usize {
        self.offsets.last().copied().unwrap_or(0)
    }

    /// Index of link `link`'s first node in a flat array of all nodes.
    #[inline]
    pub fn offset(&self, link: usize) -> usize {
        self.offsets[link]
    }

    /// Number of leaves of all hierarchies together.
    pub(crate) fn leaf_count(&self) -> usize {
        self.leaf_offsets.last().copied().unwrap_or(0)
    }

    /// The deepest level of any link's hierarchy.
    pub fn max_level(&self) -> usize {
        self.links.iter().flatten().map(|t| t.depth() - 1).max().unwrap_or(0)
    }
}

/// The link's collision primitives, or capsules along its kinematic segments.
fn link_shapes(robot: &Robot, i: usize, radius: f64) -> Vec<Shape> {
    let link = &robot.links[i];
    if !link.collision.is_empty() {
        return link.collision.clone();
    }
    let points = kinematic_points(robot, i);
    let mut shapes: Vec<Shape> = points
        .windows(2)
        .filter(|w| norm(sub(w[1], w[0])) > MIN_SEGMENT)
        .map(|w| Shape::Capsule { a: w[0], b: w[1], radius })
        .collect();
    if shapes.is_empty() {
        // A link of zero length (a wrist link): a ball at its joint.
        shapes.push(Shape::Sphere { center: points[0], radius });
    }
    shapes
}

/// The polyline of a link in its own frame: where its joint's axis passes, the corner after
/// the offset along that axis (DH d), the link origin, and the next joint (or the tool).
fn kinematic_points(robot: &Robot, i: usize) -> Vec<Vec3> {
    let joint = &robot.joints[i];
    let link_from_moved = joint.post.inverse();
    let along_axis = scale(dot(joint.post.translation, joint.axis), joint.axis);
    let next = match robot.joints.get(i + 1) {
        Some(j) => j.pre.translation,
        None => robot.tool.translation,
    };
    vec![
        link_from_moved.transform_point([0.0; 3]),
        link_from_moved.transform_point(along_axis),
        [0.0; 3],
        next,
    ]
}

fn rename(e: Error, link: &str) -> Error {
    match e {
        Error::Scene { field, value, reason } => {
            Error::Scene { field: format!("links.{link}.{field}"), value, reason }
        }
        other => other,
    }
}

/// The leaves of a link's hierarchy (laid out as `layout`) as one line per primitive, laid
/// along the link's `capsule` where they span it; empty unless every primitive's are a line.
fn lines_of(layout: &TreeLayout, capsule: &LinkCapsule) -> Vec<LeafLine> {
    let lines: Option<Vec<LeafLine>> = layout.lattices.iter().map(|l| l.line()).collect();
    let lines = lines.filter(|l| !l.is_empty()).unwrap_or_default();
    if lines.len() == 1 {
        lines.into_iter().map(|l| l.along(capsule)).collect()
    } else {
        lines
    }
}
