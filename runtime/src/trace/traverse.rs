//! The traversal (paper §4.2), written once: what a ray does at each kind of node — the
//! recursion guard, a union's children front to back with early exit, CSG span folding, the
//! T-node's choice between identity, affine map and curved ray, material shading, and the root
//! query. The interpreter and the code `pl_system!` emits both call these skeletons, passing
//! closures for what is particular to a node (which child, in which state, with which
//! parameters), so the two agree by construction and emitted code keeps its specialization.
//!
//! A [`Mode`] says what a traversal does besides finding hits. [`Full`] counts every visit and
//! test (for `--stats`) and guards the recursion depth; [`Lean`] does neither, and is used only
//! when no counters are asked for and the model's build proved every path shorter than the
//! depth limit (so the guard could never fire).

use crate::expr::child_instance;
use crate::geometry::bounds::Aabb;
use crate::geometry::material::Shade;
use crate::geometry::primitive::Shape;
use crate::geometry::ray::Ray;
use crate::geometry::span::{self, SpanList, Surface};
use crate::geometry::transform;
use crate::graph::prepared::{Prepared, StateId};
use crate::graph::{CsgOp, NodeId};
pub use crate::trace::at::{At, CsgNode, Entry, TNode};
use crate::trace::model::{Hit, Scratch};
use crate::trace::tapered::TaperedRay;
use glam::DAffine3;
use std::borrow::Cow;

/// What a traversal does besides finding hits.
pub trait Mode: 'static {
    /// Count node visits, box tests and primitive tests.
    const COUNT: bool;
    /// Check the recursion depth against the limit.
    const GUARD: bool;
}

/// Counters and the depth guard: for `--stats`, and for models whose termination the build
/// could not prove.
pub enum Full {}

/// Neither: where nothing is counted and every path is known to end within the limit.
pub enum Lean {}

impl Mode for Full {
    const COUNT: bool = true;
    const GUARD: bool = true;
}

impl Mode for Lean {
    const COUNT: bool = false;
    const GUARD: bool = false;
}

/// Whether a traversal from the root may run [`Lean`].
#[inline]
pub fn lean(pre: &Prepared, cx: &Scratch) -> bool {
    !cx.count
        && if cx.footprint.is_on() {
            pre.lod_proven()
        } else {
            pre.depth_proven()
        }
}

/// Level of detail at S-node `id` in `state`, having chosen branch `branch` (`otherwise`
/// last): the node to visit instead, its terminal branch, when that branch recurses and the
/// instance — its box, where the ray enters it — is too small for the ray's footprint
/// (see [`crate::graph::lod`]); counted, in any mode. `params(cx)` gives the parameter
/// values, read only then.
#[inline(always)]
pub fn lod_cut<P: AsRef<[f64]>, R: TraceRay>(
    At { pre, id, state }: At,
    branch: usize,
    ray: &R,
    (t_min, t_max): (f64, f64),
    cx: &mut Scratch,
    params: impl FnOnce(&Scratch) -> P,
) -> Option<(NodeId, StateId)> {
    if !cx.footprint.is_on() || !state.is_cached() {
        return None;
    }
    let terminal = pre.lod_terminal(id, branch)?;
    let b = pre.box_of(state);
    let (t0, _) = ray.enters(&b, t_min, t_max)?;
    // The renderer's rays have unit directions: a local length over the ray's local speed
    // where it enters is a world length.
    if !cx.footprint.too_small(b.diagonal() / ray.speed(t0), t0) {
        return None;
    }
    let state = pre.terminal_state(terminal, params(cx).as_ref(), cx.instance);
    // The build walked the branch the S-node chose here, not the terminal one: a tapered ray
    // goes on in closed form only into a terminal state the cache knows keeps its axis, and
    // is traced in full otherwise.
    if !ray.can_enter(pre, state) {
        return None;
    }
    // Counted in every mode (as rays are): `nlcsg chart` reports it without `--stats`.
    cx.stats.lod_cuts += 1;
    Some((terminal, state))
}

