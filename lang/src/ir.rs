//! The graph IR: a model after name resolution and typing, what the front end hands to the
//! optimizer, the emitters and the runtime (which builds its `Graph` from it). Plain data with
//! no spans: where each node was written is kept beside it, in [`Spans`].

pub use crate::expr::{Env, Expr, ParamId, ParamSet, Ty};
pub use crate::vocab::{Axis, BinOp as Op, CsgOp as Csg, Finish, Func, Shape};

/// One transform of a T-node's list, its arguments expressions of type `X` (the one
/// [`Expr`]). The vocabulary of transforms — their names, which are affine, which expressions
/// they read — is written here once for the front end, the macro and the runtime.
#[derive(Clone, Debug, PartialEq)]
pub enum TOp<X = Expr> {
    Translate([X; 3]),
    /// Per-axis scale factors (uniform when all three are equal).
    Scale([X; 3]),
    /// Rotation by `degrees` about `axis` (right-handed; the axis need not be unit length).
    Rotate {
        axis: [X; 3],
        degrees: X,
    },
    /// Barr's taper along `axis`: the other two coordinates are scaled by `profile(coord)`;
    /// `derivative` is the profile's derivative, computed by the compiler.
    Taper {
        axis: Axis,
        profile: X,
        derivative: X,
    },
    /// Barr's twist about `axis` by `angle(coord)` radians, with its derivative.
    Twist {
        axis: Axis,
        angle: X,
        derivative: X,
    },
    /// Barr's bend along `axis` at `rate` (radians per unit) about `centre`, inside `region`.
    Bend {
        axis: Axis,
        rate: X,
        centre: X,
        region: [X; 2],
    },
    /// A run of constant affine transforms fused into one map when the model is built (the
    /// runtime does this, so no matrix is computed per ray and this crate needs no linear
    /// algebra): the 3 × 4 map's columns, x, y, z and the translation, one after another.
    Matrix([f64; 12]),
}

impl<X> TOp<X> {
    /// The transform's name in the language (one of [`crate::vocab::TRANSFORMS`]).
    pub fn name(&self) -> &'static str {
        use crate::vocab::TRANSFORMS;
        TRANSFORMS[match self {
            TOp::Matrix(_) => return "matrix",
            TOp::Translate(_) => 0,
            TOp::Scale(_) => 1,
            TOp::Rotate { .. } => 2,
            TOp::Taper { .. } => 3,
            TOp::Twist { .. } => 4,
            TOp::Bend { .. } => 5,
        }]
    }

    pub fn is_affine(&self) -> bool {
        matches!(
            self,
            TOp::Translate(_) | TOp::Scale(_) | TOp::Rotate { .. } | TOp::Matrix(_)
        )
    }

    pub fn exprs_mut(&mut self) -> Vec<&mut X> {
        match self {
            TOp::Translate(v) | TOp::Scale(v) => v.iter_mut().collect(),
            TOp::Rotate { axis, degrees } => {
                axis.iter_mut().chain(std::iter::once(degrees)).collect()
            }
            TOp::Taper {
                profile,
                derivative,
                ..
            } => vec![profile, derivative],
            TOp::Twist {
                angle, derivative, ..
            } => vec![angle, derivative],
            TOp::Bend {
                rate,
                centre,
                region,
                ..
            } => {
                let [a, b] = region;
                vec![rate, centre, a, b]
            }
            TOp::Matrix(_) => vec![],
        }
    }

    pub fn exprs(&self) -> Vec<&X> {
        match self {
            TOp::Translate(v) | TOp::Scale(v) => v.iter().collect(),
            TOp::Rotate { axis, degrees } => axis.iter().chain(std::iter::once(degrees)).collect(),
            TOp::Taper {
                profile,
                derivative,
                ..
            } => vec![profile, derivative],
            TOp::Twist {
                angle, derivative, ..
            } => vec![angle, derivative],
            TOp::Bend {
                rate,
                centre,
                region,
                ..
            } => vec![rate, centre, &region[0], &region[1]],
            TOp::Matrix(_) => vec![],
        }
    }

    /// The axis of a transform along one (taper, twist, bend).
    pub fn axis(&self) -> Option<Axis> {
        match self {
            TOp::Taper { axis, .. } | TOp::Twist { axis, .. } | TOp::Bend { axis, .. } => {
                Some(*axis)
            }
            TOp::Translate(_) | TOp::Scale(_) | TOp::Rotate { .. } | TOp::Matrix(_) => None,
        }
    }

    /// The transform named `name` with `axis` and `exprs`, as [`TOp::name`], [`TOp::axis`] and
    /// [`TOp::exprs`] give them back: the one place that builds a transform from its parts, for
    /// the encoding, [`TOp::map`] and the front end's profile transforms (the others it builds
    /// from their own syntax). `None` where the parts make no transform (a wrong axis or count,
    /// or `matrix`, which has numbers rather than expressions).
    pub fn from_parts(name: &str, axis: Option<Axis>, exprs: Vec<X>) -> Option<TOp<X>> {
        let mut e = exprs.into_iter();
        let mut next = || e.next();
        let op = match (name, axis) {
            ("translate", None) => TOp::Translate([next()?, next()?, next()?]),
            ("scale", None) => TOp::Scale([next()?, next()?, next()?]),
            ("rotate", None) => TOp::Rotate {
                axis: [next()?, next()?, next()?],
                degrees: next()?,
            },
            ("taper", Some(axis)) => TOp::Taper {
                axis,
                profile: next()?,
                derivative: next()?,
            },
            ("twist", Some(axis)) => TOp::Twist {
                axis,
                angle: next()?,
                derivative: next()?,
            },
            ("bend", Some(axis)) => TOp::Bend {
                axis,
                rate: next()?,
                centre: next()?,
                region: [next()?, next()?],
            },
            _ => return None,
        };
        e.next().is_none().then_some(op)
    }

    /// The profile of a transform `name(axis: profile)` (one of
    /// [`crate::vocab::PROFILE_TRANSFORMS`]), and where the optimizer puts its derivative.
    pub fn profile_mut(&mut self) -> Option<(&X, &mut X)> {
        match self {
            TOp::Taper {
                profile,
                derivative,
                ..
            } => Some((profile, derivative)),
            TOp::Twist {
                angle, derivative, ..
            } => Some((angle, derivative)),
            _ => None,
        }
    }

    /// The same transform with every expression rewritten by `f`.
    pub fn map<Y>(&self, f: impl FnMut(&X) -> Y) -> TOp<Y> {
        if let TOp::Matrix(m) = self {
            return TOp::Matrix(*m);
        }
        let exprs = self.exprs().into_iter().map(f).collect();
        TOp::from_parts(self.name(), self.axis(), exprs).expect("a transform's own parts")
    }
}

