//! `nlcsg chart`: speed against accuracy for one model. A reference picture is rendered at full
//! detail with an ε fine enough that ten times finer changes no pixel; then every setting that
//! trades speed for accuracy is rendered — ε in the T-node's frame, in world units and in
//! pixels, the paper's up-front refinement beside our lazy one, and level of detail — and each
//! is compared with the reference. The figures go to a CSV, and a chart of error against time
//! (log scales, one curve per family, the Pareto front and the default marked) to a PNG.

use crate::flags::{Epsilon, RefineArg, RenderFlags};
use crate::target::{render_with, target, Rendered, Target};
use crate::usage::{CliError as Error, CliResult as Result};
use nlcsg_runtime::error::Error as RtError;
use nlcsg_runtime::film::Film;
use nlcsg_runtime::render::Aov;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One setting of the sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setting {
    pub refine: RefineArg,
    pub epsilon: Epsilon,
    /// Level of detail, pixels (0: off).
    pub lod: f64,
    /// Rays through a linear taper traced as any curved ray, not in closed form
    /// (`--curved-tapers`).
    pub curved_tapers: bool,
}

impl Setting {
    /// The defaults of `nlcsg render`.
    pub const DEFAULT: Setting = Setting {
        refine: RefineArg::Lazy,
        epsilon: Epsilon::Local(nlcsg_runtime::refine::DEFAULT_EPSILON),
        lod: 0.0,
        curved_tapers: false,
    };

    /// As the command line writes it.
    pub fn flags_text(&self) -> String {
        let refine = match self.refine {
            RefineArg::Lazy => "lazy",
            RefineArg::UpFront => "up-front",
        };
        let eps = match self.epsilon {
            Epsilon::Local(e) => format!("{e:e}"),
            Epsilon::World(e) => format!("{e:e}w"),
            Epsilon::Pixels(e) => format!("{e}px"),
        };
        let tapers = if self.curved_tapers {
            " --curved-tapers"
        } else {
            ""
        };
        format!(
            "--refine {refine} --epsilon {eps} --lod {}{tapers}",
            self.lod
        )
    }

    fn apply(&self, flags: &RenderFlags) -> RenderFlags {
        RenderFlags {
            refine: Some(self.refine),
            epsilon: Some(self.epsilon),
            lod: Some(self.lod),
            curved_tapers: self.curved_tapers,
            aov: None,
            stats: false,
            output: None,
            no_progress: true,
            ..flags.clone()
        }
    }
}

/// A family of settings: one curve of the chart.
pub struct Family {
    pub name: &'static str,
    pub settings: Vec<Setting>,
}

/// The family that traces linear tapers as any curved ray: charted only for models that have
/// rays through one.
const TAPERS_CURVED: &str = "lazy, ε in the T-node's frame, linear tapers as curved rays";

/// The settings swept: each family around the default.
pub fn families() -> Vec<Family> {
    let local = |e| Setting {
        epsilon: Epsilon::Local(e),
        ..Setting::DEFAULT
    };
    let eps = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7];
    vec![
        Family {
            name: "lazy, ε in the T-node's frame (ours)",
            settings: eps.iter().map(|&e| local(e)).collect(),
        },
        Family {
            name: "up-front, ε in the T-node's frame (the paper's)",
            // Not finer: at 1e-7 it takes 80 times the lazy time (Sierpinski tapered). The
            // paper has no closed form for tapers: every curved ray is refined.
            settings: eps[..5]
                .iter()
                .map(|&e| Setting {
                    refine: RefineArg::UpFront,
                    curved_tapers: true,
                    ..local(e)
                })
                .collect(),
        },
        Family {
            name: TAPERS_CURVED,
            settings: eps
                .iter()
                .map(|&e| Setting {
                    curved_tapers: true,
                    ..local(e)
                })
                .collect(),
        },
        Family {
            name: "lazy, ε in world units",
            settings: eps
                .iter()
                .map(|&e| Setting {
                    epsilon: Epsilon::World(e),
                    ..Setting::DEFAULT
                })
                .collect(),
        },
        Family {
            name: "lazy, ε in pixels",
            settings: [4.0, 1.0, 0.25, 0.0625, 0.015625, 0.00390625]
                .iter()
                .map(|&e| Setting {
                    epsilon: Epsilon::Pixels(e),
                    ..Setting::DEFAULT
                })
                .collect(),
        },
        Family {
            name: "level of detail (pixels), default ε",
            settings: [0.0, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0]
                .iter()
                .map(|&lod| Setting {
                    lod,
                    ..Setting::DEFAULT
                })
                .collect(),
        },
    ]
}

