//! The graph and its interpreter against the explicit scene the recursion describes: the same
//! hits as the expansion, bounds that contain every instance, memory that does not grow with
//! depth, and bad models rejected with the culprit named.

use crate::common::Rng;
use nlcsg::bounds::Aabb;
use nlcsg::builder::*;
use nlcsg::expand::expand;
use nlcsg::expr::{child_instance, Env, Expr, Func};
use nlcsg::glam::DVec3;
use nlcsg::graph::{CsgOp, Graph, NodeId, NodeKind};
use nlcsg::model::Model;
use nlcsg::prepared::Options;
use nlcsg::primitive::Shape;
use nlcsg::transform::AffineMap;
use nlcsg::{Error, Interpreter};
use nlcsg_models::{menger, sierpinski};

/// A model that uses every node kind, a parameter-dependent transform and `hash`.
fn bush() -> Graph {
    let mut b = GraphBuilder::new("bush");
    let depth = b.param("depth", 3.0);
    let len = b.param("len", 1.0);
    let branch = b.declare("branch");
    let stem = b.add("stem", cylinder(0.0, len, Expr::from(len) * 0.08));
    let tip = b.add("tip", sphere(Expr::from(len) * 0.12));
    let wobble = Expr::Hash(vec![Expr::from(depth)].into()) * 40.0 - 20.0;
    let left = b.anon(transform(
        [
            translate(0.0, len, 0.0),
            rotate([0.0, 0.0, 1.0], wobble.clone() + 35.0),
            scale(0.7),
        ],
        branch,
    ));
    let right = b.anon(transform(
        [
            translate(0.0, len, 0.0),
            rotate([1.0, 0.0, 0.0], -wobble - 30.0),
            scale(0.65),
        ],
        branch,
    ));
    let kids = b.add("kids", union([stem, left, right]));
    let knot = b.add("knot", difference([kids, tip]));
    let next = b.add("next", calc([(depth, depth - 1.0)], knot));
    let leafy = b.add(
        "leafy",
        NodeKind::Material {
            spec: Box::new(nlcsg::builder::material_spec(
                [Expr::from(0.2), Expr::Hash(Box::new([])), Expr::from(0.1)],
                Default::default(),
            )),
            child: tip,
        },
    );
    b.define(branch, select(Expr::from(depth).gt(0.0), next, leafy));
    b.finish(branch).unwrap()
}

fn same_hits(g: &Graph, values: &[f64], rays: usize, spread: f64, seed: u64) {
    let model = Interpreter::new(g, values).unwrap();
    let flat_graph = expand(g, values, 1 << 20).unwrap();
    assert!(
        flat_graph.nodes.len() > 20,
        "the expansion is too small to compare"
    );
    let flat = Interpreter::new(&flat_graph, &[]).unwrap();
    let mut rng = Rng(seed);
    let (mut c1, mut c2) = (model.scratch(), flat.scratch());
    let mut hits = 0;
    for _ in 0..rays {
        let ray = rng.ray_at_origin(5.0, spread);
        let a = model.intersect(&ray, 0.0, f64::INFINITY, &mut c1);
        let b = flat.intersect(&ray, 0.0, f64::INFINITY, &mut c2);
        match (a, b) {
            (None, None) => {}
            (Some(a), Some(b)) => {
                hits += 1;
                assert!(
                    (a.t - b.t).abs() <= 1e-12 * a.t.abs().max(1.0),
                    "t {} vs {}",
                    a.t,
                    b.t
                );
                let (na, nb) = (a.normal.normalize(), b.normal.normalize());
                assert!(na.dot(nb) > 1.0 - 1e-9, "normals {na} vs {nb}");
                assert_eq!(a.shade, b.shade);
            }
            _ => panic!("graph hit {a:?} but the expansion hit {b:?}"),
        }
        assert_eq!(
            model.occluded(&ray, 0.0, f64::INFINITY, &mut c1),
            flat.occluded(&ray, 0.0, f64::INFINITY, &mut c2)
        );
    }
    assert!(hits > rays / 20, "only {hits} of {rays} rays hit");
}

