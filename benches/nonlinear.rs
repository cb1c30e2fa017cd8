//! Nonlinear T-nodes, full renders with shading and shadows (the compiled renderer, 2 threads):
//! the Sierpinski tetrahedron tapered as a whole (Figure 6) and at every level (Figure 7)
//! against the linear one at the same depth, each with up-front refinement (strip tree on and
//! off) and lazy refinement. Throughput (`elem/s`) is camera rays per second.
//! Run: `cargo bench --bench nonlinear`. The table of points per ray and image error against ε
//! is `cargo run --release --example refinement_table`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use nlcsg::prepared::Options;
use nlcsg::refine::{Refine, Strategy};
use nlcsg::render::{render, RenderSettings};
use std::hint::black_box;

/// A model setting (name, parameter overrides) with the strategies to time on it.
type Case = (
    &'static str,
    Vec<(String, f64)>,
    Vec<(&'static str, Options)>,
);

fn options(strategy: Strategy, strip_tree: bool) -> Options {
    Options {
        refine: Refine {
            strategy,
            strip_tree,
            ..Refine::default()
        },
        ..Options::default()
    }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("nonlinear_render");
    let m = nlcsg::models::find("sierpinski").unwrap();
    let scene = (m.scene)();
    let settings = RenderSettings {
        width: 96,
        height: 72,
        spp: 1,
        threads: Some(2),
        progress: false,
        ..RenderSettings::default()
    };
    group.throughput(Throughput::Elements(96 * 72));
    let depth = ("depth".to_string(), 5.0);
    let cases: [Case; 3] = [
        (
            "linear",
            vec![depth.clone()],
            vec![("-", Options::default())],
        ),
        (
            "taper_all=0.5",
            vec![depth.clone(), ("taper_all".into(), 0.5)],
            vec![
                ("up-front", options(Strategy::UpFront, true)),
                ("up-front-no-strip-tree", options(Strategy::UpFront, false)),
                ("lazy", options(Strategy::Lazy, true)),
            ],
        ),
        (
            "taper=0.4",
            vec![depth.clone(), ("taper".into(), 0.4)],
            vec![
                ("up-front", options(Strategy::UpFront, true)),
                ("lazy", options(Strategy::Lazy, true)),
            ],
        ),
    ];
    for (case, overrides, strategies) in cases {
        for (strategy, opts) in strategies {
            let model = (m.compiled)(&overrides, opts).unwrap();
            group.bench_function(BenchmarkId::new(case, strategy), |b| {
                b.iter(|| {
                    black_box(
                        render(&*model, &scene, &settings)
                            .unwrap()
                            .stats
                            .camera_rays,
                    )
                })
            });
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
