//! Rays through nonlinear T-nodes (paper §4–§5), over the maps of [`crate::warp`]: adaptive
//! refinement, tube queries for lazy refinement, the curved-ray tracing with
//! its strip tree and coarse chords, and the scratch curved rays keep.

mod chords;
pub mod curve_scratch;
pub mod curved;
mod lazy;
pub mod refine;
mod rigid;
mod strip_tree;
pub mod tapered;
pub mod tube;
