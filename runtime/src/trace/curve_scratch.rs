//! What curved rays keep between rays (paper §5): the working memory of one curved ray, pooled
//! in the traversal's scratch so nothing is allocated per ray, and the curves coarse chords
//! stand for. The code that fills them is in [`crate::trace::curved`].

use crate::geometry::bounds::Aabb;
use crate::geometry::ray::Ray;
use crate::graph::prepared::StateId;
use crate::trace::refine::{RefineScratch, Vertex};
use crate::trace::tube::TubeStart;
use smallvec::SmallVec;

/// Working memory of one curved ray, pooled in [`crate::trace::model::Scratch`] so nothing is
/// allocated per ray.
#[derive(Clone, Debug, Default)]
pub struct CurveScratch {
    pub(crate) poly: Vec<Vertex>,
    pub(crate) refine: RefineScratch,
    /// The strip tree: leaf boxes first, then each level above, up to the root.
    pub(crate) tree: Vec<Aabb>,
    pub(crate) levels: SmallVec<[(usize, usize); 16]>,
    pub(crate) stack: Vec<(u8, u32)>,
    /// Lazy refinement: right ends of the segments still to consider, with their split depth.
    pub(crate) pending: Vec<(Vertex, u32, TubeStart)>,
}

/// The curve a coarse chord stands for: the chord of curved T-node `state` (whose warp the
/// bounds cache keeps), in its child's frame, over the ray `parent` that T-node received. A
/// ray whose `context` indexes this is `frame · chord` below some affine T-nodes; the true
/// curve there is `ray(t) + frame · (warp⁻¹(true parent(t)) − chord(t))`.
#[derive(Clone, Copy, Debug)]
pub struct CurveContext {
    pub(crate) state: StateId,
    pub(crate) parent: Ray,
    pub(crate) chord: Ray,
}
