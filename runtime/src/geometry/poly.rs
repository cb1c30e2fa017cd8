//! Real roots of small polynomials on an interval, for the torus quartic: the roots of the
//! derivative split the interval into monotone pieces, each holding at most one root, found by
//! Newton steps kept inside a shrinking bracket.

/// `c[0] + c[1] x + … + c[n] xⁿ`.
#[inline]
pub fn eval(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &k| acc * x + k)
}

/// The roots in `[lo, hi]` of the polynomial with coefficients `c` (lowest first, degree ≤ 4),
/// written to `out` in increasing order; returns how many. Double roots that touch zero without
/// a sign change are not reported (a ray grazing a surface).
pub fn roots_in(c: &[f64], lo: f64, hi: f64, out: &mut [f64; 4]) -> usize {
    let deg = c.len() - 1;
    debug_assert!((1..=4).contains(&deg));
    if deg == 1 {
        if c[1] == 0.0 {
            return 0;
        }
        let x = -c[0] / c[1];
        if x >= lo && x <= hi {
            out[0] = x;
            return 1;
        }
        return 0;
    }
    let mut d = [0.0; 4];
    for i in 1..=deg {
        d[i - 1] = c[i] * i as f64;
    }
    let mut crit = [0.0; 4];
    let nc = roots_in(&d[..deg], lo, hi, &mut crit);
    let mut n = 0;
    let mut a = lo;
    for b in crit[..nc].iter().copied().chain(std::iter::once(hi)) {
        if let Some(x) = monotone_root(c, &d[..deg], a, b) {
            if n == 0 || x > out[n - 1] {
                out[n] = x;
                n += 1;
            }
        }
        a = b;
    }
    n
}

/// The root of `c` in `[a, b]` where it is monotone, if its sign changes there.
fn monotone_root(c: &[f64], d: &[f64], mut a: f64, mut b: f64) -> Option<f64> {
    let fa = eval(c, a);
    let fb = eval(c, b);
    if fa == 0.0 {
        return Some(a);
    }
    if fb == 0.0 {
        return Some(b);
    }
    if (fa > 0.0) == (fb > 0.0) {
        return None;
    }
    let rising = fb > 0.0;
    let mut x = 0.5 * (a + b);
    for _ in 0..100 {
        let f = eval(c, x);
        if f == 0.0 {
            return Some(x);
        }
        if (f > 0.0) == rising {
            b = x;
        } else {
            a = x;
        }
        let df = eval(d, x);
        let newton = x - f / df;
        let next = if df != 0.0 && newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
        if (next - x).abs() <= 1e-15 * (1.0 + x.abs()) || b - a <= 1e-15 * (1.0 + x.abs()) {
            return Some(next);
        }
        x = next;
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quartic_with_four_roots() {
        // (x-1)(x-2)(x-3)(x-4) = x⁴ − 10x³ + 35x² − 50x + 24
        let c = [24.0, -50.0, 35.0, -10.0, 1.0];
        let mut r = [0.0; 4];
        assert_eq!(roots_in(&c, 0.0, 5.0, &mut r), 4);
        for (i, x) in r.iter().enumerate() {
            assert!((x - (i + 1) as f64).abs() < 1e-12, "{r:?}");
        }
        assert_eq!(roots_in(&c, 1.5, 3.5, &mut r), 2);
        assert!((r[0] - 2.0).abs() < 1e-12 && (r[1] - 3.0).abs() < 1e-12);
    }

    #[test]
    fn no_roots() {
        let c = [1.0, 0.0, 1.0, 0.0, 1.0];
        let mut r = [0.0; 4];
        assert_eq!(roots_in(&c, -10.0, 10.0, &mut r), 0);
    }
}