/// The two kinds of ray a traversal is instantiated for: straight, or a straight ray seen
/// through a linear taper ([`TaperedRay`]). The skeletons below ask which one they have; each
/// instantiation keeps only its own branch.
pub trait TraceRay {
    /// Where the ray is inside `b` within `(t_min, t_max)`.
    fn enters(&self, b: &Aabb, t_min: f64, t_max: f64) -> Option<(f64, f64)>;
    /// [`TraceRay::enters`] for many boxes over one interval (a union's children): what does
    /// not depend on the box is computed once.
    fn box_test(&self, t_min: f64, t_max: f64) -> impl Fn(&Aabb) -> Option<(f64, f64)> + '_;
    /// The interval a child whose box the ray meets over `(t0, t1)` ([`TraceRay::enters`]) is
    /// visited over. A straight ray keeps `(t_min, t_max)`; a tapered one is narrowed to the
    /// box (with a margin for rounding), as what is below it takes the curve about the middle
    /// of its interval ([`TaperedRay::within`]).
    fn within_box(&self, t: (f64, f64), t_min: f64, t_max: f64) -> (f64, f64);
    /// How fast the ray moves in this frame at `t`: local length per unit of `t`.
    fn speed(&self, t: f64) -> f64;
    /// Whether the ray may be traced below `state` as it is.
    fn can_enter(&self, pre: &Prepared, state: StateId) -> bool;
    /// The ray, when it is straight.
    fn straight(&self) -> Option<&Ray>;
    /// The ray, when it is a straight ray through a linear taper.
    fn tapered(&self) -> Option<&TaperedRay<'_>>;
}

impl TraceRay for Ray {
    #[inline(always)]
    fn enters(&self, b: &Aabb, t_min: f64, t_max: f64) -> Option<(f64, f64)> {
        b.hit(self, t_min, t_max)
    }
    #[inline(always)]
    fn box_test(&self, t_min: f64, t_max: f64) -> impl Fn(&Aabb) -> Option<(f64, f64)> + '_ {
        move |b| b.hit(self, t_min, t_max)
    }
    #[inline(always)]
    fn within_box(&self, _: (f64, f64), t_min: f64, t_max: f64) -> (f64, f64) {
        (t_min, t_max)
    }
    #[inline(always)]
    fn speed(&self, _: f64) -> f64 {
        self.dir.length()
    }
    #[inline(always)]
    fn can_enter(&self, _: &Prepared, _: StateId) -> bool {
        true
    }
    #[inline(always)]
    fn straight(&self) -> Option<&Ray> {
        Some(self)
    }
    #[inline(always)]
    fn tapered(&self) -> Option<&TaperedRay<'_>> {
        None
    }
}

impl TraceRay for TaperedRay<'_> {
    #[inline(always)]
    fn enters(&self, b: &Aabb, t_min: f64, t_max: f64) -> Option<(f64, f64)> {
        self.local.enters(b, t_min, t_max)
    }
    #[inline(always)]
    fn box_test(&self, t_min: f64, t_max: f64) -> impl Fn(&Aabb) -> Option<(f64, f64)> + '_ {
        let slack = self.local.slack(t_min, t_max);
        move |b| self.local.enters_with(b, t_min, t_max, &slack)
    }
    #[inline(always)]
    fn within_box(&self, (t0, t1): (f64, f64), t_min: f64, t_max: f64) -> (f64, f64) {
        let pad = crate::trace::tapered::rounding_margin(t0, t1);
        ((t0 - pad).max(t_min), (t1 + pad).min(t_max))
    }
    #[inline(always)]
    fn speed(&self, t: f64) -> f64 {
        self.local.velocity(t).length()
    }
    #[inline(always)]
    fn can_enter(&self, pre: &Prepared, state: StateId) -> bool {
        pre.keeps_axis(state, self.local.axis())
    }
    #[inline(always)]
    fn straight(&self) -> Option<&Ray> {
        None
    }
    #[inline(always)]
    fn tapered(&self) -> Option<&TaperedRay<'_>> {
        Some(self)
    }
}

