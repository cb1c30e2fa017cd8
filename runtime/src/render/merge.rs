//! Merging shards into the picture: every shard of one render, each once, checked before a
//! pixel is written, then streamed 16 rows at a time into the same writer a render on one
//! machine uses, so the picture is byte for byte that render's. Memory holds 16 rows of the
//! picture and one block of 16 rows of a shard, whatever the picture's size.

pub use crate::error::{Difference, MergeError};
use crate::error::{Error, Result};
use crate::render::film::{self, PictureFormat};
use crate::render::picture_file::{self, PngTone, EXR_BLOCK_ROWS};
use crate::render::shard::Shard;
use crate::render::shard_file::{ShardHeader, ShardReader};
use crate::render::Aov;
use glam::Vec3;
use std::path::{Path, PathBuf};

/// What a merge put together.
#[derive(Clone, Debug, PartialEq)]
pub struct Merged {
    pub width: u32,
    pub height: u32,
    pub shards: u32,
}

/// The shard files `paths` name: a folder stands for the shard files in it (named
/// `*.shard-*-of-*.exr`, as `nlcsg render --shard` names them), in the order of their names.
pub fn shard_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for path in paths {
        if path.is_dir() {
            let io = |e: std::io::Error| Error::Io {
                path: path.display().to_string(),
                message: format!("cannot read the folder: {e}"),
            };
            let mut found: Vec<PathBuf> = std::fs::read_dir(path)
                .map_err(io)?
                .map(|e| e.map(|e| e.path()).map_err(io))
                .collect::<Result<Vec<_>>>()?
                .into_iter()
                .filter(|p| is_shard_name(p))
                .collect();
            if found.is_empty() {
                return Err(Error::Merge(MergeError::EmptyFolder {
                    folder: path.display().to_string(),
                }));
            }
            found.sort();
            files.extend(found);
        } else {
            files.push(path.clone());
        }
    }
    if files.is_empty() {
        return Err(Error::Merge(MergeError::NoShards));
    }
    Ok(files)
}

/// Whether `path` is named as `nlcsg render --shard` names a shard file.
fn is_shard_name(path: &Path) -> bool {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    name.ends_with(".exr") && name.contains(".shard-") && name.contains("-of-")
}

/// The name of shard `shard`'s file for a picture to be written at `picture`:
/// `palms.png` → `palms.shard-03-of-16.exr`, beside it.
pub fn shard_file_name(picture: &Path, shard: Shard) -> PathBuf {
    let stem = picture
        .file_stem()
        .map_or_else(|| "picture".into(), |s| s.to_string_lossy().into_owned());
    let digits = (shard.count - 1).max(1).to_string().len();
    picture.with_file_name(format!(
        "{stem}.shard-{:0digits$}-of-{}.exr",
        shard.index, shard.count
    ))
}

/// Merges the shard files `paths` into the picture at `output` (`.png` or `.exr`, by its
/// extension), written atomically: on any error nothing is written.
pub fn merge(paths: &[PathBuf], output: &Path) -> Result<Merged> {
    let format = film::picture_format(output)?;
    refuse_writing_over_a_shard(paths, output)?;
    let mut readers = open_all(paths)?;
    let first = readers[0].header.clone();
    let (w, h) = (first.width, first.height);
    let tone = PngTone {
        encoding: first.encoding,
        grey: readers.iter().all(|r| r.header.grey),
        depth: (first.aov == Aov::Depth).then(|| {
            readers.iter().fold((f32::INFINITY, 0.0f32), |(lo, hi), r| {
                (lo.min(r.header.depth.0), hi.max(r.header.depth.1))
            })
        }),
    };
    let layouts: Vec<_> = readers.iter().map(|r| r.header.layout()).collect();
    // A block of rows of the picture, filled from every shard's block of the same rows.
    let mut band = vec![Vec3::ZERO; w as usize * EXR_BLOCK_ROWS as usize];
    let mut block = Vec::new();
    // Rows of the band filled, and handed out; the band's first row.
    let (mut filled, mut used, mut y0) = (0, 0, 0);
    let mut next_row = |row: &mut [Vec3]| -> Result<()> {
        if used == filled {
            y0 += filled;
            for (reader, layout) in readers.iter_mut().zip(&layouts) {
                filled = reader.next_block(&mut block)?;
                let atlas_width = layout.atlas_width as usize;
                for dy in 0..filled {
                    let atlas_row = &block[dy as usize * atlas_width..][..atlas_width];
                    let picture_row = &mut band[dy as usize * w as usize..][..w as usize];
                    for (x, ax, pixels) in layout.runs(y0 + dy) {
                        let (x, ax, pixels) = (x as usize, ax as usize, pixels as usize);
                        picture_row[x..x + pixels].copy_from_slice(&atlas_row[ax..ax + pixels]);
                    }
                }
            }
            used = 0;
        }
        let from = used as usize * w as usize;
        row.copy_from_slice(&band[from..from + w as usize]);
        used += 1;
        Ok(())
    };
    film::write_atomically_with(output, |out| match format {
        PictureFormat::Png => picture_file::write_png(out, w, h, tone, &mut next_row),
        PictureFormat::Exr => picture_file::write_exr(out, w, h, None, &mut next_row),
    })?;
    Ok(Merged {
        width: w,
        height: h,
        shards: first.shard.count,
    })
}

