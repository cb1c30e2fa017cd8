//! A graph prepared for rendering (paper §5.1), shared by the interpreter and by
//! compiled models: the folded graph, each node's fixed parts (constant maps, shapes and
//! materials, computed once here and not per ray), and the bounds cache.
//!
//! The cache holds a box for every reachable (node, parameter state) pair, keyed only on the
//! parameters the node's geometry reads, up to a cap. It is filled by one depth-first walk when
//! the model is built; that walk also checks every reachable instance's arguments (a negative
//! radius, a NaN, a singular transform) and proves that the recursion terminates, so bad
//! models fail before rendering, with the node and the parameter values named. Each cached
//! state lists its children's states, and rays carry their state index down the graph, so a
//! child's box is two array reads.

use crate::error::{Error, GraphError, Result};
use crate::expr::{child_instance, Env, ParamId, ParamSet};
use crate::geometry::bounds::Aabb;
use crate::geometry::material::{shade_from, Shade};
use crate::geometry::primitive::{Shape, ShapeKind};
use crate::geometry::transform::{AffineMap, MapFacts};
use crate::graph::chain::{Chain, Chains};
use crate::graph::depth::{bounds_stack, DEPTH_LIMIT};
pub use crate::graph::options::Options;
use crate::graph::packed_maps::StateMaps;
use crate::graph::past_cap::{PastCap, PastCapWalk};
mod fill;

pub use crate::graph::state::StateId;
use crate::graph::stats::{ModelMemory, TraversalStats};
use crate::graph::{CsgOp, Graph, NodeId, NodeKind, Role};
use glam::DAffine3;
use nlcsg_lang::number::short;
use nlcsg_lang::program::Evaluate;
use rustc_hash::{FxHashMap, FxHashSet};
use smallvec::SmallVec;

/// Groups of states past the cap kept (see [`crate::graph::past_cap`]), per state the cache
/// may hold.
const GROUPS_PER_CACHED: f64 = 0.25;

/// The bits of a state's node (`State::node`); its flags are above them.
const NODE_BITS: u32 = 24;

/// The most nodes a prepared graph may have: a state keeps its node in [`NODE_BITS`] bits
/// (and a state past the cap holds a slot in 31 bits, one per node and one per group, no more
/// groups than the cap has states).
const MAX_NODES: usize = (1 << NODE_BITS) - 1;
const _: () = assert!(MAX_NODES <= (StateId::PAST_CAP / 2) as usize);

/// How many states past the cap the build walks, per state the cache may hold: every one of
/// them has its arguments checked and its box added to its node's and group's. The walk
/// remembers each (a key and a box, about 200 bytes with the table's slack) until it ends, so
/// that a state met again is not walked again: `examples/twig.rs` at depth 11, 577 k states
/// past the default cap, peaks at 179 MB while it is built (53 MB at depth 10). A model with
/// more states is an error.
const WALK_PER_CACHED: usize = 16;

/// The fewest states past the cap the build walks, whatever the cap (a cap of a few states
/// is for tests and measurements, not a limit on the model).
const MIN_WALK: usize = 1 << 16;

/// No fixed part of a node (`NodeInfo`'s indices).
const NONE: u32 = u32::MAX;

/// No map in a state (a T-node state's map word, `State::first_link`).
const NO_MAP: u32 = u32::MAX;

/// A (node, values of the parameters its geometry reads) pair, and its instance when its
/// geometry reads `hash`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct StateKey {
    node: u32,
    vals: SmallVec<[u64; 3]>,
}

/// Per-node facts computed once from the graph.
struct NodeInfo {
    /// Parameters the subgraph's geometry reads, in index order: `Prepared::reads[reads..]`,
    /// `reads_len` of them (an index, not a list per node: 24 bytes a node, not 48).
    reads: u32,
    reads_len: u16,
    reads_instance: bool,
    /// The fused map of a T-node whose list is constant: its index in `fixed_maps`.
    fixed_map: u32,
    /// The shape of a primitive whose arguments are constant: its index in `fixed_shapes`.
    fixed_shape: u32,
    /// The material of a material node whose colour and finish are constant: its index in
    /// `fixed_shades`. (Indices keep this small: a few bytes a node, not the largest value.)
    fixed_shade: u32,
    /// A C-, S- or material node: its box is its (chosen) child's, so it has no state of its
    /// own. Its state is its child's; traversals pass the state they hold straight down.
    transparent: bool,
    /// An S-node with a terminal branch: its index in `lod_selects`.
    lod: u32,
}

