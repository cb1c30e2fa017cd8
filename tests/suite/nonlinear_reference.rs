//! Independent ground truth for nonlinear T-nodes: `tests/reference/nonlinear-hits.csv` (a copy
//! of the project's `shared/reference/nonlinear-hits.csv`)
//! holds first hits (t) and outward normals of rays against a twisted box, a tapered cylinder,
//! a bent box and a box under [taper, twist], computed by dense sampling and bisection — not
//! by our method. We meet them within the error our ε promises, and report the worst error
//! against the angle of incidence.

use nlcsg::glam::DVec3;
use nlcsg::model::Model;
use nlcsg::pl_system;
use nlcsg::ray::Ray;
use nlcsg::system::System;
use nlcsg::Interpreter;

pl_system! {
    pub system TwistBox {
        root top;
        node top = transform [twist(y: 1.5 * y)] -> box(-0.3, 0, -0.3, 0.3, 2, 0.3);
    }
}

pl_system! {
    pub system TaperCyl {
        root top;
        // A cylinder along z: the y-axis cylinder turned by 90° about x.
        node top = transform [taper(z: 1 - 0.4 * z), rotate(x: 90)] -> cylinder(-1, 1, 0.5);
    }
}

pl_system! {
    pub system BendBox {
        root top;
        node top = transform [bend(y, rate: 1.2, centre: 0, region: (-0.5, 1))] -> box(-0.2, -1, -0.2, 0.2, 1, 0.2);
    }
}

pl_system! {
    pub system TaperTwist {
        root top;
        node top = transform [taper(z: 1 - 0.3 * z), twist(z: 2 * z)] -> box(-0.4, -0.4, -1, 0.4, 0.4, 1);
    }
}

pl_system! {
    /// A bend whose region turns 4.4 rad: its legs overlap in the parent (`far-bend-hits.csv`).
    pub system FarBendBox {
        root top;
        node top = transform [bend(y, rate: 2.0, centre: 0.2, region: (-1, 1.2))]
            -> box(-0.15, -1.5, -0.15, 0.15, 1.5, 0.15);
    }
}

pl_system! {
    /// The same inside a ball that holds it: traced by spans (CSG), not first hits.
    pub system FarBendSpans {
        root top;
        node top = intersection {
            sphere(10),
            transform [bend(y, rate: 2.0, centre: 0.2, region: (-1, 1.2))]
                -> box(-0.15, -1.5, -0.15, 0.15, 1.5, 0.15),
        };
    }
}

struct Row {
    case: String,
    ray: Ray,
    hit: Option<(f64, DVec3, f64)>,
}

fn rows() -> Vec<Row> {
    rows_of(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/reference/nonlinear-hits.csv"
    ))
}

fn rows_of(path: &str) -> Vec<Row> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut out = vec![];
    for line in text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("case,"))
    {
        let f: Vec<&str> = line.split(',').collect();
        let num = |i: usize| f[i].parse::<f64>().unwrap();
        let ray = Ray::new(
            DVec3::new(num(1), num(2), num(3)),
            DVec3::new(num(4), num(5), num(6)),
        );
        let hit = (f[7] == "1").then(|| (num(8), DVec3::new(num(9), num(10), num(11)), num(12)));
        out.push(Row {
            case: f[0].to_string(),
            ray,
            hit,
        });
    }
    out
}

