//! What a traversal counts and what a model keeps: the figures of `--stats`.

/// Counters of one thread's traversals; summed over threads for `--stats`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraversalStats {
    /// Calls of `intersect` and `occluded`.
    pub rays: u64,
    pub node_visits: u64,
    pub box_tests: u64,
    pub primitive_tests: u64,
    /// Paths cut off at the recursion depth limit.
    pub recursion_cutoffs: u64,
    /// Parameter states met while rendering that are not in the cache (past its cap): looked
    /// up by key, and culled by the box of their group or node.
    pub bounds_misses: u64,
    /// Instances skipped because their arguments were invalid in a state not checked up front.
    pub invalid_instances: u64,
    /// Recursions ended at a terminal branch by level of detail (`--lod`).
    pub lod_cuts: u64,
    /// Rays traced through a recursion through a union as a hierarchy.
    pub chain_entries: u64,
}

impl TraversalStats {
    pub fn add(&mut self, o: &TraversalStats) {
        self.rays += o.rays;
        self.node_visits += o.node_visits;
        self.box_tests += o.box_tests;
        self.primitive_tests += o.primitive_tests;
        self.recursion_cutoffs += o.recursion_cutoffs;
        self.bounds_misses += o.bounds_misses;
        self.invalid_instances += o.invalid_instances;
        self.lod_cuts += o.lod_cuts;
        self.chain_entries += o.chain_entries;
    }
}

/// Sizes of what a model keeps in memory.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ModelMemory {
    /// Bytes of the graph (or of compiled constants).
    pub graph_bytes: usize,
    /// Entries and bytes of the bounds cache.
    pub cache_entries: usize,
    pub cache_bytes: usize,
    /// States past the cache's cap: walked when the model was built (their arguments
    /// checked), bounded by node and group, looked up while rendering (counted as misses).
    pub past_cap_states: usize,
    /// The states' affine maps in the cache, and whether they are packed.
    pub state_maps: usize,
    pub state_maps_packed: bool,
    /// Recursions through unions traced as hierarchies over their instances, and their
    /// parts (see [`crate::graph::chain`]); their bytes are in `cache_bytes`.
    pub chains: usize,
    pub chain_parts: usize,
}

impl ModelMemory {
    pub fn total_bytes(&self) -> usize {
        self.graph_bytes + self.cache_bytes
    }
}
