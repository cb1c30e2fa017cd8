//! The command line (clap): `nlcsg render <model or file> …`, `nlcsg list`, `nlcsg check`, and
//! [`main`], which gives a user's own compiled model every flag of `nlcsg render`.

use crate::model_file;
use clap::{Args, Parser, Subcommand, ValueEnum};
use nlcsg_lang::ir;
use nlcsg_models::{builtins, find};
use nlcsg_runtime::error::{Error, Result};
use nlcsg_runtime::glam::DVec3;
use nlcsg_runtime::graph::Graph;
use nlcsg_runtime::interpreter::Interpreter;
use nlcsg_runtime::model::Model;
use nlcsg_runtime::prepared::Options;
use nlcsg_runtime::refine::{Refine, Strategy, Unit};
use nlcsg_runtime::render::{self, Aov, RenderSettings};
use nlcsg_runtime::scene::Scene;
use nlcsg_runtime::system::System;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

#[derive(Parser, Debug)]
#[command(
    name = "nlcsg",
    version,
    about = "Ray tracing of nonlinear CSG-pL-systems: fractals and plants, never expanded"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

// Parsed once per process: the size of a variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand, Debug)]
enum Command {
    /// Render a built-in model or a model file (.nlcsg)
    Render {
        /// A built-in model's name (see `nlcsg list`) or the path of a model file
        model: String,
        /// Which system of a model file holding several [default: the last]
        #[arg(long, value_name = "NAME")]
        system: Option<String>,
        #[command(flatten)]
        flags: RenderFlags,
    },
    /// Chart speed against accuracy: a converged reference, then every setting that trades
    /// one for the other (ε in three units, both refinements, level of detail), compared with
    /// it; writes a chart (PNG) and its figures (CSV beside it)
    Chart {
        /// A built-in model's name (see `nlcsg list`) or the path of a model file
        model: String,
        /// Which system of a model file holding several [default: the last]
        #[arg(long, value_name = "NAME")]
        system: Option<String>,
        /// Renders per setting, the fastest counted (the machine is noisy)
        #[arg(long, value_name = "N", default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=20))]
        repeats: u32,
        /// The flags of every render (-o names the chart: <model>-chart.png by default)
        #[command(flatten)]
        flags: RenderFlags,
    },
    /// List the built-in models, their parameters and defaults
    List,
    /// Check a model file and report every mistake in it, with its line and column
    Check {
        /// The model file
        file: PathBuf,
    },
}

/// The flags of a render: `nlcsg render` and every user binary made with [`main`] share them.
#[derive(Args, Debug, Clone, Default, PartialEq)]
pub struct RenderFlags {
    /// Output image; the extension picks the format: .png (8-bit sRGB) or .exr (32-bit linear)
    #[arg(short = 'o', long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Image width in pixels [default: the scene's, else 640]
    #[arg(long, value_name = "N")]
    pub width: Option<u32>,
    /// Image height in pixels [default: the scene's, else 480]
    #[arg(long, value_name = "N")]
    pub height: Option<u32>,
    /// Samples per pixel, jittered and stratified [default: the scene's, else 4]
    #[arg(long, value_name = "N")]
    pub spp: Option<u32>,
    /// Seed of the jitter; the picture depends on (pixel, sample, seed), never on threads
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Worker threads [default: all cores]
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Set a model parameter (repeatable), e.g. -D depth=8
    #[arg(short = 'D', long = "define", value_name = "NAME=VALUE", value_parser = parse_define)]
    pub defines: Vec<(String, f64)>,
    /// Camera position [default: the scene's]
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3)]
    pub camera: Option<DVec3>,
    /// The point the camera looks at [default: the scene's]
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3)]
    pub look_at: Option<DVec3>,
    /// Horizontal field of view in degrees, like POV-Ray's `angle` [default: the scene's]
    #[arg(long, value_name = "DEGREES")]
    pub fov: Option<f64>,
    /// Mirror reflection depth [default: the scene's, else 3]
    #[arg(long, value_name = "N")]
    pub bounces: Option<u32>,
    /// Write this channel instead of the shaded picture: mask, depth or normal
    #[arg(long, value_name = "CHANNEL", value_parser = parse_aov)]
    pub aov: Option<Aov>,
    /// Curved-ray tolerance: E in the T-node's frame (default 1e-5), `Ew` in world units,
    /// `Epx` as a fraction of a pixel's footprint
    #[arg(long, value_name = "E", value_parser = parse_epsilon, allow_hyphen_values = true)]
    pub epsilon: Option<Epsilon>,
    /// How curved rays are refined: lazy (only where a segment's tube nears a leaf) or
    /// up-front (the whole clipped ray first, the paper's)
    #[arg(long, value_enum, value_name = "STRATEGY")]
    pub refine: Option<RefineArg>,
    /// Level of detail: an instance smaller on screen than this many pixels ends its
    /// recursion at its terminal branch (0: every instance to full depth) [default: 0]
    #[arg(long, value_name = "PX", value_parser = parse_lod, allow_hyphen_values = true)]
    pub lod: Option<f64>,
    /// The most states the bounds cache keeps [default: 65536]; states past it are not culled.
    /// A scene of many varied instances may need more: each state costs about 100 bytes
    #[arg(long, value_name = "N", value_parser = parse_bounds_cap)]
    pub bounds_cap: Option<usize>,
    /// Print rays, box tests and node visits per ray, cache and model bytes, curved rays,
    /// time and peak memory
    #[arg(long)]
    pub stats: bool,
    /// Render through the interpreter (the graph as data) instead of the compiled renderer:
    /// the same picture, bit for bit
    #[arg(long)]
    pub interpret: bool,
    /// No progress bar (it is hidden anyway when stderr is not a terminal)
    #[arg(long)]
    pub no_progress: bool,
}

