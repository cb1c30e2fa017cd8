//! Primitive leaves of the CSG graph (paper §2): sphere, box, cylinder, cone and torus, each
//! with exact spans along a ray (the whole line, so CSG sees solids, not surfaces) and exact
//! outward normals. Cylinder, cone and torus stand on the y axis, as POV-Ray's do.

use crate::geometry::bounds::Aabb;
use crate::geometry::ray::Ray;
use crate::geometry::span::{Span, SpanList, Surface};
use glam::DVec3;
use std::fmt;

/// The kinds of primitive, with the names and arguments of the language.
pub use nlcsg_lang::vocab::Shape as ShapeKind;

/// A primitive with its arguments evaluated and checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    Sphere { radius: f64 },
    Box { min: DVec3, max: DVec3 },
    Cylinder { y0: f64, y1: f64, radius: f64 },
    Cone { y0: f64, r0: f64, y1: f64, r1: f64 },
    Torus { major: f64, minor: f64 },
}

/// Why a primitive's arguments were rejected.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeError(pub String);

impl fmt::Display for ShapeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl Shape {
    /// Builds a shape from evaluated arguments, rejecting NaN, infinities and impossible values.
    pub fn from_args(kind: ShapeKind, a: &[f64]) -> Result<Shape, ShapeError> {
        // On the stack: the interpreter builds a shape per visit where its arguments vary.
        let mut known = [None; 8];
        for (k, x) in known.iter_mut().zip(a) {
            *k = Some(*x);
        }
        if let Some((_, message)) = kind.violation(&known[..a.len().min(8)]) {
            return Err(ShapeError(message));
        }
        Ok(Shape::of(kind, a))
    }

    /// The shape of `kind` with arguments `a` (as many as the kind takes, in the language's
    /// order), unchecked: [`Shape::from_args`] checks them first. Compiled models make their
    /// constant primitives with it as constants, so `first_hit` on one is the kind's function
    /// with its arguments inlined.
    #[inline(always)]
    pub const fn of(kind: ShapeKind, a: &[f64]) -> Shape {
        match kind {
            ShapeKind::Sphere => Shape::Sphere { radius: a[0] },
            ShapeKind::Box => Shape::Box {
                min: DVec3::new(a[0], a[1], a[2]),
                max: DVec3::new(a[3], a[4], a[5]),
            },
            ShapeKind::Cylinder => Shape::Cylinder {
                y0: a[0],
                y1: a[1],
                radius: a[2],
            },
            ShapeKind::Cone => Shape::Cone {
                y0: a[0],
                r0: a[1],
                y1: a[2],
                r1: a[3],
            },
            ShapeKind::Torus => Shape::Torus {
                major: a[0],
                minor: a[1],
            },
        }
    }

    pub fn kind(&self) -> ShapeKind {
        match self {
            Shape::Sphere { .. } => ShapeKind::Sphere,
            Shape::Box { .. } => ShapeKind::Box,
            Shape::Cylinder { .. } => ShapeKind::Cylinder,
            Shape::Cone { .. } => ShapeKind::Cone,
            Shape::Torus { .. } => ShapeKind::Torus,
        }
    }

    pub fn bounds(&self) -> Aabb {
        match *self {
            Shape::Sphere { radius } => Aabb::new(DVec3::splat(-radius), DVec3::splat(radius)),
            Shape::Box { min, max } => Aabb::new(min, max),
            Shape::Cylinder { y0, y1, radius } => Aabb::new(
                DVec3::new(-radius, y0, -radius),
                DVec3::new(radius, y1, radius),
            ),
            Shape::Cone { y0, r0, y1, r1 } => {
                let r = r0.max(r1);
                Aabb::new(DVec3::new(-r, y0, -r), DVec3::new(r, y1, r))
            }
            Shape::Torus { major, minor } => {
                let r = major + minor;
                Aabb::new(DVec3::new(-r, -minor, -r), DVec3::new(r, minor, r))
            }
        }
    }

