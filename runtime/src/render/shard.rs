//! Shards: part `I` of `N` of a picture, for rendering one picture on many machines.
//!
//! Each row of the picture is cut into runs of [`RUN`] pixels, and run `(r, y)` belongs to
//! shard `(r + y · step) mod N`: in every row a shard has every `N`-th run, and each row is
//! shifted by a `step` coprime with `N` (near `N / φ²`), so a shard's runs are a lattice
//! spread evenly over the whole picture. Plants leave the top of a picture empty sky and pack
//! their cost into few places (a crown's leaflets under a bend): bands would give one shard
//! all the sky. Counted in instructions, 16 shards of the palms at 512 × 384 had their slowest
//! 1.062 × the mean with 16 × 16 tiles dealt the same way, 1.015 with runs. Single pixels
//! balance as well, but 16 shards of them took 1.29× one render's CPU (5 paired runs, 1.11 to
//! 1.63; 16 process starts are 1.08 of it) where runs took 1.09× (1.08 to 1.10): neighbouring
//! rays run through the same nodes, rays 16 pixels apart less so. A picture fewer runs across
//! than there are shards is dealt out row after row instead (`step` = its runs).
//!
//! A shard's pixels, row by row, are its *atlas*: row `y` of the atlas holds the shard's runs
//! of row `y` of the picture, left to right. The renderer renders the atlas in its usual
//! tiles, each pixel at its place in the picture. The whole picture (`N = 1`) is its own
//! atlas, so a whole picture and a shard are rendered and written by the same code; the
//! picture depends on (pixel, sample, seed) only, so the shards of a picture merge into
//! exactly the picture rendered on one machine.

use crate::error::{Error, Result};

/// The side of a tile of an atlas (a shard's, or the whole picture): the unit of work of a
/// render's threads.
pub const TILE: u32 = 16;

/// The pixels of a run: the unit a picture is dealt out to shards in.
pub const RUN: u32 = 16;

/// Part `index` of `count` (0-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

/// The most shards a picture may be cut into.
pub const MAX_SHARDS: u32 = 1 << 16;

impl Shard {
    /// The whole picture: part 0 of 1.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Part `index` of `count`, checked.
    pub fn new(index: u32, count: u32) -> Result<Shard> {
        if count == 0 || count > MAX_SHARDS {
            return Err(Error::setting(
                "shard",
                format!("a picture is cut into 1 to {MAX_SHARDS} shards, not {count}"),
            ));
        }
        if index >= count {
            return Err(Error::setting(
                "shard",
                format!(
                    "shard {index} of {count} does not exist: shards are numbered from 0 to {}",
                    count - 1
                ),
            ));
        }
        Ok(Shard { index, count })
    }

    /// Reads `I/N`, as `--shard` takes it.
    pub fn parse(s: &str) -> Result<Shard> {
        let bad = || {
            Error::setting(
                "shard",
                format!("`{s}` is not a shard: write I/N, part I (from 0) of N, e.g. 3/16"),
            )
        };
        let (i, n) = s.trim().split_once('/').ok_or_else(bad)?;
        let i = i.trim().parse().map_err(|_| bad())?;
        let n = n.trim().parse().map_err(|_| bad())?;
        Shard::new(i, n)
    }

    /// The shift from one row of `runs` runs to the next: the whole number nearest `N / φ²`
    /// that is coprime with `N`, so that a column's runs go to every shard in turn; for a row
    /// of fewer than `N` runs, `runs` (the runs dealt out in turn).
    pub fn step(self, runs: u32) -> u32 {
        let n = self.count;
        if runs < n {
            return runs;
        }
        if n <= 2 {
            return 1;
        }
        let ideal = (n as f64 * 0.381_966_011_250_105).round() as i64;
        (0..n as i64)
            .flat_map(|d| [ideal - d, ideal + d])
            .find(|&s| s >= 1 && s < n as i64 && gcd(s as u32, n) == 1)
            .map_or(1, |s| s as u32)
    }

