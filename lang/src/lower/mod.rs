//! Lowering: the syntax tree → the typed graph IR. Resolves names (parameters, nodes, the
//! profile's axis coordinate), types expressions (a boolean is not a number), checks arities
//! and gives inline nodes names. Errors are collected; an expression that failed is not
//! reported again by the expressions around it.

mod expr;
mod transform;

use crate::ast::{self, Item, NodeExpr};
use crate::errors::Errors;
use crate::ir::*;
use proc_macro2::Span;
use std::collections::HashMap;
use syn::spanned::Spanned;
use syn::Ident;

/// Names a parameter may not have: they are methods of the emitted types (a parameter's
/// setter is a method of its name).
pub const RESERVED: [&str; 11] = [
    "new",
    "build",
    "build_with",
    "graph",
    "unoptimized_graph",
    "scene_block",
    "values",
    "from_values",
    "with_overrides",
    "name",
    "default",
];

/// The systems a system may use, by name: lowered already (each as its own [`Part`]), or
/// `None` where lowering one failed (its errors are reported where it is written, not again
/// at each use).
pub type Systems = HashMap<String, Option<Part>>;

/// A system lowered on its own: its nodes, with a stub node (an empty union, anonymous) for
/// the root of each system it uses, and its parameters — its own, then for each system it
/// uses that system's settable ones, as locals named `Used.p`. Its whole model, the used
/// systems' nodes in it, is made by [`crate::compose::flatten`], for the system asked for
/// only: a chain of systems each using the one before is lowered in time linear in its
/// text, not once per user.
#[derive(Clone, Debug)]
pub struct Part {
    pub model: Graph,
    pub spans: Spans<Span>,
    /// The systems it uses, by name, and the stub node standing for each one's root.
    pub uses: Vec<(String, usize)>,
    /// Per parameter of `model`, whether it is a used system's (`Used.p`), named as the
    /// whole model names it.
    pub imported: Vec<bool>,
    /// The names, as the whole model names them, of the parameters its whole model holds
    /// besides `model`'s: those of the systems below its uses.
    pub deeper: Vec<String>,
}

