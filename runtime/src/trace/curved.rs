//! Rays through nonlinear T-nodes (paper §4–§5): the straight ray is clipped to the T-node's
//! box, its inverse image is refined into a polyline whose vertices carry world `t`, a strip
//! tree of the polyline's segments is queried against the child's box front to back, and each
//! overlapping segment is traced into the child as a straight ray whose parameter is still the
//! world `t`. First-hit and shadow queries stop at the first segment that hits; spans are
//! collected across segments in world `t`.
//!
//! Two strategies give the segments ([`Strategy`]): up front, the paper's (refine the whole
//! clipped ray to ε, then query a strip tree of it), and lazy (split a segment only while the
//! tube around its chord, as wide as its error bound, meets a leaf below the T-node
//! ([`crate::trace::tube`]); refine to ε only there).
//! Both use the same midpoint test and the same initial segments, so they compare fairly.
//!
//! Nested curved T-nodes (the chain of inverses): lazily, a segment whose tube
//! reaches only nested curved T-nodes, and no primitive, is not refined to ε here. It goes
//! down as a coarse chord — a [`Ray`] with a radius (boxes below grow by it), a frame and a
//! [`CurveContext`] — and the nested T-node evaluates the true curve through every level above
//! it (`true_point`), so an outer level keeps a few coarse segments and only the levels that
//! meet primitives refine to ε.
//!
//! The interpreter and compiled models both go through [`transform_first_hit`] and
//! [`transform_spans`], so a T-node renders the same whichever path runs it. This file plans
//! and clips a T-node's ray and assembles hits and spans; the strip tree, lazy refinement and
//! coarse-chord contexts have files of their own beside it.

use crate::expr::Env;
use crate::geometry::bounds::Aabb;
use crate::geometry::ray::Ray;
use crate::geometry::span::{self, Span, SpanList, Surface};
use crate::geometry::transform::{AffineMap, TOp};
use crate::graph::prepared::{Prepared, StateId};
use crate::graph::{NodeId, NodeKind};
use crate::trace::at::{At, TNode};
use crate::trace::chords::Contexts;
pub use crate::trace::curve_scratch::{CurveContext, CurveScratch};
use crate::trace::lazy::Lazy;
use crate::trace::model::Scratch;
use crate::trace::refine::{
    project, rotation_segments, segment_ray, Refine, RefineStats, Strategy, Vertex,
};
use crate::trace::rigid::{self, Piece, Pieces};
use crate::trace::tapered::{self, Rational, TaperedRay};
use crate::warp::{CachedWarp, Warp, WarpView};
use glam::DVec3;

impl CurveScratch {
    /// Calls `f` with each segment of the curve over `[t0, t1]` that may meet the child (of
    /// state `child_state`), front to back, until it returns `true`; refines as the strategy
    /// says.
    fn segments(
        &mut self,
        c: &Curved,
        curve: &dyn Fn(f64) -> DVec3,
        eps: f64,
        (t0, t1): (f64, f64),
        stats: &mut RefineStats,
        mut f: impl FnMut(&Vertex, &Vertex, Option<f64>) -> bool,
    ) {
        let Curved {
            pre,
            warp,
            child_state,
            coarse,
            refine: r,
            ..
        } = *c;
        let (first, last) = (Vertex::at(curve, t0), Vertex::at(curve, t1));
        // A segment per π/4 of turning, within the point cap (a list that turns more than
        // `MAX_ROTATION` across its object is refused when the model is built).
        let n = rotation_segments(warp.rotation(first.p, last.p)).min(r.max_points);
        match r.strategy {
            Strategy::UpFront => {
                self.build(curve, n, (t0, t1), eps, r, stats);
                let target = pre.box_of(child_state);
                // A gap is not traced (see `Vertex::gap`).
                if r.strip_tree {
                    self.for_segments(&target, |_, a, b| !b.gap && f(a, b, None));
                } else {
                    for w in self.poly.windows(2) {
                        let mut b = Aabb::EMPTY;
                        b.include(w[0].p);
                        b.include(w[1].p);
                        if !w[1].gap && !b.intersection(&target).is_empty() && f(&w[0], &w[1], None)
                        {
                            return;
                        }
                    }
                }
            }
            Strategy::Lazy => {
                let lazy = Lazy {
                    n,
                    eps,
                    child_state,
                    coarse,
                    refine: r,
                };
                self.lazy(curve, &lazy, (first, last), pre, stats, f)
            }
        }
    }
}

