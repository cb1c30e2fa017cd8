//! Straight rays through a linear taper, in closed form. Below a T-node whose only nonlinear
//! stage is a taper with a linear profile `r(w) = a + b w`, a straight ray's inverse image is a
//! rational curve of degree one: along the axis `w(t)` is linear in `t`, and across it
//! `u(t) = (u₀ + u₁ t) / D(t)` and `v(t)` likewise, with `D(t) = r(w(t))` linear too. An affine
//! map that keeps the axis apart from the other two (its matrix block-diagonal: translations,
//! scales, rotations about the axis) keeps that form, so below such maps the curve is still
//! known exactly, and where it is inside a box is a few linear inequalities in `t`: as exact as
//! a slab test, and nearly as cheap. A further linear taper about the same axis below
//! multiplies `D` by one more linear factor: through `k` of them (at most [`MAX_TAPERS`]) the
//! curve is a polynomial of degree `k` over one of degree `k`, still exact, and a box's faces
//! are bounded by linear inequalities ([`Rational::enters`]).
//!
//! Such a subtree (the bounds cache marks the states whose whole subtree keeps an axis) is
//! walked once with a [`TaperedRay`]: boxes are tested in closed form, nothing is refined on
//! the way down, and only at a primitive is the curve refined to ε, over the part of it inside
//! the primitive's box, each point in closed form — no inverse evaluated, no tube query.
//! Refinement measures ε in the innermost taper's child frame, with the midpoint test lazy
//! refinement uses, so a hit is as near the true curve as one found the general way.

use crate::geometry::bounds::Aabb;
use crate::geometry::primitive::Shape;
use crate::geometry::ray::{Ray, NO_CONTEXT};
use crate::geometry::span::Surface;
use crate::geometry::transform::local_stretch;
use crate::trace::refine::{balanced, segment_distance, segment_ray, Refine, RefineStats, Vertex};
use crate::warp::barr::{Linear, Profile};
use crate::warp::{Stage, WarpView};
use glam::{DAffine3, DVec3};

/// Deepest split of a primitive's part of a tapered ray (the pending stack holds one vertex a
/// level): past it, or past [`Refine::max_rounds`], a segment is a gap, as in lazy refinement.
const MAX_SPLITS: usize = 40;

/// Each taper followed multiplies the curve's denominator by a linear factor, so this is its
/// highest degree. (`Rational::recentre` names each degree up to it, and the build refuses a
/// lower one until its list is shortened.)
pub use crate::graph::options::MAX_TAPERS;

/// What the terms of a [`Rational`] past its linear one may add over an interval, at most: in
/// each coordinate of `N`, and in `D`.
#[derive(Clone, Copy, Debug)]
pub struct Slack {
    n: DVec3,
    d: f64,
}

/// A straight ray's inverse image through linear tapers about `axis` (one, or several nested
/// with maps that keep the axis between them), in some frame below them: coordinate `axis` is
/// linear in `t`, the other two `N(t) / D(t)`, where `D` is the product of the tapers'
/// profiles along the ray (each linear in `t`) and `N` a polynomial of the same degree. Both
/// are kept as coefficients of powers of `t − c`, `c` near where the ray is traced (the middle
/// of its interval once nested, so that their higher terms are small there).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rational {
    n: [DVec3; MAX_TAPERS + 1],
    d: [f64; MAX_TAPERS + 1],
    c: f64,
    /// `D`'s degree: how many tapers the ray went through.
    degree: usize,
    axis: usize,
}

impl Rational {
    /// The line `origin + t dir` (no taper yet), about `axis`.
    fn line(origin: DVec3, dir: DVec3, axis: usize) -> Rational {
        let mut n = [DVec3::ZERO; MAX_TAPERS + 1];
        let mut d = [0.0; MAX_TAPERS + 1];
        (n[0], n[1], d[0]) = (origin, dir, 1.0);
        Rational {
            n,
            d,
            c: 0.0,
            degree: 0,
            axis,
        }
    }

    /// The highest power with a coefficient in `N` (the line's own is one).
    #[inline]
    fn top(&self) -> usize {
        self.degree.max(1)
    }

    #[inline]
    fn denominator(&self, t: f64) -> f64 {
        let s = t - self.c;
        self.d[..=self.degree]
            .iter()
            .rev()
            .fold(0.0, |acc, &k| acc * s + k)
    }

    #[inline]
    fn numerator(&self, s: f64) -> DVec3 {
        self.n[..=self.top()]
            .iter()
            .rev()
            .fold(DVec3::ZERO, |acc, &k| acc * s + k)
    }

    /// The curve's point at `t`.
    #[inline]
    pub fn at(&self, t: f64) -> DVec3 {
        if self.degree <= 1 {
            let s = t - self.c;
            let n = self.n[0] + self.n[1] * s;
            let mut p = n / (self.d[0] + self.d[1] * s);
            p[self.axis] = n[self.axis];
            return p;
        }
        let n = self.numerator(t - self.c);
        let mut p = n / self.denominator(t);
        p[self.axis] = n[self.axis];
        p
    }

    /// The taper's axis (`0..3`).
    #[inline]
    pub fn axis(&self) -> usize {
        self.axis
    }

    /// How many tapers the ray went through.
    #[inline]
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The curve's derivative at `t`: `N′` along the axis, `(N′ D − N D′) / D²` across it.
    #[inline]
    pub fn velocity(&self, t: f64) -> DVec3 {
        let s = t - self.c;
        let (mut n, mut dn) = (DVec3::ZERO, DVec3::ZERO);
        for &k in self.n[..=self.top()].iter().rev() {
            dn = dn * s + n;
            n = n * s + k;
        }
        let (mut d, mut dd) = (0.0, 0.0);
        for &k in self.d[..=self.degree].iter().rev() {
            dd = dd * s + d;
            d = d * s + k;
        }
        let mut v = (dn * d - n * dd) / (d * d);
        v[self.axis] = dn[self.axis];
        v
    }

