//! Symbolic derivatives of profile expressions with respect to the axis coordinate (taper and
//! twist need `f′` for normals and Jacobians; paper §4.3 precomputes them, so do we), and the
//! algebraic simplification (`Expr::simplified`) keeps them readable.

use crate::ir::{Expr, Func, Op};

fn num(v: f64) -> Expr {
    Expr::Num(v)
}

/// `d e / d coord`, simplified. Piecewise functions (abs, min, max, clamp, floor) get their
/// derivative almost everywhere; comparisons and `hash` are locally constant.
pub fn derivative(e: &Expr) -> Expr {
    raw(e).simplified()
}

fn raw(e: &Expr) -> Expr {
    use Expr::*;
    let d = |x: &Expr| raw(x);
    let b = |x: Expr| Box::new(x);
    match e {
        Num(_) | Bool(_) | Param(_) | Hash(_) | Not(_) => num(0.0),
        Coord => num(1.0),
        Neg(a) => Neg(b(d(a))),
        Bin(op, x, y) => match op {
            Op::Add => Expr::bin(Op::Add, d(x), d(y)),
            Op::Sub => Expr::bin(Op::Sub, d(x), d(y)),
            Op::Mul => Expr::bin(
                Op::Add,
                Expr::bin(Op::Mul, d(x), (**y).clone()),
                Expr::bin(Op::Mul, (**x).clone(), d(y)),
            ),
            Op::Div => Expr::bin(
                Op::Div,
                Expr::bin(
                    Op::Sub,
                    Expr::bin(Op::Mul, d(x), (**y).clone()),
                    Expr::bin(Op::Mul, (**x).clone(), d(y)),
                ),
                Expr::bin(Op::Mul, (**y).clone(), (**y).clone()),
            ),
            _ => num(0.0),
        },
        Call(f, args) => {
            let a = &args[0];
            let da = d(a);
            let call = Expr::call;
            match f {
                Func::Sin => Expr::bin(Op::Mul, call(Func::Cos, vec![a.clone()]), da),
                Func::Cos => Expr::bin(Op::Mul, Neg(b(call(Func::Sin, vec![a.clone()]))), da),
                Func::Tan => {
                    let c = call(Func::Cos, vec![a.clone()]);
                    Expr::bin(Op::Div, da, Expr::bin(Op::Mul, c.clone(), c))
                }
                Func::Sqrt => Expr::bin(
                    Op::Div,
                    da,
                    Expr::bin(Op::Mul, num(2.0), call(Func::Sqrt, vec![a.clone()])),
                ),
                Func::Exp => Expr::bin(Op::Mul, call(Func::Exp, vec![a.clone()]), da),
                Func::Ln => Expr::bin(Op::Div, da, a.clone()),
                Func::Abs => {
                    // sign(a) · a′
                    let sign = Expr::bin(
                        Op::Sub,
                        Expr::bin(Op::Gt, a.clone(), num(0.0)),
                        Expr::bin(Op::Lt, a.clone(), num(0.0)),
                    );
                    Expr::bin(Op::Mul, sign, da)
                }
                Func::Floor => num(0.0),
                Func::Pow => {
                    let p = &args[1];
                    if p.is_constant() {
                        // p · a^(p−1) · a′
                        let pm1 = Expr::bin(Op::Sub, p.clone(), num(1.0));
                        Expr::bin(
                            Op::Mul,
                            Expr::bin(Op::Mul, p.clone(), call(Func::Pow, vec![a.clone(), pm1])),
                            da,
                        )
                    } else {
                        // a^p · (p′ ln a + p a′ / a)
                        let inner = Expr::bin(
                            Op::Add,
                            Expr::bin(Op::Mul, d(p), call(Func::Ln, vec![a.clone()])),
                            Expr::bin(Op::Div, Expr::bin(Op::Mul, p.clone(), da), a.clone()),
                        );
                        Expr::bin(Op::Mul, e.clone(), inner)
                    }
                }
                Func::Min | Func::Max => {
                    let (x, y) = (&args[0], &args[1]);
                    // The runtime's min picks x where x < y (max: where x > y).
                    let pick_x = if *f == Func::Min {
                        Expr::bin(Op::Lt, x.clone(), y.clone())
                    } else {
                        Expr::bin(Op::Gt, x.clone(), y.clone())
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
fn select(c: Expr, a: Expr, b: Expr) -> Expr {
    Expr::bin(
        Op::Add,
        Expr::bin(Op::Mul, c.clone(), a),
        Expr::bin(Op::Mul, Expr::bin(Op::Sub, num(1.0), c), b),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{Env, ParamId};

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
    fn random_expr(rng: &mut Rng, depth: u32) -> Expr {
        if depth == 0 || rng.unit() < 0.2 {
            return match rng.next() % 4 {
                0 => Expr::Coord,
                1 => Expr::Param(ParamId::new((rng.next() % 2) as usize)),
                _ => Expr::Num((rng.unit() * 4.0 - 2.0 * 1.0).round() / 2.0 + 0.25),
            };
        }
        let a = random_expr(rng, depth - 1);
        let b = random_expr(rng, depth - 1);
        match rng.next() % 12 {
            0 => Expr::bin(Op::Add, a, b),
            1 => Expr::bin(Op::Sub, a, b),
            2 | 3 => Expr::bin(Op::Mul, a, b),
            4 => Expr::bin(
                Op::Div,
                a,
                Expr::bin(Op::Add, Expr::Num(3.0), Expr::call(Func::Sin, vec![b])),
            ),
            5 => Expr::call(Func::Sin, vec![a]),
            6 => Expr::call(Func::Cos, vec![a]),
            7 => Expr::call(Func::Exp, vec![Expr::call(Func::Sin, vec![a])]),
            8 => Expr::call(
                Func::Sqrt,
                vec![Expr::bin(
                    Op::Add,
                    Expr::Num(1.5),
                    Expr::bin(Op::Mul, a.clone(), a),
                )],
            ),
            9 => Expr::call(
                Func::Pow,
                vec![
                    Expr::bin(Op::Add, Expr::Num(2.0), Expr::call(Func::Cos, vec![a])),
                    Expr::Num(3.0),
                ],
            ),
            10 => Expr::call(
                Func::Ln,
                vec![Expr::bin(
                    Op::Add,
                    Expr::Num(2.5),
                    Expr::call(Func::Sin, vec![a]),
                )],
            ),
            _ => Expr::Neg(Box::new(a)),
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
                let at = |e: &Expr, x: f64| e.eval(&Env::new(&params, 0).with_coord(x));
                let (f1, f0, d) = (at(&e, x + h), at(&e, x - h), at(&de, x));
                let fd = (f1 - f0) / (2.0 * h);
                if !fd.is_finite() || !d.is_finite() || fd.abs() > 1e4 {
                    continue;
                }
                let tol = 1e-5 * (1.0 + fd.abs()) + 1e-5 * at(&e, x).abs();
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
        let abs = Expr::call(
            Func::Abs,
            vec![Expr::bin(Op::Sub, Expr::Coord, Expr::Num(0.3))],
        );
        let min = Expr::call(
            Func::Min,
            vec![Expr::Coord, Expr::bin(Op::Mul, Expr::Num(2.0), Expr::Coord)],
        );
        let clamp = Expr::call(
            Func::Clamp,
            vec![
                Expr::bin(Op::Mul, Expr::Num(3.0), Expr::Coord),
                Expr::Num(-1.0),
                Expr::Num(1.0),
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
            assert_eq!(
                derivative(e).eval(&Env::empty().with_coord(x)),
                want,
                "{e:?} at {x}"
            );
        }
    }

    #[test]
    fn derivatives_come_out_simplified() {
        // d/dy (1 − 0.5·y) = −0.5, one constant, not a tree of zeros and ones.
        let e = Expr::bin(
            Op::Sub,
            Expr::Num(1.0),
            Expr::bin(Op::Mul, Expr::Num(0.5), Expr::Coord),
        );
        assert_eq!(derivative(&e), Expr::Num(-0.5));
        // d/dy (taper · y) = taper.
        let e = Expr::bin(Op::Mul, Expr::Param(ParamId(0)), Expr::Coord);
        assert_eq!(derivative(&e), Expr::Param(ParamId(0)));
        // d/dy sin(2y) = cos(2y)·2.
        let e = Expr::call(
            Func::Sin,
            vec![Expr::bin(Op::Mul, Expr::Num(2.0), Expr::Coord)],
        );
        assert_eq!(
            derivative(&e),
            Expr::bin(
                Op::Mul,
                Expr::call(
                    Func::Cos,
                    vec![Expr::bin(Op::Mul, Expr::Num(2.0), Expr::Coord)]
                ),
                Expr::Num(2.0)
            )
        );
    }
}