/// How a picture differs from the reference.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Error8 {
    /// Share of pixels where a channel differs by more than 3/255.
    pub differing: f64,
    /// Share of pixels whose coverage (mask) differs.
    pub coverage: f64,
    /// The farthest a pixel of differing coverage lies from the reference's silhouette, in
    /// pixels (Chebyshev distance; 0 when coverage agrees everywhere).
    pub silhouette_px: f64,
    /// Root mean square difference of the 8-bit channels, in units of 1/255.
    pub rmse: f64,
}

/// One measured setting.
#[derive(Clone, Debug)]
pub struct Run {
    pub family: &'static str,
    pub setting: Setting,
    /// Render time, the best of the repeats (seconds).
    pub seconds: f64,
    pub rays: u64,
    /// Points per curved ray (0 without curved rays).
    pub points: f64,
    pub lod_cuts: u64,
    pub error: Error8,
    pub default: bool,
    pub pareto: bool,
}

/// The share of pixels differing by more than 3/255, and the RMSE in 1/255.
fn picture_error(a: &[u8], b: &[u8]) -> (f64, f64) {
    let mut off = 0usize;
    let mut sq = 0.0f64;
    for (x, y) in a.chunks(3).zip(b.chunks(3)) {
        if x.iter().zip(y).any(|(p, q)| p.abs_diff(*q) > 3) {
            off += 1;
        }
        sq += x
            .iter()
            .zip(y)
            .map(|(p, q)| (f64::from(*p) - f64::from(*q)).powi(2))
            .sum::<f64>();
    }
    let n = (a.len() / 3).max(1) as f64;
    (off as f64 / n, (sq / (3.0 * n)).sqrt())
}

/// Coverage differences between two masks: their share, and the farthest differing pixel from
/// the reference's silhouette (pixels whose coverage is partial or differs from a neighbour's).
fn coverage_error(reference: &Film, mask: &Film) -> (f64, f64) {
    let (w, h) = (reference.width as usize, reference.height as usize);
    let cov = |f: &Film, x: usize, y: usize| f.pixels[y * w + x].x;
    let mut dist = vec![u32::MAX; w * h];
    let mut queue = std::collections::VecDeque::new();
    for y in 0..h {
        for x in 0..w {
            let c = cov(reference, x, y);
            let edge = (c > 0.0 && c < 1.0)
                || [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)]
                    .iter()
                    .any(|(dx, dy)| {
                        let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                        nx >= 0
                            && ny >= 0
                            && (nx as usize) < w
                            && (ny as usize) < h
                            && cov(reference, nx as usize, ny as usize) != c
                    });
            if edge {
                dist[y * w + x] = 0;
                queue.push_back((x, y));
            }
        }
    }
    // Chebyshev distance to the silhouette, by a breadth-first walk over the 8 neighbours.
    while let Some((x, y)) = queue.pop_front() {
        let d = dist[y * w + x] + 1;
        for dy in -1i64..=1 {
            for dx in -1i64..=1 {
                let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                if nx < 0 || ny < 0 || nx as usize >= w || ny as usize >= h {
                    continue;
                }
                let i = ny as usize * w + nx as usize;
                if dist[i] > d {
                    dist[i] = d;
                    queue.push_back((nx as usize, ny as usize));
                }
            }
        }
    }
    let mut off = 0usize;
    let mut worst = 0.0f64;
    for (i, (a, b)) in reference.pixels.iter().zip(&mask.pixels).enumerate() {
        if a.x != b.x {
            off += 1;
            let d = if dist[i] == u32::MAX {
                (w.max(h)) as f64
            } else {
                f64::from(dist[i])
            };
            worst = worst.max(d);
        }
    }
    (off as f64 / (w * h).max(1) as f64, worst)
}

