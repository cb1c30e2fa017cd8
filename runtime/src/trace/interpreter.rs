//! The interpreter: implements [`Model`] by walking the graph IR per ray (paper §4). Rays are
//! transformed down the graph, never objects, and nothing is expanded: the model's memory is the
//! graph plus the bounded cache of boxes of [`Prepared`]. It is written as a fair baseline for
//! compiled models: constant parts are computed once, the bounds cache is shared, and nothing
//! allocates per ray; what remains is interpretation (matching on node kinds, walking
//! expression trees, parameters in a vector).

use crate::error::Result;
use crate::expr::{Env, ParamId};
use crate::geometry::bounds::Aabb;
use crate::geometry::material::Shade;
use crate::geometry::primitive::{Shape, ShapeKind};
use crate::geometry::ray::Ray;
use crate::geometry::span::{SpanList, Surface};
use crate::graph::prepared::{eval_shade, eval_shape, Options, Prepared, StateId};
use crate::graph::{CsgOp, Graph, NodeId, NodeKind};
use crate::trace::model::{Hit, Model, ModelMemory, Scratch};
use crate::trace::node_code::NodeCode;
use crate::trace::tapered::TaperedRay;
use crate::trace::traverse::{self, At, CsgNode, Full, Lean, Mode, TNode, TraceRay};
use crate::trace::union;
use smallvec::SmallVec;

pub struct Interpreter {
    pre: Prepared,
    /// The nodes' expressions compiled (see [`NodeCode`]).
    code: NodeCode,
}

/// The parameter values, copied for a skeleton that reads them while it hands `cx` on (a
/// curved ray's, level of detail's): inline for as many as a model may have, so never on the
/// heap.
type ParamValues = SmallVec<[f64; nlcsg_lang::vocab::MAX_PARAMS]>;

fn params_of(cx: &Scratch) -> ParamValues {
    SmallVec::from_slice(&cx.params)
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
        let pre = Prepared::new(graph, values, options)?;
        let code = NodeCode::new(pre.graph());
        Ok(Interpreter { pre, code })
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
        cx.depth = 0;
        cx.saved.clear();
    }

    /// See [`Prepared::state_bounds`]; `None` also for a node the graph does not have or a
    /// parameter slice of the wrong length.
    pub fn state_bounds(&self, id: NodeId, params: &[f64], instance: u64) -> Option<Aabb> {
        if id.index() >= self.graph().nodes.len() || params.len() != self.values().len() {
            return None;
        }
        self.pre.state_bounds(id, params, instance)
    }

    /// The traversal over this interpreter's prepared graph.
    #[inline]
    fn walk(&self) -> Walk<'_> {
        Walk {
            pre: &self.pre,
            code: Some(&self.code),
        }
    }
}

/// The interpreter's traversal over a prepared graph: what `Interpreter` runs from the root, and
/// what compiled code runs below a union too wide to compile child by child (see
/// [`first_below`]).
struct Walk<'a> {
    pre: &'a Prepared,
    /// The nodes' expressions compiled; `None` below compiled code, which evaluates the
    /// expressions of its interpreted parts as trees.
    code: Option<&'a NodeCode>,
}