/// Lowers `sys`; `systems` holds the systems it uses (see [`Systems`]).
pub fn lower(sys: &ast::System, systems: &Systems, errors: &mut Errors) -> Option<Part> {
    let mut cx = Lower {
        errors,
        params: HashMap::new(),
        param_list: vec![],
        named: HashMap::new(),
        nodes: vec![],
        nesting: 0,
        locals: HashMap::new(),
        systems,
        appended: HashMap::new(),
        uses: vec![],
        imported: vec![],
        deeper: vec![],
        blocked: false,
        wrappers: HashMap::new(),
        applying: vec![],
    };
    // Expressions too deep to recurse along are refused before anything recurses (or clones).
    if too_deep(sys, cx.errors) {
        return None;
    }
    // Parameters first: any expression may read any of them.
    for item in &sys.items {
        if let Item::Param {
            name,
            default,
            range,
        } = item
        {
            let key = name.to_string();
            if cx.params.contains_key(&key) {
                cx.errors
                    .error(name.span(), format!("duplicate parameter `{name}`"));
                continue;
            }
            if cx.param_list.len() == crate::vocab::MAX_PARAMS {
                cx.errors.error(
                    name.span(),
                    format!(
                        "a system has at most {} parameters; `{name}` is one more",
                        crate::vocab::MAX_PARAMS
                    ),
                );
                continue;
            }
            if RESERVED.contains(&key.as_str()) {
                cx.errors.error(
                    name.span(),
                    format!("`{name}` cannot be a parameter name: the generated model type has a method of that name"),
                );
                continue;
            }
            if let Some(why) = builtin_name(&key) {
                cx.errors.error(
                    name.span(),
                    format!("`{name}` cannot be a parameter name: {why}"),
                );
                continue;
            }
            let value = cx
                .constant(
                    default,
                    "the default",
                    "a parameter default must be a constant",
                )
                .unwrap_or(0.0);
            let range = match range {
                None => None,
                Some((lo_e, hi_e)) => {
                    match (
                        cx.constant(
                            lo_e,
                            "a range's end",
                            "a parameter's range must be constant",
                        ),
                        cx.constant(
                            hi_e,
                            "a range's end",
                            "a parameter's range must be constant",
                        ),
                    ) {
                        (Some(lo), Some(hi)) if lo > hi => {
                            cx.errors.error(
                            hi_e.span(),
                            format!("the range {lo}..{hi} is empty: its high end is below its low end"),
                        );
                            None
                        }
                        (Some(lo), Some(hi)) => {
                            if !(lo..=hi).contains(&value) {
                                cx.errors.error(
                                default.span(),
                                format!("the default {value} is outside the parameter's range {lo}..{hi}"),
                            );
                            }
                            Some([lo, hi])
                        }
                        _ => None,
                    }
                }
            };
            cx.params.insert(key, cx.param_list.len());
            cx.param_list.push(Param {
                name: name.to_string(),
                default: value,
                local: false,
                range,
            });
        }
    }
    // Named nodes get their indices before any body is lowered, so bodies can refer forward.
    let mut bodies = vec![];
    for item in &sys.items {
        if let Item::Node { name, body } = item {
            let key = name.to_string();
            if cx.named.contains_key(&key) {
                cx.errors
                    .error(name.span(), format!("duplicate node `{name}`"));
                continue;
            }
            if key == EMPTY_NAME {
                cx.errors.error(
                    name.span(),
                    "`empty` is the empty set, built in: give this node another name",
                );
                continue;
            }
            if body.is_wrapper() {
                if cx.wrappers.insert(key, body.clone()).is_some() {
                    cx.errors
                        .error(name.span(), format!("duplicate node `{name}`"));
                }
                continue;
            }
            if cx.wrappers.contains_key(&key) {
                cx.errors
                    .error(name.span(), format!("duplicate node `{name}`"));
                continue;
            }
            let index = cx.placeholder(&key, name.span(), false);
            cx.named.insert(key, index);
            bodies.push((index, name, body));
        }
    }
    for (index, name, body) in bodies {
        if let NodeExpr::Ref(target) = body {
            if target == EMPTY_NAME {
                cx.nodes[index].kind = Some(EMPTY);
                continue;
            }
            // An alias: `node a = b;` is b under another name, checked below.
            cx.nodes[index].kind = None;
            cx.nodes[index].alias = Some(target.clone());
            continue;
        }
        let mut counter = 0;
        let Some(body) = cx.apply(body) else {
            continue;
        };
        if let Some((kind, parts)) = cx.node_kind(&body, &name.to_string(), &mut counter) {
            cx.nodes[index].kind = Some(kind);
            cx.nodes[index].role = role_of(&body);
            cx.nodes[index].parts = parts;
        }
    }
    let roots: Vec<&Ident> = sys
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Root { name } => Some(name),
            _ => None,
        })
        .collect();
    let root = match roots.as_slice() {
        [] => {
            cx.errors.error(
                sys.name.span(),
                format!("system `{}` has no root: add `root <node>;`", sys.name),
            );
            None
        }
        [r, rest @ ..] => {
            for extra in rest {
                cx.errors.error(extra.span(), "a system has one root");
            }
            cx.resolve(r)
        }
    };
    let resolved = cx.resolve_aliases();
    if !cx.errors.is_empty() || cx.blocked {
        return None;
    }
    // Aliases disappear: everything that named one now names its target.
    let mut compact = vec![usize::MAX; cx.nodes.len()];
    let mut kept = 0;
    for (i, n) in cx.nodes.iter().enumerate() {
        if n.alias.is_none() {
            compact[i] = kept;
            kept += 1;
        }
    }
    let root = NodeId::new(compact[resolved[root?]]);
    let mut nodes = vec![];
    let mut spans = Spans {
        node: vec![],
        parts: vec![],
    };
    for n in cx.nodes {
        if n.alias.is_some() {
            continue;
        }
        let mut kind = n.kind.expect("no errors, so every node has a kind");
        for c in kind.children_mut() {
            *c = NodeId::new(compact[resolved[c.index()]]);
        }
        nodes.push(Node {
            name: n.name,
            anonymous: n.anonymous,
            role: n.role,
            kind,
        });
        spans.node.push(n.span);
        spans.parts.push(n.parts);
    }
    let uses = cx
        .uses
        .iter()
        .map(|(key, stub)| (key.clone(), compact[resolved[*stub]]))
        .collect();
    let mut imported = cx.imported;
    imported.resize(cx.param_list.len(), false);
    let model = Graph {
        name: snake_case(&sys.name.to_string()),
        params: cx.param_list,
        nodes,
        root,
    };
    Some(Part {
        model,
        spans,
        uses,
        imported,
        deeper: cx.deeper,
    })
}

