//! What a picture request asks for: its query (`width`, `height`, `spp`, `lod`, `epsilon`,
//! `refine`, `aov`, the camera's `orbit`, `zoom` and `pan`, `p.NAME` for a parameter) over the
//! flags the server was started with, each bad value refused with a 4xx and a message.

use crate::flags::{parse_aov, parse_epsilon, RefineArg, RenderFlags};
use axum::http::StatusCode;
use nlcsg_runtime::render::camera::Orbit;

/// The largest picture a request may ask for, a side.
pub const MAX_SIDE: u32 = 2048;
/// The most samples per pixel a request may ask for.
pub const MAX_SPP: u32 = 64;
/// How far one request may zoom from the scene's camera, either way.
pub const MAX_ZOOM: f64 = 1e3;

/// A refusal: the status and a message for the person who asked.
pub type Refusal = (StatusCode, String);

/// One picture request.
#[derive(Clone, Debug)]
pub struct PictureRequest {
    pub flags: RenderFlags,
    /// The camera moved from the scene's.
    pub orbit: Orbit,
    /// A newer request stops this one (the page's requests); others run to the end.
    pub supersede: bool,
    /// Sent as a file to save (`Content-Disposition: attachment`).
    pub download: bool,
}

fn bad(m: String) -> Refusal {
    (StatusCode::BAD_REQUEST, m)
}

fn number(k: &str, v: &str) -> Result<f64, Refusal> {
    v.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| bad(format!("{k}: `{v}` is not a finite number")))
}

fn pair(k: &str, v: &str) -> Result<(f64, f64), Refusal> {
    let (a, b) = v
        .split_once(',')
        .ok_or_else(|| bad(format!("{k}: `{v}` is not two numbers a,b")))?;
    Ok((number(k, a)?, number(k, b)?))
}

fn whole(k: &str, v: &str, max: u32) -> Result<u32, Refusal> {
    let n: u32 = v
        .parse()
        .map_err(|_| bad(format!("{k}: `{v}` is not a whole number")))?;
    if n == 0 {
        return Err(bad(format!("{k} must be at least 1")));
    }
    if n > max {
        return Err((
            StatusCode::PAYLOAD_TOO_LARGE,
            format!("{k} = {n} is more than the {max} a request may ask for"),
        ));
    }
    Ok(n)
}

/// Decodes `%XX` and `+` of a query value.
fn unescape(v: &str) -> Result<String, Refusal> {
    let b = v.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'+' => out.push(b' '),
            b'%' => {
                let hex = b
                    .get(i + 1..i + 3)
                    .and_then(|h| std::str::from_utf8(h).ok())
                    .and_then(|h| u8::from_str_radix(h, 16).ok())
                    .ok_or_else(|| bad(format!("`{v}`: a % must be followed by two hex digits")))?;
                out.push(hex);
                i += 2;
            }
            c => out.push(c),
        }
        i += 1;
    }
    String::from_utf8(out).map_err(|_| bad(format!("`{v}` is not UTF-8")))
}

