//! The layout of one hierarchy for queries: its leaves depth first (`LeafBlocks`), where
//! every primitive's leaves are a grid, the grids (`LeafLattice`), and for an obstacle its
//! primitives measured exactly (`Solid`). Built once, beside the tree, by whatever owns the
//! tree (an obstacle, a body region, a robot link).

use super::leaf_block::LeafBlocks;
use super::leaf_lattice::LeafLattice;
use super::solid::Solid;
use crate::geometry::build::sphere_tree::SphereTree;
use crate::math::Vec3;

/// A hierarchy's leaves as queries read them.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct TreeLayout {
    /// The leaves depth first, so each node's leaves are one run (for `leaf_block`).
    pub blocks: LeafBlocks,
    /// The leaves as one grid per primitive (`leaf_lattice`), when every primitive's are one;
    /// empty otherwise (explicit spheres, a rotation that is not orthonormal).
    pub lattices: Vec<LeafLattice>,
    /// The primitives, measured exactly in place of the leaves (`TreeLayout::exact`: an
    /// obstacle's); empty when the leaves are measured.
    pub solids: Vec<Solid>,
}

impl TreeLayout {
    /// The layout of `tree`.
    pub fn of(tree: &SphereTree) -> TreeLayout {
        let blocks = LeafBlocks::new(tree.nodes());
        let lattices = detect_lattices(tree, &blocks);
        TreeLayout { blocks, lattices, solids: Vec::new() }
    }

    /// The layout of `tree` whose primitives are measured exactly, its balls bounding them
    /// (an obstacle's; a hierarchy over explicit balls has none, its balls are exact).
    pub fn exact(tree: &SphereTree) -> TreeLayout {
        let solids = Solid::of(tree);
        if solids.is_empty() {
            return TreeLayout::of(tree);
        }
        TreeLayout { blocks: LeafBlocks::new(tree.nodes()), lattices: Vec::new(), solids }
    }
}

/// One lattice per primitive of `tree`, whose leaves are the consecutive runs of its leaves in
/// depth-first order (`SphereTree::primitives`); empty unless every primitive's leaves form a
/// grid.
fn detect_lattices(tree: &SphereTree, b: &LeafBlocks) -> Vec<LeafLattice> {
    let primitives = tree.primitives();
    let mut start = 0;
    let mut lattices = Vec::with_capacity(primitives.len());
    for (shape, count) in primitives {
        let count = *count;
        let leaves: Vec<(Vec3, f64, u32)> =
            (start..start + count).map(|j| (b.center(j), b.radius[j], b.level[j])).collect();
        start += count;
        match LeafLattice::detect(shape, &leaves) {
            Some(l) => lattices.push(l),
            None => return Vec::new(),
        }
    }
    if start != b.x.len() {
        return Vec::new();
    }
    lattices
}
