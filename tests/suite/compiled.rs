//! Compiled and interpreted renders are identical, bit for bit: for every built-in model, at
//! two image sizes and with 1 and 2 threads; and for a model that uses every construct of the
//! language, hit for hit on random rays.

use crate::common::Rng;
use nlcsg::model::Model;
use nlcsg::pl_system;
use nlcsg::render::{render, RenderSettings};
use nlcsg::system::System;
use nlcsg::Interpreter;

pl_system! {
    /// Every node kind, parameter-dependent transforms and primitives, `hash`, materials that
    /// vary, intersection and difference (span lists) inside a recursion.
    pub system Everything {
        param depth = 3;
        param spread = 35;
        param r = 0.3;
        root top;

        node top = material { color: (0.8, 0.3, 0.2), specular: 0.4 } -> level;
        node level = if depth <= 0 {
            sphere(r)
        } else if depth == 1 && spread > 100 {
            box(-r, -r, -r, r, r, r)
        } else {
            calc { depth = depth - 1; r = r * 0.8 } -> union {
                difference {
                    cylinder(0, 1, r * 0.5),
                    transform [translate(0, 1, 0)] -> sphere(r * 0.4),
                },
                intersection {
                    transform [translate(0, 1, 0), rotate(z: spread + 20 * hash(depth)), scale(0.7)] -> level,
                    box(-3, 0.2, -3, 3, 4, 3),
                },
                transform [translate(0, 1, 0), rotate(1, 0.5, 0, -spread), scale(0.6, 0.7, 0.6)] -> colored,
                transform [translate(0.4, 0.2, 0), rotate(x: 90)] -> torus(0.2, r * 0.2),
                transform [translate(-0.4, 0.1, 0)] -> cone(0, r * 0.3, 0.5, 0),
            }
        };
        node colored = material { color: (hash(1), 0.5 + 0.5 * sin(depth), min(1, r * 2)) } -> level;
    }
}

fn same_picture(
    compiled: &dyn Model,
    interpreted: &dyn Model,
    scene: &nlcsg::scene::Scene,
    w: u32,
    h: u32,
    threads: usize,
) {
    let s = RenderSettings {
        width: w,
        height: h,
        spp: 2,
        seed: 3,
        threads: Some(threads),
        progress: false,
        ..RenderSettings::default()
    };
    let a = render(compiled, scene, &s).unwrap();
    let b = render(interpreted, scene, &s).unwrap();
    let mask = a
        .film
        .pixels
        .iter()
        .zip(&b.film.pixels)
        .filter(|(x, y)| x != y)
        .count();
    assert_eq!(
        mask,
        0,
        "{}: {mask} pixels differ at {w}x{h}, {threads} threads",
        compiled.name()
    );
    assert_eq!(a.film.to_rgb8(), b.film.to_rgb8());
    assert_eq!(
        a.stats.traversal, b.stats.traversal,
        "the two traversals did different work"
    );
}

#[test]
fn every_built_in_model_renders_the_same_compiled_and_interpreted() {
    for m in nlcsg::models::builtins() {
        let mut variants: Vec<Vec<(String, f64)>> = vec![vec![]];
        match m.name {
            "menger" => variants = vec![vec![("depth".into(), 2.0)]],
            // Linear, tapered at every level, and tapered as a whole (Figures 1, 7, 6).
            "sierpinski" => {
                variants = vec![
                    vec![("depth".into(), 4.0)],
                    vec![("depth".into(), 2.0), ("taper".into(), 0.4)],
                    vec![("depth".into(), 3.0), ("taper_all".into(), 0.5)],
                ]
            }
            "twig" => variants = vec![vec![("depth".into(), 2.0)]],
            _ => {}
        }
        for overrides in variants {
            let compiled = (m.compiled)(&overrides, Default::default()).unwrap();
            let interpreted = Interpreter::with_overrides(&(m.graph)(), &overrides).unwrap();
            let scene = (m.scene)();
            for (w, h) in [(48, 36), (67, 41)] {
                for threads in [1, 2] {
                    same_picture(&*compiled, &interpreted, &scene, w, h, threads);
                }
            }
        }
    }
}

#[test]
fn every_construct_hits_the_same_compiled_and_interpreted() {
    for values in [
        Everything::new(),
        Everything::new().depth(4.0).spread(120.0).r(0.35),
    ] {
        let compiled = values.build().unwrap();
        let interpreted = Interpreter::new(&Everything::graph(), &values.values()).unwrap();
        let (mut c1, mut c2) = (compiled.scratch(), interpreted.scratch());
        let mut rng = Rng(9);
        let mut hits = 0;
        for _ in 0..20_000 {
            let mut ray = rng.ray_at_origin(4.0, 1.5);
            ray.origin.y += 1.0;
            let a = compiled.intersect(&ray, 0.0, f64::INFINITY, &mut c1);
            let b = interpreted.intersect(&ray, 0.0, f64::INFINITY, &mut c2);
            assert_eq!(a, b, "ray {ray:?}");
            hits += a.is_some() as u32;
            assert_eq!(
                compiled.occluded(&ray, 0.0, 3.0, &mut c1),
                interpreted.occluded(&ray, 0.0, 3.0, &mut c2)
            );
        }
        assert!(hits > 1000, "only {hits} hits");
        assert_eq!(c1.stats, c2.stats);
        assert!(c1.stats.primitive_tests > 0);
    }
}

