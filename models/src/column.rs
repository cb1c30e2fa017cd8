//! Columns under a single nonlinear T-node each: a fluted column twisted about its axis (a
//! Solomonic column) and a ringed column bent along its height. Base and capital stay straight:
//! they are outside the T-node.

use nlcsg_macro::pl_system;
use nlcsg_runtime::scene::Scene;

pl_system!(
    file = "files/twisted_column.nlcsg",
    runtime = ::nlcsg_runtime
);

pl_system!(file = "files/bent_column.nlcsg", runtime = ::nlcsg_runtime);

/// The scene of the model file's `scene` block.
pub fn twisted_scene() -> Scene {
    crate::block_scene::<TwistedColumn>()
}

/// The scene of the model file's `scene` block.
pub fn bent_scene() -> Scene {
    crate::block_scene::<BentColumn>()
}
