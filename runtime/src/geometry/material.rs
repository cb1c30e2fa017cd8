//! Materials: colour and finish, assigned by material nodes to everything below them.

use glam::Vec3;

/// Phong finish coefficients (POV-Ray's names).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Finish {
    pub ambient: f32,
    pub diffuse: f32,
    pub specular: f32,
    pub shininess: f32,
    /// Mirror reflection weight in [0, 1].
    pub reflection: f32,
}

impl Default for Finish {
    fn default() -> Finish {
        nlcsg_lang::vocab::Finish::DEFAULT.into()
    }
}

impl From<nlcsg_lang::vocab::Finish> for Finish {
    /// The finish as written in a model, in the precision shading uses.
    #[inline]
    fn from(f: nlcsg_lang::vocab::Finish) -> Finish {
        Finish {
            ambient: f.ambient as f32,
            diffuse: f.diffuse as f32,
            specular: f.specular as f32,
            shininess: f.shininess as f32,
            reflection: f.reflection as f32,
        }
    }
}

/// The evaluated material of a surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shade {
    /// Linear RGB.
    pub color: Vec3,
    pub finish: Finish,
}

impl Default for Shade {
    /// What a surface looks like when no material node is above it: light grey plastic.
    fn default() -> Shade {
        Shade {
            color: Vec3::splat(0.75),
            finish: Finish::default(),
        }
    }
}

/// The shade of a colour and finish (its fields in the order of
/// `nlcsg_lang::vocab::Finish::FIELDS`); `None` when a colour channel or a finish field breaks
/// its rule (`nlcsg_lang::vocab::color_violation`, `Finish::violation`). Both the interpreter
/// and compiled models make shades here, so they agree to the bit.
#[inline]
pub fn shade_from(color: [f64; 3], finish: [f64; 5]) -> Option<Shade> {
    use nlcsg_lang::vocab::{color_violation, Finish as Written};
    let fine = color
        .iter()
        .enumerate()
        .all(|(i, v)| color_violation(i, *v).is_none())
        && finish
            .iter()
            .enumerate()
            .all(|(i, v)| Written::violation(i, *v).is_none());
    fine.then(|| Shade {
        color: Vec3::new(color[0] as f32, color[1] as f32, color[2] as f32),
        finish: Written::from_values(finish).into(),
    })
}
