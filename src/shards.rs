//! A render cut into shards on the command line: which shard `--shard auto` is (from a Slurm
//! array task or a Kubernetes Indexed Job), the settings text a merge compares, and the shard
//! file written beside the picture's name.

use crate::flags::{RenderFlags, ShardArg};
use crate::target::{Rendered, Target};
use crate::usage::{CliError as Error, CliResult as Result};
use nlcsg_runtime::render::merge::shard_file_name;
use nlcsg_runtime::render::shard::Shard;
use nlcsg_runtime::render::shard_file::{self, ShardHeader};
use std::path::Path;

/// The shard `flags` ask for (`None`: the whole picture), `auto` read from the scheduler's
/// variables through `var`.
pub(crate) fn resolve(
    flags: &RenderFlags,
    var: &dyn Fn(&str) -> Option<String>,
) -> Result<Option<Shard>> {
    match flags.shard {
        None if flags.shards.is_some() => Err(Error::Usage(
            "--shards N says how many shards a `--shard auto` render is one of: give --shard \
             auto with it"
                .into(),
        )),
        None => Ok(None),
        Some(ShardArg::Part(s)) => match flags.shards {
            Some(n) if n != s.count => Err(Error::Usage(format!(
                "--shard {s} is one of {} shards, --shards says {n}",
                s.count
            ))),
            _ => Ok(Some(s)),
        },
        Some(ShardArg::Auto) => from_scheduler(flags.shards, var).map(Some),
    }
}

/// The shard a scheduler's task is: a Slurm array task's index from the array's first one,
/// of the array's task count (or, with `shards`, its task id of `shards`); or a Kubernetes
/// Indexed Job's completion index of `shards`.
fn from_scheduler(shards: Option<u32>, var: &dyn Fn(&str) -> Option<String>) -> Result<Shard> {
    let number = |name: &str| -> Result<Option<u64>> {
        match var(name) {
            None => Ok(None),
            Some(v) => v.trim().parse().map(Some).map_err(|_| {
                Error::Usage(format!(
                    "--shard auto: {name}={v:?} is not a whole number of a task"
                ))
            }),
        }
    };
    let shard = |index: u64, count: u64, from: &str| -> Result<Shard> {
        let fits = |n: u64| u32::try_from(n).ok();
        match (fits(index), fits(count)) {
            (Some(i), Some(n)) => Ok(Shard::new(i, n)?),
            _ => Err(Error::Usage(format!(
                "--shard auto: task {index} of {count} ({from}) is past the {} shards a \
                 picture may have",
                nlcsg_runtime::render::shard::MAX_SHARDS
            ))),
        }
        .map_err(|e| Error::Usage(format!("--shard auto ({from}): {e}")))
    };
    if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
        let count = number("SLURM_ARRAY_TASK_COUNT")?.ok_or_else(|| {
            Error::Usage(
                "--shard auto: SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not (a \
                 Slurm older than 18.08?)"
                    .into(),
            )
        })?;
        let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        if let Some(max) = number("SLURM_ARRAY_TASK_MAX")? {
            if max < min || max - min + 1 != count {
                return Err(Error::Usage(format!(
                    "--shard auto: the Slurm array runs tasks {min} to {max} but has {count} of \
                     them: its indices must run without gaps (--array={min}-{}, no step)",
                    min + count - 1
                )));
            }
        }
        if id < min {
            return Err(Error::Usage(format!(
                "--shard auto: SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}"
            )));
        }
        // With the count given, the task ids are the shard indices: one task of an array can
        // be submitted again alone (`sbatch --array=2 …`) and still be shard 2 of N.
        if let Some(n) = shards {
            return shard(id, n as u64, "Slurm array task, with --shards");
        }
        return shard(id - min, count, "Slurm array task");
    }
    if let Some(index) = number("JOB_COMPLETION_INDEX")? {
        let Some(n) = shards else {
            return Err(Error::Usage(
                "--shard auto in a Kubernetes Indexed Job needs --shards N, the job's \
                 completions (JOB_COMPLETION_INDEX says only which one this is)"
                    .into(),
            ));
        };
        return shard(index, n as u64, "Kubernetes JOB_COMPLETION_INDEX");
    }
    Err(Error::Usage(
        "--shard auto reads the shard from the scheduler, and none is here: neither \
         SLURM_ARRAY_TASK_ID (a Slurm array job) nor JOB_COMPLETION_INDEX (a Kubernetes \
         Indexed Job) is set. Give --shard I/N"
            .into(),
    ))
}

/// Every setting that changes a pixel of `rendered`, one per line, from the values it was
/// rendered with (not the flags as typed, so `--spp 4` and the default 4 agree): shards merge
/// only where these are equal.
pub(crate) fn settings_text(target: &Target, flags: &RenderFlags, rendered: &Rendered) -> String {
    let s = flags.settings(&target.block);
    let model = match &target.file {
        None => format!("built-in {}", target.name),
        // Its content with the files it uses, wherever they are.
        Some(f) => format!("file fnv1a64 {:016x}", fnv1a(f.sources.text.as_bytes())),
    };
    let values = target
        .graph
        .values_with(&flags.defines)
        .map(|v| format!("{v:?}"))
        .unwrap_or_default();
    let options = flags.options();
    format!(
        "nlcsg {}\nmodel {model}\nrenderer {}\nsize {}x{}\nspp {}\nseed {}\nchannel {}\n\
         bounces {}\nlod {:?}\nparameters {values}\noptions {options:?}\nscene {:?}\n",
        env!("CARGO_PKG_VERSION"),
        if rendered.interpreted {
            "interpreted"
        } else {
            "compiled"
        },
        s.width,
        s.height,
        s.spp,
        s.seed,
        s.aov.name(),
        s.max_bounces,
        s.lod,
        rendered.scene,
    )
}