// What a node's facts cost.
const _: () = assert!(std::mem::size_of::<NodeInfo>() == 24);

/// Level of detail at an S-node (see [`crate::graph::lod`]).
struct LodSelect {
    /// Where its recursion ends: the target of its terminal branch.
    terminal: NodeId,
    /// For each branch (`otherwise` last), whether it recurses.
    recursing: SmallVec<[bool; 4]>,
    /// The terminal branch's one state, when it reads no parameter and the cache has it
    /// (else `UNCACHED`): found without the index of states by key, which is dropped when
    /// nothing was left out.
    state: StateId,
    /// A `detail` node's coarse body: the build walks it beside the full one, every path
    /// below it within the depth limit.
    walked: bool,
}

/// One cached (node, parameter state): its box, its node and flags, and where its links are:
/// its children's states, and after a T-node's one child the word that names its map. What a
/// T-node adds is that word, not a field in every state: 56 bytes a state, not 64.
#[derive(Clone, Copy, Debug)]
struct State {
    bounds: Aabb,
    /// The node in the low [`NODE_BITS`] bits; above them `MAPPED`, `CURVED`, `keeps`
    /// (3 bits) and `tapers` (3 bits).
    node: u32,
    /// Children's states are `links[first_link..]`, one per child edge of the node (an S-node
    /// has one: the branch this state takes). A T-node's child is followed by its map word:
    /// where its map is affine in this state (its list reads parameters, or its nonlinear part
    /// is the identity here), `maps[map]`, fused once, or `IDENTITY_MAP` when that map is the
    /// identity; a curved one's, `warps[map]`, evaluated once, when its profiles are linear;
    /// `NO_MAP` otherwise.
    first_link: u32,
}

// What a state costs.
const _: () = assert!(std::mem::size_of::<State>() == 56);

/// A T-node's state: its child is followed by its map word.
const MAPPED: u32 = 1 << NODE_BITS;
/// A T-node whose list is nonlinear, and not the identity, in this state.
const CURVED: u32 = 1 << (NODE_BITS + 1);
const KEEPS_SHIFT: u32 = NODE_BITS + 2;
const TAPERS_SHIFT: u32 = NODE_BITS + 5;
const _: () = assert!(crate::graph::options::MAX_TAPERS < 8 && TAPERS_SHIFT + 3 == 32);

impl State {
    fn node(&self) -> u32 {
        self.node & ((1 << NODE_BITS) - 1)
    }

    fn curved(&self) -> bool {
        self.node & CURVED != 0
    }

    /// The axes (bit `a` for axis `a`) that every affine map in this state's subtree keeps
    /// apart from the other two, where the subtree is all cached, unions, primitives and such
    /// maps: a ray through a linear taper about such an axis stays in closed form all the way
    /// down (`trace::tapered`). A nested linear taper about such an axis, all its
    /// stages keeping it, counts as such a map: the ray follows it in closed form too.
    fn keeps(&self) -> u8 {
        ((self.node >> KEEPS_SHIFT) & 0b111) as u8
    }

    /// Where `keeps` is not 0: the most nested linear tapers on a path down the subtree
    /// (this state's own included), fewer than [`crate::graph::options::MAX_TAPERS`].
    fn tapers(&self) -> u8 {
        (self.node >> TAPERS_SHIFT) as u8
    }
}

/// A state map that is the identity: rays pass through unchanged.
const IDENTITY_MAP: u32 = u32::MAX - 1;

