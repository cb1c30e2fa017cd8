//! Whole renders: the same picture for any thread count, and a small picture against a
//! checked-in reference. Set `NLCSG_BLESS=1` to rewrite the reference on purpose (then look at
//! it before committing).

use nlcsg::film::Film;
use nlcsg::render::{render, Aov, RenderSettings};
use nlcsg::Interpreter;
use nlcsg_models::{menger, sierpinski};
use std::path::PathBuf;

fn settings(w: u32, h: u32, threads: usize) -> RenderSettings {
    RenderSettings {
        width: w,
        height: h,
        spp: 4,
        seed: 7,
        threads: Some(threads),
        progress: false,
        ..RenderSettings::default()
    }
}

#[test]
fn the_picture_does_not_depend_on_the_thread_count() {
    for (graph, scene, values) in [
        (
            sierpinski::graph(),
            sierpinski::scene(),
            vec![5.0, 0.0, 0.0],
        ),
        (menger::graph(), menger::scene(), vec![2.0]),
    ] {
        let model = Interpreter::new(&graph, &values).unwrap();
        let one = render(&model, &scene, &settings(72, 40, 1)).unwrap();
        let two = render(&model, &scene, &settings(72, 40, 2)).unwrap();
        assert_eq!(one.film.to_rgb8(), two.film.to_rgb8());
        assert_eq!(one.stats.traversal, two.stats.traversal);
    }
}

/// Fraction of pixels that are lit model (neither sky nor ground): the mask channel.
fn coverage(film: &Film) -> f32 {
    film.pixels.iter().map(|p| p.x).sum::<f32>() / film.pixels.len() as f32
}

#[test]
fn a_small_render_matches_its_reference() {
    let model = Interpreter::new(&sierpinski::graph(), &[4.0, 0.0, 0.0]).unwrap();
    let scene = sierpinski::scene();
    let s = settings(96, 72, 2);
    let out = render(&model, &scene, &s).unwrap();
    // Not a blank picture: the model covers a good part of it, and it is not one flat colour.
    let mask = render(
        &model,
        &scene,
        &RenderSettings {
            aov: Aov::Mask,
            ..s.clone()
        },
    )
    .unwrap();
    let cov = coverage(&mask.film);
    assert!(
        cov > 0.08 && cov < 0.6,
        "the model covers {cov} of the picture"
    );
    let bytes = out.film.to_rgb8();
    let distinct: std::collections::BTreeSet<_> = bytes.chunks(3).collect();
    assert!(
        distinct.len() > 500,
        "only {} distinct colours",
        distinct.len()
    );

    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/reference/sierpinski-d4-96x72.png");
    if std::env::var("NLCSG_BLESS").as_deref() == Ok("1") {
        out.film.write(&path).unwrap();
    }
    let reference = image::open(&path)
        .unwrap_or_else(|e| {
            panic!(
                "{}: {e} (run with NLCSG_BLESS=1 to create it)",
                path.display()
            )
        })
        .to_rgb8();
    assert_eq!(reference.dimensions(), (96, 72));
    // Tolerance: floating-point and libm differences between machines may move a few edge
    // pixels; at most 0.5% of pixels may differ by more than 3/255 in a channel.
    let off = reference
        .as_raw()
        .chunks(3)
        .zip(bytes.chunks(3))
        .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 3))
        .count();
    let allowed = (96 * 72) / 200;
    assert!(
        off <= allowed,
        "{off} pixels differ from the reference (allowed {allowed})"
    );
}

#[test]
fn depth_and_normal_channels_agree_with_the_geometry() {
    // The leaf sphere alone (depth 0): radius 1 at the origin, seen from the scene's camera.
    let model = Interpreter::new(&sierpinski::graph(), &[0.0, 0.0, 0.0]).unwrap();
    let scene = sierpinski::scene();
    let s = RenderSettings {
        spp: 1,
        ..settings(41, 31, 2)
    };
    let depth = render(
        &model,
        &scene,
        &RenderSettings {
            aov: Aov::Depth,
            ..s.clone()
        },
    )
    .unwrap();
    let normal = render(
        &model,
        &scene,
        &RenderSettings {
            aov: Aov::Normal,
            ..s
        },
    )
    .unwrap();
    let cam = scene.camera;
    let dist = (cam.position - nlcsg::glam::DVec3::ZERO).length();
    // The pixel whose ray passes through the image centre looks at the look-at point; the
    // nearest point of the sphere is |camera| − 1 away (the look-at is near the centre).
    let min_depth = depth
        .film
        .pixels
        .iter()
        .map(|p| p.x)
        .filter(|&d| d > 0.0)
        .fold(f32::INFINITY, f32::min);
    assert!(
        (min_depth as f64 - (dist - 1.0)).abs() < 0.01,
        "nearest {min_depth} vs {}",
        dist - 1.0
    );
    // Normals of a unit sphere at the origin are the hit points: n = o + t d.
    let rays = cam.rays(41, 31).unwrap();
    let mut checked = 0;
    for y in 0..31 {
        for x in 0..41 {
            let d = depth.film.get(x, y).x as f64;
            if d <= 0.0 {
                continue;
            }
            let ray = rays.ray((x as f64 + 0.5) / 41.0, (y as f64 + 0.5) / 31.0);
            let want = ray.at(d).normalize();
            let got = normal.film.get(x, y).as_dvec3() * 2.0 - 1.0;
            assert!(
                (got - want).length() < 1e-3,
                "pixel {x},{y}: {got} vs {want}"
            );
            checked += 1;
        }
    }
    assert!(checked > 50);
}

#[test]
fn every_pixel_is_its_own_ray_across_partial_tiles() {
    // 37 × 23 leaves partial tiles on the right and at the bottom: each pixel of the depth
    // channel must be the hit of its own camera ray (one sample at the pixel centre).
    let model = Interpreter::new(&sierpinski::graph(), &[3.0, 0.0, 0.0]).unwrap();
    let scene = sierpinski::scene();
    let (w, h) = (37, 23);
    let s = RenderSettings {
        spp: 1,
        aov: Aov::Depth,
        ..settings(w, h, 2)
    };
    let film = render(&model, &scene, &s).unwrap().film;
    let rays = scene.camera.rays(w, h).unwrap();
    let mut cx = nlcsg::Model::scratch(&model);
    let mut hits = 0;
    for y in 0..h {
        for x in 0..w {
            let ray = rays.ray((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64);
            let want = nlcsg::Model::intersect(&model, &ray, 0.0, f64::INFINITY, &mut cx)
                .map_or(0.0, |hit| hit.t as f32);
            hits += (want > 0.0) as u32;
            assert_eq!(film.get(x, y).x, want, "pixel ({x}, {y})");
        }
    }
    assert!(
        hits > 50 && hits < w * h - 50,
        "{hits} of {} pixels hit",
        w * h
    );
}
