//! Barr's nonlinear maps (1984) for T-nodes (paper §3): taper, twist and bend, each
//! with its exact inverse, Jacobian and normal map. A map takes a child's local point `p` to the
//! parent's `P`. Normals map by the cofactor of the Jacobian, `N = cof(J) n = det(J) J^-T n`
//! (no division; over a fused list it is a product), then are normalized and flipped if
//! `det J < 0`.
//!
//! Each map is written on canonical coordinates — along `w` for taper and twist, whose `(u, v)`
//! turn or scale; along `y` for bend, which bends toward `+z` — and reaches the other axes by a
//! cyclic permutation (a rotation, so normals permute alike): a twist about z rotates (x, y),
//! about y it rotates (z, x), about x it rotates (y, z), each by `+θ`.

use crate::expr::{Env, Expr};
use crate::geometry::transform::Axis;
use glam::{DAffine3, DMat3, DVec3};

/// A profile `f(w)` with its derivative: what taper and twist are given.
pub trait Profile {
    fn value(&self, w: f64) -> f64;
    fn slope(&self, w: f64) -> f64;
}

/// A profile written as expressions (the compiler supplies the derivative).
#[derive(Clone, Copy)]
pub struct ExprProfile<'a> {
    pub value: &'a Expr,
    pub slope: &'a Expr,
    pub env: Env<'a>,
}

impl Profile for ExprProfile<'_> {
    #[inline]
    fn value(&self, w: f64) -> f64 {
        self.value.eval(&self.env.with_coord(w))
    }
    #[inline]
    fn slope(&self, w: f64) -> f64 {
        self.slope.eval(&self.env.with_coord(w))
    }
}

/// `a + b w`, and any closure pair, for tests and simple models.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linear {
    pub a: f64,
    pub b: f64,
}

impl Profile for Linear {
    fn value(&self, w: f64) -> f64 {
        self.a + self.b * w
    }
    fn slope(&self, _: f64) -> f64 {
        self.b
    }
}

pub(crate) fn axis_index(a: Axis) -> usize {
    match a {
        Axis::X => 0,
        Axis::Y => 1,
        Axis::Z => 2,
    }
}

/// World ↔ canonical `(u, v, w)` for taper and twist: `w` is the axis coordinate.
#[inline]
fn to_uvw(a: Axis, p: DVec3) -> DVec3 {
    let i = axis_index(a);
    DVec3::new(p[(i + 1) % 3], p[(i + 2) % 3], p[i])
}

#[inline]
fn from_uvw(a: Axis, c: DVec3) -> DVec3 {
    let i = axis_index(a);
    let mut p = DVec3::ZERO;
    p[(i + 1) % 3] = c.x;
    p[(i + 2) % 3] = c.y;
    p[i] = c.z;
    p
}

/// World ↔ canonical `(x, y, z)` for bend: `y` is the bend axis, the bend turns toward `+z`.
#[inline]
fn to_bend(a: Axis, p: DVec3) -> DVec3 {
    let i = axis_index(a);
    DVec3::new(p[(i + 2) % 3], p[i], p[(i + 1) % 3])
}

#[inline]
fn from_bend(a: Axis, c: DVec3) -> DVec3 {
    let i = axis_index(a);
    let mut p = DVec3::ZERO;
    p[(i + 2) % 3] = c.x;
    p[i] = c.y;
    p[(i + 1) % 3] = c.z;
    p
}

/// A matrix on canonical coordinates, as a matrix on world coordinates (`to` and `from` are
/// the permutation and its inverse).
fn conjugate(m: DMat3, to: impl Fn(DVec3) -> DVec3, from: impl Fn(DVec3) -> DVec3) -> DMat3 {
    // Column j of the world matrix is from(m · to(e_j)).
    DMat3::from_cols(
        from(m * to(DVec3::X)),
        from(m * to(DVec3::Y)),
        from(m * to(DVec3::Z)),
    )
}

/// The cofactor matrix, `det(M) M^-T`, by cross products of the columns (no division).
pub fn cofactor(m: &DMat3) -> DMat3 {
    DMat3::from_cols(
        m.y_axis.cross(m.z_axis),
        m.z_axis.cross(m.x_axis),
        m.x_axis.cross(m.y_axis),
    )
}

