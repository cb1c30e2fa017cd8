//! Level of detail (`--lod`): off, it changes nothing; on, it ends recursions at their terminal
//! branch where an instance is smaller than the ray's footprint, and draws a `detail` node's
//! coarse body there, the same compiled and interpreted and for any thread count, within a
//! bounded change of the picture.

use nlcsg::model::Model;
use nlcsg::pl_system;
use nlcsg::render::{render, Aov, RenderOutput, RenderSettings};
use nlcsg::scene::Scene;
use nlcsg::system::System;
use nlcsg::Interpreter;

fn settings(w: u32, h: u32, lod: f64) -> RenderSettings {
    RenderSettings {
        width: w,
        height: h,
        spp: 2,
        seed: 5,
        threads: Some(2),
        progress: false,
        lod,
        ..RenderSettings::default()
    }
}

fn sierpinski(depth: f64) -> (Interpreter, Scene) {
    let m = nlcsg::models::find("sierpinski").unwrap();
    let i = Interpreter::with_overrides(&(m.graph)(), &[("depth".into(), depth)]).unwrap();
    (i, (m.scene)())
}

/// The share of pixels that differ by more than 3/255 in a channel.
fn differing(a: &RenderOutput, b: &RenderOutput) -> f64 {
    let (a, b) = (a.film.to_rgb8(), b.film.to_rgb8());
    let n = a
        .chunks(3)
        .zip(b.chunks(3))
        .filter(|(x, y)| x.iter().zip(y.iter()).any(|(p, q)| p.abs_diff(*q) > 3))
        .count();
    n as f64 / (a.len() / 3) as f64
}

#[test]
fn off_it_changes_nothing() {
    let (model, scene) = sierpinski(9.0);
    let off = render(&model, &scene, &settings(96, 72, 0.0)).unwrap();
    // A level so fine that no instance is ever that small: the same picture and the same work.
    let fine = render(&model, &scene, &settings(96, 72, 1e-9)).unwrap();
    assert!(off.film.to_rgb8() == fine.film.to_rgb8());
    assert_eq!(off.stats.traversal, fine.stats.traversal);
    assert_eq!(off.stats.traversal.lod_cuts, 0);
    // And the default is off.
    assert_eq!(RenderSettings::default().lod, 0.0);
}

#[test]
fn on_it_visits_fewer_nodes_within_a_bounded_change() {
    let (model, scene) = sierpinski(8.0);
    let off = render(&model, &scene, &settings(160, 120, 0.0)).unwrap();
    let on = render(&model, &scene, &settings(160, 120, 1.0)).unwrap();
    let (a, b) = (&off.stats.traversal, &on.stats.traversal);
    assert!(b.lod_cuts > 500, "{} cuts", b.lod_cuts);
    assert!(
        b.node_visits < a.node_visits,
        "node visits {} with level of detail, {} without",
        b.node_visits,
        a.node_visits
    );
    // At one pixel the picture changes where instances of two pixels become one sphere:
    // 1.1% of pixels by more than 3/255 here (`nlcsg render sierpinski -D depth=8 --width 160
    // --height 120 --spp 2 --seed 5 --lod 1`, against `--lod 0`); allow 3%, and require that
    // it changed at all.
    let d = differing(&off, &on);
    assert!(d > 0.0 && d < 0.03, "{:.2}% of pixels differ", d * 100.0);
}

#[test]
fn compiled_and_interpreted_cut_the_same_instances() {
    for (name, overrides) in [
        ("sierpinski", vec![("depth".to_string(), 6.0)]),
        (
            "sierpinski",
            vec![("depth".to_string(), 5.0), ("taper".to_string(), 0.5)],
        ),
        ("menger", vec![("depth".to_string(), 3.0)]),
        ("twig", vec![("depth".to_string(), 4.0)]),
        // Figure 6: cut in the closed-form walk below its linear taper.
        (
            "sierpinski",
            vec![("depth".to_string(), 6.0), ("taper_all".to_string(), 0.5)],
        ),
    ] {
        let m = nlcsg::models::find(name).unwrap();
        let compiled = (m.compiled)(&overrides, Default::default()).unwrap();
        let interpreted = Interpreter::with_overrides(&(m.graph)(), &overrides).unwrap();
        let scene = (m.scene)();
        for threads in [1, 2] {
            let s = RenderSettings {
                threads: Some(threads),
                ..settings(48, 36, 3.0)
            };
            let a = render(&*compiled, &scene, &s).unwrap();
            let b = render(&interpreted, &scene, &s).unwrap();
            assert!(a.stats.traversal.lod_cuts > 0, "{name}: no cuts");
            // Figure 7: followed in closed form through its nested tapers, and cut there.
            if overrides.iter().any(|(p, _)| p == "taper") {
                assert!(a.stats.refine.nested_tapers > 0, "{:?}", a.stats.refine);
            }
            assert!(a.film.to_rgb8() == b.film.to_rgb8(), "{name} {overrides:?}");
            assert_eq!(a.stats.traversal, b.stats.traversal, "{name} {overrides:?}");
        }
    }
}

