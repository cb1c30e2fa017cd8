//! Composition: systems that use other systems as nodes (`node p = Palm(height: 3)`). Here are
//! the order they are lowered in (each after the systems it uses), the one rule across
//! systems (no system may use itself, directly or through others), and the lowering of a use:
//! the used system's graph goes into the user's graph once (`Lower::append`), however often it
//! is used, behind a C-node that sets its parameters (`Lower::use_system`).

use crate::ast::{self, Item, NodeExpr};
use crate::errors::Errors;
use crate::ir::*;
use crate::lower::{listed, name_list, Lower, Scope};
use proc_macro2::Span;
use std::collections::HashMap;
use syn::spanned::Spanned;
use syn::Ident;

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

impl Lower<'_> {
    /// `Callee(p: value, …)`: a C-node that sets every parameter of the used system (the
    /// arguments, and the defaults for the rest) above the system's root. The used system's
    /// graph is in this graph once, however often it is used.
    pub(crate) fn use_system(&mut self, name: &Ident, args: &[ast::Arg]) -> Option<Kind> {
        let key = name.to_string();
        let callee = match self.systems.get(&key) {
            Some(Some(m)) => m,
            Some(None) => {
                self.blocked = true;
                return None;
            }
            None => {
                let list = name_list(self.systems.keys());
                self.errors.error(
                    name.span(),
                    format!(
                        "unknown system `{name}`; {}",
                        listed(
                            "the systems it can use are",
                            &list,
                            "the file holds no other system"
                        )
                    ),
                );
                return None;
            }
        };
        let mut values: Vec<Option<E>> = callee
            .params
            .iter()
            .map(|p| (!p.local).then_some(E::Num(p.default)))
            .collect();
        let mut set = vec![false; values.len()];
        let mut ok = true;
        for a in args {
            let Some(label) = &a.label else {
                self.errors.error(
                    a.value.span(),
                    format!("the arguments of a system are named: `{name}(parameter: value, …)`"),
                );
                ok = false;
                continue;
            };
            let Some(i) = callee
                .params
                .iter()
                .position(|p| !p.local && *label == p.name)
            else {
                let list = name_list(callee.params.iter().filter(|p| !p.local).map(|p| &p.name));
                self.errors.error(
                    label.span(),
                    format!(
                        "system `{name}` has no parameter `{label}`; {}",
                        listed("its parameters are", &list, "it has no parameters")
                    ),
                );
                ok = false;
                continue;
            };
            if std::mem::replace(&mut set[i], true) {
                self.errors
                    .error(label.span(), format!("`{label}` is set twice"));
                ok = false;
                continue;
            }
            match self.num(&a.value, &Scope::plain()) {
                Some(v) => values[i] = Some(v),
                None => ok = false,
            }
        }
        ok.then_some(())?;
        let (root, map) = self.append(&key, callee, name.span())?;
        let assign = values
            .into_iter()
            .enumerate()
            .filter_map(|(i, v)| v.map(|v| (map[i], v)))
            .collect();
        Some(Kind::Calc {
            assign,
            child: root,
        })
    }

    /// Puts the graph of used system `callee` into this one (once): its parameters become
    /// local parameters `Callee.name`, its nodes anonymous nodes `Callee::node`.
    fn append(&mut self, key: &str, callee: &Model, span: Span) -> Option<(usize, Vec<usize>)> {
        if let Some(done) = self.appended.get(key) {
            return Some(done.clone());
        }
        let mut map = vec![];
        for p in &callee.params {
            map.push(self.local(&format!("{key}.{}", p.name), span)?);
        }
        let offset = self.nodes.len();
        for n in &callee.nodes {
            let mut kind = n.kind.clone();
            for c in kind.children_mut() {
                *c += offset;
            }
            kind.map_params(|i| map[i]);
            let parts = match &kind {
                Kind::Prim { args, .. } => args.len(),
                Kind::Transform { ops, .. } => ops.len(),
                _ => 0,
            };
            let index = self.placeholder(&format!("{key}::{}", n.name), span, true);
            self.nodes[index].kind = Some(kind);
            self.nodes[index].parts = vec![span; parts];
        }
        let done = (callee.root + offset, map);
        self.appended.insert(key.to_string(), done.clone());
        Some(done)
    }
}
