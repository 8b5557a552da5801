//! What the robot must keep away from: obstacles and people, in the world (= robot base)
//! frame, which links may touch which obstacle (a MoveIt allowed collision matrix's link-object
//! entries), and which parts of a person are not obstacles in the current task segment.

use super::tree_layout::TreeLayout;
use crate::error::{Error, Result};
use crate::geometry::build::shape::Shape;
use crate::geometry::build::sphere_tree::SphereTree;
use crate::geometry::build::tree_settings::TreeSettings;
use crate::limits;
use crate::math::Vec3;
use crate::robot::model::{LinkPart, Robot};

/// Bits per word of a `LinkMask`.
const WORD_BITS: usize = u64::BITS as usize;

/// A set of robot links (0-based as in `Robot::links`), one bit each: the links an obstacle
/// lets touch it. Empty for most obstacles, which then cost the queries nothing.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct LinkMask {
    words: Vec<u64>,
}

impl LinkMask {
    /// True when no link is in the set.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.words.is_empty()
    }

    /// True when link `link` is in the set.
    #[inline]
    pub fn contains(&self, link: usize) -> bool {
        contains(&self.words, link)
    }

    /// Adds link `link`.
    pub fn insert(&mut self, link: usize) {
        let word = link / WORD_BITS;
        if self.words.len() <= word {
            self.words.resize(word + 1, 0);
        }
        self.words[word] |= 1 << (link % WORD_BITS);
    }

    /// The links in the set, in increasing order.
    pub fn links(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.words.len() * WORD_BITS).filter(|&l| self.contains(l))
    }

    /// The set's words, bit `l % 64` of word `l / 64` for link `l` (for the root stage, which
    /// keeps them flat).
    #[inline]
    pub(crate) fn words(&self) -> &[u64] {
        &self.words
    }
}

/// Appends to `out` the words of the mask of `links` (as `LinkMask` lays them out), without
/// building one: for the root stage, which keeps masks flat in one buffer.
pub(crate) fn append_mask(links: impl Iterator<Item = usize> + Clone, out: &mut Vec<u64>) {
    let start = out.len();
    let width = links.clone().map(|l| l / WORD_BITS + 1).max().unwrap_or(0);
    out.resize(start + width, 0);
    for l in links {
        out[start + l / WORD_BITS] |= 1 << (l % WORD_BITS);
    }
}

/// True when bit `link` of the mask `words` is set.
#[inline]
pub(crate) fn contains(words: &[u64], link: usize) -> bool {
    words.get(link / WORD_BITS).is_some_and(|w| w >> (link % WORD_BITS) & 1 == 1)
}

/// A static obstacle (a table, a wall, a box) as a sphere hierarchy in the world frame, whose
/// primitives are measured exactly (`layout::solid`): the hierarchy only bounds them.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Name, unique in its environment (used as the label of distances).
    pub name: String,
    /// Hierarchy in the world frame.
    pub tree: SphereTree,
    /// The layout of `tree` for queries, built with it (replace an obstacle whole).
    pub(crate) layout: TreeLayout,
    /// The robot links allowed to touch it (a gripper and the object it grasps, a base link
    /// and the table it stands on): the robot-environment queries never measure them against
    /// it, as MoveIt's allowed collision matrix says. Empty by default.
    pub allowed_links: LinkMask,
    /// The links allowed to touch it in part (a hand merged into the last link, allowed where
    /// the link itself is not): each link once, in increasing order, none in `allowed_links`.
    pub allowed_parts: Vec<AllowedPart>,
    /// The link names that allowed something, as given to `Environment::allow_contacts`.
    allowed_names: Vec<String>,
}

/// Some of a link's collision primitives allowed to touch an obstacle (`LinkPart::Primitives`):
/// the leaves of those primitives' runs in the link's hierarchy (`SphereTree::primitives`) are
/// never measured against it; a hierarchy with no primitives (explicit balls) is measured whole,
/// as no part of it is told apart.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AllowedPart {
    /// The link, as in `Robot::links`.
    pub link: usize,
    /// Indices of the allowed primitives of its hierarchy, increasing.
    pub primitives: Vec<usize>,
}

impl Obstacle {
    /// An obstacle covering the primitives `shapes` (world frame).
    pub fn from_shapes(
        name: impl Into<String>,
        shapes: &[Shape],
        settings: &TreeSettings,
    ) -> Result<Obstacle> {
        let name = name.into();
        let tree = SphereTree::from_shapes(shapes, settings).map_err(|e| prefix(e, &name))?;
        Ok(Obstacle::from_tree(name, tree))
    }

