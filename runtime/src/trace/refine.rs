//! Adaptive refinement of curved rays (paper §4.1). Below a nonlinear T-node the
//! ray is a curve `t ↦ F⁻¹(ray(t))`; it is kept as a polyline whose vertices carry their world
//! `t`. New vertices are always evaluated exactly through the curve (the whole chain of
//! inverses), never interpolated from a coarser polyline.
//!
//! Two tests decide where to split. The paper's: for each triple of consecutive vertices, the
//! height of the middle one above the chord of the outer two must be ≤ ε. It has known blind
//! spots: a ray parallel to a twist axis sampled once per turn is never refined (every vertex
//! lies on one line), and a ray through the twist axis whose middle sample is on the axis has
//! height 0. Ours (`Method::Guarded`) adds what closes them: at least one initial segment per
//! π/4 of rotation the map applies along the ray, and every segment's own midpoint tested
//! against its chord (the paper's test on the triple a split would make, so no vertex is
//! evaluated and thrown away but the last midpoint of each final segment). Both stop at caps
//! on points and on split depth, which are counted.

use crate::geometry::ray::Ray;
pub use crate::graph::options::{Method, Refine, Strategy, Unit, DEFAULT_EPSILON};
use glam::DVec3;

/// A vertex of a curved ray: its world ray parameter and its point in the local frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex {
    pub t: f64,
    pub p: DVec3,
    /// The segment that ends here stopped at a cap before meeting ε (the curve may jump
    /// there: a bend's inverse across its branch cut): it is not traced, so it gives no hit
    /// that is not on the object.
    pub gap: bool,
}

impl Vertex {
    /// The curve's vertex at `t`.
    #[inline]
    pub fn at(curve: &dyn Fn(f64) -> DVec3, t: f64) -> Vertex {
        Vertex {
            t,
            p: curve(t),
            gap: false,
        }
    }
}

/// What refinement did, for statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RefineStats {
    pub polylines: u64,
    /// Vertices kept (up front: the polylines'; lazy: the ends of the segments traced).
    pub points: u64,
    /// Points of the curves evaluated, kept or not: the work.
    pub evaluations: u64,
    /// Polylines that stopped at the point cap or the round cap before meeting ε.
    pub capped: u64,
    /// Pieces of rays traced straight through the rigid part of a bend, beyond its region.
    pub rigid_pieces: u64,
    /// Rays traced through a linear taper in closed form (their primitives' refinements are
    /// counted as polylines).
    pub tapered: u64,
    /// Nested linear tapers such rays went through in closed form too.
    pub nested_tapers: u64,
    /// Curved rays through a linear taper that its closed form showed cannot meet the child
    /// (`tapered::clip_to_child`): not refined at all.
    pub frustum_misses: u64,
}

impl RefineStats {
    pub fn add(&mut self, o: &RefineStats) {
        self.polylines += o.polylines;
        self.points += o.points;
        self.evaluations += o.evaluations;
        self.capped += o.capped;
        self.rigid_pieces += o.rigid_pieces;
        self.tapered += o.tapered;
        self.nested_tapers += o.nested_tapers;
        self.frustum_misses += o.frustum_misses;
    }
}

/// Initial segments for a map that turns the ray by `radians` in all: one per π/4 (for a twist
/// of rate k over Δw, ⌈4|k|Δw/π⌉).
pub fn rotation_segments(radians: f64) -> usize {
    let n = (radians.abs() / std::f64::consts::FRAC_PI_4).ceil();
    if n.is_finite() {
        (n as usize).max(1)
    } else {
        1
    }
}

/// Distance from `q` to the segment `ab`.
pub fn segment_distance(q: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let l2 = ab.length_squared();
    if l2 == 0.0 {
        return (q - a).length();
    }
    let s = ((q - a).dot(ab) / l2).clamp(0.0, 1.0);
    (q - (a + ab * s)).length()
}

/// Distance from `q` to the line through `a` and `b`: the height of the triangle (paper).
fn line_distance(q: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let l = ab.length();
    if l == 0.0 {
        return (q - a).length();
    }
    (q - a).cross(ab).length() / l
}

