//! Unit tests of the stages on token streams.

use crate::errors::Errors;
use crate::ir::*;
use crate::{ast, check, lower, optimize};
use proc_macro2::TokenStream;
use quote::quote;

fn lowered(ts: TokenStream) -> Result<Graph, String> {
    let sys: ast::System = syn::parse2(ts).map_err(|e| e.to_string())?;
    let mut errors = Errors::default();
    let m = lower::lower(&sys, &lower::Systems::new(), &mut errors);
    if let Some(p) = &m {
        check::check(&p.model, &p.spans, &mut errors);
    }
    match errors.into_result() {
        Ok(()) => Ok(m.expect("lowered").model),
        Err(e) => Err(e
            .into_iter()
            .map(|e| e.to_string())
            .collect::<Vec<_>>()
            .join("\n")),
    }
}

/// The small model of the expansion snapshot, a model file the macro's tests read too.
fn tiny() -> TokenStream {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../dsl-macro/snapshots/tiny.nlcsg"
    );
    std::fs::read_to_string(path)
        .expect("the tiny model exists")
        .parse()
        .expect("the tiny model lexes")
}

#[test]
fn lowering_names_inline_nodes_after_their_parent_and_resolves_references() {
    let m = lowered(tiny()).unwrap();
    let names: Vec<&str> = m.nodes.iter().map(|n| n.name.as_str()).collect();
    assert_eq!(
        names,
        ["tree", "spare", "tree.0", "tree.1", "tree.2", "tree.3", "tree.4", "tree.5"]
    );
    assert_eq!(m.root, NodeId(0));
    assert_eq!(m.params[1].default, 30.0);
    match &m.nodes[0].kind {
        NodeKind::Select {
            branches,
            otherwise,
        } => {
            assert_eq!(
                branches[0].0,
                Expr::bin(Op::Gt, Expr::Param(ParamId(0)), Expr::Num(0.0))
            );
            assert!(matches!(m.node(branches[0].1).kind, NodeKind::Calc { .. }));
            assert!(matches!(m.node(*otherwise).kind, NodeKind::Material { .. }));
        }
        _ => panic!("the root is the S-node"),
    }
    // The T-node's child is the named node `tree` again: the graph is cyclic.
    let t = m
        .nodes
        .iter()
        .find(|n| matches!(n.kind, NodeKind::Transform { .. }))
        .unwrap();
    assert!(matches!(
        t.kind,
        NodeKind::Transform {
            child: NodeId(0),
            ..
        }
    ));
}

#[test]
fn aliases_resolve_and_circular_aliases_are_errors() {
    let m = lowered(quote! { system A { root a; node a = b; node b = sphere(1); } }).unwrap();
    assert!(matches!(m.node(m.root).kind, NodeKind::Primitive { .. }));
    let e = lowered(quote! { system A { root a; node a = b; node b = a; } }).unwrap_err();
    assert!(e.contains("circle"), "{e}");
}

#[test]
fn checks_report_each_mistake_once() {
    let e = lowered(quote! {
        system S {
            param d = 1;
            root top;
            node top = union { sphere(q + 1), sphere(d > 0), missing, cube(2) };
        }
    })
    .unwrap_err();
    let lines: Vec<&str> = e.lines().collect();
    assert_eq!(lines.len(), 4, "{e}");
    assert!(lines[0].contains("unknown parameter `q`"));
    assert!(lines[1].contains("expected a number, found a boolean"));
    assert!(lines[2].contains("unknown node `missing`"));
    assert!(lines[3].contains("unknown primitive `cube`"));
    let e = lowered(
        quote! { system S { root a; node a = union { sphere(1), transform [scale(0.5)] -> a }; } },
    )
    .unwrap_err();
    assert!(
        e.contains("a -> a.1 -> a") && e.contains("never terminates"),
        "{e}"
    );
    let e = lowered(quote! { system S { root a; node a = box(0, 0, 0, 1, -1, 1); } }).unwrap_err();
    assert!(e.contains("y0 < y1"), "{e}");
    let e =
        lowered(quote! { system S { root a; node a = transform [scale(1, 0, 1)] -> sphere(1); } })
            .unwrap_err();
    assert!(e.contains("singular"), "{e}");
    let e = lowered(quote! { system S { root a; node a = sphere(sqrt(-1)); } }).unwrap_err();
    assert!(e.contains("NaN"), "{e}");
    // Cycles through an S-node are fine.
    assert!(lowered(tiny()).is_ok());
}

