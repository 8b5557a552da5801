//! The state of a branch and bound search, shared by every way a query compares a pair of
//! hierarchies (the tree descent, leaf blocks, leaf lattices).

/// The state of one query across all the hierarchy pairs it descends.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Search {
    /// Smallest leaf-pair surface distance found [m]; negative when leaves overlap.
    pub best: f64,
    /// max(level) of the leaf pair that gave `best`.
    pub best_level: usize,
    /// One below the deepest level at which examined balls still overlapped: the level at
    /// which the covering was found clear (Sec. 2.1.3).
    pub clear_level: usize,
}

impl Search {
    pub fn new() -> Search {
        Search::below(f64::INFINITY)
    }

    /// A search for distances below `cap` [m] only: every pair whose bound is not below it is
    /// pruned, so a query that needs no more than `cap` (a collision test: 0) examines less.
    pub fn below(cap: f64) -> Search {
        Search { best: cap, best_level: 0, clear_level: 0 }
    }

    /// True once overlapping leaves were found: the answer (collision, distance 0) is known.
    #[inline]
    pub fn collided(&self) -> bool {
        self.best < 0.0
    }
}

/// Stable insertion sort by decreasing `bound`, so the nearest task is popped last-in first:
/// children lists are short. Shared by the descent (`descend`) and the leaf-block walk
/// (`descend_blocks`).
#[inline]
pub(crate) fn sort_descending<T: Copy>(tasks: &mut [T], bound: impl Fn(&T) -> f64) {
    for i in 1..tasks.len() {
        let task = tasks[i];
        let mut j = i;
        while j > 0 && bound(&tasks[j - 1]) < bound(&task) {
            tasks[j] = tasks[j - 1];
            j -= 1;
        }
        tasks[j] = task;
    }
}
