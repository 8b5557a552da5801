//! A landscape that remembers what it measured (ours): the anytime improvement retries the
//! same moves (a refused waypoint step is tried again at the next sweep while its neighbours
//! stay put, the same shortcut at every pass until the path changes), and the portfolio's
//! candidates share stretches. A landscape's sample and edge check are functions of their
//! arguments alone, so answering a repeated question from memory changes no result, only
//! the time.

use std::collections::HashMap;

use crate::planning::landscape::{Landscape, Sample};

/// Ours: entries kept before the memory is cleared (about 30 MB of samples at most).
pub const MEMO_CAPACITY: usize = 1 << 18;

/// `inner` with its samples and edge checks remembered, keyed by the exact bits of their
/// arguments.
pub struct Memo<L> {
    /// The landscape asked on a miss.
    pub inner: L,
    samples: HashMap<Vec<u64>, Sample>,
    edges: HashMap<Vec<u64>, bool>,
    /// Questions answered from memory.
    pub hits: usize,
}

fn key(parts: &[&[f64]]) -> Vec<u64> {
    parts.iter().flat_map(|p| p.iter().map(|v| v.to_bits())).collect()
}

impl<L: Landscape> Memo<L> {
    /// `inner`, with an empty memory.
    pub fn new(inner: L) -> Memo<L> {
        Memo { inner, samples: HashMap::new(), edges: HashMap::new(), hits: 0 }
    }
}

impl<L: Landscape> Landscape for Memo<L> {
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    fn limits(&self, joint: usize) -> (f64, f64) {
        self.inner.limits(joint)
    }

    fn sample(&mut self, q: &[f64]) -> Sample {
        let k = key(&[q]);
        if let Some(s) = self.samples.get(&k) {
            self.hits += 1;
            return *s;
        }
        let s = self.inner.sample(q);
        if self.samples.len() >= MEMO_CAPACITY {
            self.samples.clear();
        }
        self.samples.insert(k, s);
        s
    }

    fn edge_is_free(&mut self, a: &[f64], b: &[f64], clearance_a: f64, clearance_b: f64) -> bool {
        let k = key(&[a, b, &[clearance_a, clearance_b]]);
        if let Some(free) = self.edges.get(&k) {
            self.hits += 1;
            return *free;
        }
        let free = self.inner.edge_is_free(a, b, clearance_a, clearance_b);
        if self.edges.len() >= MEMO_CAPACITY {
            self.edges.clear();
        }
        self.edges.insert(k, free);
        free
    }

    fn at_goal(&self, q: &[f64], sample: &Sample) -> bool {
        self.inner.at_goal(q, sample)
    }

    fn goal_tail(&mut self, q: &[f64], sample: &Sample) -> Option<Vec<(Vec<f64>, Sample)>> {
        self.inner.goal_tail(q, sample)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cost::Measures;

    /// Counts its samples; the clearance is |q_0|.
    struct Line(usize);

    impl Landscape for Line {
        fn dof(&self) -> usize {
            1
        }
        fn limits(&self, _joint: usize) -> (f64, f64) {
            (-1.0, 1.0)
        }
        fn sample(&mut self, q: &[f64]) -> Sample {
            self.0 += 1;
            Sample {
                measures: Measures {
                    goal_distance: 0.0,
                    obstacle_distance: q[0].abs(),
                    inertia: 1.0,
                    com_distance: 1.0,
                    posture: 0.0,
                },
                collision: false,
                level: 0,
                tool: [q[0], 0.0, 0.0],
            }
        }
        fn edge_is_free(&mut self, a: &[f64], b: &[f64], ca: f64, cb: f64) -> bool {
            self.0 += 1;
            ca + cb > (a[0] - b[0]).abs()
        }
        fn at_goal(&self, _q: &[f64], _s: &Sample) -> bool {
            false
        }
    }

    #[test]
    fn a_repeated_question_is_answered_from_memory_with_the_same_answer() {
        let mut m = Memo::new(Line(0));
        let first = m.sample(&[0.3]);
        assert_eq!(m.sample(&[0.3]), first);
        assert_eq!((m.inner.0, m.hits), (1, 1));
        assert!(m.edge_is_free(&[0.3], &[0.5], 0.3, 0.5));
        assert!(m.edge_is_free(&[0.3], &[0.5], 0.3, 0.5));
        assert_eq!((m.inner.0, m.hits), (2, 2));
        // A different clearance is a different question.
        assert!(!m.edge_is_free(&[0.3], &[0.5], 0.0, 0.1));
        assert_eq!(m.inner.0, 3);
    }
}