impl Walk<'_> {
    #[inline]
    fn graph(&self) -> &Graph {
        self.pre.graph()
    }

    /// T-node `id` in `state`, its child in `child_state`, as the skeletons take it.
    fn t_node(&self, id: NodeId, state: StateId, child_state: StateId) -> TNode<'_> {
        TNode::new(self.pre, id, state, self.pre.fixed_map(id), child_state)
    }

    #[inline]
    fn child_state(
        &self,
        state: StateId,
        k: usize,
        child: NodeId,
        instance: u64,
        cx: &mut Scratch,
    ) -> StateId {
        let Scratch { params, stats, .. } = cx;
        self.pre
            .child_state(state, k, child, instance, stats, || params.as_slice())
    }

    /// The state below a C-, S- or material node (see [`Prepared::pass_state`]).
    #[inline]
    fn pass_state(
        &self,
        state: StateId,
        child: NodeId,
        instance: u64,
        cx: &mut Scratch,
    ) -> StateId {
        let Scratch { params, stats, .. } = cx;
        self.pre
            .pass_state(state, child, instance, stats, || params.as_slice())
    }

    fn visit<const ANY: bool, M: Mode, R: TraceRay>(
        &self,
        id: NodeId,
        state: StateId,
        ray: &R,
        t_min: f64,
        t_max: f64,
        cx: &mut Scratch,
    ) -> Option<Surface> {
        traverse::visit::<M>(self.pre, cx, |cx| {
            self.visit_node::<ANY, M, R>(id, state, ray, t_min, t_max, cx)
        })
    }

    fn visit_node<const ANY: bool, M: Mode, R: TraceRay>(
        &self,
        id: NodeId,
        state: StateId,
        ray: &R,
        t_min: f64,
        t_max: f64,
        cx: &mut Scratch,
    ) -> Option<Surface> {
        match &self.graph().nodes[id.index()].kind {
            NodeKind::Primitive { shape, args } => {
                let shape = self.shape(id, *shape, args, cx);
                traverse::primitive_first_ray::<ANY, M, R>(
                    ray,
                    self.pre,
                    state,
                    (t_min, t_max),
                    cx,
                    |r, cx| traverse::primitive_first::<M>(shape, r, t_min, t_max, cx),
                    || shape,
                )
            }
            NodeKind::Csg {
                op: CsgOp::Union,
                children,
            } => {
                let at = At {
                    pre: self.pre,
                    id,
                    state,
                };
                traverse::with_order(children.len(), cx, |order, cx| {
                    union::union_node_first::<ANY, true, M, R, _, _, _, _>(
                        (at, true),
                        order,
                        ray,
                        (t_min, t_max),
                        cx,
                        union::Children {
                            state: |i, inst, cx: &mut Scratch| {
                                self.child_state(state, i, children[i], inst, cx)
                            },
                            first: |i, cs, t_min, t_max, cx: &mut Scratch| {
                                self.visit::<ANY, M, R>(children[i], cs, ray, t_min, t_max, cx)
                            },
                            enter_chain: |_: &mut Scratch| {},
                            part: |i, cs, r: &Ray, t_min, t_max, cx: &mut Scratch| {
                                self.visit::<ANY, M, Ray>(children[i], cs, r, t_min, t_max, cx)
                            },
                        },
                    )
                })
            }
            NodeKind::Csg { .. } => traverse::csg_first_ray(ray, t_min, t_max, |r, out| {
                self.spans_node::<M>(id, state, r, cx, out)
            }),
            NodeKind::Transform { child, .. } => {
                let cs = self.child_state(state, 0, *child, cx.instance, cx);
                traverse::transform_first_ray::<ANY, _, R>(
                    ray,
                    self.t_node(id, state, cs),
                    (t_min, t_max),
                    cx,
                    params_of,
                    |r, lo, hi, cx| self.visit::<ANY, M, Ray>(*child, cs, r, lo, hi, cx),
                    Some(|r: &TaperedRay, lo, hi, cx: &mut Scratch| {
                        self.visit::<ANY, M, TaperedRay>(*child, cs, r, lo, hi, cx)
                    }),
                )
            }
            NodeKind::Calc { assign, child } => {
                self.assign(id, assign, cx);
                let cs = self.pass_state(state, *child, cx.instance, cx);
                let r = self.visit::<ANY, M, R>(*child, cs, ray, t_min, t_max, cx);
                Self::restore(assign, cx);
                r
            }
            NodeKind::Select {
                branches,
                otherwise,
            } => {
                let (next, cs) =
                    self.select((id, state), (branches, *otherwise), ray, (t_min, t_max), cx);
                self.visit::<ANY, M, R>(next, cs, ray, t_min, t_max, cx)
            }
            NodeKind::Material { spec, child } => {
                let cs = self.pass_state(state, *child, cx.instance, cx);
                let h = self.visit::<ANY, M, R>(*child, cs, ray, t_min, t_max, cx);
                traverse::material_first(h, || self.material(id, spec, cx))
            }
            NodeKind::Fail { .. } => traverse::fail(cx),
        }
    }

    /// The primitive's shape: fixed, or evaluated for the current state (`None`: invalid, in
    /// a state the up-front walk did not reach; the traversal skips and counts it).
    #[inline]
    fn shape(
        &self,
        id: NodeId,
        kind: ShapeKind,
        args: &[crate::expr::Expr],
        cx: &Scratch,
    ) -> Option<Shape> {
        self.pre.fixed_shape(id).or_else(|| {
            let e = env(&cx.params, cx.instance);
            match self.code {
                Some(code) => eval_shape(kind, code.of(id), &e).ok(),
                None => eval_shape(kind, args, &e).ok(),
            }
        })
    }

    fn material(
        &self,
        id: NodeId,
        spec: &crate::graph::MaterialSpec,
        cx: &Scratch,
    ) -> Option<Shade> {
        self.pre.fixed_shade(id).or_else(|| {
            let e = env(&cx.params, cx.instance);
            match self.code {
                Some(code) => {
                    let p = code.of(id);
                    eval_shade(&p[..3], &p[3..], &e)
                }
                None => eval_shade(&spec.color, &spec.finish, &e),
            }
        })
    }

    /// A C-node's assignments, in order (each sees those before it), the values they replace
    /// pushed on `cx.saved` for [`Walk::restore`].
    fn assign(&self, id: NodeId, assign: &[(ParamId, crate::expr::Expr)], cx: &mut Scratch) {
        match self.code {
            Some(code) => {
                for ((p, _), prog) in assign.iter().zip(code.of(id)) {
                    let v = prog.eval(&env(&cx.params, cx.instance));
                    let old = std::mem::replace(&mut cx.params[p.index()], v);
                    cx.saved.push(old);
                }
            }
            None => {
                for (p, e) in assign {
                    let v = e.eval(&env(&cx.params, cx.instance));
                    let old = std::mem::replace(&mut cx.params[p.index()], v);
                    cx.saved.push(old);
                }
            }
        }
    }

    /// Puts back what [`Walk::assign`] replaced.
    fn restore(assign: &[(ParamId, crate::expr::Expr)], cx: &mut Scratch) {
        for (p, _) in assign.iter().rev() {
            if let Some(old) = cx.saved.pop() {
                cx.params[p.index()] = old;
            }
        }
    }

    /// An S-node's choice, and the state below it: the first branch whose condition holds
    /// (else `otherwise`), unless level of detail ends the recursion here.
    fn select<R: TraceRay>(
        &self,
        (id, state): (NodeId, StateId),
        (branches, otherwise): (&[(crate::expr::Expr, NodeId)], NodeId),
        ray: &R,
        range: (f64, f64),
        cx: &mut Scratch,
    ) -> (NodeId, StateId) {
        let e = env(&cx.params, cx.instance);
        let k = match self.code {
            Some(code) => code.of(id).iter().position(|c| c.eval(&e) != 0.0),
            None => branches.iter().position(|(c, _)| c.eval(&e) != 0.0),
        }
        .unwrap_or(branches.len());
        let params = params_of;
        let at = At {
            pre: self.pre,
            id,
            state,
        };
        if let Some(cut) = traverse::lod_cut(at, k, ray, range, cx, params) {
            return cut;
        }
        let next = branches.get(k).map_or(otherwise, |b| b.1);
        (next, self.pass_state(state, next, cx.instance, cx))
    }

    /// All spans of the whole line of `ray` inside the solid below `id`, in `id`'s frame.
    fn spans<M: Mode>(
        &self,
        id: NodeId,
        state: StateId,
        ray: &Ray,
        cx: &mut Scratch,
        out: &mut SpanList,
    ) {
        traverse::visit_spans::<M>(self.pre, cx, out, |cx, out| {
            self.spans_node::<M>(id, state, ray, cx, out)
        })
    }

    fn spans_node<M: Mode>(
        &self,
        id: NodeId,
        state: StateId,
        ray: &Ray,
        cx: &mut Scratch,
        out: &mut SpanList,
    ) {
        match &self.graph().nodes[id.index()].kind {
            NodeKind::Primitive { shape, args } => {
                let shape = self.shape(id, *shape, args, cx);
                traverse::primitive_spans::<M>(shape, ray, cx, out);
            }
            NodeKind::Csg { op, children } => traverse::csg_spans::<true, M>(
                self.pre,
                CsgNode {
                    op: *op,
                    children: children.len(),
                },
                ray,
                cx,
                out,
                |i, inst, cx| self.child_state(state, i, children[i], inst, cx),
                |i, cs, cx, out| self.spans::<M>(children[i], cs, ray, cx, out),
            ),
            NodeKind::Transform { child, .. } => {
                let cs = self.child_state(state, 0, *child, cx.instance, cx);
                traverse::transform_spans(
                    self.t_node(id, state, cs),
                    ray,
                    cx,
                    out,
                    params_of,
                    |r, cx, out| self.spans::<M>(*child, cs, r, cx, out),
                );
            }
            NodeKind::Calc { assign, child } => {
                self.assign(id, assign, cx);
                let cs = self.pass_state(state, *child, cx.instance, cx);
                self.spans::<M>(*child, cs, ray, cx, out);
                Self::restore(assign, cx);
            }
            NodeKind::Select {
                branches,
                otherwise,
            } => {
                let inf = f64::INFINITY;
                let (next, cs) =
                    self.select((id, state), (branches, *otherwise), ray, (-inf, inf), cx);
                self.spans::<M>(next, cs, ray, cx, out);
            }
            NodeKind::Material { spec, child } => {
                let cs = self.pass_state(state, *child, cx.instance, cx);
                self.spans::<M>(*child, cs, ray, cx, out);
                traverse::material_spans(out, || self.material(id, spec, cx));
            }
            NodeKind::Fail { .. } => {
                traverse::fail(cx);
            }
        }
    }
}

