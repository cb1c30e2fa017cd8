//! Emit A: the optimized graph as runtime data (`fn graph() -> Graph`), which the interpreter
//! runs. Nodes are emitted in index order, so the output is stable.

use crate::ir::*;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

pub fn f64_lit(v: f64) -> TokenStream {
    if v.is_finite() {
        let l = Literal::f64_suffixed(v);
        quote!(#l)
    } else if v.is_nan() {
        quote!(f64::NAN)
    } else if v > 0.0 {
        quote!(f64::INFINITY)
    } else {
        quote!(f64::NEG_INFINITY)
    }
}

fn ident(s: &str) -> Ident {
    Ident::new(s, Span::call_site())
}

/// The runtime `Expr` for `e` (with `Expr`, `BinOp`, `Func` and `ParamId` in scope).
pub fn expr(e: &E) -> TokenStream {
    match e {
        E::Num(v) => {
            let v = f64_lit(*v);
            quote!(Expr::Const(#v))
        }
        E::Bool(b) => {
            let v = f64_lit(if *b { 1.0 } else { 0.0 });
            quote!(Expr::Const(#v))
        }
        E::Param(i) => {
            let i = *i as u16;
            quote!(Expr::Param(ParamId(#i)))
        }
        E::Coord => quote!(Expr::Coord),
        E::Neg(a) => {
            let a = expr(a);
            quote!(Expr::Neg(Box::new(#a)))
        }
        E::Not(a) => {
            let a = expr(a);
            quote!(Expr::Not(Box::new(#a)))
        }
        E::Bin(op, a, b) => {
            let (a, b) = (expr(a), expr(b));
            let op = ident(op.runtime_name());
            quote!(Expr::Binary(BinOp::#op, Box::new(#a), Box::new(#b)))
        }
        E::Call(f, args) => {
            let f = ident(f.runtime_name());
            let args = args.iter().map(expr);
            quote!(Expr::Call(Func::#f, Vec::from([#(#args),*])))
        }
        E::Hash(args) => {
            let args = args.iter().map(expr);
            quote!(Expr::Hash(Vec::from([#(#args),*])))
        }
    }
}

fn node_id(i: usize) -> TokenStream {
    let i = i as u32;
    quote!(NodeId(#i))
}

fn op(o: &TOp) -> TokenStream {
    let three = |v: &[E; 3]| {
        let [a, b, c] = [expr(&v[0]), expr(&v[1]), expr(&v[2])];
        quote!([#a, #b, #c])
    };
    match o {
        TOp::Translate(v) => {
            let v = three(v);
            quote!(TransformOp::Translate(#v))
        }
        TOp::Scale(v) => {
            let v = three(v);
            quote!(TransformOp::Scale(#v))
        }
        TOp::Rotate { axis, degrees } => {
            let (a, d) = (three(axis), expr(degrees));
            quote!(TransformOp::Rotate { axis: #a, degrees: #d })
        }
        TOp::Taper {
            axis,
            profile,
            derivative,
        } => {
            let (ax, p, d) = (ident(axis.runtime_name()), expr(profile), expr(derivative));
            quote!(TransformOp::Taper { axis: Axis::#ax, profile: #p, derivative: #d })
        }
        TOp::Twist {
            axis,
            angle,
            derivative,
        } => {
            let (ax, p, d) = (ident(axis.runtime_name()), expr(angle), expr(derivative));
            quote!(TransformOp::Twist { axis: Axis::#ax, angle: #p, derivative: #d })
        }
        TOp::Bend {
            axis,
            rate,
            centre,
            region,
        } => {
            let ax = ident(axis.runtime_name());
            let (r, c, lo, hi) = (expr(rate), expr(centre), expr(&region[0]), expr(&region[1]));
            quote!(TransformOp::Bend { axis: Axis::#ax, rate: #r, centre: #c, region: [#lo, #hi] })
        }
    }
}

pub fn finish(f: &Finish) -> TokenStream {
    let l = |v: f64| Literal::f32_suffixed(v as f32);
    let (a, d, s, sh, r) = (
        l(f.ambient),
        l(f.diffuse),
        l(f.specular),
        l(f.shininess),
        l(f.reflection),
    );
    quote!(Finish { ambient: #a, diffuse: #d, specular: #s, shininess: #sh, reflection: #r })
}

fn kind(k: &Kind) -> TokenStream {
    match k {
        Kind::Prim { shape, args, .. } => {
            let s = ident(shape.runtime_name());
            let args = args.iter().map(expr);
            quote!(NodeKind::Primitive { shape: ShapeKind::#s, args: Vec::from([#(#args),*]) })
        }
        Kind::Csg { op, children } => {
            let op = ident(match op {
                Csg::Union => "Union",
                Csg::Intersection => "Intersection",
                Csg::Difference => "Difference",
            });
            let c = children.iter().map(|&c| node_id(c));
            quote!(NodeKind::Csg { op: CsgOp::#op, children: Vec::from([#(#c),*]) })
        }
        Kind::Transform { ops, child, .. } => {
            let ops = ops.iter().map(op);
            let c = node_id(*child);
            quote!(NodeKind::Transform { ops: Vec::from([#(#ops),*]), child: #c })
        }
        Kind::Calc { assign, child } => {
            let a = assign.iter().map(|(p, e)| {
                let p = *p as u16;
                let e = expr(e);
                quote!((ParamId(#p), #e))
            });
            let c = node_id(*child);
            quote!(NodeKind::Calc { assign: Vec::from([#(#a),*]), child: #c })
        }
        Kind::Select {
            branches,
            otherwise,
        } => {
            let b = branches.iter().map(|(e, c)| {
                let (e, c) = (expr(e), node_id(*c));
                quote!((#e, #c))
            });
            let o = node_id(*otherwise);
            quote!(NodeKind::Select { branches: Vec::from([#(#b),*]), otherwise: #o })
        }
        Kind::Material {
            color,
            finish: f,
            child,
        } => {
            let [r, g, b] = [expr(&color[0]), expr(&color[1]), expr(&color[2])];
            let f = finish(f);
            let c = node_id(*child);
            quote!(NodeKind::Material { spec: MaterialSpec { color: [#r, #g, #b], finish: #f }, child: #c })
        }
    }
}

/// The body of `fn graph() -> Graph` for `m`, reaching the runtime through `rt`.
pub fn graph(m: &Model, rt: &TokenStream) -> TokenStream {
    let name = snake_case(&m.name.to_string());
    let params = m.params.iter().map(|p| {
        let n = p.name.to_string();
        let d = f64_lit(p.default);
        quote!(Param { name: String::from(#n), default: #d })
    });
    let nodes = m.nodes.iter().map(|n| {
        let name = &n.name;
        let k = kind(&n.kind);
        quote!(Node { name: String::from(#name), kind: #k })
    });
    let root = node_id(m.root);
    let _ = format_ident!("unused");
    quote! {
        #[allow(unused_imports)]
        use #rt::expr::{BinOp, Expr, Func, ParamId};
        #[allow(unused_imports)]
        use #rt::graph::{CsgOp, Graph, MaterialSpec, Node, NodeId, NodeKind, Param};
        #[allow(unused_imports)]
        use #rt::material::Finish;
        #[allow(unused_imports)]
        use #rt::primitive::ShapeKind;
        #[allow(unused_imports)]
        use #rt::transform::{Axis, TransformOp};
        Graph {
            name: String::from(#name),
            params: Vec::from([#(#params),*]),
            nodes: Vec::from([#(#nodes),*]),
            root: #root,
        }
    }
}
