//! The paper's plants (Figures 8 and 9): a palm and a grove of palms (the grove's file uses the
//! palm's, `use "palm.nlcsg";`, and the palm as a node), a fence full of climbing plants with
//! a hut, and a conifer.

use nlcsg_macro::pl_system;
use nlcsg_runtime::scene::Scene;

// The grove's file uses the palm's: both systems come of it.
pl_system!(file = "files/palms.nlcsg", runtime = ::nlcsg_runtime);
pl_system!(file = "files/fence.nlcsg", runtime = ::nlcsg_runtime);
pl_system!(file = "files/conifer.nlcsg", runtime = ::nlcsg_runtime);

/// The scene of the palm's `scene` block.
pub fn palm_scene() -> Scene {
    crate::block_scene::<Palm>()
}

/// The scene of the grove's `scene` block.
pub fn palms_scene() -> Scene {
    crate::block_scene::<Palms>()
}

/// The scene of the fence's `scene` block.
pub fn fence_scene() -> Scene {
    crate::block_scene::<Fence>()
}

/// The scene of the conifer's `scene` block.
pub fn conifer_scene() -> Scene {
    crate::block_scene::<Conifer>()
}
