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

    /// The picture as a PNG file's bytes (8 bits a channel, sRGB for the shaded picture): what
    /// [`Film::write`] writes to a `.png`, and what `nlcsg serve` sends. A grey picture (depth,
    /// a mask, or a shaded one that happens to be grey) is written as one channel: the same
    /// pixels in a third of the data.
    pub fn png_bytes(&self) -> std::result::Result<Vec<u8>, image::ImageError> {
        let rgb = self.to_rgb8();
        let grey = rgb.chunks_exact(3).all(|p| p[0] == p[1] && p[1] == p[2]);
        let mut out = std::io::Cursor::new(Vec::new());
        if grey {
            let luma = rgb.chunks_exact(3).map(|p| p[0]).collect();
            image::GrayImage::from_raw(self.width, self.height, luma)
                .expect("the buffer matches the size")
                .write_to(&mut out, image::ImageFormat::Png)?;
        } else {
            image::RgbImage::from_raw(self.width, self.height, rgb)
                .expect("the buffer matches the size")
                .write_to(&mut out, image::ImageFormat::Png)?;
        }
        Ok(out.into_inner())
    }

    /// Writes the film; the format follows the extension (`.png`, `.exr`).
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

#[cfg(test)]
mod tests {
    use super::*;

    fn decoded(film: &Film) -> image::DynamicImage {
        image::load_from_memory(&film.png_bytes().unwrap()).unwrap()
    }

    #[test]
    fn grey_pictures_are_written_as_one_channel_with_the_same_pixels() {
        let mut film = Film::new(5, 3, Encoding::Linear);
        for (i, p) in film.pixels.iter_mut().enumerate() {
            *p = Vec3::splat(i as f32 / 14.0);
        }
        let img = decoded(&film);
        assert_eq!(img.color(), image::ColorType::L8);
        assert_eq!(img.to_rgb8().into_raw(), film.to_rgb8());
        // One coloured pixel makes it RGB.
        film.pixels[7].y = 0.0;
        let img = decoded(&film);
        assert_eq!(img.color(), image::ColorType::Rgb8);
        assert_eq!(img.to_rgb8().into_raw(), film.to_rgb8());
    }
}
