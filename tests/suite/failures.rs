//! Failures found by a bad-input and accuracy campaign, each with the test that failed before
//! it was fixed, named for what it guards.

use nlcsg::model::Model;
use nlcsg::prepared::Options;
use nlcsg::refine::Refine;
use nlcsg::render::{render, RenderSettings};

/// Share of pixels whose colour differs in some channel by more than 3/255, and the largest
/// difference.
fn differing(a: &[u8], b: &[u8]) -> (f64, u8) {
    let mut n = 0;
    let mut worst = 0u8;
    for (p, q) in a.chunks(3).zip(b.chunks(3)) {
        let d = p
            .iter()
            .zip(q)
            .map(|(x, y)| x.abs_diff(*y))
            .max()
            .unwrap_or(0);
        worst = worst.max(d);
        n += (d > 3) as usize;
    }
    (n as f64 / (a.len() / 3) as f64, worst)
}

fn built_in(name: &str, overrides: &[(&str, f64)], epsilon: f64) -> Box<dyn Model + Send + Sync> {
    let m = nlcsg::models::find(name).unwrap();
    let overrides: Vec<(String, f64)> =
        overrides.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    let options = Options {
        refine: Refine {
            epsilon,
            ..Refine::default()
        },
        ..Options::default()
    };
    (m.compiled)(&overrides, options).unwrap()
}

/// The nonlinear models at the default ε against converged renders (ε 1e-12, or 1e-8 where
/// finer ones reach the point cap): before the fix, shadow rays from curved hits started
/// inside their own surface, and 9.9% (Figure 6), 3.3% (twig), 3.7% (twisted column) of the
/// pixels came out darker.
#[test]
fn shadows_at_the_default_epsilon_match_a_converged_render() {
    // 4 800 pixels: the bound (0.5%) is 24 of them, the bug's smallest share (3.3%) 158.
    let settings = RenderSettings {
        width: 80,
        height: 60,
        spp: 1,
        progress: false,
        ..RenderSettings::default()
    };
    type Case<'a> = (&'a str, &'a [(&'a str, f64)], f64);
    let cases: [Case; 4] = [
        ("sierpinski", &[("taper_all", 0.5)], 1e-12),
        ("sierpinski", &[("depth", 4.0), ("taper", 0.4)], 1e-12),
        ("twig", &[], 1e-8),
        ("twisted_column", &[], 1e-8),
    ];
    for (name, overrides, fine) in cases {
        let scene = (nlcsg::models::find(name).unwrap().scene)();
        let default = render(
            &*built_in(name, overrides, Refine::default().epsilon),
            &scene,
            &settings,
        )
        .unwrap()
        .film
        .to_rgb8();
        let converged = render(&*built_in(name, overrides, fine), &scene, &settings)
            .unwrap()
            .film
            .to_rgb8();
        let (share, worst) = differing(&default, &converged);
        assert!(
            share <= 0.005,
            "{name} {overrides:?}: {:.2}% of pixels differ (by up to {worst}/255)",
            share * 100.0
        );
    }
}

/// Menger at depth 33 ran past 60 s and the Sierpinski tetrahedron from depth 64 hung: below
/// f64 precision boxes stop culling. Such depths are now a clear error when the model is built;
/// the deepest depths that f64 resolves still build.
#[test]
fn recursion_below_f64_precision_is_a_clear_error_not_a_hang() {
    let build = |name: &str, depth: f64| {
        let m = nlcsg::models::find(name).unwrap();
        nlcsg::Interpreter::with_overrides(&(m.graph)(), &[("depth".into(), depth)])
    };
    for (name, depth) in [("menger", 33.0), ("menger", 30.0), ("sierpinski", 64.0)] {
        let e = build(name, depth).unwrap_err().to_string();
        assert!(
            e.contains("too deep") && e.contains(&format!("depth = {depth}")),
            "{name} {depth}: {e}"
        );
    }
    for (name, depth) in [("menger", 29.0), ("sierpinski", 46.0)] {
        assert!(build(name, depth).is_ok(), "{name} at depth {depth}");
    }
}