/// Counts a box test.
#[inline(always)]
pub fn count_box<M: Mode>(cx: &mut Scratch) {
    if M::COUNT {
        cx.stats.box_tests += 1;
    }
}

/// One node visit for a first hit: the depth guard and the visit counter around `body`.
#[inline(always)]
pub fn visit<M: Mode>(
    pre: &Prepared,
    cx: &mut Scratch,
    body: impl FnOnce(&mut Scratch) -> Option<Surface>,
) -> Option<Surface> {
    if M::GUARD {
        if cx.depth >= pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            return None;
        }
        cx.depth += 1;
    }
    if M::COUNT {
        cx.stats.node_visits += 1;
    }
    let r = body(cx);
    if M::GUARD {
        cx.depth -= 1;
    }
    r
}

/// One node visit for spans: as [`visit`]; a cut-off path has no spans.
#[inline(always)]
pub fn visit_spans<M: Mode>(
    pre: &Prepared,
    cx: &mut Scratch,
    out: &mut SpanList,
    body: impl FnOnce(&mut Scratch, &mut SpanList),
) {
    if M::GUARD {
        if cx.depth >= pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            out.clear();
            return;
        }
        cx.depth += 1;
    }
    if M::COUNT {
        cx.stats.node_visits += 1;
    }
    out.clear();
    body(cx, out);
    if M::GUARD {
        cx.depth -= 1;
    }
}

/// The instance identity of child `i` below `parent`: only models that read `hash` need it
/// (`INSTANCES`); the others keep 0, which their bounds cache does not key on.
#[inline(always)]
pub fn instance<const INSTANCES: bool>(parent: u64, i: usize) -> u64 {
    if INSTANCES {
        child_instance(parent, i)
    } else {
        parent
    }
}

/// A node that is an error where it is reached (`NodeKind::Fail`), met in a state the build
/// did not check: empty, counted as invalid.
#[inline(always)]
pub fn fail(cx: &mut Scratch) -> Option<Surface> {
    cx.stats.invalid_instances += 1;
    None
}

/// A primitive's first hit, given its shape (`None`: invalid in this state, counted).
#[inline(always)]
pub fn primitive_first<M: Mode>(
    shape: Option<Shape>,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
    cx: &mut Scratch,
) -> Option<Surface> {
    let Some(shape) = shape else {
        cx.stats.invalid_instances += 1;
        return None;
    };
    primitive_hit::<M>(shape.first_hit(ray, t_min, t_max), cx)
}

/// A primitive's first hit for either kind of ray: `straight` computes it for a straight ray
/// (compiled code calls a primitive's own function, by kind), and a tapered ray traces the
/// primitive's `shape` (`None`: invalid here, counted) in state `state`.
#[inline(always)]
pub fn primitive_first_ray<const ANY: bool, M: Mode, R: TraceRay>(
    ray: &R,
    pre: &Prepared,
    state: StateId,
    (t_min, t_max): (f64, f64),
    cx: &mut Scratch,
    straight: impl FnOnce(&Ray, &mut Scratch) -> Option<Surface>,
    shape: impl FnOnce() -> Option<Shape>,
) -> Option<Surface> {
    if let Some(r) = ray.straight() {
        return straight(r, cx);
    }
    let r = ray.tapered()?;
    let Some(shape) = shape() else {
        cx.stats.invalid_instances += 1;
        return None;
    };
    let bounds = pre.box_of(state);
    let hit = r.first_hit::<ANY>(
        &shape,
        &bounds,
        &cx.refining(pre),
        (t_min, t_max),
        &mut cx.refine,
    );
    // Its chord's error is the innermost taper's to settle (see `CHORD_ERROR_PENDING`).
    primitive_hit::<M>(hit, cx).map(|s| Surface {
        t_error: crate::trace::tapered::CHORD_ERROR_PENDING,
        ..s
    })
}

/// A first hit computed by a primitive's own function (compiled code calls them by kind).
#[inline(always)]
pub fn primitive_hit<M: Mode>(
    hit: Option<(f64, glam::DVec3)>,
    cx: &mut Scratch,
) -> Option<Surface> {
    if M::COUNT {
        cx.stats.primitive_tests += 1;
    }
    hit.map(|(t, normal)| Surface::new(t, normal))
}

