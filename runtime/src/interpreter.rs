//! The interpreter: implements [`Model`] by walking the graph IR per ray (paper §4). Rays are
//! transformed down the graph, never objects, and nothing is expanded: the model's memory is the
//! graph plus the bounded cache of boxes of [`Prepared`]. It is written as a fair baseline for
//! compiled models: constant parts are computed once, the bounds cache is shared, and nothing
//! allocates per ray; what remains is interpretation (matching on node kinds, walking
//! expression trees, parameters in a vector).

use crate::bounds::Aabb;
use crate::error::Result;
use crate::expr::{child_instance, Env, ParamId};
use crate::graph::{CsgOp, Graph, NodeId, NodeKind};
use crate::material::Shade;
use crate::model::{Hit, Model, ModelMemory, Scratch};
use crate::prepared::{eval_shade, eval_shape, Options, Prepared};
use crate::primitive::{Shape, ShapeKind};
use crate::ray::Ray;
use crate::span::{self, SpanList, Surface};
use smallvec::SmallVec;

pub struct Interpreter {
    pre: Prepared,
}

fn env(params: &[f64], instance: u64) -> Env<'_> {
    Env::new(params, instance)
}

impl Interpreter {
    /// Builds an interpreter for `graph` at parameter values `values` (one per parameter).
    pub fn new(graph: &Graph, values: &[f64]) -> Result<Interpreter> {
        Interpreter::with_options(graph, values, Options::default())
    }

    /// [`Interpreter::new`] at the graph's defaults with `overrides` applied by name.
    pub fn with_overrides(graph: &Graph, overrides: &[(String, f64)]) -> Result<Interpreter> {
        let v = graph.values_with(overrides)?;
        Interpreter::new(graph, &v)
    }

    pub fn with_options(graph: &Graph, values: &[f64], options: Options) -> Result<Interpreter> {
        Ok(Interpreter {
            pre: Prepared::new(graph, values, options)?,
        })
    }

    pub fn prepared(&self) -> &Prepared {
        &self.pre
    }

    pub fn graph(&self) -> &Graph {
        self.pre.graph()
    }

    pub fn values(&self) -> &[f64] {
        self.pre.values()
    }

    /// Readies any scratch for a ray from the root: the parameters at the model's values (a
    /// scratch made elsewhere, or `Scratch::default()`, has none), at the root instance. C-nodes
    /// restore what they assign, so after the first ray this is a comparison of a few values.
    #[inline]
    fn enter(&self, cx: &mut Scratch) {
        if cx.params.as_slice() != self.values() {
            cx.params.clear();
            cx.params.extend_from_slice(self.values());
        }
        cx.instance = 0;
        cx.depth = 0;
    }

    /// See [`Prepared::state_bounds`]; `None` also for a node the graph does not have or a
    /// parameter slice of the wrong length.
    pub fn state_bounds(&self, id: NodeId, params: &[f64], instance: u64) -> Option<Aabb> {
        if id.index() >= self.graph().nodes.len() || params.len() != self.values().len() {
            return None;
        }
        self.pre.state_bounds(id, params, instance)
    }

    #[inline]
    fn box_of(&self, state: u32) -> Aabb {
        self.pre.box_of(state)
    }

    #[inline]
    fn child_state(
        &self,
        state: u32,
        k: usize,
        child: NodeId,
        instance: u64,
        cx: &mut Scratch,
    ) -> u32 {
        match self.pre.edge(state, k) {
            Some(s) => s,
            None => self
                .pre
                .find_state(child, &cx.params, instance, &mut cx.stats),
        }
    }

    fn visit<const ANY: bool>(
        &self,
        id: NodeId,
        state: u32,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut Scratch,
    ) -> Option<Surface> {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            return None;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        let r = self.visit_node::<ANY>(id, state, ray, t_min, t_max, cx);
        cx.depth -= 1;
        r
    }

