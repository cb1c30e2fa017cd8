//! The compiler's graph IR: the model after name resolution and typing, mirroring the runtime's
//! `Graph` (which this crate does not depend on) with the spans errors need.

use proc_macro2::Span;
use syn::Ident;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    Add,
    Sub,
    Mul,
    Div,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    And,
    Or,
}

impl Op {
    pub fn is_comparison(self) -> bool {
        matches!(self, Op::Lt | Op::Le | Op::Gt | Op::Ge | Op::Eq | Op::Ne)
    }
    pub fn is_logic(self) -> bool {
        matches!(self, Op::And | Op::Or)
    }
    /// The runtime's name of the operator (`BinOp::…`).
    pub fn runtime_name(self) -> &'static str {
        match self {
            Op::Add => "Add",
            Op::Sub => "Sub",
            Op::Mul => "Mul",
            Op::Div => "Div",
            Op::Lt => "Lt",
            Op::Le => "Le",
            Op::Gt => "Gt",
            Op::Ge => "Ge",
            Op::Eq => "Eq",
            Op::Ne => "Ne",
            Op::And => "And",
            Op::Or => "Or",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Func {
    Sin,
    Cos,
    Tan,
    Sqrt,
    Pow,
    Exp,
    Ln,
    Abs,
    Min,
    Max,
    Floor,
    Clamp,
}

impl Func {
    pub const ALL: [Func; 12] = [
        Func::Sin,
        Func::Cos,
        Func::Tan,
        Func::Sqrt,
        Func::Pow,
        Func::Exp,
        Func::Ln,
        Func::Abs,
        Func::Min,
        Func::Max,
        Func::Floor,
        Func::Clamp,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Sqrt => "sqrt",
            Func::Pow => "pow",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Abs => "abs",
            Func::Min => "min",
            Func::Max => "max",
            Func::Floor => "floor",
            Func::Clamp => "clamp",
        }
    }

    /// The runtime's variant name (`Func::…`).
    pub fn runtime_name(self) -> &'static str {
        match self {
            Func::Sin => "Sin",
            Func::Cos => "Cos",
            Func::Tan => "Tan",
            Func::Sqrt => "Sqrt",
            Func::Pow => "Pow",
            Func::Exp => "Exp",
            Func::Ln => "Ln",
            Func::Abs => "Abs",
            Func::Min => "Min",
            Func::Max => "Max",
            Func::Floor => "Floor",
            Func::Clamp => "Clamp",
        }
    }

    pub fn arity(self) -> usize {
        match self {
            Func::Pow | Func::Min | Func::Max => 2,
            Func::Clamp => 3,
            _ => 1,
        }
    }

    pub fn from_name(s: &str) -> Option<Func> {
        Func::ALL.into_iter().find(|f| f.name() == s)
    }

    /// The same arithmetic as the runtime's `Func::apply`.
    pub fn apply(self, a: &[f64]) -> f64 {
        match self {
            Func::Sin => a[0].sin(),
            Func::Cos => a[0].cos(),
            Func::Tan => a[0].tan(),
            Func::Sqrt => a[0].sqrt(),
            Func::Pow => a[0].powf(a[1]),
            Func::Exp => a[0].exp(),
            Func::Ln => a[0].ln(),
            Func::Abs => a[0].abs(),
            Func::Min => a[0].min(a[1]),
            Func::Max => a[0].max(a[1]),
            Func::Floor => a[0].floor(),
            Func::Clamp => a[0].max(a[1]).min(a[2]),
        }
    }
}

/// An expression. Booleans are their own type in the language; in the runtime (and inside
/// derivatives) they are 1.0 and 0.0.
#[derive(Clone, Debug, PartialEq)]
pub enum E {
    Num(f64),
    Bool(bool),
    Param(usize),
    /// The axis coordinate of a nonlinear profile.
    Coord,
    Neg(Box<E>),
    Not(Box<E>),
    Bin(Op, Box<E>, Box<E>),
    Call(Func, Vec<E>),
    Hash(Vec<E>),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    Num,
    Bool,
}

impl E {
    pub fn bin(op: Op, a: E, b: E) -> E {
        E::Bin(op, Box::new(a), Box::new(b))
    }

    pub fn ty(&self) -> Ty {
        match self {
            E::Bool(_) | E::Not(_) => Ty::Bool,
            E::Bin(op, ..) if op.is_comparison() || op.is_logic() => Ty::Bool,
            _ => Ty::Num,
        }
    }

    /// Whether the value depends on nothing (no parameter, coordinate or instance).
    pub fn is_constant(&self) -> bool {
        match self {
            E::Num(_) | E::Bool(_) => true,
            E::Param(_) | E::Coord | E::Hash(_) => false,
            E::Neg(a) | E::Not(a) => a.is_constant(),
            E::Bin(_, a, b) => a.is_constant() && b.is_constant(),
            E::Call(_, args) => args.iter().all(E::is_constant),
        }
    }

