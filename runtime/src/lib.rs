//! nlcsg-runtime: what both the interpreter and compiled models need, from rays to PNG files.
//!
//! Layered by stage, each using only the stages before it:
//!
//! 1. [`expr`]: expressions over the model's parameters;
//! 2. [`geometry`]: boxes, rays, primitives with their spans, affine maps, materials;
//! 3. [`warp`]: Barr's maps, a T-node's fused warp, bounds of warped boxes;
//! 4. [`graph`]: the graph, its prepared form with the bounds cache, union chains;
//! 5. [`trace`]: the traversal, the interpreter, curved and tapered rays, refinement, tubes;
//! 6. [`render`]: camera, sampler, shading, film, shards, the renderer.
//!
//! The graph and its traversal implement the paper's CSG-pL-systems (Wonka & Gervautz, "Ray
//! Tracing of Nonlinear Fractals"); the rest is the renderer they share.

pub mod error;
pub mod expr;
pub mod geometry;
pub mod graph;
pub mod render;
pub mod trace;
pub mod warp;

pub use nlcsg_lang as lang;

// Every module under its old flat path as well, so `nlcsg::prepared::Options` and
// `crate::bounds::Aabb` keep working; the folders are the documented layout.
#[doc(hidden)]
pub use geometry::{bounds, material, poly, primitive, ray, span, transform};
#[doc(hidden)]
pub use graph::{builder, expand, lod, prepared, stats};
#[doc(hidden)]
pub use render::{camera, film, sampler, scene, shading};
#[doc(hidden)]
pub use trace::{
    curve_scratch, curved, interpreter, model, refine, scratch, system, traverse, tube,
};
#[doc(hidden)]
pub use warp::barr as nonlinear;

pub use bounds::Aabb;
pub use error::{Error, Result};
pub use glam;
pub use graph::{Graph, NodeId};
pub use interpreter::Interpreter;
pub use model::{Hit, Model, Scratch};
pub use ray::Ray;

/// The one path the code `pl_system!` emits reaches the runtime through. Not an API: it
/// changes with the compiler.
#[doc(hidden)]
pub mod __private {
    pub use crate::bounds::Aabb;
    pub use crate::error::Result;
    pub use crate::expr::hash_value;
    pub use crate::graph::{CsgOp, Graph, NodeId};
    pub use crate::material::{shade_from, Finish};
    pub use crate::model::{Hit, Model, ModelMemory, Scratch};
    pub use crate::prepared::{Options, Prepared, StateId};
    pub use crate::primitive::{Shape, ShapeKind};
    pub use crate::ray::Ray;
    pub use crate::span::{SpanList, Surface};
    pub use crate::system::{fixed_map, System};
    pub use crate::trace::interpreter::{first_below, spans_below};
    pub use crate::trace::tapered::TaperedRay;
    pub use crate::trace::union;
    pub use crate::traverse;
    pub use glam::{DAffine3, DVec3};
    pub use nlcsg_lang as lang;
}

/// What a user of the library needs most, in one `use nlcsg::prelude::*;`.
pub mod prelude {
    pub use crate::camera::Camera;
    pub use crate::error::{Error, Result};
    pub use crate::glam::DVec3;
    pub use crate::interpreter::Interpreter;
    pub use crate::model::Model;
    pub use crate::prepared::Options;
    pub use crate::render::{render, RenderSettings};
    pub use crate::scene::Scene;
    pub use crate::system::System;
}
