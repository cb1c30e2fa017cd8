//! The shard file: one shard's pixels (its atlas, see [`crate::render::shard`]) as an
//! OpenEXR file, linear 32-bit float R, G, B, with everything a merge must check in one text
//! attribute of its header (`nlcsg`): which shard of how many, the picture's size, and the
//! render's settings as the command line wrote them. OpenEXR tools read it as it is (the
//! atlas shows the shard's tiles side by side); `nlcsg merge` puts the tiles back.
//!
//! The header also says what the 8-bit picture needs to know of all its pixels before it can
//! write the first row (whether every pixel is grey, the nearest and farthest depth), so a
//! merge reads each shard once.

use crate::error::{Error, Result};
use crate::render::film::{Encoding, Film};
use crate::render::picture_file::{self, ATTRIBUTE, EXR_BLOCK_ROWS};
use crate::render::shard::{Layout, Shard};
use crate::render::Aov;
use exr::block::reader::{AllChunksReader, ChunksReader};
use exr::meta::attribute::AttributeValue;
use glam::Vec3;
use std::io::BufReader;
use std::path::Path;

/// The longest side of a picture (as [`crate::render::render`] allows).
const MAX_SIDE: u32 = 1 << 15;

/// The first line of a shard's text: the format, and its version.
const MAGIC: &str = "nlcsg shard 1";

/// What a shard's header says.
#[derive(Clone, Debug, PartialEq)]
pub struct ShardHeader {
    pub shard: Shard,
    /// The whole picture's size.
    pub width: u32,
    pub height: u32,
    pub aov: Aov,
    pub encoding: Encoding,
    /// Every pixel grey in 8 bits.
    pub grey: bool,
    /// The nearest and farthest hit of a depth channel (infinity and 0 if none).
    pub depth: (f32, f32),
    /// The command that renders a shard, `{shard}` standing for its `I/N`.
    pub command: String,
    /// Every setting that changes a pixel, one per line: shards merge only if these agree.
    pub settings: String,
}

impl ShardHeader {
    /// The shard's atlas.
    pub fn layout(&self) -> Layout {
        Layout::new(self.width, self.height, self.shard)
    }

    /// The command that renders shard `shard` of this render.
    pub fn command_for(&self, shard: Shard) -> String {
        self.command.replace("{shard}", &shard.to_string())
    }

    fn to_text(&self) -> String {
        format!(
            "{MAGIC}\nshard {}\npicture {}x{}\nchannel {}\nencoding {}\ngrey {}\ndepth {:08x} \
             {:08x}\ncommand {}\nsettings\n{}",
            self.shard,
            self.width,
            self.height,
            self.aov.name(),
            match self.encoding {
                Encoding::Srgb => "srgb",
                Encoding::Linear => "linear",
            },
            if self.grey { "yes" } else { "no" },
            self.depth.0.to_bits(),
            self.depth.1.to_bits(),
            latin1(&self.command),
            latin1(&self.settings),
        )
    }

    fn from_text(text: &str) -> std::result::Result<ShardHeader, String> {
        let (head, settings) = text
            .split_once("\nsettings\n")
            .ok_or("its header has no settings")?;
        let mut lines = head.lines();
        if lines.next() != Some(MAGIC) {
            return Err(format!(
                "its header is not `{MAGIC}` (a shard of another version of nlcsg?)"
            ));
        }
        let mut field = |name: &str| -> std::result::Result<String, String> {
            let line = lines.next().unwrap_or_default();
            line.strip_prefix(name)
                .and_then(|v| v.strip_prefix(' '))
                .map(str::to_string)
                .ok_or_else(|| format!("its header has no `{name}` where it should"))
        };
        let shard = Shard::parse(&field("shard")?).map_err(|e| e.to_string())?;
        let picture = field("picture")?;
        let (width, height) = picture
            .split_once('x')
            .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
            .filter(|&(w, h): &(u32, u32)| (1..=MAX_SIDE).contains(&w) && (1..=MAX_SIDE).contains(&h))
            .ok_or_else(|| {
                format!("`{picture}` is not the size of a picture nlcsg renders (at most {MAX_SIDE} a side)")
            })?;
        let aov = Aov::parse(&field("channel")?).map_err(|e| e.to_string())?;
        let encoding = match field("encoding")?.as_str() {
            "srgb" => Encoding::Srgb,
            "linear" => Encoding::Linear,
            e => return Err(format!("`{e}` is not an encoding")),
        };
        let grey = field("grey")? == "yes";
        let depth = field("depth")?;
        let bits = |s: Option<&str>| {
            s.and_then(|s| u32::from_str_radix(s, 16).ok())
                .map(f32::from_bits)
                .ok_or_else(|| format!("`{depth}` is not a depth range"))
        };
        let mut d = depth.split(' ');
        let depth = (bits(d.next())?, bits(d.next())?);
        let command = field("command")?;
        Ok(ShardHeader {
            shard,
            width,
            height,
            aov,
            encoding,
            grey,
            depth,
            command,
            settings: settings.to_string(),
        })
    }
}

/// `s` with every character past Latin-1 written as `\u{…}`: an EXR text is Latin-1.
fn latin1(s: &str) -> String {
    s.chars()
        .map(|c| {
            if (c as u32) < 0x100 {
                c.to_string()
            } else {
                c.escape_unicode().to_string()
            }
        })
        .collect()
}

