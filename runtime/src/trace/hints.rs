//! Hints after a render: where a model written the natural way costs far more than its
//! geometry needs, which node does it and how to write it instead. Two patterns cost the most
//! (measured on the paper's plants written as L-system tools write them):
//!
//! - a recursion through a union (`if n > 0 { calc { n = n - 1 } -> union { part, self } }`):
//!   each level's box holds every level below it, so a ray tests them all, where `repeat`
//!   builds a balanced hierarchy;
//! - a nonlinear transform over nodes that are nonlinear themselves (a bend over a whole palm,
//!   its bent fronds inside; a taper over a whole conifer, its bent limbs inside): every ray
//!   into its box is curved, and curved again below.
//!
//! A hint is given only when the render's figures show the cost (box tests, or curved rays,
//! per camera ray, far above what a balanced model of that size needs), and names the node as
//! written.

use crate::error::user_node;
use crate::graph::prepared::{Prepared, StateId};
use crate::graph::{CsgOp, Graph, NodeId, NodeKind, Role};
use crate::trace::model::TraversalStats;
use crate::trace::refine::RefineStats;
use rustc_hash::FxHashMap;

/// Box tests a ray past which a union recursion is worth a hint: the plants written around
/// the engine test 11–29, the natural ones 94–1381.
const BOX_TESTS: f64 = 60.0;

/// The fewest levels a union recursion has before it is worth a hint.
const LEVELS: usize = 8;

/// Curved rays a camera ray past which a nested nonlinear transform is worth a hint: the
/// tuned plants make 1.3–2.9, the natural palm 11 and the natural conifer 66.
const CURVED: f64 = 5.0;

/// What the render's figures say of the model, as one line each (none for a model written
/// the way the engine is fast for). `counted`: the traversal counted its box tests
/// (`--stats`, and the preview); without, a union recursion is not judged (its depth alone
/// does not say its cost: a climber's 16 leaves chained up its stem cost little).
pub fn hints(
    pre: &Prepared,
    traversal: &TraversalStats,
    refine: &RefineStats,
    camera_rays: u64,
    counted: bool,
) -> Vec<String> {
    let g = pre.graph();
    let mut out = vec![];
    let rays = traversal.rays.max(1) as f64;
    let box_tests = traversal.box_tests as f64 / rays;
    if counted && box_tests > BOX_TESTS {
        if let Some((node, levels)) = union_recursion(g, pre) {
            out.push(format!(
                "hint: node `{}` recurses through a union, {levels} levels deep: each level's box \
                 holds every level below it, so a ray tests them all ({box_tests:.0} box tests \
                 a ray). Written as `repeat i in 0..n {{ … }}` its instances are a balanced \
                 hierarchy, tested a few at a time (docs/fast-models.md)",
                user_node(&g.nodes[node].name)
            ));
        }
    }
    let curved = refine.polylines as f64 / camera_rays.max(1) as f64;
    if curved > CURVED {
        if let Some((outer, inner)) = nested_nonlinear(g) {
            // The optimizer sinks such a node into the ones below where it can; why not here.
            let why = nlcsg_lang::sink::obstacle(g, NodeId::new(outer))
                .map_or_else(String::new, |why| {
                    format!(" The engine could not sink it into them: {why}.")
                });
            out.push(format!(
                "hint: node `{}` is a nonlinear transform over nodes that are nonlinear \
                 themselves (`{}`): every ray into its box is traced as a curved ray, and \
                 curved again below ({curved:.1} curved rays a camera ray).{why} Transform only \
                 what must bend, and place the rest by the map the transform is there (beyond \
                 its region a bend is a rigid motion) (docs/fast-models.md)",
                user_node(&g.nodes[outer].name),
                user_node(&g.nodes[inner].name)
            ));
        }
    }
    out
}