#[test]
fn graphs_hit_like_their_expansions() {
    same_hits(&sierpinski::graph(), &[3.0, 0.0, 0.0], 3000, 1.0, 3);
    same_hits(&menger::graph(), &[2.0], 3000, 1.0, 4);
    let bush = bush();
    same_hits(&bush, &bush.defaults(), 4000, 1.5, 5);
}

/// Surface points of every instance, in the frame of `id`'s output; checks on the way that
/// each (node, state) box in the cache contains the points of its subgraph.
fn check_bounds(
    model: &Interpreter,
    id: NodeId,
    params: &mut Vec<f64>,
    instance: u64,
    rng: &mut Rng,
) -> Vec<DVec3> {
    let g = model.graph();
    fn env_of(params: &[f64], instance: u64) -> Env<'_> {
        Env::new(params, instance)
    }
    let points: Vec<DVec3> = match &g.node(id).kind {
        NodeKind::Primitive { shape, args } => {
            let a: Vec<f64> = args
                .iter()
                .map(|e| e.eval(&env_of(params, instance)))
                .collect();
            let s = Shape::from_args(*shape, &a).unwrap();
            (0..64)
                .map(|_| s.surface_point(rng.uniform(), rng.uniform(), rng.uniform()))
                .collect()
        }
        NodeKind::Csg { op, children } => {
            let mut per_child = vec![];
            for (i, &c) in children.iter().enumerate() {
                per_child.push(check_bounds(
                    model,
                    c,
                    params,
                    child_instance(instance, i),
                    rng,
                ));
            }
            match op {
                // The result of a union is all of it; of a difference, part of the first child.
                CsgOp::Union => per_child.concat(),
                CsgOp::Difference => per_child.swap_remove(0),
                // Of an intersection, part of every child: keep what lies in all their boxes.
                CsgOp::Intersection => {
                    let boxes: Vec<Aabb> = children
                        .iter()
                        .enumerate()
                        .map(|(i, &c)| {
                            model
                                .state_bounds(c, params, child_instance(instance, i))
                                .unwrap()
                        })
                        .collect();
                    per_child
                        .concat()
                        .into_iter()
                        .filter(|p| boxes.iter().all(|b| b.expanded(1e-9).contains(*p)))
                        .collect()
                }
            }
        }
        NodeKind::Transform { ops, child } => {
            assert!(nlcsg::warp::nonlinear_is_identity(ops, params));
            let m = AffineMap::fuse_affine_part(ops, &env_of(params, instance)).unwrap();
            check_bounds(model, *child, params, instance, rng)
                .into_iter()
                .map(|p| m.parent_from_local.transform_point3(p))
                .collect()
        }
        NodeKind::Calc { assign, child } => {
            let saved = params.clone();
            for (p, e) in assign {
                params[p.index()] = e.eval(&env_of(params, instance));
            }
            let r = check_bounds(model, *child, params, instance, rng);
            *params = saved;
            r
        }
        NodeKind::Select {
            branches,
            otherwise,
        } => {
            let next = branches
                .iter()
                .find(|b| b.0.eval(&env_of(params, instance)) != 0.0)
                .map_or(*otherwise, |b| b.1);
            check_bounds(model, next, params, instance, rng)
        }
        NodeKind::Material { child, .. } => check_bounds(model, *child, params, instance, rng),
        NodeKind::Fail { .. } => vec![],
    };
    let b: Aabb = model
        .state_bounds(id, params, instance)
        .expect("every state of these small models is cached");
    let slack = b.expanded(1e-9);
    for p in &points {
        assert!(
            slack.contains(*p),
            "node `{}`: {p} outside {b:?}",
            g.node(id).name
        );
    }
    points
}