/// `--width 32768 --height 32768` aborted on allocation and `--threads 10000` ran past 60 s
/// on a 32 × 24 picture: both are now clear errors; many threads on a small picture start no
/// more threads than it has tiles.
#[test]
fn absurd_sizes_and_thread_counts_are_errors() {
    let model = built_in("menger", &[("depth", 1.0)], 1e-5);
    let scene = nlcsg::models::menger::scene();
    let settings = |w: u32, h: u32, threads: usize| RenderSettings {
        width: w,
        height: h,
        spp: 1,
        threads: Some(threads),
        progress: false,
        ..RenderSettings::default()
    };
    let e = render(&*model, &scene, &settings(32768, 32768, 1))
        .unwrap_err()
        .to_string();
    assert!(e.contains("134217728"), "{e}");
    let e = render(&*model, &scene, &settings(32, 24, 10_000))
        .unwrap_err()
        .to_string();
    assert!(e.contains("1024"), "{e}");
    // Each says which setting it is about, for a caller to match.
    let refined = |refine| RenderSettings {
        refine: Some(refine),
        ..settings(32, 24, 1)
    };
    for (s, which) in [
        (settings(32768, 32768, 1), "size"),
        (settings(0, 24, 1), "size"),
        (settings(32, 24, 0), "threads"),
        (
            RenderSettings {
                spp: 0,
                ..settings(32, 24, 1)
            },
            "spp",
        ),
        (
            RenderSettings {
                lod: f64::NAN,
                ..settings(32, 24, 1)
            },
            "lod",
        ),
        (
            refined(Refine {
                epsilon: f64::NAN,
                ..Refine::default()
            }),
            "epsilon",
        ),
        (
            refined(Refine {
                epsilon: -1e-5,
                ..Refine::default()
            }),
            "epsilon",
        ),
        (
            refined(Refine {
                max_points: 0,
                ..Refine::default()
            }),
            "max_points",
        ),
        (
            refined(Refine {
                max_rounds: u32::MAX,
                ..Refine::default()
            }),
            "max_rounds",
        ),
    ] {
        match render(&*model, &scene, &s) {
            Err(nlcsg::Error::Setting { setting, .. }) => assert_eq!(setting, which),
            other => panic!("{which}: {:?}", other.err()),
        }
    }
    // A model built to refine with a NaN ε is refused too, when it is rendered.
    let nan = built_in("menger", &[("depth", 1.0)], f64::NAN);
    match render(&*nan, &scene, &settings(32, 24, 1)) {
        Err(nlcsg::Error::Setting { setting, .. }) => assert_eq!(setting, "epsilon"),
        other => panic!("a NaN ε: {:?}", other.err()),
    }
    let start = std::time::Instant::now();
    let out = render(&*model, &scene, &settings(32, 24, 1000)).unwrap();
    assert_eq!(out.film.width, 32);
    // Not a timing assertion on speed: a hang guard far above the expected milliseconds.
    assert!(
        start.elapsed().as_secs() < 30,
        "1000 threads on 32 × 24 took {:?}",
        start.elapsed()
    );
}

nlcsg::pl_system! {
    /// Profiles that are valid where the object is, and not at y = 0.
    pub system Raised {
        param lift = 1;
        root a;
        node a = union {
            transform [taper(y: y - 0.5)] -> box(-0.5, lift, -0.5, 0.5, lift + 1, 0.5),
            transform [translate(3, 0, 0), taper(y: sqrt(y))] -> box(-0.5, lift, -0.5, 0.5, lift + 1, 0.5),
            transform [translate(6, 0, 0), twist(y: ln(y))] -> box(-0.5, lift, -0.5, 0.5, lift + 1, 0.5),
        };
    }
}

