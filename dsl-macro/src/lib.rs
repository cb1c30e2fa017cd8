//! `pl_system!`: the compiler of nlcsg (see issue "The compiler"). Until it lands, models are
//! written with the runtime's builder API; this crate only reserves its place in the workspace.