    /// The shard that renders pixel `(x, y)` of a picture `width` pixels wide, cut into
    /// `self.count` parts.
    pub fn owner(self, x: u32, y: u32, width: u32) -> u32 {
        let n = self.count as u64;
        let step = self.step(width.div_ceil(RUN)) as u64;
        (((x / RUN) as u64 + y as u64 * step) % n) as u32
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// A tile of a shard's atlas, the unit of work of a render's threads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    /// The top-left pixel in the atlas.
    pub x: u32,
    pub y: u32,
    /// Its size (16 × 16 but at the right and bottom edges).
    pub width: u32,
    pub height: u32,
}

/// Which pixels of a `width × height` picture one shard renders, and its atlas.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    pub width: u32,
    pub height: u32,
    pub shard: Shard,
    /// The atlas' width: the most pixels the shard has in a row of the picture.
    pub atlas_width: u32,
    step: u32,
    runs: u32,
}

/// One row of a shard's atlas ([`Layout::row`]).
#[derive(Clone, Copy, Debug)]
pub struct AtlasRow {
    first_run: u64,
    count: u64,
    width: u64,
}

impl AtlasRow {
    /// The picture's column of the row's atlas pixel `ax`, if it has one (a row with fewer
    /// pixels than the atlas is wide leaves the rest empty).
    #[inline]
    pub fn picture_x(&self, ax: u32) -> Option<u32> {
        let run = self.first_run + (ax / RUN) as u64 * self.count;
        let x = run * RUN as u64 + (ax % RUN) as u64;
        (x < self.width).then_some(x as u32)
    }
}

impl Layout {
    pub fn new(width: u32, height: u32, shard: Shard) -> Layout {
        let mut layout = Layout {
            width,
            height,
            shard,
            atlas_width: 0,
            step: shard.step(width.div_ceil(RUN)),
            runs: width.div_ceil(RUN),
        };
        // Rows repeat their first pixel's column every N rows at most.
        layout.atlas_width = (0..height.min(shard.count))
            .map(|y| layout.row_pixels(y))
            .max()
            .unwrap_or(0);
        layout
    }

    /// Row `y`'s first run of the shard (maybe past the row's end: a row of fewer runs than
    /// `N` may have none); its others are every `N`-th after it.
    pub fn first_run(&self, y: u32) -> u32 {
        let n = self.shard.count as u64;
        let shift = (y as u64 * self.step as u64) % n;
        ((self.shard.index as u64 + n - shift) % n) as u32
    }

    /// The shard's runs in row `y`, as (the picture's column, the atlas' column, pixels).
    pub fn runs(&self, y: u32) -> impl Iterator<Item = (u32, u32, u32)> + '_ {
        let width = self.width;
        (self.first_run(y)..self.runs)
            .step_by(self.shard.count as usize)
            .enumerate()
            .map(move |(k, r)| (r * RUN, k as u32 * RUN, RUN.min(width - r * RUN)))
    }

    /// The shard's pixels in row `y`.
    pub fn row_pixels(&self, y: u32) -> u32 {
        let first = self.first_run(y);
        if first >= self.runs {
            return 0;
        }
        let count = (self.runs - first).div_ceil(self.shard.count);
        let last = first + (count - 1) * self.shard.count;
        (count - 1) * RUN + RUN.min(self.width - last * RUN)
    }

    /// The picture's column of the atlas' pixel `(ax, y)`, if it has one (a row with fewer
    /// pixels than the atlas is wide leaves the rest empty).
    pub fn picture_x(&self, ax: u32, y: u32) -> Option<u32> {
        self.row(y).picture_x(ax)
    }

    /// Row `y` of the atlas, its first run found once for all its pixels (two divisions,
    /// which a pixel would otherwise pay for).
    #[inline]
    pub fn row(&self, y: u32) -> AtlasRow {
        AtlasRow {
            first_run: self.first_run(y) as u64,
            count: self.shard.count as u64,
            width: self.width as u64,
        }
    }

    /// The atlas' tiles, row after row.
    pub fn tiles(&self) -> impl Iterator<Item = Tile> + '_ {
        (0..self.height.div_ceil(TILE)).flat_map(move |ty| {
            (0..self.atlas_width.div_ceil(TILE)).map(move |tx| {
                let (x, y) = (tx * TILE, ty * TILE);
                Tile {
                    x,
                    y,
                    width: TILE.min(self.atlas_width - x),
                    height: TILE.min(self.height - y),
                }
            })
        })
    }

    /// Pixels in the atlas.
    pub fn atlas_pixels(&self) -> u64 {
        self.atlas_width as u64 * self.height as u64
    }
}

