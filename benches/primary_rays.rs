//! Primary rays through the built-in models, four ways: compiled (`pl_system!`'s specialized
//! renderer), interpreted on the optimized graph, interpreted on the unoptimized graph with
//! nothing precomputed, and (for reference) the same interpreter with precomputation but the
//! compiler's folding undone; compiled and interpreted also lean (no statistics counters, no
//! depth guard: what `nlcsg render` runs without `--stats`). Throughput (`elem/s`) is rays
//! per second. A second group times compiled against a Sierpinski tracer written by hand.
//! Run: `cargo bench --bench primary_rays` (`-- against_hand_written` for the second alone).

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

#[path = "support/hand_written.rs"]
mod hand_written;

/// Compiled (lean) against the hand-written tracer (`support/hand_written.rs`), one thread,
/// the same camera rays: one per pixel centre of a 640 × 480 picture, at the depths of the
/// whole-process measurement in BENCHMARKS.md (`examples/hand_written.rs`).
fn against_hand_written(c: &mut Criterion) {
    let mut group = c.benchmark_group("against_hand_written");
    let m = nlcsg::models::find("sierpinski").unwrap();
    for depth in [8u32, 10, 14] {
        let overrides = [("depth".to_string(), depth as f64)];
        let compiled = (m.compiled)(&overrides, Default::default()).unwrap();
        let hand = hand_written::Sierpinski::new(depth);
        let rays = camera_rays(&(m.scene)(), 640, 480);
        // The same picture: every ray hits or misses alike, at the same parameter.
        let mut cx = compiled.scratch();
        for r in &rays {
            let ours = compiled
                .intersect(r, 0.0, f64::INFINITY, &mut cx)
                .map(|h| h.t);
            let theirs = hand.intersect(r.origin, r.dir);
            match (ours, theirs) {
                (None, None) => {}
                (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-6 * a, "{a} vs {b}"),
                _ => panic!("depth {depth}: compiled {ours:?}, hand-written {theirs:?}"),
            }
        }
        group.throughput(Throughput::Elements(rays.len() as u64));
        let id = format!("sierpinski-{depth}");
        group.bench_with_input(BenchmarkId::new("compiled-lean", &id), &rays, |b, rays| {
            b.iter(|| black_box(trace_all(&*compiled, rays, false)))
        });
        group.bench_with_input(BenchmarkId::new("hand-written", &id), &rays, |b, rays| {
            b.iter(|| {
                let hits = rays
                    .iter()
                    .filter(|r| hand.intersect(r.origin, r.dir).is_some());
                black_box(hits.count())
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(4));
    targets = bench, against_hand_written
}
criterion_main!(benches);