/// `--refine`'s choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RefineArg {
    Lazy,
    UpFront,
}

/// `--epsilon`: a tolerance and what it is measured in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Epsilon {
    Local(f64),
    World(f64),
    /// A fraction of the pixel footprint, resolved against the camera when rendering.
    Pixels(f64),
}

fn parse_define(s: &str) -> std::result::Result<(String, f64), String> {
    let (name, v) = s
        .split_once('=')
        .ok_or_else(|| format!("-D expects name=value, got `{s}`"))?;
    let name = name.trim();
    let value: f64 = v
        .trim()
        .parse()
        .map_err(|_| format!("-D {name}: `{v}` is not a number"))?;
    if !value.is_finite() {
        return Err(format!(
            "parameter `{name}`: {value} is not a finite number"
        ));
    }
    Ok((name.to_string(), value))
}

fn parse_vec3(v: &str) -> std::result::Result<DVec3, String> {
    let parts: Vec<&str> = v.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("expected x,y,z, got `{v}`"));
    }
    let mut c = [0.0; 3];
    for (slot, p) in c.iter_mut().zip(&parts) {
        let x: f64 = p
            .trim()
            .parse()
            .map_err(|_| format!("`{p}` is not a number"))?;
        if !x.is_finite() {
            return Err(format!("`{p}` is not a finite number"));
        }
        *slot = x;
    }
    Ok(DVec3::from_array(c))
}

fn parse_aov(v: &str) -> std::result::Result<Aov, String> {
    match v {
        "shaded" | "mask" | "depth" | "normal" => Aov::parse(v).map_err(|e| e.to_string()),
        _ => Err(format!(
            "unknown channel `{v}`; choose mask, depth or normal"
        )),
    }
}

/// The finest `--epsilon` (in any unit): f64's relative precision times a margin.
pub const MIN_EPSILON: f64 = 1e-13;

fn parse_epsilon(v: &str) -> std::result::Result<Epsilon, String> {
    let (num, make): (&str, fn(f64) -> Epsilon) = if let Some(n) = v.strip_suffix("px") {
        (n, Epsilon::Pixels)
    } else if let Some(n) = v.strip_suffix('w') {
        (n, Epsilon::World)
    } else {
        (v, Epsilon::Local)
    };
    match num.parse::<f64>() {
        // Below about 1e-13 of a unit object, f64 cannot place the polyline's points any
        // closer: refinement would only run into its caps.
        Ok(e) if e.is_finite() && e > 0.0 && e < MIN_EPSILON => Err(format!(
            "`{v}` is finer than f64 can resolve; use {MIN_EPSILON:e} or more"
        )),
        Ok(e) if e.is_finite() && e > 0.0 => Ok(make(e)),
        _ => Err(format!(
            "`{v}` must be a positive number, optionally followed by w or px"
        )),
    }
}

