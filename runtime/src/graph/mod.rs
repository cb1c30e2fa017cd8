//! The graph IR (paper §2): a cyclic CSG graph of primitives, CSG operators, T-nodes
//! (`Transform`), C-nodes (`Calc`), S-nodes (`Select`) and material nodes, over f64 parameters.
//! The compiler emits the same graph as data. Beside it: its prepared form with the bounds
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
pub mod prepared;
pub mod stats;

use crate::error::{Error, Result};
use crate::expr::{Env, Expr, ParamId, ParamSet};
use crate::geometry::material::Finish;
use crate::geometry::primitive::ShapeKind;
use crate::geometry::transform::TransformOp;
use nlcsg_lang::ir;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

impl NodeId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

pub use nlcsg_lang::vocab::CsgOp;

/// A material node's colour (linear RGB expressions, so a plant can vary it with depth or
/// `hash`) and finish.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialSpec {
    pub color: [Expr; 3],
    /// The finish fields, in the order of `nlcsg_lang::vocab::Finish::FIELDS`.
    pub finish: [Expr; 5],
}

impl MaterialSpec {
    /// A material of constant finish `finish`.
    pub fn new(color: [Expr; 3], finish: Finish) -> MaterialSpec {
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

    /// Every expression: the colour's, then the finish's.
    pub fn exprs(&self) -> impl Iterator<Item = &Expr> {
        self.color.iter().chain(&self.finish)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum NodeKind {
    Primitive {
        shape: ShapeKind,
        args: Vec<Expr>,
    },
    Csg {
        op: CsgOp,
        children: Vec<NodeId>,
    },
    /// T-node: `ops = [f1, …, fm]` maps the child's frame to this node's as `f1 ∘ … ∘ fm`.
    Transform {
        ops: Vec<TransformOp>,
        child: NodeId,
    },
    /// C-node: assignments in order, scoped to the subgraph below.
    Calc {
        assign: Vec<(ParamId, Expr)>,
        child: NodeId,
    },
    /// S-node: the first branch whose condition holds, else `otherwise`.
    Select {
        branches: Vec<(Expr, NodeId)>,
        otherwise: NodeId,
    },
    /// (The spec is boxed: eight expressions would make every node that large.)
    Material {
        spec: Box<MaterialSpec>,
        child: NodeId,
    },
    /// An error wherever it is reached: when the model is built, the node and `message` are
    /// reported; while rendering (in a state the build did not reach) it is empty, counted as
    /// invalid. What a `repeat` with a bad range leads to.
    Fail {
        message: String,
    },
    /// A node declared but not yet defined (only while building).
    Undefined,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    pub name: String,
    pub kind: NodeKind,
    /// The S-node of a `repeat` (see `nlcsg_lang::ir::Node::repeat`): level of detail never
    /// ends it.
    pub repeat: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub name: String,
    pub default: f64,
    /// Set only by the model itself (a `repeat`'s index and range): not settable by name.
    pub local: bool,
    /// The values it may take, both ends included (see `nlcsg_lang::ir::Param::range`).
    pub range: Option<[f64; 2]>,
}

/// A model: parameters with defaults, nodes, and the root.
#[derive(Clone, Debug, PartialEq)]
pub struct Graph {
    pub name: String,
    pub params: Vec<Param>,
    pub nodes: Vec<Node>,
    pub root: NodeId,
}

impl NodeKind {
    /// The children, in order.
    pub fn children(&self) -> Vec<NodeId> {
        match self {
            NodeKind::Primitive { .. } | NodeKind::Fail { .. } | NodeKind::Undefined => vec![],
            NodeKind::Csg { children, .. } => children.clone(),
            NodeKind::Transform { child, .. }
            | NodeKind::Calc { child, .. }
            | NodeKind::Material { child, .. } => vec![*child],
            NodeKind::Select {
                branches,
                otherwise,
            } => branches
                .iter()
                .map(|b| b.1)
                .chain(std::iter::once(*otherwise))
                .collect(),
        }
    }

    fn exprs(&self) -> Vec<&Expr> {
        match self {
            NodeKind::Primitive { args, .. } => args.iter().collect(),
            NodeKind::Transform { ops, .. } => ops.iter().flat_map(|o| o.exprs()).collect(),
            NodeKind::Calc { assign, .. } => assign.iter().map(|a| &a.1).collect(),
            NodeKind::Select { branches, .. } => branches.iter().map(|b| &b.0).collect(),
            NodeKind::Material { spec, .. } => spec.exprs().collect(),
            NodeKind::Csg { .. } | NodeKind::Fail { .. } | NodeKind::Undefined => vec![],
        }
    }
}

impl Graph {
    pub fn node(&self, id: NodeId) -> &Node {
        &self.nodes[id.index()]
    }

    /// The children of node `i` as indices, in order (what the cycle rules of
    /// `nlcsg_lang::cycles` walk).
    pub fn child_indices(&self, i: usize) -> Vec<usize> {
        self.nodes[i]
            .kind
            .children()
            .iter()
            .map(|c| c.index())
            .collect()
    }

    /// The parameter a user can set by `name` (not a local one).
    pub fn param_id(&self, name: &str) -> Option<ParamId> {
        self.params
            .iter()
            .position(|p| p.name == name && !p.local)
            .map(|i| ParamId(i as u16))
    }

    /// The names of the parameters a user can set.
    pub fn param_names(&self) -> Vec<String> {
        self.params
            .iter()
            .filter(|p| !p.local)
            .map(|p| p.name.clone())
            .collect()
    }

    /// The default parameter values.
    pub fn defaults(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.default).collect()
    }

    /// The defaults with `overrides` applied by name; unknown names and non-finite values are
    /// errors that say which.
    pub fn values_with(&self, overrides: &[(String, f64)]) -> Result<Vec<f64>> {
        let mut v = self.defaults();
        for (name, value) in overrides {
            let Some(id) = self.param_id(name) else {
                // A used system's parameter (`Palm.height`) is the use's to set.
                if let Some((system, p)) = name
                    .split_once('.')
                    .filter(|_| self.params.iter().any(|q| q.local && q.name == *name))
                {
                    return Err(Error::InvalidParameter {
                        name: name.clone(),
                        message: format!(
                            "it is `{system}`'s, set where `{system}` is used \
                             (`{system}({p}: …)`, its default where the use leaves it out), not \
                             from outside: give `{}` a parameter of its own and pass it on \
                             (`param {p} = …;` and `{system}({p}: {p})`)",
                            self.name
                        ),
                    });
                }
                return Err(Error::UnknownParameter {
                    model: self.name.clone(),
                    name: name.clone(),
                    valid: self.param_names(),
                });
            };
            if !value.is_finite() {
                return Err(Error::InvalidParameter {
                    name: name.clone(),
                    message: format!("{value} is not a finite number"),
                });
            }
            if let Some([lo, hi]) = self.params[id.index()].range {
                if !(lo..=hi).contains(value) {
                    return Err(Error::InvalidParameter {
                        name: name.clone(),
                        message: format!(
                            "{value} is outside the values the model allows, {lo} to {hi} (its `in {lo}..{hi}`)"
                        ),
                    });
                }
            }
            v[id.index()] = *value;
        }
        Ok(v)
    }

    /// Structural checks: children exist, every node is defined, expressions name declared
    /// parameters, arities match, and every cycle passes an S-node (else it cannot terminate).
    pub fn validate(&self) -> Result<()> {
        let n = self.nodes.len();
        let bad = |node: &Node, message: String| Error::InvalidGraph {
            node: Some(node.name.clone()),
            message,
        };
        if self.params.len() > ParamSet::MAX_PARAMS {
            return Err(Error::InvalidGraph {
                node: None,
                message: format!(
                    "{} parameters; at most {} are supported",
                    self.params.len(),
                    ParamSet::MAX_PARAMS
                ),
            });
        }
        if self.root.index() >= n {
            return Err(Error::InvalidGraph {
                node: None,
                message: "the root is not a node of the graph".into(),
            });
        }
        for node in &self.nodes {
            for c in node.kind.children() {
                if c.index() >= n {
                    return Err(bad(node, format!("child #{} does not exist", c.0)));
                }
            }
            for e in node.kind.exprs() {
                let reads = e.read_set();
                if let Some(p) = reads.params().find(|p| p.index() >= self.params.len()) {
                    return Err(bad(node, format!("reads undeclared parameter #{}", p.0)));
                }
            }
            match &node.kind {
                NodeKind::Undefined => {
                    return Err(bad(node, "declared but never defined".into()));
                }
                NodeKind::Primitive { shape, args } if args.len() != shape.arg_names().len() => {
                    return Err(bad(
                        node,
                        format!(
                            "{} takes {} arguments ({}), got {}",
                            shape.name(),
                            shape.arg_names().len(),
                            shape.arg_names().join(", "),
                            args.len()
                        ),
                    ));
                }
                NodeKind::Csg { op, children } if children.is_empty() && *op != CsgOp::Union => {
                    return Err(bad(node, format!("{} with no children", op.name())));
                }
                NodeKind::Calc { assign, .. } => {
                    if let Some((p, _)) = assign.iter().find(|a| a.0.index() >= self.params.len()) {
                        return Err(bad(node, format!("assigns undeclared parameter #{}", p.0)));
                    }
                }
                _ => {}
            }
        }
        self.check_cycles_pass_select()
    }

    /// A cycle with no S-node on it recurses forever for every parameter value.
    fn check_cycles_pass_select(&self) -> Result<()> {
        let edges = |i: usize| self.plain_edges(i).iter().map(|c| c.index()).collect();
        let Some(cycle) = nlcsg_lang::cycles::cycle_without_select(self.nodes.len(), edges) else {
            return Ok(());
        };
        let names: Vec<&str> = cycle.iter().map(|&k| self.nodes[k].name.as_str()).collect();
        Err(Error::InvalidGraph {
            node: Some(self.nodes[cycle[0]].name.clone()),
            message: format!(
                "the cycle {} has no S-node (`if`) on it, so it never terminates",
                names.join(" -> ")
            ),
        })
    }

    fn plain_edges(&self, i: usize) -> Vec<NodeId> {
        match &self.nodes[i].kind {
            NodeKind::Select { .. } => vec![],
            k => k.children(),
        }
    }

    /// For every node, the parameters its subgraph's geometry reads on entry (including the
    /// instance identity where `hash` is used). Material colours are left out: a colour that no
    /// geometry depends on must not split the bounds cache.
    pub fn geometry_reads(&self) -> Vec<ParamSet> {
        let mut reads = vec![ParamSet::default(); self.nodes.len()];
        loop {
            let mut changed = false;
            for (i, node) in self.nodes.iter().enumerate() {
                let mut s = ParamSet::default();
                match &node.kind {
                    NodeKind::Primitive { args, .. } => args.iter().for_each(|a| a.reads(&mut s)),
                    NodeKind::Csg { children, .. } => {
                        for c in children {
                            s = s.union(reads[c.index()]);
                        }
                        // Children of a CSG node are distinct instances: `hash` below depends on
                        // the instance identity, which this node passes on.
                    }
                    NodeKind::Transform { ops, child } => {
                        ops.iter()
                            .flat_map(|o| o.exprs())
                            .for_each(|e| e.reads(&mut s));
                        // A profile's axis coordinate is bound by the transform itself.
                        s = s.without_coord();
                        s = s.union(reads[child.index()]);
                    }
                    NodeKind::Calc { assign, child } => {
                        let mut assigned = ParamSet::default();
                        let mut own = ParamSet::default();
                        for (p, e) in assign {
                            // Reads before assignment in this C-node come from the entry state.
                            own = own.union(e.read_set().minus(assigned));
                            assigned.insert(*p);
                        }
                        s = own.union(reads[child.index()].minus(assigned));
                    }
                    NodeKind::Select {
                        branches,
                        otherwise,
                    } => {
                        for (cond, c) in branches {
                            cond.reads(&mut s);
                            s = s.union(reads[c.index()]);
                        }
                        s = s.union(reads[otherwise.index()]);
                    }
                    NodeKind::Material { child, .. } => s = reads[child.index()],
                    NodeKind::Fail { .. } | NodeKind::Undefined => {}
                }
                if s != reads[i] {
                    reads[i] = reads[i].union(s);
                    changed = true;
                }
            }
            if !changed {
                return reads;
            }
        }
    }

    /// Constant folding: expressions fold, and T-node lists whose arguments are all constant
    /// become one matrix, computed once here and not per ray.
    pub fn folded(&self) -> Graph {
        let env = Env::empty();
        let mut g = self.clone();
        for node in &mut g.nodes {
            match &mut node.kind {
                NodeKind::Primitive { args, .. } => args.iter_mut().for_each(|a| *a = a.folded()),
                NodeKind::Transform { ops, .. } => {
                    for op in ops.iter_mut() {
                        *op = fold_op(op);
                    }
                    *ops = fuse_constant_runs(ops, &env);
                }
                NodeKind::Calc { assign, .. } => assign.iter_mut().for_each(|a| a.1 = a.1.folded()),
                NodeKind::Select { branches, .. } => {
                    branches.iter_mut().for_each(|b| b.0 = b.0.folded())
                }
                NodeKind::Material { spec, .. } => spec
                    .color
                    .iter_mut()
                    .chain(&mut spec.finish)
                    .for_each(|c| *c = c.folded()),
                NodeKind::Csg { .. } | NodeKind::Fail { .. } | NodeKind::Undefined => {}
            }
        }
        g
    }

    /// Approximate bytes the graph occupies in memory.
    pub fn heap_bytes(&self) -> usize {
        let mut b = std::mem::size_of::<Graph>() + self.name.len();
        b += self.params.len() * std::mem::size_of::<Param>();
        b += self.params.iter().map(|p| p.name.len()).sum::<usize>();
        for node in &self.nodes {
            b += std::mem::size_of::<Node>() + node.name.len();
            // A transform op holds its expressions inline: its size counts them once.
            let inline = match &node.kind {
                NodeKind::Transform { ops, .. } => {
                    b += ops.len() * std::mem::size_of::<TransformOp>();
                    0
                }
                _ => std::mem::size_of::<Expr>(),
            };
            b += node
                .kind
                .exprs()
                .iter()
                .map(|e| inline + e.heap_bytes())
                .sum::<usize>();
            b += node.kind.children().len() * std::mem::size_of::<NodeId>();
        }
        b
    }
}

fn fold_op(op: &TransformOp) -> TransformOp {
    op.map_exprs(Expr::folded)
}

/// Replaces each run of two or more adjacent constant affine transforms by its matrix (one for
/// a wholly constant affine list), computed once here and not per ray.
fn fuse_constant_runs(ops: &[TransformOp], env: &Env) -> Vec<TransformOp> {
    let constant =
        |o: &TransformOp| o.is_affine() && o.exprs().iter().all(|e| e.as_const().is_some());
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
                .filter_map(|o| o.value(env))
                .fold(glam::DAffine3::IDENTITY, |acc, v| acc * v.matrix());
            out.push(TransformOp::Matrix(m));
            i = j;
        } else {
            out.push(ops[i].clone());
            i += 1;
        }
    }
    out
}

