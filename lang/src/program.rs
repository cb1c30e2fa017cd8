//! An expression compiled once into a flat program, for evaluators that run it many times (the
//! interpreter evaluates a C-node's assignments and an S-node's conditions on every ray that
//! passes). The tree walk of [`Expr::eval`] follows a pointer and matches a variant per node; a
//! program is a short list of three-address steps over the slots of one array on the stack
//! (its constants, the parameters it reads, the axis coordinate and its steps' values), run in
//! one loop. It computes every operation exactly as [`Expr::eval`] does
//! (the same [`BinOp::apply`] and [`Func::apply`], in the same order), so its value is the same
//! to the bit; `&&` and `||` evaluate both sides, which changes nothing since no expression has
//! an effect.

use crate::expr::{Env, Expr, Ty};
use crate::vocab::{hash_value, truth, BinOp, Func};

/// The most values a program holds while it runs (its constants, the parameters it reads, the
/// axis coordinate and its steps' values): an array of this many on the stack. A larger
/// expression (rare: the built-in models' largest needs 17) is evaluated as a tree.
const SLOTS: usize = 32;

/// The most arguments of a `hash` in one step; a `hash` of more is evaluated as a tree.
const STEP_ARGS: usize = 3;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Code {
    Neg,
    Not,
    Bin(BinOp),
    Call(Func),
    /// `hash` of the step's first `n` arguments.
    Hash(u8),
}

/// One step: its value is `code` of the values in slots `args`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Step {
    code: Code,
    args: [u8; STEP_ARGS],
}

// What a step costs.
const _: () = assert!(std::mem::size_of::<Step>() == 5);

/// An expression of no step: read in place.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Leaf {
    Num(f64),
    Param(u16),
    Coord,
}

impl Leaf {
    #[inline(always)]
    fn value(self, env: &Env) -> f64 {
        match self {
            Leaf::Num(c) => c,
            Leaf::Param(p) => env.params[p as usize],
            Leaf::Coord => env.coord,
        }
    }
}

/// The leaf `e` is, if it is one.
fn leaf(e: &Expr) -> Option<Leaf> {
    match e {
        Expr::Num(c) => Some(Leaf::Num(*c)),
        Expr::Bool(b) => Some(Leaf::Num(truth(*b))),
        Expr::Param(p) => Some(Leaf::Param(p.0)),
        Expr::Coord => Some(Leaf::Coord),
        _ => None,
    }
}

/// [`Form::Bin2`] of `op` on `inner` (a binary operation of two leaves, or not this form) and
/// leaf `other`, `inner` on the left when `left`.
fn bin2(op: BinOp, inner: &Expr, other: Leaf, left: bool) -> Option<Form> {
    let Expr::Bin(i, a, b) = inner else {
        return None;
    };
    Some(Form::Bin2 {
        op,
        inner: (*i, leaf(a)?, leaf(b)?),
        other,
        left,
    })
}

/// What an evaluator evaluates: an expression as a tree, or compiled.
pub trait Evaluate {
    fn eval(&self, env: &Env) -> f64;
}

impl Evaluate for Expr {
    #[inline]
    fn eval(&self, env: &Env) -> f64 {
        Expr::eval(self, env)
    }
}

impl Evaluate for Program {
    #[inline]
    fn eval(&self, env: &Env) -> f64 {
        Program::eval(self, env)
    }
}

/// An expression as a flat program (see the module's text). Its slots hold, in order, its
/// constants, the parameters it reads, the axis coordinate (where it reads it) and one value
/// per step; the last step's is the value.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    form: Form,
}

#[derive(Clone, Debug, PartialEq)]
enum Form {
    Leaf(Leaf),
    /// A binary operation on two leaves (`depth - 1`, `i < n`): the commonest expression,
    /// without a program's setup.
    Bin(BinOp, Leaf, Leaf),
    /// A binary operation of one on two leaves and a leaf, the inner one on the left when
    /// `left` (`hi - lo >= 2`: a `repeat`'s conditions, met at every level it halves).
    Bin2 {
        op: BinOp,
        inner: (BinOp, Leaf, Leaf),
        other: Leaf,
        left: bool,
    },
    Steps {
        steps: Box<[Step]>,
        consts: Box<[f64]>,
        /// The parameters read, into the slots after the constants.
        params: Box<[u16]>,
        /// The slot of the axis coordinate, if it is read.
        coord: Option<u8>,
    },
    /// Too large to be a program.
    Tree(Box<Expr>),
}

