//! Recursions through unions traced as balanced hierarchies over their instances (issue 29
//! item 1, `graph::chain`): the same pictures as traced level by level, compiled and
//! interpreted alike, with fewer box tests where the chain is long.

use crate::common::Rng;
use nlcsg::model::Model;
use nlcsg::pl_system;
use nlcsg::prepared::Options;
use nlcsg::render::{render, RenderSettings};
use nlcsg::system::System;
use nlcsg::Interpreter;

pl_system! {
    /// Rows written as L-system tools write them: a counter through a union, each step moving
    /// on and turning. Two rows share their states (their geometry reads the same values) but
    /// not their colours, which a C-node on the way changes level by level; a row bent as a
    /// whole is traced by curved rays, its chain by their segments and coarse chords.
    pub system Rows {
        param n = 40;
        param c = 0.5;
        param step = 0.3;
        root top;

        node top = union {
            calc { c = 0.2 } -> row,
            transform [translate(0, 0, -2)] -> calc { c = 0.9 } -> row,
            transform [translate(0, 1.5, -1)] -> transform [bend(x, rate: 0.05, region: (0, 12))] -> row,
        };
        node row = if n > 0 {
            calc { n = n - 1; c = c * 0.97 } -> union {
                material { color: (c, 0.4 + 0.3 * hash(0), 1 - c), specular: 0.3 }
                    -> transform [rotate(y: 37 * n), scale(0.5 + 0.3 * hash(1), 0.4, 0.12)] -> box(-0.5, 0, -0.5, 0.5, 1, 0.5),
                transform [translate(step, 0, 0), rotate(z: 0.4)] -> row,
            }
        } else {
            sphere(0.2)
        };
    }
}

fn settings() -> RenderSettings {
    RenderSettings {
        width: 64,
        height: 40,
        spp: 1,
        threads: Some(2),
        count: true,
        progress: false,
        ..RenderSettings::default()
    }
}

/// Along the rows, from near their start: a ray passes many levels' boxes.
fn scene() -> nlcsg::scene::Scene {
    let mut s = nlcsg::scene::Scene::framing(&Rows::new().build().unwrap().bounds());
    s.camera.position = nlcsg::glam::DVec3::new(-2.0, 3.0, 2.5);
    s.camera.look_at = nlcsg::glam::DVec3::new(6.0, 0.5, -1.0);
    s
}

fn as_written() -> Options {
    Options {
        chains: false,
        ..Options::default()
    }
}

#[test]
fn a_chain_renders_as_written_compiled_and_interpreted_with_fewer_box_tests() {
    let values = Rows::new().values();
    let graph = Rows::graph();
    let chained = Interpreter::new(&graph, &values).unwrap();
    let written = Interpreter::with_options(&graph, &values, as_written()).unwrap();
    let compiled = Rows::new().build().unwrap();
    let mem = chained.memory();
    assert_eq!(mem.chains, 3, "{mem:?}");
    assert_eq!(written.memory().chains, 0);
    let scene = scene();
    let a = render(&chained, &scene, &settings()).unwrap();
    let b = render(&written, &scene, &settings()).unwrap();
    let c = render(&compiled, &scene, &settings()).unwrap();
    // Not a blank picture: the rows cover much of it.
    let mask = RenderSettings {
        aov: nlcsg::render::Aov::Mask,
        ..settings()
    };
    let covered = render(&chained, &scene, &mask).unwrap().film.to_rgb8();
    let covered = covered.chunks(3).filter(|p| p[0] > 127).count();
    assert!(covered > 64 * 40 / 5, "{covered} pixels show the rows");
    assert!(
        a.film.pixels == b.film.pixels,
        "chained and as written differ"
    );
    assert!(
        a.film.pixels == c.film.pixels,
        "compiled and interpreted differ"
    );
    assert_eq!(a.stats.traversal, c.stats.traversal);
    let per_ray =
        |s: &nlcsg::render::RenderStats| s.traversal.box_tests as f64 / s.traversal.rays as f64;
    assert!(a.stats.traversal.chain_entries > 0);
    assert!(
        per_ray(&a.stats) * 2.0 < per_ray(&b.stats),
        "{} box tests a ray chained, {} as written",
        per_ray(&a.stats),
        per_ray(&b.stats)
    );
}