pub struct Prepared {
    graph: Graph,
    values: Vec<f64>,
    info: Vec<NodeInfo>,
    /// The parameters each node's geometry reads, node after node (`NodeInfo::reads`).
    reads: Vec<ParamId>,
    /// The parent → child halves of the constant T-nodes' fused maps.
    fixed_maps: Vec<DAffine3>,
    /// Of each fixed map, what a tube query asks of it (see [`MapFacts`]), computed once.
    fixed_map_facts: Vec<MapFacts>,
    fixed_shapes: Vec<Shape>,
    fixed_shades: Vec<Shade>,
    states: Vec<State>,
    /// Children's states (as `StateId`s) and T-nodes' map words (see `State::first_link`).
    links: Vec<u32>,
    /// The parent → child halves of the states' affine maps (all that tracing uses).
    maps: StateMaps,
    /// The evaluated lists of curved states whose profiles are all linear (a T-node state's
    /// map word, `State::first_link`).
    warps: Vec<crate::warp::CachedWarp>,
    /// The same states by key, for finding a state again below a state that was not cached.
    index: FxHashMap<StateKey, StateId>,
    /// Boxes for the states past the cap (empty when none is).
    past_cap: PastCap<StateKey>,
    /// States the build walked past the cap (bounded per node, found again by key).
    past_cap_states: usize,
    root_state: StateId,
    root_bounds: Aabb,
    /// Every path from the root is cached and shorter than the depth limit.
    depth_proven: bool,
    lod_selects: Vec<LodSelect>,
    /// The states of `detail` nodes' coarse bodies by key, which level of detail looks up
    /// (the index of all states is dropped when every one is cached).
    coarse_states: FxHashMap<StateKey, StateId>,
    /// As `depth_proven`, also where level of detail ends recursions at terminal branches.
    lod_proven: bool,
    /// The graph has no cycle: its paths are as long as its chains, not its recursions.
    acyclic: bool,
    /// The union chains traced as hierarchies (none unless `depth_proven`), and whether there
    /// are any (one field read where a union is visited, even unoptimized).
    chains: Chains,
    has_chains: bool,
    options: Options,
}

fn env(params: &[f64], instance: u64) -> Env<'_> {
    Env::new(params, instance)
}

/// A material node's shade in a state (`None` when a colour is not finite), from its colour
/// and its finish (3 and 5 values).
pub fn eval_shade<E: Evaluate>(color: &[E], finish: &[E], env: &Env) -> Option<Shade> {
    shade_from(
        std::array::from_fn(|i| color[i].eval(env)),
        std::array::from_fn(|i| finish[i].eval(env)),
    )
}

/// Why a material node has no shade in a state (its colour or a finish field).
fn shade_violation(spec: &crate::graph::MaterialSpec, env: &Env) -> String {
    let color = spec
        .color
        .iter()
        .enumerate()
        .find_map(|(i, e)| nlcsg_lang::vocab::color_violation(i, e.eval(env)));
    color
        .or_else(|| {
            spec.finish
                .iter()
                .enumerate()
                .find_map(|(i, e)| nlcsg_lang::vocab::Finish::violation(i, e.eval(env)))
        })
        .unwrap_or_else(|| "the material is invalid".into())
}

/// A primitive's shape in a state.
pub fn eval_shape<E: Evaluate>(kind: ShapeKind, args: &[E], env: &Env) -> Result<Shape, String> {
    let mut v = [0.0; 6];
    for (slot, a) in v.iter_mut().zip(args) {
        *slot = a.eval(env);
    }
    Shape::from_args(kind, &v[..args.len().min(6)]).map_err(|e| e.0)
}