impl Program {
    /// `e` compiled.
    pub fn new(e: &Expr) -> Program {
        let steps = || Out::new(e).map_or_else(|| Form::Tree(Box::new(e.clone())), Out::finish);
        let form = match (e, leaf(e)) {
            (_, Some(l)) => Form::Leaf(l),
            (Expr::Bin(op, a, b), None) => match (leaf(a), leaf(b)) {
                (Some(a), Some(b)) => Form::Bin(*op, a, b),
                (None, Some(other)) => bin2(*op, a, other, true).unwrap_or_else(steps),
                (Some(other), None) => bin2(*op, b, other, false).unwrap_or_else(steps),
                _ => steps(),
            },
            _ => steps(),
        };
        Program { form }
    }

    /// The value in `env`: [`Expr::eval`] of the expression it was compiled from.
    #[inline]
    pub fn eval(&self, env: &Env) -> f64 {
        match &self.form {
            Form::Leaf(Leaf::Num(c)) => *c,
            Form::Leaf(Leaf::Param(p)) => env.params[*p as usize],
            Form::Leaf(Leaf::Coord) => env.coord,
            Form::Bin(op, a, b) => op.apply(a.value(env), b.value(env)),
            Form::Bin2 {
                op,
                inner: (inner, a, b),
                other,
                left,
            } => {
                let x = inner.apply(a.value(env), b.value(env));
                let y = other.value(env);
                if *left {
                    op.apply(x, y)
                } else {
                    op.apply(y, x)
                }
            }
            Form::Steps {
                steps,
                consts,
                params,
                coord,
            } => {
                let mut r = [0.0f64; SLOTS];
                r[..consts.len()].copy_from_slice(consts);
                let base = consts.len();
                for (j, p) in params.iter().enumerate() {
                    r[(base + j) % SLOTS] = env.params[*p as usize];
                }
                if let Some(c) = coord {
                    r[*c as usize % SLOTS] = env.coord;
                }
                let first = SLOTS - steps.len();
                for (k, s) in steps.iter().enumerate() {
                    let a = |i: usize| r[s.args[i] as usize % SLOTS];
                    let v = match s.code {
                        Code::Neg => -a(0),
                        Code::Not => truth(a(0) == 0.0),
                        Code::Bin(op) => op.apply(a(0), a(1)),
                        Code::Call(f) => f.apply(&[a(0), a(1), a(2)]),
                        Code::Hash(n) => {
                            let v = [a(0), a(1), a(2)];
                            hash_value(env.instance, &v[..n as usize])
                        }
                    };
                    r[(first + k) % SLOTS] = v;
                }
                r[SLOTS - 1]
            }
            Form::Tree(e) => e.eval(env),
        }
    }

    /// Bytes the program occupies beyond its own struct.
    pub fn heap_bytes(&self) -> usize {
        match &self.form {
            Form::Leaf(_) | Form::Bin(..) | Form::Bin2 { .. } => 0,
            Form::Steps {
                steps,
                consts,
                params,
                ..
            } => steps.len() * std::mem::size_of::<Step>() + consts.len() * 8 + params.len() * 2,
            Form::Tree(e) => std::mem::size_of::<Expr>() + e.heap_bytes(),
        }
    }
}

/// Where a value is while a program is compiled: a slot of a kind, numbered within its kind
/// (the slots are laid out when the program is finished).
#[derive(Clone, Copy, Debug, PartialEq)]
enum At {
    Const(u8),
    Param(u8),
    Coord,
    Step(u8),
}

