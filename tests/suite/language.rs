//! The constructs plants need: `repeat`, `empty`, per-instance finish, `pi` and the angle
//! conversions. Each is checked against the same model written without it, and compiled
//! against interpreted, byte for byte.

use nlcsg::graph::{Graph, NodeKind};
use nlcsg::model::Model;
use nlcsg::pl_system;
use nlcsg::render::{render, RenderSettings};
use nlcsg::scene::Scene;
use nlcsg::system::System;
use nlcsg::Interpreter;

fn settings() -> RenderSettings {
    RenderSettings {
        width: 64,
        height: 48,
        spp: 1,
        seed: 1,
        threads: Some(2),
        progress: false,
        ..RenderSettings::default()
    }
}

fn scene() -> Scene {
    let camera = nlcsg::camera::Camera {
        position: nlcsg::glam::DVec3::new(0.0, 3.0, 4.5),
        look_at: nlcsg::glam::DVec3::ZERO,
        up: nlcsg::glam::DVec3::Y,
        fov_degrees: 50.0,
    };
    Scene::studio(camera, -1.0)
}

fn picture(m: &dyn Model) -> Vec<u8> {
    render(m, &scene(), &settings()).unwrap().film.to_rgb8()
}

fn interpreted(g: &Graph) -> Interpreter {
    Interpreter::new(g, &g.defaults()).unwrap()
}

/// Compiled and interpreted give the same picture; returns it.
fn both<S: System>() -> Vec<u8> {
    let c = S::default().build().unwrap();
    let i = interpreted(&S::graph());
    let (a, b) = (picture(&c), picture(&i));
    assert!(a == b, "{}: compiled and interpreted differ", S::NAME);
    a
}

/// How many pixels differ from the background-only picture.
fn covered(p: &[u8], background: &[u8]) -> usize {
    p.chunks(3)
        .zip(background.chunks(3))
        .filter(|(a, b)| a != b)
        .count()
}

pl_system! {
    pub system Ring {
        param n = 6;
        root ring;
        node ring = repeat i in 0..n {
            transform [rotate(y: 360 * i / n), translate(1.4, 0, 0)] -> sphere(0.35)
        };
    }
}

pl_system! {
    pub system RingByHand {
        root ring;
        node ring = union {
            transform [rotate(y: 0), translate(1.4, 0, 0)] -> sphere(0.35),
            transform [rotate(y: 60), translate(1.4, 0, 0)] -> sphere(0.35),
            transform [rotate(y: 120), translate(1.4, 0, 0)] -> sphere(0.35),
            transform [rotate(y: 180), translate(1.4, 0, 0)] -> sphere(0.35),
            transform [rotate(y: 240), translate(1.4, 0, 0)] -> sphere(0.35),
            transform [rotate(y: 300), translate(1.4, 0, 0)] -> sphere(0.35),
        };
    }
}

pl_system! {
    /// The ring as users wrote it before `repeat`: a counter and a chain.
    pub system RingChain {
        param n = 6;
        param k = 0;
        root ring;
        node ring = if k < n {
            union {
                transform [rotate(y: 360 * k / n), translate(1.4, 0, 0)] -> sphere(0.35),
                calc { k = k + 1 } -> ring,
            }
        } else {
            sphere(0.001)
        };
    }
}

#[test]
fn repeat_is_the_union_written_out_and_the_counter_chain() {
    let r = both::<Ring>();
    let hand = both::<RingByHand>();
    let chain = both::<RingChain>();
    let empty = picture(&interpreted(&Nothing::graph()));
    assert!(covered(&r, &empty) > 300, "the ring is not in the picture");
    assert!(r == hand, "repeat differs from the union written by hand");
    assert!(r == chain, "repeat differs from the counter chain");
}

pl_system! {
    pub system Row {
        param n = 1024;
        root row;
        node row = repeat i in 0..n { transform [translate(i, 0, 0)] -> sphere(0.4) };
    }
}

