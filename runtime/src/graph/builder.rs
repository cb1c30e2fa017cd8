//! A Rust API to build graphs: what models use until `pl_system!` lands, and what the macro's
//! emitted data is equivalent to.
//!
//! ```
//! use nlcsg_runtime::builder::*;
//! let mut b = GraphBuilder::new("ball");
//! let r = b.param("r", 1.0);
//! let ball = b.add("ball", sphere(r));
//! let graph = b.finish(ball).unwrap();
//! assert_eq!(graph.params[0].name, "r");
//! ```

use crate::error::{Error, GraphError, Result};
use crate::expr::{Expr, ParamId};
use crate::geometry::material::Finish;
use crate::geometry::primitive::ShapeKind;
use crate::geometry::transform::TOp;
use crate::graph::{CsgOp, Graph, MaterialSpec, Node, NodeId, NodeKind, Param};

/// Builds a [`Graph`]; nodes can be declared first and defined later, for cycles.
pub struct GraphBuilder {
    graph: Graph,
    /// Nodes declared and not yet defined.
    undefined: Vec<NodeId>,
}

impl GraphBuilder {
    pub fn new(name: &str) -> GraphBuilder {
        GraphBuilder {
            graph: Graph {
                name: name.to_string(),
                params: vec![],
                nodes: vec![],
                root: NodeId(0),
            },
            undefined: vec![],
        }
    }

    /// Declares a parameter with its default.
    pub fn param(&mut self, name: &str, default: f64) -> ParamId {
        self.graph.params.push(Param {
            name: name.to_string(),
            default,
            local: false,
            range: None,
        });
        ParamId(self.graph.params.len() as u16 - 1)
    }

    /// Declares a node to be defined later (so that a cycle can refer to it).
    pub fn declare(&mut self, name: &str) -> NodeId {
        let id = self.add(
            name,
            NodeKind::Fail {
                message: "declared but never defined".into(),
            },
        );
        self.undefined.push(id);
        id
    }

    /// Defines a declared node.
    pub fn define(&mut self, id: NodeId, kind: NodeKind) {
        self.graph.nodes[id.index()].kind = kind;
        self.undefined.retain(|&u| u != id);
    }

    /// Adds a named node.
    pub fn add(&mut self, name: &str, kind: NodeKind) -> NodeId {
        self.graph.nodes.push(Node {
            name: name.to_string(),
            anonymous: false,
            kind,
            role: Default::default(),
        });
        NodeId(self.graph.nodes.len() as u32 - 1)
    }

    /// Adds an anonymous node, named after its parent-to-be and its position (`corners.2`).
    pub fn anon(&mut self, kind: NodeKind) -> NodeId {
        let name = format!("{}#{}", kind.word(), self.graph.nodes.len());
        self.add(&name, kind)
    }

    /// Checks the graph (see [`Graph::validate`]) and returns it.
    pub fn finish(mut self, root: NodeId) -> Result<Graph> {
        if root.index() >= self.graph.nodes.len() {
            return Err(Error::Graph(GraphError::InvalidGraph {
                node: None,
                message: "the root is not a node of the graph".into(),
            }));
        }
        if let Some(u) = self.undefined.first() {
            return Err(Error::Graph(GraphError::InvalidGraph {
                node: Some(self.graph.node(*u).name.clone()),
                message: "declared but never defined".into(),
            }));
        }
        self.graph.root = root;
        self.graph.validate()?;
        Ok(self.graph)
    }
}

fn e(x: impl Into<Expr>) -> Expr {
    x.into()
}

pub fn sphere(radius: impl Into<Expr>) -> NodeKind {
    NodeKind::Primitive {
        shape: ShapeKind::Sphere,
        args: vec![e(radius)],
    }
}

/// `box(min, max)`, named so because `box` is a Rust keyword.
pub fn cuboid(min: [f64; 3], max: [f64; 3]) -> NodeKind {
    NodeKind::Primitive {
        shape: ShapeKind::Box,
        args: min.iter().chain(max.iter()).map(|&v| e(v)).collect(),
    }
}

pub fn cylinder(y0: impl Into<Expr>, y1: impl Into<Expr>, radius: impl Into<Expr>) -> NodeKind {
    NodeKind::Primitive {
        shape: ShapeKind::Cylinder,
        args: vec![e(y0), e(y1), e(radius)],
    }
}

pub fn cone(
    y0: impl Into<Expr>,
    r0: impl Into<Expr>,
    y1: impl Into<Expr>,
    r1: impl Into<Expr>,
) -> NodeKind {
    NodeKind::Primitive {
        shape: ShapeKind::Cone,
        args: vec![e(y0), e(r0), e(y1), e(r1)],
    }
}

pub fn torus(major: impl Into<Expr>, minor: impl Into<Expr>) -> NodeKind {
    NodeKind::Primitive {
        shape: ShapeKind::Torus,
        args: vec![e(major), e(minor)],
    }
}

pub fn union(children: impl Into<Vec<NodeId>>) -> NodeKind {
    NodeKind::Csg {
        op: CsgOp::Union,
        children: children.into(),
    }
}

pub fn intersection(children: impl Into<Vec<NodeId>>) -> NodeKind {
    NodeKind::Csg {
        op: CsgOp::Intersection,
        children: children.into(),
    }
}

pub fn difference(children: impl Into<Vec<NodeId>>) -> NodeKind {
    NodeKind::Csg {
        op: CsgOp::Difference,
        children: children.into(),
    }
}

/// A T-node: `ops = [f1, …, fm]` is `f1 ∘ … ∘ fm` (the last acts on the child first).
pub fn transform(ops: impl Into<Vec<TOp>>, child: NodeId) -> NodeKind {
    NodeKind::Transform {
        ops: ops.into(),
        child,
    }
}

/// A C-node: assignments in order, scoped to `child`.
pub fn calc(assign: impl Into<Vec<(ParamId, Expr)>>, child: NodeId) -> NodeKind {
    NodeKind::Calc {
        assign: assign.into(),
        child,
    }
}

/// An S-node: `if cond { then } else { otherwise }`.
pub fn select(cond: Expr, then: NodeId, otherwise: NodeId) -> NodeKind {
    NodeKind::Select {
        branches: vec![(cond, then)],
        otherwise,
    }
}

/// A material of constant finish `finish`.
pub fn material_spec(color: [Expr; 3], finish: Finish) -> MaterialSpec {
    let f = [
        finish.ambient,
        finish.diffuse,
        finish.specular,
        finish.shininess,
        finish.reflection,
    ];
    MaterialSpec {
        color,
        finish: f.map(|v| Expr::Num(f64::from(v))),
    }
}

/// A material node with a constant colour.
pub fn material(color: [f64; 3], finish: Finish, child: NodeId) -> NodeKind {
    NodeKind::Material {
        spec: Box::new(material_spec(color.map(e), finish)),
        child,
    }
}

pub fn translate(x: impl Into<Expr>, y: impl Into<Expr>, z: impl Into<Expr>) -> TOp {
    TOp::Translate([e(x), e(y), e(z)])
}

pub fn scale(s: impl Into<Expr>) -> TOp {
    let s = e(s);
    TOp::Scale([s.clone(), s.clone(), s])
}

pub fn scale3(x: impl Into<Expr>, y: impl Into<Expr>, z: impl Into<Expr>) -> TOp {
    TOp::Scale([e(x), e(y), e(z)])
}

/// Rotation by `degrees` about `axis`, right-handed.
pub fn rotate(axis: [f64; 3], degrees: impl Into<Expr>) -> TOp {
    TOp::Rotate {
        axis: axis.map(e),
        degrees: e(degrees),
    }
}
