//! The command line: `nlcsg render <model> …` and `nlcsg list`. Every error is one line.

use nlcsg_models::{builtins, find};
use nlcsg_runtime::error::{Error, Result};
use nlcsg_runtime::glam::DVec3;
use nlcsg_runtime::interpreter::Interpreter;
use nlcsg_runtime::model::Model;
use nlcsg_runtime::prepared::Options;
use nlcsg_runtime::refine::{Refine, Strategy, Unit};
use nlcsg_runtime::render::{self, Aov, RenderSettings};
use std::io::IsTerminal;
use std::path::PathBuf;

pub const USAGE: &str = "\
nlcsg — ray tracing of nonlinear CSG-pL-systems

usage:
  nlcsg render <model> [options]   render a built-in model
  nlcsg list                       the built-in models, their parameters and defaults
  nlcsg help                       this text

render options:
  -o, --output FILE      output image, .png or .exr (default: <model>.png)
  --width N              image width in pixels (default 640)
  --height N             image height in pixels (default 480)
  --spp N                samples per pixel, jittered (default 4)
  --seed N               seed of the sample jitter (default 0)
  --threads N            worker threads (default: all cores)
  -D name=value          set a model parameter (repeatable), e.g. -D depth=8
  --camera x,y,z         camera position
  --look-at x,y,z        point the camera looks at
  --fov degrees          horizontal field of view
  --bounces N            mirror reflection depth (default 3)
  --aov mask|depth|normal  write that channel instead of the shaded picture
  --epsilon E            curved-ray tolerance below nonlinear T-nodes: E in the T-node's
                         frame (default 1e-5), `Ew` in world units, `Epx` in pixels
  --refine lazy|up-front refine curved rays only where a segment's tube nears a leaf
                         (default), or whole and first (the paper's)
  --interpret            render through the interpreter (the graph as data) instead of the
                         compiled renderer; the picture is the same, bit for bit
  --stats                print rays, box tests per ray, cache size, model bytes, curved rays
                         and their points, time, memory
  --no-progress          no progress bar (it is hidden anyway when stderr is not a terminal)
";

fn err(m: impl Into<String>) -> Error {
    Error::Render(m.into())
}

fn parse_num<T: std::str::FromStr>(flag: &str, v: &str) -> Result<T> {
    v.parse()
        .map_err(|_| err(format!("{flag}: `{v}` is not a valid number")))
}

fn parse_vec3(flag: &str, v: &str) -> Result<DVec3> {
    let parts: Vec<&str> = v.split(',').collect();
    if parts.len() != 3 {
        return Err(err(format!("{flag}: expected x,y,z, got `{v}`")));
    }
    let mut c = [0.0; 3];
    for (slot, p) in c.iter_mut().zip(&parts) {
        let x: f64 = parse_num(flag, p.trim())?;
        if !x.is_finite() {
            return Err(err(format!("{flag}: `{p}` is not a finite number")));
        }
        *slot = x;
    }
    Ok(DVec3::from_array(c))
}

/// Everything `render` was asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderArgs {
    pub model: String,
    pub output: PathBuf,
    pub settings: RenderSettings,
    pub defines: Vec<(String, f64)>,
    pub camera: Option<DVec3>,
    pub look_at: Option<DVec3>,
    pub fov: Option<f64>,
    pub stats: bool,
    pub interpret: bool,
    pub refine: Refine,
    /// `--epsilon` in pixels: the fraction, resolved against the camera when rendering.
    pub epsilon_pixels: Option<f64>,
}

