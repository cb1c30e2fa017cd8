//! Properties of every primitive on random rays (as pbrt tests its shapes): spans agree with
//! the inside test, hits lie on the surface with normals facing the ray's origin side, and a
//! ray leaving a convex primitive never hits it again.

use nlcsg::glam::DVec3;
use nlcsg::primitive::{Shape, ShapeKind};
use nlcsg::ray::Ray;
use nlcsg::span::SpanList;
use proptest::prelude::*;

fn shape_strategy() -> impl Strategy<Value = Shape> {
    let sphere = (0.1f64..2.0).prop_map(|radius| Shape::Sphere { radius });
    let cuboid = (
        prop::array::uniform3(-1.5f64..0.0),
        prop::array::uniform3(0.05f64..1.5),
    )
        .prop_map(|(lo, size)| {
            let min = DVec3::from_array(lo);
            Shape::Box {
                min,
                max: min + DVec3::from_array(size),
            }
        });
    let cylinder =
        (-1.5f64..0.0, 0.05f64..2.0, 0.05f64..1.5).prop_map(|(y0, h, radius)| Shape::Cylinder {
            y0,
            y1: y0 + h,
            radius,
        });
    let cone = (-1.5f64..0.0, 0.0f64..1.5, 0.05f64..2.0, 0.0f64..1.5)
        .prop_filter("a cone needs a radius", |c| c.1 + c.3 > 0.05)
        .prop_map(|(y0, r0, h, r1)| Shape::Cone {
            y0,
            r0,
            y1: y0 + h,
            r1,
        });
    let torus = (0.3f64..1.5, 0.05f64..0.95).prop_map(|(major, f)| Shape::Torus {
        major,
        minor: major * f,
    });
    prop_oneof![sphere, cuboid, cylinder, cone, torus]
}

fn unit(v: [f64; 3]) -> DVec3 {
    let d = DVec3::from_array(v);
    if d.length() < 1e-3 {
        DVec3::X
    } else {
        d.normalize()
    }
}

