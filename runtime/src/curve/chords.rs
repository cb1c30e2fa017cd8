//! Coarse chords (DESIGN §4, the chain of inverses): the curves that coarse segments stand for,
//! taken out of the scratch while a curved ray is refined and put back while a segment is
//! traced, and the true point of what a ray stands for through every level above it.

use crate::curve::curve_scratch::CurveContext;
use crate::geometry::ray::{Ray, NO_CONTEXT, NO_FRAME};
use crate::geometry::transform;
use crate::graph::model::Scratch;
use crate::graph::prepared::Prepared;
use glam::{DAffine3, DMat3, DVec3};
use std::cell::RefCell;

/// Runs `f` with `ray` in the frame of `local_from_parent`'s child: a straight ray as it is, a
/// chord with its curve context, its radius stretched, and its frame composed with the map
/// (pushed on `cx.frames` for the call).
#[inline(always)]
pub(crate) fn below<R>(
    local_from_parent: &DAffine3,
    ray: &Ray,
    cx: &mut Scratch,
    f: impl FnOnce(&Ray, &mut Scratch) -> R,
) -> R {
    if ray.context == NO_CONTEXT {
        return f(&transform::ray_to_local(local_from_parent, ray), cx);
    }
    chord_below(local_from_parent, ray, cx, f)
}

/// [`below`] for a chord, out of line: most rays are not chords.
#[inline(never)]
fn chord_below<R>(
    local_from_parent: &DAffine3,
    ray: &Ray,
    cx: &mut Scratch,
    f: impl FnOnce(&Ray, &mut Scratch) -> R,
) -> R {
    let mut local = transform::ray_to_local(local_from_parent, ray);
    local.context = ray.context;
    local.radius = ray.radius * transform::local_stretch(local_from_parent);
    let n = cx.frames.len();
    let frame = local_from_parent.matrix3 * frame(&cx.frames, ray);
    cx.frames.push(frame);
    local.frame = n as u32;
    let out = f(&local, cx);
    cx.frames.truncate(n);
    out
}

/// The linear map from the frame of `ray`'s curve into the ray's.
#[inline]
fn frame(frames: &[DMat3], ray: &Ray) -> DMat3 {
    match ray.frame {
        NO_FRAME => DMat3::IDENTITY,
        i => frames[i as usize],
    }
}

/// The true point at `t` of what `ray` stands for (`ray.at(t)` for a ray with no context):
/// the chain of inverses through every coarse level above it.
pub(crate) fn true_point(
    pre: &Prepared,
    contexts: &[CurveContext],
    frames: &[DMat3],
    ray: &Ray,
    t: f64,
) -> DVec3 {
    let p = ray.at(t);
    let Some(c) = contexts.get(ray.context as usize) else {
        return p;
    };
    let Some(warp) = pre.state_warp(c.state) else {
        return p;
    };
    let above = warp.inverse(true_point(pre, contexts, frames, &c.parent, t));
    p + frame(frames, ray) * (above - c.chord.at(t))
}

/// The curve contexts and chord frames while a curved ray is refined: out of the scratch (the
/// curve reads them), back in it while a segment is traced (nested curved rays read and extend
/// them).
pub(crate) struct Contexts(RefCell<(Vec<CurveContext>, Vec<DMat3>)>);

impl Contexts {
    pub(crate) fn take(cx: &mut Scratch) -> Contexts {
        let contexts = std::mem::take(&mut cx.contexts);
        let frames = std::mem::take(&mut cx.frames);
        Contexts(RefCell::new((contexts, frames)))
    }

    #[inline]
    pub(crate) fn point(&self, pre: &Prepared, ray: &Ray, t: f64) -> DVec3 {
        if ray.context == NO_CONTEXT {
            return ray.at(t);
        }
        let v = self.0.borrow();
        true_point(pre, &v.0, &v.1, ray, t)
    }

    /// Runs `trace` with the contexts in `cx`, and `push` on them if given (its index is the
    /// second argument).
    pub(crate) fn trace<R>(
        &self,
        cx: &mut Scratch,
        push: Option<CurveContext>,
        trace: impl FnOnce(&mut Scratch, u32) -> R,
    ) -> R {
        let index = {
            let mut v = self.0.borrow_mut();
            let index = v.0.len() as u32;
            v.0.extend(push);
            cx.contexts = std::mem::take(&mut v.0);
            cx.frames = std::mem::take(&mut v.1);
            index
        };
        let out = trace(cx, index);
        let mut v = self.0.borrow_mut();
        v.0 = std::mem::take(&mut cx.contexts);
        v.1 = std::mem::take(&mut cx.frames);
        if push.is_some() {
            v.0.pop();
        }
        out
    }

    pub(crate) fn put_back(self, cx: &mut Scratch) {
        (cx.contexts, cx.frames) = self.0.into_inner();
    }
}