#[test]
fn first_hits_and_normals_match_the_independent_reference() {
    type Pair = (&'static str, Box<dyn Model>, Box<dyn Model>);
    let models: Vec<Pair> = vec![
        (
            "twist_box",
            Box::new(TwistBox::new().build().unwrap()),
            Box::new(Interpreter::new(&TwistBox::graph(), &[]).unwrap()),
        ),
        (
            "taper_cyl",
            Box::new(TaperCyl::new().build().unwrap()),
            Box::new(Interpreter::new(&TaperCyl::graph(), &[]).unwrap()),
        ),
        (
            "bend_box",
            Box::new(BendBox::new().build().unwrap()),
            Box::new(Interpreter::new(&BendBox::graph(), &[]).unwrap()),
        ),
        (
            "taper_twist",
            Box::new(TaperTwist::new().build().unwrap()),
            Box::new(Interpreter::new(&TaperTwist::graph(), &[]).unwrap()),
        ),
    ];
    let rows = rows();
    assert!(rows.len() > 700, "{} rows", rows.len());
    // Worst t error in incidence bands of cos θ: [0, 0.1), [0.1, 0.3), [0.3, 0.6), [0.6, 1].
    let bands = [0.0, 0.1, 0.3, 0.6, 1.01];
    let mut worst_t = [0.0f64; 4];
    let mut worst_n = [0.0f64; 4];
    let mut checked = 0;
    for (name, compiled, interpreted) in &models {
        let (mut c1, mut c2) = (compiled.scratch(), interpreted.scratch());
        for row in rows.iter().filter(|r| r.case == *name) {
            let got = compiled.intersect(&row.ray, 0.0, f64::INFINITY, &mut c1);
            assert_eq!(
                got,
                interpreted.intersect(&row.ray, 0.0, f64::INFINITY, &mut c2)
            );
            match (row.hit, got) {
                (None, None) => {}
                (Some((t, n, cos)), Some(h)) => {
                    let band = bands
                        .windows(2)
                        .position(|b| cos >= b[0] && cos < b[1])
                        .unwrap();
                    let dt = (h.t - t).abs();
                    let dn = h.normal.normalize().angle_between(n);
                    worst_t[band] = worst_t[band].max(dt);
                    worst_n[band] = worst_n[band].max(dn);
                    // ε = 1e-5 (local units, unit-sized objects): the polyline is within ~ε of
                    // the curve, which moves a hit along the ray by ε / cos θ.
                    let allowed = 2e-5 / cos.max(0.02);
                    assert!(
                        dt <= allowed,
                        "{name}: t {} vs {t} (cos {cos}) for {:?}",
                        h.t,
                        row.ray
                    );
                    assert!(
                        dn < 0.02_f64.max(2e-3 / cos.max(1e-3)),
                        "{name}: normal {} vs {n} (cos {cos})",
                        h.normal.normalize()
                    );
                    checked += 1;
                }
                (want, got) => panic!(
                    "{name}: reference {want:?}, we got {got:?} for {:?}",
                    row.ray
                ),
            }
        }
    }
    assert!(checked > 250, "only {checked} hits compared");
    eprintln!("worst |Δt| by cos(incidence) band {bands:?}: {worst_t:?}");
    eprintln!("worst normal angle (rad) by band: {worst_n:?}");
}

/// Under a bend whose region turns more than π, the legs beyond its ends overlap in the
/// parent, and the inverse (one answer a point, its branch cut opposite the region's middle)
/// handed part of one leg to the other: a ray through the low leg's end cap took the exit face
/// 0.73 farther on for its first hit (issue 28), with both strategies at every ε. The bend is
/// traced as the union of its pieces now; `tests/reference/far_bend_hits.py` computes the
/// reference piece by piece, independently (that ray, then 60 rays from each of two seeds).
#[test]
fn a_bend_past_half_a_turn_matches_its_pieces_traced_on_their_own() {
    use nlcsg::prepared::Options;
    use nlcsg::refine::{Refine, Strategy};
    let rows = rows_of(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/reference/far-bend-hits.csv"
    ));
    assert!(rows.len() > 100 && rows.iter().filter(|r| r.hit.is_some()).count() > 60);
    for strategy in [Strategy::Lazy, Strategy::UpFront] {
        let o = Options {
            refine: Refine {
                strategy,
                ..Refine::default()
            },
            ..Options::default()
        };
        let compiled = FarBendBox::new().build_with(o).unwrap();
        let interpreted = Interpreter::with_options(&FarBendBox::graph(), &[], o).unwrap();
        let spans = FarBendSpans::new().build_with(o).unwrap();
        let (mut c1, mut c2, mut c3) = (compiled.scratch(), interpreted.scratch(), spans.scratch());
        for (i, row) in rows.iter().enumerate() {
            let got = compiled.intersect(&row.ray, 0.0, f64::INFINITY, &mut c1);
            assert_eq!(
                got,
                interpreted.intersect(&row.ray, 0.0, f64::INFINITY, &mut c2)
            );
            // By spans, the same hit (to the refinement's rounding: another walk).
            let by_spans = spans.intersect(&row.ray, 0.0, f64::INFINITY, &mut c3);
            match (by_spans, got) {
                (None, None) => {}
                (Some(a), Some(b)) => assert!(
                    (a.t - b.t).abs() < 1e-9
                        && a.normal.normalize().angle_between(b.normal.normalize()) < 1e-6,
                    "{strategy:?}, row {i}: by spans {a:?}, by first hits {b:?}"
                ),
                (a, b) => panic!("{strategy:?}, row {i}: by spans {a:?}, by first hits {b:?}"),
            }
            match (row.hit, got) {
                (None, None) => {}
                (Some((t, n, cos)), Some(h)) => {
                    let allowed = 2e-5 / cos.max(0.02);
                    assert!(
                        (h.t - t).abs() <= allowed,
                        "{strategy:?}, row {i}: t {} vs {t} (cos {cos}) for {:?}",
                        h.t,
                        row.ray
                    );
                    let dn = h.normal.normalize().angle_between(n);
                    assert!(
                        dn < 0.02_f64.max(2e-3 / cos.max(1e-3)),
                        "{strategy:?}, row {i}: normal {} vs {n}",
                        h.normal.normalize()
                    );
                }
                (want, got) => panic!(
                    "{strategy:?}, row {i}: reference {want:?}, we got {got:?} for {:?}",
                    row.ray
                ),
            }
            // Shadow rays agree on whether anything is hit.
            assert_eq!(
                compiled.occluded(&row.ray, 0.0, f64::INFINITY, &mut c1),
                row.hit.is_some(),
                "{strategy:?}, row {i}"
            );
        }
    }
}
