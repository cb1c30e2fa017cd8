//! Span lists for CSG (paper §2): the intervals of a ray's parameter inside a solid, sorted and
//! disjoint, each bounded by the surfaces it enters and leaves through. Intersection and
//! difference need them; union-only subgraphs need only the first hit. The lists live in
//! `SmallVec`s, so the common case never touches the heap.

use crate::geometry::material::Shade;
use glam::DVec3;
use smallvec::SmallVec;

/// A surface crossing at world parameter `t`, with its outward normal (not normalized) in the
/// frame of whoever holds it, and the material from the nearest material node above the
/// primitive, once one has been passed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    pub t: f64,
    pub normal: DVec3,
    pub shade: Option<Shade>,
    /// How far the reported point may be from the true surface, as a multiple of the length of
    /// the ray's direction (so it means the same in every frame a uniform scaling makes): 0
    /// for exact hits, the polyline's error mapped by the warp's stretch for curved ones.
    pub t_error: f64,
}

impl Surface {
    pub fn new(t: f64, normal: DVec3) -> Surface {
        Surface {
            t,
            normal,
            shade: None,
            t_error: 0.0,
        }
    }
    fn at_infinity(t: f64) -> Surface {
        Surface::new(t, DVec3::ZERO)
    }
    fn flipped(self) -> Surface {
        Surface {
            normal: -self.normal,
            ..self
        }
    }
}

/// The interval `[enter.t, exit.t]` of a ray inside a solid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    pub enter: Surface,
    pub exit: Surface,
}

/// Spans sorted by `t`, pairwise disjoint.
pub type SpanList = SmallVec<[Span; 4]>;

/// `a ∪ b`.
pub fn union(a: &[Span], b: &[Span], out: &mut SpanList) {
    out.clear();
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        let next = if j >= b.len() || (i < a.len() && a[i].enter.t <= b[j].enter.t) {
            i += 1;
            a[i - 1]
        } else {
            j += 1;
            b[j - 1]
        };
        match out.last_mut() {
            Some(last) if next.enter.t <= last.exit.t => {
                if next.exit.t > last.exit.t {
                    last.exit = next.exit;
                }
            }
            _ => out.push(next),
        }
    }
}

/// `a ∩ b`.
pub fn intersection(a: &[Span], b: &[Span], out: &mut SpanList) {
    out.clear();
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        let enter = if a[i].enter.t >= b[j].enter.t {
            a[i].enter
        } else {
            b[j].enter
        };
        let exit = if a[i].exit.t <= b[j].exit.t {
            a[i].exit
        } else {
            b[j].exit
        };
        if enter.t < exit.t {
            out.push(Span { enter, exit });
        }
        if a[i].exit.t <= b[j].exit.t {
            i += 1;
        } else {
            j += 1;
        }
    }
}

/// `a \ b`: the surfaces of `b` that bound the result face the other way.
pub fn difference(a: &[Span], b: &[Span], out: &mut SpanList) {
    let mut complement = SpanList::new();
    let mut from = Surface::at_infinity(f64::NEG_INFINITY);
    for s in b {
        complement.push(Span {
            enter: from,
            exit: s.enter.flipped(),
        });
        from = s.exit.flipped();
    }
    complement.push(Span {
        enter: from,
        exit: Surface::at_infinity(f64::INFINITY),
    });
    complement.retain(|s| s.enter.t < s.exit.t);
    intersection(a, &complement, out);
}

/// The first surface crossing of the spans inside `(t_min, t_max)`.
pub fn first_crossing(spans: &[Span], t_min: f64, t_max: f64) -> Option<Surface> {
    for s in spans {
        for c in [s.enter, s.exit] {
            if c.t > t_min && c.t < t_max {
                return Some(c);
            }
        }
    }
    None
}

/// Whether parameter `t` lies inside the spans.
pub fn contains(spans: &[Span], t: f64) -> bool {
    spans.iter().any(|s| s.enter.t <= t && t <= s.exit.t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sp(a: f64, b: f64) -> Span {
        Span {
            enter: Surface::new(a, DVec3::X),
            exit: Surface::new(b, DVec3::Y),
        }
    }

    fn ts(s: &SpanList) -> Vec<(f64, f64)> {
        s.iter().map(|s| (s.enter.t, s.exit.t)).collect()
    }

    #[test]
    fn operations_on_overlapping_lists() {
        let a = [sp(0.0, 2.0), sp(4.0, 6.0)];
        let b = [sp(1.0, 5.0)];
        let mut out = SpanList::new();
        union(&a, &b, &mut out);
        assert_eq!(ts(&out), vec![(0.0, 6.0)]);
        intersection(&a, &b, &mut out);
        assert_eq!(ts(&out), vec![(1.0, 2.0), (4.0, 5.0)]);
        difference(&a, &b, &mut out);
        assert_eq!(ts(&out), vec![(0.0, 1.0), (5.0, 6.0)]);
        // The cut faces are b's surfaces, turned around.
        assert_eq!(out[0].exit.normal, -DVec3::X);
        assert_eq!(out[1].enter.normal, -DVec3::Y);
    }

    #[test]
    fn first_crossing_skips_behind_origin() {
        let a = [sp(-1.0, 2.0), sp(4.0, 6.0)];
        assert_eq!(first_crossing(&a, 0.0, 10.0).unwrap().t, 2.0);
        assert_eq!(first_crossing(&a, 2.5, 10.0).unwrap().t, 4.0);
        assert!(first_crossing(&a, 0.0, 1.0).is_none());
    }
}
