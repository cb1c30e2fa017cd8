//! Shards: part `I` of `N` of a picture, for rendering one picture on many machines.
//!
//! The picture is cut into the renderer's 16 × 16 tiles, and tile `(tx, ty)` belongs to shard
//! `(tx + ty · step) mod N`: in every row of tiles each shard has every `N`-th tile, and the
//! rows are shifted by a `step` coprime with `N` (near `N / φ²`), so a shard's tiles lie on a
//! lattice spread over the whole picture. Plants leave the top of a picture empty sky: bands
//! would give one shard all of it, the lattice gives each shard its share of sky and of plant.
//! A picture fewer tiles across than there are shards is dealt out row after row instead
//! (`step` = its width in tiles), so that no shard is left without a tile.
//!
//! A shard's pixels are its tiles packed into an *atlas*: each row of tiles keeps its place
//! in y, and the shard's tiles in that row sit side by side from the left. A picture of one
//! shard (`N = 1`) is its own atlas, so the whole picture and a shard are rendered and written
//! by the same code; the picture depends on (pixel, sample, seed) only, so the shards of a
//! picture merge into exactly the picture rendered on one machine.

use crate::error::{Error, Result};
use crate::render::TILE;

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
            return Err(Error::Usage(format!(
                "a picture is cut into 1 to {MAX_SHARDS} shards, not {count}"
            )));
        }
        if index >= count {
            return Err(Error::Usage(format!(
                "shard {index} of {count} does not exist: shards are numbered from 0 to {}",
                count - 1
            )));
        }
        Ok(Shard { index, count })
    }

    /// Reads `I/N`, as `--shard` takes it.
    pub fn parse(s: &str) -> Result<Shard> {
        let bad = || {
            Error::Usage(format!(
                "`{s}` is not a shard: write I/N, part I (from 0) of N, e.g. 3/16"
            ))
        };
        let (i, n) = s.trim().split_once('/').ok_or_else(bad)?;
        let i = i.trim().parse().map_err(|_| bad())?;
        let n = n.trim().parse().map_err(|_| bad())?;
        Shard::new(i, n)
    }

    /// The shift from one row of `columns` tiles to the next: the whole number nearest
    /// `N / φ²` that is coprime with `N`, so that the tiles of a column go to every shard in
    /// turn; for a row of fewer than `N` tiles, `columns` (the tiles dealt out in turn).
    pub fn step(self, columns: u32) -> u32 {
        let n = self.count;
        if columns < n {
            return columns;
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

    /// The shard that renders tile `(tx, ty)` of a picture `columns` tiles across, cut into
    /// `self.count` parts.
    pub fn owner(self, tx: u32, ty: u32, columns: u32) -> u32 {
        let n = self.count as u64;
        ((tx as u64 + ty as u64 * self.step(columns) as u64) % n) as u32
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

/// One tile of a shard: where it is in the picture and where in the shard's atlas.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    /// The top-left pixel in the picture.
    pub x: u32,
    pub y: u32,
    /// Its size (16 × 16 but at the right and bottom edges).
    pub width: u32,
    pub height: u32,
    /// The left column in the atlas (its top row there is `y`).
    pub atlas_x: u32,
}

/// Which tiles of a `width × height` picture one shard renders, and its atlas.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    pub width: u32,
    pub height: u32,
    pub shard: Shard,
    /// The atlas' width: the widest row of the shard's tiles (0 when the shard has none).
    pub atlas_width: u32,
}

impl Layout {
    pub fn new(width: u32, height: u32, shard: Shard) -> Layout {
        let mut layout = Layout {
            width,
            height,
            shard,
            atlas_width: 0,
        };
        layout.atlas_width = (0..layout.tile_rows())
            .map(|ty| layout.row(ty).map(|t| t.width).sum::<u32>())
            .max()
            .unwrap_or(0);
        layout
    }

    /// Tiles across the picture.
    pub fn tile_columns(&self) -> u32 {
        self.width.div_ceil(TILE)
    }

    /// Rows of tiles.
    pub fn tile_rows(&self) -> u32 {
        self.height.div_ceil(TILE)
    }

    /// The shard's tiles in row `ty`, left to right.
    pub fn row(&self, ty: u32) -> impl Iterator<Item = Tile> + '_ {
        let shard = self.shard;
        let n = shard.count as u64;
        // The first column of the row that is the shard's; then every n-th.
        let columns = self.tile_columns();
        let shift = (ty as u64 * shard.step(columns) as u64) % n;
        let first = (shard.index as u64 + n - shift) % n;
        let columns = columns as u64;
        (first..columns)
            .step_by(n as usize)
            .enumerate()
            .map(move |(k, tx)| {
                let (x, y) = (tx as u32 * TILE, ty * TILE);
                Tile {
                    x,
                    y,
                    width: TILE.min(self.width - x),
                    height: TILE.min(self.height - y),
                    atlas_x: k as u32 * TILE,
                }
            })
    }

    /// Every tile of the shard, row after row.
    pub fn tiles(&self) -> impl Iterator<Item = Tile> + '_ {
        (0..self.tile_rows()).flat_map(move |ty| self.row(ty))
    }

    /// Pixels in the atlas.
    pub fn atlas_pixels(&self) -> u64 {
        self.atlas_width as u64 * self.height as u64
    }
}