impl Prepared {
    /// The prepared graph of `graph` at parameter values `values` (one per parameter), its
    /// bounds cache filled, before its union chains are found (`Prepared::new` does both).
    pub(crate) fn tables(graph: &Graph, values: &[f64], options: Options) -> Result<Prepared> {
        graph.validate()?;
        if graph.nodes.len() > MAX_NODES {
            return Err(Error::Graph(GraphError::InvalidGraph {
                node: None,
                message: format!("{} nodes, more than {MAX_NODES}", graph.nodes.len()),
            }));
        }
        if options.max_depth > DEPTH_LIMIT {
            return Err(Error::Graph(GraphError::InvalidGraph {
                node: None,
                message: format!(
                    "a depth limit of {} nodes is more than the {DEPTH_LIMIT} a path may have",
                    options.max_depth
                ),
            }));
        }
        if values.len() != graph.params.len() {
            return Err(Error::Graph(GraphError::InvalidGraph {
                node: None,
                message: format!(
                    "{} parameter values for {} parameters",
                    values.len(),
                    graph.params.len()
                ),
            }));
        }
        if let Some((p, v)) = graph
            .params
            .iter()
            .zip(values)
            .find(|(_, v)| !v.is_finite())
        {
            return Err(Error::Graph(GraphError::InvalidParameter {
                name: p.name.clone(),
                message: format!("{v} is not a finite number"),
            }));
        }
        let graph = if options.precompute {
            crate::graph::folded(graph)
        } else {
            graph.clone()
        };
        // Without cycles a path visits each node at most once: the depth limit, meant for
        // recursion, must not refuse a long acyclic chain (up to the stacks' limit).
        let mut options = options;
        let acyclic =
            nlcsg_lang::cycles::cycle_without_select(graph.nodes.len(), |i| graph.child_indices(i))
                .is_none();
        if acyclic {
            let nodes = u32::try_from(graph.nodes.len()).unwrap_or(u32::MAX);
            options.max_depth = options
                .max_depth
                .max(nodes.saturating_add(1))
                .min(DEPTH_LIMIT);
        }
        let reads = graph.geometry_reads();
        let no_params = Env::empty();
        let mut info = Vec::with_capacity(graph.nodes.len());
        let mut all_reads = vec![];
        let (mut fixed_maps, mut fixed_shapes, mut fixed_shades) = (vec![], vec![], vec![]);
        for (node, r) in graph.nodes.iter().zip(&reads) {
            let invalid = |message: String| Error::InvalidNode {
                node: node.name.clone(),
                message,
            };
            // (At most `MAX_PARAMS`, 62, a node: its count fits 16 bits.)
            let start = u32::try_from(all_reads.len())
                .map_err(|_| invalid("the graph reads too many parameters".into()))?;
            all_reads.extend(r.params());
            let mut i = NodeInfo {
                reads: start,
                reads_len: (all_reads.len() - start as usize) as u16,
                reads_instance: r.reads_instance(),
                fixed_map: NONE,
                fixed_shape: NONE,
                fixed_shade: NONE,
                transparent: matches!(
                    node.kind,
                    NodeKind::Calc { .. } | NodeKind::Select { .. } | NodeKind::Material { .. }
                ),
                lod: NONE,
            };
            match &node.kind {
                _ if !options.precompute => {}
                NodeKind::Transform { ops, .. } if node.kind.is_fixed_transform() => {
                    let m = AffineMap::fuse(ops, &no_params).map_err(|e| invalid(e.0))?;
                    fixed_maps.push(m.local_from_parent);
                    i.fixed_map = fixed_maps.len() as u32 - 1;
                }
                NodeKind::Primitive { shape, args }
                    if args.iter().all(|a| a.read_set().is_empty()) =>
                {
                    fixed_shapes.push(eval_shape(*shape, args, &no_params).map_err(invalid)?);
                    i.fixed_shape = fixed_shapes.len() as u32 - 1;
                }
                NodeKind::Material { spec, .. }
                    if spec.exprs().all(|c| c.read_set().is_empty()) =>
                {
                    fixed_shades.push(
                        eval_shade(&spec.color, &spec.finish, &no_params)
                            .ok_or_else(|| invalid(shade_violation(spec, &no_params)))?,
                    );
                    i.fixed_shade = fixed_shades.len() as u32 - 1;
                }
                _ => {}
            }
            info.push(i);
        }
        let lod_selects = lod_selects(&graph, &mut info);
        let mut pre = Prepared {
            graph,
            values: values.to_vec(),
            info,
            reads: all_reads,
            fixed_map_facts: fixed_maps.iter().map(MapFacts::of).collect(),
            fixed_maps,
            fixed_shapes,
            fixed_shades,
            states: vec![],
            links: vec![],
            maps: StateMaps::default(),
            warps: vec![],
            index: FxHashMap::default(),
            past_cap: PastCap::default(),
            past_cap_states: 0,
            root_state: StateId::UNCACHED,
            root_bounds: Aabb::EVERYTHING,
            depth_proven: false,
            lod_selects,
            coarse_states: FxHashMap::default(),
            lod_proven: false,
            acyclic,
            chains: Chains::default(),
            has_chains: false,
            options,
        };
        pre.fill_bounds_cache()?;
        let longest = pre.longest_path();
        pre.depth_proven = longest.is_some_and(|h| h <= pre.options.max_depth);
        pre.lod_proven = match (longest, pre.terminal_height()) {
            (Some(h), Some(t)) => h + t <= pre.options.max_depth,
            _ => false,
        };
        Ok(pre)
    }

    /// Whether union chains (and wide unions' hierarchies) are looked for: only where every
    /// path's depth is proven and the option is on.
    pub(crate) fn wants_chains(&self) -> bool {
        self.depth_proven && self.options.chains
    }

    pub(crate) fn set_chains(&mut self, chains: Chains) {
        self.has_chains = chains.counts().0 > 0;
        self.chains = chains;
    }