/// The first hit below node `id` (in state `state`), interpreted: compiled code calls this for
/// the children of a union too wide to compile one function each (their compile time and size
/// grow with the count; interpreted, they cost what the interpreter costs). `cx.params` must
/// hold the parameter values there.
#[inline]
pub fn first_below<const ANY: bool, M: Mode, R: TraceRay>(
    pre: &Prepared,
    id: NodeId,
    state: StateId,
    ray: &R,
    t_min: f64,
    t_max: f64,
    cx: &mut Scratch,
) -> Option<Surface> {
    Walk { pre, code: None }.visit::<ANY, M, R>(id, state, ray, t_min, t_max, cx)
}

/// The spans below node `id`, interpreted (see [`first_below`]).
#[inline]
pub fn spans_below<M: Mode>(
    pre: &Prepared,
    id: NodeId,
    state: StateId,
    ray: &Ray,
    cx: &mut Scratch,
    out: &mut SpanList,
) {
    Walk { pre, code: None }.spans::<M>(id, state, ray, cx, out)
}

impl std::fmt::Debug for Interpreter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Interpreter")
            .field("model", &self.graph().name)
            .field("nodes", &self.graph().nodes.len())
            .field("values", &self.values())
            .field("memory", &Model::memory(self))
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
        self.enter(cx);
        let (root, state) = (self.graph().root, self.pre.root_state());
        traverse::intersect(
            &self.pre,
            ray,
            t_min,
            t_max,
            cx,
            |cx| {
                self.walk()
                    .visit::<false, Full, Ray>(root, state, ray, t_min, t_max, cx)
            },
            |cx| {
                self.walk()
                    .visit::<false, Lean, Ray>(root, state, ray, t_min, t_max, cx)
            },
        )
    }

    fn occluded(&self, ray: &Ray, t_min: f64, t_max: f64, cx: &mut Scratch) -> bool {
        self.enter(cx);
        let (root, state) = (self.graph().root, self.pre.root_state());
        traverse::occluded(
            &self.pre,
            ray,
            t_min,
            t_max,
            cx,
            |cx| {
                self.walk()
                    .visit::<true, Full, Ray>(root, state, ray, t_min, t_max, cx)
            },
            |cx| {
                self.walk()
                    .visit::<true, Lean, Ray>(root, state, ray, t_min, t_max, cx)
            },
        )
    }

    fn bounds(&self) -> Aabb {
        self.pre.root_bounds()
    }

    fn memory(&self) -> ModelMemory {
        let mut m = self.pre.memory();
        m.graph_bytes += self.code.heap_bytes();
        m
    }

    fn prepared(&self) -> Option<&Prepared> {
        Some(&self.pre)
    }
}
