//! The graph (paper §2): a cyclic CSG graph of primitives, CSG operators, T-nodes
//! (`Transform`), C-nodes (`Calc`), S-nodes (`Select`) and material nodes, over f64 parameters.
//! It is the language's own graph (`nlcsg_lang::ir`), which the compiler emits as data and a
//! model file lowers to; here is what the runtime adds when it builds one: constant folding into
//! matrices, and beside it its prepared form with the bounds
//! cache and the options it is prepared with, the union chains found in it, and level of
//! detail's terminal branches. Nothing here traces a ray: that is `trace`'s.

pub mod builder;
pub mod chain;
pub mod depth;
pub mod expand;
pub mod lod;
pub mod options;
pub mod packed_maps;
pub(crate) mod past_cap;
pub mod prepare;
pub mod prepared;
pub mod state;
pub mod stats;

use crate::expr::Env;
use crate::geometry::transform::op_value;

pub use nlcsg_lang::ir::{
    Graph, GraphError, MaterialSpec, Node, NodeId, NodeKind, Param, Role, TOp,
};
pub use nlcsg_lang::vocab::CsgOp;

/// Constant folding, when the model is built: expressions fold, and each run of constant
/// affine transforms in a T-node's list becomes one matrix, computed once here and not per
/// ray.
pub fn folded(graph: &Graph) -> Graph {
    let mut g = graph.clone();
    for node in &mut g.nodes {
        for e in node.kind.exprs_mut() {
            *e = e.folded();
        }
        if let NodeKind::Transform { ops, .. } = &mut node.kind {
            *ops = fuse_constant_runs(ops, &Env::empty());
        }
    }
    g
}

/// Replaces each run of two or more adjacent constant affine transforms by its matrix (one for
/// a wholly constant affine list), computed once here and not per ray.
fn fuse_constant_runs(ops: &[TOp], env: &Env) -> Vec<TOp> {
    let constant = |o: &TOp| o.is_affine() && o.exprs().iter().all(|e| e.as_const().is_some());
    let mut out = vec![];
    let mut i = 0;
    while i < ops.len() {
        let mut j = i;
        while j < ops.len() && constant(&ops[j]) {
            j += 1;
        }
        if j - i >= 2 || (j - i == 1 && ops.len() == 1) {
            let m = ops[i..j]
                .iter()
                .filter_map(|o| op_value(o, env))
                .fold(glam::DAffine3::IDENTITY, |acc, v| acc * v.matrix());
            out.push(TOp::Matrix(m.to_cols_array()));
            i = j;
        } else {
            out.push(ops[i].clone());
            i += 1;
        }
    }
    out
}
