//! Frames: a render repeated over `--frames N`, with parameters swept (`--sweep
//! taper_all=0..0.5`) and the camera moved (`--orbit DEGREES` about the look-at point, or
//! `--camera-to X,Y,Z` from the camera), each frame written to `-o`'s pattern
//! (`frame-%04d.png`). `--frame K` renders one; a scheduler's tasks share the frames out, or
//! with more tasks than frames each frame's shards.

#[cfg(test)]
use crate::flags::parse_sweep;
use crate::flags::RenderFlags;
use crate::usage::{CliError as Error, CliResult as Result};
use nlcsg_runtime::render::shard::Shard;
use std::path::{Path, PathBuf};

/// One frame of a sequence to render: which, and (when the frame is cut) which shard of it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Job {
    pub(crate) frame: u32,
    pub(crate) shard: Option<Shard>,
}

/// The frames `flags` ask for, with `task` the scheduler's (or `--shard`'s) part of the work:
/// all `--frames` in turn, or only `--frame K`; a task of `T` takes every `T`-th frame, or
/// where the frames are fewer than the tasks, one shard of one frame (`T` a multiple of the
/// frames).
pub(crate) fn jobs(flags: &RenderFlags, task: Option<Shard>) -> Result<Vec<Job>> {
    let n = flags.frames.unwrap_or(1);
    let one = |frame: u32| -> Result<Vec<Job>> { Ok(vec![Job { frame, shard: task }]) };
    if let Some(k) = flags.frame {
        return one(k);
    }
    let Some(task) = task else {
        return Ok((0..n).map(|frame| Job { frame, shard: None }).collect());
    };
    if flags.frames.is_none() {
        return one(0);
    }
    let tasks = task.count;
    if tasks <= n {
        return Ok((task.index..n)
            .step_by(tasks as usize)
            .map(|frame| Job { frame, shard: None })
            .collect());
    }
    if tasks % n != 0 {
        return Err(Error::Usage(format!(
            "{tasks} tasks for {n} frames: with more tasks than frames each frame is cut into \
             shards, so the tasks must be a multiple of the frames ({} or {})",
            tasks / n * n,
            tasks.div_ceil(n) * n
        )));
    }
    let per = tasks / n;
    Ok(vec![Job {
        frame: task.index / per,
        shard: Some(Shard::new(task.index % per, per)?),
    }])
}

/// Checks the frame flags against each other.
pub(crate) fn check(flags: &RenderFlags) -> Result<()> {
    let moving = !flags.sweeps.is_empty() || flags.orbit.is_some() || flags.camera_to.is_some();
    match (flags.frames, flags.frame) {
        (None, Some(_)) => {
            return Err(Error::Usage(
                "--frame K is one frame of --frames N: give both".into(),
            ))
        }
        (None, None) if moving => {
            return Err(Error::Usage(
                "--sweep, --orbit and --camera-to move over the frames of a sequence: give \
                 --frames N"
                    .into(),
            ))
        }
        (Some(n), Some(k)) if k >= n => {
            return Err(Error::Usage(format!(
                "frame {k} of {n} does not exist: frames are numbered from 0 to {}",
                n - 1
            )))
        }
        _ => {}
    }
    for (i, s) in flags.sweeps.iter().enumerate() {
        if flags.sweeps[..i].iter().any(|t| t.name == s.name) {
            return Err(Error::Usage(format!(
                "`{}` is swept twice (--sweep): give one range",
                s.name
            )));
        }
        if flags.defines.iter().any(|(d, _)| *d == s.name) {
            return Err(Error::Usage(format!(
                "`{}` is both set (-D) and swept (--sweep): give one",
                s.name
            )));
        }
    }
    Ok(())
}

/// How far through the sequence frame `k` of `n` is: 0 at the first, 1 at the last.
fn along(k: u32, n: u32) -> f64 {
    if n <= 1 {
        0.0
    } else {
        k as f64 / (n - 1) as f64
    }
}

/// The flags of frame `k`: the sweeps' values at it set as parameters.
pub(crate) fn flags_at(flags: &RenderFlags, k: u32) -> RenderFlags {
    let n = flags.frames.unwrap_or(1);
    let t = along(k, n);
    let mut f = flags.clone();
    for s in &flags.sweeps {
        // Exact at both ends, whatever the rounding between.
        let v = if k + 1 == n && n > 1 {
            s.to
        } else {
            s.from + (s.to - s.from) * t
        };
        f.defines.push((s.name.clone(), v));
    }
    f
}

/// Frame `k`'s camera motion: degrees of orbit about the look-at point (a whole `--orbit`
/// over the `n` frames, the last one short of it, so that a turn of 360 loops), and how far
/// along the path to `--camera-to`.
pub(crate) fn camera_at(flags: &RenderFlags, k: u32) -> (f64, f64) {
    let n = flags.frames.unwrap_or(1);
    let yaw = flags.orbit.map_or(0.0, |deg| deg * k as f64 / n as f64);
    (yaw, along(k, n))
}

