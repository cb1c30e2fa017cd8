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

struct Row {
    case: String,
    ray: Ray,
    hit: Option<(f64, DVec3, f64)>,
}

fn rows() -> Vec<Row> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/reference/nonlinear-hits.csv"
    );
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
