//! The Menger sponge: the cube [-1, 1]³ replaced `depth` times by the 20 of its 27 thirds that
//! are not in the middle of a face or at the centre.

use nlcsg_runtime::builder::*;
use nlcsg_runtime::camera::Camera;
use nlcsg_runtime::expr::Expr;
use nlcsg_runtime::glam::DVec3;
use nlcsg_runtime::graph::Graph;
use nlcsg_runtime::material::Finish;
use nlcsg_runtime::scene::Scene;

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

pub fn graph() -> Graph {
    let mut b = GraphBuilder::new("menger");
    let depth = b.param("depth", 3.0);
    let sponge = b.declare("sponge");
    let children: Vec<_> = offsets()
        .iter()
        .map(|o| {
            b.anon(transform(
                [translate(o[0], o[1], o[2]), scale(1.0 / 3.0)],
                sponge,
            ))
        })
        .collect();
    let cubes = b.add("cubes", union(children));
    let next = b.add("next", calc([(depth, depth - 1.0)], cubes));
    let leaf = b.add("leaf", cuboid([-1.0; 3], [1.0; 3]));
    b.define(sponge, select(Expr::from(depth).gt(0.0), next, leaf));
    let finish = Finish {
        ambient: 0.14,
        diffuse: 0.75,
        specular: 0.25,
        shininess: 30.0,
        reflection: 0.0,
    };
    let root = b.add("stone", material([0.62, 0.70, 0.78], finish, sponge));
    b.finish(root).expect("the built-in Menger graph is valid")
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
