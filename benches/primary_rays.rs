//! Primary rays against the built-in models through the interpreter: Mrays/s is criterion's
//! throughput (`elem/s`). Run: `cargo bench --bench primary_rays`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use nlcsg::model::Model;
use nlcsg::ray::Ray;
use nlcsg::Interpreter;
use nlcsg_models::{menger, sierpinski};
use std::hint::black_box;

/// The camera rays of a `w × h` picture of the model's scene, one per pixel centre.
fn camera_rays(scene: &nlcsg::scene::Scene, w: u32, h: u32) -> Vec<Ray> {
    let cam = scene.camera.rays(w, h).unwrap();
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| cam.ray((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64))
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("primary_rays");
    let cases = [
        ("sierpinski", 8.0, sierpinski::graph(), sierpinski::scene()),
        ("menger", 3.0, menger::graph(), menger::scene()),
    ];
    for (name, depth, graph, scene) in cases {
        let model = Interpreter::new(&graph, &[depth]).unwrap();
        let rays = camera_rays(&scene, 160, 120);
        group.throughput(Throughput::Elements(rays.len() as u64));
        group.bench_with_input(
            BenchmarkId::new(format!("interpreted/{name}"), depth),
            &rays,
            |b, rays| {
                let mut cx = model.scratch();
                b.iter(|| {
                    let mut hits = 0u32;
                    for r in rays {
                        hits += model.intersect(r, 0.0, f64::INFINITY, &mut cx).is_some() as u32;
                    }
                    black_box(hits)
                })
            },
        );
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(5));
    targets = bench
}
criterion_main!(benches);