/// Taper along `axis`: `P = (r u, r v, w)`, `r = f(w)`, which must stay > 0 on the object.
#[derive(Clone, Copy)]
pub struct Taper<P> {
    pub axis: Axis,
    pub profile: P,
}

impl<P: Profile> Taper<P> {
    pub fn forward(&self, p: DVec3) -> DVec3 {
        let c = to_uvw(self.axis, p);
        let r = self.profile.value(c.z);
        from_uvw(self.axis, DVec3::new(r * c.x, r * c.y, c.z))
    }

    #[inline]
    pub fn inverse(&self, q: DVec3) -> DVec3 {
        let c = to_uvw(self.axis, q);
        let r = self.profile.value(c.z);
        from_uvw(self.axis, DVec3::new(c.x / r, c.y / r, c.z))
    }

    /// `J = [[r, 0, r′u], [0, r, r′v], [0, 0, 1]]` on canonical coordinates.
    pub fn jacobian(&self, p: DVec3) -> DMat3 {
        let c = to_uvw(self.axis, p);
        let (r, dr) = (self.profile.value(c.z), self.profile.slope(c.z));
        let j = DMat3::from_cols(
            DVec3::new(r, 0.0, 0.0),
            DVec3::new(0.0, r, 0.0),
            DVec3::new(dr * c.x, dr * c.y, 1.0),
        );
        conjugate(j, |v| to_uvw(self.axis, v), |v| from_uvw(self.axis, v))
    }

    /// `N = (r n_u, r n_v, −r r′(u n_u + v n_v) + r² n_w)`: `cof(J) n` in closed form.
    pub fn normal(&self, p: DVec3, n: DVec3) -> DVec3 {
        let c = to_uvw(self.axis, p);
        let m = to_uvw(self.axis, n);
        let (r, dr) = (self.profile.value(c.z), self.profile.slope(c.z));
        from_uvw(
            self.axis,
            DVec3::new(
                r * m.x,
                r * m.y,
                -r * dr * (c.x * m.x + c.y * m.y) + r * r * m.z,
            ),
        )
    }
}

/// Twist about `axis` by `θ = f(w)` radians: `(u, v)` turn by `+θ`.
#[derive(Clone, Copy)]
pub struct Twist<P> {
    pub axis: Axis,
    pub profile: P,
}

impl<P: Profile> Twist<P> {
    pub fn forward(&self, p: DVec3) -> DVec3 {
        let c = to_uvw(self.axis, p);
        let (s, co) = self.profile.value(c.z).sin_cos();
        from_uvw(
            self.axis,
            DVec3::new(c.x * co - c.y * s, c.x * s + c.y * co, c.z),
        )
    }

    #[inline]
    pub fn inverse(&self, q: DVec3) -> DVec3 {
        let c = to_uvw(self.axis, q);
        let (s, co) = self.profile.value(c.z).sin_cos();
        from_uvw(
            self.axis,
            DVec3::new(c.x * co + c.y * s, -c.x * s + c.y * co, c.z),
        )
    }

    pub fn jacobian(&self, p: DVec3) -> DMat3 {
        let c = to_uvw(self.axis, p);
        let (s, co) = self.profile.value(c.z).sin_cos();
        let df = self.profile.slope(c.z);
        let j = DMat3::from_cols(
            DVec3::new(co, s, 0.0),
            DVec3::new(-s, co, 0.0),
            DVec3::new(df * (-c.x * s - c.y * co), df * (c.x * co - c.y * s), 1.0),
        );
        conjugate(j, |v| to_uvw(self.axis, v), |v| from_uvw(self.axis, v))
    }

    /// `N = (C n_u − S n_v, S n_u + C n_v, v f′ n_u − u f′ n_v + n_w)` (det J = 1). With `f′`,
    /// not `θ`: a public implementation has `θ` there, up to 143° wrong.
    pub fn normal(&self, p: DVec3, n: DVec3) -> DVec3 {
        let c = to_uvw(self.axis, p);
        let m = to_uvw(self.axis, n);
        let (s, co) = self.profile.value(c.z).sin_cos();
        let df = self.profile.slope(c.z);
        from_uvw(
            self.axis,
            DVec3::new(
                co * m.x - s * m.y,
                s * m.x + co * m.y,
                c.y * df * m.x - c.x * df * m.y + m.z,
            ),
        )
    }
}