/// The world `t` of the curve point nearest to `p`, a point found on the chord of the segment
/// over `[lo, hi]` near parameter `t`. A chord's linear parameter is not the curve's (the
/// inverse image's speed varies), so a hit's `t` is corrected by two Newton steps on the true
/// curve: what is left is the polyline's geometric error, ε, not its parametric error.
pub(crate) fn project(curve: &dyn Fn(f64) -> DVec3, p: DVec3, t: f64, lo: f64, hi: f64) -> f64 {
    let mut t = t;
    let h = 1e-6 * (hi - lo);
    for _ in 0..2 {
        let c = curve(t);
        let d = (curve(t + h) - curve(t - h)) / (2.0 * h);
        let l2 = d.length_squared();
        if l2 == 0.0 || !l2.is_finite() {
            break;
        }
        t = (t - (c - p).dot(d) / l2).clamp(lo, hi);
    }
    t
}

/// Working memory of [`refine`], reused from ray to ray so refining allocates nothing once
/// warm.
#[derive(Clone, Debug, Default)]
pub struct RefineScratch {
    next: Vec<Vertex>,
    split: Vec<bool>,
    /// Right ends of the segments still to test, with their split depth (ours).
    pending: Vec<(Vertex, u32)>,
}

/// Refines the curve over `[t0, t1]` into `out` (cleared first), starting from `initial`
/// segments.
pub fn refine(
    curve: &dyn Fn(f64) -> DVec3,
    (t0, t1): (f64, f64),
    initial: usize,
    r: &Refine,
    out: &mut Vec<Vertex>,
    scratch: &mut RefineScratch,
    stats: &mut RefineStats,
) {
    out.clear();
    let n = initial.clamp(1, r.max_points.saturating_sub(1).max(1));
    let at = |i: usize| {
        let t = if i == n {
            t1
        } else {
            t0 + (t1 - t0) * i as f64 / n as f64
        };
        Vertex::at(curve, t)
    };
    let (capped, evaluations) = match r.method {
        Method::Paper => {
            out.extend((0..=n).map(at));
            let capped = paper_rounds(curve, r, out, scratch);
            if capped {
                mark_gaps(r.epsilon, out);
            }
            (capped, out.len())
        }
        Method::Guarded => {
            out.push(at(0));
            let pending = &mut scratch.pending;
            pending.clear();
            pending.extend((1..=n).rev().map(|i| (at(i), 0)));
            midpoint_splits(curve, r, out, pending)
        }
    };
    stats.evaluations += evaluations as u64;
    stats.polylines += 1;
    stats.points += out.len() as u64;
    stats.capped += u64::from(capped);
}

/// The paper's rounds: every vertex whose height above the chord of its neighbours exceeds ε
/// splits both its segments, until none does. Returns whether a cap stopped it.
fn paper_rounds(
    curve: &dyn Fn(f64) -> DVec3,
    r: &Refine,
    out: &mut Vec<Vertex>,
    scratch: &mut RefineScratch,
) -> bool {
    let RefineScratch { next, split, .. } = scratch;
    for _round in 0..r.max_rounds {
        split.clear();
        split.resize(out.len(), false);
        let mut any = false;
        for i in 0..out.len().saturating_sub(2) {
            if line_distance(out[i + 1].p, out[i].p, out[i + 2].p) > r.epsilon {
                split[i] = true;
                split[i + 1] = true;
                any = true;
            }
        }
        if !any {
            return false;
        }
        let extra = split.iter().filter(|s| **s).count();
        if out.len() + extra > r.max_points {
            return true;
        }
        next.clear();
        for i in 0..out.len() {
            next.push(out[i]);
            if i + 1 < out.len() && split[i] {
                let t = 0.5 * (out[i].t + out[i + 1].t);
                next.push(Vertex::at(curve, t));
            }
        }
        std::mem::swap(out, next);
    }
    true
}

/// The straight ray in the child's frame along polyline segment `a → b`: its parameter is the
/// world `t`, so hits below report world `t` directly.
#[inline]
pub fn segment_ray(a: &Vertex, b: &Vertex) -> Ray {
    let d = (b.p - a.p) / (b.t - a.t);
    Ray::new(a.p - d * a.t, d)
}

