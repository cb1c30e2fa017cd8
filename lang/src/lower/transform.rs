//! A transform as written (`translate(…)`, `taper(y: …)`, …), lowered to the graph's `TOp`:
//! its arguments by position or name, their types and the rules of each transform.

use super::*;

impl Lower<'_> {
    pub(super) fn transform(&mut self, t: &ast::TransformAst) -> Option<TOp> {
        let name = t.name.to_string();
        let positional = |cx: &mut Self, n: &[usize]| -> Option<Vec<Expr>> {
            if let Some(a) = t.args.iter().find(|a| a.label.is_some()) {
                let l = a.label.as_ref().expect("found by label");
                cx.errors
                    .error(l.span(), format!("`{name}` takes no labelled arguments"));
                return None;
            }
            if !n.contains(&t.args.len()) {
                let counts = n
                    .iter()
                    .map(|c| c.to_string())
                    .collect::<Vec<_>>()
                    .join(" or ");
                cx.errors.error(
                    t.span,
                    format!("`{name}` takes {counts} arguments, got {}", t.args.len()),
                );
                return None;
            }
            let v: Vec<Option<Expr>> = t
                .args
                .iter()
                .map(|a| cx.num(&a.value, &Scope::plain()))
                .collect();
            v.into_iter().collect()
        };
        match name.as_str() {
            "translate" => {
                let v = positional(self, &[3])?;
                Some(TOp::Translate([v[0].clone(), v[1].clone(), v[2].clone()]))
            }
            "scale" => {
                let v = positional(self, &[1, 3])?;
                Some(TOp::Scale(if v.len() == 1 {
                    [v[0].clone(), v[0].clone(), v[0].clone()]
                } else {
                    [v[0].clone(), v[1].clone(), v[2].clone()]
                }))
            }
            "rotate" => {
                if t.args.len() == 1 {
                    let a = &t.args[0];
                    let axis = a
                        .label
                        .as_ref()
                        .and_then(|l| Axis::from_name(&l.to_string()));
                    let Some(axis) = axis else {
                        self.errors.error(
                            t.span,
                            "`rotate` takes `x: degrees`, `y: degrees`, `z: degrees` or `ax, ay, az, degrees`",
                        );
                        return None;
                    };
                    let deg = self.num(&a.value, &Scope::plain())?;
                    Some(TOp::Rotate {
                        axis: axis.unit().map(Expr::Num),
                        degrees: deg,
                    })
                } else {
                    if let [ast::Arg {
                        label: None,
                        value: syn::Expr::Path(p),
                    }, deg] = t.args.as_slice()
                    {
                        if let Some(axis) = p
                            .path
                            .get_ident()
                            .filter(|i| Axis::from_name(&i.to_string()).is_some())
                        {
                            let deg = quote::ToTokens::to_token_stream(&deg.value);
                            self.errors.error(
                                t.span,
                                format!("a rotation about an axis is written `rotate({axis}: degrees)`: here `rotate({axis}: {deg})`"),
                            );
                            return None;
                        }
                    }
                    let v = positional(self, &[4])?;
                    Some(TOp::Rotate {
                        axis: [v[0].clone(), v[1].clone(), v[2].clone()],
                        degrees: v[3].clone(),
                    })
                }
            }
            n if crate::vocab::PROFILE_TRANSFORMS.contains(&n) => {
                let [arg] = t.args.as_slice() else {
                    self.errors.error(t.span, format!("`{name}` takes one argument, `axis: profile` (for example `{name}(y: 1 - 0.5 * y)`)"));
                    return None;
                };
                let Some((axis, label)) = arg
                    .label
                    .as_ref()
                    .and_then(|l| Axis::from_name(&l.to_string()).map(|a| (a, l)))
                else {
                    let span = arg.label.as_ref().map_or(arg.value.span(), |l| l.span());
                    self.errors.error(span, format!("`{name}` needs an axis: `{name}(x: …)`, `{name}(y: …)` or `{name}(z: …)`"));
                    return None;
                };
                let profile = self.num(&arg.value, &Scope::profile(&label.to_string()))?;
                // The derivative is filled in by the optimizer.
                TOp::from_parts(n, Some(axis), vec![profile, Expr::Num(0.0)])
            }
            "bend" => {
                let usage = "`bend` takes `axis, rate: …, centre: …, region: (lo, hi)` (centre is optional)";
                let axis = match t.args.first() {
                    Some(ast::Arg {
                        label: None,
                        value: syn::Expr::Path(p),
                    }) => p
                        .path
                        .get_ident()
                        .and_then(|i| Axis::from_name(&i.to_string())),
                    _ => None,
                };
                let Some(axis) = axis else {
                    self.errors.error(t.span, usage);
                    return None;
                };
                let (mut rate, mut centre, mut region) = (None, Some(Expr::Num(0.0)), None);
                let mut ok = true;
                for a in &t.args[1..] {
                    let Some(l) = &a.label else {
                        self.errors.error(a.value.span(), usage);
                        ok = false;
                        continue;
                    };
                    match l.to_string().as_str() {
                        "rate" => rate = self.num(&a.value, &Scope::plain()),
                        "centre" | "center" => centre = self.num(&a.value, &Scope::plain()),
                        "region" => match &a.value {
                            syn::Expr::Tuple(tu) if tu.elems.len() == 2 => {
                                let lo = self.num(&tu.elems[0], &Scope::plain());
                                let hi = self.num(&tu.elems[1], &Scope::plain());
                                region = lo.zip(hi).map(|(a, b)| [a, b]);
                                ok &= region.is_some();
                            }
                            other => {
                                self.errors
                                    .error(other.span(), "expected `region: (lo, hi)`");
                                ok = false;
                            }
                        },
                        other => {
                            self.errors.error(
                                l.span(),
                                format!("`bend` has no argument `{other}`; {usage}"),
                            );
                            ok = false;
                        }
                    }
                }
                if ok && (rate.is_none() || region.is_none()) {
                    self.errors
                        .error(t.span, format!("{usage}: `rate` and `region` are required"));
                    return None;
                }
                ok.then_some(())?;
                Some(TOp::Bend {
                    axis,
                    rate: rate?,
                    centre: centre?,
                    region: region?,
                })
            }
            other => {
                self.errors.error(
                    t.name.span(),
                    format!(
                        "unknown transform `{other}`; the transforms are {}",
                        crate::vocab::TRANSFORMS.join(", ")
                    ),
                );
                None
            }
        }
    }
}
