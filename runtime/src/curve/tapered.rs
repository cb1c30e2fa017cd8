//! Straight rays through a linear taper, in closed form. Below a T-node whose only nonlinear
//! stage is a taper with a linear profile `r(w) = a + b w`, a straight ray's inverse image is a
//! rational curve of degree one: along the axis `w(t)` is linear in `t`, and across it
//! `u(t) = (u₀ + u₁ t) / D(t)` and `v(t)` likewise, with `D(t) = r(w(t))` linear too. An affine
//! map that keeps the axis apart from the other two (its matrix block-diagonal: translations,
//! scales, rotations about the axis) keeps that form, so below such maps the curve is still
//! known exactly, and where it is inside a box is a few linear inequalities in `t`: as exact as
//! a slab test, and nearly as cheap.
//!
//! Such a subtree (the bounds cache marks the states whose whole subtree keeps an axis) is
//! walked once with a [`TaperedRay`]: boxes are tested exactly, nothing is refined on the way
//! down, and only at a primitive is the curve refined to ε, over the part of it inside the
//! primitive's box, each point in closed form — no inverse evaluated, no tube query.
//! Refinement measures ε in the taper's child frame, with the midpoint test lazy refinement
//! uses, so a hit is as near the true curve as one found the general way.

use crate::curve::nonlinear::Linear;
use crate::curve::refine::{balanced, segment_distance, segment_ray, Refine, RefineStats, Vertex};
use crate::curve::warp::{Stage, WarpView};
use crate::geometry::bounds::Aabb;
use crate::geometry::primitive::Shape;
use crate::geometry::ray::{Ray, NO_CONTEXT};
use crate::geometry::transform::local_stretch;
use glam::{DAffine3, DVec3};

/// Deepest split of a primitive's part of a tapered ray (the pending stack holds one vertex a
/// level): past it, or past [`Refine::max_rounds`], a segment is a gap, as in lazy refinement.
const MAX_SPLITS: usize = 40;

/// A straight ray's inverse image through a linear taper about `axis`, in some frame below it:
/// coordinate `axis` is `n0 + n1 t`, the other two `(n0 + n1 t) / (d0 + d1 t)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rational {
    n0: DVec3,
    n1: DVec3,
    d0: f64,
    d1: f64,
    axis: usize,
}

impl Rational {
    #[inline]
    fn denominator(&self, t: f64) -> f64 {
        self.d0 + self.d1 * t
    }

    /// The curve's point at `t`.
    #[inline]
    pub fn at(&self, t: f64) -> DVec3 {
        let n = self.n0 + self.n1 * t;
        let mut p = n / self.denominator(t);
        p[self.axis] = n[self.axis];
        p
    }

    /// The taper's axis (`0..3`).
    #[inline]
    pub fn axis(&self) -> usize {
        self.axis
    }

    /// The curve's derivative at `t`: `n₁` along the axis, `(n₁ D − N D′) / D²` across it.
    #[inline]
    pub fn velocity(&self, t: f64) -> DVec3 {
        let d = self.denominator(t);
        let n = self.n0 + self.n1 * t;
        let mut v = (self.n1 * d - n * self.d1) / (d * d);
        v[self.axis] = self.n1[self.axis];
        v
    }

    /// The curve in the frame below an affine map (parent → child) that keeps the axis (see
    /// [`crate::geometry::transform::keeps_axis`]): exact, as the map mixes only coordinates
    /// over the same denominator.
    #[inline]
    pub fn to_local(&self, m: &DAffine3) -> Rational {
        let (mut w0, mut w1) = (DVec3::splat(self.d0), DVec3::splat(self.d1));
        w0[self.axis] = 1.0;
        w1[self.axis] = 0.0;
        Rational {
            n0: m.matrix3 * self.n0 + m.translation * w0,
            n1: m.matrix3 * self.n1 + m.translation * w1,
            ..*self
        }
    }