/// The file frame `k` is written to: `-o`'s `%d` (or `%0Nd`) replaced by `k`; a sequence
/// without a pattern in its name is an error (its frames would overwrite each other).
pub(crate) fn path_of(output: &Path, flags: &RenderFlags, k: u32) -> Result<PathBuf> {
    let Some(n) = flags.frames else {
        return Ok(output.to_path_buf());
    };
    let name = output.to_string_lossy();
    let Some(at) = name.find('%') else {
        if n == 1 {
            return Ok(output.to_path_buf());
        }
        return Err(Error::Usage(format!(
            "{n} frames would each be written to {}: name them with a frame number, e.g. -o \
             frame-%04d.png",
            output.display()
        )));
    };
    let rest = &name[at + 1..];
    let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
    if !rest[digits.len()..].starts_with('d') || name[at + 1..].contains('%') {
        return Err(Error::Usage(format!(
            "{name}: the frame number is written %d or %04d, once"
        )));
    }
    let width: usize = digits.parse().unwrap_or(0);
    if width > 12 {
        return Err(Error::Usage(format!("{name}: at most %012d")));
    }
    let number = format!("{k:0width$}");
    Ok(PathBuf::from(format!(
        "{}{number}{}",
        &name[..at],
        &rest[digits.len() + 1..]
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(n: u32) -> RenderFlags {
        RenderFlags {
            frames: Some(n),
            ..RenderFlags::default()
        }
    }

    #[test]
    fn tasks_share_the_frames_or_the_shards_of_each() {
        let task = |i, n| Some(Shard::new(i, n).unwrap());
        let frames_of = |f: &RenderFlags, t| -> Vec<u32> {
            jobs(f, t).unwrap().iter().map(|j| j.frame).collect()
        };
        assert_eq!(frames_of(&frames(5), None), [0, 1, 2, 3, 4]);
        assert_eq!(frames_of(&frames(10), task(1, 4)), [1, 5, 9]);
        // 8 tasks for 2 frames: each frame in 4 shards.
        let j = jobs(&frames(2), task(6, 8)).unwrap();
        assert_eq!(
            j,
            [Job {
                frame: 1,
                shard: Some(Shard { index: 2, count: 4 })
            }]
        );
        let e = jobs(&frames(3), task(0, 8)).unwrap_err().to_string();
        assert!(e.contains("multiple of the frames (6 or 9)"), "{e}");
        let one = RenderFlags {
            frame: Some(3),
            ..frames(10)
        };
        assert_eq!(frames_of(&one, None), [3]);
    }

    #[test]
    fn sweeps_run_from_the_first_frame_to_the_last_and_names_take_the_number() {
        let f = RenderFlags {
            sweeps: vec![parse_sweep("taper_all=0..0.5").unwrap()],
            orbit: Some(360.0),
            ..frames(3)
        };
        let at = |k| flags_at(&f, k).defines;
        assert_eq!(at(0), [("taper_all".to_string(), 0.0)]);
        assert_eq!(at(1), [("taper_all".to_string(), 0.25)]);
        assert_eq!(at(2), [("taper_all".to_string(), 0.5)]);
        assert_eq!(camera_at(&f, 2), (240.0, 1.0));
        let p = |o: &str, k| path_of(Path::new(o), &f, k).map(|p| p.display().to_string());
        assert_eq!(p("out/f-%04d.png", 7).unwrap(), "out/f-0007.png");
        assert_eq!(p("f%d.exr", 12).unwrap(), "f12.exr");
        for bad in ["f.png", "f-%x.png", "f-%d-%d.png"] {
            assert!(p(bad, 0).is_err(), "{bad}");
        }
        for bad in ["x", "=1..2", "a=1", "a=1..inf", "a=..2"] {
            assert!(parse_sweep(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_parameter_swept_twice_or_both_set_and_swept_is_refused() {
        let swept = |sweeps: &[&str], defines: &[(&str, f64)]| RenderFlags {
            sweeps: sweeps.iter().map(|s| parse_sweep(s).unwrap()).collect(),
            defines: defines.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
            ..frames(3)
        };
        assert!(check(&swept(&["depth=0..1", "taper=0..1"], &[])).is_ok());
        let twice = check(&swept(&["depth=0..1", "depth=0..2"], &[])).unwrap_err();
        assert!(twice.to_string().contains("swept twice"), "{twice}");
        let both = check(&swept(&["depth=0..1"], &[("depth", 2.0)])).unwrap_err();
        assert!(both.to_string().contains("both set"), "{both}");
    }
}
