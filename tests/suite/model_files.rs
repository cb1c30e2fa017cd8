//! Model files read at run time: every compile-fail case of `tests/ui` gives the macro's message
//! at the same place, as `file:line:col`; every built-in loaded from its file renders the
//! compiled picture byte for byte; a `scene` block sets the picture and flags override it.

use nlcsg::glam::DVec3;
use nlcsg::model::Model;
use std::path::{Path, PathBuf};
use std::process::Command;

fn nlcsg(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_nlcsg"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nlcsg-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The text between `pl_system! {` and its closing brace, and the line (1-based) it starts on.
fn body_of(rs: &str) -> (String, usize) {
    let open = rs.find("pl_system! {").expect("a pl_system! invocation") + "pl_system! {".len();
    let mut depth = 1;
    let mut end = open;
    for (i, c) in rs[open..].char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            _ => {}
        }
        if depth == 0 {
            end = open + i;
            break;
        }
    }
    let line = rs[..open].matches('\n').count() + 1;
    (rs[open..end].to_string(), line)
}

/// What trybuild recorded: each message with its line and column in the `.rs` file.
fn expected(stderr: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = stderr.lines().collect();
    let mut out = vec![];
    for (i, l) in lines.iter().enumerate() {
        let Some(msg) = l.strip_prefix("error: ") else {
            continue;
        };
        // The unreachable-node warning rides on a deprecation; its note is ours.
        let msg = msg
            .split_once("`_::unreachable_node_0`: ")
            .map_or(msg, |m| m.1);
        let at = lines[i + 1]
            .trim()
            .strip_prefix("--> ")
            .expect("a location");
        let mut parts = at.rsplit(':');
        let col: usize = parts.next().unwrap().parse().unwrap();
        let line: usize = parts.next().unwrap().parse().unwrap();
        out.push((msg.to_string(), line, col));
    }
    out
}