impl RenderFlags {
    /// The render settings: these flags over the scene block's defaults over the built-in ones.
    pub fn settings(&self, block: &ir::Scene) -> RenderSettings {
        let d = RenderSettings::default();
        RenderSettings {
            width: self.width.or(block.width).unwrap_or(d.width),
            height: self.height.or(block.height).unwrap_or(d.height),
            spp: self.spp.or(block.spp).unwrap_or(d.spp),
            seed: self.seed.unwrap_or(d.seed),
            threads: self.threads,
            aov: self.aov.unwrap_or(d.aov),
            max_bounces: self.bounces.or(block.bounces).unwrap_or(d.max_bounces),
            progress: !self.no_progress && std::io::stderr().is_terminal(),
            count: self.stats,
            lod: self.lod.unwrap_or(d.lod),
        }
    }

    /// The scene: the block over the studio defaults framing `bounds`, then the camera flags.
    pub fn scene(&self, block: &ir::Scene, bounds: &nlcsg_runtime::Aabb) -> Scene {
        let mut scene = Scene::framing(bounds).with(block);
        if let Some(c) = self.camera {
            scene.camera.position = c;
        }
        if let Some(l) = self.look_at {
            scene.camera.look_at = l;
        }
        if let Some(f) = self.fov {
            scene.camera.fov_degrees = f;
        }
        scene
    }

    /// The preparation options: refinement and the bounds cap.
    pub fn options(&self) -> Options {
        let mut refine = Refine::default();
        if let Some(s) = self.refine {
            refine.strategy = match s {
                RefineArg::Lazy => Strategy::Lazy,
                RefineArg::UpFront => Strategy::UpFront,
            };
        }
        match self.epsilon {
            None => {}
            Some(Epsilon::Local(e)) => {
                refine.epsilon = e;
                refine.unit = Unit::Local;
            }
            Some(Epsilon::World(e)) => {
                refine.epsilon = e;
                refine.unit = Unit::World;
            }
            Some(Epsilon::Pixels(e)) => {
                // Of each ray's own footprint, which the renderer gives it.
                refine.epsilon = e;
                refine.unit = Unit::Pixel;
            }
        }
        let defaults = Options::default();
        Options {
            refine,
            bounds_cap: self.bounds_cap.unwrap_or(defaults.bounds_cap),
            ..defaults
        }
    }
}

fn parse_lod(s: &str) -> std::result::Result<f64, String> {
    let px: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number of pixels"))?;
    nlcsg_runtime::lod::check_pixels(px).map_err(|e| e.to_string())
}

/// The most bounds-cache states `--bounds-cap` allows: 2^26 states are several GB.
const MAX_BOUNDS_CAP: usize = 1 << 26;

fn parse_bounds_cap(s: &str) -> std::result::Result<usize, String> {
    let n: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number of states"))?;
    if n == 0 || n > MAX_BOUNDS_CAP {
        return Err(format!(
            "{n} states: the bounds cap is from 1 to {MAX_BOUNDS_CAP}"
        ));
    }
    Ok(n)
}

/// A model to render: its graph, its scene block, and how to build its compiled renderer
/// (none for a model file, which the interpreter runs).
pub(crate) struct Target {
    pub(crate) name: String,
    pub(crate) graph: Graph,
    pub(crate) block: ir::Scene,
    compiled: Option<BuildModel>,
}

type BuildModel = Box<dyn Fn(&[(String, f64)], Options) -> Result<BoxedModel>>;

type BoxedModel = Box<dyn Model + Send + Sync>;

/// One render of a target, with the model that made it.
pub(crate) struct Rendered {
    pub(crate) out: render::RenderOutput,
    pub(crate) model: BoxedModel,
    pub(crate) interpreted: bool,
}

