//! The paper's plants written the natural way (`models/files/natural/`: counters recursing
//! through unions, one nonlinear transform over a whole plant), the yardstick of issue 29:
//! they check, build and render; where their geometry is the tuned built-in's they draw the
//! same; and the hints after a render name the node and the pattern that cost.

use nlcsg::glam::DVec3;
use nlcsg::model::Model;
use nlcsg::render::{render, Aov, RenderSettings};
use std::path::Path;

fn file(name: &str) -> nlcsg::Interpreter {
    file_with(name, nlcsg::prepared::Options::default())
}

fn file_with(name: &str, options: nlcsg::prepared::Options) -> nlcsg::Interpreter {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("models/files")
        .join(name);
    let f = nlcsg::model_file::load(&path, None).unwrap_or_else(|e| panic!("{name}: {e}"));
    nlcsg::Interpreter::with_options(&f.graph, &f.graph.defaults(), options)
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Recursions through unions traced level by level, as written (`--chains-as-written`).
fn as_written() -> nlcsg::prepared::Options {
    nlcsg::prepared::Options {
        chains: false,
        ..Default::default()
    }
}

fn settings(aov: Aov) -> RenderSettings {
    RenderSettings {
        width: 48,
        height: 36,
        spp: 1,
        threads: Some(2),
        aov,
        count: true,
        progress: false,
        ..RenderSettings::default()
    }
}

fn scene_of(name: &str) -> nlcsg::scene::Scene {
    (nlcsg::models::find(name).unwrap().scene)()
}

#[test]
fn natural_twins_render_what_their_built_ins_do() {
    for name in ["palm", "palms", "fence", "conifer"] {
        let natural = file(&format!("natural/{name}.nlcsg"));
        let tuned = file(&format!("{name}.nlcsg"));
        let scene = scene_of(name);
        let covered = |m: &dyn Model| {
            let film = render(m, &scene, &settings(Aov::Mask))
                .unwrap()
                .film
                .to_rgb8();
            film.chunks(3).filter(|p| p[0] > 127).count()
        };
        let (a, b) = (covered(&natural), covered(&tuned));
        assert!(b > 50, "{name}: the built-in covers {b} pixels");
        // The same plant, its instances varied otherwise (`hash` differs with the path).
        let ratio = a as f64 / b as f64;
        assert!(
            (0.6..1.6).contains(&ratio),
            "{name}: {a} pixels against {b}"
        );
    }
    // Below the crown the palm's geometry is the built-in's, though written otherwise (one bend
    // over trunk and crown, rings by a counter): the same normals, pixel for pixel.
    let mut trunk = scene_of("palm");
    trunk.camera.position = DVec3::new(2.5, 1.5, 3.0);
    trunk.camera.look_at = DVec3::new(0.0, 1.5, 0.0);
    let normals = |m: &dyn Model| {
        render(m, &trunk, &settings(Aov::Normal))
            .unwrap()
            .film
            .to_rgb8()
    };
    let (a, b) = (
        normals(&file("natural/palm.nlcsg")),
        normals(&file("palm.nlcsg")),
    );
    assert!(a == b, "the palm's trunk differs from the built-in's");
}

/// A natural twin's model as written: its one nonlinear transform over the plant not sunk
/// into the nonlinear ones below (`nlcsg_lang::sink`), nothing else optimized either.
fn as_written_file(name: &str, options: nlcsg::prepared::Options) -> nlcsg::Interpreter {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("models/files/natural")
        .join(name);
    let text = std::fs::read_to_string(path).unwrap();
    let mut lowered = nlcsg::lang::front::lower_source(&text).unwrap();
    let graph = lowered.front(0).unoptimized;
    nlcsg::Interpreter::with_options(&graph, &graph.defaults(), options).unwrap()
}

/// Sinking the palm's bend (the conifer's taper) into the fronds' bends (the limbs') makes one
/// curved ray through one fused map where there were two nested, the conifer's `hash`ed
/// placements read where they were written: the same picture but where the two refine a
/// silhouette differently, within ε.
#[test]
fn a_transform_sunk_into_the_ones_below_draws_what_the_nested_ones_did() {
    for (name, position, look_at) in [
        ("palm", DVec3::new(3.0, 6.5, 4.0), DVec3::new(0.0, 4.8, 0.0)),
        (
            "conifer",
            DVec3::new(4.0, 3.5, 5.0),
            DVec3::new(0.0, 2.5, 0.0),
        ),
    ] {
        let mut view = scene_of(name);
        view.camera.position = position;
        view.camera.look_at = look_at;
        let shaded = |m: &dyn Model| {
            let s = RenderSettings {
                width: 96,
                height: 72,
                ..settings(Aov::Shaded)
            };
            let out = render(m, &view, &s).unwrap();
            (out.film.to_rgb8(), out.stats.refine.polylines)
        };
        let file_name = format!("{name}.nlcsg");
        let (sunk, curved_sunk) = shaded(&file(&format!("natural/{file_name}")));
        let (written, curved_written) = shaded(&as_written_file(&file_name, Default::default()));
        let green = sunk.chunks(3).filter(|p| p[1] > p[0] + 20).count();
        assert!(green > 500, "{name}: the leaves cover {green} pixels");
        let off = sunk
            .chunks(3)
            .zip(written.chunks(3))
            .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 3))
            .count();
        assert!(
            off <= 3,
            "{name}: {off} pixels of {} differ",
            sunk.len() / 3
        );
        // Nested, every chord of the outer curve is curved again at each frond or limb.
        assert!(
            curved_written > 3 * curved_sunk,
            "{name}: {curved_written} curved rays as written, {curved_sunk} sunk"
        );
    }
}

