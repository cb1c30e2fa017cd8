//! nlcsg-lang: the language of nonlinear CSG-pL-systems, once. The `pl_system!` macro and model
//! files (`.nlcsg`, read at run time) go through the same front end; the runtime evaluates with
//! the same vocabulary.
//!
//! Stages, each a file named for what it does: [`parse`](crate) (syn) → `lower` (names, types)
//! → `check` (cross-cutting rules) → [`optimize`] (with [`derivative`]) → [`ir::Graph`], which
//! the macro emits and the runtime builds its graph from. [`vocab`] is the one list of
//! functions, operators, shapes, transforms and material fields.

pub mod cycles;
pub mod derivative;
pub mod encode;
pub mod expr;
pub mod imports;
pub mod ir;
pub mod number;
pub mod optimize;
pub mod program;
pub mod sink;
pub mod vocab;

#[cfg(feature = "syntax")]
pub mod ast;
#[cfg(feature = "syntax")]
mod check;
#[cfg(feature = "syntax")]
mod compose;
#[cfg(feature = "syntax")]
mod errors;
#[cfg(feature = "syntax")]
pub mod front;
#[cfg(feature = "syntax")]
mod lower;
#[cfg(feature = "syntax")]
mod parse;
#[cfg(feature = "syntax")]
mod repeat;
#[cfg(feature = "syntax")]
pub mod scene;

#[cfg(feature = "syntax")]
pub use lower::RESERVED;
#[cfg(feature = "syntax")]
pub use parse::MAX_PARSE_DEPTH;

#[cfg(all(test, feature = "syntax"))]
mod tests;
