//! Rays (paper §4): a ray is transformed down the graph, never the objects.
//!
//! The direction is kept unnormalized when a ray is mapped down an affine T-node, so the ray
//! parameter `t` means the same world distance fraction at every level of the graph (as pbrt
//! does). Every `t` in this crate is a world `t` of the camera or shadow ray.

use glam::{DMat3, DVec3};

/// No curve context: the ray is what it says it is.
pub const NO_CONTEXT: u32 = u32::MAX;

/// A straight ray `origin + t * dir`, with the reciprocal direction cached for slab tests.
///
/// Below a curved T-node a ray may be the chord of a coarse segment of the curve
/// (`trace::curved`): then `context` names the curve it stands for (in
/// `trace::model::Scratch::contexts`), `radius` bounds how far the curve is from the ray at
/// every `t` (boxes are tested grown by it), and `frame` is the linear map from the curve's
/// frame into this one, which affine T-nodes compose. A nested curved T-node evaluates the
/// true curve through them instead of the chord.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: DVec3,
    pub dir: DVec3,
    /// `1 / dir`, component-wise (infinite where a component is 0).
    pub inv_dir: DVec3,
    pub radius: f64,
    pub context: u32,
    pub frame: DMat3,
}

impl Ray {
    pub fn new(origin: DVec3, dir: DVec3) -> Ray {
        Ray {
            origin,
            dir,
            inv_dir: DVec3::ONE / dir,
            radius: 0.0,
            context: NO_CONTEXT,
            frame: DMat3::IDENTITY,
        }
    }

    /// The point at parameter `t`.
    #[inline]
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + self.dir * t
    }
}
