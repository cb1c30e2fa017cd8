//! Nonlinear T-nodes end to end: the strategies against each other and against a much finer
//! reference, bounds of transformed primitives for random parameters, and bad input.

use crate::common::Rng;
use nlcsg::expr::Env;
use nlcsg::film::Film;
use nlcsg::glam::DVec3;
use nlcsg::graph::NodeKind;
use nlcsg::interpreter::Interpreter;
use nlcsg::model::Model;
use nlcsg::pl_system;
use nlcsg::prepared::{Options, Prepared};
use nlcsg::primitive::Shape;
use nlcsg::ray::Ray;
use nlcsg::refine::{Refine, Strategy};
use nlcsg::render::{render, Aov, RenderSettings};
use nlcsg::system::System;
use nlcsg::tube::{self, TubeStart};
use nlcsg::warp::Warp;

pl_system! {
    /// A twist inside a taper inside a bend: three nested curved rays.
    pub system Nested {
        param rate = 0.8;
        root bent;
        node bent = transform [bend(y, rate: rate, centre: 0, region: (0, 2))] -> tapered;
        node tapered = transform [taper(y: 1 - 0.3 * y)] -> twisted;
        node twisted = transform [twist(y: 1.5 * y)] -> box(-0.4, 0, -0.25, 0.4, 2, 0.25);
    }
}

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

fn nested_scene() -> nlcsg::scene::Scene {
    let mut scene = nlcsg::models::column::bent_scene();
    scene.camera.position = nlcsg::glam::DVec3::new(2.5, 1.6, 3.5);
    scene.camera.look_at = nlcsg::glam::DVec3::new(-0.3, 1.0, 0.0);
    scene
}

fn channel(model: &dyn Model, scene: &nlcsg::scene::Scene, aov: Aov, w: u32, h: u32) -> Film {
    let s = RenderSettings {
        width: w,
        height: h,
        spp: 1,
        aov,
        progress: false,
        ..RenderSettings::default()
    };
    render(model, scene, &s).unwrap().film
}

/// Compares two renders of the depth channel: pixels covered by one and not the other (the
/// silhouette may move by the refinement error), and the worst depth difference where both
/// are covered.
fn compare_depth(a: &Film, b: &Film) -> (usize, f32, usize) {
    let mut coverage_differs = 0;
    let mut worst = 0.0f32;
    let mut covered = 0;
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        match (p.x > 0.0, q.x > 0.0) {
            (true, true) => {
                covered += 1;
                worst = worst.max((p.x - q.x).abs());
            }
            (false, false) => {}
            _ => coverage_differs += 1,
        }
    }
    (coverage_differs, worst, covered)
}

/// The largest difference of two normal channels where the model is seen (depth > 0).
fn worst_normal(a: &Film, b: &Film, depth: &Film) -> f32 {
    a.pixels
        .iter()
        .zip(&b.pixels)
        .zip(&depth.pixels)
        .filter(|(_, d)| d.x > 0.0)
        .map(|((a, b), _)| (*a - *b).length())
        .fold(0.0f32, f32::max)
}

#[test]
fn nested_warps_match_a_reference_with_a_thousand_times_finer_epsilon() {
    let scene = nested_scene();
    let (w, h) = (48, 48);
    let reference = Nested::new()
        .build_with(options(Strategy::UpFront, 1e-8))
        .unwrap();
    let ref_depth = channel(&reference, &scene, Aov::Depth, w, h);
    let ref_normal = channel(&reference, &scene, Aov::Normal, w, h);
    for strategy in [Strategy::UpFront, Strategy::Lazy] {
        let model = Nested::new().build_with(options(strategy, 1e-5)).unwrap();
        let depth = channel(&model, &scene, Aov::Depth, w, h);
        let (differs, worst, covered) = compare_depth(&depth, &ref_depth);
        assert!(
            covered > 200,
            "{strategy:?}: only {covered} pixels show the model"
        );
        // ε = 1e-5 moves a hit by about ε over the map's stretch: far below 1e-3 in depth;
        // a silhouette pixel may flip where the true edge passes within ε of its centre.
        assert!(worst < 1e-3, "{strategy:?}: depth differs by {worst}");
        assert!(
            differs <= 2,
            "{strategy:?}: {differs} pixels change coverage"
        );
        let normal = channel(&model, &scene, Aov::Normal, w, h);
        let worst_normal = worst_normal(&normal, &ref_normal, &depth);
        assert!(
            worst_normal < 2e-3,
            "{strategy:?}: normals differ by {worst_normal}"
        );
    }
    // A coarse ε is visibly wrong, so the comparison above can fail.
    let coarse = Nested::new()
        .build_with(options(Strategy::UpFront, 3e-2))
        .unwrap();
    let (_, worst, _) = compare_depth(&channel(&coarse, &scene, Aov::Depth, w, h), &ref_depth);
    assert!(worst > 3e-3, "a coarse ε changed depth by only {worst}");
}

#[test]
fn lazy_and_up_front_refinement_render_the_same_tapered_sierpinski() {
    let scene = nlcsg::models::sierpinski::scene();
    let overrides = [("depth".to_string(), 3.0), ("taper_all".to_string(), 0.5)];
    let values = nlcsg::models::sierpinski::graph()
        .values_with(&overrides)
        .unwrap();
    let g = nlcsg::models::sierpinski::graph();
    // The general curved path, both ways (a linear taper is otherwise traced in closed form).
    let general = |strategy| {
        let mut o = options(strategy, 1e-5);
        o.refine.exact_tapers = false;
        o
    };
    let up = Interpreter::with_options(&g, &values, general(Strategy::UpFront)).unwrap();
    let lazy = Interpreter::with_options(&g, &values, general(Strategy::Lazy)).unwrap();
    let (a, b) = (
        channel(&up, &scene, Aov::Depth, 80, 60),
        channel(&lazy, &scene, Aov::Depth, 80, 60),
    );
    let (differs, worst, covered) = compare_depth(&a, &b);
    assert!(covered > 400, "only {covered} pixels show the model");
    assert!(
        differs <= 2 && worst < 1e-3,
        "{differs} pixels, depth {worst}"
    );
    // And the lazy one did less: fewer points evaluated per curved ray.
    let mut cu = up.scratch();
    let mut cl = lazy.scratch();
    let mut rng = Rng(4);
    for _ in 0..400 {
        let ray = rng.ray_at_origin(4.0, 1.0);
        assert_eq!(
            up.intersect(&ray, 0.0, f64::INFINITY, &mut cu).is_some(),
            lazy.intersect(&ray, 0.0, f64::INFINITY, &mut cl).is_some()
        );
    }
    assert!(
        cl.refine.evaluations * 4 < cu.refine.evaluations,
        "lazy {} against up front {}",
        cl.refine.evaluations,
        cu.refine.evaluations
    );
}

