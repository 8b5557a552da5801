//! The kinematic tree of a URDF: each link's parent joint and child joints, checked to be a
//! tree (one parent per link, no cycle) before anything walks it. Every walk is a loop, not a
//! recursion, so a long or hostile URDF cannot overflow the stack.

use std::collections::{HashMap, HashSet};

use crate::error::{Error, Result};

/// One joint as the tree sees it.
pub(super) struct Edge<'a> {
    /// Joint name.
    pub name: &'a str,
    /// Parent link name.
    pub parent: &'a str,
    /// Child link name.
    pub child: &'a str,
}

/// Parent and child joints of every link, by joint index.
pub(super) struct Tree<'a> {
    edges: Vec<Edge<'a>>,
    by_child: HashMap<&'a str, usize>,
    children: HashMap<&'a str, Vec<usize>>,
}

impl<'a> Tree<'a> {
    /// The tree of `edges` (in document order); refuses a link with two parents and cycles.
    pub fn new(edges: Vec<Edge<'a>>) -> Result<Tree<'a>> {
        let mut by_child = HashMap::with_capacity(edges.len());
        let mut children: HashMap<&str, Vec<usize>> = HashMap::new();
        for (i, e) in edges.iter().enumerate() {
            if let Some(first) = by_child.insert(e.child, i) {
                return Err(Error::model(
                    format!("urdf.link[{}]", e.child),
                    format!("child of joints '{}' and '{}'", edges[first].name, e.name),
                    "a URDF link has one parent joint",
                ));
            }
            children.entry(e.parent).or_default().push(i);
        }
        let tree = Tree { edges, by_child, children };
        tree.refuse_cycles()?;
        Ok(tree)
    }

    /// Index of the joint whose child is `link`.
    pub fn parent_joint(&self, link: &str) -> Option<usize> {
        self.by_child.get(link).copied()
    }

    /// Indices of the joints whose parent is `link`, in document order.
    pub fn child_joints(&self, link: &str) -> &[usize] {
        self.children.get(link).map_or(&[], Vec::as_slice)
    }

    /// Follows parent joints up from every link; with one parent per link, a walk that comes
    /// back to a link of its own path has found a cycle.
    fn refuse_cycles(&self) -> Result<()> {
        let mut done: HashSet<&str> = HashSet::with_capacity(self.edges.len());
        for start in self.edges.iter().map(|e| e.child) {
            let mut path: Vec<&str> = Vec::new();
            let mut on_path: HashSet<&str> = HashSet::new();
            let mut at = Some(start);
            while let Some(link) = at.filter(|l| !done.contains(l)) {
                if !on_path.insert(link) {
                    return Err(self.cycle_error(&path, link));
                }
                path.push(link);
                at = self.parent_joint(link).map(|j| self.edges[j].parent);
            }
            done.extend(path);
        }
        Ok(())
    }

    /// The error naming the links of the cycle that `path` ran into at `link`.
    fn cycle_error(&self, path: &[&str], link: &str) -> Error {
        let from = path.iter().position(|l| *l == link).unwrap_or(0);
        // `path` walks child to parent; the cycle reads parent to child.
        let mut cycle: Vec<&str> = path[from..].iter().rev().copied().collect();
        cycle.insert(0, link);
        let joint = self.parent_joint(link).map_or("?", |j| self.edges[j].name);
        Error::model(
            format!("urdf.joint[{joint}]"),
            cycle.join(" -> "),
            "the joints form a cycle; a URDF's links form a tree",
        )
    }

    /// Indices of the joints from `base` down to `tip`, in order.
    pub fn chain_between(&self, base: &str, tip: &str) -> Result<Vec<usize>> {
        let mut chain = Vec::new();
        let mut at = tip;
        while at != base {
            let Some(j) = self.parent_joint(at) else {
                return Err(Error::model(
                    "urdf.tip",
                    tip,
                    format!("no path from base link '{base}' to tip link '{tip}'"),
                ));
            };
            chain.push(j);
            at = self.edges[j].parent;
        }
        chain.reverse();
        Ok(chain)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree(edges: &[(&'static str, &'static str, &'static str)]) -> Result<Tree<'static>> {
        Tree::new(edges.iter().map(|&(name, parent, child)| Edge { name, parent, child }).collect())
    }

    #[test]
    fn a_cycle_without_a_second_parent_is_named_link_by_link() {
        let err = tree(&[("j0", "base", "l1"), ("j1", "a", "b"), ("j2", "b", "a")]).err();
        let text = err.map(|e| e.to_string()).unwrap_or_default();
        assert!(text.contains("cycle") && text.contains("b -> a -> b"), "{text}");
    }

    #[test]
    fn a_link_that_is_its_own_parent_is_a_cycle() {
        let text = tree(&[("j", "a", "a")]).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(text.contains("urdf.joint[j]") && text.contains("cycle"), "{text}");
    }

    #[test]
    fn a_chain_is_found_from_base_to_tip() {
        let t = tree(&[("j0", "base", "l1"), ("j1", "l1", "l2"), ("side", "l1", "f")]).unwrap();
        assert_eq!(t.chain_between("base", "l2").unwrap(), vec![0, 1]);
        assert_eq!(t.child_joints("l1"), &[1, 2]);
    }
}
