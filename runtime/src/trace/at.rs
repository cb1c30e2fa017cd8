//! Where a traversal skeleton is: a node of the prepared graph in a state, and what a T-node's
//! or a CSG node's skeleton needs besides (`traverse.rs` and the curved walk take these).

use crate::graph::prepared::{Prepared, StateId};
use crate::graph::{CsgOp, NodeId};
use glam::DAffine3;

/// A node of the prepared graph in a state: where a skeleton below is.
#[derive(Clone, Copy)]
pub struct At<'a> {
    pub pre: &'a Prepared,
    pub id: NodeId,
    pub state: StateId,
}

/// A T-node in a state, as its skeletons see it: where it is, its fused map when its list is
/// constant (see [`crate::graph::prepared::Prepared::fixed_map`]), and its child's state.
#[derive(Clone, Copy)]
pub struct TNode<'a> {
    pub at: At<'a>,
    pub fixed: Option<&'a DAffine3>,
    pub child_state: StateId,
}

impl<'a> TNode<'a> {
    #[inline(always)]
    pub fn new(
        pre: &'a Prepared,
        id: NodeId,
        state: StateId,
        fixed: Option<&'a DAffine3>,
        child_state: StateId,
    ) -> TNode<'a> {
        TNode {
            at: At { pre, id, state },
            fixed,
            child_state,
        }
    }
}

/// A CSG node as `traverse::csg_spans` folds it: its operator and how many children it has.
#[derive(Clone, Copy)]
pub struct CsgNode {
    pub op: CsgOp,
    pub children: usize,
}

/// Where a union's child's box is met: entry and exit `t`, the child's index and state.
#[derive(Clone, Copy, Debug)]
pub struct Entry {
    pub(crate) t0: f64,
    pub(crate) t1: f64,
    pub(crate) child: u32,
    pub(crate) state: StateId,
}

impl Entry {
    /// A slot of a union's scratch, not yet filled.
    pub const UNSET: Entry = Entry {
        t0: 0.0,
        t1: 0.0,
        child: 0,
        state: StateId::UNCACHED,
    };
}
