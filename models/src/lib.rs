//! The built-in models of nlcsg: the paper's fractals (and more), written with `pl_system!`,
//! each with a scene that makes a good picture.

use nlcsg_runtime::error::{Error, Result};
use nlcsg_runtime::graph::Graph;
use nlcsg_runtime::model::Model;
use nlcsg_runtime::prepared::Options;
use nlcsg_runtime::scene::Scene;
use nlcsg_runtime::system::System;

pub mod column;
pub mod menger;
pub mod plants;
pub mod sierpinski;
pub mod twig;

/// The scene of system `S`'s `scene` block over the studio defaults: the same rule
/// `nlcsg render` applies to a model file (a block without a camera frames the model's box).
pub fn block_scene<S: System>() -> Scene {
    let block = S::scene_block().unwrap_or_default();
    let unit = nlcsg_runtime::Aabb {
        min: nlcsg_runtime::glam::DVec3::splat(-1.0),
        max: nlcsg_runtime::glam::DVec3::splat(1.0),
    };
    Scene::framing(&unit).with(&block)
}

/// A model, boxed for the registry.
pub type BoxedModel = Box<dyn Model + Send + Sync>;

/// Builds a specialized renderer from parameter overrides (by name) and options.
pub type BuildCompiled = fn(&[(String, f64)], Options) -> Result<BoxedModel>;

/// A model that `nlcsg render <name>` knows.
#[derive(Clone, Copy)]
pub struct BuiltIn {
    pub name: &'static str,
    pub description: &'static str,
    /// The optimized graph, for the interpreter.
    pub graph: fn() -> Graph,
    /// The graph before the compiler's optimizations.
    pub unoptimized_graph: fn() -> Graph,
    /// The specialized renderer at the defaults with overrides applied by name.
    pub compiled: BuildCompiled,
    pub scene: fn() -> Scene,
    /// What the model file's `scene { … }` block says.
    pub scene_block: fn() -> Option<nlcsg_runtime::lang::ir::Scene>,
    /// The model file it is compiled from, in `models/files/` (one file may hold several
    /// systems: the model is the one named `name`).
    pub file: &'static str,
}

/// The compiled renderer of system `S`, boxed for the registry.
pub fn compiled<S: System>(overrides: &[(String, f64)], options: Options) -> Result<BoxedModel> {
    Ok(Box::new(S::with_overrides(overrides)?.build_with(options)?))
}

macro_rules! built_in {
    ($name:literal, $description:literal, $module:ident :: $system:ident) => {
        built_in!($name, $description, $module::$system, $module::scene)
    };
    ($name:literal, $description:literal, $module:ident :: $system:ident, $scene:path) => {
        built_in!(
            $name,
            $description,
            $module::$system,
            $scene,
            concat!($name, ".nlcsg")
        )
    };
    ($name:literal, $description:literal, $module:ident :: $system:ident, $scene:path, $file:expr) => {
        BuiltIn {
            name: $name,
            description: $description,
            graph: <$module::$system as System>::graph,
            unoptimized_graph: <$module::$system as System>::unoptimized_graph,
            compiled: compiled::<$module::$system>,
            scene: $scene,
            scene_block: <$module::$system as System>::scene_block,
            file: $file,
        }
    };
}

/// Every built-in model, by name.
pub fn builtins() -> Vec<BuiltIn> {
    vec![
        built_in!(
            "sierpinski",
            "Sierpinski tetrahedron of spheres (paper, Figure 1); taper > 0 tapers every level, taper_all the whole (Figures 6 and 7)",
            sierpinski::Sierpinski
        ),
        built_in!("menger", "Menger sponge", menger::Menger),
        built_in!(
            "twig",
            "a twig tapered and twisted as a whole (paper, Figure 2)",
            twig::Twig
        ),
        built_in!(
            "twisted_column",
            "a fluted column twisted about its axis",
            column::TwistedColumn,
            column::twisted_scene
        ),
        built_in!(
            "bent_column",
            "a ringed column bent along its height",
            column::BentColumn,
            column::bent_scene
        ),
        built_in!(
            "palm",
            "a palm (paper, Figure 8): a ringed, tapered, leaning trunk and drooping fronds made like the twig",
            plants::Palm,
            plants::palm_scene,
            "palm.nlcsg"
        ),
        built_in!(
            "palms",
            "several palms, each different (paper, Figure 8): the palm used as a node",
            plants::Palms,
            plants::palms_scene
        ),
        built_in!(
            "fence",
            "a fence full of climbing plants twisted round its posts and rails, and a hut (paper, Figure 9 left)",
            plants::Fence,
            plants::fence_scene
        ),
        built_in!(
            "conifer",
            "a conifer: a cone of whorls of drooping limbs (paper, Figure 9 right)",
            plants::Conifer,
            plants::conifer_scene
        ),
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