/// `a`, `b`, `c` (sorted), or `none`: the valid names in a message.
pub(crate) fn name_list<S: std::fmt::Display>(names: impl Iterator<Item = S>) -> String {
    let mut known: Vec<String> = names.map(|n| format!("`{n}`")).collect();
    known.sort();
    known.join(", ")
}

/// `the parameters are `a`, `b`` for the names `list` ([`name_list`]), or `none` when there
/// are none: `what` is the list's subject ("the parameters are", …), `none` what to say then.
pub(crate) fn listed(what: &str, list: &str, none: &str) -> String {
    if list.is_empty() {
        none.to_string()
    } else {
        format!("{what} {list}")
    }
}

/// The name of the empty set.
const EMPTY_NAME: &str = "empty";

/// Why `name` is taken by the language, if it is.
pub(crate) fn builtin_name(name: &str) -> Option<String> {
    if name == EMPTY_NAME {
        return Some("`empty` is the empty set".into());
    }
    if crate::vocab::CONSTANTS.iter().any(|c| c.0 == name) {
        return Some(format!("`{name}` is a constant"));
    }
    None
}

/// The value of a constant expression (no parameters), with the language's arithmetic and
/// its errors: what the scene block is made of.
pub(crate) fn constant(e: &syn::Expr, errors: &mut Errors) -> Option<f64> {
    let none = Systems::new();
    let mut cx = Lower {
        errors,
        params: HashMap::new(),
        param_list: vec![],
        named: HashMap::new(),
        nodes: vec![],
        nesting: 0,
        locals: HashMap::new(),
        systems: &none,
        appended: HashMap::new(),
        uses: vec![],
        imported: vec![],
        deeper: vec![],
        blocked: false,
        wrappers: HashMap::new(),
        applying: vec![],
    };
    let v = cx.num(e, &Scope::constant())?;
    v.eval_const()
}

pub(crate) struct Pending {
    pub(crate) name: String,
    pub(crate) span: Span,
    pub(crate) anonymous: bool,
    pub(crate) role: Role,
    pub(crate) kind: Option<NodeKind>,
    /// Where a primitive's arguments or a T-node's transforms are written.
    pub(crate) parts: Vec<Span>,
    /// `node a = b;`
    pub(crate) alias: Option<Ident>,
}

pub(crate) struct Lower<'a> {
    pub(crate) errors: &'a mut Errors,
    pub(crate) params: HashMap<String, usize>,
    pub(crate) param_list: Vec<Param>,
    pub(crate) named: HashMap<String, usize>,
    pub(crate) nodes: Vec<Pending>,
    /// How deep the expression being lowered nests here.
    pub(crate) nesting: usize,
    /// Local parameters by name: each `repeat` index, and the range the repeats split.
    pub(crate) locals: HashMap<String, usize>,
    /// The systems this one may use.
    pub(crate) systems: &'a Systems,
    /// Used systems met so far: (the stub standing for their root here, the indices here of
    /// their parameters, `None` for those not settable from outside).
    pub(crate) appended: HashMap<String, (usize, Vec<Option<usize>>)>,
    /// The used systems and their stubs, in the order met (see [`Part::uses`]).
    pub(crate) uses: Vec<(String, usize)>,
    /// Per parameter, whether it is a used system's (see [`Part::imported`]); short of the
    /// list's end, the rest are not.
    pub(crate) imported: Vec<bool>,
    /// See [`Part::deeper`].
    pub(crate) deeper: Vec<String>,
    /// A used system failed (its errors are reported where it is written): this one cannot
    /// be lowered either.
    pub(crate) blocked: bool,
    /// Named nodes written without a child (`node bark = material { … };`), by name.
    pub(crate) wrappers: HashMap<String, NodeExpr>,
    /// Wrappers being applied, innermost last (one that applies itself is an error).
    pub(crate) applying: Vec<String>,
}