    /// The value of a constant expression, with the runtime's semantics (true is 1.0).
    pub fn eval_const(&self) -> Option<f64> {
        self.eval(&[], 0.0)
    }

    /// The value at parameter values `params` and coordinate `coord` (`None` where `hash` is
    /// read or a parameter is missing).
    pub fn eval(&self, params: &[f64], coord: f64) -> Option<f64> {
        let truth = |b: bool| if b { 1.0 } else { 0.0 };
        Some(match self {
            E::Num(v) => *v,
            E::Bool(b) => truth(*b),
            E::Param(i) => *params.get(*i)?,
            E::Coord => coord,
            E::Neg(a) => -a.eval(params, coord)?,
            E::Not(a) => truth(a.eval(params, coord)? == 0.0),
            E::Bin(op, a, b) => {
                let x = a.eval(params, coord)?;
                match op {
                    Op::And => return Some(truth(x != 0.0 && b.eval(params, coord)? != 0.0)),
                    Op::Or => return Some(truth(x != 0.0 || b.eval(params, coord)? != 0.0)),
                    _ => {}
                }
                let y = b.eval(params, coord)?;
                match op {
                    Op::Add => x + y,
                    Op::Sub => x - y,
                    Op::Mul => x * y,
                    Op::Div => x / y,
                    Op::Lt => truth(x < y),
                    Op::Le => truth(x <= y),
                    Op::Gt => truth(x > y),
                    Op::Ge => truth(x >= y),
                    Op::Eq => truth(x == y),
                    Op::Ne => truth(x != y),
                    Op::And | Op::Or => unreachable!("handled above"),
                }
            }
            E::Call(f, args) => {
                let mut v = [0.0; 3];
                for (slot, a) in v.iter_mut().zip(args) {
                    *slot = a.eval(params, coord)?;
                }
                f.apply(&v[..args.len()])
            }
            E::Hash(_) => return None,
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    Sphere,
    Box,
    Cylinder,
    Cone,
    Torus,
}

impl Shape {
    pub const ALL: [Shape; 5] = [
        Shape::Sphere,
        Shape::Box,
        Shape::Cylinder,
        Shape::Cone,
        Shape::Torus,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Shape::Sphere => "sphere",
            Shape::Box => "box",
            Shape::Cylinder => "cylinder",
            Shape::Cone => "cone",
            Shape::Torus => "torus",
        }
    }

    /// The runtime's `ShapeKind` variant.
    pub fn runtime_name(self) -> &'static str {
        match self {
            Shape::Sphere => "Sphere",
            Shape::Box => "Box",
            Shape::Cylinder => "Cylinder",
            Shape::Cone => "Cone",
            Shape::Torus => "Torus",
        }
    }

    /// Argument names, as the runtime's `ShapeKind::arg_names`.
    pub fn arg_names(self) -> &'static [&'static str] {
        match self {
            Shape::Sphere => &["radius"],
            Shape::Box => &["x0", "y0", "z0", "x1", "y1", "z1"],
            Shape::Cylinder => &["y0", "y1", "radius"],
            Shape::Cone => &["y0", "r0", "y1", "r1"],
            Shape::Torus => &["major", "minor"],
        }
    }