    /// How a ray passes T-node `t` in `state`, as the traversal's: `Some(None)` unchanged,
    /// `Some(Some(map))` through an affine map, `None` curved.
    pub(crate) fn affine_way(&self, t: NodeId, state: StateId) -> Option<Option<DAffine3>> {
        if let Some(m) = self.fixed_map(t) {
            return Some(Some(*m));
        }
        if self.is_identity(state) {
            return Some(None);
        }
        self.state_map(state).map(Some)
    }

    /// The most nodes on a path below a terminal branch, or `None` when one reaches an S-node
    /// (then a recursion the build did not walk may begin there). A `detail` node's coarse
    /// body counts for nothing here: the build walked it, within the limit.
    fn terminal_height(&self) -> Option<u32> {
        let g = &self.graph;
        // Heights by an explicit post-order walk (paths may be thousands of nodes long):
        // `None` below an S-node, else one more than the highest child.
        let mut memo: FxHashMap<usize, Option<u32>> = FxHashMap::default();
        let mut most = 0;
        for l in self.lod_selects.iter().filter(|l| !l.walked) {
            let mut stack = vec![(l.terminal.index(), false)];
            while let Some((i, expanded)) = stack.pop() {
                if memo.contains_key(&i) {
                    continue;
                }
                let kind = &g.nodes[i].kind;
                if matches!(kind, NodeKind::Select { .. }) {
                    memo.insert(i, None);
                } else if expanded {
                    let mut h = Some(0);
                    for c in kind.children() {
                        h = h.zip(memo[&c.index()]).map(|(a, b)| a.max(b));
                    }
                    memo.insert(i, h.map(|h| h + 1));
                } else {
                    stack.push((i, true));
                    stack.extend(kind.children().iter().map(|c| (c.index(), false)));
                }
            }
            most = most.max(memo[&l.terminal.index()]?);
        }
        Some(most)
    }

    /// The states of node `id` the bounds cache holds (its instances that differ in what its
    /// subtree reads).
    pub fn states_of(&self, id: NodeId) -> Vec<StateId> {
        (0..self.states.len())
            .filter(|&i| self.states[i].node() == id.0)
            .map(StateId::new)
            .collect()
    }

    /// Every cached state.
    pub(crate) fn all_states(&self) -> impl Iterator<Item = StateId> {
        (0..self.states.len()).map(StateId::new)
    }

    /// How many child links a cached state has (its node's children; one for an S-node's).
    pub(crate) fn state_children(&self, state: StateId) -> usize {
        let node = &self.graph.nodes[self.state_node(state).index()];
        match node.kind {
            NodeKind::Select { .. } => 1,
            _ => node.kind.children().len(),
        }
    }

