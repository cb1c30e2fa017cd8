//! Sequences of frames (`render --frames N`): each frame is the picture a single render with
//! that frame's parameters and camera makes, byte for byte; one frame alone (`--frame K`),
//! and frames shared out to tasks or cut into shards, make the same pictures.

use std::path::Path;

use crate::common;
use crate::common::{nlcsg_ok as ok, temp_folder};

fn nlcsg(args: &[&str]) -> (i32, String) {
    common::nlcsg_with(args, &[])
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

const SIZE: [&str; 7] = [
    "sierpinski",
    "--width",
    "48",
    "--height",
    "36",
    "--spp",
    "1",
];

/// A single render with `more` flags.
fn single(dir: &Path, name: &str, more: &[&str]) -> Vec<u8> {
    let out = dir.join(name);
    ok(&[&["render"], &SIZE[..], more, &["-o", s(&out)]].concat());
    std::fs::read(out).unwrap()
}

#[test]
fn each_frame_is_the_render_with_its_parameters_and_camera() {
    let dir = temp_folder("frames-equal");
    let pattern = dir.join("f-%02d.png");
    let sweep = ["--frames", "3", "--sweep", "taper=0..0.4"];
    ok(&[&["render"], &SIZE[..], &sweep, &["-o", s(&pattern)]].concat());
    for (k, taper) in ["0", "0.2", "0.4"].iter().enumerate() {
        let frame = std::fs::read(dir.join(format!("f-{k:02}.png"))).unwrap();
        let define = format!("taper={taper}");
        assert!(
            frame == single(&dir, "one.png", &["-D", &define]),
            "frame {k} is not the render at {define}"
        );
    }
    assert!(
        std::fs::read(dir.join("f-00.png")).unwrap()
            != std::fs::read(dir.join("f-02.png")).unwrap(),
        "the sweep changed nothing"
    );
    // One frame alone.
    let alone = dir.join("g-%d.png");
    ok(&[
        &["render"],
        &SIZE[..],
        &sweep,
        &["--frame", "1", "-o", s(&alone)],
    ]
    .concat());
    assert!(!dir.join("g-0.png").exists() && !dir.join("g-2.png").exists());
    assert!(
        std::fs::read(dir.join("g-1.png")).unwrap() == std::fs::read(dir.join("f-01.png")).unwrap()
    );
    // A camera path: the first frame at --camera, the last at --camera-to; an orbit's first
    // frame is the camera unmoved.
    let path = [
        "--frames",
        "2",
        "--camera",
        "4,2,6",
        "--camera-to",
        "-2,3,6",
        "-o",
    ];
    let cam = dir.join("c-%d.png");
    ok(&[&["render"], &SIZE[..], &path, &[s(&cam)]].concat());
    assert!(
        std::fs::read(dir.join("c-0.png")).unwrap()
            == single(&dir, "one.png", &["--camera", "4,2,6"])
    );
    assert!(
        std::fs::read(dir.join("c-1.png")).unwrap()
            == single(&dir, "one.png", &["--camera", "-2,3,6"])
    );
    let orbit = dir.join("o-%d.png");
    ok(&[
        &["render"],
        &SIZE[..],
        &["--frames", "4", "--orbit", "360", "-o", s(&orbit)],
    ]
    .concat());
    let plain = single(&dir, "one.png", &[]);
    assert!(std::fs::read(dir.join("o-0.png")).unwrap() == plain);
    assert!(
        std::fs::read(dir.join("o-2.png")).unwrap() != plain,
        "half a turn changed nothing"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn tasks_share_the_frames_and_with_more_tasks_than_frames_cut_each_into_shards() {
    let dir = temp_folder("frames-tasks");
    let sweep = ["--frames", "2", "--sweep", "taper=0..0.3"];
    let whole = dir.join("w-%d.png");
    ok(&[&["render"], &SIZE[..], &sweep, &["-o", s(&whole)]].concat());
    // 2 tasks for 2 frames: a frame each.
    let each = dir.join("e-%d.png");
    for t in ["0/2", "1/2"] {
        ok(&[
            &["render"],
            &SIZE[..],
            &sweep,
            &["--shard", t, "-o", s(&each)],
        ]
        .concat());
    }
    // 4 tasks for 2 frames: each frame in 2 shards, merged.
    let cut = dir.join("s-%d.png");
    for t in 0..4 {
        let task = format!("{t}/4");
        ok(&[
            &["render"],
            &SIZE[..],
            &sweep,
            &["--shard", &task, "-o", s(&cut)],
        ]
        .concat());
    }
    for k in 0..2 {
        let merged = dir.join(format!("m-{k}.png"));
        let a = dir.join(format!("s-{k}.shard-0-of-2.exr"));
        let b = dir.join(format!("s-{k}.shard-1-of-2.exr"));
        ok(&["merge", "-o", s(&merged), s(&a), s(&b)]);
        let w = std::fs::read(dir.join(format!("w-{k}.png"))).unwrap();
        assert!(
            std::fs::read(&merged).unwrap() == w,
            "frame {k} merged differs"
        );
        assert!(
            std::fs::read(dir.join(format!("e-{k}.png"))).unwrap() == w,
            "frame {k} differs"
        );
    }
    // Shards of two frames are of different renders.
    let a = dir.join("s-0.shard-0-of-2.exr");
    let b = dir.join("s-1.shard-1-of-2.exr");
    let (code, err) = nlcsg(&["merge", "-o", s(&dir.join("x.png")), s(&a), s(&b)]);
    assert!(code != 0 && err.contains("different renders"), "{err}");
    // A missing shard of a frame is named with the frame's command.
    let (code, err) = nlcsg(&["merge", "-o", s(&dir.join("x.png")), s(&a)]);
    assert!(code != 0 && err.contains("--frame 0 --shard 1/2"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn frame_mistakes_are_refused() {
    let dir = temp_folder("frames-refused");
    let out = dir.join("f-%d.png");
    let cases: [(&[&str], &str); 7] = [
        (&["--sweep", "taper=0..1"], "give --frames N"),
        (&["--frames", "3", "-o", "plain.png"], "frame number"),
        (&["-D", "taper=0..1"], "--sweep taper=0..1 --frames N"),
        (
            &["--frames", "3", "--frame", "3"],
            "frame 3 of 3 does not exist",
        ),
        (&["--frame", "1"], "give both"),
        (
            &["--frames", "3", "--shard", "1/5"],
            "multiple of the frames",
        ),
        (
            &["--frames", "2", "-D", "taper=0.1", "--sweep", "taper=0..1"],
            "both set",
        ),
    ];
    for (more, says) in cases {
        let has_o = more.contains(&"-o");
        let mut args = vec!["render"];
        args.extend(SIZE);
        args.extend(more);
        if !has_o {
            args.extend(["-o", s(&out)]);
        }
        let (code, err) = nlcsg(&args);
        assert!(code != 0 && err.contains(says), "{more:?}: {err}");
    }
    let (code, err) = nlcsg(&["chart", "sierpinski", "--frames", "2"]);
    assert!(code != 0 && err.contains("for `nlcsg render`"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