/// Below a linear taper, the closed-form walk ends recursions by the criterion the general
/// curved path uses, read at the curve's own speed where it enters an instance (the curved
/// path reads its chord's): about as many cuts, and a picture that, unlike the curved path's,
/// does not depend on ε.
#[test]
fn under_a_linear_taper_the_closed_form_cuts_as_the_curved_path() {
    let m = nlcsg::models::find("sierpinski").unwrap();
    let g = (m.graph)();
    let values = g
        .values_with(&[("depth".into(), 9.0), ("taper_all".into(), 0.5)])
        .unwrap();
    let build = |exact, epsilon| {
        let mut o = nlcsg::prepared::Options::default();
        o.refine.exact_tapers = exact;
        o.refine.epsilon = epsilon;
        Interpreter::with_options(&g, &values, o).unwrap()
    };
    let scene = (m.scene)();
    let s = settings(160, 120, 1.0);
    let curved = render(&build(false, 1e-5), &scene, &s).unwrap();
    let exact = render(&build(true, 1e-5), &scene, &s).unwrap();
    let finer = render(&build(true, 1e-8), &scene, &s).unwrap();
    let off = render(&build(true, 1e-5), &scene, &settings(160, 120, 0.0)).unwrap();
    assert!(
        exact.stats.refine.tapered > 10_000,
        "{:?}",
        exact.stats.refine
    );
    assert_eq!(curved.stats.refine.tapered, 0);
    let (a, b) = (
        curved.stats.traversal.lod_cuts,
        exact.stats.traversal.lod_cuts,
    );
    assert!(
        a > 10_000 && (b as f64 - a as f64).abs() < 0.1 * a as f64,
        "cuts: {a} on the curved path, {b} in closed form"
    );
    assert!(exact.stats.traversal.node_visits < off.stats.traversal.node_visits);
    // Measured (`nlcsg render sierpinski -D depth=9 -D taper_all=0.5 --width 160 --height
    // 120 --spp 2 --seed 5 --lod 1`, pixels off by more than 3/255): against ε = 1e-8, 0.1%;
    // against the curved path, 4.1% (where the two readings fall on either side of an
    // instance, one shows its sphere and the other its parts; the curved path at ε = 1e-9
    // differs from itself at 1e-5 by 24%); against no level of detail, 24%.
    let stable = differing(&finer, &exact);
    let near = differing(&curved, &exact);
    let whole = differing(&off, &exact);
    assert!(
        stable < 0.005 && near < 0.06 && whole > 0.15,
        "{:.2}% against a finer ε, {:.2}% against the curved path, {:.2}% against none",
        stable * 100.0,
        near * 100.0,
        whole * 100.0
    );
}

pl_system! {
    /// A recursion with two ends: a slab where `cube` is set, a sphere at depth 0. (Level of
    /// detail puts an end inside its instance's box: the slab fits in the recursion's.)
    pub system TwoEnds {
        param depth = 3;
        param cube = 0;
        root r;
        node r = if cube > 0 {
            box(-1, -1, -0.1, 1, 1, 0.1)
        } else if depth <= 0 {
            sphere(1)
        } else {
            calc { depth = depth - 1 } -> union {
                transform [translate(0.5, 0.5, 0), scale(0.5)] -> r,
                transform [translate(-0.5, -0.5, 0), scale(0.5)] -> r,
            }
        };
    }

    pub system JustTheCube {
        root c;
        node c = box(-1, -1, -0.1, 1, 1, 0.1);
    }

    pub system JustTheSphere {
        root s;
        node s = sphere(1);
    }
}

