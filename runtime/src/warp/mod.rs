//! A nonlinear T-node's fused list: `[f1, …, fm]` with affine and nonlinear maps
//! mixed, evaluated for one parameter state. `forward` is `f1 ∘ … ∘ fm`, `inverse` undoes it
//! (`fm⁻¹` first, on the parent's point), normals are the product of the stages' cofactors,
//! and `bounds` encloses the image of a child's box so that nothing is ever cut off.
//!
//! The warp stage stands on geometry alone: Barr's maps themselves are in [`barr`]; the curved
//! rays that follow these maps are the trace's (`trace`).

pub mod barr;

use crate::expr::{Env, Expr};
use crate::geometry::bounds::Aabb;
use crate::geometry::transform::{op_value, AffineMap, OpValue, TOp};
use crate::warp::barr::{Bend, ExprProfile, Linear, Profile, Taper, Twist};
use glam::{DMat3, DVec3};
use smallvec::SmallVec;

/// One evaluated stage of a list. (Not boxed: lists live on the stack for one ray, or in the
/// bounds cache for one state.)
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy)]
pub enum Stage<'a> {
    Affine(AffineMap),
    Taper(Taper<StageProfile<'a>>),
    Twist(Twist<StageProfile<'a>>),
    Bend(Bend),
}

/// A taper or twist profile: `a + b w` when the expression is linear in the axis coordinate
/// (evaluated once, for the state), otherwise the expression and its derivative, evaluated
/// per point.
#[derive(Clone, Copy)]
pub enum StageProfile<'a> {
    Linear(Linear),
    Expr(ExprProfile<'a>),
}

impl Profile for StageProfile<'_> {
    #[inline]
    fn value(&self, w: f64) -> f64 {
        match self {
            StageProfile::Linear(l) => l.value(w),
            StageProfile::Expr(e) => e.value(w),
        }
    }
    #[inline]
    fn slope(&self, w: f64) -> f64 {
        match self {
            StageProfile::Linear(l) => l.slope(w),
            StageProfile::Expr(e) => e.slope(w),
        }
    }
}

impl<'a> StageProfile<'a> {
    /// The profile `value` (with derivative `slope`) at `env`: linear when `value` is.
    fn new(value: &'a Expr, slope: &'a Expr, env: Env<'a>) -> StageProfile<'a> {
        if value.is_linear_in_coord() {
            let at0 = env.with_coord(0.0);
            StageProfile::Linear(Linear {
                a: value.eval(&at0),
                b: slope.eval(&at0),
            })
        } else {
            StageProfile::Expr(ExprProfile { value, slope, env })
        }
    }

    /// The same profile with no borrow, when it is linear.
    fn owned(self) -> Option<StageProfile<'static>> {
        match self {
            StageProfile::Linear(l) => Some(StageProfile::Linear(l)),
            StageProfile::Expr(_) => None,
        }
    }
}

/// The most a list may turn across its object (twist and bend angles, radians): about 1600
/// turns. Curved rays get a segment per π/4 of turning, so more would be millions of segments
/// per ray (and angles that large have lost their precision).
pub const MAX_ROTATION: f64 = 1e4;

/// An evaluated list, outermost stage first (as written): built per ray in a `SmallVec` (no
/// heap), or kept by the bounds cache as a [`CachedWarp`] (exactly its stages, on the heap).
#[derive(Clone)]
pub struct Warp<'a, S = SmallVec<[Stage<'a>; 4]>> {
    pub stages: S,
    _borrows: std::marker::PhantomData<Stage<'a>>,
}

/// A list the bounds cache keeps for a state: a stage is up to 272 bytes, and four inline made
/// a kept warp 1096 bytes whatever its length.
pub type CachedWarp = Warp<'static, Box<[Stage<'static>]>>;

