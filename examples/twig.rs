//! A user's own model, compiled into its own renderer: a twig that branches three ways at every
//! level, with per-instance variation from `hash`, leaves at the tips.
//!
//! ```sh
//! cargo run --release --example twig            # writes twig.png
//! cargo run --release --example twig -- -D depth=8 -o deep.png
//! ```

use nlcsg::camera::Camera;
use nlcsg::glam::DVec3;
use nlcsg::pl_system;
use nlcsg::render::{render, RenderSettings};
use nlcsg::system::System;

pl_system! {
    /// A branching twig: a slightly tapered stem, three children turned about it, leaves at the
    /// tips. Every instance turns a little differently (`hash`).
    pub system Twig {
        param depth = 6;
        param angle = 34;
        root twig;

        node twig = material { color: (0.42, 0.28, 0.16), specular: 0.08 } -> branch;
        node branch = if depth > 0 {
            calc { depth = depth - 1 } -> union {
                cone(0, 0.07, 1, 0.05),
                transform [translate(0, 1, 0), rotate(y: 100 * hash(1)), rotate(z: angle + 12 * hash(2)), scale(0.74)] -> branch,
                transform [translate(0, 1, 0), rotate(y: 120 + 100 * hash(3)), rotate(z: angle), scale(0.7)] -> branch,
                transform [translate(0, 0.92, 0), rotate(y: 240 + 80 * hash(4)), rotate(z: angle * 0.8), scale(0.64)] -> branch,
            }
        } else {
            leaf
        };
        node leaf = material { color: (0.2 + 0.25 * hash(5), 0.5 + 0.25 * hash(6), 0.12), specular: 0.2 }
            -> transform [scale(1, 0.4, 1)] -> sphere(0.22);
    }
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn run() -> nlcsg::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut output = "twig.png".to_string();
    let mut overrides = vec![];
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match (a.as_str(), it.next()) {
            ("-o", Some(path)) => output = path.clone(),
            ("-D", Some(def)) => {
                let (k, v) = def.split_once('=').ok_or_else(|| {
                    nlcsg::Error::Render(format!("-D expects name=value, got `{def}`"))
                })?;
                let v: f64 = v
                    .parse()
                    .map_err(|_| nlcsg::Error::Render(format!("-D {k}: `{v}` is not a number")))?;
                overrides.push((k.to_string(), v));
            }
            _ => {
                return Err(nlcsg::Error::Render(format!(
                    "usage: twig [-o out.png] [-D name=value]…, got `{a}`"
                )))
            }
        }
    }
    // The specialized renderer: built from the parameters, checked, ready to trace.
    let model = Twig::with_overrides(&overrides)?.build()?;
    let scene = nlcsg::scene::Scene::studio(
        Camera {
            position: DVec3::new(0.5, 1.7, 5.6),
            look_at: DVec3::new(0.0, 1.45, 0.0),
            up: DVec3::Y,
            fov_degrees: 42.0,
        },
        0.0,
    );
    let out = render(&model, &scene, &RenderSettings::default())?;
    out.film.write(std::path::Path::new(&output))?;
    eprintln!(
        "wrote {output}: {} rays in {:.2} s",
        out.stats.traversal.rays,
        out.stats.elapsed.as_secs_f64()
    );
    Ok(())
}
