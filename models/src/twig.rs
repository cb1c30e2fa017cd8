//! A twig tapered and twisted as a whole (paper, Figure 2): a square stem with three side
//! shoots and a leading one at every level, leaves at the tips; one T-node at the root tapers
//! the whole graph along its height and twists it about its axis, so the stems spiral and
//! thin towards the top. `taper = 0` and `twist = 0` give the plain twig.

use nlcsg_macro::pl_system;
use nlcsg_runtime::graph::Graph;
use nlcsg_runtime::scene::Scene;
use nlcsg_runtime::system::System;

pl_system!(file = "files/twig.nlcsg", runtime = ::nlcsg_runtime);

/// The optimized graph (what the interpreter runs).
pub fn graph() -> Graph {
    Twig::graph()
}

/// The scene of the model file's `scene` block.
pub fn scene() -> Scene {
    crate::block_scene::<Twig>()
}
