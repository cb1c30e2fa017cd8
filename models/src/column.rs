//! Columns under a single nonlinear T-node each: a fluted column twisted about its axis (a
//! Solomonic column) and a ringed column bent along its height. Base and capital stay straight:
//! they are outside the T-node.

use nlcsg_macro::pl_system;
use nlcsg_runtime::camera::Camera;
use nlcsg_runtime::glam::DVec3;
use nlcsg_runtime::scene::Scene;

pl_system! {
    #[runtime = ::nlcsg_runtime]
    /// A fluted column twisted about its axis.
    pub system TwistedColumn {
        // Twist rate, radians per unit of height (the shaft is 3 high).
        param twist = 1.2;
        root marble;

        node marble = material {
            color: (0.82, 0.78, 0.70),
            ambient: 0.12, diffuse: 0.75, specular: 0.45, shininess: 40,
        } -> union {
            box(-0.5, 0, -0.5, 0.5, 0.25, 0.5),
            box(-0.5, 3.25, -0.5, 0.5, 3.5, 0.5),
            transform [translate(0, 0.25, 0), twist(y: twist * y)] -> shaft,
        };
        node shaft = difference {
            box(-0.3, 0, -0.3, 0.3, 3, 0.3),
            transform [translate(0.3, 0, 0)] -> cylinder(-0.1, 3.1, 0.1),
            transform [translate(-0.3, 0, 0)] -> cylinder(-0.1, 3.1, 0.1),
            transform [translate(0, 0, 0.3)] -> cylinder(-0.1, 3.1, 0.1),
            transform [translate(0, 0, -0.3)] -> cylinder(-0.1, 3.1, 0.1),
        };
    }
}

pl_system! {
    #[runtime = ::nlcsg_runtime]
    /// A ringed column bent along its height.
    pub system BentColumn {
        // Bend rate, radians per unit of height (the shaft is 3 high).
        param bend = 0.3;
        root marble;

        node marble = material {
            color: (0.70, 0.76, 0.82),
            ambient: 0.12, diffuse: 0.75, specular: 0.45, shininess: 40,
        } -> union {
            box(-0.5, 0, -0.5, 0.5, 0.25, 0.5),
            transform [translate(0, 0.25, 0), bend(y, rate: bend, centre: 0, region: (0, 3))] -> shaft,
        };
        node shaft = union {
            cylinder(0, 3, 0.25),
            transform [translate(0, 0.5, 0)] -> torus(0.25, 0.06),
            transform [translate(0, 1, 0)] -> torus(0.25, 0.06),
            transform [translate(0, 1.5, 0)] -> torus(0.25, 0.06),
            transform [translate(0, 2, 0)] -> torus(0.25, 0.06),
            transform [translate(0, 2.5, 0)] -> torus(0.25, 0.06),
            transform [translate(0, 3, 0)] -> sphere(0.3),
        };
    }
}

fn column_scene(look_at: DVec3) -> Scene {
    super::studio::studio(
        Camera {
            position: DVec3::new(4.4, 3.0, 6.8),
            look_at,
            up: DVec3::Y,
            fov_degrees: 40.0,
        },
        0.0,
    )
}

pub fn twisted_scene() -> Scene {
    column_scene(DVec3::new(0.0, 1.7, 0.0))
}

pub fn bent_scene() -> Scene {
    column_scene(DVec3::new(-0.6, 1.6, 0.0))
}