/// A program as it is compiled.
#[derive(Default)]
struct Out {
    steps: Vec<(Code, [At; STEP_ARGS])>,
    /// The constants, by their bits (so that 0 and -0 are two).
    consts: Vec<u64>,
    params: Vec<u16>,
    coord: bool,
}

impl Out {
    /// `e`'s steps, or `None` when it needs more than [`SLOTS`] slots or a `hash` of more
    /// than [`STEP_ARGS`] arguments.
    fn new(e: &Expr) -> Option<Out> {
        let mut out = Out::default();
        let last = out.compile(e)?;
        // The value is the last step's (a leaf is never compiled here, but a boolean `x`
        // from `true && x` may be one: a step copies it).
        if !matches!(last, At::Step(k) if k as usize + 1 == out.steps.len()) {
            out.step(Code::Call(Func::Max), [last, last, last])?;
        }
        let slots = out.consts.len() + out.params.len() + out.coord as usize + out.steps.len();
        (slots <= SLOTS).then_some(out)
    }

    fn finish(self) -> Form {
        let (nc, np) = (self.consts.len(), self.params.len());
        let coord = nc + np;
        let first = SLOTS - self.steps.len();
        let slot = |a: At| -> u8 {
            (match a {
                At::Const(k) => k as usize,
                At::Param(j) => nc + j as usize,
                At::Coord => coord,
                At::Step(k) => first + k as usize,
            }) as u8
        };
        Form::Steps {
            steps: self
                .steps
                .iter()
                .map(|(code, args)| Step {
                    code: *code,
                    args: args.map(slot),
                })
                .collect(),
            consts: self.consts.into_iter().map(f64::from_bits).collect(),
            params: self.params.into(),
            coord: self.coord.then_some(coord as u8),
        }
    }

    fn step(&mut self, code: Code, args: [At; STEP_ARGS]) -> Option<At> {
        if self.steps.len() >= SLOTS {
            return None;
        }
        self.steps.push((code, args));
        Some(At::Step((self.steps.len() - 1) as u8))
    }

    fn num(&mut self, c: f64) -> Option<At> {
        Some(At::Const(slot_in(&mut self.consts, c.to_bits())?))
    }

    fn param(&mut self, p: u16) -> Option<At> {
        Some(At::Param(slot_in(&mut self.params, p)?))
    }

    fn compile(&mut self, e: &Expr) -> Option<At> {
        let none = At::Coord;
        match e {
            Expr::Num(c) => self.num(*c),
            Expr::Bool(b) => self.num(truth(*b)),
            Expr::Param(p) => self.param(p.0),
            Expr::Coord => {
                self.coord = true;
                Some(At::Coord)
            }
            Expr::Neg(a) => {
                let a = self.compile(a)?;
                self.step(Code::Neg, [a, none, none])
            }
            Expr::Not(a) => {
                let a = self.compile(a)?;
                self.step(Code::Not, [a, none, none])
            }
            // `true && x` and `x && true` are `x` where `x` is a boolean (1 or 0): what
            // lowering writes for a `repeat`'s range check.
            Expr::Bin(BinOp::And, a, b) if is_true(a) && b.ty() == Ty::Bool => self.compile(b),
            Expr::Bin(BinOp::And, a, b) if is_true(b) && a.ty() == Ty::Bool => self.compile(a),
            Expr::Bin(op, a, b) => {
                let a = self.compile(a)?;
                let b = self.compile(b)?;
                self.step(Code::Bin(*op), [a, b, none])
            }
            Expr::Call(f, args) => {
                let v = self.args(args)?;
                self.step(Code::Call(*f), v)
            }
            Expr::Hash(args) if args.len() <= STEP_ARGS => {
                let v = self.args(args)?;
                self.step(Code::Hash(args.len() as u8), v)
            }
            Expr::Hash(_) => None,
        }
    }

    fn args(&mut self, args: &[Expr]) -> Option<[At; STEP_ARGS]> {
        let mut v = [At::Coord; STEP_ARGS];
        for (slot, a) in v.iter_mut().zip(args) {
            *slot = self.compile(a)?;
        }
        Some(v)
    }
}