/// One T-node's ray through its warp, what every step of the walk below reads: the prepared
/// graph, the warp, the T-node's state and its child's, the ray in the parent's frame, and
/// whether segments may go down as coarse chords (first hits only).
#[derive(Clone, Copy)]
struct Curved<'c, 'w, 'a> {
    pre: &'c Prepared,
    warp: &'c WarpView<'w, 'a>,
    state: StateId,
    child_state: StateId,
    ray: &'c Ray,
    coarse: bool,
    /// The render's curved-ray settings ([`Scratch::refining`]).
    refine: &'c Refine,
}

/// What a T-node does to rays in this state: an affine map, or a warp.
enum Plan<'p, 'a> {
    /// An affine map, by its parent → child half.
    Affine(glam::DAffine3),
    Warp(WarpRef<'p, 'a>),
}

/// A warp evaluated for this ray (in the caller's slot: a warp is about a kilobyte, which a
/// plan returned by value would copy at every visit), or the one the bounds cache keeps for
/// the state.
enum WarpRef<'p, 'a> {
    Built(&'p Warp<'a>),
    Cached(&'a CachedWarp),
}

impl<'a> WarpRef<'_, 'a> {
    /// Its stages, borrowed: the curved-ray code is instantiated once for both.
    #[inline]
    fn view(&self) -> WarpView<'_, 'a> {
        match self {
            WarpRef::Built(w) => w.view(),
            WarpRef::Cached(w) => w.view(),
        }
    }
}

/// How a ray goes through T-node `id` in `state`: a warp evaluated for it is kept in `built`.
fn plan<'p, 'a>(
    pre: &'a Prepared,
    id: NodeId,
    state: StateId,
    params: &'a [f64],
    instance: u64,
    built: &'p mut Option<Warp<'a>>,
) -> Option<Plan<'p, 'a>> {
    if let Some(m) = pre.fixed_map(id).copied().or_else(|| pre.state_map(state)) {
        return Some(Plan::Affine(m));
    }
    if let Some(w) = pre.state_warp(state) {
        return Some(Plan::Warp(WarpRef::Cached(w)));
    }
    let NodeKind::Transform { ops, .. } = &pre.graph().node(id).kind else {
        return None;
    };
    let env = Env::new(params, instance);
    // The cache knows whether a state is curved; only beyond it is the list looked at again.
    let affine = match pre.is_curved(state) {
        Some(curved) => !curved,
        None => ops.iter().all(TOp::is_affine) || crate::warp::nonlinear_is_identity(ops, params),
    };
    if affine {
        return AffineMap::fuse_affine_part(ops, &env)
            .ok()
            .map(|m| Plan::Affine(m.local_from_parent));
    }
    *built = Some(Warp::new(ops, env).ok()?);
    built.as_ref().map(|w| Plan::Warp(WarpRef::Built(w)))
}

/// The part of `ray` over `(t_min, t_max)` inside the T-node's box (grown by the ray's radius),
/// and, for a list of tapers and twists about one axis, inside the child's extent along it.
/// (A curved ray is then clipped to the child's box in closed form below a linear taper,
/// [`tapered::clip_to_child`]; a tapered ray tests the boxes below exactly anyway.)
fn clip(
    pre: &Prepared,
    warp: &WarpView,
    state: StateId,
    child_state: StateId,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
) -> Option<(f64, f64)> {
    let (t0, t1) = pre.box_of(state).hit(ray, t_min, t_max)?;
    let Some(axis) = warp.preserved_axis() else {
        return Some((t0, t1));
    };
    let child = pre.box_of(child_state);
    // A little wider than the child, whose faces may be the object's: a hit on one must stay
    // strictly inside the clipped interval.
    let margin = 1e-6 * (child.max[axis] - child.min[axis]) + 1e-9;
    let mut slab = Aabb::EVERYTHING;
    slab.min[axis] = child.min[axis] - margin;
    slab.max[axis] = child.max[axis] + margin;
    slab.hit(ray, t0, t1)
}