#[test]
fn optimization_folds_removes_dead_nodes_and_differentiates() {
    let m = lowered(tiny()).unwrap();
    let o = optimize::optimize(&m);
    assert_eq!(o.warnings.len(), 1);
    assert!(o.warnings[0].1.contains("`spare`"));
    assert!(o.model.nodes.iter().all(|n| n.name != "spare"));
    // scale(0.5 + 0.25) became scale(0.75), the colour 0.6 * 1 became 0.6.
    let t = o
        .model
        .nodes
        .iter()
        .find(|n| matches!(n.kind, NodeKind::Transform { .. }))
        .unwrap();
    match &t.kind {
        NodeKind::Transform { ops, child, .. } => {
            assert_eq!(
                ops[2],
                TOp::Scale([Expr::Num(0.75), Expr::Num(0.75), Expr::Num(0.75)])
            );
            assert_eq!(o.model.node(*child).name, "tree");
        }
        _ => unreachable!(),
    }
    let mat = o
        .model
        .nodes
        .iter()
        .find(|n| matches!(n.kind, NodeKind::Material { .. }))
        .unwrap();
    assert!(
        matches!(&mat.kind, NodeKind::Material { spec, .. } if spec.color[1] == Expr::Num(0.6))
    );
    // Children were renumbered consistently.
    for n in &o.model.nodes {
        for c in n.kind.children() {
            assert!(c.index() < o.model.nodes.len());
        }
    }
    let p = lowered(quote! { system P { param k = 1; root a; node a = transform [twist(z: k * z * z)] -> sphere(1); } })
        .unwrap();
    let o = optimize::optimize(&p);
    match &o.model.nodes[0].kind {
        NodeKind::Transform { ops, .. } => match &ops[0] {
            TOp::Twist { derivative, .. } => {
                // d/dz (k z z) = k z + k z
                assert_eq!(derivative.eval(&Env::new(&[3.0], 0).with_coord(2.0)), 12.0);
            }
            _ => panic!(),
        },
        _ => panic!(),
    }
}

#[test]
fn profiles_of_the_axis_coordinate_are_not_judged_at_zero() {
    // Refused before as "constantly -0.5", "constantly 0" and "inf": the coordinate was read as 0.
    for profile in [
        quote!(taper(y: y - 0.5)),
        quote!(taper(y: sqrt(y))),
        quote!(taper(y: 1 / y)),
        quote!(twist(y: ln(y))),
    ] {
        let m = lowered(quote! {
            system S { root a; node a = transform [#profile] -> box(-0.5, 1, -0.5, 0.5, 2, 0.5); }
        });
        assert!(m.is_ok(), "{profile}: {}", m.err().unwrap_or_default());
    }
    // A profile that is constant really is judged here.
    let e = lowered(
        quote! { system S { root a; node a = transform [taper(y: 0.5 - 1)] -> sphere(1); } },
    )
    .unwrap_err();
    assert!(e.contains("constantly -0.5"), "{e}");
}

#[test]
fn the_ir_encoding_gives_every_built_in_model_back_exactly() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/files");
    let mut models = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "nlcsg") {
            continue;
        }
        let source = std::fs::read_to_string(&path).unwrap();
        // With the files it uses, read beside it.
        let name = path.display().to_string();
        let mut load = |_: &str, used: &str| {
            let p = std::path::Path::new(dir).join(used);
            let text = std::fs::read_to_string(&p).map_err(|e| e.to_string())?;
            Ok((p.display().to_string(), p.display().to_string(), text))
        };
        let whole = crate::imports::gather(&name, &name, &source, &mut load).unwrap();
        for front in crate::front::compile_source_all(&whole.text).unwrap() {
            for m in [&front.optimized, &front.unoptimized] {
                let text = crate::encode::encode(m);
                let back = crate::encode::decode(&text).unwrap();
                assert_eq!(format!("{back:?}"), format!("{m:?}"), "{}", path.display());
            }
            models += 1;
        }
    }
    assert!(models >= 9, "{models} models");
    // Strings with spaces, colons and any characters; NaN, -0 and infinities exactly.
    let m = Graph {
        name: "a b:c ü".into(),
        params: vec![Param {
            name: "x".into(),
            default: -0.0,
            local: true,
            range: Some([f64::NEG_INFINITY, 1.5]),
        }],
        nodes: vec![
            Node {
                name: "n 1".into(),
                anonymous: false,
                role: Role::Repeat,
                kind: NodeKind::Fail {
                    message: "`repeat i in 0..n` needs: 3 4".into(),
                },
            },
            Node {
                name: "n2".into(),
                anonymous: true,
                role: Role::Detail,
                kind: NodeKind::Primitive {
                    shape: Shape::Sphere,
                    args: vec![Expr::bin(
                        Op::Div,
                        Expr::Num(f64::NAN),
                        Expr::call(
                            Func::Clamp,
                            vec![Expr::Num(f64::INFINITY), Expr::Coord, Expr::hash(vec![])],
                        ),
                    )],
                },
            },
            Node {
                name: "every transform".into(),
                anonymous: false,
                role: Role::Plain,
                kind: NodeKind::Transform {
                    ops: every_transform(),
                    child: NodeId(1),
                },
            },
        ],
        root: NodeId(2),
    };
    let back = crate::encode::decode(&crate::encode::encode(&m)).unwrap();
    assert_eq!(format!("{back:?}"), format!("{m:?}"));
    assert!(crate::encode::decode("3:abc 1 ").is_err());
    assert!(crate::encode::decode("").is_err());
}