/// Builds `target`'s model and renders it as `flags` say: the one render path of every
/// command (the picture is not written).
pub(crate) fn render_with(target: &Target, flags: &RenderFlags) -> Result<Rendered> {
    let settings = flags.settings(&target.block);
    let values = target.graph.values_with(&flags.defines)?;
    let options = flags.options();
    let interpreted = flags.interpret || target.compiled.is_none();
    let model: BoxedModel = match target.compiled {
        Some(ref build) if !flags.interpret => build(&flags.defines, options)?,
        _ => Box::new(Interpreter::with_options(&target.graph, &values, options)?),
    };
    let scene = flags.scene(&target.block, &model.bounds());
    let out = render::render(&*model, &scene, &settings)?;
    Ok(Rendered {
        out,
        model,
        interpreted,
    })
}

/// Renders `target` as `flags` say and writes the picture (and `--stats`).
fn render_target(target: &Target, flags: &RenderFlags) -> Result<()> {
    let output = flags
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.png", target.name)));
    let Rendered {
        mut out,
        model,
        interpreted,
    } = render_with(target, flags)?;
    if flags.aov == Some(Aov::Depth) && output.extension().is_some_and(|e| e == "png") {
        render::depth_for_display(&mut out.film);
    }
    out.film.write(&output)?;
    if flags.stats {
        eprint!("{}", stats_text(&*model, interpreted, &out.stats));
    }
    Ok(())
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
        return Ok(Target {
            name,
            graph: file.graph,
            block: file.scene,
            compiled: None,
        });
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
    })
}

/// Parses the arguments of `nlcsg render` (without `render`): the model and the flags.
pub fn parse_render<I, T>(args: I) -> Result<(String, RenderFlags)>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let all = ["nlcsg".into(), "render".into()]
        .into_iter()
        .chain(args.into_iter().map(Into::into));
    match parse::<Cli, _, std::ffi::OsString>(all)?.command {
        Command::Render { model, flags, .. } => Ok((model, flags)),
        _ => unreachable!("the arguments start with `render`"),
    }
}

/// Runs the `nlcsg` command on `args` (without the program name).
pub fn run<I, T>(args: I) -> Result<()>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = parse::<Cli, _, _>(
        std::iter::once("nlcsg".into()).chain(args.into_iter().map(Into::into)),
    )?;
    match cli.command {
        Command::Render {
            model,
            system,
            flags,
        } => render_target(&target(&model, system.as_deref())?, &flags),
        Command::Chart {
            model,
            system,
            repeats,
            flags,
        } => {
            let request = crate::chart::ChartRequest {
                model: &model,
                system: system.as_deref(),
                flags: &flags,
                repeats,
                progress: !flags.no_progress && std::io::stderr().is_terminal(),
            };
            crate::chart::run(&request, flags.output.clone())
        }
        Command::List => {
            print!("{}", list_text());
            Ok(())
        }
        Command::Check { file } => {
            let f = model_file::load(&file, None)?;
            println!(
                "{}: model `{}` is fine ({} parameters, {} nodes)",
                file.display(),
                f.graph.name,
                f.graph.param_names().len(),
                f.graph.nodes.len()
            );
            Ok(())
        }
    }
}

/// Parses arguments; help and version are printed here and end the process, anything else
/// wrong is one line: clap's message with its tip, if it has one.
fn parse<P: Parser, I, T>(args: I) -> Result<P>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    P::try_parse_from(args).map_err(|e| {
        use clap::error::ErrorKind;
        if matches!(
            e.kind(),
            ErrorKind::DisplayHelp
                | ErrorKind::DisplayVersion
                | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
        ) {
            e.exit();
        }
        let text = e.render().to_string();
        let mut lines = text
            .lines()
            .map(str::trim)
            .filter(|l| {
                l.starts_with("error:") || l.starts_with("tip:") || l.starts_with("[possible")
            })
            .map(|l| l.trim_start_matches("error: ").to_string());
        let first = lines.next().unwrap_or_else(|| text.trim().to_string());
        let rest: Vec<String> = lines.collect();
        let mut message = first;
        for r in rest {
            message += "; ";
            message += &r;
        }
        Error::Usage(format!("{message} (see --help)"))
    })
}

