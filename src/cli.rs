//! The command line (clap): `nlcsg render <model or file> …`, `nlcsg chart`, `nlcsg list`,
//! `nlcsg check`, and [`main`], which gives a user's own compiled model every flag of
//! `nlcsg render`. The flags live in `flags.rs`, what is rendered in `target.rs`.

pub use crate::flags::{Epsilon, RefineArg, RenderFlags, MIN_EPSILON};
use crate::model_file;
pub use crate::target::hints;
use crate::target::{render_with, target, Rendered, Target};
use crate::usage::{CliError as Error, CliResult as Result};
use clap::{Parser, Subcommand};
use nlcsg_models::builtins;
use nlcsg_runtime::error::Error as RtError;
use nlcsg_runtime::model::Model;
use nlcsg_runtime::render;
use nlcsg_runtime::system::System;
use std::io::IsTerminal;
use std::path::PathBuf;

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
    /// Serve a page on 127.0.0.1 that shows the model and re-renders it as its parameters
    /// move (a first version: sliders and level of detail)
    Serve {
        /// A built-in model's name (see `nlcsg list`) or the path of a model file
        model: String,
        /// Which system of a model file holding several [default: the last]
        #[arg(long, value_name = "NAME")]
        system: Option<String>,
        /// The port to listen on
        #[arg(long, value_name = "N", default_value_t = 7878)]
        port: u16,
        /// Listen on this address instead of 127.0.0.1 (anyone who reaches it can render)
        #[arg(long, value_name = "IP")]
        bind: Option<std::net::IpAddr>,
        /// The flags every render starts from
        #[command(flatten)]
        flags: RenderFlags,
    },
    /// Merge the shard files of one render (`render --shard I/N`) into its picture: byte for
    /// byte the picture `render` writes on one machine. Every shard is checked first (of one
    /// render, each once, none missing); on any mistake nothing is written
    Merge {
        /// The picture to write: .png or .exr
        #[arg(short = 'o', long, value_name = "FILE")]
        output: PathBuf,
        /// The shard files, or folders of them (their *.shard-*-of-*.exr files)
        #[arg(required = true, value_name = "SHARDS")]
        shards: Vec<PathBuf>,
    },
    /// List the built-in models, their parameters and defaults
    List,
    /// Check a model file and report every mistake in it, with its line and column: what
    /// reading it finds, and what building its model finds (as `render` builds it) at its
    /// defaults and at the `-D` values given
    Check {
        /// The model file
        file: PathBuf,
        /// Which system of the file [default: the last]
        #[arg(long, value_name = "NAME")]
        system: Option<String>,
        /// Also build it with this parameter set (repeatable), e.g. -D depth=8
        #[arg(short = 'D', long = "define", value_name = "NAME=VALUE", value_parser = crate::flags::parse_define)]
        defines: Vec<(String, f64)>,
        /// The bounds cache's cap, as `render --bounds-cap` [default: 65536]
        #[arg(long, value_name = "N", value_parser = crate::flags::parse_bounds_cap)]
        bounds_cap: Option<usize>,
        /// The recursion depth limit, as `render --max-depth` [default: 512]
        #[arg(long, value_name = "N", value_parser = crate::flags::parse_max_depth)]
        max_depth: Option<u32>,
    },
}

/// Renders `target` as `flags` say and writes the picture, or with `--shard` its shard file,
/// or with `--frames` each frame (and `--stats`). `command` is the command line, for a
/// shard's header.
fn render_target(target: &Target, flags: &RenderFlags, command: &[String]) -> Result<()> {
    crate::frames::check(flags)?;
    let output = flags
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.png", target.name)));
    nlcsg_runtime::render::film::picture_format(&output)?;
    let task = crate::shards::resolve(flags, &|name| std::env::var(name).ok())?;
    // Every frame's name before the first is rendered.
    crate::frames::path_of(&output, flags, 0)?;
    for job in crate::frames::jobs(flags, task)? {
        let frame = RenderFlags {
            frame: flags.frames.map(|_| job.frame),
            shard: job.shard.map(crate::flags::ShardArg::Part),
            ..crate::frames::flags_at(flags, job.frame)
        };
        let picture = crate::frames::path_of(&output, flags, job.frame)?;
        render_picture(target, &frame, &picture, job.shard, command)?;
    }
    Ok(())
}