#[test]
fn a_chain_hits_what_it_hits_as_written_ray_for_ray() {
    // Traced as written, a ray goes 60 levels deep: a thread with the renderer's stack.
    std::thread::Builder::new()
        .stack_size(nlcsg::graph::depth::traversal_stack(512))
        .spawn(ray_for_ray)
        .unwrap()
        .join()
        .unwrap();
}

fn ray_for_ray() {
    let graph = Rows::graph();
    let values = Rows::new().n(60.0).values();
    let chained = Interpreter::new(&graph, &values).unwrap();
    let written = Interpreter::with_options(&graph, &values, as_written()).unwrap();
    let (mut c1, mut c2) = (chained.scratch(), written.scratch());
    let mut rng = Rng(5);
    let mut hits = 0;
    for _ in 0..6_000 {
        let mut ray = rng.ray_at_origin(8.0, 3.0);
        ray.origin.x += 8.0;
        let a = chained.intersect(&ray, 0.0, f64::INFINITY, &mut c1);
        let b = written.intersect(&ray, 0.0, f64::INFINITY, &mut c2);
        assert_eq!(a, b, "ray {ray:?}");
        hits += a.is_some() as u32;
        for t_max in [0.5, 4.0] {
            assert_eq!(
                chained.occluded(&ray, 0.0, t_max, &mut c1),
                written.occluded(&ray, 0.0, t_max, &mut c2),
                "ray {ray:?} to {t_max}"
            );
        }
    }
    assert!(hits > 600, "only {hits} hits");
    // The scratch is left as it was found: the parameters and instance of the root.
    assert_eq!(c1.params, values);
    assert_eq!(c1.instance, 0);
}

#[test]
fn level_of_detail_and_short_recursions_trace_as_written() {
    let graph = Rows::graph();
    // Three levels: not a chain worth a hierarchy.
    let short = Interpreter::new(&graph, &Rows::new().n(3.0).values()).unwrap();
    assert_eq!(short.memory().chains, 0);
    // With level of detail the recursion may end at any level: as written, the same picture.
    let values = Rows::new().values();
    let chained = Interpreter::new(&graph, &values).unwrap();
    let written = Interpreter::with_options(&graph, &values, as_written()).unwrap();
    let s = RenderSettings {
        lod: 8.0,
        ..settings()
    };
    let a = render(&chained, &scene(), &s).unwrap();
    let b = render(&written, &scene(), &s).unwrap();
    assert!(a.stats.traversal.lod_cuts > 0);
    assert_eq!(a.stats.traversal.chain_entries, 0);
    assert!(a.film.pixels == b.film.pixels);
}

