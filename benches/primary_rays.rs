//! Primary rays through the built-in models, four ways: compiled (`pl_system!`'s specialized
//! renderer), interpreted on the optimized graph, interpreted on the unoptimized graph with
//! nothing precomputed, and (for reference) the same interpreter with precomputation but the
//! compiler's folding undone; compiled and interpreted also lean (no statistics counters, no
//! depth guard: what `nlcsg render` runs without `--stats`). Throughput (`elem/s`) is rays
//! per second.
//! Run: `cargo bench --bench primary_rays`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use nlcsg::model::Model;
use nlcsg::prepared::Options;
use nlcsg::ray::Ray;
use nlcsg::Interpreter;
use std::hint::black_box;

/// The camera rays of a `w × h` picture of the model's scene, one per pixel centre.
fn camera_rays(scene: &nlcsg::scene::Scene, w: u32, h: u32) -> Vec<Ray> {
    let cam = scene.camera.rays(w, h).unwrap();
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| cam.ray((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64))
        .collect()
}

/// `count`: with the statistics counters (`--stats`); without, a model whose build proved its
/// recursion ends runs lean (no counters, no depth guard), as `nlcsg render` does by default.
fn trace_all(model: &dyn Model, rays: &[Ray], count: bool) -> u32 {
    let mut cx = model.scratch();
    cx.count = count;
    let mut hits = 0u32;
    for r in rays {
        hits += model.intersect(r, 0.0, f64::INFINITY, &mut cx).is_some() as u32;
    }
    hits
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("primary_rays");
    let cases = [("sierpinski", 6.0), ("sierpinski", 8.0), ("menger", 3.0)];
    for (name, depth) in cases {
        let m = nlcsg::models::find(name).unwrap();
        let overrides = [("depth".to_string(), depth)];
        let values = (m.graph)().values_with(&overrides).unwrap();
        let compiled = (m.compiled)(&overrides, Default::default()).unwrap();
        let interpreted = Interpreter::new(&(m.graph)(), &values).unwrap();
        let naive = Interpreter::with_options(
            &(m.unoptimized_graph)(),
            &values,
            Options {
                precompute: false,
                ..Options::default()
            },
        )
        .unwrap();
        let unfolded = Interpreter::new(&(m.unoptimized_graph)(), &values).unwrap();
        let rays = camera_rays(&(m.scene)(), 160, 120);
        // All four see the same picture.
        let hits = trace_all(&*compiled, &rays, true);
        assert_eq!(trace_all(&*compiled, &rays, false), hits);
        for other in [&interpreted, &naive, &unfolded] {
            assert_eq!(trace_all(other, &rays, true), hits);
            assert_eq!(trace_all(other, &rays, false), hits);
        }
        group.throughput(Throughput::Elements(rays.len() as u64));
        let id = format!("{name}-{depth}");
        let variants: [(&str, &dyn Model, bool); 6] = [
            ("compiled", &*compiled, true),
            ("compiled-lean", &*compiled, false),
            ("interpreted", &interpreted, true),
            ("interpreted-lean", &interpreted, false),
            ("interpreted-unoptimized", &naive, true),
            ("interpreted-unfolded-graph", &unfolded, true),
        ];
        for (variant, model, count) in variants {
            group.bench_with_input(BenchmarkId::new(variant, &id), &rays, |b, rays| {
                b.iter(|| black_box(trace_all(model, rays, count)))
            });
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(4));
    targets = bench
}
criterion_main!(benches);
