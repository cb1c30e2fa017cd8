//! A twig tapered and twisted as a whole (paper, Figure 2): a square stem with three side
//! shoots and a leading one at every level, leaves at the tips; one T-node at the root tapers
//! the whole graph along its height and twists it about its axis, so the stems spiral and
//! thin towards the top. `taper = 0` and `twist = 0` give the plain twig.

use nlcsg_macro::pl_system;
use nlcsg_runtime::camera::Camera;
use nlcsg_runtime::glam::DVec3;
use nlcsg_runtime::graph::Graph;
use nlcsg_runtime::scene::Scene;
use nlcsg_runtime::system::System;

pl_system! {
    #[runtime = ::nlcsg_runtime]
    /// A twig tapered and twisted as a whole (paper, Figure 2).
    pub system Twig {
        param depth = 3;
        // How much thinner the top is: the profile is 1 − taper·y/3 over the height 0..3.
        param taper = 0.6;
        // Twist rate, radians per unit of height.
        param twist = 0.9;
        root wood;

        node wood = material {
            color: (0.45, 0.30, 0.17),
            ambient: 0.12, diffuse: 0.8, specular: 0.1, shininess: 12,
        } -> transform [twist(y: twist * y), taper(y: 1 - taper * y / 3)] -> shoot;
        node shoot = if depth > 0 {
            calc { depth = depth - 1 } -> union {
                box(-0.09, 0, -0.09, 0.09, 1.02, 0.09),
                transform [translate(0, 1, 0), rotate(y: 45), scale(0.62)] -> shoot,
                transform [translate(0, 0.3, 0), rotate(z: 50), scale(0.6)] -> shoot,
                transform [translate(0, 0.55, 0), rotate(y: 120), rotate(z: 46), scale(0.56)] -> shoot,
                transform [translate(0, 0.8, 0), rotate(y: 240), rotate(z: 42), scale(0.5)] -> shoot,
            }
        } else {
            leaf
        };
        node leaf = material {
            color: (0.22, 0.55, 0.14),
            ambient: 0.12, diffuse: 0.75, specular: 0.25, shininess: 30,
        } -> transform [translate(0, 0.12, 0), scale(0.6, 1.2, 0.25)] -> sphere(0.3);
    }
}

/// The optimized graph (what the interpreter runs).
pub fn graph() -> Graph {
    Twig::graph()
}

pub fn scene() -> Scene {
    super::studio::studio(
        Camera {
            position: DVec3::new(3.0, 2.1, 3.8),
            look_at: DVec3::new(0.0, 1.2, 0.0),
            up: DVec3::Y,
            fov_degrees: 40.0,
        },
        0.0,
    )
}