#[test]
fn a_recursion_through_a_wide_union_is_a_chain_and_draws_the_same() {
    // 150 parts a level: the search for the way back looks only at what leads back.
    let parts: Vec<String> = (0..150)
        .map(|i| {
            format!(
                "transform [translate({}, 0, 0)] -> sphere(0.004)",
                i as f64 * 0.01
            )
        })
        .collect();
    let text = format!(
        "pub system Wide {{\n    param n = 30;\n    root row;\n    node row = if n > 0 {{\n        \
         calc {{ n = n - 1 }} -> union {{\n            {},\n            transform [translate(0, \
         0.01, 0)] -> row,\n        }}\n    }} else {{ empty }};\n}}\n",
        parts.join(",\n            ")
    );
    let dir = std::env::temp_dir().join(format!("nlcsg-chains-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("wide.nlcsg");
    std::fs::write(&path, text).unwrap();
    let f = nlcsg::model_file::load(&path, None).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    let values = f.graph.defaults();
    let chained = Interpreter::new(&f.graph, &values).unwrap();
    let written = Interpreter::with_options(&f.graph, &values, as_written()).unwrap();
    assert_eq!(chained.memory().chains, 1);
    assert_eq!(chained.memory().chain_parts, 30 * 150);
    let scene = nlcsg::scene::Scene::framing(&chained.bounds());
    let a = render(&chained, &scene, &settings()).unwrap();
    let b = render(&written, &scene, &settings()).unwrap();
    assert!(a.film.pixels == b.film.pixels);
    assert!(a.stats.traversal.box_tests * 10 < b.stats.traversal.box_tests);
}

pl_system! {
    /// A union written out wide: twenty balls in a wall, each coloured by its place.
    pub system Wall {
        root wall;
        node wall = union {
            transform [translate(-1.4, 0.0, -0.3)] -> ball,
            transform [translate(-0.7, 0.0, 0.0)] -> ball,
            transform [translate(0.0, 0.0, 0.3)] -> ball,
            transform [translate(0.7, 0.0, -0.3)] -> ball,
            transform [translate(1.4, 0.0, 0.0)] -> ball,
            transform [translate(-1.4, 0.7, 0.3)] -> ball,
            transform [translate(-0.7, 0.7, -0.3)] -> ball,
            transform [translate(0.0, 0.7, 0.0)] -> ball,
            transform [translate(0.7, 0.7, 0.3)] -> ball,
            transform [translate(1.4, 0.7, -0.3)] -> ball,
            transform [translate(-1.4, 1.4, 0.0)] -> ball,
            transform [translate(-0.7, 1.4, 0.3)] -> ball,
            transform [translate(0.0, 1.4, -0.3)] -> ball,
            transform [translate(0.7, 1.4, 0.0)] -> ball,
            transform [translate(1.4, 1.4, 0.3)] -> ball,
            transform [translate(-1.4, 2.1, -0.3)] -> ball,
            transform [translate(-0.7, 2.1, 0.0)] -> ball,
            transform [translate(0.0, 2.1, 0.3)] -> ball,
            transform [translate(0.7, 2.1, -0.3)] -> ball,
            transform [translate(1.4, 2.1, 0.0)] -> ball,
        };
        node ball = material { color: (0.2 + 0.7 * hash(1), 0.5, 0.3) } -> sphere(0.3);
    }
}

/// A union of many children written out (`union { a, b, … }`, no recursion) is traced
/// through a hierarchy over its children: the same picture as child by child, compiled and
/// interpreted alike, with far fewer box tests where it is wide.
#[test]
fn a_wide_union_is_traced_through_a_hierarchy_and_draws_the_same() {
    let values = Wall::new().values();
    let graph = Wall::graph();
    let hierarchy = Interpreter::new(&graph, &values).unwrap();
    let written = Interpreter::with_options(&graph, &values, as_written()).unwrap();
    let compiled = Wall::new().build().unwrap();
    assert_eq!(hierarchy.memory().chains, 1);
    assert_eq!(hierarchy.memory().chain_parts, 20);
    let scene = nlcsg::scene::Scene::framing(&hierarchy.bounds());
    let a = render(&hierarchy, &scene, &settings()).unwrap();
    let b = render(&written, &scene, &settings()).unwrap();
    let c = render(&compiled, &scene, &settings()).unwrap();
    assert!(
        a.film.pixels == b.film.pixels,
        "as a hierarchy and as written differ"
    );
    assert!(
        a.film.pixels == c.film.pixels,
        "compiled and interpreted differ"
    );
    assert_eq!(a.stats.traversal, c.stats.traversal);
    assert!(a.stats.traversal.chain_entries > 0);
    assert!(a.stats.traversal.box_tests < b.stats.traversal.box_tests);
    // Wider, the difference grows: 400 children, a few box tests a ray against hundreds.
    let balls: Vec<String> = (0..400)
        .map(|i| {
            format!(
                "transform [translate({}, {}, 0)] -> sphere(0.2)",
                i % 20,
                i / 20
            )
        })
        .collect();
    let dir = crate::common::temp_folder("wide-union");
    let path = dir.join("wide.nlcsg");
    std::fs::write(
        &path,
        format!(
            "pub system W {{ root u; node u = union {{ {} }}; }}",
            balls.join(", ")
        ),
    )
    .unwrap();
    let f = nlcsg::model_file::load(&path, None).unwrap();
    let values = f.graph.defaults();
    let hierarchy = Interpreter::new(&f.graph, &values).unwrap();
    let written = Interpreter::with_options(&f.graph, &values, as_written()).unwrap();
    let scene = nlcsg::scene::Scene::framing(&hierarchy.bounds());
    let a = render(&hierarchy, &scene, &settings()).unwrap();
    let b = render(&written, &scene, &settings()).unwrap();
    assert!(a.film.pixels == b.film.pixels);
    assert!(
        a.stats.traversal.box_tests * 10 < b.stats.traversal.box_tests,
        "{} box tests against {}",
        a.stats.traversal.box_tests,
        b.stats.traversal.box_tests
    );
}