/// `taper(y: y - 0.5)`, `sqrt(y)` and `twist(y: ln(y))` on an object at y in [1, 2] were
/// refused at compile time (the check read y as 0). They compile, render, and are judged over
/// the object's extent when the model is built: lowered to y in [0, 1], the taper's radius
/// reaches 0 there, which is an error naming the node.
#[test]
fn profiles_are_judged_over_the_objects_extent_not_at_zero() {
    let model = Raised::new().build().unwrap();
    let ray = nlcsg::Ray::new(
        nlcsg::glam::DVec3::new(0.0, 1.5, 9.0),
        nlcsg::glam::DVec3::new(0.0, 0.0, -1.0),
    );
    let hit = model.intersect(&ray, 0.0, f64::INFINITY, &mut model.scratch());
    // At y = 1.5 the first taper's radius is 1: the box face at z = 0.5 stays at 0.5.
    let t = hit.expect("the tapered box is hit").t;
    assert!((t - 8.5).abs() < 1e-4, "t = {t}");
    // Named by the node written in the file (the error keeps the inline node's own name,
    // `a.0`, to find its place).
    let e = Raised::new().lift(0.0).build().unwrap_err();
    assert_eq!(e.node(), Some("a.0"));
    let e = e.to_string();
    assert!(e.contains("node `a`:") && e.contains("lift = 0"), "{e}");
}

/// An acyclic chain of 2000 transform nodes was refused as "does not terminate" (the 512-node
/// depth limit is for recursion): without cycles every path ends, and it builds and renders.
#[test]
fn a_long_acyclic_chain_builds_and_renders() {
    use nlcsg::builder::*;
    use nlcsg::expr::Expr;
    let mut b = GraphBuilder::new("chain");
    let mut node = b.anon(sphere(1.0));
    for _ in 0..2000 {
        node = b.anon(transform([translate(0.001, 0.0, 0.0)], node));
    }
    let g = b.finish(node).unwrap();
    let model = nlcsg::Interpreter::new(&g, &[]).unwrap();
    let ray = nlcsg::Ray::new(
        nlcsg::glam::DVec3::new(2.0, 0.0, 9.0),
        nlcsg::glam::DVec3::new(0.0, 0.0, -1.0),
    );
    // 2000 levels of recursion want a deep stack (the renderer's threads have one sized for
    // `DEPTH_LIMIT` levels; a debug build's frames are larger).
    let (hit, cx) = std::thread::scope(|s| {
        std::thread::Builder::new()
            .stack_size(256 << 20)
            .spawn_scoped(s, || {
                let mut cx = model.scratch();
                (model.intersect(&ray, 0.0, f64::INFINITY, &mut cx), cx)
            })
            .unwrap()
            .join()
            .unwrap()
    });
    let hit = hit.expect("a hit");
    // The sphere moved by 2 along x: the ray through x = 2 meets it head on at z = 1.
    assert!((hit.t - 8.0).abs() < 1e-9, "t = {}", hit.t);
    assert_eq!(cx.stats.recursion_cutoffs, 0);
    // A cycle still has its limit, named as one.
    let mut b = GraphBuilder::new("runaway");
    let d = b.param("d", 0.0);
    let top = b.declare("top");
    let leaf = b.anon(sphere(1.0));
    let down = b.anon(calc([(d, Expr::from(d) + 1.0)], top));
    let scaled = b.anon(transform([scale(0.9)], down));
    b.define(top, select(Expr::from(d).lt(600.0), scaled, leaf));
    let g = b.finish(top).unwrap();
    let e = nlcsg::Interpreter::new(&g, &[0.0]).unwrap_err().to_string();
    assert!(e.contains("deeper than 512"), "{e}");
}

nlcsg::pl_system! {
    /// A bend of 4.4 rad (more than π): its inverse has a branch cut the rays can cross.
    pub system FarBend {
        root a;
        node a = transform [bend(y, rate: 2.0, centre: 0.2, region: (-1, 1.2))]
            -> box(-0.15, -1.5, -0.15, 0.15, 1.5, 0.15);
    }
}

fn options(strategy: nlcsg::refine::Strategy, epsilon: f64) -> Options {
    Options {
        refine: Refine {
            epsilon,
            strategy,
            ..Refine::default()
        },
        ..Options::default()
    }
}

