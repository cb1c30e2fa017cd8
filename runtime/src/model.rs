//! The `Model` trait: what a renderer asks of a model, whether the interpreter runs its graph or
//! compiled code does. Both share everything below the traversal.

use crate::bounds::Aabb;
use crate::material::Shade;
use crate::ray::Ray;
use glam::DVec3;

/// The nearest surface crossing along a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// World ray parameter of the hit.
    pub t: f64,
    /// Outward normal in the model's (world) frame, not normalized.
    pub normal: DVec3,
    pub shade: Shade,
}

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
    /// Parameter states met while rendering whose box was not in the cache (so not culled).
    pub bounds_misses: u64,
    /// Instances skipped because their arguments were invalid in a state not checked up front.
    pub invalid_instances: u64,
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
    }
}

/// Per-thread working memory of a traversal, reused from ray to ray (no allocation per ray).
#[derive(Clone, Debug)]
pub struct Scratch {
    /// Count node visits and box and primitive tests in `stats` (on by default; a render
    /// turns it off unless statistics are asked for, and compiled models then run leaner).
    pub count: bool,
    /// Current parameter values (the interpreter's; compiled code keeps them in locals).
    pub params: Vec<f64>,
    pub instance: u64,
    pub depth: u32,
    pub stats: TraversalStats,
    /// Refinement counters of curved rays.
    pub refine: crate::refine::RefineStats,
    /// Polylines and strip trees of curved rays, one per nesting level in use (boxed, so that
    /// taking one out for a nested curved ray moves a pointer, not the scratch).
    pub curves: Vec<Box<crate::curved::CurveScratch>>,
    /// The curves that coarse chords stand for (`Ray::context` indexes it), innermost last.
    pub contexts: Vec<crate::curved::CurveContext>,
}

impl Default for Scratch {
    fn default() -> Scratch {
        Scratch {
            count: true,
            params: vec![],
            instance: 0,
            depth: 0,
            stats: TraversalStats::default(),
            refine: Default::default(),
            curves: vec![],
            contexts: vec![],
        }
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
}

impl ModelMemory {
    pub fn total_bytes(&self) -> usize {
        self.graph_bytes + self.cache_bytes
    }
}

/// A renderable model.
pub trait Model: Sync {
    fn name(&self) -> &str;
    /// Fresh scratch space for one thread.
    fn scratch(&self) -> Scratch;
    /// The nearest hit with `t` in `(t_min, t_max)`.
    fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64, scratch: &mut Scratch) -> Option<Hit>;
    /// Whether anything is hit with `t` in `(t_min, t_max)` (shadow rays): stops at any hit.
    fn occluded(&self, ray: &Ray, t_min: f64, t_max: f64, scratch: &mut Scratch) -> bool;
    /// A box around the whole model.
    fn bounds(&self) -> Aabb;
    fn memory(&self) -> ModelMemory;
}
