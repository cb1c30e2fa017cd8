//! T-nodes' transforms (paper §2, §4): the list `[f1, …, fm]` of a T-node is the map
//! `f1 ∘ … ∘ fm` from the child's local frame to the parent's (`fm` acts on the child first),
//! fused into one map. Affine lists fuse into one matrix; a list with nonlinear maps (taper,
//! twist, bend) is a warp (`crate::warp`), its affine and nonlinear parts in order.

use crate::expr::{Env, Expr};
use crate::geometry::ray::Ray;
use glam::{DAffine3, DMat3, DVec3};
use std::fmt;

/// A transform of the language (its vocabulary is written once, in `nlcsg_lang::ir`), or a
/// constant affine map that folding wrote.
pub use nlcsg_lang::ir::TOp;
/// A coordinate axis, for nonlinear transforms.
pub use nlcsg_lang::vocab::Axis;

/// An affine transform with its arguments evaluated: what both the interpreter and compiled
/// code fuse, with the same arithmetic, so both give the same bits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OpValue {
    Translate(DVec3),
    Scale(DVec3),
    Rotate { axis: DVec3, degrees: f64 },
    Matrix(DAffine3),
}

impl OpValue {
    /// The map `parent_from_local` of this transform.
    #[inline]
    pub fn matrix(&self) -> DAffine3 {
        match *self {
            OpValue::Translate(v) => DAffine3::from_translation(v),
            OpValue::Scale(v) => DAffine3::from_scale(v),
            OpValue::Rotate { axis, degrees } => {
                // A zero axis leaves `axis / len` NaN, which `AffineMap::new` rejects by name.
                DAffine3::from_axis_angle(axis / axis.length(), degrees.to_radians())
            }
            OpValue::Matrix(m) => m,
        }
    }
}

/// Why a transform list cannot be used.
#[derive(Clone, Debug, PartialEq)]
pub struct TransformError(pub String);

impl fmt::Display for TransformError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

fn vec3(e: &[Expr; 3], env: &Env) -> DVec3 {
    DVec3::new(e[0].eval(env), e[1].eval(env), e[2].eval(env))
}

/// The evaluated arguments of an affine transform (`None` for a nonlinear one).
pub fn op_value(op: &TOp, env: &Env) -> Option<OpValue> {
    Some(match op {
        TOp::Translate(v) => OpValue::Translate(vec3(v, env)),
        TOp::Scale(v) => OpValue::Scale(vec3(v, env)),
        TOp::Rotate { axis, degrees } => OpValue::Rotate {
            axis: vec3(axis, env),
            degrees: degrees.eval(env),
        },
        TOp::Matrix(m) => OpValue::Matrix(DAffine3::from_cols_array(m)),
        // Nonlinear: no value as a map.
        _ => return None,
    })
}

/// A fused affine map, both ways, computed once. Normals go to the parent by the inverse
/// transpose of the linear part (`N = cof(J) n` up to the positive factor `|det J|`; normals
/// are normalized at the end): the transpose of `local_from_parent`'s, so it is not stored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AffineMap {
    pub parent_from_local: DAffine3,
    pub local_from_parent: DAffine3,
}

impl AffineMap {
    pub const IDENTITY: AffineMap = AffineMap {
        parent_from_local: DAffine3::IDENTITY,
        local_from_parent: DAffine3::IDENTITY,
    };

    /// Checks that the map is finite and invertible.
    pub fn new(parent_from_local: DAffine3) -> Result<AffineMap, TransformError> {
        if !parent_from_local.is_finite() {
            return Err(TransformError(
                "the transform is not finite (a NaN or infinite argument, or a zero rotation axis)"
                    .into(),
            ));
        }
        let m = parent_from_local.matrix3;
        let det = m.determinant();
        // Relative to the scale of the matrix, so that deep fractal levels (2^-40) stay legal.
        let scale = m.x_axis.length() * m.y_axis.length() * m.z_axis.length();
        if !(scale.is_finite() && det.is_finite()) {
            return Err(TransformError(
                "the transform stretches too far to compute with (a scale factor so large that \
                 its volume overflows f64)"
                    .into(),
            ));
        }
        if det.abs() <= 1e-12 * scale || scale == 0.0 {
            return Err(TransformError(
                "the transform is singular (a scale factor of 0?)".into(),
            ));
        }
        Ok(AffineMap {
            parent_from_local,
            local_from_parent: parent_from_local.inverse(),
        })
    }