/// One of each transform, a fused matrix among them, every expression a different number.
fn every_transform() -> Vec<TOp> {
    let n = |v: f64| Expr::Num(v);
    vec![
        TOp::Translate([n(1.0), n(2.0), n(3.0)]),
        TOp::Scale([n(4.0), n(5.0), n(6.0)]),
        TOp::Rotate {
            axis: [n(7.0), n(8.0), n(9.0)],
            degrees: n(10.0),
        },
        TOp::Matrix(std::array::from_fn(|i| i as f64 + 0.5)),
        TOp::Taper {
            axis: Axis::Z,
            profile: n(11.0),
            derivative: n(12.0),
        },
        TOp::Twist {
            axis: Axis::X,
            angle: n(13.0),
            derivative: n(14.0),
        },
        TOp::Bend {
            axis: Axis::Y,
            rate: n(15.0),
            centre: n(16.0),
            region: [n(17.0), n(18.0)],
        },
    ]
}

/// A transform is its name, axis and expressions: `from_parts` builds each back from what it
/// gives, `map` keeps their order, and parts that make no transform are refused.
#[test]
fn a_transform_is_built_back_from_its_parts_and_only_from_right_ones() {
    for op in every_transform() {
        let mapped = op.map(|e| e.as_const().unwrap() * 2.0);
        let doubled: Vec<f64> = op
            .exprs()
            .iter()
            .map(|e| e.as_const().unwrap() * 2.0)
            .collect();
        assert_eq!(
            mapped.exprs().into_iter().copied().collect::<Vec<_>>(),
            doubled
        );
        if let TOp::Matrix(_) = op {
            assert!(TOp::from_parts("matrix", None, Vec::<Expr>::new()).is_none());
            continue;
        }
        let parts = || op.exprs().into_iter().cloned().collect::<Vec<_>>();
        assert_eq!(
            TOp::from_parts(op.name(), op.axis(), parts()),
            Some(op.clone())
        );
        let mut more = parts();
        more.push(Expr::Num(0.0));
        let mut fewer = parts();
        fewer.pop();
        let other_axis = match op.axis() {
            Some(_) => None,
            None => Some(Axis::X),
        };
        for (axis, exprs) in [(op.axis(), more), (op.axis(), fewer), (other_axis, parts())] {
            assert!(TOp::from_parts(op.name(), axis, exprs).is_none(), "{op:?}");
        }
    }
    assert!(TOp::from_parts("shear", None, vec![Expr::Num(1.0)]).is_none());
    // A transform text the encoder did not write is an error, never a panic.
    let node = |op: &str| format!("1:m 0 1 1:a f f tf 1 {op} 0 0 ");
    for op in [
        "translate - 2 n 0 n 0",
        "taper - 2 n 0 n 0",
        "taper 9 2 n 0 n 0",
        "shear - 1 n 0",
        "matrix 0",
        "bend 1 99999999999999999999",
    ] {
        assert!(crate::encode::decode(&node(op)).is_err(), "{op}");
    }
    let ok = node("translate - 3 n 0 n 0 n 0");
    assert!(crate::encode::decode(&ok).is_ok(), "{ok}");
}