impl<'a> Warp<'a> {
    /// Evaluates `ops` at `env`; adjacent affine ops fuse into one stage. `Err` names what is
    /// wrong (a singular affine part, a bend rate that is not finite).
    // `!(a < b)` is meant: it also rejects NaN.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn new(ops: &'a [TOp], env: Env<'a>) -> Result<Warp<'a>, String> {
        let mut stages: SmallVec<[Stage<'a>; 4]> = SmallVec::new();
        let mut run: SmallVec<[OpValue; 4]> = SmallVec::new();
        let flush = |run: &mut SmallVec<[OpValue; 4]>, stages: &mut SmallVec<[Stage<'a>; 4]>| {
            if run.is_empty() {
                return Ok(());
            }
            let m = AffineMap::fuse_values(run).map_err(|e| e.0)?;
            run.clear();
            stages.push(Stage::Affine(m));
            Ok::<(), String>(())
        };
        for op in ops {
            if let Some(v) = op_value(op, &env) {
                run.push(v);
                continue;
            }
            flush(&mut run, &mut stages)?;
            stages.push(match op {
                TOp::Taper {
                    axis,
                    profile,
                    derivative,
                } => Stage::Taper(Taper {
                    axis: *axis,
                    profile: StageProfile::new(profile, derivative, env),
                }),
                TOp::Twist {
                    axis,
                    angle,
                    derivative,
                } => Stage::Twist(Twist {
                    axis: *axis,
                    profile: StageProfile::new(angle, derivative, env),
                }),
                TOp::Bend {
                    axis,
                    rate,
                    centre,
                    region,
                } => {
                    let b = Bend::new(
                        *axis,
                        rate.eval(&env),
                        centre.eval(&env),
                        [region[0].eval(&env), region[1].eval(&env)],
                    );
                    if !b.rate.is_finite() {
                        return Err(format!("bend rate is {}, it must be finite", b.rate));
                    }
                    if b.rate == 0.0 {
                        // No bend at these values (a parameter of 0): the identity.
                        continue;
                    }
                    if !(b.region[0] < b.region[1]) || !b.centre.is_finite() {
                        return Err(format!(
                            "bend region ({}, {}) with centre {} is not a finite interval lo < hi",
                            b.region[0], b.region[1], b.centre
                        ));
                    }
                    Stage::Bend(b)
                }
                _ => unreachable!("affine ops have values"),
            });
        }
        flush(&mut run, &mut stages)?;
        Ok(Warp {
            stages,
            _borrows: std::marker::PhantomData,
        })
    }

    /// The same list with nothing borrowed, when every profile in it is linear (so the bounds
    /// cache can keep it for its state, and rays below it never evaluate it again).
    pub fn owned(&self) -> Option<CachedWarp> {
        let mut stages = Vec::with_capacity(self.stages.len());
        for s in &self.stages {
            stages.push(match *s {
                Stage::Affine(m) => Stage::Affine(m),
                Stage::Taper(t) => Stage::Taper(Taper {
                    axis: t.axis,
                    profile: t.profile.owned()?,
                }),
                Stage::Twist(t) => Stage::Twist(Twist {
                    axis: t.axis,
                    profile: t.profile.owned()?,
                }),
                Stage::Bend(b) => Stage::Bend(b),
            });
        }
        Some(Warp {
            stages: stages.into_boxed_slice(),
            _borrows: std::marker::PhantomData,
        })
    }
}

/// A warp's stages borrowed, whichever way they are kept: what tracing takes, so that the
/// curved-ray code is instantiated once.
pub type WarpView<'w, 'a> = Warp<'a, &'w [Stage<'a>]>;

impl<'w, 'a> WarpView<'w, 'a> {
    /// A list of stages, as a warp.
    #[cfg(test)]
    pub(crate) fn of(stages: &'w [Stage<'a>]) -> Self {
        Warp {
            stages,
            _borrows: std::marker::PhantomData,
        }
    }
}