/// The nearest hit through T-node `id` in state `state`, whose child is in state
/// `child_state`. `child` traces a straight ray in the child's frame over `(t_min, t_max)`.
/// `ANY` (shadow rays): any hit will do, and only whether there is one counts — the child
/// stops early, and a hit is not moved onto the true curve nor its normal mapped (the chord's
/// `t` lies within the segment's part of `(t_min, t_max)` already, so the answer is the same).
pub fn transform_first_hit<const ANY: bool>(
    t: TNode,
    params: &[f64],
    ray: &Ray,
    (t_min, t_max): (f64, f64),
    cx: &mut Scratch,
    mut child: impl FnMut(&Ray, f64, f64, &mut Scratch) -> Option<Surface>,
    tapered: Option<Tapered>,
) -> Option<Surface> {
    let (At { pre, id, state }, child_state) = (t.at, t.child_state);
    let instance = cx.instance;
    let mut built = None;
    let Some(plan) = plan(pre, id, state, params, instance, &mut built) else {
        cx.stats.invalid_instances += 1;
        return None;
    };
    match plan {
        Plan::Affine(map) => {
            let local = crate::geometry::transform::ray_to_local(&map, ray);
            child(&local, t_min, t_max, cx).map(|h| Surface {
                normal: crate::geometry::transform::normal_to_parent(&map, h.normal),
                ..h
            })
        }
        Plan::Warp(w) => {
            let warp = w.view();
            let (t0, t1) = clip(pre, &warp, state, child_state, ray, t_min, t_max)?;
            let refine = cx.refining(pre);
            let top = tapered
                .as_ref()
                .filter(|_| refine.exact_tapers)
                .and_then(|_| tapered_entry(pre, &warp, child_state, ray, (t0, t1)));
            if let (Some(top), Some(tapered)) = (top, tapered) {
                let eps = refine.local_epsilon(ray, t0.max(0.0), &cx.footprint);
                return first_hit_tapered::<ANY>(&warp, (&top, eps), ray, (t0, t1), cx, tapered);
            }
            let Some((t0, t1)) =
                tapered::clip_to_child(&warp, ray, (t0, t1), &pre.box_of(child_state))
            else {
                cx.refine.frustum_misses += 1;
                return None;
            };
            let c = Curved {
                pre,
                warp: &warp,
                state,
                child_state,
                ray,
                // Coarse segments need the warp again below, from the cache.
                coarse: refine.coarse_chords && pre.state_warp(state).is_some(),
                refine: &refine,
            };
            first_hit_curved::<ANY>(&c, (t0, t1), (t_min, t_max), cx, child)
        }
    }
}

/// How a T-node's child is walked with a tapered ray: called once a ray, so behind a pointer
/// (the curved path is then instantiated once per child closure, not once per pair). Compiled
/// code has none where no taper is above or at the node (see `tapered_region` in the macro),
/// and then the ray is traced as any curved ray.
pub type Tapered<'f> = &'f mut dyn FnMut(&TaperedRay, f64, f64, &mut Scratch) -> Option<Surface>;

/// The ray over `(t0, t1)` in closed form below the warp, when it is a straight ray through a
/// linear taper and the child's whole subtree keeps the taper's axis (see
/// [`crate::trace::tapered`]; the caller asks only when the shortcut is on).
fn tapered_entry(
    pre: &Prepared,
    warp: &WarpView,
    child_state: StateId,
    ray: &Ray,
    (t0, t1): (f64, f64),
) -> Option<Rational> {
    tapered::enter(warp, ray, (t0, t1), |axis| {
        pre.keeps_axis(child_state, axis)
    })
}

/// [`transform_first_hit`] through a linear taper over the clipped `(t0, t1)`: the child's
/// subtree walked once with the ray in closed form (`tapered`: the caller's own walk, which
/// keeps its parameters where it always does), to `eps` in the T-node's frame.
fn first_hit_tapered<const ANY: bool>(
    warp: &WarpView,
    (top, eps): (&Rational, f64),
    ray: &Ray,
    (t0, t1): (f64, f64),
    cx: &mut Scratch,
    tapered: Tapered,
) -> Option<Surface> {
    cx.refine.tapered += 1;
    let h = tapered(&TaperedRay::new(*top, eps), t0, t1, cx)?;
    if ANY {
        return Some(h);
    }
    let p = top.at(h.t);
    Some(Surface {
        normal: warp.normal(p, h.normal),
        t_error: tapered::settled(h.t_error, || {
            warp.chord_t_error(eps, ray.dir.length(), p, 0.0)
        }),
        ..h
    })
}

