//! Checks across the whole lowered model: rules no single node can see (a cycle that never
//! passes an S-node cannot terminate) and values the compiler can prove impossible (a constant
//! taper of zero, a negative constant radius, a NaN).

use crate::derivative::{fold, simplify};
use crate::errors::Errors;
use crate::ir::*;

pub fn check(m: &Model, errors: &mut Errors) {
    cycles_pass_an_s_node(m, errors);
    for node in &m.nodes {
        match &node.kind {
            Kind::Prim { shape, args, spans } => {
                let values: Vec<Option<f64>> = args.iter().map(|a| fold(a).eval_const()).collect();
                for (v, s) in values.iter().zip(spans) {
                    if let Some(v) = v {
                        if !v.is_finite() {
                            errors.error(*s, format!("this argument is {v}"));
                            return;
                        }
                    }
                }
                if let Some(message) = impossible_shape(*shape, &values) {
                    let at = message.0.map_or(node.span, |i| spans[i]);
                    errors.error(at, message.1);
                }
            }
            Kind::Transform { ops, spans, .. } => {
                for (op, span) in ops.iter().zip(spans) {
                    for e in op.exprs() {
                        if let Some(v) = fold(e).eval_const() {
                            if !v.is_finite() {
                                errors
                                    .error(*span, format!("an argument of this transform is {v}"));
                            }
                        }
                    }
                    match op {
                        TOp::Taper { profile, .. } => match simplify(profile).eval_const() {
                            Some(0.0) => errors.error(
                                *span,
                                "this taper's profile is constantly 0: it would flatten the object to its axis",
                            ),
                            Some(v) if v < 0.0 => errors.error(
                                *span,
                                format!("this taper's profile is constantly {v}: a taper radius must be > 0"),
                            ),
                            _ => {}
                        },
                        TOp::Scale(v) if v.iter().any(|e| fold(e).eval_const() == Some(0.0)) => {
                            errors.error(*span, "a scale factor of 0 makes the transform singular");
                        }
                        TOp::Bend { rate, region, .. } => {
                            if fold(rate).eval_const() == Some(0.0) {
                                errors.error(*span, "a bend rate of 0 is no bend: leave the bend out");
                            }
                            if let (Some(lo), Some(hi)) = (fold(&region[0]).eval_const(), fold(&region[1]).eval_const()) {
                                if lo >= hi {
                                    errors.error(*span, format!("the bend region ({lo}, {hi}) is empty: it needs lo < hi"));
                                }
                            }
                        }
                        _ => {}
                    }
                }
            }
            _ => {}
        }
    }
}

/// The runtime's argument rules, for arguments known at compile time: `(argument index, message)`.
fn impossible_shape(shape: Shape, v: &[Option<f64>]) -> Option<(Option<usize>, String)> {
    let names = shape.arg_names();
    let positive = |i: usize| match v[i] {
        Some(x) if x <= 0.0 => Some((
            Some(i),
            format!("{} {} must be > 0, got {x}", shape.name(), names[i]),
        )),
        _ => None,
    };
    let ordered = |i: usize, j: usize| match (v[i], v[j]) {
        (Some(a), Some(b)) if a >= b => Some((
            Some(j),
            format!(
                "{} needs {} < {}, got {a} and {b}",
                shape.name(),
                names[i],
                names[j]
            ),
        )),
        _ => None,
    };
    match shape {
        Shape::Sphere => positive(0),
        Shape::Box => ordered(0, 3).or_else(|| ordered(1, 4)).or_else(|| ordered(2, 5)),
        Shape::Cylinder => ordered(0, 1).or_else(|| positive(2)),
        Shape::Cone => ordered(0, 2).or_else(|| {
            for i in [1, 3] {
                if let Some(r) = v[i] {
                    if r < 0.0 {
                        return Some((Some(i), format!("cone {} must be >= 0, got {r}", names[i])));
                    }
                }
            }
            (v[1] == Some(0.0) && v[3] == Some(0.0)).then(|| (None, "cone radii cannot both be 0".to_string()))
        }),
        Shape::Torus => positive(0).or_else(|| positive(1)).or_else(|| match (v[0], v[1]) {
            (Some(major), Some(minor)) if minor >= major => Some((
                Some(1),
                format!("torus needs minor < major (a ring torus), got major = {major} and minor = {minor}"),
            )),
            _ => None,
        }),
    }
}

/// A cycle whose every node is not an S-node recurses forever, whatever the parameters.
fn cycles_pass_an_s_node(m: &Model, errors: &mut Errors) {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Active,
        Done,
    }
    let edges = |i: usize| match &m.nodes[i].kind {
        Kind::Select { .. } => vec![],
        k => k.children(),
    };
    let mut mark = vec![Mark::New; m.nodes.len()];
    for start in 0..m.nodes.len() {
        if mark[start] != Mark::New {
            continue;
        }
        let mut stack = vec![(start, edges(start))];
        let mut path = vec![start];
        mark[start] = Mark::Active;
        while let Some((_, next)) = stack.last_mut() {
            match next.pop() {
                Some(j) if mark[j] == Mark::Active => {
                    let from = path.iter().position(|&p| p == j).unwrap_or(0);
                    let names: Vec<&str> = path[from..]
                        .iter()
                        .chain(std::iter::once(&j))
                        .map(|&k| m.nodes[k].name.as_str())
                        .collect();
                    let named = path[from..]
                        .iter()
                        .copied()
                        .find(|&k| !m.nodes[k].anonymous)
                        .unwrap_or(j);
                    errors.error(
                        m.nodes[named].span,
                        format!(
                            "the cycle {} has no `if` (S-node) on it, so it never terminates",
                            names.join(" -> ")
                        ),
                    );
                    return;
                }
                Some(j) if mark[j] == Mark::New => {
                    mark[j] = Mark::Active;
                    path.push(j);
                    stack.push((j, edges(j)));
                }
                Some(_) => {}
                None => {
                    let (i, _) = stack.pop().expect("non-empty");
                    mark[i] = Mark::Done;
                    path.pop();
                }
            }
        }
    }
}