    /// The curve in the frame below an affine map (parent → child) that keeps the axis (see
    /// [`crate::geometry::transform::keeps_axis`]): exact, as the map mixes only coordinates
    /// over the same denominator.
    #[inline]
    pub fn to_local(&self, m: &DAffine3) -> Rational {
        // Built from the terms it has (those past `top` are zero), not copied whole and mapped
        // in place: copying the whole curve, with room for every taper, cost Figure 6 about 5%
        // of its time, and Figure 7 about 10%.
        let mut n = [DVec3::ZERO; MAX_TAPERS + 1];
        for (k, n) in n.iter_mut().enumerate().take(self.top() + 1) {
            *n = self.mapped(m, k);
        }
        Rational { n, ..*self }
    }

    /// [`Rational::to_local`] in place.
    #[inline]
    fn map(&mut self, m: &DAffine3) {
        for k in 0..=self.top() {
            self.n[k] = self.mapped(m, k);
        }
    }

    /// `N`'s coefficient `k` below the map `m`.
    #[inline(always)]
    fn mapped(&self, m: &DAffine3, k: usize) -> DVec3 {
        let mut w = DVec3::splat(self.d[k]);
        w[self.axis] = if k == 0 { 1.0 } else { 0.0 };
        m.matrix3 * self.n[k] + m.translation * w
    }

    /// The curve through the inverse of a taper about its axis with profile `a + b w`: its
    /// denominator times the profile along it, a linear factor (`false`, and the curve as it
    /// was, past [`MAX_TAPERS`]).
    fn taper(&mut self, profile: Linear) -> bool {
        if self.degree >= MAX_TAPERS {
            return false;
        }
        let (l0, l1) = (
            profile.a + profile.b * self.n[0][self.axis],
            profile.b * self.n[1][self.axis],
        );
        self.degree += 1;
        for k in (1..=self.degree).rev() {
            self.d[k] = l0 * self.d[k] + l1 * self.d[k - 1];
        }
        self.d[0] *= l0;
        true
    }

    /// The same curve, its coefficients about `c` (a Taylor shift: exact up to rounding).
    fn recentre(&mut self, c: f64) {
        let delta = c - self.c;
        match self.degree {
            // A line: `D` is the constant 1.
            0 => self.n[0] += self.n[1] * delta,
            1 => self.shift::<1>(delta),
            2 => self.shift::<2>(delta),
            3 => self.shift::<3>(delta),
            4 => self.shift::<4>(delta),
            5 => self.shift::<5>(delta),
            _ => self.shift::<MAX_TAPERS>(delta),
        }
        self.c = c;
    }

    /// [`Rational::recentre`]'s shift of `N` and `D`, both of degree `K`, by `delta`: one
    /// degree at a time, so that the loops unroll and the coefficients stay in registers (a
    /// loop over the degree kept them in memory, each step waiting on the store before it:
    /// Figure 7 spent 9% of its time there). The same operations in the same order, so the
    /// same bits.
    #[inline(always)]
    fn shift<const K: usize>(&mut self, delta: f64) {
        const { assert!(K <= MAX_TAPERS) };
        let (n, d) = (&mut self.n, &mut self.d);
        for i in 0..K {
            for k in (i..K).rev() {
                n[k] += n[k + 1] * delta;
                d[k] += d[k + 1] * delta;
            }
        }
    }

    /// [`Rational::recentre`], as a new curve.
    #[cfg(test)]
    fn about(&self, c: f64) -> Rational {
        let mut r = *self;
        r.recentre(c);
        r
    }

    /// Follows the curve through a nested warp of [`crate::warp::Warp::linear_taper`]'s
    /// form whose taper is about this curve's axis and whose every stage keeps it, over
    /// `(t_min, t_max)`, keeping `c` (which [`TaperedRay::within`] put in the middle of where
    /// the ray may be inside the T-node): exact, in place. `false` when it cannot (another
    /// axis, a stage that mixes the axis in, a profile not positive there, past
    /// [`MAX_TAPERS`]); the curve is then partly followed and not to be used.
    pub(crate) fn through_warp(&mut self, warp: &WarpView, (t_min, t_max): (f64, f64)) -> bool {
        let Some((k, axis, profile)) = warp.nested_taper() else {
            return false;
        };
        if axis != self.axis {
            return false;
        }
        for s in &warp.stages[..k] {
            if let Stage::Affine(a) = s {
                self.map(&a.local_from_parent);
            }
        }
        let w = |t: f64| self.n[0][axis] + self.n[1][axis] * (t - self.c);
        if !(profile.value(w(t_min)) > 0.0 && profile.value(w(t_max)) > 0.0 && self.taper(profile))
        {
            return false;
        }
        for s in &warp.stages[k + 1..] {
            if let Stage::Affine(a) = s {
                self.map(&a.local_from_parent);
            }
        }
        true
    }

    /// Where the curve is inside `b` within `(t_min, t_max)` (the denominator being positive
    /// there): each face is an inequality `f(t) ≥ 0`, `f` a polynomial of the curve's degree.
    /// Through one taper it is linear and solved exactly. Through more, `f` is bounded above by
    /// its first two terms about `c` and the rest's largest size over the interval, and that
    /// linear inequality solved: the interval holds every `t` at which the curve is inside, and
    /// is tight where the curve is nearly straight, as it is over the small boxes deep down.
    /// (The rest's size is bounded per coordinate, `Σ (|Nₖ| + |bound| |Dₖ|) reachᵏ`, once for
    /// all six faces: bounding `|Nₖ − bound Dₖ|` face by face was 1.2× slower on Figure 7 and
    /// entered 0.1% fewer boxes.)
    #[inline(always)]
    pub fn enters(&self, b: &Aabb, t_min: f64, t_max: f64) -> Option<(f64, f64)> {
        self.enters_with(b, t_min, t_max, &self.slack(t_min, t_max))
    }

