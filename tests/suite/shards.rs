//! A picture rendered in shards (`render --shard I/N`) and merged (`nlcsg merge`) is byte for
//! byte the picture rendered whole, and a merge that cannot make that picture says why and
//! writes nothing.

use std::path::{Path, PathBuf};

use crate::common::{nlcsg_ok as ok, nlcsg_with as nlcsg, temp_folder};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Renders `model` whole and in `n` shards with `flags`, merges them into a PNG and an EXR,
/// and checks both against the whole render's.
fn whole_equals_merged(dir: &Path, model: &str, flags: &[&str], n: u32) {
    let whole_png = dir.join("whole.png");
    let whole_exr = dir.join("whole.exr");
    for out in [&whole_png, &whole_exr] {
        ok(&[&["render", model, "-o", s(out)], flags].concat());
    }
    let picture = dir.join(format!("part-{n}.png"));
    for i in 0..n {
        let shard = format!("{i}/{n}");
        ok(&[
            &["render", model, "-o", s(&picture), "--shard", &shard],
            flags,
        ]
        .concat());
    }
    let shards: Vec<PathBuf> = (0..n)
        .map(|i| {
            let digits = (n - 1).max(1).to_string().len();
            dir.join(format!("part-{n}.shard-{i:0digits$}-of-{n}.exr"))
        })
        .collect();
    assert!(shards.iter().all(|p| p.is_file()), "{shards:?}");
    for (whole, ext) in [(&whole_png, "png"), (&whole_exr, "exr")] {
        let merged = dir.join(format!("merged-{n}.{ext}"));
        let mut args = vec!["merge", "-o", s(&merged)];
        args.extend(shards.iter().rev().map(|p| s(p)));
        ok(&args);
        let (a, b) = (
            std::fs::read(whole).unwrap(),
            std::fs::read(&merged).unwrap(),
        );
        assert!(
            a == b,
            "{model} {flags:?} in {n} shards: the merged {ext} differs"
        );
    }
    // And the picture is a picture: not one colour.
    let img = image::open(&whole_png).unwrap().to_rgb8();
    let first = img.get_pixel(0, 0);
    let others = img.pixels().filter(|p| *p != first).count();
    assert!(others > img.pixels().len() / 10, "{model}: a flat picture");
}