/// A primitive's spans.
#[inline(always)]
pub fn primitive_spans<M: Mode>(
    shape: Option<Shape>,
    ray: &Ray,
    cx: &mut Scratch,
    out: &mut SpanList,
) {
    let Some(shape) = shape else {
        cx.stats.invalid_instances += 1;
        return;
    };
    if M::COUNT {
        cx.stats.primitive_tests += 1;
    }
    shape.spans(ray, out);
}

/// Calls `f` with a union's scratch for `n` children: on the stack for a few (most unions),
/// else a buffer of `cx.orders`, taken out while the union is traversed (a nested wide union
/// takes another) and put back after, so that it is grown once and then reused. (A `SmallVec`
/// of 24 made for every union, and moved, cost the interpreter a copy of 576 bytes a union,
/// 2.5% of its instructions on the palms, and went to the heap for more than 24 children.)
#[inline(always)]
pub fn with_order<T>(
    n: usize,
    cx: &mut Scratch,
    f: impl FnOnce(&mut [Entry], &mut Scratch) -> T,
) -> T {
    const FEW: usize = 8;
    if n <= FEW {
        let mut order = [Entry::UNSET; FEW];
        return f(&mut order[..n], cx);
    }
    let mut order = cx.orders.pop().unwrap_or_default();
    order.clear();
    order.resize(n, Entry::UNSET);
    let hit = f(&mut order, cx);
    cx.orders.push(order);
    hit
}

/// A union's first hit (paper §4.2): the children whose boxes the ray meets, front to back by
/// box entry (ties by child order), stopping once the next box starts behind the nearest hit
/// (shadow rays, `ANY`, at the first hit). `order` is scratch for `n` children;
/// `child_state(i, instance, cx)` is child `i`'s state, `child(i, state, t_min, t_max, cx)`
/// visits it over the part of the ray that may be inside it ([`TraceRay::within_box`]).
#[inline(always)]
pub fn union_first<const ANY: bool, const INSTANCES: bool, M: Mode, R: TraceRay>(
    pre: &Prepared,
    order: &mut [Entry],
    ray: &R,
    (t_min, mut t_max): (f64, f64),
    cx: &mut Scratch,
    mut child_state: impl FnMut(usize, u64, &mut Scratch) -> StateId,
    mut child: impl FnMut(usize, StateId, f64, f64, &mut Scratch) -> Option<Surface>,
) -> Option<Surface> {
    let parent = cx.instance;
    let mut len = 0;
    let enters = ray.box_test(t_min, t_max);
    for i in 0..order.len() {
        let cs = child_state(i, instance::<INSTANCES>(parent, i), cx);
        count_box::<M>(cx);
        if let Some((t0, t1)) = enters(&pre.box_of(cs)) {
            order[len] = Entry {
                t0,
                t1,
                child: i as u32,
                state: cs,
            };
            len += 1;
        }
    }
    let order = &mut order[..len];
    sort_by_entry(order);
    let mut best = None;
    for e in order.iter() {
        if e.t0 >= t_max {
            break;
        }
        let i = e.child as usize;
        cx.instance = instance::<INSTANCES>(parent, i);
        let (lo, hi) = ray.within_box((e.t0, e.t1), t_min, t_max);
        if let Some(h) = child(i, e.state, lo, hi, cx) {
            t_max = h.t;
            best = Some(h);
            if ANY {
                break;
            }
        }
    }
    cx.instance = parent;
    best
}

/// Sorts entries by entry `t`, ties by child index: an insertion sort, as a union has a
/// handful of children (entries are pushed in child order, so it is stable).
#[inline(always)]
fn sort_by_entry(order: &mut [Entry]) {
    for i in 1..order.len() {
        let x = order[i];
        let mut j = i;
        while j > 0 && order[j - 1].t0.total_cmp(&x.t0).is_gt() {
            order[j] = order[j - 1];
            j -= 1;
        }
        order[j] = x;
    }
}