/// What a sweep found.
pub struct Sweep {
    pub runs: Vec<Run>,
    /// How the reference was found, and what was left out: lines for the user.
    pub notes: String,
    /// The share of pixels another seed alone changes.
    pub noise: f64,
}

/// What `nlcsg chart` was asked for.
pub struct ChartRequest<'a> {
    pub model: &'a str,
    pub system: Option<&'a str>,
    pub flags: &'a RenderFlags,
    /// Renders per setting; the fastest counts.
    pub repeats: u32,
    pub progress: bool,
}

/// The finest reference ε tried, and the first.
const REFERENCE_EPSILONS: [f64; 4] = [1e-8, 1e-9, 1e-10, 1e-11];

/// A reference and how it was found.
struct Reference {
    rgb: Vec<u8>,
    mask: Film,
    epsilon: f64,
    /// Pixels that changed from this ε to ten times finer (0 when converged).
    changed: usize,
    curved: bool,
    /// Some rays went through a linear taper in closed form.
    tapered: bool,
    /// The same render with the next seed, against this one: the sampling noise, the error a
    /// different jitter alone makes (share of differing pixels, RMSE).
    noise: (f64, f64),
}

fn rgb(r: &Rendered) -> Vec<u8> {
    r.out.film.to_rgb8()
}

fn mask_flags(flags: &RenderFlags) -> RenderFlags {
    RenderFlags {
        aov: Some(Aov::Mask),
        ..flags.clone()
    }
}

/// The reference: full detail, lazy refinement, ε local from 1e-8 down until ten times finer
/// changes no pixel of the 8-bit picture. A model without curved rays needs one render. Linear
/// tapers are traced as any curved ray here, so that the default's closed form is checked
/// against a reference that does not use it.
fn reference(t: &Target, base: &RenderFlags) -> Result<Reference> {
    let at = |e: f64| {
        Setting {
            epsilon: Epsilon::Local(e),
            curved_tapers: true,
            ..Setting::DEFAULT
        }
        .apply(base)
    };
    let first = render_with(t, &at(REFERENCE_EPSILONS[0]))?;
    let curved = first.out.stats.refine.polylines > 0;
    let tapered = curved
        && render_with(t, &Setting::DEFAULT.apply(base))?
            .out
            .stats
            .refine
            .tapered
            > 0;
    let mut best = (usize::MAX, REFERENCE_EPSILONS[0], rgb(&first));
    if curved {
        let mut coarse = rgb(&first);
        for &e in &REFERENCE_EPSILONS {
            let fine = rgb(&render_with(t, &at(e / 10.0))?);
            let changed = coarse
                .chunks(3)
                .zip(fine.chunks(3))
                .filter(|(a, b)| a != b)
                .count();
            if changed < best.0 {
                best = (changed, e, coarse.clone());
            }
            if changed == 0 {
                break;
            }
            coarse = fine;
        }
    } else {
        best.0 = 0;
    }
    let (changed, epsilon, rgb) = best;
    let mask = render_with(t, &mask_flags(&at(epsilon)))?.out.film;
    let reseeded = RenderFlags {
        seed: Some(base.seed.unwrap_or(0).wrapping_add(1)),
        ..at(epsilon)
    };
    let noise = picture_error(&rgb, &self::rgb(&render_with(t, &reseeded)?));
    Ok(Reference {
        rgb,
        mask,
        epsilon,
        changed,
        curved,
        tapered,
        noise,
    })
}

