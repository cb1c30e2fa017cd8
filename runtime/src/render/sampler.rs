//! Deterministic sample positions (as pbrt seeds by pixel, sample, dimension and
//! seed): the picture never depends on which thread rendered which tile.

use crate::expr::mix64;

/// A uniform number in [0, 1) for `(pixel, sample, dimension, seed)`.
pub fn uniform(px: u32, py: u32, sample: u32, dim: u32, seed: u64) -> f64 {
    let mut h = mix64(seed ^ 0xa076_1d64_78bd_642f);
    h = mix64(h ^ ((px as u64) << 32 | py as u64));
    h = mix64(h ^ ((sample as u64) << 32 | dim as u64));
    (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The position inside the pixel of sample `s` of `n`: the centre when `n` is 1, jittered
/// strata of a √n × √n grid when `n` is a square, jittered uniform samples otherwise.
pub fn pixel_offset(px: u32, py: u32, s: u32, n: u32, seed: u64) -> (f64, f64) {
    if n == 1 {
        return (0.5, 0.5);
    }
    let jx = uniform(px, py, s, 0, seed);
    let jy = uniform(px, py, s, 1, seed);
    let k = (n as f64).sqrt().round() as u32;
    if k * k == n {
        let (sx, sy) = (s % k, s / k);
        ((sx as f64 + jx) / k as f64, (sy as f64 + jy) / k as f64)
    } else {
        (jx, jy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_are_deterministic_stratified_and_in_pixel() {
        for s in 0..16 {
            let (x, y) = pixel_offset(3, 4, s, 16, 9);
            assert_eq!((x, y), pixel_offset(3, 4, s, 16, 9));
            assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
            let (sx, sy) = (s % 4, s / 4);
            assert!((x * 4.0).floor() as u32 == sx && (y * 4.0).floor() as u32 == sy);
        }
        assert_ne!(pixel_offset(3, 4, 0, 16, 9), pixel_offset(3, 4, 0, 16, 10));
    }
}
