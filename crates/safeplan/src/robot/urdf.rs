//! Robots from URDF: the chain from a named base link to a named tip link.
//!
//! Links attached by fixed joints are merged into the moving link they hang from, with their
//! mass properties combined (parallel-axis theorem). The base link and everything fixed to it
//! do not move and are left out of the arm's mass properties. Subtrees behind movable joints
//! that are not on the chain (e.g. gripper fingers) are left out. Meshes are ignored; URDF
//! `<collision>` spheres, boxes and cylinders become collision primitives.

use std::collections::{HashMap, HashSet};
use std::ops::Range;

use super::joint::{Joint, JointKind, JointLimits};
use super::link::Link;
use super::model::{MergedInto, Robot};
use super::options::RobotOptions;
use super::urdf_tree::{Edge, Tree};
use super::validate;
use crate::error::{Error, Result};
use crate::geometry::build::shape::Shape;
use crate::limits::{MAX_URDF_DEPTH, MAX_URDF_JOINTS, MAX_URDF_LINKS, MAX_URDF_NODES};
use crate::math::{mat_add, point_mass_inertia, rotate_symmetric, rpy, scale, sub, Mat3, Pose, Vec3, ZERO3};

/// Limits that URDF cannot express, used for every joint of the chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UrdfDefaults {
    /// Acceleration limit [rad/s^2] or [m/s^2] (URDF has none).
    pub max_acceleration: f64,
    /// Jerk limit [rad/s^3] or [m/s^3] (URDF has none).
    pub max_jerk: f64,
    /// Velocity limit used when a joint's `<limit velocity>` is missing or zero.
    pub max_velocity: f64,
}

impl Default for UrdfDefaults {
    /// Ours: moderate limits of a collaborative arm, to be overridden from a datasheet.
    fn default() -> Self {
        UrdfDefaults { max_acceleration: 5.0, max_jerk: 50.0, max_velocity: 1.0 }
    }
}

struct UrdfJoint<'a> {
    name: &'a str,
    kind: &'a str,
    parent: &'a str,
    child: &'a str,
    origin: Pose,
    axis: Vec3,
    /// `<limit>`: lower [rad] or [m], upper, velocity; `None` when the element is missing.
    limit: Option<(f64, f64, f64)>,
}

#[derive(Clone, Copy)]
struct Inertial {
    mass: f64,
    com: Vec3,
    inertia: Mat3,
}

struct UrdfLink {
    inertial: Option<Inertial>,
    collision: Vec<Shape>,
}

/// Parses `xml` and builds the chain from `base` to `tip`. Past the limits of
/// [`crate::limits`] (links, joints, nesting depth, XML nodes) the URDF is refused.
pub fn from_urdf(
    xml: &str,
    base: &str,
    tip: &str,
    defaults: UrdfDefaults,
    options: RobotOptions,
) -> Result<Robot> {
    from_urdf_with_srdf(xml, None, base, tip, defaults, options)
}

/// As [`from_urdf`], with the link pairs an SRDF's `<disable_collisions>` names allowed to
/// touch (`Robot::allowed_self_pairs`): [`from_urdf_allowing`] with the SRDF's pairs alone.
pub fn from_urdf_with_srdf(
    xml: &str,
    srdf: Option<&str>,
    base: &str,
    tip: &str,
    defaults: UrdfDefaults,
    options: RobotOptions,
) -> Result<Robot> {
    let pairs = match srdf {
        Some(srdf) => vec![AllowedPairs {
            source: "srdf.disable_collisions",
            pairs: super::srdf::disabled_pairs(srdf)?,
        }],
        None => Vec::new(),
    };
    from_urdf_allowing(xml, &pairs, base, tip, defaults, options)
}

/// Link pairs, named by URDF link, allowed to touch, and where they come from (the field an
/// error names): an SRDF's `<disable_collisions>`, a MoveIt allowed collision matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct AllowedPairs<'a> {
    /// The field an unknown link name is reported under.
    pub source: &'a str,
    /// (link1, link2) URDF link names.
    pub pairs: Vec<(String, String)>,
}

