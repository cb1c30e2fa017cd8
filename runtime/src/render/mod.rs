//! The renderer: camera rays per pixel with deterministic jittered supersampling, shaded, in
//! tiles rendered in parallel with rayon, with a progress bar on stderr (hidden when stderr is
//! not a terminal). The image is the same for any thread count.

pub mod camera;
pub mod film;
pub mod merge;
pub mod picture_file;
pub mod sampler;
pub mod scene;
pub mod shading;
pub mod shard;
pub mod shard_file;

use crate::error::{Error, Result};
use crate::graph::lod::{self, Footprint};
use crate::render::film::{Encoding, Film};
use crate::render::sampler::pixel_offset;
use crate::render::scene::Scene;
use crate::render::shading::radiance;
use crate::render::shard::{Layout, Shard};
use crate::trace::model::{Model, ModelMemory, TraversalStats};
use crate::trace::refine::RefineStats;
use glam::Vec3;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// Which channel the film records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aov {
    /// The shaded picture.
    Shaded,
    /// Coverage: the fraction of samples that hit the model.
    Mask,
    /// Distance along the camera ray to the model's first hit (0 where nothing is hit; in PNG
    /// output scaled so the farthest hit is black and the nearest white).
    Depth,
    /// The unit normal at the first hit, as `(n + 1) / 2`.
    Normal,
}

impl Aov {
    /// Every channel, by the name [`Aov::parse`] reads.
    pub const ALL: [(Aov, &'static str); 4] = [
        (Aov::Shaded, "shaded"),
        (Aov::Mask, "mask"),
        (Aov::Depth, "depth"),
        (Aov::Normal, "normal"),
    ];

    /// The channel's name, as [`Aov::parse`] reads it.
    pub fn name(self) -> &'static str {
        Aov::ALL
            .iter()
            .find(|(a, _)| *a == self)
            .map_or("shaded", |(_, n)| n)
    }

    pub fn parse(s: &str) -> Result<Aov> {
        Aov::ALL
            .iter()
            .find(|(_, n)| *n == s)
            .map(|(a, _)| *a)
            .ok_or_else(|| {
                Error::setting(
                    "aov",
                    format!("unknown AOV `{s}`; choose one of: shaded, mask, depth, normal"),
                )
            })
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    /// Samples per pixel.
    pub spp: u32,
    pub seed: u64,
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
    pub aov: Aov,
    /// Mirror bounces.
    pub max_bounces: u32,
    pub progress: bool,
    /// Count node visits and box and primitive tests (`--stats`). Off, a model whose build
    /// proved its recursion ends runs without counters or depth guard.
    pub count: bool,
    /// Level of detail (`--lod`): instances smaller than this many pixels end their
    /// recursion (see [`crate::graph::lod`]); 0 traces every instance to full depth.
    pub lod: f64,
    /// Stops the render between tiles once set (then it returns `Error::Cancelled`).
    pub cancel: Cancel,
    /// Tiles done and in all, for a viewer's progress bar.
    pub tiles: Progress,
    /// The part of the picture to render ([`Shard::WHOLE`]: all of it). A shard's film is its
    /// atlas (see [`shard`]), the whole picture's the picture.
    pub shard: Shard,
    /// How curved rays are refined in this render, where it is not as the model was built
    /// (its [`Options`](crate::graph::options::Options)): ε and the strategy are read while
    /// tracing only, so a model built once renders at any of them. `None`: the model's.
    pub refine: Option<crate::graph::options::Refine>,
}

/// A flag another thread sets to stop a render: checked before each tile, so a render stops
/// within one tile's time per worker. Clones share the flag; two are equal when they do.
#[derive(Clone, Debug, Default)]
pub struct Cancel(std::sync::Arc<std::sync::atomic::AtomicBool>);

impl Cancel {
    /// Asks the render to stop.
    pub fn cancel(&self) {
        self.0.store(true, std::sync::atomic::Ordering::Relaxed);
    }

    pub fn is_cancelled(&self) -> bool {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }
}

/// How far a render is, in tiles, read by another thread while it runs. Clones share it.
#[derive(Clone, Debug, Default)]
pub struct Progress(std::sync::Arc<[std::sync::atomic::AtomicU64; 2]>);

impl Progress {
    /// Tiles done and tiles in all (0 and 0 before the render starts).
    pub fn tiles(&self) -> (u64, u64) {
        use std::sync::atomic::Ordering::Relaxed;
        (self.0[0].load(Relaxed), self.0[1].load(Relaxed))
    }

    fn start(&self, total: usize) {
        use std::sync::atomic::Ordering::Relaxed;
        self.0[0].store(0, Relaxed);
        self.0[1].store(total as u64, Relaxed);
    }