    /// Whether a curve within `r` of the segment `a b` (`r` twice its midpoint's distance from
    /// it, the bound of lazy refinement, with its factor of two to spare) may meet the solid:
    /// for a sphere, the segment's distance from its centre against `radius + r`, and never
    /// when it starts outside moving away at `4 r` or more (the chord's distance from the
    /// centre is at least `|a| + s (a · ab) / |a|`, convex in `s`, so the curve stays at least
    /// `|a|` away: a shadow ray leaving the surface it starts on); for the rest, the segment
    /// against the box grown by `r`.
    pub fn near_segment(&self, a: DVec3, b: DVec3, r: f64) -> bool {
        match *self {
            Shape::Sphere { radius } => {
                let ab = b - a;
                let la = a.length();
                if la > radius && a.dot(ab) >= 4.0 * r * la {
                    return false;
                }
                segment_distance_from_origin(a, ab) <= radius + r
            }
            _ => {
                let ray = Ray::new(a, b - a);
                self.bounds().expanded(r).hit(&ray, 0.0, 1.0).is_some()
            }
        }
    }

    /// Whether `p` is inside the solid (boundary included).
    pub fn contains(&self, p: DVec3) -> bool {
        match *self {
            Shape::Sphere { radius } => p.length_squared() <= radius * radius,
            Shape::Box { min, max } => p.cmpge(min).all() && p.cmple(max).all(),
            Shape::Cylinder { y0, y1, radius } => {
                p.y >= y0 && p.y <= y1 && p.x * p.x + p.z * p.z <= radius * radius
            }
            Shape::Cone { y0, r0, y1, r1 } => {
                let r = r0 + (r1 - r0) * (p.y - y0) / (y1 - y0);
                p.y >= y0 && p.y <= y1 && p.x * p.x + p.z * p.z <= r * r
            }
            Shape::Torus { major, minor } => {
                let q = (p.x * p.x + p.z * p.z).sqrt() - major;
                q * q + p.y * p.y <= minor * minor
            }
        }
    }

    /// A point on the surface for `(u, v, w)` in [0, 1)³; every surface point has some preimage.
    pub fn surface_point(&self, u: f64, v: f64, w: f64) -> DVec3 {
        use std::f64::consts::TAU;
        match *self {
            Shape::Sphere { radius } => {
                let z = 1.0 - 2.0 * u;
                let s = (1.0 - z * z).max(0.0).sqrt();
                let phi = TAU * v;
                DVec3::new(s * phi.cos(), s * phi.sin(), z) * radius
            }
            Shape::Box { min, max } => {
                let face = (w * 6.0) as usize % 6;
                let axis = face % 3;
                let mut p = DVec3::ZERO;
                let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
                p[a1] = min[a1] + (max[a1] - min[a1]) * u;
                p[a2] = min[a2] + (max[a2] - min[a2]) * v;
                p[axis] = if face < 3 { min[axis] } else { max[axis] };
                p
            }
            Shape::Cylinder { y0, y1, radius } => {
                let phi = TAU * u;
                if w < 0.5 {
                    DVec3::new(radius * phi.cos(), y0 + (y1 - y0) * v, radius * phi.sin())
                } else {
                    let r = radius * v.sqrt();
                    let y = if w < 0.75 { y0 } else { y1 };
                    DVec3::new(r * phi.cos(), y, r * phi.sin())
                }
            }
            Shape::Cone { y0, r0, y1, r1 } => {
                let phi = TAU * u;
                if w < 0.5 {
                    let r = r0 + (r1 - r0) * v;
                    DVec3::new(r * phi.cos(), y0 + (y1 - y0) * v, r * phi.sin())
                } else {
                    let (y, rc) = if w < 0.75 { (y0, r0) } else { (y1, r1) };
                    let r = rc * v.sqrt();
                    DVec3::new(r * phi.cos(), y, r * phi.sin())
                }
            }
            Shape::Torus { major, minor } => {
                let (theta, phi) = (TAU * u, TAU * v);
                let ring = major + minor * phi.cos();
                DVec3::new(ring * theta.cos(), minor * phi.sin(), ring * theta.sin())
            }
        }
    }