    /// The folded graph.
    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// The parameter values at the root.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    pub fn options(&self) -> Options {
        self.options
    }

    #[inline]
    pub fn max_depth(&self) -> u32 {
        self.options.max_depth
    }

    /// Whether every path a ray can take from the root is in the cache and no longer than the
    /// depth limit: then the recursion guard can never fire, and traversals may leave it out.
    #[inline]
    pub fn depth_proven(&self) -> bool {
        self.depth_proven
    }

    /// The most nodes on a path from the root through cached states, or `None` when a path
    /// leaves the cache. States are stored children first, so one pass suffices.
    fn longest_path(&self) -> Option<u32> {
        if !self.root_state.is_cached() {
            return None;
        }
        let mut height: Vec<u32> = Vec::with_capacity(self.states.len());
        for (i, s) in self.states.iter().enumerate() {
            let n = self.graph.nodes[s.node() as usize].kind.children().len();
            let n = match self.graph.nodes[s.node() as usize].kind {
                NodeKind::Select { .. } => 1,
                _ => n,
            };
            let mut h = 0;
            for e in (0..n).map(|k| self.link(s, k)) {
                if !e.is_cached() || e.index() >= i {
                    return None;
                }
                h = h.max(height[e.index()]);
            }
            height.push(h + 1);
        }
        Some(height[self.root_state.index()])
    }

    /// The state of child edge `k` (node `child`) below `state`: read from the cache, or looked
    /// up by key below a state that is not cached (`params` is asked for only then).
    #[inline(always)]
    pub fn child_state<P: AsRef<[f64]>>(
        &self,
        state: StateId,
        k: usize,
        child: NodeId,
        instance: u64,
        stats: &mut TraversalStats,
        params: impl FnOnce() -> P,
    ) -> StateId {
        match self.edge(state, k) {
            Some(s) => s,
            None => self.find_state(child, params().as_ref(), instance, stats),
        }
    }

    /// Level of detail at S-node `id` having taken branch `branch` (`otherwise` last): where its
    /// recursion ends, when that branch recurses and the node has a terminal branch.
    #[inline(always)]
    pub fn lod_terminal(&self, id: NodeId, branch: usize) -> Option<NodeId> {
        let l = self.lod_selects.get(self.info[id.index()].lod as usize)?;
        l.recursing
            .get(branch)
            .copied()
            .unwrap_or(false)
            .then_some(l.terminal)
    }

    /// Whether traversals may leave the depth guard out when level of detail is on (see
    /// [`Prepared::depth_proven`]).
    #[inline]
    pub fn lod_proven(&self) -> bool {
        self.lod_proven
    }

    /// The state of terminal branch `id` taken by level of detail, looked up by key (the build
    /// walked the branch the S-node chose there, not this one): `UNCACHED` when it is not in
    /// the cache, which is not counted as a miss.
    pub fn terminal_state(&self, id: NodeId, params: &[f64], instance: u64) -> StateId {
        let key = self.key(id, params, instance);
        match self
            .coarse_states
            .get(&key)
            .or_else(|| self.index.get(&key))
        {
            Some(&s) => s,
            None => self
                .lod_selects
                .iter()
                .find(|l| l.terminal == id)
                .map_or(StateId::UNCACHED, |l| l.state),
        }
    }

    /// The state of the child of transparent node `child`'s parent, a C-, S- or material node
    /// in `state`: the same state where it is cached (such a node has none of its own), else
    /// looked up by the child's key.
    #[inline(always)]
    pub fn pass_state<P: AsRef<[f64]>>(
        &self,
        state: StateId,
        child: NodeId,
        instance: u64,
        stats: &mut TraversalStats,
        params: impl FnOnce() -> P,
    ) -> StateId {
        if state.is_cached() {
            state
        } else {
            self.find_state(child, params().as_ref(), instance, stats)
        }
    }

    /// The union chain that starts at union `id` in `state`, if it is traced as a hierarchy.
    #[inline(always)]
    pub fn chain(&self, id: NodeId, state: StateId) -> Option<&Chain> {
        if !self.has_chains {
            return None;
        }
        self.chains.at(id, state)
    }

    /// The union chains traced as hierarchies.
    #[inline]
    pub fn chains(&self) -> &Chains {
        &self.chains
    }

    #[inline]
    pub fn root_state(&self) -> StateId {
        self.root_state
    }

    #[inline]
    pub fn root_bounds(&self) -> Aabb {
        self.root_bounds
    }

    /// The fused map of a T-node whose list is constant, by its parent → child half.
    #[inline]
    pub fn fixed_map(&self, id: NodeId) -> Option<&DAffine3> {
        self.fixed_maps
            .get(self.info[id.index()].fixed_map as usize)
    }

    /// As [`Prepared::fixed_map`], with its [`MapFacts`].
    #[inline]
    pub(crate) fn fixed_map_and_facts(&self, id: NodeId) -> Option<(&DAffine3, MapFacts)> {
        let i = self.info[id.index()].fixed_map as usize;
        Some((self.fixed_maps.get(i)?, self.fixed_map_facts[i]))
    }

    /// The shape of a primitive whose arguments are constant.
    #[inline]
    pub fn fixed_shape(&self, id: NodeId) -> Option<Shape> {
        self.fixed_shapes
            .get(self.info[id.index()].fixed_shape as usize)
            .copied()
    }

    /// The material of a material node whose colour is constant.
    #[inline]
    pub fn fixed_shade(&self, id: NodeId) -> Option<Shade> {
        self.fixed_shades
            .get(self.info[id.index()].fixed_shade as usize)
            .copied()
    }

    /// The box of a state: its own when cached; past the cap, the box of every state of its
    /// node that the build walked (so it holds for this one); everything for a state nothing is
    /// known of.
    #[inline]
    pub fn box_of(&self, state: StateId) -> Aabb {
        if state.is_cached() {
            self.states[state.index()].bounds
        } else {
            match state.past_cap_slot() {
                Some(n) => self.past_cap.box_of(n),
                None => Aabb::EVERYTHING,
            }
        }
    }

    /// The fused affine map of a T-node in a cached state, when it is affine there (see
    /// `State`): parameter-dependent lists are fused once per state, and a nonlinear list
    /// whose profiles are the identity at these values costs what an affine one costs.
    #[inline(always)]
    pub fn state_map(&self, state: StateId) -> Option<DAffine3> {
        if !state.is_cached() {
            return None;
        }
        let s = &self.states[state.index()];
        if s.curved() {
            return None;
        }
        match self.map_word(s) {
            NO_MAP => None,
            IDENTITY_MAP => Some(DAffine3::IDENTITY),
            m => Some(self.maps.get(m)),
        }
    }

    /// The evaluated list of a curved state, when the cache keeps it (its profiles are linear).
    #[inline]
    pub fn state_warp(&self, state: StateId) -> Option<&crate::warp::CachedWarp> {
        if !state.is_cached() {
            return None;
        }
        let s = &self.states[state.index()];
        if !s.curved() {
            return None;
        }
        let m = self.map_word(s);
        (m != NO_MAP).then(|| &self.warps[m as usize])
    }

    /// Whether a T-node's state maps rays to themselves (a taper of 0, a twist of 0 and no
    /// affine part): traversal passes the ray straight to the child, so such a T-node costs
    /// one state lookup.
    #[inline]
    pub fn is_identity(&self, state: StateId) -> bool {
        state.is_cached() && {
            let s = &self.states[state.index()];
            !s.curved() && self.map_word(s) == IDENTITY_MAP
        }
    }

    /// Whether every affine map in a state's subtree keeps `axis` apart, the subtree being
    /// all cached, unions, primitives and such maps (see `trace::tapered`).
    #[inline]
    pub(crate) fn keeps_axis(&self, state: StateId, axis: usize) -> bool {
        state.is_cached() && self.states[state.index()].keeps() & (1 << axis) != 0
    }

    /// Whether a T-node traces curved rays in a cached state (`None` beyond the cache).
    #[inline]
    pub fn is_curved(&self, state: StateId) -> Option<bool> {
        state
            .is_cached()
            .then(|| self.states[state.index()].curved())
    }

    /// The node of a cached state (`state` must be cached).
    #[inline]
    pub(crate) fn state_node(&self, state: StateId) -> NodeId {
        NodeId(self.states[state.index()].node())
    }

    /// The state of child edge `k` below a cached state (`state` must be cached).
    #[inline]
    pub(crate) fn edge_of(&self, state: StateId, k: usize) -> StateId {
        self.link(&self.states[state.index()], k)
    }

    /// Link `k` of a state as a child's state.
    #[inline]
    fn link(&self, s: &State, k: usize) -> StateId {
        StateId(self.links[s.first_link as usize + k])
    }

    /// The map word of a T-node's state (`State::first_link`); `NO_MAP` for other states.
    #[inline]
    fn map_word(&self, s: &State) -> u32 {
        if s.node & MAPPED == 0 {
            return NO_MAP;
        }
        self.links[s.first_link as usize + 1]
    }

    /// The box of a cached state (`state` must be cached), by reference.
    #[inline]
    pub(crate) fn bounds_of(&self, state: StateId) -> &Aabb {
        &self.states[state.index()].bounds
    }

    /// How curved rays are refined, as the model was built: the default of its renders, each
    /// of which may set its own (`RenderSettings::refine`; the traversal asks
    /// `Scratch::refining`).
    pub fn refine(&self) -> &crate::graph::options::Refine {
        &self.options.refine
    }

    /// The state of child edge `k` below `state`, when `state` is cached.
    #[inline]
    pub fn edge(&self, state: StateId, k: usize) -> Option<StateId> {
        state.is_cached().then(|| self.edge_of(state, k))
    }

    /// The state of node `id` at `params` and `instance`, looked up by key (below a state that
    /// was not cached); a miss is counted.
    pub fn find_state(
        &self,
        id: NodeId,
        params: &[f64],
        instance: u64,
        stats: &mut TraversalStats,
    ) -> StateId {
        let key = self.key(id, params, instance);
        match self.index.get(&key) {
            Some(&i) => i,
            None if self.past_cap.is_empty() => StateId::UNCACHED,
            None => {
                stats.bounds_misses += 1;
                StateId::past_cap(self.past_cap.slot(id, &self.group(key)))
            }
        }
    }

    /// The cached box of node `id` (in the frame its output lives in) for a parameter state and
    /// instance identity; `None` when that state was not cached.
    pub fn state_bounds(&self, id: NodeId, params: &[f64], instance: u64) -> Option<Aabb> {
        if self.index.is_empty() && self.root_state.is_cached() {
            // Everything is cached and the index was dropped: walk that state again (the same
            // computation, so the same box).
            let (r, walk) = self.walk_from(id, params, instance).ok()?;
            return r
                .ok()
                .filter(|s| s.is_cached())
                .map(|s| walk.states[s.index()].bounds);
        }
        self.index
            .get(&self.key(id, params, instance))
            .map(|&i| self.states[i.index()].bounds)
    }

    pub fn memory(&self) -> ModelMemory {
        let index_entry = std::mem::size_of::<StateKey>() + std::mem::size_of::<StateId>() + 8;
        ModelMemory {
            graph_bytes: self.graph.heap_bytes()
                + self.info.len() * std::mem::size_of::<NodeInfo>()
                + self.reads.len() * std::mem::size_of::<ParamId>()
                + self.fixed_maps.len()
                    * (std::mem::size_of::<DAffine3>() + std::mem::size_of::<MapFacts>())
                + self.fixed_shapes.len() * std::mem::size_of::<Shape>()
                + self.fixed_shades.len() * std::mem::size_of::<Shade>()
                + self.lod_selects.len() * std::mem::size_of::<LodSelect>()
                + self.values.len() * 8,
            cache_entries: self.states.len(),
            cache_bytes: self.states.capacity() * std::mem::size_of::<State>()
                + self.links.capacity() * 4
                + self.maps.heap_bytes()
                + self
                    .warps
                    .iter()
                    .map(|w| std::mem::size_of_val(w) + std::mem::size_of_val(&*w.stages))
                    .sum::<usize>()
                + (self.index.capacity() + self.coarse_states.capacity()) * index_entry
                + self.past_cap.heap_bytes()
                + self.chains.bytes(),
            past_cap_states: self.past_cap_states,
            state_maps: self.maps.len(),
            state_maps_packed: self.maps.is_packed(),
            chains: self.chains.counts().0,
            chain_parts: self.chains.counts().1,
        }
    }

    /// The key of a state's group: its key without the instance.
    fn group(&self, mut key: StateKey) -> StateKey {
        if self.info[key.node as usize].reads_instance {
            key.vals.pop();
        }
        key
    }

    /// The parameters node `id`'s geometry reads.
    fn reads(&self, id: NodeId) -> &[ParamId] {
        let info = &self.info[id.index()];
        &self.reads[info.reads as usize..][..info.reads_len as usize]
    }

    fn key(&self, id: NodeId, params: &[f64], instance: u64) -> StateKey {
        let info = &self.info[id.index()];
        let mut vals: SmallVec<[u64; 3]> = self
            .reads(id)
            .iter()
            .map(|p| params[p.index()].to_bits())
            .collect();
        if info.reads_instance {
            vals.push(instance);
        }
        StateKey { node: id.0, vals }
    }
}

/// The S-nodes of `graph` that have a terminal branch, indexed from `info`.
fn lod_selects(graph: &Graph, info: &mut [NodeInfo]) -> Vec<LodSelect> {
    let mut out = vec![];
    for (k, terminal, recursing) in crate::graph::lod::recursion_ends(graph) {
        info[k].lod = out.len() as u32;
        out.push(LodSelect {
            terminal: NodeId(terminal as u32),
            recursing,
            state: StateId::UNCACHED,
            walked: graph.nodes[k].role == Role::Detail,
        });
    }
    out
}

/// How many states past the cap the build walks at cap `cap`.
fn walk_limit(cap: usize) -> usize {
    cap.saturating_mul(WALK_PER_CACHED).max(MIN_WALK)
}

/// The farthest from its frame's origin any node's box may reach: ray tests square
/// coordinates, and past about 1e154 their squares overflow f64.
pub const MAX_EXTENT: f64 = 1e150;

/// The smallest instance a model may have, relative to the model's size: below it, f64 (about
/// 2e-16 relative) leaves boxes fewer than ~50 ulps wide, and culling stops working.
pub const MIN_RELATIVE_SIZE: f64 = 1e-14;