/// The spans of a CSG node of `n` children: each child's spans (where the ray meets its box)
/// folded into `out` by `op`, stopping early once an intersection or difference is empty.
#[inline(always)]
pub fn csg_spans<const INSTANCES: bool, M: Mode>(
    pre: &Prepared,
    CsgNode { op, children: n }: CsgNode,
    ray: &Ray,
    cx: &mut Scratch,
    out: &mut SpanList,
    mut child_state: impl FnMut(usize, u64, &mut Scratch) -> StateId,
    mut child: impl FnMut(usize, StateId, &mut Scratch, &mut SpanList),
) {
    let parent = cx.instance;
    let mut spans = SpanList::new();
    let mut acc = SpanList::new();
    for i in 0..n {
        let inst = instance::<INSTANCES>(parent, i);
        let cs = child_state(i, inst, cx);
        count_box::<M>(cx);
        spans.clear();
        if pre
            .box_of(cs)
            .hit(ray, f64::NEG_INFINITY, f64::INFINITY)
            .is_some()
        {
            cx.instance = inst;
            child(i, cs, cx, &mut spans);
        }
        if i == 0 {
            std::mem::swap(out, &mut spans);
        } else {
            match op {
                CsgOp::Union => span::union(out, &spans, &mut acc),
                CsgOp::Intersection => span::intersection(out, &spans, &mut acc),
                CsgOp::Difference => span::difference(out, &spans, &mut acc),
            }
            std::mem::swap(out, &mut acc);
        }
        if out.is_empty() && op != CsgOp::Union {
            break;
        }
    }
    cx.instance = parent;
}

/// [`csg_first`] for either kind of ray: a tapered ray never enters a subtree with a CSG node
/// that is not a union (see `Prepared::keeps_axis`).
#[inline(always)]
pub fn csg_first_ray<R: TraceRay>(
    ray: &R,
    t_min: f64,
    t_max: f64,
    spans: impl FnOnce(&Ray, &mut SpanList),
) -> Option<Surface> {
    let ray = ray.straight()?;
    csg_first(t_min, t_max, |out| spans(ray, out))
}

/// The first hit of a CSG node that is not a union: its spans' first crossing.
#[inline(always)]
pub fn csg_first(t_min: f64, t_max: f64, spans: impl FnOnce(&mut SpanList)) -> Option<Surface> {
    let mut out = SpanList::new();
    spans(&mut out);
    span::first_crossing(&out, t_min, t_max)
}

/// How a T-node maps a ray in a state: the constant map its list fused into (`fixed`), the
/// identity, the state's affine map, or a curved ray.
enum Way<'a> {
    Identity,
    /// An affine map, by its parent → child half.
    Affine(Cow<'a, glam::DAffine3>),
    Curved,
}

#[inline(always)]
fn way<'a>(pre: &'a Prepared, state: StateId, fixed: Option<&'a DAffine3>) -> Way<'a> {
    if let Some(m) = fixed {
        return Way::Affine(Cow::Borrowed(m));
    }
    if pre.is_identity(state) {
        return Way::Identity;
    }
    match pre.state_map(state) {
        Some(m) => Way::Affine(Cow::Owned(m)),
        None => Way::Curved,
    }
}

/// A T-node's first hit (`ANY`: any hit, for shadow rays). `child(ray, t_min, t_max, cx)`
/// visits the child (in state `child_state`) with a ray in its frame, and `tapered` (if any)
/// with a tapered one (see [`crate::trace::tapered`]); `params(cx)` gives the parameter
/// values, read only for a curved ray.
#[inline(always)]
pub fn transform_first<const ANY: bool, P: AsRef<[f64]>>(
    t: TNode,
    ray: &Ray,
    (t_min, t_max): (f64, f64),
    cx: &mut Scratch,
    params: impl FnOnce(&Scratch) -> P,
    mut child: impl FnMut(&Ray, f64, f64, &mut Scratch) -> Option<Surface>,
    mut tapered: Option<impl FnMut(&TaperedRay, f64, f64, &mut Scratch) -> Option<Surface>>,
) -> Option<Surface> {
    match way(t.at.pre, t.at.state, t.fixed) {
        Way::Identity => child(ray, t_min, t_max, cx),
        Way::Affine(map) => {
            let map = &*map;
            child(&transform::ray_to_local(map, ray), t_min, t_max, cx).map(|h| Surface {
                normal: transform::normal_to_parent(map, h.normal),
                ..h
            })
        }
        Way::Curved => {
            let params = params(cx);
            crate::trace::curved::transform_first_hit::<ANY>(
                t,
                params.as_ref(),
                ray,
                (t_min, t_max),
                cx,
                child,
                tapered.as_mut().map(|f| f as crate::trace::curved::Tapered),
            )
        }
    }
}