/// Runs the sweep: the reference, then every setting (each measured once, however many
/// families share it), and marks the default and the Pareto front.
pub fn sweep(req: &ChartRequest) -> Result<Sweep> {
    let t = target(req.model, req.system)?;
    let base = req.flags;
    let mut notes = String::new();
    let r = reference(&t, base)?;
    let _ = writeln!(
        notes,
        "reference: full detail, lazy refinement, ε = {:e} in the T-node's frame{}",
        r.epsilon,
        if !r.curved {
            " (no curved rays: ε changes nothing)".to_string()
        } else if r.changed == 0 {
            format!(", where ε = {:e} changes no pixel", r.epsilon / 10.0)
        } else {
            format!(
                "; not converged: {} pixels still change at ε = {:e} (the least of the ε tried)",
                r.changed,
                r.epsilon / 10.0
            )
        }
    );
    let _ = writeln!(
        notes,
        "sampling noise: the reference with the next seed differs on {:.3}% of pixels (RMSE {:.2}/255)",
        r.noise.0 * 100.0,
        r.noise.1
    );
    let families: Vec<Family> = families()
        .into_iter()
        .filter(|f| r.curved || f.settings.iter().any(|s| s.lod > 0.0))
        .filter(|f| r.tapered || f.name != TAPERS_CURVED)
        .collect();
    if !r.curved {
        let _ = writeln!(
            notes,
            "no curved rays: ε changes nothing, only level of detail is charted"
        );
    }
    let total: usize = families.iter().map(|f| f.settings.len()).sum();
    let bar = if req.progress {
        indicatif::ProgressBar::new(total as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} chart [{bar:40}] {pos}/{len} {msg}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    let mut measured: Vec<(Setting, Run)> = vec![];
    let mut runs = vec![];
    for f in &families {
        for s in &f.settings {
            bar.set_message(s.flags_text());
            let run = match measured.iter().find(|(m, _)| m == s) {
                Some((_, run)) => Run {
                    family: f.name,
                    ..run.clone()
                },
                None => {
                    let run = measure(&t, base, f.name, *s, &r, req.repeats)?;
                    measured.push((*s, run.clone()));
                    run
                }
            };
            runs.push(run);
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    // Level of detail that never ended a recursion measured the default again and again: the
    // model has none to end (a plant of `repeat`s), and the family is noise.
    let lod = "level of detail (pixels), default ε";
    if runs
        .iter()
        .filter(|r| r.family == lod)
        .all(|r| r.lod_cuts == 0)
    {
        runs.retain(|r| r.family != lod);
        let _ = writeln!(
            notes,
            "level of detail drew nothing coarse (the model has no recursion to end and no `detail` node, or none this small): not charted"
        );
    }
    if runs.is_empty() {
        return Err(Error::Usage(format!(
            "nothing to chart for `{}`: it has no curved rays (ε changes nothing) and no \
             recursion for level of detail to end",
            t.name
        )));
    }
    mark_pareto(&mut runs);
    Ok(Sweep {
        runs,
        notes,
        noise: r.noise.0,
    })
}

fn measure(
    t: &Target,
    base: &RenderFlags,
    family: &'static str,
    s: Setting,
    r: &Reference,
    repeats: u32,
) -> Result<Run> {
    let flags = s.apply(base);
    let mut best: Option<Rendered> = None;
    for _ in 0..repeats.max(1) {
        // A render of seconds is timed well enough once.
        if best
            .as_ref()
            .is_some_and(|b| b.out.stats.elapsed.as_secs_f64() > 2.0)
        {
            break;
        }
        let run = render_with(t, &flags)?;
        if best
            .as_ref()
            .is_none_or(|b| run.out.stats.elapsed < b.out.stats.elapsed)
        {
            best = Some(run);
        }
    }
    let best = best.expect("at least one render");
    let (differing, rmse) = picture_error(&r.rgb, &rgb(&best));
    let mask = render_with(t, &mask_flags(&flags))?.out.film;
    let (coverage, silhouette_px) = coverage_error(&r.mask, &mask);
    let st = &best.out.stats;
    Ok(Run {
        family,
        setting: s,
        seconds: st.elapsed.as_secs_f64(),
        rays: st.traversal.rays,
        points: if st.refine.polylines > 0 {
            st.refine.points as f64 / st.refine.polylines as f64
        } else {
            0.0
        },
        lod_cuts: st.traversal.lod_cuts,
        error: Error8 {
            differing,
            coverage,
            silhouette_px,
            rmse,
        },
        default: s == Setting::DEFAULT,
        pareto: false,
    })
}

/// Marks the runs no other run beats on both time and error (share of differing pixels, then
/// RMSE): the Pareto front.
pub fn mark_pareto(runs: &mut [Run]) {
    let key = |r: &Run| (r.seconds, r.error.differing, r.error.rmse);
    let keys: Vec<_> = runs.iter().map(key).collect();
    for (i, run) in runs.iter_mut().enumerate() {
        let (t, e, q) = keys[i];
        run.pareto = !keys.iter().enumerate().any(|(j, &(t2, e2, q2))| {
            j != i && t2 <= t && (e2, q2) <= (e, q) && (t2 < t || (e2, q2) < (e, q))
        });
    }
}

/// How much faster a setting must be to count as faster: the spread of repeated whole renders
/// on this 2-core shared machine (BENCHMARKS.md: ±10%).
pub const TIME_NOISE: f64 = 0.1;

/// The runs as CSV, one line each.
pub fn csv(runs: &[Run]) -> String {
    let mut s = String::from(
        "family,refine,epsilon,lod_px,seconds,rays,points_per_curved_ray,lod_cuts,\
         differing_share,coverage_share,silhouette_px,rmse_255,default,pareto\n",
    );
    for r in runs {
        let (refine, eps) = match (r.setting.refine, r.setting.epsilon) {
            (RefineArg::Lazy, e) => ("lazy", e),
            (RefineArg::UpFront, e) => ("up-front", e),
        };
        let refine = if r.setting.curved_tapers && r.setting.refine == RefineArg::Lazy {
            "lazy-curved-tapers"
        } else {
            refine
        };
        let eps = match eps {
            Epsilon::Local(e) => format!("{e:e}"),
            Epsilon::World(e) => format!("{e:e}w"),
            Epsilon::Pixels(e) => format!("{e}px"),
        };
        let _ = writeln!(
            s,
            "\"{}\",{refine},{eps},{},{:.4},{},{:.1},{},{:.6},{:.6},{},{:.3},{},{}",
            r.family,
            r.setting.lod,
            r.seconds,
            r.rays,
            r.points,
            r.lod_cuts,
            r.error.differing,
            r.error.coverage,
            r.error.silhouette_px,
            r.error.rmse,
            r.default,
            r.pareto
        );
    }
    s
}

/// Bytes of the embedded DejaVu Sans (its licence beside it in `assets/fonts`).
static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// The chart as a PNG: error against time, log scales, one curve per family, the Pareto front
/// ringed, the default crossed. A setting with no differing pixel is drawn on the floor of the
/// error axis ("none", half a pixel).
pub fn draw(runs: &[Run], noise: f64, title: &str, pixels: u64, path: &Path) -> Result<()> {
    use plotters::prelude::*;
    let failed = |message: String| RtError::Encode {
        format: "chart",
        message,
    };
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let (w, h) = (1000u32, 640u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    // Half a pixel, in percent: where settings with no differing pixel are drawn.
    let floor = 50.0 / pixels.max(1) as f64;
    // Both axes are logarithmic: points are placed by their log10 on linear axes, so that
    // ticks fall inside a range narrower than a decade too, and labelled with the values.
    let pct = |r: &Run| (r.error.differing * 100.0).max(floor).log10();
    let secs = |r: &Run| r.seconds.max(1e-6).log10();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let (tmin, tmax) = runs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
                (a.min(secs(r)), b.max(secs(r)))
            });
        let pad = ((tmax - tmin) * 0.06).max(0.02);
        let noise_log = (noise * 100.0).max(floor).log10();
        let emax = runs
            .iter()
            .map(pct)
            .fold(floor.log10() + 1.0, f64::max)
            .max(noise_log);
        let ylo = floor.log10() - 0.15;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(18)
            .x_label_area_size(52)
            .y_label_area_size(80)
            .build_cartesian_2d(tmin - pad..tmax + pad, ylo..emax + 0.2)
            .map_err(|e| failed(e.to_string()))?;
        let floor_log = floor.log10();
        chart
            .configure_mesh()
            .x_desc("render time (s)")
            .y_desc("pixels off by > 3/255 against the reference (%; none: at the foot)")
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .x_labels(8)
            .y_labels(10)
            .x_label_formatter(&|v| short(10f64.powf(*v)))
            .y_label_formatter(&|v| {
                if *v < floor_log + 0.05 {
                    "none".to_string()
                } else {
                    short(10f64.powf(*v))
                }
            })
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(|e| failed(e.to_string()))?;
        let colours = [
            RGBColor(31, 119, 180),
            RGBColor(214, 39, 40),
            RGBColor(44, 160, 44),
            RGBColor(148, 103, 189),
            RGBColor(255, 127, 14),
        ];
        let mut names: Vec<&str> = vec![];
        for r in runs {
            if !names.contains(&r.family) {
                names.push(r.family);
            }
        }
        for (k, name) in names.iter().enumerate() {
            let c = colours[k % colours.len()];
            let pts: Vec<(f64, f64)> = runs
                .iter()
                .filter(|r| r.family == *name)
                .map(|r| (secs(r), pct(r)))
                .collect();
            chart
                // Earlier curves wider, so that curves lying on each other both show.
                .draw_series(LineSeries::new(
                    pts.clone(),
                    c.stroke_width(if k == 0 { 5 } else { 2 }),
                ))
                .map_err(|e| failed(e.to_string()))?
                .label(*name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(3))
                });
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled())))
                .map_err(|e| failed(e.to_string()))?;
        }
        let grey = RGBColor(120, 120, 120);
        chart
            .draw_series(DashedLineSeries::new(
                [(tmin - pad, noise_log), (tmax + pad, noise_log)],
                8,
                5,
                grey.stroke_width(2),
            ))
            .map_err(|e| failed(e.to_string()))?
            .label("sampling noise: the reference with another seed")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 22, y)], grey.stroke_width(2))
            });
        chart
            .draw_series(
                runs.iter()
                    .filter(|r| r.pareto)
                    .map(|r| Circle::new((secs(r), pct(r)), 9, BLACK.stroke_width(2))),
            )
            .map_err(|e| failed(e.to_string()))?
            .label("Pareto front (nothing faster and more accurate)")
            .legend(|(x, y)| Circle::new((x + 11, y), 6, BLACK.stroke_width(2)));
        if let Some(d) = runs.iter().find(|r| r.default) {
            let p = (secs(d), pct(d));
            chart
                .draw_series(std::iter::once(Cross::new(p, 11, BLACK.stroke_width(3))))
                .map_err(|e| failed(e.to_string()))?
                .label("the default")
                .legend(|(x, y)| Cross::new((x + 11, y), 7, BLACK.stroke_width(3)));
        }
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.4))
            .position(legend_corner(runs.iter().map(|r| {
                (
                    (secs(r) - (tmin - pad)) / (tmax - tmin + 2.0 * pad),
                    (pct(r) - ylo) / (emax + 0.2 - ylo),
                )
            })))
            .draw()
            .map_err(|e| failed(e.to_string()))?;
        root.present().map_err(|e| failed(e.to_string()))?;
    }
    let img = image::RgbImage::from_raw(w, h, buf)
        .ok_or_else(|| failed("the buffer has the wrong size".into()))?;
    img.save(path).map_err(|e| {
        Error::from(RtError::Io {
            path: path.display().to_string(),
            message: format!("cannot write the chart: {e}"),
        })
    })
}

