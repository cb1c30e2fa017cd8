//! Composition: systems that use other systems as nodes (`node p = Palm(height: 3)`). Here is
//! the order they are lowered in (each after the systems it uses) and the one rule across
//! systems: no system may use itself, directly or through others. The graph of a used system
//! goes into the user's graph once (`lower::Lower::append`), however often it is used.

use crate::ast::{self, Item, NodeExpr};
use crate::errors::Errors;
use proc_macro2::Span;
use std::collections::HashMap;

/// The systems each node expression uses, with where.
fn uses(e: &NodeExpr, out: &mut Vec<(String, Span)>) {
    match e {
        NodeExpr::Use { name, .. } => out.push((name.to_string(), name.span())),
        NodeExpr::Ref(_) | NodeExpr::Primitive { .. } | NodeExpr::Hole(_) => {}
        NodeExpr::Apply { child, .. } => uses(child, out),
        NodeExpr::Csg { children, .. } => children.iter().for_each(|c| uses(c, out)),
        NodeExpr::Transform { child, .. }
        | NodeExpr::Calc { child, .. }
        | NodeExpr::Material { child, .. } => uses(child, out),
        NodeExpr::If {
            branches,
            otherwise,
            ..
        } => {
            branches.iter().for_each(|(_, b)| uses(b, out));
            uses(otherwise, out);
        }
        NodeExpr::Repeat { body, .. } => uses(body, out),
    }
}

/// The indices of `systems` in an order where each comes after the systems of the file it
/// uses; a circle of uses is an error at a use on it (and its systems are left out). Unknown
/// names are left for lowering to report.
pub fn order(systems: &[ast::System], errors: &mut Errors) -> Vec<usize> {
    let index: HashMap<String, usize> = systems
        .iter()
        .enumerate()
        .map(|(i, s)| (s.name.to_string(), i))
        .collect();
    let edges: Vec<Vec<(usize, Span)>> = systems
        .iter()
        .map(|s| {
            let mut u = vec![];
            for item in &s.items {
                if let Item::Node { body, .. } = item {
                    uses(body, &mut u);
                }
            }
            u.into_iter()
                .filter_map(|(n, span)| index.get(&n).map(|&i| (i, span)))
                .collect()
        })
        .collect();
    // Depth-first, children first; a system met again while on the path closes a circle.
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        OnPath,
        Done,
    }
    let mut mark = vec![Mark::New; systems.len()];
    let mut out = vec![];
    let mut bad = vec![false; systems.len()];
    for start in 0..systems.len() {
        if mark[start] != Mark::New {
            continue;
        }
        // (system, next edge to follow)
        let mut stack = vec![(start, 0usize)];
        mark[start] = Mark::OnPath;
        while let Some(&mut (s, ref mut next)) = stack.last_mut() {
            if let Some(&(t, span)) = edges[s].get(*next) {
                *next += 1;
                match mark[t] {
                    Mark::New => {
                        mark[t] = Mark::OnPath;
                        stack.push((t, 0));
                    }
                    Mark::OnPath => {
                        let from = stack.iter().position(|e| e.0 == t).expect("on the path");
                        let circle: Vec<String> = stack[from..]
                            .iter()
                            .map(|e| format!("`{}`", systems[e.0].name))
                            .chain(std::iter::once(format!("`{}`", systems[t].name)))
                            .collect();
                        errors.error(
                            span,
                            format!(
                                "systems use each other in a circle ({}): a system cannot contain itself; recurse with an `if` inside one system instead",
                                circle.join(" uses ")
                            ),
                        );
                        for e in &stack[from..] {
                            bad[e.0] = true;
                        }
                    }
                    Mark::Done => {}
                }
            } else {
                mark[s] = Mark::Done;
                out.push(s);
                stack.pop();
            }
        }
    }
    out.into_iter().filter(|&i| !bad[i]).collect()
}
