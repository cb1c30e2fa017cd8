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
