//! Inputs that hit the crashes filed in issue 16 (the reproducers are in `fuzz/crashes-found/`).
//! All are fixed and the targets run them; `FUZZ_SKIP_KNOWN=1` skips them again, to fuzz an
//! older revision past its known crashes.

use std::collections::HashMap;

use safeplan::geometry::Shape;

/// Issue 16's proposed size limit ("object sizes, e.g. at most 1e3 m") [m].
pub const SIZE_LIMIT: f64 = 1e3;

/// Whether known issues are skipped: only with `FUZZ_SKIP_KNOWN=1` (their fixes are merged).
fn skipping() -> bool {
    static SKIP: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *SKIP.get_or_init(|| std::env::var_os("FUZZ_SKIP_KNOWN").is_some_and(|v| v == "1"))
}

/// Ours: well above any real arm, below the depth at which the URDF merge overflowed the stack.
const MANY_JOINTS: usize = 2000;

/// Issue 16, "a URDF with a cycle of fixed joints segfaults" and "30 000 fixed links hanging
/// off the arm also segfault": a cycle in the joint graph, or thousands of joints.
pub fn urdf_is_known_crash(xml: &str) -> bool {
    if !skipping() {
        return false;
    }
    let Ok(doc) = roxmltree::Document::parse(xml) else { return false };
    let edges: Vec<(&str, &str)> = doc
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("joint"))
        .filter_map(|j| {
            let parent = j.children().find(|n| n.has_tag_name("parent"))?.attribute("link")?;
            let child = j.children().find(|n| n.has_tag_name("child"))?.attribute("link")?;
            Some((parent, child))
        })
        .collect();
    edges.len() > MANY_JOINTS || has_cycle(&edges)
}

/// Whether the directed graph parent -> child has a cycle (iterative colouring DFS).
fn has_cycle(edges: &[(&str, &str)]) -> bool {
    let mut children: HashMap<&str, Vec<&str>> = HashMap::new();
    for (p, c) in edges {
        children.entry(p).or_default().push(c);
    }
    // 1: on the current path, 2: done.
    let mut colour: HashMap<&str, u8> = HashMap::new();
    for &(start, _) in edges {
        if colour.contains_key(start) {
            continue;
        }
        let mut stack = vec![(start, 0usize)];
        colour.insert(start, 1);
        while let Some((node, next)) = stack.pop() {
            let kids = children.get(node).map_or(&[][..], |v| v.as_slice());
            if next == kids.len() {
                colour.insert(node, 2);
                continue;
            }
            stack.push((node, next + 1));
            let kid = kids[next];
            match colour.get(kid) {
                Some(1) => return true,
                Some(_) => {}
                None => {
                    colour.insert(kid, 1);
                    stack.push((kid, 0));
                }
            }
        }
    }
    false
}

/// Issue 16, "a box of size 1e300 is invisible; at 1e20 the distance is 0 but collision is
/// false": a shape with a coordinate or size past `SIZE_LIMIT`. Brute force and the hierarchy
/// then disagree (fuzz/crashes-found/distance_query-*), and a coordinate near f64::MAX gives a
/// root ball of infinite radius (fuzz/crashes-found/sphere_tree-*).
pub fn shape_is_past_limits(shape: &Shape) -> bool {
    if !skipping() {
        return false;
    }
    let within = |v: &f64| v.is_finite() && v.abs() <= SIZE_LIMIT;
    let ok = match shape {
        Shape::Sphere { center, radius } => center.iter().all(within) && within(radius),
        Shape::Capsule { a, b, radius } => a.iter().chain(b).all(within) && within(radius),
        Shape::Cuboid { pose, half_extents } => pose.translation.iter().chain(half_extents).all(within),
        Shape::Cylinder { pose, radius, half_height } => {
            pose.translation.iter().all(within) && within(radius) && within(half_height)
        }
    };
    !ok
}