#[test]
fn shards_merge_into_the_picture_rendered_whole_byte_for_byte() {
    let dir = temp_folder("shards-equal");
    // 70 × 45: neither side a multiple of 16 (the renderer's tiles) or of the shards.
    let size = ["--width", "70", "--height", "45", "--spp", "2"];
    whole_equals_merged(&dir, "palms", &size, 3);
    whole_equals_merged(&dir, "palms", &size, 16);
    // Fewer runs of 16 pixels across than shards: dealt out row after row.
    let narrow = [
        "--width", "40", "--height", "5", "--spp", "2", "--camera", "0,1,9",
    ];
    whole_equals_merged(&dir, "palms", &narrow, 9);
    // A model file, through the interpreter; a channel scaled by the whole picture's range.
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/models/files/twig.nlcsg");
    whole_equals_merged(&dir, file, &size, 2);
    whole_equals_merged(
        &dir,
        "sierpinski",
        &[&size[..], &["--aov", "depth"]].concat(),
        4,
    );
    // A folder of shards is its shard files, and they must be of one render.
    let merged = dir.join("from-folder.png");
    let (code, err) = nlcsg(&["merge", "-o", s(&merged), s(&dir)], &[]);
    assert!(code != 0 && err.contains("different renders"), "{err}");
    let one = dir.join("one");
    std::fs::create_dir(&one).unwrap();
    for f in std::fs::read_dir(&dir).unwrap().filter_map(|e| e.ok()) {
        let name = f.file_name().to_string_lossy().into_owned();
        if name.starts_with("part-3.shard-") {
            std::fs::rename(f.path(), one.join(name)).unwrap();
        }
    }
    ok(&["merge", "-o", s(&merged), s(&one)]);
    assert!(std::fs::read(&merged).unwrap() == std::fs::read(dir.join("merged-3.png")).unwrap());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_merge_that_cannot_make_the_picture_says_why_and_writes_nothing() {
    let dir = temp_folder("shards-refused");
    let size = ["--width", "48", "--height", "32", "--spp", "1"];
    let shard = |name: &str, i: u32, n: u32, more: &[&str]| -> PathBuf {
        let picture = dir.join(format!("{name}.png"));
        let part = format!("{i}/{n}");
        ok(&[
            &["render", "sierpinski", "-o", s(&picture), "--shard", &part],
            &size[..],
            more,
        ]
        .concat());
        dir.join(format!("{name}.shard-{i}-of-{n}.exr"))
    };
    let a: Vec<PathBuf> = (0..4).map(|i| shard("a", i, 4, &[])).collect();
    let seed = shard("b", 1, 4, &["--seed", "7"]);
    let of_three = shard("c", 1, 3, &[]);
    let out = dir.join("out.png");
    let refused = |files: &[&Path], says: &[&str]| {
        let mut args = vec!["merge", "-o", s(&out)];
        args.extend(files.iter().map(|p| s(p)));
        let (code, err) = nlcsg(&args, &[]);
        assert_ne!(code, 0, "{files:?} merged");
        for n in says {
            assert!(err.contains(n), "{files:?}: `{err}` does not say `{n}`");
        }
        assert!(!out.exists(), "a refused merge wrote {}", out.display());
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(left.is_empty(), "{left:?}");
    };
    // Missing ones are named, with the command that renders each.
    refused(
        &[&a[0], &a[2]],
        &[
            "2 of 4 shards are missing: 1, 3",
            "--shard 1/4",
            "--shard 3/4",
            "sierpinski",
        ],
    );
    // The library says the same as a value a caller can match.
    use nlcsg::render::merge::{merge, Difference, MergeError};
    match merge(&[a[0].clone(), a[2].clone()], &out) {
        Err(nlcsg::Error::Merge(MergeError::Missing { count, missing, .. })) => {
            assert_eq!((count, missing), (4, vec![1, 3]))
        }
        other => panic!("{other:?}"),
    }
    match merge(&[a[0].clone(), of_three.clone()], &out) {
        Err(nlcsg::Error::Merge(MergeError::DifferentRenders { difference, .. })) => {
            assert!(matches!(
                difference,
                Difference::Settings(_) | Difference::Count { .. }
            ))
        }
        other => panic!("{other:?}"),
    }
    refused(
        &[&a[0], &a[1], &a[1], &a[2], &a[3]],
        &["shard 1/4 is there twice"],
    );
    refused(
        &[&a[0], &seed, &a[2], &a[3]],
        &["different renders", "seed 0", "seed 7"],
    );
    refused(&[&a[0], &of_three], &["different renders"]);
    // A file cut short: found when its rows are reached, and the picture so far is dropped.
    let bytes = std::fs::read(&a[3]).unwrap();
    let cut = dir.join("cut.shard-3-of-4.exr");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    refused(
        &[&a[0], &a[1], &a[2], &cut],
        &["cut.shard-3-of-4.exr", "cut short"],
    );
    // An EXR nlcsg did not write as a shard, and a file that is no EXR.
    let whole = dir.join("whole.exr");
    ok(&[&["render", "sierpinski", "-o", s(&whole)], &size[..]].concat());
    refused(&[&whole], &["without nlcsg's header"]);
    let text = dir.join("notes.shard-0-of-1.exr");
    std::fs::write(&text, "not a picture").unwrap();
    refused(&[&text], &["not an OpenEXR file"]);
    refused(
        &[&dir.join("nowhere.exr")],
        &["nowhere.exr", "cannot read it"],
    );
    // A picture written over one of its own shards: refused, and every shard is kept.
    let before = std::fs::read(&a[2]).unwrap();
    let mut args = vec!["merge", "-o", s(&a[2])];
    args.extend(a.iter().map(|p| s(p)));
    let (code, err) = nlcsg(&args, &[]);
    assert_ne!(code, 0, "merged over {}", a[2].display());
    assert!(err.contains("written over this shard"), "{err}");
    assert_eq!(
        std::fs::read(&a[2]).unwrap(),
        before,
        "the shard was changed"
    );
    // And the four make the picture.
    let mut args = vec!["merge", "-o", s(&out)];
    args.extend(a.iter().map(|p| s(p)));
    ok(&args);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn shard_auto_is_the_schedulers_task_and_its_mistakes_are_refused() {
    let dir = temp_folder("shards-auto");
    let picture = dir.join("p.png");
    let args = [
        "render",
        "sierpinski",
        "-o",
        s(&picture),
        "--width",
        "32",
        "--height",
        "32",
        "--spp",
        "1",
        "--shard",
        "auto",
    ];
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "11"),
        ("SLURM_ARRAY_TASK_MIN", "10"),
        ("SLURM_ARRAY_TASK_COUNT", "2"),
    ];
    let (code, err) = nlcsg(&args, &slurm);
    assert_eq!(code, 0, "{err}");
    assert!(dir.join("p.shard-1-of-2.exr").is_file());
    let (code, err) = nlcsg(
        &[&args[..], &["--shards", "4"]].concat(),
        &[("JOB_COMPLETION_INDEX", "3")],
    );
    assert_eq!(code, 0, "{err}");
    assert!(dir.join("p.shard-3-of-4.exr").is_file());
    let (code, err) = nlcsg(&args, &[]);
    assert!(code != 0 && err.contains("SLURM_ARRAY_TASK_ID"), "{err}");
    // A 20 × 2 picture has 4 runs of pixels: a fifth shard would have none.
    let tiny = [
        "render",
        "sierpinski",
        "-o",
        s(&picture),
        "--width",
        "20",
        "--height",
        "2",
    ];
    let (code, err) = nlcsg(&[&tiny[..], &["--shard", "4/5"]].concat(), &[]);
    assert!(code != 0 && err.contains("4 runs"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