    /// Fuses an affine list: `[f1, …, fm]` is `f1 ∘ … ∘ fm`.
    pub fn fuse(ops: &[TOp], env: &Env) -> Result<AffineMap, TransformError> {
        let mut m = DAffine3::IDENTITY;
        for op in ops {
            match op_value(op, env) {
                Some(v) => m *= v.matrix(),
                None => {
                    return Err(TransformError(format!(
                        "{} is a nonlinear transform, not an affine map",
                        op.name()
                    )))
                }
            }
        }
        AffineMap::new(m)
    }

    /// Fuses the affine ops of a list, leaving out its nonlinear ones (for a list whose
    /// nonlinear part is the identity at the parameter values at hand).
    pub fn fuse_affine_part(ops: &[TOp], env: &Env) -> Result<AffineMap, TransformError> {
        let mut m = DAffine3::IDENTITY;
        for v in ops.iter().filter_map(|op| op_value(op, env)) {
            m *= v.matrix();
        }
        AffineMap::new(m)
    }

    /// Fuses evaluated transforms, as [`AffineMap::fuse`] does (compiled code calls this).
    #[inline]
    pub fn fuse_values(ops: &[OpValue]) -> Result<AffineMap, TransformError> {
        let mut m = DAffine3::IDENTITY;
        for v in ops {
            m *= v.matrix();
        }
        AffineMap::new(m)
    }

    /// The ray in the child's frame; the direction is not normalized, so `t` is unchanged.
    #[inline]
    pub fn ray_to_local(&self, ray: &Ray) -> Ray {
        ray_to_local(&self.local_from_parent, ray)
    }

    /// How much the map into the parent's frame stretches lengths, on average over directions
    /// (the root mean square of its linear part's column lengths: exact for uniform scalings).
    #[inline]
    pub fn parent_stretch(&self) -> f64 {
        let m = self.parent_from_local.matrix3;
        ((m.x_axis.length_squared() + m.y_axis.length_squared() + m.z_axis.length_squared()) / 3.0)
            .sqrt()
    }

    /// An upper bound of how much the map into the child's frame stretches lengths (its
    /// spectral norm, bounded by `sqrt(|A|_1 |A|_inf)`; exact for scalings): a tube of radius
    /// `r` around a parent ray lies within radius `r * local_stretch()` of the local ray.
    #[inline]
    pub fn local_stretch(&self) -> f64 {
        local_stretch(&self.local_from_parent)
    }

    #[inline]
    pub fn normal_to_parent(&self, n: DVec3) -> DVec3 {
        normal_to_parent(&self.local_from_parent, n)
    }
}

// What tracing needs of an affine map is its parent → child half alone: rays go down with it,
// and normals come back up with its transpose (the inverse transpose of the other half's
// linear part). The bounds cache and the fixed maps keep only that half; the other is for
// boxes, computed while the cache is filled.

/// The ray in the frame of `local_from_parent`'s child; the direction is not normalized, so
/// `t` is unchanged.
#[inline]
pub fn ray_to_local(local_from_parent: &DAffine3, ray: &Ray) -> Ray {
    let mut local = Ray::new(
        local_from_parent.transform_point3(ray.origin),
        local_from_parent.transform_vector3(ray.dir),
    );
    if ray.context != crate::geometry::ray::NO_CONTEXT {
        local.context = ray.context;
        local.frame = local_from_parent.matrix3 * ray.frame;
        local.radius = ray.radius * local_stretch(local_from_parent);
    }
    local
}

/// A normal of the child's frame in the parent's (not normalized).
#[inline]
pub fn normal_to_parent(local_from_parent: &DAffine3, n: DVec3) -> DVec3 {
    local_from_parent.matrix3.transpose() * n
}

/// An upper bound of how much `local_from_parent` stretches lengths (its spectral norm,
/// bounded by `sqrt(|A|_1 |A|_inf)`; exact for scalings): a tube of radius `r` around a parent
/// ray lies within radius `r * local_stretch()` of the local ray.
#[inline]
pub fn local_stretch(local_from_parent: &DAffine3) -> f64 {
    let m = local_from_parent.matrix3;
    let cols = [m.x_axis.abs(), m.y_axis.abs(), m.z_axis.abs()];
    let one = cols[0]
        .element_sum()
        .max(cols[1].element_sum())
        .max(cols[2].element_sum());
    let inf = (cols[0] + cols[1] + cols[2]).max_element();
    (one * inf).sqrt()
}

/// What a tube query asks of an affine map besides the map: how much it stretches lengths
/// ([`local_stretch`]) and whether it only scales and translates ([`is_axis_aligned`]).
/// Computed once for a T-node's constant map (`Prepared` keeps them beside it).
#[derive(Clone, Copy, Debug)]
pub struct MapFacts {
    pub stretch: f64,
    pub axis_aligned: bool,
}

