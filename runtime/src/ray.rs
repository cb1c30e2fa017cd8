//! Rays (paper §4): a ray is transformed down the graph, never the objects.
//!
//! The direction is kept unnormalized when a ray is mapped down an affine T-node, so the ray
//! parameter `t` means the same world distance fraction at every level of the graph (as pbrt
//! does). Every `t` in this crate is a world `t` of the camera or shadow ray.

use glam::DVec3;

/// A straight ray `origin + t * dir`, with the reciprocal direction cached for slab tests.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: DVec3,
    pub dir: DVec3,
    /// `1 / dir`, component-wise (infinite where a component is 0).
    pub inv_dir: DVec3,
}

impl Ray {
    pub fn new(origin: DVec3, dir: DVec3) -> Ray {
        Ray {
            origin,
            dir,
            inv_dir: DVec3::ONE / dir,
        }
    }

    /// The point at parameter `t`.
    #[inline]
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + self.dir * t
    }
}