#[test]
fn cached_bounds_contain_every_instance_surface() {
    let mut rng = Rng(6);
    for (g, values) in [
        (sierpinski::graph(), vec![4.0, 0.0, 0.0]),
        (menger::graph(), vec![2.0]),
        (bush(), bush().defaults()),
    ] {
        let model = Interpreter::new(&g, &values).unwrap();
        let mut params = values.clone();
        let pts = check_bounds(&model, model.graph().root, &mut params, 0, &mut rng);
        assert!(pts.len() > 100);
        for p in pts {
            assert!(model.bounds().expanded(1e-9).contains(p));
        }
    }
}

#[test]
fn model_state_stays_small_and_flat_as_depth_grows() {
    let g = sierpinski::graph();
    let bytes: Vec<usize> = [6.0, 10.0, 14.0]
        .iter()
        .map(|&d| {
            Interpreter::new(&g, &[d, 0.0, 0.0])
                .unwrap()
                .memory()
                .total_bytes()
        })
        .collect();
    for b in &bytes {
        assert!(*b < 100_000, "model state {bytes:?} is not under 100 KB");
    }
    assert!(
        bytes[2] < 3 * bytes[0],
        "model state grows with depth: {bytes:?}"
    );
}

#[test]
fn constant_parts_are_folded_once() {
    use nlcsg::transform::TOp;
    let g = nlcsg::graph::folded(&sierpinski::graph());
    let mut affine = 0;
    for n in &g.nodes {
        if let NodeKind::Transform { ops, .. } = &n.kind {
            if ops.iter().any(|op| matches!(op, TOp::Taper { .. })) {
                continue;
            }
            assert_eq!(ops.len(), 1, "a constant list fuses into one matrix");
            assert!(matches!(ops[0], TOp::Matrix(_)));
            affine += 1;
        }
    }
    assert_eq!(affine, 4, "the four corner transforms");
}

fn runaway(step: f64) -> Graph {
    let mut b = GraphBuilder::new("runaway");
    let depth = b.param("depth", 1.0);
    let tet = b.declare("tet");
    let next = b.add("next", calc([(depth, depth + step)], tet));
    let leaf = b.add("leaf", sphere(1.0));
    b.define(tet, select(Expr::from(depth).gt(0.0), next, leaf));
    b.finish(tet).unwrap()
}

#[test]
fn recursion_that_never_turns_is_a_typed_error() {
    // depth grows: the S-node's condition never turns.
    match Interpreter::new(&runaway(1.0), &[1.0]) {
        Err(Error::NonTerminating { node, message }) => {
            assert!(message.contains("deeper than"), "{message}");
            assert!(!node.is_empty());
        }
        other => panic!("expected a non-termination error, got {:?}", other.err()),
    }
    // depth stays: the same state comes round again.
    match Interpreter::new(&runaway(0.0), &[1.0]) {
        Err(Error::NonTerminating { message, .. }) => {
            assert!(
                message.contains("same parameters") && message.contains("depth = 1"),
                "{message}"
            )
        }
        other => panic!("expected a non-termination error, got {:?}", other.err()),
    }
    // And when the condition does turn, it is fine.
    assert!(Interpreter::new(&runaway(-1.0), &[5.0]).is_ok());
}

#[test]
fn recursion_that_never_turns_is_refused_whatever_the_bounds_cap() {
    // With no room in the cache the build once stopped walking, proved nothing, and left the
    // traversal to cut the recursion off while rendering. States past the cap are walked as
    // well now: the same error as with the cache.
    let options = Options {
        max_depth: 300,
        bounds_cap: 0,
        ..Options::default()
    };
    match Interpreter::with_options(&runaway(1.0), &[1.0], options) {
        Err(Error::NonTerminating { message, .. }) => {
            assert!(message.contains("deeper than 300"), "{message}")
        }
        other => panic!("expected a non-termination error, got {:?}", other.err()),
    }
    // And a recursion that ends builds past the cap, drawing as it does with the cache.
    let ends = Interpreter::with_options(&runaway(-1.0), &[5.0], options).unwrap();
    assert!(!ends.prepared().depth_proven());
    let mut cx = ends.scratch();
    let ray = nlcsg::Ray::new(DVec3::new(0.0, 0.0, -5.0), DVec3::Z);
    let hit = ends.intersect(&ray, 0.0, f64::INFINITY, &mut cx).unwrap();
    assert!((hit.t - 4.0).abs() < 1e-12, "{}", hit.t);
    assert_eq!(cx.stats.recursion_cutoffs, 0);
}

