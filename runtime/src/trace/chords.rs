//! Coarse chords (the chain of inverses): the curves that coarse segments stand for,
//! taken out of the scratch while a curved ray is refined and put back while a segment is
//! traced, and the true point of what a ray stands for through every level above it.

use crate::geometry::ray::Ray;
use crate::graph::prepared::Prepared;
use crate::trace::curve_scratch::CurveContext;
use crate::trace::model::Scratch;
use glam::DVec3;
use std::cell::RefCell;

/// The true point at `t` of what `ray` stands for (`ray.at(t)` for a ray with no context):
/// the chain of inverses through every coarse level above it.
pub(crate) fn true_point(pre: &Prepared, contexts: &[CurveContext], ray: &Ray, t: f64) -> DVec3 {
    let p = ray.at(t);
    let Some(c) = contexts.get(ray.context as usize) else {
        return p;
    };
    let Some(warp) = pre.state_warp(c.state) else {
        return p;
    };
    let above = warp.inverse(true_point(pre, contexts, &c.parent, t));
    p + ray.frame * (above - c.chord.at(t))
}

/// The curve contexts while a curved ray is refined: out of the scratch (the curve reads
/// them), back in it while a segment is traced (nested curved rays read and extend them).
pub(crate) struct Contexts(RefCell<Vec<CurveContext>>);

impl Contexts {
    pub(crate) fn take(cx: &mut Scratch) -> Contexts {
        Contexts(RefCell::new(std::mem::take(&mut cx.contexts)))
    }

    #[inline]
    pub(crate) fn point(&self, pre: &Prepared, ray: &Ray, t: f64) -> DVec3 {
        if ray.context == crate::geometry::ray::NO_CONTEXT {
            return ray.at(t);
        }
        true_point(pre, &self.0.borrow(), ray, t)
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
            let index = v.len() as u32;
            v.extend(push);
            cx.contexts = std::mem::take(&mut *v);
            index
        };
        let out = trace(cx, index);
        let mut v = self.0.borrow_mut();
        *v = std::mem::take(&mut cx.contexts);
        if push.is_some() {
            v.pop();
        }
        out
    }

    pub(crate) fn put_back(self, cx: &mut Scratch) {
        cx.contexts = self.0.into_inner();
    }
}