impl<'a, S: AsRef<[Stage<'a>]>> Warp<'a, S> {
    /// Its stages, borrowed.
    #[inline]
    pub fn view(&self) -> WarpView<'_, 'a> {
        Warp {
            stages: self.stages.as_ref(),
            _borrows: std::marker::PhantomData,
        }
    }

    /// A straight ray (`origin`, `dir`) in the frame of stage `k`, when every stage before it
    /// is affine: through those stages, the first applied first (as the inverse applies them).
    pub(crate) fn ray_into_stage(&self, k: usize, origin: DVec3, dir: DVec3) -> (DVec3, DVec3) {
        let (mut origin, mut dir) = (origin, dir);
        for s in &self.stages.as_ref()[..k] {
            if let Stage::Affine(a) = s {
                origin = a.local_from_parent.transform_point3(origin);
                dir = a.local_from_parent.transform_vector3(dir);
            }
        }
        (origin, dir)
    }

    /// The list as one linear taper among affine stages, the stages after it (which act on the
    /// child's points before it) keeping its axis apart from the other two: the taper's index,
    /// axis and profile. In this form a straight ray's inverse image has a closed form
    /// (`trace::tapered`) and the image of a box is a frustum.
    pub(crate) fn linear_taper(&self) -> Option<(usize, usize, Linear)> {
        let stages = self.stages.as_ref();
        let k = stages.iter().position(|s| !matches!(s, Stage::Affine(_)))?;
        let Stage::Taper(taper) = &stages[k] else {
            return None;
        };
        let StageProfile::Linear(profile) = taper.profile else {
            return None;
        };
        let axis = axis_index(taper.axis);
        stages[k + 1..]
            .iter()
            .all(|s| keeps_axis_apart(s, axis))
            .then_some((k, axis, profile))
    }

    /// How far a hit found on a chord may be from the true surface, in units of the ray (see
    /// [`crate::geometry::span::Surface::t_error`]; `speed` is its length per unit of `t` in this frame): the chord is within `eps` of the curve in the child's frame, so the
    /// point is within `eps` times the warp's stretch at `p` (its Jacobian's Frobenius norm bounds
    /// it) in this frame; or what the level below reported, if that is more.
    pub(crate) fn chord_t_error(&self, eps: f64, speed: f64, p: DVec3, below: f64) -> f64 {
        let j = self.jacobian(p);
        let stretch =
            (j.x_axis.length_squared() + j.y_axis.length_squared() + j.z_axis.length_squared())
                .sqrt();
        below.max(eps * stretch / speed)
    }

    /// The list in [`Warp::linear_taper`]'s form, where its stages before the taper keep the
    /// taper's axis apart too: a ray already in closed form about that axis follows such a
    /// list in closed form (`trace::tapered::Rational::through_warp`).
    pub(crate) fn nested_taper(&self) -> Option<(usize, usize, Linear)> {
        let (k, axis, profile) = self.linear_taper()?;
        self.stages.as_ref()[..k]
            .iter()
            .all(|s| keeps_axis_apart(s, axis))
            .then_some((k, axis, profile))
    }

    /// The axis (bit `a` for axis `a`) of a list of [`Warp::nested_taper`]'s form, else 0.
    pub(crate) fn nested_taper_axes(&self) -> u8 {
        self.nested_taper().map_or(0, |(_, axis, _)| 1 << axis)
    }

    /// The axis every stage leaves alone, when the list is only tapers and twists about one
    /// axis: a parent point's coordinate there is its child point's, so a curved ray can be
    /// clipped to the child's extent along it. Beyond, nothing can be hit, and a strong taper's
    /// inverse passes its singular plane (radius 0), where the curve is meaningless.
    pub fn preserved_axis(&self) -> Option<usize> {
        let mut axis = None;
        for s in self.stages.as_ref() {
            let a = match s {
                Stage::Taper(t) => axis_index(t.axis),
                Stage::Twist(t) => axis_index(t.axis),
                _ => return None,
            };
            if axis.is_some_and(|b| b != a) {
                return None;
            }
            axis = Some(a);
        }
        axis
    }

    /// Parent point of a child point: `f1(…(fm(p)))`.
    pub fn forward(&self, p: DVec3) -> DVec3 {
        self.stages
            .as_ref()
            .iter()
            .rev()
            .fold(p, |q, s| stage_forward(s, q))
    }

    /// Child point of a parent point.
    #[inline]
    pub fn inverse(&self, q: DVec3) -> DVec3 {
        self.stages.as_ref().iter().fold(q, |p, s| match s {
            Stage::Affine(m) => m.local_from_parent.transform_point3(p),
            Stage::Taper(t) => t.inverse(p),
            Stage::Twist(t) => t.inverse(p),
            Stage::Bend(b) => b.inverse(p),
        })
    }

    /// The parent normal of child normal `n` at child point `p`: the product of the stages'
    /// cofactors (the affine ones as their inverse transpose, which keeps orientation).
    pub fn normal(&self, p: DVec3, n: DVec3) -> DVec3 {
        let mut q = p;
        let mut m = n;
        for s in self.stages.as_ref().iter().rev() {
            match s {
                Stage::Affine(a) => {
                    m = a.normal_to_parent(m);
                    q = a.parent_from_local.transform_point3(q);
                }
                Stage::Taper(t) => {
                    m = t.normal(q, m);
                    q = t.forward(q);
                }
                Stage::Twist(t) => {
                    m = t.normal(q, m);
                    q = t.forward(q);
                }
                Stage::Bend(b) => {
                    m = b.normal(q, m);
                    q = b.forward(q);
                }
            }
        }
        m
    }

    /// The Jacobian of `forward` at child point `p`.
    pub fn jacobian(&self, p: DVec3) -> DMat3 {
        let mut q = p;
        let mut j = DMat3::IDENTITY;
        for s in self.stages.as_ref().iter().rev() {
            let (js, next) = match s {
                Stage::Affine(a) => (
                    a.parent_from_local.matrix3,
                    a.parent_from_local.transform_point3(q),
                ),
                Stage::Taper(t) => (t.jacobian(q), t.forward(q)),
                Stage::Twist(t) => (t.jacobian(q), t.forward(q)),
                Stage::Bend(b) => (b.jacobian(q), b.forward(q)),
            };
            j = js * j;
            q = next;
        }
        j
    }

    /// Checks that the map is valid on a child's box and returns a box around its image.
    ///
    /// The image of a box is bounded by the image of its surface (the map is a continuous
    /// bijection). Each face is sampled on an `m × m` grid and mapped; between two neighbouring
    /// samples the image can stick out of their chord by at most half the chord while it turns
    /// by less than π there, so the box of the samples grows by half the longest mapped grid
    /// edge. (A fixed "+1%" is not safe; 8 corners under-cover bends and twists by 0.2–0.8.)
    pub fn bounds(&self, child: &Aabb, m: usize) -> Result<Aabb, String> {
        if child.is_empty() {
            return Ok(*child);
        }
        if !child.is_finite() {
            return Err("a nonlinear transform needs a bounded child".into());
        }
        let turn = self.rotation(child.min, child.max);
        if turn.is_nan() || turn > MAX_ROTATION {
            return Err(format!(
                "the list turns {turn:.3e} rad across the object; more than {MAX_ROTATION:e} rad \
                 cannot be traced"
            ));
        }
        if let Some(b) = self.frustum_bounds(child)? {
            return Ok(b);
        }
        let mut out = Aabb::EMPTY;
        let mut longest = 0.0f64;
        let size = child.max - child.min;
        let mut grid = vec![DVec3::ZERO; (m + 1) * (m + 1)];
        for axis in 0..3 {
            let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
            for side in [child.min[axis], child.max[axis]] {
                for i in 0..=m {
                    for j in 0..=m {
                        let mut p = DVec3::ZERO;
                        p[axis] = side;
                        p[a1] = child.min[a1] + size[a1] * i as f64 / m as f64;
                        p[a2] = child.min[a2] + size[a2] * j as f64 / m as f64;
                        self.check(p)?;
                        let q = self.forward(p);
                        if !q.is_finite() {
                            return Err(format!("the map is not finite at {p}"));
                        }
                        out.include(q);
                        grid[i * (m + 1) + j] = q;
                    }
                }
                for i in 0..=m {
                    for j in 0..=m {
                        let q = grid[i * (m + 1) + j];
                        if i < m {
                            longest = longest.max((grid[(i + 1) * (m + 1) + j] - q).length());
                        }
                        if j < m {
                            longest = longest.max((grid[i * (m + 1) + j + 1] - q).length());
                        }
                    }
                }
            }
        }
        Ok(out.expanded(0.5 * longest))
    }

    /// The box of a list of [`Warp::linear_taper`]'s form: exactly the box of the eight
    /// corners' images, grown by rounding. Such a list takes each slice of the child's box
    /// across the axis to one parallelogram, scaled by the profile, which is linear in the axis
    /// coordinate: the image is a frustum, the convex hull of the corners' images, and the
    /// affine stages nearer the parent keep it so. `None` for any other list.
    fn frustum_bounds(&self, child: &Aabb) -> Result<Option<Aabb>, String> {
        if self.linear_taper().is_none() {
            return Ok(None);
        }
        let mut out = Aabb::EMPTY;
        for i in 0..8 {
            let p = child.corner(i);
            // The profile is linear: positive at the corners, positive throughout.
            self.check(p)?;
            let q = self.forward(p);
            if !q.is_finite() {
                return Err(format!("the map is not finite at {p}"));
            }
            out.include(q);
        }
        // A few units in the last place of the largest coordinate, for the rounding of the
        // stages (a corner's image is exact but for it).
        let scale = out.min.abs().max(out.max.abs()).max_element();
        Ok(Some(out.expanded(1e-12 * scale)))
    }

    /// Where a stage cannot be used at child point `p`: a taper radius ≤ 0 or NaN, a twist
    /// angle NaN, a point across the bend axis.
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(r > 0)` also rejects NaN
    fn check(&self, p: DVec3) -> Result<(), String> {
        let mut q = p;
        for s in self.stages.as_ref().iter().rev() {
            match s {
                Stage::Affine(a) => q = a.parent_from_local.transform_point3(q),
                Stage::Taper(t) => {
                    let w = q[axis_index(t.axis)];
                    let r = crate::warp::barr::Profile::value(&t.profile, w);
                    if !(r > 0.0) {
                        return Err(format!(
                            "the taper radius is {r} at {} = {w}, where the object is; it must stay > 0",
                            t.axis.name()
                        ));
                    }
                    q = t.forward(q);
                }
                Stage::Twist(t) => {
                    let w = q[axis_index(t.axis)];
                    let th = crate::warp::barr::Profile::value(&t.profile, w);
                    if !th.is_finite() {
                        return Err(format!(
                            "the twist angle is {th} at {} = {w}",
                            t.axis.name()
                        ));
                    }
                    q = t.forward(q);
                }
                Stage::Bend(b) => {
                    if !b.valid_at(q) {
                        return Err(format!(
                            "the object crosses the bend axis (at distance 1/rate = {} from the {} axis); bend less or move it",
                            1.0 / b.rate,
                            b.axis.name()
                        ));
                    }
                    q = b.forward(q);
                }
            }
        }
        Ok(())
    }

    /// The rotation the list applies between child points `a` and `b`, from its stages: each
    /// twist's change of angle and each bend's change of bend angle (a taper rotates nothing),
    /// summed. Exact for profiles monotone between the two points; for choosing the initial
    /// segment count (one per π/4), which sampling cannot do safely: a ray along a twist axis
    /// sampled once per turn sees no rotation at all.
    pub fn rotation(&self, a: DVec3, b: DVec3) -> f64 {
        use crate::warp::barr::Profile;
        if !self
            .stages
            .as_ref()
            .iter()
            .any(|s| matches!(s, Stage::Twist(_) | Stage::Bend(_)))
        {
            return 0.0;
        }
        let (mut qa, mut qb) = (a, b);
        let mut total = 0.0;
        let mut stages = self.stages.as_ref().iter().rev().peekable();
        while let Some(s) = stages.next() {
            total += match s {
                Stage::Twist(t) => {
                    let i = axis_index(t.axis);
                    (t.profile.value(qb[i]) - t.profile.value(qa[i])).abs()
                }
                Stage::Bend(bend) => {
                    let i = axis_index(bend.axis);
                    (bend.angle(qb[i]).1 - bend.angle(qa[i]).1).abs()
                }
                _ => 0.0,
            };
            if stages.peek().is_some() {
                // Into the next stage's frame (the last one's is not needed).
                qa = stage_forward(s, qa);
                qb = stage_forward(s, qb);
            }
        }
        total
    }
}

/// One stage's forward map.
#[inline]
fn stage_forward(s: &Stage, q: DVec3) -> DVec3 {
    match s {
        Stage::Affine(m) => m.parent_from_local.transform_point3(q),
        Stage::Taper(t) => t.forward(q),
        Stage::Twist(t) => t.forward(q),
        Stage::Bend(b) => b.forward(q),
    }
}

fn axis_index(a: crate::geometry::transform::Axis) -> usize {
    match a {
        crate::geometry::transform::Axis::X => 0,
        crate::geometry::transform::Axis::Y => 1,
        crate::geometry::transform::Axis::Z => 2,
    }
}

/// Whether a stage is an affine map that keeps `axis` apart from the other two (see
/// [`crate::geometry::transform::keeps_axis`]).
fn keeps_axis_apart(s: &Stage, axis: usize) -> bool {
    match s {
        Stage::Affine(a) => {
            crate::geometry::transform::keeps_axis(&a.local_from_parent.matrix3, axis)
        }
        _ => false,
    }
}

/// Whether a list at these parameter values is the identity's nonlinear part: every taper's
/// profile is constantly 1, every twist's angle constantly 0 (with a zero derivative), and
/// every bend's rate 0. Such a list is traced as its affine part alone.
pub fn nonlinear_is_identity(ops: &[TOp], params: &[f64]) -> bool {
    let constant = |e: &Expr| e.substituted(params).simplified().as_const();
    ops.iter().all(|op| match op {
        TOp::Taper {
            profile,
            derivative,
            ..
        } => constant(profile) == Some(1.0) && constant(derivative) == Some(0.0),
        TOp::Twist {
            angle, derivative, ..
        } => constant(angle) == Some(0.0) && constant(derivative) == Some(0.0),
        TOp::Bend { rate, .. } => constant(rate) == Some(0.0),
        _ => true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::transform::Axis;
    use crate::warp::barr::cofactor;

    #[test]
    fn fused_lists_invert_and_differentiate() {
        let ops = [
            TOp::Translate([Expr::Num(0.1), Expr::Num(0.0), Expr::Num(0.2)]),
            TOp::Taper {
                axis: Axis::Z,
                profile: Expr::Num(1.0) - Expr::Num(0.3) * Expr::Coord,
                derivative: Expr::Num(-0.3),
            },
            TOp::Twist {
                axis: Axis::Z,
                angle: Expr::Num(2.0) * Expr::Coord,
                derivative: Expr::Num(2.0),
            },
            TOp::Scale([Expr::Num(0.8), Expr::Num(1.1), Expr::Num(0.9)]),
        ];
        // The same list with profiles that are not linear: evaluated per point, not kept.
        let mut curved = ops.clone();
        curved[1] = TOp::Taper {
            axis: Axis::Z,
            profile: Expr::Num(1.0) - Expr::Num(0.3) * Expr::Coord * Expr::Coord,
            derivative: Expr::Num(-0.6) * Expr::Coord,
        };
        curved[2] = TOp::Twist {
            axis: Axis::Z,
            angle: Expr::call(crate::expr::Func::Sin, vec![Expr::Coord]),
            derivative: Expr::call(crate::expr::Func::Cos, vec![Expr::Coord]),
        };
        let kept = Warp::new(&ops, Env::empty()).unwrap();
        assert!(kept.owned().is_some(), "linear profiles are kept");
        let per_point = Warp::new(&curved, Env::empty()).unwrap();
        assert!(per_point.owned().is_none(), "other profiles are not");
        for w in [kept, per_point] {
            check_list(&w);
        }
    }

    fn check_list(w: &Warp) {
        assert_eq!(w.stages.len(), 4);
        for p in [DVec3::new(0.2, -0.3, 0.5), DVec3::new(-0.4, 0.1, -0.8)] {
            assert!((w.inverse(w.forward(p)) - p).length() < 1e-12);
            let h = 1e-6;
            let col = |e: DVec3| (w.forward(p + e * h) - w.forward(p - e * h)) / (2.0 * h);
            let fd = DMat3::from_cols(col(DVec3::X), col(DVec3::Y), col(DVec3::Z));
            let j = w.jacobian(p);
            assert!((j - fd).to_cols_array().iter().all(|d| d.abs() < 1e-6));
            let n = DVec3::new(0.3, -0.5, 0.8);
            let a = w.normal(p, n).normalize();
            let b = (cofactor(&j) * n).normalize();
            assert!(a.dot(b) > 1.0 - 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn bounds_contain_sampled_surfaces_of_strong_bends_and_twists() {
        let cube = Aabb::new(DVec3::new(-0.3, -1.0, -0.3), DVec3::new(0.3, 1.0, 0.3));
        let bend = [TOp::Bend {
            axis: Axis::Y,
            rate: Expr::Num(1.5),
            centre: Expr::Num(0.0),
            region: [Expr::Num(-1.0), Expr::Num(1.0)],
        }];
        let twist = [TOp::Twist {
            axis: Axis::Y,
            angle: Expr::Num(6.3) * Expr::Coord,
            derivative: Expr::Num(6.3),
        }];
        for ops in [&bend[..], &twist[..]] {
            let w = Warp::new(ops, Env::empty()).unwrap();
            let b = w.bounds(&cube, 16).unwrap();
            let corners = (0..8).fold(Aabb::EMPTY, |mut a, i| {
                a.include(w.forward(cube.corner(i)));
                a
            });
            let mut outside_corners = 0;
            for i in 0..=200 {
                for j in 0..=200 {
                    for face in 0..6 {
                        let (u, v) = (i as f64 / 200.0, j as f64 / 200.0);
                        let mut p = cube.min + (cube.max - cube.min) * DVec3::new(u, v, u);
                        let axis = face % 3;
                        p[(axis + 1) % 3] =
                            cube.min[(axis + 1) % 3] + (cube.max - cube.min)[(axis + 1) % 3] * u;
                        p[(axis + 2) % 3] =
                            cube.min[(axis + 2) % 3] + (cube.max - cube.min)[(axis + 2) % 3] * v;
                        p[axis] = if face < 3 {
                            cube.min[axis]
                        } else {
                            cube.max[axis]
                        };
                        let q = w.forward(p);
                        assert!(b.contains(q), "{q} outside {b:?}");
                        outside_corners += !corners.expanded(1e-9).contains(q) as u32;
                    }
                }
            }
            // The 8 corners alone would have cut the object off.
            assert!(outside_corners > 0);
        }
    }

    #[test]
    fn impossible_maps_are_reported() {
        let cube = Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0));
        let taper = [TOp::Taper {
            axis: Axis::Y,
            profile: Expr::Num(0.5) - Expr::Coord,
            derivative: Expr::Num(-1.0),
        }];
        let e = Warp::new(&taper, Env::empty())
            .unwrap()
            .bounds(&cube, 8)
            .unwrap_err();
        assert!(
            e.contains("taper radius") && e.contains("must stay > 0"),
            "{e}"
        );
        let bend = [TOp::Bend {
            axis: Axis::Y,
            rate: Expr::Num(2.0),
            centre: Expr::Num(0.0),
            region: [Expr::Num(-1.0), Expr::Num(1.0)],
        }];
        let e = Warp::new(&bend, Env::empty())
            .unwrap()
            .bounds(&cube, 8)
            .unwrap_err();
        assert!(e.contains("crosses the bend axis"), "{e}");
        let nan = [TOp::Twist {
            axis: Axis::Y,
            angle: Expr::call(crate::expr::Func::Sqrt, vec![Expr::Coord]),
            derivative: Expr::Num(0.0),
        }];
        let e = Warp::new(&nan, Env::empty())
            .unwrap()
            .bounds(&cube, 8)
            .unwrap_err();
        assert!(e.contains("NaN"), "{e}");
    }

    #[test]
    fn identity_profiles_are_recognised() {
        let k = crate::expr::ParamId(0);
        let ops = [TOp::Taper {
            axis: Axis::Y,
            profile: Expr::Num(1.0) - Expr::from(k) * Expr::Coord,
            derivative: -Expr::from(k),
        }];
        assert!(nonlinear_is_identity(&ops, &[0.0]));
        assert!(!nonlinear_is_identity(&ops, &[0.5]));
        // A bend whose rate is a parameter at 0 is no bend, alone or beside a real twist.
        let bend = TOp::Bend {
            axis: Axis::Y,
            rate: Expr::from(k),
            centre: Expr::Num(0.0),
            region: [Expr::Num(0.0), Expr::Num(1.0)],
        };
        assert!(nonlinear_is_identity(std::slice::from_ref(&bend), &[0.0]));
        assert!(!nonlinear_is_identity(std::slice::from_ref(&bend), &[0.3]));
        let twist = TOp::Twist {
            axis: Axis::Y,
            angle: Expr::Num(2.0) * Expr::Coord,
            derivative: Expr::Num(2.0),
        };
        let both = [bend, twist];
        let w = Warp::new(&both, Env::new(&[0.0], 0)).unwrap();
        assert_eq!(w.stages.len(), 1, "the bend of rate 0 leaves no stage");
        let p = DVec3::new(0.2, 0.5, -0.1);
        assert!((w.inverse(w.forward(p)) - p).length() < 1e-12);
        assert!(Warp::new(&both, Env::new(&[f64::NAN], 0)).is_err());
    }
}
