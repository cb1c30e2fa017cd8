//! The reference tracer of issue 7, as a whole process: the Sierpinski written by hand for
//! this one model (`benches/support/hand_written.rs`), primary rays only, a depth picture as
//! `nlcsg render sierpinski --aov depth --spp 1` writes it, on as many threads as asked. Timed
//! against that command (BENCHMARKS.md, "One language, one traversal").
//!
//! ```sh
//! cargo run --release --example hand_written -- DEPTH WIDTH HEIGHT THREADS OUT.png
//! ```

#[path = "../benches/support/hand_written.rs"]
mod hand_written;

use nlcsg::film::{Encoding, Film};
use nlcsg::glam::Vec3;
use nlcsg::render::depth_for_display;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let numbers: Option<Vec<u32>> = args.iter().take(4).map(|a| a.parse().ok()).collect();
    let (Some(numbers), Some(out)) = (numbers.filter(|n| n.len() == 4), args.get(4)) else {
        eprintln!("usage: hand_written DEPTH WIDTH HEIGHT THREADS OUT.png");
        return ExitCode::FAILURE;
    };
    let [depth, w, h, threads] = [numbers[0], numbers[1], numbers[2], numbers[3].max(1)];
    let scene = (nlcsg::models::find("sierpinski").unwrap().scene)();
    let camera = match scene.camera.rays(w, h) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    let tracer = hand_written::Sierpinski::new(depth);
    // Rows interleaved among the threads; each fills its own rows.
    let mut depths = vec![0.0f32; (w * h) as usize];
    std::thread::scope(|s| {
        let rows: Vec<(usize, &mut [f32])> = depths.chunks_mut(w as usize).enumerate().collect();
        let mut parts: Vec<Vec<(usize, &mut [f32])>> = (0..threads).map(|_| vec![]).collect();
        for (i, row) in rows {
            parts[i % threads as usize].push((i, row));
        }
        for part in parts {
            let (camera, tracer) = (&camera, &tracer);
            s.spawn(move || {
                for (y, row) in part {
                    for (x, d) in row.iter_mut().enumerate() {
                        let u = (x as f64 + 0.5) / w as f64;
                        let v = (y as f64 + 0.5) / h as f64;
                        let ray = camera.ray(u, v);
                        *d = tracer.intersect(ray.origin, ray.dir).unwrap_or(0.0) as f32;
                    }
                }
            });
        }
    });
    // Shown and written as `nlcsg render --aov depth` shows and writes depth.
    let mut film = Film::new(w, h, Encoding::Linear);
    for (p, &d) in film.pixels.iter_mut().zip(&depths) {
        *p = Vec3::splat(d);
    }
    depth_for_display(&mut film);
    match film.write(std::path::Path::new(out)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