/// As [`from_urdf`], with every pair of `allowed` allowed to touch (`Robot::allowed_self_pairs`).
/// A name of a link merged into a moving link stands for that link; a pair with a link that
/// does not move (the base and what is fixed to it) or is off the chain is dropped, as the
/// robot's self-distance never checks it; a name that is no `<link>` of the URDF is refused
/// under its source's field.
pub fn from_urdf_allowing(
    xml: &str,
    allowed: &[AllowedPairs],
    base: &str,
    tip: &str,
    defaults: UrdfDefaults,
    options: RobotOptions,
) -> Result<Robot> {
    let doc = parse_document(xml)?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(Error::Urdf(format!("root element is <{}>, expected <robot>", root.tag_name().name())));
    }
    refuse_deep_nesting(&doc)?;
    let name = root.attribute("name").unwrap_or("urdf_robot").to_string();
    let links = parse_links(&root)?;
    let joints = parse_joints(&root)?;
    refuse_unknown_links(&links, &joints, &[base, tip])?;
    let tree =
        Tree::new(joints.iter().map(|j| Edge { name: j.name, parent: j.parent, child: j.child }).collect())?;
    let chain = tree.chain_between(base, tip)?;
    let urdf = Urdf { links: &links, joints: &joints, tree: &tree };
    let (mut robot, members) = build(&name, &urdf, &chain, defaults, options)?;
    let owner: HashMap<&str, MergedInto> = members
        .iter()
        .enumerate()
        .flat_map(|(link, m)| {
            m.iter().map(move |(n, run)| (n.as_str(), MergedInto { link, collision: run.clone() }))
        })
        .collect();
    for source in allowed {
        for (a, b) in &source.pairs {
            for n in [a, b] {
                if !links.contains_key(n.as_str()) {
                    return Err(Error::model(source.source, n, "no such <link> in the URDF"));
                }
            }
            if let (Some(i), Some(j)) = (owner.get(a.as_str()), owner.get(b.as_str())) {
                let (i, j) = (i.link, j.link);
                if i != j {
                    robot.allowed_self_pairs.push((i.min(j), i.max(j)));
                }
            }
        }
    }
    robot.allowed_self_pairs.sort_unstable();
    robot.allowed_self_pairs.dedup();
    robot.urdf_links = links.keys().map(|n| (n.to_string(), owner.get(n).cloned())).collect();
    robot.urdf_links.sort_unstable_by(|a, b| a.0.cmp(&b.0));
    Ok(robot)
}

/// Refuses a joint whose parent or child, or a requested link (`named`), is not a `<link>`.
fn refuse_unknown_links(links: &HashMap<&str, UrdfLink>, joints: &[UrdfJoint], named: &[&str]) -> Result<()> {
    for j in joints {
        for (role, l) in [("parent", j.parent), ("child", j.child)] {
            if !links.contains_key(l) {
                return Err(Error::model(
                    format!("urdf.joint[{}].{role}", j.name),
                    l,
                    "no such link in the URDF",
                ));
            }
        }
    }
    match named.iter().find(|l| !links.contains_key(*l)) {
        Some(l) => Err(Error::model("urdf.link", l, "no such link in the URDF")),
        None => Ok(()),
    }
}

/// The parsed document: DTDs refused (XXE, billion laughs), at most `MAX_URDF_NODES` nodes.
fn parse_document(xml: &str) -> Result<roxmltree::Document<'_>> {
    let options =
        roxmltree::ParsingOptions { allow_dtd: false, nodes_limit: MAX_URDF_NODES, ..Default::default() };
    roxmltree::Document::parse_with_options(xml, options).map_err(|e| match e {
        roxmltree::Error::NodesLimitReached => Error::model(
            "urdf",
            format!("more than {MAX_URDF_NODES} XML nodes"),
            "past the URDF node limit (MAX_URDF_NODES, ours)",
        ),
        e => Error::Urdf(format!("not well-formed XML: {e}")),
    })
}

