//! The interpreter: implements [`Model`] by walking the graph IR per ray (paper §4). Rays are
//! transformed down the graph, never objects, and nothing is expanded: the model's memory is the
//! graph plus a bounded cache of boxes per (node, parameter state).
//!
//! Bounds (paper §5.1, DESIGN §6) are computed once, when the interpreter is built, for every
//! reachable (node, state) pair, keyed only on the parameters the node's geometry reads. That
//! walk also checks every reachable instance's arguments (a negative radius, a NaN) and proves
//! that the recursion terminates, so bad models fail before rendering with the node named.

use crate::bounds::Aabb;
use crate::error::{Error, Result};
use crate::expr::{child_instance, Env, ParamId, ParamSet};
use crate::graph::{CsgOp, Graph, NodeId, NodeKind};
use crate::material::Shade;
use crate::model::{Hit, Model, ModelMemory, Scratch};
use crate::primitive::{Shape, ShapeKind};
use crate::ray::Ray;
use crate::span::{self, SpanList, Surface};
use crate::transform::AffineMap;
use glam::Vec3;
use rustc_hash::{FxHashMap, FxHashSet};
use smallvec::SmallVec;

/// Limits of the interpreter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterpreterOptions {
    /// The deepest a path through the graph may go (in nodes). Deeper paths are an error when
    /// the model is built, and a counted cutoff while rendering.
    pub max_depth: u32,
    /// The most (node, state) boxes kept; states beyond it are not culled (and are counted).
    pub bounds_cap: usize,
}

impl Default for InterpreterOptions {
    fn default() -> Self {
        InterpreterOptions {
            max_depth: 512,
            bounds_cap: 1 << 16,
        }
    }
}

/// A (node, values of the parameters its geometry reads) pair.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct StateKey {
    node: u32,
    vals: SmallVec<[u64; 3]>,
}

/// Per-node facts computed once from the graph.
struct NodeInfo {
    /// Parameters the subgraph's geometry reads, in index order.
    reads: SmallVec<[ParamId; 3]>,
    reads_instance: bool,
    /// The fused map of a T-node whose list is constant.
    fixed_map: Option<AffineMap>,
    /// The shape of a primitive whose arguments are constant.
    fixed_shape: Option<Shape>,
    /// The material of a material node whose colour is constant.
    fixed_shade: Option<Shade>,
}

/// A state index meaning "not in the cache".
const NO_STATE: u32 = u32::MAX;

/// One cached (node, parameter state): its box, and where its children's states are listed.
#[derive(Clone, Copy, Debug)]
struct State {
    bounds: Aabb,
    /// Children's states are `edges[first_edge..]`, one per child edge of the node (an S-node
    /// has one: the branch this state takes).
    first_edge: u32,
}

pub struct Interpreter {
    graph: Graph,
    values: Vec<f64>,
    info: Vec<NodeInfo>,
    /// The bounds cache: every reachable (node, state) up to the cap. Rays carry the index of
    /// their state down the graph, so a child's box is two array reads, not a hash lookup.
    states: Vec<State>,
    edges: Vec<u32>,
    /// The same states by key, for finding a state again below a state that was not cached.
    index: FxHashMap<StateKey, u32>,
    root_state: u32,
    root_bounds: Aabb,
    options: InterpreterOptions,
}

fn env<'a>(params: &'a [f64], instance: u64) -> Env<'a> {
    Env { params, instance }
}

fn shade_of(spec: &crate::graph::MaterialSpec, env: &Env) -> Option<Shade> {
    let c = spec.color.each_ref().map(|e| e.eval(env));
    c.iter().all(|v| v.is_finite()).then(|| Shade {
        color: Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32),
        finish: spec.finish,
    })
}

fn eval_shape(kind: ShapeKind, args: &[crate::expr::Expr], env: &Env) -> Result<Shape, String> {
    let mut v = [0.0; 6];
    for (slot, a) in v.iter_mut().zip(args) {
        *slot = a.eval(env);
    }
    Shape::from_args(kind, &v[..args.len().min(6)]).map_err(|e| e.0)
}