#[test]
fn hints_name_the_node_and_the_pattern_that_cost() {
    let hints_of = |m: &nlcsg::Interpreter, name: &str| {
        let out = render(
            m,
            &scene_of(
                name.trim_start_matches("natural/")
                    .trim_end_matches(".nlcsg"),
            ),
            &settings(Aov::Shaded),
        )
        .unwrap();
        nlcsg::cli::hints(m, &out.stats, true)
    };
    let hints_with = |name: &str, options| hints_of(&file_with(name, options), name);
    let hints = |name: &str| hints_with(name, Default::default());
    // Traced as written, a union recursion costs a box test a level, and a bend over bends
    // nests curved rays. By default the engine balances the one and sinks the other (the
    // palm's bend into its fronds'), and then says nothing of either.
    let natural = hints_of(
        &as_written_file("palm.nlcsg", as_written()),
        "natural/palm.nlcsg",
    );
    assert_eq!(natural.len(), 2, "{natural:?}");
    let balanced = hints_of(
        &as_written_file("palm.nlcsg", Default::default()),
        "natural/palm.nlcsg",
    );
    assert_eq!(balanced.len(), 1, "{balanced:?}");
    assert!(balanced[0].contains("node `palm`"), "{balanced:?}");
    assert_eq!(hints("natural/palm.nlcsg"), Vec::<String>::new());
    assert!(
        natural[0].contains("node `pairs` recurses through a union, 18 levels deep"),
        "{natural:?}"
    );
    assert!(
        natural[1].contains("node `palm` is a nonlinear transform")
            && natural[1].contains("`frond`"),
        "{natural:?}"
    );
    let conifer = hints_of(
        &as_written_file("conifer.nlcsg", as_written()),
        "natural/conifer.nlcsg",
    );
    assert!(
        conifer.iter().any(|h| h.contains("`whorl_stack`"))
            && conifer
                .iter()
                .any(|h| h.contains("node `tree`") && h.contains("`limb`")),
        "{conifer:?}"
    );
    // As the engine runs them, nothing to say of either (the conifer's chains are balanced and
    // its taper sunk into its limbs' bends too).
    assert_eq!(hints("natural/conifer.nlcsg"), Vec::<String>::new());
    // The built-ins, written around the engine, and the fence twin, whose chains are short:
    // nothing to say.
    for name in [
        "palm.nlcsg",
        "palms.nlcsg",
        "conifer.nlcsg",
        "natural/fence.nlcsg",
    ] {
        assert_eq!(hints(name), Vec::<String>::new(), "{name}");
    }
}

/// A recursion that branches (two children of each union lead back) is a tree: its boxes are
/// a hierarchy already, and `repeat` would not balance it further. However many box tests a
/// ray it costs, the union hint says nothing of it.
#[test]
fn a_branching_recursion_gets_no_union_hint() {
    let dir = crate::common::temp_folder("branching-hint");
    let path = dir.join("bush.nlcsg");
    std::fs::write(
        &path,
        "pub system Bush {
            param n = 12;
            root bush;
            node bush = if n > 0 {
                calc { n = n - 1 } -> union {
                    box(-0.05, 0, -0.05, 0.05, 1, 0.05),
                    transform [translate(0, 0.9, 0), rotate(z: 12), scale(0.8)] -> bush,
                    transform [translate(0, 0.9, 0), rotate(z: -12), scale(0.8)] -> bush,
                }
            } else {
                sphere(0.1)
            };
        }
        scene { camera: (0, 2.8, 4.5), look_at: (0, 2.8, 0), fov: 40 }",
    )
    .unwrap();
    let f = nlcsg::model_file::load(&path, None).unwrap();
    let m = nlcsg::Interpreter::new(&f.graph, &f.graph.defaults()).unwrap();
    let scene = nlcsg::scene::Scene::framing(&m.bounds()).with(&f.scene);
    let out = render(&m, &scene, &settings(Aov::Shaded)).unwrap();
    let box_tests = out.stats.traversal.box_tests as f64 / out.stats.traversal.rays as f64;
    // Costly enough that a union hint would be given, were it a chain.
    assert!(box_tests > 60.0, "{box_tests}");
    let hints = nlcsg::cli::hints(&m, &out.stats, true);
    assert!(
        hints
            .iter()
            .all(|h| !h.contains("recurses through a union")),
        "{hints:?}"
    );
}

/// `check` says which nonlinear transforms the optimizer sank, and says nothing where none was.
#[test]
fn check_names_the_transforms_sunk() {
    let check = |name: &str| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("models/files")
            .join(name);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_nlcsg"))
            .arg("check")
            .arg(path)
            .output()
            .unwrap();
        assert!(o.status.success(), "{name}");
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let palm = check("natural/palm.nlcsg");
    assert!(
        palm.contains("note: the nonlinear transform `palm` is sunk"),
        "{palm}"
    );
    let tuned = check("palm.nlcsg");
    assert!(!tuned.contains("sunk"), "{tuned}");
}