/// Refuses elements nested deeper than `MAX_URDF_DEPTH`: one pass in document order, where
/// every node's parent comes first (no recursion).
fn refuse_deep_nesting(doc: &roxmltree::Document) -> Result<()> {
    let mut depth: Vec<u32> = Vec::new();
    for n in doc.descendants() {
        let id = n.id().get_usize();
        if depth.len() <= id {
            depth.resize(id + 1, 0);
        }
        let above = n.parent().map_or(0, |p| depth.get(p.id().get_usize()).copied().unwrap_or(0));
        depth[id] = above + u32::from(n.is_element());
        if depth[id] as usize > MAX_URDF_DEPTH {
            return Err(Error::model(
                "urdf.depth",
                format!("{} at <{}> (line {})", depth[id], n.tag_name().name(), line(&n)),
                format!("elements nest at most {MAX_URDF_DEPTH} deep (MAX_URDF_DEPTH, ours)"),
            ));
        }
    }
    Ok(())
}

/// Every `<link>` by name: at most `MAX_URDF_LINKS`, names unique.
fn parse_links<'a>(root: &roxmltree::Node<'a, '_>) -> Result<HashMap<&'a str, UrdfLink>> {
    let nodes: Vec<_> = root.children().filter(|n| n.has_tag_name("link")).collect();
    if nodes.len() > MAX_URDF_LINKS {
        return Err(Error::model(
            "urdf.links",
            format!("{} links", nodes.len()),
            format!("a URDF has at most {MAX_URDF_LINKS} links (MAX_URDF_LINKS, ours)"),
        ));
    }
    let mut links = HashMap::with_capacity(nodes.len());
    for node in &nodes {
        let lname = attr(node, "name", "link")?;
        if links.insert(lname, parse_link(node, lname)?).is_some() {
            return Err(Error::model(
                format!("urdf.link[{lname}]"),
                lname,
                format!("a second <link> with this name (line {})", line(node)),
            ));
        }
    }
    Ok(links)
}

/// Every `<joint>`, in document order: at most `MAX_URDF_JOINTS`, names unique.
fn parse_joints<'a>(root: &roxmltree::Node<'a, '_>) -> Result<Vec<UrdfJoint<'a>>> {
    let nodes: Vec<_> = root.children().filter(|n| n.has_tag_name("joint")).collect();
    if nodes.len() > MAX_URDF_JOINTS {
        return Err(Error::model(
            "urdf.joints",
            format!("{} joints", nodes.len()),
            format!("a URDF has at most {MAX_URDF_JOINTS} joints (MAX_URDF_JOINTS, ours)"),
        ));
    }
    let mut names = HashSet::with_capacity(nodes.len());
    let mut joints = Vec::with_capacity(nodes.len());
    for node in &nodes {
        let j = parse_joint(node)?;
        if !names.insert(j.name) {
            return Err(Error::model(
                format!("urdf.joint[{}]", j.name),
                j.name,
                format!("a second <joint> with this name (line {})", line(node)),
            ));
        }
        joints.push(j);
    }
    Ok(joints)
}

fn attr<'a>(node: &roxmltree::Node<'a, '_>, name: &str, what: &str) -> Result<&'a str> {
    node.attribute(name)
        .ok_or_else(|| Error::Urdf(format!("<{what}> without the '{name}' attribute (line {})", line(node))))
}

fn line(node: &roxmltree::Node) -> u32 {
    node.document().text_pos_at(node.range().start).row
}

fn numbers<const N: usize>(node: &roxmltree::Node, name: &str, default: [f64; N]) -> Result<[f64; N]> {
    let Some(text) = node.attribute(name) else { return Ok(default) };
    let values: Vec<f64> =
        text.split_whitespace().map(|t| t.parse::<f64>()).collect::<std::result::Result<_, _>>().map_err(
            |_| Error::Urdf(format!("attribute {name}=\"{text}\" is not {N} numbers (line {})", line(node))),
        )?;
    values.try_into().map_err(|_| {
        Error::Urdf(format!("attribute {name}=\"{text}\" must have {N} numbers (line {})", line(node)))
    })
}

fn number(node: &roxmltree::Node, name: &str) -> Result<Option<f64>> {
    node.attribute(name)
        .map(|t| {
            t.trim().parse::<f64>().map_err(|_| {
                Error::Urdf(format!("attribute {name}=\"{t}\" is not a number (line {})", line(node)))
            })
        })
        .transpose()
}