impl Interpreter {
    /// Builds an interpreter for `graph` at parameter values `values` (one per parameter).
    pub fn new(graph: &Graph, values: &[f64]) -> Result<Interpreter> {
        Interpreter::with_options(graph, values, InterpreterOptions::default())
    }

    /// [`Interpreter::new`] at the graph's defaults with `overrides` applied by name.
    pub fn with_overrides(graph: &Graph, overrides: &[(String, f64)]) -> Result<Interpreter> {
        let v = graph.values_with(overrides)?;
        Interpreter::new(graph, &v)
    }

    pub fn with_options(
        graph: &Graph,
        values: &[f64],
        options: InterpreterOptions,
    ) -> Result<Interpreter> {
        graph.validate()?;
        if values.len() != graph.params.len() {
            return Err(Error::InvalidGraph {
                node: None,
                message: format!(
                    "{} parameter values for {} parameters",
                    values.len(),
                    graph.params.len()
                ),
            });
        }
        if let Some((p, v)) = graph
            .params
            .iter()
            .zip(values)
            .find(|(_, v)| !v.is_finite())
        {
            return Err(Error::InvalidParameter {
                name: p.name.clone(),
                message: format!("{v} is not a finite number"),
            });
        }
        let graph = graph.folded();
        let reads = graph.geometry_reads();
        let no_params = env(&[], 0);
        let mut info = Vec::with_capacity(graph.nodes.len());
        for (node, r) in graph.nodes.iter().zip(&reads) {
            let invalid = |message: String| Error::InvalidNode {
                node: node.name.clone(),
                message,
            };
            let mut i = NodeInfo {
                reads: r.params().collect(),
                reads_instance: r.reads_instance(),
                fixed_map: None,
                fixed_shape: None,
                fixed_shade: None,
            };
            match &node.kind {
                NodeKind::Transform { ops, .. }
                    if ops
                        .iter()
                        .all(|o| o.exprs().iter().all(|e| e.read_set().is_empty())) =>
                {
                    i.fixed_map = Some(AffineMap::fuse(ops, &no_params).map_err(|e| invalid(e.0))?);
                }
                NodeKind::Primitive { shape, args }
                    if args.iter().all(|a| a.read_set().is_empty()) =>
                {
                    i.fixed_shape = Some(eval_shape(*shape, args, &no_params).map_err(invalid)?);
                }
                NodeKind::Material { spec, .. }
                    if spec.color.iter().all(|c| c.read_set().is_empty()) =>
                {
                    i.fixed_shade =
                        Some(shade_of(spec, &no_params).ok_or_else(|| {
                            invalid("material colour is not a finite number".into())
                        })?);
                }
                _ => {}
            }
            info.push(i);
        }
        let mut interp = Interpreter {
            graph,
            values: values.to_vec(),
            info,
            states: vec![],
            edges: vec![],
            index: FxHashMap::default(),
            root_state: NO_STATE,
            root_bounds: Aabb::EVERYTHING,
            options,
        };
        interp.prepare_bounds()?;
        Ok(interp)
    }

    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The cached box of node `id` (in the frame its output lives in) for a parameter state and
    /// instance identity; `None` when that state was not cached.
    pub fn state_bounds(&self, id: NodeId, params: &[f64], instance: u64) -> Option<Aabb> {
        self.index
            .get(&self.key(id, params, instance))
            .map(|&i| self.states[i as usize].bounds)
    }

