//! Expressions over a model's parameters, once: what the front end lowers a C-node's
//! assignment, an S-node's condition or a transform's argument to, what the optimizer folds
//! and differentiates, what the macro emits as Rust and what the runtime evaluates. Numbers are
//! f64; booleans are their own type in the language and 1.0 and 0.0 when evaluated, and a
//! condition holds when its value is not 0.

use crate::vocab::{hash_value, truth, BinOp, Func, MAX_HASH_ARGS};
use std::ops;

/// Index of a parameter in a model's parameter list.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ParamId(pub u16);

impl ParamId {
    /// The parameter at `index` (a model has at most [`crate::vocab::MAX_PARAMS`]).
    pub fn new(index: usize) -> ParamId {
        ParamId(index as u16)
    }

    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// An expression tree.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    Num(f64),
    Bool(bool),
    Param(ParamId),
    /// The axis coordinate of a nonlinear transform's profile (`y` in `taper(y: 1 - 0.5 * y)`).
    Coord,
    Neg(Box<Expr>),
    Not(Box<Expr>),
    Bin(BinOp, Box<Expr>, Box<Expr>),
    /// (Arguments as a boxed slice, not a `Vec`: an expression is 24 bytes, not 32.)
    Call(Func, Box<[Expr]>),
    /// A deterministic value in [0, 1) from the arguments and the instance being traversed:
    /// every ray that reaches the same instance sees the same value.
    Hash(Box<[Expr]>),
}

/// An expression's type in the language.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    Num,
    Bool,
}

/// What an expression reads while it is evaluated.
#[derive(Clone, Copy, Debug)]
pub struct Env<'a> {
    pub params: &'a [f64],
    /// Identity of the instance: a hash of the CSG child indices on the path from the root.
    pub instance: u64,
    /// The coordinate along a nonlinear transform's axis, which its profile reads (`Coord`).
    pub coord: f64,
}

impl<'a> Env<'a> {
    pub fn new(params: &'a [f64], instance: u64) -> Env<'a> {
        Env {
            params,
            instance,
            coord: 0.0,
        }
    }

    /// No parameters: for constant expressions.
    pub fn empty() -> Env<'static> {
        Env::new(&[], 0)
    }

    pub fn with_coord(self, coord: f64) -> Env<'a> {
        Env { coord, ..self }
    }
}

/// A set of parameters (bit `i` for `ParamId(i)`), plus one bit for the instance identity that
/// `hash` reads and one for the axis coordinate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct ParamSet(pub u64);

impl ParamSet {
    /// The most parameters a model may declare.
    pub const MAX_PARAMS: usize = crate::vocab::MAX_PARAMS;
    pub const INSTANCE: u32 = 63;
    pub const COORD: u32 = 62;

    pub fn insert(&mut self, p: ParamId) {
        self.0 |= 1 << p.0;
    }
    pub fn insert_instance(&mut self) {
        self.0 |= 1 << Self::INSTANCE;
    }
    pub fn insert_coord(&mut self) {
        self.0 |= 1 << Self::COORD;
    }
    pub fn reads_coord(&self) -> bool {
        self.0 & (1 << Self::COORD) != 0
    }
    /// Without the axis coordinate (what a profile's caller, not its node, provides).
    pub fn without_coord(self) -> ParamSet {
        ParamSet(self.0 & !(1 << Self::COORD))
    }
    pub fn contains(&self, p: ParamId) -> bool {
        self.0 & (1 << p.0) != 0
    }
    pub fn reads_instance(&self) -> bool {
        self.0 & (1 << Self::INSTANCE) != 0
    }
    pub fn union(self, o: ParamSet) -> ParamSet {
        ParamSet(self.0 | o.0)
    }
    pub fn minus(self, o: ParamSet) -> ParamSet {
        ParamSet(self.0 & !o.0)
    }
    pub fn is_empty(&self) -> bool {
        self.0 == 0
    }
    /// The parameters in the set, in index order (without the instance bit).
    pub fn params(self) -> impl Iterator<Item = ParamId> {
        (0..Self::MAX_PARAMS as u16)
            .filter(move |i| self.0 & (1 << i) != 0)
            .map(ParamId)
    }
}

impl Expr {
    pub fn param(p: ParamId) -> Expr {
        Expr::Param(p)
    }

    pub fn call(f: Func, args: Vec<Expr>) -> Expr {
        Expr::Call(f, args.into())
    }

