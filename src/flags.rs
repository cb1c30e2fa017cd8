//! The flags of a render (clap): what `nlcsg render`, `nlcsg chart` and every user binary made
//! with [`crate::cli::main`] share, and how they become render settings, a scene and options.

use clap::{Args, ValueEnum};
use nlcsg_lang::ir;
use nlcsg_runtime::glam::DVec3;
use nlcsg_runtime::graph::packed_maps::PackMaps;
use nlcsg_runtime::prepared::Options;
use nlcsg_runtime::refine::{Refine, Strategy, Unit};
use nlcsg_runtime::render::shard::Shard;
use nlcsg_runtime::render::{Aov, RenderSettings};
use nlcsg_runtime::scene::Scene;
use std::io::IsTerminal;
use std::path::PathBuf;

/// The flags of a render: `nlcsg render` and every user binary made with [`crate::cli::main`]
/// share them.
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
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub camera: Option<DVec3>,
    /// The point the camera looks at [default: the scene's]
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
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
    /// Trace rays through a bend as curved rays everywhere, also beyond its region, where the
    /// bend is a rigid motion and they are traced straight otherwise (for comparison)
    #[arg(long)]
    pub curved_rigid_parts: bool,
    /// Trace rays through a linear taper as curved rays, refined against the whole subtree,
    /// not in closed form with only the primitives' parts refined (for comparison)
    #[arg(long)]
    pub curved_tapers: bool,
    /// Trace a recursion through a union level by level, as written, not as a balanced
    /// hierarchy over its instances (the same picture; for comparison)
    #[arg(long)]
    pub chains_as_written: bool,
    /// Level of detail: an instance smaller on screen than this many pixels ends its
    /// recursion at its terminal branch (0: every instance to full depth) [default: 0]
    #[arg(long, value_name = "PX", value_parser = parse_lod, allow_hyphen_values = true)]
    pub lod: Option<f64>,
    /// The most states the bounds cache keeps [default: 65536]; states past it are bounded
    /// together with their node's others.
    /// A scene of many varied instances may need more: each state costs about 100 bytes
    #[arg(long, value_name = "N", value_parser = parse_bounds_cap)]
    pub bounds_cap: Option<usize>,
    /// The deepest a path through a recursion may go, in nodes (a level of a counter recursion
    /// is a few: its `if`, `calc`, union and transform), up to 8192 [default: 512]. A deeper
    /// path is an error when the model is built; a graph without cycles may go as deep as it
    /// has nodes
    #[arg(long, value_name = "N", value_parser = parse_max_depth)]
    pub max_depth: Option<u32>,
    /// Pack the bounds cache's affine maps (their entries 0, -0 and 1 named in two bits):
    /// the same picture in less memory, a few percent slower. `auto` packs them where they
    /// would take more than 16 KiB [default: auto]
    #[arg(long, value_enum, value_name = "WHEN")]
    pub pack_maps: Option<PackMapsArg>,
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
    /// Render part I of N of the picture (from 0) and write it as a shard file beside -o's
    /// name (palms.png: palms.shard-03-of-16.exr) for `nlcsg merge`. `auto` reads I and N from
    /// a Slurm array task (SLURM_ARRAY_TASK_ID, _COUNT, _MIN) or a Kubernetes Indexed Job
    /// (JOB_COMPLETION_INDEX, with --shards N)
    #[arg(long, value_name = "I/N|auto", value_parser = parse_shard)]
    pub shard: Option<ShardArg>,
    /// How many shards a `--shard auto` render is one of: needed in a Kubernetes Indexed Job
    /// (its completions); in a Slurm array it makes the task id the shard's index (so a task
    /// submitted again alone, `--array=2`, is still shard 2)
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=nlcsg_runtime::render::shard::MAX_SHARDS as i64))]
    pub shards: Option<u32>,
    /// Render a sequence of N frames, written to -o's pattern (frame-%04d.png), with
    /// --sweep, --orbit or --camera-to moving over them
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=MAX_FRAMES as i64))]
    pub frames: Option<u32>,
    /// Render only frame K (from 0) of --frames N
    #[arg(long, value_name = "K")]
    pub frame: Option<u32>,
    /// Sweep a parameter over the frames, from A at the first to B at the last (repeatable),
    /// e.g. --sweep taper_all=0..0.5
    #[arg(long = "sweep", value_name = "NAME=A..B", value_parser = parse_sweep, allow_hyphen_values = true)]
    pub sweeps: Vec<Sweep>,
    /// Turn the camera about the look-at point (about the up axis) by this many degrees over
    /// the frames (360: a loop, the last frame one step short of the first)
    #[arg(long, value_name = "DEGREES", allow_hyphen_values = true, value_parser = parse_degrees)]
    pub orbit: Option<f64>,
    /// Move the camera in a straight line from its place at the first frame to this one at
    /// the last
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub camera_to: Option<DVec3>,
}