/// The corner of the plot with the fewest points near it, for the legend (points as fractions
/// of the plot's width and height, y up).
fn legend_corner(points: impl Iterator<Item = (f64, f64)>) -> plotters::chart::SeriesLabelPosition {
    use plotters::chart::SeriesLabelPosition as P;
    // Lower left, lower right, upper left, upper right: each a little over half the plot.
    let corners = [
        (P::LowerLeft, false, false),
        (P::LowerRight, true, false),
        (P::UpperLeft, false, true),
        (P::UpperRight, true, true),
    ];
    let mut count = [0usize; 4];
    for (x, y) in points {
        for (k, &(_, right, top)) in corners.iter().enumerate() {
            let in_x = if right { x > 0.45 } else { x < 0.55 };
            let in_y = if top { y > 0.45 } else { y < 0.55 };
            count[k] += usize::from(in_x && in_y);
        }
    }
    let best = (0..4).min_by_key(|&k| (count[k], k)).unwrap_or(0);
    corners[best].0.clone()
}

/// A tick label: two significant digits, no trailing zeros.
fn short(v: f64) -> String {
    if v >= 100.0 {
        return format!("{v:.0}");
    }
    let x: f64 = format!("{v:.1e}").parse().unwrap_or(v);
    if x >= 1e-3 {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `nlcsg chart`: sweeps, writes the CSV and the chart beside it, prints the notes and where
/// they went.
pub fn run(req: &ChartRequest, out: Option<PathBuf>) -> Result<()> {
    let t = target(req.model, req.system)?;
    let png = out.unwrap_or_else(|| PathBuf::from(format!("{}-chart.png", t.name)));
    if png.extension().is_none_or(|e| e != "png") {
        return Err(Error::Usage(format!(
            "the chart is a PNG: `{}` must end in .png",
            png.display()
        )));
    }
    nlcsg_runtime::render::film::check_writable(&png)?;
    nlcsg_runtime::render::film::check_writable(&png.with_extension("csv"))?;
    let settings = req.flags.settings(&t.block);
    let Sweep { runs, notes, noise } = sweep(req)?;
    let csv_path = png.with_extension("csv");
    std::fs::write(&csv_path, csv(&runs)).map_err(|e| RtError::Io {
        path: csv_path.display().to_string(),
        message: format!("cannot write the figures: {e}"),
    })?;
    let defines: Vec<String> = req
        .flags
        .defines
        .iter()
        .map(|(n, v)| format!("{n}={v}"))
        .collect();
    let title = format!(
        "{}{}{}, {}×{}, {} spp: error against time",
        t.name,
        if defines.is_empty() { "" } else { " " },
        defines.join(" "),
        settings.width,
        settings.height,
        settings.spp
    );
    draw(
        &runs,
        noise,
        &title,
        u64::from(settings.width) * u64::from(settings.height),
        &png,
    )?;
    print!("{notes}");
    if let Some(d) = runs.iter().find(|r| r.default) {
        // Faster only counts beyond the spread of repeated runs on a shared machine.
        let beaten: Vec<&Run> = runs
            .iter()
            .filter(|r| {
                r.seconds < (1.0 - TIME_NOISE) * d.seconds && r.error.differing < d.error.differing
            })
            .collect();
        println!(
            "default ({}): {:.3} s, {:.3}% of pixels off, {}",
            d.setting.flags_text(),
            d.seconds,
            d.error.differing * 100.0,
            if beaten.is_empty() {
                format!(
                    "no setting is both faster (by more than {:.0}%) and more accurate",
                    TIME_NOISE * 100.0
                )
            } else {
                format!(
                    "beaten on both by {}",
                    beaten
                        .iter()
                        .map(|r| r.setting.flags_text())
                        .collect::<Vec<_>>()
                        .join("; ")
                )
            }
        );
    }
    println!("wrote {} and {}", png.display(), csv_path.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(seconds: f64, differing: f64) -> Run {
        Run {
            family: "f",
            setting: Setting::DEFAULT,
            seconds,
            rays: 0,
            points: 0.0,
            lod_cuts: 0,
            error: Error8 {
                differing,
                ..Default::default()
            },
            default: false,
            pareto: false,
        }
    }

    #[test]
    fn the_pareto_front_is_what_nothing_beats_on_both() {
        let mut v = vec![run(1.0, 0.5), run(2.0, 0.1), run(3.0, 0.2), run(0.5, 0.9)];
        mark_pareto(&mut v);
        let front: Vec<bool> = v.iter().map(|r| r.pareto).collect();
        assert_eq!(front, [true, true, false, true]);
    }

    #[test]
    fn pictures_are_compared_per_channel_and_masks_from_the_silhouette() {
        let a = [0u8, 0, 0, 10, 10, 10];
        let b = [0u8, 0, 3, 10, 20, 10];
        let (d, rmse) = picture_error(&a, &b);
        assert_eq!(d, 0.5);
        assert!((rmse - (109.0f64 / 6.0).sqrt()).abs() < 1e-12);
        // A 5 × 1 mask covered on the left two pixels; a differing pixel three from the edge.
        let film = |cov: [f32; 5]| {
            let mut f = Film::new(5, 1, nlcsg_runtime::film::Encoding::Linear);
            for (p, c) in f.pixels.iter_mut().zip(cov) {
                *p = nlcsg_runtime::glam::Vec3::splat(c);
            }
            f
        };
        let reference = film([1.0, 1.0, 0.0, 0.0, 0.0]);
        let (share, far) = coverage_error(&reference, &film([1.0, 1.0, 0.0, 0.0, 1.0]));
        assert_eq!(share, 0.2);
        assert_eq!(far, 2.0);
        assert_eq!(coverage_error(&reference, &reference), (0.0, 0.0));
    }
}