#[test]
fn repeat_makes_a_balanced_hierarchy() {
    // 1024 spheres in a row: the bounds of the repeat are 10 levels deep, so a ray down onto
    // one sphere meets a few boxes per level, where a counter chain's first box would hold
    // every later one (and a chain 1000 levels deep is past the default depth limit).
    assert!(RingChain::new().n(1000.0).build().is_err());
    let row = Row::new().build().unwrap();
    let mut cx = row.scratch();
    let mut rng = Rng(3);
    let mut hits = 0;
    for _ in 0..2000 {
        let x = rng.uniform() * 1023.0;
        let ray = nlcsg::ray::Ray::new(
            nlcsg::glam::DVec3::new(x, 5.0, 0.1),
            nlcsg::glam::DVec3::new(0.0, -1.0, 0.0),
        );
        hits += row.intersect(&ray, 0.0, f64::INFINITY, &mut cx).is_some() as u32;
    }
    assert!(hits > 1000, "{hits} hits");
    let per_ray = cx.stats.box_tests as f64 / 2000.0;
    assert!(
        per_ray < 60.0,
        "{per_ray} box tests per ray for 1024 instances"
    );
    // A state per instance and per range: linear in n, nothing per level of nesting.
    assert!(row.memory().cache_entries < 8 * 1024, "{:?}", row.memory());
}

#[test]
fn repeat_counts_are_checked() {
    for (n, bad) in [
        (2.5, true),
        (-1.0, true),
        (5000.0, true),
        (0.0, false),
        (4096.0, false),
    ] {
        let r = Ring::new().n(n).build();
        assert_eq!(r.is_err(), bad, "n = {n}");
        if let Err(e) = r {
            let e = e.to_string();
            assert!(
                e.contains("node `ring`") && e.contains("repeat i in 0..n"),
                "{e}"
            );
            assert!(e.contains(&format!("n = {n}")), "{e}");
        }
    }
    // The index and the range are the model's own: not parameters a user can set.
    assert_eq!(Ring::graph().param_names(), vec!["n".to_string()]);
    assert!(Ring::with_overrides(&[("i".into(), 1.0)]).is_err());
}

pl_system! {
    /// Instances told apart by `hash`: colour and finish vary per instance.
    pub system Varied {
        param n = 8;
        root all;
        node all = repeat i in 0..n {
            material {
                color: (hash(0), 0.5, 1 - hash(0)),
                specular: hash(1), shininess: 5 + 60 * hash(2), diffuse: 0.4 + 0.4 * i / n,
            } -> transform [rotate(y: degrees(2 * pi * i / n)), translate(1.4, 0, 0)] -> sphere(0.35)
        };
    }
}

#[test]
fn finish_varies_per_instance_and_hash_per_index() {
    let p = both::<Varied>();
    let i = interpreted(&Varied::graph());
    let mut cx = i.scratch();
    let mut shades = vec![];
    for k in 0..8 {
        let a = 2.0 * std::f64::consts::PI * k as f64 / 8.0;
        let target = nlcsg::glam::DVec3::new(1.4 * a.cos(), 0.0, -1.4 * a.sin());
        let o = target + nlcsg::glam::DVec3::new(0.0, 3.0, 0.0);
        let ray = nlcsg::ray::Ray::new(o, target - o);
        let hit = i.intersect(&ray, 0.0, f64::INFINITY, &mut cx).unwrap();
        shades.push(hit.shade);
    }
    for (a, k) in shades.iter().zip(0..) {
        for b in &shades[k + 1..] {
            assert_ne!(a.finish.specular, b.finish.specular);
            assert_ne!(a.color, b.color);
        }
    }
    // Each ray above was aimed where rotate(y: degrees(2 pi i / n)) puts instance i, the
    // placement of `rotate(y: 360 * i / n)`, and hit it (the unwraps); and it is a picture.
    let nothing = picture(&interpreted(&Nothing::graph()));
    assert!(covered(&p, &nothing) > 300);
}

pl_system! {
    pub system Nothing {
        root r;
        node r = empty;
    }
}

pl_system! {
    pub system Ball {
        root r;
        node r = transform [translate(0.3, 0, 0)] -> sphere(1);
    }
}

pl_system! {
    /// `empty` in every place a node can be.
    pub system EmptyEverywhere {
        param d = 2;
        root r;
        node r = union {
            empty,
            transform [translate(0.3, 0, 0)] -> difference { sphere(1), empty },
            intersection { sphere(2), empty },
            difference { empty, sphere(3) },
            transform [scale(2)] -> empty,
            material { color: (1, 0, 0) } -> empty,
            calc { d = d - 1 } -> empty,
            if d > 1 { empty } else { sphere(5) },
            union {},
            nil,
        };
        node nil = empty;
    }
}