fn parse_degrees(s: &str) -> std::result::Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(d) if d.is_finite() && d.abs() <= 36_000.0 => Ok(d),
        _ => Err(format!(
            "`{s}` is not a number of degrees (at most 100 turns)"
        )),
    }
}

/// A parameter swept over the frames: `from` at the first, `to` at the last.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    pub name: String,
    pub from: f64,
    pub to: f64,
}

/// Reads `NAME=A..B`, as `--sweep` takes it.
pub(crate) fn parse_sweep(s: &str) -> std::result::Result<Sweep, String> {
    let bad = || format!("`{s}` is not a sweep: write NAME=A..B, e.g. taper_all=0..0.5");
    let (name, range) = s.split_once('=').ok_or_else(bad)?;
    let (from, to) = range.split_once("..").ok_or_else(bad)?;
    let number = |v: &str| -> std::result::Result<f64, String> {
        let x: f64 = v.trim().parse().map_err(|_| bad())?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(format!("`{s}`: a sweep runs between finite values"))
        }
    };
    let name = name.trim();
    if name.is_empty() {
        return Err(bad());
    }
    Ok(Sweep {
        name: name.to_string(),
        from: number(from)?,
        to: number(to)?,
    })
}

/// The most frames a render may have.
pub const MAX_FRAMES: u32 = 1_000_000;

/// `--shard`: a part of the picture, or the one the scheduler's task is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShardArg {
    Part(Shard),
    Auto,
}

fn parse_shard(s: &str) -> std::result::Result<ShardArg, String> {
    if s.trim() == "auto" {
        return Ok(ShardArg::Auto);
    }
    Shard::parse(s)
        .map(ShardArg::Part)
        .map_err(|e| e.to_string())
}

/// `--pack-maps`' choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PackMapsArg {
    Auto,
    Always,
    Never,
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

pub(crate) fn parse_define(s: &str) -> std::result::Result<(String, f64), String> {
    let (name, v) = s
        .split_once('=')
        .ok_or_else(|| format!("-D expects name=value, got `{s}`"))?;
    let name = name.trim();
    if v.contains("..") {
        return Err(format!(
            "-D {name}={v} is a range: a parameter runs over a range across the frames of a \
             sequence, `--sweep {name}={v} --frames N`"
        ));
    }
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

pub(crate) fn parse_aov(v: &str) -> std::result::Result<Aov, String> {
    Aov::parse(v).map_err(|_| format!("unknown channel `{v}`; choose mask, depth or normal"))
}

/// The finest `--epsilon` (in any unit): f64's relative precision times a margin.
pub const MIN_EPSILON: f64 = 1e-13;

pub(crate) fn parse_epsilon(v: &str) -> std::result::Result<Epsilon, String> {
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

/// `--epsilon`'s text for a tolerance, as [`parse_epsilon`] reads it.
pub(crate) fn epsilon_text(e: Epsilon) -> String {
    match e {
        Epsilon::Local(x) => format!("{x:e}"),
        Epsilon::World(x) => format!("{x:e}w"),
        Epsilon::Pixels(x) => format!("{x}px"),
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
            cancel: d.cancel,
            tiles: d.tiles,
            shard: match self.shard {
                Some(ShardArg::Part(s)) => s,
                _ => Shard::WHOLE,
            },
            // The flags' own, whatever the model was built with (a kept model renders at any).
            refine: Some(self.options().refine),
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
        let mut refine = Refine {
            rigid_parts: !self.curved_rigid_parts,
            exact_tapers: !self.curved_tapers,
            ..Refine::default()
        };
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
            max_depth: self.max_depth.unwrap_or(defaults.max_depth),
            pack_maps: match self.pack_maps {
                None => defaults.pack_maps,
                Some(PackMapsArg::Auto) => PackMaps::Auto,
                Some(PackMapsArg::Always) => PackMaps::Always,
                Some(PackMapsArg::Never) => PackMaps::Never,
            },
            chains: !self.chains_as_written,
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

pub(crate) fn parse_max_depth(s: &str) -> std::result::Result<u32, String> {
    use nlcsg_runtime::graph::depth::DEPTH_LIMIT;
    let n: u32 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number of nodes"))?;
    if n == 0 || n > DEPTH_LIMIT {
        return Err(format!(
            "{n} nodes: the depth limit is from 1 to {DEPTH_LIMIT} (the most a path may have)"
        ));
    }
    Ok(n)
}

/// The most bounds-cache states `--bounds-cap` allows: 2^26 states are several GB.
const MAX_BOUNDS_CAP: usize = 1 << 26;

pub(crate) fn parse_bounds_cap(s: &str) -> std::result::Result<usize, String> {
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
