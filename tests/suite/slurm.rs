//! The Slurm scripts (`scripts/slurm/`) against a real Slurm: an array job of 4 shards and
//! its merge job make the picture a render on one machine makes, byte for byte; a task that
//! fails leaves the merge undone, the merge names the missing shard, and submitting that task
//! again completes the picture.
//!
//! Skipped with a message where no Slurm answers (`sinfo`); `.ci/run` starts a one-node
//! cluster (`scripts/slurm/one-node.sh`) and sets `NLCSG_SLURM_TEST=1`, which makes a missing
//! Slurm a failure.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const SCRIPTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/slurm");
const FLAGS: [&str; 7] = [
    "sierpinski",
    "--width",
    "64",
    "--height",
    "48",
    "--spp",
    "2",
];

fn slurm_answers() -> bool {
    Command::new("sinfo")
        .args(["-h", "-o", "%T"])
        .output()
        .is_ok_and(|o| o.status.success() && !o.stdout.is_empty())
}

fn run(dir: &Path, program: &str, args: &[&str]) -> String {
    let out = Command::new(program)
        .args(args)
        .current_dir(dir)
        .env("NLCSG", env!("CARGO_BIN_EXE_nlcsg"))
        .output()
        .unwrap_or_else(|e| panic!("{program}: {e}"));
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{program} {args:?}: {text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

/// Waits until none of `jobs` is queued or running.
fn wait_for(dir: &Path, jobs: &[&str]) {
    let start = Instant::now();
    loop {
        let out = Command::new("squeue")
            .args(["-h", "-o", "%i %T", "-j", &jobs.join(",")])
            .output()
            .expect("squeue runs");
        let queued = String::from_utf8_lossy(&out.stdout).into_owned();
        if !out.status.success() || queued.trim().is_empty() {
            return;
        }
        if start.elapsed() > Duration::from_secs(300) {
            panic!(
                "jobs {jobs:?} still queued after 5 minutes:\n{queued}\n{}",
                logs(dir)
            );
        }
        std::thread::sleep(Duration::from_millis(300));
    }
}

/// What the jobs wrote, for a failure's message.
fn logs(dir: &Path) -> String {
    let mut all = String::new();
    for e in std::fs::read_dir(dir).unwrap().filter_map(|e| e.ok()) {
        if e.file_name().to_string_lossy().ends_with(".log") {
            all += &format!("== {:?}\n", e.file_name());
            all += &std::fs::read_to_string(e.path()).unwrap_or_default();
        }
    }
    all
}

fn job_state(dir: &Path, job: &str) -> String {
    run(dir, "scontrol", &["show", "job", job])
}

/// The picture rendered on one machine, to compare with.
fn single(dir: &Path) -> Vec<u8> {
    let path = dir.join("single.png");
    let args: Vec<&str> = ["render"]
        .into_iter()
        .chain(FLAGS)
        .chain(["-o", path.to_str().unwrap()])
        .collect();
    run(dir, env!("CARGO_BIN_EXE_nlcsg"), &args);
    std::fs::read(path).unwrap()
}

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nlcsg-slurm-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("out")).unwrap();
    dir
}

/// `submit.sh 4 out/p.png FLAGS…`: the array job's and the merge job's ids.
fn submit(dir: &Path) -> (String, String) {
    let args: Vec<&str> = ["4", "out/p.png"].into_iter().chain(FLAGS).collect();
    let said = run(dir, &format!("{SCRIPTS}/submit.sh"), &args);
    let ids: Vec<&str> = said.split_whitespace().collect();
    match ids[..] {
        ["render", r, "merge", m] => (r.to_string(), m.to_string()),
        _ => panic!("submit.sh said {said:?}"),
    }
}

#[test]
fn an_array_job_and_its_merge_make_the_picture_and_a_failed_task_is_rendered_again() {
    if !slurm_answers() {
        assert!(
            std::env::var_os("NLCSG_SLURM_TEST").is_none(),
            "NLCSG_SLURM_TEST is set but no Slurm answers `sinfo` (is SLURM_CONF set?)"
        );
        eprintln!("skipped: no Slurm answers `sinfo` (scripts/slurm/one-node.sh starts one)");
        return;
    }
    // Four tasks and the merge.
    let dir = folder("whole");
    let (render, merge) = submit(&dir);
    wait_for(&dir, &[&render, &merge]);
    let picture = dir.join("out/p.png");
    assert!(picture.is_file(), "no picture:\n{}", logs(&dir));
    assert!(
        std::fs::read(&picture).unwrap() == single(&dir),
        "the merged picture differs"
    );
    std::fs::remove_dir_all(&dir).ok();

    // Task 2 cannot write its shard (a folder is where it would go), so it fails.
    let dir = folder("failed");
    let blocked = dir.join("out/p.shard-2-of-4.exr");
    std::fs::create_dir(&blocked).unwrap();
    let (render, merge) = submit(&dir);
    wait_for(&dir, &[&render, &merge]);
    let picture = dir.join("out/p.png");
    assert!(!picture.exists());
    let state = job_state(&dir, &merge);
    assert!(
        state.contains("DependencyNeverSatisfied"),
        "the merge job ran after a failed task:\n{state}"
    );
    // A merge job on its own refuses, naming the missing shard and how to render it.
    let said = run(
        &dir,
        "sbatch",
        &[
            "--parsable",
            &format!("{SCRIPTS}/merge.sbatch"),
            "out/p.png",
        ],
    );
    let alone = said.trim().split(';').next().unwrap().to_string();
    wait_for(&dir, &[&alone]);
    assert!(job_state(&dir, &alone).contains("JobState=FAILED"));
    let log = std::fs::read_to_string(dir.join(format!("nlcsg-merge-{alone}.log"))).unwrap();
    assert!(
        log.contains("1 of 4 shards is missing: 2") && log.contains("--shard 2/4"),
        "{log}"
    );
    assert!(!picture.exists());
    // Task 2 submitted again alone, and a merge after it: the picture, the same bytes.
    std::fs::remove_dir(&blocked).unwrap();
    let script = format!("{SCRIPTS}/render.sbatch");
    let args: Vec<&str> = ["--parsable", "--array=2", &script, "4", "out/p.png"]
        .into_iter()
        .chain(FLAGS)
        .collect();
    let again = run(&dir, "sbatch", &args).trim().to_string();
    let after = format!("--dependency=afterok:{again}");
    let merge = run(
        &dir,
        "sbatch",
        &[
            "--parsable",
            &after,
            &format!("{SCRIPTS}/merge.sbatch"),
            "out/p.png",
        ],
    )
    .trim()
    .to_string();
    wait_for(&dir, &[&again, &merge]);
    assert!(picture.is_file(), "no picture:\n{}", logs(&dir));
    assert!(
        std::fs::read(&picture).unwrap() == single(&dir),
        "the merged picture differs"
    );
    std::fs::remove_dir_all(&dir).ok();
}