/// The deepest an expression may nest (a sum of n terms nests n deep): every stage after
/// parsing, and the compiler on the emitted code, recurse along it, and a sum of 5000 terms
/// overflowed rustc's stack.
pub const MAX_NESTING: usize = 512;

/// What names mean inside an expression.
pub(crate) struct Scope {
    /// The axis name bound to the profile's coordinate (`y` in `taper(y: …)`).
    coord: Option<String>,
    /// Parameters may not be read (parameter defaults).
    constant: bool,
}

impl Scope {
    pub(crate) fn plain() -> Scope {
        Scope {
            coord: None,
            constant: false,
        }
    }
    fn constant() -> Scope {
        Scope {
            coord: None,
            constant: true,
        }
    }
    fn profile(axis: &str) -> Scope {
        Scope {
            coord: Some(axis.to_string()),
            constant: false,
        }
    }
}

impl Lower<'_> {
    /// A parameter's constant (its default, an end of its range): a finite number, or each
    /// mistake reported (`what` names it; `not_constant` says it must be one).
    fn constant(&mut self, e: &syn::Expr, what: &str, not_constant: &str) -> Option<f64> {
        match self.expr(e, &Scope::constant()) {
            Some(x) if x.ty() == Ty::Num => match x.eval_const() {
                Some(v) if v.is_finite() => Some(v),
                Some(v) => {
                    self.errors
                        .error(e.span(), format!("{what} is {v}, not a finite number"));
                    None
                }
                None => {
                    self.errors.error(e.span(), not_constant);
                    None
                }
            },
            Some(_) => {
                self.errors
                    .error(e.span(), "expected a number, found a boolean");
                None
            }
            None => None,
        }
    }

    pub(crate) fn placeholder(&mut self, name: &str, span: Span, anonymous: bool) -> usize {
        self.nodes.push(Pending {
            name: name.to_string(),
            span,
            anonymous,
            role: Role::Plain,
            kind: None,
            parts: vec![],
            alias: None,
        });
        self.nodes.len() - 1
    }

    fn resolve(&mut self, name: &Ident) -> Option<usize> {
        match self.named.get(&name.to_string()) {
            Some(&i) => Some(i),
            None if self.wrappers.contains_key(&name.to_string()) => {
                self.errors.error(
                    name.span(),
                    format!("`{name}` is written without a child: apply it, as `{name} -> node`"),
                );
                None
            }
            None if self.systems.contains_key(&name.to_string()) => {
                self.errors.error(
                    name.span(),
                    format!("`{name}` is a system: use it as a node with `{name}()` or `{name}(parameter: value, …)`"),
                );
                None
            }
            None => {
                let list = name_list(self.named.keys().chain(self.wrappers.keys()));
                self.errors.error(
                    name.span(),
                    format!(
                        "unknown node `{name}`; {}",
                        listed("the nodes are", &list, "the system has no named nodes")
                    ),
                );
                None
            }
        }
    }

    /// Each node's index after following aliases; errors for aliases to unknown nodes or to
    /// each other in a circle.
    fn resolve_aliases(&mut self) -> Vec<usize> {
        // Each node's target, found once: a walk along a chain of aliases settles every node
        // on it (a chain of 100 000 aliases took minutes, walked from each of its nodes).
        const OPEN: usize = usize::MAX;
        const WALKING: usize = usize::MAX - 1;
        let n = self.nodes.len();
        let mut out = vec![OPEN; n];
        let mut path = vec![];
        for i in 0..n {
            let mut j = i;
            let end = loop {
                match out[j] {
                    WALKING => break None,
                    OPEN => {}
                    done => break Some(done),
                }
                let Some(target) = self.nodes[j].alias.clone() else {
                    break Some(j);
                };
                out[j] = WALKING;
                path.push(j);
                match self.resolve(&target) {
                    Some(k) => j = k,
                    None => break Some(j),
                }
            };
            let end = end.unwrap_or_else(|| {
                // Round a circle: every alias on the walk refers to it.
                for &k in &path {
                    self.errors.error(
                        self.nodes[k].span,
                        "these aliases refer to each other in a circle",
                    );
                }
                i
            });
            for k in path.drain(..) {
                out[k] = end;
            }
            if out[i] == OPEN {
                out[i] = end;
            }
        }
        out
    }

    /// An inline node: pushed as an anonymous node named after its parent.
    pub(crate) fn inline(
        &mut self,
        e: &NodeExpr,
        parent: &str,
        counter: &mut usize,
    ) -> Option<NodeId> {
        if let NodeExpr::Ref(name) = e {
            if name == EMPTY_NAME {
                return Some(self.anonymous(parent, counter, name.span(), EMPTY));
            }
            return self.resolve(name).map(NodeId::new);
        }
        if let NodeExpr::Apply { name, .. } = e {
            let filled = self.apply(e)?;
            self.applying.push(name.to_string());
            let r = self.inline(&filled, parent, counter);
            self.applying.pop();
            return r;
        }
        let name = format!("{parent}.{counter}");
        *counter += 1;
        let index = self.placeholder(&name, e.span(), true);
        let (kind, parts) = self.node_kind(e, parent, counter)?;
        self.nodes[index].kind = Some(kind);
        self.nodes[index].role = role_of(e);
        self.nodes[index].parts = parts;
        Some(NodeId::new(index))
    }

    /// `wrapper -> child` as the wrapper's body with `child` in it.
    fn apply(&mut self, e: &NodeExpr) -> Option<NodeExpr> {
        let NodeExpr::Apply { name, child } = e else {
            return Some(e.clone());
        };
        let key = name.to_string();
        let Some(wrapper) = self.wrappers.get(&key) else {
            let why = if self.named.contains_key(&key) {
                format!("`{name}` is a node with its own child, and takes no `->`; to apply it to others, write it without one (`node {name} = material {{ … }};`)")
            } else {
                format!("unknown wrapper `{name}`: a named material, transform or C-node written without `-> child`")
            };
            self.errors.error(name.span(), why);
            return None;
        };
        if self.applying.contains(&key) {
            self.errors.error(
                name.span(),
                format!("the wrapper `{name}` is applied inside itself"),
            );
            return None;
        }
        Some(wrapper.fill(child))
    }

    /// A node made by the compiler inside `parent`.
    pub(crate) fn anonymous(
        &mut self,
        parent: &str,
        counter: &mut usize,
        span: Span,
        kind: NodeKind,
    ) -> NodeId {
        let name = format!("{parent}.{counter}");
        *counter += 1;
        let index = self.placeholder(&name, span, true);
        self.nodes[index].kind = Some(kind);
        NodeId::new(index)
    }

    /// The local parameter `name` (made on first use; locals count against the cap).
    pub(crate) fn local(&mut self, name: &str, span: Span) -> Option<usize> {
        if let Some(&i) = self.locals.get(name) {
            return Some(i);
        }
        if self.param_list.len() == crate::vocab::MAX_PARAMS {
            self.errors.error(
                span,
                format!(
                    "a system has at most {} parameters, and each `repeat` index (plus two for \
                     the ranges of all repeats) is one",
                    crate::vocab::MAX_PARAMS
                ),
            );
            return None;
        }
        let i = self.param_list.len();
        self.param_list.push(Param {
            name: name.to_string(),
            default: 0.0,
            local: true,
            range: None,
        });
        self.locals.insert(name.to_string(), i);
        Some(i)
    }

    /// The node's kind, and where its parts (arguments or transforms) are written.
    fn node_kind(
        &mut self,
        e: &NodeExpr,
        name: &str,
        counter: &mut usize,
    ) -> Option<(NodeKind, Vec<Span>)> {
        match e {
            NodeExpr::Ref(_) | NodeExpr::Apply { .. } => {
                unreachable!("references and wrappers are resolved by the caller")
            }
            NodeExpr::Hole(span) => {
                self.errors.error(
                    *span,
                    "expected `-> child`: only a named material, transform or C-node may be \
                     written without a child (then apply it as `name -> child`)",
                );
                None
            }
            NodeExpr::Primitive { name: prim, args } => {
                let Some(shape) = Shape::from_name(&prim.to_string()) else {
                    let known = Shape::ALL.map(|s| s.name()).join(", ");
                    self.errors.error(
                        prim.span(),
                        format!("unknown primitive `{prim}`; the primitives are {known}"),
                    );
                    return None;
                };
                let names = shape.arg_names();
                if args.len() != names.len() {
                    self.errors.error(
                        prim.span(),
                        format!(
                            "`{prim}` takes {} argument{} ({}), got {}",
                            names.len(),
                            if names.len() == 1 { "" } else { "s" },
                            names.join(", "),
                            args.len()
                        ),
                    );
                    return None;
                }
                let lowered: Vec<Option<Expr>> =
                    args.iter().map(|a| self.num(a, &Scope::plain())).collect();
                let spans = args.iter().map(|a| a.span()).collect();
                let kind = NodeKind::Primitive {
                    shape,
                    args: lowered.into_iter().collect::<Option<Vec<Expr>>>()?,
                };
                Some((kind, spans))
            }
            NodeExpr::Csg { op, children } => {
                let Some(op_kind) = Csg::from_name(&op.to_string()) else {
                    let known = Csg::ALL.map(|o| o.name()).join(", ");
                    self.errors.error(
                        op.span(),
                        format!("unknown CSG operator `{op}`; the operators are {known}"),
                    );
                    return None;
                };
                if children.is_empty() {
                    if op_kind == Csg::Union {
                        return Some((EMPTY, vec![]));
                    }
                    self.errors.error(
                        op.span(),
                        format!("`{op}` needs at least one child (the empty set is `empty`)"),
                    );
                    return None;
                }
                let kids: Vec<Option<NodeId>> = children
                    .iter()
                    .map(|c| self.inline(c, name, counter))
                    .collect();
                let kind = NodeKind::Csg {
                    op: op_kind,
                    children: kids.into_iter().collect::<Option<Vec<_>>>()?,
                };
                Some((kind, vec![]))
            }
            NodeExpr::Transform { ops, child, .. } => {
                let lowered: Vec<Option<TOp>> = ops.iter().map(|o| self.transform(o)).collect();
                let spans = ops.iter().map(|o| o.span).collect();
                let child = self.inline(child, name, counter);
                let kind = NodeKind::Transform {
                    ops: lowered.into_iter().collect::<Option<Vec<_>>>()?,
                    child: child?,
                };
                Some((kind, spans))
            }
            NodeExpr::Calc { assign, child, .. } => {
                let mut out = vec![];
                let mut ok = true;
                for (p, value) in assign {
                    let target = match self.params.get(&p.to_string()) {
                        Some(&i) if self.param_list[i].local => {
                            self.errors.error(
                                p.span(),
                                format!("`{p}` is the index of a `repeat`; it cannot be assigned"),
                            );
                            None
                        }
                        Some(&i) => Some(i),
                        None => {
                            self.unknown_param(p);
                            None
                        }
                    };
                    let v = self.num(value, &Scope::plain());
                    match (target, v) {
                        (Some(t), Some(v)) => out.push((ParamId::new(t), v)),
                        _ => ok = false,
                    }
                }
                let child = self.inline(child, name, counter);
                ok.then_some(())?;
                let kind = NodeKind::Calc {
                    assign: out,
                    child: child?,
                };
                Some((kind, vec![]))
            }
            NodeExpr::If {
                branches,
                otherwise,
                ..
            } => {
                let mut out = vec![];
                let mut ok = true;
                for (cond, then) in branches {
                    let c = self.condition(cond);
                    let t = self.inline(then, name, counter);
                    match (c, t) {
                        (Some(c), Some(t)) => out.push((c, t)),
                        _ => ok = false,
                    }
                }
                let otherwise = self.inline(otherwise, name, counter);
                ok.then_some(())?;
                let kind = NodeKind::Select {
                    branches: out,
                    otherwise: otherwise?,
                };
                Some((kind, vec![]))
            }
            NodeExpr::Detail { full, coarse, .. } => {
                let full = self.inline(full, name, counter);
                let coarse = self.inline(coarse, name, counter);
                // Its one branch is always taken; level of detail takes `else` (the node's
                // role, set by the caller).
                let kind = NodeKind::Select {
                    branches: vec![(Expr::Num(1.0), full?)],
                    otherwise: coarse?,
                };
                Some((kind, vec![]))
            }
            NodeExpr::Material { kw, fields, child } => {
                let mut color: Option<[Expr; 3]> = None;
                let mut finish = Finish::default().values().map(Expr::Num);
                let mut ok = true;
                for (field, value) in fields {
                    let f = field.to_string();
                    if f == "color" {
                        match value {
                            syn::Expr::Tuple(t) if t.elems.len() == 3 => {
                                let c: Vec<Option<Expr>> = t
                                    .elems
                                    .iter()
                                    .map(|e| self.num(e, &Scope::plain()))
                                    .collect();
                                match c.into_iter().collect::<Option<Vec<Expr>>>() {
                                    Some(c) => {
                                        // A constant channel is checked here; one that varies
                                        // per instance, when the model is built.
                                        for (i, (e, written)) in c.iter().zip(&t.elems).enumerate()
                                        {
                                            if let Some(why) = e
                                                .eval_const()
                                                .and_then(|v| crate::vocab::color_violation(i, v))
                                            {
                                                self.errors.error(written.span(), why);
                                                ok = false;
                                            }
                                        }
                                        color = Some([c[0].clone(), c[1].clone(), c[2].clone()])
                                    }
                                    None => ok = false,
                                }
                            }
                            other => {
                                self.errors
                                    .error(other.span(), "expected a colour `(r, g, b)`");
                                ok = false;
                            }
                        }
                        continue;
                    }
                    let Some(slot) = Finish::field_index(&f) else {
                        self.errors.error(
                            field.span(),
                            format!(
                                "unknown material field `{f}`; the fields are color, {}",
                                Finish::FIELDS.join(", ")
                            ),
                        );
                        ok = false;
                        continue;
                    };
                    // A finish value may vary per instance; a constant one is checked here.
                    match self.num(value, &Scope::plain()) {
                        Some(e) => {
                            if let Some(why) =
                                e.eval_const().and_then(|v| Finish::violation(slot, v))
                            {
                                self.errors.error(value.span(), why);
                                ok = false;
                            }
                            finish[slot] = e;
                        }
                        None => ok = false,
                    }
                }
                let child = self.inline(child, name, counter);
                if color.is_none() && ok {
                    self.errors
                        .error(kw.span(), "a material needs `color: (r, g, b)`");
                    return None;
                }
                ok.then_some(())?;
                let kind = NodeKind::Material {
                    spec: Box::new(MaterialSpec {
                        color: color?,
                        finish,
                    }),
                    child: child?,
                };
                Some((kind, vec![]))
            }
            NodeExpr::Use { name: sys, args } => {
                let kind = self.use_system(sys, args)?;
                Some((kind, vec![]))
            }
            NodeExpr::Repeat {
                kw,
                var,
                start,
                end,
                range,
                body,
            } => {
                let r = ast::Repeat {
                    kw,
                    var,
                    start,
                    end,
                    range: *range,
                    body,
                };
                let kind = self.repeat(r, name, counter)?;
                Some((kind, vec![]))
            }
        }
    }

    fn unknown_param(&mut self, p: &Ident) {
        // The names in scope: the parameters, and the indices of the repeats around.
        let list = name_list(self.params.keys());
        self.errors.error(
            p.span(),
            format!(
                "unknown parameter `{p}`; {}",
                listed("the parameters are", &list, "the model has no parameters")
            ),
        );
    }
}