pub fn parse_render(args: &[String]) -> Result<RenderArgs> {
    let mut model = None;
    let mut out = RenderArgs {
        model: String::new(),
        output: PathBuf::new(),
        settings: RenderSettings {
            progress: std::io::stderr().is_terminal(),
            ..RenderSettings::default()
        },
        defines: vec![],
        camera: None,
        look_at: None,
        fov: None,
        stats: false,
        interpret: false,
        refine: Refine::default(),
        epsilon_pixels: None,
    };
    let mut output = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |flag: &str| {
            it.next()
                .cloned()
                .ok_or_else(|| err(format!("{flag} needs a value")))
        };
        match a.as_str() {
            "-o" | "--output" => output = Some(PathBuf::from(value(a)?)),
            "--width" => out.settings.width = parse_num(a, &value(a)?)?,
            "--height" => out.settings.height = parse_num(a, &value(a)?)?,
            "--spp" => out.settings.spp = parse_num(a, &value(a)?)?,
            "--seed" => out.settings.seed = parse_num(a, &value(a)?)?,
            "--threads" => out.settings.threads = Some(parse_num(a, &value(a)?)?),
            "--bounces" => out.settings.max_bounces = parse_num(a, &value(a)?)?,
            "--camera" => out.camera = Some(parse_vec3(a, &value(a)?)?),
            "--look-at" => out.look_at = Some(parse_vec3(a, &value(a)?)?),
            "--fov" => out.fov = Some(parse_num(a, &value(a)?)?),
            "--aov" => {
                let v = value(a)?;
                out.settings.aov = match v.as_str() {
                    "shaded" | "mask" | "depth" | "normal" => Aov::parse(&v)?,
                    _ => {
                        return Err(err(format!(
                            "--aov: unknown channel `{v}`; choose mask, depth or normal"
                        )))
                    }
                }
            }
            "--epsilon" => {
                let v = value(a)?;
                let (num, unit) = if let Some(n) = v.strip_suffix("px") {
                    (n, Some(true))
                } else if let Some(n) = v.strip_suffix('w') {
                    (n, Some(false))
                } else {
                    (v.as_str(), None)
                };
                let e: f64 = parse_num(a, num)?;
                if !(e.is_finite() && e > 0.0) {
                    return Err(err(format!("--epsilon: `{v}` must be a positive number")));
                }
                out.refine.epsilon = e;
                out.epsilon_pixels = None;
                match unit {
                    Some(true) => out.epsilon_pixels = Some(e),
                    Some(false) => out.refine.unit = Unit::World,
                    None => out.refine.unit = Unit::Local,
                }
            }
            "--refine" => {
                out.refine.strategy = match value(a)?.as_str() {
                    "up-front" => Strategy::UpFront,
                    "lazy" => Strategy::Lazy,
                    v => {
                        return Err(err(format!(
                            "--refine: unknown strategy `{v}`; choose up-front or lazy"
                        )))
                    }
                }
            }
            "--stats" => out.stats = true,
            "--interpret" => out.interpret = true,
            "--no-progress" => out.settings.progress = false,
            "-D" | "--define" => {
                let v = value(a)?;
                out.defines.push(parse_define(&v)?);
            }
            s if s.starts_with("-D") && s.len() > 2 => out.defines.push(parse_define(&s[2..])?),
            s if s.starts_with('-') => {
                return Err(err(format!("unknown option `{s}`; see `nlcsg help`")))
            }
            s => {
                if model.is_some() {
                    return Err(err(format!(
                        "unexpected argument `{s}`: one model at a time"
                    )));
                }
                model = Some(s.to_string());
            }
        }
    }
    out.model = model.ok_or_else(|| {
        let names: Vec<_> = builtins().iter().map(|m| m.name).collect();
        err(format!(
            "render needs a model name; the built-in models are: {}",
            names.join(", ")
        ))
    })?;
    out.output = output.unwrap_or_else(|| PathBuf::from(format!("{}.png", out.model)));
    Ok(out)
}

fn parse_define(s: &str) -> Result<(String, f64)> {
    let (name, v) = s
        .split_once('=')
        .ok_or_else(|| err(format!("-D expects name=value, got `{s}`")))?;
    let value: f64 = v
        .trim()
        .parse()
        .map_err(|_| err(format!("-D {name}: `{v}` is not a number")))?;
    if !value.is_finite() {
        return Err(Error::InvalidParameter {
            name: name.trim().to_string(),
            message: format!("{value} is not a finite number"),
        });
    }
    Ok((name.trim().to_string(), value))
}

pub fn run(args: &[String]) -> Result<()> {
    match args.first().map(String::as_str) {
        Some("render") => render_command(&parse_render(&args[1..])?),
        Some("list") => {
            print!("{}", list_text());
            Ok(())
        }
        Some("help" | "--help" | "-h") | None => {
            print!("{USAGE}");
            Ok(())
        }
        Some(other) => Err(err(format!(
            "unknown command `{other}`; the commands are: render, list, help"
        ))),
    }
}

pub fn list_text() -> String {
    let mut s = String::new();
    for m in builtins() {
        let g = (m.graph)();
        let params: Vec<String> = g
            .params
            .iter()
            .map(|p| format!("{} = {}", p.name, p.default))
            .collect();
        s += &format!(
            "{:<12} {}\n{:<12} parameters: {}\n",
            m.name,
            m.description,
            "",
            params.join(", ")
        );
    }
    s
}

fn render_command(a: &RenderArgs) -> Result<()> {
    let built_in = find(&a.model)?;
    let graph = (built_in.graph)();
    let mut scene = (built_in.scene)();
    if let Some(c) = a.camera {
        scene.camera.position = c;
    }
    if let Some(l) = a.look_at {
        scene.camera.look_at = l;
    }
    if let Some(f) = a.fov {
        scene.camera.fov_degrees = f;
    }
    let mut refine = a.refine;
    if let Some(fraction) = a.epsilon_pixels {
        let radians = scene.camera.fov_degrees.to_radians() / a.settings.width.max(1) as f64;
        refine.epsilon = fraction;
        refine.unit = Unit::Pixel { radians };
    }
    let options = Options {
        refine,
        ..Options::default()
    };
    let model: Box<dyn Model + Send + Sync> = if a.interpret {
        let values = graph.values_with(&a.defines)?;
        Box::new(Interpreter::with_options(&graph, &values, options)?)
    } else {
        (built_in.compiled)(&a.defines, options)?
    };
    let model = &*model;
    let mut out = render::render(model, &scene, &a.settings)?;
    if a.settings.aov == Aov::Depth && a.output.extension().is_some_and(|e| e == "png") {
        render::depth_for_display(&mut out.film);
    }
    out.film.write(&a.output)?;
    if a.stats {
        eprint!("{}", stats_text(model, a.interpret, &out.stats));
    }
    Ok(())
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
    let r = &s.refine;
    if r.polylines > 0 {
        o += &format!(
            "curved rays        {} polylines, {:.1} points kept and {:.1} evaluated each, {} capped\n",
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