/// Refuses a cut of a `width × height` picture into `count` shards that leaves a shard
/// without a pixel: its file would be empty, and a render on a node for nothing.
pub fn check_none_empty(width: u32, height: u32, count: u32) -> Result<()> {
    let runs = width.div_ceil(RUN) as u64 * height as u64;
    if runs >= count as u64 {
        return Ok(());
    }
    Err(Error::setting(
        "shard",
        format!(
            "a {width}×{height} picture has {runs} runs of up to {RUN} pixels, the least a shard \
         has: cut into {count} shards, {} of them would have none. Use at most {runs} shards",
            count as u64 - runs
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_pixel_is_in_exactly_one_shard_and_the_whole_picture_is_its_own_atlas() {
        for (w, h) in [(1, 1), (37, 21), (64, 48), (100, 17), (3, 160), (200, 3)] {
            let whole = Layout::new(w, h, Shard::WHOLE);
            assert_eq!(whole.atlas_width, w);
            for y in 0..h {
                assert!((0..w).all(|x| whole.picture_x(x, y) == Some(x)));
            }
            for n in [1, 2, 3, 4, 7, 16, 64, 1000] {
                if check_none_empty(w, h, n).is_err() {
                    continue;
                }
                let mut seen = vec![0u32; (w * h) as usize];
                for i in 0..n {
                    let layout = Layout::new(w, h, Shard::new(i, n).unwrap());
                    assert!(layout.atlas_width > 0, "{w}×{h}: {i}/{n} is empty");
                    let in_tiles: u64 = layout
                        .tiles()
                        .map(|t| t.width as u64 * t.height as u64)
                        .sum();
                    assert_eq!(in_tiles, layout.atlas_pixels());
                    for y in 0..h {
                        for ax in 0..layout.atlas_width {
                            if let Some(x) = layout.picture_x(ax, y) {
                                assert_eq!(layout.shard.owner(x, y, w), i);
                                seen[(y * w + x) as usize] += 1;
                            }
                        }
                    }
                }
                assert!(seen.iter().all(|&c| c == 1), "{w}×{h} in {n}");
            }
        }
    }

    #[test]
    fn shards_share_the_pixels_evenly_and_each_column_goes_round_them_all() {
        for n in [3, 4, 8, 16, 17, 64] {
            let step = Shard { index: 0, count: n }.step(1024);
            assert_eq!(gcd(step, n), 1, "{n}: {step}");
            // Every shard's atlas holds an even share, to a run a row.
            for i in 0..n {
                let layout = Layout::new(1024, 768, Shard::new(i, n).unwrap());
                assert_eq!(layout.atlas_width, 64u32.div_ceil(n) * RUN, "{i}/{n}");
                for y in [0, 1, 767] {
                    let runs: Vec<_> = layout.runs(y).collect();
                    let pixels: u32 = runs.iter().map(|r| r.2).sum();
                    assert_eq!(pixels, layout.row_pixels(y));
                }
            }
            // Down one column the owners run through every shard.
            let owners: std::collections::HashSet<u32> = (0..n)
                .map(|y| Shard { index: 0, count: n }.owner(5, y, 1024))
                .collect();
            assert_eq!(owners.len(), n as usize);
        }
    }

    #[test]
    fn a_cut_that_leaves_a_shard_empty_is_refused() {
        // 2 runs a row, the second of 4 pixels.
        assert!(check_none_empty(20, 3, 6).is_ok());
        let e = check_none_empty(20, 3, 7).unwrap_err().to_string();
        assert!(e.contains("6 runs") && e.contains("at most 6"), "{e}");
    }

    #[test]
    fn a_shard_is_read_as_i_of_n_and_impossible_ones_are_refused() {
        assert_eq!(
            Shard::parse("3/16").unwrap(),
            Shard {
                index: 3,
                count: 16
            }
        );
        assert_eq!(Shard::parse(" 0 / 1 ").unwrap(), Shard::WHOLE);
        for bad in [
            "16/16",
            "1/0",
            "3",
            "a/b",
            "-1/4",
            "0/99999999999",
            "1/65537",
        ] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(
                matches!(
                    e,
                    Error::Setting {
                        setting: "shard",
                        ..
                    }
                ),
                "{bad}: {e}"
            );
        }
    }
}
