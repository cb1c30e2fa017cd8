//! Composition: systems that use other systems as nodes (`node p = Palm(height: 3)`). Here are
//! the order they are lowered in (each after the systems it uses), the one rule across
//! systems (no system may use itself, directly or through others), the lowering of a use (a
//! C-node that sets the used system's parameters above a stub for its root,
//! `Lower::use_system`), and the whole model of a system: its part with the parts of every
//! system below it, each once however often and by however many paths it is used
//! ([`flatten`]). A system's part holds only what it says itself, so a chain of systems each
//! using the one before costs what its text does, not the square of it.

use crate::ast::{self, Item, NodeExpr};
use crate::errors::Errors;
use crate::ir::*;
use crate::lower::{listed, name_list, Lower, Part, Scope, Systems};
use proc_macro2::Span;
use std::collections::{HashMap, HashSet};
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
        NodeExpr::Detail { full, coarse, .. } => {
            uses(full, out);
            uses(coarse, out);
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
    /// arguments, and the defaults for the rest) above the stub for the system's root. The used
    /// system's graph is in this system's whole model once, however often it is used.
    pub(crate) fn use_system(&mut self, name: &Ident, args: &[ast::Arg]) -> Option<NodeKind> {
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
        let params = &callee.model.params;
        let mut values: Vec<Option<Expr>> = params
            .iter()
            .map(|p| (!p.local).then_some(Expr::Num(p.default)))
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
            let Some(i) = params.iter().position(|p| !p.local && *label == p.name) else {
                let list = name_list(params.iter().filter(|p| !p.local).map(|p| &p.name));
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
        let (stub, map) = self.append(&key, callee, name.span())?;
        let assign = values
            .into_iter()
            .zip(map)
            .filter_map(|(v, here)| Some((ParamId::new(here?), v?)))
            .collect();
        Some(NodeKind::Calc {
            assign,
            child: NodeId::new(stub),
        })
    }

    /// Makes used system `callee` known to this one (once): a stub for its root, and its
    /// settable parameters as local parameters `Callee.p`. What its whole model adds besides
    /// (its own locals, the systems below it) counts against the limit on parameters here.
    fn append(
        &mut self,
        key: &str,
        callee: &Part,
        span: Span,
    ) -> Option<(usize, Vec<Option<usize>>)> {
        if let Some(done) = self.appended.get(key) {
            return Some(done.clone());
        }
        let mut map = vec![];
        for (p, &imported) in callee.model.params.iter().zip(&callee.imported) {
            if p.local {
                let name = if imported {
                    p.name.clone()
                } else {
                    format!("{key}.{}", p.name)
                };
                if !self.deeper.contains(&name) {
                    self.deeper.push(name);
                }
                map.push(None);
            } else {
                let here = self.local(&format!("{key}.{}", p.name), span)?;
                self.imported.resize(self.param_list.len(), false);
                self.imported[here] = true;
                map.push(Some(here));
            }
        }
        for name in &callee.deeper {
            if !self.deeper.contains(name) {
                self.deeper.push(name.clone());
            }
        }
        let beyond = self
            .deeper
            .iter()
            .filter(|n| !self.locals.contains_key(*n))
            .count();
        if self.param_list.len() + beyond > crate::vocab::MAX_PARAMS {
            self.errors.error(
                span,
                format!(
                    "a system has at most {} parameters, and each `repeat` index (plus two for \
                     the ranges of all repeats) is one: with the systems it uses, and those they \
                     use, this one would have {}",
                    crate::vocab::MAX_PARAMS,
                    self.param_list.len() + beyond
                ),
            );
            return None;
        }
        let root = &callee.model.node(callee.model.root).name;
        let stub = self.placeholder(&format!("{key}::{root}"), span, true);
        self.nodes[stub].kind = Some(EMPTY);
        self.uses.push((key.to_string(), stub));
        let done = (stub, map);
        self.appended.insert(key.to_string(), done.clone());
        Some(done)
    }
}

/// The whole model of the system whose part is `top`: its nodes, then the nodes of every
/// system below it (each once, named `System::node`, anonymous), each use's stub replaced by
/// the used system's root; its parameters, then theirs (`System.p`, local). With where each
/// node is written (a used system's nodes, in that system).
pub fn flatten(top: &Part, systems: &Systems) -> (Graph, Spans<Span>) {
    // The parts below `top`, each once, by a walk with a list (chains of systems may be long).
    let mut order: Vec<(Option<&str>, &Part)> = vec![(None, top)];
    let mut seen: HashSet<&str> = HashSet::new();
    let mut next = 0;
    while next < order.len() {
        let part = order[next].1;
        for (key, _) in &part.uses {
            if seen.insert(key.as_str()) {
                let p = systems
                    .get(key)
                    .and_then(Option::as_ref)
                    .expect("a used system is lowered before its users");
                order.push((Some(key.as_str()), p));
            }
        }
        next += 1;
    }
    // Where each part's nodes go (its stubs take no place: `usize::MAX`), and each system's
    // root there.
    let mut total = 0;
    let places: Vec<Vec<usize>> = order
        .iter()
        .map(|(_, part)| {
            let stubs: HashSet<usize> = part.uses.iter().map(|(_, s)| *s).collect();
            (0..part.model.nodes.len())
                .map(|j| {
                    if stubs.contains(&j) {
                        usize::MAX
                    } else {
                        total += 1;
                        total - 1
                    }
                })
                .collect()
        })
        .collect();
    let roots: HashMap<&str, usize> = order
        .iter()
        .zip(&places)
        .filter_map(|((key, part), at)| key.map(|key| (key, at[part.model.root.index()])))
        .collect();
    // Parameters by their name in the whole model.
    let mut params: Vec<Param> = vec![];
    let mut by_name: HashMap<String, usize> = HashMap::new();
    let mut param_maps: Vec<Vec<usize>> = vec![];
    for (key, part) in &order {
        let mut map = vec![];
        for (p, &imported) in part.model.params.iter().zip(&part.imported) {
            let name = match key {
                Some(k) if !imported => format!("{k}.{}", p.name),
                _ => p.name.clone(),
            };
            let i = *by_name.entry(name.clone()).or_insert_with(|| {
                params.push(match key {
                    None => p.clone(),
                    Some(_) => Param {
                        name,
                        default: 0.0,
                        local: true,
                        range: None,
                    },
                });
                params.len() - 1
            });
            map.push(i);
        }
        param_maps.push(map);
    }
    let mut nodes = Vec::with_capacity(total);
    let mut spans = Spans {
        node: Vec::with_capacity(total),
        parts: Vec::with_capacity(total),
    };
    for (k, (key, part)) in order.iter().enumerate() {
        let stubs: HashMap<usize, &str> = part.uses.iter().map(|(u, s)| (*s, u.as_str())).collect();
        let pm: &[usize] = &param_maps[k];
        let at = &places[k];
        for (j, node) in part.model.nodes.iter().enumerate() {
            if at[j] == usize::MAX {
                continue;
            }
            let mut kind = node.kind.clone();
            for c in kind.children_mut() {
                *c = NodeId::new(match stubs.get(&c.index()) {
                    Some(used) => roots[used],
                    None => at[c.index()],
                });
            }
            kind.map_params(|i| ParamId::new(pm[i.index()]));
            nodes.push(Node {
                name: key.map_or_else(|| node.name.clone(), |k| format!("{k}::{}", node.name)),
                anonymous: node.anonymous || key.is_some(),
                role: node.role,
                kind,
            });
            spans.node.push(part.spans.node[j]);
            spans.parts.push(part.spans.parts[j].clone());
        }
    }
    let model = Graph {
        name: top.model.name.clone(),
        params,
        root: NodeId::new(places[0][top.model.root.index()]),
        nodes,
    };
    (model, spans)
}