/// Barr's bend along `axis` (canonically `y`, bending toward `+z`) at `rate` k ≠ 0 about
/// `centre` y0, within `region` [y_min, y_max]; straight (rigidly moved) outside the region.
/// Valid where `sign(k) (1/k − z) > 0`: the object must not cross the bend axis.
///
/// Made by [`Bend::new`] and not changed after: it keeps what its inverse measures angles
/// against, computed from the other fields once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bend {
    pub(crate) axis: Axis,
    pub(crate) rate: f64,
    pub(crate) centre: f64,
    pub(crate) region: [f64; 2],
    sector: Sector,
}

/// A bend's angles at its region's ends (in increasing order), the sine and cosine of their
/// middle (every inverse measures a point's angle from it) and of half the angle between them.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Sector {
    lo: f64,
    hi: f64,
    sin_mid: f64,
    cos_mid: f64,
    sin_half: f64,
    cos_half: f64,
    /// The sine and cosine at the region's ends, where the inverse clamps.
    sin_cos_lo: (f64, f64),
    sin_cos_hi: (f64, f64),
}

impl Bend {
    pub fn new(axis: Axis, rate: f64, centre: f64, region: [f64; 2]) -> Bend {
        let t0 = rate * (region[0] - centre);
        let t1 = rate * (region[1] - centre);
        let (lo, hi) = (t0.min(t1), t0.max(t1));
        let (sin_mid, cos_mid) = (0.5 * (t0 + t1)).sin_cos();
        let (sin_half, cos_half) = (0.5 * (hi - lo)).sin_cos();
        Bend {
            axis,
            rate,
            centre,
            region,
            sector: Sector {
                lo,
                hi,
                sin_mid,
                cos_mid,
                sin_half,
                cos_half,
                sin_cos_lo: lo.sin_cos(),
                sin_cos_hi: hi.sin_cos(),
            },
        }
    }

    /// The clamped axis coordinate and the bend angle there.
    #[inline]
    pub(crate) fn angle(&self, y: f64) -> (f64, f64) {
        let yh = y.max(self.region[0]).min(self.region[1]);
        (yh, self.rate * (yh - self.centre))
    }

    pub fn forward(&self, p: DVec3) -> DVec3 {
        let c = to_bend(self.axis, p);
        let k = self.rate;
        let (yh, theta) = self.angle(c.y);
        let (s, co) = theta.sin_cos();
        let big_y = -s * (c.z - 1.0 / k) + self.centre + co * (c.y - yh);
        let big_z = co * (c.z - 1.0 / k) + 1.0 / k + s * (c.y - yh);
        from_bend(self.axis, DVec3::new(c.x, big_y, big_z))
    }

    /// The inverse, with the branch cut opposite the middle of the region (a plain `atan2`
    /// wraps at ±π: round-trip errors of 2.2 seen). The angle's sine and cosine come from the
    /// point's own coordinates about the axis (`sin φ = a / r`, `cos φ = b / r`, turned by the
    /// region's middle) rather than from `sin_cos` of the angle: the curved rays evaluate this
    /// at every point, and `sin_cos` was a tenth of a palm's time.
    #[inline]
    pub fn inverse(&self, q: DVec3) -> DVec3 {
        let Sector {
            lo,
            hi,
            sin_mid: sm,
            cos_mid: cm,
            ..
        } = self.sector;
        let (a, b) = self.sector_coords(q);
        let raw = 0.5 * (lo + hi) + a.atan2(b);
        let r2 = a * a + b * b;
        // Below the region; a NaN angle too (to the low end, as `f64::max` clamps it).
        let (theta, (s, co)) = if raw.is_nan() || raw < lo {
            (lo, self.sector.sin_cos_lo)
        } else if raw > hi {
            (hi, self.sector.sin_cos_hi)
        } else if r2 > 0.0 && r2.is_finite() {
            let r = r2.sqrt();
            let (sp, cp) = (a / r, b / r);
            (raw, (sm * cp + cm * sp, cm * cp - sm * sp))
        } else {
            // On the axis, or too far out to square: the angle's own.
            (raw, raw.sin_cos())
        };
        from_bend(self.axis, self.unbend(to_bend(self.axis, q), theta, s, co))
    }

