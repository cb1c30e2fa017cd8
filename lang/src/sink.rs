//! Sinking a nonlinear T-node down to the nonlinear T-nodes below it, fusing their lists.
//!
//! `bend -> union { trunk, transform [translate] -> crown }`, where the crown's fronds have
//! bends of their own, is traced as nested curved rays: every ray into the outer bend's box is
//! curved, and each chord of it is curved again at every frond it meets. The same geometry
//! written with the outer list at the head of each inner one (`transform [bend, translate,
//! rotate, bend, twist] -> frond`) is one curved ray through one fused map per frond, as the
//! tuned built-in plants are written. This pass makes that rewrite, for both emitted forms.
//!
//! The outer list `L` moves down past the nodes it commutes with, each copied for it (a copy
//! per list and node, so a recursion is copied once, not unrolled):
//! - a union, an S-node or a material: `L -> union { a, b }` is `union { L -> a, L -> b }`;
//!   a T-node's map is one-to-one, the union of the images is the image of the union, and a
//!   union's children keep their places, so `hash` below reads what it read;
//! - a C-node that assigns none of the parameters `L` reads;
//! - a T-node not on a cycle: its list is appended, `L ++ ops`, and `L ++ ops` moves on. Each
//!   `hash` call in `ops` is first taken out into a local parameter of its own, which a C-node
//!   in the T-node's place assigns: below a union `hash` reads other instances, a parameter
//!   keeps the value read where the call was written;
//! - where nothing nonlinear is left below, `L` stops as a T-node over what is there.
//!
//! A sink is all or nothing. Where `L` would have to pass a node it does not commute with
//! while a nonlinear T-node is still below — a C-node that assigns what it reads, an
//! intersection or a difference, a level-of-detail choice, a T-node on a cycle, affine or not (its
//! list would grow with every turn), a `hash` of the axis coordinate (a value per point, not
//! per instance) — the graph is left as written, and the hint after a render names the node
//! and says what stood in the way ([`obstacle`]). So is it where the copies would pass
//! [`MAX_NEW_NODES`], a fused list [`MAX_OPS`], or the model `ParamSet::MAX_PARAMS`.

use crate::cycles::components;
use crate::ir::*;
use std::collections::HashMap;

/// The most nodes all sinks of one model may add: the copies a sink makes are at most the
/// nodes below it, once per outer list, whatever the depth of a recursion among them.
pub const MAX_NEW_NODES: usize = 4096;

/// The longest fused list a sink makes (a nesting that deep is left as written).
pub const MAX_OPS: usize = 32;

/// The most T-nodes one model sinks (each sink walks the graph once).
const MAX_SINKS: usize = 64;

/// Sinks every nonlinear T-node that can be sunk (see the module's text), outermost first.
/// Returns the names of the T-nodes sunk. Nodes left unreachable stay, for the optimizer to
/// drop.
pub fn sink_transforms(g: &mut Graph) -> Vec<String> {
    let mut sunk = vec![];
    let mut tried = vec![false; g.nodes.len()];
    let start = g.nodes.len();
    for _ in 0..MAX_SINKS {
        let facts = Facts::of(g);
        let Some(n) = facts.candidate(g, &tried) else {
            break;
        };
        tried[n] = true;
        let budget = MAX_NEW_NODES.saturating_sub(g.nodes.len() - start);
        let mut s = Sink::new(g, &facts, budget);
        match s.run(n) {
            Some(new) => {
                let name = g.nodes[n].name.clone();
                let (added, params) = (s.added, s.params);
                g.nodes.extend(added);
                g.params.extend(params);
                redirect(g, n, new);
                sunk.push(name);
                tried.resize(g.nodes.len(), true);
            }
            None => continue,
        }
    }
    sunk
}

/// What a sink reads of the graph: which nodes lie on a cycle, and which have a nonlinear
/// T-node at or below them.
struct Facts {
    on_cycle: Vec<bool>,
    nonlinear_below: Vec<bool>,
}

