//! Sphere-tree building from primitives or explicit balls. A tree that is built must be
//! finite, and its finest balls, like its root ball, must cover every point of the primitives.

use safeplan::geometry::{Shape, SphereTree};
use safeplan::math::{add, distance, norm, scale, Vec3};

use super::input::Input;
use super::known_issues::{self, SIZE_LIMIT};
use super::scene;

/// Ours: the levels a fuzz case may ask for; deeper trees of big boxes are the memory and time
/// blow-up filed in issue 16 ("levels = 8 with eight 1 m boxes takes 4 GB and 10 s"), and
/// slow the fuzzer down.
const MAX_FUZZ_LEVELS: usize = 3;

/// Builds a tree and checks that it is finite and covers its primitives.
pub fn sphere_tree(data: &[u8]) {
    let mut input = Input::new(data);
    if input.one_in(4) {
        let spheres: Vec<(Vec3, f64)> =
            (0..input.below(20)).map(|_| (input.point(-2.0, 2.0), input.number(0.0, 0.5))).collect();
        let moderate = spheres.iter().all(|(c, r)| c.iter().chain([r]).all(|v| v.abs() <= SIZE_LIMIT));
        if let (Ok(tree), true) = (SphereTree::from_spheres(spheres.clone()), moderate) {
            check_finite(&tree);
            let points: Vec<Vec3> = spheres.iter().map(|s| s.0).collect();
            check_covered(&tree, &points);
        }
        return;
    }
    let settings = scene::tree_settings(&mut input, MAX_FUZZ_LEVELS);
    let shapes: Vec<Shape> = (0..1 + input.below(3)).map(|_| scene::shape(&mut input, 2.0, 0.8)).collect();
    let Ok(tree) = SphereTree::from_shapes(&shapes, &settings) else { return };
    // Past the size limit, see `known_issues::shape_is_past_limits`.
    if !shapes.iter().any(known_issues::shape_is_past_limits) {
        check_finite(&tree);
        let points: Vec<Vec3> = shapes.iter().flat_map(|s| surface_points(s, &mut input)).collect();
        check_covered(&tree, &points);
    }
}

fn check_finite(tree: &SphereTree) {
    for n in tree.nodes() {
        assert!(n.center.iter().all(|v| v.is_finite()) && n.radius.is_finite() && n.radius >= 0.0, "{n:?}");
    }
}

/// Points on the surface of `shape`: a box's corners, a capsule's and a ball's extreme points
/// along random directions.
fn surface_points(shape: &Shape, input: &mut Input) -> Vec<Vec3> {
    let mut dirs: Vec<Vec3> = vec![[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..4 {
        let d = input.point(-1.0, 1.0);
        if d.iter().all(|v| v.is_finite()) && norm(d) > 1e-3 {
            dirs.push(scale(1.0 / norm(d), d));
        }
    }
    match shape {
        Shape::Sphere { center, radius } => dirs.iter().map(|d| add(*center, scale(*radius, *d))).collect(),
        Shape::Capsule { a, b, radius } => {
            dirs.iter().flat_map(|d| [add(*a, scale(*radius, *d)), add(*b, scale(*radius, *d))]).collect()
        }
        Shape::Cuboid { pose, half_extents: h } => (0..8)
            .map(|k| {
                let sign = |bit: usize| if k >> bit & 1 == 1 { 1.0 } else { -1.0 };
                pose.transform_point([sign(0) * h[0], sign(1) * h[1], sign(2) * h[2]])
            })
            .collect(),
        // Points of the rims of both ends.
        Shape::Cylinder { pose, radius, half_height } => (0..16)
            .map(|k| {
                let t = k as f64 * std::f64::consts::PI / 4.0;
                let z = if k < 8 { *half_height } else { -half_height };
                pose.transform_point([radius * t.cos(), radius * t.sin(), z])
            })
            .collect(),
    }
}

/// Every point lies in the root ball and in some finest ball (to 1e-9 of the scene's size).
fn check_covered(tree: &SphereTree, points: &[Vec3]) {
    let root = tree.root();
    let slack = 1e-9 * (1.0 + norm(root.center) + root.radius);
    for p in points {
        assert!(distance(*p, root.center) <= root.radius + slack, "{p:?} outside the root {root:?}");
        let nearest = tree.leaves().map(|n| distance(*p, n.center) - n.radius).fold(f64::INFINITY, f64::min);
        assert!(nearest <= slack, "{p:?} is {nearest:e} m outside every finest ball");
    }
}
