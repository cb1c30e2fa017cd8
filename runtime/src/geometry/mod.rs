//! Geometry: boxes, rays, primitives with their spans, affine maps, a surface's material, and
//! the polynomial roots the torus needs. Nothing here knows the graph; arguments that are
//! expressions are [`crate::expr`]'s.

pub mod bounds;
pub mod material;
pub mod poly;
pub mod primitive;
pub mod ray;
pub mod span;
pub mod transform;
