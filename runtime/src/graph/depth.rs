//! How deep a path through the graph may go, and the stack a thread needs to walk one.
//!
//! The build's bounds walk and every ray's traversal recurse once per node along a path, on the
//! thread's own stack. So a path may be at most [`DEPTH_LIMIT`] nodes long — deeper ones are an
//! error when the model is built, naming the limit — and the threads that walk paths (the
//! bounds walk's, the renderer's) are started with stacks sized for that many levels of the
//! largest frame measured, so no model that builds can overflow them.

/// The most nodes a path from the root may pass: [`crate::prepared::Options::max_depth`] may be
/// no higher, and an acyclic graph's paths no longer.
pub const DEPTH_LIMIT: u32 = 8192;

/// The stack one level of a ray's traversal may take, with a margin over what was measured
/// (the interpreter's frame, deepest of all node kinds and of straight, curved and tapered
/// rays: 1.8 KB optimized, 10 KB unoptimized, which `tests/suite/failures.rs` renders at the limit).
const TRAVERSAL_LEVEL: usize = if cfg!(debug_assertions) {
    16 << 10
} else {
    4 << 10
};

/// The stack one level of the build's bounds walk may take (measured 4.8 KB optimized, 16 KB
/// unoptimized).
const BOUNDS_LEVEL: usize = if cfg!(debug_assertions) {
    32 << 10
} else {
    8 << 10
};

/// What a thread needs besides the levels: shading, the renderer's loop, the curve's scratch.
const BASE: usize = 2 << 20;

/// The stack of a thread that traces rays through paths of up to `depth` nodes. (Only what a
/// thread touches of its stack is backed by memory.)
pub fn traversal_stack(depth: u32) -> usize {
    BASE + depth as usize * TRAVERSAL_LEVEL
}

/// The stack of the thread that walks a model's bounds through paths of up to `depth` nodes.
pub fn bounds_stack(depth: u32) -> usize {
    BASE + depth as usize * BOUNDS_LEVEL
}
