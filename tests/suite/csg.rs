//! CSG laws on random rays: the span algebra against point membership, and the interpreter's
//! first hits through union, intersection and difference against the solids they describe.

use crate::common::Rng;
use nlcsg::builder::*;
use nlcsg::glam::DVec3;
use nlcsg::graph::Graph;
use nlcsg::model::Model;
use nlcsg::primitive::Shape;
use nlcsg::ray::Ray;
use nlcsg::span::{self, SpanList};
use nlcsg::Interpreter;

fn random_shape(rng: &mut Rng) -> Shape {
    match rng.next_u64() % 3 {
        0 => Shape::Sphere {
            radius: rng.range(0.3, 1.2),
        },
        1 => {
            let min = DVec3::new(
                rng.range(-1.2, 0.0),
                rng.range(-1.2, 0.0),
                rng.range(-1.2, 0.0),
            );
            let size = DVec3::new(
                rng.range(0.2, 1.5),
                rng.range(0.2, 1.5),
                rng.range(0.2, 1.5),
            );
            Shape::Box {
                min,
                max: min + size,
            }
        }
        _ => {
            let y0 = rng.range(-1.2, 0.0);
            Shape::Cylinder {
                y0,
                y1: y0 + rng.range(0.3, 2.0),
                radius: rng.range(0.2, 1.0),
            }
        }
    }
}

/// Membership of the combined spans equals the boolean combination of memberships, and the
/// algebra obeys its laws: commutativity, `A∖B` disjoint from `B`, `A∖(B∪C) = (A∖B)∖C`.
#[test]
fn span_algebra_matches_point_membership() {
    let mut rng = Rng(1);
    for _ in 0..3000 {
        let (a, b, c) = (
            random_shape(&mut rng),
            random_shape(&mut rng),
            random_shape(&mut rng),
        );
        let ray = rng.ray_at_origin(4.0, 0.8);
        let spans = |s: &Shape| {
            let mut l = SpanList::new();
            s.spans(&ray, &mut l);
            l
        };
        let (sa, sb, sc) = (spans(&a), spans(&b), spans(&c));
        let mut u = SpanList::new();
        let mut u2 = SpanList::new();
        let mut i = SpanList::new();
        let mut d = SpanList::new();
        let mut bc = SpanList::new();
        let mut d_bc = SpanList::new();
        let mut d_b = SpanList::new();
        let mut d_b_c = SpanList::new();
        span::union(&sa, &sb, &mut u);
        span::union(&sb, &sa, &mut u2);
        span::intersection(&sa, &sb, &mut i);
        span::difference(&sa, &sb, &mut d);
        span::union(&sb, &sc, &mut bc);
        span::difference(&sa, &bc, &mut d_bc);
        span::difference(&sa, &sb, &mut d_b);
        span::difference(&d_b, &sc, &mut d_b_c);
        let bounds: Vec<f64> = [&sa, &sb, &sc]
            .iter()
            .flat_map(|l| l.iter().flat_map(|s| [s.enter.t, s.exit.t]))
            .collect();
        for k in 0..300 {
            let t = -1.0 + 4.0 * k as f64 / 300.0;
            if bounds.iter().any(|b| (b - t).abs() < 1e-9) {
                continue;
            }
            let p = ray.at(t);
            let (ia, ib, ic) = (a.contains(p), b.contains(p), c.contains(p));
            assert_eq!(span::contains(&u, t), ia || ib);
            assert_eq!(span::contains(&u2, t), ia || ib);
            assert_eq!(span::contains(&i, t), ia && ib);
            assert_eq!(span::contains(&d, t), ia && !ib);
            assert!(!(span::contains(&d, t) && ib));
            assert_eq!(span::contains(&d_bc, t), span::contains(&d_b_c, t));
            assert_eq!(span::contains(&d_bc, t), ia && !ib && !ic);
        }
    }
}

fn leaf(b: &mut GraphBuilder, name: &str, s: &Shape) -> nlcsg::NodeId {
    let kind = match *s {
        Shape::Sphere { radius } => sphere(radius),
        Shape::Box { min, max } => cuboid(min.to_array(), max.to_array()),
        Shape::Cylinder { y0, y1, radius } => cylinder(y0, y1, radius),
        _ => unreachable!(),
    };
    b.add(name, kind)
}

