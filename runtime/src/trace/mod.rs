//! Tracing rays through a prepared graph: the traversal skeletons the interpreter and compiled
//! models share ([`traverse`]), the interpreter, what a model is to the renderer ([`model`],
//! [`system`]) and the scratch a ray carries, the walk through union chains, and rays through
//! nonlinear T-nodes (paper §4–§5, over the maps of [`crate::warp`]): adaptive refinement,
//! tube queries for lazy refinement, the curved-ray tracing with its strip tree and coarse
//! chords, tapered rays in closed form, and the render's hints about slow models.

pub mod at;
pub mod chain_walk;
mod chords;
pub mod curve_scratch;
pub mod curved;
pub mod hints;
pub mod interpreter;
mod lazy;
pub mod model;
mod node_code;
pub mod refine;
mod rigid;
pub mod scratch;
mod strip_tree;
pub mod system;
pub mod tapered;
pub mod traverse;
pub mod tube;
pub mod union;