/// Refuses a cut of a `width × height` picture into `count` shards that leaves a shard
/// without a tile: its file would be empty, and a render on a node for nothing.
pub fn check_none_empty(width: u32, height: u32, count: u32) -> Result<()> {
    if count == 1 {
        return Ok(());
    }
    let cut = Shard { index: 0, count };
    let (columns, rows) = (width.div_ceil(TILE), height.div_ceil(TILE));
    let tiles = columns as u64 * rows as u64;
    let mut has = vec![false; count as usize];
    let mut left = count;
    'rows: for ty in 0..rows {
        for tx in 0..columns.min(count) {
            let owner = &mut has[cut.owner(tx, ty, columns) as usize];
            if !*owner {
                *owner = true;
                left -= 1;
                if left == 0 {
                    break 'rows;
                }
            }
        }
    }
    if left == 0 {
        return Ok(());
    }
    Err(Error::Usage(format!(
        "a {width}×{height} picture has {tiles} tiles of {TILE} × {TILE} pixels: cut into \
         {count} shards, {left} of them would have none. Use fewer shards{}",
        if tiles < count as u64 {
            format!(" (at most {tiles})")
        } else {
            String::new()
        }
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_pixel_is_in_exactly_one_shard_and_the_whole_picture_is_its_own_atlas() {
        for (w, h) in [(1, 1), (37, 21), (64, 48), (100, 17), (16, 160)] {
            let whole = Layout::new(w, h, Shard::WHOLE);
            assert_eq!(whole.atlas_width, w);
            assert!(whole.tiles().all(|t| t.atlas_x == t.x));
            for n in [1, 2, 3, 4, 7, 16, 64, 1000] {
                let mut seen = vec![0u32; (w * h) as usize];
                for i in 0..n {
                    let layout = Layout::new(w, h, Shard::new(i, n).unwrap());
                    for t in layout.tiles() {
                        let columns = layout.tile_columns();
                        assert_eq!(layout.shard.owner(t.x / TILE, t.y / TILE, columns), i);
                        assert!(t.atlas_x + t.width <= layout.atlas_width);
                        for y in t.y..t.y + t.height {
                            for x in t.x..t.x + t.width {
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
    fn shards_share_the_tiles_evenly_and_each_column_goes_round_them_all() {
        for n in [3, 4, 8, 16, 17] {
            let step = Shard { index: 0, count: n }.step(64);
            assert_eq!(gcd(step, n), 1, "{n}: {step}");
            // 64 × 48 tiles: every shard within one tile of an even share.
            let counts: Vec<usize> = (0..n)
                .map(|i| {
                    Layout::new(1024, 768, Shard::new(i, n).unwrap())
                        .tiles()
                        .count()
                })
                .collect();
            let (lo, hi) = (counts.iter().min().unwrap(), counts.iter().max().unwrap());
            assert!(hi - lo <= 1 + 48 / n as usize, "{n}: {counts:?}");
            // Down one column the owners run through every shard.
            let owners: std::collections::HashSet<u32> = (0..n)
                .map(|ty| Shard { index: 0, count: n }.owner(5, ty, 64))
                .collect();
            assert_eq!(owners.len(), n as usize);
        }
    }

    #[test]
    fn a_cut_that_leaves_a_shard_empty_is_refused() {
        // 4 × 3 tiles.
        assert!(check_none_empty(64, 48, 12).is_ok());
        assert!(check_none_empty(16, 16 * 40, 40).is_ok());
        let e = check_none_empty(64, 48, 13).unwrap_err().to_string();
        assert!(e.contains("12 tiles") && e.contains("at most 12"), "{e}");
        for n in 1..=12 {
            for i in 0..n {
                let layout = Layout::new(64, 48, Shard::new(i, n).unwrap());
                assert!(layout.tiles().count() > 0, "{i}/{n}");
            }
        }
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
            assert!(matches!(e, Error::Usage(_)), "{bad}: {e}");
        }
    }
}
