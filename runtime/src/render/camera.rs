//! Pinhole camera (DESIGN §7): position, look-at, up and a horizontal field of view in degrees,
//! as POV-Ray's `angle`; right-handed, y up.

use crate::error::{Error, Result};
use crate::geometry::ray::Ray;
use glam::DVec3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub position: DVec3,
    pub look_at: DVec3,
    pub up: DVec3,
    /// Horizontal field of view, degrees.
    pub fov_degrees: f64,
}

/// A camera ready to make rays for one image size.
#[derive(Clone, Copy, Debug)]
pub struct CameraRays {
    origin: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    pixel_angle: f64,
}

impl Camera {
    /// Checks the camera and sets it up for an image of `width × height` pixels.
    pub fn rays(&self, width: u32, height: u32) -> Result<CameraRays> {
        let bad = |m: &str| Err(Error::Render(format!("camera: {m}")));
        if !(self.position.is_finite() && self.look_at.is_finite() && self.up.is_finite()) {
            return bad("position, look-at and up must be finite");
        }
        if !(self.fov_degrees > 0.0 && self.fov_degrees < 180.0) {
            return bad(&format!(
                "field of view must be between 0 and 180 degrees, got {}",
                self.fov_degrees
            ));
        }
        let forward = self.look_at - self.position;
        if !forward.length().is_finite() {
            return bad("position and look-at are too far apart to compute with (the distance overflows f64)");
        }
        if forward.length() == 0.0 {
            return bad("look-at equals the camera position");
        }
        let forward = forward.normalize();
        let right = forward.cross(self.up);
        if right.length() < 1e-9 {
            return bad("the up vector is parallel to the viewing direction");
        }
        let right = right.normalize();
        let up = right.cross(forward);
        let half_w = (self.fov_degrees.to_radians() * 0.5).tan();
        let half_h = half_w * height as f64 / width as f64;
        Ok(CameraRays {
            origin: self.position,
            forward,
            right: right * half_w,
            up: up * half_h,
            pixel_angle: 2.0 * half_w / width as f64,
        })
    }
}

impl CameraRays {
    /// The width of a pixel at unit distance along the view direction (at the image's centre;
    /// off-centre pixels cover more, so level of detail errs towards detail there).
    pub fn pixel_angle(&self) -> f64 {
        self.pixel_angle
    }

    /// The primary ray through image point `(u, v)` in [0, 1]², `v` downwards; unit direction,
    /// so its `t` is the distance from the camera.
    pub fn ray(&self, u: f64, v: f64) -> Ray {
        let d = self.forward + self.right * (2.0 * u - 1.0) + self.up * (1.0 - 2.0 * v);
        Ray::new(self.origin, d.normalize())
    }
}