    /// [`Rational::enters`] with the slack of the interval computed already
    /// ([`Rational::slack`]), as for all children of a union at once.
    #[inline(always)]
    pub fn enters_with(
        &self,
        b: &Aabb,
        t_min: f64,
        t_max: f64,
        slack: &Slack,
    ) -> Option<(f64, f64)> {
        if self.degree <= 1 {
            // Each face a linear inequality in `t`.
            self.faces(b, t_min, t_max, |_, _| 0.0)
        } else {
            self.faces(b, t_min, t_max, |j, bound| {
                slack.n[j] + bound.abs() * slack.d
            })
        }
    }

    /// The largest size the terms past the linear one reach over `(t_min, t_max)`, in `N` (each
    /// coordinate) and in `D` (none through one taper).
    #[inline]
    pub fn slack(&self, t_min: f64, t_max: f64) -> Slack {
        let mut slack = Slack {
            n: DVec3::ZERO,
            d: 0.0,
        };
        if self.degree <= 1 {
            return slack;
        }
        let reach = (t_min - self.c).abs().max((t_max - self.c).abs());
        let mut p = reach;
        for (n, d) in self.n[2..=self.degree].iter().zip(&self.d[2..]) {
            p *= reach;
            slack.n += n.abs() * p;
            slack.d += d.abs() * p;
        }
        slack
    }

    /// Where each face's inequality `c + k s + higher ≥ 0` (`s = t − c`, `W > 0`, from
    /// `min ≤ N / W` and `N / W ≤ max`) holds within `(t_min, t_max)`; `higher(j, bound)` is
    /// what the terms past the linear one of a face across the axis may add at most.
    #[inline(always)]
    fn faces(
        &self,
        b: &Aabb,
        t_min: f64,
        t_max: f64,
        higher: impl Fn(usize, f64) -> f64,
    ) -> Option<(f64, f64)> {
        let (mut lo, mut hi) = (t_min, t_max);
        for j in 0..3 {
            let cross = j != self.axis;
            let (w0, w1) = if cross {
                (self.d[0], self.d[1])
            } else {
                (1.0, 0.0)
            };
            for (bound, sign) in [(b.min[j], 1.0), (b.max[j], -1.0)] {
                if !bound.is_finite() {
                    // An infinite side holds everything, or (an empty box) nothing.
                    if bound * sign > 0.0 {
                        return None;
                    }
                    continue;
                }
                let mut c = sign * (self.n[0][j] - bound * w0);
                let k = sign * (self.n[1][j] - bound * w1);
                if cross {
                    c += higher(j, bound);
                }
                if k > 0.0 {
                    lo = lo.max(-c / k + self.c);
                } else if k < 0.0 {
                    hi = hi.min(-c / k + self.c);
                } else if c < 0.0 {
                    return None;
                }
            }
            if lo > hi {
                return None;
            }
        }
        Some((lo, hi))
    }
}

/// The straight `ray` over `(t0, t1)` through `warp`, in closed form in the child's frame, when
/// the warp is affine stages, one taper with a linear profile, and affine stages that keep its
/// axis, and the taper's profile is positive over the interval, and `below(axis)` (asked
/// first, before any arithmetic); `None` otherwise. A ray that is a coarse chord standing for
/// a curve above (it has a context or a radius) is not straight.
pub(crate) fn enter(
    warp: &WarpView,
    ray: &Ray,
    (t0, t1): (f64, f64),
    below: impl FnOnce(usize) -> bool,
) -> Option<Rational> {
    if ray.context != NO_CONTEXT || ray.radius != 0.0 {
        return None;
    }
    let (k, axis, profile) = warp.linear_taper()?;
    if !below(axis) {
        return None;
    }
    let (origin, dir) = warp.ray_into_stage(k, ray.origin, ray.dir);
    let r = rational(warp, (k, axis, profile), origin, dir);
    // Linear, so positive all along when at both ends.
    if !(r.denominator(t0) > 0.0 && r.denominator(t1) > 0.0) {
        return None;
    }
    Some(r)
}

/// The line `origin + t dir`, given in the frame of the taper of a warp of
/// [`WarpView::linear_taper`]'s form (`(k, axis, profile)`; see [`crate::warp::Warp::ray_into_stage`]), in
/// closed form in the child's frame: exact wherever the profile is positive along it.
fn rational(
    warp: &WarpView,
    (k, axis, profile): (usize, usize, Linear),
    origin: DVec3,
    dir: DVec3,
) -> Rational {
    let mut r = Rational::line(origin, dir, axis);
    r.taper(profile);
    for s in &warp.stages[k + 1..] {
        if let Stage::Affine(a) = s {
            r.map(&a.local_from_parent);
        }
    }
    r
}

