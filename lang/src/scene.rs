//! Lowering of the `scene { … }` block: each entry a constant, checked where it is written.
//!
//! ```text
//! camera: (x, y, z), look_at: (x, y, z), up: (x, y, z), fov: degrees,
//! light: point((x, y, z), (r, g, b)), light: directional((x, y, z), (r, g, b)),
//! ambient: (r, g, b), sky: (r, g, b), sky: gradient((horizon), (zenith)),
//! ground: none, ground: checker(height) (the studio's), ground: plain(height, (r, g, b)),
//! ground: checker(height, (r, g, b), (r, g, b), size), ground: grass(height),
//! ground_reflection: weight (of any ground: 0.08 for the studio's checker, 0 for the rest),
//! width: pixels, height: pixels, spp: samples, bounces: depth
//! ```

use crate::ast::SceneBlock;
use crate::errors::Errors;
use crate::ir::{Ground, Light, Scene};
use crate::lower::constant;
use syn::spanned::Spanned;

/// The entries a scene block may have, for the message about an unknown one.
pub const ENTRIES: [&str; 13] = [
    "camera",
    "look_at",
    "up",
    "fov",
    "light",
    "ambient",
    "sky",
    "ground",
    "ground_reflection",
    "width",
    "height",
    "spp",
    "bounces",
];

/// The most pixels a side, and samples per pixel, a scene block may ask for.
const MAX_SIDE: f64 = 16384.0;
const MAX_SPP: f64 = 4096.0;

pub fn lower(block: &SceneBlock, errors: &mut Errors) -> Scene {
    let mut s = Scene::default();
    let mut seen: Vec<String> = vec![];
    for (name, value) in &block.entries {
        let key = name.to_string();
        if key != "light" && seen.contains(&key) {
            errors.error(name.span(), format!("`{key}` is given twice"));
            continue;
        }
        seen.push(key.clone());
        match key.as_str() {
            "camera" => s.camera = vector(value, errors),
            "look_at" => s.look_at = vector(value, errors),
            "up" => s.up = vector(value, errors),
            "fov" => s.fov = number_in(value, 0.0, 180.0, "a field of view in degrees", errors),
            "ambient" => s.ambient = colour(value, errors),
            "light" => {
                if let Some(l) = light(value, errors) {
                    s.lights.push(l);
                }
            }
            "sky" => s.sky = sky(value, errors),
            "ground" => s.ground = ground(value, errors),
            "ground_reflection" => {
                s.ground_reflection = number(value, errors).and_then(|v| {
                    let why = crate::vocab::Finish::violation(4, v);
                    if let Some(why) = &why {
                        errors.error(
                            value.span(),
                            why.replace("`reflection`", "the ground's reflection"),
                        );
                    }
                    why.is_none().then_some(v)
                })
            }
            "width" => s.width = count(value, 1.0, MAX_SIDE, errors),
            "height" => s.height = count(value, 1.0, MAX_SIDE, errors),
            "spp" => s.spp = count(value, 1.0, MAX_SPP, errors),
            "bounces" => s.bounces = count(value, 0.0, 64.0, errors),
            other => errors.error(
                name.span(),
                format!(
                    "unknown scene entry `{other}`; the entries are {}",
                    ENTRIES.join(", ")
                ),
            ),
        }
    }
    s
}

fn number(e: &syn::Expr, errors: &mut Errors) -> Option<f64> {
    let v = constant(e, errors)?;
    if !v.is_finite() {
        errors.error(e.span(), format!("this is {v}, not a finite number"));
        return None;
    }
    Some(v)
}

/// A number strictly between `lo` and `hi`.
fn number_in(e: &syn::Expr, lo: f64, hi: f64, what: &str, errors: &mut Errors) -> Option<f64> {
    let v = number(e, errors)?;
    if v <= lo || v >= hi {
        errors.error(
            e.span(),
            format!("expected {what} between {lo} and {hi}, got {v}"),
        );
        return None;
    }
    Some(v)
}

/// A whole number in `[lo, hi]`.
fn count(e: &syn::Expr, lo: f64, hi: f64, errors: &mut Errors) -> Option<u32> {
    let v = number(e, errors)?;
    if v.fract() != 0.0 || v < lo || v > hi {
        errors.error(
            e.span(),
            format!("expected a whole number from {lo} to {hi}, got {v}"),
        );
        return None;
    }
    Some(v as u32)
}

