//! Optimization, shared by both emitted forms: constant folding, removal of nodes the root
//! cannot reach (with a warning naming them), the derivatives of taper and twist profiles,
//! and nonlinear T-nodes sunk into the nonlinear T-nodes below them ([`crate::sink`]).
//! Fusing each T-node's constant affine runs into one matrix happens when the model is built
//! (the runtime's `Graph::folded`, which both forms go through), so no matrix is computed per
//! ray and this crate needs no linear algebra.

use crate::derivative::derivative;
use crate::ir::*;

pub struct Optimized {
    pub model: Graph,
    /// Unreachable named nodes: (index before removal, message).
    pub warnings: Vec<(usize, String)>,
    /// The T-nodes sunk into the nonlinear T-nodes below them, by name.
    pub sunk: Vec<String>,
}

/// Fills in profile derivatives without simplifying anything else: the unoptimized graph
/// the benchmarks compare against.
pub fn with_derivatives(m: &Graph) -> Graph {
    let mut m = m.clone();
    for node in &mut m.nodes {
        if let NodeKind::Transform { ops, .. } = &mut node.kind {
            for op in ops.iter_mut() {
                set_derivative(op);
            }
        }
    }
    m
}

fn set_derivative(op: &mut TOp) {
    if let Some((profile, d)) = op.profile_mut() {
        *d = derivative(profile);
    }
}

pub fn optimize(m: &Graph) -> Optimized {
    let mut m = with_derivatives(m);
    for node in &mut m.nodes {
        for e in node.kind.exprs_mut() {
            *e = e.folded();
        }
    }
    // Warnings are about the model as written, before simplification bypasses nodes.
    let warnings = unreachable_warnings(&m);
    bypass_decided_selects(&mut m);
    simplify_empty(&mut m);
    remove_unreachable(&mut m);
    let sunk = crate::sink::sink_transforms(&mut m);
    remove_unreachable(&mut m);
    Optimized {
        model: m,
        warnings,
        sunk,
    }
}

/// An S-node whose branch is decided by constants is replaced by that branch, everywhere it
/// is used (a `repeat` over a constant range checks nothing per ray). A `detail` node stays:
/// level of detail decides it per ray.
fn bypass_decided_selects(m: &mut Graph) {
    let decided = |n: &Node| -> Option<NodeId> {
        let NodeKind::Select {
            branches,
            otherwise,
        } = &n.kind
        else {
            return None;
        };
        if n.role == Role::Detail {
            return None;
        }
        for (cond, child) in branches {
            match cond.eval_const() {
                Some(v) if v != 0.0 => return Some(*child),
                Some(_) => continue,
                None => return None,
            }
        }
        Some(*otherwise)
    };
    // One on a cycle stays: without it the cycle would have no S-node, and the build reports
    // a cycle that never terminates better with it in place.
    let on_cycle = |start: usize| {
        let mut seen = vec![false; m.nodes.len()];
        let mut stack = m.child_indices(start);
        while let Some(i) = stack.pop() {
            if i == start {
                return true;
            }
            if !std::mem::replace(&mut seen[i], true) {
                stack.extend(m.child_indices(i));
            }
        }
        false
    };
    let forward: Vec<Option<usize>> = (0..m.nodes.len())
        .map(|i| {
            decided(&m.nodes[i])
                .filter(|_| !on_cycle(i))
                .map(NodeId::index)
        })
        .collect();
    // Follows chains of decided S-nodes; a chain that returns to itself (a constant cycle, an
    // error the model reports when it is built) is left alone.
    let target = |mut i: usize| {
        for _ in 0..forward.len() {
            match forward[i] {
                Some(j) => i = j,
                None => return i,
            }
        }
        i
    };
    let targets: Vec<usize> = (0..m.nodes.len()).map(target).collect();
    for node in &mut m.nodes {
        for c in node.kind.children_mut() {
            *c = NodeId::new(targets[c.index()]);
        }
    }
    m.root = NodeId::new(targets[m.root.index()]);
}

/// The empty set propagates: a transform, material or C-node of it, an intersection with it,
/// a difference from it, and an S-node whose every branch is it, are it. A union drops its
/// empty children, unless the model reads `hash` (a child's instance identity is its place
/// among its siblings, so dropping one would change the others').
fn simplify_empty(m: &mut Graph) {
    let keep_places = m.reads_hash();
    loop {
        let empty: Vec<bool> = m.nodes.iter().map(|n| n.kind.is_empty_set()).collect();
        let mut changed = false;
        for node in &mut m.nodes {
            let now_empty = match &mut node.kind {
                NodeKind::Transform { child, .. }
                | NodeKind::Material { child, .. }
                | NodeKind::Calc { child, .. } => empty[child.index()],
                NodeKind::Csg {
                    op: Csg::Intersection,
                    children,
                } => children.iter().any(|&c| empty[c.index()]),
                NodeKind::Csg {
                    op: Csg::Difference,
                    children,
                } => {
                    if !keep_places
                        && children.len() > 1
                        && children[1..].iter().any(|&c| empty[c.index()])
                    {
                        let first = children[0];
                        children.retain(|&c| c == first || !empty[c.index()]);
                        changed = true;
                    }
                    empty[children[0].index()]
                }
                NodeKind::Csg {
                    op: Csg::Union,
                    children,
                } => {
                    if !keep_places && children.iter().any(|&c| empty[c.index()]) {
                        children.retain(|&c| !empty[c.index()]);
                        changed = true;
                    }
                    children.iter().all(|&c| empty[c.index()])
                }
                NodeKind::Select {
                    branches,
                    otherwise,
                } => empty[otherwise.index()] && branches.iter().all(|b| empty[b.1.index()]),
                NodeKind::Primitive { .. } | NodeKind::Fail { .. } => false,
            };
            if now_empty && !node.kind.is_empty_set() {
                node.kind = EMPTY;
                changed = true;
            }
        }
        if !changed {
            return;
        }
    }
}

/// Warnings for the named nodes the root cannot reach.
fn unreachable_warnings(m: &Graph) -> Vec<(usize, String)> {
    let reached = reachable(m);
    let root_name = m.node(m.root).name.clone();
    m.nodes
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
        .collect()
}

fn reachable(m: &Graph) -> Vec<bool> {
    let mut reached = vec![false; m.nodes.len()];
    let mut stack = vec![m.root.index()];
    while let Some(i) = stack.pop() {
        if !std::mem::replace(&mut reached[i], true) {
            stack.extend(m.child_indices(i));
        }
    }
    reached
}

/// Drops the nodes the root cannot reach, keeping the order of the rest.
fn remove_unreachable(m: &mut Graph) {
    let reached = reachable(m);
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
            *c = NodeId::new(new_index[c.index()]);
        }
    }
    m.root = NodeId::new(new_index[m.root.index()]);
    m.nodes = kept;
}