/// A ray from outside the shape's bounding sphere towards a point near its centre.
fn ray_towards(shape: &Shape, from: [f64; 3], to: [f64; 3], speed: f64) -> Ray {
    let (c, r) = shape.bounds().bounding_sphere();
    let o = c + unit(from) * (r * 1.5 + 0.1);
    let target = c + DVec3::from_array(to) * r * 0.8;
    Ray::new(o, (target - o).normalize() * speed)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Points of the ray are inside the solid exactly where the spans say (away from the
    /// boundaries, where rounding decides).
    #[test]
    fn spans_agree_with_inside_test(
        shape in shape_strategy(),
        from in prop::array::uniform3(-1.0f64..1.0),
        to in prop::array::uniform3(-1.0f64..1.0),
        speed in 0.2f64..5.0,
    ) {
        let ray = ray_towards(&shape, from, to, speed);
        let mut spans = SpanList::new();
        shape.spans(&ray, &mut spans);
        for w in spans.windows(2) {
            prop_assert!(w[0].exit.t <= w[1].enter.t, "spans overlap: {spans:?}");
        }
        let t_end = 2.0 * (ray.origin.length() + 5.0) / ray.dir.length();
        for i in 0..200 {
            let t = t_end * i as f64 / 200.0;
            let near_boundary = spans.iter().any(|s| {
                (s.enter.t - t).abs() < 1e-6 || (s.exit.t - t).abs() < 1e-6
            });
            if near_boundary {
                continue;
            }
            let in_spans = nlcsg::span::contains(&spans, t);
            prop_assert_eq!(in_spans, shape.contains(ray.at(t)), "t = {} shape {:?}", t, shape);
        }
    }

    /// A first hit from outside lies on the surface, and its normal faces the ray's origin side
    /// and agrees with the shape's normal at that point.
    #[test]
    fn hits_are_on_the_surface_with_normals_facing_the_origin(
        shape in shape_strategy(),
        from in prop::array::uniform3(-1.0f64..1.0),
        to in prop::array::uniform3(-1.0f64..1.0),
        speed in 0.2f64..5.0,
    ) {
        let ray = ray_towards(&shape, from, to, speed);
        if let Some((t, n)) = shape.first_hit(&ray, 0.0, f64::INFINITY) {
            let p = ray.at(t);
            let n = n.normalize();
            prop_assert!(n.dot(ray.dir) < 0.0, "normal {n} does not face the origin at {p}");
            prop_assert!(shape.contains(p - n * 1e-7), "just inside {p} is not inside");
            prop_assert!(!shape.contains(p + n * 1e-7), "just outside {p} is inside");
            let m = shape.normal_at(p).normalize();
            prop_assert!(m.dot(n) > 0.999, "normal {n} vs normal_at {m}");
        }
    }

    /// A ray leaving a convex primitive from a point of its surface, on its normal's side,
    /// never hits it again.
    #[test]
    fn leaving_a_convex_primitive_never_rehits_it(
        shape in shape_strategy(),
        uvw in prop::array::uniform3(0.0f64..1.0),
        dir in prop::array::uniform3(-1.0f64..1.0),
    ) {
        prop_assume!(shape.kind() != ShapeKind::Torus);
        let p = shape.surface_point(uvw[0], uvw[1], uvw[2]);
        let n = shape.normal_at(p).normalize();
        let mut d = unit(dir);
        if d.dot(n) < 0.0 {
            d = -d;
        }
        prop_assume!(d.dot(n) > 1e-3);
        let ray = Ray::new(p, d);
        let hit = shape.first_hit(&ray, 1e-9, f64::INFINITY);
        prop_assert!(hit.is_none(), "re-hit at {hit:?} leaving {p} along {d}");
    }

    /// Sampled surface points lie inside the primitive's bounds.
    #[test]
    fn bounds_contain_the_surface(shape in shape_strategy(), uvw in prop::array::uniform3(0.0f64..1.0)) {
        let p = shape.surface_point(uvw[0], uvw[1], uvw[2]);
        prop_assert!(shape.bounds().expanded(1e-12).contains(p), "{p} outside {:?}", shape.bounds());
    }
}

#[test]
fn impossible_arguments_are_rejected_with_the_argument_named() {
    let e = Shape::from_args(ShapeKind::Sphere, &[-1.0]).unwrap_err();
    assert!(e.0.contains("radius") && e.0.contains("-1"), "{e}");
    let e = Shape::from_args(ShapeKind::Sphere, &[f64::NAN]).unwrap_err();
    assert!(e.0.contains("NaN"), "{e}");
    let e = Shape::from_args(ShapeKind::Box, &[0.0, 0.0, 0.0, 1.0, -1.0, 1.0]).unwrap_err();
    assert!(e.0.contains("y0 < y1"), "{e}");
    let e = Shape::from_args(ShapeKind::Torus, &[1.0, 2.0]).unwrap_err();
    assert!(e.0.contains("minor < major"), "{e}");
    let e = Shape::from_args(ShapeKind::Cone, &[0.0, 0.0, 1.0, 0.0]).unwrap_err();
    assert!(e.0.contains("not both 0"), "{e}");
}

#[test]
fn torus_is_hit_on_its_ring_where_the_algebra_says() {
    // Along the x axis through a torus (R = 1, r = 0.25): inside on [-1.25, -0.75] and
    // [0.75, 1.25].
    let t = Shape::Torus {
        major: 1.0,
        minor: 0.25,
    };
    let ray = Ray::new(DVec3::new(-3.0, 0.0, 0.0), DVec3::new(2.0, 0.0, 0.0));
    let mut spans = SpanList::new();
    t.spans(&ray, &mut spans);
    let got: Vec<(f64, f64)> = spans.iter().map(|s| (s.enter.t, s.exit.t)).collect();
    let want = [(0.875, 1.125), (1.875, 2.125)];
    assert_eq!(got.len(), 2, "{got:?}");
    for (g, w) in got.iter().zip(want) {
        assert!(
            (g.0 - w.0).abs() < 1e-12 && (g.1 - w.1).abs() < 1e-12,
            "{got:?}"
        );
    }
}
