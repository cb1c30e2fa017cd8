//! Checks across the whole lowered model: rules no single node can see (a cycle that never
//! passes an S-node cannot terminate) and values the compiler can prove impossible (a constant
//! taper of zero, a negative constant radius, a NaN).

use crate::errors::Errors;
use crate::ir::*;
use proc_macro2::Span;

pub fn check(m: &Graph, at: &Spans<Span>, errors: &mut Errors) {
    cycles_pass_an_s_node(m, at, errors);
    for (k, node) in m.nodes.iter().enumerate() {
        let spans = &at.parts[k];
        match &node.kind {
            NodeKind::Primitive { shape, args } => {
                let values: Vec<Option<f64>> = args.iter().map(|a| a.eval_const()).collect();
                for (v, s) in values.iter().zip(spans) {
                    if let Some(v) = v {
                        if !v.is_finite() {
                            errors.error(*s, format!("this argument is {v}"));
                            return;
                        }
                    }
                }
                if let Some((blame, message)) = shape.violation(&values) {
                    errors.error(blame.map_or(at.node[k], |i| spans[i]), message);
                }
            }
            NodeKind::Transform { ops, .. } => {
                for (op, span) in ops.iter().zip(spans) {
                    for e in op.exprs() {
                        if let Some(v) = e.eval_const() {
                            if !v.is_finite() {
                                errors
                                    .error(*span, format!("an argument of this transform is {v}"));
                            }
                        }
                    }
                    match op {
                        TOp::Taper { profile, .. } => match profile.simplified().eval_const() {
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
                        TOp::Scale(v) if v.iter().any(|e| e.eval_const() == Some(0.0)) => {
                            errors.error(*span, "a scale factor of 0 makes the transform singular");
                        }
                        TOp::Bend { rate, region, .. } => {
                            if rate.eval_const() == Some(0.0) {
                                errors.error(*span, "a bend rate of 0 is no bend: leave the bend out");
                            }
                            if let (Some(lo), Some(hi)) = (region[0].eval_const(), region[1].eval_const()) {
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

/// A cycle whose every node is not an S-node recurses forever, whatever the parameters.
fn cycles_pass_an_s_node(m: &Graph, at: &Spans<Span>, errors: &mut Errors) {
    let edges = |i: usize| match &m.nodes[i].kind {
        NodeKind::Select { .. } => vec![],
        _ => m.child_indices(i),
    };
    let Some(cycle) = crate::cycles::cycle_without_select(m.nodes.len(), edges) else {
        return;
    };
    let names: Vec<&str> = cycle.iter().map(|&k| m.nodes[k].name.as_str()).collect();
    let named = cycle
        .iter()
        .copied()
        .find(|&k| !m.nodes[k].anonymous)
        .unwrap_or(cycle[0]);
    errors.error(
        at.node[named],
        format!(
            "the cycle {} has no `if` (S-node) on it, so it never terminates",
            names.join(" -> ")
        ),
    );
}