impl Facts {
    fn of(g: &Graph) -> Facts {
        let n = g.nodes.len();
        let (comp, count) = components(n, |i| g.child_indices(i));
        let mut size = vec![0usize; count];
        for &c in &comp {
            size[c] += 1;
        }
        let on_cycle: Vec<bool> = (0..n)
            .map(|i| size[comp[i]] > 1 || g.child_indices(i).contains(&i))
            .collect();
        // Components are numbered so that edges run to lower or equal numbers: the lower
        // first, and each takes what its children's components have.
        let mut members = vec![vec![]; count];
        for (i, &c) in comp.iter().enumerate() {
            members[c].push(i);
        }
        let mut below = vec![false; count];
        for c in 0..count {
            below[c] = members[c].iter().any(|&i| {
                is_nonlinear(&g.nodes[i].kind) || g.child_indices(i).iter().any(|&j| below[comp[j]])
            });
        }
        Facts {
            on_cycle,
            nonlinear_below: (0..n).map(|i| below[comp[i]]).collect(),
        }
    }

    /// The first nonlinear T-node, from the root down, not on a cycle, with a nonlinear
    /// T-node below it, not tried before.
    fn candidate(&self, g: &Graph, tried: &[bool]) -> Option<usize> {
        let mut seen = vec![false; g.nodes.len()];
        let mut queue = std::collections::VecDeque::from([g.root.index()]);
        seen[g.root.index()] = true;
        while let Some(i) = queue.pop_front() {
            if let NodeKind::Transform { child, .. } = &g.nodes[i].kind {
                if is_nonlinear(&g.nodes[i].kind)
                    && !self.on_cycle[i]
                    && !tried[i]
                    && self.nonlinear_below[child.index()]
                {
                    return Some(i);
                }
            }
            for j in g.child_indices(i) {
                if !std::mem::replace(&mut seen[j], true) {
                    queue.push_back(j);
                }
            }
        }
        None
    }
}

fn is_nonlinear(kind: &NodeKind) -> bool {
    matches!(kind, NodeKind::Transform { ops, .. } if !ops.iter().all(TOp::is_affine))
}

/// A C-node's assignments.
type Assignments = Vec<(ParamId, Expr)>;

/// A list being sunk, what it reads, and the T-node whose list came last into it (whose name
/// the T-node it makes where it stops takes).
struct List {
    ops: Vec<TOp>,
    reads: ParamSet,
    named: usize,
}

/// One sink in progress: the copies it has made so far (not yet in the graph, so a sink
/// given up leaves the graph as it was).
struct Sink<'g> {
    g: &'g Graph,
    facts: &'g Facts,
    budget: usize,
    lists: Vec<List>,
    /// List `l` with T-node `t`'s list appended.
    appended: HashMap<(usize, usize), usize>,
    /// The copy of node `i` below list `l`.
    copies: HashMap<(usize, usize), usize>,
    /// List `l` as a T-node over node `i`.
    stops: HashMap<(usize, usize), usize>,
    added: Vec<Node>,
    /// Copies whose children are still to be made: (list, original, copy).
    todo: Vec<(usize, usize, usize)>,
    /// Why the sink was given up, in the user's words.
    why: Option<String>,
    /// The parameters that hold the values of `hash` calls taken out of the lists.
    params: Vec<Param>,
}

