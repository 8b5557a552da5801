//! A landscape that remembers the configurations it measured (ours): the anytime
//! improvement retries the same moves (a refused waypoint step is tried again at the next
//! sweep while its neighbours stay put, the same shortcut at every pass until the path
//! changes), and the portfolio's candidates share stretches. A sample is a function of the
//! configuration alone, so answering a repeated one from memory changes no result, only the
//! time.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hash, Hasher};

use crate::planning::landscape::{Landscape, Sample};

/// Ours: entries kept before the memory is cleared (about 45 MB at most).
pub const MEMO_CAPACITY: usize = 1 << 18;
/// Ours: the memory's room at the start (a plan of the PUMA hand-over keeps some 10^4-10^5
/// configurations: growing from nothing rehashed them a dozen times).
const INITIAL_CAPACITY: usize = 1 << 14;
/// Ours: joints a key holds inline (the 7-DoF arms and one more); a landscape with more is not
/// remembered (asked every time).
pub const KEY_JOINTS: usize = 8;

/// The exact bits of a configuration (unused joints 0) and their hash, computed once: the
/// table compares keys without following a pointer, rehashes without hashing again, and a
/// key costs no allocation.
#[derive(Clone, Copy, PartialEq, Eq)]
struct Key {
    hash: u64,
    words: [u64; KEY_JOINTS],
}

impl Key {
    /// The key of q, or `None` past `KEY_JOINTS` joints.
    fn of(q: &[f64]) -> Option<Key> {
        if q.len() > KEY_JOINTS {
            return None;
        }
        let mut words = [0u64; KEY_JOINTS];
        // A multiply-rotate hash of the words (as rustc's FxHash), then MurmurHash3's
        // finaliser: every bit of the state reaches the low bits the table indexes by
        // (configurations often differ only in high bits). The keys are exact bits of the
        // planner's own configurations: no adversary.
        let mut h = 0u64;
        for (w, v) in words.iter_mut().zip(q) {
            *w = v.to_bits();
            h = (h.rotate_left(5) ^ *w).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
        }
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        Some(Key { hash: h ^ (h >> 33), words })
    }
}

impl Hash for Key {
    fn hash<H: Hasher>(&self, state: &mut H) {
        state.write_u64(self.hash);
    }
}

/// Passes a key's own hash through.
#[derive(Default)]
pub struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        // Only `Key` is hashed, through `write_u64`; any other input still hashes.
        for b in bytes {
            self.0 = (self.0.rotate_left(8) ^ u64::from(*b)).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
        }
    }
    fn write_u64(&mut self, w: u64) {
        self.0 = w;
    }
}

/// What is known of a configuration.
#[derive(Clone, Copy)]
enum Known {
    /// Its danger inputs alone (`Landscape::danger_inputs`).
    Danger(f64, f64),
    /// Its sample.
    Sample(Sample),
}

/// `inner` with its samples remembered, keyed by the exact bits of the configuration.
pub struct Memo<L> {
    /// The landscape asked on a miss.
    pub inner: L,
    known: HashMap<Key, Known, BuildHasherDefault<KeyHasher>>,
    /// Questions answered from memory.
    pub hits: usize,
}

impl<L: Landscape> Memo<L> {
    /// `inner`, with an empty memory.
    pub fn new(inner: L) -> Memo<L> {
        let known = HashMap::with_capacity_and_hasher(INITIAL_CAPACITY, Default::default());
        Memo { inner, known, hits: 0 }
    }

    /// The danger inputs of `key` when known (by its sample or by them alone).
    fn known_danger(&self, key: &Key) -> Option<(f64, f64)> {
        match self.known.get(key)? {
            Known::Sample(s) => Some((s.measures.inertia, s.measures.com_distance)),
            Known::Danger(inertia, com) => Some((*inertia, *com)),
        }
    }

    fn remember(&mut self, key: Key, k: Known) {
        if self.known.len() >= MEMO_CAPACITY {
            self.known.clear();
        }
        self.known.insert(key, k);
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
        let Some(key) = Key::of(q) else { return self.inner.sample(q) };
        let s = match self.known.get(&key) {
            Some(Known::Sample(s)) => {
                self.hits += 1;
                return *s;
            }
            // Known by its danger alone: sampled, the danger inputs given (they agree bit for bit).
            Some(Known::Danger(inertia, com)) => self.inner.sample_with_danger(q, (*inertia, *com)),
            None => self.inner.sample(q),
        };
        self.remember(key, Known::Sample(s));
        s
    }

    fn danger_inputs(&mut self, q: &[f64]) -> (f64, f64) {
        let Some(key) = Key::of(q) else { return self.inner.danger_inputs(q) };
        match self.known.get(&key) {
            Some(Known::Sample(s)) => {
                self.hits += 1;
                (s.measures.inertia, s.measures.com_distance)
            }
            Some(Known::Danger(inertia, com)) => {
                self.hits += 1;
                (*inertia, *com)
            }
            None => {
                let d = self.inner.danger_inputs(q);
                self.remember(key, Known::Danger(d.0, d.1));
                d
            }
        }
    }

