//! Symbolic derivatives of profile expressions with respect to the axis coordinate (taper and
//! twist need `f′` for normals and Jacobians; paper §4.3 precomputes them, so do we), and the
//! algebraic simplification that keeps them readable.

use crate::ir::{Func, Op, E};

fn num(v: f64) -> E {
    E::Num(v)
}

/// `d e / d coord`, simplified. Piecewise functions (abs, min, max, clamp, floor) get their
/// derivative almost everywhere; comparisons and `hash` are locally constant.
pub fn derivative(e: &E) -> E {
    simplify(&raw(e))
}

fn raw(e: &E) -> E {
    use E::*;
    let d = |x: &E| raw(x);
    let b = |x: E| Box::new(x);
    match e {
        Num(_) | Bool(_) | Param(_) | Hash(_) | Not(_) => num(0.0),
        Coord => num(1.0),
        Neg(a) => Neg(b(d(a))),
        Bin(op, x, y) => match op {
            Op::Add => E::bin(Op::Add, d(x), d(y)),
            Op::Sub => E::bin(Op::Sub, d(x), d(y)),
            Op::Mul => E::bin(
                Op::Add,
                E::bin(Op::Mul, d(x), (**y).clone()),
                E::bin(Op::Mul, (**x).clone(), d(y)),
            ),
            Op::Div => E::bin(
                Op::Div,
                E::bin(
                    Op::Sub,
                    E::bin(Op::Mul, d(x), (**y).clone()),
                    E::bin(Op::Mul, (**x).clone(), d(y)),
                ),
                E::bin(Op::Mul, (**y).clone(), (**y).clone()),
            ),
            _ => num(0.0),
        },
        Call(f, args) => {
            let a = &args[0];
            let da = d(a);
            let call = |f: Func, v: Vec<E>| Call(f, v);
            match f {
                Func::Sin => E::bin(Op::Mul, call(Func::Cos, vec![a.clone()]), da),
                Func::Cos => E::bin(Op::Mul, Neg(b(call(Func::Sin, vec![a.clone()]))), da),
                Func::Tan => {
                    let c = call(Func::Cos, vec![a.clone()]);
                    E::bin(Op::Div, da, E::bin(Op::Mul, c.clone(), c))
                }
                Func::Sqrt => E::bin(
                    Op::Div,
                    da,
                    E::bin(Op::Mul, num(2.0), call(Func::Sqrt, vec![a.clone()])),
                ),
                Func::Exp => E::bin(Op::Mul, call(Func::Exp, vec![a.clone()]), da),
                Func::Ln => E::bin(Op::Div, da, a.clone()),
                Func::Abs => {
                    // sign(a) · a′
                    let sign = E::bin(
                        Op::Sub,
                        E::bin(Op::Gt, a.clone(), num(0.0)),
                        E::bin(Op::Lt, a.clone(), num(0.0)),
                    );
                    E::bin(Op::Mul, sign, da)
                }
                Func::Floor => num(0.0),
                Func::Pow => {
                    let p = &args[1];
                    if p.is_constant() {
                        // p · a^(p−1) · a′
                        let pm1 = E::bin(Op::Sub, p.clone(), num(1.0));
                        E::bin(
                            Op::Mul,
                            E::bin(Op::Mul, p.clone(), call(Func::Pow, vec![a.clone(), pm1])),
                            da,
                        )
                    } else {
                        // a^p · (p′ ln a + p a′ / a)
                        let inner = E::bin(
                            Op::Add,
                            E::bin(Op::Mul, d(p), call(Func::Ln, vec![a.clone()])),
                            E::bin(Op::Div, E::bin(Op::Mul, p.clone(), da), a.clone()),
                        );
                        E::bin(Op::Mul, e.clone(), inner)
                    }
                }
                Func::Min | Func::Max => {
                    let (x, y) = (&args[0], &args[1]);
                    // The runtime's min picks x where x < y (max: where x > y).
                    let pick_x = if *f == Func::Min {
                        E::bin(Op::Lt, x.clone(), y.clone())
                    } else {
                        E::bin(Op::Gt, x.clone(), y.clone())
                    };
                    select(pick_x, d(x), d(y))
                }
                Func::Clamp => {
                    // clamp(x, lo, hi) = min(max(x, lo), hi), as the runtime computes it.
                    let m = call(Func::Max, vec![args[0].clone(), args[1].clone()]);
                    raw(&call(Func::Min, vec![m, args[2].clone()]))
                }
            }
        }
    }
}