fn origin(node: &roxmltree::Node) -> Result<Pose> {
    let Some(o) = node.children().find(|n| n.has_tag_name("origin")) else {
        return Ok(Pose::IDENTITY);
    };
    let [x, y, z] = numbers(&o, "xyz", [0.0; 3])?;
    let [r, p, w] = numbers(&o, "rpy", [0.0; 3])?;
    Ok(Pose::new(rpy(r, p, w), [x, y, z]))
}

fn child<'a, 'i>(node: &roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    node.children().find(|n| n.has_tag_name(tag))
}

fn parse_link(node: &roxmltree::Node, name: &str) -> Result<UrdfLink> {
    let inertial = match child(node, "inertial") {
        None => None,
        Some(i) => {
            let frame = origin(&i)?;
            let mass = child(&i, "mass").and_then(|m| m.attribute("value")).ok_or_else(|| {
                Error::model(
                    format!("urdf.link[{name}].inertial.mass"),
                    "missing",
                    "<mass value> is required",
                )
            })?;
            let mass: f64 = mass.trim().parse().map_err(|_| {
                Error::model(format!("urdf.link[{name}].inertial.mass"), mass, "not a number")
            })?;
            // Checked here, link by link: merged into a parent, a negative mass would hide.
            if !(mass.is_finite() && mass >= 0.0) {
                return Err(Error::model(
                    format!("urdf.link[{name}].inertial.mass"),
                    mass,
                    "must be finite and >= 0 [kg]",
                ));
            }
            let t = child(&i, "inertia").ok_or_else(|| {
                Error::model(
                    format!("urdf.link[{name}].inertial.inertia"),
                    "missing",
                    "<inertia> is required",
                )
            })?;
            let get = |k: &str| number(&t, k).map(|v| v.unwrap_or(0.0));
            let (ixx, ixy, ixz, iyy, iyz, izz) =
                (get("ixx")?, get("ixy")?, get("ixz")?, get("iyy")?, get("iyz")?, get("izz")?);
            let local = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
            validate::inertia(&format!("urdf.link[{name}].inertial.inertia"), &local, false)?;
            Some(Inertial {
                mass,
                com: frame.translation,
                inertia: rotate_symmetric(&frame.rotation, &local),
            })
        }
    };
    let mut collision = Vec::new();
    for c in node.children().filter(|n| n.has_tag_name("collision")) {
        let frame = origin(&c)?;
        if let Some(g) = child(&c, "geometry") {
            if let Some(shape) = parse_geometry(&g)? {
                collision.push(shape.transformed(&frame));
            }
        }
    }
    Ok(UrdfLink { inertial, collision })
}

fn parse_geometry(g: &roxmltree::Node) -> Result<Option<Shape>> {
    if let Some(s) = child(g, "sphere") {
        let radius = number(&s, "radius")?.unwrap_or(0.0);
        return Ok(Some(Shape::Sphere { center: [0.0; 3], radius }));
    }
    if let Some(b) = child(g, "box") {
        let size: [f64; 3] = numbers(&b, "size", [0.0; 3])?;
        return Ok(Some(Shape::Cuboid { pose: Pose::IDENTITY, half_extents: scale(0.5, size) }));
    }
    if let Some(c) = child(g, "cylinder").or_else(|| child(g, "capsule")) {
        let radius = number(&c, "radius")?.unwrap_or(0.0);
        let half = 0.5 * number(&c, "length")?.unwrap_or(0.0);
        // A cylinder is enveloped by the capsule on its axis (conservative).
        return Ok(Some(Shape::Capsule { a: [0.0, 0.0, -half], b: [0.0, 0.0, half], radius }));
    }
    Ok(None)
}