    pub fn hash(args: Vec<Expr>) -> Expr {
        Expr::Hash(args.into())
    }

    pub fn bin(op: BinOp, a: Expr, b: Expr) -> Expr {
        Expr::Bin(op, Box::new(a), Box::new(b))
    }

    pub fn lt(self, o: impl Into<Expr>) -> Expr {
        Expr::bin(BinOp::Lt, self, o.into())
    }
    pub fn le(self, o: impl Into<Expr>) -> Expr {
        Expr::bin(BinOp::Le, self, o.into())
    }
    pub fn gt(self, o: impl Into<Expr>) -> Expr {
        Expr::bin(BinOp::Gt, self, o.into())
    }
    pub fn ge(self, o: impl Into<Expr>) -> Expr {
        Expr::bin(BinOp::Ge, self, o.into())
    }
    pub fn and(self, o: impl Into<Expr>) -> Expr {
        Expr::bin(BinOp::And, self, o.into())
    }
    pub fn or(self, o: impl Into<Expr>) -> Expr {
        Expr::bin(BinOp::Or, self, o.into())
    }

    /// The type in the language.
    pub fn ty(&self) -> Ty {
        match self {
            Expr::Bool(_) | Expr::Not(_) => Ty::Bool,
            Expr::Bin(op, ..) if op.is_comparison() || op.is_logic() => Ty::Bool,
            _ => Ty::Num,
        }
    }

    /// The value in `env`.
    pub fn eval(&self, env: &Env) -> f64 {
        match self {
            Expr::Num(c) => *c,
            Expr::Bool(b) => truth(*b),
            Expr::Param(p) => env.params[p.0 as usize],
            Expr::Coord => env.coord,
            Expr::Neg(a) => -a.eval(env),
            Expr::Not(a) => truth(a.eval(env) == 0.0),
            Expr::Bin(op, a, b) => {
                let x = a.eval(env);
                // && and || short-circuit, as in Rust.
                match op {
                    BinOp::And => return truth(x != 0.0 && b.eval(env) != 0.0),
                    BinOp::Or => return truth(x != 0.0 || b.eval(env) != 0.0),
                    _ => {}
                }
                op.apply(x, b.eval(env))
            }
            Expr::Call(f, args) => {
                let mut v = [0.0; 3];
                for (slot, a) in v.iter_mut().zip(args) {
                    *slot = a.eval(env);
                }
                f.apply(&v[..args.len().min(3)])
            }
            Expr::Hash(args) => {
                let mut v = [0.0; MAX_HASH_ARGS];
                let n = args.len().min(v.len());
                for (slot, a) in v.iter_mut().zip(args) {
                    *slot = a.eval(env);
                }
                hash_value(env.instance, &v[..n])
            }
        }
    }

    /// Whether the value depends on nothing (no parameter, coordinate or instance).
    pub fn is_constant(&self) -> bool {
        match self {
            Expr::Num(_) | Expr::Bool(_) => true,
            Expr::Param(_) | Expr::Coord | Expr::Hash(_) => false,
            Expr::Neg(a) | Expr::Not(a) => a.is_constant(),
            Expr::Bin(_, a, b) => a.is_constant() && b.is_constant(),
            Expr::Call(_, args) => args.iter().all(Expr::is_constant),
        }
    }

    /// The value of a constant expression (true is 1.0); `None` when it reads a parameter,
    /// `hash` or the axis coordinate (a profile is not a constant: `y - 0.5` is not "-0.5").
    pub fn eval_const(&self) -> Option<f64> {
        self.is_constant().then(|| self.eval(&Env::empty()))
    }

    /// The value when the expression is a literal (a number, or a boolean as 1.0 or 0.0).
    pub fn as_const(&self) -> Option<f64> {
        match self {
            Expr::Num(c) => Some(*c),
            Expr::Bool(b) => Some(truth(*b)),
            _ => None,
        }
    }

    /// Whether the value reads the instance identity (`hash`).
    pub fn reads_hash(&self) -> bool {
        self.read_set().reads_instance()
    }

