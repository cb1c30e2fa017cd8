//! What a command renders: a built-in model or a model file, found by name or path, with its
//! scene block and (for a built-in) its compiled renderer; and the one render path every
//! command takes.

use crate::flags::RenderFlags;
use crate::model_file;
use crate::usage::{CliError as Error, CliResult as Result};
use nlcsg_lang::ir;
use nlcsg_models::find;
use nlcsg_runtime::graph::Graph;
use nlcsg_runtime::interpreter::Interpreter;
use nlcsg_runtime::model::Model;
use nlcsg_runtime::prepared::Options;
use nlcsg_runtime::render::camera::{Camera, Orbit};
use nlcsg_runtime::render::{self, RenderSettings};
use std::path::Path;

/// A model to render: its graph, its scene block, and how to build its compiled renderer
/// (none for a model file, which the interpreter runs).
pub(crate) struct Target {
    pub(crate) name: String,
    pub(crate) graph: Graph,
    pub(crate) block: ir::Scene,
    pub(crate) compiled: Option<BuildModel>,
    /// For a model file: its text and where its nodes are, to report what building it finds
    /// at its place.
    pub(crate) file: Option<FileSource>,
}

/// A model file's text (as written, and with the files it uses, named by their paths) and the
/// places of its nodes.
pub(crate) struct FileSource {
    pub(crate) text: String,
    pub(crate) sources: nlcsg_lang::imports::Sources,
    pub(crate) places: model_file::Places,
}

impl Target {
    /// A target of model file `file`, named `name`.
    pub(crate) fn of_file(name: String, file: model_file::ModelFile) -> Target {
        Target {
            name,
            graph: file.graph,
            block: file.scene,
            compiled: None,
            file: Some(FileSource {
                text: file.source,
                sources: file.sources,
                places: file.places,
            }),
        }
    }

    /// Builds the model to render at `flags` (compiled, or the interpreter), an error building
    /// a model file's at the place of its node.
    pub(crate) fn build(&self, flags: &RenderFlags) -> Result<(BoxedModel, bool)> {
        let built = (|| -> nlcsg_runtime::Result<(BoxedModel, bool)> {
            let values = self.graph.values_with(&flags.defines)?;
            let options = flags.options();
            Ok(match self.compiled {
                Some(ref build) if !flags.interpret => (build(&flags.defines, options)?, false),
                _ => (
                    Box::new(Interpreter::with_options(&self.graph, &values, options)?)
                        as BoxedModel,
                    true,
                ),
            })
        })();
        match (built, &self.file) {
            (Err(e), Some(f)) => Err(f.places.placed(&f.sources, e).into()),
            (built, _) => Ok(built?),
        }
    }
}

pub(crate) type BuildModel =
    Box<dyn Fn(&[(String, f64)], Options) -> nlcsg_runtime::Result<BoxedModel> + Send + Sync>;

pub(crate) type BoxedModel = Box<dyn Model + Send + Sync>;

/// A built model that renders may share (the preview keeps its last few).
pub(crate) type SharedModel = std::sync::Arc<dyn Model + Send + Sync>;

/// One render of a target, with the model that made it and the camera it looked through.
pub(crate) struct Rendered {
    pub(crate) out: render::RenderOutput,
    pub(crate) model: SharedModel,
    pub(crate) interpreted: bool,
    pub(crate) camera: Camera,
    /// The scene it was rendered in (the camera included).
    pub(crate) scene: nlcsg_runtime::scene::Scene,
}

/// What a viewer steers a render with while it runs: a flag that stops it, its progress, and
/// the camera moved from the scene's by the mouse (`Camera::orbited`).
#[derive(Clone, Debug, Default)]
pub(crate) struct Live {
    pub(crate) cancel: render::Cancel,
    pub(crate) progress: render::Progress,
    pub(crate) orbit: Orbit,
}

/// Builds `target`'s model and renders it as `flags` say: the one render path of every
/// command (the picture is not written).
pub(crate) fn render_with(target: &Target, flags: &RenderFlags) -> Result<Rendered> {
    render_live(target, flags, &Live::default())
}

/// [`render_with`], steered by a viewer: stopped (`RtError::Cancelled`) once `live.cancel` is
/// set, its progress in `live.progress`, the camera orbited.
pub(crate) fn render_live(target: &Target, flags: &RenderFlags, live: &Live) -> Result<Rendered> {
    let (model, interpreted) = target.build(flags)?;
    render_built(target, flags, live, (model.into(), interpreted))
}

/// [`render_live`] with the model built already (`interpreted`: by the interpreter), as
/// `target.build(flags)` builds it.
pub(crate) fn render_built(
    target: &Target,
    flags: &RenderFlags,
    live: &Live,
    (model, interpreted): (SharedModel, bool),
) -> Result<Rendered> {
    let settings = RenderSettings {
        cancel: live.cancel.clone(),
        tiles: live.progress.clone(),
        ..flags.settings(&target.block)
    };
    let mut scene = flags.scene(&target.block, &model.bounds());
    // A frame of a sequence moves the camera along its path, then as the viewer turned it.
    let (yaw, along) = crate::frames::camera_at(flags, flags.frame.unwrap_or(0));
    if let Some(to) = flags.camera_to {
        scene.camera.position = scene.camera.position.lerp(to, along);
    }
    let orbit = Orbit {
        yaw: live.orbit.yaw + yaw,
        ..live.orbit
    };
    scene.camera = scene.camera.orbited(&orbit);
    let out = render::render(&*model, &scene, &settings)?;
    Ok(Rendered {
        out,
        model,
        interpreted,
        camera: scene.camera,
        scene,
    })
}

/// Readies a rendered film to be written: a depth channel in an 8-bit PNG is scaled to show
/// (an EXR keeps the distances).
pub(crate) fn film_for(film: &mut render::film::Film, flags: &RenderFlags, png: bool) {
    if png && flags.aov == Some(render::Aov::Depth) {
        render::depth_for_display(film);
    }
}

pub(crate) fn target(model: &str, system: Option<&str>) -> Result<Target> {
    if model_file::is_path(model) {
        let file = model_file::load(Path::new(model), system)?;
        let name = match system {
            Some(_) => file.graph.name.clone(),
            None => Path::new(model)
                .file_stem()
                .map_or_else(|| file.graph.name.clone(), |s| s.to_string_lossy().into()),
        };
        return Ok(Target::of_file(name, file));
    }
    if system.is_some() {
        return Err(Error::Usage(
            "--system chooses a system of a model file; a built-in model is one already".into(),
        ));
    }
    let built_in = find(model)?;
    Ok(Target {
        name: built_in.name.to_string(),
        graph: (built_in.graph)(),
        block: (built_in.scene_block)().unwrap_or_default(),
        compiled: Some(Box::new(built_in.compiled)),
        file: None,
    })
}

/// What the render's figures say of how the model is written (see
/// [`nlcsg_runtime::trace::hints`]); `counted`: it ran with `--stats`.
pub fn hints(
    model: &dyn nlcsg_runtime::model::Model,
    stats: &nlcsg_runtime::render::RenderStats,
    counted: bool,
) -> Vec<String> {
    model.prepared().map_or_else(Vec::new, |pre| {
        nlcsg_runtime::trace::hints::hints(
            pre,
            &stats.traversal,
            &stats.refine,
            stats.camera_rays,
            counted,
        )
    })
}