/// [`transform_first_hit`] through a warp, over `(t0, t1)`, the part of `(t_min, t_max)` the
/// T-node's clip leaves.
fn first_hit_curved<const ANY: bool>(
    c: &Curved,
    (t0, t1): (f64, f64),
    (t_min, t_max): (f64, f64),
    cx: &mut Scratch,
    mut child: impl FnMut(&Ray, f64, f64, &mut Scratch) -> Option<Surface>,
) -> Option<Surface> {
    let Curved {
        warp, ray, refine, ..
    } = *c;
    let Some(Pieces { list, overlap }) = rigid_pieces(refine, warp, ray, (t0, t1)) else {
        return first_hit_along::<ANY>(c, (t0, t1), (t_min, t_max), cx, child);
    };
    let eps = refine.local_epsilon(ray, t0.max(0.0), &cx.footprint);
    // Overlapping pieces are parts of a union: the nearest hit of all (no later than it is
    // asked for), unless any will do.
    let mut nearest: Option<Surface> = None;
    for (ta, tb, piece) in list {
        let t_max = nearest.map_or(t_max, |n| n.t.min(t_max));
        let hit = match piece {
            Piece::Rigid(m) => {
                cx.refine.rigid_pieces += 1;
                let local = crate::geometry::transform::ray_to_local(&m, ray);
                // A surface where the piece meets a curved one (a face on the region's end,
                // say) is found by the straight piece: it reaches ε past its ends, where the
                // rigid map is within ε of the bend (which is continuous there), so rounding
                // cannot let the surface slip between the two.
                let reach = eps / local.dir.length();
                let (lo, hi) = ((ta - reach).max(t_min), (tb + reach).min(t_max));
                if lo >= hi {
                    continue;
                }
                child(&local, lo, hi, cx).map(|h| Surface {
                    normal: crate::geometry::transform::normal_to_parent(&m, h.normal),
                    t_error: if h.t < ta || h.t > tb {
                        warp.chord_t_error(eps, ray.dir.length(), local.at(h.t), h.t_error)
                    } else {
                        h.t_error
                    },
                    ..h
                })
            }
            Piece::Curved => first_hit_along::<ANY>(c, (ta, tb), (t_min, t_max), cx, &mut child),
        };
        match hit {
            Some(h) if !overlap || ANY => return Some(h),
            Some(h) if nearest.is_none_or(|n| h.t < n.t) => nearest = Some(h),
            _ => {}
        }
    }
    nearest
}

/// The pieces of `ray` over `(t0, t1)` beyond a bend's region and inside it, when it has some
/// beyond and they are traced straight (see [`rigid::pieces`]).
fn rigid_pieces(
    refine: &Refine,
    warp: &WarpView,
    ray: &Ray,
    (t0, t1): (f64, f64),
) -> Option<Pieces> {
    refine
        .rigid_parts
        .then(|| rigid::pieces(warp, ray, t0, t1))
        .flatten()
}

/// What each segment of a curved walk is traced with besides: the tolerance, the true curve
/// (through every curved level above) and those levels' contexts.
struct Along<'x> {
    eps: f64,
    curve: &'x dyn Fn(f64) -> DVec3,
    contexts: &'x Contexts,
}

/// The curved ray of `c` over `(t0, t1)`, segment by segment front to back (as
/// [`CurveScratch::segments`] gives them, with a coarse chord's radius) until `f` returns
/// `true`: the walk that first hits and spans share, with this level's scratch and refinement
/// counts (nested curved rays add theirs to `cx` as they go).
fn along(
    c: &Curved,
    (t0, t1): (f64, f64),
    cx: &mut Scratch,
    mut f: impl FnMut(&Vertex, &Vertex, Option<f64>, &Along, &mut Scratch) -> bool,
) {
    let Curved {
        pre,
        warp,
        ray,
        refine,
        ..
    } = *c;
    let mut scratch = cx.curves.pop().unwrap_or_default();
    let mut refine_stats = RefineStats::default();
    let eps = refine.local_epsilon(ray, t0.max(0.0), &cx.footprint);
    let contexts = Contexts::take(cx);
    let curve = |t: f64| warp.inverse(contexts.point(pre, ray, t));
    let at = Along {
        eps,
        curve: &curve,
        contexts: &contexts,
    };
    scratch.segments(
        c,
        &curve,
        eps,
        (t0, t1),
        &mut refine_stats,
        |a, b, radius| f(a, b, radius, &at, cx),
    );
    contexts.put_back(cx);
    cx.refine.add(&refine_stats);
    cx.curves.push(scratch);
}