    /// The outward normal (not normalized) at a surface point `p`.
    pub fn normal_at(&self, p: DVec3) -> DVec3 {
        match *self {
            Shape::Sphere { .. } => p,
            Shape::Box { min, max } => {
                // The face whose plane is nearest to p.
                let mut best = (f64::INFINITY, DVec3::X);
                for a in 0..3 {
                    let mut e = DVec3::ZERO;
                    e[a] = 1.0;
                    let dlo = (p[a] - min[a]).abs();
                    let dhi = (p[a] - max[a]).abs();
                    if dlo < best.0 {
                        best = (dlo, -e);
                    }
                    if dhi < best.0 {
                        best = (dhi, e);
                    }
                }
                best.1
            }
            Shape::Cylinder { y0, y1, radius } => {
                let side = ((p.x * p.x + p.z * p.z).sqrt() - radius).abs();
                let (dlo, dhi) = ((p.y - y0).abs(), (p.y - y1).abs());
                if side <= dlo && side <= dhi {
                    DVec3::new(p.x, 0.0, p.z)
                } else if dlo < dhi {
                    -DVec3::Y
                } else {
                    DVec3::Y
                }
            }
            Shape::Cone { y0, r0, y1, r1 } => {
                let k = (r1 - r0) / (y1 - y0);
                let r = r0 + k * (p.y - y0);
                let side = ((p.x * p.x + p.z * p.z).sqrt() - r).abs() / (1.0 + k * k).sqrt();
                let (dlo, dhi) = ((p.y - y0).abs(), (p.y - y1).abs());
                if side <= dlo && side <= dhi {
                    DVec3::new(p.x, -r * k, p.z)
                } else if dlo < dhi {
                    -DVec3::Y
                } else {
                    DVec3::Y
                }
            }
            Shape::Torus { major, minor } => torus_normal(major, minor, p),
        }
    }

    /// All spans of the whole line of `ray` inside the solid, appended to `out` (sorted).
    pub fn spans(&self, ray: &Ray, out: &mut SpanList) {
        match *self {
            Shape::Sphere { radius } => sphere_spans(radius, ray, out),
            Shape::Box { min, max } => {
                if let Some(s) = box_span(min, max, ray) {
                    out.push(s);
                }
            }
            Shape::Cylinder { y0, y1, radius } => {
                if let Some(s) = cone_span(y0, radius, y1, radius, ray) {
                    out.push(s);
                }
            }
            Shape::Cone { y0, r0, y1, r1 } => {
                if let Some(s) = cone_span(y0, r0, y1, r1, ray) {
                    out.push(s);
                }
            }
            Shape::Torus { major, minor } => torus_spans(major, minor, ray, out),
        }
    }

    /// The nearest surface crossing in `(t_min, t_max)`: `(t, outward normal)`. (Always
    /// inlined: on a constant shape it is its kind's function with the arguments inlined.)
    #[inline(always)]
    pub fn first_hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<(f64, DVec3)> {
        match *self {
            Shape::Sphere { radius } => sphere_first_hit(radius, ray, t_min, t_max),
            Shape::Box { min, max } => box_first_hit(min, max, ray, t_min, t_max),
            Shape::Cylinder { y0, y1, radius } => {
                cone_first_hit(y0, radius, y1, radius, ray, t_min, t_max)
            }
            Shape::Cone { y0, r0, y1, r1 } => cone_first_hit(y0, r0, y1, r1, ray, t_min, t_max),
            Shape::Torus { major, minor } => torus_first_hit(major, minor, ray, t_min, t_max),
        }
    }
}

// Per-kind first hits: the interpreter reaches them through `Shape::first_hit` on a shape it
// evaluated, compiled models through `Shape::first_hit` on a constant one (`Shape::of`), so
// both give the same bits.

fn first_of(spans: &SpanList, t_min: f64, t_max: f64) -> Option<(f64, DVec3)> {
    crate::geometry::span::first_crossing(spans, t_min, t_max).map(|s| (s.t, s.normal))
}