/// How curved rays are refined is a render's setting: a model built once renders, at another
/// ε, strategy or shortcut, what a model built with those settings renders, to the byte,
/// compiled and interpreted (the preview renders its kept models so).
#[test]
fn a_render_refines_as_its_settings_say_whatever_the_model_was_built_with() {
    let scene = nested_scene();
    let values = Nested::graph().values_with(&[]).unwrap();
    let mut up_front = options(Strategy::UpFront, 1e-3);
    up_front.refine.rigid_parts = false;
    let coarse = options(Strategy::Lazy, 0.02);
    for wanted in [up_front, coarse] {
        let settings = RenderSettings {
            width: 40,
            height: 30,
            spp: 1,
            progress: false,
            ..RenderSettings::default()
        };
        let built_so = Interpreter::with_options(&Nested::graph(), &values, wanted).unwrap();
        let want = render(&built_so, &scene, &settings).unwrap();
        let asked = RenderSettings {
            refine: Some(wanted.refine),
            ..settings.clone()
        };
        let interpreted =
            Interpreter::with_options(&Nested::graph(), &values, Options::default()).unwrap();
        let compiled = Nested::new().build().unwrap();
        for (mode, model) in [
            ("interpreted", &interpreted as &dyn Model),
            ("compiled", &compiled),
        ] {
            let got = render(model, &scene, &asked).unwrap();
            assert!(
                got.film.pixels == want.film.pixels,
                "{mode}, {:?}",
                wanted.refine
            );
            assert_eq!(
                got.stats.refine.evaluations, want.stats.refine.evaluations,
                "{mode}"
            );
        }
        // And the setting is not ignored: the default ε makes another picture.
        let default = render(&interpreted, &scene, &settings).unwrap();
        assert!(default.stats.refine.evaluations != want.stats.refine.evaluations);
    }
}

pl_system! {
    /// One T-node bending, twisting and tapering a box, every part a parameter.
    pub system Warped {
        param bend = 1;
        param twist = 2;
        param taper = 0.3;
        param lean = 0;
        root top;
        node top = transform [
            bend(y, rate: bend, centre: 0, region: (0, 1)),
            rotate(y: lean),
            twist(y: twist * y),
            taper(y: 1 - taper * y),
        ] -> union {
            box(-0.3, 0, -0.2, 0.3, 1, 0.2),
            transform [translate(0.1, 0.5, 0)] -> sphere(0.15),
            cylinder(0, 1, 0.12),
        };
    }
}

#[test]
fn transformed_primitives_stay_inside_their_bounds_for_random_parameters() {
    let mut rng = Rng(21);
    let g = Warped::graph();
    let top = g.root;
    let NodeKind::Transform { ops, child } = &g.node(top).kind else {
        panic!("the root is the T-node")
    };
    let NodeKind::Csg { children, .. } = &g.node(*child).kind else {
        panic!("its child is the union")
    };
    let mut checked = 0;
    for _ in 0..60 {
        // Bends up to 3 radians over the unit height, twists up to 4π.
        let sign = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
        let values = [
            sign * rng.range(0.05, 3.0),
            rng.range(-4.0, 4.0) * std::f64::consts::PI,
            rng.range(0.0, 0.6),
            rng.range(0.0, 90.0),
        ];
        let model = match Interpreter::new(&g, &values) {
            Ok(m) => m,
            // A bend this strong may fold the object over the bend axis: an error, not a hole.
            Err(e) => {
                let text = e.to_string();
                assert!(text.contains("`top`") && text.contains("bend"), "{text}");
                continue;
            }
        };
        let bounds = model.bounds();
        let warp = Warp::new(ops, Env::new(&values, 0)).unwrap();
        for &c in children {
            let (shape, map) = match &g.node(c).kind {
                NodeKind::Primitive { shape, args } => (
                    Shape::from_args(
                        *shape,
                        &args
                            .iter()
                            .map(|a| a.eval(&Env::new(&values, 0)))
                            .collect::<Vec<_>>(),
                    )
                    .unwrap(),
                    nlcsg::glam::DAffine3::IDENTITY,
                ),
                NodeKind::Transform { ops, child } => {
                    let m = nlcsg::transform::AffineMap::fuse(ops, &Env::new(&values, 0)).unwrap();
                    let NodeKind::Primitive { shape, args } = &g.node(*child).kind else {
                        panic!()
                    };
                    let a: Vec<f64> = args.iter().map(|a| a.eval(&Env::new(&values, 0))).collect();
                    (Shape::from_args(*shape, &a).unwrap(), m.parent_from_local)
                }
                _ => panic!("leaves are primitives"),
            };
            for _ in 0..400 {
                let p = map.transform_point3(shape.surface_point(
                    rng.uniform(),
                    rng.uniform(),
                    rng.uniform(),
                ));
                let q = warp.forward(p);
                assert!(bounds.contains(q), "{q} outside {bounds:?} with {values:?}");
            }
        }
        checked += 1;
    }
    assert!(checked > 40, "only {checked} parameter sets were valid");
}

pl_system! {
    pub system Pinched {
        param k = 0.5;
        root top;
        node top = transform [taper(y: 1 - k * y)] -> box(-0.3, 0, -0.3, 0.3, 1, 0.3);
    }
}