    /// Walks every reachable (node, state) once, depth first, on a thread with a stack large
    /// enough for `max_depth`, filling the bounds cache.
    fn prepare_bounds(&mut self) -> Result<()> {
        let walk = BoundsWalk {
            it: self,
            states: vec![],
            edges: vec![],
            index: FxHashMap::default(),
            active: FxHashSet::default(),
            params: self.values.clone(),
        };
        let root = self.graph.root;
        let (result, walk) = std::thread::scope(|s| {
            std::thread::Builder::new()
                .name("nlcsg-bounds".into())
                .stack_size(64 << 20)
                .spawn_scoped(s, move || {
                    let mut walk = walk;
                    let r = walk.bound(root, 0, 0);
                    (r, (walk.states, walk.edges, walk.index))
                })
                .map_err(|e| Error::Render(format!("cannot start the bounds thread: {e}")))?
                .join()
                .map_err(|_| Error::Render("the bounds computation panicked".into()))
        })?;
        self.root_state = result?;
        (self.states, self.edges, self.index) = walk;
        self.root_bounds = self.box_of(self.root_state);
        Ok(())
    }

    fn box_of(&self, state: u32) -> Aabb {
        if state == NO_STATE {
            Aabb::EVERYTHING
        } else {
            self.states[state as usize].bounds
        }
    }

    /// The state of child edge `k` of node `id` (whose state is `state`): `child` at `instance`
    /// with the current parameters.
    #[inline]
    fn child_state(
        &self,
        state: u32,
        k: usize,
        child: NodeId,
        instance: u64,
        cx: &mut Scratch,
    ) -> u32 {
        if state != NO_STATE {
            let s = self.states[state as usize];
            return self.edges[s.first_edge as usize + k];
        }
        match self.index.get(&self.key(child, &cx.params, instance)) {
            Some(&i) => i,
            None => {
                cx.stats.bounds_misses += 1;
                NO_STATE
            }
        }
    }

    fn key(&self, id: NodeId, params: &[f64], instance: u64) -> StateKey {
        let info = &self.info[id.index()];
        let mut vals: SmallVec<[u64; 3]> = info
            .reads
            .iter()
            .map(|p| params[p.index()].to_bits())
            .collect();
        if info.reads_instance {
            vals.push(instance);
        }
        StateKey { node: id.0, vals }
    }

