//! The interpreter's expressions as flat programs ([`Program`]), compiled once when the model
//! is built: per node, the programs of its expressions in the order of
//! [`NodeKind::exprs`] (a primitive's arguments, a C-node's assignments, an S-node's
//! conditions, a material's colour then finish). T-nodes have none here: their maps are
//! evaluated per state by the prepared graph.

use crate::graph::{Graph, NodeId, NodeKind};
use nlcsg_lang::program::Program;

pub struct NodeCode {
    /// Node `i`'s programs are `programs[start[i]..start[i + 1]]`.
    start: Box<[u32]>,
    programs: Box<[Program]>,
}

impl NodeCode {
    pub fn new(graph: &Graph) -> NodeCode {
        let mut start = Vec::with_capacity(graph.nodes.len() + 1);
        let mut programs = Vec::new();
        for node in &graph.nodes {
            start.push(programs.len() as u32);
            if !matches!(node.kind, NodeKind::Transform { .. }) {
                programs.extend(node.kind.exprs().into_iter().map(Program::new));
            }
        }
        start.push(programs.len() as u32);
        NodeCode {
            start: start.into(),
            programs: programs.into(),
        }
    }

    /// Node `id`'s programs.
    #[inline]
    pub fn of(&self, id: NodeId) -> &[Program] {
        let i = id.index();
        &self.programs[self.start[i] as usize..self.start[i + 1] as usize]
    }

    pub fn heap_bytes(&self) -> usize {
        self.start.len() * 4
            + self
                .programs
                .iter()
                .map(|p| std::mem::size_of::<Program>() + p.heap_bytes())
                .sum::<usize>()
    }
}