/// The role of the node `e` lowers to (a `repeat`'s S-node gets its own where it is made).
fn role_of(e: &NodeExpr) -> Role {
    match e {
        NodeExpr::Detail { .. } => Role::Detail,
        _ => Role::Plain,
    }
}

/// Reports every expression of `sys` that nests deeper than [`MAX_NESTING`]; whether there
/// was one. Walks nodes and expressions with explicit stacks.
fn too_deep(sys: &ast::System, errors: &mut Errors) -> bool {
    let mut exprs: Vec<&syn::Expr> = vec![];
    let mut nodes: Vec<&NodeExpr> = vec![];
    for item in &sys.items {
        match item {
            Item::Param { default, range, .. } => {
                exprs.push(default);
                if let Some((lo, hi)) = range {
                    exprs.extend([lo, hi]);
                }
            }
            Item::Node { body, .. } => nodes.push(body),
            Item::Root { .. } => {}
        }
    }
    while let Some(n) = nodes.pop() {
        match n {
            NodeExpr::Ref(_) | NodeExpr::Hole(_) => {}
            NodeExpr::Primitive { args, .. } => exprs.extend(args),
            NodeExpr::Use { args, .. } => exprs.extend(args.iter().map(|a| &a.value)),
            NodeExpr::Csg { children, .. } => nodes.extend(children),
            NodeExpr::Transform { ops, child, .. } => {
                exprs.extend(ops.iter().flat_map(|o| o.args.iter().map(|a| &a.value)));
                nodes.push(child);
            }
            NodeExpr::Calc { assign, child, .. } => {
                exprs.extend(assign.iter().map(|a| &a.1));
                nodes.push(child);
            }
            NodeExpr::Material { fields, child, .. } => {
                exprs.extend(fields.iter().map(|f| &f.1));
                nodes.push(child);
            }
            NodeExpr::If {
                branches,
                otherwise,
                ..
            } => {
                for (c, b) in branches {
                    exprs.push(c);
                    nodes.push(b);
                }
                nodes.push(otherwise);
            }
            NodeExpr::Apply { child, .. } => nodes.push(child),
            NodeExpr::Detail { full, coarse, .. } => nodes.extend([&**full, &**coarse]),
            NodeExpr::Repeat {
                start, end, body, ..
            } => {
                exprs.push(start);
                exprs.push(end);
                nodes.push(body);
            }
        }
    }
    let mut found = false;
    for e in exprs {
        found |= too_deep_expr(e, errors);
    }
    found
}

