//! Whitted-style shading: ambient + diffuse + Phong specular from each light with
//! hard shadows (an any-hit `occluded` query), optional mirror reflection, sky and ground.

use crate::geometry::material::Shade;
use crate::geometry::ray::Ray;
use crate::render::scene::{Light, Scene};
use crate::trace::model::{Model, Scratch};
use glam::{DVec3, Vec3};

/// How far secondary rays start off the surface: relative to the hit point's magnitude, far
/// above the ~1e-15 relative error of a hit and far below the 2^-14 features of deep fractals.
pub fn ray_offset(p: DVec3) -> f64 {
    1e-8 * (1.0 + p.abs().max_element())
}

/// What a camera ray sees first: the model or the ground.
pub enum Seen {
    Nothing,
    Model {
        t: f64,
        normal: DVec3,
        shade: Shade,
        /// How far the hit may be from the true surface (world units).
        error: f64,
    },
    Ground {
        t: f64,
    },
}

pub fn first_seen<M: Model + ?Sized>(
    model: &M,
    scene: &Scene,
    ray: &Ray,
    t_min: f64,
    cx: &mut Scratch,
) -> Seen {
    let hit = model.intersect(ray, t_min, f64::INFINITY, cx);
    let t_far = hit.map_or(f64::INFINITY, |h| h.t);
    if let Some(t) = scene
        .ground
        .as_ref()
        .and_then(|g| g.hit(ray.origin, ray.dir, t_min, t_far))
    {
        return Seen::Ground { t };
    }
    match hit {
        Some(h) => Seen::Model {
            t: h.t,
            normal: h.normal,
            shade: h.shade,
            error: h.error,
        },
        None => Seen::Nothing,
    }
}

/// The colour seen along `ray` (linear RGB), following mirror reflections up to `bounces`.
pub fn radiance<M: Model + ?Sized>(
    model: &M,
    scene: &Scene,
    ray: &Ray,
    bounces: u32,
    cx: &mut Scratch,
) -> Vec3 {
    let (t, normal, shade, error) = match first_seen(model, scene, ray, 0.0, cx) {
        Seen::Nothing => return scene.sky.color(ray.dir),
        Seen::Model {
            t,
            normal,
            shade,
            error,
        } => (t, normal, shade, error),
        Seen::Ground { t } => {
            let g = scene.ground.as_ref().expect("a ground hit has a ground");
            let color = g.color_at(ray.at(t));
            (
                t,
                DVec3::Y,
                Shade {
                    color,
                    finish: g.finish,
                },
                0.0,
            )
        }
    };
    let p = ray.at(t);
    let view = ray.dir.normalize();
    let mut n = normal.normalize();
    if !n.is_finite() {
        n = -view;
    }
    if n.dot(view) > 0.0 {
        n = -n;
    }
    let f = shade.finish;
    // Outside the true surface: past the hit's own error (curved rays), twice over.
    let off = ray_offset(p).max(2.0 * error);
    let origin = p + n * off;
    let mut c = scene.ambient * shade.color * f.ambient;
    for light in &scene.lights {
        let (to_light, dist, color) = match *light {
            Light::Point { position, color } => {
                let d = position - origin;
                (d.normalize(), d.length(), color)
            }
            Light::Directional { direction, color } => {
                (direction.normalize(), f64::INFINITY, color)
            }
        };
        let cos = n.dot(to_light);
        if cos <= 0.0 {
            continue;
        }
        let shadow = Ray::new(origin, to_light);
        let seen = cx.footprint;
        cx.footprint = seen.shadow(t, dist);
        let occluded = model.occluded(&shadow, 0.0, dist, cx);
        cx.footprint = seen;
        if occluded {
            continue;
        }
        c += color * shade.color * (f.diffuse * cos as f32);
        if f.specular > 0.0 {
            let r = (n * 2.0 * cos - to_light).normalize();
            let s = r.dot(-view).max(0.0);
            c += color * (f.specular * (s as f32).powf(f.shininess));
        }
    }
    if f.reflection > 0.0 && bounces > 0 {
        let r = view - n * 2.0 * view.dot(n);
        let reflected = Ray::new(origin, r);
        let seen = cx.footprint;
        cx.footprint = seen.reflected(t);
        let mirrored = radiance(model, scene, &reflected, bounces - 1, cx);
        cx.footprint = seen;
        c = c * (1.0 - f.reflection) + mirrored * f.reflection;
    }
    c
}