/// The part of `(t0, t1)` where `ray` may be inside `child` (a box in the child's frame) below
/// `warp`, when the warp has [`WarpView::linear_taper`]'s form: the closed form of the ray's
/// line against the box, each face a linear inequality in `t`, so a ray that meets the
/// frustum's bounding box but not the frustum is not refined at all. For a coarse chord the box
/// grows by its radius as far as the warp's inverse may stretch it, so the curve it stands for
/// is clipped as safely; and by a margin, as the faces may be the object's, whose hits must
/// stay strictly inside. The interval unchanged for any other warp, or where the profile is
/// not positive near the ray; `None` when nothing of it can be inside.
// `!(r > 0)` is meant: it also refuses NaN.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub(crate) fn clip_to_child(
    warp: &WarpView,
    ray: &Ray,
    (t0, t1): (f64, f64),
    child: &Aabb,
) -> Option<(f64, f64)> {
    let Some(form @ (k, axis, profile)) = warp.linear_taper() else {
        return Some((t0, t1));
    };
    if !child.is_finite() || child.is_empty() {
        return Some((t0, t1));
    }
    // Where the ray is over the interval in the taper's frame, and how far from it the curve
    // a coarse chord stands for may be.
    let (origin, dir) = warp.ray_into_stage(k, ray.origin, ray.dir);
    let mut reach = ray.radius;
    for s in &warp.stages[..k] {
        if let Stage::Affine(a) = s {
            reach *= local_stretch(&a.local_from_parent);
        }
    }
    let (p0, p1) = (origin + dir * t0, origin + dir * t1);
    let (lo, hi) = (p0.min(p1) - reach, p0.max(p1) + reach);
    let radius = |w: f64| profile.a + profile.b * w;
    let r_min = radius(lo[axis]).min(radius(hi[axis]));
    if !(r_min > 0.0) {
        return Some((t0, t1));
    }
    if reach > 0.0 {
        // The inverse taper's Jacobian over that region, bounded by its Frobenius norm: 1 / r
        // across the axis, 1 along it, and the shear `u r′ / r²`.
        let far = lo.abs().max(hi.abs());
        let mut cross = far * far;
        cross[axis] = 0.0;
        let shear = cross.element_sum() * profile.b * profile.b / (r_min * r_min);
        reach *= (1.0 + (2.0 + shear) / (r_min * r_min)).sqrt();
        for s in &warp.stages[k + 1..] {
            if let Stage::Affine(a) = s {
                reach *= local_stretch(&a.local_from_parent);
            }
        }
    }
    let margin = 1e-6 * (child.max - child.min) + DVec3::splat(1e-9 + reach);
    let grown = Aabb {
        min: child.min - margin,
        max: child.max + margin,
    };
    let (ta, tb) = rational(warp, form, origin, dir).enters(&grown, t0, t1)?;
    // The interval's own rounding must not cut a face off either.
    let pad = rounding_margin(ta, tb);
    Some(((ta - pad).max(t0), (tb + pad).min(t1)))
}

/// How much wider than `(t0, t1)`, computed by [`Rational::enters`], an interval is taken, so
/// that its rounding cannot cut off a box's face (which may be the primitive's own).
#[inline]
pub(crate) fn rounding_margin(t0: f64, t1: f64) -> f64 {
    1e-7 * (t1 - t0) + 1e-12 * t0.abs().max(t1.abs())
}

/// The `t_error` of a hit found on a chord of a tapered ray, until the innermost taper above it
/// (in whose child frame ε was measured) turns ε into its error: the tapers above that one are
/// followed exactly, so they add none (as the levels above a coarse chord add none).
pub(crate) const CHORD_ERROR_PENDING: f64 = -1.0;

/// `t_error` once the taper this is called at has settled it: `chord` (its own chord error) if
/// the hit came from a chord directly below it, else what the levels below reported.
#[inline]
pub(crate) fn settled(t_error: f64, chord: impl FnOnce() -> f64) -> f64 {
    if t_error == CHORD_ERROR_PENDING {
        chord()
    } else {
        t_error
    }
}

/// A tapered ray as a traversal carries it down: the curve in the current frame, and in the
/// innermost taper's child frame, where ε is measured (`top`; `None` at that frame itself, so
/// that entering a taper copies the curve once, not twice).
#[derive(Clone, Copy, Debug)]
pub struct TaperedRay<'a> {
    pub(crate) local: Rational,
    top: Option<&'a Rational>,
    eps: f64,
}