/// Reports `e` if it nests deeper than [`MAX_NESTING`]; whether it does.
fn too_deep_expr(e: &syn::Expr, errors: &mut Errors) -> bool {
    let depth = nesting(e);
    if depth > MAX_NESTING {
        errors.error(
            e.span(),
            format!(
                "this expression nests {depth} deep, more than the {MAX_NESTING} the language \
                 allows; split it with `calc` assignments"
            ),
        );
    }
    depth > MAX_NESTING
}

/// How deep `e` nests, found without recursion (an explicit stack), so that a too-deep
/// expression is refused before anything recurses along it.
fn nesting(e: &syn::Expr) -> usize {
    use syn::Expr as X;
    let mut deepest = 0;
    let mut stack = vec![(e, 1usize)];
    while let Some((e, d)) = stack.pop() {
        deepest = deepest.max(d);
        match e {
            X::Paren(p) => stack.push((&p.expr, d + 1)),
            X::Group(g) => stack.push((&g.expr, d + 1)),
            X::Unary(u) => stack.push((&u.expr, d + 1)),
            X::Binary(b) => {
                stack.push((&b.left, d + 1));
                stack.push((&b.right, d + 1));
            }
            X::Call(c) => stack.extend(c.args.iter().map(|a| (a, d + 1))),
            X::Tuple(t) => stack.extend(t.elems.iter().map(|a| (a, d + 1))),
            _ => {}
        }
    }
    deepest
}
