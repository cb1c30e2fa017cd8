//! `repeat i in a..b { node }`: lowered to a balanced union over a halved range of local
//! parameters, with the range checked first. Both back ends see only S-, C- and union nodes
//! (and a `Fail` node for a bad range), so the interpreter and compiled code agree by
//! construction, and the bounds of the union are log₂ n deep.

use crate::ast::Repeat;
use crate::ir::*;
use crate::lower::{builtin_name, Lower, Scope};

/// The largest whole number a `repeat`'s range may reach, either way: 2^53, past which f64
/// no longer holds every whole number (so `i + 1` may be `i`, and halving a range may not
/// shrink it).
pub const MAX_INDEX: f64 = 9_007_199_254_740_992.0;

/// What is wrong with the constant range `a..b` of a `repeat`, if anything.
fn repeat_violation(a: f64, b: f64) -> Option<String> {
    let max = crate::vocab::MAX_REPEAT;
    let n = crate::number::short;
    if a.abs() > MAX_INDEX || b.abs() > MAX_INDEX {
        Some(format!(
            "the range {}..{} reaches past 2^53 ({MAX_INDEX}), where f64 stops counting by one",
            n(a),
            n(b)
        ))
    } else if a.floor() != a || b.floor() != b {
        Some(format!("the range {a}..{b} must run between whole numbers"))
    } else if b < a {
        Some(format!("the range {a}..{b} runs backwards"))
    } else if b - a > max as f64 {
        Some(format!(
            "the range {a}..{b} makes {} instances; a `repeat` makes at most {max}",
            b - a
        ))
    } else {
        None
    }
}

impl Lower<'_> {
    /// `repeat i in a..b { body }`, lowered to a balanced hierarchy of unions over a range
    /// (lo, hi) of local parameters, halved at each level: the union of body at i = a … b − 1,
    /// with bounds of log₂(b − a) depth, and every instance its own CSG child (so `hash`
    /// differs per i). The range is checked first: whole numbers, a ≤ b, b − a ≤ the cap; where
    /// it is not, the node is an error naming it. Returns the kind of the checking S-node.
    pub(crate) fn repeat(
        &mut self,
        r: Repeat,
        name: &str,
        counter: &mut usize,
    ) -> Option<NodeKind> {
        let Repeat {
            kw,
            var,
            start,
            end,
            range,
            body,
        } = r;
        let key = var.to_string();
        if self.params.contains_key(&key) && !self.locals.contains_key(&key) {
            self.errors.error(
                var.span(),
                format!("`{var}` is a parameter; name the repeat's index otherwise"),
            );
            return None;
        }
        if let Some(why) = builtin_name(&key) {
            self.errors
                .error(var.span(), format!("`{var}` cannot be an index: {why}"));
            return None;
        }
        let a = self.num(start, &Scope::plain());
        let b = self.num(end, &Scope::plain());
        let (a, b) = (a?, b?);
        let max = crate::vocab::MAX_REPEAT as f64;
        if let (Some(x), Some(y)) = (a.eval_const(), b.eval_const()) {
            if let Some(why) = repeat_violation(x, y) {
                self.errors.error(range, why);
                return None;
            }
        }
        let lo = self.local("repeat.lo", kw.span())?;
        let hi = self.local("repeat.hi", kw.span())?;
        let index = self.local(&key, var.span())?;
        // The body reads the index as a parameter, under the name written.
        let shadowed = self.params.insert(key.clone(), index);
        let body = self.inline(body, name, counter);
        match shadowed {
            Some(p) => self.params.insert(key.clone(), p),
            None => self.params.remove(&key),
        };
        let body = body?;
        let (lo, hi) = (ParamId::new(lo), ParamId::new(hi));
        let (plo, phi) = (Expr::Param(lo), Expr::Param(hi));
        let whole =
            |e: &Expr| Expr::bin(Op::Eq, Expr::call(Func::Floor, vec![e.clone()]), e.clone());
        let counts = |e: &Expr| {
            Expr::bin(
                Op::Le,
                Expr::call(Func::Abs, vec![e.clone()]),
                Expr::Num(MAX_INDEX),
            )
        };
        let valid = [
            counts(&a),
            counts(&b),
            whole(&a),
            whole(&b),
            Expr::bin(Op::Le, a.clone(), b.clone()),
            Expr::bin(
                Op::Le,
                Expr::bin(Op::Sub, b.clone(), a.clone()),
                Expr::Num(max),
            ),
        ]
        .into_iter()
        .reduce(|x, y| Expr::bin(Op::And, x, y))
        .expect("six conditions");
        let width = Expr::bin(Op::Sub, phi.clone(), plo.clone());
        // lo + ⌊(hi − lo) / 2⌋, not ⌊(lo + hi) / 2⌋: exact wherever the ends are (their sum
        // may not be, near 2^53).
        let mid = Expr::bin(
            Op::Add,
            plo.clone(),
            Expr::call(
                Func::Floor,
                vec![Expr::bin(Op::Div, width.clone(), Expr::Num(2.0))],
            ),
        );
        let span = kw.span();
        let split = self.placeholder(&format!("{name}.{counter}"), span, true);
        *counter += 1;
        let left = self.anonymous(
            name,
            counter,
            span,
            NodeKind::Calc {
                assign: vec![(hi, mid.clone())],
                child: NodeId::new(split),
            },
        );
        let right = self.anonymous(
            name,
            counter,
            span,
            NodeKind::Calc {
                assign: vec![(lo, mid)],
                child: NodeId::new(split),
            },
        );
        let halves = self.anonymous(
            name,
            counter,
            span,
            NodeKind::Csg {
                op: Csg::Union,
                children: vec![left, right],
            },
        );
        let leaf = self.anonymous(
            name,
            counter,
            span,
            NodeKind::Calc {
                assign: vec![(ParamId::new(index), plo)],
                child: body,
            },
        );
        let empty = self.anonymous(name, counter, span, EMPTY);
        self.nodes[split].role = Role::Repeat;
        self.nodes[split].kind = Some(NodeKind::Select {
            branches: vec![
                (Expr::bin(Op::Ge, width.clone(), Expr::Num(2.0)), halves),
                (Expr::bin(Op::Eq, width, Expr::Num(1.0)), leaf),
            ],
            otherwise: empty,
        });
        let entry = self.anonymous(
            name,
            counter,
            span,
            NodeKind::Calc {
                assign: vec![(lo, a), (hi, b)],
                child: NodeId::new(split),
            },
        );
        let written = |e: &syn::Expr| quote::ToTokens::to_token_stream(e).to_string();
        let fail = self.placeholder(name, span, true);
        self.nodes[fail].kind = Some(NodeKind::Fail {
            message: format!(
                "`repeat {var} in {}..{}` needs a range between whole numbers a ≤ b with b − a ≤ {} \
                 and both within 2^53 of 0",
                written(start),
                written(end),
                crate::vocab::MAX_REPEAT
            ),
        });
        Some(NodeKind::Select {
            branches: vec![(valid, entry)],
            otherwise: NodeId::new(fail),
        })
    }
}
