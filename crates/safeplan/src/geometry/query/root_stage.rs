//! The first level of the robot-environment branch and bound: each posed link, bounded by the
//! capsule around its leaves (`LinkCapsule`), against the objects. Objects are gathered in
//! groups (all obstacles; each person's regions) with an axis-aligned box around each group's
//! leaf balls, so a link far from a person is cleared by one box test instead of one per body
//! region; the (link, group) pair with the smallest bound is expanded first, so that the best
//! distance is tight early, and the others are pruned by one comparison each. Within a group,
//! each object is bounded by the box around its leaf centres less its largest leaf radius
//! (tighter than the box around its balls off the faces), tested squared against the best
//! distance found.
//!
//! Lower bounds, by the hierarchies' containment invariant: every leaf ball of a link lies in
//! its capsule, hence within the capsule's radius of the box around its axis; every leaf ball
//! of an object lies in the boxes above. The gap between such boxes, less the radii, is at most
//! the distance of every leaf pair below them.

use crate::geometry::build::sphere_tree::SphereTree;
use crate::geometry::layout::environment::{
    append_mask, contains, AllowedPart, Environment, Excluded, LinkMask, ObjectRef,
};
use crate::geometry::layout::link_capsule::LinkCapsule;
use crate::math::{add, sub, Pose, Vec3};
use std::ops::Range;

/// The level-0 bound of one posed link.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinkRoot {
    /// Link index, as in `RobotGeometry::links`.
    pub link: usize,
    /// The capsule around the link's leaves, world frame.
    pub capsule: LinkCapsule,
    /// Lower and upper corners of the box around the capsule's axis [m] (world frame).
    lo: Vec3,
    hi: Vec3,
}

impl LinkRoot {
    /// The bound of link `link`, whose capsule in its own frame is `capsule`, posed by `pose`.
    #[inline]
    pub fn posed(link: usize, capsule: &LinkCapsule, pose: &Pose) -> LinkRoot {
        let a = pose.transform_point(capsule.a);
        let b = pose.transform_point(add(capsule.a, capsule.axis));
        let (mut lo, mut hi) = (a, b);
        for k in 0..3 {
            if b[k] < a[k] {
                (lo[k], hi[k]) = (b[k], a[k]);
            }
        }
        LinkRoot { link, capsule: LinkCapsule { a, axis: sub(b, a), ..*capsule }, lo, hi }
    }

    /// Surface distance [m] from the capsule to the box [lo, hi], bounded below by the gap
    /// between the box and the capsule's own bounding box.
    #[inline]
    pub(crate) fn box_distance(&self, lo: Vec3, hi: Vec3) -> f64 {
        self.box_gap2(lo, hi).sqrt() - self.capsule.radius
    }

    /// Squared gap [m^2] between the box [lo, hi] and the box around the capsule's axis.
    #[inline]
    fn box_gap2(&self, lo: Vec3, hi: Vec3) -> f64 {
        let mut d2 = 0.0;
        for k in 0..3 {
            let gap = positive_gap(lo[k] - self.hi[k], self.lo[k] - hi[k]);
            d2 += gap * gap;
        }
        d2
    }
}

/// An object that counts as an obstacle, with the boxes around its leaves.
#[derive(Debug, Clone, Copy)]
struct ObjectRoot {
    object: ObjectRef,
    /// Lower and upper corners of the box around the object's leaf balls [m] (world frame).
    lo: Vec3,
    hi: Vec3,
    /// The box around its leaf centres [m] (world frame) and its largest leaf radius [m].
    center_lo: Vec3,
    center_hi: Vec3,
    radius: f64,
}

/// A run of objects in `ObjectRoots::objects` and a box around them.
#[derive(Debug, Clone)]
struct Group {
    objects: Range<usize>,
    /// Lower and upper corners of a box [m] (world frame) such that every leaf ball of the
    /// group is within `radius` [m] of it: the box around the leaf balls (radius 0), or for one
    /// object the box around its leaf centres and its largest leaf radius.
    lo: Vec3,
    hi: Vec3,
    radius: f64,
    /// The links allowed to touch the group's one obstacle: a run of
    /// `ObjectRoots::allowed_words` (a `LinkMask`'s words); empty for most groups.
    allowed: Range<usize>,
}

/// A link root against a group box, with their surface distance [m] (a lower bound).
#[derive(Debug, Clone, Copy, Default)]
struct GroupPair {
    lower_bound: f64,
    link: u32,
    group: u32,
}