impl TOp {
    /// Constant and affine: fused into a matrix once, when the model is built.
    pub fn is_constant_affine(&self) -> bool {
        self.is_affine() && self.exprs().iter().all(|e| e.is_constant())
    }
}

/// Index of a node in a graph's node list.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

impl NodeId {
    /// The node at `index` (a graph has fewer than 2³² nodes: the front end refuses more).
    pub fn new(index: usize) -> NodeId {
        NodeId(index as u32)
    }

    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A material node's colour (linear RGB expressions, so a plant can vary it with depth or
/// `hash`) and finish (in the order of [`Finish::FIELDS`]).
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialSpec {
    pub color: [Expr; 3],
    pub finish: [Expr; 5],
}

impl MaterialSpec {
    /// Every expression: the colour's, then the finish's.
    pub fn exprs(&self) -> impl Iterator<Item = &Expr> {
        self.color.iter().chain(&self.finish)
    }

    pub fn exprs_mut(&mut self) -> impl Iterator<Item = &mut Expr> {
        self.color.iter_mut().chain(&mut self.finish)
    }
}

/// What a node is: the paper's primitives, CSG operators, T-, C- and S-nodes, and material.
#[derive(Clone, Debug, PartialEq)]
pub enum NodeKind {
    Primitive {
        shape: Shape,
        args: Vec<Expr>,
    },
    Csg {
        op: Csg,
        children: Vec<NodeId>,
    },
    /// T-node: `ops = [f1, …, fm]` maps the child's frame to this node's as `f1 ∘ … ∘ fm`.
    Transform {
        ops: Vec<TOp>,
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
    /// Colour and finish. (The spec is boxed: eight expressions would make every node that
    /// large.)
    Material {
        spec: Box<MaterialSpec>,
        child: NodeId,
    },
    /// An error wherever it is reached: when the model is built, the node and `message` are
    /// reported; while rendering (in a state the build did not reach) it is empty, counted as
    /// invalid. What a `repeat` with a bad count leads to.
    Fail {
        message: String,
    },
}

/// The empty set: a union of nothing (`empty` in the language).
pub const EMPTY: NodeKind = NodeKind::Csg {
    op: Csg::Union,
    children: vec![],
};

impl NodeKind {
    /// The word the language writes the node with (a shape's or an operator's name for those).
    pub fn word(&self) -> &'static str {
        match self {
            NodeKind::Primitive { shape, .. } => shape.name(),
            NodeKind::Csg { op, .. } => op.name(),
            NodeKind::Transform { .. } => "transform",
            NodeKind::Calc { .. } => "calc",
            NodeKind::Select { .. } => "if",
            NodeKind::Material { .. } => "material",
            NodeKind::Fail { .. } => "fail",
        }
    }