/// A T-node's first hit for either kind of ray (see [`transform_first`] and
/// [`transform_first_tapered`]): `child` visits the child with a straight ray, `tapered` with a
/// tapered one.
#[inline(always)]
pub fn transform_first_ray<const ANY: bool, P: AsRef<[f64]>, R: TraceRay>(
    ray: &R,
    t: TNode,
    range: (f64, f64),
    cx: &mut Scratch,
    params: impl FnOnce(&Scratch) -> P,
    child: impl FnMut(&Ray, f64, f64, &mut Scratch) -> Option<Surface>,
    tapered: Option<impl FnMut(&TaperedRay, f64, f64, &mut Scratch) -> Option<Surface>>,
) -> Option<Surface> {
    if let Some(r) = ray.straight() {
        return transform_first::<ANY, P>(t, r, range, cx, params, child, tapered);
    }
    let r = ray.tapered()?;
    // A tapered ray reaches only nodes that have a tapered walk below: were it not so, the
    // miss is counted where `--stats` shows it, not silent.
    let Some(mut tapered) = tapered else {
        cx.stats.invalid_instances += 1;
        return None;
    };
    transform_first_tapered::<ANY>(t, r, range, cx, |r, lo, hi, cx| tapered(r, lo, hi, cx))
}

/// A tapered walk of a T-node's child, as a plain function.
pub type TaperedWalk = fn(&TaperedRay, f64, f64, &mut Scratch) -> Option<Surface>;

/// What compiled code passes for the tapered walk of a T-node no tapered ray can reach: none.
pub const NO_TAPERED: Option<TaperedWalk> = None;

/// A T-node's first hit for a tapered ray: the node's map keeps the taper's axis (the bounds
/// cache said so of the subtree the ray entered), so it is the identity, affine, or a nested
/// linear taper about the same axis, which the ray follows in closed form too.
#[inline(always)]
pub fn transform_first_tapered<const ANY: bool>(
    t: TNode,
    ray: &TaperedRay,
    (t_min, t_max): (f64, f64),
    cx: &mut Scratch,
    child: impl FnOnce(&TaperedRay, f64, f64, &mut Scratch) -> Option<Surface>,
) -> Option<Surface> {
    let (pre, state) = (t.at.pre, t.at.state);
    match way(pre, state, t.fixed) {
        Way::Identity => child(ray, t_min, t_max, cx),
        Way::Affine(map) => {
            let map = &*map;
            child(&ray.to_local(map), t_min, t_max, cx).map(|h| Surface {
                normal: transform::normal_to_parent(map, h.normal),
                ..h
            })
        }
        Way::Curved => {
            let b = pre.box_of(state);
            let hit = pre.state_warp(state).and_then(|w| {
                ray.through::<ANY>(
                    &b,
                    &w.view(),
                    &cx.refining(pre),
                    (t_min, t_max),
                    |r, lo, hi| {
                        cx.refine.nested_tapers += 1;
                        child(r, lo, hi, cx)
                    },
                )
            });
            // Not of that form: the ray is never tapered here (counted, were it so, where
            // `--stats` shows it).
            hit.unwrap_or_else(|| {
                cx.stats.invalid_instances += 1;
                None
            })
        }
    }
}

