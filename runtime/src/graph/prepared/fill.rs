//! The walk that fills the bounds cache when a graph is prepared: every reachable (node,
//! state) once, depth first, with each instance's arguments checked and its box computed, and
//! the states past the cap grouped.

use super::*;

impl Prepared {
    /// A bounds walk from node `id` at `params` and `instance`, on a thread with a stack large
    /// enough for `max_depth` levels: its result, and the walk (its states and all).
    pub(super) fn walk_from(
        &self,
        id: NodeId,
        params: &[f64],
        instance: u64,
    ) -> Result<(Result<StateId>, BoundsWalk<'_>)> {
        let walk = BoundsWalk {
            it: self,
            selects: vec![],
            states: vec![],
            has_state: vec![false; self.graph.nodes.len()],
            links: vec![],
            all_links_cached: true,
            maps: vec![],
            warps: vec![],
            index: FxHashMap::default(),
            coarse_states: FxHashMap::default(),
            past: PastCapWalk::new(
                self.graph.nodes.len(),
                // Slots (nodes, then groups) must fit in a state's 31 bits.
                ((self.options.bounds_cap as f64 * GROUPS_PER_CACHED) as usize).min(MAX_NODES),
            ),
            seen: FxHashMap::default(),
            active: FxHashSet::default(),
            lists: FxHashMap::default(),
            params: params.to_vec(),
            scale: 1.0,
            smallest: None,
        };
        std::thread::scope(|s| {
            std::thread::Builder::new()
                .name("nlcsg-bounds".into())
                .stack_size(bounds_stack(self.options.max_depth))
                .spawn_scoped(s, move || {
                    let mut walk = walk;
                    let r = walk.bound(id, instance, 0).map(|(s, _)| s);
                    (r, walk)
                })
                .map_err(|e| Error::Internal(format!("cannot start the bounds thread: {e}")))?
                .join()
                .map_err(|_| Error::Internal("the bounds computation panicked".into()))
        })
    }

    /// Walks every reachable (node, state) once, depth first, filling the bounds cache. The
    /// index of states by key is kept only where some state was left out (past the cap): only
    /// then does a traversal look a state up.
    pub(super) fn fill_bounds_cache(&mut self) -> Result<()> {
        let (result, walk) = self.walk_from(self.graph.root, &self.values, 0)?;
        let root = result?;
        let smallest = walk.smallest;
        let past_cap_states = walk.seen.len();
        let past_cap = walk.past.finish();
        let maps = StateMaps::new(walk.maps, self.options.pack_maps);
        let all_links_cached = walk.all_links_cached;
        let (mut states, mut links, mut warps, mut index) =
            (walk.states, walk.links, walk.warps, walk.index);
        self.coarse_states = walk.coarse_states;
        self.coarse_states.shrink_to_fit();
        (self.past_cap_states, self.past_cap) = (past_cap_states, past_cap);
        if root.is_cached() && all_links_cached {
            // Level of detail looks its terminal branches' states up by key; one that reads
            // nothing has one state, which is kept.
            for l in &mut self.lod_selects {
                let info = &self.info[l.terminal.index()];
                if info.reads_len == 0 && !info.reads_instance {
                    let key = StateKey {
                        node: l.terminal.0,
                        vals: SmallVec::new(),
                    };
                    l.state = index.get(&key).copied().unwrap_or(StateId::UNCACHED);
                }
            }
            index = FxHashMap::default();
        }
        states.shrink_to_fit();
        links.shrink_to_fit();
        warps.shrink_to_fit();
        index.shrink_to_fit();
        self.root_state = root;
        (self.states, self.links, self.maps, self.warps, self.index) =
            (states, links, maps, warps, index);
        self.root_bounds = self.box_of(self.root_state);
        // Instances below what f64 resolves at the model's scale cannot be culled (their boxes
        // are narrower than the rounding of `t`), and a recursion through them grows without
        // bound in work: say so rather than hang.
        let model = self.root_bounds.diagonal();
        if let Some(small) =
            smallest.filter(|s| model.is_finite() && s.size < MIN_RELATIVE_SIZE * model)
        {
            return Err(Error::InvalidNode {
                node: small.node,
                message: format!(
                    "its deepest instances are {:.1e} of the model's size{}, below what f64 \
                     resolves ({MIN_RELATIVE_SIZE:e} of it): the recursion is too deep to \
                     render; lower the parameters that drive it",
                    small.size / model,
                    with_values(&self.graph.params, &self.values),
                ),
            });
        }
        Ok(())
    }
}

