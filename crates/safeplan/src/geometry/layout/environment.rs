//! What the robot must keep away from: obstacles and people, in the world (= robot base)
//! frame, and which parts of a person are not obstacles in the current task segment.

use super::tree_layout::TreeLayout;
use crate::error::{Error, Result};
use crate::geometry::build::shape::Shape;
use crate::geometry::build::sphere_tree::SphereTree;
use crate::geometry::build::tree_settings::TreeSettings;
use crate::limits;
use crate::math::Vec3;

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
        Obstacle { name: name.into(), layout: TreeLayout::exact(&tree), tree }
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
