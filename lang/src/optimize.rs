//! Optimization, shared by both emitted forms: constant folding, removal of nodes the root
//! cannot reach (with a warning naming them), and the derivatives of taper and twist profiles.
//! Fusing each T-node's constant affine runs into one matrix happens when the model is built
//! (the runtime's `Graph::folded`, which both forms go through), so no matrix is computed per
//! ray and this crate needs no linear algebra.

use crate::derivative::{derivative, fold};
use crate::ir::*;

pub struct Optimized {
    pub model: Model,
    /// Unreachable named nodes: (index before removal, message).
    pub warnings: Vec<(usize, String)>,
}

/// Fills in profile derivatives without simplifying anything else: the unoptimized graph
/// the benchmarks compare against.
pub fn with_derivatives(m: &Model) -> Model {
    let mut m = m.clone();
    for node in &mut m.nodes {
        if let Kind::Transform { ops, .. } = &mut node.kind {
            for op in ops.iter_mut() {
                set_derivative(op);
            }
        }
    }
    m
}

fn set_derivative(op: &mut TOp) {
    match op {
        TOp::Taper {
            profile,
            derivative: d,
            ..
        } => *d = derivative(profile),
        TOp::Twist {
            angle,
            derivative: d,
            ..
        } => *d = derivative(angle),
        _ => {}
    }
}

pub fn optimize(m: &Model) -> Optimized {
    let mut m = with_derivatives(m);
    for node in &mut m.nodes {
        for e in node.kind.exprs_mut() {
            *e = fold(e);
        }
    }
    let warnings = remove_unreachable(&mut m);
    Optimized { model: m, warnings }
}

/// Drops the nodes the root cannot reach, keeping the order of the rest.
fn remove_unreachable(m: &mut Model) -> Vec<(usize, String)> {
    let mut reached = vec![false; m.nodes.len()];
    let mut stack = vec![m.root];
    while let Some(i) = stack.pop() {
        if !std::mem::replace(&mut reached[i], true) {
            stack.extend(m.nodes[i].kind.children());
        }
    }
    let root_name = m.nodes[m.root].name.clone();
    let warnings = m
        .nodes
        .iter()
        .zip(&reached)
        .enumerate()
        .filter(|(_, (n, r))| !**r && !n.anonymous)
        .map(|(i, (n, _))| {
            (
                i,
                format!(
                    "node `{}` is unreachable from the root `{root_name}` and is left out",
                    n.name
                ),
            )
        })
        .collect();
    let mut new_index = vec![usize::MAX; m.nodes.len()];
    let mut kept = vec![];
    for (i, node) in std::mem::take(&mut m.nodes).into_iter().enumerate() {
        if reached[i] {
            new_index[i] = kept.len();
            kept.push(node);
        }
    }
    for node in &mut kept {
        for c in node.kind.children_mut() {
            *c = new_index[*c];
        }
    }
    m.root = new_index[m.root];
    m.nodes = kept;
    warnings
}
