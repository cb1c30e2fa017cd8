//! Level of detail: an instance too small to see ends its recursion. Each ray carries its
//! footprint, the width a pixel covers at each distance along it (a cone from the camera,
//! continued by reflections, narrowed to the light by shadow rays). Where an S-node's instance
//! — the diagonal of its box — is smaller than `pixels` footprints at the distance where the
//! ray enters that box, the S-node takes its terminal branch (the branch with no path back to
//! it, found by `nlcsg_lang::cycles::terminal_branch`) instead of recursing: a Sierpinski
//! instance becomes its leaf sphere, a plant's deep twigs their end shape. A `detail { full }
//! else { coarse }` node is an S-node whose terminal branch is its `else`: small on screen,
//! a part of any model is what its author said it becomes (the palm's fronds, two strips).
//!
//! The footprint is per ray and the test per visit, so pictures stay the same for any number
//! of threads, and compiled code runs the same test as the interpreter (`traverse::lod_cut`).
//! With `pixels` 0 nothing changes: the test is not made.

use crate::error::{Error, Result};
use crate::graph::Graph;
use smallvec::SmallVec;

/// A ray's footprint: `width + spread · t` world units at parameter `t` (for the unit-length
/// directions the renderer casts, `t` is a distance), and the level of detail asked for.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Footprint {
    /// Instances smaller than this many footprints end their recursion; 0 turns level of
    /// detail off.
    pub pixels: f64,
    /// The footprint's width at `t = 0`, world units.
    pub width: f64,
    /// Its change per unit of `t` (negative where it narrows, towards a light).
    pub spread: f64,
}

impl Footprint {
    /// No level of detail.
    pub const OFF: Footprint = Footprint {
        pixels: 0.0,
        width: 0.0,
        spread: 0.0,
    };

    /// A camera ray's footprint: a pixel of `pixel_angle` (its width at unit distance) from a
    /// pinhole.
    pub fn camera(pixels: f64, pixel_angle: f64) -> Footprint {
        Footprint {
            pixels,
            width: 0.0,
            spread: pixel_angle,
        }
    }

    /// Whether level of detail is on.
    #[inline(always)]
    pub fn is_on(&self) -> bool {
        self.pixels > 0.0
    }

    /// The width at `t` (never negative).
    #[inline(always)]
    pub fn width_at(&self, t: f64) -> f64 {
        (self.width + self.spread * t).max(0.0)
    }

    /// The footprint of a ray leaving this one's hit at `t` towards a point light `distance`
    /// away: the patch seen at the hit, narrowing to the light (constant, for a light at
    /// infinity).
    pub fn shadow(&self, t: f64, distance: f64) -> Footprint {
        let width = self.width_at(t);
        let spread = if distance.is_finite() && distance > 0.0 {
            -width / distance
        } else {
            0.0
        };
        Footprint {
            pixels: self.pixels,
            width,
            spread,
        }
    }

    /// The footprint of a mirror reflection at this ray's hit at `t`: the cone goes on from
    /// the patch seen there, widening as fast as before (a flat mirror's; a curved mirror
    /// would widen it more, so this errs towards detail).
    pub fn reflected(&self, t: f64) -> Footprint {
        Footprint {
            pixels: self.pixels,
            width: self.width_at(t),
            spread: self.spread.abs(),
        }
    }

    /// Whether an instance whose box has diagonal `size` (world units) and is entered at `t`
    /// is smaller than `pixels` footprints.
    #[inline(always)]
    pub fn too_small(&self, size: f64, t: f64) -> bool {
        size < self.pixels * self.width_at(t.max(0.0))
    }
}

/// Checks a level of detail given by a user: a number of pixels, finite and not negative.
pub fn check_pixels(pixels: f64) -> Result<f64> {
    if pixels.is_finite() && pixels >= 0.0 {
        Ok(pixels)
    } else {
        Err(Error::setting("lod", format!(
            "level of detail: {pixels} is not a number of pixels (a finite number ≥ 0; 0 turns it off)"
        )))
    }
}

/// Per S-node that level of detail can end: the node, the node its recursion ends at (its
/// terminal branch), and for each branch (`else` last) whether it recurses (the graph's own
/// `lod_branches`).
pub(crate) fn recursion_ends(graph: &Graph) -> Vec<(usize, usize, SmallVec<[bool; 4]>)> {
    (0..graph.nodes.len())
        .filter_map(|k| {
            let (terminal, recursing) = graph.lod_branches(k)?;
            Some((k, terminal.index(), recursing.into_iter().collect()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn footprints_widen_from_the_camera_and_narrow_to_the_light() {
        let f = Footprint::camera(2.0, 0.01);
        assert_eq!(f.width_at(100.0), 1.0);
        assert!(f.too_small(1.9, 100.0) && !f.too_small(2.1, 100.0));
        let s = f.shadow(100.0, 50.0);
        assert_eq!(s.width_at(0.0), 1.0);
        assert!((s.width_at(25.0) - 0.5).abs() < 1e-12);
        assert_eq!(s.width_at(60.0), 0.0);
        let r = f.reflected(100.0);
        assert!((r.width_at(100.0) - 2.0).abs() < 1e-12);
        assert!(!Footprint::OFF.is_on() && !Footprint::OFF.too_small(0.0, 1.0));
    }

    #[test]
    fn bad_levels_of_detail_are_errors() {
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(check_pixels(bad).is_err(), "{bad}");
        }
        assert_eq!(check_pixels(0.0).unwrap(), 0.0);
    }
}