/// Renders one picture (a frame, or a shard of one) at `flags` and writes it at `output`, or
/// its shard beside it.
fn render_picture(
    target: &Target,
    flags: &RenderFlags,
    output: &std::path::Path,
    shard: Option<nlcsg_runtime::render::shard::Shard>,
    command: &[String],
) -> Result<()> {
    // Before rendering: a long render is not to be lost to a path it cannot write.
    let written = match shard {
        Some(s) => nlcsg_runtime::render::merge::shard_file_name(output, s),
        None => output.to_path_buf(),
    };
    nlcsg_runtime::render::film::check_writable(&written)?;
    let mut rendered = render_with(target, flags)?;
    match shard {
        Some(s) => {
            crate::shards::write(output, s, target, flags, &rendered, command)?;
        }
        None => {
            crate::target::film_for(
                &mut rendered.out.film,
                flags,
                output.extension().is_some_and(|e| e == "png"),
            );
            rendered.out.film.write(output)?;
        }
    }
    let Rendered {
        out,
        model,
        interpreted,
        ..
    } = rendered;
    if flags.stats {
        eprint!("{}", stats_text(&*model, interpreted, &out.stats));
    }
    if let Some(w) = past_cap_warning(&out.stats.memory) {
        eprintln!("{w}");
    }
    for h in hints(&*model, &out.stats, flags.stats) {
        eprintln!("{h}");
    }
    Ok(())
}

/// A warning for a model with states past the bounds cache's cap: said once, after the
/// render, with the cap that caches them all (a render past the cap is correct, and slower:
/// its rays look those states up, and test one box for many).
pub fn past_cap_warning(memory: &nlcsg_runtime::model::ModelMemory) -> Option<String> {
    if memory.past_cap_states == 0 {
        return None;
    }
    let all = memory.cache_entries + memory.past_cap_states;
    let per_state = memory.cache_bytes as f64 / memory.cache_entries.max(1) as f64;
    Some(format!(
        "warning: {} states of the model were past the bounds cache's cap ({} cached): they were \
         bounded together and looked up while rendering, which is slower. `--bounds-cap {all}` \
         caches every one (about {:.0} MB)",
        memory.past_cap_states,
        memory.cache_entries,
        (all as f64 * per_state / 1e6).max(1.0)
    ))
}

/// Refuses `--shard`, `--shards` and the frame flags where a command renders one whole
/// picture at a time.
fn only_render_shards(flags: &RenderFlags, command: &str) -> Result<()> {
    let frames = flags.frames.is_some()
        || flags.frame.is_some()
        || !flags.sweeps.is_empty()
        || flags.orbit.is_some()
        || flags.camera_to.is_some();
    if flags.shard.is_some() || flags.shards.is_some() || frames {
        return Err(Error::Usage(format!(
            "`nlcsg {command}` renders whole pictures: --shard, --shards and the frame flags \
             (--frames, --frame, --sweep, --orbit, --camera-to) are for `nlcsg render`"
        )));
    }
    Ok(())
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
    let args: Vec<std::ffi::OsString> = args.into_iter().map(Into::into).collect();
    let command: Vec<String> = std::iter::once("nlcsg".to_string())
        .chain(args.iter().map(|a| a.to_string_lossy().into_owned()))
        .collect();
    let cli = parse::<Cli, _, _>(std::iter::once("nlcsg".into()).chain(args))?;
    match cli.command {
        Command::Render {
            model,
            system,
            flags,
        } => render_target(&target(&model, system.as_deref())?, &flags, &command),
        Command::Chart {
            model,
            system,
            repeats,
            flags,
        } => {
            only_render_shards(&flags, "chart")?;
            let request = crate::chart::ChartRequest {
                model: &model,
                system: system.as_deref(),
                flags: &flags,
                repeats,
                progress: !flags.no_progress && std::io::stderr().is_terminal(),
            };
            crate::chart::run(&request, flags.output.clone())
        }
        Command::Serve {
            model,
            system,
            port,
            bind,
            flags,
        } => only_render_shards(&flags, "serve").and_then(|()| {
            crate::serve::run(
                &model,
                system.as_deref(),
                &flags,
                bind.unwrap_or(std::net::IpAddr::V4(std::net::Ipv4Addr::LOCALHOST)),
                port,
            )
        }),
        Command::Merge { output, shards } => {
            let files = nlcsg_runtime::render::merge::shard_files(&shards)?;
            let merged = nlcsg_runtime::render::merge::merge(&files, &output)?;
            eprintln!(
                "{}: {}×{} from {} shards",
                output.display(),
                merged.width,
                merged.height,
                merged.shards
            );
            Ok(())
        }
        Command::List => {
            print!("{}", list_text());
            Ok(())
        }
        Command::Check {
            file,
            system,
            defines,
            bounds_cap,
            max_depth,
        } => {
            let f = model_file::load(&file, system.as_deref())?;
            let mut sets = vec![f.graph.defaults()];
            if !defines.is_empty() {
                sets.push(f.graph.values_with(&defines)?);
            }
            let flags = RenderFlags {
                bounds_cap,
                max_depth,
                ..RenderFlags::default()
            };
            let mistakes = model_file::build_mistakes(&f, &sets, flags.options());
            if !mistakes.is_empty() {
                let path = file.display().to_string();
                return Err(RtError::ModelFile {
                    report: model_file::report_in(
                        &f.sources,
                        &mistakes,
                        codespan_reporting::diagnostic::Severity::Error,
                    ),
                    path,
                    count: mistakes.len(),
                }
                .into());
            }
            let (params, nodes) = (f.graph.param_names().len(), f.graph.nodes.len());
            let plural = |n: usize| if n == 1 { "" } else { "s" };
            println!(
                "{}: system `{}` is fine ({params} parameter{}, {nodes} node{}){}",
                file.display(),
                f.system,
                plural(params),
                plural(nodes),
                if sets.len() > 1 {
                    ", built at its defaults and at the -D values given"
                } else {
                    ", built at its defaults"
                }
            );
            if !f.sunk.is_empty() {
                let names: Vec<String> = f.sunk.iter().map(|n| format!("`{n}`")).collect();
                println!(
                    "note: the nonlinear transform{} {} {} sunk into the nonlinear transforms \
                     below, one curved ray where they would nest (docs/fast-models.md)",
                    plural(names.len()),
                    names.join(", "),
                    if names.len() == 1 { "is" } else { "are" }
                );
            }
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
            file: None,
        };
        let command: Vec<String> = std::env::args().collect();
        render_target(&target, &cli.flags, &command)
    });
    exit_on_error(result);
}