/// Whether a segment's midpoint `m` lies near the middle of its chord `a → b`, not at one end:
/// the halves of a smooth curve that turns little are about half the chord each, while across a
/// jump (a bend's inverse at its branch cut) the midpoint is at one end and lies on the chord
/// all the same. A segment that is not balanced is split further, and where it never is, it
/// becomes a gap.
#[inline]
pub fn balanced(a: DVec3, m: DVec3, b: DVec3, slack: f64) -> bool {
    (m - a).length().max((b - m).length()) <= 0.9 * (b - a).length() + slack
}

/// After the paper's rounds stopped at a cap: both segments of every vertex still above the
/// chord of its neighbours are gaps.
fn mark_gaps(eps: f64, out: &mut [Vertex]) {
    for i in 0..out.len().saturating_sub(2) {
        if line_distance(out[i + 1].p, out[i].p, out[i + 2].p) > eps {
            out[i + 1].gap = true;
            out[i + 2].gap = true;
        }
    }
}

/// Ours: each segment's own midpoint, evaluated exactly, is tested against its chord (the
/// paper's test on the triple the split would make); a segment that fails is split there and
/// both halves are tested in turn, depth first, so the output stays ordered by `t`. Returns
/// whether a cap stopped a split, and the points evaluated.
fn midpoint_splits(
    curve: &dyn Fn(f64) -> DVec3,
    r: &Refine,
    out: &mut Vec<Vertex>,
    pending: &mut Vec<(Vertex, u32)>,
) -> (bool, usize) {
    let mut capped = false;
    let mut evaluations = 1 + pending.len();
    while let Some((b, depth)) = pending.pop() {
        evaluations += 1;
        let a = *out.last().expect("the first vertex is pushed first");
        let t = 0.5 * (a.t + b.t);
        let m = Vertex::at(curve, t);
        if segment_distance(m.p, a.p, b.p) <= r.epsilon && balanced(a.p, m.p, b.p, r.epsilon) {
            out.push(b);
        } else if depth >= r.max_rounds || out.len() + pending.len() + 2 > r.max_points {
            capped = true;
            out.push(Vertex { gap: true, ..b });
        } else {
            pending.push((b, depth + 1));
            pending.push((m, depth + 1));
        }
    }
    (capped, evaluations)
}