    /// The child point (canonical) of canonical parent point `c` whose bend angle is `theta`,
    /// of sine `s` and cosine `co`.
    #[inline]
    fn unbend(&self, c: DVec3, theta: f64, s: f64, co: f64) -> DVec3 {
        let k = self.rate;
        let yh = self.centre + theta / k;
        let y = yh + co * (c.y - self.centre) + s * (c.z - 1.0 / k);
        let z = 1.0 / k - s * (c.y - self.centre) + co * (c.z - 1.0 / k);
        DVec3::new(c.x, y, z)
    }

    /// The bend angles at the region's ends, `(low, high)` in increasing order: the inverse
    /// clamps a parent point's angle to them, and is a rigid motion where it does.
    #[inline]
    pub(crate) fn sector_angles(&self) -> (f64, f64) {
        (self.sector.lo, self.sector.hi)
    }

    /// `(a, b)` of parent point `q`, whose `atan2(a, b)` is its angle about the bend axis
    /// relative to the middle of the region (as [`Bend::inverse`] measures it): both affine
    /// in `q`.
    #[inline]
    pub(crate) fn sector_coords(&self, q: DVec3) -> (f64, f64) {
        let c = to_bend(self.axis, q);
        let sg = self.rate.signum();
        self.rotated(sg * (c.y - self.centre), sg * (1.0 / self.rate - c.z))
    }

    /// The rate of change of [`Bend::sector_coords`] along direction `d`.
    #[inline]
    pub(crate) fn sector_rates(&self, d: DVec3) -> (f64, f64) {
        let c = to_bend(self.axis, d);
        let sg = self.rate.signum();
        self.rotated(sg * c.y, -sg * c.z)
    }

    /// The sine and cosine of half the angle between the region's ends.
    #[inline]
    pub(crate) fn sector_half(&self) -> (f64, f64) {
        (self.sector.sin_half, self.sector.cos_half)
    }

    /// The angle between the region's ends.
    #[inline]
    pub(crate) fn sector_span(&self) -> f64 {
        self.sector.hi - self.sector.lo
    }

    /// The leg beyond the region's end at bend angle `theta` (one of [`Bend::sector_angles`]),
    /// as a child half-space along the axis: `(y, below)`, the end's axis coordinate and
    /// whether the leg is below it (else above).
    pub(crate) fn leg(&self, theta: f64) -> (f64, bool) {
        let y = self.centre + theta / self.rate;
        let [y_min, y_max] = self.region;
        if (y - y_min).abs() <= (y - y_max).abs() {
            (y_min, true)
        } else {
            (y_max, false)
        }
    }

    /// The axis coordinate of child point (or vector) `p`.
    #[inline]
    pub(crate) fn along(&self, p: DVec3) -> f64 {
        to_bend(self.axis, p).y
    }

    #[inline]
    fn rotated(&self, u: f64, v: f64) -> (f64, f64) {
        let Sector {
            sin_mid: sm,
            cos_mid: cm,
            ..
        } = self.sector;
        (u * cm - v * sm, v * cm + u * sm)
    }

    /// The rigid motion the inverse is where the bend angle is clamped to `theta` (an end of
    /// the region), as a parent → child affine map: [`Bend::unbend`] at a fixed angle.
    pub(crate) fn rigid_inverse(&self, theta: f64) -> DAffine3 {
        let k = self.rate;
        let (s, co) = theta.sin_cos();
        let m = DMat3::from_cols(DVec3::X, DVec3::new(0.0, co, -s), DVec3::new(0.0, s, co));
        let yh = self.centre + theta / k;
        let shift = DVec3::new(
            0.0,
            yh - co * self.centre - s / k,
            1.0 / k + s * self.centre - co / k,
        );
        DAffine3::from_mat3_translation(
            conjugate(m, |v| to_bend(self.axis, v), |v| from_bend(self.axis, v)),
            from_bend(self.axis, shift),
        )
    }

    /// `J = [[1,0,0],[0, C(1 − k̂z), −S],[0, S(1 − k̂z), C]]`, k̂ = k inside the region, else 0.
    pub fn jacobian(&self, p: DVec3) -> DMat3 {
        let c = to_bend(self.axis, p);
        let (_, theta) = self.angle(c.y);
        let inside = c.y > self.region[0] && c.y < self.region[1];
        let kh = if inside { self.rate } else { 0.0 };
        let (s, co) = theta.sin_cos();
        let j = DMat3::from_cols(
            DVec3::X,
            DVec3::new(0.0, co * (1.0 - kh * c.z), s * (1.0 - kh * c.z)),
            DVec3::new(0.0, -s, co),
        );
        conjugate(j, |v| to_bend(self.axis, v), |v| from_bend(self.axis, v))
    }