/// A link root against an object root, with their surface distance [m] (a lower bound).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RootPair {
    /// Surface distance [m] between the link's capsule and the box around the object's
    /// leaves (the gap between the box and the capsule's own box, less its radius).
    pub lower_bound: f64,
    /// Link index, as in `RobotGeometry::links`.
    pub link: usize,
    /// Where the link's bound is in `RootStage::links`.
    pub slot: usize,
    /// The object.
    pub object: ObjectRef,
}

/// The objects of an environment that count as obstacles (all obstacles, and every region of
/// every person that the exclusions do not leave out), in groups, with a box around each
/// object's leaf balls and around each group: all the root stage needs of the environment. Gathered once per batch
/// of configurations (`distance_batch`), or once per query (`robot_distance`).
#[derive(Debug, Clone, Default)]
pub(crate) struct ObjectRoots {
    /// The objects, group by group.
    objects: Vec<ObjectRoot>,
    groups: Vec<Group>,
    /// How many groups come first that no link may touch; the others (each an obstacle
    /// with `allowed_links` or `allowed_parts`) follow.
    plain: usize,
    /// The `LinkMask` words of the groups that have one, group after group.
    allowed_words: Vec<u64>,
    /// Per group after `plain`, the links allowed to touch its obstacle in part
    /// (`Obstacle::allowed_parts`), a run of `allowed_words`: their pairs are deferred.
    partial: Vec<Range<usize>>,
}

impl ObjectRoots {
    /// The objects of `env` less `excluded`, in groups.
    pub fn gathered(env: &Environment, excluded: &Excluded) -> ObjectRoots {
        let mut objects = ObjectRoots::default();
        objects.collect(env, excluded);
        objects
    }

    /// The objects of `env` less `excluded`, in groups (reuses the buffers).
    pub fn collect(&mut self, env: &Environment, excluded: &Excluded) {
        self.objects.clear();
        self.groups.clear();
        self.allowed_words.clear();
        self.partial.clear();
        let start = self.objects.len();
        let mut any_allowed = false;
        for (i, o) in env.obstacles.iter().enumerate() {
            if o.allows_any() {
                any_allowed = true;
            } else {
                self.push_object(ObjectRef::Obstacle(i), &o.tree);
            }
        }
        self.close_group(start);
        for (h, person) in env.humans.iter().enumerate() {
            let start = self.objects.len();
            for (r, region) in person.regions.iter().enumerate() {
                if excluded.is_empty() || !excluded.contains(h, &region.name) {
                    self.push_object(ObjectRef::Human { human: h, region: r }, &region.tree);
                }
            }
            self.close_group(start);
        }
        self.plain = self.groups.len();
        if !any_allowed {
            return;
        }
        for (i, o) in env.obstacles.iter().enumerate() {
            if o.allows_any() {
                self.push_alone(ObjectRef::Obstacle(i), &o.tree, &o.allowed_links, &o.allowed_parts);
            }
        }
    }

    #[inline]
    fn push_object(&mut self, object: ObjectRef, tree: &SphereTree) {
        let (lo, hi) = tree.leaf_box();
        let (center_lo, center_hi, radius) = tree.center_box();
        self.objects.push(ObjectRoot { object, lo, hi, center_lo, center_hi, radius });
    }

    /// One object as a group of its own, whose links `allowed` are never paired with it and
    /// whose links in `parts` are measured against it in part.
    fn push_alone(
        &mut self,
        object: ObjectRef,
        tree: &SphereTree,
        allowed: &LinkMask,
        parts: &[AllowedPart],
    ) {
        let start = self.objects.len();
        self.push_object(object, tree);
        self.close_group(start);
        let words = self.allowed_words.len();
        self.allowed_words.extend_from_slice(allowed.words());
        let middle = self.allowed_words.len();
        append_mask(parts.iter().map(|p| p.link), &mut self.allowed_words);
        if let Some(group) = self.groups.last_mut() {
            group.allowed = words..middle;
        }
        self.partial.push(middle..self.allowed_words.len());
    }

