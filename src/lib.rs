//! nlcsg: nonlinear CSG-pL-systems — fractals and plants as cyclic CSG graphs, ray traced
//! without ever expanding them (Wonka & Gervautz, "Ray Tracing of Nonlinear Fractals").
//!
//! This facade re-exports the compiler (`pl_system!`), the runtime (graph IR, interpreter,
//! renderer) and the built-in models.

pub use nlcsg_macro::pl_system;
pub use nlcsg_models as models;
pub use nlcsg_runtime as runtime;
pub use nlcsg_runtime::*;

pub mod chart;
pub mod cli;
pub mod flags;
mod frames;
pub mod serve;
mod shards;
mod target;
pub mod usage;

/// What a user needs most, in one `use nlcsg::prelude::*;`: the macro, the model and render
/// types.
pub mod prelude {
    pub use nlcsg_macro::pl_system;
    pub use nlcsg_runtime::prelude::*;
}
pub mod model_file;

pub use nlcsg_lang as lang;

/// The README's examples, compiled and run as doctests so they stay true.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
