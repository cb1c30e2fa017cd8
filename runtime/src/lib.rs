//! nlcsg-runtime: what both the interpreter and compiled models need, from rays to PNG files.
//!
//! Folders by concept: [`geometry`] (boxes, rays, primitives, spans, affine maps), [`graph`]
//! (the IR, its prepared form and bounds cache, the traversal skeletons, the interpreter),
//! [`curve`] (nonlinear maps and curved rays) and [`render`] (camera, shading, film, the
//! renderer). The graph and its interpreter implement the paper's CSG-pL-systems (Wonka &
//! Gervautz, "Ray Tracing of Nonlinear Fractals"); the rest is the renderer they share.

pub mod curve;
pub mod error;
pub mod expr;
pub mod geometry;
pub mod graph;
pub mod render;
pub mod warp;

pub use nlcsg_lang as lang;

// Every module under its old flat path as well, so `nlcsg::prepared::Options` and
// `crate::bounds::Aabb` keep working; the folders are the documented layout.
#[doc(hidden)]
pub use curve::{curve_scratch, curved, refine, tube};
#[doc(hidden)]
pub use geometry::{bounds, material, poly, primitive, ray, span, transform};
#[doc(hidden)]
pub use graph::{
    builder, expand, interpreter, lod, model, prepared, scratch, stats, system, traverse,
};
#[doc(hidden)]
pub use render::{camera, film, sampler, scene, shading};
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
    pub use crate::curve::tapered::TaperedRay;
    pub use crate::error::Result;
    pub use crate::expr::hash_value;
    pub use crate::graph::chain::{self, Chains};
    pub use crate::graph::interpreter::{first_below, spans_below};
    pub use crate::graph::{CsgOp, Graph, NodeId};
    pub use crate::material::{shade_from, Finish};
    pub use crate::model::{Hit, Model, ModelMemory, Scratch};
    pub use crate::prepared::{Options, Prepared, StateId};
    pub use crate::primitive::{
        box_first_hit, cone_first_hit, sphere_first_hit, torus_first_hit, Shape, ShapeKind,
    };
    pub use crate::ray::Ray;
    pub use crate::span::{SpanList, Surface};
    pub use crate::system::{fixed_map, System};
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