    /// Ends the group of the objects from `start` on: the box around their leaf balls; for a
    /// group of one object, the tighter box around its leaf centres and its largest radius.
    fn close_group(&mut self, start: usize) {
        let end = self.objects.len();
        if start == end {
            return;
        }
        if end == start + 1 {
            let o = self.objects[start];
            let (lo, hi, radius) = (o.center_lo, o.center_hi, o.radius);
            self.groups.push(Group { objects: start..end, lo, hi, radius, allowed: 0..0 });
            return;
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for o in &self.objects[start..end] {
            for k in 0..3 {
                lo[k] = lo[k].min(o.lo[k]);
                hi[k] = hi[k].max(o.hi[k]);
            }
        }
        self.groups.push(Group { objects: start..end, lo, hi, radius: 0.0, allowed: 0..0 });
    }
}

/// The level-0 bounds of one query and the order in which their pairs are examined. Reused
/// across queries (in `DistanceScratch`), so it allocates only while warming up.
#[derive(Debug, Clone, Default)]
pub(crate) struct RootStage {
    /// Posed bounds of the links with geometry.
    pub links: Vec<LinkRoot>,
    /// Every (link, group) pair; those `next` took out have an infinite bound.
    group_pairs: Vec<GroupPair>,
    /// The pair `next` took out last.
    current: GroupPair,
    /// The nearest pair (found by `order`), whether `next` took it out yet, and where `next`
    /// goes on from.
    nearest: usize,
    started: bool,
    cursor: usize,
    /// The object pairs of the group pair being examined.
    candidates: Vec<RootPair>,
    /// The pairs of links with the obstacles that let them touch in part, measured after
    /// the others (`next_deferred`).
    deferred: Vec<RootPair>,
}

impl RootStage {
    /// Forgets the previous query (keeps the buffers).
    pub fn clear(&mut self) {
        self.links.clear();
        self.candidates.clear();
        self.deferred.clear();
    }

    /// Computes every (link, group) bound against the groups of `objects`. Call after the
    /// links are collected; `next` then hands them out.
    #[inline]
    pub fn order(&mut self, objects: &ObjectRoots) {
        let groups = objects.groups.len();
        self.group_pairs.resize(self.links.len() * groups, GroupPair::default());
        self.cursor = 0;
        self.started = false;
        if groups == 0 {
            return;
        }
        let (mut nearest, mut nearest_bound) = (0, f64::INFINITY);
        let mut keep = |pair: &mut GroupPair, lower_bound: f64, l: usize, g: usize| {
            *pair = GroupPair { lower_bound, link: l as u32, group: g as u32 };
            if lower_bound < nearest_bound {
                (nearest, nearest_bound) = (l * groups + g, lower_bound);
            }
        };
        let (plain, masked) = objects.groups.split_at(objects.plain);
        let links = self.links.iter().enumerate();
        for ((l, link), pairs) in links.clone().zip(self.group_pairs.chunks_exact_mut(groups)) {
            // `zip` stops at the plain groups, the first of each chunk.
            for ((g, group), pair) in plain.iter().enumerate().zip(pairs) {
                keep(pair, link.box_distance(group.lo, group.hi) - group.radius, l, g);
            }
        }
        if !masked.is_empty() {
            // A link the obstacle lets touch it is never paired with it; one it lets touch in
            // part is deferred (`next_deferred`).
            for ((l, link), pairs) in links.zip(self.group_pairs.chunks_exact_mut(groups)) {
                for ((g, group), pair) in masked.iter().enumerate().zip(&mut pairs[plain.len()..]) {
                    let words = &objects.allowed_words;
                    let allowed = contains(&words[group.allowed.clone()], link.link);
                    let partial = contains(&words[objects.partial[g].clone()], link.link);
                    let bound = link.box_distance(group.lo, group.hi) - group.radius;
                    if partial && !allowed {
                        let object = objects.objects[group.objects.start].object;
                        self.deferred.push(RootPair { lower_bound: bound, link: link.link, slot: l, object });
                    }
                    keep(pair, if allowed || partial { f64::INFINITY } else { bound }, l, plain.len() + g);
                }
            }
        }
        self.nearest = nearest;
    }

    /// Takes out the next (link, group) pair whose bound is below `best` [m], for `expand`;
    /// false when there is none. The nearest pair comes first, so that `best` is tight early;
    /// the others follow in order, each pruned by one comparison (cheaper than sorting them:
    /// most queries examine two or three pairs of a dozen).
    pub fn next(&mut self, best: f64) -> bool {
        if !self.started {
            self.started = true;
            let Some(pair) = self.group_pairs.get_mut(self.nearest).filter(|p| p.lower_bound < best) else {
                self.cursor = self.group_pairs.len();
                return false;
            };
            self.current = *pair;
            pair.lower_bound = f64::INFINITY;
            return true;
        }
        while let Some(&pair) = self.group_pairs.get(self.cursor) {
            self.cursor += 1;
            if pair.lower_bound < best {
                self.current = pair;
                return true;
            }
        }
        false
    }

