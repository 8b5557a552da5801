//! Structured values read from the fuzzer's bytes: a small, total decoder (every byte string
//! decodes to something; past the end it reads zeros), so the same bytes give the same case on
//! every run and in the corpus replay.

/// Numbers that break naive code: non-finite, signed zero, subnormal, huge and tiny.
pub const ODD_NUMBERS: [f64; 12] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    f64::MIN_POSITIVE,
    5e-324,
    1e-300,
    1e6,
    1e20,
    1e300,
    f64::MAX,
];

/// A reader over the fuzzer's bytes.
pub struct Input<'a> {
    data: &'a [u8],
}

impl<'a> Input<'a> {
    /// Reads `data` from its first byte.
    pub fn new(data: &'a [u8]) -> Input<'a> {
        Input { data }
    }

    /// The next byte, or 0 past the end.
    pub fn byte(&mut self) -> u8 {
        match self.data.split_first() {
            Some((b, rest)) => {
                self.data = rest;
                *b
            }
            None => 0,
        }
    }

    /// A number in `0..n` (`n` > 0).
    pub fn below(&mut self, n: usize) -> usize {
        let v = u16::from_le_bytes([self.byte(), self.byte()]);
        v as usize % n.max(1)
    }

    /// True one time in `n`.
    pub fn one_in(&mut self, n: usize) -> bool {
        self.below(n) == 0
    }

    /// A number in `[lo, hi]`, 16 bits of resolution.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        let v = u16::from_le_bytes([self.byte(), self.byte()]);
        lo + (hi - lo) * f64::from(v) / f64::from(u16::MAX)
    }

    /// Usually a number in `[lo, hi]`; one time in 16 an odd one (`ODD_NUMBERS`, either sign).
    pub fn number(&mut self, lo: f64, hi: f64) -> f64 {
        let tag = self.byte();
        if tag < 240 {
            return self.range(lo, hi);
        }
        let odd = ODD_NUMBERS[usize::from(tag - 240) % ODD_NUMBERS.len()];
        if self.byte() & 1 == 1 {
            -odd
        } else {
            odd
        }
    }

    /// Three `number`s.
    pub fn point(&mut self, lo: f64, hi: f64) -> [f64; 3] {
        [self.number(lo, hi), self.number(lo, hi), self.number(lo, hi)]
    }

    /// The rest of the bytes.
    pub fn rest(&mut self) -> &'a [u8] {
        std::mem::take(&mut self.data)
    }
}

/// Whether `FUZZ_VERBOSE` is set: the decoders then print what they built, to read a crash.
pub fn verbose() -> bool {
    static VERBOSE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *VERBOSE.get_or_init(|| std::env::var_os("FUZZ_VERBOSE").is_some())
}
