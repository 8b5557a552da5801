//! A landscape that remembers the configurations it measured (ours): the anytime
//! improvement retries the same moves (a refused waypoint step is tried again at the next
//! sweep while its neighbours stay put, the same shortcut at every pass until the path
//! changes), and the portfolio's candidates share stretches. A sample is a function of the
//! configuration alone, so answering a repeated one from memory changes no result, only the
//! time.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use crate::planning::landscape::{Landscape, Sample};

/// Ours: entries kept before the memory is cleared (about 30 MB of samples at most).
pub const MEMO_CAPACITY: usize = 1 << 18;

/// A multiply-rotate hash of 64-bit words (as rustc's FxHash, with a finaliser): the keys are exact bits of
/// the planner's own configurations, no adversary, and SipHash cost more than a sample's
/// distance query.
#[derive(Default)]
pub struct WordHasher(u64);

impl Hasher for WordHasher {
    fn finish(&self) -> u64 {
        // MurmurHash3's finaliser: every bit of the state reaches the low bits the table
        // indexes by (configurations often differ only in high bits).
        let mut h = self.0;
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        h ^ (h >> 33)
    }
    fn write(&mut self, bytes: &[u8]) {
        // A slice of words arrives as its bytes: taken back eight at a time.
        let mut words = bytes.chunks_exact(8);
        for w in &mut words {
            let mut b = [0u8; 8];
            b.copy_from_slice(w);
            self.write_u64(u64::from_le_bytes(b));
        }
        for b in words.remainder() {
            self.write_u64(u64::from(*b));
        }
    }
    fn write_u64(&mut self, w: u64) {
        self.0 = (self.0.rotate_left(5) ^ w).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_usize(&mut self, w: usize) {
        self.write_u64(w as u64);
    }
}

type Map<V> = HashMap<Vec<u64>, V, BuildHasherDefault<WordHasher>>;

/// `inner` with its samples remembered, keyed by the exact bits of the configuration.
pub struct Memo<L> {
    /// The landscape asked on a miss.
    pub inner: L,
    samples: Map<Sample>,
    /// Danger inputs asked for alone (`Landscape::danger_inputs`), where no sample is known.
    dangers: Map<(f64, f64)>,
    /// The key being looked up (a buffer: a hit allocates nothing).
    key: Vec<u64>,
    /// Questions answered from memory.
    pub hits: usize,
}

fn key_into(key: &mut Vec<u64>, parts: &[&[f64]]) {
    key.clear();
    key.extend(parts.iter().flat_map(|p| p.iter().map(|v| v.to_bits())));
}

impl<L: Landscape> Memo<L> {
    /// `inner`, with an empty memory.
    pub fn new(inner: L) -> Memo<L> {
        Memo { inner, samples: Map::default(), dangers: Map::default(), key: Vec::new(), hits: 0 }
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
        key_into(&mut self.key, &[q]);
        if let Some(s) = self.samples.get(self.key.as_slice()) {
            self.hits += 1;
            return *s;
        }
        let s = self.inner.sample(q);
        if self.samples.len() >= MEMO_CAPACITY {
            self.samples.clear();
        }
        self.samples.insert(self.key.clone(), s);
        s
    }

    fn danger_inputs(&mut self, q: &[f64]) -> (f64, f64) {
        key_into(&mut self.key, &[q]);
        if let Some(s) = self.samples.get(self.key.as_slice()) {
            self.hits += 1;
            return (s.measures.inertia, s.measures.com_distance);
        }
        if let Some(d) = self.dangers.get(self.key.as_slice()) {
            self.hits += 1;
            return *d;
        }
        let d = self.inner.danger_inputs(q);
        if self.dangers.len() >= MEMO_CAPACITY {
            self.dangers.clear();
        }
        self.dangers.insert(self.key.clone(), d);
        d
    }

    fn edge_is_free(&mut self, a: &[f64], b: &[f64], clearance_a: f64, clearance_b: f64) -> bool {
        // Not remembered: the check is a sum when the end clearances cover the motion (most
        // edges), cheaper than a lookup, and the midpoints it samples otherwise are its own.
        self.inner.edge_is_free(a, b, clearance_a, clearance_b)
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
        // A different configuration is a different question.
        assert_ne!(m.sample(&[0.4]), first);
        assert_eq!((m.inner.0, m.hits), (2, 1));
        // Danger inputs: from a known sample, else asked once and remembered.
        assert_eq!(m.danger_inputs(&[0.3]), (1.0, 1.0));
        assert_eq!((m.inner.0, m.hits), (2, 2));
        assert_eq!(m.danger_inputs(&[0.5]), m.danger_inputs(&[0.5]));
        assert_eq!((m.inner.0, m.hits), (3, 3));
    }
}
