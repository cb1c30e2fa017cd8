//! The Sierpinski tetrahedron (paper, Figure 1): a regular tetrahedron with vertices
//! (±1, ±1, ±1) of even sign parity, replaced `depth` times by four copies scaled by 1/2
//! towards its vertices; spheres of radius 1 at the leaves. `taper` tapers every level
//! (Figure 7), `taper_all` the whole (Figure 6); at 0 they are the identity, and cost nothing.

use nlcsg_macro::pl_system;
use nlcsg_runtime::graph::Graph;
use nlcsg_runtime::scene::Scene;
use nlcsg_runtime::system::System;

pl_system!(file = "files/sierpinski.nlcsg", runtime = ::nlcsg_runtime);

/// The vertices of the tetrahedron: even sign parity.
pub const VERTICES: [[f64; 3]; 4] = [
    [1.0, 1.0, 1.0],
    [1.0, -1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
];

/// The optimized graph (what the interpreter runs).
pub fn graph() -> Graph {
    Sierpinski::graph()
}

/// The scene of the model file's `scene` block.
pub fn scene() -> Scene {
    crate::block_scene::<Sierpinski>()
}