    /// Where the curve is inside `b` within `(t_min, t_max)` (the denominator being positive
    /// there): each face is a linear inequality in `t`.
    #[inline]
    pub fn enters(&self, b: &Aabb, t_min: f64, t_max: f64) -> Option<(f64, f64)> {
        let (mut lo, mut hi) = (t_min, t_max);
        for j in 0..3 {
            let (w0, w1) = if j == self.axis {
                (1.0, 0.0)
            } else {
                (self.d0, self.d1)
            };
            // min ≤ N / W and N / W ≤ max, as `c + k t ≥ 0` with `W > 0`.
            for (bound, sign) in [(b.min[j], 1.0), (b.max[j], -1.0)] {
                if !bound.is_finite() {
                    // An infinite side holds everything, or (an empty box) nothing.
                    if bound * sign > 0.0 {
                        return None;
                    }
                    continue;
                }
                let c = sign * (self.n0[j] - bound * w0);
                let k = sign * (self.n1[j] - bound * w1);
                if k > 0.0 {
                    lo = lo.max(-c / k);
                } else if k < 0.0 {
                    hi = hi.min(-c / k);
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
/// [`WarpView::linear_taper`]'s form (`(k, axis, profile)`; see [`crate::curve::warp::Warp::ray_into_stage`]), in
/// closed form in the child's frame: exact wherever the profile is positive along it.
fn rational(
    warp: &WarpView,
    (k, axis, profile): (usize, usize, Linear),
    origin: DVec3,
    dir: DVec3,
) -> Rational {
    let mut r = Rational {
        n0: origin,
        n1: dir,
        d0: profile.a + profile.b * origin[axis],
        d1: profile.b * dir[axis],
        axis,
    };
    for s in &warp.stages[k + 1..] {
        if let Stage::Affine(a) = s {
            r = r.to_local(&a.local_from_parent);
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
    let pad = 1e-7 * (tb - ta) + 1e-12 * ta.abs().max(tb.abs());
    Some(((ta - pad).max(t0), (tb + pad).min(t1)))
}

/// A tapered ray as a traversal carries it down: the curve in the current frame, and in the
/// taper's child frame, where ε is measured.
#[derive(Clone, Copy, Debug)]
pub struct TaperedRay<'a> {
    pub(crate) local: Rational,
    top: &'a Rational,
    eps: f64,
}

impl<'a> TaperedRay<'a> {
    /// The ray at the taper's child, ε being measured there.
    pub(crate) fn new(top: &'a Rational, eps: f64) -> TaperedRay<'a> {
        TaperedRay {
            local: *top,
            top,
            eps,
        }
    }

    /// The ray in the frame below an affine map that keeps the axis.
    #[inline]
    pub fn to_local(&self, m: &DAffine3) -> TaperedRay<'a> {
        TaperedRay {
            local: self.local.to_local(m),
            ..*self
        }
    }

    /// The first hit on `shape` (inside `bounds`) within `(t_min, t_max)`, its `t` on the true
    /// curve, and the normal in this frame (`ANY`: any hit, its `t` as found on the chord). The
    /// part of the curve inside `bounds` is refined to ε front to back, and each segment
    /// within ε traced straight.
    // `!(lo < hi)` is meant: it also refuses NaN.
    #[allow(clippy::too_many_arguments, clippy::neg_cmp_op_on_partial_ord)]
    pub fn first_hit<const ANY: bool>(
        &self,
        shape: &Shape,
        bounds: &Aabb,
        r: &Refine,
        t_min: f64,
        t_max: f64,
        stats: &mut RefineStats,
    ) -> Option<(f64, DVec3)> {
        let (ta, tb) = self.local.enters(bounds, t_min, t_max)?;
        // A little wider than the box, whose faces may be the primitive's: rounding of the
        // interval must not let a face slip out of it.
        let pad = 1e-7 * (tb - ta) + 1e-12 * ta.abs().max(tb.abs());
        let (lo, hi) = ((ta - pad).max(t_min), (tb + pad).min(t_max));
        if !(lo < hi) {
            return None;
        }
        // A vertex: its `t`, its point in the taper's child frame (for ε), and in this one.
        let vertex = |t: f64| (t, self.top.at(t), self.local.at(t));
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
            let mc = self.top.at(t);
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
                        let t = crate::curve::refine::project(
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
            } else if depth >= max_depth {
                // Not within ε at the cap: a gap, not traced (see `Vertex::gap`).
                capped = true;
                a = b;
            } else {
                pending[len] = (bt, bc, bl, depth + 1);
                pending[len + 1] = (t, mc, self.local.at(t), depth + 1);
                len += 2;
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
    use crate::curve::nonlinear::{Linear, Taper};
    use crate::curve::warp::StageProfile;
    use crate::geometry::transform::{keeps_axis, kept_axes, AffineMap, Axis};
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
            let got = clip_to_child(&view, &ray, (t0, t1), &child);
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