    /// Adds every parameter this expression reads (and the instance, if it hashes, and the
    /// axis coordinate) to `set`.
    pub fn reads(&self, set: &mut ParamSet) {
        match self {
            Expr::Num(_) | Expr::Bool(_) => {}
            Expr::Coord => set.insert_coord(),
            Expr::Param(p) => set.insert(*p),
            Expr::Neg(a) | Expr::Not(a) => a.reads(set),
            Expr::Bin(_, a, b) => {
                a.reads(set);
                b.reads(set);
            }
            Expr::Call(_, args) => args.iter().for_each(|a| a.reads(set)),
            Expr::Hash(args) => {
                set.insert_instance();
                args.iter().for_each(|a| a.reads(set));
            }
        }
    }

    pub fn read_set(&self) -> ParamSet {
        let mut s = ParamSet::default();
        self.reads(&mut s);
        s
    }

    /// Renames every parameter read: `i` becomes `f(i)`.
    pub fn map_params(&mut self, f: impl Fn(ParamId) -> ParamId + Copy) {
        match self {
            Expr::Param(p) => *p = f(*p),
            Expr::Num(_) | Expr::Bool(_) | Expr::Coord => {}
            Expr::Neg(a) | Expr::Not(a) => a.map_params(f),
            Expr::Bin(_, a, b) => {
                a.map_params(f);
                b.map_params(f);
            }
            Expr::Call(_, args) | Expr::Hash(args) => args.iter_mut().for_each(|a| a.map_params(f)),
        }
    }

    /// Whether this expression is `a + b w` in the axis coordinate `w`, with `a` and `b`
    /// not reading it: sums, differences and negations of such, products with at most one
    /// factor reading `w`, quotients by what does not read it. (Anything else — `floor(w)`,
    /// `w * w`, `sin(w)` — is not, even where it happens to be.) One pass over the tree.
    pub fn is_linear_in_coord(&self) -> bool {
        self.coord_degree().is_some()
    }

    /// The degree in the axis coordinate, 0 or 1, when the expression is linear in it.
    fn coord_degree(&self) -> Option<u8> {
        match self {
            Expr::Num(_) | Expr::Bool(_) | Expr::Param(_) => Some(0),
            Expr::Coord => Some(1),
            Expr::Neg(a) => a.coord_degree(),
            Expr::Not(a) => (a.coord_degree()? == 0).then_some(0),
            Expr::Bin(op, a, b) => {
                let (da, db) = (a.coord_degree(), b.coord_degree());
                match op {
                    BinOp::Add | BinOp::Sub => Some(da?.max(db?)),
                    BinOp::Mul => {
                        let d = da? + db?;
                        (d <= 1).then_some(d)
                    }
                    BinOp::Div => (db? == 0).then_some(da?),
                    // Comparisons and logic: constant in `w` only when both sides are.
                    _ => (da? == 0 && db? == 0).then_some(0),
                }
            }
            Expr::Call(_, args) | Expr::Hash(args) => args
                .iter()
                .all(|a| a.coord_degree() == Some(0))
                .then_some(0),
        }
    }

    /// Constant folding: every subtree that reads nothing is replaced by its value (of its
    /// type: a constant condition stays a boolean), exactly as it would be evaluated.
    pub fn folded(&self) -> Expr {
        if self.is_constant() && !matches!(self, Expr::Num(_) | Expr::Bool(_)) {
            let v = self.eval(&Env::empty());
            return match self.ty() {
                Ty::Bool => Expr::Bool(v != 0.0),
                Ty::Num => Expr::Num(v),
            };
        }
        match self {
            Expr::Neg(a) => Expr::Neg(Box::new(a.folded())),
            Expr::Not(a) => Expr::Not(Box::new(a.folded())),
            Expr::Bin(op, a, b) => Expr::bin(*op, a.folded(), b.folded()),
            Expr::Call(f, args) => Expr::Call(*f, args.iter().map(Expr::folded).collect()),
            Expr::Hash(args) => Expr::Hash(args.iter().map(Expr::folded).collect()),
            e => e.clone(),
        }
    }

