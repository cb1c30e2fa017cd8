//! Emit B: a specialized renderer. One function per node, the parameters as a `Copy` struct of
//! locals, S-node conditions and C-node assignments as plain Rust, primitives called by kind
//! with their constant arguments inlined, constant T-node maps read from a table filled once
//! when the model is built. It shares everything below the traversal with the interpreter
//! (primitives, spans, the bounds cache of `Prepared`) and follows the interpreter's algorithm
//! step for step, so both render the same image, bit for bit.

use crate::emit_graph::f64_lit;
use nlcsg_lang::ir::*;
use proc_macro2::{Ident, Span, TokenStream};
use quote::{format_ident, quote};

/// How an expression is emitted: `p` names the parameter struct in scope.
struct Ctx<'a> {
    /// The parameters' names, as fields of the parameter struct.
    pn: Vec<Ident>,
    rt: &'a TokenStream,
    model: &'a Graph,
    /// Per node, where its function stands on the paths of calls (see [`compiled_nodes`]).
    compiled: Vec<Depth>,
    /// Per node, whether a tapered ray can reach it (see [`tapered_region`]).
    tapered: Vec<bool>,
    /// Per node, whether it is on a cycle: a union that is may recurse as a chain, which the
    /// prepared graph traces as a hierarchy where it does (see `graph::chain`).
    cyclic: Vec<bool>,
}

