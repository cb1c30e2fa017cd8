//! A union's first hit, wired once for the interpreter and for compiled code: through its
//! chain's hierarchy where the prepared graph traces the recursion through it as one (see
//! `graph::chain`), otherwise child by child, nearest box first ([`traverse::union_first`]).
//! Each caller says only how it reaches a child: the interpreter by the child's node, compiled
//! code by the child's own function.

use crate::geometry::ray::Ray;
use crate::geometry::span::Surface;
use crate::graph::chain::Chains;
use crate::graph::prepared::StateId;
use crate::trace::at::At;
use crate::trace::chain_walk;
use crate::trace::model::Scratch;
use crate::trace::traverse::{self, Entry, Mode, TraceRay};

/// How a union's traversal reaches its children.
pub struct Children<S, F, E, P> {
    /// `state(i, instance, cx)`: child `i`'s state.
    pub state: S,
    /// `first(i, state, t_min, t_max, cx)`: child `i`'s first hit with the union's ray.
    pub first: F,
    /// Readies `cx` for the chain's parts (compiled code puts the parameters where the
    /// interpreter reads them), once, before the first.
    pub enter_chain: E,
    /// `part(i, state, ray, t_min, t_max, cx)`: child `i` of the union at one of the chain's
    /// levels, with a straight ray in that level's frame.
    pub part: P,
}

/// The first hit below union `at` of `order.len()` children (`order` is its scratch), with
/// `ANY` and `INSTANCES` as [`traverse::union_first`] takes them. `chains`: whether the union
/// may be a chain's (compiled code knows which unions are on a cycle; the interpreter asks).
#[inline(always)]
pub fn union_node_first<const ANY: bool, const INSTANCES: bool, M: Mode, R: TraceRay, S, F, E, P>(
    (at, chains): (At, bool),
    order: &mut [Entry],
    ray: &R,
    (t_min, t_max): (f64, f64),
    cx: &mut Scratch,
    children: Children<S, F, E, P>,
) -> Option<Surface>
where
    S: FnMut(usize, u64, &mut Scratch) -> StateId,
    F: FnMut(usize, StateId, f64, f64, &mut Scratch) -> Option<Surface>,
    E: FnOnce(&mut Scratch),
    P: FnMut(usize, StateId, &Ray, f64, f64, &mut Scratch) -> Option<Surface>,
{
    if chains {
        if let (Some(chain), Some(r)) = (at.pre.chain(at.id, at.state), ray.straight()) {
            if Chains::traces(cx) {
                (children.enter_chain)(cx);
                return chain_walk::first::<ANY, M>(
                    at.pre,
                    chain,
                    r,
                    t_min,
                    t_max,
                    cx,
                    children.part,
                );
            }
        }
    }
    traverse::union_first::<ANY, INSTANCES, M, R>(
        at.pre,
        order,
        ray,
        (t_min, t_max),
        cx,
        children.state,
        children.first,
    )
}
