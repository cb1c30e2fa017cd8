//! Union chains: a recursion through a union, as L-system tools write it
//! (`if n > 0 { calc { n = n - 1 } -> union { part, transform [ … ] -> self } } else { … }`),
//! traced as a balanced hierarchy over its instances, with the graph below each instance.
//!
//! Traced as written, each level of such a chain is a union of its parts and the rest, and the
//! rest's box holds every level below it: a ray near the chain tests every level's boxes in
//! turn, as many as the chain is deep. Here the prepared graph finds each chain once, from its
//! cached states: the union's states level by level, the affine map from each level to the
//! next, and every level's parts (the union's other children, and at the last level the
//! recursive child, where the recursion ends). A bounding-volume hierarchy over the parts'
//! boxes, mapped into the chain's first frame, finds the parts a ray may meet, front to back.
//!
//! The pictures are those of the chain traced as written. A part is traced with the very ray,
//! parameter values and instance the walk down the chain gives it: the level's ray is the ray
//! of the level above through the same map, its parameters those above through the same C-node
//! assignments (evaluated per ray, as a walk does: a colour that no box depends on may differ
//! between two walks of the same states), its instance the same `hash` identity. Each level is
//! computed once per ray that reaches a part of it, and kept in the scratch for the parts after.
//! A part is entered where its own box, in its own frame, is entered, as the union would test
//! it; the hierarchy's boxes only skip, and are grown by far more than the rounding of the maps
//! that place them (and, for a curved ray's coarse chord, by as much as its tube grows on the
//! way down). Only the order in which parts are visited differs: where a part is curved, its
//! hit is refined within the range left when it is visited, so it may move by up to ε (3 pixels
//! of 76 800 by 1/255 on the natural conifer).
//!
//! A chain is traced so only where nothing else happens on the way from one level to the next:
//! a union's one child leads back to it through C-, S- and at most one affine T-node (no
//! material, no other union), with level of detail off and every path's depth proven. Anywhere
//! else, for tapered rays, and for a chain entered part way down, the union is traced as
//! written. Compiled code traces a chain the same way, its parts interpreted.

use crate::geometry::bounds::Aabb;
use crate::geometry::transform;
use crate::graph::prepared::{Prepared, StateId};
use crate::graph::{CsgOp, Graph, NodeId, NodeKind};
use glam::{DAffine3, DVec3};
use rustc_hash::FxHashMap;

/// The fewest levels a chain has before it is traced as a hierarchy: shorter ones cost little
/// as written.
pub const MIN_LEVELS: usize = 8;

/// The most parts all chains of a model may have together (about 100 bytes each with the
/// hierarchy: 27 MB at most); past it the chains found later are traced as written.
pub const MAX_PARTS: usize = 1 << 18;

/// The most nodes the search for a union's way back to itself visits (a chain's step is a few
/// nodes; a union with more in between is traced as written).
const MAX_PATH_SEARCH: usize = 256;

/// Parts per leaf of the hierarchy.
const LEAF_PARTS: usize = 4;

/// How far the hierarchy's boxes are grown, relative to their reach from the origin: the maps
/// that place them, composed level by level, round to about `levels × 1e-16` of it.
const GROWTH: f64 = 1e-9;

/// The deepest the hierarchy is (median splits of at most [`MAX_PARTS`] parts in leaves of
/// [`LEAF_PARTS`]: 17 levels), with room to spare: the traversal's stack, which holds at most
/// one node a level.
pub(crate) const MAX_HEIGHT: usize = 32;
const _: () = assert!(MAX_PARTS <= LEAF_PARTS << (MAX_HEIGHT - 2));

/// How a union's recursion passes from one level to the next: its child that leads back to it,
/// and the nodes on the way.
#[derive(Clone, Debug)]
pub(crate) struct Step {
    /// The union's child edge that leads back to it.
    pub(crate) rec: usize,
    /// The T-node on the way, if any.
    pub(crate) transform: Option<NodeId>,
    /// The C-nodes on the way, in order: their assignments give the next level's parameters.
    pub(crate) calcs: Vec<NodeId>,
}

/// One level of a chain: the union's state there, and the state of the T-node on the way to
/// the next level (`UNCACHED` where there is none, or at the last level), whose map the
/// traversal reads as it would there.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Level {
    pub(crate) state: StateId,
    pub(crate) transform: StateId,
}

/// A part of a chain: child `child` of the union at level `level`, in state `state`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Part {
    pub(crate) state: StateId,
    pub(crate) level: u16,
    pub(crate) child: u16,
}

/// A box of the hierarchy in single precision, rounded outwards: it only skips, so it may be
/// a little larger than the boxes it holds, never smaller. Half the bytes of an [`Aabb`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Box32 {
    pub(crate) min: [f32; 3],
    pub(crate) max: [f32; 3],
}

impl Box32 {
    fn of(b: &Aabb) -> Box32 {
        let down = |x: f64| {
            let f = x as f32;
            if f64::from(f) > x {
                f.next_down()
            } else {
                f
            }
        };
        let up = |x: f64| {
            let f = x as f32;
            if f64::from(f) < x {
                f.next_up()
            } else {
                f
            }
        };
        Box32 {
            min: b.min.to_array().map(down),
            max: b.max.to_array().map(up),
        }
    }

