//! What surrounds a model in a picture: camera, lights, sky and an optional ground plane.

use crate::camera::Camera;
use crate::material::Finish;
use glam::{DVec3, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// A point light; its light does not fall off with distance (POV-Ray's default).
    Point { position: DVec3, color: Vec3 },
    /// Light from infinitely far in `direction` (pointing from the scene towards the light).
    Directional { direction: DVec3, color: Vec3 },
}

/// A vertical gradient from `horizon` to `zenith` (equal for a plain colour).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sky {
    pub horizon: Vec3,
    pub zenith: Vec3,
}

/// An infinite plane `y = height` with a checker pattern.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ground {
    pub height: f64,
    pub color_a: Vec3,
    pub color_b: Vec3,
    pub checker: f64,
    pub finish: Finish,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub camera: Camera,
    pub lights: Vec<Light>,
    /// Ambient light colour (multiplied by each finish's `ambient`).
    pub ambient: Vec3,
    pub sky: Sky,
    pub ground: Option<Ground>,
}

impl Sky {
    pub fn color(&self, dir: DVec3) -> Vec3 {
        let up = (dir.normalize().y.max(0.0)) as f32;
        self.horizon.lerp(self.zenith, up.sqrt())
    }
}

impl Ground {
    /// The ray parameter where `origin + t dir` meets the plane from above, if it does.
    pub fn hit(&self, origin: DVec3, dir: DVec3, t_min: f64, t_max: f64) -> Option<f64> {
        if origin.y <= self.height || dir.y >= 0.0 {
            return None;
        }
        let t = (self.height - origin.y) / dir.y;
        (t > t_min && t < t_max).then_some(t)
    }

    pub fn color_at(&self, p: DVec3) -> Vec3 {
        let c = (p.x / self.checker).floor() + (p.z / self.checker).floor();
        if c.rem_euclid(2.0) == 0.0 {
            self.color_a
        } else {
            self.color_b
        }
    }
}
