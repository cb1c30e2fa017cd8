//! The syntax tree of a `pl_system!` model, as written, with the spans of everything a user
//! can get wrong. Expressions stay `syn::Expr` until lowering types them.

use proc_macro2::Span;
use proc_macro2::TokenStream;
use syn::{Attribute, Ident, Visibility};

/// What a model file (or `pl_system! { … }`) holds: one or more systems, each optionally
/// followed by its `scene { … }` block. A system may use the others as nodes.
pub struct File {
    pub systems: Vec<System>,
}

pub struct System {
    /// Doc comments and other outer attributes of the system, passed on to the emitted types.
    pub attrs: Vec<Attribute>,
    pub vis: Visibility,
    pub name: Ident,
    /// `#[runtime = path]`: where the emitted code finds nlcsg-runtime (default `::nlcsg::runtime`).
    pub runtime: Option<TokenStream>,
    pub items: Vec<Item>,
    /// The `scene { … }` block after the system, if any.
    pub scene: Option<SceneBlock>,
}

/// `scene { camera: (0, 1, 5), fov: 40, light: point((4, 7, 5), (1, 1, 1)), … }`: what
/// surrounds the model in a picture, and render defaults. Values are constant expressions.
pub struct SceneBlock {
    pub kw: Ident,
    pub entries: Vec<(Ident, syn::Expr)>,
}

#[allow(clippy::large_enum_variant)] // a syntax tree, built once per compile
pub enum Item {
    /// `param depth = 6;` or `param depth = 6 in 0..12;` (the values it may take, both ends
    /// included).
    Param {
        name: Ident,
        default: syn::Expr,
        range: Option<(syn::Expr, syn::Expr)>,
    },
    Root {
        name: Ident,
    },
    Node {
        name: Ident,
        body: NodeExpr,
    },
}

/// A node as written: a reference to a named node, or an inline node.
#[allow(clippy::large_enum_variant)] // a syntax tree, built once per compile
#[derive(Clone)]
pub enum NodeExpr {
    Ref(Ident),
    /// `sphere(1.0)`, `box(..)`, … — any call is parsed as a primitive and checked later.
    Primitive {
        name: Ident,
        args: Vec<syn::Expr>,
    },
    /// `union { a, b }`, `intersection { … }`, `difference { … }`.
    Csg {
        op: Ident,
        children: Vec<NodeExpr>,
    },
    Transform {
        kw: Ident,
        ops: Vec<TransformAst>,
        child: Box<NodeExpr>,
    },
    Calc {
        kw: Ident,
        assign: Vec<(Ident, syn::Expr)>,
        child: Box<NodeExpr>,
    },
    /// `if c { a } else if d { b } else { c }`.
    If {
        kw: Span,
        branches: Vec<(syn::Expr, NodeExpr)>,
        otherwise: Box<NodeExpr>,
    },
    /// `detail { full } else { coarse }`: `full`, except where level of detail (`--lod PX`)
    /// finds the instance smaller on screen than PX pixels; there `coarse`, which must lie
    /// within `full`'s box.
    Detail {
        kw: Span,
        full: Box<NodeExpr>,
        coarse: Box<NodeExpr>,
    },
    /// `material { color: (r, g, b), diffuse: 0.7, … } -> child`.
    Material {
        kw: Ident,
        fields: Vec<(Ident, syn::Expr)>,
        child: Box<NodeExpr>,
    },
    /// `Palm(height: 3, lean: 0.1)`: another system used as a node, its parameters set by the
    /// arguments (by name; the rest keep their defaults). A name with a capital letter.
    Use {
        name: Ident,
        args: Vec<Arg>,
    },
    /// Where a material, transform or C-node written without `-> child` would have its
    /// child: such a named node is a wrapper, applied to a child as `name -> child`.
    Hole(Span),
    /// `wrapper -> child`: a named wrapper (see [`NodeExpr::Hole`]) around `child`.
    Apply {
        name: Ident,
        child: Box<NodeExpr>,
    },
    /// `repeat i in a..b { node }`: the union of `node` for i = a, a + 1, …, b − 1.
    Repeat {
        kw: Ident,
        var: Ident,
        start: syn::Expr,
        end: syn::Expr,
        /// The whole range, for errors about it.
        range: Span,
        body: Box<NodeExpr>,
    },
}

/// One transform of a T-node's list: `name(arg, label: arg, …)`.
#[derive(Clone)]
pub struct TransformAst {
    pub name: Ident,
    pub args: Vec<Arg>,
    pub span: Span,
}

/// A transform argument, optionally labelled (`y: 1.0 - y`, `rate: 1.2`).
#[derive(Clone)]
pub struct Arg {
    pub label: Option<Ident>,
    pub value: syn::Expr,
}

impl NodeExpr {
    /// Whether this node, followed down its single children, ends where a child is missing:
    /// a wrapper.
    pub fn is_wrapper(&self) -> bool {
        match self {
            NodeExpr::Hole(_) => true,
            NodeExpr::Transform { child, .. }
            | NodeExpr::Calc { child, .. }
            | NodeExpr::Material { child, .. } => child.is_wrapper(),
            _ => false,
        }
    }

    /// This wrapper with `child` where its child is missing.
    pub fn fill(&self, child: &NodeExpr) -> NodeExpr {
        let mut out = self.clone();
        let mut at = &mut out;
        loop {
            match at {
                NodeExpr::Transform { child: c, .. }
                | NodeExpr::Calc { child: c, .. }
                | NodeExpr::Material { child: c, .. } => at = c,
                NodeExpr::Hole(_) => {
                    *at = child.clone();
                    return out;
                }
                _ => return out,
            }
        }
    }

    /// Where to point an error about this node.
    pub fn span(&self) -> Span {
        match self {
            NodeExpr::Ref(i) => i.span(),
            NodeExpr::Primitive { name, .. } | NodeExpr::Use { name, .. } => name.span(),
            NodeExpr::Csg { op, .. } => op.span(),
            NodeExpr::Transform { kw, .. } | NodeExpr::Calc { kw, .. } => kw.span(),
            NodeExpr::Material { kw, .. } | NodeExpr::Repeat { kw, .. } => kw.span(),
            NodeExpr::If { kw, .. } | NodeExpr::Detail { kw, .. } | NodeExpr::Hole(kw) => *kw,
            NodeExpr::Apply { name, .. } => name.span(),
        }
    }
}

/// A `repeat i in start..end { body }` as written (the fields of its `NodeExpr`).
pub struct Repeat<'e> {
    pub kw: &'e Ident,
    pub var: &'e Ident,
    pub start: &'e syn::Expr,
    pub end: &'e syn::Expr,
    /// The whole range, for errors about it.
    pub range: Span,
    pub body: &'e NodeExpr,
}