#[test]
fn every_compile_fail_case_gives_the_macros_message_at_its_place_in_a_file() {
    let dir = scratch_dir("ui");
    let mut cases = 0;
    for entry in std::fs::read_dir("tests/ui").unwrap() {
        let rs_path = entry.unwrap().path();
        if rs_path.extension().is_none_or(|e| e != "rs") {
            continue;
        }
        let stem = rs_path.file_stem().unwrap().to_string_lossy().to_string();
        let rs = std::fs::read_to_string(&rs_path).unwrap();
        let stderr = std::fs::read_to_string(rs_path.with_extension("stderr")).unwrap();
        let (body, first_line) = body_of(&rs);
        let file = dir.join(format!("{stem}.nlcsg"));
        std::fs::write(&file, &body).unwrap();
        let out = dir.join(format!("{stem}.png"));
        let (code, err) = nlcsg(&[
            "render",
            file.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--width",
            "8",
            "--height",
            "6",
            "--spp",
            "1",
        ]);
        let warning_only = stderr.contains("unreachable_node_0");
        if warning_only {
            assert_eq!(code, 0, "{stem}: a warning does not stop the render: {err}");
            assert!(err.contains("warning:"), "{stem}: {err}");
        } else {
            assert_ne!(code, 0, "{stem} rendered: {err}");
            assert!(!out.exists(), "{stem}: a picture was written");
        }
        let want = expected(&stderr);
        assert!(!want.is_empty(), "{stem}: nothing expected");
        for (msg, line, col) in want {
            let place = format!("{stem}.nlcsg:{}:{col}", line + 1 - first_line);
            assert!(err.contains(&msg), "{stem}: `{msg}` missing from\n{err}");
            assert!(
                err.contains(&place),
                "{stem}: `{place}` missing from\n{err}"
            );
        }
        cases += 1;
    }
    assert!(cases >= 37, "only {cases} cases");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn built_in_models_render_the_same_from_their_files() {
    let dir = scratch_dir("files");
    for m in nlcsg::models::builtins() {
        let file = Path::new("models/files").join(m.file);
        assert!(file.exists(), "{} has no model file", m.name);
        for (w, h) in [("40", "30"), ("33", "21")] {
            for threads in ["1", "2"] {
                let a = dir.join(format!("{}-compiled.png", m.name));
                let b = dir.join(format!("{}-file.png", m.name));
                let common = ["--width", w, "--height", h, "--spp", "2"];
                let common = [&common[..], &["--threads", threads]].concat();
                let (code, err) = nlcsg(
                    &[
                        &["render", m.name, "-o", a.to_str().unwrap()][..],
                        &common[..],
                    ]
                    .concat(),
                );
                assert_eq!(code, 0, "{err}");
                let (code, err) = nlcsg(
                    &[
                        &[
                            "render",
                            file.to_str().unwrap(),
                            "--system",
                            m.name,
                            "-o",
                            b.to_str().unwrap(),
                        ][..],
                        &common[..],
                    ]
                    .concat(),
                );
                assert_eq!(code, 0, "{err}");
                let (pa, pb) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
                assert!(pa == pb, "{} at {w}×{h}, {threads} threads", m.name);
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

const WITH_SCENE: &str = "
pub system Ball {
    param r = 1;
    root ball;
    node ball = material { color: (0.8, 0.2, 0.1) } -> sphere(r);
}

scene {
    camera: (0, 0.5, 6), look_at: (0, 0, 0), fov: 30,
    light: point((3, 5, 4), (1, 1, 1)),
    sky: (0.02, 0.02, 0.02),
    ground: none,
    width: 36, height: 20, spp: 1,
}
";

#[test]
fn a_scene_block_sets_camera_lights_ground_and_size_and_flags_override_it() {
    let dir = scratch_dir("scene");
    let file = dir.join("ball.nlcsg");
    std::fs::write(&file, WITH_SCENE).unwrap();
    // What the block says, as a scene.
    let loaded = nlcsg::model_file::load(&file, None).unwrap();
    let model = nlcsg::Interpreter::new(&loaded.graph, &loaded.graph.defaults()).unwrap();
    let scene = nlcsg::scene::Scene::framing(&model.bounds()).with(&loaded.scene);
    assert_eq!(scene.camera.position, DVec3::new(0.0, 0.5, 6.0));
    assert_eq!(scene.camera.fov_degrees, 30.0);
    assert_eq!(scene.lights.len(), 1);
    assert!(scene.ground.is_none());
    // Its render defaults, and flags over them.
    let png = dir.join("ball.png");
    let (code, err) = nlcsg(&[
        "render",
        file.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (36, 20));
    // The ball is in the middle and red; the corner is the block's dark sky, not the studio's.
    let centre = img.get_pixel(18, 10).0;
    assert!(
        centre[0] > centre[1] + 40 && centre[0] > centre[2] + 40,
        "{centre:?}"
    );
    assert!(
        img.get_pixel(0, 0).0.iter().all(|&c| c < 60),
        "{:?}",
        img.get_pixel(0, 0)
    );
    let (code, err) = nlcsg(&[
        "render",
        file.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--width",
        "24",
        "--camera",
        "0,0.5,60",
    ]);
    assert_eq!(code, 0, "{err}");
    let far = image::open(&png).unwrap().to_rgb8();
    assert_eq!(far.dimensions(), (24, 20));
    // From ten times farther away the ball covers (almost) nothing.
    let red = |im: &image::RgbImage| im.pixels().filter(|p| p.0[0] > p.0[1] + 40).count();
    assert!(red(&far) * 20 < red(&img), "{} vs {}", red(&far), red(&img));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_file_without_a_scene_block_is_framed_by_its_bounds() {
    let dir = scratch_dir("frame");
    let file = dir.join("far.nlcsg");
    // A small sphere far from the origin: a fixed default camera would miss it.
    std::fs::write(
        &file,
        "pub system Far { root a; node a = transform [translate(40, 3, -20)] -> sphere(0.5); }",
    )
    .unwrap();
    let png = dir.join("far.png");
    let (code, err) = nlcsg(&[
        "render",
        file.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--aov",
        "mask",
        "--width",
        "40",
        "--height",
        "30",
        "--spp",
        "1",
    ]);
    assert_eq!(code, 0, "{err}");
    let mask = image::open(&png).unwrap().to_luma8();
    let covered = mask.pixels().filter(|p| p.0[0] > 128).count();
    assert!(covered > 40 && covered < 1200, "{covered} of 1200 pixels");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_missing_file_is_one_clear_line() {
    let (code, err) = nlcsg(&["render", "no/such/model.nlcsg"]);
    assert_ne!(code, 0);
    assert!(err.contains("no/such/model.nlcsg"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
}

/// Text that nests or chains past what can be parsed (each of these aborted the process on a
/// stack overflow, in the parser or in dropping what it read): a clear error at its place,
/// exit code 2, no picture; and one just within the language's limits still renders.
#[test]
fn model_files_that_nest_past_any_stack_are_refused_at_their_place() {
    let dir = scratch_dir("deep");
    // Renders a one-node model whose node is `body`, small: its file, exit code, stderr, and
    // whether a picture was written.
    let render = |name: &str, body: &str| {
        let file = dir.join(format!("{name}.nlcsg"));
        std::fs::write(
            &file,
            format!("pub system Deep {{ root a; node a = {body}; }}\n"),
        )
        .unwrap();
        let png = dir.join(format!("{name}.png"));
        let (code, err) = nlcsg(&[
            "render",
            file.to_str().unwrap(),
            "--width",
            "16",
            "--height",
            "12",
            "-o",
            png.to_str().unwrap(),
        ]);
        (file, code, err, png.exists())
    };
    let n = 100_000;
    let cases = [
        (
            "parens",
            format!("sphere({}1{})", "(".repeat(n), ")".repeat(n)),
        ),
        ("signs", format!("sphere({}1)", "- ".repeat(n))),
        ("joined_signs", format!("sphere({}1)", "&".repeat(n))),
        ("sum", format!("sphere({})", vec!["1"; n].join(" + "))),
        (
            "unions",
            format!("{}sphere(1){}", "union { ".repeat(n), " }".repeat(n)),
        ),
        (
            "chain",
            format!("{}sphere(1)", "transform [scale(1)] -> ".repeat(n)),
        ),
    ];
    for (what, body) in cases {
        let (file, code, err, written) = render(what, &body);
        assert_eq!(code, 2, "{what}: {err}");
        let place = format!("{}:1:", file.display());
        assert!(err.contains(&place), "{what}: no `file:line:col` in {err}");
        assert!(
            err.contains("too deep to be read") || err.contains("too long to be read"),
            "{what}: {err}"
        );
        assert!(!written, "{what}: a picture was written");
    }
    // 500 brackets deep nests 501, within the language's 512: it renders.
    let (_, code, err, written) = render(
        "within",
        &format!("sphere({}1{})", "(".repeat(500), ")".repeat(500)),
    );
    assert_eq!(code, 0, "{err}");
    assert!(written);
    std::fs::remove_dir_all(&dir).ok();
}

/// A 100 000-digit literal took about 50 s to read (syn reads integers in time that grows with
/// the square of their length), and its report echoed the whole line with a caret under every
/// digit. A literal longer than any number needs is refused at once, at its place, and a long
/// line is shown clipped around the culprit, with its true column.
#[test]
fn a_literal_longer_than_any_number_is_refused_and_long_lines_are_shown_clipped() {
    let dir = scratch_dir("literal");
    let file = dir.join("long.nlcsg");
    let digits = "1".repeat(100_000);
    std::fs::write(
        &file,
        format!("pub system Long {{ root a; node a = sphere({digits}); }}\n"),
    )
    .unwrap();
    let (code, err) = nlcsg(&["check", file.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("100000 characters long") && err.contains("exponent"),
        "{err}"
    );
    assert!(err.contains(&format!("{}:1:43", file.display())), "{err}");
    assert!(err.len() < 2000, "a report of {} bytes", err.len());
    // A mistake far along a long line: its column is the line's, its text is around it.
    let spheres = "sphere(1), ".repeat(1000);
    std::fs::write(
        &file,
        format!("pub system Long {{ root a; node a = union {{ {spheres}sphere(q) }}; }}\n"),
    )
    .unwrap();
    let (code, err) = nlcsg(&["check", file.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    let column = "pub system Long { root a; node a = union { ".len() + spheres.len() + 8;
    assert!(
        err.contains(&format!("{}:1:{column}", file.display())),
        "{err}"
    );
    assert!(
        err.contains("…sphere(1), ") && err.contains("sphere(q)"),
        "{err}"
    );
    assert!(err.len() < 2000, "a report of {} bytes", err.len());
    // The caret is under the `q`.
    let lines: Vec<&str> = err.lines().collect();
    let shown = lines.iter().position(|l| l.contains("sphere(q)")).unwrap();
    let at = |line: &str, i: usize| line[..i].chars().count();
    let q = at(lines[shown], lines[shown].find("sphere(q)").unwrap()) + "sphere(".len();
    let caret = lines[shown + 1].find('^').map(|i| at(lines[shown + 1], i));
    assert_eq!(caret, Some(q), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `check` passed models that `render` refused at their own defaults, and took no `-D`; the
/// preview refused them (at line 0). Now `check` builds the model as `render` does, at its
/// defaults and at the `-D` values given, and every command reports what the build finds at
/// the node it is about, with the line and a caret.
#[test]
fn check_builds_the_model_and_every_command_reports_its_errors_at_their_node() {
    let dir = scratch_dir("build-errors");
    let file = dir.join("m.nlcsg");
    let path = file.to_str().unwrap();
    let model = |node: &str| {
        format!(
            "pub system M {{\n    param d = 1;\n    param k = 1;\n    root r;\n    node r = {node};\n}}\n"
        )
    };
    for (node, place, says) in [
        (
            "transform [taper(y: 1 - 2 * y)] -> box(-0.5, -0.5, -0.5, 0.5, 0.5, 0.5)",
            "5:10",
            "taper radius is 0",
        ),
        (
            "transform [bend(y, rate: 1e6, centre: 0, region: (-1, 1))] -> sphere(1)",
            "5:10",
            "cannot be traced",
        ),
        ("calc { d = 0 } -> sphere(1 / d)", "5:32", "radius is inf"),
        (
            "transform [scale(1e308)] -> sphere(1)",
            "5:10",
            "stretches too far",
        ),
        (
            "transform [rotate(0, 0, 0, 30)] -> sphere(1)",
            "5:10",
            "not finite",
        ),
        (
            "if d > 0 { r } else { sphere(1) }",
            "5:10",
            "recurses forever",
        ),
        (
            "repeat i in 0..d + 0.5 { sphere(1) }",
            "5:14",
            "whole numbers",
        ),
    ] {
        std::fs::write(&file, model(node)).unwrap();
        let png = dir.join("m.png");
        for args in [
            vec!["check", path],
            vec![
                "render",
                path,
                "--width",
                "8",
                "--height",
                "6",
                "-o",
                png.to_str().unwrap(),
            ],
        ] {
            let (code, err) = nlcsg(&args);
            assert_eq!(code, 2, "{node}: {args:?}: {err}");
            assert!(
                err.contains(&format!("{path}:{place}")),
                "{node}: {args:?}: {err}"
            );
            assert!(
                err.contains(says) && err.contains('^'),
                "{node}: {args:?}: {err}"
            );
            assert!(!png.exists());
        }
    }
    // Fine at its defaults, not at `-D k=0` (a radius of 0): `check` says so when asked.
    std::fs::write(&file, model("sphere(k)")).unwrap();
    let (code, err) = nlcsg(&["check", path]);
    assert_eq!(code, 0, "{err}");
    let (code, err) = nlcsg(&["check", path, "-D", "k=0"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(&format!("{path}:5:10")) && err.contains("k = 0"),
        "{err}"
    );
    let (code, err) = nlcsg(&["check", path, "-D", "q=0"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no parameter `q`"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A chain of aliases (`node a0 = a1; node a1 = a2; …`) was resolved from each of its nodes
/// anew, in time that grows with the square of its length (100 000 took minutes), and every
/// one of 20 000 mistakes was found in the text anew to be shown (18 s for a 1 MB file).
/// Aliases are resolved once a chain, and a report shows the first 50 mistakes and counts
/// the rest.
#[test]
fn long_alias_chains_and_many_mistakes_take_time_linear_in_the_text() {
    let dir = scratch_dir("aliases");
    let file = dir.join("a.nlcsg");
    let n = 30_000;
    let mut text = String::from("pub system A {\n    root a0;\n");
    for i in 0..n {
        text += &format!("    node a{i} = a{};\n", i + 1);
    }
    text += &format!("    node a{n} = sphere(1);\n}}\n");
    std::fs::write(&file, &text).unwrap();
    let (code, err) = nlcsg(&["check", file.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    // 2000 mistakes: 50 shown, the rest counted.
    let mut text = String::from("pub system M {\n    root a0;\n");
    for i in 0..2000 {
        text += &format!("    node a{i} = sphere(q{i});\n");
    }
    text += "}\n";
    std::fs::write(&file, &text).unwrap();
    let (code, err) = nlcsg(&["check", file.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert_eq!(err.matches("unknown parameter").count(), 50, "{err}");
    assert!(
        err.contains("… and 1950 more") && err.contains("2000 mistakes"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// What a new user met besides slowness (issue 29, item 5), each fixed: the endless-recursion
/// error named the node where the depth limit struck (`climber`), or an inline node no file
/// names (`fan.2`); the limit could not be raised; `check` lowercased the system's name and
/// `--system Plam` put a caret on a doc comment; `hash()` was taken silently; no ground but
/// `plain` could be matte.
#[test]
fn what_a_new_user_met_is_said_in_their_words() {
    let dir = scratch_dir("new-user");
    let file = dir.join("m.nlcsg");
    let path = file.to_str().unwrap();
    let run = |text: &str, args: &[&str]| {
        std::fs::write(&file, text).unwrap();
        let mut all = vec![args[0], path];
        all.extend_from_slice(&args[1..]);
        nlcsg(&all)
    };
    // A recursion whose counter is never changed, below a node that reads `hash`.
    let (code, err) = run(
        "pub system R {\n    param n = 5;\n    root row;\n    node row = if n > 0 { union { climber, transform [translate(1, 0, 0)] -> row } } else { empty };\n    node climber = transform [rotate(y: 360 * hash(0))] -> box(-0.1, 0, -0.1, 0.1, 1, 0.1);\n}\n",
        &["check"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("node `row`") && err.contains("`n` stays 5"),
        "{err}"
    );
    let said = err.lines().next().unwrap_or("");
    assert!(
        err.contains(&format!("{path}:4:10")) && !said.contains("climber"),
        "{err}"
    );
    // An inline node is named by the node it is written in.
    let (code, err) = run(
        "pub system F {\n    param d = -1;\n    root fan;\n    node fan = union { sphere(1), transform [translate(2, 0, 0)] -> sphere(d) };\n}\n",
        &["check"],
    );
    assert_eq!(code, 2, "{err}");
    let said = err.lines().next().unwrap_or("");
    assert!(
        said.contains("node `fan`:") && !said.contains("fan."),
        "{err}"
    );
    // A recursion that ends, deeper than the default limit: said so, and `--max-depth` lets
    // it through (check and render alike).
    let deep = "pub system R {\n    param n = 600;\n    root row;\n    node row = if n > 0 { union { box(-0.1, 0, -0.1, 0.1, 1, 0.1), calc { n = n - 1 } -> transform [translate(1, 0, 0), scale(0.99)] -> row } } else { empty };\n}\n";
    let (code, err) = run(deep, &["check"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("`n` goes") && err.contains("--max-depth"),
        "{err}"
    );
    let png = dir.join("m.png");
    let png = png.to_str().unwrap();
    let (code, err) = run(deep, &["check", "--max-depth", "4000"]);
    assert_eq!(code, 0, "{err}");
    let (code, err) = run(
        deep,
        &[
            "render",
            "--max-depth",
            "4000",
            "--width",
            "16",
            "--height",
            "12",
            "-o",
            png,
        ],
    );
    assert_eq!(code, 0, "{err}");
    // The system's name as written; a system that is not there, in one line.
    let ball = "/// A ball.\npub system BigBall {\n    root b;\n    node b = sphere(1);\n}\n";
    let (code, out) = {
        std::fs::write(&file, ball).unwrap();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_nlcsg"))
            .args(["check", path])
            .output()
            .unwrap();
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stdout).into_owned(),
        )
    };
    assert_eq!(code, Some(0));
    assert!(
        out.contains("system `BigBall` is fine (0 parameters, 1 node)"),
        "{out}"
    );
    let (code, err) = run(ball, &["check", "--system", "Plam"]);
    assert_eq!(code, 2);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("no system `Plam`") && err.contains("`BigBall`"),
        "{err}"
    );
    // `hash()` says what it is missing.
    let (code, err) = run(
        "pub system H {\n    root b;\n    node b = sphere(0.5 + hash());\n}\n",
        &["check"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("`hash(0)`") && err.contains(&format!("{path}:3:27")),
        "{err}"
    );
    // Any ground may be matte, or a mirror; past 1 is refused.
    let floor = |r: &str| {
        format!("pub system G {{\n    root b;\n    node b = sphere(1);\n}}\nscene {{\n    ground: checker(-1, (0.9, 0.9, 0.9), (0.1, 0.1, 0.1), 0.5), ground_reflection: {r},\n}}\n")
    };
    let shot = |r: &str| {
        let (code, err) = run(
            &floor(r),
            &[
                "render", "--width", "24", "--height", "18", "--spp", "1", "-o", png,
            ],
        );
        assert_eq!(code, 0, "{err}");
        std::fs::read(png).unwrap()
    };
    assert!(
        shot("0") != shot("0.6"),
        "the ground's reflection changes the picture"
    );
    let (code, err) = run(&floor("1.5"), &["check"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("ground's reflection is 1.5"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A model file may use the systems of another (`use "palm.nlcsg";`, read beside it): a grove
/// had to copy the palm in (issue 29). A mistake in a used file is reported in that file; a
/// missing one, or a circle of uses, at the `use`.
#[test]
fn a_model_file_uses_the_systems_of_another() {
    let dir = scratch_dir("uses");
    std::fs::create_dir_all(dir.join("lib")).unwrap();
    std::fs::write(
        dir.join("lib/ball.nlcsg"),
        "pub system Ball {\n    param r = 0.4;\n    root b;\n    node b = sphere(r);\n}\n",
    )
    .unwrap();
    // Used by two paths (directly, and by `pair.nlcsg`, as `./ball.nlcsg`): read once.
    std::fs::write(
        dir.join("lib/pair.nlcsg"),
        "use \"./ball.nlcsg\";\npub system Pair {\n    root p;\n    node p = union { Ball(), transform [translate(1, 0, 0)] -> Ball(r: 0.2) };\n}\n",
    )
    .unwrap();
    let row = dir.join("row.nlcsg");
    let text = "// Two pairs and a ball.\nuse \"lib/ball.nlcsg\";\nuse \"lib/pair.nlcsg\";\n\npub system Row {\n    root r;\n    node r = union { Pair(), transform [translate(0, 1, 0)] -> Pair(), transform [translate(-1, 0, 0)] -> Ball() };\n}\n";
    std::fs::write(&row, text).unwrap();
    let (code, err) = nlcsg(&["check", row.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let png = dir.join("row.png");
    let (code, err) = nlcsg(&[
        "render",
        row.to_str().unwrap(),
        "--width",
        "32",
        "--height",
        "24",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let loaded = nlcsg::model_file::load(&row, None).unwrap();
    let balls = loaded
        .graph
        .nodes
        .iter()
        .filter(|n| matches!(n.kind, nlcsg::graph::NodeKind::Primitive { .. }))
        .count();
    assert_eq!(balls, 1, "Ball is in the model once");
    // A mistake in a used file: reported there, at its own line.
    std::fs::write(
        dir.join("lib/ball.nlcsg"),
        "pub system Ball {\n    param r = 0.4;\n    root b;\n    node b = sphere(q);\n}\n",
    )
    .unwrap();
    let (code, err) = nlcsg(&["check", row.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("lib/ball.nlcsg:4:21") && err.contains("unknown parameter `q`"),
        "{err}"
    );
    // A missing file, at its `use`; a circle, at the use that closes it.
    std::fs::write(&row, text.replace("lib/pair.nlcsg", "lib/nope.nlcsg")).unwrap();
    let (code, err) = nlcsg(&["check", row.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("row.nlcsg:3:1") && err.contains("cannot read `lib/nope.nlcsg`"),
        "{err}"
    );
    std::fs::write(dir.join("lib/ball.nlcsg"), "use \"../row.nlcsg\";\n").unwrap();
    std::fs::write(&row, text).unwrap();
    let (code, err) = nlcsg(&["check", row.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("circle"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_interpreter_sizes_any_scratch_on_entry() {
    let g = nlcsg::models::sierpinski::graph();
    let model = nlcsg::Interpreter::new(&g, &g.defaults()).unwrap();
    let ray = nlcsg::Ray::new(DVec3::new(0.3, 0.2, 9.0), DVec3::new(0.0, 0.0, -1.0));
    let want = model.intersect(&ray, 0.0, f64::INFINITY, &mut model.scratch());
    assert!(want.is_some());
    // A default scratch, and one with too many parameters, give the same hit.
    let mut empty = nlcsg::Scratch::default();
    assert_eq!(model.intersect(&ray, 0.0, f64::INFINITY, &mut empty), want);
    let mut long = nlcsg::Scratch {
        params: vec![9.0; 10],
        ..nlcsg::Scratch::default()
    };
    assert_eq!(model.intersect(&ray, 0.0, f64::INFINITY, &mut long), want);
    assert!(model.occluded(&ray, 0.0, f64::INFINITY, &mut nlcsg::Scratch::default()));
    // Bounds of a state asked with the wrong number of parameters, or of no node: none.
    assert_eq!(model.state_bounds(g.root, &[], 0), None);
    assert_eq!(
        model.state_bounds(nlcsg::NodeId(9999), &g.defaults(), 0),
        None
    );
    // Values of the wrong length are a typed error.
    assert!(nlcsg::Interpreter::new(&g, &[1.0]).is_err());
}

/// The README's first model (`examples/tree.nlcsg`, shown there in full) checks without a
/// word and renders its tree: bark and leaves in the picture, and more of the picture covered
/// at a greater depth.
#[test]
fn the_readmes_first_model_checks_and_renders_its_tree() {
    let file = "examples/tree.nlcsg";
    let readme = std::fs::read_to_string("README.md").unwrap();
    let text = std::fs::read_to_string(file).unwrap();
    assert!(
        readme.contains(text.trim_end()),
        "the README shows {file} as it is"
    );
    let (code, err) = nlcsg(&["check", file]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("warning"), "{err}");
    let dir = scratch_dir("tree");
    let covered = |depth: &str| {
        let out = dir.join(format!("tree-{depth}.png"));
        let args = ["--width", "48", "--height", "36", "--spp", "1", "-D"];
        let (code, err) = nlcsg(
            &[
                &["render", file, "-o", out.to_str().unwrap(), "--aov", "mask"][..],
                &args[..],
                &[format!("depth={depth}").as_str()][..],
            ]
            .concat(),
        );
        assert_eq!(code, 0, "{err}");
        let mask = image::open(&out).unwrap().to_luma8();
        mask.pixels().filter(|p| p.0[0] > 127).count()
    };
    let (bare, tree) = (covered("1"), covered("5"));
    assert!(
        bare > 0 && tree > bare + 50,
        "depth 1: {bare} pixels, depth 5: {tree}"
    );
    let shaded = dir.join("tree.png");
    let (code, err) = nlcsg(&[
        "render",
        file,
        "-o",
        shaded.to_str().unwrap(),
        "--width",
        "96",
        "--height",
        "72",
        "--spp",
        "1",
    ]);
    assert_eq!(code, 0, "{err}");
    let rgb = image::open(&shaded).unwrap().to_rgb8();
    let bark = rgb
        .pixels()
        .filter(|p| p.0[0] > p.0[1] && p.0[1] > p.0[2] + 20)
        .count();
    let leaves = rgb
        .pixels()
        .filter(|p| p.0[1] > p.0[0] + 30 && p.0[1] > p.0[2] + 30)
        .count();
    assert!(
        bark > 20 && leaves > 3,
        "bark {bark} pixels, leaves {leaves}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
