//! Pictures written row by row, as PNG (8-bit sRGB or linear) or OpenEXR (32-bit float,
//! linear): the one encoder of a rendered picture, of a shard and of a merge, so a merged
//! picture is byte for byte the picture one machine writes, however it was put together.
//! Rows come from a closure, one at a time, so a picture need not be in memory to be
//! written.

use crate::error::{Error, Result};
use exr::block::writer::ChunksWriter;
use exr::block::{BlockIndex, UncompressedBlock};
use exr::math::Vec2;
use exr::meta::attribute::{AttributeValue, ChannelDescription, LineOrder, SampleType, Text};
use exr::meta::header::Header;
use exr::meta::BlockDescription;
use glam::Vec3;
use std::io::{Seek, Write};

/// The rows of an EXR block (ZIP compresses 16 rows together): the rows a merge holds at once.
pub const EXR_BLOCK_ROWS: u32 = 16;

/// The name of the one header attribute an nlcsg EXR carries its own text in.
pub const ATTRIBUTE: &str = "nlcsg";

/// How the film's values become 8-bit pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// Linear light, sRGB-encoded (the shaded picture).
    Srgb,
    /// Data in [0, 1] written as is (masks, normals, depth).
    Linear,
}

/// What a PNG is written as.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PngTone {
    pub encoding: Encoding,
    /// Every pixel's three channels are the same byte: written as one grey channel.
    pub grey: bool,
    /// A depth channel shown as [`depth_shade`] with the nearest and farthest hit.
    pub depth: Option<(f32, f32)>,
}

/// A depth `d` (0: no hit) as a viewable grey: the nearest hit `lo` white, the farthest `hi`
/// dark grey, a miss black.
pub fn depth_shade(d: f32, lo: f32, hi: f32) -> f32 {
    if d > 0.0 {
        let k = if hi > lo { (d - lo) / (hi - lo) } else { 0.0 };
        1.0 - 0.8 * k
    } else {
        d
    }
}

/// The nearest and farthest hit of depth values `ds` (infinity and 0 when none is a hit).
pub fn depth_range(ds: impl Iterator<Item = f32>) -> (f32, f32) {
    ds.filter(|&d| d > 0.0)
        .fold((f32::INFINITY, 0.0f32), |(lo, hi), d| {
            (lo.min(d), hi.max(d))
        })
}

fn srgb(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// A linear value as an 8-bit sample.
pub fn byte(encoding: Encoding, v: f32) -> u8 {
    let v = match encoding {
        Encoding::Srgb => srgb(v),
        Encoding::Linear => v.clamp(0.0, 1.0),
    };
    (v * 255.0 + 0.5) as u8
}

/// A pixel as three 8-bit samples.
pub fn rgb8(encoding: Encoding, p: Vec3) -> [u8; 3] {
    [
        byte(encoding, p.x),
        byte(encoding, p.y),
        byte(encoding, p.z),
    ]
}

/// Writes a `width × height` PNG to `out`, asking `next_row` for each row in turn.
pub fn write_png<W: Write>(
    out: W,
    width: u32,
    height: u32,
    tone: PngTone,
    next_row: &mut dyn FnMut(&mut [Vec3]) -> Result<()>,
) -> Result<()> {
    let png = |e: png::EncodingError| Error::Encode {
        format: "PNG",
        message: e.to_string(),
    };
    let mut encoder = png::Encoder::new(out, width, height);
    encoder.set_color(if tone.grey {
        png::ColorType::Grayscale
    } else {
        png::ColorType::Rgb
    });
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Balanced);
    let mut writer = encoder.write_header().map_err(png)?;
    let mut stream = writer.stream_writer().map_err(png)?;
    let mut row = vec![Vec3::ZERO; width as usize];
    let channels = if tone.grey { 1 } else { 3 };
    let mut bytes = Vec::with_capacity(width as usize * channels);
    for _ in 0..height {
        next_row(&mut row)?;
        bytes.clear();
        for &p in &row {
            let p = match tone.depth {
                Some((lo, hi)) => Vec3::splat(depth_shade(p.x, lo, hi)),
                None => p,
            };
            let [r, g, b] = rgb8(tone.encoding, p);
            if tone.grey {
                if r != g || g != b {
                    return Err(Error::Internal(
                        "a picture said to be grey has a coloured pixel".into(),
                    ));
                }
                bytes.push(r);
            } else {
                bytes.extend_from_slice(&[r, g, b]);
            }
        }
        stream.write_all(&bytes).map_err(|e| Error::Encode {
            format: "PNG",
            message: e.to_string(),
        })?;
    }
    stream.finish().map_err(png)
}

/// Writes a `width × height` OpenEXR file (R, G, B as 32-bit floats, ZIP-compressed blocks
/// of 16 rows, in increasing y) to `out`, asking `next_row` for each row in turn; `text`,
/// if any, goes in the header as the attribute [`ATTRIBUTE`].
pub fn write_exr<W: Write + Seek>(
    out: W,
    width: u32,
    height: u32,
    text: Option<&str>,
    next_row: &mut dyn FnMut(&mut [Vec3]) -> Result<()>,
) -> Result<()> {
    let channels = ["B", "G", "R"]
        .into_iter()
        .map(|n| ChannelDescription::new(n, SampleType::F32, true))
        .collect();
    let mut header = Header::new(
        Text::from("rgb"),
        (width as usize, height as usize),
        channels,
    )
    .with_encoding(
        exr::compression::Compression::ZIP16,
        BlockDescription::ScanLines,
        LineOrder::Increasing,
    );
    header.own_attributes.layer_name = None;
    if let Some(text) = text {
        let value = Text::new_or_none(text)
            .ok_or_else(|| Error::Internal("an EXR attribute must be Latin-1".into()))?;
        header
            .own_attributes
            .other
            .insert(Text::from(ATTRIBUTE), AttributeValue::Text(value));
    }
    // The closure's errors are exr's: ours travel beside it.
    let mut ours: Option<Error> = None;
    let w = width as usize;
    let written = exr::block::write(
        out,
        std::iter::once(header).collect(),
        true,
        |meta, chunks| {
            let mut row = vec![Vec3::ZERO; w];
            for (block_number, y0) in (0..height).step_by(EXR_BLOCK_ROWS as usize).enumerate() {
                let rows = EXR_BLOCK_ROWS.min(height - y0) as usize;
                let mut data = Vec::with_capacity(rows * w * 12);
                for _ in 0..rows {
                    if let Err(e) = next_row(&mut row) {
                        ours = Some(e);
                        return Err(exr::error::Error::Aborted);
                    }
                    for channel in [2, 1, 0] {
                        for p in &row {
                            data.extend_from_slice(&p[channel].to_ne_bytes());
                        }
                    }
                }
                let block = UncompressedBlock {
                    index: BlockIndex {
                        layer: 0,
                        pixel_position: Vec2(0, y0 as usize),
                        pixel_size: Vec2(w, rows),
                        level: Vec2(0, 0),
                    },
                    data,
                };
                let chunk = block.compress_to_chunk(&meta.headers)?;
                chunks.write_chunk(block_number, chunk)?;
            }
            Ok(())
        },
    );
    match (written, ours) {
        (_, Some(e)) => Err(e),
        (Err(e), None) => Err(Error::Encode {
            format: "EXR",
            message: e.to_string(),
        }),
        (Ok(()), None) => Ok(()),
    }
}
