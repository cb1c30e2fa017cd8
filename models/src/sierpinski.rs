//! The Sierpinski tetrahedron (paper, Figure 1): a regular tetrahedron with vertices
//! (±1, ±1, ±1) of even sign parity, replaced `depth` times by four copies scaled by 1/2
//! towards its vertices; spheres of radius 1 at the leaves. `taper` tapers every level
//! (Figure 7), `taper_all` the whole (Figure 6); at 0 they are the identity, and cost nothing.

use nlcsg_macro::pl_system;
use nlcsg_runtime::camera::Camera;
use nlcsg_runtime::glam::DVec3;
use nlcsg_runtime::graph::Graph;
use nlcsg_runtime::scene::Scene;
use nlcsg_runtime::system::System;

pl_system! {
    #[runtime = ::nlcsg_runtime]
    /// Sierpinski tetrahedron of spheres (paper, Figure 1).
    pub system Sierpinski {
        param depth = 6;
        param taper = 0;
        param taper_all = 0;
        root gold;

        node gold = material {
            color: (0.85, 0.55, 0.18),
            ambient: 0.12, diffuse: 0.72, specular: 0.55, shininess: 60,
        } -> transform [taper(y: 1 - taper_all * y)] -> tet;
        node tet = if depth > 0 { calc { depth = depth - 1 } -> corners } else { sphere(1.0) };
        node corners = transform [taper(y: 1 - taper * y)] -> union {
            transform [translate(0.5, 0.5, 0.5), scale(0.5)] -> tet,
            transform [translate(0.5, -0.5, -0.5), scale(0.5)] -> tet,
            transform [translate(-0.5, 0.5, -0.5), scale(0.5)] -> tet,
            transform [translate(-0.5, -0.5, 0.5), scale(0.5)] -> tet,
        };
    }
}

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

pub fn scene() -> Scene {
    super::studio::studio(
        Camera {
            position: DVec3::new(3.6, 1.1, 4.7),
            look_at: DVec3::new(0.0, -0.05, 0.0),
            up: DVec3::Y,
            fov_degrees: 34.0,
        },
        -1.0,
    )
}