impl<'g> Sink<'g> {
    fn new(g: &'g Graph, facts: &'g Facts, budget: usize) -> Sink<'g> {
        Sink {
            g,
            facts,
            budget,
            lists: vec![],
            appended: HashMap::new(),
            copies: HashMap::new(),
            stops: HashMap::new(),
            added: vec![],
            todo: vec![],
            why: None,
            params: vec![],
        }
    }

    /// Sinks T-node `n`'s list into its child: the node that takes `n`'s place, or `None`
    /// where the sink cannot be made whole.
    fn run(&mut self, n: usize) -> Option<NodeId> {
        if !matches!(self.g.nodes[n].kind, NodeKind::Transform { .. }) {
            return None;
        }
        let empty = self.list(vec![], n)?;
        let top = self.below(empty, n)?;
        while let Some((l, i, copy)) = self.todo.pop() {
            let kind = self.copy_kind(l, i)?;
            self.added[copy - self.g.nodes.len()].kind = kind;
        }
        Some(top)
    }

    fn list(&mut self, ops: Vec<TOp>, named: usize) -> Option<usize> {
        if ops.len() > MAX_OPS {
            return self.fail(format!("its list would grow past {MAX_OPS} transforms"));
        }
        let mut reads = ParamSet::default();
        for op in &ops {
            for e in op.exprs() {
                e.reads(&mut reads);
            }
        }
        self.lists.push(List {
            ops,
            reads: reads.without_coord(),
            named,
        });
        Some(self.lists.len() - 1)
    }

    /// The node that stands for list `l` over node `i`: fused into the T-nodes on the way,
    /// or a copy of `i` whose children are made later.
    fn below(&mut self, mut l: usize, mut i: usize) -> Option<NodeId> {
        // Fused T-nodes off every cycle form no loop, so this ends within the graph's size.
        loop {
            if !self.facts.nonlinear_below[i] {
                return self.stop(l, i);
            }
            let NodeKind::Transform { ops, child } = &self.g.nodes[i].kind else {
                break;
            };
            if self.facts.on_cycle[i] {
                let name = self.name(i);
                return self.fail(format!(
                    "the transform `{name}` below it is on a recursion, so the list would grow \
                     at every turn"
                ));
            }
            // A C-node made before, for the `hash` calls of this T-node's list.
            if let Some(&c) = self.copies.get(&(l, i)) {
                return Some(NodeId::new(c));
            }
            let (l2, hashes) = match self.appended.get(&(l, i)) {
                Some(&l2) => (l2, vec![]),
                None => {
                    let (ops, hashes) = self.hoist(ops, i)?;
                    let mut fused = self.lists[l].ops.clone();
                    fused.extend(ops);
                    let l2 = self.list(fused, i)?;
                    self.appended.insert((l, i), l2);
                    (l2, hashes)
                }
            };
            if !hashes.is_empty() {
                // The values are taken where the T-node was, in a C-node in its place, and the
                // list moves on below it. (This recursion is as deep as the T-nodes fused,
                // fewer than `MAX_OPS`.)
                let calc = self.add(Node {
                    role: Role::Plain,
                    kind: EMPTY,
                    ..self.g.nodes[i].clone()
                })?;
                self.copies.insert((l, i), calc);
                let below = self.below(l2, child.index())?;
                self.added[calc - self.g.nodes.len()].kind = NodeKind::Calc {
                    assign: hashes,
                    child: below,
                };
                return Some(NodeId::new(calc));
            }
            (l, i) = (l2, child.index());
        }
        if let Some(&c) = self.copies.get(&(l, i)) {
            return Some(NodeId::new(c));
        }
        self.commutes(l, i)?;
        let copy = self.add(Node {
            kind: EMPTY,
            ..self.g.nodes[i].clone()
        })?;
        self.copies.insert((l, i), copy);
        self.todo.push((l, i, copy));
        Some(NodeId::new(copy))
    }

    /// Whether list `l` may move below node `i` (not a T-node): `Some(())` if so.
    fn commutes(&mut self, l: usize, i: usize) -> Option<()> {
        let reads = self.lists[l].reads;
        let node = &self.g.nodes[i];
        let name = self.name(i);
        let why =
            match &node.kind {
                NodeKind::Csg { op: Csg::Union, .. } | NodeKind::Material { .. } => None,
                NodeKind::Calc { assign, .. } => assign
                    .iter()
                    .find(|(p, _)| reads.contains(*p))
                    .map(|(p, _)| {
                        format!(
                            "node `{name}` assigns `{}`, which its list reads",
                            self.g.params[p.index()].name
                        )
                    }),
                NodeKind::Select { .. } if node.role == Role::Detail => {
                    Some(format!("the level-of-detail choice `{name}` is on the way"))
                }
                NodeKind::Select { .. } => None,
                kind => Some(format!("the {} `{name}` is on the way", kind.word())),
            };
        match why {
            Some(why) => self.fail(why),
            None => Some(()),
        }
    }

    /// T-node `t`'s list with each `hash` call in it read from a new parameter instead
    /// (below a union, `hash` reads other instances), and the assignments that give those
    /// parameters their values where `t` is.
    fn hoist(&mut self, ops: &[TOp], t: usize) -> Option<(Vec<TOp>, Assignments)> {
        let mut ops = ops.to_vec();
        let mut hashes = vec![];
        for op in &mut ops {
            for e in op.exprs_mut() {
                self.hoist_expr(e, t, &mut hashes)?;
            }
        }
        Some((ops, hashes))
    }

    fn hoist_expr(&mut self, e: &mut Expr, t: usize, hashes: &mut Assignments) -> Option<()> {
        match e {
            Expr::Hash(_) => {
                if e.read_set().reads_coord() {
                    let name = self.name(t);
                    return self.fail(format!("`{name}` reads `hash` of the axis coordinate"));
                }
                let id = match hashes.iter().find(|(_, h)| h == e) {
                    Some((id, _)) => *id,
                    None => {
                        let id = self.g.params.len() + self.params.len();
                        if id >= ParamSet::MAX_PARAMS {
                            return self.fail(format!(
                                "it would take the model past {} parameters",
                                ParamSet::MAX_PARAMS
                            ));
                        }
                        self.params.push(Param {
                            name: format!("{}.hash{}", self.g.nodes[t].name, hashes.len()),
                            default: 0.0,
                            local: true,
                            range: None,
                        });
                        hashes.push((ParamId::new(id), e.clone()));
                        ParamId::new(id)
                    }
                };
                *e = Expr::Param(id);
            }
            Expr::Neg(a) | Expr::Not(a) => self.hoist_expr(a, t, hashes)?,
            Expr::Bin(_, a, b) => {
                self.hoist_expr(a, t, hashes)?;
                self.hoist_expr(b, t, hashes)?;
            }
            Expr::Call(_, args) => {
                for a in args.iter_mut() {
                    self.hoist_expr(a, t, hashes)?;
                }
            }
            Expr::Num(_) | Expr::Bool(_) | Expr::Param(_) | Expr::Coord => {}
        }
        Some(())
    }

    /// Gives the sink up for `why` (the first reason met is kept).
    fn fail<T>(&mut self, why: String) -> Option<T> {
        self.why.get_or_insert(why);
        None
    }

    fn name(&self, i: usize) -> &'g str {
        user_node(&self.g.nodes[i].name)
    }

    /// List `l` as a T-node over `i`.
    fn stop(&mut self, l: usize, i: usize) -> Option<NodeId> {
        if self.g.nodes[i].kind.is_empty_set() {
            return Some(NodeId::new(i));
        }
        if let Some(&c) = self.stops.get(&(l, i)) {
            return Some(NodeId::new(c));
        }
        let n = &self.g.nodes[self.lists[l].named];
        let t = self.add(Node {
            name: n.name.clone(),
            anonymous: n.anonymous,
            role: Role::Plain,
            kind: NodeKind::Transform {
                ops: self.lists[l].ops.clone(),
                child: NodeId::new(i),
            },
        })?;
        self.stops.insert((l, i), t);
        Some(NodeId::new(t))
    }

    fn add(&mut self, node: Node) -> Option<usize> {
        if self.added.len() >= self.budget {
            return self.fail(format!("it would copy more than {MAX_NEW_NODES} nodes"));
        }
        self.added.push(node);
        Some(self.g.nodes.len() + self.added.len() - 1)
    }

    /// Node `i`'s kind with list `l` moved below it: each child the node for `l` over it.
    fn copy_kind(&mut self, l: usize, i: usize) -> Option<NodeKind> {
        let mut kind = self.g.nodes[i].kind.clone();
        for c in kind.children_mut() {
            *c = self.below(l, c.index())?;
        }
        Some(kind)
    }
}

/// Why nonlinear T-node `n` of `g` is not sunk into the nonlinear T-nodes below it, in the
/// user's words (`None`: it would be).
pub fn obstacle(g: &Graph, n: NodeId) -> Option<String> {
    let facts = Facts::of(g);
    if facts.on_cycle[n.index()] {
        return Some("it is on a recursion itself".to_string());
    }
    let mut s = Sink::new(g, &facts, MAX_NEW_NODES);
    match s.run(n.index()) {
        Some(_) => None,
        None => s
            .why
            .or_else(|| Some("it is not a nonlinear transform".to_string())),
    }
}

/// Every use of node `from` (and the root) now uses `to`.
fn redirect(g: &mut Graph, from: usize, to: NodeId) {
    for node in &mut g.nodes {
        for c in node.kind.children_mut() {
            if c.index() == from {
                *c = to;
            }
        }
    }
    if g.root.index() == from {
        g.root = to;
    }
}
