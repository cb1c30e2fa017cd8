//! The Menger sponge: the cube [-1, 1]³ replaced `depth` times by the 20 of its 27 thirds that
//! are not in the middle of a face or at the centre.

use nlcsg_macro::pl_system;
use nlcsg_runtime::camera::Camera;
use nlcsg_runtime::glam::DVec3;
use nlcsg_runtime::graph::Graph;
use nlcsg_runtime::scene::Scene;
use nlcsg_runtime::system::System;

pl_system! {
    #[runtime = ::nlcsg_runtime]
    /// Menger sponge.
    pub system Menger {
        param depth = 3;
        root stone;

        node stone = material {
            color: (0.62, 0.70, 0.78),
            ambient: 0.14, diffuse: 0.75, specular: 0.25, shininess: 30,
        } -> sponge;
        node sponge = if depth > 0 { calc { depth = depth - 1 } -> cubes } else { box(-1, -1, -1, 1, 1, 1) };
        node cubes = union {
            transform [translate(-2.0 / 3.0, -2.0 / 3.0, -2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(-2.0 / 3.0, -2.0 / 3.0, 0.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(-2.0 / 3.0, -2.0 / 3.0, 2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(-2.0 / 3.0, 0.0, -2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(-2.0 / 3.0, 0.0, 2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(-2.0 / 3.0, 2.0 / 3.0, -2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(-2.0 / 3.0, 2.0 / 3.0, 0.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(-2.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(0.0, -2.0 / 3.0, -2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(0.0, -2.0 / 3.0, 2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(0.0, 2.0 / 3.0, -2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(0.0, 2.0 / 3.0, 2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(2.0 / 3.0, -2.0 / 3.0, -2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(2.0 / 3.0, -2.0 / 3.0, 0.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(2.0 / 3.0, -2.0 / 3.0, 2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(2.0 / 3.0, 0.0, -2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(2.0 / 3.0, 0.0, 2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(2.0 / 3.0, 2.0 / 3.0, -2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(2.0 / 3.0, 2.0 / 3.0, 0.0), scale(1.0 / 3.0)] -> sponge,
            transform [translate(2.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0), scale(1.0 / 3.0)] -> sponge,
        };
    }
}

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

pub fn scene() -> Scene {
    super::studio::studio(
        Camera {
            position: DVec3::new(3.9, 2.7, 5.0),
            look_at: DVec3::new(0.0, -0.2, 0.0),
            up: DVec3::Y,
            fov_degrees: 38.0,
        },
        -1.0,
    )
}