#[test]
fn parameters_reach_both_paths() {
    let deeper = Everything::with_overrides(&[("depth".into(), 5.0)]).unwrap();
    assert_eq!(deeper, Everything::new().depth(5.0));
    let a = deeper.build().unwrap();
    let b = Interpreter::with_overrides(&Everything::graph(), &[("depth".into(), 5.0)]).unwrap();
    assert_eq!(a.memory().cache_entries, b.memory().cache_entries);
    assert!(Everything::with_overrides(&[("depht".into(), 5.0)]).is_err());
    // An impossible value is rejected by the compiled path too, with the node named.
    let e = Everything::new().r(-1.0).build().unwrap_err().to_string();
    assert!(e.contains("must be > 0"), "{e}");
}

pl_system! {
    /// Taper, twist and bend parse, check and lower now; tracing them is the nonlinear issue's.
    pub system Bent {
        param k = 0.5;
        root top;
        node top = transform [taper(y: 1 - k * y), twist(y: 2 * y), bend(y, rate: 1.2, region: (-0.5, 1))]
            -> box(-0.3, 0, -0.3, 0.3, 1, 0.3);
    }
}

#[test]
fn nonlinear_models_render_the_same_compiled_and_interpreted() {
    let compiled = Bent::new().build().unwrap();
    let interpreted = Interpreter::new(&Bent::graph(), &[0.5]).unwrap();
    let (mut c1, mut c2) = (compiled.scratch(), interpreted.scratch());
    let mut rng = Rng(12);
    let mut hits = 0;
    for _ in 0..3000 {
        let mut ray = rng.ray_at_origin(3.0, 0.6);
        ray.origin.y += 0.5;
        let a = compiled.intersect(&ray, 0.0, f64::INFINITY, &mut c1);
        let b = interpreted.intersect(&ray, 0.0, f64::INFINITY, &mut c2);
        assert_eq!(a, b);
        hits += a.is_some() as u32;
    }
    assert!(hits > 300, "only {hits} hits");
    assert!(c1.refine.points > 0, "no curved rays were traced");
    assert_eq!(c1.refine, c2.refine);
    // The profiles' derivatives come from the compiler, simplified: d/dy (1 − k·y) = −k.
    match &Bent::graph().nodes[0].kind {
        nlcsg::graph::NodeKind::Transform { ops, .. } => match &ops[0] {
            nlcsg::transform::TOp::Taper { derivative, .. } => {
                assert_eq!(derivative.eval(&nlcsg::expr::Env::new(&[0.5], 0)), -0.5)
            }
            other => panic!("expected a taper, got {other:?}"),
        },
        other => panic!("expected a transform, got {other:?}"),
    }
}

/// Without counters, a model whose build proved every path ends within the depth limit runs
/// lean (no counters, no depth guard): the same pictures, compiled and interpreted, and no
/// node visits counted. Where the proof fails (a state beyond the bounds cache), the full
/// traversal runs whatever was asked.
#[test]
fn lean_traversal_draws_the_same_pictures_and_runs_only_where_proven() {
    let settings = |count: bool| RenderSettings {
        width: 40,
        height: 30,
        spp: 1,
        threads: Some(2),
        progress: false,
        count,
        ..RenderSettings::default()
    };
    for m in nlcsg::models::builtins() {
        let overrides = vec![];
        let compiled = (m.compiled)(&overrides, Default::default()).unwrap();
        let interpreted = Interpreter::with_overrides(&(m.graph)(), &overrides).unwrap();
        assert!(interpreted.prepared().depth_proven(), "{}", m.name);
        let scene = (m.scene)();
        let full = render(&*compiled, &scene, &settings(true)).unwrap();
        assert!(full.stats.traversal.node_visits > 0);
        for model in [&*compiled, &interpreted as &dyn Model] {
            let lean = render(model, &scene, &settings(false)).unwrap();
            assert_eq!(lean.film.pixels, full.film.pixels, "{}", m.name);
            assert_eq!(lean.stats.traversal.node_visits, 0, "{} counted", m.name);
            assert_eq!(lean.stats.traversal.rays, full.stats.traversal.rays);
        }
    }
    // A cache too small for the model: not proven, so the guard and counters stay.
    let options = nlcsg::prepared::Options {
        bounds_cap: 3,
        ..Default::default()
    };
    let values = Everything::new().values();
    let small = Interpreter::with_options(&Everything::graph(), &values, options).unwrap();
    assert!(!small.prepared().depth_proven());
    let compiled = Everything::new().build_with(options).unwrap();
    let scene = nlcsg::models::twig::scene();
    for model in [&compiled as &dyn Model, &small] {
        let lean = render(model, &scene, &settings(false)).unwrap();
        assert!(
            lean.stats.traversal.node_visits > 0,
            "the guard was left out"
        );
    }
}