    /// Gathers the object pairs of the (link, group) pair that `next` took out whose bound is
    /// below `best` [m], for `next_candidate`. `objects` are those `order` saw.
    #[inline]
    pub fn expand(&mut self, objects: &ObjectRoots, best: f64) {
        self.candidates.clear();
        let pair = self.current;
        let slot = pair.link as usize;
        let link = self.links[slot];
        let Some(group) = objects.groups.get(pair.group as usize) else { return };
        let capsule = link.capsule;
        if group.objects.len() == 1 {
            // The group's bound is its object's.
            let object = objects.objects[group.objects.start].object;
            self.candidates.push(RootPair { lower_bound: pair.lower_bound, link: link.link, slot, object });
            return;
        }
        for o in &objects.objects[group.objects.clone()] {
            // gap - r1 - r2 < best  <=>  gap^2 < (best + r1 + r2)^2, for reach > 0.
            let reach = best + capsule.radius + o.radius;
            let d2 = link.box_gap2(o.center_lo, o.center_hi);
            if reach > 0.0 && d2 < reach * reach {
                let lower_bound = d2.sqrt() - capsule.radius - o.radius;
                self.candidates.push(RootPair { lower_bound, link: link.link, slot, object: o.object });
            }
        }
    }

    /// True when `order` deferred some pair: a link against an obstacle that lets it touch
    /// in part.
    #[inline]
    pub fn any_deferred(&self) -> bool {
        !self.deferred.is_empty()
    }

    /// Takes out the nearest deferred pair whose bound is below `best` [m]; None when there
    /// is none.
    pub fn next_deferred(&mut self, best: f64) -> Option<RootPair> {
        nearest_below(&mut self.deferred, best)
    }

    /// Takes out the nearest object pair that the last `expand` gathered whose bound is below
    /// `best` [m]; None when there is none. A selection rather than a sort: most expansions
    /// examine one or two of their pairs.
    #[inline]
    pub fn next_candidate(&mut self, best: f64) -> Option<RootPair> {
        nearest_below(&mut self.candidates, best)
    }
}

/// Takes out the pair of `pairs` with the smallest bound below `best` [m] (its bound set to
/// infinity); None when there is none.
#[inline]
fn nearest_below(pairs: &mut [RootPair], best: f64) -> Option<RootPair> {
    let (mut nearest, mut bound) = (None, best);
    for (i, p) in pairs.iter().enumerate() {
        if p.lower_bound < bound {
            (nearest, bound) = (Some(i), p.lower_bound);
        }
    }
    let pair = pairs.get_mut(nearest?)?;
    let taken = *pair;
    pair.lower_bound = f64::INFINITY;
    Some(taken)
}

/// The gap along one axis between two intervals, from its two signed candidates [m]; 0 when
/// they overlap. Plain comparisons (not f64::max): the inputs are finite.
#[inline]
fn positive_gap(below: f64, above: f64) -> f64 {
    larger(larger(below, above), 0.0)
}

#[inline]
fn larger(x: f64, y: f64) -> f64 {
    if x > y {
        x
    } else {
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_capsule_box_distance_is_the_gap_to_the_nearest_face_less_the_radius() {
        let (lo, hi) = ([0.0; 3], [1.0; 3]);
        let link = |a: Vec3, b: Vec3, radius: f64| {
            LinkRoot::posed(0, &LinkCapsule::from_ends(a, b, radius), &Pose::IDENTITY)
        };
        assert!((link([3.0, 0.5, 0.5], [4.0, 0.5, 0.5], 0.5).box_distance(lo, hi) - 1.5).abs() < 1e-15);
        assert!(
            (link([2.0, 2.0, 0.5], [2.0, 2.0, 0.5], 0.0).box_distance(lo, hi) - 2f64.sqrt()).abs() < 1e-15
        );
        assert_eq!(link([0.5; 3], [3.0; 3], 0.25).box_distance(lo, hi), -0.25);
    }
}