/// Prints an error (a model file's report as it is, anything else as one line) and exits 2.
pub fn exit_on_error(result: Result<()>) {
    if let Err(e) = result {
        match &e {
            Error::Library(RtError::ModelFile { .. }) => eprintln!("{e}"),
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
            .map(|p| match p.range {
                Some([lo, hi]) => format!("{} = {} in {lo}..{hi}", p.name, p.default),
                None => format!("{} = {}", p.name, p.default),
            })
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
    if mem.past_cap_states > 0 {
        o += &format!(
            "past the cap       {} states, bounded by node and group (raise --bounds-cap to \
             cache them)\n",
            mem.past_cap_states
        );
    }
    o += &format!(
        "model state        {} bytes (graph {} + cache {})\n",
        mem.total_bytes(),
        mem.graph_bytes,
        mem.cache_bytes
    );
    if mem.state_maps_packed {
        o += &format!(
            "state maps         {} in the cache, packed (--pack-maps never keeps them whole)\n",
            mem.state_maps
        );
    }
    if mem.chains > 0 {
        o += &format!(
            "union chains       {} recursions through a union, or wide unions, traced as \
             hierarchies ({} parts), entered {:.2} times a ray (--chains-as-written traces them \
             as written)\n",
            mem.chains,
            mem.chain_parts,
            t.chain_entries as f64 / rays
        );
    }
    o += &format!("recursion cutoffs  {}\n", t.recursion_cutoffs);
    o += &format!("invalid instances  {}\n", t.invalid_instances);
    if t.lod_cuts > 0 {
        o += &format!(
            "level of detail    {} instances small on screen drawn coarse (a recursion ended \
             at its terminal branch, a `detail` node's `else`)\n",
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
    if r.rigid_pieces > 0 {
        o += &format!(
            "rigid parts        {} ray pieces traced straight beyond a bend's region, where it is a rigid motion\n",
            r.rigid_pieces
        );
    }
    if r.tapered > 0 {
        o += &format!(
            "exact tapers       {} rays through a linear taper in closed form, refined only at primitives\n",
            r.tapered
        );
    }
    if r.nested_tapers > 0 {
        o += &format!(
            "nested tapers      {} linear tapers inside those followed in closed form too\n",
            r.nested_tapers
        );
    }
    if r.frustum_misses > 0 {
        o += &format!(
            "frustum misses     {} curved rays through a linear taper that miss its child in closed form: not refined\n",
            r.frustum_misses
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