impl MapFacts {
    #[inline]
    pub fn of(local_from_parent: &DAffine3) -> MapFacts {
        MapFacts {
            stretch: local_stretch(local_from_parent),
            axis_aligned: is_axis_aligned(local_from_parent),
        }
    }
}

/// Whether a map only scales and translates: a child's box is then exactly the image of the
/// T-node's, so a tube that met one meets the other.
#[inline]
pub fn is_axis_aligned(m: &DAffine3) -> bool {
    let a = m.matrix3;
    a.x_axis.y == 0.0
        && a.x_axis.z == 0.0
        && a.y_axis.x == 0.0
        && a.y_axis.z == 0.0
        && a.z_axis.x == 0.0
        && a.z_axis.y == 0.0
}

/// Whether an affine map's matrix keeps `axis` apart from the other two: nothing of the axis
/// coordinate goes into the others, nor of them into it.
pub fn keeps_axis(m: &DMat3, axis: usize) -> bool {
    (0..3)
        .filter(|&j| j != axis)
        .all(|j| m.col(axis)[j] == 0.0 && m.col(j)[axis] == 0.0)
}

/// The axes (bit `a` for axis `a`) an affine map keeps (see [`keeps_axis`]).
pub fn kept_axes(m: &DMat3) -> u8 {
    (0..3)
        .filter(|&a| keeps_axis(m, a))
        .fold(0, |bits, a| bits | 1 << a)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env() -> Env<'static> {
        Env::empty()
    }

    fn c(x: f64) -> Expr {
        Expr::Num(x)
    }

    #[test]
    fn list_is_composed_right_to_left() {
        // [translate(1,0,0), scale(2)]: scale first, then translate.
        let ops = [
            TOp::Translate([c(1.0), c(0.0), c(0.0)]),
            TOp::Scale([c(2.0), c(2.0), c(2.0)]),
        ];
        let m = AffineMap::fuse(&ops, &env()).unwrap();
        let p = m
            .parent_from_local
            .transform_point3(DVec3::new(1.0, 1.0, 1.0));
        assert_eq!(p, DVec3::new(3.0, 2.0, 2.0));
    }

    #[test]
    fn ray_parameter_is_preserved_and_normals_stay_perpendicular() {
        let ops = [
            TOp::Rotate {
                axis: [c(1.0), c(1.0), c(0.0)],
                degrees: c(33.0),
            },
            TOp::Scale([c(0.5), c(2.0), c(1.5)]),
            TOp::Translate([c(0.2), c(-1.0), c(3.0)]),
        ];
        let m = AffineMap::fuse(&ops, &env()).unwrap();
        let ray = Ray::new(DVec3::new(1.0, 2.0, -3.0), DVec3::new(0.3, -0.2, 1.0));
        let local = m.ray_to_local(&ray);
        for t in [0.0, 0.7, 2.5] {
            let back = m.parent_from_local.transform_point3(local.at(t));
            assert!((back - ray.at(t)).length() < 1e-12);
        }
        // A local tangent plane maps to a parent plane perpendicular to the mapped normal.
        let n = DVec3::new(0.2, 0.9, -0.4);
        let t = n.cross(DVec3::X);
        let big_n = m.normal_to_parent(n);
        let big_t = m.parent_from_local.transform_vector3(t);
        assert!(big_n.dot(big_t).abs() < 1e-12);
    }

    #[test]
    fn singular_and_nan_maps_are_rejected() {
        let zero = [TOp::Scale([c(1.0), c(0.0), c(1.0)])];
        assert!(AffineMap::fuse(&zero, &env()).is_err());
        let nan = [TOp::Translate([c(f64::NAN), c(0.0), c(1.0)])];
        assert!(AffineMap::fuse(&nan, &env()).is_err());
        let axis = [TOp::Rotate {
            axis: [c(0.0), c(0.0), c(0.0)],
            degrees: c(10.0),
        }];
        assert!(AffineMap::fuse(&axis, &env()).is_err());
        // Deep fractal scales are fine.
        let tiny = [TOp::Scale([c(1e-12), c(1e-12), c(1e-12)])];
        assert!(AffineMap::fuse(&tiny, &env()).is_ok());
        // A huge scale is too large, not singular (it was called "a scale factor of 0?").
        let huge = [TOp::Scale([c(1e308), c(1e308), c(1e308)])];
        let e = AffineMap::fuse(&huge, &env()).unwrap_err().0;
        assert!(e.contains("too far") && !e.contains("singular"), "{e}");
    }
}