/// The distance from the origin of the segment from `a` to `a + ab`.
#[inline]
pub fn segment_distance_from_origin(a: DVec3, ab: DVec3) -> f64 {
    let l2 = ab.length_squared();
    let s = if l2 > 0.0 {
        (-a.dot(ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * s).length()
}

/// The nearest crossing of a sphere of `radius` at the origin.
#[inline]
pub fn sphere_first_hit(radius: f64, ray: &Ray, t_min: f64, t_max: f64) -> Option<(f64, DVec3)> {
    let o = ray.origin;
    let d = ray.dir;
    let (t0, t1) = quadratic(d.dot(d), o.dot(d), o.dot(o) - radius * radius)?;
    if t0 >= t1 {
        return None;
    }
    // As `first_crossing` over the span [t0, t1].
    for t in [t0, t1] {
        if t > t_min && t < t_max {
            return Some((t, ray.at(t)));
        }
    }
    None
}

#[inline]
pub fn box_first_hit(
    min: DVec3,
    max: DVec3,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
) -> Option<(f64, DVec3)> {
    let s = box_span(min, max, ray)?;
    for c in [s.enter, s.exit] {
        if c.t > t_min && c.t < t_max {
            return Some((c.t, c.normal));
        }
    }
    None
}

/// A frustum (a cylinder when `r0 == r1`) along y.
#[inline]
pub fn cone_first_hit(
    y0: f64,
    r0: f64,
    y1: f64,
    r1: f64,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
) -> Option<(f64, DVec3)> {
    let s = cone_span(y0, r0, y1, r1, ray)?;
    for c in [s.enter, s.exit] {
        if c.t > t_min && c.t < t_max {
            return Some((c.t, c.normal));
        }
    }
    None
}

pub fn torus_first_hit(
    major: f64,
    minor: f64,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
) -> Option<(f64, DVec3)> {
    let mut spans = SpanList::new();
    torus_spans(major, minor, ray, &mut spans);
    first_of(&spans, t_min, t_max)
}

/// Roots of `a t² + 2 hb t + c`, in increasing order, computed without cancellation.
fn quadratic(a: f64, hb: f64, c: f64) -> Option<(f64, f64)> {
    let disc = hb * hb - a * c;
    if disc < 0.0 || a == 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    let q = -(hb + sq.copysign(hb));
    if q == 0.0 {
        return Some((0.0, 0.0));
    }
    let (t0, t1) = (q / a, c / q);
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

fn sphere_spans(radius: f64, ray: &Ray, out: &mut SpanList) {
    let o = ray.origin;
    let d = ray.dir;
    if let Some((t0, t1)) = quadratic(d.dot(d), o.dot(d), o.dot(o) - radius * radius) {
        if t0 < t1 {
            out.push(Span {
                enter: Surface::new(t0, ray.at(t0)),
                exit: Surface::new(t1, ray.at(t1)),
            });
        }
    }
}

fn box_span(min: DVec3, max: DVec3, ray: &Ray) -> Option<Span> {
    let mut enter = Surface::new(f64::NEG_INFINITY, DVec3::ZERO);
    let mut exit = Surface::new(f64::INFINITY, DVec3::ZERO);
    for a in 0..3 {
        let (o, d) = (ray.origin[a], ray.dir[a]);
        if d == 0.0 {
            if o < min[a] || o > max[a] {
                return None;
            }
            continue;
        }
        let mut e = DVec3::ZERO;
        e[a] = 1.0;
        let (t_lo, t_hi) = ((min[a] - o) / d, (max[a] - o) / d);
        let (near, far, n_near) = if d > 0.0 {
            (t_lo, t_hi, -e)
        } else {
            (t_hi, t_lo, e)
        };
        if near > enter.t {
            enter = Surface::new(near, n_near);
        }
        if far < exit.t {
            exit = Surface::new(far, -n_near);
        }
    }
    (enter.t < exit.t && enter.t.is_finite() && exit.t.is_finite()).then_some(Span { enter, exit })
}

/// The frustum `y0 ≤ y ≤ y1, x² + z² ≤ r(y)²` with `r` linear from `r0` to `r1` (a cylinder
/// when they are equal). It is convex, so the line meets it in at most one span.
fn cone_span(y0: f64, r0: f64, y1: f64, r1: f64, ray: &Ray) -> Option<Span> {
    let (o, d) = (ray.origin, ray.dir);
    // The y slab.
    let (slab_in, slab_out) = if d.y == 0.0 {
        if o.y < y0 || o.y > y1 {
            return None;
        }
        (
            Surface::new(f64::NEG_INFINITY, DVec3::ZERO),
            Surface::new(f64::INFINITY, DVec3::ZERO),
        )
    } else {
        let (ta, tb) = ((y0 - o.y) / d.y, (y1 - o.y) / d.y);
        if d.y > 0.0 {
            (Surface::new(ta, -DVec3::Y), Surface::new(tb, DVec3::Y))
        } else {
            (Surface::new(tb, DVec3::Y), Surface::new(ta, -DVec3::Y))
        }
    };
    // The (double) cone x² + z² − g(y)² ≤ 0 with g(y) = g0 + k y.
    let k = (r1 - r0) / (y1 - y0);
    let g0 = r0 - k * y0;
    let go = g0 + k * o.y;
    let a = d.x * d.x + d.z * d.z - k * k * d.y * d.y;
    let hb = o.x * d.x + o.z * d.z - k * d.y * go;
    let c = o.x * o.x + o.z * o.z - go * go;
    let side = |t: f64| {
        let p = ray.at(t);
        Surface::new(t, DVec3::new(p.x, -(g0 + k * p.y) * k, p.z))
    };
    let far_in = Surface::new(f64::NEG_INFINITY, DVec3::ZERO);
    let far_out = Surface::new(f64::INFINITY, DVec3::ZERO);
    // Up to two pieces of the line where the quadric is ≤ 0.
    let mut pieces: [Option<(Surface, Surface)>; 2] = [None, None];
    let scale = d.length_squared();
    if a.abs() <= 1e-14 * scale {
        // Parallel to the axis (cylinder) or to a generatrix: linear or constant.
        if hb.abs() <= 1e-300 {
            if c <= 0.0 {
                pieces[0] = Some((far_in, far_out));
            }
        } else {
            let t = -c / (2.0 * hb);
            pieces[0] = Some(if hb > 0.0 {
                (far_in, side(t))
            } else {
                (side(t), far_out)
            });
        }
    } else {
        match quadratic(a, hb, c) {
            Some((t0, t1)) if a > 0.0 => pieces[0] = Some((side(t0), side(t1))),
            Some((t0, t1)) => {
                pieces[0] = Some((far_in, side(t0)));
                pieces[1] = Some((side(t1), far_out));
            }
            None if a < 0.0 => pieces[0] = Some((far_in, far_out)),
            None => {}
        }
    }
    // Clip to the slab; of two pieces only one is on the frustum's nappe: keep the longer.
    let mut best: Option<Span> = None;
    for (pin, pout) in pieces.into_iter().flatten() {
        let enter = if pin.t >= slab_in.t { pin } else { slab_in };
        let exit = if pout.t <= slab_out.t { pout } else { slab_out };
        if enter.t < exit.t && enter.t.is_finite() && exit.t.is_finite() {
            let longer = best.is_none_or(|b| exit.t - enter.t > b.exit.t - b.enter.t);
            if longer {
                best = Some(Span { enter, exit });
            }
        }
    }
    best
}

fn torus_normal(major: f64, minor: f64, p: DVec3) -> DVec3 {
    let s = p.length_squared() + major * major - minor * minor;
    DVec3::new(
        p.x * (s - 2.0 * major * major),
        p.y * s,
        p.z * (s - 2.0 * major * major),
    )
}

/// The torus solid along the line: the quartic's real roots inside the bounding sphere, found on
/// a unit-speed parameter that starts on the sphere (well conditioned), then classified by
/// testing the quartic between consecutive roots (robust at grazing double roots).
fn torus_spans(major: f64, minor: f64, ray: &Ray, out: &mut SpanList) {
    let len = ray.dir.length();
    if len == 0.0 || !len.is_finite() {
        return;
    }
    let u = ray.dir / len;
    let rb = major + minor;
    let Some((s0, s1)) = quadratic(1.0, ray.origin.dot(u), ray.origin.dot(ray.origin) - rb * rb)
    else {
        return;
    };
    let o = ray.origin + u * s0;
    let n = o.dot(u);
    let kk = o.dot(o) + major * major - minor * minor;
    let r2 = 4.0 * major * major;
    let c = [
        kk * kk - r2 * (o.x * o.x + o.z * o.z),
        4.0 * n * kk - 2.0 * r2 * (o.x * u.x + o.z * u.z),
        4.0 * n * n + 2.0 * kk - r2 * (u.x * u.x + u.z * u.z),
        4.0 * n,
        1.0,
    ];
    let length = s1 - s0;
    let mut roots = [0.0; 4];
    let count = crate::geometry::poly::roots_in(&c, 0.0, length, &mut roots);
    let mut prev = 0.0;
    let mut inside_from: Option<f64> = None;
    let to_t = |s: f64| (s0 + s) / len;
    for next in roots[..count]
        .iter()
        .copied()
        .chain(std::iter::once(length))
    {
        let mid = 0.5 * (prev + next);
        let inside = crate::geometry::poly::eval(&c, mid) < 0.0;
        match (inside, inside_from) {
            (true, None) => inside_from = Some(prev),
            (false, Some(from)) => {
                push_torus_span(major, minor, ray, to_t(from), to_t(prev), out);
                inside_from = None;
            }
            _ => {}
        }
        prev = next;
    }
    if let Some(from) = inside_from {
        push_torus_span(major, minor, ray, to_t(from), to_t(length), out);
    }
}

fn push_torus_span(major: f64, minor: f64, ray: &Ray, t0: f64, t1: f64, out: &mut SpanList) {
    if t0 < t1 {
        out.push(Span {
            enter: Surface::new(t0, torus_normal(major, minor, ray.at(t0))),
            exit: Surface::new(t1, torus_normal(major, minor, ray.at(t1))),
        });
    }
}