fn mask(m: &dyn Model, lod: f64) -> Vec<u8> {
    let camera = nlcsg::camera::Camera {
        position: nlcsg::glam::DVec3::new(0.3, 0.8, 6.0),
        look_at: nlcsg::glam::DVec3::ZERO,
        up: nlcsg::glam::DVec3::Y,
        fov_degrees: 40.0,
    };
    let s = RenderSettings {
        aov: Aov::Mask,
        ..settings(48, 36, lod)
    };
    render(m, &Scene::studio(camera, -3.0), &s)
        .unwrap()
        .film
        .to_rgb8()
}

#[test]
fn a_recursion_with_two_ends_ends_at_its_first_and_keeps_a_chosen_end() {
    let cube = mask(&JustTheCube::new().build().unwrap(), 0.0);
    let sphere = mask(&JustTheSphere::new().build().unwrap(), 0.0);
    let huge = 1e9;
    let at = |depth: f64, c: f64| {
        let p = TwoEnds::new().depth(depth).cube(c);
        let compiled = mask(&p.build().unwrap(), huge);
        let interpreted = mask(
            &Interpreter::new(&TwoEnds::graph(), &p.values()).unwrap(),
            huge,
        );
        assert!(compiled == interpreted, "depth {depth}, cube {c}");
        compiled
    };
    assert!(cube != sphere);
    // Recursing, every instance is "too small": the S-node takes its first terminal branch,
    // the slab, at the root.
    assert!(at(3.0, 0.0) == cube, "not the slab");
    // Where the S-node chooses an end itself, that end stays.
    assert!(at(0.0, 0.0) == sphere, "not the sphere");
    assert!(at(0.0, 1.0) == cube, "not the slab");
    // Off, the recursion runs to its spheres: neither picture.
    let full = mask(&TwoEnds::new().build().unwrap(), 0.0);
    assert!(full != cube && full != sphere);
}

#[test]
fn a_repeat_is_a_loop_that_level_of_detail_leaves_whole() {
    let m = nlcsg::models::find("fence").unwrap();
    let model = Interpreter::new(&(m.graph)(), &(m.graph)().defaults()).unwrap();
    let scene = (m.scene)();
    let off = render(&model, &scene, &settings(64, 48, 0.0)).unwrap();
    let on = render(&model, &scene, &settings(64, 48, 1e6)).unwrap();
    assert_eq!(on.stats.traversal.lod_cuts, 0);
    assert!(off.film.to_rgb8() == on.film.to_rgb8());
}

pl_system! {
    /// A row of clusters going into the distance: each a union of balls, and small on screen
    /// one ball inside the cluster's box, coloured per instance in both. `only` 1 draws the
    /// full bodies alone, 2 the coarse ones alone, else a `detail` node chooses.
    pub system Clusters {
        param count = 12;
        param only = 0;
        root row;
        node row = repeat i in 0..count {
            transform [translate(0, 0, -2.5 * i)]
                -> material { color: (0.3 + 0.6 * hash(1), 0.4, 0.2) } -> cluster
        };
        node cluster = if only == 1 { balls } else if only == 2 { ball } else {
            detail { balls } else { ball }
        };
        node balls = repeat j in 0..12 {
            transform [rotate(y: 30 * j), rotate(z: 15 * j), translate(0.6, 0, 0)] -> sphere(0.4)
        };
        node ball = transform [translate(0, 0.33, -0.3)] -> sphere(0.7);
    }

    /// A recursion through a `detail` node's full body: level of detail would end it on
    /// screen, but the build walks it to the end, and it has none.
    pub system Endless {
        root t;
        node t = detail {
            union { sphere(1), transform [translate(0, 1.5, 0), scale(0.5)] -> t }
        } else {
            sphere(1)
        };
    }

    /// A coarse body that does not fit in its full body's box.
    pub system Misfit {
        root a;
        node a = detail { sphere(1) } else { transform [translate(0.5, 0, 0)] -> sphere(1) };
    }
}

/// The clusters' row from beside its first, shaded, at level of detail `lod`.
fn clusters(m: &dyn Model, lod: f64) -> RenderOutput {
    let camera = nlcsg::camera::Camera {
        position: nlcsg::glam::DVec3::new(2.5, 1.5, 3.0),
        look_at: nlcsg::glam::DVec3::new(0.0, 0.0, -12.0),
        up: nlcsg::glam::DVec3::Y,
        fov_degrees: 50.0,
    };
    let s = RenderSettings {
        count: true,
        ..settings(64, 48, lod)
    };
    render(m, &Scene::studio(camera, -1.0), &s).unwrap()
}