    /// An obstacle whose hierarchy (world frame) is `tree`.
    pub fn from_tree(name: impl Into<String>, tree: SphereTree) -> Obstacle {
        Obstacle {
            name: name.into(),
            layout: TreeLayout::exact(&tree),
            tree,
            allowed_links: LinkMask::default(),
            allowed_parts: Vec::new(),
            allowed_names: Vec::new(),
        }
    }

    /// True when link `link` is measured against this obstacle, at least in part (not allowed
    /// to touch it whole).
    #[inline]
    pub fn measured_with(&self, link: usize) -> bool {
        self.allowed_links.is_empty() || !self.allowed_links.contains(link)
    }

    /// True when some link may touch this obstacle, whole or in part.
    #[inline]
    pub fn allows_any(&self) -> bool {
        !(self.allowed_links.is_empty() && self.allowed_parts.is_empty())
    }

    /// The primitives of link `link`'s hierarchy allowed to touch this obstacle, when some but
    /// not all of them are (`allowed_parts`).
    #[inline]
    pub fn allowed_part(&self, link: usize) -> Option<&[usize]> {
        if self.allowed_parts.is_empty() {
            return None;
        }
        self.allowed_parts.iter().find(|p| p.link == link).map(|p| p.primitives.as_slice())
    }

    /// True when the leaves of primitive `primitive` of link `link`'s hierarchy (None: a leaf
    /// of no known primitive, such as an explicit ball) are measured against this obstacle.
    #[inline]
    pub fn measures(&self, link: usize, primitive: Option<usize>) -> bool {
        if !self.measured_with(link) {
            return false;
        }
        match (self.allowed_part(link), primitive) {
            (Some(part), Some(k)) => part.binary_search(&k).is_err(),
            _ => true,
        }
    }

    /// Lets `part` of the robot touch this obstacle; `count` is the number of collision
    /// primitives of its link. Returns false when it allows nothing.
    fn allow(&mut self, part: LinkPart, count: usize) -> bool {
        match part {
            LinkPart::Nothing => return false,
            LinkPart::Whole(l) => self.allow_whole(l),
            LinkPart::Primitives { link, primitives } => {
                if !self.measured_with(link) {
                    return true;
                }
                let k = match self.allowed_parts.binary_search_by(|p| p.link.cmp(&link)) {
                    Ok(k) => k,
                    Err(k) => {
                        self.allowed_parts.insert(k, AllowedPart { link, primitives: Vec::new() });
                        k
                    }
                };
                let set = &mut self.allowed_parts[k].primitives;
                set.extend(primitives);
                set.sort_unstable();
                set.dedup();
                if set.len() >= count {
                    self.allow_whole(link);
                }
            }
        }
        true
    }

    /// Lets link `link` touch this obstacle whole.
    fn allow_whole(&mut self, link: usize) {
        self.allowed_links.insert(link);
        self.allowed_parts.retain(|p| p.link != link);
    }
}

/// One body region of a person (head, torso, right forearm, ...) as a sphere hierarchy.
#[derive(Debug, Clone, PartialEq)]
pub struct HumanRegion {
    /// Region name, unique within its person (e.g. `right_hand`).
    pub name: String,
    /// Hierarchy in the world frame.
    pub tree: SphereTree,
    /// The layout of `tree` for queries, built with it (replace a region whole).
    pub(crate) layout: TreeLayout,
}

impl HumanRegion {
    /// A region covering the primitives `shapes` (world frame).
    pub fn from_shapes(
        name: impl Into<String>,
        shapes: &[Shape],
        settings: &TreeSettings,
    ) -> Result<HumanRegion> {
        let name = name.into();
        let tree = SphereTree::from_shapes(shapes, settings).map_err(|e| prefix(e, &name))?;
        Ok(HumanRegion::from_tree(name, tree))
    }

    /// A region whose hierarchy (world frame) is `tree`.
    pub fn from_tree(name: impl Into<String>, tree: SphereTree) -> HumanRegion {
        HumanRegion { name: name.into(), layout: TreeLayout::of(&tree), tree }
    }
}

/// A person: labelled body regions, the centre of mass (for the danger criterion, eq. 3 and 6)
/// and named points usable as goals (e.g. `right_hand`).
#[derive(Debug, Clone, PartialEq)]
pub struct Human {
    /// Name, unique in its environment.
    pub name: String,
    /// Body regions.
    pub regions: Vec<HumanRegion>,
    /// Centre of mass of the whole body, world frame [m].
    pub com: Vec3,
    /// Named points (joint centres, hand centres), world frame [m].
    pub points: Vec<(String, Vec3)>,
}

impl Human {
    /// Index of the region called `name`.
    pub fn region_index(&self, name: &str) -> Option<usize> {
        self.regions.iter().position(|r| r.name == name)
    }