impl PictureRequest {
    /// Reads `query` over `base`, the flags the server was started with.
    pub fn parse(base: &RenderFlags, query: &str) -> Result<PictureRequest, Refusal> {
        let mut r = PictureRequest {
            flags: RenderFlags {
                output: None,
                stats: true,
                no_progress: true,
                ..base.clone()
            },
            orbit: Orbit::default(),
            supersede: false,
            download: false,
        };
        let f = &mut r.flags;
        for field in query.split('&').filter(|p| !p.is_empty()) {
            let (k, v) = field
                .split_once('=')
                .ok_or_else(|| bad(format!("`{field}` is not name=value")))?;
            let k = unescape(k)?;
            let v = unescape(v)?;
            let (k, v) = (k.as_str(), v.as_str());
            match k {
                "width" => f.width = Some(whole(k, v, MAX_SIDE)?),
                "height" => f.height = Some(whole(k, v, MAX_SIDE)?),
                "spp" => f.spp = Some(whole(k, v, MAX_SPP)?),
                "lod" => {
                    let px = number(k, v)?;
                    nlcsg_runtime::lod::check_pixels(px).map_err(|e| bad(e.to_string()))?;
                    f.lod = Some(px);
                }
                "epsilon" => f.epsilon = Some(parse_epsilon(v).map_err(bad)?),
                "refine" => {
                    f.refine = Some(match v {
                        "lazy" => RefineArg::Lazy,
                        "up-front" => RefineArg::UpFront,
                        _ => return Err(bad(format!("refine: `{v}` is not lazy or up-front"))),
                    })
                }
                "aov" => {
                    f.aov = match v {
                        "shaded" => None,
                        _ => Some(parse_aov(v).map_err(bad)?),
                    }
                }
                "orbit" => {
                    let (yaw, pitch) = pair(k, v)?;
                    r.orbit.yaw = yaw;
                    r.orbit.pitch = pitch;
                }
                "zoom" => {
                    let z = number(k, v)?;
                    if !(1.0 / MAX_ZOOM..=MAX_ZOOM).contains(&z) {
                        return Err(bad(format!(
                            "zoom: {z} is outside 1/{MAX_ZOOM} to {MAX_ZOOM}"
                        )));
                    }
                    r.orbit.zoom = z;
                }
                "pan" => {
                    let (x, y) = pair(k, v)?;
                    if x.abs() > MAX_ZOOM || y.abs() > MAX_ZOOM {
                        return Err(bad(format!("pan: ({x}, {y}) is too far")));
                    }
                    r.orbit.pan = (x, y);
                }
                "supersede" => r.supersede = v == "1",
                "download" => r.download = v == "1",
                _ => match k.strip_prefix("p.") {
                    Some(name) => {
                        let value = number(k, v)?;
                        f.defines.retain(|(n, _)| n != name);
                        f.defines.push((name.to_string(), value));
                    }
                    None => {
                        return Err(bad(format!(
                            "unknown field `{k}`; the fields are width, height, spp, lod, epsilon, \
                             refine, aov, orbit, zoom, pan, supersede, download and p.<parameter>"
                        )))
                    }
                },
            }
        }
        Ok(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_over_the_servers_flags() {
        let base = RenderFlags {
            defines: vec![("depth".into(), 3.0)],
            spp: Some(2),
            ..RenderFlags::default()
        };
        let r = PictureRequest::parse(
            &base,
            "width=64&p.depth=5&p.taper%5Fall=0.5&orbit=10,-5&zoom=0.5&pan=0.1,0&aov=mask",
        )
        .unwrap();
        assert_eq!(r.flags.width, Some(64));
        assert_eq!(r.flags.spp, Some(2));
        assert_eq!(
            r.flags.defines,
            vec![("depth".into(), 5.0), ("taper_all".into(), 0.5)]
        );
        assert_eq!(
            r.orbit,
            Orbit {
                yaw: 10.0,
                pitch: -5.0,
                zoom: 0.5,
                pan: (0.1, 0.0)
            }
        );
        assert!(r.flags.aov.is_some() && !r.supersede && !r.download);
    }

    #[test]
    fn bad_fields_are_refused_with_what_is_wrong() {
        let base = RenderFlags::default();
        for (q, code, says) in [
            ("width=0", 400, "at least 1"),
            ("width=5000", 413, "more than the 2048"),
            ("spp=65", 413, "64"),
            ("p.depth=NaN", 400, "finite"),
            ("zoom=0", 400, "outside"),
            ("orbit=1", 400, "two numbers"),
            ("aov=colour", 400, "unknown channel"),
            ("refine=fast", 400, "lazy or up-front"),
            ("epsilon=-1", 400, "positive"),
            ("colour=red", 400, "unknown field"),
            ("p.x=%zz", 400, "hex"),
            ("width", 400, "name=value"),
        ] {
            let (c, m) = PictureRequest::parse(&base, q).unwrap_err();
            assert_eq!(c.as_u16(), code, "{q}: {m}");
            assert!(m.contains(says), "{q}: {m}");
        }
    }
}
