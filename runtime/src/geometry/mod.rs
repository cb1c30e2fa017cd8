//! Geometry: boxes, rays, primitives with their spans, affine maps, and the polynomial roots
//! the torus needs. Nothing here knows the graph.

pub mod bounds;
pub mod poly;
pub mod primitive;
pub mod ray;
pub mod span;
pub mod transform;