/// [`first_hit_curved`] on the curved ray over `(t0, t1)`, part of the ray's `(t_min, t_max)`.
fn first_hit_along<const ANY: bool>(
    c: &Curved,
    (t0, t1): (f64, f64),
    (t_min, t_max): (f64, f64),
    cx: &mut Scratch,
    mut child: impl FnMut(&Ray, f64, f64, &mut Scratch) -> Option<Surface>,
) -> Option<Surface> {
    let Curved {
        warp, state, ray, ..
    } = *c;
    let mut found = None;
    along(c, (t0, t1), cx, |a, b, radius, at, cx| {
        let (lo, hi) = (a.t.max(t_min), b.t.min(t_max));
        if lo >= hi {
            return false;
        }
        let mut seg = segment_ray(a, b);
        let context = radius.map(|r| {
            let c = CurveContext {
                state,
                parent: *ray,
                chord: seg,
            };
            seg.radius = r;
            c
        });
        let hit = at.contexts.trace(cx, context, |cx, index| {
            if context.is_some() {
                seg.context = index;
            }
            child(&seg, lo, hi, cx)
        });
        match hit {
            Some(h) if ANY => {
                found = Some(h);
                true
            }
            Some(h) if context.is_some() => {
                // Found through the true curve below: its `t` is exact already.
                found = Some(Surface {
                    normal: warp.normal((at.curve)(h.t), h.normal),
                    ..h
                });
                true
            }
            Some(h) => {
                let p = seg.at(h.t);
                // Strictly inside (lo, hi), as the child's own hit was.
                let span = (hi - lo) * 1e-12;
                let t = project(at.curve, p, h.t, lo + span, hi - span);
                found = Some(Surface {
                    t,
                    normal: warp.normal(p, h.normal),
                    t_error: warp.chord_t_error(at.eps, ray.dir.length(), p, h.t_error),
                    ..h
                });
                true
            }
            None => false,
        }
    });
    found
}

/// All spans through T-node `id`, in world `t`, for CSG: the child's spans on each segment,
/// clipped to the segment and joined where they continue across a vertex.
pub fn transform_spans(
    t: TNode,
    params: &[f64],
    ray: &Ray,
    cx: &mut Scratch,
    out: &mut SpanList,
    mut child: impl FnMut(&Ray, &mut Scratch, &mut SpanList),
) {
    let (At { pre, id, state }, child_state) = (t.at, t.child_state);
    out.clear();
    let instance = cx.instance;
    let mut built = None;
    let Some(plan) = plan(pre, id, state, params, instance, &mut built) else {
        cx.stats.invalid_instances += 1;
        return;
    };
    match plan {
        Plan::Affine(map) => {
            let local = crate::geometry::transform::ray_to_local(&map, ray);
            child(&local, cx, out);
            for s in out.iter_mut() {
                s.enter.normal = crate::geometry::transform::normal_to_parent(&map, s.enter.normal);
                s.exit.normal = crate::geometry::transform::normal_to_parent(&map, s.exit.normal);
            }
        }
        Plan::Warp(w) => {
            let c = Curved {
                pre,
                warp: &w.view(),
                state,
                child_state,
                ray,
                coarse: false,
                refine: &cx.refining(pre),
            };
            spans_curved(&c, cx, out, child)
        }
    }
}