    /// The box, grown by `g` on every side.
    #[inline(always)]
    pub(crate) fn grown(&self, g: f64) -> Aabb {
        let v = |a: [f32; 3]| DVec3::new(a[0].into(), a[1].into(), a[2].into());
        Aabb::new(v(self.min) - g, v(self.max) + g)
    }
}

/// A node of the hierarchy: a box, and either `count` parts from `first` (a leaf) or, where
/// `count` is 0, two nodes from `first`. A coarse chord of a curved ray (a tube of radius `r`)
/// tests the box grown by `r × grow`: the most a tube's radius grows on the way down to a part
/// below, mapped back into the first level's frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BvhNode {
    pub(crate) bounds: Box32,
    pub(crate) grow: f32,
    pub(crate) first: u32,
    pub(crate) count: u32,
}

// What a node costs: 36 bytes, about one a part.
const _: () = assert!(std::mem::size_of::<BvhNode>() == 36);

/// One chain: the levels of a union's recursion from a state that no level above leads to.
#[derive(Debug)]
pub struct Chain {
    pub(crate) step: u32,
    pub(crate) levels: Vec<Level>,
    pub(crate) parts: Vec<Part>,
    pub(crate) bvh: Vec<BvhNode>,
}

/// The chains of a prepared graph, found once when it is built.
#[derive(Debug, Default)]
pub struct Chains {
    steps: Vec<Step>,
    /// Chains by the state of their first level.
    by_head: FxHashMap<StateId, u32>,
    chains: Vec<Chain>,
    /// Per node, whether it is a union that recurses as a chain (where to look at all).
    unions: Vec<bool>,
}

impl Chains {
    /// The chains of `pre`, whose bounds cache is filled.
    pub(crate) fn find(pre: &Prepared) -> Chains {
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
        let steps: FxHashMap<usize, Step> = (0..g.nodes.len())
            .filter_map(|u| step_of(g, &parents, u).map(|s| (u, s)))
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
            for &head in states.iter().filter(|s| !led_to.contains(s)) {
                let room = MAX_PARTS - parts;
                let Some(chain) = chain_from(pre, step, step_index, id, head, states.len(), room)
                else {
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

    /// The chain that starts at union `id` in `state`, if any.
    #[inline(always)]
    pub fn at(&self, id: NodeId, state: StateId) -> Option<&Chain> {
        if !self.unions.get(id.index()).copied().unwrap_or(false) {
            return None;
        }
        self.by_head.get(&state).map(|&c| &self.chains[c as usize])
    }

    /// Whether the recursions through union `id` are traced as hierarchies (where they are
    /// long enough, and met from their first level).
    pub fn balances(&self, id: NodeId) -> bool {
        self.unions.get(id.index()).copied().unwrap_or(false)
    }

    /// Chains found, and their parts.
    pub fn counts(&self) -> (usize, usize) {
        (
            self.chains.len(),
            self.chains.iter().map(|c| c.parts.len()).sum(),
        )
    }

    /// Bytes kept.
    pub fn bytes(&self) -> usize {
        self.chains
            .iter()
            .map(|c| {
                std::mem::size_of::<Chain>()
                    + c.levels.len() * std::mem::size_of::<Level>()
                    + c.parts.len() * std::mem::size_of::<Part>()
                    + c.bvh.len() * std::mem::size_of::<BvhNode>()
            })
            .sum::<usize>()
            + self.by_head.len() * (std::mem::size_of::<(StateId, u32)>() + 8)
            + self.unions.len()
    }

    pub(crate) fn step(&self, chain: &Chain) -> &Step {
        &self.steps[chain.step as usize]
    }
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

/// How a ray passes a T-node in a state, as the traversal's: `Some(None)` unchanged,
/// `Some(Some(map))` through an affine map, `None` curved.
fn affine_way(pre: &Prepared, t: NodeId, state: StateId) -> Option<Option<DAffine3>> {
    if let Some(m) = pre.fixed_map(t) {
        return Some(Some(*m));
    }
    if pre.is_identity(state) {
        return Some(None);
    }
    pre.state_map(state).map(Some)
}

/// The next level below union `u`'s cached state `s`: the T-node's state on the way
/// (`UNCACHED` for none) with its map, and the union's state there.
fn next_level(
    pre: &Prepared,
    step: &Step,
    u: NodeId,
    s: StateId,
) -> Option<(StateId, Option<DAffine3>, StateId)> {
    let e = pre.edge(s, step.rec)?;
    let (t_state, map, next) = match step.transform {
        Some(t) => {
            if !e.is_cached() || pre.state_node(e) != t {
                return None;
            }
            (e, affine_way(pre, t, e)?, pre.edge(e, 0)?)
        }
        None => (StateId::UNCACHED, None, e),
    };
    (next.is_cached() && pre.state_node(next) == u).then_some((t_state, map, next))
}

/// The map of level `level`'s T-node into the next level, as the traversal reads it (`None`:
/// none, or the identity).
#[inline(always)]
pub(crate) fn map_of(pre: &Prepared, step: &Step, level: &Level) -> Option<DAffine3> {
    let t = step.transform?;
    if !level.transform.is_cached() {
        return None;
    }
    affine_way(pre, t, level.transform).flatten()
}

/// The chain from union `u`'s state `head`, when it has at least [`MIN_LEVELS`] levels (at
/// most `most`) and at most `room` parts.
fn chain_from(
    pre: &Prepared,
    step: &Step,
    step_index: u32,
    u: NodeId,
    head: StateId,
    most: usize,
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
    if levels.len() < MIN_LEVELS {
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