pl_system! {
    pub system Folded {
        param rate = 1;
        root top;
        node top = transform [bend(y, rate: rate, centre: 0, region: (0, 1))] -> box(-0.2, 0, -0.5, 0.2, 1, 0.5);
    }
}

pl_system! {
    pub system Rooted {
        param k = -1;
        root top;
        node top = transform [taper(y: 1 + sqrt(y - k))] -> box(-0.3, 0, -0.3, 0.3, 1, 0.3);
    }
}

#[test]
fn impossible_warps_are_errors_that_name_the_node() {
    // A taper whose radius reaches 0 where the object is.
    assert!(Pinched::new().build().is_ok());
    for k in [1.0, 1.5] {
        let e = Pinched::new().k(k).build().unwrap_err().to_string();
        assert!(e.contains("`top`") && e.contains("taper radius"), "{e}");
        let e = Interpreter::new(&Pinched::graph(), &[k])
            .unwrap_err()
            .to_string();
        assert!(e.contains("`top`") && e.contains("taper radius"), "{e}");
    }
    // A bend whose object crosses the bend axis (at z = 1/rate; the object reaches z = 0.5).
    assert!(Folded::new().rate(1.5).build().is_ok());
    let e = Folded::new().rate(2.5).build().unwrap_err().to_string();
    assert!(e.contains("`top`") && e.contains("bend"), "{e}");
    // A profile that is NaN where the object is.
    assert!(Rooted::new().build().is_ok());
    let e = Rooted::new().k(0.5).build().unwrap_err().to_string();
    assert!(e.contains("`top`") && e.contains("NaN"), "{e}");
    // A twist so fast that a curved ray would need millions of segments (it used to run out of
    // memory making them): refused, with the value in a readable form.
    assert!(Spun::new().rate(1000.0).build().is_ok());
    for rate in [1e5, 1e300] {
        let e = Spun::new().rate(rate).build().unwrap_err().to_string();
        assert!(e.contains("`top`") && e.contains("turns"), "{e}");
        assert!(e.len() < 200, "{e}");
    }
}

pl_system! {
    pub system Spun {
        param rate = 1;
        root top;
        node top = transform [twist(y: rate * y)] -> box(-0.3, 0, -0.3, 0.3, 1, 0.3);
    }
}

#[test]
fn the_cli_takes_epsilon_and_strategy_and_rejects_bad_ones() {
    use nlcsg::cli::{parse_render, Epsilon, RefineArg};
    let a = |v: &[&str]| parse_render(v.iter().copied());
    let (model, f) = a(&["twig", "--epsilon", "1e-4", "--refine", "lazy"]).unwrap();
    assert_eq!(model, "twig");
    assert_eq!(f.epsilon, Some(Epsilon::Local(1e-4)));
    assert_eq!(f.refine, Some(RefineArg::Lazy));
    let o = f.options();
    assert_eq!(o.refine.epsilon, 1e-4);
    assert_eq!(o.refine.strategy, Strategy::Lazy);
    let (_, f) = a(&["twig", "--epsilon", "2e-3w"]).unwrap();
    assert_eq!(f.options().refine.unit, nlcsg::refine::Unit::World);
    let (_, f) = a(&["twig", "--epsilon", "0.5px"]).unwrap();
    assert_eq!(f.epsilon, Some(Epsilon::Pixels(0.5)));
    let pixel = f.options().refine;
    assert_eq!(pixel.unit, nlcsg::refine::Unit::Pixel);
    for bad in ["0", "-1", "nan", "fast"] {
        let e = a(&["twig", "--epsilon", bad]).unwrap_err().to_string();
        assert!(e.contains("--epsilon"), "{e}");
    }
    let e = a(&["twig", "--refine", "eager"]).unwrap_err().to_string();
    assert!(e.contains("lazy, up-front"), "{e}");
}

