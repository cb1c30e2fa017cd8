//! Axis-aligned bounding boxes (paper §5.1): they let a ray skip whole subgraphs.

use crate::geometry::ray::Ray;
use glam::{DAffine3, DVec3};

/// What a slab test ([`Aabb::hit`]) reads of a ray: a [`Ray`], or a leaner line that carries
/// no more (a tube query's chord).
pub trait SlabRay {
    fn origin(&self) -> DVec3;
    /// `1 / dir`, component-wise.
    fn inv_dir(&self) -> DVec3;
    /// How much a box grows for it (0 but for coarse chords of curved rays).
    fn radius(&self) -> f64;
}

impl SlabRay for Ray {
    #[inline(always)]
    fn origin(&self) -> DVec3 {
        self.origin
    }
    #[inline(always)]
    fn inv_dir(&self) -> DVec3 {
        self.inv_dir
    }
    #[inline(always)]
    fn radius(&self) -> f64 {
        self.radius
    }
}

/// An axis-aligned box; empty when any `min > max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: DVec3,
    pub max: DVec3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };
    /// The box that bounds nothing in particular: used where no finite box is known.
    pub const EVERYTHING: Aabb = Aabb {
        min: DVec3::splat(f64::NEG_INFINITY),
        max: DVec3::splat(f64::INFINITY),
    };

    pub fn new(min: DVec3, max: DVec3) -> Aabb {
        Aabb { min, max }
    }

    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }

    pub fn is_finite(&self) -> bool {
        self.min.is_finite() && self.max.is_finite()
    }

    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb::new(self.min.min(other.min), self.max.max(other.max))
    }

    pub fn intersection(&self, other: &Aabb) -> Aabb {
        let b = Aabb::new(self.min.max(other.min), self.max.min(other.max));
        if b.is_empty() {
            Aabb::EMPTY
        } else {
            b
        }
    }

    pub fn include(&mut self, p: DVec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// Grown by `d` on every side.
    pub fn expanded(&self, d: f64) -> Aabb {
        if self.is_empty() {
            *self
        } else {
            Aabb::new(self.min - DVec3::splat(d), self.max + DVec3::splat(d))
        }
    }

    pub fn corner(&self, i: usize) -> DVec3 {
        DVec3::new(
            if i & 1 == 0 { self.min.x } else { self.max.x },
            if i & 2 == 0 { self.min.y } else { self.max.y },
            if i & 4 == 0 { self.min.z } else { self.max.z },
        )
    }

    /// The box of this box's image under an affine map (exact for the box's 8 corners, which is
    /// exact for the image of the box, computed with Arvo's per-axis method).
    pub fn transformed(&self, m: &DAffine3) -> Aabb {
        if self.is_empty() {
            return *self;
        }
        if !self.is_finite() {
            return Aabb::EVERYTHING;
        }
        let mut min = m.translation;
        let mut max = m.translation;
        let cols = [m.matrix3.x_axis, m.matrix3.y_axis, m.matrix3.z_axis];
        for (j, col) in cols.iter().enumerate() {
            let a = *col * self.min[j];
            let b = *col * self.max[j];
            min += a.min(b);
            max += a.max(b);
        }
        Aabb::new(min, max)
    }

    /// Slab test: the parameter interval `[t0, t1]` of `ray` inside the box (grown by the ray's
    /// radius, 0 but for coarse chords of curved rays), clipped to `[t_min, t_max]`, or `None`
    /// when the ray misses it there.
    #[inline]
    pub fn hit(&self, ray: &impl SlabRay, t_min: f64, t_max: f64) -> Option<(f64, f64)> {
        let mut t0 = t_min;
        let mut t1 = t_max;
        // A coarse chord of a curved ray stands for a tube: the box grows by its radius.
        let (origin, inv_dir, r) = (ray.origin(), ray.inv_dir(), ray.radius());
        for a in 0..3 {
            let inv = inv_dir[a];
            let mut near = (self.min[a] - r - origin[a]) * inv;
            let mut far = (self.max[a] + r - origin[a]) * inv;
            if near > far {
                std::mem::swap(&mut near, &mut far);
            }
            // NaN (0 * inf: origin on a slab plane of a parallel ray) leaves the bound as is.
            if near > t0 {
                t0 = near;
            }
            if far < t1 {
                t1 = far;
            }
            if t0 > t1 {
                return None;
            }
        }
        Some((t0, t1))
    }

    /// The length of the box's diagonal (0 for a point, NaN or infinite for empty or unbounded
    /// boxes).
    pub fn diagonal(&self) -> f64 {
        (self.max - self.min).length()
    }

    /// Centre and half-diagonal length: the bounding sphere of the box.
    pub fn bounding_sphere(&self) -> (DVec3, f64) {
        let c = (self.min + self.max) * 0.5;
        (c, (self.max - c).length())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transformed_box_contains_transformed_corners() {
        let b = Aabb::new(DVec3::new(-1.0, 0.0, 2.0), DVec3::new(1.0, 3.0, 2.5));
        let m = DAffine3::from_translation(DVec3::new(0.3, -2.0, 1.0))
            * DAffine3::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7)
            * DAffine3::from_scale(DVec3::new(2.0, 0.5, -1.0));
        let t = b.transformed(&m);
        for i in 0..8 {
            let p = m.transform_point3(b.corner(i));
            assert!(t.expanded(1e-12).contains(p), "{p} not in {t:?}");
        }
    }

    #[test]
    fn slab_test_hits_and_misses() {
        let b = Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0));
        let r = Ray::new(DVec3::new(0.0, 0.0, -5.0), DVec3::new(0.0, 0.0, 2.0));
        let (t0, t1) = b.hit(&r, 0.0, f64::INFINITY).unwrap();
        assert!((t0 - 2.0).abs() < 1e-12 && (t1 - 3.0).abs() < 1e-12);
        let miss = Ray::new(DVec3::new(2.0, 0.0, -5.0), DVec3::new(0.0, 0.0, 1.0));
        assert!(b.hit(&miss, 0.0, f64::INFINITY).is_none());
        // Parallel ray exactly on a face plane: counts as touching, never NaN.
        let on = Ray::new(DVec3::new(1.0, 0.0, -5.0), DVec3::new(0.0, 0.0, 1.0));
        assert!(b.hit(&on, 0.0, f64::INFINITY).is_some());
    }
}