/// The largest distance between the curve and the polyline segment covering the same `t`,
/// over `samples` points per segment: the error a hit found on the polyline can have.
pub fn polyline_error(curve: &dyn Fn(f64) -> DVec3, poly: &[Vertex], samples: usize) -> f64 {
    let mut worst = 0.0f64;
    for w in poly.windows(2) {
        for k in 1..samples {
            let t = w[0].t + (w[1].t - w[0].t) * k as f64 / samples as f64;
            worst = worst.max(segment_distance(curve(t), w[0].p, w[1].p));
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::transform::Axis;
    use crate::warp::barr::{Linear, Twist};

    fn run(
        curve: &dyn Fn(f64) -> DVec3,
        t0: f64,
        t1: f64,
        initial: usize,
        method: Method,
        eps: f64,
    ) -> (Vec<Vertex>, RefineStats) {
        let r = Refine {
            epsilon: eps,
            method,
            ..Refine::default()
        };
        let (mut out, mut scratch, mut stats) =
            (vec![], RefineScratch::default(), RefineStats::default());
        refine(
            curve,
            (t0, t1),
            initial,
            &r,
            &mut out,
            &mut scratch,
            &mut stats,
        );
        (out, stats)
    }

    fn twist(turns_per_unit: f64) -> Twist<Linear> {
        Twist {
            axis: Axis::Z,
            profile: Linear {
                a: 0.0,
                b: std::f64::consts::TAU * turns_per_unit,
            },
        }
    }

    /// A ray parallel to the twist axis, sampled once per turn: every sample lies on one line,
    /// so the paper's test never refines it and the polyline misses the helix by its diameter.
    #[test]
    fn axis_parallel_ray_sampled_once_per_turn() {
        let tw = twist(1.0);
        let curve = |t: f64| tw.inverse(DVec3::new(0.3, 0.0, t));
        let (paper, _) = run(&curve, 0.0, 2.0, 2, Method::Paper, 1e-5);
        let paper_err = polyline_error(&curve, &paper, 64);
        assert_eq!(paper.len(), 3, "the paper's test saw nothing to refine");
        assert!(
            (paper_err - 0.6).abs() < 0.01,
            "error {paper_err}: the helix diameter"
        );
        let rotation = tw.profile.b * 2.0;
        let (ours, _) = run(
            &curve,
            0.0,
            2.0,
            rotation_segments(rotation),
            Method::Guarded,
            1e-5,
        );
        let our_err = polyline_error(&curve, &ours, 64);
        assert!(our_err <= 1.5e-5, "our error {our_err}");
    }

    /// A ray through the twist axis whose middle sample is on the axis: height 0 there.
    #[test]
    fn ray_through_the_axis_with_the_middle_sample_on_it() {
        // Half a turn across a unit box, the ray crossing the axis at its middle.
        // A full turn across a unit box: the ends map to opposite points, the middle to the
        // axis, all three on one line.
        let tw = twist(1.0);
        let curve = |t: f64| tw.inverse(DVec3::new(t, 0.0, t));
        let (paper, _) = run(&curve, -0.5, 0.5, 2, Method::Paper, 1e-5);
        let paper_err = polyline_error(&curve, &paper, 200);
        assert_eq!(paper.len(), 3, "the paper's test saw nothing to refine");
        assert!(paper_err > 0.2, "error {paper_err}");
        let (ours, _) = run(
            &curve,
            -0.5,
            0.5,
            rotation_segments(tw.profile.b),
            Method::Guarded,
            1e-5,
        );
        assert!(polyline_error(&curve, &ours, 200) <= 1.5e-5);
    }

    /// An S-shaped local curve whose samples all lie on its chord.
    #[test]
    fn s_shaped_curve_with_samples_on_the_chord() {
        let curve = |t: f64| DVec3::new(t, 0.2 * (std::f64::consts::TAU * t).sin(), 0.0);
        let (paper, _) = run(&curve, 0.0, 1.0, 2, Method::Paper, 1e-5);
        assert!(polyline_error(&curve, &paper, 200) > 0.19);
        let (ours, _) = run(&curve, 0.0, 1.0, 2, Method::Guarded, 1e-5);
        assert!(polyline_error(&curve, &ours, 200) <= 1.5e-5);
    }

    /// Random rays through twists of up to 4π: our polylines stay within 1.5 ε of the curve,
    /// and cost about what the design measured (points ∝ ε^-1/2).
    #[test]
    fn random_rays_stay_within_the_error_bound() {
        let mut s = 5u64;
        let mut unit = || {
            s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
            (crate::expr::mix64(s) >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut points = [0u64; 2];
        for _ in 0..200 {
            let tw = twist(unit() * 2.0);
            // Across a unit box along the axis: up to two turns, 4π.
            let o = DVec3::new(unit() - 0.5, unit() - 0.5, -0.5);
            let d = DVec3::new(unit() - 0.5, unit() - 0.5, 1.0);
            let curve = |t: f64| tw.inverse(o + d * t);
            for (k, eps) in [1e-4, 1e-6].into_iter().enumerate() {
                let n = rotation_segments(tw.profile.b * d.z);
                let (ours, stats) = run(&curve, 0.0, 1.0, n, Method::Guarded, eps);
                let err = polyline_error(&curve, &ours, 32);
                assert!(err <= 1.5 * eps, "error {err} at ε {eps}");
                assert_eq!(
                    stats.capped, 0,
                    "capped at {} points, twist {} o {o} d {d} eps {eps}",
                    stats.points, tw.profile.b
                );
                points[k] += stats.points;
            }
        }
        // 100× finer ε: about 10× the points.
        let ratio = points[1] as f64 / points[0] as f64;
        assert!(ratio > 6.0 && ratio < 14.0, "points grew by {ratio}");
    }

    #[test]
    fn caps_are_counted_not_silent() {
        let curve = |t: f64| DVec3::new(t, (t * 1000.0).sin(), 0.0);
        let r = Refine {
            epsilon: 1e-9,
            max_points: 64,
            ..Refine::default()
        };
        let (mut out, mut scratch, mut stats) =
            (vec![], RefineScratch::default(), RefineStats::default());
        refine(
            &curve,
            (0.0, 1.0),
            1,
            &r,
            &mut out,
            &mut scratch,
            &mut stats,
        );
        assert_eq!(stats.capped, 1);
        assert!(out.len() <= 64);
    }
}