    /// Folding plus the identities x+0, x−0, 0−x, x·1, x·0, x/1, 0/x, −−x: what keeps
    /// derivatives readable, and what recognising an identity profile at given parameter
    /// values needs (`1 − 0·y` is 1). (x·0 → 0 is not IEEE-exact for infinite x; finite
    /// profiles are what this is for.)
    pub fn simplified(&self) -> Expr {
        let is = |e: &Expr, v: f64| matches!(e, Expr::Num(x) if *x == v);
        let out = match self {
            Expr::Neg(a) => match a.simplified() {
                Expr::Num(v) => Expr::Num(-v),
                Expr::Neg(inner) => *inner,
                s => Expr::Neg(Box::new(s)),
            },
            Expr::Not(a) => Expr::Not(Box::new(a.simplified())),
            Expr::Bin(op, a, b) => {
                let (a, b) = (a.simplified(), b.simplified());
                match op {
                    BinOp::Add if is(&a, 0.0) => b,
                    BinOp::Add if is(&b, 0.0) => a,
                    BinOp::Sub if is(&b, 0.0) => a,
                    BinOp::Sub if is(&a, 0.0) => Expr::Neg(Box::new(b)).simplified(),
                    BinOp::Mul if is(&a, 0.0) || is(&b, 0.0) => Expr::Num(0.0),
                    BinOp::Mul if is(&a, 1.0) => b,
                    BinOp::Mul if is(&b, 1.0) => a,
                    BinOp::Div if is(&b, 1.0) => a,
                    BinOp::Div if is(&a, 0.0) => Expr::Num(0.0),
                    _ => Expr::bin(*op, a, b),
                }
            }
            Expr::Call(f, args) => Expr::Call(*f, args.iter().map(Expr::simplified).collect()),
            Expr::Hash(args) => Expr::Hash(args.iter().map(Expr::simplified).collect()),
            other => other.clone(),
        };
        out.folded()
    }

    /// The expression with every parameter replaced by its value in `params` (the axis
    /// coordinate and `hash` stay).
    pub fn substituted(&self, params: &[f64]) -> Expr {
        match self {
            Expr::Param(p) => Expr::Num(params[p.index()]),
            Expr::Neg(a) => Expr::Neg(Box::new(a.substituted(params))),
            Expr::Not(a) => Expr::Not(Box::new(a.substituted(params))),
            Expr::Bin(op, a, b) => Expr::bin(*op, a.substituted(params), b.substituted(params)),
            Expr::Call(f, args) => {
                Expr::Call(*f, args.iter().map(|a| a.substituted(params)).collect())
            }
            Expr::Hash(args) => Expr::Hash(args.iter().map(|a| a.substituted(params)).collect()),
            e => e.clone(),
        }
    }

    /// Approximate bytes this expression occupies beyond its own node.
    pub fn heap_bytes(&self) -> usize {
        let node = std::mem::size_of::<Expr>();
        match self {
            Expr::Num(_) | Expr::Bool(_) | Expr::Param(_) | Expr::Coord => 0,
            Expr::Neg(a) | Expr::Not(a) => node + a.heap_bytes(),
            Expr::Bin(_, a, b) => 2 * node + a.heap_bytes() + b.heap_bytes(),
            Expr::Call(_, args) | Expr::Hash(args) => {
                args.len() * node + args.iter().map(Expr::heap_bytes).sum::<usize>()
            }
        }
    }
}

impl From<f64> for Expr {
    fn from(c: f64) -> Expr {
        Expr::Num(c)
    }
}

impl From<ParamId> for Expr {
    fn from(p: ParamId) -> Expr {
        Expr::Param(p)
    }
}

macro_rules! binop {
    ($tr:ident, $f:ident, $op:expr) => {
        impl<R: Into<Expr>> ops::$tr<R> for Expr {
            type Output = Expr;
            fn $f(self, r: R) -> Expr {
                Expr::bin($op, self, r.into())
            }
        }
        impl<R: Into<Expr>> ops::$tr<R> for ParamId {
            type Output = Expr;
            fn $f(self, r: R) -> Expr {
                Expr::bin($op, self.into(), r.into())
            }
        }
    };
}
binop!(Add, add, BinOp::Add);
binop!(Sub, sub, BinOp::Sub);
binop!(Mul, mul, BinOp::Mul);
binop!(Div, div, BinOp::Div);