/// `if c { a } else { b }` as arithmetic on 1.0/0.0: `c·a + (1 − c)·b`.
fn select(c: E, a: E, b: E) -> E {
    E::bin(
        Op::Add,
        E::bin(Op::Mul, c.clone(), a),
        E::bin(Op::Mul, E::bin(Op::Sub, num(1.0), c), b),
    )
}

fn is_num(e: &E, v: f64) -> bool {
    matches!(e, E::Num(x) if *x == v)
}

/// Constant folding plus the identities x+0, x−0, 0−x, x·1, x·0, x/1, −−x. (x·0 → 0 is not
/// IEEE-exact for infinite x; derivatives of finite profiles are what this is for.)
pub fn simplify(e: &E) -> E {
    use E::*;
    let out = match e {
        Neg(a) => match simplify(a) {
            Num(v) => Num(-v),
            Neg(inner) => *inner,
            s => Neg(Box::new(s)),
        },
        Not(a) => Not(Box::new(simplify(a))),
        Bin(op, a, b) => {
            let (a, b) = (simplify(a), simplify(b));
            match op {
                Op::Add if is_num(&a, 0.0) => b,
                Op::Add if is_num(&b, 0.0) => a,
                Op::Sub if is_num(&b, 0.0) => a,
                Op::Sub if is_num(&a, 0.0) => simplify(&Neg(Box::new(b))),
                Op::Mul if is_num(&a, 0.0) || is_num(&b, 0.0) => Num(0.0),
                Op::Mul if is_num(&a, 1.0) => b,
                Op::Mul if is_num(&b, 1.0) => a,
                Op::Div if is_num(&b, 1.0) => a,
                Op::Div if is_num(&a, 0.0) => Num(0.0),
                _ => E::bin(*op, a, b),
            }
        }
        Call(f, args) => Call(*f, args.iter().map(simplify).collect()),
        Hash(args) => Hash(args.iter().map(simplify).collect()),
        other => other.clone(),
    };
    fold(&out)
}