/// Where `x` is in `list` (pushed if it is not there), if that is within [`SLOTS`].
fn slot_in<T: PartialEq>(list: &mut Vec<T>, x: T) -> Option<u8> {
    let k = match list.iter().position(|y| *y == x) {
        Some(k) => k,
        None => {
            list.push(x);
            list.len() - 1
        }
    };
    u8::try_from(k).ok().filter(|k| (*k as usize) < SLOTS)
}

fn is_true(e: &Expr) -> bool {
    matches!(e, Expr::Bool(true))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::ParamId;

    fn p(i: usize) -> Expr {
        Expr::param(ParamId::new(i))
    }

    /// Expressions of every variant, nested, and their programs' values against the tree's,
    /// to the bit, at values that include the edges (0, -0, NaN, infinities, negatives).
    #[test]
    fn a_program_is_its_expression_to_the_bit() {
        let n = |v: f64| Expr::Num(v);
        let exprs = vec![
            n(2.5),
            Expr::Bool(true),
            p(1),
            Expr::Coord,
            -p(0),
            Expr::Not(Box::new(p(0).lt(1.0))),
            p(0) + p(1) * n(3.0) - p(2) / p(1),
            p(1) + Expr::call(Func::Floor, vec![(p(2) - p(1)) / n(2.0)]),
            Expr::Bool(true)
                .and(Expr::call(Func::Abs, vec![p(0)]).le(9007199254740992.0))
                .and(Expr::Bool(true))
                .and(Expr::bin(
                    BinOp::Eq,
                    Expr::call(Func::Floor, vec![p(0)]),
                    p(0),
                ))
                .and(n(0.0).le(p(0)))
                .and((p(0) - n(0.0)).le(4096.0)),
            p(0).gt(1.0).or(p(1).ge(p(2))),
            (p(1) - p(0)).ge(2.0),
            n(1.0) - p(0) * p(1),
            p(2) / (p(0) - Expr::Coord),
            Expr::call(Func::Clamp, vec![p(0), p(1), p(2)]),
            Expr::call(Func::Pow, vec![p(1), Expr::Coord]),
            Expr::hash(vec![n(3.0)]),
            Expr::hash(vec![p(0), p(1) * n(2.0), n(1.0)]),
            // Five arguments: a tree.
            Expr::hash(vec![p(0), p(1), p(2), n(4.0), n(5.0)]),
            // Longer than a program may be: a tree.
            (0..20).fold(p(0), |e, k| e * n(k as f64) + p(1)),
        ];
        let values = [
            [0.0, 1.0, 2.0],
            [-0.0, -3.5, 1e300],
            [f64::NAN, 2.0, -1.0],
            [7.0, f64::INFINITY, f64::NEG_INFINITY],
            [4097.0, 0.5, 0.25],
        ];
        for e in &exprs {
            let prog = Program::new(e);
            for v in &values {
                for instance in [0u64, 0x9e37_79b9_7f4a_7c15] {
                    let env = Env::new(v, instance).with_coord(v[1] * 0.5);
                    let (a, b) = (prog.eval(&env), e.eval(&env));
                    assert_eq!(a.to_bits(), b.to_bits(), "{e:?} at {v:?}: {a} against {b}");
                }
            }
        }
        let steps = |e: &Expr| match Program::new(e).form {
            Form::Steps { steps, .. } => Some(steps.len()),
            _ => None,
        };
        assert_eq!(steps(&exprs[17]), None);
        assert_eq!(steps(&exprs[18]), None);
        assert!(matches!(Program::new(&exprs[18]).form, Form::Tree(_)));
        assert_eq!(steps(&exprs[7]), Some(4));
        assert!(matches!(Program::new(&(p(0) - n(1.0))).form, Form::Bin(..)));
        for e in [(p(1) - p(0)).ge(2.0), n(1.0) - p(0) * p(1)] {
            assert!(matches!(Program::new(&e).form, Form::Bin2 { .. }), "{e:?}");
        }
        // The range check without its `true &&`s.
        assert_eq!(steps(&exprs[8]), Some(10));
    }
}