nlcsg::pl_system!(file = "tests/data/wide.nlcsg");

#[test]
fn a_union_too_wide_to_compile_child_by_child_renders_the_same_compiled_and_interpreted() {
    // Its children (and the 34 of its difference) run through the interpreter from compiled
    // code: the same picture and the same counted work as the interpreter alone.
    let compiled = Wide::new().build().unwrap();
    let interpreted = Interpreter::new(&Wide::graph(), &Wide::new().values()).unwrap();
    same_pictures_from(&compiled, &interpreted, [0.0, 4.0, 6.0], [0.0; 3]);
}

/// `same_picture` at 64 × 48 with 1 and 2 threads, the camera at `position` looking at
/// `look_at`, in a studio with its floor at −1.
fn same_pictures_from(
    compiled: &dyn Model,
    interpreted: &dyn Model,
    position: [f64; 3],
    look_at: [f64; 3],
) {
    let camera = nlcsg::camera::Camera {
        position: position.into(),
        look_at: look_at.into(),
        up: nlcsg::glam::DVec3::Y,
        fov_degrees: 50.0,
    };
    let scene = nlcsg::scene::Scene::studio(camera, -1.0);
    for threads in [1, 2] {
        same_picture(compiled, interpreted, &scene, 64, 48, threads);
    }
}

nlcsg::pl_system!(file = "tests/data/wide_chain.nlcsg");

#[test]
fn a_recursion_through_a_union_too_wide_to_compile_is_a_chain_compiled_as_interpreted() {
    // The union of 35 children is on a cycle: both trace the recursion as the chain's
    // hierarchy (the same counted work), where compiled code once walked it level by level.
    let compiled = WideChain::new().build().unwrap();
    let interpreted = Interpreter::new(&WideChain::graph(), &WideChain::new().values()).unwrap();
    let chains = interpreted.prepared().chains().counts().0;
    assert_eq!(
        chains, 1,
        "the recursion is not a chain: the test proves nothing"
    );
    same_pictures_from(&compiled, &interpreted, [0.0, 3.0, 6.0], [0.0, 0.0, -8.0]);
}

nlcsg::pl_system!(file = "tests/data/chain.nlcsg");

#[test]
fn a_chain_deeper_than_rustc_instantiates_compiles_and_renders_the_same_compiled_and_interpreted() {
    // 300 nodes on one path: every node function wraps the runtime's generic `visit`, and a
    // path of 100 unions nested it deeper than rustc's recursion limit ("reached the recursion
    // limit while instantiating `visit`"), so this did not compile. Past 48 nodes on a path
    // compiled code now runs the rest through the interpreter.
    let compiled = Chain::new().build().unwrap();
    let interpreted = Interpreter::new(&Chain::graph(), &Chain::new().values()).unwrap();
    same_pictures_from(&compiled, &interpreted, [0.0, 4.0, 8.0], [0.0, 1.5, 0.0]);
}

mod natural_conifer {
    nlcsg::pl_system!(file = "models/files/natural/conifer.nlcsg");
}

#[test]
fn a_transform_sunk_into_the_ones_below_compiles_as_it_is_interpreted() {
    // The natural conifer's one taper is sunk into its limbs' bends, each `hash` of the
    // placements on the way read into a local parameter: the macro emits code for that graph.
    use natural_conifer::Conifer;
    let graph = Conifer::graph();
    let written = graph.params.iter().filter(|p| !p.local).count();
    assert!(
        graph.params.len() > written,
        "nothing was sunk: the test proves nothing"
    );
    let compiled = Conifer::new().build().unwrap();
    let interpreted = Interpreter::new(&graph, &Conifer::new().values()).unwrap();
    same_pictures_from(&compiled, &interpreted, [4.0, 3.5, 5.0], [0.0, 2.5, 0.0]);
    // The tree fills the view, not the floor alone.
    let camera = nlcsg::camera::Camera {
        position: [4.0, 3.5, 5.0].into(),
        look_at: [0.0, 2.5, 0.0].into(),
        up: nlcsg::glam::DVec3::Y,
        fov_degrees: 50.0,
    };
    let mask = RenderSettings {
        width: 64,
        height: 48,
        spp: 1,
        progress: false,
        aov: nlcsg::render::Aov::Mask,
        ..RenderSettings::default()
    };
    let scene = nlcsg::scene::Scene::studio(camera, -1.0);
    let film = render(&compiled, &scene, &mask).unwrap().film.to_rgb8();
    let covered = film.chunks(3).filter(|p| p[0] > 127).count();
    assert!(covered > 600, "the tree covers {covered} pixels of 3072");
}
