//! The rigid parts of a bend: beyond its region a bend is a rigid motion (the rest of the
//! object follows the region's end, turned by the angle reached there), so where a straight
//! ray is beyond it, its inverse image is straight too. A ray through a T-node whose only
//! nonlinear stage is a bend is cut where it crosses into or out of the bend's region; the
//! pieces beyond it are traced straight with the equivalent affine map, and only the piece
//! inside is a curved ray.
//!
//! Where the inverse is rigid: [`Bend::inverse`](crate::warp::barr::Bend::inverse) measures a parent point's angle about the
//! bend axis and clamps it to the angles of the region's ends. Along a straight ray that angle
//! is `atan2(a, b)` of two coordinates linear in `t` (`Bend::sector_coords`), so it can only
//! cross an end's angle, or the branch cut, where one of three linear functions of `t` is 0.
//! The ray is cut there and each piece takes what the inverse does at its middle.
//!
//! That holds while the region turns by at most π. In the parent, each leg (the child beyond
//! an end, on its side of the bend axis) fills a quarter turn beside its end, and the region
//! the turn between: past π, the legs' quarters overlap (one another, and past 3π/2 the
//! region), and the inverse, which has one answer a point, hands part of one leg to the
//! other across its branch cut. Then the bent object is the union of its three pieces, each
//! traced on its own over the whole ray: the legs straight over the part of the ray in their
//! own half-space, the region curved where the inverse is inside it, and their hits combined
//! as a union's ([`Pieces::overlap`]).

use crate::geometry::ray::{Ray, NO_CONTEXT};
use crate::warp::{Stage, WarpView};
use glam::DAffine3;
use smallvec::SmallVec;

/// What the inverse of a warp does on a piece of a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Piece {
    /// It bends: the piece is a curved ray.
    Curved,
    /// It is this affine map (parent → child): the piece is a straight ray.
    Rigid(DAffine3),
}

/// The pieces of a ray through a bend, each over an interval of `t`.
pub(crate) struct Pieces {
    /// Front to back by where they start.
    pub(crate) list: SmallVec<[(f64, f64, Piece); 4]>,
    /// The pieces overlap (the region turns by more than π): each is a part of the object on
    /// its own, and the object is their union, so every piece is traced, and the nearest hit
    /// (the union of their spans) taken. Otherwise they follow each other, and the first hit
    /// met is the nearest.
    pub(crate) overlap: bool,
}