    pub fn from_name(s: &str) -> Option<Shape> {
        Shape::ALL.into_iter().find(|k| k.name() == s)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Csg {
    Union,
    Intersection,
    Difference,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub fn from_name(s: &str) -> Option<Axis> {
        match s {
            "x" => Some(Axis::X),
            "y" => Some(Axis::Y),
            "z" => Some(Axis::Z),
            _ => None,
        }
    }
    pub fn runtime_name(self) -> &'static str {
        match self {
            Axis::X => "X",
            Axis::Y => "Y",
            Axis::Z => "Z",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum TOp {
    Translate([E; 3]),
    Scale([E; 3]),
    /// Degrees about an axis.
    Rotate {
        axis: [E; 3],
        degrees: E,
    },
    Taper {
        axis: Axis,
        profile: E,
        derivative: E,
    },
    Twist {
        axis: Axis,
        angle: E,
        derivative: E,
    },
    Bend {
        axis: Axis,
        rate: E,
        centre: E,
        region: [E; 2],
    },
}

impl TOp {
    pub fn is_affine(&self) -> bool {
        matches!(self, TOp::Translate(_) | TOp::Scale(_) | TOp::Rotate { .. })
    }

    pub fn exprs_mut(&mut self) -> Vec<&mut E> {
        match self {
            TOp::Translate(v) | TOp::Scale(v) => v.iter_mut().collect(),
            TOp::Rotate { axis, degrees } => {
                axis.iter_mut().chain(std::iter::once(degrees)).collect()
            }
            TOp::Taper {
                profile,
                derivative,
                ..
            } => vec![profile, derivative],
            TOp::Twist {
                angle, derivative, ..
            } => vec![angle, derivative],
            TOp::Bend {
                rate,
                centre,
                region,
                ..
            } => {
                let [a, b] = region;
                vec![rate, centre, a, b]
            }
        }
    }

    pub fn exprs(&self) -> Vec<&E> {
        match self {
            TOp::Translate(v) | TOp::Scale(v) => v.iter().collect(),
            TOp::Rotate { axis, degrees } => axis.iter().chain(std::iter::once(degrees)).collect(),
            TOp::Taper {
                profile,
                derivative,
                ..
            } => vec![profile, derivative],
            TOp::Twist {
                angle, derivative, ..
            } => vec![angle, derivative],
            TOp::Bend {
                rate,
                centre,
                region,
                ..
            } => vec![rate, centre, &region[0], &region[1]],
        }
    }

    /// Constant and affine: fused into a matrix once, when the model is built.
    pub fn is_constant_affine(&self) -> bool {
        self.is_affine() && self.exprs().iter().all(|e| e.is_constant())
    }
}

/// A material node's finish: constants, as in the runtime.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Finish {
    pub ambient: f64,
    pub diffuse: f64,
    pub specular: f64,
    pub shininess: f64,
    pub reflection: f64,
}

impl Default for Finish {
    /// The runtime's `Finish::default()`.
    fn default() -> Finish {
        Finish {
            ambient: 0.12,
            diffuse: 0.75,
            specular: 0.35,
            shininess: 40.0,
            reflection: 0.0,
        }
    }
}

#[derive(Clone, Debug)]
pub enum Kind {
    Prim {
        shape: Shape,
        args: Vec<E>,
        spans: Vec<Span>,
    },
    Csg {
        op: Csg,
        children: Vec<usize>,
    },
    Transform {
        ops: Vec<TOp>,
        spans: Vec<Span>,
        child: usize,
    },
    Calc {
        assign: Vec<(usize, E)>,
        child: usize,
    },
    Select {
        branches: Vec<(E, usize)>,
        otherwise: usize,
    },
    Material {
        color: [E; 3],
        finish: Finish,
        child: usize,
    },
}

impl Kind {
    pub fn children(&self) -> Vec<usize> {
        match self {
            Kind::Prim { .. } => vec![],
            Kind::Csg { children, .. } => children.clone(),
            Kind::Transform { child, .. }
            | Kind::Calc { child, .. }
            | Kind::Material { child, .. } => {
                vec![*child]
            }
            Kind::Select {
                branches,
                otherwise,
            } => branches
                .iter()
                .map(|b| b.1)
                .chain(std::iter::once(*otherwise))
                .collect(),
        }
    }

    pub fn children_mut(&mut self) -> Vec<&mut usize> {
        match self {
            Kind::Prim { .. } => vec![],
            Kind::Csg { children, .. } => children.iter_mut().collect(),
            Kind::Transform { child, .. }
            | Kind::Calc { child, .. }
            | Kind::Material { child, .. } => {
                vec![child]
            }
            Kind::Select {
                branches,
                otherwise,
            } => branches
                .iter_mut()
                .map(|b| &mut b.1)
                .chain(std::iter::once(otherwise))
                .collect(),
        }
    }

    pub fn exprs_mut(&mut self) -> Vec<&mut E> {
        match self {
            Kind::Prim { args, .. } => args.iter_mut().collect(),
            Kind::Csg { .. } => vec![],
            Kind::Transform { ops, .. } => ops.iter_mut().flat_map(|o| o.exprs_mut()).collect(),
            Kind::Calc { assign, .. } => assign.iter_mut().map(|a| &mut a.1).collect(),
            Kind::Select { branches, .. } => branches.iter_mut().map(|b| &mut b.0).collect(),
            Kind::Material { color, .. } => color.iter_mut().collect(),
        }
    }
}

#[derive(Clone, Debug)]
pub struct Node {
    pub name: String,
    /// Where the node is written (its name, or the inline expression).
    pub span: Span,
    /// Written inline inside another node, not named by the user.
    pub anonymous: bool,
    pub kind: Kind,
}

#[derive(Clone, Debug)]
pub struct Param {
    pub name: Ident,
    pub default: f64,
}

/// A lowered model.
#[derive(Clone, Debug)]
pub struct Model {
    pub name: Ident,
    pub params: Vec<Param>,
    pub nodes: Vec<Node>,
    pub root: usize,
}

/// `SierpinskiTet` → `sierpinski_tet`: the model's name in the CLI and in its graph.
pub fn snake_case(s: &str) -> String {
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if c.is_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.extend(c.to_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}