/// The runtime graph of a model compiled by the language's front end: what `pl_system!`'s
/// `graph()` and a model file loaded at run time both go through, so they cannot differ.
/// Booleans become 1.0 and 0.0 (the runtime evaluates conditions as "not 0").
impl Graph {
    pub fn from_ir(m: &ir::Model) -> Graph {
        Graph {
            name: ir::snake_case(&m.name),
            params: m
                .params
                .iter()
                .map(|p| Param {
                    name: p.name.clone(),
                    default: p.default,
                    local: p.local,
                    range: p.range,
                })
                .collect(),
            nodes: m
                .nodes
                .iter()
                .map(|n| Node {
                    name: n.name.clone(),
                    kind: node_kind_from_ir(&n.kind),
                    repeat: n.repeat,
                })
                .collect(),
            root: node_id(m.root),
        }
    }
}

fn node_id(i: usize) -> NodeId {
    NodeId(i as u32)
}

fn op_from_ir(o: &ir::TOp) -> TransformOp {
    TransformOp::Op(o.clone())
}

fn node_kind_from_ir(k: &ir::Kind) -> NodeKind {
    match k {
        ir::Kind::Prim { shape, args } => NodeKind::Primitive {
            shape: *shape,
            args: args.clone(),
        },
        ir::Kind::Csg { op, children } => NodeKind::Csg {
            op: *op,
            children: children.iter().copied().map(node_id).collect(),
        },
        ir::Kind::Transform { ops, child } => NodeKind::Transform {
            ops: ops.iter().map(op_from_ir).collect(),
            child: node_id(*child),
        },
        ir::Kind::Calc { assign, child } => NodeKind::Calc {
            assign: assign.clone(),
            child: node_id(*child),
        },
        ir::Kind::Select {
            branches,
            otherwise,
        } => NodeKind::Select {
            branches: branches
                .iter()
                .map(|(c, n)| (c.clone(), node_id(*n)))
                .collect(),
            otherwise: node_id(*otherwise),
        },
        ir::Kind::Material {
            color,
            finish,
            child,
        } => NodeKind::Material {
            spec: Box::new(MaterialSpec {
                color: color.clone(),
                finish: finish.clone(),
            }),
            child: node_id(*child),
        },
        ir::Kind::Fail { message } => NodeKind::Fail {
            message: message.clone(),
        },
    }
}
