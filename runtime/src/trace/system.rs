//! What `pl_system!` generates for a model, as a trait: the parameters as a value, the graph as
//! data (for the interpreter) and the specialized renderer (compiled code), so registries and
//! benchmarks can treat every model alike.

use crate::error::{Error, GraphError, Result};
use crate::graph::prepared::{Options, Prepared};
use crate::graph::Graph;
use crate::trace::model::Model;
use glam::DAffine3;

pub trait System: Copy + Default + Send + Sync + 'static {
    /// The specialized renderer of this model.
    type Compiled: Model + Send + Sync + 'static;
    /// The model's name (the system's name in snake case).
    const NAME: &'static str;
    /// The optimized graph, as data for the interpreter.
    fn graph() -> Graph;
    /// The graph before optimization (for measuring what the optimizer buys).
    fn unoptimized_graph() -> Graph;
    /// The model's `scene { … }` block, if it has one.
    fn scene_block() -> Option<nlcsg_lang::ir::Scene> {
        None
    }
    /// The parameter values, in declaration order.
    fn values(&self) -> Vec<f64>;
    /// Parameter values in declaration order (as many as the model has).
    fn from_values(values: &[f64]) -> Self;
    /// Checks the model at these values and builds its specialized renderer.
    fn build(self) -> Result<Self::Compiled> {
        self.build_with(Options::default())
    }
    /// As [`System::build`], with other preparation options (refinement, caps).
    fn build_with(self, options: Options) -> Result<Self::Compiled>;

    /// The defaults with `overrides` applied by name (unknown names and NaN are errors).
    fn with_overrides(overrides: &[(String, f64)]) -> Result<Self> {
        Ok(Self::from_values(&Self::graph().values_with(overrides)?))
    }
}

/// The fused map of constant T-node `node` in a prepared graph, by its parent → child half
/// (compiled models copy these into their own tables when they are built).
pub fn fixed_map(pre: &Prepared, node: u32) -> Result<DAffine3> {
    pre.fixed_map(crate::graph::NodeId(node))
        .copied()
        .ok_or_else(|| {
            Error::Graph(GraphError::InvalidGraph {
                node: Some(pre.graph().node(crate::graph::NodeId(node)).name.clone()),
                message: "a constant transform has no fused map (compiler and runtime disagree)"
                    .into(),
            })
        })
}