/// Writes shard `header.shard`'s `atlas` (what [`crate::render::render`] gives for it) at
/// `path`, atomically. `grey` and `depth` of the header are computed here.
pub fn write(path: &Path, header: &ShardHeader, atlas: &Film) -> Result<()> {
    let layout = header.layout();
    if (atlas.width, atlas.height) != (layout.atlas_width, layout.height) {
        return Err(Error::Internal(format!(
            "a film of {}×{} is not shard {}'s atlas of {}×{}",
            atlas.width, atlas.height, header.shard, layout.atlas_width, layout.height
        )));
    }
    let header = ShardHeader {
        encoding: atlas.encoding,
        grey: atlas.is_grey(),
        depth: picture_file::depth_range(atlas.pixels.iter().map(|p| p.x)),
        ..header.clone()
    };
    let text = header.to_text();
    crate::render::film::write_atomically_with(path, |out| atlas.write_exr_with(out, Some(&text)))
}

/// An open shard file: its header, and its atlas read a block of rows at a time.
pub struct ShardReader {
    pub path: String,
    pub header: ShardHeader,
    chunks: AllChunksReader<BufReader<std::fs::File>>,
    /// The next block's first row.
    next_row: u32,
}

impl std::fmt::Debug for ShardReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShardReader")
            .field("path", &self.path)
            .field("header", &self.header)
            .finish()
    }
}

impl ShardReader {
    /// Opens the shard at `path` and reads its header.
    pub fn open(path: &Path) -> Result<ShardReader> {
        let name = path.display().to_string();
        let bad = |message: String| Error::BadShard {
            path: name.clone(),
            message,
        };
        let file = std::fs::File::open(path).map_err(|e| Error::Io {
            path: name.clone(),
            message: format!("cannot read it: {e}"),
        })?;
        let reader = exr::block::read(BufReader::new(file), true)
            .map_err(|e| bad(format!("it is not an OpenEXR file ({e})")))?;
        let exr_header = match reader.headers() {
            [h] => h,
            _ => return Err(bad("it has more than one layer".into())),
        };
        let text = match exr_header
            .own_attributes
            .other
            .get(&exr::meta::attribute::Text::from(ATTRIBUTE))
        {
            Some(AttributeValue::Text(t)) => t.to_string(),
            _ => {
                return Err(bad(
                    "it is an OpenEXR file without nlcsg's header (not a shard nlcsg wrote)".into(),
                ))
            }
        };
        let header = ShardHeader::from_text(&text).map_err(bad)?;
        let layout = header.layout();
        let size = exr_header.layer_size;
        let names: Vec<String> = exr_header
            .channels
            .list
            .iter()
            .map(|c| c.name.to_string())
            .collect();
        if (size.0, size.1) != (layout.atlas_width as usize, layout.height as usize)
            || names != ["B", "G", "R"]
            || exr_header.channels.uniform_sample_type
                != Some(exr::meta::attribute::SampleType::F32)
        {
            return Err(bad(format!(
                "its pixels are not shard {}'s of a {}×{} picture",
                header.shard, header.width, header.height
            )));
        }
        let chunks = reader
            .all_chunks(true)
            .map_err(|e| bad(format!("its block table cannot be read ({e})")))?;
        Ok(ShardReader {
            path: name,
            header,
            chunks,
            next_row: 0,
        })
    }

    /// Reads the next block of the atlas' rows (up to [`EXR_BLOCK_ROWS`]) into `rows`, row
    /// after row, and says how many it read.
    pub fn next_block(&mut self, rows: &mut Vec<Vec3>) -> Result<u32> {
        let bad = |message: String| Error::BadShard {
            path: self.path.clone(),
            message,
        };
        let width = self.header.layout().atlas_width as usize;
        let expected = EXR_BLOCK_ROWS.min(self.header.height.saturating_sub(self.next_row));
        let chunk = match self.chunks.next() {
            Some(Ok(chunk)) => chunk,
            Some(Err(e)) => return Err(bad(format!("it is cut short or damaged ({e})"))),
            None => return Err(bad("it is cut short: it ends before its last row".into())),
        };
        let block =
            exr::block::UncompressedBlock::decompress_chunk(chunk, self.chunks.meta_data(), true)
                .map_err(|e| bad(format!("a block of it is damaged ({e})")))?;
        let (y, lines) = (block.index.pixel_position.1, block.index.pixel_size.1);
        if y != self.next_row as usize
            || lines != expected as usize
            || block.data.len() != lines * width * 12
        {
            return Err(bad(format!(
                "its blocks are not in order (rows from {y} where rows from {} were due)",
                self.next_row
            )));
        }
        rows.clear();
        let sample = |i: usize| {
            f32::from_ne_bytes(block.data[i * 4..i * 4 + 4].try_into().expect("4 bytes"))
        };
        for line in 0..lines {
            let base = line * width * 3;
            // Each line holds B, then G, then R.
            rows.extend((0..width).map(|x| {
                Vec3::new(
                    sample(base + 2 * width + x),
                    sample(base + width + x),
                    sample(base + x),
                )
            }));
        }
        self.next_row += expected;
        Ok(expected)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_header_reads_back_as_written_and_impossible_ones_are_refused() {
        let header = ShardHeader {
            shard: Shard {
                index: 3,
                count: 16,
            },
            width: 1024,
            height: 768,
            aov: Aov::Depth,
            encoding: Encoding::Linear,
            grey: true,
            depth: (0.5, f32::INFINITY),
            command: "nlcsg render palms --shard {shard}".into(),
            settings: "spp 4\nseed 0\n".into(),
        };
        assert_eq!(ShardHeader::from_text(&header.to_text()).unwrap(), header);
        for (from, to) in [
            ("picture 1024x768", "picture 40000x768"),
            ("picture 1024x768", "picture 0x768"),
            ("shard 3/16", "shard 16/16"),
            ("nlcsg shard 1", "nlcsg shard 2"),
            ("channel depth", "channel colour"),
            ("\nsettings\n", "\n"),
        ] {
            let text = header.to_text().replace(from, to);
            assert!(ShardHeader::from_text(&text).is_err(), "{to}");
        }
    }
}