fn two_shape_graph(op: &str, a: &Shape, b_shape: &Shape, shift: DVec3) -> Graph {
    let mut b = GraphBuilder::new(op);
    let na = leaf(&mut b, "a", a);
    let nb0 = leaf(&mut b, "b", b_shape);
    let nb = b.add(
        "moved",
        transform(
            [
                translate(shift.x, shift.y, shift.z),
                rotate([0.3, 1.0, 0.2], 25.0),
            ],
            nb0,
        ),
    );
    let root = match op {
        "union" => b.add("root", union([na, nb])),
        "intersection" => b.add("root", intersection([na, nb])),
        _ => b.add("root", difference([na, nb])),
    };
    b.finish(root).unwrap()
}

/// The interpreter's first hit through each CSG operator is a crossing of the combined solid,
/// and nothing is crossed before it.
#[test]
fn interpreter_first_hits_are_the_first_crossings_of_the_solid() {
    let mut rng = Rng(2);
    let mut hits = 0;
    for case in 0..600 {
        let op = ["union", "intersection", "difference"][case % 3];
        let (a, bs) = (random_shape(&mut rng), random_shape(&mut rng));
        let shift = rng.unit_vector() * rng.range(0.0, 0.6);
        let g = two_shape_graph(op, &a, &bs, shift);
        let model = Interpreter::new(&g, &[]).unwrap();
        let m = nlcsg::transform::AffineMap::fuse(
            &[
                translate(shift.x, shift.y, shift.z),
                rotate([0.3, 1.0, 0.2], 25.0),
            ],
            &nlcsg::expr::Env::empty(),
        )
        .unwrap();
        let inside = |p: DVec3| {
            let ia = a.contains(p);
            let ib = bs.contains(m.local_from_parent.transform_point3(p));
            match op {
                "union" => ia || ib,
                "intersection" => ia && ib,
                _ => ia && !ib,
            }
        };
        let mut cx = model.scratch();
        for _ in 0..40 {
            let ray = rng.ray_at_origin(4.0, 0.8);
            let hit = model.intersect(&ray, 0.0, f64::INFINITY, &mut cx);
            let step = 1e-6 / ray.dir.length();
            let t_hit = hit.map_or(10.0 / ray.dir.length(), |h| h.t);
            let before = inside(ray.origin);
            for k in 1..400 {
                let t = t_hit * k as f64 / 400.0;
                if t < t_hit - step {
                    assert_eq!(
                        inside(ray.at(t)),
                        before,
                        "{op}: a crossing before the hit at {t_hit}"
                    );
                }
            }
            if let Some(h) = hit {
                hits += 1;
                assert_ne!(
                    inside(ray.at(h.t - step)),
                    inside(ray.at(h.t + step)),
                    "{op}: no crossing at the hit"
                );
                let n = h.normal.normalize();
                let outside_side = ray.at(h.t) + n * 1e-6;
                assert!(
                    !inside(outside_side),
                    "{op}: the normal points into the solid"
                );
            }
        }
    }
    assert!(
        hits > 5000,
        "too few hits ({hits}) for the test to mean anything"
    );
}

/// A ray whose origin is inside the difference sees the cut face first.
#[test]
fn difference_exposes_the_cut_surface() {
    let mut b = GraphBuilder::new("cut");
    let cube = b.add("cube", cuboid([-1.0; 3], [1.0; 3]));
    let ball = b.add("ball", sphere(0.5));
    let root = b.add("root", difference([cube, ball]));
    let g = b.finish(root).unwrap();
    let model = Interpreter::new(&g, &[]).unwrap();
    let mut cx = model.scratch();
    // From the centre (inside the hole) outwards: first the sphere's surface at 0.5, with the
    // normal pointing back into the hole.
    let h = model
        .intersect(
            &Ray::new(DVec3::ZERO, DVec3::X),
            0.0,
            f64::INFINITY,
            &mut cx,
        )
        .unwrap();
    assert!((h.t - 0.5).abs() < 1e-12);
    assert!(h.normal.normalize().dot(DVec3::X) < -0.999);
}
