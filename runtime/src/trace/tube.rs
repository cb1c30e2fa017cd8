//! Tube queries for lazy refinement: does the tube of radius `r` around a chord of
//! a curved ray meet the box of a leaf below the T-node — a primitive, or a nested T-node that
//! is curved in its state? A segment whose tube meets none cannot hit anything and is dropped
//! unrefined.
//!
//! The query walks the prepared states, growing each box by `r`, slab-testing the chord, and
//! taking the chord into each affine child's frame (with `r` scaled by the map's stretch). A
//! thin tube along a diagonal meets far fewer boxes than the tube's own bounding box would.
//!
//! A query also returns where it can start next time: the deepest state down to which the tube
//! met only one child at every CSG node (its *funnel*). The halves of a split segment lie
//! inside the segment's tube (the curve does, within the bound the tube was grown by), so any
//! leaf they can reach is below the funnel, and their own queries start there instead of at
//! the T-node's child: a short segment near a leaf skips the levels above it.

use crate::geometry::bounds::SlabRay;
use crate::geometry::primitive::Shape;
use crate::geometry::ray::Ray;
use crate::geometry::transform::MapFacts;
use crate::graph::prepared::{Prepared, StateId};
use crate::graph::{NodeId, NodeKind};
use glam::DAffine3;
use std::borrow::Cow;

/// Where a tube query starts: a state, and the map from the curved ray's frame (the T-node's
/// child frame) into that state's output frame, with a bound of how much it stretches lengths.
#[derive(Clone, Copy, Debug)]
pub struct TubeStart {
    pub state: StateId,
    pub local_from_curve: DAffine3,
    pub stretch: f64,
}

impl TubeStart {
    /// The start at `state`, in the curved ray's own frame.
    pub fn at(state: StateId) -> TubeStart {
        TubeStart {
            state,
            local_from_curve: DAffine3::IDENTITY,
            stretch: 1.0,
        }
    }
}

/// What a tube reaches below a state, in increasing order of what it asks of the segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Reach {
    /// No leaf: the segment cannot hit anything.
    Nothing,
    /// Only nested curved T-nodes, which evaluate the true curve themselves.
    Curved,
    /// A primitive (or more boxes than the budget allows, or a state beyond the cache).
    Primitive,
}

/// What the tube of radius `r` around `chord` over `[t0, t1]` (in the curved ray's frame)
/// reaches below `start`, testing at most `budget` boxes; with the funnel the tube went down.
pub fn touches_leaf(
    pre: &Prepared,
    start: &TubeStart,
    chord: &Ray,
    t0: f64,
    t1: f64,
    r: f64,
    budget: &mut u32,
) -> (Reach, TubeStart) {
    let mut at = *start;
    let mut tube = Tube {
        chord: if at.local_from_curve == DAffine3::IDENTITY {
            Chord::of(chord)
        } else {
            Chord::of(chord).through(&at.local_from_curve)
        },
        t0,
        t1,
        r: r * at.stretch,
    };
    let mut tested = false;
    loop {
        let state = at.state;
        match tube.step(pre, state, tested, budget) {
            Step::Answer(reach) => return (reach, at),
            Step::Through { child, tested: t } => {
                at.state = child;
                tested = t;
            }
            Step::Map(m, facts) => {
                tube = tube.through(&m, facts);
                at = TubeStart {
                    state: pre.edge_of(state, 0),
                    local_from_curve: *m * at.local_from_curve,
                    stretch: at.stretch * facts.stretch,
                };
                tested = facts.axis_aligned;
            }
            Step::Children(k) => {
                // Test every child's box; go on down while only one is met.
                let met = |i: usize| {
                    let c = pre.edge_of(state, i);
                    tube.meets(pre, c).then_some(c)
                };
                let (mut count, mut only) = (0, StateId::UNCACHED);
                for c in (0..k).filter_map(met) {
                    count += 1;
                    only = c;
                }
                *budget = budget.saturating_sub(k as u32);
                match count {
                    0 => return (Reach::Nothing, at),
                    1 => {
                        at.state = only;
                        tested = true;
                    }
                    _ => {
                        let reach =
                            tube.children(pre, state, k, true, budget, |i| met(i).is_some());
                        return (reach, at);
                    }
                }
            }
        }
    }
}

/// A tube's chord: what a slab test and the tube's ends read of its ray (a `Ray` less its
/// curve context, 72 bytes instead of 160, copied at every step of a query).
#[derive(Clone, Copy)]
struct Chord {
    origin: glam::DVec3,
    dir: glam::DVec3,
    inv_dir: glam::DVec3,
}

