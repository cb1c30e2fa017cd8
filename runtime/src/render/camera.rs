//! Pinhole camera: position, look-at, up and a horizontal field of view in degrees,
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

/// A camera moved as a viewer's mouse moves it (see [`Camera::orbited`]); the default moves
/// nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    /// Degrees about the up axis through the look-at point.
    pub yaw: f64,
    /// Degrees towards the up vector.
    pub pitch: f64,
    /// A factor on the distance to the look-at point.
    pub zoom: f64,
    /// A shift of camera and look-at point together, (right, up), in units of the distance.
    pub pan: (f64, f64),
}

impl Default for Orbit {
    fn default() -> Orbit {
        Orbit {
            yaw: 0.0,
            pitch: 0.0,
            zoom: 1.0,
            pan: (0.0, 0.0),
        }
    }
}

impl Camera {
    /// This camera moved by `o`: turned `o.yaw` degrees about the up axis through the look-at
    /// point and `o.pitch` degrees towards the up vector (stopping 1° short of it, so the view
    /// never flips), its distance times `o.zoom`, and then both it and the look-at point
    /// shifted by `o.pan` (right, up) in units of the distance.
    pub fn orbited(&self, o: &Orbit) -> Camera {
        if *o == Orbit::default() {
            // Exactly this camera: the picture is the command line's without camera flags.
            return *self;
        }
        let Orbit {
            yaw,
            pitch,
            zoom,
            pan,
        } = *o;
        let up = self.up.normalize_or(DVec3::Y);
        let offset = self.position - self.look_at;
        let distance = offset.length();
        if !(distance > 0.0 && distance.is_finite()) {
            return *self;
        }
        let dir = offset / distance;
        // Elevation above the plane normal to `up`, and the direction within that plane.
        let elevation = dir.dot(up).clamp(-1.0, 1.0).asin();
        let flat = (dir - up * dir.dot(up)).normalize_or(up.any_orthonormal_vector());
        let (sin_y, cos_y) = yaw.to_radians().sin_cos();
        let side = up.cross(flat);
        let flat = flat * cos_y + side * sin_y;
        let limit = 89f64.to_radians();
        let elevation = (elevation + pitch.to_radians()).clamp(-limit, limit);
        let dir = flat * elevation.cos() + up * elevation.sin();
        let distance = distance * zoom;
        let right = (-dir).cross(up).normalize_or(side);
        let screen_up = right.cross(-dir);
        let shift = (right * pan.0 + screen_up * pan.1) * distance;
        let look_at = self.look_at + shift;
        Camera {
            position: look_at + dir * distance,
            look_at,
            ..*self
        }
    }

    /// Checks the camera and sets it up for an image of `width × height` pixels.
    pub fn rays(&self, width: u32, height: u32) -> Result<CameraRays> {
        let bad = |m: &str| Err(Error::setting("camera", format!("camera: {m}")));
        if !(self.position.is_finite() && self.look_at.is_finite() && self.up.is_finite()) {
            return bad("position, look-at and up must be finite");
        }
        if !(self.fov_degrees > 0.0 && self.fov_degrees < 180.0) {
            return bad(&format!(
                "field of view must be between 0 and 180 degrees, got {}",
                nlcsg_lang::number::short(self.fov_degrees)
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

#[cfg(test)]
mod tests {
    use super::*;

    fn orbit(yaw: f64, pitch: f64, zoom: f64, pan: (f64, f64)) -> Orbit {
        Orbit {
            yaw,
            pitch,
            zoom,
            pan,
        }
    }

    fn camera() -> Camera {
        Camera {
            position: DVec3::new(0.0, 1.0, 4.0),
            look_at: DVec3::new(0.0, 1.0, 0.0),
            up: DVec3::Y,
            fov_degrees: 40.0,
        }
    }

    #[test]
    fn orbiting_turns_about_the_look_at_point() {
        let c = camera();
        assert_eq!(c.orbited(&Orbit::default()), c);
        // A quarter turn puts the camera on the x axis through the look-at point.
        let q = c.orbited(&orbit(90.0, 0.0, 1.0, (0.0, 0.0)));
        assert!(
            (q.position - DVec3::new(4.0, 1.0, 0.0)).length() < 1e-12,
            "{q:?}"
        );
        // Up by 30°, twice as far.
        let p = c.orbited(&orbit(0.0, 30.0, 2.0, (0.0, 0.0)));
        let d = p.position - p.look_at;
        assert!((d.length() - 8.0).abs() < 1e-12);
        assert!((d.normalize().y - 0.5).abs() < 1e-12);
        // Pitch stops short of the pole; the camera still makes rays.
        let top = c.orbited(&orbit(0.0, 500.0, 1.0, (0.0, 0.0)));
        assert!(top.rays(4, 3).is_ok());
        assert!((top.position - top.look_at).normalize().y < 1.0 - 1e-6);
    }

    #[test]
    fn panning_moves_camera_and_target_together() {
        let c = camera();
        let p = c.orbited(&orbit(0.0, 0.0, 1.0, (0.25, 0.0)));
        // Looking down −z from +z, right is +x; a quarter of the distance is 1.
        assert!(
            (p.look_at - DVec3::new(1.0, 1.0, 0.0)).length() < 1e-12,
            "{p:?}"
        );
        assert!((p.position - p.look_at - (c.position - c.look_at)).length() < 1e-12);
        let u = c.orbited(&orbit(0.0, 0.0, 1.0, (0.0, 0.5)));
        assert!(
            (u.look_at - DVec3::new(0.0, 3.0, 0.0)).length() < 1e-12,
            "{u:?}"
        );
    }
}