/// This ray misses the bent box (its implicit function stays ≥ 0.022 along it), but every
/// strategy at every ε reported a hit at t = 3.691634: there the inverse jumps across the
/// bend's branch cut and the chord across the jump passes through the box. A segment that
/// does not converge is a gap now, not a chord.
#[test]
fn a_chord_across_a_bends_branch_cut_gives_no_hit() {
    use nlcsg::refine::Strategy;
    use nlcsg::system::System;
    let ray = nlcsg::Ray::new(
        nlcsg::glam::DVec3::new(-2.0154929175573284, 1.7081935725016213, -1.6559905399099346),
        nlcsg::glam::DVec3::new(
            0.534_857_461_280_174_1,
            -0.37327124746163065,
            0.758_021_155_332_333_3,
        ),
    );
    for strategy in [Strategy::UpFront, Strategy::Lazy] {
        for epsilon in [1e-5, 1e-7, 1e-9] {
            let o = options(strategy, epsilon);
            let compiled = FarBend::new().build_with(o).unwrap();
            let interpreted = nlcsg::Interpreter::with_options(&FarBend::graph(), &[], o).unwrap();
            for m in [&compiled as &dyn Model, &interpreted] {
                let hit = m.intersect(&ray, 0.0, f64::INFINITY, &mut m.scratch());
                assert!(hit.is_none(), "{strategy:?} at {epsilon}: {hit:?}");
            }
        }
    }
}

nlcsg::pl_system! {
    /// A fast twist: at a fine ε its rays reach the point cap.
    pub system FastTwist {
        root a;
        node a = transform [twist(y: 30 * y)] -> box(-0.4, 0, -0.4, 0.4, 1, 0.4);
    }
}