    fn tile_done(&self) {
        self.0[0].fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
}

impl PartialEq for Progress {
    fn eq(&self, other: &Progress) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

impl PartialEq for Cancel {
    fn eq(&self, other: &Cancel) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            width: 640,
            height: 480,
            spp: 4,
            seed: 0,
            threads: None,
            aov: Aov::Shaded,
            max_bounces: 3,
            progress: true,
            count: true,
            lod: 0.0,
            cancel: Cancel::default(),
            tiles: Progress::default(),
            shard: Shard::WHOLE,
            refine: None,
        }
    }
}

/// Figures of one render, for `--stats`.
#[derive(Clone, Debug, Default)]
pub struct RenderStats {
    pub traversal: TraversalStats,
    /// Refinement of curved rays below nonlinear T-nodes.
    pub refine: RefineStats,
    pub camera_rays: u64,
    pub elapsed: Duration,
    pub memory: ModelMemory,
}

#[derive(Debug)]
pub struct RenderOutput {
    /// The picture, or for a shard its atlas.
    pub film: Film,
    pub stats: RenderStats,
}

pub use shard::TILE;

/// The pixels of a tile.
const TILE_PIXELS: usize = (TILE * TILE) as usize;

/// The most pixels a render may have: 2^27 (a 16384 × 8192 picture), about 4 GB of film.
pub const MAX_PIXELS: u64 = 1 << 27;

/// The most worker threads a render may start.
pub const MAX_THREADS: usize = 1024;

/// The most mirror bounces a render follows: shading recurses once a bounce, on the stack of
/// a thread sized for the deepest traversal and this many bounces besides.
pub const MAX_BOUNCES: u32 = 256;

/// Renders `model` in `scene`.
pub fn render<M: Model + ?Sized>(
    model: &M,
    scene: &Scene,
    settings: &RenderSettings,
) -> Result<RenderOutput> {
    let (w, h) = (settings.width, settings.height);
    if w == 0 || h == 0 || w > 1 << 15 || h > 1 << 15 {
        return Err(Error::setting(
            "size",
            format!("image size {w}×{h} is out of range (1 to 32768 pixels a side)"),
        ));
    }
    if settings.max_bounces > MAX_BOUNCES {
        return Err(Error::setting(
            "bounces",
            format!(
                "{} mirror bounces is more than the {MAX_BOUNCES} a render may follow (each is a \
             level of recursion of the shading; POV-Ray's max_trace_level stops at 256 too)",
                settings.max_bounces
            ),
        ));
    }
    if settings.spp == 0 || settings.spp > 1 << 16 {
        return Err(Error::setting(
            "spp",
            format!(
                "samples per pixel must be between 1 and 65536, got {}",
                settings.spp
            ),
        ));
    }
    // How curved rays are refined: the render's, else the model's own.
    if let Some(r) = settings
        .refine
        .or_else(|| model.prepared().map(|p| *p.refine()))
    {
        r.check()?;
    }
    let layout = Layout::new(
        w,
        h,
        Shard::new(settings.shard.index, settings.shard.count)?,
    );
    let pixels = layout.atlas_pixels();
    if pixels > MAX_PIXELS {
        let part = if layout.shard == Shard::WHOLE {
            String::new()
        } else {
            format!(" (its shard {} {pixels})", layout.shard)
        };
        return Err(Error::setting(
            "size",
            format!(
            "image size {w}×{h} is {} pixels{part}, more than the {MAX_PIXELS} a render may have \
             (the film and the tiles' pixels take about 27 bytes a pixel): cut it into more shards",
            w as u64 * h as u64
        ),
        ));
    }
    shard::check_none_empty(w, h, layout.shard.count)?;
    match settings.threads {
        Some(0) => return Err(Error::setting("threads", "threads must be at least 1")),
        Some(n) if n > MAX_THREADS => {
            return Err(Error::setting(
                "threads",
                format!("{n} threads is more than the {MAX_THREADS} a render may start"),
            ))
        }
        _ => {}
    }
    let camera = scene.camera.rays(w, h)?;
    let footprint = Footprint::camera(lod::check_pixels(settings.lod)?, camera.pixel_angle());
    let tiles: Vec<shard::Tile> = layout.tiles().collect();
    let bar = if settings.progress {
        ProgressBar::new(tiles.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} {elapsed_precise} [{bar:40}] {percent}% tiles, ETA {eta}",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    let mut pool = rayon::ThreadPoolBuilder::new().stack_size(
        crate::graph::depth::traversal_stack(crate::graph::depth::DEPTH_LIMIT),
    );
    if let Some(n) = settings.threads {
        // No more threads than tiles: the rest would only be started and stopped.
        pool = pool.num_threads(n.min(tiles.len()));
    }
    let pool = pool
        .build()
        .map_err(|e| Error::Internal(format!("cannot start the thread pool: {e}")))?;
    let start = Instant::now();
    settings.tiles.start(tiles.len());
    let spp = settings.spp;
    let inv = 1.0 / spp as f32;
    // Every tile's pixels, tile after tile (an edge tile leaves the end of its part unused):
    // one zeroed allocation, filled by the workers, rather than one for each tile.
    let mut tile_pixels = vec![[0.0f32; 3]; tiles.len() * TILE_PIXELS];
    let done: Vec<(TraversalStats, RefineStats)> = pool.install(|| {
        tile_pixels
            .par_chunks_mut(TILE_PIXELS)
            .zip(tiles.par_iter())
            // Every tile a job of its own, which an idle thread can take. Rayon otherwise stops
            // splitting once each thread has a share, and a thread whose share is where the
            // model is (a plant's crown) works on alone: 1.36 of 2 cores busy on the palm.
            .with_max_len(1)
            .map(|(out, tile)| {
                if settings.cancel.is_cancelled() {
                    return (TraversalStats::default(), RefineStats::default());
                }
                let mut cx = model.scratch();
                cx.count = settings.count;
                cx.footprint = footprint;
                cx.refine_settings = settings.refine;
                let mut out = out.iter_mut();
                for y in tile.y..tile.y + tile.height {
                    let row = layout.row(y);
                    for ax in tile.x..tile.x + tile.width {
                        let Some(x) = row.picture_x(ax) else {
                            // Past the shard's pixels of a shorter row: left black.
                            *out.next().expect("a tile has room for its pixels") = [0.0; 3];
                            continue;
                        };
                        let mut sum = Vec3::ZERO;
                        // Hits among the samples, for averaging depth and normals.
                        let mut hits = 0.0f32;
                        for s in 0..spp {
                            let (jx, jy) = pixel_offset(x, y, s, spp, settings.seed);
                            let u = (x as f64 + jx) / w as f64;
                            let v = (y as f64 + jy) / h as f64;
                            let ray = camera.ray(u, v);
                            match settings.aov {
                                Aov::Shaded => {
                                    sum +=
                                        radiance(model, scene, &ray, settings.max_bounces, &mut cx)
                                }
                                aov => {
                                    if let Some(hit) =
                                        model.intersect(&ray, 0.0, f64::INFINITY, &mut cx)
                                    {
                                        hits += 1.0;
                                        sum += match aov {
                                            Aov::Mask => Vec3::ONE,
                                            Aov::Depth => Vec3::splat(hit.t as f32),
                                            _ => hit.normal.normalize().as_vec3(),
                                        };
                                    }
                                }
                            }
                        }
                        let pixel = match settings.aov {
                            Aov::Shaded | Aov::Mask => sum * inv,
                            Aov::Depth if hits > 0.0 => sum / hits,
                            Aov::Normal if hits > 0.0 => {
                                (sum / hits).normalize_or_zero() * 0.5 + 0.5
                            }
                            _ => Vec3::ZERO,
                        };
                        *out.next().expect("a tile has room for its pixels") = pixel.to_array();
                    }
                }
                bar.inc(1);
                settings.tiles.tile_done();
                (cx.stats, cx.refine)
            })
            .collect()
    });
    let elapsed = start.elapsed();
    bar.finish_and_clear();
    if settings.cancel.is_cancelled() {
        return Err(Error::Cancelled);
    }
    let encoding = if settings.aov == Aov::Shaded {
        Encoding::Srgb
    } else {
        Encoding::Linear
    };
    let mut film = Film::new(layout.atlas_width, h, encoding);
    let mut stats = RenderStats {
        camera_rays: pixels_of(&layout) * spp as u64,
        elapsed,
        memory: model.memory(),
        ..RenderStats::default()
    };
    for (tile_stats, refine_stats) in &done {
        stats.traversal.add(tile_stats);
        stats.refine.add(refine_stats);
    }
    let atlas_width = layout.atlas_width as usize;
    for (tile, pixels) in tiles.iter().zip(tile_pixels.chunks(TILE_PIXELS)) {
        let mut pixels = pixels.iter();
        for y in tile.y..tile.y + tile.height {
            let row = y as usize * atlas_width + tile.x as usize;
            for p in &mut film.pixels[row..row + tile.width as usize] {
                *p = Vec3::from_array(*pixels.next().expect("a tile holds its pixels"));
            }
        }
    }
    Ok(RenderOutput { film, stats })
}

/// The picture's pixels in the shard of `layout`.
fn pixels_of(layout: &Layout) -> u64 {
    (0..layout.height)
        .map(|y| layout.row_pixels(y) as u64)
        .sum()
}

/// Depth as a viewable picture: the nearest hit white, the farthest dark grey, misses black.
pub fn depth_for_display(film: &mut Film) {
    let (lo, hi) = picture_file::depth_range(film.pixels.iter().map(|p| p.x));
    for p in &mut film.pixels {
        if p.x > 0.0 {
            *p = Vec3::splat(picture_file::depth_shade(p.x, lo, hi));
        }
    }
}