/// `(x, y, z)` to 3 decimals, for a message.
fn point(p: glam::DVec3) -> String {
    format!("({:.3}, {:.3}, {:.3})", p.x, p.y, p.z)
}

/// The smallest primitive instance the walk met: its size in the model's frame, and its node.
struct Smallest {
    size: f64,
    node: String,
}

/// The depth-first walk that fills the bounds cache and checks every reachable instance.
pub(super) struct BoundsWalk<'a> {
    it: &'a Prepared,
    /// The S-nodes on the current path, each with the parameters where it chose.
    selects: Vec<(NodeId, Vec<f64>)>,
    pub(super) states: Vec<State>,
    /// Per node, whether a state of it is cached.
    has_state: Vec<bool>,
    links: Vec<u32>,
    /// Every child link is to a cached state.
    all_links_cached: bool,
    maps: Vec<DAffine3>,
    /// The evaluated lists of curved states whose profiles are all linear (a T-node state's
    /// map word, `State::first_link`).
    warps: Vec<crate::warp::CachedWarp>,
    index: FxHashMap<StateKey, StateId>,
    /// The states of `detail` nodes' coarse bodies, by key (see [`Prepared::terminal_state`]).
    coarse_states: FxHashMap<StateKey, StateId>,
    /// The boxes of the states past the cap, as they are met.
    past: PastCapWalk<StateKey>,
    /// The states past the cap walked so far (each once), with their boxes.
    seen: FxHashMap<StateKey, Aabb>,
    /// States on the current path: meeting one again means the recursion cycles forever.
    active: FxHashSet<StateKey>,
    /// The map or warp of each (T-node, values its list reads) evaluated so far.
    lists: FxHashMap<StateKey, u32>,
    params: Vec<f64>,
    /// The size in the model's frame of one unit of the current node's frame (the affine
    /// parts' stretch along the path; nonlinear parts count as 1).
    scale: f64,
    smallest: Option<Smallest>,
}

/// ` (with a = 1, b = 2)`: the values of the model's own parameters `params` at `values`,
/// for a message; nothing for a model without any.
fn with_values(params: &[crate::graph::Param], values: &[f64]) -> String {
    values_of(params, values).map_or(String::new(), |l| format!(" (with {l})"))
}

/// `a = 1, b = 2`: the values of the model's own parameters, or `None` without any.
fn values_of(params: &[crate::graph::Param], values: &[f64]) -> Option<String> {
    let listed: Vec<String> = params
        .iter()
        .zip(values)
        .filter(|(p, _)| !p.local)
        .map(|(p, v)| format!("{} = {}", p.name, short(*v)))
        .collect();
    (!listed.is_empty()).then(|| listed.join(", "))
}

