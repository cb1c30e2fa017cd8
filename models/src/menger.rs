//! The Menger sponge: the cube [-1, 1]³ replaced `depth` times by the 20 of its 27 thirds that
//! are not in the middle of a face or at the centre.

use nlcsg_macro::pl_system;
use nlcsg_runtime::graph::Graph;
use nlcsg_runtime::scene::Scene;
use nlcsg_runtime::system::System;

pl_system!(file = "files/menger.nlcsg", runtime = ::nlcsg_runtime);

/// The offsets of the 20 kept sub-cubes.
pub fn offsets() -> Vec<[f64; 3]> {
    let mut v = vec![];
    for i in -1..=1i32 {
        for j in -1..=1i32 {
            for k in -1..=1i32 {
                if [i, j, k].iter().filter(|&&c| c == 0).count() < 2 {
                    v.push([
                        i as f64 * 2.0 / 3.0,
                        j as f64 * 2.0 / 3.0,
                        k as f64 * 2.0 / 3.0,
                    ]);
                }
            }
        }
    }
    v
}

/// The optimized graph (what the interpreter runs).
pub fn graph() -> Graph {
    Menger::graph()
}

/// The scene of the model file's `scene` block.
pub fn scene() -> Scene {
    crate::block_scene::<Menger>()
}