impl ops::Neg for Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        Expr::Neg(Box::new(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vocab::child_instance;

    fn env(p: &[f64]) -> Env<'_> {
        Env::new(p, 7)
    }

    #[test]
    fn arithmetic_comparison_and_logic() {
        let d = ParamId(0);
        let e = (d - 1.0) * 2.0;
        assert_eq!(e.eval(&env(&[4.0])), 6.0);
        assert_eq!(Expr::from(d).gt(0.0).eval(&env(&[1.0])), 1.0);
        assert_eq!(Expr::from(d).gt(0.0).eval(&env(&[0.0])), 0.0);
        let both = Expr::from(d).gt(0.0).and(Expr::from(d).lt(3.0));
        assert_eq!(both.eval(&env(&[2.0])), 1.0);
        assert_eq!(both.eval(&env(&[5.0])), 0.0);
        assert_eq!(Expr::Not(Box::new(Expr::Bool(false))).eval(&env(&[])), 1.0);
        let c = Expr::call(Func::Clamp, vec![d.into(), 0.0.into(), 1.0.into()]);
        assert_eq!(c.eval(&env(&[2.0])), 1.0);
        // clamp with lo > hi must not panic.
        let bad = Expr::call(Func::Clamp, vec![d.into(), 2.0.into(), 1.0.into()]);
        assert!(bad.eval(&env(&[0.0])).is_finite());
    }

    #[test]
    fn linear_profiles_are_recognised_and_nothing_else() {
        let k = ParamId(0);
        let w = || Expr::Coord;
        let linear = [
            Expr::from(1.0) - k * w(),
            Expr::from(1.0) - k * w() / 3.0,
            -(w() * 2.0) + Expr::call(Func::Sin, vec![k.into()]),
            (w() - 0.5) * Expr::call(Func::Floor, vec![k.into()]),
            Expr::from(k),
        ];
        for e in &linear {
            assert!(e.is_linear_in_coord(), "{e:?} is linear in the coordinate");
            // a + b w through two points predicts a third.
            let at = |x: f64| e.eval(&Env::new(&[0.7], 0).with_coord(x));
            let (a, b) = (at(0.0), at(1.0) - at(0.0));
            assert!((at(2.5) - (a + 2.5 * b)).abs() < 1e-12, "{e:?}");
        }
        let curved = [
            w() * w(),
            Expr::call(Func::Floor, vec![w()]),
            Expr::from(1.0) / w(),
            Expr::call(Func::Sin, vec![w()]),
            Expr::hash(vec![w()]),
            w().gt(0.0) * w(),
            Expr::call(Func::Abs, vec![w()]),
        ];
        for e in &curved {
            assert!(
                !e.is_linear_in_coord(),
                "{e:?} is not linear in the coordinate"
            );
        }
    }

    #[test]
    fn reads_and_folding() {
        let a = ParamId(0);
        let b = ParamId(3);
        let e = (a + (Expr::from(2.0) * 3.0)) / b;
        let s = e.read_set();
        assert!(s.contains(a) && s.contains(b) && !s.contains(ParamId(1)));
        assert_eq!(
            e.folded(),
            Expr::bin(
                BinOp::Div,
                Expr::bin(BinOp::Add, a.into(), Expr::Num(6.0)),
                b.into()
            )
        );
        // A constant condition folds to a boolean, with the value it evaluates to.
        let cond = Expr::from(1.0).lt(2.0);
        assert_eq!(cond.folded(), Expr::Bool(true));
        assert_eq!(cond.eval_const(), Some(1.0));
        assert!(Expr::hash(vec![]).read_set().reads_instance());
        assert!(Expr::hash(vec![]).reads_hash());
        assert_eq!(Expr::Coord.eval_const(), None);
    }

    #[test]
    fn simplification_removes_identities() {
        let k = ParamId(1);
        // 1 − 0·y is 1 at k's value; −−k is k; 0 − k is −k.
        let profile = Expr::from(1.0) - Expr::from(0.0) * Expr::Coord;
        assert_eq!(profile.simplified(), Expr::Num(1.0));
        assert_eq!((-(-Expr::from(k))).simplified(), Expr::from(k));
        assert_eq!((Expr::from(0.0) - k).simplified(), -Expr::from(k));
        let at = (Expr::from(k) * Expr::Coord).substituted(&[0.0, 0.0]);
        assert_eq!(at.simplified(), Expr::Num(0.0));
    }

    #[test]
    fn hash_is_per_instance_and_in_unit_interval() {
        let h = Expr::hash(vec![Expr::Num(1.0)]);
        let p: [f64; 0] = [];
        let x = h.eval(&Env::new(&p, 1));
        let y = h.eval(&Env::new(&p, 1));
        let z = h.eval(&Env::new(&p, 2));
        assert_eq!(x, y);
        assert_ne!(x, z);
        let mut mean = 0.0;
        for i in 0..10_000u64 {
            let v = hash_value(child_instance(i, 3), &[]);
            assert!((0.0..1.0).contains(&v));
            mean += v / 10_000.0;
        }
        assert!((mean - 0.5).abs() < 0.02, "mean {mean}");
    }
}