/// The whole command line for a user's own compiled model: `main::<MySystem>()` in a binary
/// gives it every flag of `nlcsg render` (`--width`, `-D`, `--stats`, `--interpret`, …).
pub fn main<S: System>() {
    #[derive(Parser, Debug)]
    #[command(about = "Render this model (a compiled nonlinear CSG-pL-system)")]
    struct UserCli {
        #[command(flatten)]
        flags: RenderFlags,
    }
    let result = parse::<UserCli, _, _>(std::env::args_os()).and_then(|cli| {
        let target = Target {
            name: S::NAME.to_string(),
            graph: S::graph(),
            block: S::scene_block().unwrap_or_default(),
            compiled: Some(Box::new(nlcsg_models::compiled::<S>)),
        };
        render_target(&target, &cli.flags)
    });
    exit_on_error(result);
}

/// Prints an error (a model file's report as it is, anything else as one line) and exits 2.
pub fn exit_on_error(result: Result<()>) {
    if let Err(e) = result {
        match &e {
            Error::ModelFile { .. } => eprintln!("{e}"),
            _ => eprintln!("error: {e}"),
        }
        std::process::exit(2);
    }
}

pub fn list_text() -> String {
    let mut s = String::new();
    for m in builtins() {
        let g = (m.graph)();
        let params: Vec<String> = g
            .params
            .iter()
            .filter(|p| !p.local)
            .map(|p| format!("{} = {}", p.name, p.default))
            .collect();
        s += &format!(
            "{:<15} {}\n{:<15} parameters: {}\n",
            m.name,
            m.description,
            "",
            params.join(", ")
        );
    }
    s
}

/// Peak resident memory of this process, from /proc (Linux), in bytes.
pub fn peak_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

pub fn stats_text(model: &dyn Model, interpreted: bool, s: &render::RenderStats) -> String {
    let t = &s.traversal;
    let rays = t.rays.max(1) as f64;
    let secs = s.elapsed.as_secs_f64();
    let mem = &s.memory;
    let mut o = String::new();
    o += &format!(
        "model              {} ({})\n",
        model.name(),
        if interpreted {
            "interpreted"
        } else {
            "compiled"
        }
    );
    o += &format!(
        "rays               {} ({} camera, {} shadow and reflection)\n",
        t.rays,
        s.camera_rays,
        t.rays.saturating_sub(s.camera_rays)
    );
    o += &format!("box tests per ray  {:.2}\n", t.box_tests as f64 / rays);
    o += &format!("node visits / ray  {:.2}\n", t.node_visits as f64 / rays);
    o += &format!(
        "primitive tests    {:.2} per ray\n",
        t.primitive_tests as f64 / rays
    );
    o += &format!(
        "bounds cache       {} entries, {} misses while rendering\n",
        mem.cache_entries, t.bounds_misses
    );
    o += &format!(
        "model state        {} bytes (graph {} + cache {})\n",
        mem.total_bytes(),
        mem.graph_bytes,
        mem.cache_bytes
    );
    o += &format!("recursion cutoffs  {}\n", t.recursion_cutoffs);
    o += &format!("invalid instances  {}\n", t.invalid_instances);
    if t.lod_cuts > 0 {
        o += &format!(
            "level of detail    {} recursions ended at their terminal branch\n",
            t.lod_cuts
        );
    }
    let r = &s.refine;
    if r.polylines > 0 {
        o += &format!(
            "curved rays        {} polylines, {:.1} points kept and {:.1} evaluated each, {} capped (a capped ray's segments that missed ε are not traced: holes, never false hits)\n",
            r.polylines,
            r.points as f64 / r.polylines as f64,
            r.evaluations as f64 / r.polylines as f64,
            r.capped
        );
    }
    o += &format!(
        "time               {:.3} s ({:.3} Mrays/s)\n",
        secs,
        t.rays as f64 / secs.max(1e-9) / 1e6
    );
    if let Some(b) = peak_rss_bytes() {
        o += &format!(
            "peak memory        {:.1} MB (whole process)\n",
            b as f64 / 1e6
        );
    }
    o
}