    pub fn children(&self) -> Vec<NodeId> {
        match self {
            NodeKind::Primitive { .. } | NodeKind::Fail { .. } => vec![],
            NodeKind::Csg { children, .. } => children.clone(),
            NodeKind::Transform { child, .. }
            | NodeKind::Calc { child, .. }
            | NodeKind::Material { child, .. } => {
                vec![*child]
            }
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

    pub fn children_mut(&mut self) -> Vec<&mut NodeId> {
        match self {
            NodeKind::Primitive { .. } | NodeKind::Fail { .. } => vec![],
            NodeKind::Csg { children, .. } => children.iter_mut().collect(),
            NodeKind::Transform { child, .. }
            | NodeKind::Calc { child, .. }
            | NodeKind::Material { child, .. } => {
                vec![child]
            }
            NodeKind::Select {
                branches,
                otherwise,
            } => branches
                .iter_mut()
                .map(|b| &mut b.1)
                .chain(std::iter::once(otherwise))
                .collect(),
        }
    }

    /// Every expression of the node.
    pub fn exprs(&self) -> Vec<&Expr> {
        match self {
            NodeKind::Primitive { args, .. } => args.iter().collect(),
            NodeKind::Csg { .. } | NodeKind::Fail { .. } => vec![],
            NodeKind::Transform { ops, .. } => ops.iter().flat_map(|o| o.exprs()).collect(),
            NodeKind::Calc { assign, .. } => assign.iter().map(|a| &a.1).collect(),
            NodeKind::Select { branches, .. } => branches.iter().map(|b| &b.0).collect(),
            NodeKind::Material { spec, .. } => spec.exprs().collect(),
        }
    }

    pub fn exprs_mut(&mut self) -> Vec<&mut Expr> {
        match self {
            NodeKind::Primitive { args, .. } => args.iter_mut().collect(),
            NodeKind::Csg { .. } | NodeKind::Fail { .. } => vec![],
            NodeKind::Transform { ops, .. } => ops.iter_mut().flat_map(|o| o.exprs_mut()).collect(),
            NodeKind::Calc { assign, .. } => assign.iter_mut().map(|a| &mut a.1).collect(),
            NodeKind::Select { branches, .. } => branches.iter_mut().map(|b| &mut b.0).collect(),
            NodeKind::Material { spec, .. } => spec.exprs_mut().collect(),
        }
    }

    /// Renames every parameter the node reads or assigns: `i` becomes `f(i)`.
    pub fn map_params(&mut self, f: impl Fn(ParamId) -> ParamId + Copy) {
        if let NodeKind::Calc { assign, .. } = self {
            for (p, _) in assign.iter_mut() {
                *p = f(*p);
            }
        }
        for e in self.exprs_mut() {
            e.map_params(f);
        }
    }

    /// A T-node whose whole list is constant and affine: fused into one map once, when the
    /// model is built (the prepared graph's fixed maps, which compiled code indexes).
    pub fn is_fixed_transform(&self) -> bool {
        matches!(self, NodeKind::Transform { ops, .. } if ops.iter().all(TOp::is_constant_affine))
    }

    /// Whether this is the empty set.
    pub fn is_empty_set(&self) -> bool {
        matches!(self, NodeKind::Csg { op: Csg::Union, children } if children.is_empty())
    }
}

#[derive(Clone, Debug)]
pub struct Node {
    pub name: String,
    /// Written inline inside another node, not named by the user.
    pub anonymous: bool,
    /// What an S-node is there for, beyond its conditions (a plain node for every other).
    pub role: Role,
    pub kind: NodeKind,
}

/// What an S-node is made for, which level of detail reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Role {
    /// As written: level of detail may end a recursion through it at its terminal branch.
    #[default]
    Plain,
    /// The S-node that halves a `repeat`'s range: a loop, not a recursion into smaller
    /// detail, so level of detail never ends it (it would drop instances).
    Repeat,
    /// `detail { full } else { coarse }`: its one branch, always taken, is the full body;
    /// level of detail takes `else`, the coarse body, where the instance (the full body's box)
    /// is smaller on screen than it asks.
    Detail,
}

#[derive(Clone, Debug)]
pub struct Param {
    pub name: String,
    pub default: f64,
    /// Set only by the model itself (a `repeat`'s index and range): not settable from outside,
    /// and not shown among the parameters.
    pub local: bool,
    /// The values it may take, both ends included (`param depth = 6 in 0..12;`): what a
    /// preview's slider spans, and a value outside is refused.
    pub range: Option<[f64; 2]>,
}

/// A lowered model: a cyclic CSG graph over f64 parameters, what the macro emits and the
/// runtime prepares and runs.
#[derive(Clone, Debug)]
pub struct Graph {
    pub name: String,
    pub params: Vec<Param>,
    pub nodes: Vec<Node>,
    pub root: NodeId,
}

impl Graph {
    pub fn node(&self, id: NodeId) -> &Node {
        &self.nodes[id.index()]
    }

