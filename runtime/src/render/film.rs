//! The film: a rectangle of linear RGB values, written as PNG (8-bit sRGB) or EXR (32-bit
//! float, linear) by file extension.

use crate::error::{Error, Result};
use glam::Vec3;
use std::path::Path;

/// How the film's values become 8-bit pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// Linear light, sRGB-encoded (the shaded picture).
    Srgb,
    /// Data in [0, 1] written as is (masks, normals, depth).
    Linear,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Vec3>,
    pub encoding: Encoding,
}

fn srgb(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

impl Film {
    pub fn new(width: u32, height: u32, encoding: Encoding) -> Film {
        Film {
            width,
            height,
            pixels: vec![Vec3::ZERO; width as usize * height as usize],
            encoding,
        }
    }

    pub fn get(&self, x: u32, y: u32) -> Vec3 {
        self.pixels[(y * self.width + x) as usize]
    }

    /// 8-bit RGB bytes, row by row.
    pub fn to_rgb8(&self) -> Vec<u8> {
        let enc = |v: f32| match self.encoding {
            Encoding::Srgb => srgb(v),
            Encoding::Linear => v.clamp(0.0, 1.0),
        };
        self.pixels
            .iter()
            .flat_map(|p| [p.x, p.y, p.z])
            .map(|v| (enc(v) * 255.0 + 0.5) as u8)
            .collect()
    }

    /// Writes the film; the format follows the extension (`.png`, `.exr`).
    /// The picture as a PNG file's bytes (8-bit sRGB): what [`Film::write`] writes to a
    /// `.png`, and what `nlcsg serve` sends.
    pub fn png_bytes(&self) -> std::result::Result<Vec<u8>, image::ImageError> {
        let img = image::RgbImage::from_raw(self.width, self.height, self.to_rgb8())
            .expect("the buffer matches the size");
        let mut out = std::io::Cursor::new(Vec::new());
        img.write_to(&mut out, image::ImageFormat::Png)?;
        Ok(out.into_inner())
    }

    pub fn write(&self, path: &Path) -> Result<()> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let fail = |e: image::ImageError| Error::Io {
            path: path.display().to_string(),
            message: format!("cannot write it: {e}"),
        };
        match ext.as_deref() {
            Some("png") => {
                let bytes = self.png_bytes().map_err(fail)?;
                std::fs::write(path, bytes).map_err(|e| Error::Io {
                    path: path.display().to_string(),
                    message: format!("cannot write it: {e}"),
                })
            }
            Some("exr") => {
                let data = self.pixels.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
                image::Rgb32FImage::from_raw(self.width, self.height, data)
                    .expect("the buffer matches the size")
                    .save(path)
                    .map_err(fail)
            }
            _ => Err(Error::Render(format!(
                "cannot tell the image format of {}: use .png or .exr",
                path.display()
            ))),
        }
    }
}
