//! Lazy, bound-guided refinement of a curved ray: segments are split only while the tube around
//! their chord meets a leaf below the T-node, refined to ε only there, and handed down as coarse
//! chords where they reach only nested curved T-nodes.

use crate::graph::prepared::{Prepared, StateId};
use crate::trace::curve_scratch::CurveScratch;
use crate::trace::refine::{segment_distance, segment_ray, Refine, RefineStats, Vertex};
use crate::trace::tube::{self, Reach, TubeStart};
use glam::DVec3;

/// Most boxes one lazy segment is tested against on its way down to the leaves.
const LEAF_BUDGET: u32 = 12;

/// What lazy refinement needs beside the curve.
pub(crate) struct Lazy<'r> {
    /// Initial segments (one per π/4 of rotation).
    pub(crate) n: usize,
    pub(crate) eps: f64,
    pub(crate) child_state: StateId,
    /// Whether segments may be handed down coarse.
    pub(crate) coarse: bool,
    /// The render's curved-ray settings (for the caps).
    pub(crate) refine: &'r Refine,
}

impl CurveScratch {
    /// Lazy, bound-guided refinement: segments are taken front to back from a stack; each one's
    /// midpoint is evaluated exactly, and twice its distance from the chord bounds the curve's
    /// deviation (the midpoint deviation of a curve that turns less than π/4 on the segment,
    /// with a factor of two to spare). A segment within ε is handed to `f`; any other whose
    /// tube of that radius meets no leaf is dropped, and the rest are split at their midpoints,
    /// the halves' tube queries starting where their parent's went down to a single subtree.
    ///
    /// When `coarse` is allowed, a segment whose tube reaches nested curved T-nodes and no
    /// primitive is handed to `f` as it is, with the radius its chord stands for: the nested
    /// T-node evaluates the true curve through this one ([`CurveContext`]), so refining here
    /// would only multiply its curved rays.
    pub(crate) fn lazy(
        &mut self,
        curve: &dyn Fn(f64) -> DVec3,
        lazy: &Lazy,
        (first, last): (Vertex, Vertex),
        pre: &Prepared,
        stats: &mut RefineStats,
        mut f: impl FnMut(&Vertex, &Vertex, Option<f64>) -> bool,
    ) {
        let Lazy {
            n,
            eps,
            child_state,
            coarse,
            refine: r,
        } = *lazy;
        // The widest tube a coarse segment may have: a sixteenth of the child's box.
        let child_box = pre.box_of(child_state);
        let coarse_limit = if child_box.is_finite() && !child_box.is_empty() {
            (child_box.max - child_box.min).max_element() / 16.0
        } else {
            0.0
        };
        let (t0, t1) = (first.t, last.t);
        let pending = &mut self.pending;
        pending.clear();
        let root = TubeStart::at(child_state);
        pending.push((last, 0, root));
        for i in (1..n).rev() {
            let t = t0 + (t1 - t0) * i as f64 / n as f64;
            pending.push((Vertex::at(curve, t), 0, root));
        }
        let mut points = (n + 1) as u64;
        let mut kept = 1u64;
        let mut capped = false;
        let mut left = first;
        while let Some((b, depth, start)) = pending.pop() {
            let a = left;
            let t = 0.5 * (a.t + b.t);
            let m = Vertex::at(curve, t);
            points += 1;
            // Across a jump the midpoint sits at one end, on the chord: not within ε then.
            let h = if crate::trace::refine::balanced(a.p, m.p, b.p, eps) {
                segment_distance(m.p, a.p, b.p)
            } else {
                (m.p - 0.5 * (a.p + b.p)).length().max(eps * 2.0)
            };
            let mut budget = LEAF_BUDGET;
            let chord = segment_ray(&a, &b);
            // A segment within ε is traced as it is: the trace culls against the same boxes
            // for about what the tube query costs, so asking first rarely pays.
            let (reach, funnel) = if h <= eps {
                (Reach::Primitive, start)
            } else {
                tube::touches_leaf(pre, &start, &chord, a.t, b.t, 2.0 * h, &mut budget)
            };
            if reach == Reach::Nothing {
                left = b;
                continue;
            }
            let stop = depth >= r.max_rounds || points as usize >= r.max_points;
            // Coarse only while the chord is a fair stand-in: its tube thin against the child's
            // box, and its midpoint near its middle (a curve that jumps — a bend's inverse
            // across its branch cut, far from the object — has its midpoint at one end).
            // A coarse chord stands for the curve at every `t`, not only as a set: its radius
            // is twice the midpoint's distance from the chord's midpoint (at least `2 h`), and
            // the tube of that radius must reach no primitive either.
            let coarse_radius = (coarse && reach == Reach::Curved)
                .then(|| 2.0 * (m.p - 0.5 * (a.p + b.p)).length())
                .filter(|&radius| {
                    let balanced = crate::trace::refine::balanced(a.p, m.p, b.p, radius);
                    let mut budget = LEAF_BUDGET;
                    radius <= coarse_limit
                        && balanced
                        && tube::touches_leaf(pre, &start, &chord, a.t, b.t, radius, &mut budget).0
                            == Reach::Curved
                });
            if let Some(radius) = coarse_radius {
                kept += 1;
                if f(&a, &b, Some(radius)) {
                    break;
                }
                left = b;
            } else if h <= eps {
                kept += 1;
                if f(&a, &b, None) {
                    break;
                }
                left = b;
            } else if stop {
                // Not within ε at the cap: a gap, not traced (see `Vertex::gap`).
                capped = true;
                left = b;
            } else {
                // The halves lie in this segment's tube: their queries start at its funnel.
                pending.push((b, depth + 1, funnel));
                pending.push((m, depth + 1, funnel));
            }
        }
        stats.polylines += 1;
        stats.points += kept;
        stats.evaluations += points;
        stats.capped += u64::from(capped);
    }
}