impl Ctx<'_> {
    /// The first hit below child `c` (in state `cs`) with parameters `p`, for `ray` over
    /// `range`: its function, or the interpreter for a node that has none.
    fn first_call(
        &self,
        c: usize,
        p: TokenStream,
        ray: TokenStream,
        range: TokenStream,
    ) -> TokenStream {
        if self.compiled[c].calls > 0 {
            let f = format_ident!("n{c}");
            let ray_ty = self.ray_generic(c);
            return quote!(self.#f::<__ANY, __Mode #ray_ty>(#p, cs, #ray, #range, cx));
        }
        let (rt, id, set) = (self.rt, c as u32, self.params_to_scratch(&p));
        quote!({
            #set
            #rt::__private::first_below::<__ANY, __Mode, _>(&self.pre, #rt::__private::NodeId(#id), cs, #ray, #range, cx)
        })
    }

    /// The spans below child `c` (see [`Ctx::first_call`]).
    fn spans_call(&self, c: usize, p: TokenStream, ray: TokenStream) -> TokenStream {
        if self.compiled[c].calls > 0 {
            let f = format_ident!("s{c}");
            return quote!(self.#f::<__Mode>(#p, cs, #ray, cx, out));
        }
        let (rt, id, set) = (self.rt, c as u32, self.params_to_scratch(&p));
        quote!({
            #set
            #rt::__private::spans_below::<__Mode>(&self.pre, #rt::__private::NodeId(#id), cs, #ray, cx, out)
        })
    }

    /// The ray type argument of node `c`'s first-hit function: inferred where it is generic over
    /// the kind of ray (a tapered ray can reach it), none where it takes straight rays only.
    fn ray_generic(&self, c: usize) -> TokenStream {
        if self.tapered[c] {
            quote!(, _)
        } else {
            quote!()
        }
    }

    /// The parameter values of struct `p` into `cx.params`, where the interpreter reads them.
    fn params_to_scratch(&self, p: &TokenStream) -> TokenStream {
        let pn = &self.pn;
        quote! {
            cx.params.clear();
            cx.params.extend_from_slice(&[#(#p.#pn),*]);
        }
    }

    fn num(&self, e: &Expr) -> TokenStream {
        match e.ty() {
            Ty::Num => self.raw(e),
            Ty::Bool => {
                let b = self.raw(e);
                quote!((if #b { 1.0f64 } else { 0.0f64 }))
            }
        }
    }

    fn boolean(&self, e: &Expr) -> TokenStream {
        match e.ty() {
            Ty::Bool => self.raw(e),
            Ty::Num => {
                let n = self.raw(e);
                quote!((#n != 0.0f64))
            }
        }
    }

    /// `e` in its own type.
    fn raw(&self, e: &Expr) -> TokenStream {
        let rt = self.rt;
        match e {
            Expr::Num(v) => f64_lit(*v),
            Expr::Bool(b) => quote!(#b),
            Expr::Param(i) => {
                let n = &self.pn[i.index()];
                quote!(p.#n)
            }
            Expr::Coord => quote!(coord),
            Expr::Neg(a) => {
                let a = self.num(a);
                quote!((-#a))
            }
            Expr::Not(a) => {
                let a = self.boolean(a);
                quote!((!#a))
            }
            Expr::Bin(op, a, b) => {
                if op.is_logic() {
                    let (a, b) = (self.boolean(a), self.boolean(b));
                    return match op {
                        Op::And => quote!((#a && #b)),
                        _ => quote!((#a || #b)),
                    };
                }
                let (a, b) = (self.num(a), self.num(b));
                match op {
                    Op::Add => quote!((#a + #b)),
                    Op::Sub => quote!((#a - #b)),
                    Op::Mul => quote!((#a * #b)),
                    Op::Div => quote!((#a / #b)),
                    Op::Lt => quote!((#a < #b)),
                    Op::Le => quote!((#a <= #b)),
                    Op::Gt => quote!((#a > #b)),
                    Op::Ge => quote!((#a >= #b)),
                    Op::Eq => quote!((#a == #b)),
                    Op::Ne => quote!((#a != #b)),
                    Op::And | Op::Or => unreachable!("handled above"),
                }
            }
            Expr::Call(f, args) => {
                let a: Vec<TokenStream> = args.iter().map(|x| self.num(x)).collect();
                match f {
                    Func::Sin => quote!(f64::sin(#(#a)*)),
                    Func::Cos => quote!(f64::cos(#(#a)*)),
                    Func::Tan => quote!(f64::tan(#(#a)*)),
                    Func::Sqrt => quote!(f64::sqrt(#(#a)*)),
                    Func::Exp => quote!(f64::exp(#(#a)*)),
                    Func::Ln => quote!(f64::ln(#(#a)*)),
                    Func::Abs => quote!(f64::abs(#(#a)*)),
                    Func::Floor => quote!(f64::floor(#(#a)*)),
                    Func::Pow => {
                        let (x, y) = (&a[0], &a[1]);
                        quote!(f64::powf(#x, #y))
                    }
                    Func::Min => {
                        let (x, y) = (&a[0], &a[1]);
                        quote!(f64::min(#x, #y))
                    }
                    Func::Max => {
                        let (x, y) = (&a[0], &a[1]);
                        quote!(f64::max(#x, #y))
                    }
                    Func::Clamp => {
                        let (x, lo, hi) = (&a[0], &a[1], &a[2]);
                        quote!(f64::min(f64::max(#x, #lo), #hi))
                    }
                }
            }
            Expr::Hash(args) => {
                let a = args.iter().map(|x| self.num(x));
                quote!(#rt::__private::hash_value(cx.instance, &[#(#a),*]))
            }
        }
    }
}

/// A union (or other CSG node) with more children than this runs its children through the
/// interpreter: compiled one function each, a 1000-way union took 66 s and 1.8 GB to build
/// (release); below it, every child is compiled.
const WIDE: usize = 32;

/// The most node functions on a path of calls. Each wraps its body in the runtime's generic
/// `visit`, so a path of n nested node functions instantiates `visit` n deep, and rustc stops
/// at its recursion limit, 128 ("reached the recursion limit while instantiating `visit`": a
/// chain of 100 unions, each with a T-node). Deeper nodes run through the interpreter.
const DEEPEST: usize = 48;

/// Node functions deeper than this in a chain of calls (counting a recursion as one link)
/// are not inlined into their callers: a chain of 32 unions and T-nodes inlined into each
/// other took 11.8 s to compile, not inlined 4.3 s. The built-in models' chains are shorter
/// (Sierpinski 3 links, the conifer 8).
const INLINED: usize = 8;

/// Where a node's function stands on the paths of calls from the root (0 for a node without
/// one; see [`compiled_nodes`]).
#[derive(Clone, Copy, Default)]
struct Depth {
    /// The most node functions on a path of calls to it, a cycle counting as many as it has.
    calls: usize,
    /// The most links on such a path, a cycle counting as one.
    links: usize,
}

/// The strongly connected components of the graph: each node's, and each component's size.
fn components(m: &Graph) -> (Vec<usize>, Vec<usize>) {
    let edges = |i: usize| m.child_indices(i);
    let (comp, count) = nlcsg_lang::cycles::components(m.nodes.len(), edges);
    let mut size = vec![0usize; count];
    for &c in &comp {
        size[c] += 1;
    }
    (comp, size)
}

/// Per node, whether it is on a cycle of the graph.
fn cyclic_nodes(m: &Graph) -> Vec<bool> {
    let edges = |i: usize| m.child_indices(i);
    let (comp, size) = components(m);
    (0..m.nodes.len())
        .map(|i| size[comp[i]] > 1 || edges(i).contains(&i))
        .collect()
}

/// Which nodes are compiled into functions of their own: those reached from the root through
/// compiled nodes, not as the children of a node wider than [`WIDE`], with at most
/// [`DEEPEST`] nodes on any path of calls to them. Compiled code runs the others through the
/// interpreter (which never calls back), so no function is emitted that nothing calls.
fn compiled_nodes(m: &Graph) -> Vec<Depth> {
    let n = m.nodes.len();
    let edges = |i: usize| m.child_indices(i);
    let (comp, size) = components(m);
    let count = size.len();
    // Per component, as `Depth` (calls 0: not reached).
    let mut depth = vec![Depth::default(); count];
    depth[comp[m.root.index()]] = Depth {
        calls: size[comp[m.root.index()]],
        links: 1,
    };
    let mut compiled = vec![Depth::default(); n];
    // Edges run from higher component numbers to lower ones: callers come first.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(comp[i]));
    for i in order {
        let d = depth[comp[i]];
        if d.calls == 0 || (d.calls > DEEPEST && i != m.root.index()) {
            continue;
        }
        compiled[i] = d;
        if matches!(&m.nodes[i].kind, NodeKind::Csg { children, .. } if children.len() > WIDE) {
            continue;
        }
        for c in edges(i) {
            let to = &mut depth[comp[c]];
            if comp[c] != comp[i] {
                to.calls = to.calls.max(d.calls + size[comp[c]]);
                to.links = to.links.max(d.links + 1);
            }
        }
    }
    compiled
}

/// How a T-node is traced: constant ones read their fused map from `maps[slot]`; the others
/// (parameter-dependent or nonlinear) go through the runtime's shared path, which uses the
/// per-state maps of the prepared graph and traces curved rays, as the interpreter does.
enum MapUse {
    Fixed(usize),
    Shared,
}

fn plan_maps(m: &Graph) -> (Vec<Option<MapUse>>, Vec<u32>) {
    let mut fixed = vec![];
    let plan = m
        .nodes
        .iter()
        .enumerate()
        .map(|(k, n)| match &n.kind {
            kind if kind.is_fixed_transform() => {
                fixed.push(k as u32);
                Some(MapUse::Fixed(fixed.len() - 1))
            }
            NodeKind::Transform { .. } => Some(MapUse::Shared),
            _ => None,
        })
        .collect();
    (plan, fixed)
}

/// The field of the parameter struct that holds parameter `index`: its name, or for a local
/// parameter (a `repeat`'s index or range, not set from outside) a private name.
pub fn param_field((index, p): (usize, &Param)) -> Ident {
    if p.local {
        format_ident!("__local_{}", index)
    } else {
        format_ident!("{}", p.name)
    }
}

pub struct Names {
    pub params: Ident,
    pub model: Ident,
}

pub fn code(m: &Graph, rt: &TokenStream, names: &Names) -> TokenStream {
    let cx = Ctx {
        pn: m.params.iter().enumerate().map(param_field).collect(),
        rt,
        model: m,
        compiled: compiled_nodes(m),
        tapered: tapered_region(m),
        cyclic: cyclic_nodes(m),
    };
    let (plan, fixed) = plan_maps(m);
    let p_ty = &names.params;
    let model_ty = &names.model;
    let mut fns = vec![];
    for (k, node) in m.nodes.iter().enumerate() {
        if cx.compiled[k].calls > 0 {
            fns.push(node_fns(&cx, m, k, node, &plan, p_ty));
        }
    }
    let n_fixed = fixed.len();
    let root = format_ident!("n{}", m.root.index());
    let root_ray = cx.ray_generic(m.root.index());
    let pn = &cx.pn;
    let n_params = pn.len();
    let instances = m.reads_hash();
    quote! {
        impl #model_ty {
            /// Whether instance identities are tracked: only where the model reads `hash`.
            const INSTANCES: bool = #instances;

            fn new(p: #p_ty, options: #rt::__private::Options) -> #rt::__private::Result<#model_ty> {
                let pre = #rt::__private::Prepared::new(
                    &<#p_ty as #rt::__private::System>::graph(),
                    &#rt::__private::System::values(&p),
                    options,
                )?;
                let maps: [#rt::__private::DAffine3; #n_fixed] =
                    [#(#rt::__private::fixed_map(&pre, #fixed)?),*];
                ::core::result::Result::Ok(#model_ty { p, pre, maps })
            }

            /// The state of child edge `k` (node `child`) below `state`.
            #[inline(always)]
            fn child_state(&self, state: #rt::__private::StateId, k: usize, child: u32, p: &#p_ty, instance: u64, cx: &mut #rt::__private::Scratch) -> #rt::__private::StateId {
                self.pre.child_state(state, k, #rt::__private::NodeId(child), instance, &mut cx.stats, || -> [f64; #n_params] { [#(p.#pn),*] })
            }

            /// The state below a C-, S- or material node.
            #[inline(always)]
            fn pass_state(&self, state: #rt::__private::StateId, child: u32, p: &#p_ty, instance: u64, cx: &mut #rt::__private::Scratch) -> #rt::__private::StateId {
                self.pre.pass_state(state, #rt::__private::NodeId(child), instance, &mut cx.stats, || -> [f64; #n_params] { [#(p.#pn),*] })
            }

            #(#fns)*
        }

        impl #rt::__private::Model for #model_ty {
            fn name(&self) -> &str {
                <#p_ty as #rt::__private::System>::NAME
            }

            fn scratch(&self) -> #rt::__private::Scratch {
                // Room for the parameters, which children of wide unions are interpreted with.
                #rt::__private::Scratch {
                    params: ::std::vec::Vec::with_capacity(#n_params),
                    ..::core::default::Default::default()
                }
            }

            fn intersect(&self, ray: &#rt::__private::Ray, t_min: f64, t_max: f64, cx: &mut #rt::__private::Scratch) -> ::core::option::Option<#rt::__private::Hit> {
                let state = self.pre.root_state();
                #rt::__private::traverse::intersect(
                    &self.pre, ray, t_min, t_max, cx,
                    |cx| self.#root::<false, #rt::__private::traverse::Full #root_ray>(self.p, state, ray, t_min, t_max, cx),
                    |cx| self.#root::<false, #rt::__private::traverse::Lean #root_ray>(self.p, state, ray, t_min, t_max, cx),
                )
            }

            fn occluded(&self, ray: &#rt::__private::Ray, t_min: f64, t_max: f64, cx: &mut #rt::__private::Scratch) -> bool {
                let state = self.pre.root_state();
                #rt::__private::traverse::occluded(
                    &self.pre, ray, t_min, t_max, cx,
                    |cx| self.#root::<true, #rt::__private::traverse::Full #root_ray>(self.p, state, ray, t_min, t_max, cx),
                    |cx| self.#root::<true, #rt::__private::traverse::Lean #root_ray>(self.p, state, ray, t_min, t_max, cx),
                )
            }

            fn bounds(&self) -> #rt::__private::Aabb {
                self.pre.root_bounds()
            }

            fn memory(&self) -> #rt::__private::ModelMemory {
                let mut m = self.pre.memory();
                m.graph_bytes += ::core::mem::size_of::<Self>();
                m
            }

            fn prepared(&self) -> ::core::option::Option<&#rt::__private::Prepared> {
                ::core::option::Option::Some(&self.pre)
            }
        }
    }
}

/// The nodes a ray traced through a linear taper in closed form can reach (the runtime's
/// `curve::tapered`): everything below a T-node with a taper. Only there do T-nodes walk their
/// child with a tapered ray, so only there are node functions instantiated for one.
fn tapered_region(m: &Graph) -> Vec<bool> {
    let mut reach = vec![false; m.nodes.len()];
    let mut pending: Vec<usize> = m
        .nodes
        .iter()
        .filter_map(|n| match &n.kind {
            NodeKind::Transform { child, .. } if has_taper(&n.kind) => Some(child.index()),
            _ => None,
        })
        .collect();
    while let Some(k) = pending.pop() {
        if !reach[k] {
            reach[k] = true;
            pending.extend(m.child_indices(k));
        }
    }
    reach
}

/// Whether a node is a T-node with a taper in its list (one a tapered ray may start below).
fn has_taper(kind: &NodeKind) -> bool {
    matches!(kind, NodeKind::Transform { ops, .. } if ops.iter().any(|o| matches!(o, TOp::Taper { .. })))
}

/// The functions of node `k`: `n{k}` (first hit) and `s{k}` (spans), each the runtime's visit
/// (depth guard and counter, as the mode says) around the node's own part.
fn node_fns(
    cx: &Ctx,
    m: &Graph,
    k: usize,
    node: &Node,
    plan: &[Option<MapUse>],
    p_ty: &Ident,
) -> TokenStream {
    let rt = cx.rt;
    let (n, s, sb) = (
        format_ident!("n{k}"),
        format_ident!("s{k}"),
        format_ident!("s{k}_body"),
    );
    let first = first_body(cx, k, node, plan);
    // Generic over the kind of ray only where a tapered ray can reach the node.
    let (ray_param, ray_ty) = if cx.tapered[k] {
        (
            quote!(, __R: #rt::__private::traverse::TraceRay),
            quote!(__R),
        )
    } else {
        (quote!(), quote!(#rt::__private::Ray))
    };
    let spans = spans_body(cx, k, node, plan);
    let doc = format!(" Node `{}`.", node.name);
    // Children of wide unions stay out of line: twenty inlined bodies make one huge frame per
    // recursion level (measured: Menger primary rays 3.7 vs 4.5 Mrays/s for the interpreter).
    let wide_parent = m.nodes.iter().any(|n| {
        matches!(&n.kind, NodeKind::Csg { op: Csg::Union, children } if children.len() > 4 && children.contains(&NodeId::new(k)))
    });
    let inline_attr = if wide_parent || cx.compiled[k].links > INLINED {
        quote!(#[inline(never)])
    } else {
        quote!(#[inline])
    };
    quote! {
        #[doc = #doc]
        #inline_attr
        #[allow(unused_variables, unused_mut, clippy::needless_late_init)]
        fn #n<const __ANY: bool, __Mode: #rt::__private::traverse::Mode #ray_param>(&self, p: #p_ty, state: #rt::__private::StateId, ray: &#ray_ty, t_min: f64, t_max: f64, cx: &mut #rt::__private::Scratch) -> ::core::option::Option<#rt::__private::Surface> {
            #rt::__private::traverse::visit::<__Mode>(&self.pre, cx, |cx| { #first })
        }

        #[allow(dead_code, unused_variables)]
        fn #s<__Mode: #rt::__private::traverse::Mode>(&self, p: #p_ty, state: #rt::__private::StateId, ray: &#rt::__private::Ray, cx: &mut #rt::__private::Scratch, out: &mut #rt::__private::SpanList) {
            #rt::__private::traverse::visit_spans::<__Mode>(&self.pre, cx, out, |cx, out| self.#sb::<__Mode>(p, state, ray, cx, out))
        }

        #[inline(always)]
        #[allow(dead_code, unused_variables, unused_mut)]
        fn #sb<__Mode: #rt::__private::traverse::Mode>(&self, p: #p_ty, state: #rt::__private::StateId, ray: &#rt::__private::Ray, cx: &mut #rt::__private::Scratch, out: &mut #rt::__private::SpanList) {
            #spans
        }
    }
}

/// A primitive's shape for its arguments in this state (`None` when they are invalid).
fn shape_value(cx: &Ctx, shape: Shape, args: &[Expr]) -> TokenStream {
    let rt = cx.rt;
    let kind = Ident::new(shape.variant(), Span::call_site());
    let a = args.iter().map(|e| cx.num(e));
    quote!(#rt::__private::Shape::from_args(#rt::__private::ShapeKind::#kind, &[#(#a),*]).ok())
}

/// A primitive's first hit, for either kind of ray: a straight one as [`prim_first_straight`]
/// says, a tapered one through the primitive's shape.
fn prim_first(cx: &Ctx, k: usize, shape: Shape, args: &[Expr]) -> TokenStream {
    let rt = cx.rt;
    let straight = prim_first_straight(cx, shape, args);
    let value = if args.iter().all(Expr::is_constant) {
        let k = k as u32;
        quote!(self.pre.fixed_shape(#rt::__private::NodeId(#k)))
    } else {
        shape_value(cx, shape, args)
    };
    quote!(#rt::__private::traverse::primitive_first_ray::<__ANY, __Mode, _>(
        ray, &self.pre, state, (t_min, t_max), cx,
        |ray, cx| #straight,
        || #value,
    ))
}

/// A primitive's first hit for a straight ray: for constant arguments, the shape as a constant,
/// so its kind's function is called with its arguments inlined.
fn prim_first_straight(cx: &Ctx, shape: Shape, args: &[Expr]) -> TokenStream {
    let rt = cx.rt;
    if args.iter().all(Expr::is_constant) {
        let v: Vec<TokenStream> = args
            .iter()
            .map(|e| f64_lit(e.eval_const().unwrap_or(f64::NAN)))
            .collect();
        let kind = Ident::new(shape.variant(), Span::call_site());
        let call = quote!({
            const SHAPE: #rt::__private::Shape =
                #rt::__private::Shape::of(#rt::__private::ShapeKind::#kind, &[#(#v),*]);
            SHAPE.first_hit(ray, t_min, t_max)
        });
        return quote!(#rt::__private::traverse::primitive_hit::<__Mode>(#call, cx));
    }
    let shape = shape_value(cx, shape, args);
    quote!(#rt::__private::traverse::primitive_first::<__Mode>(#shape, ray, t_min, t_max, cx))
}

fn shade_expr(cx: &Ctx, k: usize, color: &[Expr; 3], finish: &[Expr; 5]) -> TokenStream {
    let rt = cx.rt;
    let k = k as u32;
    if color.iter().chain(finish).all(Expr::is_constant) {
        return quote!(self.pre.fixed_shade(#rt::__private::NodeId(#k)));
    }
    let [r, g, b] = [cx.num(&color[0]), cx.num(&color[1]), cx.num(&color[2])];
    let f = finish.iter().map(|e| cx.num(e));
    quote!(#rt::__private::shade_from([#r, #g, #b], [#(#f),*]))
}

/// A closure giving the parameter values as an array (for a curved ray).
fn params_array(cx: &Ctx) -> TokenStream {
    let pn = &cx.pn;
    let n = pn.len();
    quote!(|_| -> [f64; #n] { [#(p.#pn),*] })
}

/// The node an S-node's level of detail visits (its terminal branch); any node where it has
/// none (then nothing calls it).
fn n_call(lod: Option<&(NodeId, Vec<bool>)>) -> usize {
    lod.map_or(0, |l| l.0.index())
}

/// Branch `b` of S-node `k`: `body`, or where the branch recurses, `cut` (a visit of the
/// terminal node in state `cs`) when level of detail ends the recursion — the interpreter's
/// test (`traverse::lod_cut`) over `range`.
fn lod_branch(
    cx: &Ctx,
    k: usize,
    b: usize,
    lod: Option<&(NodeId, Vec<bool>)>,
    range: TokenStream,
    cut: TokenStream,
    body: TokenStream,
) -> TokenStream {
    let rt = cx.rt;
    match lod {
        Some((_, recursing)) if recursing[b] => {
            let k = k as u32;
            let params = params_array(cx);
            quote! {
                let at = #rt::__private::traverse::At { pre: &self.pre, id: #rt::__private::NodeId(#k), state };
                if let ::core::option::Option::Some((_, cs)) = #rt::__private::traverse::lod_cut(
                    at, #b, ray, (#range), cx, #params) {
                    #cut
                } else {
                    #body
                }
            }
        }
        _ => body,
    }
}

fn first_body(cx: &Ctx, k: usize, node: &Node, plan: &[Option<MapUse>]) -> TokenStream {
    let rt = cx.rt;
    let call = |c: usize, p: TokenStream| cx.first_call(c, p, quote!(ray), quote!(t_min, t_max));
    let state = |edge: usize, c: usize, p: TokenStream, inst: TokenStream| {
        let c = c as u32;
        quote!(let cs = self.child_state(state, #edge, #c, &#p, #inst, cx);)
    };
    let pass = |c: usize, p: TokenStream| {
        let c = c as u32;
        quote!(let cs = self.pass_state(state, #c, &#p, cx.instance, cx);)
    };
    match &node.kind {
        NodeKind::Primitive { shape, args, .. } if cx.tapered[k] => prim_first(cx, k, *shape, args),
        NodeKind::Primitive { shape, args, .. } => prim_first_straight(cx, *shape, args),
        NodeKind::Csg {
            op: Csg::Union,
            children,
        } => {
            let n = children.len();
            let ids = children.iter().map(|c| c.0);
            let id = k as u32;
            let set = cx.params_to_scratch(&quote!(p));
            let part = quote!(#rt::__private::first_below::<__ANY, __Mode, #rt::__private::Ray>(
                &self.pre, #rt::__private::NodeId(CHILDREN[i]), cs, r, t_min, t_max, cx));
            // Children of a union wider than `WIDE` are interpreted, with the parameters where
            // the interpreter reads them; the others are called by their own functions.
            let (before, first, enter) = if n > WIDE {
                let first = quote!(#rt::__private::first_below::<__ANY, __Mode, _>(
                    &self.pre, #rt::__private::NodeId(CHILDREN[i]), cs, ray, t_min, t_max, cx));
                (set, first, quote!())
            } else {
                let arms = children.iter().enumerate().map(|(i, c)| {
                    let call =
                        cx.first_call(c.index(), quote!(p), quote!(ray), quote!(t_min, t_max));
                    quote!(#i => #call,)
                });
                let first = quote!(match i {
                    #(#arms)*
                    _ => ::core::option::Option::None,
                });
                (quote!(), first, set)
            };
            // A union on a cycle may be a recursion the prepared graph traces as a chain's
            // hierarchy, and a wide one is traced through a hierarchy over its children, their
            // parts interpreted, as the interpreter traces them.
            let chains = cx.cyclic[k] || n >= nlcsg_lang::vocab::WIDE_UNION;
            quote! {
                const CHILDREN: [u32; #n] = [#(#ids),*];
                #before
                let mut order = [#rt::__private::traverse::Entry::UNSET; #n];
                let at = #rt::__private::traverse::At { pre: &self.pre, id: #rt::__private::NodeId(#id), state };
                #rt::__private::union::union_node_first::<__ANY, { Self::INSTANCES }, __Mode, _, _, _, _, _>(
                    (at, #chains), &mut order, ray, (t_min, t_max), cx,
                    #rt::__private::union::Children {
                        state: |i: usize, inst: u64, cx: &mut #rt::__private::Scratch| self.child_state(state, i, CHILDREN[i], &p, inst, cx),
                        first: |i: usize, cs: #rt::__private::StateId, t_min: f64, t_max: f64, cx: &mut #rt::__private::Scratch| #first,
                        enter_chain: |cx: &mut #rt::__private::Scratch| { #enter },
                        part: |i: usize, cs: #rt::__private::StateId, r: &#rt::__private::Ray, t_min: f64, t_max: f64, cx: &mut #rt::__private::Scratch| #part,
                    },
                )
            }
        }
        NodeKind::Csg { .. } => {
            let s = format_ident!("s{k}_body");
            if cx.tapered[k] {
                quote!(#rt::__private::traverse::csg_first_ray(ray, t_min, t_max, |ray, out| self.#s::<__Mode>(p, state, ray, cx, out)))
            } else {
                quote!(#rt::__private::traverse::csg_first(t_min, t_max, |out| self.#s::<__Mode>(p, state, ray, cx, out)))
            }
        }
        NodeKind::Transform { child, .. } => {
            let st = state(0, child.index(), quote!(p), quote!(cx.instance));
            let call = cx.first_call(child.index(), quote!(p), quote!(r), quote!(lo, hi));
            let id = k as u32;
            let fixed = match plan[k].as_ref().expect("planned") {
                MapUse::Fixed(slot) => quote!(::core::option::Option::Some(&self.maps[#slot])),
                MapUse::Shared => quote!(::core::option::Option::None),
            };
            let params = params_array(cx);
            let t_node = quote!(#rt::__private::traverse::TNode::new(&self.pre, #rt::__private::NodeId(#id), state, #fixed, cs));
            let tapered = if has_taper(&node.kind) || cx.tapered[k] {
                quote!(::core::option::Option::Some(|r: &#rt::__private::TaperedRay, lo, hi, cx: &mut #rt::__private::Scratch| #call))
            } else {
                quote!(#rt::__private::traverse::NO_TAPERED)
            };
            if !cx.tapered[k] {
                return quote! {
                    #st
                    #rt::__private::traverse::transform_first::<__ANY, _>(
                        #t_node, ray, (t_min, t_max), cx,
                        #params,
                        |r, lo, hi, cx| #call,
                        #tapered,
                    )
                };
            }
            quote! {
                #st
                #rt::__private::traverse::transform_first_ray::<__ANY, _, _>(
                    ray, #t_node, (t_min, t_max), cx,
                    #params,
                    |r, lo, hi, cx| #call,
                    #tapered,
                )
            }
        }
        NodeKind::Calc { assign, child } => {
            let sets = assign.iter().map(|(i, e)| {
                let name = &cx.pn[i.index()];
                let v = cx.num(e);
                // Sequential: each assignment sees the ones before it.
                quote!(let p = { let mut q = p; q.#name = #v; q };)
            });
            let st = pass(child.index(), quote!(p));
            let call = call(child.index(), quote!(p));
            quote! {
                #(#sets)*
                #st
                #call
            }
        }
        NodeKind::Select {
            branches,
            otherwise,
        } => {
            let lod = cx.model.lod_branches(k);
            let branch = |b: usize, n: usize| {
                let st = pass(n, quote!(p));
                let cut = call(n_call(lod.as_ref()), quote!(p));
                let visit = call(n, quote!(p));
                lod_branch(
                    cx,
                    k,
                    b,
                    lod.as_ref(),
                    quote!(t_min, t_max),
                    cut,
                    quote!(#st #visit),
                )
            };
            let arms = branches.iter().enumerate().map(|(b, (c, n))| {
                let c = cx.boolean(c);
                let body = branch(b, n.index());
                quote!(if #c { #body } else)
            });
            let body = branch(branches.len(), otherwise.index());
            quote!(#(#arms)* { #body })
        }
        NodeKind::Material { spec, child } => {
            let st = pass(child.index(), quote!(p));
            let call = call(child.index(), quote!(p));
            let shade = shade_expr(cx, k, &spec.color, &spec.finish);
            quote! {
                #st
                let h = #call;
                #rt::__private::traverse::material_first(h, || #shade)
            }
        }
        NodeKind::Fail { .. } => quote!(#rt::__private::traverse::fail(cx)),
    }
}

fn spans_body(cx: &Ctx, k: usize, node: &Node, plan: &[Option<MapUse>]) -> TokenStream {
    let rt = cx.rt;
    let state = |edge: usize, c: usize, p: TokenStream, inst: TokenStream| {
        let c = c as u32;
        quote!(let cs = self.child_state(state, #edge, #c, &#p, #inst, cx);)
    };
    let pass = |c: usize, p: TokenStream| {
        let c = c as u32;
        quote!(let cs = self.pass_state(state, #c, &#p, cx.instance, cx);)
    };
    let call = |c: usize, p: TokenStream, ray: TokenStream| cx.spans_call(c, p, ray);
    match &node.kind {
        NodeKind::Primitive { shape, args, .. } => {
            let shape = if args.iter().all(Expr::is_constant) {
                let k = k as u32;
                quote!(self.pre.fixed_shape(#rt::__private::NodeId(#k)))
            } else {
                shape_value(cx, *shape, args)
            };
            quote!(#rt::__private::traverse::primitive_spans::<__Mode>(#shape, ray, cx, out))
        }
        NodeKind::Csg { op, children } if children.len() > WIDE => {
            let n = children.len();
            let ids = children.iter().map(|c| c.0);
            let op = Ident::new(op.variant(), Span::call_site());
            let pn = &cx.pn;
            quote! {
                const CHILDREN: [u32; #n] = [#(#ids),*];
                cx.params.clear();
                cx.params.extend_from_slice(&[#(p.#pn),*]);
                #rt::__private::traverse::csg_spans::<{ Self::INSTANCES }, __Mode>(
                    &self.pre, #rt::__private::traverse::CsgNode { op: #rt::__private::CsgOp::#op, children: #n }, ray, cx, out,
                    |i, inst, cx| self.child_state(state, i, CHILDREN[i], &p, inst, cx),
                    |i, cs, cx, out| #rt::__private::spans_below::<__Mode>(
                        &self.pre, #rt::__private::NodeId(CHILDREN[i]), cs, ray, cx, out),
                )
            }
        }
        NodeKind::Csg { op, children } => {
            let n = children.len();
            let ids = children.iter().map(|c| c.0);
            let op = Ident::new(op.variant(), Span::call_site());
            let arms = children.iter().enumerate().map(|(i, c)| {
                let c = c.index();
                let call = cx.spans_call(c, quote!(p), quote!(ray));
                quote!(#i => #call,)
            });
            quote! {
                const CHILDREN: [u32; #n] = [#(#ids),*];
                #rt::__private::traverse::csg_spans::<{ Self::INSTANCES }, __Mode>(
                    &self.pre, #rt::__private::traverse::CsgNode { op: #rt::__private::CsgOp::#op, children: #n }, ray, cx, out,
                    |i, inst, cx| self.child_state(state, i, CHILDREN[i], &p, inst, cx),
                    |i, cs, cx, out| match i {
                        #(#arms)*
                        _ => {}
                    },
                )
            }
        }
        NodeKind::Transform { child, .. } => {
            let st = state(0, child.index(), quote!(p), quote!(cx.instance));
            let call = cx.spans_call(child.index(), quote!(p), quote!(r));
            let id = k as u32;
            let fixed = match plan[k].as_ref().expect("planned") {
                MapUse::Fixed(slot) => quote!(::core::option::Option::Some(&self.maps[#slot])),
                MapUse::Shared => quote!(::core::option::Option::None),
            };
            let params = params_array(cx);
            let t_node = quote!(#rt::__private::traverse::TNode::new(&self.pre, #rt::__private::NodeId(#id), state, #fixed, cs));
            quote! {
                #st
                #rt::__private::traverse::transform_spans(
                    #t_node, ray, cx, out,
                    #params,
                    |r, cx, out| #call,
                )
            }
        }
        NodeKind::Calc { assign, child } => {
            let sets = assign.iter().map(|(i, e)| {
                let name = &cx.pn[i.index()];
                let v = cx.num(e);
                quote!(let p = { let mut q = p; q.#name = #v; q };)
            });
            let st = pass(child.index(), quote!(p));
            let call = call(child.index(), quote!(p), quote!(ray));
            quote! {
                #(#sets)*
                #st
                #call;
            }
        }
        NodeKind::Select {
            branches,
            otherwise,
        } => {
            let lod = cx.model.lod_branches(k);
            let branch = |b: usize, n: usize| {
                let st = pass(n, quote!(p));
                let cut = call(n_call(lod.as_ref()), quote!(p), quote!(ray));
                let visit = call(n, quote!(p), quote!(ray));
                lod_branch(
                    cx,
                    k,
                    b,
                    lod.as_ref(),
                    quote!(f64::NEG_INFINITY, f64::INFINITY),
                    quote!(#cut;),
                    quote!(#st #visit;),
                )
            };
            let arms = branches.iter().enumerate().map(|(b, (c, n))| {
                let c = cx.boolean(c);
                let body = branch(b, n.index());
                quote!(if #c { #body } else)
            });
            let body = branch(branches.len(), otherwise.index());
            quote!(#(#arms)* { #body })
        }
        NodeKind::Material { spec, child } => {
            let st = pass(child.index(), quote!(p));
            let call = call(child.index(), quote!(p), quote!(ray));
            let shade = shade_expr(cx, k, &spec.color, &spec.finish);
            quote! {
                #st
                #call;
                #rt::__private::traverse::material_spans(out, || #shade);
            }
        }
        NodeKind::Fail { .. } => quote!(#rt::__private::traverse::fail(cx);),
    }
}
