//! The `Model` trait: what a renderer asks of a model, whether the interpreter runs its graph or
//! compiled code does. Both share everything below the traversal.

use crate::geometry::bounds::Aabb;
use crate::geometry::material::Shade;
use crate::geometry::ray::Ray;
pub use crate::graph::stats::{ModelMemory, TraversalStats};
pub use crate::trace::scratch::Scratch;
use glam::DVec3;

/// The nearest surface crossing along a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// World ray parameter of the hit.
    pub t: f64,
    /// Outward normal in the model's (world) frame, not normalized.
    pub normal: DVec3,
    pub shade: Shade,
    /// How far (world units) the point `ray.at(t)` may be from the true surface: 0 for exact
    /// hits; for hits through curved rays, the refinement's error mapped to the world.
    /// Secondary rays start farther out than this, or they would shadow their own surface.
    pub error: f64,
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
    /// The prepared graph the model traces (its bounds cache and facts), where it has one:
    /// what [`crate::trace::hints`] reads.
    fn prepared(&self) -> Option<&crate::graph::prepared::Prepared> {
        None
    }
}