impl Chord {
    #[inline(always)]
    fn of(ray: &Ray) -> Chord {
        Chord {
            origin: ray.origin,
            dir: ray.dir,
            inv_dir: ray.inv_dir,
        }
    }

    #[inline(always)]
    fn at(&self, t: f64) -> glam::DVec3 {
        self.origin + self.dir * t
    }

    /// The chord in the frame of `m`'s child, its parameter unchanged (as
    /// `transform::ray_to_local` maps a ray without a curve context).
    #[inline]
    fn through(&self, m: &DAffine3) -> Chord {
        let dir = m.transform_vector3(self.dir);
        Chord {
            origin: m.transform_point3(self.origin),
            dir,
            inv_dir: glam::DVec3::ONE / dir,
        }
    }
}

impl SlabRay for Chord {
    #[inline(always)]
    fn origin(&self) -> glam::DVec3 {
        self.origin
    }
    #[inline(always)]
    fn inv_dir(&self) -> glam::DVec3 {
        self.inv_dir
    }
    #[inline(always)]
    fn radius(&self) -> f64 {
        0.0
    }
}

/// A tube: the chord over `[t0, t1]` grown by `r`, in some node's output frame.
#[derive(Clone, Copy)]
struct Tube {
    chord: Chord,
    t0: f64,
    t1: f64,
    r: f64,
}

impl Tube {
    /// What the tube reaches below `state` (`tested` when the state's box is known to be met):
    /// a depth-first search that stops at the first primitive.
    fn below(&self, pre: &Prepared, state: StateId, tested: bool, budget: &mut u32) -> Reach {
        let (mut state, mut tested) = (state, tested);
        loop {
            match self.step(pre, state, tested, budget) {
                Step::Answer(reach) => return reach,
                Step::Through { child, tested: t } => {
                    state = child;
                    tested = t;
                }
                Step::Map(m, facts) => {
                    let child = pre.edge_of(state, 0);
                    return self
                        .through(&m, facts)
                        .below(pre, child, facts.axis_aligned, budget);
                }
                Step::Children(k) => return self.children(pre, state, k, false, budget, |_| true),
            }
        }
    }

    /// What the tube reaches below the `k` children of CSG state `state` that `wanted` keeps
    /// (`tested` when their boxes are known to be met), stopping at the first primitive.
    fn children(
        &self,
        pre: &Prepared,
        state: StateId,
        k: usize,
        tested: bool,
        budget: &mut u32,
        wanted: impl Fn(usize) -> bool,
    ) -> Reach {
        let mut reach = Reach::Nothing;
        for i in (0..k).filter(|&i| wanted(i)) {
            reach = reach.max(self.below(pre, pre.edge_of(state, i), tested, budget));
            if reach == Reach::Primitive {
                break;
            }
        }
        reach
    }

