//! Per-thread working memory of a traversal, reused from ray to ray.

use crate::graph::lod::Footprint;
use crate::graph::prepared::Prepared;
use crate::graph::stats::TraversalStats;
use crate::trace::at::Entry;
use crate::trace::chain_walk::ChainScratch;
use crate::trace::curve_scratch::{CurveContext, CurveScratch};
use crate::trace::refine::{Refine, RefineStats};

/// Per-thread working memory of a traversal, reused from ray to ray (no allocation per ray).
#[derive(Clone, Debug)]
pub struct Scratch {
    /// Count node visits and box and primitive tests in `stats` (on by default; a render
    /// turns it off unless statistics are asked for, and compiled models then run leaner).
    pub count: bool,
    /// Current parameter values (the interpreter's; compiled code keeps them in locals).
    pub params: Vec<f64>,
    /// The values the C-nodes being traversed replaced in `params`, innermost last (the
    /// interpreter's), put back as each C-node's subgraph is done: a stack reused from ray to
    /// ray, however many a C-node assigns.
    pub saved: Vec<f64>,
    pub instance: u64,
    pub depth: u32,
    pub stats: TraversalStats,
    /// Refinement counters of curved rays.
    pub refine: RefineStats,
    /// Polylines and strip trees of curved rays, one per nesting level in use (boxed, so that
    /// taking one out for a nested curved ray moves a pointer, not the scratch).
    pub curves: Vec<Box<CurveScratch>>,
    /// The curves that coarse chords stand for (`Ray::context` indexes it), innermost last.
    pub contexts: Vec<CurveContext>,
    /// The footprint of the ray being traced, for level of detail (off by default; the
    /// renderer sets it per ray).
    pub footprint: Footprint,
    /// The levels of the union chains a ray is being traced through (see
    /// [`crate::graph::chain`]).
    pub chain: ChainScratch,
    /// Buffers for the children of unions wider than a few, one per such union being
    /// traversed (see `traverse::with_order`).
    pub orders: Vec<Vec<Entry>>,
    /// How this render refines curved rays, where it is not how the model was built to
    /// (`RenderSettings::refine`): a change of ε needs no new build. `None`: the model's.
    pub refine_settings: Option<Refine>,
}

impl Scratch {
    /// How curved rays are refined on this ray: the render's settings, else the model's.
    #[inline]
    pub fn refining(&self, pre: &Prepared) -> Refine {
        self.refine_settings.unwrap_or(*pre.refine())
    }
}

impl Default for Scratch {
    fn default() -> Scratch {
        Scratch {
            count: true,
            params: vec![],
            saved: vec![],
            instance: 0,
            depth: 0,
            stats: TraversalStats::default(),
            refine: Default::default(),
            curves: vec![],
            contexts: vec![],
            footprint: Footprint::OFF,
            chain: ChainScratch::default(),
            orders: vec![],
            refine_settings: None,
        }
    }
}