/// The pieces of a straight ray over `[t0, t1]` through `warp`, when the warp's only
/// nonlinear stage is a bend and some of the ray lies beyond the bend's region (or the region
/// turns by more than π); `None` otherwise (the whole interval is then one curved ray, as
/// without this). A ray that is a coarse chord standing for a curve above (it has a context
/// or a radius) is not straight.
// `!(t0 < t1)` is meant: it also refuses NaN.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub(crate) fn pieces(warp: &WarpView, ray: &Ray, t0: f64, t1: f64) -> Option<Pieces> {
    if ray.context != NO_CONTEXT || ray.radius != 0.0 || !(t0 < t1) || !t1.is_finite() {
        return None;
    }
    let stages = warp.stages;
    let mut bends = stages.iter().enumerate().filter_map(|(i, s)| match s {
        Stage::Bend(b) => Some((i, *b)),
        _ => None,
    });
    let (j, bend) = bends.next()?;
    if bends.next().is_some()
        || !stages
            .iter()
            .all(|s| matches!(s, Stage::Affine(_) | Stage::Bend(_)))
    {
        return None;
    }
    let (origin, dir) = warp.ray_into_stage(j, ray.origin, ray.dir);
    let (lo, hi) = bend.sector_angles();
    // (a, b) at t = 0 and their rates along the ray (both are affine in t).
    let (a0, b0) = bend.sector_coords(origin);
    let (da, db) = bend.sector_rates(dir);
    let at = |t: f64| (a0 + da * t, b0 + db * t);
    let (sh, ch) = bend.sector_half();
    // Where the angle may reach +half (a·cos − b·sin = 0), −half (a·cos + b·sin = 0), or the
    // branch cut (a = 0).
    let mut cuts: SmallVec<[f64; 5]> = SmallVec::new();
    for (f0, f1) in [
        (a0 * ch - b0 * sh, da * ch - db * sh),
        (a0 * ch + b0 * sh, da * ch + db * sh),
        (a0, da),
    ] {
        let t = -f0 / f1;
        if t > t0 && t < t1 {
            cuts.push(t);
        }
    }
    let overlap = bend.sector_span() > std::f64::consts::PI;
    if !overlap && cuts.is_empty() && matches!(side(at(0.5 * (t0 + t1)), ch), Side::Inside) {
        return None;
    }
    cuts.sort_by(f64::total_cmp);
    // Parent → the bend's frame, and the bend's child frame → the warp's child: the stages
    // before and after it as maps.
    let fold = |part: &[Stage]| {
        part.iter().fold(DAffine3::IDENTITY, |m, s| match s {
            Stage::Affine(a) => a.local_from_parent * m,
            _ => m,
        })
    };
    let (before, after) = (fold(&stages[..j]), fold(&stages[j + 1..]));
    let mut out: SmallVec<[(f64, f64, Piece); 4]> = SmallVec::new();
    let mut start = t0;
    for end in cuts.iter().copied().chain([t1]) {
        if end <= start {
            continue;
        }
        let piece = match side(at(0.5 * (start + end)), ch) {
            Side::Inside => Piece::Curved,
            // Overlapping, the legs are added whole below.
            _ if overlap => {
                start = end;
                continue;
            }
            Side::Low => Piece::Rigid(after * bend.rigid_inverse(lo) * before),
            Side::High => Piece::Rigid(after * bend.rigid_inverse(hi) * before),
        };
        match out.last_mut() {
            Some(last) if last.2 == piece && last.1 == start => last.1 = end,
            _ => out.push((start, end, piece)),
        }
        start = end;
    }
    if overlap {
        // Each leg over the part of the ray in its own half-space beyond its end.
        for theta in [lo, hi] {
            let m = bend.rigid_inverse(theta);
            let (end, below) = bend.leg(theta);
            let y0 = bend.along(m.transform_point3(origin)) - end;
            let dy = bend.along(m.transform_vector3(dir));
            // Where y0 + dy t is below 0 (or above, for a leg above its end).
            let (y0, dy) = if below { (y0, dy) } else { (-y0, -dy) };
            let (ta, tb) = if dy == 0.0 {
                if y0 < 0.0 {
                    (t0, t1)
                } else {
                    continue;
                }
            } else if dy > 0.0 {
                (t0, (-y0 / dy).min(t1))
            } else {
                ((-y0 / dy).max(t0), t1)
            };
            if ta < tb {
                out.push((ta, tb, Piece::Rigid(after * m * before)));
            }
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    // Overlapping, the pieces are the object even when no leg is met (the inverse alone
    // would take part of the ray into the wrong leg).
    (overlap || out.iter().any(|p| matches!(p.2, Piece::Rigid(_))))
        .then_some(Pieces { list: out, overlap })
}

enum Side {
    Low,
    Inside,
    High,
}

/// Which side of the region a point of angle `atan2(a, b)` (relative to its middle) is on,
/// as [`Bend::inverse`](crate::warp::barr::Bend::inverse) clamps it: inside when that
/// angle is within `half` of 0, that is when `b >= cos(half) |(a, b)|` (`ch` is `cos(half)`).
#[inline]
fn side((a, b): (f64, f64), ch: f64) -> Side {
    if b >= ch * a.hypot(b) {
        Side::Inside
    } else if a > 0.0 {
        Side::High
    } else {
        Side::Low
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::transform::AffineMap;
    use crate::warp::barr::Bend;
    use glam::DVec3;

    fn bend() -> Bend {
        Bend::new(crate::geometry::transform::Axis::Y, 0.4, 0.0, [0.0, 2.0])
    }

    /// On every piece, the map the piece is traced with is the warp's inverse there: the rigid
    /// ones exactly the affine map (to rounding), the curved one inside the region.
    #[test]
    fn each_piece_is_what_the_inverse_does_there() {
        let s = DVec3::new(0.1, -0.3, 0.2);
        let shift = AffineMap {
            parent_from_local: DAffine3::from_translation(s),
            local_from_parent: DAffine3::from_translation(-s),
        };
        let stages = [
            Stage::Affine(shift),
            Stage::Bend(bend()),
            Stage::Affine(shift),
        ];
        let warp = WarpView::of(&stages);
        let mut rigid = 0;
        for k in 0..200 {
            let f = k as f64 / 200.0;
            let origin = DVec3::new(-3.0 + 6.0 * f, -2.0 + 7.0 * (1.0 - f), 4.0 - 8.0 * f * f);
            let dir = DVec3::new(0.3 - f, 1.0 + f, -0.5 + 2.0 * f).normalize();
            let ray = Ray::new(origin, dir);
            let Some(Pieces {
                list: pieces,
                overlap: false,
            }) = pieces(&warp, &ray, 0.0, 12.0)
            else {
                continue;
            };
            assert_eq!(pieces[0].0, 0.0);
            assert_eq!(pieces[pieces.len() - 1].1, 12.0);
            for w in pieces.windows(2) {
                assert_eq!(w[0].1, w[1].0, "pieces are contiguous");
                assert_ne!(w[0].2, w[1].2, "neighbours differ");
            }
            for &(ta, tb, piece) in &pieces {
                for f in [0.01, 0.5, 0.99] {
                    let p = ray.at(ta + f * (tb - ta));
                    let exact = warp.inverse(p);
                    match piece {
                        Piece::Rigid(m) => {
                            rigid += 1;
                            let q = m.transform_point3(p);
                            assert!((q - exact).length() < 1e-9, "{q} vs {exact}");
                        }
                        Piece::Curved => {
                            // The bend's own child point: the last shift undone.
                            let y = exact.y + s.y;
                            assert!(y > -1e-9 && y < 2.0 + 1e-9, "inside the region: {y}");
                        }
                    }
                }
            }
        }
        assert!(rigid > 100, "rays beyond the region were tried: {rigid}");
    }
}
