//! The lighting and ground the built-in models share.

use nlcsg_runtime::camera::Camera;
use nlcsg_runtime::glam::{DVec3, Vec3};
use nlcsg_runtime::material::Finish;
use nlcsg_runtime::scene::{Ground, Light, Scene, Sky};

/// A key light with shadows, a softer fill from the other side, a blue sky and a checkered
/// floor at `floor`.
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
        ground: Some(Ground {
            height: floor,
            color_a: Vec3::new(0.62, 0.60, 0.56),
            color_b: Vec3::new(0.42, 0.40, 0.38),
            checker: 1.0,
            finish: Finish {
                ambient: 0.15,
                diffuse: 0.8,
                specular: 0.0,
                shininess: 1.0,
                reflection: 0.08,
            },
        }),
    }
}
