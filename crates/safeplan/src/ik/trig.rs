//! Equations in one angle: `a cos x + b sin x + c = 0` in closed form, and a trigonometric
//! polynomial of degree at most 4 (the skew-shoulder arm's elbow equation) through the roots
//! of its degree-8 polynomial in z = e^{ix} on the unit circle.

/// Below this a coefficient counts as zero (ours).
pub(crate) const ZERO: f64 = 1e-12;
/// An arccosine argument this far past +-1 is rounding, clamped (ours); further, no solution.
const ACOS_SLACK: f64 = 1e-9;
/// Degree of the trigonometric polynomials `quartic_roots` solves.
const DEGREE: usize = 4;
/// Samples that determine such a polynomial exactly (more than 2 * DEGREE + 1).
const SAMPLES: usize = 16;
/// A root of the z polynomial this close to |z| = 1 is a real angle (ours: a double root on
/// the circle splits by about the square root of the rounding, 1e-8).
const ON_CIRCLE: f64 = 1e-5;

/// `a cos x + b sin x + c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Trig {
    pub cos: f64,
    pub sin: f64,
    pub one: f64,
}

impl Trig {
    pub fn constant(one: f64) -> Trig {
        Trig { cos: 0.0, sin: 0.0, one }
    }
    pub fn at(self, x: f64) -> f64 {
        self.cos * x.cos() + self.sin * x.sin() + self.one
    }
    pub fn scaled(self, k: f64) -> Trig {
        Trig { cos: k * self.cos, sin: k * self.sin, one: k * self.one }
    }
    pub fn plus(self, o: Trig) -> Trig {
        Trig { cos: self.cos + o.cos, sin: self.sin + o.sin, one: self.one + o.one }
    }
    /// Every x in (-pi, pi] with `a cos x + b sin x + c = 0`; None when a = b = 0 (x free or
    /// no solution: not a closed form).
    pub fn roots(self) -> Option<Vec<f64>> {
        let rho = self.cos.hypot(self.sin);
        if rho < ZERO {
            return None;
        }
        let x = -self.one / rho;
        if x.abs() > 1.0 + ACOS_SLACK {
            return Some(Vec::new());
        }
        let (phi, half) = (self.sin.atan2(self.cos), x.clamp(-1.0, 1.0).acos());
        Some(if half == 0.0 { vec![phi] } else { vec![phi + half, phi - half] })
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct C(f64, f64);

impl C {
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    fn sub(self, o: C) -> C {
        C(self.0 - o.0, self.1 - o.1)
    }
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: C) -> C {
        let d = o.0 * o.0 + o.1 * o.1;
        C((self.0 * o.0 + self.1 * o.1) / d, (self.1 * o.0 - self.0 * o.1) / d)
    }
    fn abs(self) -> f64 {
        self.0.hypot(self.1)
    }
}

/// Every real root in (-pi, pi] of `f`, a trigonometric polynomial of degree at most 4 given
/// by its values; None when it vanishes identically (not a closed form). Its coefficients
/// come exactly from `SAMPLES` values (a discrete Fourier transform); z^4 f is a polynomial
/// of degree 8 in z = e^{ix}, whose roots (Aberth-Ehrlich iteration) on the unit circle are
/// the answers, each then refined by Newton steps on f itself.
pub(crate) fn quartic_roots(f: impl Fn(f64) -> f64) -> Option<Vec<f64>> {
    let coeffs = fourier(&f);
    let scale = coeffs.iter().map(|c| c.abs()).fold(0.0, f64::max);
    if scale < ZERO {
        return None;
    }
    // p_j = c_{j-4}: trim zero ends (roots at 0 and infinity are no angles).
    let mut p: Vec<C> = coeffs.to_vec();
    while p.last().is_some_and(|c| c.abs() < 1e-13 * scale) {
        p.pop();
    }
    while p.first().is_some_and(|c| c.abs() < 1e-13 * scale) {
        p.remove(0);
    }
    let mut roots: Vec<f64> = Vec::new();
    for z in aberth(&p) {
        if (z.abs() - 1.0).abs() > ON_CIRCLE {
            continue;
        }
        let x = newton(&coeffs, z.1.atan2(z.0));
        if f(x).abs() <= 1e-8 * scale && !roots.iter().any(|r| angle_gap(*r, x) < 1e-9) {
            roots.push(x);
        }
    }
    Some(roots)
}

/// c_{-4..=4} of `f` (index k + 4).
fn fourier(f: &impl Fn(f64) -> f64) -> [C; 2 * DEGREE + 1] {
    let values: Vec<f64> =
        (0..SAMPLES).map(|j| f(std::f64::consts::TAU * j as f64 / SAMPLES as f64)).collect();
    std::array::from_fn(|i| {
        let k = i as f64 - DEGREE as f64;
        let (mut re, mut im) = (0.0, 0.0);
        for (j, v) in values.iter().enumerate() {
            let a = -k * std::f64::consts::TAU * j as f64 / SAMPLES as f64;
            re += v * a.cos();
            im += v * a.sin();
        }
        C(re / SAMPLES as f64, im / SAMPLES as f64)
    })
}

/// The roots of `p_0 + p_1 z + ...` by simultaneous Aberth-Ehrlich steps.
fn aberth(p: &[C]) -> Vec<C> {
    let n = p.len().saturating_sub(1);
    // Starts spread on a circle, off the real axis (ours).
    let mut z: Vec<C> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * (k as f64 + 0.25) / n as f64 + 0.4;
            C(a.cos(), a.sin())
        })
        .collect();
    for _ in 0..200 {
        let mut moved: f64 = 0.0;
        for i in 0..n {
            let (v, d) = horner(p, z[i]);
            if v.abs() == 0.0 {
                continue;
            }
            let ratio = v.div(d);
            let mut sum = C(0.0, 0.0);
            for (j, zj) in z.iter().enumerate() {
                if j != i {
                    sum = sum.add(C(1.0, 0.0).div(z[i].sub(*zj)));
                }
            }
            let w = ratio.div(C(1.0, 0.0).sub(ratio.mul(sum)));
            z[i] = z[i].sub(w);
            moved = moved.max(w.abs());
        }
        if moved < 1e-15 {
            break;
        }
    }
    z
}

