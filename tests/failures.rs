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
    let settings = RenderSettings {
        width: 160,
        height: 120,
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