#[test]
fn a_cycle_without_an_s_node_is_rejected() {
    let mut b = GraphBuilder::new("loop");
    let a = b.declare("a");
    let t = b.add("shrink", transform([scale(0.5)], a));
    let ball = b.add("ball", sphere(1.0));
    b.define(a, union([ball, t]));
    let e = b.finish(a).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("no S-node") && text.contains("shrink"),
        "{text}"
    );
}

#[test]
fn impossible_arguments_name_the_node_and_the_state() {
    // A radius that turns negative three levels down.
    let mut b = GraphBuilder::new("shrinking");
    let depth = b.param("depth", 4.0);
    let r = b.param("r", 1.0);
    let node = b.declare("level");
    let next = b.add("next", calc([(depth, depth - 1.0), (r, r - 0.4)], node));
    let ball = b.add("ball", sphere(r));
    let both = b.add("both", union([ball, next]));
    b.define(node, select(Expr::from(depth).gt(0.0), both, ball));
    let g = b.finish(node).unwrap();
    let e = Interpreter::new(&g, &[4.0, 1.0]).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("`ball`") && text.contains("radius must be > 0"),
        "{text}"
    );
    assert!(text.contains("r = -0.2"), "the state is named: {text}");
    assert!(Interpreter::new(&g, &[2.0, 1.0]).is_ok());

    // A NaN from an expression: sqrt of a negative parameter.
    let mut b = GraphBuilder::new("nan");
    let k = b.param("k", -1.0);
    let ball = b.add("root_ball", sphere(Expr::call(Func::Sqrt, vec![k.into()])));
    let g = b.finish(ball).unwrap();
    let text = Interpreter::new(&g, &[-1.0]).unwrap_err().to_string();
    assert!(
        text.contains("`root_ball`") && text.contains("NaN"),
        "{text}"
    );

    // A NaN parameter value is rejected by name.
    let text = Interpreter::new(&sierpinski::graph(), &[f64::NAN, 0.0, 0.0])
        .unwrap_err()
        .to_string();
    assert!(text.contains("`depth`") && text.contains("NaN"), "{text}");
    let text = sierpinski::graph()
        .values_with(&[("size".into(), 2.0)])
        .unwrap_err()
        .to_string();
    assert!(text.contains("`size`") && text.contains("depth"), "{text}");
}

#[test]
fn singular_transforms_name_their_node() {
    let mut b = GraphBuilder::new("flat");
    let s = b.param("s", 0.0);
    let ball = b.add("ball", sphere(1.0));
    let squash = b.add("squash", transform([scale3(1.0, s, 1.0)], ball));
    let g = b.finish(squash).unwrap();
    let text = Interpreter::new(&g, &[0.0]).unwrap_err().to_string();
    assert!(
        text.contains("`squash`") && text.contains("singular"),
        "{text}"
    );
}

/// A small one-sample render on one thread.
fn one_sample(width: u32, height: u32) -> nlcsg::render::RenderSettings {
    nlcsg::render::RenderSettings {
        width,
        height,
        spp: 1,
        threads: Some(1),
        progress: false,
        ..Default::default()
    }
}

