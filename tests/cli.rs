//! The `nlcsg` command: pictures are written, and every mistake is one clear line with a
//! non-zero exit code.

use std::process::Command;

fn nlcsg(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_nlcsg"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn fails_with(args: &[&str], needles: &[&str]) {
    let (code, _, err) = nlcsg(args);
    assert_ne!(code, 0, "{args:?} succeeded");
    assert_eq!(err.trim_end().lines().count(), 1, "not one line: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: `{err}` does not mention `{n}`");
    }
}

#[test]
fn renders_a_png_and_reports_stats() {
    let dir = std::env::temp_dir().join(format!("nlcsg-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("s.png");
    let (code, _, err) = nlcsg(&[
        "render",
        "sierpinski",
        "-o",
        png.to_str().unwrap(),
        "--width",
        "64",
        "--height",
        "48",
        "--spp",
        "1",
        "-D",
        "depth=3",
        "--stats",
    ]);
    assert_eq!(code, 0, "{err}");
    for field in [
        "box tests per ray",
        "model state",
        "bounds cache",
        "recursion cutoffs",
        "Mrays/s",
    ] {
        assert!(err.contains(field), "--stats lacks `{field}`: {err}");
    }
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (64, 48));
    let exr = dir.join("d.exr");
    let (code, _, err) = nlcsg(&[
        "render",
        "menger",
        "-o",
        exr.to_str().unwrap(),
        "--width",
        "32",
        "--height",
        "24",
        "--spp",
        "1",
        "-D",
        "depth=1",
        "--aov",
        "depth",
    ]);
    assert_eq!(code, 0, "{err}");
    let depth = image::open(&exr).unwrap().to_rgb32f();
    let max = depth.pixels().map(|p| p.0[0]).fold(0.0f32, f32::max);
    assert!(max > 3.0 && max < 10.0, "raw depth in EXR, got max {max}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn lists_models_with_parameters() {
    let (code, out, _) = nlcsg(&["list"]);
    assert_eq!(code, 0);
    assert!(
        out.contains("sierpinski") && out.contains("depth = 6"),
        "{out}"
    );
    assert!(out.contains("menger") && out.contains("depth = 3"), "{out}");
}

#[test]
fn mistakes_are_one_line_errors() {
    fails_with(
        &["render", "tree"],
        &["unknown model `tree`", "sierpinski", "menger"],
    );
    fails_with(
        &["render", "sierpinski", "-D", "size=3"],
        &["no parameter `size`", "depth"],
    );
    fails_with(
        &["render", "sierpinski", "-D", "depth=nan"],
        &["depth", "NaN"],
    );
    fails_with(&["render", "sierpinski", "-D", "depth"], &["name=value"]);
    // A value outside the range the model declares (`param taper = 0 in 0..1;`), compiled
    // and interpreted alike.
    for how in ["--stats", "--interpret"] {
        fails_with(
            &["render", "sierpinski", "-D", "taper=1.5", how],
            &["taper", "1.5 is outside", "0 to 1"],
        );
    }
    fails_with(
        &["render", "sierpinski", "--width", "wide"],
        &["--width", "wide"],
    );
    fails_with(
        &["render", "sierpinski", "--spp", "0"],
        &["samples per pixel"],
    );
    fails_with(
        &["render", "sierpinski", "--fov", "190"],
        &["field of view"],
    );
    fails_with(&["render", "sierpinski", "--camera", "1,2"], &["x,y,z"]);
    fails_with(
        &["render", "sierpinski", "--aov", "albedo"],
        &["albedo", "mask"],
    );
    fails_with(&["render", "sierpinski", "--frobnicate"], &["--frobnicate"]);
    for bad in ["-1", "NaN", "inf"] {
        fails_with(
            &["render", "sierpinski", "--lod", bad],
            &["--lod", "pixels"],
        );
    }
    fails_with(
        &["render", "sierpinski", "--lod", "two"],
        &["two", "pixels"],
    );
    fails_with(
        &[
            "render",
            "sierpinski",
            "-o",
            "x.jpg",
            "--width",
            "8",
            "--height",
            "8",
        ],
        &["x.jpg", ".png"],
    );
    fails_with(&["paint"], &["unrecognized subcommand", "paint"]);
    // Found by the bad-input campaign: each was silent or misleading before.
    fails_with(&["list", "--foo"], &["--foo"]);
    fails_with(
        &[
            "render",
            "menger",
            "--camera",
            "1e308,1e308,1e308",
            "-o",
            "x.png",
        ],
        &["overflows"],
    );
    fails_with(
        &["render", "twig", "--epsilon", "1e-20"],
        &["finer than f64", "1e-13"],
    );
}

#[test]
fn charts_speed_against_accuracy() {
    let dir = std::env::temp_dir().join(format!("nlcsg-chart-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("c.png");
    let (code, out, err) = nlcsg(&[
        "chart",
        "sierpinski",
        "-D",
        "depth=2",
        "-D",
        "taper_all=0.5",
        "--width",
        "32",
        "--height",
        "24",
        "--spp",
        "1",
        "--repeats",
        "1",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("reference: full detail"), "{out}");
    assert!(
        out.contains("default (--refine lazy --epsilon 1e-5 --lod 0)"),
        "{out}"
    );
    let csv = std::fs::read_to_string(dir.join("c.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    for family in [
        "(ours)",
        "(the paper's)",
        "world units",
        "in pixels",
        "level of detail",
    ] {
        assert!(
            rows.iter().any(|r| r.contains(family)),
            "no `{family}` rows in\n{csv}"
        );
    }
    // One default (in each family that holds it), and a Pareto front.
    let field = |r: &str, k: usize| r.rsplit(',').nth(k).unwrap().to_string();
    assert!(rows.iter().any(|r| field(r, 1) == "true"));
    assert!(rows.iter().any(|r| field(r, 0) == "true"));
    // Coarse ε is worse than fine ε: the error column is not constant.
    let errors: std::collections::BTreeSet<String> = rows.iter().map(|r| field(r, 5)).collect();
    assert!(errors.len() > 3, "{csv}");
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1000, 640));
    let colours: std::collections::BTreeSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(
        colours.len() > 20,
        "a blank chart: {} colours",
        colours.len()
    );
    std::fs::remove_dir_all(&dir).ok();
    fails_with(
        &["chart", "sierpinski", "-o", "/no/such/dir/c.png"],
        &["/no/such/dir"],
    );
    fails_with(&["chart", "sierpinski", "-o", "c.svg"], &["PNG"]);
}