fn vector(e: &syn::Expr, errors: &mut Errors) -> Option<[f64; 3]> {
    match e {
        syn::Expr::Tuple(t) if t.elems.len() == 3 => {
            let v: Vec<Option<f64>> = t.elems.iter().map(|x| number(x, errors)).collect();
            Some([v[0]?, v[1]?, v[2]?])
        }
        syn::Expr::Paren(p) => vector(&p.expr, errors),
        other => {
            errors.error(other.span(), "expected three numbers `(x, y, z)`");
            None
        }
    }
}

/// A colour: its channels from 0 to what shading can use (`vocab::color_violation`, the rule
/// of materials).
fn colour(e: &syn::Expr, errors: &mut Errors) -> Option<[f64; 3]> {
    let c = vector(e, errors)?;
    if let Some(why) = (0..3).find_map(|i| crate::vocab::color_violation(i, c[i])) {
        errors.error(e.span(), why);
        return None;
    }
    Some(c)
}

/// `name(args…)`: the function's name and arguments, or an error naming the choices.
fn call<'a>(
    e: &'a syn::Expr,
    choices: &[(&str, usize)],
    errors: &mut Errors,
) -> Option<(String, Vec<&'a syn::Expr>)> {
    let usage = choices
        .iter()
        .map(|(n, a)| format!("`{n}({})`", vec!["…"; *a].join(", ")))
        .collect::<Vec<_>>()
        .join(", ");
    if let syn::Expr::Path(p) = e {
        if let Some(id) = p.path.get_ident() {
            let n = id.to_string();
            if choices.iter().any(|(c, a)| *c == n && *a == 0) {
                return Some((n, vec![]));
            }
        }
    }
    let syn::Expr::Call(c) = e else {
        errors.error(e.span(), format!("expected one of {usage}"));
        return None;
    };
    let name = match &*c.func {
        syn::Expr::Path(p) => p.path.get_ident().map(|i| i.to_string()),
        _ => None,
    };
    let args: Vec<&syn::Expr> = c.args.iter().collect();
    match name {
        Some(n) if choices.iter().any(|(c, a)| *c == n && *a == args.len()) => Some((n, args)),
        _ => {
            errors.error(e.span(), format!("expected one of {usage}"));
            None
        }
    }
}

fn light(e: &syn::Expr, errors: &mut Errors) -> Option<Light> {
    let (name, a) = call(e, &[("point", 2), ("directional", 2)], errors)?;
    let (v, c) = (vector(a[0], errors), colour(a[1], errors));
    let (v, color) = (v?, c?);
    Some(if name == "point" {
        Light::Point { position: v, color }
    } else {
        if v == [0.0; 3] {
            errors.error(a[0].span(), "a light's direction cannot be (0, 0, 0)");
            return None;
        }
        Light::Directional {
            direction: v,
            color,
        }
    })
}

fn sky(e: &syn::Expr, errors: &mut Errors) -> Option<([f64; 3], [f64; 3])> {
    if let syn::Expr::Tuple(_) = e {
        let c = colour(e, errors)?;
        return Some((c, c));
    }
    let (_, a) = call(e, &[("gradient", 2)], errors)?;
    let (h, z) = (colour(a[0], errors), colour(a[1], errors));
    Some((h?, z?))
}

fn ground(e: &syn::Expr, errors: &mut Errors) -> Option<Ground> {
    let (name, a) = call(
        e,
        &[
            ("none", 0),
            ("plain", 2),
            ("checker", 1),
            ("checker", 4),
            ("grass", 1),
        ],
        errors,
    )?;
    match name.as_str() {
        "none" => Some(Ground::None),
        "grass" => Some(Ground::Grass {
            height: number(a[0], errors)?,
        }),
        "plain" => {
            let (h, c) = (number(a[0], errors), colour(a[1], errors));
            Some(Ground::Plain {
                height: h?,
                color: c?,
            })
        }
        _ if a.len() == 1 => Some(Ground::Studio {
            height: number(a[0], errors)?,
        }),
        _ => {
            let h = number(a[0], errors);
            let (ca, cb) = (colour(a[1], errors), colour(a[2], errors));
            let size = number_in(a[3], 0.0, f64::INFINITY, "a checker size", errors);
            Some(Ground::Checker {
                height: h?,
                a: ca?,
                b: cb?,
                size: size?,
            })
        }
    }
}