/// Up front at ε = 1e-9 with a small point cap, a capped curve gave a hit 0.0127 outside the
/// object. Every hit must lie on the twisted box (its exact inverse image on the box's
/// surface), capped or not.
#[test]
fn a_capped_curve_never_gives_a_hit_off_the_object() {
    use nlcsg::refine::Strategy;
    let twist = |p: nlcsg::glam::DVec3| {
        // The twist's inverse: rotate (z, x) back by 30 y about the y axis.
        let (s, c) = (-30.0 * p.y).sin_cos();
        nlcsg::glam::DVec3::new(c * p.x + s * p.z, p.y, -s * p.x + c * p.z)
    };
    let mut rng = 5u64;
    let mut next = || {
        rng = nlcsg::expr::mix64(rng.wrapping_add(0x9e37_79b9_7f4a_7c15));
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    for strategy in [Strategy::UpFront, Strategy::Lazy] {
        let mut o = options(strategy, 1e-9);
        // Small enough that both strategies reach it (lazy refines only near the box).
        o.refine.max_points = if strategy == Strategy::Lazy { 24 } else { 200 };
        let model = FastTwist::new().build_with(o).unwrap();
        let mut cx = model.scratch();
        let (mut hits, mut worst) = (0, 0.0f64);
        for _ in 0..3000 {
            let origin = nlcsg::glam::DVec3::new(2.0 * next() - 1.0, 1.5, 3.0);
            let target = nlcsg::glam::DVec3::new(0.8 * next() - 0.4, next(), 0.8 * next() - 0.4);
            let ray = nlcsg::Ray::new(origin, target - origin);
            let Some(h) = model.intersect(&ray, 0.0, f64::INFINITY, &mut cx) else {
                continue;
            };
            hits += 1;
            let q = twist(ray.at(h.t));
            // Distance from the local point to the box's surface.
            let d = (q.x.abs() - 0.4)
                .max(q.z.abs() - 0.4)
                .max((q.y - 0.5).abs() - 0.5);
            worst = worst.max(d.abs());
        }
        assert!(
            cx.refine.capped > 0,
            "{strategy:?}: no curve reached the cap"
        );
        assert!(hits > 100, "{strategy:?}: only {hits} hits");
        assert!(worst < 1e-6, "{strategy:?}: a hit {worst} off the object");
    }
}

/// A cycle through an `if` whose condition is always true, in a model without parameters, said
/// "the same parameters ()"; it says what happens in words now.
#[test]
fn a_constant_cycle_without_parameters_is_named_in_words() {
    use nlcsg::builder::*;
    use nlcsg::expr::Expr;
    let mut b = GraphBuilder::new("forever");
    let top = b.declare("top");
    let leaf = b.anon(sphere(1.0));
    let down = b.anon(transform([scale(0.5)], top));
    b.define(top, select(Expr::Num(1.0), down, leaf));
    let g = b.finish(top).unwrap();
    let e = nlcsg::Interpreter::new(&g, &[]).unwrap_err().to_string();
    assert!(e.contains("no parameters") && !e.contains("()"), "{e}");
}

/// A picture of `model` in `scene` (small, one sample), and its statistics.
fn picture_of(
    model: &(dyn Model + Sync),
    scene: &nlcsg::scene::Scene,
) -> (Vec<u8>, nlcsg::render::RenderStats) {
    let settings = RenderSettings {
        width: 96,
        height: 72,
        spp: 1,
        threads: Some(2),
        ..RenderSettings::default()
    };
    let out = render(model, scene, &settings).unwrap();
    (out.film.to_rgb8(), out.stats)
}

#[test]
fn past_the_bounds_cache_cap_states_are_still_culled_checked_and_drawn_the_same() {
    // Twelve palms need more states than a cap of 500, and their fronds are curved. Past the
    // cap the build once kept no box at all: nothing below was culled (the twig at depth 10
    // took minutes), a curved T-node had no box to clip its rays to (an error), and arguments
    // went unchecked. Now every state is walked and bounded with its node's and its group's.
    let palms = nlcsg::models::find("palms").unwrap();
    let g = (palms.graph)();
    let values = g.values_with(&[("count".into(), 12.0)]).unwrap();
    let with_cap = |bounds_cap| nlcsg::prepared::Options {
        bounds_cap,
        ..Default::default()
    };
    let small = nlcsg::Interpreter::with_options(&g, &values, with_cap(500)).unwrap();
    let full = nlcsg::Interpreter::with_options(&g, &values, with_cap(1 << 20)).unwrap();
    let (ms, mf) = (small.memory(), full.memory());
    assert_eq!(ms.cache_entries, 500);
    assert_eq!(mf.past_cap_states, 0);
    assert!(ms.past_cap_states > 500, "{ms:?}");
    let scene = (palms.scene)();
    let (a, sa) = picture_of(&small, &scene);
    let (b, sb) = picture_of(&full, &scene);
    assert!(a == b, "past the cap the picture changed");
    assert!(sa.traversal.bounds_misses > 0 && sb.traversal.bounds_misses == 0);

    // The flag reaches the option, and a cap of 0 is refused with a message.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_nlcsg"))
        .args(["render", "palms", "--bounds-cap", "0", "-o", "/dev/null"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bounds cap is from 1"), "{err}");
}

nlcsg::pl_system! {
    /// A row of spheres shrinking as `n` grows: the radius is negative from n = 26 on.
    pub system Shrinking {
        param last = 20;
        param n = 0;
        root row;
        node row = if n < last {
            calc { n = n + 1 } -> union {
                sphere(1 - n / 25),
                transform [translate(1.5, 0, 0)] -> row,
            }
        } else {
            empty
        };
    }
}

#[test]
fn arguments_are_checked_past_the_bounds_cache_cap() {
    // With a cap of 5 the states with a negative radius are far past it; they were once built
    // without a check and silently dropped.
    let small = Options {
        bounds_cap: 5,
        ..Options::default()
    };
    let fine = Shrinking::new().last(24.0).build_with(small).unwrap();
    assert!(fine.memory().past_cap_states > 10);
    let e = Shrinking::new()
        .last(30.0)
        .build_with(small)
        .expect_err("a negative radius past the cap is an error")
        .to_string();
    assert!(e.contains("radius"), "{e}");
}

nlcsg::pl_system! {
    /// The twig of `examples/twig.rs`, smaller: every instance turned differently (`hash`), so
    /// every instance is a state of its own.
    pub system Twiglet {
        param depth = 6;
        root branch;
        node branch = if depth > 0 {
            calc { depth = depth - 1 } -> union {
                cone(0, 0.07, 1, 0.05),
                transform [translate(0, 1, 0), rotate(y: 100 * hash(1)), rotate(z: 34 + 12 * hash(2)), scale(0.74)] -> branch,
                transform [translate(0, 1, 0), rotate(y: 120 + 100 * hash(3)), rotate(z: 34), scale(0.7)] -> branch,
                transform [translate(0, 0.92, 0), rotate(y: 240 + 80 * hash(4)), rotate(z: 27), scale(0.64)] -> branch,
            }
        } else {
            transform [scale(1, 0.4, 1)] -> sphere(0.22)
        };
    }
}

#[test]
fn past_the_bounds_cache_cap_a_hash_varied_recursion_is_culled_level_by_level() {
    // `examples/twig.rs` at depth 10 has more states than the default cap; past it nothing
    // was culled and the render took minutes at 48 × 36. Its states past the cap differ only in
    // their instance, so each level's are bounded together (a group): culling stays close to
    // what the full cache gives, and the picture is the same.
    let small = Options {
        bounds_cap: 300,
        ..Options::default()
    };
    let capped = Twiglet::new().build_with(small).unwrap();
    let full = Twiglet::new().build().unwrap();
    assert!(capped.memory().past_cap_states > 1000);
    let camera = nlcsg::camera::Camera {
        position: nlcsg::glam::DVec3::new(0.5, 1.7, 5.6),
        look_at: nlcsg::glam::DVec3::new(0.0, 1.45, 0.0),
        up: nlcsg::glam::DVec3::Y,
        fov_degrees: 42.0,
    };
    let scene = nlcsg::scene::Scene::studio(camera, 0.0);
    let (a, sa) = picture_of(&capped, &scene);
    let (b, sb) = picture_of(&full, &scene);
    assert!(a == b, "past the cap the picture changed");
    let lit = b.chunks(3).filter(|p| p.iter().any(|c| *c > 40)).count();
    assert!(lit > b.len() / 3 / 4, "only {lit} lit pixels");
    // Culled level by level: per ray, less than 1.5 times the boxes and primitives tested
    // with everything cached.
    let per_ray = |s: &nlcsg::render::RenderStats| {
        let t = &s.traversal;
        [t.box_tests, t.primitive_tests].map(|n| n as f64 / t.rays as f64)
    };
    let (capped_work, full_work) = (per_ray(&sa), per_ray(&sb));
    for (what, (c, f)) in ["box tests", "primitive tests"]
        .iter()
        .zip(capped_work.iter().zip(&full_work))
    {
        assert!(*c < 1.5 * f, "{c} {what} per ray against {f}");
    }

    // A model with more states than the walk goes past the cap (16 times the cap, at least
    // 65 536) is an error that says so and how to raise the cap, not a render that never ends.
    let e = Twiglet::new()
        .depth(10.0)
        .build_with(small)
        .expect_err("too many states")
        .to_string();
    assert!(e.contains("more than") && e.contains("--bounds-cap"), "{e}");
    let enough = Options {
        bounds_cap: 1 << 18,
        ..Options::default()
    };
    assert!(Twiglet::new().depth(10.0).build_with(enough).is_ok());
}

/// An upright palm (`lean = 0`: no bend) has its crown on its trunk's top. It was placed by the
/// bend's rigid motion written as `sin(lean h) / (lean + 1e-12)`, which is 0, not `h`, at
/// `lean = 0`: the crown lay on the ground at the trunk's foot.
#[test]
fn an_upright_palm_keeps_its_crown_on_top() {
    use nlcsg::glam::DVec3;
    let palm = nlcsg::models::plants::Palm::new()
        .lean(0.0)
        .build()
        .unwrap();
    let mut cx = palm.scratch();
    let across = |y: f64, cx: &mut _| {
        let ray = nlcsg::Ray::new(DVec3::new(10.0, y, 0.0), DVec3::new(-1.0, 0.0, 0.0));
        palm.intersect(&ray, 0.0, f64::INFINITY, cx).map(|h| h.t)
    };
    // Just above the trunk's top (height 5): the crown's core is there.
    let top = across(5.05, &mut cx);
    assert!(
        top.is_some_and(|t| t > 9.0 && t < 10.0),
        "above the trunk: {top:?}"
    );
    // Near the ground only the trunk (radius about 0.2) is hit, no frond.
    let low = across(0.3, &mut cx).expect("the trunk is hit");
    assert!(
        low > 9.7,
        "near the ground something sticks out to x = {}",
        10.0 - low
    );
}

nlcsg::pl_system! {
    /// A recursion of `n` levels, four nodes each (the S-node, the C-node, the union, the
    /// T-node): compiled code's frames on a path as long as a path may be.
    pub system LongRecursion {
        param n = 2047;
        root r;
        node r = if n > 0 {
            calc { n = n - 1 } -> union {
                box(-0.5, -0.5, -0.5, 0.5, 0.5, 0.5),
                transform [translate(0, 1e-4, 0)] -> r,
            }
        } else {
            sphere(0.6)
        };
    }
}

/// A model of one chain: `top` (a twist, a taper or nothing) over `links` links of `link`,
/// each naming the next as `NEXT`, ending in a box.
fn chain_text(top: &str, link: &str, links: usize) -> String {
    let mut t = String::from("system Chain {\n    root top;\n");
    t += &format!("    node top = {top} n0;\n");
    for i in 0..links {
        t += &format!(
            "    node n{i} = {};\n",
            link.replace("NEXT", &format!("n{}", i + 1))
        );
    }
    t += &format!("    node n{links} = box(-0.5, -0.5, -0.5, 0.5, 0.5, 0.5);\n}}\n");
    t
}

/// A path through 10 000 chained nodes (or 11 000 C-nodes, or 120 nodes of 90 inline C-nodes
/// each) overflowed the bounds walk's stack and aborted the process, `nlcsg serve` with it.
/// A path may pass `DEPTH_LIMIT` nodes now, and the threads that walk paths have the stack for
/// it: a chain that long builds and renders, with straight, curved and tapered rays, spans
/// and shadow rays, on the renderer's threads; one node more is a typed error naming the limit.
#[test]
fn paths_up_to_the_depth_limit_render_and_longer_ones_are_refused() {
    use nlcsg::graph::depth::DEPTH_LIMIT;
    let limit = DEPTH_LIMIT as usize;
    let settings = RenderSettings {
        width: 4,
        height: 3,
        spp: 1,
        threads: Some(2),
        progress: false,
        ..RenderSettings::default()
    };
    // (top, link, nodes on the longest path besides the links: the box, the T-node on top if
    // any, and where the last link's other child is deeper than the box, that child's)
    let cases = [
        (
            "",
            "union { NEXT, transform [translate(0.6, 0, 0)] -> sphere(0.1) }",
            2,
        ),
        ("", "calc { d = 1 } -> NEXT", 1),
        (
            "transform [twist(y: 0.8 * y)] ->",
            "transform [translate(0, 1e-5, 0)] -> NEXT",
            2,
        ),
        (
            "transform [taper(y: 1 - 0.2 * y)] ->",
            "union { sphere(0.02), NEXT }",
            2,
        ),
        (
            "transform [bend(y, rate: 0.3, centre: 0, region: (-1, 1))] ->",
            "intersection { sphere(10), NEXT }",
            2,
        ),
    ];
    let with_d = |text: String| text.replace("system Chain {", "system Chain {\n    param d = 0;");
    for (k, (top, link, others)) in cases.into_iter().enumerate() {
        let text = with_d(chain_text(top, link, limit - others));
        let (file, _) = nlcsg::model_file::check(&text, None).unwrap_or_else(|e| panic!("{e:?}"));
        let model = nlcsg::Interpreter::new(&file.graph, &file.graph.defaults())
            .unwrap_or_else(|e| panic!("{link}: {e}"));
        let scene = nlcsg::scene::Scene::framing(&model.bounds());
        // Shaded (shadow rays from every hit), and its coverage: the chain is in the picture.
        let shaded = render(&model, &scene, &settings).unwrap();
        assert_eq!(shaded.stats.traversal.recursion_cutoffs, 0, "{link}");
        let mask = RenderSettings {
            aov: nlcsg::render::Aov::Mask,
            ..settings.clone()
        };
        let mask = render(&model, &scene, &mask).unwrap().film.to_rgb8();
        assert!(mask.iter().any(|&c| c > 0), "{link}: nothing hit");
        if k > 0 {
            continue;
        }
        // One node more (the walk that refuses it is the same for every kind).
        let text = with_d(chain_text(top, link, limit - others + 1));
        let (file, _) = nlcsg::model_file::check(&text, None).unwrap_or_else(|e| panic!("{e:?}"));
        match nlcsg::Interpreter::new(&file.graph, &file.graph.defaults()) {
            Err(e @ nlcsg::Error::TooDeep { .. }) => {
                let m = e.to_string();
                assert!(m.contains(&format!("more than {DEPTH_LIMIT} nodes")), "{m}");
            }
            other => panic!("{link}: expected a depth error, got {:?}", other.err()),
        }
    }
    // A recursion as deep, compiled and interpreted (with the limit as its depth limit; one
    // level more is past it).
    use nlcsg::system::System;
    let options = Options {
        max_depth: DEPTH_LIMIT,
        ..Options::default()
    };
    let compiled = LongRecursion::new().build_with(options).unwrap();
    let graph = LongRecursion::graph();
    let interpreted = nlcsg::Interpreter::with_options(&graph, &graph.defaults(), options).unwrap();
    let scene = nlcsg::scene::Scene::framing(&compiled.bounds());
    let a = render(&compiled, &scene, &settings).unwrap();
    let b = render(&interpreted, &scene, &settings).unwrap();
    assert!(a.film == b.film && a.stats.traversal.recursion_cutoffs == 0);
    let deeper = LongRecursion::new().n(2048.0).build_with(options);
    assert!(
        matches!(deeper, Err(nlcsg::Error::NonTerminating { .. })),
        "{:?}",
        deeper.err()
    );
    let too_deep = Options {
        max_depth: DEPTH_LIMIT + 1,
        ..options
    };
    let e = LongRecursion::new()
        .build_with(too_deep)
        .unwrap_err()
        .to_string();
    assert!(e.contains(&format!("more than the {DEPTH_LIMIT}")), "{e}");
}

/// A union of 50 000 spheres rendered in 64 s at 64 × 48, of 20 000 in 1.5 s: past the bounds
/// cache's cap the union's own state was left out, so every ray looked its 50 000 children up
/// by key. Now each node's first state is cached whatever the cap (at most as many more as
/// the graph has nodes): a wide union past the cap renders with no lookups and the same
/// picture, and a state-hungry model still stays within cap + nodes.
#[test]
fn past_the_cap_a_wide_union_keeps_its_children_and_is_not_looked_up_per_ray() {
    use nlcsg::builder::*;
    let mut b = GraphBuilder::new("wide");
    let mut rng = 7u64;
    let mut next = || {
        rng = nlcsg::expr::mix64(rng.wrapping_add(0x9e37_79b9_7f4a_7c15));
        (rng >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let children: Vec<_> = (0..2000)
        .map(|_| {
            let ball = b.anon(sphere(0.02));
            b.anon(transform([translate(next(), next(), next())], ball))
        })
        .collect();
    let root = b.anon(union(children));
    let g = b.finish(root).unwrap();
    let with_cap = |bounds_cap| Options {
        bounds_cap,
        ..Options::default()
    };
    let small = nlcsg::Interpreter::with_options(&g, &[], with_cap(100)).unwrap();
    let full = nlcsg::Interpreter::with_options(&g, &[], with_cap(1 << 20)).unwrap();
    assert_eq!(small.memory().past_cap_states, 0, "{:?}", small.memory());
    assert!(small.memory().cache_entries <= 100 + g.nodes.len());
    let scene = nlcsg::scene::Scene::framing(&full.bounds());
    let (a, sa) = picture_of(&small, &scene);
    let (b, sb) = picture_of(&full, &scene);
    assert!(a == b, "past the cap the picture changed");
    assert_eq!(
        (sa.traversal.bounds_misses, sb.traversal.bounds_misses),
        (0, 0)
    );
    // A model of many states per node (palms, each by `hash`) still keeps to the cap, but for
    // each node's first state.
    let palms = nlcsg::models::find("palms").unwrap();
    let g = (palms.graph)();
    let values = g.values_with(&[("count".into(), 12.0)]).unwrap();
    let m = nlcsg::Interpreter::with_options(&g, &values, with_cap(500)).unwrap();
    let mem = m.memory();
    assert!(
        mem.past_cap_states > 0 && mem.cache_entries <= 500 + g.nodes.len(),
        "{mem:?}"
    );
}