/// [`transform_spans`] through a warp.
fn spans_curved(
    c: &Curved,
    cx: &mut Scratch,
    out: &mut SpanList,
    mut child: impl FnMut(&Ray, &mut Scratch, &mut SpanList),
) {
    let Curved {
        pre,
        warp,
        state,
        child_state,
        ray,
        refine,
        ..
    } = *c;
    let Some((t0, t1)) = clip(
        pre,
        warp,
        state,
        child_state,
        ray,
        f64::NEG_INFINITY,
        f64::INFINITY,
    ) else {
        return;
    };
    let Some((t0, t1)) = tapered::clip_to_child(warp, ray, (t0, t1), &pre.box_of(child_state))
    else {
        cx.refine.frustum_misses += 1;
        return;
    };
    let Some(Pieces { list, overlap }) = rigid_pieces(refine, warp, ray, (t0, t1)) else {
        return spans_along(c, (t0, t1), (0.0, 0.0), cx, out, child);
    };
    // A surface on the boundary of two pieces (a face on the region's end, say) may fall on
    // either side of it by rounding: within `slack` of a boundary it is a surface, not a cut.
    let slack = 1e-9 * (t1 - t0);
    let mut piece = SpanList::new();
    // Overlapping pieces each give their own spans, reaching `slack` past their ends (so
    // that where one piece ends another begins, the union joins them), and `out` is their
    // union; else each adds to `out` after the one before.
    let (mut mine, mut joined) = (SpanList::new(), SpanList::new());
    for (ta, tb, p) in list {
        let (ta, tb, ends) = if overlap {
            mine.clear();
            (ta - slack, tb + slack, (0.0, 0.0))
        } else {
            let ends = (
                if ta > t0 { slack } else { 0.0 },
                if tb < t1 { slack } else { 0.0 },
            );
            (ta, tb, ends)
        };
        let into = if overlap { &mut mine } else { &mut *out };
        match p {
            Piece::Rigid(m) => {
                cx.refine.rigid_pieces += 1;
                let local = crate::geometry::transform::ray_to_local(&m, ray);
                child(&local, cx, &mut piece);
                let real = |s: Surface| Surface {
                    normal: crate::geometry::transform::normal_to_parent(&m, s.normal),
                    ..s
                };
                add_clipped(into, &piece, (ta, tb), ends, real);
            }
            Piece::Curved => spans_along(c, (ta, tb), ends, cx, into, &mut child),
        }
        if overlap {
            span::union(out, &mine, &mut joined);
            std::mem::swap(out, &mut joined);
        }
    }
}

/// [`spans_curved`] of the curved ray over `(t0, t1)`, added to `out`; a surface up to
/// `slack` before `t0` or after `t1` is kept (see [`add_clipped`]).
fn spans_along(
    c: &Curved,
    (t0, t1): (f64, f64),
    slack: (f64, f64),
    cx: &mut Scratch,
    out: &mut SpanList,
    mut child: impl FnMut(&Ray, &mut Scratch, &mut SpanList),
) {
    let Curved { warp, ray, .. } = *c;
    let mut piece = SpanList::new();
    along(c, (t0, t1), cx, |a, b, _, at, cx| {
        let seg = segment_ray(a, b);
        at.contexts
            .trace(cx, None, |cx, _| child(&seg, cx, &mut piece));
        // A real surface: its normal through the warp, its `t` onto the true curve.
        let real = |s: Surface| {
            let p = seg.at(s.t);
            Surface {
                t: project(at.curve, p, s.t, a.t, b.t),
                normal: warp.normal(p, s.normal),
                t_error: warp.chord_t_error(at.eps, ray.dir.length(), p, s.t_error),
                ..s
            }
        };
        let ends = (
            if a.t == t0 { slack.0 } else { 0.0 },
            if b.t == t1 { slack.1 } else { 0.0 },
        );
        add_clipped(out, &piece, (a.t, b.t), ends, real);
        false
    });
}

/// Adds to `out` the spans of `piece` (a child's spans along one part of a ray) clipped to
/// `[lo, hi]`, their surfaces taken to the parent by `real`; a span cut at `lo` or `hi` has a
/// cut there, not a surface (its normal is 0), and joins the span before it across a cut. A
/// surface less than `slack.0` before `lo` or `slack.1` after `hi` is kept as a surface there.
fn add_clipped(
    out: &mut SpanList,
    piece: &SpanList,
    (lo, hi): (f64, f64),
    slack: (f64, f64),
    real: impl Fn(Surface) -> Surface,
) {
    let cut = |t: f64| Surface::new(t, DVec3::ZERO);
    let at = |s: Surface, t: f64| Surface { t, ..real(s) };
    for s in piece {
        let enter = if s.enter.t < lo - slack.0 {
            cut(lo)
        } else if s.enter.t < lo {
            at(s.enter, lo)
        } else {
            real(s.enter)
        };
        let exit = if s.exit.t > hi + slack.1 || (slack.1 == 0.0 && s.exit.t >= hi) {
            cut(hi)
        } else if s.exit.t >= hi {
            at(s.exit, hi)
        } else {
            real(s.exit)
        };
        if enter.t >= exit.t {
            continue;
        }
        let span = Span { enter, exit };
        match out.last_mut() {
            Some(prev) if prev.exit.normal == DVec3::ZERO && prev.exit.t == span.enter.t => {
                prev.exit = span.exit;
            }
            _ => out.push(span),
        }
    }
}