    #[inline]
    fn step<'a>(
        &self,
        pre: &'a Prepared,
        state: StateId,
        tested: bool,
        budget: &mut u32,
    ) -> Step<'a> {
        if !state.is_cached() || *budget == 0 {
            return Step::Answer(Reach::Primitive);
        }
        let id = pre.state_node(state);
        let node = &pre.graph().node(id).kind;
        // C-, S- and material nodes have no states of their own (their child's is theirs);
        // an identity T-node is passed through too.
        let through = matches!(node, NodeKind::Transform { .. }) && pre.is_identity(state);
        if through {
            return Step::Through {
                child: pre.edge_of(state, 0),
                tested,
            };
        }
        if !tested {
            *budget -= 1;
            if !self.meets(pre, state) {
                return Step::Answer(Reach::Nothing);
            }
        }
        match node {
            NodeKind::Primitive { .. } => Step::Answer(if self.reaches(pre, state, id) {
                Reach::Primitive
            } else {
                Reach::Nothing
            }),
            NodeKind::Transform { .. } => {
                let fixed = pre.fixed_map_and_facts(id);
                match fixed
                    .map(|(m, facts)| (Cow::Borrowed(m), facts))
                    .or_else(|| {
                        let m = pre.state_map(state)?;
                        let facts = MapFacts::of(&m);
                        Some((Cow::Owned(m), facts))
                    }) {
                    Some((m, facts)) => Step::Map(m, facts),
                    // Curved in this state: a nested curved ray, which is a leaf here.
                    None => Step::Answer(Reach::Curved),
                }
            }
            NodeKind::Csg { children, .. } => Step::Children(children.len()),
            _ => Step::Answer(Reach::Nothing),
        }
    }

    /// Whether the tube meets the box of `state` (yes beyond the cache).
    #[inline(always)]
    fn meets(&self, pre: &Prepared, state: StateId) -> bool {
        !state.is_cached()
            || pre
                .bounds_of(state)
                .expanded(self.r)
                .hit(&self.chord, self.t0, self.t1)
                .is_some()
    }

    /// Whether the tube meets primitive `id` (state `state`), whose box it meets: not when the
    /// curve starts outside the box or the sphere and leaves it faster than it can bend back;
    /// for a sphere, whether the chord passes within its radius grown by `r`; otherwise yes.
    ///
    /// Leaving: the curve starts at the chord's start `a` (a vertex, on the curve). Its
    /// deviation from the chord at the fraction `s` of it is at most `4 r s` (a parabola whose
    /// peak is the bound `r`, with the bound's factor of two to spare). Beyond a face of the box
    /// and moving away from it at `v >= 4 r` per unit of `s`, the curve stays beyond it. For a
    /// sphere, the chord's distance from the centre is at least `|a| + s (a · ab) / |a|` (it is
    /// convex in `s`), so `(a · ab) / |a| >= 4 r` keeps the curve at least `|a|` away. A shadow
    /// ray leaving the surface it starts on need not be refined against it.
    fn reaches(&self, pre: &Prepared, state: StateId, id: NodeId) -> bool {
        let (a, b) = (self.chord.at(self.t0), self.chord.at(self.t1));
        let ab = b - a;
        let away = 4.0 * self.r;
        let bounds = pre.bounds_of(state);
        for k in 0..3 {
            if (a[k] > bounds.max[k] && ab[k] >= away) || (a[k] < bounds.min[k] && -ab[k] >= away) {
                return false;
            }
        }
        match pre.fixed_shape(id) {
            Some(s @ Shape::Sphere { .. }) => s.near_segment(a, b, self.r),
            _ => true,
        }
    }

    /// The tube in the child's frame of an affine map (its radius scaled by the map's stretch).
    #[inline]
    fn through(&self, m: &DAffine3, facts: MapFacts) -> Tube {
        Tube {
            chord: self.chord.through(m),
            r: self.r * facts.stretch,
            ..*self
        }
    }
}

/// What a tube meets at one state.
enum Step<'a> {
    /// The answer below this state.
    Answer(Reach),
    /// A node with its child's box (an identity T-node): go on to the child, whose box is
    /// tested if this one was.
    Through { child: StateId, tested: bool },
    /// An affine T-node whose box the tube meets: go on in the child's frame.
    Map(Cow<'a, DAffine3>, MapFacts),
    /// A CSG node with `k` children whose box the tube meets.
    Children(usize),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::bounds::Aabb;
    use glam::DVec3;

    /// A tube's chord answers every slab test as the ray it was made from, and maps through
    /// an affine T-node as the ray does, bit for bit (the queries' answers depend on it).
    #[test]
    fn a_chord_is_tested_and_mapped_as_its_ray() {
        let mut rng = 11u64;
        let mut next = || {
            rng = crate::expr::mix64(rng + 1);
            // Now and then exactly 0 or 1, so that parallel rays and slab planes occur.
            match rng % 9 {
                0 => 0.0,
                1 => 1.0,
                _ => (rng >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0,
            }
        };
        let mut hits = 0;
        for _ in 0..2000 {
            let v = |n: &mut dyn FnMut() -> f64| DVec3::new(n(), n(), n());
            let ray = Ray::new(v(&mut next), v(&mut next));
            let (a, b) = (v(&mut next), v(&mut next));
            let bounds = Aabb::new(a.min(b), a.max(b));
            let m = DAffine3::from_cols(v(&mut next), v(&mut next), v(&mut next), v(&mut next));
            let chord = Chord::of(&ray);
            let bits = |h: Option<(f64, f64)>| h.map(|(t0, t1)| (t0.to_bits(), t1.to_bits()));
            for (t0, t1) in [(0.0, f64::INFINITY), (-1.0, 0.5)] {
                assert_eq!(
                    bits(bounds.hit(&chord, t0, t1)),
                    bits(bounds.hit(&ray, t0, t1))
                );
                hits += bounds.hit(&ray, t0, t1).is_some() as u32;
            }
            let (mapped, local) = (
                chord.through(&m),
                crate::geometry::transform::ray_to_local(&m, &ray),
            );
            for (x, y) in [
                (mapped.origin, local.origin),
                (mapped.dir, local.dir),
                (mapped.inv_dir, local.inv_dir),
            ] {
                assert_eq!(
                    x.to_array().map(f64::to_bits),
                    y.to_array().map(f64::to_bits)
                );
            }
        }
        // Both answers occur.
        assert!(hits > 200 && hits < 3800, "{hits}");
    }
}
