//! Points per curved ray and image error against ε, for both refinement strategies: the
//! Sierpinski tetrahedron tapered as a whole (depth 5), primary rays of a 160×120 picture,
//! against a reference refined up front to ε = 1e-8. Prints a Markdown table.
//!
//! ```sh
//! cargo run --release --example refinement_table
//! ```

use nlcsg::film::Film;
use nlcsg::model::Model;
use nlcsg::prepared::Options;
use nlcsg::refine::{Refine, Strategy};
use nlcsg::render::{render, Aov, RenderSettings};
use std::time::Instant;

fn options(strategy: Strategy, epsilon: f64) -> Options {
    Options {
        refine: Refine {
            strategy,
            epsilon,
            ..Refine::default()
        },
        ..Options::default()
    }
}

/// Depth channel, one sample per pixel, one thread (so the time is one core's).
fn depth(
    model: &dyn Model,
    scene: &nlcsg::scene::Scene,
) -> (Film, f64, nlcsg::refine::RefineStats) {
    let s = RenderSettings {
        width: 160,
        height: 120,
        spp: 1,
        threads: Some(1),
        aov: Aov::Depth,
        progress: false,
        ..RenderSettings::default()
    };
    let start = Instant::now();
    let out = render(model, scene, &s).unwrap();
    (out.film, start.elapsed().as_secs_f64(), out.stats.refine)
}

fn main() -> nlcsg::Result<()> {
    let m = nlcsg::models::find("sierpinski")?;
    let scene = (m.scene)();
    let overrides = [("depth".to_string(), 5.0), ("taper_all".to_string(), 0.5)];
    let reference = (m.compiled)(&overrides, options(Strategy::UpFront, 1e-8))?;
    let (ref_film, _, _) = depth(&*reference, &scene);
    println!("| ε | strategy | points evaluated / curved ray | kept | time (ms) | pixels of other coverage | worst depth error |");
    println!("|---|---|---|---|---|---|---|");
    for eps in [1e-3, 1e-4, 1e-5, 1e-6, 1e-7] {
        for strategy in [Strategy::UpFront, Strategy::Lazy] {
            let model = (m.compiled)(&overrides, options(strategy, eps))?;
            let (film, secs, stats) = depth(&*model, &scene);
            let mut flips = 0;
            let mut worst = 0.0f32;
            for (p, q) in film.pixels.iter().zip(&ref_film.pixels) {
                match (p.x > 0.0, q.x > 0.0) {
                    (true, true) => worst = worst.max((p.x - q.x).abs()),
                    (false, false) => {}
                    _ => flips += 1,
                }
            }
            let per = |x: u64| x as f64 / stats.polylines.max(1) as f64;
            println!(
                "| {eps:.0e} | {strategy:?} | {:.1} | {:.1} | {:.0} | {flips} | {worst:.1e} |",
                per(stats.evaluations),
                per(stats.points),
                secs * 1e3
            );
        }
    }
    Ok(())
}