#[test]
fn empty_is_nothing_in_every_position() {
    let nothing = both::<Nothing>();
    let ball = both::<Ball>();
    assert!(covered(&ball, &nothing) > 300);
    assert!(both::<EmptyEverywhere>() == ball);
    // The compiler simplified it away: the root union holds the ball and the S-node (whose
    // condition reads a parameter), nothing else.
    let g = EmptyEverywhere::graph();
    match &g.node(g.root).kind {
        NodeKind::Csg { children, .. } => assert_eq!(children.len(), 2),
        other => panic!("expected the union, got {other:?}"),
    }
    assert!(g.nodes.len() < 10, "{} nodes left", g.nodes.len());
}

/// A small deterministic generator, as in the other tests.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        (nlcsg::expr::mix64(self.0) >> 11) as f64 / (1u64 << 53) as f64
    }
}

pl_system! {
    /// A tree, used by the grove below.
    pub system Tree {
        param h = 1;
        param lean = 0;
        root t;
        node t = transform [rotate(z: lean)] -> union {
            material { color: (0.4, 0.25, 0.1), specular: 0.1 } -> cylinder(0, h, 0.08),
            material { color: (0.1, 0.5, 0.1) } -> transform [translate(0, h, 0)] -> sphere(0.35),
        };
    }

    /// Five trees varied per instance: `Tree` used as a node, with arguments.
    pub system Grove {
        param n = 5;
        root g;
        node g = repeat i in 0..n {
            transform [translate(i - 2, 0, 0)] -> Tree(h: 0.6 + 0.8 * hash(0), lean: 20 * hash(1) - 10)
        };
    }

    /// The same grove with the tree pasted in.
    pub system GrovePasted {
        param n = 5;
        param h = 1;
        param lean = 0;
        root g;
        node g = repeat i in 0..n {
            transform [translate(i - 2, 0, 0)] -> calc { h = 0.6 + 0.8 * hash(0); lean = 20 * hash(1) - 10 } -> t
        };
        node t = transform [rotate(z: lean)] -> union {
            material { color: (0.4, 0.25, 0.1), specular: 0.1 } -> cylinder(0, h, 0.08),
            material { color: (0.1, 0.5, 0.1) } -> transform [translate(0, h, 0)] -> sphere(0.35),
        };
    }
}

#[test]
fn a_used_system_is_the_system_pasted_in() {
    let grove = both::<Grove>();
    let pasted = both::<GrovePasted>();
    let nothing = picture(&interpreted(&Nothing::graph()));
    assert!(covered(&grove, &nothing) > 300);
    assert!(
        grove == pasted,
        "the composed grove differs from the pasted one"
    );
    // The tree's parameters are the grove's own (set by the use), not settable from outside.
    assert_eq!(Grove::graph().param_names(), vec!["n".to_string()]);
    // The tree is in the grove's graph once, not once per tree.
    let trees = Grove::graph()
        .nodes
        .iter()
        .filter(|n| matches!(n.kind, NodeKind::Primitive { .. }))
        .count();
    assert_eq!(trees, 2, "a cylinder and a sphere");
    // Each tree differs: the heights vary with the instance.
    let g = Grove::new().build().unwrap();
    assert!(g.bounds().max.y > 1.0 + 0.35);
}

pl_system! {
    /// A material and a transform written once, applied to several nodes.
    pub system Wrapped {
        root r;
        node r = union {
            paint -> lift -> sphere(0.5),
            paint -> transform [translate(1.2, 0, 0)] -> lift -> box(-0.3, -0.3, -0.3, 0.3, 0.3, 0.3),
        };
        node paint = material { color: (0.8, 0.2, 0.1), specular: 0.6, shininess: 50 };
        node lift = transform [translate(0, 0.4, 0), rotate(y: 30)];
    }

    pub system WrappedByHand {
        root r;
        node r = union {
            material { color: (0.8, 0.2, 0.1), specular: 0.6, shininess: 50 }
                -> transform [translate(0, 0.4, 0), rotate(y: 30)] -> sphere(0.5),
            material { color: (0.8, 0.2, 0.1), specular: 0.6, shininess: 50 }
                -> transform [translate(1.2, 0, 0)] -> transform [translate(0, 0.4, 0), rotate(y: 30)]
                -> box(-0.3, -0.3, -0.3, 0.3, 0.3, 0.3),
        };
    }
}

