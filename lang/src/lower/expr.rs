//! Expressions, lowered: names to parameters, constants and a profile's axis coordinate,
//! literals, operators with their types, and the vocabulary's functions and `hash`.

use super::*;

impl Lower<'_> {
    /// An expression that must be a number.
    pub(crate) fn num(&mut self, e: &syn::Expr, scope: &Scope) -> Option<Expr> {
        let v = self.expr(e, scope)?;
        if v.ty() == Ty::Bool {
            self.errors
                .error(e.span(), "expected a number, found a boolean");
            return None;
        }
        Some(v)
    }

    /// An expression that must be a condition.
    pub(super) fn condition(&mut self, e: &syn::Expr) -> Option<Expr> {
        let v = self.expr(e, &Scope::plain())?;
        if v.ty() == Ty::Num {
            self.errors.error(
                e.span(),
                "expected a condition (a boolean), found a number; compare it, as in `depth > 0`",
            );
            return None;
        }
        Some(v)
    }

    pub(super) fn boolean(&mut self, e: &syn::Expr, scope: &Scope) -> Option<Expr> {
        let v = self.expr(e, scope)?;
        if v.ty() == Ty::Num {
            self.errors
                .error(e.span(), "expected a boolean, found a number");
            return None;
        }
        Some(v)
    }

    pub(super) fn expr(&mut self, e: &syn::Expr, scope: &Scope) -> Option<Expr> {
        if self.nesting == 0 && too_deep_expr(e, self.errors) {
            return None;
        }
        self.nesting += 1;
        let v = self.expr_inner(e, scope);
        self.nesting -= 1;
        v
    }

    fn expr_inner(&mut self, e: &syn::Expr, scope: &Scope) -> Option<Expr> {
        use syn::{BinOp as B, Expr as X, Lit, UnOp};
        match e {
            X::Paren(p) => self.expr(&p.expr, scope),
            X::Group(g) => self.expr(&g.expr, scope),
            X::Lit(l) => match &l.lit {
                Lit::Int(i) => match i.base10_parse::<f64>() {
                    Ok(v) => Some(Expr::Num(v)),
                    Err(err) => {
                        self.errors.error(i.span(), err);
                        None
                    }
                },
                Lit::Float(f) => match f.base10_parse::<f64>() {
                    Ok(v) => Some(Expr::Num(v)),
                    Err(err) => {
                        self.errors.error(f.span(), err);
                        None
                    }
                },
                Lit::Bool(b) => Some(Expr::Bool(b.value)),
                other => {
                    self.errors.error(other.span(), "expected a number");
                    None
                }
            },
            X::Path(p) => {
                let Some(id) = p.path.get_ident() else {
                    self.errors.error(p.span(), "expected a parameter name");
                    return None;
                };
                let name = id.to_string();
                if scope.coord.as_deref() == Some(name.as_str()) {
                    return Some(Expr::Coord);
                }
                if let Some(&i) = self.params.get(&name) {
                    if scope.constant {
                        self.errors.error(
                            id.span(),
                            "a constant is needed here; parameters cannot be read",
                        );
                        return None;
                    }
                    return Some(Expr::Param(ParamId::new(i)));
                }
                if let Some((_, v)) = crate::vocab::CONSTANTS.iter().find(|c| c.0 == name) {
                    return Some(Expr::Num(*v));
                }
                if scope.constant {
                    self.errors.error(
                        id.span(),
                        format!("unknown name `{id}`: a constant is needed here"),
                    );
                    return None;
                }
                if ["x", "y", "z"].contains(&name.as_str()) && scope.coord.is_none() {
                    self.errors.error(
                        id.span(),
                        format!("unknown parameter `{id}`; an axis coordinate can only be read in a taper or twist profile"),
                    );
                    return None;
                }
                self.unknown_param(id);
                None
            }
            X::Unary(u) => match u.op {
                UnOp::Neg(_) => Some(Expr::Neg(Box::new(self.num(&u.expr, scope)?))),
                UnOp::Not(_) => Some(Expr::Not(Box::new(self.boolean(&u.expr, scope)?))),
                _ => {
                    self.errors.error(u.span(), "unsupported operator");
                    None
                }
            },
            X::Binary(b) => {
                let (op, operands) = match b.op {
                    B::Add(_) => (Op::Add, Ty::Num),
                    B::Sub(_) => (Op::Sub, Ty::Num),
                    B::Mul(_) => (Op::Mul, Ty::Num),
                    B::Div(_) => (Op::Div, Ty::Num),
                    B::Lt(_) => (Op::Lt, Ty::Num),
                    B::Le(_) => (Op::Le, Ty::Num),
                    B::Gt(_) => (Op::Gt, Ty::Num),
                    B::Ge(_) => (Op::Ge, Ty::Num),
                    B::Eq(_) => (Op::Eq, Ty::Num),
                    B::Ne(_) => (Op::Ne, Ty::Num),
                    B::And(_) => (Op::And, Ty::Bool),
                    B::Or(_) => (Op::Or, Ty::Bool),
                    _ => {
                        self.errors.error(
                            b.op.span(),
                            "unsupported operator; use + - * / < <= > >= == != && || !",
                        );
                        return None;
                    }
                };
                let (l, r) = if operands == Ty::Num {
                    (self.num(&b.left, scope), self.num(&b.right, scope))
                } else {
                    (self.boolean(&b.left, scope), self.boolean(&b.right, scope))
                };
                Some(Expr::bin(op, l?, r?))
            }
            X::Call(c) => {
                let name = match &*c.func {
                    X::Path(p) => p.path.get_ident().map(|i| (i.to_string(), i.span())),
                    _ => None,
                };
                let Some((name, span)) = name else {
                    self.errors.error(c.func.span(), "expected a function name");
                    return None;
                };
                let args: Vec<Option<Expr>> = c.args.iter().map(|a| self.num(a, scope)).collect();
                if name == "hash" {
                    if args.is_empty() {
                        self.errors.error(
                            span,
                            "`hash` needs an argument to say which of an instance's values it \
                             is: `hash(0)`, `hash(1)`, … are independent values in [0, 1), the \
                             same for every ray that reaches the same instance",
                        );
                        return None;
                    }
                    if args.len() > crate::vocab::MAX_HASH_ARGS {
                        let max = crate::vocab::MAX_HASH_ARGS;
                        self.errors
                            .error(span, format!("`hash` takes at most {max} arguments"));
                        return None;
                    }
                    return Some(Expr::hash(args.into_iter().collect::<Option<Vec<_>>>()?));
                }
                if let Some((_, factor)) = crate::vocab::CONVERSIONS.iter().find(|c| c.0 == name) {
                    let [a] = args.as_slice() else {
                        self.errors.error(
                            span,
                            format!("`{name}` takes 1 argument, got {}", args.len()),
                        );
                        return None;
                    };
                    return Some(Expr::bin(Op::Mul, a.clone()?, Expr::Num(*factor)));
                }
                let Some(f) = Func::from_name(&name) else {
                    let known = Func::ALL.map(|f| f.name()).join(", ");
                    let conv = crate::vocab::CONVERSIONS.map(|c| c.0).join(", ");
                    self.errors.error(
                        span,
                        format!(
                            "unknown function `{name}`; the functions are {known}, {conv}, hash"
                        ),
                    );
                    return None;
                };
                if args.len() != f.arity() {
                    self.errors.error(
                        span,
                        format!(
                            "`{name}` takes {} argument{}, got {}",
                            f.arity(),
                            if f.arity() == 1 { "" } else { "s" },
                            args.len()
                        ),
                    );
                    return None;
                }
                Some(Expr::call(f, args.into_iter().collect::<Option<Vec<_>>>()?))
            }
            other => {
                self.errors.error(
                    other.span(),
                    "unsupported expression: use numbers, parameters, operators and functions",
                );
                None
            }
        }
    }
}