/// Every transform written `name(axis: profile)` is read alike: one profile in the axis's
/// coordinate, its derivative computed, and each mistake said in that transform's name.
#[test]
fn every_profile_transform_is_read_alike() {
    for name in crate::vocab::PROFILE_TRANSFORMS {
        let t = syn::Ident::new(name, proc_macro2::Span::call_site());
        let m = lowered(
            quote! { system S { root a; node a = transform [#t(y: 1 - 0.5 * y)] -> sphere(1); } },
        )
        .unwrap();
        let m = optimize::optimize(&m).model;
        let mut ops = m.nodes.iter().filter_map(|n| match &n.kind {
            NodeKind::Transform { ops, .. } => Some(ops.clone()),
            _ => None,
        });
        let mut ops = ops.next().expect("a transform node");
        let [op] = ops.as_mut_slice() else {
            panic!("{name}: {ops:?}")
        };
        assert_eq!((op.name(), op.axis()), (name, Some(Axis::Y)));
        let (_, d) = op.profile_mut().expect("a profile");
        assert_eq!(d.eval_const(), Some(-0.5), "{name}");
        let error = |args: TokenStream| {
            lowered(quote! { system S { root a; node a = transform [#t(#args)] -> sphere(1); } })
                .unwrap_err()
        };
        for (args, says) in [
            (quote!(), "takes one argument"),
            (quote!(y: y, y: 2), "takes one argument"),
            (quote!(q: y), "needs an axis"),
            (quote!(y), "needs an axis"),
        ] {
            let e = error(args);
            assert!(
                e.contains(says) && e.contains(&format!("`{name}`")),
                "{name}: {e}"
            );
        }
    }
}

#[test]
fn a_parameter_range_is_constant_ordered_and_holds_the_default() {
    let m = lowered(quote! {
        system S { param d = 6 in 0..12; param t = 0.5 in -1.0..=1.0; root a; node a = sphere(1); }
    })
    .unwrap();
    assert_eq!(m.params[0].range, Some([0.0, 12.0]));
    assert_eq!(m.params[1].range, Some([-1.0, 1.0]));
    let m = lowered(quote! { system S { param d = 6; root a; node a = sphere(1); } }).unwrap();
    assert_eq!(m.params[0].range, None);
    for (model, says) in [
        (
            quote! { system S { param d = 13 in 0..12; root a; node a = sphere(1); } },
            "the default 13 is outside the parameter's range 0..12",
        ),
        (
            quote! { system S { param d = 1 in 2..1; root a; node a = sphere(1); } },
            "the range 2..1 is empty",
        ),
        (
            quote! { system S { param e = 1; param d = 1 in 0..e; root a; node a = sphere(1); } },
            "parameters cannot be read",
        ),
        (
            quote! { system S { param d = 1 in 5; root a; node a = sphere(1); } },
            "expected a range of values",
        ),
        (
            quote! { system S { param d = 1 in ..5; root a; node a = sphere(1); } },
            "expected a range of values",
        ),
    ] {
        let e = lowered(model).unwrap_err();
        assert!(e.contains(says), "`{e}` lacks `{says}`");
    }
}

/// The limits read before parsing, at the sizes measured against rustc's stack inside
/// `pl_system!` (where the macro runs unoptimized): just within them passes, past them is
/// refused, and what leads into Rust's type syntax is refused outright.
#[test]
fn text_that_nests_past_the_compilers_stack_is_refused_before_parsing() {
    let depth = |s: String| crate::parse::check_depth(s.parse().unwrap());
    let nested =
        |open: &str, close: &str, n: usize| format!("a({}1{})", open.repeat(n), close.repeat(n));
    // 600 brackets or 2048 signs overflowed rustc; 505 and 1010 did not.
    assert!(depth(nested("(", ")", 505)).is_ok());
    assert!(depth(nested("(", ")", 600)).is_err());
    assert!(depth(nested("- ", "", 1010)).is_ok());
    assert!(depth(nested("- ", "", 2048)).is_err());
    // 1000 `return`s overflowed it; so did 335 references.
    assert!(depth(nested("return ", "", 1000)).is_err());
    assert!(depth(nested("& ", "", 335)).is_err());
    // Joined signs count each operator once, but a run of them is still a run.
    assert!(depth(nested("&", "", 400)).is_err());
    let sum = |n: usize| format!("a({})", vec!["1"; n].join(" && 1 + "));
    assert!(
        depth(sum(4000)).is_ok(),
        "operators between operands add no depth"
    );
    let err = depth(sum(5000)).unwrap_err().to_string();
    assert!(err.contains("operators in a row"), "{err}");
    for bad in ["a(1 as f64)", "a({ let x = 1; x })", "a(|x| 1)"] {
        let err = depth(bad.into()).unwrap_err().to_string();
        assert!(err.contains("is not part of the language"), "{bad}: {err}");
    }
    // `||` is an operator of the language, not a closure.
    assert!(depth("a(1 < 2 || 2 < 3)".into()).is_ok());
}

#[test]
fn detail_lowers_to_an_s_node_that_optimization_keeps_and_level_of_detail_ends() {
    let m = lowered(quote! {
        system D {
            root a;
            node a = detail { union { sphere(1), box(0, 0, 0, 1, 1, 1) } } else { sphere(1) };
        }
    })
    .unwrap();
    let o = optimize::optimize(&m).model;
    let (k, node) = o
        .nodes
        .iter()
        .enumerate()
        .find(|(_, n)| n.role == Role::Detail)
        .expect("the detail node stays, though its one condition is constant");
    let NodeKind::Select {
        branches,
        otherwise,
    } = &node.kind
    else {
        panic!("{:?}", node.kind)
    };
    assert_eq!(branches.len(), 1);
    assert!(matches!(o.node(branches[0].1).kind, NodeKind::Csg { .. }));
    // Level of detail takes `else`, the coarse body.
    assert_eq!(o.lod_branches(k), Some((*otherwise, vec![true, false])));
    assert!(matches!(
        o.node(*otherwise).kind,
        NodeKind::Primitive { .. }
    ));
    // A node named `detail` is still a name.
    lowered(quote! { system E { root a; node a = detail; node detail = sphere(1); } }).unwrap();
    let e = lowered(quote! { system F { root a; node a = detail { sphere(1) }; } }).unwrap_err();
    assert!(e.contains("expected `else { coarse }`"), "{e}");
    let e = lowered(quote! { system G { root a; node a = detail { sphere(1) } else { sphere(1), sphere(2) }; } })
        .unwrap_err();
    assert!(e.contains("a branch holds one node"), "{e}");
    // Nested past the parser's limit, a clear error; within it, a model.
    let nested = |n: usize| -> TokenStream {
        let d = "detail { sphere(1) } else { ".repeat(n) + "sphere(0.5)" + &" }".repeat(n);
        format!("system H {{ root a; node a = {d}; }}")
            .parse()
            .unwrap()
    };
    let e = lowered(nested(120)).unwrap_err();
    assert!(e.contains("nodes nested more than 100 deep"), "{e}");
    lowered(nested(90)).unwrap();
}

/// Whether any nonlinear T-node the root reaches has another below it (nested curved rays).
fn nests_nonlinear(m: &Graph) -> bool {
    let nonlinear = |i: usize| matches!(&m.nodes[i].kind, NodeKind::Transform { ops, .. } if !ops.iter().all(TOp::is_affine));
    let below = |start: usize| {
        let mut seen = vec![false; m.nodes.len()];
        let mut stack = m.child_indices(start);
        while let Some(i) = stack.pop() {
            if nonlinear(i) {
                return true;
            }
            if !std::mem::replace(&mut seen[i], true) {
                stack.extend(m.child_indices(i));
            }
        }
        false
    };
    (0..m.nodes.len()).any(|i| nonlinear(i) && below(i))
}

fn ops_of(m: &Graph, name: &str) -> Vec<Vec<&'static str>> {
    m.nodes
        .iter()
        .filter(|n| n.name == name)
        .filter_map(|n| match &n.kind {
            NodeKind::Transform { ops, .. } => Some(ops.iter().map(TOp::name).collect()),
            _ => None,
        })
        .collect()
}

#[test]
fn a_nonlinear_transform_sinks_into_the_nonlinear_ones_below_it() {
    // A palm as users write it: one bend over a trunk (a taper) and a crown whose fronds,
    // made by a counter through a union, bend again.
    let m = lowered(quote! {
        system P {
            param lean = 0.1; param n = 0;
            root palm;
            node palm = transform [bend(y, rate: lean, region: (0, 5))] -> union {
                material { color: (1, 0, 0) } -> transform [taper(y: 1 - 0.1 * y)] -> cylinder(0, 0.2, 5),
                transform [translate(0, 5, 0)] -> calc { n = 6 } -> fan,
            };
            node fan = if n > 0 {
                calc { n = n - 1 } -> union {
                    transform [rotate(y: 60 * n + 30 * hash(0))] -> frond,
                    fan,
                }
            } else { empty };
            node frond = transform [bend(y, rate: 0.8, region: (0, 2)), twist(y: 0.2 * y)]
                -> union { box(-0.1, 0, -0.1, 0.1, 2, 0.1), sphere(0.2) };
        }
    })
    .unwrap();
    assert!(nests_nonlinear(&m));
    let o = optimize::optimize(&m);
    assert_eq!(o.sunk, ["palm"]);
    assert!(!nests_nonlinear(&o.model));
    // The trunk's taper and each frond's list now start with the whole palm's bend.
    assert_eq!(ops_of(&o.model, "palm.2"), [["bend", "taper"]]);
    assert_eq!(
        ops_of(&o.model, "frond"),
        [["bend", "translate", "rotate", "bend", "twist"]]
    );
    // The recursion is copied once, not unrolled: one `fan` still, on its cycle; the empty set
    // at its end needs no transform.
    assert_eq!(o.model.nodes.iter().filter(|n| n.name == "fan").count(), 1);
    assert_eq!(ops_of(&o.model, "palm.4"), Vec::<Vec<&str>>::new());
    assert!(
        o.model.nodes.len() <= m.nodes.len(),
        "{}",
        o.model.nodes.len()
    );
    // Sinking again finds nothing more to do.
    let mut again = o.model.clone();
    assert!(crate::sink::sink_transforms(&mut again).is_empty());
    assert_eq!(again.nodes.len(), o.model.nodes.len());
}

#[test]
fn a_list_that_reads_hash_takes_its_values_where_it_was_and_sinks_past_unions() {
    // A conifer as users write it: one taper over the tree, whorls placed at a hashed angle,
    // each a counter of limbs through a union, each limb bent.
    let m = lowered(quote! {
        system P {
            param w = 0; param l = 0;
            root tree;
            node tree = transform [taper(y: 1 - 0.1 * y)] -> calc { w = 3 } -> whorls;
            node whorls = if w > 0 {
                calc { w = w - 1 } -> union {
                    transform [translate(0, w, 0), rotate(y: 360 * hash(0))] -> calc { l = 4 } -> limbs,
                    whorls,
                }
            } else { empty };
            node limbs = if l > 0 {
                calc { l = l - 1 } -> union {
                    transform [rotate(y: 90 * l + 20 * hash(1)), rotate(x: 70)] -> limb,
                    limbs,
                }
            } else { empty };
            node limb = transform [bend(y, rate: 0.5, region: (0, 1))] -> cylinder(0, 0.05, 1);
        }
    })
    .unwrap();
    let o = optimize::optimize(&m);
    assert_eq!(o.sunk, ["tree"]);
    assert!(!nests_nonlinear(&o.model));
    assert_eq!(
        ops_of(&o.model, "limb"),
        [["taper", "translate", "rotate", "rotate", "rotate", "bend"]]
    );
    // Each `hash` is read where it was written, by a C-node in the placement's place, into a
    // parameter of its own that the user cannot set.
    let hashed: Vec<_> = o
        .model
        .nodes
        .iter()
        .filter_map(|n| match &n.kind {
            NodeKind::Calc { assign, .. } if assign.iter().all(|(_, e)| e.reads_hash()) => {
                Some((n.name.as_str(), assign.len()))
            }
            _ => None,
        })
        .collect();
    assert_eq!(hashed, [("whorls.2", 1), ("limbs.2", 1)]);
    let added = &o.model.params[m.params.len()..];
    assert_eq!(added.len(), 2);
    assert!(added.iter().all(|p| p.local));
    assert!(o
        .model
        .values_with(&[(added[0].name.clone(), 1.0)])
        .is_err());
}

#[test]
fn a_transform_that_cannot_sink_whole_is_left_as_written() {
    let cases = [
        // The bend reads what the C-node below it assigns.
        quote! { system P { param r = 0.1; root a;
        node a = transform [bend(y, rate: r, region: (0, 1))] -> calc { r = 0.5 } -> transform [bend(y, rate: r, region: (0, 1))] -> sphere(1); } },
        // It reads `hash` of the axis coordinate, a value per point.
        quote! { system P { root a;
        node a = transform [twist(y: hash(y))] -> union { transform [twist(y: y)] -> sphere(1), sphere(2) }; } },
        // A difference.
        quote! { system P { root a;
        node a = transform [bend(y, rate: 0.1, region: (0, 1))] -> difference { transform [twist(y: y)] -> sphere(1), sphere(0.5) }; } },
        // A nonlinear T-node on a cycle: its list would grow at every turn.
        quote! { system P { param d = 4; root a;
        node a = transform [bend(y, rate: 0.1, region: (0, 1))] -> b;
        node b = if d > 0 { calc { d = d - 1 } -> transform [taper(y: 0.9)] -> b } else { sphere(1) }; } },
        // An affine T-node on a cycle with a nonlinear one beside it: the list would grow too.
        quote! { system P { param d = 4; root a;
        node a = transform [bend(y, rate: 0.1, region: (0, 1))] -> b;
        node b = if d > 0 { calc { d = d - 1 } -> union { transform [twist(y: y)] -> sphere(1), transform [translate(0, 1, 0)] -> b } } else { sphere(1) }; } },
        // Level of detail chooses between two bodies by the size of one on screen.
        quote! { system P { root a;
        node a = transform [bend(y, rate: 0.1, region: (0, 1))] -> detail { transform [twist(y: y)] -> sphere(1) } else { sphere(1) }; } },
    ];
    let why = [
        "node `a` assigns `r`, which its list reads",
        "`a` reads `hash` of the axis coordinate",
        "the difference `a` is on the way",
        "the transform `b` below it is on a recursion",
        "the transform `b` below it is on a recursion",
        "the level-of-detail choice `a` is on the way",
    ];
    for (case, why) in cases.into_iter().zip(why) {
        let m = lowered(case.clone()).unwrap_or_else(|e| panic!("{e}\n{case}"));
        let o = optimize::optimize(&m);
        assert!(o.sunk.is_empty(), "{case}");
        assert!(nests_nonlinear(&o.model), "{case}");
        let root = o.model.root;
        let said = crate::sink::obstacle(&o.model, root).unwrap_or_default();
        assert!(said.contains(why), "{said:?} for {case}");
    }
}

#[test]
fn sinking_a_deep_nest_is_bounded() {
    // 200 bends, each over the next: a fused list would be 200 long, so it is left as written,
    // quickly and without a deep stack.
    let mut text = String::from("system P { root n0; ");
    for i in 0..200 {
        text.push_str(&format!(
            "node n{i} = transform [bend(y, rate: 0.01, region: (0, 1))] -> n{}; ",
            i + 1
        ));
    }
    text.push_str("node n200 = sphere(1); }");
    let m = lowered(text.parse().unwrap()).unwrap();
    let o = optimize::optimize(&m);
    // None can sink whole within the tries a model is given.
    assert!(
        o.model.nodes.len() <= m.nodes.len(),
        "{}",
        o.model.nodes.len()
    );
    for n in &o.model.nodes {
        if let NodeKind::Transform { ops, .. } = &n.kind {
            assert!(ops.len() <= crate::sink::MAX_OPS);
        }
    }
}
