//! The film: a rectangle of linear RGB values, written as PNG (8-bit sRGB) or EXR (32-bit
//! float, linear) by file extension.

use crate::error::{Error, Result};
use crate::render::picture_file::{self, PngTone};
use glam::Vec3;
use std::io::{Seek, Write};
use std::path::Path;

pub use crate::render::picture_file::Encoding;

#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Vec3>,
    pub encoding: Encoding,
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
        self.pixels
            .iter()
            .flat_map(|&p| picture_file::rgb8(self.encoding, p))
            .collect()
    }

    /// Whether every pixel is grey in 8 bits (its PNG then has one channel).
    pub fn is_grey(&self) -> bool {
        self.pixels.iter().all(|&p| {
            let [r, g, b] = picture_file::rgb8(self.encoding, p);
            r == g && g == b
        })
    }

    /// Hands out the film's rows in turn, for [`picture_file`]'s writers.
    fn rows(&self) -> impl FnMut(&mut [Vec3]) -> Result<()> + '_ {
        let mut rows = self.pixels.chunks_exact(self.width.max(1) as usize);
        move |row| {
            row.copy_from_slice(rows.next().expect("the writer asks for the film's rows"));
            Ok(())
        }
    }

    /// Writes the film as a PNG to `out` (see [`Film::png_bytes`]).
    pub fn write_png<W: Write>(&self, out: W) -> Result<()> {
        let tone = PngTone {
            encoding: self.encoding,
            grey: self.is_grey(),
            depth: None,
        };
        picture_file::write_png(out, self.width, self.height, tone, &mut self.rows())
    }

    /// Writes the film as an OpenEXR file to `out` (see [`Film::exr_bytes`]).
    pub fn write_exr<W: Write + Seek>(&self, out: W) -> Result<()> {
        self.write_exr_with(out, None)
    }

    /// Writes the film as an OpenEXR file to `out` with `text` in its header (see
    /// [`picture_file::write_exr`]): a shard's.
    pub fn write_exr_with<W: Write + Seek>(&self, out: W, text: Option<&str>) -> Result<()> {
        picture_file::write_exr(out, self.width, self.height, text, &mut self.rows())
    }

    /// The picture as a PNG file's bytes (8 bits a channel, sRGB for the shaded picture): what
    /// [`Film::write`] writes to a `.png`, and what `nlcsg serve` sends. A grey picture (depth,
    /// a mask, or a shaded one that happens to be grey) is written as one channel: the same
    /// pixels in a third of the data.
    pub fn png_bytes(&self) -> Result<Vec<u8>> {
        let mut out = Vec::new();
        self.write_png(&mut out)?;
        Ok(out)
    }

    /// The picture as an OpenEXR file's bytes (32-bit float, linear): what [`Film::write`]
    /// writes to an `.exr`.
    pub fn exr_bytes(&self) -> Result<Vec<u8>> {
        let mut out = std::io::Cursor::new(Vec::new());
        self.write_exr(&mut out)?;
        Ok(out.into_inner())
    }

    /// Writes the film; the format follows the extension (`.png`, `.exr`). The picture is
    /// written under a temporary name beside `path`, then renamed: a write that fails (a
    /// full disk) leaves no half a picture, and says what failed.
    pub fn write(&self, path: &Path) -> Result<()> {
        let format = picture_format(path)?;
        write_atomically_with(path, |out| match format {
            PictureFormat::Png => self.write_png(out),
            PictureFormat::Exr => self.write_exr(out),
        })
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
        _ => Err(Error::setting(
            "output",
            format!(
                "cannot tell the image format of {}: use .png or .exr",
                path.display()
            ),
        )),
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
    write_atomically_with(path, |out| {
        out.write_all(bytes).map_err(|e| Error::Io {
            path: path.display().to_string(),
            message: format!("cannot write it: {e}"),
        })
    })
}

/// Writes a file at `path` with `write`, under a temporary name beside it, then renames it:
/// a write that fails, or a process killed halfway, leaves no file at `path` (and a failure
/// no temporary one).
pub fn write_atomically_with(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> Result<()>,
) -> Result<()> {
    let io = |e: std::io::Error| Error::Io {
        path: path.display().to_string(),
        message: format!("cannot write it: {e}"),
    };
    let tmp = temporary(path);
    let written = (|| {
        let mut out = std::io::BufWriter::new(std::fs::File::create(&tmp).map_err(io)?);
        write(&mut out)?;
        let file = out.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        std::fs::rename(&tmp, path).map_err(io)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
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