/// FNV-1a, 64 bits: the content hash of a model file in a shard's settings.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The command line that renders another shard of this render: `command` with its shard
/// (`--shard I/N` or `--shard auto`, and `--shards N`) as `--shard {shard}`, and of a
/// sequence its frame as `--frame K`, quoted for a POSIX shell.
pub(crate) fn command_template(command: &[String], frame: Option<u32>) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut args = command.iter();
    let replaced = ["--shard", "--shards", "--frame"];
    while let Some(a) = args.next() {
        if replaced.contains(&a.as_str()) {
            args.next();
        } else if !replaced.iter().any(|r| a.starts_with(&format!("{r}="))) {
            out.push(quoted(a));
        }
    }
    if let Some(k) = frame {
        out.push(format!("--frame {k}"));
    }
    out.push("--shard {shard}".into());
    out.join(" ")
}

fn quoted(a: &str) -> String {
    let plain = !a.is_empty()
        && a.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=,:+@%".contains(c));
    if plain {
        a.to_string()
    } else {
        format!("'{}'", a.replace('\'', r"'\''"))
    }
}

/// Writes `rendered`'s shard beside the picture's name `picture`; returns its path.
pub(crate) fn write(
    picture: &Path,
    shard: Shard,
    target: &Target,
    flags: &RenderFlags,
    rendered: &Rendered,
    command: &[String],
) -> Result<std::path::PathBuf> {
    let path = shard_file_name(picture, shard);
    let s = flags.settings(&target.block);
    let header = ShardHeader {
        shard,
        width: s.width,
        height: s.height,
        aov: s.aov,
        encoding: rendered.out.film.encoding,
        grey: false,
        depth: (f32::INFINITY, 0.0),
        command: command_template(command, flags.frame),
        settings: settings_text(target, flags, rendered),
    };
    shard_file::write(&path, &header, &rendered.out.film)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn auto(vars: &[(&str, &str)], shards: Option<u32>) -> Result<Option<Shard>> {
        let flags = RenderFlags {
            shard: Some(ShardArg::Auto),
            shards,
            ..RenderFlags::default()
        };
        let vars: Vec<(String, String)> = vars
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        resolve(&flags, &|name| {
            vars.iter().find(|(k, _)| k == name).map(|(_, v)| v.clone())
        })
    }

    #[test]
    fn auto_reads_slurm_and_kubernetes_and_refuses_what_does_not_fit() {
        let slurm = [
            ("SLURM_ARRAY_TASK_ID", "7"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "5"),
            ("SLURM_ARRAY_TASK_MAX", "8"),
        ];
        assert_eq!(
            auto(&slurm, None).unwrap(),
            Some(Shard { index: 2, count: 4 })
        );
        // With --shards the id is the index: a task submitted again alone is still itself.
        assert_eq!(
            auto(&slurm, Some(9)).unwrap(),
            Some(Shard { index: 7, count: 9 })
        );
        let again = [
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "1"),
            ("SLURM_ARRAY_TASK_MIN", "2"),
            ("SLURM_ARRAY_TASK_MAX", "2"),
        ];
        assert_eq!(
            auto(&again, Some(4)).unwrap(),
            Some(Shard { index: 2, count: 4 })
        );
        let k8s = [("JOB_COMPLETION_INDEX", "3")];
        assert_eq!(
            auto(&k8s, Some(16)).unwrap(),
            Some(Shard {
                index: 3,
                count: 16
            })
        );
        type Vars<'a> = &'a [(&'a str, &'a str)];
        let refused: [(Vars, Option<u32>, &str); 8] = [
            (&[], None, "none is here"),
            (&k8s, None, "needs --shards"),
            (
                &[("JOB_COMPLETION_INDEX", "16")],
                Some(16),
                "does not exist",
            ),
            (
                &[("SLURM_ARRAY_TASK_ID", "1")],
                None,
                "SLURM_ARRAY_TASK_COUNT is not",
            ),
            (&slurm, Some(7), "does not exist"),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "x"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                ],
                None,
                "not a whole",
            ),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "2"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                    ("SLURM_ARRAY_TASK_MIN", "0"),
                    ("SLURM_ARRAY_TASK_MAX", "6"),
                ],
                None,
                "without gaps",
            ),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "99999999999"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                ],
                None,
                "past the",
            ),
        ];
        for (vars, shards, says) in refused {
            let e = auto(vars, shards).unwrap_err().to_string();
            assert!(e.contains(says), "{vars:?}: {e}");
        }
    }

    #[test]
    fn the_command_of_another_shard_is_the_same_command_with_its_shard() {
        let cmd: Vec<String> = [
            "nlcsg", "render", "palms", "--shard", "auto", "--shards", "4",
        ]
        .iter()
        .chain(&["-o", "out dir/p.png", "--shard=1/4", "-D", "count=3"])
        .map(|s| s.to_string())
        .collect();
        assert_eq!(
            command_template(&cmd, None),
            "nlcsg render palms -o 'out dir/p.png' -D count=3 --shard {shard}"
        );
        let frames: Vec<String> = ["nlcsg", "render", "twig", "--frames=9", "--frame", "2"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(
            command_template(&frames, Some(4)),
            "nlcsg render twig --frames=9 --frame 4 --shard {shard}"
        );
    }
}
