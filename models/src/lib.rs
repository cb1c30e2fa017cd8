//! The built-in models of nlcsg: the paper's fractals (and more), each with a scene that makes
//! a good picture. Written with the runtime's builder API until `pl_system!` lands.

use nlcsg_runtime::error::{Error, Result};
use nlcsg_runtime::graph::Graph;
use nlcsg_runtime::scene::Scene;

pub mod menger;
pub mod sierpinski;
mod studio;

/// A model that `nlcsg render <name>` knows.
#[derive(Clone, Copy)]
pub struct BuiltIn {
    pub name: &'static str,
    pub description: &'static str,
    pub graph: fn() -> Graph,
    pub scene: fn() -> Scene,
}

/// Every built-in model, by name.
pub fn builtins() -> Vec<BuiltIn> {
    vec![
        BuiltIn {
            name: "sierpinski",
            description: "Sierpinski tetrahedron of spheres (paper, Figure 1)",
            graph: sierpinski::graph,
            scene: sierpinski::scene,
        },
        BuiltIn {
            name: "menger",
            description: "Menger sponge",
            graph: menger::graph,
            scene: menger::scene,
        },
    ]
}

/// The built-in model called `name`, or an error that lists the valid names.
pub fn find(name: &str) -> Result<BuiltIn> {
    let all = builtins();
    all.iter()
        .find(|m| m.name == name)
        .copied()
        .ok_or_else(|| Error::UnknownModel {
            name: name.to_string(),
            valid: all.iter().map(|m| m.name.to_string()).collect(),
        })
}