    /// The named point `name` [m].
    pub fn point(&self, name: &str) -> Option<Vec3> {
        self.points.iter().find(|(n, _)| n == name).map(|(_, p)| *p)
    }
}

/// Which object a distance refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjectRef {
    /// Nothing was measured (an empty environment, or a robot without geometry).
    None,
    /// `Environment::obstacles[i]`.
    Obstacle(usize),
    /// Region `region` of `Environment::humans[human]`.
    Human {
        /// Index into `Environment::humans`.
        human: usize,
        /// Index into that person's `regions`.
        region: usize,
    },
    /// Another link of the robot (self-distance), 0-based as in `Robot::links`.
    Link(usize),
}

/// Everything a robot must keep away from, in the world (= robot base) frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Environment {
    /// Static obstacles.
    pub obstacles: Vec<Obstacle>,
    /// People.
    pub humans: Vec<Human>,
}

impl Environment {
    /// An environment, checked for unique names.
    pub fn new(obstacles: Vec<Obstacle>, humans: Vec<Human>) -> Result<Environment> {
        let env = Environment { obstacles, humans };
        env.validate()?;
        Ok(env)
    }

    /// Checks that obstacle and person names are unique, region names within each person, and
    /// that every person's centre of mass and named points are within `MAX_COORDINATE`.
    pub fn validate(&self) -> Result<()> {
        unique(self.obstacles.iter().map(|o| o.name.as_str()), "obstacles")?;
        unique(self.humans.iter().map(|h| h.name.as_str()), "humans")?;
        for h in &self.humans {
            unique(h.regions.iter().map(|r| r.name.as_str()), &format!("humans.{}.regions", h.name))?;
            limits::coordinates(&format!("humans.{}.com", h.name), &h.com)?;
            for (name, p) in &h.points {
                limits::coordinates(&format!("humans.{}.points.{name}", h.name), p)?;
            }
        }
        Ok(())
    }

    /// Lets each (obstacle, link) of `contacts`, by name, touch: what the name stands for
    /// (`Robot::part_named`) is added to the obstacle's `allowed_links` or `allowed_parts`. A
    /// link name is one of `robot`'s links or, for a robot from a URDF, any `<link>` of it: one
    /// merged into a moving link stands for the collision primitives it gave to that link (the
    /// whole link when the link has none of its own to tell apart), one that does not move
    /// (the base and what is fixed to it) or is off the chain allows nothing, as no query
    /// measures it. An obstacle that is not in this environment, or a link the robot does not
    /// know, is an error under `field[i]` naming the pair.
    pub fn allow_contacts(
        &mut self,
        robot: &Robot,
        contacts: &[(String, String)],
        field: &str,
    ) -> Result<()> {
        self.allow(robot, contacts, field, false)
    }

    /// `allow_contacts` for robot geometry that cannot tell a moving link's URDF parts apart
    /// (explicit balls replacing the URDF's primitives): a name that stands for part of a
    /// moving link allows that link whole, so an allowed contact never reads as a collision.
    pub fn allow_contacts_whole_links(
        &mut self,
        robot: &Robot,
        contacts: &[(String, String)],
        field: &str,
    ) -> Result<()> {
        self.allow(robot, contacts, field, true)
    }

    fn allow(
        &mut self,
        robot: &Robot,
        contacts: &[(String, String)],
        field: &str,
        whole: bool,
    ) -> Result<()> {
        for (i, (object, link)) in contacts.iter().enumerate() {
            let pair = format!("({object}, {link})");
            let Some(o) = self.obstacles.iter().position(|o| &o.name == object) else {
                let known: Vec<&str> = self.obstacles.iter().map(|o| o.name.as_str()).collect();
                return Err(Error::scene(
                    format!("{field}[{i}]"),
                    pair,
                    format!("no obstacle '{object}'; known: {known:?}"),
                ));
            };
            let Some(part) = robot.part_named(link) else {
                return Err(Error::scene(
                    format!("{field}[{i}]"),
                    pair,
                    format!("no link '{link}' in robot '{}'; known: {:?}", robot.name, robot.link_names()),
                ));
            };
            let part = match part {
                LinkPart::Primitives { link, .. } if whole => LinkPart::Whole(link),
                part => part,
            };
            let count = match part {
                LinkPart::Primitives { link, .. } => robot.links[link].collision.len(),
                _ => 0,
            };
            let obstacle = &mut self.obstacles[o];
            if obstacle.allow(part, count) && !obstacle.allowed_names.contains(link) {
                obstacle.allowed_names.push(link.clone());
            }
        }
        Ok(())
    }