impl BoundsWalk<'_> {
    /// The parameters' values where the walk is, for a message (see [`with_values`]).
    fn with_state(&self) -> String {
        with_values(&self.it.graph.params, &self.params)
    }

    /// The error for a model with more states past the cap than the walk's limit.
    fn too_many_states(&self, node: &crate::graph::Node) -> Error {
        Error::InvalidNode {
            node: node.name.clone(),
            message: format!(
                "the model has more than {} states: the bounds cache keeps {} and the build \
                 walked {} more, bounding them by node, before it stopped here. Raise the cap \
                 (`--bounds-cap`, `Options::bounds_cap`; a state costs about 100 bytes, and \
                 the build walks {WALK_PER_CACHED} times the cap past it, at least {MIN_WALK}), \
                 or lower the \
                 parameters that drive the recursion{}",
                self.states.len() + self.seen.len(),
                self.states.len(),
                self.seen.len(),
                self.with_state()
            ),
        }
    }

    /// The error for a path past the depth limit, said at the recursion that made it: the
    /// S-node passed most often on the path (not the node where the limit struck), with what
    /// its conditions read and what, going round once, stayed the same. `None` when no S-node
    /// was passed twice.
    fn runaway(&self) -> Option<Error> {
        let it = self.it;
        let mut counts: FxHashMap<NodeId, usize> = FxHashMap::default();
        for (id, _) in &self.selects {
            *counts.entry(*id).or_default() += 1;
        }
        let (&id, _) = counts
            .iter()
            .filter(|(_, &n)| n >= 2)
            .max_by_key(|(id, &n)| (n, std::cmp::Reverse(**id)))?;
        let mut seen = self.selects.iter().rev().filter(|(s, _)| *s == id);
        let (_, now) = seen.next()?;
        let (_, before) = seen.next()?;
        let NodeKind::Select { branches, .. } = &it.graph.nodes[id.index()].kind else {
            return None;
        };
        let mut reads = ParamSet::default();
        for (cond, _) in branches {
            cond.reads(&mut reads);
        }
        let name = |p: ParamId| it.graph.params[p.index()].name.clone();
        let (mut same, mut moving) = (vec![], vec![]);
        for p in reads.params() {
            let (a, b) = (before[p.index()], now[p.index()]);
            if a == b {
                same.push(format!("`{}` stays {}", name(p), short(a)));
            } else {
                moving.push(format!("`{}` goes {} → {}", name(p), short(a), short(b)));
            }
        }
        let limit = it.options.max_depth;
        let raise = if limit >= DEPTH_LIMIT {
            format!(
                "the limit is at its most ({DEPTH_LIMIT}): make the recursion shallower (fewer \
                 levels, or fewer nodes a level)"
            )
        } else {
            format!("raise it with `--max-depth`, `Options::max_depth`, up to {DEPTH_LIMIT}")
        };
        let message = if moving.is_empty() {
            let what = if same.is_empty() {
                "its conditions read no parameter".to_string()
            } else {
                same.join(", ")
            };
            let hash = if reads.reads_instance() {
                " (they read `hash`, which differs per instance, but no branch was taken that \
                 ends it)"
            } else {
                ""
            };
            format!(
                "it recurses without end: round the recursion through this `if`, {what}, so its \
                 conditions never change{hash}; paths went deeper than {limit} nodes. Change a \
                 parameter its condition reads on the way round (`calc {{ n = n - 1 }}`)"
            )
        } else {
            format!(
                "paths go deeper than {limit} nodes round the recursion through this `if` \
                 ({}{}): it may end deeper than the limit; {raise}",
                moving.join(", "),
                if same.is_empty() {
                    String::new()
                } else {
                    format!("; {}", same.join(", "))
                }
            )
        };
        Some(Error::NonTerminating {
            node: it.graph.nodes[id.index()].name.clone(),
            message,
        })
    }

    /// Whether the cache is full: states met from now on are past the cap.
    fn full(&self) -> bool {
        self.states.len() >= self.it.options.bounds_cap
    }

    /// Whether a new state of node `id` goes past the cap: once the cache is full, every
    /// state but each node's first (so at most as many more as the graph has nodes: a wide
    /// union of nodes that read nothing keeps every child's state and link, and is not looked
    /// up child by child per ray). A C-, S- or material node, which has no state of its own,
    /// is past the cap once the cache is full.
    fn goes_past_cap(&self, id: NodeId) -> bool {
        self.full() && (self.it.info[id.index()].transparent || self.has_state[id.index()])
    }

    /// A state of node `id` past the cap, with box `b`: added to its node's box.
    /// A new state's [`State::keeps`] and [`State::tapers`], from its node and its children's
    /// states (built before it); `map_keeps` is what a T-node's own map keeps, `taper` whether
    /// it is a nested linear taper.
    fn kept_axes(&self, kind: &NodeKind, kids: &[StateId], map_keeps: u8, taper: bool) -> (u8, u8) {
        let (below, deepest) = kids.iter().fold((0b111, 0u8), |(bits, most), k| {
            if k.is_cached() {
                let s = &self.states[k.index()];
                (bits & s.keeps(), most.max(s.tapers()))
            } else {
                (0, most)
            }
        });
        let keeps = match kind {
            NodeKind::Primitive { .. } => 0b111,
            NodeKind::Csg {
                op: CsgOp::Union, ..
            } => below,
            NodeKind::Transform { .. } => below & map_keeps,
            _ => 0,
        };
        let tapers = deepest + u8::from(taper);
        if keeps == 0 || usize::from(tapers) >= crate::graph::options::MAX_TAPERS {
            return (0, 0);
        }
        (keeps, tapers)
    }

    /// The coarse body of `detail` node `id` (its `else`, node `coarse`) walked as well, in
    /// state `cs` with box `b`, beside a full body of box `full`: checked to lie within it
    /// (level of detail traces it where the full body's box is entered, so a part outside
    /// would be cut off), and kept where level of detail looks it up.
    fn coarse(
        &mut self,
        id: NodeId,
        coarse: NodeId,
        (cs, b): (StateId, Aabb),
        full: Aabb,
        instance: u64,
    ) -> Result<()> {
        let slack = 1e-9 * full.diagonal().max(1.0);
        let outside = (full.min - b.min).max(b.max - full.max).max_element();
        // An empty full body is never entered, and its coarse body never drawn: nothing
        // either way (a `repeat` of none, say).
        if !b.is_empty() && !full.is_empty() && (outside.is_nan() || outside > slack) {
            return Err(Error::InvalidNode {
                node: self.it.graph.nodes[id.index()].name.clone(),
                message: format!(
                    "its coarse body (`else`) reaches {outside:.3} outside the box of its full \
                     body, where level of detail traces it: make it fit within {} to {}{}",
                    point(full.min),
                    point(full.max),
                    self.with_state()
                ),
            });
        }
        if cs.is_cached() {
            self.coarse_states
                .insert(self.it.key(coarse, &self.params, instance), cs);
        }
        Ok(())
    }

    fn past_cap(&mut self, id: NodeId, key: StateKey, b: Aabb) -> StateId {
        self.seen.insert(key.clone(), b);
        self.past.add(id, self.it.group(key), b);
        // The walk keeps no edges past the cap: the slot is not read.
        StateId::past_cap(id.0)
    }

    /// The state index of `id` at the current parameters and `instance` (computing it and
    /// everything below it on first sight), and its box; once the cache is full, a state past
    /// the cap (walked all the same, once), and past the walk's limit `StateId::UNCACHED`.
    fn bound(&mut self, id: NodeId, instance: u64, depth: u32) -> Result<(StateId, Aabb)> {
        let it = self.it;
        let key = it.key(id, &self.params, instance);
        if let Some(&i) = self.index.get(&key) {
            return Ok((i, self.states[i.index()].bounds));
        }
        let node = &it.graph.nodes[id.index()];
        if self.active.contains(&key) {
            return Err(Error::NonTerminating {
                node: node.name.clone(),
                message: match values_of(&it.graph.params, &self.params) {
                    None => "it is reached again in the same state (the model has no \
                             parameters to change on the way), so it recurses forever"
                        .to_string(),
                    Some(values) => format!(
                        "it is reached again with the same parameters ({values}), so it \
                         recurses forever"
                    ),
                },
            });
        }
        if depth >= it.options.max_depth && it.acyclic {
            return Err(Error::TooDeep {
                node: node.name.clone(),
                limit: it.options.max_depth,
            });
        }
        if depth >= it.options.max_depth {
            if let Some(e) = self.runaway() {
                return Err(e);
            }
            return Err(Error::NonTerminating {
                node: node.name.clone(),
                message: format!(
                    "paths go deeper than {} nodes{}: it does not terminate, or not within \
                     the limit; check the S-node conditions and the parameters (a recursion \
                     that does end deeper may raise the limit: `--max-depth`, \
                     `Options::max_depth`, up to {DEPTH_LIMIT})",
                    it.options.max_depth,
                    self.with_state()
                ),
            });
        }
        if let Some(&b) = self.seen.get(&key) {
            return Ok((StateId::past_cap(id.0), b));
        }
        let past_cap = self.goes_past_cap(id);
        if past_cap {
            // Too many states to keep: this one is walked, checked and bounded with its node's
            // other states past the cap, up to the walk's limit.
            if self.seen.len() >= walk_limit(it.options.bounds_cap) {
                return Err(self.too_many_states(node));
            }
        }
        self.active.insert(key.clone());
        let invalid = |message: String| Error::InvalidNode {
            node: node.name.clone(),
            message,
        };
        let mut kids: SmallVec<[StateId; 8]> = SmallVec::new();
        let mut state_map = NO_MAP;
        let mut curved = false;
        // The axes a T-node's map keeps (see `State::keeps`): none until it is known affine
        // and kept.
        let mut map_keeps = 0u8;
        let b = match &node.kind {
            NodeKind::Primitive { shape, args } => {
                let e = env(&self.params, instance);
                let b = eval_shape(*shape, args, &e)
                    .map_err(|m| invalid(format!("{m}{}", self.with_state())))?
                    .bounds();
                let size = b.diagonal() * self.scale;
                if self.smallest.as_ref().is_none_or(|s| size < s.size) {
                    self.smallest = Some(Smallest {
                        size,
                        node: node.name.clone(),
                    });
                }
                b
            }
            NodeKind::Csg { op, children } => {
                let mut acc: Option<Aabb> = None;
                for (i, &c) in children.iter().enumerate() {
                    let (cs, b) = self.bound(c, child_instance(instance, i), depth + 1)?;
                    kids.push(cs);
                    acc = Some(match (acc, op) {
                        (None, _) => b,
                        (Some(a), CsgOp::Union) => a.union(&b),
                        (Some(a), CsgOp::Intersection) => a.intersection(&b),
                        (Some(a), CsgOp::Difference) => a,
                    });
                }
                acc.unwrap_or(Aabb::EMPTY)
            }
            NodeKind::Transform { ops, child } => {
                // A constant list's map both ways, fused as when the graph was prepared (the
                // fixed maps keep only its parent → child half; boxes need the other).
                let fixed = it
                    .fixed_map(id)
                    .and_then(|_| AffineMap::fuse(ops, &Env::empty()).ok());
                let stretch = fixed
                    .or_else(|| AffineMap::fuse_affine_part(ops, &env(&self.params, instance)).ok())
                    .map_or(1.0, |m| m.parent_stretch());
                let outer = self.scale;
                self.scale *= stretch;
                let cs = self.bound(*child, instance, depth + 1);
                self.scale = outer;
                let (cs, child_box) = cs?;
                kids.push(cs);
                let e = env(&self.params, instance);
                let with = |m: String| invalid(format!("{m}{}", self.with_state()));
                let affine_here = ops.iter().all(|o| o.is_affine())
                    || crate::warp::nonlinear_is_identity(ops, &self.params);
                let unbounded = !child_box.is_empty() && !child_box.is_finite();
                if !affine_here && unbounded {
                    // A curved ray is clipped to its T-node's box and refined against its
                    // child's: neither can be "everything".
                    return Err(with(
                        "its child is unbounded, and a nonlinear transform needs a bounded \
                         child to trace curved rays"
                            .into(),
                    ));
                }
                // States whose lists read the same values share one map or warp (the climbers
                // of a fence differ in their leaves, not in their twist).
                let list_key = {
                    let mut reads = ParamSet::default();
                    ops.iter()
                        .flat_map(|o| o.exprs())
                        .for_each(|e| e.reads(&mut reads));
                    let mut vals: SmallVec<[u64; 3]> = reads
                        .params()
                        .map(|p| self.params[p.index()].to_bits())
                        .collect();
                    if reads.reads_instance() {
                        vals.push(instance);
                    }
                    StateKey { node: id.0, vals }
                };
                if let Some(m) = fixed {
                    map_keeps = crate::geometry::transform::kept_axes(&m.local_from_parent.matrix3);
                    child_box.transformed(&m.parent_from_local)
                } else if affine_here {
                    let m = AffineMap::fuse_affine_part(ops, &e).map_err(|m| with(m.0))?;
                    if it.options.precompute && !past_cap {
                        state_map = if m == AffineMap::IDENTITY {
                            IDENTITY_MAP
                        } else if let Some(&k) = self.lists.get(&list_key) {
                            k
                        } else {
                            self.maps.push(m.local_from_parent);
                            let k = self.maps.len() as u32 - 1;
                            self.lists.insert(list_key, k);
                            k
                        };
                        map_keeps =
                            crate::geometry::transform::kept_axes(&m.local_from_parent.matrix3);
                    }
                    child_box.transformed(&m.parent_from_local)
                } else {
                    curved = true;
                    let warp = crate::warp::Warp::new(ops, e).map_err(with)?;
                    let b = warp
                        .bounds(&child_box, it.options.warp_grid)
                        .map_err(with)?;
                    let keep = it.options.precompute && !past_cap;
                    // Past the cap nothing is kept: the list is neither looked up nor copied.
                    if keep {
                        if let Some(&k) = self.lists.get(&list_key) {
                            state_map = k;
                        } else if let Some(w) = warp.owned() {
                            state_map = self.warps.len() as u32;
                            self.warps.push(w);
                            self.lists.insert(list_key, state_map);
                        }
                        if state_map != NO_MAP {
                            map_keeps = self.warps[state_map as usize].view().nested_taper_axes();
                        }
                    }
                    b
                }
            }
            NodeKind::Calc { assign, child } => {
                let mut saved: SmallVec<[f64; 4]> = SmallVec::new();
                for (p, e) in assign {
                    let v = e.eval(&env(&self.params, instance));
                    if !v.is_finite() {
                        let name = &it.graph.params[p.index()].name;
                        return Err(invalid(format!(
                            "assigns {v} to `{name}`{}",
                            self.with_state()
                        )));
                    }
                    saved.push(self.params[p.index()]);
                    self.params[p.index()] = v;
                }
                let r = self.bound(*child, instance, depth + 1);
                for ((p, _), old) in assign.iter().zip(&saved).rev() {
                    self.params[p.index()] = *old;
                }
                let (cs, b) = r?;
                kids.push(cs);
                b
            }
            NodeKind::Select {
                branches,
                otherwise,
            } => {
                let e = env(&self.params, instance);
                let mut next = *otherwise;
                for (cond, c) in branches {
                    let v = cond.eval(&e);
                    if v.is_nan() {
                        return Err(invalid(format!(
                            "the condition is NaN{}",
                            self.with_state()
                        )));
                    }
                    if v != 0.0 {
                        next = *c;
                        break;
                    }
                }
                // Kept while below it, to say what a runaway recursion does not change.
                self.selects.push((id, self.params.clone()));
                let r = self.bound(next, instance, depth + 1);
                let coarse = (node.role == Role::Detail && r.is_ok())
                    .then(|| self.bound(*otherwise, instance, depth + 1));
                self.selects.pop();
                let (cs, b) = r?;
                if let Some(coarse) = coarse {
                    self.coarse(id, *otherwise, coarse?, b, instance)?;
                }
                kids.push(cs);
                b
            }
            NodeKind::Material { spec, child } => {
                let e = env(&self.params, instance);
                if it.fixed_shade(id).is_none()
                    && eval_shade(&spec.color, &spec.finish, &e).is_none()
                {
                    return Err(invalid(format!(
                        "{}{}",
                        shade_violation(spec, &e),
                        self.with_state()
                    )));
                }
                let (cs, b) = self.bound(*child, instance, depth + 1)?;
                kids.push(cs);
                b
            }
            NodeKind::Fail { message } => {
                return Err(invalid(format!("{message}{}", self.with_state())));
            }
        };
        if b.is_finite() && !b.is_empty() {
            let reach = b.min.abs().max(b.max.abs()).max_element();
            if reach > MAX_EXTENT {
                return Err(invalid(format!(
                    "its box reaches {} from the origin, past the {MAX_EXTENT:e} that ray tests \
                     can square without overflowing f64: a size or translation is far too \
                     large{}",
                    short(reach),
                    self.with_state()
                )));
            }
        }
        self.active.remove(&key);
        if it.info[id.index()].transparent {
            // Its state is its child's (found again by this key, too).
            let child = kids[0];
            if child.is_cached() && !past_cap {
                self.index.insert(key, child);
                return Ok((child, b));
            }
            // Past the cap it is looked up by its own key, so its node keeps a box too (and
            // the index, which the cap bounds, does not grow).
            return Ok((self.past_cap(id, key, b), b));
        }
        if past_cap || self.goes_past_cap(id) {
            return Ok((self.past_cap(id, key, b), b));
        }
        self.has_state[id.index()] = true;
        let (keeps, tapers) =
            self.kept_axes(&node.kind, &kids, map_keeps, curved && map_keeps != 0);
        let i = StateId::new(self.states.len());
        let mapped = matches!(node.kind, NodeKind::Transform { .. });
        self.states.push(State {
            bounds: b,
            node: id.0
                | if mapped { MAPPED } else { 0 }
                | if curved { CURVED } else { 0 }
                | u32::from(keeps) << KEEPS_SHIFT
                | u32::from(tapers) << TAPERS_SHIFT,
            first_link: self.links.len() as u32,
        });
        self.all_links_cached &= kids.iter().all(|k| k.is_cached());
        self.links.extend(kids.iter().map(|k| k.0));
        if mapped {
            self.links.push(state_map);
        }
        self.index.insert(key, i);
        Ok((i, b))
    }
}