    /// The nearest crossing in `(t_min, t_max)` below `id` (reached in bounds-cache state
    /// `state`), in `id`'s frame; with `ANY`, any one.
    fn visit<const ANY: bool>(
        &self,
        id: NodeId,
        state: u32,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut Scratch,
    ) -> Option<Surface> {
        if cx.depth >= self.options.max_depth {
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
        match &self.graph.nodes[id.index()].kind {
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
            NodeKind::Transform { ops, child } => {
                let computed;
                let map = match &self.info[id.index()].fixed_map {
                    Some(m) => m,
                    None => {
                        computed = self.map(ops, cx)?;
                        &computed
                    }
                };
                let local = map.ray_to_local(ray);
                let cs = self.child_state(state, 0, *child, cx.instance, cx);
                self.visit::<ANY>(*child, cs, &local, t_min, t_max, cx)
                    .map(|h| Surface {
                        normal: map.normal_to_parent(h.normal),
                        ..h
                    })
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
        if let Some(s) = self.info[id.index()].fixed_shape {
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

    /// A T-node's map for the current state, when its list reads parameters.
    fn map(&self, ops: &[crate::transform::TransformOp], cx: &mut Scratch) -> Option<AffineMap> {
        match AffineMap::fuse(ops, &env(&cx.params, cx.instance)) {
            Ok(m) => Some(m),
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
        self.info[id.index()]
            .fixed_shade
            .or_else(|| shade_of(spec, &env(&cx.params, cx.instance)))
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
        if cx.depth >= self.options.max_depth {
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
        match &self.graph.nodes[id.index()].kind {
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
            NodeKind::Transform { ops, child } => {
                let computed;
                let map = match &self.info[id.index()].fixed_map {
                    Some(m) => m,
                    None => match self.map(ops, cx) {
                        Some(m) => {
                            computed = m;
                            &computed
                        }
                        None => return,
                    },
                };
                let local = map.ray_to_local(ray);
                let cs = self.child_state(state, 0, *child, cx.instance, cx);
                self.spans(*child, cs, &local, cx, out);
                for s in out.iter_mut() {
                    s.enter.normal = map.normal_to_parent(s.enter.normal);
                    s.exit.normal = map.normal_to_parent(s.exit.normal);
                }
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
            .field("model", &self.graph.name)
            .field("nodes", &self.graph.nodes.len())
            .field("values", &self.values)
            .field("cache_entries", &self.states.len())
            .finish()
    }
}

impl Model for Interpreter {
    fn name(&self) -> &str {
        &self.graph.name
    }

    fn scratch(&self) -> Scratch {
        Scratch {
            params: self.values.clone(),
            ..Scratch::default()
        }
    }

    fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64, cx: &mut Scratch) -> Option<Hit> {
        cx.stats.rays += 1;
        cx.stats.box_tests += 1;
        self.root_bounds.hit(ray, t_min, t_max)?;
        cx.instance = 0;
        self.visit::<false>(self.graph.root, self.root_state, ray, t_min, t_max, cx)
            .map(|s| Hit {
                t: s.t,
                normal: s.normal,
                shade: s.shade.unwrap_or_default(),
            })
    }

    fn occluded(&self, ray: &Ray, t_min: f64, t_max: f64, cx: &mut Scratch) -> bool {
        cx.stats.rays += 1;
        cx.stats.box_tests += 1;
        if self.root_bounds.hit(ray, t_min, t_max).is_none() {
            return false;
        }
        cx.instance = 0;
        self.visit::<true>(self.graph.root, self.root_state, ray, t_min, t_max, cx)
            .is_some()
    }

    fn bounds(&self) -> Aabb {
        self.root_bounds
    }

    fn memory(&self) -> ModelMemory {
        let index_entry = std::mem::size_of::<StateKey>() + std::mem::size_of::<u32>() + 8;
        ModelMemory {
            graph_bytes: self.graph.heap_bytes()
                + self.info.len() * std::mem::size_of::<NodeInfo>()
                + self.values.len() * 8,
            cache_entries: self.states.len(),
            cache_bytes: self.states.capacity() * std::mem::size_of::<State>()
                + self.edges.capacity() * 4
                + self.index.capacity() * index_entry,
        }
    }
}

/// The depth-first walk that fills the bounds cache and checks every reachable instance.
struct BoundsWalk<'a> {
    it: &'a Interpreter,
    states: Vec<State>,
    edges: Vec<u32>,
    index: FxHashMap<StateKey, u32>,
    /// States on the current path: meeting one again means the recursion cycles forever.
    active: FxHashSet<StateKey>,
    params: Vec<f64>,
}

impl BoundsWalk<'_> {
    fn describe_state(&self) -> String {
        self.it
            .graph
            .params
            .iter()
            .zip(&self.params)
            .map(|(p, v)| format!("{} = {v}", p.name))
            .collect::<Vec<_>>()
            .join(", ")
    }

    fn box_of(&self, state: u32) -> Aabb {
        if state == NO_STATE {
            Aabb::EVERYTHING
        } else {
            self.states[state as usize].bounds
        }
    }

    /// The state index of `id` at the current parameters and `instance` (computing it and
    /// everything below it on first sight), or `NO_STATE` once the cache is full.
    fn bound(&mut self, id: NodeId, instance: u64, depth: u32) -> Result<u32> {
        let it = self.it;
        let key = it.key(id, &self.params, instance);
        if let Some(&i) = self.index.get(&key) {
            return Ok(i);
        }
        let node = &it.graph.nodes[id.index()];
        if self.active.contains(&key) {
            return Err(Error::NonTerminating {
                node: node.name.clone(),
                message: format!(
                    "it is reached again with the same parameters ({}), so it recurses forever",
                    self.describe_state()
                ),
            });
        }
        if depth >= it.options.max_depth {
            return Err(Error::NonTerminating {
                node: node.name.clone(),
                message: format!(
                    "paths go deeper than {} nodes (parameters there: {}); \
                     check the S-node conditions",
                    it.options.max_depth,
                    self.describe_state()
                ),
            });
        }
        if self.states.len() >= it.options.bounds_cap {
            // Too many states to keep: this one is not culled (and not checked up front).
            return Ok(NO_STATE);
        }
        self.active.insert(key.clone());
        let invalid = |message: String| Error::InvalidNode {
            node: node.name.clone(),
            message,
        };
        let mut kids: SmallVec<[u32; 8]> = SmallVec::new();
        let b = match &node.kind {
            NodeKind::Primitive { shape, args } => {
                let e = env(&self.params, instance);
                eval_shape(*shape, args, &e)
                    .map_err(|m| invalid(format!("{m} (with {})", self.describe_state())))?
                    .bounds()
            }
            NodeKind::Csg { op, children } => {
                let mut acc: Option<Aabb> = None;
                for (i, &c) in children.iter().enumerate() {
                    let cs = self.bound(c, child_instance(instance, i), depth + 1)?;
                    kids.push(cs);
                    let b = self.box_of(cs);
                    acc = Some(match (acc, op) {
                        (None, _) => b,
                        (Some(a), CsgOp::Union) => a.union(&b),
                        (Some(a), CsgOp::Intersection) => a.intersection(&b),
                        (Some(a), CsgOp::Difference) => a,
                    });
                }
                acc.unwrap_or(Aabb::EMPTY)
            }
            NodeKind::Transform { ops, child } => {
                let map = match it.info[id.index()].fixed_map {
                    Some(m) => m,
                    None => AffineMap::fuse(ops, &env(&self.params, instance))
                        .map_err(|m| invalid(format!("{m} (with {})", self.describe_state())))?,
                };
                let cs = self.bound(*child, instance, depth + 1)?;
                kids.push(cs);
                self.box_of(cs).transformed(&map.parent_from_local)
            }
            NodeKind::Calc { assign, child } => {
                let mut saved: SmallVec<[f64; 4]> = SmallVec::new();
                for (p, e) in assign {
                    let v = e.eval(&env(&self.params, instance));
                    if !v.is_finite() {
                        let name = &it.graph.params[p.index()].name;
                        return Err(invalid(format!(
                            "assigns {v} to `{name}` (with {})",
                            self.describe_state()
                        )));
                    }
                    saved.push(self.params[p.index()]);
                    self.params[p.index()] = v;
                }
                let r = self.bound(*child, instance, depth + 1);
                for ((p, _), old) in assign.iter().zip(&saved).rev() {
                    self.params[p.index()] = *old;
                }
                let cs = r?;
                kids.push(cs);
                self.box_of(cs)
            }
            NodeKind::Select {
                branches,
                otherwise,
            } => {
                let e = env(&self.params, instance);
                let mut next = *otherwise;
                for (cond, c) in branches {
                    let v = cond.eval(&e);
                    if v.is_nan() {
                        return Err(invalid(format!(
                            "the condition is NaN (with {})",
                            self.describe_state()
                        )));
                    }
                    if v != 0.0 {
                        next = *c;
                        break;
                    }
                }
                let cs = self.bound(next, instance, depth + 1)?;
                kids.push(cs);
                self.box_of(cs)
            }
            NodeKind::Material { spec, child } => {
                if it.info[id.index()].fixed_shade.is_none()
                    && shade_of(spec, &env(&self.params, instance)).is_none()
                {
                    return Err(invalid(format!(
                        "material colour is not a finite number (with {})",
                        self.describe_state()
                    )));
                }
                let cs = self.bound(*child, instance, depth + 1)?;
                kids.push(cs);
                self.box_of(cs)
            }
            NodeKind::Undefined => Aabb::EMPTY,
        };
        self.active.remove(&key);
        if self.states.len() >= it.options.bounds_cap {
            return Ok(NO_STATE);
        }
        let i = self.states.len() as u32;
        self.states.push(State {
            bounds: b,
            first_edge: self.edges.len() as u32,
        });
        self.edges.extend_from_slice(&kids);
        self.index.insert(key, i);
        Ok(i)
    }
}

/// Parameters a node reads, for tests and statistics.
pub fn reads_of(graph: &Graph) -> Vec<ParamSet> {
    graph.geometry_reads()
}