/// Distance from `q` to the segment `a → b`.
/// Whether a sphere (centre `q`, radius `rho`) comes within the envelope of a curve that runs
/// from `a` within `r` of the chord `a → b`, pinched to `4 r s` at the fraction `s` near `a`
/// (the curve starts on the chord): the least of the convex `|q − a − s ab| − min(r, 4 r s)`
/// over `s`, by ternary search.
fn sphere_in_envelope(q: DVec3, rho: f64, a: DVec3, b: DVec3, r: f64) -> bool {
    let f = |s: f64| (q - (a + (b - a) * s)).length() - r.min(4.0 * r * s);
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..80 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if f(m1) < f(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    f(0.5 * (lo + hi)).min(f(0.0)).min(f(1.0)) <= rho
}

#[test]
fn tube_queries_never_drop_a_leaf_the_tube_reaches_and_their_funnels_are_safe() {
    // The leaves of the depth-3 Sierpinski tetrahedron, by hand: a child maps p to p/2 + v/2.
    let depth = 3;
    let mut centres = vec![DVec3::ZERO];
    for _ in 0..depth {
        centres = centres
            .iter()
            .flat_map(|c| {
                nlcsg::models::sierpinski::VERTICES
                    .iter()
                    .map(move |v| *c * 0.5 + DVec3::from_array(*v) * 0.5)
            })
            .collect();
    }
    let radius = 0.5f64.powi(depth);
    let reaches = |ray: &Ray, t0: f64, t1: f64, r: f64| {
        centres
            .iter()
            .any(|c| sphere_in_envelope(*c, radius, ray.at(t0), ray.at(t1), r))
    };
    let values = [depth as f64, 0.0, 0.0];
    let pre = Prepared::new(
        &nlcsg::models::sierpinski::graph(),
        &values,
        Options::default(),
    )
    .unwrap();
    let root = TubeStart::at(pre.root_state());
    let mut rng = Rng(7);
    let (mut no, mut yes, mut deeper) = (0, 0, 0);
    for _ in 0..4000 {
        let o = DVec3::new(
            rng.range(-1.2, 1.2),
            rng.range(-1.2, 1.2),
            rng.range(-1.2, 1.2),
        );
        let ray = Ray::new(o, rng.unit_vector() * rng.range(0.5, 2.0));
        let (t0, t1) = (0.0, rng.range(0.01, 0.6));
        let r = 10f64.powf(rng.range(-4.0, -1.5));
        let mut budget = 10_000;
        let (reach, funnel) = tube::touches_leaf(&pre, &root, &ray, t0, t1, r, &mut budget);
        let touches = reach != tube::Reach::Nothing;
        if reaches(&ray, t0, t1, r) {
            assert!(touches, "a leaf within {r} of the chord was dropped");
        }
        if !touches {
            no += 1;
            continue;
        }
        yes += 1;
        deeper += usize::from(funnel.state != root.state);
        // A piece of the chord, with a thinner tube (as the halves of a split segment): from
        // the funnel it must still find every leaf it reaches.
        let (s0, s1) = (rng.range(t0, t1), rng.range(t0, t1));
        let (s0, s1) = (s0.min(s1), s0.max(s1));
        let r2 = r * rng.uniform();
        let mut budget = 10_000;
        let (inner, _) = tube::touches_leaf(&pre, &funnel, &ray, s0, s1, r2, &mut budget);
        let inner = inner != tube::Reach::Nothing;
        if reaches(&ray, s0, s1, r2) {
            assert!(inner, "the funnel of a tube lost a leaf its piece reaches");
        }
    }
    // The query prunes (a stub saying yes fails here) and funnels go below the root.
    assert!(no > 500 && yes > 500, "{no} misses, {yes} hits");
    assert!(
        deeper > yes / 4,
        "only {deeper} of {yes} funnels went below the root"
    );
    // Chords leaving a sphere they start on (as shadow rays do): steep ones need not be
    // refined against it, shallow ones must be. Half start at a pole, just beyond a face of
    // the sphere's box, where the rule for boxes decides.
    let mut left_alone = 0;
    for i in 0..4000 {
        let c = centres[(rng.next_u64() % centres.len() as u64) as usize];
        let n = if i % 2 == 0 {
            let mut axis = DVec3::ZERO;
            axis[(rng.next_u64() % 3) as usize] = if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
            axis
        } else {
            rng.unit_vector()
        };
        let d = (n * rng.range(0.0, 1.0) + rng.unit_vector() * rng.range(0.0, 1.0)).normalize();
        if d.dot(n) <= 0.0 {
            continue;
        }
        let ray = Ray::new(c + n * (radius + 1e-9), d);
        let (t1, r) = (rng.range(0.005, 0.3), 10f64.powf(rng.range(-4.0, -1.5)));
        let mut budget = 10_000;
        let (reach, _) = tube::touches_leaf(&pre, &root, &ray, 0.0, t1, r, &mut budget);
        if reaches(&ray, 0.0, t1, r) {
            assert_ne!(
                reach,
                tube::Reach::Nothing,
                "a curve leaving a sphere may bend back"
            );
        }
        left_alone += usize::from(reach == tube::Reach::Nothing);
    }
    assert!(
        left_alone > 100,
        "only {left_alone} chords left their sphere alone"
    );
}

#[test]
fn warps_kept_in_the_bounds_cache_render_what_warps_built_per_ray_render() {
    // Twig: a twist and a taper with linear profiles at the root, evaluated once for its state
    // and kept in the bounds cache. The picture is the one the path that keeps nothing (and
    // evaluates the list for every curved ray) makes, bit for bit.
    let scene = nlcsg::models::twig::scene();
    let g = nlcsg::models::twig::graph();
    let values = g.values_with(&[]).unwrap();
    let cached = Interpreter::new(&g, &values).unwrap();
    let uncached = Interpreter::with_options(
        &g,
        &values,
        Options {
            precompute: false,
            ..Options::default()
        },
    )
    .unwrap();
    let a = channel(&cached, &scene, Aov::Normal, 96, 72);
    let b = channel(&uncached, &scene, Aov::Normal, 96, 72);
    assert!(a == b, "the cached warp changed the picture");
    let covered = a
        .pixels
        .iter()
        .filter(|p| **p != nlcsg::glam::Vec3::ZERO)
        .count();
    assert!(covered > 250, "the twig covers only {covered} pixels");
}

#[test]
fn tapered_at_every_level_coarse_chords_match_a_fine_reference_with_far_fewer_curved_rays() {
    // Figure 7: a curved T-node at every level. Lazily, a segment that reaches only the next
    // level's curved T-node goes down as a coarse chord and the next level follows the true
    // curve through it; the picture is the one a 100x finer ε refined up front makes.
    let scene = nlcsg::models::sierpinski::scene();
    let g = nlcsg::models::sierpinski::graph();
    let values = g
        .values_with(&[("depth".into(), 3.0), ("taper".into(), 0.4)])
        .unwrap();
    let with = |strategy, epsilon, coarse_chords| {
        let mut o = options(strategy, epsilon);
        o.refine.coarse_chords = coarse_chords;
        // The curved path, not the closed form that follows every level's taper exactly.
        o.refine.exact_tapers = false;
        Interpreter::with_options(&g, &values, o).unwrap()
    };
    let reference = with(Strategy::UpFront, 1e-7, false);
    let coarse = with(Strategy::Lazy, 1e-5, true);
    let chords = with(Strategy::Lazy, 1e-5, false);
    let (w, h) = (80, 60);
    let ref_depth = channel(&reference, &scene, Aov::Depth, w, h);
    for model in [&coarse, &chords] {
        let (differs, worst, covered) =
            compare_depth(&channel(model, &scene, Aov::Depth, w, h), &ref_depth);
        assert!(covered > 800, "only {covered} pixels show the model");
        assert!(
            differs <= 2 && worst < 1e-3,
            "{differs} pixels, depth {worst}"
        );
    }
    // The coarse chords are what make it cheap: count the curved rays of the same rays.
    let (mut a, mut b) = (coarse.scratch(), chords.scratch());
    let mut rng = Rng(11);
    for _ in 0..300 {
        let ray = rng.ray_at_origin(4.0, 1.0);
        let (ha, hb) = (
            coarse.intersect(&ray, 0.0, f64::INFINITY, &mut a),
            chords.intersect(&ray, 0.0, f64::INFINITY, &mut b),
        );
        assert_eq!(ha.is_some(), hb.is_some());
        if let (Some(ha), Some(hb)) = (ha, hb) {
            assert!((ha.t - hb.t).abs() < 1e-4, "{} against {}", ha.t, hb.t);
        }
    }
    assert!(
        a.refine.polylines * 3 < b.refine.polylines,
        "coarse chords {} curved rays, chords refined to ε {}",
        a.refine.polylines,
        b.refine.polylines
    );
}

pl_system! {
    /// A twist over a union of a tapered box and a difference of two curved T-nodes: coarse
    /// chords of the twist reach nested curved T-nodes through a union and a difference.
    pub system NestedCsg {
        root outer;
        node outer = transform [twist(y: 0.8 * y)] -> union {
            transform [translate(-0.5, 0, 0)] -> tapered,
            difference {
                bent,
                transform [translate(0.35, 0, 0), taper(y: 1 - 0.2 * y)] -> cylinder(0.2, 1.6, 0.15),
            },
        };
        node tapered = transform [taper(y: 1 - 0.3 * y)] -> box(-0.2, 0, -0.2, 0.2, 1.5, 0.2);
        node bent = transform [bend(y, rate: 0.5, centre: 0, region: (0, 1.5))]
            -> box(0.1, 0, -0.25, 0.6, 1.5, 0.25);
    }
}

#[test]
fn coarse_chords_through_unions_and_differences_match_a_fine_reference() {
    let scene = nested_scene();
    let build = |strategy, epsilon, coarse_chords| {
        let mut o = options(strategy, epsilon);
        o.refine.coarse_chords = coarse_chords;
        NestedCsg::new().build_with(o).unwrap()
    };
    // The reference refines every chord to a 10x finer ε (no coarse chords; up front it
    // would refine the difference's spans along the whole ray at every level).
    let reference = build(Strategy::Lazy, 1e-6, false);
    let coarse = build(Strategy::Lazy, 1e-5, true);
    let (w, h) = (48, 48);
    let ref_depth = channel(&reference, &scene, Aov::Depth, w, h);
    let depth = channel(&coarse, &scene, Aov::Depth, w, h);
    let (differs, worst, covered) = compare_depth(&depth, &ref_depth);
    assert!(covered > 150, "only {covered} pixels show the model");
    assert!(
        differs <= 2 && worst < 1e-3,
        "{differs} pixels, depth {worst}"
    );
    let ref_normal = channel(&reference, &scene, Aov::Normal, w, h);
    let normal = channel(&coarse, &scene, Aov::Normal, w, h);
    let worst_normal = worst_normal(&normal, &ref_normal, &depth);
    assert!(worst_normal < 2e-3, "normals differ by {worst_normal}");
    // Coarse chords were taken: fewer curved rays than when every chord is refined to ε.
    let chords = build(Strategy::Lazy, 1e-5, false);
    let (mut a, mut b) = (coarse.scratch(), chords.scratch());
    let mut rng = Rng(5);
    for _ in 0..100 {
        let ray = rng.ray_at_origin(4.0, 1.0);
        coarse.intersect(&ray, 0.0, f64::INFINITY, &mut a);
        chords.intersect(&ray, 0.0, f64::INFINITY, &mut b);
    }
    assert!(
        a.refine.polylines < b.refine.polylines,
        "coarse {} against {}",
        a.refine.polylines,
        b.refine.polylines
    );
}

#[test]
fn a_strong_taper_is_not_refined_past_its_singular_plane() {
    // taper_all = 0.95: the radius 1 − 0.95 y is 0.05 at the apex (y = 1) and 0 at y = 1.05,
    // inside the T-node's box grown for safety. Beyond that plane the inverse is meaningless;
    // curved rays are clipped to the child's extent along the taper's axis, so none runs into
    // the refinement caps there.
    let g = nlcsg::models::sierpinski::graph();
    let values = g
        .values_with(&[("depth".into(), 3.0), ("taper_all".into(), 0.95)])
        .unwrap();
    let model = Interpreter::new(&g, &values).unwrap();
    let mut cx = model.scratch();
    let mut rng = Rng(21);
    let mut hits = 0;
    for _ in 0..2000 {
        let ray = rng.ray_at_origin(4.0, 1.2);
        hits += usize::from(model.intersect(&ray, 0.0, f64::INFINITY, &mut cx).is_some());
    }
    assert!(hits > 100, "only {hits} hits");
    assert!(cx.refine.polylines > 1000);
    assert_eq!(cx.refine.capped, 0, "curved rays ran into the caps");
}

/// Options refining curved rays by `strategy` to `epsilon`.
fn refining(strategy: nlcsg::refine::Strategy, epsilon: f64) -> nlcsg::prepared::Options {
    nlcsg::prepared::Options {
        refine: nlcsg::refine::Refine {
            epsilon,
            strategy,
            ..Default::default()
        },
        ..Default::default()
    }
}

nlcsg::pl_system! {
    /// A bend whose region ends exactly at the box's top face.
    pub system EndBend {
        root a;
        node a = transform [bend(y, rate: 1.0, centre: 0, region: (0, 1))]
            -> box(-0.2, -0.5, -0.2, 0.2, 1, 0.2);
    }
}

/// A hit on a box face lying exactly at the end of a bend region, where the curve kinks (the
/// bend is C⁰ there), is within ε of the exact one for both strategies: beyond the region the
/// bend is rigid, so the face's image is a plane and the exact hit is known. (A campaign saw
/// 4.7 ε at such a face on a configuration it did not record; rays from beyond the region, as
/// here, give 0.54 ε.)
#[test]
fn a_hit_where_a_bend_region_ends_converges_with_epsilon() {
    use nlcsg::glam::DVec3;
    use nlcsg::refine::Strategy;
    let (s, c) = 1.0f64.sin_cos();
    // The image of the top face point (x, 1, z): (x, -s (z - 1), c (z - 1) + 1); its normal.
    let on_face = |x: f64, z: f64| DVec3::new(x, -s * (z - 1.0), c * (z - 1.0) + 1.0);
    let normal = DVec3::new(0.0, c, s);
    let mut worst = [0.0f64; 2];
    for (k, strategy) in [Strategy::UpFront, Strategy::Lazy].into_iter().enumerate() {
        for epsilon in [1e-6, 1e-7] {
            let model = EndBend::new()
                .build_with(refining(strategy, epsilon))
                .unwrap();
            for i in 0..40 {
                let (x, z) = (
                    -0.15 + 0.3 * (i % 8) as f64 / 7.0,
                    -0.15 + 0.3 * (i / 8) as f64 / 4.0,
                );
                let target = on_face(x, z);
                let origin = target + normal * 2.0 + DVec3::new(0.3, 0.1 * (i % 3) as f64, -0.4);
                let ray = nlcsg::Ray::new(origin, target - origin);
                let hit = model.intersect(&ray, 0.0, f64::INFINITY, &mut model.scratch());
                let t = hit.expect("the top face is hit").t;
                // t = 1 at the target; in units of ε along the ray.
                let err = (t - 1.0).abs() * ray.dir.length() / epsilon;
                worst[k] = worst[k].max(err);
            }
        }
    }
    assert!(
        worst.iter().all(|w| *w < 2.0),
        "worst errors in ε: {worst:?}"
    );
}

nlcsg::pl_system! {
    /// A box reaching past the end of its bend region: its side faces x = ±0.2 cross the
    /// region's end, where the curve of a ray kinks, and stay planes (a bend about y moves no
    /// point in x), so the exact hit on them is known.
    pub system PastBend {
        param rate = 1;
        root a;
        node a = transform [bend(y, rate: rate, centre: 0, region: (0, 1))]
            -> box(-0.2, -0.5, -0.2, 0.2, 1.5, 0.2);
    }
}

/// Hits on a face that the end of a bend region crosses, from four directions (so curves kink
/// just before or just after the hit), are within ε of the exact ones for both strategies at
/// two rates, and within the error each hit reports: the campaign's stall at a region's end
/// (4.7 ε, measured along the ray) is not reproduced here either. The distance from the face
/// is the measure: along a ray at 66° to the face's normal an error is 2.5 times longer.
#[test]
fn hits_on_a_face_across_the_end_of_a_bend_region_converge_with_epsilon() {
    use nlcsg::glam::DVec3;
    use nlcsg::refine::Strategy;
    let dirs = [
        DVec3::new(-1.0, -0.8, 0.1),
        DVec3::new(-1.0, 0.8, -0.2),
        DVec3::new(-0.5, -1.0, 0.6),
        DVec3::new(-0.3, 1.0, 0.3),
    ];
    let mut worst = 0.0f64;
    for rate in [0.5, 2.0] {
        let bend = nlcsg::nonlinear::Bend::new(nlcsg::transform::Axis::Y, rate, 0.0, [0.0, 1.0]);
        for strategy in [Strategy::UpFront, Strategy::Lazy] {
            for epsilon in [1e-6, 1e-7] {
                let model = PastBend::new()
                    .rate(rate)
                    .build_with(refining(strategy, epsilon))
                    .unwrap();
                let mut cx = model.scratch();
                let mut hits = 0;
                for i in 0..64 {
                    // Local points on the face x = 0.2 around the region's end, y = 1.
                    let y = 0.8 + 0.4 * (i % 8) as f64 / 7.0;
                    let z = -0.15 + 0.3 * (i / 8) as f64 / 7.0;
                    let target = bend.forward(DVec3::new(0.2, y, z));
                    for dir in dirs {
                        let origin = target - dir * 3.0;
                        let ray = nlcsg::Ray::new(origin, dir);
                        let exact = (0.2 - origin.x) / dir.x;
                        let Some(hit) = model.intersect(&ray, 0.0, f64::INFINITY, &mut cx) else {
                            panic!("no hit at rate {rate}, point {i}");
                        };
                        if hit.t < exact - 1e-3 {
                            continue; // another face of the box in front
                        }
                        hits += 1;
                        // The reported point's distance from the face's plane: within what
                        // the hit says it may be (its error, ε times the warp's stretch).
                        let off = (ray.at(hit.t).x - 0.2).abs();
                        assert!(
                            off <= hit.error + 1e-12,
                            "{off} off the face, more than the hit's error {}",
                            hit.error
                        );
                        worst = worst.max(off / epsilon);
                    }
                }
                assert!(hits > 200, "only {hits} hits on the face");
            }
        }
    }
    // 0.78 ε (rate 2, ε = 1e-6: 1.98 ε along that ray).
    assert!(worst < 1.0, "worst error {worst} ε");
}

#[test]
fn shadow_queries_through_curved_rays_answer_what_the_first_hit_answers() {
    // `occluded` stops at any hit and does not move it onto the true curve: it must still say
    // exactly whether `intersect` finds a hit in (t_min, t_max) — for rays from outside, and
    // for shadow rays leaving a surface, with the range ending short of the far side.
    let sierpinski = nlcsg::models::find("sierpinski").unwrap();
    let mut models: Vec<(String, Box<dyn Model>)> = vec![(
        "nested".into(),
        Box::new(Interpreter::new(&Nested::graph(), &Nested::new().values()).unwrap()),
    )];
    models.push((
        "nested compiled".into(),
        Box::new(Nested::new().build().unwrap()),
    ));
    for over in [("taper_all", 0.5), ("taper", 0.4)] {
        let overrides = [("depth".to_string(), 3.0), (over.0.to_string(), over.1)];
        let model = (sierpinski.compiled)(&overrides, Options::default()).unwrap();
        models.push((format!("sierpinski {}", over.0), model));
    }
    for (name, model) in &models {
        let mut cx = model.scratch();
        let mut rng = Rng(5);
        let (mut hits, mut shadows) = (0, 0);
        for _ in 0..3000 {
            let mut ray = rng.ray_at_origin(4.0, 1.2);
            ray.origin.y += 0.6;
            let t_max = rng.range(2.0, 8.0);
            let first = model.intersect(&ray, 0.0, t_max, &mut cx);
            assert_eq!(
                model.occluded(&ray, 0.0, t_max, &mut cx),
                first.is_some(),
                "{name}"
            );
            hits += first.is_some() as u32;
            // A shadow ray from the hit, towards a random direction, over a random range.
            if let Some(h) = model.intersect(&ray, 0.0, f64::INFINITY, &mut cx) {
                let from = ray.at(h.t);
                let shadow = Ray::new(from, rng.unit_vector());
                let t_max = rng.range(0.05, 3.0);
                let blocked = model.intersect(&shadow, 1e-6, t_max, &mut cx).is_some();
                assert_eq!(
                    model.occluded(&shadow, 1e-6, t_max, &mut cx),
                    blocked,
                    "{name}"
                );
                shadows += blocked as u32;
            }
        }
        assert!(
            hits > 300 && shadows > 100,
            "{name}: {hits} hits, {shadows} blocked"
        );
    }
}

pl_system! {
    /// A bend whose region is the lower part of the object, with a ball on top and a ring
    /// round the post beyond it, cut across the region's end by a slab: first hits and CSG
    /// spans through the bend both have pieces beyond the region, traced straight.
    pub system LeaningPost {
        root cut;
        node cut = difference {
            bent,
            box(-1, 0.9, -1, 1, 0.96, 1),
        };
        node bent = transform [bend(y, rate: 0.6, centre: 0, region: (0, 1))] -> union {
            cylinder(0, 1.6, 0.15),
            transform [translate(0, 1.7, 0)] -> sphere(0.2),
            transform [translate(0, 1.3, 0)] -> torus(0.18, 0.04),
        };
    }
}

/// Beyond its region a bend is a rigid motion: the pieces of rays there, traced straight,
/// give the picture the whole curved path gives at a 100× finer ε (within what ε allows), and
/// they are taken (counted); with them off nothing is traced straight.
#[test]
fn the_rigid_part_of_a_bend_matches_the_full_curved_path() {
    let scene = nested_scene();
    let build = |rigid_parts, epsilon| {
        let mut o = options(Strategy::Lazy, epsilon);
        o.refine.rigid_parts = rigid_parts;
        LeaningPost::new().build_with(o).unwrap()
    };
    let reference = build(false, 1e-7);
    let model = build(true, 1e-5);
    let (w, h) = (64, 64);
    let ref_depth = channel(&reference, &scene, Aov::Depth, w, h);
    let depth = channel(&model, &scene, Aov::Depth, w, h);
    let (differs, worst, covered) = compare_depth(&depth, &ref_depth);
    assert!(covered > 200, "only {covered} pixels show the model");
    assert!(
        differs <= 2 && worst < 1e-3,
        "{differs} pixels change coverage, depth differs by {worst}"
    );
    let ref_normal = channel(&reference, &scene, Aov::Normal, w, h);
    let normal = channel(&model, &scene, Aov::Normal, w, h);
    let worst_normal = worst_normal(&normal, &ref_normal, &depth);
    assert!(worst_normal < 2e-3, "normals differ by {worst_normal}");
    // The pieces were taken (through the difference: on spans), and only when on.
    let (mut on, mut off) = (model.scratch(), reference.scratch());
    let mut rng = Rng(11);
    for _ in 0..200 {
        let ray = rng.ray_at_origin(4.0, 1.0);
        let ray = Ray::new(ray.origin + DVec3::new(0.0, 1.2, 0.0), ray.dir);
        model.intersect(&ray, 0.0, f64::INFINITY, &mut on);
        reference.intersect(&ray, 0.0, f64::INFINITY, &mut off);
    }
    assert!(
        on.refine.rigid_pieces > 20,
        "{} rigid pieces",
        on.refine.rigid_pieces
    );
    assert_eq!(off.refine.rigid_pieces, 0);
}

pl_system! {
    /// A linear taper over a subtree that keeps its axis: boxes whose faces are their bounds'
    /// faces, spheres under a rotation about the axis, a material, a recursion through an
    /// S-node. `tilt` (about x) mixes the axis in below, where the closed form does not hold.
    pub system TaperedStack {
        param k = 0.45;
        param n = 3;
        param tilt = 0;
        root top;
        node top = transform [taper(y: 1 - k * y)] -> level;
        node level = if n > 0 {
            calc { n = n - 1 } -> union {
                box(-0.5, 0, -0.5, 0.5, 0.2, 0.5),
                material { color: (0.2, 0.6, 0.3) } ->
                    transform [translate(0.3, 0.35, 0.2), rotate(y: 30)] -> sphere(0.15),
                transform [translate(0, 0.25, 0), rotate(y: 25), rotate(x: tilt), scale(0.7, 0.9, 0.7)] -> level,
            }
        } else {
            sphere(0.2)
        };
    }
}

/// A ray through a linear taper, traced in closed form and refined only at primitives, gives
/// the picture the general curved path gives at a 100× finer ε (within what ε allows), for
/// first hits and shadow queries, compiled and interpreted alike; it is taken only where the
/// maps below keep the taper's axis.
#[test]
fn a_linear_taper_in_closed_form_matches_the_curved_path() {
    let mut scene = nested_scene();
    scene.camera.position = DVec3::new(1.1, 0.9, 1.6);
    scene.camera.look_at = DVec3::new(0.0, 0.3, 0.0);
    let build = |exact, epsilon, tilt| {
        let mut o = options(Strategy::Lazy, epsilon);
        o.refine.exact_tapers = exact;
        TaperedStack::new().tilt(tilt).build_with(o).unwrap()
    };
    let (w, h) = (80, 80);
    for tilt in [0.0, 12.0] {
        let reference = build(false, 1e-7, tilt);
        let model = build(true, 1e-5, tilt);
        let ref_depth = channel(&reference, &scene, Aov::Depth, w, h);
        let depth = channel(&model, &scene, Aov::Depth, w, h);
        let (differs, worst, covered) = compare_depth(&depth, &ref_depth);
        assert!(
            covered > 1500,
            "tilt {tilt}: only {covered} pixels show the model"
        );
        assert!(
            differs <= 3 && worst < 1e-3,
            "tilt {tilt}: {differs} pixels change coverage, depth differs by {worst}"
        );
        let ref_normal = channel(&reference, &scene, Aov::Normal, w, h);
        let normal = channel(&model, &scene, Aov::Normal, w, h);
        let worst_normal = worst_normal(&normal, &ref_normal, &depth);
        assert!(
            worst_normal < 2e-3,
            "tilt {tilt}: normals differ by {worst_normal}"
        );
        // Taken only when on, and only where the maps below keep the axis.
        let interpreted = Interpreter::with_options(
            &TaperedStack::graph(),
            &TaperedStack::new().tilt(tilt).values(),
            Options {
                refine: Refine {
                    exact_tapers: true,
                    ..Refine::default()
                },
                ..Options::default()
            },
        )
        .unwrap();
        let (mut on, mut off, mut int) =
            (model.scratch(), reference.scratch(), interpreted.scratch());
        let mut rng = Rng(17);
        let mut hits = 0;
        for _ in 0..2000 {
            let mut ray = rng.ray_at_origin(3.0, 0.8);
            ray.origin.y += 0.5;
            let t_max = rng.range(1.0, 6.0);
            let first = model.intersect(&ray, 0.0, t_max, &mut on);
            assert_eq!(model.occluded(&ray, 0.0, t_max, &mut on), first.is_some());
            // Compiled and interpreted walk the same closed form: the same bits.
            let again = interpreted.intersect(&ray, 0.0, t_max, &mut int);
            assert_eq!(
                first.map(|h| (h.t.to_bits(), h.normal.to_array().map(f64::to_bits))),
                again.map(|h| (h.t.to_bits(), h.normal.to_array().map(f64::to_bits)))
            );
            reference.intersect(&ray, 0.0, t_max, &mut off);
            hits += first.is_some() as u32;
        }
        assert!(hits > 300, "{hits} hits");
        assert_eq!(off.refine.tapered, 0);
        if tilt == 0.0 {
            assert!(
                on.refine.tapered > 500,
                "{} tapered rays",
                on.refine.tapered
            );
        } else {
            assert_eq!(
                on.refine.tapered, 0,
                "a map mixing the axis in is not closed form"
            );
        }
    }
}

/// Tapered at every level (Figure 7), a ray is followed in closed form through all the nested
/// tapers, not only the last: the same depths and normals as the general curved path at a 100×
/// finer ε, no instance lost, and each hit's error that of the innermost taper's chord (the
/// tapers above it are exact and add none, as levels above a coarse chord add none; counting
/// ε once a level moved shadow rays' starts visibly off the surface).
#[test]
fn nested_linear_tapers_are_followed_in_closed_form_and_match_the_curved_path() {
    let sierpinski = nlcsg::models::find("sierpinski").unwrap();
    let build = |exact, epsilon| {
        let mut o = options(Strategy::Lazy, epsilon);
        o.refine.exact_tapers = exact;
        let values = [("taper".to_string(), 0.4), ("depth".to_string(), 3.0)];
        (sierpinski.compiled)(&values, o).unwrap()
    };
    let scene = (sierpinski.scene)();
    let (model, reference) = (build(true, 1e-5), build(false, 1e-7));
    let (w, h) = (64, 48);
    let depth = channel(&*model, &scene, Aov::Depth, w, h);
    let ref_depth = channel(&*reference, &scene, Aov::Depth, w, h);
    let (differs, _, covered) = compare_depth(&depth, &ref_depth);
    assert!(covered > 300, "only {covered} pixels show the model");
    // A ray that passes a sphere's rim within ε may hit it or the sphere behind: a pixel may
    // see another surface (here, one did), as at a silhouette a pixel may change coverage.
    // Everywhere else the same depths and normals.
    let mut agree = depth.clone();
    let mut jumps = 0;
    for (m, r) in agree.pixels.iter_mut().zip(&ref_depth.pixels) {
        if m.x > 0.0 && r.x > 0.0 && (m.x - r.x).abs() >= 1e-4 {
            jumps += 1;
            m.x = 0.0;
        }
    }
    assert!(
        differs + jumps <= 2,
        "{differs} pixels change coverage, {jumps} see another surface"
    );
    let normal = channel(&*model, &scene, Aov::Normal, w, h);
    let ref_normal = channel(&*reference, &scene, Aov::Normal, w, h);
    let worst_normal = worst_normal(&normal, &ref_normal, &agree);
    assert!(worst_normal < 2e-3, "normals differ by {worst_normal}");
    // At the reference's ε, the closed form sees what the curved path sees, everywhere.
    let fine = build(true, 1e-7);
    let fine_depth = channel(&*fine, &scene, Aov::Depth, w, h);
    let (differs, worst, _) = compare_depth(&fine_depth, &ref_depth);
    assert!(
        differs <= 2 && worst < 1e-5,
        "at ε = 1e-7, {differs} pixels change coverage, depth differs by {worst}"
    );
    // Rays through the object: found in closed form, with the curved path's error.
    let camera = scene.camera.rays(w, h).unwrap();
    let curved = build(false, 1e-5);
    let (mut on, mut off) = (model.scratch(), curved.scratch());
    let mut compared = 0;
    for y in 0..h {
        for x in 0..w {
            let ray = camera.ray((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64);
            let (Some(a), Some(b)) = (
                model.intersect(&ray, 0.0, f64::INFINITY, &mut on),
                curved.intersect(&ray, 0.0, f64::INFINITY, &mut off),
            ) else {
                continue;
            };
            if (a.t - b.t).abs() > 1e-4 {
                continue;
            }
            compared += 1;
            assert!(
                a.error <= 4.0 * b.error + 1e-12,
                "pixel {x},{y}: error {:e} against the curved path's {:e}",
                a.error,
                b.error
            );
        }
    }
    assert!(compared > 300, "{compared} hits compared");
    assert!(on.refine.nested_tapers > 0 && on.stats.invalid_instances == 0);
    assert_eq!(off.refine.nested_tapers, 0);
    // The curved path clips its rays to the frustum, and drops those that miss it.
    assert!(off.refine.frustum_misses > 0, "{:?}", off.refine);
}