/// The picture must not replace one of the shards it is made of (the rename at the end would
/// put the merged picture in that shard's place, and the shard would be gone). Paths are
/// compared as the file system resolves them, so `./a.exr` and a link to it are `a.exr`.
fn refuse_writing_over_a_shard(paths: &[PathBuf], output: &Path) -> Result<()> {
    let resolved = |p: &Path| -> Option<PathBuf> {
        let parent = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        match std::fs::canonicalize(p) {
            Ok(c) => Some(c),
            Err(_) => Some(std::fs::canonicalize(parent).ok()?.join(p.file_name()?)),
        }
    };
    let Some(out) = resolved(output) else {
        return Ok(());
    };
    match paths.iter().find(|p| resolved(p).as_ref() == Some(&out)) {
        Some(p) => Err(Error::Merge(MergeError::OverAShard {
            shard: p.display().to_string(),
        })),
        None => Ok(()),
    }
}

/// Opens every shard and checks that they are all of one render, each once, none missing;
/// in the order of their indices.
fn open_all(paths: &[PathBuf]) -> Result<Vec<ShardReader>> {
    let mut readers = paths
        .iter()
        .map(|p| ShardReader::open(p))
        .collect::<Result<Vec<_>>>()?;
    if readers.is_empty() {
        return Err(Error::Merge(MergeError::NoShards));
    }
    let first: ShardHeader = readers[0].header.clone();
    for r in &readers[1..] {
        let h = &r.header;
        let differs = if h.settings != first.settings {
            Some(Difference::Settings(first_difference(
                &first.settings,
                &h.settings,
            )))
        } else if (h.width, h.height) != (first.width, first.height) {
            Some(Difference::Size {
                this: (h.width, h.height),
                first: (first.width, first.height),
            })
        } else if h.shard.count != first.shard.count {
            Some(Difference::Count {
                this: h.shard.count,
                first: first.shard.count,
            })
        } else if (h.aov, h.encoding) != (first.aov, first.encoding) {
            Some(Difference::Channel)
        } else {
            None
        };
        if let Some(difference) = differs {
            return Err(Error::Merge(MergeError::DifferentRenders {
                first: readers[0].path.clone(),
                other: r.path.clone(),
                difference,
            }));
        }
    }
    readers.sort_by_key(|r| r.header.shard.index);
    for pair in readers.windows(2) {
        if pair[0].header.shard == pair[1].header.shard {
            return Err(Error::Merge(MergeError::Twice {
                shard: pair[0].header.shard.to_string(),
                first: pair[0].path.clone(),
                other: pair[1].path.clone(),
            }));
        }
    }
    let count = first.shard.count;
    if readers.len() != count as usize {
        let have: std::collections::HashSet<u32> =
            readers.iter().map(|r| r.header.shard.index).collect();
        let missing: Vec<u32> = (0..count).filter(|i| !have.contains(i)).collect();
        let commands = missing
            .iter()
            .take(MergeError::COMMANDS_SHOWN)
            .map(|&i| first.command_for(Shard { index: i, count }))
            .collect();
        return Err(Error::Merge(MergeError::Missing {
            count,
            missing,
            commands,
        }));
    }
    Ok(readers)
}

/// The first line where two settings texts differ, both ways.
fn first_difference(a: &str, b: &str) -> String {
    let (mut la, mut lb) = (a.lines(), b.lines());
    loop {
        match (la.next(), lb.next()) {
            (Some(x), Some(y)) if x == y => continue,
            (x, y) => {
                return format!(
                    "`{}` against `{}`",
                    x.unwrap_or("(nothing)"),
                    y.unwrap_or("(nothing)")
                )
            }
        }
    }
}