fn parse_joint<'a>(node: &roxmltree::Node<'a, '_>) -> Result<UrdfJoint<'a>> {
    let name = attr(node, "name", "joint")?;
    let kind = attr(node, "type", "joint")?;
    let parent = child(node, "parent").and_then(|n| n.attribute("link"));
    let childl = child(node, "child").and_then(|n| n.attribute("link"));
    let (Some(parent), Some(childl)) = (parent, childl) else {
        return Err(Error::model(
            format!("urdf.joint[{name}]"),
            "parent/child",
            "needs <parent link> and <child link>",
        ));
    };
    let axis = match child(node, "axis") {
        Some(a) => numbers(&a, "xyz", [1.0, 0.0, 0.0])?,
        None => [1.0, 0.0, 0.0],
    };
    let limit = match child(node, "limit") {
        // The URDF spec: lower and upper default to 0.
        Some(l) => Some((
            number(&l, "lower")?.unwrap_or(0.0),
            number(&l, "upper")?.unwrap_or(0.0),
            number(&l, "velocity")?.unwrap_or(0.0),
        )),
        None => None,
    };
    Ok(UrdfJoint { name, kind, parent, child: childl, origin: origin(node)?, axis, limit })
}

/// The URDF links merged into one moving link, its own first, each with the run of the link's
/// collision primitives it gave.
type Members = Vec<(String, Range<usize>)>;

/// Mass properties and shapes accumulated into one moving link.
struct Body {
    name: String,
    /// The URDF links merged into it, its own first, each with the run of `collision` it gave.
    members: Members,
    inertial: Option<Inertial>,
    collision: Vec<Shape>,
}

/// A parsed URDF: links by name, joints in document order, and their tree.
struct Urdf<'u, 'a> {
    links: &'u HashMap<&'a str, UrdfLink>,
    joints: &'u [UrdfJoint<'a>],
    tree: &'u Tree<'a>,
}

impl Body {
    /// Merges `name`, posed at `body_from_link`, and every link fixed below it that is off the
    /// chain, parents before children as the URDF lists them (a loop over a stack: the tree
    /// was checked to have no cycle, and no depth of it can overflow the stack).
    fn absorb(&mut self, urdf: &Urdf, name: &str, body_from_link: &Pose, on_chain: &HashSet<&str>) {
        let mut stack = vec![(name, *body_from_link)];
        while let Some((name, pose)) = stack.pop() {
            let start = self.collision.len();
            if let Some(link) = urdf.links.get(name) {
                self.merge(link, &pose);
            }
            self.members.push((name.to_string(), start..self.collision.len()));
            let fixed = urdf.tree.child_joints(name).iter().map(|&j| &urdf.joints[j]);
            let fixed: Vec<_> = fixed.filter(|j| j.kind == "fixed" && !on_chain.contains(j.child)).collect();
            stack.extend(fixed.into_iter().rev().map(|j| (j.child, pose.compose(&j.origin))));
        }
    }

    /// Adds one link's mass properties and shapes, posed at `body_from_link`.
    fn merge(&mut self, link: &UrdfLink, body_from_link: &Pose) {
        if let Some(i) = link.inertial {
            let moved = Inertial {
                mass: i.mass,
                com: body_from_link.transform_point(i.com),
                inertia: rotate_symmetric(&body_from_link.rotation, &i.inertia),
            };
            self.inertial = Some(match self.inertial {
                None => moved,
                Some(acc) => combine(&acc, &moved),
            });
        }
        self.collision.extend(link.collision.iter().map(|s| s.transformed(body_from_link)));
    }
}

/// Two rigid bodies as one: masses add, CoMs average, inertias move to the common CoM.
fn combine(a: &Inertial, b: &Inertial) -> Inertial {
    let mass = a.mass + b.mass;
    if mass <= 0.0 {
        return Inertial { mass, com: a.com, inertia: mat_add(&a.inertia, &b.inertia) };
    }
    let com = scale(
        1.0 / mass,
        [
            a.mass * a.com[0] + b.mass * b.com[0],
            a.mass * a.com[1] + b.mass * b.com[1],
            a.mass * a.com[2] + b.mass * b.com[2],
        ],
    );
    let ia = mat_add(&a.inertia, &point_mass_inertia(a.mass, sub(a.com, com)));
    let ib = mat_add(&b.inertia, &point_mass_inertia(b.mass, sub(b.com, com)));
    Inertial { mass, com, inertia: mat_add(&ia, &ib) }
}