    fn danger_inputs_pair(&mut self, a: &[f64], b: &[f64]) -> [(f64, f64); 2] {
        let (Some(ka), Some(kb)) = (Key::of(a), Key::of(b)) else {
            return [self.danger_inputs(a), self.danger_inputs(b)];
        };
        match (self.known_danger(&ka), self.known_danger(&kb)) {
            (Some(da), Some(db)) => {
                self.hits += 2;
                [da, db]
            }
            (Some(da), None) => {
                self.hits += 1;
                [da, self.danger_inputs(b)]
            }
            (None, Some(db)) => {
                self.hits += 1;
                [self.danger_inputs(a), db]
            }
            (None, None) => {
                // Both unknown: measured together (the landscape's pair, bit for bit its single
                // answers), both remembered.
                let [da, db] = self.inner.danger_inputs_pair(a, b);
                self.remember(ka, Known::Danger(da.0, da.1));
                self.remember(kb, Known::Danger(db.0, db.1));
                [da, db]
            }
        }
    }

    fn danger_inputs_each(&mut self, qs: &[f64], out: &mut [(f64, f64)], spare: Option<&[f64]>) {
        // The unknown rows two at a time; one left alone goes with `spare` when that is unknown.
        let n = self.dof();
        let unknown = |m: &Self, q: &[f64]| Key::of(q).is_none_or(|k| m.known_danger(&k).is_none());
        let mut alone: Option<usize> = None;
        for (i, q) in qs.chunks_exact(n).enumerate() {
            if !unknown(self, q) {
                out[i] = self.danger_inputs(q);
                continue;
            }
            match alone.take() {
                Some(p) => [out[p], out[i]] = self.danger_inputs_pair(&qs[p * n..(p + 1) * n], q),
                None => alone = Some(i),
            }
        }
        if let Some(p) = alone {
            let q = &qs[p * n..(p + 1) * n];
            out[p] = match spare {
                Some(s) if s.len() == n && unknown(self, s) => self.danger_inputs_pair(q, s)[0],
                _ => self.danger_inputs(q),
            };
        }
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
        // A configuration known by its danger alone is sampled when its sample is asked for.
        assert_eq!(m.sample(&[0.5]).measures.obstacle_distance, 0.5);
        assert_eq!((m.inner.0, m.hits), (4, 3));
        assert_eq!(m.sample(&[0.5]).measures.obstacle_distance, 0.5);
        assert_eq!((m.inner.0, m.hits), (4, 4));
        // -0.0 and 0.0 are different bits: different questions (exactness over reach).
        m.sample(&[0.0]);
        m.sample(&[-0.0]);
        assert_eq!((m.inner.0, m.hits), (6, 4));
    }

    #[test]
    fn pairs_and_rows_are_answered_as_single_questions_and_remembered() {
        let mut m = Memo::new(Line(0));
        let mut single = Line(0);
        let want = |l: &mut Line, q: f64| l.danger_inputs(&[q]);
        // Two unknown: asked of the landscape (here one at a time), both remembered.
        assert_eq!(m.danger_inputs_pair(&[0.1], &[0.2]), [want(&mut single, 0.1), want(&mut single, 0.2)]);
        assert_eq!((m.inner.0, m.hits), (2, 0));
        assert_eq!(m.danger_inputs_pair(&[0.2], &[0.3]), [want(&mut single, 0.2), want(&mut single, 0.3)]);
        assert_eq!((m.inner.0, m.hits), (3, 1));
        // Rows: 0.1 and 0.3 known, 0.4 and 0.5 paired, 0.6 left alone goes with the spare.
        let qs = [0.1, 0.4, 0.3, 0.5, 0.6];
        let mut out = [(0.0, 0.0); 5];
        m.danger_inputs_each(&qs, &mut out, Some(&[0.7]));
        for (q, o) in qs.iter().zip(out) {
            assert_eq!(o, want(&mut single, *q));
        }
        assert_eq!((m.inner.0, m.hits), (7, 3));
        assert_eq!(m.danger_inputs(&[0.7]), want(&mut single, 0.7));
        assert_eq!((m.inner.0, m.hits), (7, 4));
        // No row alone: the spare is not measured.
        m.danger_inputs_each(&[0.8, 0.9], &mut out[..2], Some(&[1.0]));
        assert_eq!((m.inner.0, m.hits), (9, 4));
    }

    /// `Line` over more joints than a key holds.
    struct Wide(Line);

    impl Landscape for Wide {
        fn dof(&self) -> usize {
            KEY_JOINTS + 1
        }
        fn limits(&self, j: usize) -> (f64, f64) {
            self.0.limits(j)
        }
        fn sample(&mut self, q: &[f64]) -> Sample {
            self.0.sample(q)
        }
        fn edge_is_free(&mut self, a: &[f64], b: &[f64], ca: f64, cb: f64) -> bool {
            self.0.edge_is_free(a, b, ca, cb)
        }
        fn at_goal(&self, q: &[f64], s: &Sample) -> bool {
            self.0.at_goal(q, s)
        }
    }

    #[test]
    fn a_configuration_longer_than_a_key_is_asked_every_time_with_the_same_answer() {
        let mut m = Memo::new(Wide(Line(0)));
        let q = vec![0.25; KEY_JOINTS + 1];
        assert_eq!(m.sample(&q), m.sample(&q));
        assert_eq!((m.inner.0 .0, m.hits), (2, 0));
    }
}