    /// The (obstacle, link) names allowed to touch, obstacle by obstacle, each link name that
    /// allowed something once, in the order `allow_contacts` was given them.
    pub fn allowed_contacts(&self) -> Vec<(String, String)> {
        let named =
            |o: &Obstacle| o.allowed_names.iter().map(|l| (o.name.clone(), l.clone())).collect::<Vec<_>>();
        self.obstacles.iter().flat_map(named).collect()
    }

    /// The hierarchy of `object`, if it names one of this environment.
    pub fn tree(&self, object: ObjectRef) -> Option<&SphereTree> {
        match object {
            ObjectRef::Obstacle(i) => self.obstacles.get(i).map(|o| &o.tree),
            ObjectRef::Human { human, region } => {
                self.humans.get(human).and_then(|h| h.regions.get(region)).map(|r| &r.tree)
            }
            ObjectRef::None | ObjectRef::Link(_) => None,
        }
    }

    /// The hierarchy of `object` and its layout, if it names one of this environment.
    #[inline]
    pub(crate) fn laid_out(&self, object: ObjectRef) -> Option<(&SphereTree, &TreeLayout)> {
        match object {
            ObjectRef::Obstacle(i) => self.obstacles.get(i).map(|o| (&o.tree, &o.layout)),
            ObjectRef::Human { human, region } => {
                self.humans.get(human).and_then(|h| h.regions.get(region)).map(|r| (&r.tree, &r.layout))
            }
            ObjectRef::None | ObjectRef::Link(_) => None,
        }
    }

    /// A readable label: the obstacle name, or `person/region`.
    pub fn label(&self, object: ObjectRef) -> String {
        match object {
            ObjectRef::Obstacle(i) => self.obstacles.get(i).map(|o| o.name.clone()).unwrap_or_default(),
            ObjectRef::Human { human, region } => self
                .humans
                .get(human)
                .and_then(|h| h.regions.get(region).map(|r| format!("{}/{}", h.name, r.name)))
                .unwrap_or_default(),
            ObjectRef::Link(i) => format!("link[{i}]"),
            ObjectRef::None => String::new(),
        }
    }
}

/// The body regions that are *not* obstacles in the current task segment (Sec. 2.1.3): none in
/// a non-interactive segment; the target region (e.g. the right hand) in an interactive one.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Excluded {
    regions: Vec<(usize, String)>,
}

impl Excluded {
    /// Every part of every person is an obstacle (a non-interactive segment).
    pub fn none() -> Excluded {
        Excluded::default()
    }

    /// Region `name` of `Environment::humans[human]` is left out (an interactive segment).
    pub fn region(human: usize, name: impl Into<String>) -> Excluded {
        Excluded { regions: vec![(human, name.into())] }
    }

    /// Several regions left out, as (human index, region name).
    pub fn from_list(regions: Vec<(usize, String)>) -> Excluded {
        Excluded { regions }
    }

    /// True when nothing is left out.
    pub fn is_empty(&self) -> bool {
        self.regions.is_empty()
    }

    /// The excluded (human index, region name) pairs.
    pub fn regions(&self) -> &[(usize, String)] {
        &self.regions
    }

    /// True when region `name` of person `human` is left out.
    #[inline]
    pub fn contains(&self, human: usize, name: &str) -> bool {
        self.regions.iter().any(|(h, n)| *h == human && n == name)
    }

    /// Checks that every excluded region exists in `env`.
    pub fn validate(&self, env: &Environment) -> Result<()> {
        for (i, (h, name)) in self.regions.iter().enumerate() {
            let person = env.humans.get(*h).ok_or_else(|| {
                Error::scene(format!("excluded[{i}].human"), h, format!("only {} people", env.humans.len()))
            })?;
            if person.region_index(name).is_none() {
                let known: Vec<&str> = person.regions.iter().map(|r| r.name.as_str()).collect();
                return Err(Error::scene(
                    format!("excluded[{i}].region"),
                    name,
                    format!("no such region of '{}'; known: {known:?}", person.name),
                ));
            }
        }
        Ok(())
    }
}

fn unique<'a>(names: impl Iterator<Item = &'a str>, field: &str) -> Result<()> {
    let mut seen = std::collections::HashSet::new();
    for n in names {
        if !seen.insert(n) {
            return Err(Error::scene(field, n, "names must be unique"));
        }
    }
    Ok(())
}

fn prefix(e: Error, name: &str) -> Error {
    match e {
        Error::Scene { field, value, reason } => {
            Error::Scene { field: format!("{name}.{field}"), value, reason }
        }
        Error::Input { field, value, reason } => {
            Error::Input { field, value, reason: format!("{name}: {reason}") }
        }
        other => other,
    }
}