    fn visit_node<const ANY: bool>(
        &self,
        id: NodeId,
        state: u32,
        ray: &Ray,
        t_min: f64,
        mut t_max: f64,
        cx: &mut Scratch,
    ) -> Option<Surface> {
        match &self.graph().nodes[id.index()].kind {
            NodeKind::Primitive { shape, args } => {
                let shape = self.shape(id, *shape, args, cx)?;
                cx.stats.primitive_tests += 1;
                shape
                    .first_hit(ray, t_min, t_max)
                    .map(|(t, normal)| Surface::new(t, normal))
            }
            NodeKind::Csg {
                op: CsgOp::Union,
                children,
            } => {
                // Front to back by box entry; stop once the next box starts behind the hit.
                let parent = cx.instance;
                let mut order: SmallVec<[(f64, u32, u32); 24]> = SmallVec::new();
                for (i, &c) in children.iter().enumerate() {
                    let cs = self.child_state(state, i, c, child_instance(parent, i), cx);
                    cx.stats.box_tests += 1;
                    if let Some((t0, _)) = self.box_of(cs).hit(ray, t_min, t_max) {
                        order.push((t0, i as u32, cs));
                    }
                }
                order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                let mut best = None;
                for (t0, i, cs) in order {
                    if t0 >= t_max {
                        break;
                    }
                    cx.instance = child_instance(parent, i as usize);
                    let child = children[i as usize];
                    if let Some(h) = self.visit::<ANY>(child, cs, ray, t_min, t_max, cx) {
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
            NodeKind::Csg { .. } => {
                let mut spans = SpanList::new();
                self.spans_node(id, state, ray, cx, &mut spans);
                span::first_crossing(&spans, t_min, t_max)
            }
            NodeKind::Transform { child, .. } => {
                let cs = self.child_state(state, 0, *child, cx.instance, cx);
                if self.pre.is_identity(state) {
                    return self.visit::<ANY>(*child, cs, ray, t_min, t_max, cx);
                }
                if let Some(map) = self.pre.fixed_map(id).or_else(|| self.pre.state_map(state)) {
                    let local = map.ray_to_local(ray);
                    return self
                        .visit::<ANY>(*child, cs, &local, t_min, t_max, cx)
                        .map(|h| Surface {
                            normal: map.normal_to_parent(h.normal),
                            ..h
                        });
                }
                // Parameter-dependent beyond the cache, or nonlinear: the shared path.
                let params: SmallVec<[f64; 8]> = SmallVec::from_slice(&cx.params);
                crate::curved::transform_first_hit(
                    &self.pre,
                    id,
                    state,
                    &params,
                    cs,
                    ray,
                    t_min,
                    t_max,
                    cx,
                    |r, lo, hi, cx| self.visit::<ANY>(*child, cs, r, lo, hi, cx),
                )
            }
            NodeKind::Calc { assign, child } => {
                let saved = self.assign(assign, cx);
                let cs = self.child_state(state, 0, *child, cx.instance, cx);
                let r = self.visit::<ANY>(*child, cs, ray, t_min, t_max, cx);
                Self::restore(assign, &saved, cx);
                r
            }
            NodeKind::Select {
                branches,
                otherwise,
            } => {
                let next = self.choose(branches, *otherwise, cx);
                let cs = self.child_state(state, 0, next, cx.instance, cx);
                self.visit::<ANY>(next, cs, ray, t_min, t_max, cx)
            }
            NodeKind::Material { spec, child } => {
                let cs = self.child_state(state, 0, *child, cx.instance, cx);
                let mut h = self.visit::<ANY>(*child, cs, ray, t_min, t_max, cx)?;
                if h.shade.is_none() {
                    h.shade = self.material(id, spec, cx);
                }
                Some(h)
            }
            NodeKind::Undefined => None,
        }
    }

    /// The primitive's shape: fixed, or evaluated for the current state (an invalid one, in a
    /// state the up-front walk did not reach, is skipped and counted).
    #[inline]
    fn shape(
        &self,
        id: NodeId,
        kind: ShapeKind,
        args: &[crate::expr::Expr],
        cx: &mut Scratch,
    ) -> Option<Shape> {
        if let Some(s) = self.pre.fixed_shape(id) {
            return Some(s);
        }
        match eval_shape(kind, args, &env(&cx.params, cx.instance)) {
            Ok(s) => Some(s),
            Err(_) => {
                cx.stats.invalid_instances += 1;
                None
            }
        }
    }

    fn material(
        &self,
        id: NodeId,
        spec: &crate::graph::MaterialSpec,
        cx: &Scratch,
    ) -> Option<Shade> {
        self.pre
            .fixed_shade(id)
            .or_else(|| eval_shade(spec, &env(&cx.params, cx.instance)))
    }

    fn assign(
        &self,
        assign: &[(ParamId, crate::expr::Expr)],
        cx: &mut Scratch,
    ) -> SmallVec<[f64; 4]> {
        let mut saved = SmallVec::new();
        for (p, e) in assign {
            let v = e.eval(&env(&cx.params, cx.instance));
            saved.push(cx.params[p.index()]);
            cx.params[p.index()] = v;
        }
        saved
    }

    fn restore(assign: &[(ParamId, crate::expr::Expr)], saved: &[f64], cx: &mut Scratch) {
        for ((p, _), old) in assign.iter().zip(saved).rev() {
            cx.params[p.index()] = *old;
        }
    }

    fn choose(
        &self,
        branches: &[(crate::expr::Expr, NodeId)],
        otherwise: NodeId,
        cx: &Scratch,
    ) -> NodeId {
        let e = env(&cx.params, cx.instance);
        branches
            .iter()
            .find(|(cond, _)| cond.eval(&e) != 0.0)
            .map_or(otherwise, |b| b.1)
    }

    /// All spans of the whole line of `ray` inside the solid below `id`, in `id`'s frame.
    fn spans(&self, id: NodeId, state: u32, ray: &Ray, cx: &mut Scratch, out: &mut SpanList) {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            out.clear();
            return;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        self.spans_node(id, state, ray, cx, out);
        cx.depth -= 1;
    }

    fn spans_node(&self, id: NodeId, state: u32, ray: &Ray, cx: &mut Scratch, out: &mut SpanList) {
        out.clear();
        match &self.graph().nodes[id.index()].kind {
            NodeKind::Primitive { shape, args } => {
                if let Some(shape) = self.shape(id, *shape, args, cx) {
                    cx.stats.primitive_tests += 1;
                    shape.spans(ray, out);
                }
            }
            NodeKind::Csg { op, children } => {
                let parent = cx.instance;
                let mut child = SpanList::new();
                let mut acc = SpanList::new();
                for (i, &c) in children.iter().enumerate() {
                    let inst = child_instance(parent, i);
                    let cs = self.child_state(state, i, c, inst, cx);
                    cx.stats.box_tests += 1;
                    child.clear();
                    if self
                        .box_of(cs)
                        .hit(ray, f64::NEG_INFINITY, f64::INFINITY)
                        .is_some()
                    {
                        cx.instance = inst;
                        self.spans(c, cs, ray, cx, &mut child);
                    }
                    if i == 0 {
                        std::mem::swap(out, &mut child);
                    } else {
                        match op {
                            CsgOp::Union => span::union(out, &child, &mut acc),
                            CsgOp::Intersection => span::intersection(out, &child, &mut acc),
                            CsgOp::Difference => span::difference(out, &child, &mut acc),
                        }
                        std::mem::swap(out, &mut acc);
                    }
                    if out.is_empty() && *op != CsgOp::Union {
                        break;
                    }
                }
                cx.instance = parent;
            }
            NodeKind::Transform { child, .. } => {
                let cs = self.child_state(state, 0, *child, cx.instance, cx);
                if self.pre.is_identity(state) {
                    self.spans(*child, cs, ray, cx, out);
                    return;
                }
                if let Some(map) = self.pre.fixed_map(id).or_else(|| self.pre.state_map(state)) {
                    let local = map.ray_to_local(ray);
                    self.spans(*child, cs, &local, cx, out);
                    for s in out.iter_mut() {
                        s.enter.normal = map.normal_to_parent(s.enter.normal);
                        s.exit.normal = map.normal_to_parent(s.exit.normal);
                    }
                    return;
                }
                let params: SmallVec<[f64; 8]> = SmallVec::from_slice(&cx.params);
                crate::curved::transform_spans(
                    &self.pre,
                    id,
                    state,
                    &params,
                    cs,
                    ray,
                    cx,
                    out,
                    |r, cx, out| self.spans(*child, cs, r, cx, out),
                );
            }
            NodeKind::Calc { assign, child } => {
                let saved = self.assign(assign, cx);
                let cs = self.child_state(state, 0, *child, cx.instance, cx);
                self.spans(*child, cs, ray, cx, out);
                Self::restore(assign, &saved, cx);
            }
            NodeKind::Select {
                branches,
                otherwise,
            } => {
                let next = self.choose(branches, *otherwise, cx);
                let cs = self.child_state(state, 0, next, cx.instance, cx);
                self.spans(next, cs, ray, cx, out);
            }
            NodeKind::Material { spec, child } => {
                let cs = self.child_state(state, 0, *child, cx.instance, cx);
                self.spans(*child, cs, ray, cx, out);
                let mut shade = None;
                for s in out.iter_mut() {
                    for surface in [&mut s.enter, &mut s.exit] {
                        if surface.shade.is_none() {
                            if shade.is_none() {
                                shade = self.material(id, spec, cx);
                            }
                            surface.shade = shade;
                        }
                    }
                }
            }
            NodeKind::Undefined => {}
        }
    }
}

impl std::fmt::Debug for Interpreter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Interpreter")
            .field("model", &self.graph().name)
            .field("nodes", &self.graph().nodes.len())
            .field("values", &self.values())
            .field("memory", &self.pre.memory())
            .finish()
    }
}

impl Model for Interpreter {
    fn name(&self) -> &str {
        &self.graph().name
    }

