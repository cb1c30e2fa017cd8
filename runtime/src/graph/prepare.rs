//! Preparing a graph: its tables built and its bounds cache filled (`prepared.rs`), then the
//! union chains found in that cache, each union's recursion level by level (`chain.rs` says
//! what a chain is).

use crate::error::Result;
use crate::geometry::bounds::Aabb;
use crate::geometry::transform;
use crate::graph::chain::*;
use crate::graph::prepared::{Options, Prepared, StateId};
use crate::graph::{CsgOp, Graph, NodeId, NodeKind};
use glam::{DAffine3, DVec3};
use rustc_hash::FxHashMap;

impl Prepared {
    /// Prepares `graph` at parameter values `values` (one per parameter).
    pub fn new(graph: &Graph, values: &[f64], options: Options) -> Result<Prepared> {
        let mut pre = Prepared::tables(graph, values, options)?;
        if pre.wants_chains() {
            let chains = find(&pre);
            pre.set_chains(chains);
        }
        Ok(pre)
    }
}

/// The chains of `pre`, whose bounds cache is filled.
fn find(pre: &Prepared) -> Chains {
    let g = pre.graph();
    let mut out = Chains {
        unions: vec![false; g.nodes.len()],
        ..Chains::default()
    };
    let mut parents = vec![vec![]; g.nodes.len()];
    for (i, node) in g.nodes.iter().enumerate() {
        for c in node.kind.children() {
            parents[c.index()].push(i);
        }
    }
    // A union recursing as a chain, and where none does, one written out wide.
    let wide = |u: usize| match &g.nodes[u].kind {
        NodeKind::Csg {
            op: CsgOp::Union,
            children,
        } if children.len() >= WIDE_UNION => Some(Step::WIDE),
        _ => None,
    };
    let steps: FxHashMap<usize, Step> = (0..g.nodes.len())
        .filter_map(|u| step_of(g, &parents, u).or_else(|| wide(u)).map(|s| (u, s)))
        .collect();
    if steps.is_empty() {
        return out;
    }
    // The states of each union that may recurse as a chain, in one pass over the cache.
    let mut states: FxHashMap<usize, Vec<StateId>> = FxHashMap::default();
    for s in pre.all_states() {
        let u = pre.state_node(s).index();
        if steps.contains_key(&u) {
            states.entry(u).or_default().push(s);
        }
    }
    let mut unions: Vec<usize> = states.keys().copied().collect();
    unions.sort_unstable();
    let mut parts = 0;
    for u in unions {
        let (step, states) = (&steps[&u], &states[&u]);
        let id = NodeId(u as u32);
        // The states some level above leads to: a chain starts at the others.
        let led_to: rustc_hash::FxHashSet<StateId> = states
            .iter()
            .filter_map(|&s| next_level(pre, step, id, s).map(|(_, _, next)| next))
            .collect();
        let step_index = out.steps.len() as u32;
        let mut used = false;
        // A chain's first levels, a wide union's every state.
        let min_levels = if step.rec == NO_WAY_BACK {
            1
        } else {
            MIN_LEVELS
        };
        for &head in states.iter().filter(|s| !led_to.contains(s)) {
            let room = MAX_PARTS - parts;
            let levels = (states.len(), min_levels);
            let Some(chain) = chain_from(pre, (step, step_index), id, head, levels, room) else {
                continue;
            };
            parts += chain.parts.len();
            out.by_head.insert(head, out.chains.len() as u32);
            out.chains.push(chain);
            used = true;
        }
        if used {
            out.steps.push(step.clone());
            out.unions[u] = true;
        }
    }
    out
}