fn build(
    name: &str,
    urdf: &Urdf,
    chain: &[usize],
    defaults: UrdfDefaults,
    mut options: RobotOptions,
) -> Result<(Robot, Vec<Members>)> {
    let on_chain: HashSet<&str> = chain.iter().map(|&j| urdf.joints[j].child).collect();
    let mut out_joints = Vec::new();
    let mut bodies: Vec<Body> = Vec::new();
    // Transform from the current moving body's frame to the URDF link being walked.
    let mut pending = Pose::IDENTITY;
    for &ji in chain {
        let j = &urdf.joints[ji];
        if j.kind == "fixed" {
            pending = pending.compose(&j.origin);
            if let Some(body) = bodies.last_mut() {
                body.absorb(urdf, j.child, &pending, &on_chain);
            }
            continue;
        }
        out_joints.push(moving_joint(j, &pending, defaults)?);
        pending = Pose::IDENTITY;
        let mut body =
            Body { name: j.child.to_string(), members: Vec::new(), inertial: None, collision: Vec::new() };
        body.absorb(urdf, j.child, &Pose::IDENTITY, &on_chain);
        bodies.push(body);
    }
    if out_joints.is_empty() {
        return Err(Error::model(
            "urdf.chain",
            format!("{} joints", chain.len()),
            "the chain has no movable joint",
        ));
    }
    options.tool = pending.compose(&options.tool);
    let members = bodies.iter().map(|b| b.members.clone()).collect();
    let out_links = bodies.into_iter().map(|b| moving_link(b, &options)).collect::<Result<Vec<_>>>()?;
    Ok((Robot::new(name, out_joints, out_links, options)?, members))
}

/// The engine's joint for a movable URDF joint of the chain, `pending` after the last body.
fn moving_joint(j: &UrdfJoint, pending: &Pose, defaults: UrdfDefaults) -> Result<Joint> {
    let field = |f: &str| format!("urdf.joint[{}].{f}", j.name);
    let kind = match j.kind {
        "revolute" | "continuous" => JointKind::Revolute,
        "prismatic" => JointKind::Prismatic,
        other => {
            return Err(Error::model(
                field("type"),
                other,
                "only revolute, continuous, prismatic and fixed joints are supported",
            ));
        }
    };
    let n = crate::math::norm(j.axis);
    if !(n.is_finite() && n > 1e-12) {
        return Err(Error::model(field("axis"), format!("{:?}", j.axis), "must be non-zero"));
    }
    let (lower, upper, velocity) = match (j.kind, j.limit) {
        ("continuous", limit) => (f64::NEG_INFINITY, f64::INFINITY, limit.map_or(0.0, |l| l.2)),
        (_, Some((lower, upper, velocity))) => (lower, upper, velocity),
        (kind, None) => {
            return Err(Error::model(
                field("limit"),
                "missing",
                format!("a {kind} joint needs <limit> (URDF spec); an unlimited revolute joint is type=\"continuous\""),
            ));
        }
    };
    let velocity = if velocity > 0.0 { velocity } else { defaults.max_velocity };
    Ok(Joint {
        name: j.name.to_string(),
        kind,
        pre: pending.compose(&j.origin),
        axis: scale(1.0 / n, j.axis),
        post: Pose::IDENTITY,
        offset: 0.0,
        limits: JointLimits {
            lower,
            upper,
            max_velocity: velocity,
            max_acceleration: defaults.max_acceleration,
            max_jerk: defaults.max_jerk,
        },
    })
}

/// The engine's link for a merged body; a body without `<inertial>` only when massless links
/// are allowed.
fn moving_link(b: Body, options: &RobotOptions) -> Result<Link> {
    let inertial = match b.inertial {
        Some(i) => i,
        None if options.allow_massless => Inertial { mass: 0.0, com: [0.0; 3], inertia: ZERO3 },
        None => {
            return Err(Error::model(
                format!("urdf.link[{}].inertial", b.name),
                "missing",
                "a moving link needs <inertial> (or allow massless links explicitly)",
            ));
        }
    };
    Ok(Link {
        name: b.name,
        mass: inertial.mass,
        com: inertial.com,
        inertia: inertial.inertia,
        collision: b.collision,
    })
}