/// The plant models at their defaults keep under the paper's 100 KB of model state, as
/// `--stats` reports it for their compiled renderers, and a hundred varied palms under 1 MB.
#[test]
fn every_plant_keeps_under_100_kb_and_a_hundred_palms_under_1_mb() {
    let bytes = |name: &str, overrides: &[(String, f64)]| {
        let b = nlcsg::models::find(name).unwrap();
        let model = (b.compiled)(overrides, Default::default()).unwrap();
        model.memory().total_bytes()
    };
    for name in ["palm", "palms", "fence", "conifer"] {
        let b = bytes(name, &[]);
        assert!(b < 100_000, "{name}: {b} bytes of model state");
    }
    let grove = bytes("palms", &[("count".to_string(), 100.0)]);
    assert!(grove < 1_000_000, "100 palms: {grove} bytes of model state");
}

/// Packed state maps are the maps, bit for bit: the fence (hash-varied climbers, hundreds of
/// maps) renders the same picture packed and not, compiled and interpreted, in less memory.
#[test]
fn packed_state_maps_give_the_same_picture_in_less_memory() {
    use nlcsg::graph::packed_maps::PackMaps;
    let b = nlcsg::models::find("fence").unwrap();
    let settings = one_sample(48, 36);
    let scene = (b.scene)();
    let options = |pack_maps| nlcsg::prepared::Options {
        pack_maps,
        ..Default::default()
    };
    let (g, values) = ((b.graph)(), (b.graph)().defaults());
    let mut pictures = vec![];
    let mut bytes = vec![];
    for pack in [PackMaps::Always, PackMaps::Never] {
        let compiled = (b.compiled)(&[], options(pack)).unwrap();
        let interpreted = Interpreter::with_options(&g, &values, options(pack)).unwrap();
        for model in [&*compiled as &dyn nlcsg::model::Model, &interpreted] {
            let r = nlcsg::render::render(model, &scene, &settings).unwrap();
            pictures.push(r.film.to_rgb8());
        }
        let m = compiled.memory();
        assert_eq!(m.state_maps_packed, pack == PackMaps::Always, "{m:?}");
        assert!(m.state_maps > 100, "{m:?}");
        bytes.push(m.total_bytes());
    }
    assert!(pictures.windows(2).all(|w| w[0] == w[1]));
    assert!(pictures[0].iter().any(|&v| v > 40), "a black picture");
    // The fence's maps are mostly turns about the vertical and moves: packed, they take
    // well under their 96 bytes each.
    assert!(bytes[0] + 8_000 < bytes[1], "{bytes:?}");
}

#[test]
fn pass_through_nodes_keep_no_states_and_a_full_cache_keeps_no_index() {
    // C-, S- and material nodes have their child's box: they keep no state of their own, so
    // a Sierpinski level (an S-node, a C-node, a T-node and the union of four) costs the cache
    // two states, not four.
    let g = sierpinski::graph();
    let m = Interpreter::new(&g, &[6.0, 0.0, 0.0]).unwrap().memory();
    assert!(m.cache_entries <= 6 * 7, "{m:?}");
    // A cache past its cap keeps its index (states below the cap are found again by key),
    // and renders the same picture as a full one.
    let b = nlcsg::models::find("menger").unwrap();
    let full = Interpreter::new(&(b.graph)(), &(b.graph)().defaults()).unwrap();
    let capped = Interpreter::with_options(
        &(b.graph)(),
        &(b.graph)().defaults(),
        nlcsg::prepared::Options {
            bounds_cap: 40,
            ..Default::default()
        },
    )
    .unwrap();
    let settings = one_sample(40, 30);
    let scene = (b.scene)();
    let a = nlcsg::render::render(&full, &scene, &settings).unwrap();
    let c = nlcsg::render::render(&capped, &scene, &settings).unwrap();
    assert_eq!(a.film.to_rgb8(), c.film.to_rgb8());
    let (f, c) = (full.memory(), capped.memory());
    assert_eq!(c.cache_entries, 40);
    // Its index costs bytes per entry that the full cache does not spend.
    assert!(
        c.cache_bytes / c.cache_entries > f.cache_bytes / f.cache_entries + 30,
        "{f:?} {c:?}"
    );
}