/// The union that a recursion passes with the most levels (its cached states), when it has
/// at least [`LEVELS`]: a union exactly one of whose children leads back to it, through no
/// `repeat`. (Where several do, as a twig's branches, the recursion is a tree, a hierarchy
/// already: `repeat` would not balance it further, so there is nothing to say.)
fn union_recursion(g: &Graph, pre: &Prepared) -> Option<(usize, usize)> {
    let mut best: Option<(usize, usize)> = None;
    for (u, node) in g.nodes.iter().enumerate() {
        let NodeKind::Csg {
            op: CsgOp::Union,
            children,
        } = &node.kind
        else {
            continue;
        };
        let recursing = children.iter().filter(|c| reaches(g, c.index(), u)).count();
        if children.len() < 2 || recursing != 1 {
            continue;
        }
        // One the engine traces as a balanced hierarchy costs what `repeat` would.
        if pre.chains().balances(NodeId(u as u32)) {
            continue;
        }
        let levels = levels(pre, u);
        if levels >= LEVELS && best.is_none_or(|(_, l)| levels > l) {
            best = Some((u, levels));
        }
    }
    best
}

/// The most levels of a recursion through union node `u` one after another: from each of its
/// cached states, down its links (through the T-node states between) to the next state of
/// `u`, and so on.
fn levels(pre: &Prepared, u: usize) -> usize {
    let id = NodeId(u as u32);
    let states = pre.states_of(id);
    let mut depth: FxHashMap<StateId, usize> = FxHashMap::default();
    let mut most = 0;
    for s in states {
        // The chain below `s`, found by walking (and remembered, so each state is walked once).
        let mut chain = vec![s];
        let mut below = 0;
        'walk: while let Some(&top) = chain.last() {
            let n = pre.state_children(top);
            let mut next = None;
            for k in 0..n {
                let mut c = pre.edge_of(top, k);
                // Through the T-node states between two levels.
                for _ in 0..64 {
                    if !c.is_cached() {
                        break;
                    }
                    if pre.state_node(c) == id {
                        next = Some(c);
                        break;
                    }
                    if pre.state_children(c) != 1 {
                        break;
                    }
                    c = pre.edge_of(c, 0);
                }
                if next.is_some() {
                    break;
                }
            }
            match next {
                Some(c) if !chain.contains(&c) => {
                    if let Some(&d) = depth.get(&c) {
                        below = d;
                        break 'walk;
                    }
                    chain.push(c);
                }
                _ => break,
            }
        }
        for (i, s) in chain.iter().rev().enumerate() {
            depth.insert(*s, below + i + 1);
        }
        most = most.max(below + chain.len());
    }
    most
}

/// Whether a path leads from node `from` to node `to` through no `repeat`'s S-node.
fn reaches(g: &Graph, from: usize, to: usize) -> bool {
    let mut seen = vec![false; g.nodes.len()];
    let mut stack = vec![from];
    while let Some(i) = stack.pop() {
        if i == to {
            return true;
        }
        if std::mem::replace(&mut seen[i], true) || g.nodes[i].role == Role::Repeat {
            continue;
        }
        stack.extend(g.child_indices(i));
    }
    false
}

/// A nonlinear T-node with another below it: the outer one with the largest subtree, and one
/// of the nonlinear T-nodes inside.
fn nested_nonlinear(g: &Graph) -> Option<(usize, usize)> {
    let nonlinear = |i: usize| match &g.nodes[i].kind {
        NodeKind::Transform { ops, .. } => ops.iter().any(|o| !o.is_affine()),
        _ => false,
    };
    let mut best: Option<(usize, usize, usize)> = None;
    for outer in (0..g.nodes.len()).filter(|&i| nonlinear(i)) {
        let mut seen = vec![false; g.nodes.len()];
        let mut stack = g.child_indices(outer);
        let (mut size, mut inner) = (0, None);
        while let Some(i) = stack.pop() {
            if std::mem::replace(&mut seen[i], true) {
                continue;
            }
            size += 1;
            if i != outer && nonlinear(i) && inner.is_none() {
                inner = Some(i);
            }
            stack.extend(g.child_indices(i));
        }
        if let Some(inner) = inner {
            if best.is_none_or(|(_, _, s)| size > s) {
                best = Some((outer, inner, size));
            }
        }
    }
    best.map(|(o, i, _)| (o, i))
}
