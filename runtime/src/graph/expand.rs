//! The expansion of a graph: the explicit CSG tree that the recursion describes, with every
//! C-node and S-node evaluated away and every T-node reduced to a constant matrix. The renderer
//! never builds it (that is the point of the paper); tests compare the graph against it, as
//! Mitsuba tests instanced scenes against their flattened twins.

use crate::error::{Error, Result};
use crate::expr::{child_instance, Env, Expr};
use crate::geometry::transform::{AffineMap, TOp};
use crate::graph::{Graph, MaterialSpec, Node, NodeId, NodeKind};

/// Expands `graph` at parameter values `values` into a tree of at most `max_nodes` nodes.
pub fn expand(graph: &Graph, values: &[f64], max_nodes: usize) -> Result<Graph> {
    graph.validate()?;
    let mut out = Graph {
        name: format!("{} (expanded)", graph.name),
        params: vec![],
        nodes: vec![],
        root: NodeId(0),
    };
    let mut params = values.to_vec();
    let root = Expander {
        graph,
        out: &mut out,
        max_nodes,
    }
    .node(graph.root, &mut params, 0, 0)?;
    out.root = root;
    Ok(out)
}

struct Expander<'a> {
    graph: &'a Graph,
    out: &'a mut Graph,
    max_nodes: usize,
}

impl Expander<'_> {
    fn push(&mut self, name: &str, kind: NodeKind) -> Result<NodeId> {
        if self.out.nodes.len() >= self.max_nodes {
            return Err(Error::ExpansionTooLarge {
                max_nodes: self.max_nodes,
            });
        }
        self.out.nodes.push(Node {
            name: name.to_string(),
            anonymous: false,
            kind,
            role: Default::default(),
        });
        Ok(NodeId(self.out.nodes.len() as u32 - 1))
    }

    fn node(
        &mut self,
        id: NodeId,
        params: &mut Vec<f64>,
        instance: u64,
        depth: u32,
    ) -> Result<NodeId> {
        if depth > 10_000 {
            return Err(Error::NonTerminating {
                node: self.graph.node(id).name.clone(),
                message: "the expansion is deeper than 10000 nodes".into(),
            });
        }
        let node = self.graph.node(id);
        let env = Env::new(params, instance);
        let konst = |e: &Expr| Expr::Num(e.eval(&env));
        match &node.kind {
            NodeKind::Primitive { shape, args } => {
                let kind = NodeKind::Primitive {
                    shape: *shape,
                    args: args.iter().map(konst).collect(),
                };
                self.push(&node.name, kind)
            }
            NodeKind::Csg { op, children } => {
                let mut kids = Vec::with_capacity(children.len());
                for (i, &c) in children.iter().enumerate() {
                    kids.push(self.node(c, params, child_instance(instance, i), depth + 1)?);
                }
                self.push(
                    &node.name,
                    NodeKind::Csg {
                        op: *op,
                        children: kids,
                    },
                )
            }
            NodeKind::Transform { ops, child } => {
                // A nonlinear part that is the identity here expands as its affine part; any
                // other is not a matrix, and the expansion says so.
                let map = if crate::warp::nonlinear_is_identity(ops, params) {
                    AffineMap::fuse_affine_part(ops, &env)
                } else {
                    AffineMap::fuse(ops, &env)
                };
                let map = map.map_err(|e| Error::InvalidNode {
                    node: node.name.clone(),
                    message: e.0,
                })?;
                let c = self.node(*child, params, instance, depth + 1)?;
                self.push(
                    &node.name,
                    NodeKind::Transform {
                        ops: vec![TOp::Matrix(map.parent_from_local.to_cols_array())],
                        child: c,
                    },
                )
            }
            NodeKind::Calc { assign, child } => {
                let saved = params.clone();
                for (p, e) in assign {
                    let v = e.eval(&Env::new(params, instance));
                    params[p.index()] = v;
                }
                let c = self.node(*child, params, instance, depth + 1);
                *params = saved;
                c
            }
            NodeKind::Select {
                branches,
                otherwise,
            } => {
                let next = branches
                    .iter()
                    .find(|(cond, _)| cond.eval(&env) != 0.0)
                    .map_or(*otherwise, |b| b.1);
                self.node(next, params, instance, depth + 1)
            }
            NodeKind::Material { spec, child } => {
                let spec = MaterialSpec {
                    color: spec.color.each_ref().map(konst),
                    finish: spec.finish.each_ref().map(konst),
                };
                let c = self.node(*child, params, instance, depth + 1)?;
                self.push(
                    &node.name,
                    NodeKind::Material {
                        spec: Box::new(spec),
                        child: c,
                    },
                )
            }
            NodeKind::Fail { message } => Err(Error::InvalidNode {
                node: node.name.clone(),
                message: message.clone(),
            }),
        }
    }
}