    /// `cof(J) n`.
    pub fn normal(&self, p: DVec3, n: DVec3) -> DVec3 {
        cofactor(&self.jacobian(p)) * n
    }

    /// Whether `p` (local) is where the map is valid: on the near side of the bend axis.
    pub fn valid_at(&self, p: DVec3) -> bool {
        let c = to_bend(self.axis, p);
        self.rate.signum() * (1.0 / self.rate - c.z) > 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Rng(u64);
    impl Rng {
        fn unit(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            (crate::expr::mix64(self.0) >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.unit()
        }
        fn point(&mut self, r: f64) -> DVec3 {
            DVec3::new(self.range(-r, r), self.range(-r, r), self.range(-r, r))
        }
    }

    /// A smooth non-linear profile: `a + b w + c sin(d w)`.
    struct Wavy {
        a: f64,
        b: f64,
        c: f64,
        d: f64,
    }
    impl Profile for Wavy {
        fn value(&self, w: f64) -> f64 {
            self.a + self.b * w + self.c * (self.d * w).sin()
        }
        fn slope(&self, w: f64) -> f64 {
            self.b + self.c * self.d * (self.d * w).cos()
        }
    }

    const AXES: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    fn fd_jacobian(f: impl Fn(DVec3) -> DVec3, p: DVec3) -> DMat3 {
        let h = 1e-6;
        let col = |e: DVec3| (f(p + e * h) - f(p - e * h)) / (2.0 * h);
        DMat3::from_cols(col(DVec3::X), col(DVec3::Y), col(DVec3::Z))
    }

    fn assert_close(a: DMat3, b: DMat3, tol: f64, what: &str) {
        let d = (a - b)
            .to_cols_array()
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(d < tol, "{what}: {a} vs {b}");
    }

    fn random_taper(rng: &mut Rng, axis: Axis) -> Taper<Wavy> {
        Taper {
            axis,
            profile: Wavy {
                a: rng.range(0.8, 1.2),
                b: rng.range(-0.2, 0.2),
                c: rng.range(0.0, 0.15),
                d: rng.range(0.5, 3.0),
            },
        }
    }

    fn random_twist(rng: &mut Rng, axis: Axis) -> Twist<Wavy> {
        // Up to 4π over the unit object.
        Twist {
            axis,
            profile: Wavy {
                a: rng.range(-1.0, 1.0),
                b: rng.range(-12.0, 12.0),
                c: rng.range(0.0, 1.0),
                d: rng.range(0.5, 3.0),
            },
        }
    }

    fn random_bend(rng: &mut Rng, axis: Axis) -> Bend {
        // Up to a 3-radian bend across the region.
        let lo = rng.range(-1.0, 0.0);
        let hi = lo + rng.range(0.2, 1.5);
        let k = rng.range(0.3, 2.0) * if rng.unit() < 0.5 { -1.0 } else { 1.0 };
        Bend::new(axis, k, rng.range(lo, hi), [lo, hi])
    }

    #[test]
    fn inverses_undo_the_maps() {
        let mut rng = Rng(1);
        for axis in AXES {
            for _ in 0..300 {
                let (t, w, b) = (
                    random_taper(&mut rng, axis),
                    random_twist(&mut rng, axis),
                    random_bend(&mut rng, axis),
                );
                for _ in 0..10 {
                    let p = rng.point(1.0);
                    assert!(
                        (t.inverse(t.forward(p)) - p).length() < 1e-12,
                        "taper {axis:?} at {p}"
                    );
                    assert!(
                        (w.inverse(w.forward(p)) - p).length() < 1e-12,
                        "twist {axis:?} at {p}"
                    );
                    if b.valid_at(p) {
                        let back = b.inverse(b.forward(p));
                        assert!(
                            (back - p).length() < 1e-10,
                            "bend {b:?} at {p}: back at {back}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn bend_inverse_is_exact_past_half_a_turn() {
        // 3 radians across the region: a plain atan2 would wrap at ±π.
        let b = Bend::new(Axis::Y, 2.0, 0.0, [-0.75, 0.75]);
        for i in 0..=40 {
            let p = DVec3::new(0.1, -1.0 + 2.0 * i as f64 / 40.0, 0.2);
            let back = b.inverse(b.forward(p));
            assert!((back - p).length() < 1e-12, "{p} came back as {back}");
        }
        // On the bend's axis the angle's sine and cosine cannot come from the point: they
        // are the angle's own, the middle of the region (0 here, where the bend is the
        // identity), and the point stays where it is.
        let on_axis = DVec3::new(0.3, 0.0, 0.5);
        assert_eq!(b.inverse(on_axis), on_axis);
        // Nor where the point is too far out for its square: the angle's own again.
        let far = DVec3::new(0.1, 0.3, -1e160);
        let back = b.inverse(b.forward(far));
        let off = (back - far).abs().max_element();
        assert!(
            off <= 1e-12 * far.abs().max_element(),
            "{far} came back as {back}"
        );
    }

    #[test]
    fn jacobians_match_finite_differences() {
        let mut rng = Rng(2);
        for axis in AXES {
            for _ in 0..200 {
                let (t, w, b) = (
                    random_taper(&mut rng, axis),
                    random_twist(&mut rng, axis),
                    random_bend(&mut rng, axis),
                );
                let p = rng.point(1.0);
                assert_close(
                    t.jacobian(p),
                    fd_jacobian(|q| t.forward(q), p),
                    1e-6,
                    "taper",
                );
                assert_close(
                    w.jacobian(p),
                    fd_jacobian(|q| w.forward(q), p),
                    1e-5,
                    "twist",
                );
                let y = to_bend(axis, p).y;
                // Away from the region's ends, where the map is only C⁰.
                if b.valid_at(p) && (y - b.region[0]).abs() > 1e-4 && (y - b.region[1]).abs() > 1e-4
                {
                    assert_close(
                        b.jacobian(p),
                        fd_jacobian(|q| b.forward(q), p),
                        1e-5,
                        "bend",
                    );
                }
            }
        }
    }

    #[test]
    fn normals_are_cofactor_normals_and_perpendicular_to_mapped_tangents() {
        let mut rng = Rng(3);
        for axis in AXES {
            for _ in 0..200 {
                let (t, w, b) = (
                    random_taper(&mut rng, axis),
                    random_twist(&mut rng, axis),
                    random_bend(&mut rng, axis),
                );
                let p = rng.point(1.0);
                let n = rng.point(1.0).normalize();
                let tangent = n.any_orthonormal_vector();
                for (got, j) in [
                    (t.normal(p, n), t.jacobian(p)),
                    (w.normal(p, n), w.jacobian(p)),
                    (b.normal(p, n), b.jacobian(p)),
                ] {
                    let want = cofactor(&j) * n;
                    assert!(
                        (got - want).length() < 1e-9 * (1.0 + want.length()),
                        "{got} vs cof(J)n {want}"
                    );
                    assert!(
                        got.dot(j * tangent).abs() < 1e-9 * (1.0 + got.length()),
                        "N not ⟂ J t"
                    );
                }
            }
        }
    }

    /// The twist's normal uses the profile's derivative f′ where a public implementation uses
    /// θ = f: at a point where they differ, the two normals differ by a wide angle.
    #[test]
    fn twist_normal_uses_the_derivative_not_the_angle() {
        let w = Twist {
            axis: Axis::Z,
            profile: Linear { a: 2.0, b: 0.5 },
        };
        let p = DVec3::new(0.5, 1.5, 0.4);
        let n = DVec3::new(1.0, 0.0, 0.0);
        let right = w.normal(p, n).normalize();
        let (s, c) = w.profile.value(p.z).sin_cos();
        let theta = w.profile.value(p.z);
        let wrong = DVec3::new(
            c * n.x - s * n.y,
            s * n.x + c * n.y,
            p.y * theta * n.x - p.x * theta * n.y + n.z,
        )
        .normalize();
        let truth = (cofactor(&fd_jacobian(|q| w.forward(q), p)) * n).normalize();
        assert!(right.dot(truth) > 1.0 - 1e-9);
        // 2.2 rad where 0.5 belongs: the wrong normal is more than 30° off.
        assert!(
            wrong.dot(truth) < 30f64.to_radians().cos(),
            "{wrong} vs {truth}"
        );
    }
}
