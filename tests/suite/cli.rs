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

/// Writes model file `name` holding `text` in `dir` and runs `nlcsg` with `args` on it
/// (`FILE` in them stands for its path): the exit code and stderr.
fn on_file(dir: &std::path::Path, name: &str, text: &str, args: &[&str]) -> (i32, String) {
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    let path = file.to_str().unwrap();
    let args: Vec<&str> = args
        .iter()
        .map(|a| if *a == "FILE" { path } else { a })
        .collect();
    let (code, _, err) = nlcsg(&args);
    (code, err)
}

/// Values a careless or hostile user gave that passed or misled (issue 28, items 5, 6, 9, 10
/// and 11): each is refused now with what is wrong, at its place where it has one, and nothing
/// is written.
#[test]
fn impossible_values_are_refused_with_what_is_wrong() {
    let dir = std::env::temp_dir().join(format!("nlcsg-cli-values-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("out.exr");
    let out = out.to_str().unwrap();
    let ball = |material: &str| {
        format!("pub system Ball {{\n    param c = 0.5;\n    root b;\n    node b = material {{ {material} }} -> sphere(1);\n}}\n")
    };
    // A negative colour passed `check` and rendered; from a parameter, an EXR minimum of -2.41.
    let (code, err) = on_file(
        &dir,
        "neg.nlcsg",
        &ball("color: (-1, 0.5, 0.5)"),
        &["check", "FILE"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("red is -1; it must be ≥ 0") && err.contains("neg.nlcsg:4:33"),
        "{err}"
    );
    let (code, err) = on_file(
        &dir,
        "param.nlcsg",
        &ball("color: (c, 0.5, 0.5)"),
        &[
            "render", "FILE", "-D", "c=-3", "--width", "8", "--height", "6", "-o", out,
        ],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("red is -3") && err.contains("c = -3"), "{err}");
    assert!(!std::path::Path::new(out).exists());
    // A specular weight of 1e308 made 1725 NaN pixels (inf times a highlight of 0): refused,
    // and said without 309 digits; at the most a finish may have, every pixel is finite.
    let (code, err) = on_file(
        &dir,
        "spec.nlcsg",
        &ball("color: (0.5, 0.5, 0.5), specular: 1e308"),
        &["check", "FILE"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("`specular` is 1e308; it must be at most 1000"),
        "{err}"
    );
    let (code, err) = on_file(
        &dir,
        "most.nlcsg",
        &ball("color: (1000, 1000, 1000), ambient: 1000, diffuse: 1000, specular: 1000, shininess: 1000000"),
        &["render", "FILE", "--width", "16", "--height", "12", "--spp", "1", "-o", out],
    );
    assert_eq!(code, 0, "{err}");
    let exr = image::open(out).unwrap().to_rgb32f();
    assert!(exr
        .pixels()
        .all(|p| p.0.iter().all(|v| v.is_finite() && *v >= 0.0)));
    std::fs::remove_file(out).unwrap();
    // A range past 2^53 was "recursion at node r.2: … the same parameters ()".
    let (code, err) = on_file(
        &dir,
        "range.nlcsg",
        "pub system R { root r; node r = repeat i in 9007199254740992..9007199254740995 { sphere(1) }; }\n",
        &["check", "FILE"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("past 2^53") && err.contains("range.nlcsg:1:45"),
        "{err}"
    );
    assert!(!err.contains("()") && !err.contains("r.2"), "{err}");
    // Messages of models without parameters ended in "(with )".
    let (code, err) = on_file(
        &dir,
        "small.nlcsg",
        "pub system S { root r; node r = union { sphere(1), transform [scale(1e-15)] -> sphere(1) }; }\n",
        &["render", "FILE", "-o", out],
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("deepest instances are") && !err.contains("with "),
        "{err}"
    );
    // A huge scale was "singular (a scale factor of 0?)"; a huge sphere or translation a
    // camera that was never given.
    for (body, says) in [
        ("transform [scale(1e308)] -> sphere(1)", "stretches too far"),
        ("sphere(1e308)", "reaches 1e308"),
        (
            "transform [translate(1e308, 0, 0)] -> sphere(1)",
            "reaches 1e308",
        ),
    ] {
        let text = format!("pub system S {{ root r; node r = {body}; }}\n");
        let (code, err) = on_file(&dir, "huge.nlcsg", &text, &["render", "FILE", "-o", out]);
        assert_eq!(code, 2, "{body}: {err}");
        assert!(
            err.contains(says) && !err.contains("camera") && !err.contains("(with"),
            "{body}: {err}"
        );
    }
    fails_with(&["render", "sierpinski", "--fov", "1e308"], &["got 1e308"]);
    // A million mirror bounces overflowed the shading's stack between two mirrors.
    fails_with(
        &["render", "sierpinski", "--bounces", "1000000", "-o", out],
        &["1000000 mirror bounces", "256"],
    );
    // A model file past the size any model needs, refused before it is read (a 16 MB union of
    // a million spheres took 3.4 GB to read).
    let huge = dir.join("huge.nlcsg");
    std::fs::File::create(&huge)
        .unwrap()
        .set_len(5 << 20)
        .unwrap();
    fails_with(
        &["check", huge.to_str().unwrap()],
        &["5242880 bytes, more than the 4194304"],
    );
    std::fs::remove_file(&huge).unwrap();
    // A render past the bounds cache's cap says so, and the cap that caches every state.
    let png = dir.join("palms.png");
    let palms_at = |cap: &str| {
        let png = png.to_str().unwrap();
        let args = ["render", "palms", "-D", "count=12", "--bounds-cap", cap];
        let small = ["--width", "8", "--height", "6", "--spp", "1", "-o", png];
        let (code, _, err) = nlcsg(&[&args[..], &small[..]].concat());
        assert_eq!(code, 0, "{err}");
        err
    };
    let err = palms_at("500");
    assert!(
        err.contains("warning: ") && err.contains("past the bounds cache's cap"),
        "{err}"
    );
    let all: usize = err
        .split("`--bounds-cap ")
        .nth(1)
        .and_then(|r| r.split('`').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no cap to raise it to: {err}"));
    let err = palms_at(&all.to_string());
    assert!(!err.contains("warning"), "at the cap it named: {err}");
    // The output is checked before rendering: the path is what is wrong, not the model (whose
    // build fails only after the walk of a recursion below what f64 resolves).
    let nowhere = dir.join("no/such/x.png");
    fails_with(
        &[
            "render",
            "sierpinski",
            "-D",
            "depth=60",
            "-o",
            nowhere.to_str().unwrap(),
        ],
        &["no/such/x.png", "cannot write it"],
    );
    assert!(!std::path::Path::new(out).exists());
    std::fs::remove_dir_all(&dir).ok();
}