/// Replaces a constant expression by its value (exactly as the runtime would compute it).
pub fn fold(e: &E) -> E {
    if e.is_constant() && !matches!(e, E::Num(_) | E::Bool(_)) {
        if let Some(v) = e.eval_const() {
            return match e.ty() {
                crate::ir::Ty::Bool => E::Bool(v != 0.0),
                crate::ir::Ty::Num => E::Num(v),
            };
        }
    }
    match e {
        E::Neg(a) => E::Neg(Box::new(fold(a))),
        E::Not(a) => E::Not(Box::new(fold(a))),
        E::Bin(op, a, b) => E::bin(*op, fold(a), fold(b)),
        E::Call(f, args) => E::Call(*f, args.iter().map(fold).collect()),
        E::Hash(args) => E::Hash(args.iter().map(fold).collect()),
        other => other.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small generator, so failures reproduce.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }
        fn unit(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// A random smooth-ish expression of the coordinate and two parameters.
    fn random_expr(rng: &mut Rng, depth: u32) -> E {
        if depth == 0 || rng.unit() < 0.2 {
            return match rng.next() % 4 {
                0 => E::Coord,
                1 => E::Param((rng.next() % 2) as usize),
                _ => E::Num((rng.unit() * 4.0 - 2.0 * 1.0).round() / 2.0 + 0.25),
            };
        }
        let a = random_expr(rng, depth - 1);
        let b = random_expr(rng, depth - 1);
        match rng.next() % 12 {
            0 => E::bin(Op::Add, a, b),
            1 => E::bin(Op::Sub, a, b),
            2 | 3 => E::bin(Op::Mul, a, b),
            4 => E::bin(
                Op::Div,
                a,
                E::bin(Op::Add, E::Num(3.0), E::Call(Func::Sin, vec![b])),
            ),
            5 => E::Call(Func::Sin, vec![a]),
            6 => E::Call(Func::Cos, vec![a]),
            7 => E::Call(Func::Exp, vec![E::Call(Func::Sin, vec![a])]),
            8 => E::Call(
                Func::Sqrt,
                vec![E::bin(Op::Add, E::Num(1.5), E::bin(Op::Mul, a.clone(), a))],
            ),
            9 => E::Call(
                Func::Pow,
                vec![
                    E::bin(Op::Add, E::Num(2.0), E::Call(Func::Cos, vec![a])),
                    E::Num(3.0),
                ],
            ),
            10 => E::Call(
                Func::Ln,
                vec![E::bin(Op::Add, E::Num(2.5), E::Call(Func::Sin, vec![a]))],
            ),
            _ => E::Neg(Box::new(a)),
        }
    }

    #[test]
    fn derivatives_match_central_differences() {
        let mut rng = Rng(11);
        let mut checked = 0;
        for _ in 0..2000 {
            let e = random_expr(&mut rng, 4);
            let de = derivative(&e);
            for _ in 0..5 {
                let params = [rng.unit() * 2.0 - 1.0, rng.unit() * 2.0 - 1.0];
                let x = rng.unit() * 2.0 - 1.0;
                let h = 1e-5;
                let (Some(f1), Some(f0), Some(d)) = (
                    e.eval(&params, x + h),
                    e.eval(&params, x - h),
                    de.eval(&params, x),
                ) else {
                    continue;
                };
                let fd = (f1 - f0) / (2.0 * h);
                if !fd.is_finite() || !d.is_finite() || fd.abs() > 1e4 {
                    continue;
                }
                let tol = 1e-5 * (1.0 + fd.abs()) + 1e-5 * e.eval(&params, x).unwrap().abs();
                assert!(
                    (fd - d).abs() < tol.max(2e-5),
                    "d/dx {e:?} at {x}: symbolic {d} vs differences {fd}"
                );
                checked += 1;
            }
        }
        assert!(checked > 5000, "only {checked} points checked");
    }

    #[test]
    fn piecewise_functions_have_almost_everywhere_derivatives() {
        let abs = E::Call(Func::Abs, vec![E::bin(Op::Sub, E::Coord, E::Num(0.3))]);
        let min = E::Call(
            Func::Min,
            vec![E::Coord, E::bin(Op::Mul, E::Num(2.0), E::Coord)],
        );
        let clamp = E::Call(
            Func::Clamp,
            vec![
                E::bin(Op::Mul, E::Num(3.0), E::Coord),
                E::Num(-1.0),
                E::Num(1.0),
            ],
        );
        for (e, x, want) in [
            (&abs, 0.5, 1.0),
            (&abs, 0.0, -1.0),
            (&min, 0.5, 1.0),
            (&min, -0.5, 2.0),
            (&clamp, 0.1, 3.0),
            (&clamp, 0.9, 0.0),
            (&clamp, -0.9, 0.0),
        ] {
            assert_eq!(derivative(e).eval(&[], x), Some(want), "{e:?} at {x}");
        }
    }

    #[test]
    fn derivatives_come_out_simplified() {
        // d/dy (1 − 0.5·y) = −0.5, one constant, not a tree of zeros and ones.
        let e = E::bin(Op::Sub, E::Num(1.0), E::bin(Op::Mul, E::Num(0.5), E::Coord));
        assert_eq!(derivative(&e), E::Num(-0.5));
        // d/dy (taper · y) = taper.
        let e = E::bin(Op::Mul, E::Param(0), E::Coord);
        assert_eq!(derivative(&e), E::Param(0));
        // d/dy sin(2y) = cos(2y)·2.
        let e = E::Call(Func::Sin, vec![E::bin(Op::Mul, E::Num(2.0), E::Coord)]);
        assert_eq!(
            derivative(&e),
            E::bin(
                Op::Mul,
                E::Call(Func::Cos, vec![E::bin(Op::Mul, E::Num(2.0), E::Coord)]),
                E::Num(2.0)
            )
        );
    }
}