/// The way back from union `u` to itself, when it recurses as a chain: exactly one path from
/// one child, through C-, S- (any branch) and T-nodes only, with at most one T-node.
fn step_of(g: &Graph, parents: &[Vec<usize>], u: usize) -> Option<Step> {
    let NodeKind::Csg {
        op: CsgOp::Union,
        children,
    } = &g.nodes[u].kind
    else {
        return None;
    };
    // The nodes that lead back to `u` through links (T-, C-, S- and material nodes) only: the
    // search for the way back looks at no other (a wide union's many parts cost nothing).
    let link = |n: usize| {
        matches!(
            g.nodes[n].kind,
            NodeKind::Transform { .. }
                | NodeKind::Calc { .. }
                | NodeKind::Select { .. }
                | NodeKind::Material { .. }
        )
    };
    let mut leads = rustc_hash::FxHashSet::default();
    let mut todo = vec![u];
    while let Some(n) = todo.pop() {
        for &p in &parents[n] {
            if p != u && link(p) && leads.insert(p) {
                if leads.len() > MAX_PATH_SEARCH {
                    return None;
                }
                todo.push(p);
            }
        }
    }
    let mut found: Option<(usize, Vec<usize>)> = None;
    let mut visited = 0;
    for (r, &c) in children.iter().enumerate() {
        if c.index() != u && !leads.contains(&c.index()) {
            continue;
        }
        // Depth-first over the paths from the child, each path without a repeated node.
        let mut path: Vec<usize> = vec![];
        let mut todo: Vec<(usize, usize)> = vec![(c.index(), 0)];
        while let Some((n, depth)) = todo.pop() {
            path.truncate(depth);
            visited += 1;
            if visited > MAX_PATH_SEARCH {
                return None;
            }
            if n == u {
                if found.is_some() {
                    return None;
                }
                found = Some((r, path.clone()));
                continue;
            }
            if path.contains(&n) || !leads.contains(&n) {
                continue;
            }
            let next: Vec<usize> = match &g.nodes[n].kind {
                NodeKind::Transform { child, .. }
                | NodeKind::Calc { child, .. }
                | NodeKind::Material { child, .. } => vec![child.index()],
                NodeKind::Select {
                    branches,
                    otherwise,
                } => branches
                    .iter()
                    .map(|b| b.1.index())
                    .chain([otherwise.index()])
                    .collect(),
                _ => continue,
            };
            path.push(n);
            for m in next.into_iter().rev() {
                todo.push((m, path.len()));
            }
        }
    }
    let (rec, path) = found?;
    let mut step = Step {
        rec,
        transform: None,
        calcs: vec![],
    };
    for n in path {
        match &g.nodes[n].kind {
            NodeKind::Transform { .. } if step.transform.is_none() => {
                step.transform = Some(NodeId(n as u32))
            }
            NodeKind::Calc { .. } => step.calcs.push(NodeId(n as u32)),
            NodeKind::Select { .. } => {}
            _ => return None,
        }
    }
    Some(step)
}

/// The next level below union `u`'s cached state `s`: the T-node's state on the way
/// (`UNCACHED` for none) with its map, and the union's state there.
fn next_level(
    pre: &Prepared,
    step: &Step,
    u: NodeId,
    s: StateId,
) -> Option<(StateId, Option<DAffine3>, StateId)> {
    if step.rec == NO_WAY_BACK {
        return None;
    }
    let e = pre.edge(s, step.rec)?;
    let (t_state, map, next) = match step.transform {
        Some(t) => {
            if !e.is_cached() || pre.state_node(e) != t {
                return None;
            }
            (e, pre.affine_way(t, e)?, pre.edge(e, 0)?)
        }
        None => (StateId::UNCACHED, None, e),
    };
    (next.is_cached() && pre.state_node(next) == u).then_some((t_state, map, next))
}

/// The chain from union `u`'s state `head`, when it has at least `fewest` levels (at most
/// `most`) and at most `room` parts.
fn chain_from(
    pre: &Prepared,
    (step, step_index): (&Step, u32),
    u: NodeId,
    head: StateId,
    (most, fewest): (usize, usize),
    room: usize,
) -> Option<Chain> {
    let NodeKind::Csg { children, .. } = &pre.graph().nodes[u.index()].kind else {
        return None;
    };
    let mut levels = vec![];
    let mut maps = vec![];
    let mut s = head;
    loop {
        match next_level(pre, step, u, s) {
            Some((transform, map, next)) if levels.len() < most => {
                levels.push(Level {
                    state: s,
                    transform,
                });
                maps.push(map);
                s = next;
            }
            _ => {
                levels.push(Level {
                    state: s,
                    transform: StateId::UNCACHED,
                });
                maps.push(None);
                break;
            }
        }
    }
    if levels.len() < fewest {
        return None;
    }
    // Each level's parts, with their boxes in the first level's frame.
    let mut parts = vec![];
    let mut boxes = vec![];
    let mut to_head = DAffine3::IDENTITY;
    // How much a tube's radius grows from the first level down to this one, as the maps'
    // `ray_to_local` grows it (kept a little above it, for the rounding of the product).
    let mut radius = 1.0;
    let last = levels.len() - 1;
    for (k, (level, map)) in levels.iter().zip(&maps).enumerate() {
        // A tube of radius `radius` here, around a box grown by it, maps back into a box
        // grown by this much (a cube's image lies in a ball √3 times its half-width, times
        // the map's stretch).
        let grow = radius * 3f64.sqrt() * transform::local_stretch(&to_head) * (1.0 + 1e-6);
        for i in 0..children.len() {
            if i == step.rec && k != last {
                continue;
            }
            let state = pre.edge(level.state, i)?;
            if !state.is_cached() {
                return None;
            }
            let b = pre.box_of(state);
            if b.is_empty() {
                // Never entered, as written.
                continue;
            }
            if parts.len() == room {
                return None;
            }
            parts.push(Part {
                state,
                level: u16::try_from(k).ok()?,
                child: u16::try_from(i).ok()?,
            });
            boxes.push((grown(&b.transformed(&to_head)), grow));
        }
        if let Some(m) = map {
            to_head *= m.inverse();
            radius *= transform::local_stretch(m) * (1.0 + 1e-12);
            if !to_head.is_finite() || !radius.is_finite() {
                return None;
            }
        }
    }
    if parts.is_empty() {
        return None;
    }
    let (parts, bvh) = hierarchy(parts, boxes);
    levels.shrink_to_fit();
    Some(Chain {
        step: step_index,
        levels,
        parts,
        bvh,
    })
}