#[test]
fn a_wrapper_is_its_body_around_each_child() {
    let nothing = picture(&interpreted(&Nothing::graph()));
    let w = both::<Wrapped>();
    assert!(covered(&w, &nothing) > 300);
    assert!(w == both::<WrappedByHand>());
}

pl_system! {
    /// A ball, sized by its parameter.
    pub system Bead {
        param r = 0.3;
        root b;
        node b = sphere(r);
    }

    /// Two balls side by side: `Bead` used twice, with its own arguments each.
    pub system Pair {
        param s = 1;
        root p;
        node p = union {
            transform [translate(-0.5, 0, 0)] -> Bead(r: 0.2 * s),
            transform [translate(0.5, 0, 0)] -> Bead(),
        };
    }

    /// A diamond of uses: `Bead` directly, and through `Pair` (twice, with other arguments).
    pub system Diamond {
        root d;
        node d = union {
            transform [translate(0, 0.8, 0)] -> Pair(s: 2),
            transform [translate(0, -0.8, 0)] -> Pair(),
            Bead(r: 0.45),
        };
    }

    /// The same written out by hand.
    pub system DiamondByHand {
        root d;
        node d = union {
            transform [translate(0, 0.8, 0)] -> union {
                transform [translate(-0.5, 0, 0)] -> sphere(0.4),
                transform [translate(0.5, 0, 0)] -> sphere(0.3),
            },
            transform [translate(0, -0.8, 0)] -> union {
                transform [translate(-0.5, 0, 0)] -> sphere(0.2),
                transform [translate(0.5, 0, 0)] -> sphere(0.3),
            },
            sphere(0.45),
        };
    }
}

/// A used system is in a model once, however many paths use it: a chain of 600 systems each
/// using the one before took 12 s and 3.3 GB to check (each system held a copy of every one
/// below it, renamed at each level), and a file of 40 systems each using the two before held
/// 2^27 nodes. Now each system's own nodes appear once in the model of any system above, and
/// a system used through several paths, with other arguments on each, draws as written out.
#[test]
fn a_system_used_by_many_paths_is_in_the_model_once() {
    let diamond = both::<Diamond>();
    assert!(
        diamond == both::<DiamondByHand>(),
        "the diamond differs from the same by hand"
    );
    let spheres = |g: &Graph| {
        g.nodes
            .iter()
            .filter(|n| matches!(n.kind, NodeKind::Primitive { .. }))
            .count()
    };
    assert_eq!(spheres(&Diamond::graph()), 1, "Bead is in Diamond once");
    // A chain, and a Fibonacci of uses, in a model file.
    let mut chain = String::from("system S0 { root a; node a = sphere(1); }\n");
    for i in 1..600 {
        chain += &format!(
            "system S{i} {{ root a; node a = union {{ S{}(), transform [translate(0.1, 0, 0)] -> sphere(0.01) }}; }}\n",
            i - 1
        );
    }
    let (file, _) = nlcsg::model_file::check(&chain, None).unwrap();
    assert!(
        file.graph.nodes.len() <= 4 * 600,
        "{} nodes",
        file.graph.nodes.len()
    );
    assert!(
        file.graph
            .nodes
            .iter()
            .all(|n| n.name.matches("::").count() <= 1),
        "names say the system, not the path"
    );
    let mut fib = String::from(
        "system F0 { root a; node a = sphere(1); }\nsystem F1 { root a; node a = sphere(0.5); }\n",
    );
    for i in 2..40 {
        fib += &format!(
            "system F{i} {{ root a; node a = union {{ F{}(), transform [translate(0.1, 0, 0)] -> F{}() }}; }}\n",
            i - 1,
            i - 2
        );
    }
    let (file, _) = nlcsg::model_file::check(&fib, None).unwrap();
    assert!(
        file.graph.nodes.len() <= 4 * 40,
        "{} nodes",
        file.graph.nodes.len()
    );
    let m = interpreted(&file.graph);
    // Its right-most path shifts 0.1 at each of 19 levels down to F1 (F0's ball is to the left).
    assert!((m.bounds().max.x - 2.9).abs() < 1e-9, "{:?}", m.bounds());
}