impl<'a> TaperedRay<'a> {
    /// The ray at the taper's child, ε being measured there.
    pub(crate) fn new(top: Rational, eps: f64) -> TaperedRay<'a> {
        TaperedRay {
            local: top,
            top: None,
            eps,
        }
    }

    /// The curve in the innermost taper's child frame.
    #[inline]
    fn top(&self) -> &Rational {
        self.top.unwrap_or(&self.local)
    }

    /// The ray in the frame below an affine map that keeps the axis.
    #[inline]
    pub fn to_local(&self, m: &DAffine3) -> TaperedRay<'_> {
        TaperedRay {
            local: self.local.to_local(m),
            top: Some(self.top()),
            eps: self.eps,
        }
    }

    /// Before the ray goes through a nested taper: `(t_min, t_max)` narrowed to where it may
    /// be inside `b` (the T-node's box, in this frame), over which the taper's profile must be
    /// positive, and the curve taken about the middle of that, so that what the walk below asks
    /// is bounded tightly (see [`Rational::enters`]). `None`: it cannot be inside. The interval
    /// comes narrowed already to the box of the union's child above
    /// ([`crate::trace::traverse::TraceRay::within_box`]), most often this very box: the curve
    /// is taken about its middle and the box tested once, and only where that narrows it by
    /// half or more, about the new middle once again. (Not at an affine map: the union above
    /// tested the same box already, and taking the curve about a new middle there cost more
    /// than it saved.)
    #[inline]
    pub fn within(&mut self, b: &Aabb, t_min: f64, t_max: f64) -> Option<(f64, f64)> {
        let mid = 0.5 * (t_min + t_max);
        if mid.is_finite() {
            self.local.recentre(mid);
        }
        let (lo, hi) = self.local.enters(b, t_min, t_max)?;
        if self.local.degree <= 1 || hi - lo > 0.5 * (t_max - t_min) {
            // Exact already, or as tight as it gets.
            return Some((lo, hi));
        }
        self.local.recentre(0.5 * (lo + hi));
        self.local.enters(b, lo, hi)
    }

    /// The first hit below a nested warp of [`WarpView::linear_taper`]'s form about this ray's
    /// axis (its T-node's box `b`, in this frame), over `(t_min, t_max)`: the interval narrowed
    /// to the box ([`TaperedRay::within`]), the curve followed through the warp in closed form
    /// ([`Rational::through_warp`]), `child` walking the warp's child with it (ε now measured
    /// in its frame), and the hit's normal mapped back (`ANY`: not). `None` when the warp is not
    /// of that form here (the bounds cache marks the states where it is).
    pub(crate) fn through<const ANY: bool>(
        &self,
        b: &Aabb,
        warp: &WarpView,
        refine: &Refine,
        (t_min, t_max): (f64, f64),
        child: impl FnOnce(&TaperedRay, f64, f64) -> Option<Surface>,
    ) -> Option<Option<Surface>> {
        let mut below = TaperedRay::new(self.local, self.eps);
        let Some((t_min, t_max)) = below.within(b, t_min, t_max) else {
            return Some(None);
        };
        if !below.local.through_warp(warp, (t_min, t_max)) {
            return None;
        }
        let mid = 0.5 * (t_min + t_max);
        below.eps = refine.epsilon_below(self.eps, || {
            below.local.velocity(mid).length() / self.top().velocity(mid).length()
        });
        let Some(h) = child(&below, t_min, t_max) else {
            return Some(None);
        };
        if ANY {
            return Some(Some(h));
        }
        let p = below.local.at(h.t);
        let speed = || self.local.velocity(h.t).length();
        Some(Some(Surface {
            normal: warp.normal(p, h.normal),
            t_error: settled(h.t_error, || warp.chord_t_error(below.eps, speed(), p, 0.0)),
            ..h
        }))
    }

    /// The first hit on `shape` (inside `bounds`) within `(t_min, t_max)`, its `t` on the true
    /// curve, and the normal in this frame (`ANY`: any hit, its `t` as found on the chord). The
    /// part of the curve inside `bounds` is refined to ε front to back, and each segment
    /// within ε traced straight; a segment that is not, but whose tube (twice its midpoint's
    /// distance from the chord) cannot reach the shape, is dropped unrefined.
    // `!(lo < hi)` is meant: it also refuses NaN.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn first_hit<const ANY: bool>(
        &self,
        shape: &Shape,
        bounds: &Aabb,
        r: &Refine,
        (t_min, t_max): (f64, f64),
        stats: &mut RefineStats,
    ) -> Option<(f64, DVec3)> {
        let (ta, tb) = self.local.enters(bounds, t_min, t_max)?;
        // A little wider than the box, whose faces may be the primitive's: rounding of the
        // interval must not let a face slip out of it.
        let pad = rounding_margin(ta, tb);
        let (lo, hi) = ((ta - pad).max(t_min), (tb + pad).min(t_max));
        if !(lo < hi) {
            return None;
        }
        // A vertex: its `t`, its point in the taper's child frame (for ε), and in this one.
        let top = self.top();
        let vertex = |t: f64| (t, top.at(t), self.local.at(t));
        let mut pending = [(0.0, DVec3::ZERO, DVec3::ZERO, 0u32); MAX_SPLITS + 2];
        let last = vertex(hi);
        pending[0] = (last.0, last.1, last.2, 0);
        let mut len = 1;
        let mut a = vertex(lo);
        let (mut evaluations, mut kept, mut capped) = (2u64, 1u64, false);
        let max_depth = r.max_rounds.min(MAX_SPLITS as u32);
        let mut found = None;
        while len > 0 {
            len -= 1;
            let (bt, bc, bl, depth) = pending[len];
            let b = (bt, bc, bl);
            let t = 0.5 * (a.0 + b.0);
            let mc = top.at(t);
            evaluations += 1;
            if segment_distance(mc, a.1, b.1) <= self.eps && balanced(a.1, mc, b.1, self.eps) {
                kept += 1;
                let seg = segment_ray(
                    &Vertex {
                        t: a.0,
                        p: a.2,
                        gap: false,
                    },
                    &Vertex {
                        t: b.0,
                        p: b.2,
                        gap: false,
                    },
                );
                let (s0, s1) = (a.0.max(t_min), b.0.min(t_max));
                if let Some((th, n)) = shape.first_hit(&seg, s0, s1) {
                    found = Some(if ANY {
                        (th, n)
                    } else {
                        // Strictly inside the segment's range, as the shape's own hit was.
                        let span = (s1 - s0) * 1e-12;
                        let curve = |t: f64| self.local.at(t);
                        let t = crate::trace::refine::project(
                            &curve,
                            seg.at(th),
                            th,
                            s0 + span,
                            s1 - span,
                        );
                        (t, n)
                    });
                    break;
                }
                a = b;
            } else {
                // Twice the midpoint's distance from the chord bounds the curve's deviation,
                // as in lazy refinement: a segment whose tube cannot reach the shape is dropped.
                let ml = self.local.at(t);
                if !shape.near_segment(a.2, b.2, 2.0 * segment_distance(ml, a.2, b.2)) {
                    a = b;
                } else if depth >= max_depth {
                    // Not within ε at the cap: a gap, not traced (see `Vertex::gap`).
                    capped = true;
                    a = b;
                } else {
                    pending[len] = (bt, bc, bl, depth + 1);
                    pending[len + 1] = (t, mc, ml, depth + 1);
                    len += 2;
                }
            }
        }
        stats.polylines += 1;
        stats.points += kept;
        stats.evaluations += evaluations;
        stats.capped += u64::from(capped);
        found
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::transform::{keeps_axis, kept_axes, AffineMap, Axis};
    use crate::warp::barr::{Linear, Taper};
    use crate::warp::StageProfile;
    use glam::DMat3;

    /// A taper about y with affine stages around it, and a ray through it.
    fn case() -> (Vec<Stage<'static>>, Ray) {
        let before = AffineMap::new(DAffine3::from_translation(DVec3::new(0.1, -0.2, 0.05)))
            .expect("invertible");
        let after = AffineMap::new(
            DAffine3::from_scale(DVec3::new(0.5, 2.0, 0.5))
                * DAffine3::from_rotation_y(0.3)
                * DAffine3::from_translation(DVec3::new(0.2, 0.0, -0.1)),
        )
        .expect("invertible");
        let taper = Taper {
            axis: Axis::Y,
            profile: StageProfile::Linear(Linear { a: 1.0, b: -0.4 }),
        };
        let warp = vec![
            Stage::Affine(before),
            Stage::Taper(taper),
            Stage::Affine(after),
        ];
        let ray = Ray::new(DVec3::new(-2.0, -0.5, 0.3), DVec3::new(1.0, 0.4, -0.1));
        (warp, ray)
    }

    #[test]
    fn the_closed_form_is_the_warps_inverse() {
        let (warp, ray) = case();
        let view = WarpView::of(&warp);
        let r =
            enter(&view, &ray, (0.0, 3.0), |_| true).expect("a linear taper between affine stages");
        for i in 0..=30 {
            let t = 0.1 * i as f64;
            let want = view.inverse(ray.at(t));
            assert!(
                (r.at(t) - want).length() < 1e-12,
                "t {t}: {} vs {want}",
                r.at(t)
            );
        }
        // And below a further map that keeps the axis, exactly that map of it.
        let m = DAffine3::from_rotation_y(1.1) * DAffine3::from_scale(DVec3::new(3.0, 0.5, 3.0));
        let below = r.to_local(&m);
        for i in 0..=30 {
            let t = 0.1 * i as f64;
            let want = m.transform_point3(view.inverse(ray.at(t)));
            assert!((below.at(t) - want).length() < 1e-12, "t {t}");
        }
    }

    #[test]
    fn a_map_that_mixes_the_axis_in_is_refused() {
        assert!(keeps_axis(&DMat3::from_rotation_y(0.7), 1));
        assert!(!keeps_axis(&DMat3::from_rotation_x(0.7), 1));
        assert!(!keeps_axis(&DMat3::from_rotation_z(0.7), 1));
        assert_eq!(
            kept_axes(&DMat3::from_diagonal(DVec3::new(2.0, 3.0, 4.0))),
            0b111
        );
        assert_eq!(kept_axes(&DMat3::from_rotation_z(0.2)), 0b100);
        let (warp, ray) = case();
        let mut stages = warp;
        stages.push(Stage::Affine(
            AffineMap::new(DAffine3::from_rotation_x(0.2)).expect("invertible"),
        ));
        assert!(enter(&WarpView::of(&stages), &ray, (0.0, 3.0), |_| true).is_none());
    }

    #[test]
    fn boxes_are_entered_where_the_curve_is_inside_them() {
        let (warp, ray) = case();
        let view = WarpView::of(&warp);
        let r = enter(&view, &ray, (0.0, 3.0), |_| true).expect("tapered");
        let boxes = [
            Aabb::new(DVec3::new(-0.5, -0.5, -0.5), DVec3::new(0.5, 0.5, 0.5)),
            Aabb::new(DVec3::new(-3.0, -1.0, -0.2), DVec3::new(0.0, 0.3, 0.4)),
            Aabb::new(DVec3::new(0.2, 0.2, 0.2), DVec3::new(0.3, 0.3, 0.3)),
        ];
        for b in boxes {
            // Sampled finely: inside exactly between the entry and the exit.
            let got = r.enters(&b, 0.0, 3.0);
            let inside: Vec<f64> = (0..=30000)
                .map(|i| i as f64 * 1e-4)
                .filter(|&t| b.contains(view.inverse(ray.at(t))))
                .collect();
            match (got, inside.first(), inside.last()) {
                (None, None, None) => {}
                (Some((lo, hi)), Some(&first), Some(&last)) => {
                    assert!(
                        (lo - first).abs() < 2e-4 && (hi - last).abs() < 2e-4,
                        "{b:?}"
                    );
                }
                (got, first, last) => panic!("{b:?}: {got:?} against {first:?}..{last:?}"),
            }
        }
        assert!(r.enters(&Aabb::EMPTY, 0.0, 3.0).is_none());
        assert_eq!(r.enters(&Aabb::EVERYTHING, 0.0, 3.0), Some((0.0, 3.0)));
    }

    /// Two more linear tapers about y below [`case`]'s, each between maps that keep y, as the
    /// levels of Figure 7 nest them.
    fn nested() -> Vec<Vec<Stage<'static>>> {
        let level = |a: f64, b: f64, shift: DVec3, scale: f64| {
            vec![
                Stage::Affine(
                    AffineMap::new(
                        DAffine3::from_translation(shift)
                            * DAffine3::from_scale(DVec3::splat(scale)),
                    )
                    .expect("invertible"),
                ),
                Stage::Taper(Taper {
                    axis: Axis::Y,
                    profile: StageProfile::Linear(Linear { a, b }),
                }),
                Stage::Affine(AffineMap::new(DAffine3::from_rotation_y(0.4)).expect("invertible")),
            ]
        };
        vec![
            level(1.0, -0.4, DVec3::new(0.3, -0.2, 0.1), 0.8),
            level(1.1, 0.3, DVec3::new(-0.1, 0.25, 0.2), 0.6),
        ]
    }

    #[test]
    fn nested_tapers_are_followed_exactly() {
        let (warp, ray) = case();
        let outer = WarpView::of(&warp);
        let levels = nested();
        let (t0, t1) = (0.0, 3.0);
        let mut r = enter(&outer, &ray, (t0, t1), |_| true).expect("tapered");
        let truth = |t: f64, upto: usize| {
            levels[..upto]
                .iter()
                .fold(outer.inverse(ray.at(t)), |p, l| WarpView::of(l).inverse(p))
        };
        for (i, level) in levels.iter().enumerate() {
            let view = WarpView::of(level);
            assert_eq!(view.nested_taper_axes(), 0b010);
            assert!(r.through_warp(&view, (t0, t1)), "the same axis, kept");
            assert_eq!(r.degree(), i + 2);
            for j in 0..=30 {
                let t = 0.1 * j as f64;
                let want = truth(t, i + 1);
                assert!(
                    (r.at(t) - want).length() < 1e-11,
                    "level {i}, t {t}: {} vs {want}",
                    r.at(t)
                );
                // The derivative too, against a central difference.
                let h = 1e-6;
                let numeric = (truth(t + h, i + 1) - truth(t - h, i + 1)) / (2.0 * h);
                assert!((r.velocity(t) - numeric).length() < 1e-6 * numeric.length().max(1.0));
                // About another point, the same curve.
                assert!((r.about(1.7).at(t) - want).length() < 1e-11);
            }
        }
        // A taper about another axis, or a stage that mixes the axis in, is refused.
        let mut other = levels[0].clone();
        other[1] = Stage::Taper(Taper {
            axis: Axis::X,
            profile: StageProfile::Linear(Linear { a: 1.0, b: 0.2 }),
        });
        assert!(!{ r }.through_warp(&WarpView::of(&other), (t0, t1)));
        let mut mixed = levels[0].clone();
        mixed.insert(
            0,
            Stage::Affine(AffineMap::new(DAffine3::from_rotation_x(0.3)).expect("invertible")),
        );
        assert_eq!(WarpView::of(&mixed).nested_taper_axes(), 0);
        assert!(!{ r }.through_warp(&WarpView::of(&mixed), (t0, t1)));
    }

    /// Through as many tapers as a curve can follow, each between maps that keep the axis, as
    /// Figure 7's levels at its default depth: at every degree, the curve taken about another
    /// point is the same curve (the Taylor shift is written out per degree), and so is the curve
    /// below one more map.
    #[test]
    fn at_every_degree_the_curve_about_another_point_is_the_same_curve() {
        let (warp, ray) = case();
        let (t0, t1) = (0.0, 3.0);
        let mut r = enter(&WarpView::of(&warp), &ray, (t0, t1), |_| true).expect("tapered");
        let level = |i: usize| {
            let f = i as f64;
            vec![
                Stage::Affine(
                    AffineMap::new(
                        DAffine3::from_translation(DVec3::new(0.1 * f, -0.05, 0.02 * f))
                            * DAffine3::from_scale(DVec3::splat(0.9)),
                    )
                    .expect("invertible"),
                ),
                Stage::Taper(Taper {
                    axis: Axis::Y,
                    profile: StageProfile::Linear(Linear {
                        a: 1.0,
                        b: 0.05 * (f - 2.5),
                    }),
                }),
                Stage::Affine(
                    AffineMap::new(DAffine3::from_rotation_y(0.3 * f)).expect("invertible"),
                ),
            ]
        };
        let m = DAffine3::from_rotation_y(0.7) * DAffine3::from_scale(DVec3::new(1.5, 0.5, 1.5));
        let mut degrees = vec![r.degree()];
        for i in 0..MAX_TAPERS {
            if i > 0 {
                assert!(
                    r.through_warp(&WarpView::of(&level(i)), (t0, t1)),
                    "level {i}"
                );
                degrees.push(r.degree());
            }
            for c in [0.4, 1.7, 2.9] {
                let shifted = r.about(c);
                for j in 0..=30 {
                    let t = t0 + (t1 - t0) * j as f64 / 30.0;
                    let (want, got) = (r.at(t), shifted.at(t));
                    assert!(
                        (want - got).length() < 1e-10 * want.length().max(1.0),
                        "degree {}, about {c}, t {t}: {got} vs {want}",
                        r.degree()
                    );
                    let (want, got) = (m.transform_point3(want), shifted.to_local(&m).at(t));
                    assert!((want - got).length() < 1e-10 * want.length().max(1.0));
                }
            }
        }
        assert_eq!(degrees, (1..=MAX_TAPERS).collect::<Vec<_>>());
        // Past the most it can follow, it refuses.
        assert!(!r.through_warp(&WarpView::of(&level(MAX_TAPERS)), (t0, t1)));
    }

    #[test]
    fn below_nested_tapers_boxes_are_entered_wherever_the_curve_is_inside_them() {
        let (warp, ray) = case();
        let outer = WarpView::of(&warp);
        let levels = nested();
        let (t0, t1) = (0.0, 3.0);
        let mut r = enter(&outer, &ray, (t0, t1), |_| true).expect("tapered");
        for l in &levels {
            assert!(r.through_warp(&WarpView::of(l), (t0, t1)), "nested");
        }
        // About the middle, as a walk takes it (`TaperedRay::within`).
        r.recentre(0.5 * (t0 + t1));
        let ray = TaperedRay::new(r, 1e-5);
        let mut rng = 5u64;
        let samples: Vec<(f64, DVec3)> = (0..=30000)
            .map(|i| {
                let t = t0 + (t1 - t0) * i as f64 / 30000.0;
                (t, r.at(t))
            })
            .collect();
        let (mut met, mut tight) = (0, 0);
        for _ in 0..300 {
            // Boxes of all sizes about points of the curve and beside it.
            let (_, p) = samples[(lcg(&mut rng) * 30000.0) as usize];
            let centre = p + (DVec3::new(lcg(&mut rng), lcg(&mut rng), lcg(&mut rng)) - 0.5) * 0.5;
            let half = DVec3::new(lcg(&mut rng), lcg(&mut rng), lcg(&mut rng)) * 0.4 + 0.01;
            let b = Aabb::new(centre - half, centre + half);
            let inside: Vec<f64> = samples
                .iter()
                .filter(|(_, q)| b.contains(*q))
                .map(|&(t, _)| t)
                .collect();
            let got = r.enters(&b, t0, t1);
            let narrowed = { ray }.within(&b, t0, t1);
            for got in [got, narrowed] {
                match (got, inside.first(), inside.last()) {
                    (_, None, None) => {}
                    (Some((lo, hi)), Some(&first), Some(&last)) => {
                        assert!(
                            lo <= first && last <= hi,
                            "{b:?}: {lo}..{hi} against {first}..{last}"
                        );
                    }
                    (got, first, last) => {
                        panic!("{b:?}: {got:?} against {first:?}..{last:?}")
                    }
                }
            }
            if let (Some((lo, hi)), Some(&first), Some(&last)) =
                (narrowed, inside.first(), inside.last())
            {
                met += 1;
                // Narrowed about its middle, the interval is within a few percent of the truth.
                if hi - lo <= 1.05 * (last - first) + 2e-4 {
                    tight += 1;
                }
            }
        }
        assert!(met > 50 && tight * 10 > met * 9, "met {met}, tight {tight}");
    }

    /// A small deterministic generator (the tests need no crate for it).
    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn a_linear_taper_bounds_its_child_by_the_corners_images() {
        let (warp, _) = case();
        let view = WarpView::of(&warp);
        let child = Aabb::new(DVec3::new(-0.8, -1.0, -0.6), DVec3::new(0.7, 1.0, 0.9));
        let b = view.bounds(&child, 16).expect("valid");
        // Every point of the box maps inside, and the box is as tight as its corners.
        let mut seen = Aabb::EMPTY;
        let mut rng = 7u64;
        for _ in 0..20000 {
            let u = DVec3::new(lcg(&mut rng), lcg(&mut rng), lcg(&mut rng));
            let q = view.forward(child.min + u * (child.max - child.min));
            assert!(b.contains(q), "{q} outside {b:?}");
            seen.include(q);
        }
        for i in 0..8 {
            seen.include(view.forward(child.corner(i)));
        }
        assert!(
            (b.min - seen.min).abs().max_element() < 1e-9,
            "{b:?} vs {seen:?}"
        );
        assert!(
            (b.max - seen.max).abs().max_element() < 1e-9,
            "{b:?} vs {seen:?}"
        );
        // A rotation that mixes the axis in, between the taper and the child: sampled bounds,
        // which hold all the same.
        let mut mixed = warp.clone();
        mixed.push(Stage::Affine(
            AffineMap::new(DAffine3::from_rotation_x(0.5)).expect("invertible"),
        ));
        let view = WarpView::of(&mixed);
        assert!(view.linear_taper().is_none());
        let b = view.bounds(&child, 16).expect("valid");
        for _ in 0..20000 {
            let u = DVec3::new(lcg(&mut rng), lcg(&mut rng), lcg(&mut rng));
            assert!(b.contains(view.forward(child.min + u * (child.max - child.min))));
        }
    }

    #[test]
    fn the_clip_to_the_child_keeps_every_t_whose_curve_may_be_inside() {
        let (warp, _) = case();
        let child = Aabb::new(DVec3::new(-0.3, -0.4, -0.2), DVec3::new(0.25, 0.3, 0.35));
        clip_keeps_what_may_be_inside(&warp, &child);
        // A strong taper alone, its child where the radius is small: the inverse stretches
        // most there.
        let strong = [Stage::Taper(Taper {
            axis: Axis::Y,
            profile: StageProfile::Linear(Linear { a: 1.0, b: -0.8 }),
        })];
        let child = Aabb::new(DVec3::new(-0.5, 0.5, -0.4), DVec3::new(0.6, 0.9, 0.5));
        clip_keeps_what_may_be_inside(&strong, &child);
        // Any other warp: the interval as it was.
        let mut mixed = warp.clone();
        mixed.push(Stage::Affine(
            AffineMap::new(DAffine3::from_rotation_x(0.5)).expect("invertible"),
        ));
        let ray = Ray::new(DVec3::new(5.0, 5.0, 5.0), DVec3::ONE);
        assert_eq!(
            clip_to_child(&WarpView::of(&mixed), &ray, (0.0, 1.0), &child),
            Some((0.0, 1.0))
        );
    }

    /// Random rays, half of them with a radius, against `child` below `warp`: every `t` at which
    /// a point within the radius maps inside the child is in the clipped interval.
    fn clip_keeps_what_may_be_inside(warp: &[Stage], child: &Aabb) {
        let view = WarpView::of(warp);
        let mut rng = 11u64;
        let (mut narrowed, mut dropped) = (0, 0);
        for i in 0..400 {
            let origin = DVec3::new(-2.0, -1.0, -1.0)
                + 2.0 * DVec3::new(lcg(&mut rng), lcg(&mut rng), lcg(&mut rng));
            let aim = DVec3::new(lcg(&mut rng), lcg(&mut rng), lcg(&mut rng)) - 0.5;
            let mut ray = Ray::new(origin, aim - origin);
            // Half the rays stand for a curve within a radius of them (coarse chords).
            let radius = if i % 2 == 0 {
                0.0
            } else {
                0.05 * lcg(&mut rng)
            };
            ray.radius = radius;
            let (t0, t1) = (0.0, 1.5);
            let got = clip_to_child(&view, &ray, (t0, t1), child);
            match got {
                None => dropped += 1,
                Some((a, b)) if b - a < t1 - t0 => narrowed += 1,
                _ => {}
            }
            for j in 0..=1500 {
                let t = t0 + (t1 - t0) * j as f64 / 1500.0;
                for _ in 0..4 {
                    let dir = DVec3::new(lcg(&mut rng), lcg(&mut rng), lcg(&mut rng)) - 0.5;
                    let p = ray.at(t) + dir.normalize_or_zero() * radius;
                    if child.contains(view.inverse(p)) {
                        let (a, b) =
                            got.unwrap_or_else(|| panic!("ray {i}: t {t} inside, clip dropped it"));
                        assert!(
                            a <= t && t <= b,
                            "ray {i}: t {t} inside, clip kept {a}..{b}"
                        );
                    }
                }
            }
        }
        // It does cut: most rays miss so small a child, and the rest are narrowed.
        assert!(
            dropped > 100 && narrowed > 20,
            "dropped {dropped}, narrowed {narrowed}"
        );
    }
}