/// A box grown by [`GROWTH`] of its reach: the hierarchy must skip only what the part's own
/// box test would.
fn grown(b: &Aabb) -> Aabb {
    if !b.is_finite() {
        return Aabb::EVERYTHING;
    }
    let reach = b.min.abs().max(b.max.abs()).max_element();
    let g = DVec3::splat(GROWTH * reach + f64::MIN_POSITIVE);
    Aabb::new(b.min - g, b.max + g)
}

/// A hierarchy over the parts: median splits along the widest spread of their centres. The
/// parts come back in the leaves' order.
fn hierarchy(parts: Vec<Part>, boxes: Vec<(Aabb, f64)>) -> (Vec<Part>, Vec<BvhNode>) {
    let centre = |b: &Aabb| {
        let c = (b.min + b.max) * 0.5;
        if c.is_finite() {
            c
        } else {
            DVec3::ZERO
        }
    };
    let mut order: Vec<(DVec3, (Aabb, f64), Part)> = boxes
        .into_iter()
        .zip(parts)
        .map(|(b, p)| (centre(&b.0), b, p))
        .collect();
    const UNSET: BvhNode = BvhNode {
        bounds: Box32 {
            min: [0.0; 3],
            max: [0.0; 3],
        },
        grow: 0.0,
        first: 0,
        count: 0,
    };
    let mut bvh = vec![UNSET];
    // (node, range of `order`): split until a range fits a leaf. Each split halves a range,
    // so the hierarchy is at most log₂ of the parts deep.
    let mut todo = vec![(0usize, 0usize, order.len())];
    while let Some((node, lo, hi)) = todo.pop() {
        let (bounds, grow) = order[lo..hi]
            .iter()
            .fold((Aabb::EMPTY, 0f64), |(acc, g), (_, (b, bg), _)| {
                (acc.union(b), g.max(*bg))
            });
        let (bounds, grow) = (Box32::of(&bounds), (grow as f32).next_up());
        if hi - lo <= LEAF_PARTS {
            bvh[node] = BvhNode {
                bounds,
                grow,
                first: lo as u32,
                count: (hi - lo) as u32,
            };
            continue;
        }
        let spread = order[lo..hi]
            .iter()
            .fold(Aabb::EMPTY, |mut acc, (c, _, _)| {
                acc.include(*c);
                acc
            });
        let d = spread.max - spread.min;
        let axis = if d.x >= d.y && d.x >= d.z {
            0
        } else if d.y >= d.z {
            1
        } else {
            2
        };
        let mid = lo + (hi - lo) / 2;
        order[lo..hi].select_nth_unstable_by(mid - lo, |a, b| a.0[axis].total_cmp(&b.0[axis]));
        let first = bvh.len();
        bvh.extend([UNSET, UNSET]);
        bvh[node] = BvhNode {
            bounds,
            grow,
            first: first as u32,
            count: 0,
        };
        todo.push((first, lo, mid));
        todo.push((first + 1, mid, hi));
    }
    (order.into_iter().map(|(_, _, p)| p).collect(), bvh)
}
