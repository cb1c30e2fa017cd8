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

    /// The picture as an OpenEXR file's bytes (32-bit float, linear): what [`Film::write`]
    /// writes to an `.exr`.
    pub fn exr_bytes(&self) -> std::result::Result<Vec<u8>, image::ImageError> {
        let data = self.pixels.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
        let mut out = std::io::Cursor::new(Vec::new());
        image::Rgb32FImage::from_raw(self.width, self.height, data)
            .expect("the buffer matches the size")
            .write_to(&mut out, image::ImageFormat::OpenExr)?;
        Ok(out.into_inner())
    }

    /// Writes the film; the format follows the extension (`.png`, `.exr`). The picture is
    /// encoded first and written under a temporary name beside `path`, then renamed: a write
    /// that fails (a full disk) leaves no half a picture, and says what failed.
    pub fn write(&self, path: &Path) -> Result<()> {
        let bytes = match picture_format(path)? {
            PictureFormat::Png => self.png_bytes(),
            PictureFormat::Exr => self.exr_bytes(),
        };
        let bytes =
            bytes.map_err(|e| Error::Internal(format!("cannot encode the picture: {e}")))?;
        write_atomically(path, &bytes)
    }
}

/// What a picture's file name says it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PictureFormat {
    Png,
    Exr,
}

/// The format of a picture to be written at `path`, by its extension.
pub fn picture_format(path: &Path) -> Result<PictureFormat> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") => Ok(PictureFormat::Png),
        Some("exr") => Ok(PictureFormat::Exr),
        _ => Err(Error::Render(format!(
            "cannot tell the image format of {}: use .png or .exr",
            path.display()
        ))),
    }
}

/// The temporary name a file at `path` is written under before it is renamed.
fn temporary(path: &Path) -> std::path::PathBuf {
    let name = path
        .file_name()
        .map_or_else(Default::default, |n| n.to_os_string());
    let mut tmp = std::ffi::OsString::from(".");
    tmp.push(name);
    tmp.push(format!(".{}.tmp", std::process::id()));
    path.with_file_name(tmp)
}

/// Whether a file can be written at `path` (its folder exists and takes a new file): asked
/// before a render, so that a long render is not lost to a wrong path. Leaves nothing behind.
pub fn check_writable(path: &Path) -> Result<()> {
    let io = |e: std::io::Error| Error::Io {
        path: path.display().to_string(),
        message: format!("cannot write it: {e}"),
    };
    if path.is_dir() {
        return Err(Error::Io {
            path: path.display().to_string(),
            message: "cannot write it: it is a folder".into(),
        });
    }
    let tmp = temporary(path);
    std::fs::File::create(&tmp).map_err(io)?;
    std::fs::remove_file(&tmp).map_err(io)
}

/// Writes `bytes` to `path` under a temporary name, then renames it.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |e: std::io::Error| Error::Io {
        path: path.display().to_string(),
        message: format!("cannot write it: {e}"),
    };
    let tmp = temporary(path);
    let written = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(io(e));
    }
    Ok(())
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

    /// A failed EXR write said "Format error decoding OpenExr: No space left on device": the
    /// picture is encoded first now, and a failed write is said as one, leaving nothing.
    #[test]
    fn a_failed_write_says_so_and_leaves_no_file() {
        let dir = std::env::temp_dir().join(format!("nlcsg-film-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let film = Film::new(4, 3, Encoding::Linear);
        for name in ["a.exr", "a.png"] {
            // A folder where the file would go: the rename fails.
            let path = dir.join(name);
            std::fs::create_dir_all(&path).unwrap();
            let e = film.write(&path).unwrap_err().to_string();
            assert!(
                e.contains("cannot write it") && !e.contains("decoding"),
                "{e}"
            );
            assert!(picture_format(&path).is_ok() && check_writable(&path).is_err());
            std::fs::remove_dir(&path).unwrap();
            // And where it can go, it is there, whole, with nothing else beside it.
            film.write(&path).unwrap();
            assert!(check_writable(&path).is_ok());
            let decoded = image::open(&path).unwrap();
            assert_eq!((decoded.width(), decoded.height()), (4, 3));
        }
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left.len(), 2, "{left:?}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
