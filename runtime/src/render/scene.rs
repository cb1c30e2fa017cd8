//! What surrounds a model in a picture: camera, lights, sky and an optional ground plane.

use crate::geometry::material::Finish;
use crate::render::camera::Camera;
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

/// An infinite plane `y = height` with a pattern of two colours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ground {
    pub height: f64,
    pub color_a: Vec3,
    pub color_b: Vec3,
    /// The size of a checker square, or of the grass's coarsest patches.
    pub checker: f64,
    pub pattern: Pattern,
    pub finish: Finish,
}

/// How a ground mixes its two colours.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pattern {
    /// Squares of `checker` units, alternating.
    Checker,
    /// Patches at three scales (value noise), blended: a lawn.
    Grass,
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
        match self.pattern {
            Pattern::Checker => {
                let c = (p.x / self.checker).floor() + (p.z / self.checker).floor();
                if c.rem_euclid(2.0) == 0.0 {
                    self.color_a
                } else {
                    self.color_b
                }
            }
            Pattern::Grass => {
                let (x, z) = (p.x / self.checker, p.z / self.checker);
                let w = 0.5 * value_noise(x, z)
                    + 0.3 * value_noise(4.1 * x + 17.0, 4.1 * z)
                    + 0.2 * value_noise(23.0 * x, 23.0 * z + 5.0);
                self.color_a.lerp(self.color_b, w as f32)
            }
        }
    }
}

/// Smooth value noise in [0, 1]: hashed values at integer points, blended with a smoothstep.
fn value_noise(x: f64, z: f64) -> f64 {
    let (xi, zi) = (x.floor(), z.floor());
    let (fx, fz) = (x - xi, z - zi);
    let at = |i: f64, k: f64| {
        let h = nlcsg_lang::vocab::mix64(
            (i as i64 as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ (k as i64 as u64),
        );
        (h >> 11) as f64 / (1u64 << 53) as f64
    };
    let s = |t: f64| t * t * (3.0 - 2.0 * t);
    let (sx, sz) = (s(fx), s(fz));
    let a = at(xi, zi) + (at(xi + 1.0, zi) - at(xi, zi)) * sx;
    let b = at(xi, zi + 1.0) + (at(xi + 1.0, zi + 1.0) - at(xi, zi + 1.0)) * sx;
    a + (b - a) * sz
}

fn vec3(v: [f64; 3]) -> Vec3 {
    Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

impl Scene {
    /// A key light with shadows, a softer fill from the other side, a blue sky and a checkered
    /// floor at `floor`: what a scene block does not say otherwise.
    pub fn studio(camera: Camera, floor: f64) -> Scene {
        Scene {
            camera,
            lights: vec![
                Light::Point {
                    position: DVec3::new(-4.0, 7.0, 5.0),
                    color: Vec3::splat(0.85),
                },
                Light::Directional {
                    direction: DVec3::new(4.0, 3.0, 1.0),
                    color: Vec3::new(0.25, 0.27, 0.32),
                },
            ],
            ambient: Vec3::new(0.9, 0.95, 1.0),
            sky: Sky {
                horizon: Vec3::new(0.75, 0.82, 0.92),
                zenith: Vec3::new(0.22, 0.38, 0.68),
            },
            ground: Some(Ground::checker(floor)),
        }
    }

    /// A studio scene whose camera frames `bounds` (from the front, a little above, the whole
    /// box in view) with the floor under it: for a model whose file says nothing.
    pub fn framing(bounds: &crate::geometry::bounds::Aabb) -> Scene {
        let (lo, hi) = if bounds.min.is_finite() && bounds.max.is_finite() {
            (bounds.min, bounds.max)
        } else {
            (DVec3::splat(-1.0), DVec3::splat(1.0))
        };
        let centre = (lo + hi) / 2.0;
        let radius = ((hi - lo).length() / 2.0).max(1e-6);
        let fov: f64 = 40.0;
        let distance = radius / (fov.to_radians() / 2.0).sin() * 1.1;
        let dir = DVec3::new(0.55, 0.35, 1.0).normalize();
        Scene::studio(
            Camera {
                position: centre + dir * distance,
                look_at: centre,
                up: DVec3::Y,
                fov_degrees: fov,
            },
            lo.y,
        )
    }

    /// This scene with what a model file's `scene { … }` block says put over it.
    pub fn with(mut self, s: &nlcsg_lang::ir::Scene) -> Scene {
        use nlcsg_lang::ir;
        if let Some(p) = s.camera {
            self.camera.position = DVec3::from_array(p);
        }
        if let Some(p) = s.look_at {
            self.camera.look_at = DVec3::from_array(p);
        }
        if let Some(u) = s.up {
            self.camera.up = DVec3::from_array(u);
        }
        if let Some(f) = s.fov {
            self.camera.fov_degrees = f;
        }
        if !s.lights.is_empty() {
            self.lights = s
                .lights
                .iter()
                .map(|l| match *l {
                    ir::Light::Point { position, color } => Light::Point {
                        position: DVec3::from_array(position),
                        color: vec3(color),
                    },
                    ir::Light::Directional { direction, color } => Light::Directional {
                        direction: DVec3::from_array(direction),
                        color: vec3(color),
                    },
                })
                .collect();
        }
        if let Some(a) = s.ambient {
            self.ambient = vec3(a);
        }
        if let Some((h, z)) = s.sky {
            self.sky = Sky {
                horizon: vec3(h),
                zenith: vec3(z),
            };
        }
        match s.ground {
            None => {}
            Some(ir::Ground::None) => self.ground = None,
            Some(ir::Ground::Studio { height }) => self.ground = Some(Ground::checker(height)),
            Some(ir::Ground::Plain { height, color }) => {
                // Matte: sand or earth, not a studio floor.
                self.ground = Some(Ground {
                    color_a: vec3(color),
                    color_b: vec3(color),
                    finish: Finish {
                        reflection: 0.0,
                        ..Ground::checker(height).finish
                    },
                    ..Ground::checker(height)
                })
            }
            Some(ir::Ground::Checker { height, a, b, size }) => {
                self.ground = Some(Ground {
                    color_a: vec3(a),
                    color_b: vec3(b),
                    checker: size,
                    ..Ground::checker(height)
                })
            }
            Some(ir::Ground::Grass { height }) => self.ground = Some(Ground::grass(height)),
        }
        if let (Some(g), Some(r)) = (self.ground.as_mut(), s.ground_reflection) {
            g.finish.reflection = r as f32;
        }
        self
    }
}

impl Ground {
    /// A lawn at `height`: patches of two greens, matte.
    pub fn grass(height: f64) -> Ground {
        Ground {
            height,
            color_a: Vec3::new(0.10, 0.26, 0.05),
            color_b: Vec3::new(0.30, 0.45, 0.12),
            checker: 3.0,
            pattern: Pattern::Grass,
            finish: Finish {
                ambient: 0.2,
                diffuse: 0.8,
                specular: 0.0,
                shininess: 1.0,
                reflection: 0.0,
            },
        }
    }

    /// The studio's grey checkered floor at `height`, slightly reflective.
    pub fn checker(height: f64) -> Ground {
        Ground {
            height,
            color_a: Vec3::new(0.62, 0.60, 0.56),
            color_b: Vec3::new(0.42, 0.40, 0.38),
            checker: 1.0,
            pattern: Pattern::Checker,
            finish: Finish {
                ambient: 0.15,
                diffuse: 0.8,
                specular: 0.0,
                shininess: 1.0,
                reflection: 0.08,
            },
        }
    }
}