/// p(z) and p'(z).
fn horner(p: &[C], z: C) -> (C, C) {
    let (mut v, mut d) = (C(0.0, 0.0), C(0.0, 0.0));
    for c in p.iter().rev() {
        d = d.mul(z).add(v);
        v = v.mul(z).add(*c);
    }
    (v, d)
}

/// Newton steps on f(x) = Re sum c_k e^{ikx}, kept while they reduce |f|.
fn newton(c: &[C; 2 * DEGREE + 1], mut x: f64) -> f64 {
    let eval = |x: f64| {
        let (mut f, mut df) = (0.0, 0.0);
        for (i, ck) in c.iter().enumerate() {
            let k = i as f64 - DEGREE as f64;
            let (s, co) = (k * x).sin_cos();
            f += ck.0 * co - ck.1 * s;
            df += k * (-ck.0 * s - ck.1 * co);
        }
        (f, df)
    };
    for _ in 0..4 {
        let (f, df) = eval(x);
        if df == 0.0 {
            break;
        }
        let next = x - f / df;
        if eval(next).0.abs() >= f.abs() {
            break;
        }
        x = next;
    }
    (x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

fn angle_gap(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_roots_of_a_product_of_four_cosine_shifts_are_found() {
        // (cos x - cos r_i) has roots +-r_i: a degree-4 product with 8 roots.
        let rs: [f64; 4] = [0.3, 1.1, 2.0, 2.9];
        let f = |x: f64| rs.iter().map(|r| x.cos() - r.cos()).product::<f64>();
        let mut got = quartic_roots(f).unwrap();
        got.sort_by(f64::total_cmp);
        let mut want: Vec<f64> = rs.iter().flat_map(|r| [*r, -*r]).collect();
        want.sort_by(f64::total_cmp);
        assert_eq!(got.len(), 8, "{got:?}");
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() < 1e-10, "{got:?}");
        }
    }

    #[test]
    fn a_double_root_is_found_once() {
        let f = |x: f64| (x.cos() - 0.5).powi(2) * (2.0 + x.sin());
        let got = quartic_roots(f).unwrap();
        assert_eq!(got.len(), 2, "{got:?}");
    }

    #[test]
    fn a_polynomial_without_real_roots_has_none() {
        assert!(quartic_roots(|x: f64| 3.0 + x.cos() * x.sin()).unwrap().is_empty());
        assert!(quartic_roots(|_| 0.0).is_none());
    }
}