/// A T-node's spans, as [`transform_first`].
#[inline(always)]
pub fn transform_spans<P: AsRef<[f64]>>(
    t: TNode,
    ray: &Ray,
    cx: &mut Scratch,
    out: &mut SpanList,
    params: impl FnOnce(&Scratch) -> P,
    mut child: impl FnMut(&Ray, &mut Scratch, &mut SpanList),
) {
    match way(t.at.pre, t.at.state, t.fixed) {
        Way::Identity => child(ray, cx, out),
        Way::Affine(map) => {
            let map = &*map;
            child(&transform::ray_to_local(map, ray), cx, out);
            for s in out.iter_mut() {
                s.enter.normal = transform::normal_to_parent(map, s.enter.normal);
                s.exit.normal = transform::normal_to_parent(map, s.exit.normal);
            }
        }
        Way::Curved => {
            let params = params(cx);
            crate::trace::curved::transform_spans(t, params.as_ref(), ray, cx, out, child)
        }
    }
}

/// A material node's first hit: the child's, shaded here unless a material below shaded it
/// (the innermost material wins).
#[inline(always)]
pub fn material_first(
    hit: Option<Surface>,
    shade: impl FnOnce() -> Option<Shade>,
) -> Option<Surface> {
    let mut h = hit?;
    if h.shade.is_none() {
        h.shade = shade();
    }
    Some(h)
}

/// A material node's spans: every unshaded surface shaded here, the shade evaluated once.
#[inline(always)]
pub fn material_spans(out: &mut SpanList, shade: impl FnOnce() -> Option<Shade>) {
    let mut shade = Some(shade);
    let mut value = None;
    for s in out.iter_mut() {
        for surface in [&mut s.enter, &mut s.exit] {
            if surface.shade.is_none() {
                if let Some(f) = shade.take() {
                    value = f();
                }
                surface.shade = value;
            }
        }
    }
}

/// The root query of `intersect`: the root box, then the graph from the root state, in the
/// mode the scratch and the build allow. `root::<M>(cx)` visits the root.
#[inline(always)]
pub fn intersect(
    pre: &Prepared,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
    cx: &mut Scratch,
    root_full: impl FnOnce(&mut Scratch) -> Option<Surface>,
    root_lean: impl FnOnce(&mut Scratch) -> Option<Surface>,
) -> Option<Hit> {
    let lean = lean(pre, cx);
    cx.stats.rays += 1;
    if !lean {
        cx.stats.box_tests += 1;
    }
    pre.root_bounds().hit(ray, t_min, t_max)?;
    cx.instance = 0;
    let s = if lean { root_lean(cx) } else { root_full(cx) }?;
    Some(Hit {
        t: s.t,
        normal: s.normal,
        shade: s.shade.unwrap_or_default(),
        error: s.t_error * ray.dir.length(),
    })
}

/// The root query of `occluded` (shadow rays): as [`intersect`], any hit will do.
#[inline(always)]
pub fn occluded(
    pre: &Prepared,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
    cx: &mut Scratch,
    root_full: impl FnOnce(&mut Scratch) -> Option<Surface>,
    root_lean: impl FnOnce(&mut Scratch) -> Option<Surface>,
) -> bool {
    let lean = lean(pre, cx);
    cx.stats.rays += 1;
    if !lean {
        cx.stats.box_tests += 1;
    }
    if pre.root_bounds().hit(ray, t_min, t_max).is_none() {
        return false;
    }
    cx.instance = 0;
    if lean { root_lean(cx) } else { root_full(cx) }.is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn children_sort_front_to_back_ties_in_child_order() {
        let mut rng = 7u64;
        for n in 0..30 {
            let mut v: Vec<Entry> = (0..n)
                .map(|i| {
                    rng = crate::expr::mix64(rng + 1);
                    Entry {
                        t0: (rng % 5) as f64 - 2.0,
                        t1: rng as f64,
                        child: i as u32,
                        state: StateId::UNCACHED,
                    }
                })
                .collect();
            let key = |e: &Entry| (e.t0, e.child, e.t1);
            let mut want: Vec<_> = v.iter().map(key).collect();
            want.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            sort_by_entry(&mut v);
            let v: Vec<_> = v.iter().map(key).collect();
            assert_eq!(v, want);
        }
    }
}