    fn scratch(&self) -> Scratch {
        Scratch {
            params: self.values().to_vec(),
            ..Scratch::default()
        }
    }

    fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64, cx: &mut Scratch) -> Option<Hit> {
        cx.stats.rays += 1;
        cx.stats.box_tests += 1;
        self.pre.root_bounds().hit(ray, t_min, t_max)?;
        self.enter(cx);
        let root = self.graph().root;
        self.visit::<false>(root, self.pre.root_state(), ray, t_min, t_max, cx)
            .map(|s| Hit {
                t: s.t,
                normal: s.normal,
                shade: s.shade.unwrap_or_default(),
            })
    }

    fn occluded(&self, ray: &Ray, t_min: f64, t_max: f64, cx: &mut Scratch) -> bool {
        cx.stats.rays += 1;
        cx.stats.box_tests += 1;
        if self.pre.root_bounds().hit(ray, t_min, t_max).is_none() {
            return false;
        }
        self.enter(cx);
        let root = self.graph().root;
        self.visit::<true>(root, self.pre.root_state(), ray, t_min, t_max, cx)
            .is_some()
    }

    fn bounds(&self) -> Aabb {
        self.pre.root_bounds()
    }

    fn memory(&self) -> ModelMemory {
        self.pre.memory()
    }
}