    /// The children of node `i` as indices, in order (what the cycle rules of
    /// [`crate::cycles`] walk).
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
            .map(ParamId::new)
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
    pub fn values_with(&self, overrides: &[(String, f64)]) -> Result<Vec<f64>, GraphError> {
        let mut v = self.defaults();
        for (name, value) in overrides {
            let Some(id) = self.param_id(name) else {
                // A used system's parameter (`Palm.height`) is the use's to set.
                if let Some((system, p)) = name
                    .split_once('.')
                    .filter(|_| self.params.iter().any(|q| q.local && q.name == *name))
                {
                    return Err(GraphError::InvalidParameter {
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
                return Err(GraphError::UnknownParameter {
                    model: self.name.clone(),
                    name: name.clone(),
                    valid: self.param_names(),
                });
            };
            if !value.is_finite() {
                return Err(GraphError::InvalidParameter {
                    name: name.clone(),
                    message: format!("{value} is not a finite number"),
                });
            }
            if let Some([lo, hi]) = self.params[id.index()].range {
                if !(lo..=hi).contains(value) {
                    return Err(GraphError::InvalidParameter {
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

    /// Structural checks: children exist, expressions name declared parameters, arities
    /// match, and every cycle passes an S-node (else it cannot terminate). What the front end
    /// makes passes; a graph built by hand or decoded from elsewhere is checked here.
    pub fn validate(&self) -> Result<(), GraphError> {
        let n = self.nodes.len();
        let bad = |node: &Node, message: String| GraphError::InvalidGraph {
            node: Some(node.name.clone()),
            message,
        };
        if self.params.len() > ParamSet::MAX_PARAMS {
            return Err(GraphError::InvalidGraph {
                node: None,
                message: format!(
                    "{} parameters; at most {} are supported",
                    self.params.len(),
                    ParamSet::MAX_PARAMS
                ),
            });
        }
        if self.root.index() >= n {
            return Err(GraphError::InvalidGraph {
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
                NodeKind::Csg { op, children } if children.is_empty() && *op != Csg::Union => {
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
        let edges = |i: usize| match &self.nodes[i].kind {
            NodeKind::Select { .. } => vec![],
            _ => self.child_indices(i),
        };
        let Some(cycle) = crate::cycles::cycle_without_select(n, edges) else {
            return Ok(());
        };
        let names: Vec<&str> = cycle.iter().map(|&k| self.nodes[k].name.as_str()).collect();
        Err(GraphError::InvalidGraph {
            node: Some(self.nodes[cycle[0]].name.clone()),
            message: format!(
                "the cycle {} has no S-node (`if`) on it, so it never terminates",
                names.join(" -> ")
            ),
        })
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
                    NodeKind::Fail { .. } => {}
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
                    b += ops.len() * std::mem::size_of::<TOp>();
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

    /// Whether any expression of the model reads the instance identity (`hash`).
    pub fn reads_hash(&self) -> bool {
        self.nodes
            .iter()
            .any(|n| n.kind.exprs().into_iter().any(Expr::reads_hash))
    }

    /// Whether level of detail changes anything in this model: some S-node has a terminal
    /// branch (a recursion it can end, or a `detail` node's coarse body).
    pub fn has_level_of_detail(&self) -> bool {
        (0..self.nodes.len()).any(|k| self.lod_branches(k).is_some())
    }

    /// Level of detail at S-node `k` (see [`crate::cycles`]): the node its recursion ends at
    /// (its terminal branch), and for each branch (`else` last) whether it recurses. `None` for
    /// other nodes and for an S-node whose every branch recurses.
    pub fn lod_branches(&self, k: usize) -> Option<(NodeId, Vec<bool>)> {
        let node = self.nodes.get(k)?;
        let NodeKind::Select {
            branches,
            otherwise,
        } = &node.kind
        else {
            return None;
        };
        match node.role {
            Role::Repeat => return None,
            // The full body (the branch always taken) gives way to the coarse one.
            Role::Detail => {
                return Some((
                    *otherwise,
                    vec![true; branches.len()]
                        .into_iter()
                        .chain([false])
                        .collect(),
                ))
            }
            Role::Plain => {}
        }
        let targets = self.child_indices(k);
        let edges = |i: usize| self.child_indices(i);
        let recursing = crate::cycles::recursing_branches(self.nodes.len(), edges, k, &targets);
        crate::cycles::terminal_branch(&recursing).map(|b| (NodeId::new(targets[b]), recursing))
    }
}

/// What is wrong with a graph or with the parameter values asked of it. (The runtime's error
/// type takes these in and says them.)
#[derive(Clone, Debug, PartialEq)]
pub enum GraphError {
    /// The graph's structure is wrong (a dangling child, a cycle that cannot terminate, …).
    InvalidGraph {
        node: Option<String>,
        message: String,
    },
    /// A parameter name the model does not have.
    UnknownParameter {
        model: String,
        name: String,
        valid: Vec<String>,
    },
    /// A parameter value that cannot be used.
    InvalidParameter { name: String, message: String },
}

/// The node a user wrote, for a message: an inline node is named after the node it is written
/// in and its place there (`fan.2`), which no file says; a used system's keeps its system
/// (`Palm::frond.3` → `Palm::frond`). The error keeps the full name: it finds the node's place.
pub fn user_node(name: &str) -> &str {
    let from = name.rfind("::").map_or(0, |i| i + 2);
    match name[from..].find('.') {
        Some(dot) => &name[..from + dot],
        None => name,
    }
}

impl std::fmt::Display for GraphError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GraphError::InvalidGraph {
                node: Some(n),
                message,
            } => write!(f, "invalid graph at node `{}`: {message}", user_node(n)),
            GraphError::InvalidGraph {
                node: None,
                message,
            } => write!(f, "invalid graph: {message}"),
            GraphError::UnknownParameter { model, name, valid } => write!(
                f,
                "model `{model}` has no parameter `{name}`; its parameters are: {}",
                if valid.is_empty() {
                    "(none)".to_string()
                } else {
                    valid.join(", ")
                }
            ),
            GraphError::InvalidParameter { name, message } => {
                write!(f, "parameter `{name}`: {message}")
            }
        }
    }
}

impl std::error::Error for GraphError {}

/// Where each node of a [`Graph`] was written, by node index: the node (its name, or the inline
/// expression), and the arguments of a primitive or the transforms of a T-node. `S` is the
/// front end's span type; the IR itself carries none.
#[derive(Clone, Debug)]
pub struct Spans<S> {
    pub node: Vec<S>,
    pub parts: Vec<Vec<S>>,
}

/// `SierpinskiTet` → `sierpinski_tet`: the model's name in the CLI and in its graph.
pub fn snake_case(s: &str) -> String {
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if c.is_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.extend(c.to_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

/// A model file's `scene { … }` block, evaluated: what it says, and nothing for what it leaves
/// to the defaults (the runtime's studio scene and render settings).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    pub camera: Option<[f64; 3]>,
    pub look_at: Option<[f64; 3]>,
    pub up: Option<[f64; 3]>,
    /// Horizontal field of view, degrees.
    pub fov: Option<f64>,
    /// Replace the default lights when not empty.
    pub lights: Vec<Light>,
    pub ambient: Option<[f64; 3]>,
    /// (horizon, zenith); the same twice for a plain sky.
    pub sky: Option<([f64; 3], [f64; 3])>,
    pub ground: Option<Ground>,
    /// The ground's mirror reflection weight, whatever its kind (else its kind's own).
    pub ground_reflection: Option<f64>,
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub spp: Option<u32>,
    pub bounces: Option<u32>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    Point {
        position: [f64; 3],
        color: [f64; 3],
    },
    /// `direction` points from the scene towards the light.
    Directional {
        direction: [f64; 3],
        color: [f64; 3],
    },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ground {
    /// No ground plane.
    None,
    /// The studio's grey checkered floor at `height`.
    Studio {
        height: f64,
    },
    Plain {
        height: f64,
        color: [f64; 3],
    },
    Checker {
        height: f64,
        a: [f64; 3],
        b: [f64; 3],
        size: f64,
    },
    /// A lawn at `height`: patches of greens.
    Grass {
        height: f64,
    },
}