#[test]
fn a_detail_node_is_its_full_body_unless_level_of_detail_finds_it_small() {
    let model = Clusters::new().build().unwrap();
    let full = clusters(&Clusters::new().only(1.0).build().unwrap(), 0.0);
    let coarse = clusters(&Clusters::new().only(2.0).build().unwrap(), 0.0);
    // Off, the full bodies, and nothing cut.
    let off = clusters(&model, 0.0);
    assert!(off.film.to_rgb8() == full.film.to_rgb8());
    assert_eq!(off.stats.traversal.lod_cuts, 0);
    // Whatever their size, every cluster is the coarse ball.
    let all = clusters(&model, 1e9);
    assert!(all.film.to_rgb8() == coarse.film.to_rgb8());
    assert!(full.film.to_rgb8() != coarse.film.to_rgb8());
    // At a few pixels the far clusters are balls and the near ones whole: a picture between.
    let some = clusters(&model, 8.0);
    let (near, far) = (differing(&some, &full), differing(&some, &coarse));
    assert!(some.stats.traversal.lod_cuts > 0);
    assert!(near > 0.0 && far > 0.0, "{near} {far}");
    assert!(
        some.stats.traversal.node_visits < off.stats.traversal.node_visits,
        "{:?}",
        some.stats.traversal
    );
    // Compiled and interpreted alike, for any thread count.
    let interpreted = Interpreter::new(&Clusters::graph(), &Clusters::new().values()).unwrap();
    for threads in [1, 2] {
        let lod = 8.0;
        let s = RenderSettings {
            threads: Some(threads),
            count: true,
            ..settings(64, 48, lod)
        };
        let scene = Scene::framing(&model.bounds());
        let a = render(&model, &scene, &s).unwrap();
        let b = render(&interpreted, &scene, &s).unwrap();
        assert!(a.film.to_rgb8() == b.film.to_rgb8());
        assert_eq!(a.stats.traversal, b.stats.traversal);
    }
    assert!(some.film.to_rgb8() == clusters(&interpreted, 8.0).film.to_rgb8());
}

#[test]
fn a_coarse_body_outside_its_full_bodys_box_is_an_error() {
    let Err(e) = Misfit::new().build() else {
        panic!("a misfit coarse body was accepted")
    };
    let e = e.to_string();
    assert!(
        e.contains("node `a`") && e.contains("coarse body") && e.contains("0.500 outside"),
        "{e}"
    );
}

/// The built-in palm's fronds are `detail` nodes: small on screen, two flat strips along the
/// frond's arc. Every frond drawn so covers about what the fronds do, compiled and interpreted
/// alike, and the grove (the palm used as a node) draws them so too.
#[test]
fn the_palms_fronds_are_drawn_coarse_where_small_compiled_and_interpreted_alike() {
    let coverage = |film: &[u8]| film.chunks(3).map(|p| p[0] as f64 / 255.0).sum::<f64>();
    for name in ["palm", "palms"] {
        let m = nlcsg::models::find(name).unwrap();
        let compiled = (m.compiled)(&[], Default::default()).unwrap();
        let interpreted = Interpreter::new(&(m.graph)(), &(m.graph)().defaults()).unwrap();
        let scene = (m.scene)();
        let at = |model: &dyn Model, lod: f64, aov: Aov| {
            let s = RenderSettings {
                aov,
                count: true,
                ..settings(64, 48, lod)
            };
            render(model, &scene, &s).unwrap()
        };
        let (a, b) = (
            at(&*compiled, 1e9, Aov::Shaded),
            at(&interpreted, 1e9, Aov::Shaded),
        );
        assert!(a.stats.traversal.lod_cuts > 0, "{name}");
        assert!(a.film.to_rgb8() == b.film.to_rgb8(), "{name}");
        assert_eq!(a.stats.traversal, b.stats.traversal, "{name}");
        let full = coverage(&at(&*compiled, 0.0, Aov::Mask).film.to_rgb8());
        let coarse = coverage(&at(&*compiled, 1e9, Aov::Mask).film.to_rgb8());
        assert!(
            coarse != full && (0.7..1.3).contains(&(coarse / full)),
            "{name}: {coarse} against {full}"
        );
    }
}

#[test]
fn a_recursion_through_a_detail_node_that_never_ends_is_an_error() {
    let Err(e) = Endless::new().build() else {
        panic!("an endless recursion was accepted")
    };
    let e = e.to_string();
    assert!(
        e.contains("node `t`") && e.contains("recurses forever"),
        "{e}"
    );
}
