//! nlcsg-runtime: what both the interpreter and compiled models need, from rays to PNG files.
//!
//! The graph IR ([`graph`]) and its interpreter ([`interpreter`]) implement the paper's
//! CSG-pL-systems (Wonka & Gervautz, "Ray Tracing of Nonlinear Fractals"); the rest is the
//! renderer they share.

pub mod bounds;
pub mod builder;
pub mod curved;
pub mod error;
pub mod expand;
pub mod expr;
pub mod graph;
pub mod interpreter;
pub mod material;
pub mod model;
pub mod nonlinear;
pub mod poly;
pub mod prepared;
pub mod primitive;
pub mod ray;
pub mod refine;
pub mod span;
pub mod system;
pub mod transform;
pub mod traverse;
pub mod tube;
pub mod warp;

pub use nlcsg_lang as lang;

pub use bounds::Aabb;
pub use error::{Error, Result};
pub use glam;
pub use graph::{Graph, NodeId};
pub use interpreter::Interpreter;
pub use model::{Hit, Model, Scratch};
pub use ray::Ray;
pub mod camera;
pub mod film;
pub mod render;
pub mod sampler;
pub mod scene;
pub mod shading;
