//! The Sierpinski tetrahedron (paper, Figure 1): a regular tetrahedron with vertices
//! (±1, ±1, ±1) of even sign parity, replaced `depth` times by four copies scaled by 1/2
//! towards its vertices; spheres of radius 1 at the leaves.
//!
//! ```text
//! tet     = if depth > 0 { calc { depth = depth - 1 } -> corners } else { sphere(1) }
//! corners = union { [translate(v/2), scale(1/2)] -> tet  for v in the 4 vertices }
//! ```

use nlcsg_runtime::builder::*;
use nlcsg_runtime::camera::Camera;
use nlcsg_runtime::expr::Expr;
use nlcsg_runtime::glam::DVec3;
use nlcsg_runtime::graph::Graph;
use nlcsg_runtime::material::Finish;
use nlcsg_runtime::scene::Scene;

/// The vertices of the tetrahedron: even sign parity.
pub const VERTICES: [[f64; 3]; 4] = [
    [1.0, 1.0, 1.0],
    [1.0, -1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
];

pub fn graph() -> Graph {
    let mut b = GraphBuilder::new("sierpinski");
    let depth = b.param("depth", 6.0);
    let tet = b.declare("tet");
    let children: Vec<_> = VERTICES
        .iter()
        .map(|v| {
            b.anon(transform(
                [translate(v[0] / 2.0, v[1] / 2.0, v[2] / 2.0), scale(0.5)],
                tet,
            ))
        })
        .collect();
    let corners = b.add("corners", union(children));
    let next = b.add("next", calc([(depth, depth - 1.0)], corners));
    let leaf = b.add("leaf", sphere(1.0));
    b.define(tet, select(Expr::from(depth).gt(0.0), next, leaf));
    let finish = Finish {
        ambient: 0.12,
        diffuse: 0.72,
        specular: 0.55,
        shininess: 60.0,
        reflection: 0.0,
    };
    let root = b.add("gold", material([0.85, 0.55, 0.18], finish, tet));
    b.finish(root)
        .expect("the built-in Sierpinski graph is valid")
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
