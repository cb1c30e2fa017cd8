//! The graph IR: a model after name resolution and typing, what the front end hands to the
//! optimizer, the emitters and the runtime (which builds its `Graph` from it). Plain data with
//! no spans: where each node was written is kept beside it, in [`Spans`].

pub use crate::expr::{Env, Expr, ParamId, ParamSet, Ty};
pub use crate::vocab::{Axis, BinOp as Op, CsgOp as Csg, Finish, Func, Shape};

/// One transform of a T-node's list, its arguments expressions of type `X`: the IR's own
/// [`Expr`], or the runtime's expression type (whose transform list adds a folded matrix). The
/// vocabulary of transforms — their names, which are affine, which expressions they read —
/// is written here once for both.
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
}

impl<X> TOp<X> {
    /// The transform's name in the language (one of [`crate::vocab::TRANSFORMS`]).
    pub fn name(&self) -> &'static str {
        use crate::vocab::TRANSFORMS;
        TRANSFORMS[match self {
            TOp::Translate(_) => 0,
            TOp::Scale(_) => 1,
            TOp::Rotate { .. } => 2,
            TOp::Taper { .. } => 3,
            TOp::Twist { .. } => 4,
            TOp::Bend { .. } => 5,
        }]
    }

    pub fn is_affine(&self) -> bool {
        matches!(self, TOp::Translate(_) | TOp::Scale(_) | TOp::Rotate { .. })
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
        }
    }

    /// The same transform with every expression rewritten by `f`.
    pub fn map<Y>(&self, mut f: impl FnMut(&X) -> Y) -> TOp<Y> {
        let mut f3 = |v: &[X; 3]| [f(&v[0]), f(&v[1]), f(&v[2])];
        match self {
            TOp::Translate(v) => TOp::Translate(f3(v)),
            TOp::Scale(v) => TOp::Scale(f3(v)),
            TOp::Rotate { axis, degrees } => {
                let axis = f3(axis);
                TOp::Rotate {
                    axis,
                    degrees: f(degrees),
                }
            }
            TOp::Taper {
                axis,
                profile,
                derivative,
            } => TOp::Taper {
                axis: *axis,
                profile: f(profile),
                derivative: f(derivative),
            },
            TOp::Twist {
                axis,
                angle,
                derivative,
            } => TOp::Twist {
                axis: *axis,
                angle: f(angle),
                derivative: f(derivative),
            },
            TOp::Bend {
                axis,
                rate,
                centre,
                region,
            } => TOp::Bend {
                axis: *axis,
                rate: f(rate),
                centre: f(centre),
                region: [f(&region[0]), f(&region[1])],
            },
        }
    }
}

impl TOp {
    /// Constant and affine: fused into a matrix once, when the model is built.
    pub fn is_constant_affine(&self) -> bool {
        self.is_affine() && self.exprs().iter().all(|e| e.is_constant())
    }
}

#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // compile-time data; the runtime boxes its material spec
pub enum Kind {
    Prim {
        shape: Shape,
        args: Vec<Expr>,
    },
    Csg {
        op: Csg,
        children: Vec<usize>,
    },
    Transform {
        ops: Vec<TOp>,
        child: usize,
    },
    Calc {
        assign: Vec<(ParamId, Expr)>,
        child: usize,
    },
    Select {
        branches: Vec<(Expr, usize)>,
        otherwise: usize,
    },
    /// Colour and finish (expressions, in the order of [`Finish::FIELDS`]).
    Material {
        color: [Expr; 3],
        finish: [Expr; 5],
        child: usize,
    },
    /// An error wherever it is reached: when the model is built, the node and `message` are
    /// reported; while rendering (in a state the build did not reach) it is empty, counted as
    /// invalid. What a `repeat` with a bad count leads to.
    Fail {
        message: String,
    },
}

/// The empty set: a union of nothing (`empty` in the language).
pub const EMPTY: Kind = Kind::Csg {
    op: Csg::Union,
    children: vec![],
};

impl Kind {
    pub fn children(&self) -> Vec<usize> {
        match self {
            Kind::Prim { .. } | Kind::Fail { .. } => vec![],
            Kind::Csg { children, .. } => children.clone(),
            Kind::Transform { child, .. }
            | Kind::Calc { child, .. }
            | Kind::Material { child, .. } => {
                vec![*child]
            }
            Kind::Select {
                branches,
                otherwise,
            } => branches
                .iter()
                .map(|b| b.1)
                .chain(std::iter::once(*otherwise))
                .collect(),
        }
    }

    pub fn children_mut(&mut self) -> Vec<&mut usize> {
        match self {
            Kind::Prim { .. } | Kind::Fail { .. } => vec![],
            Kind::Csg { children, .. } => children.iter_mut().collect(),
            Kind::Transform { child, .. }
            | Kind::Calc { child, .. }
            | Kind::Material { child, .. } => {
                vec![child]
            }
            Kind::Select {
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
            Kind::Prim { args, .. } => args.iter().collect(),
            Kind::Csg { .. } | Kind::Fail { .. } => vec![],
            Kind::Transform { ops, .. } => ops.iter().flat_map(|o| o.exprs()).collect(),
            Kind::Calc { assign, .. } => assign.iter().map(|a| &a.1).collect(),
            Kind::Select { branches, .. } => branches.iter().map(|b| &b.0).collect(),
            Kind::Material { color, finish, .. } => color.iter().chain(finish).collect(),
        }
    }

    pub fn exprs_mut(&mut self) -> Vec<&mut Expr> {
        match self {
            Kind::Prim { args, .. } => args.iter_mut().collect(),
            Kind::Csg { .. } | Kind::Fail { .. } => vec![],
            Kind::Transform { ops, .. } => ops.iter_mut().flat_map(|o| o.exprs_mut()).collect(),
            Kind::Calc { assign, .. } => assign.iter_mut().map(|a| &mut a.1).collect(),
            Kind::Select { branches, .. } => branches.iter_mut().map(|b| &mut b.0).collect(),
            Kind::Material { color, finish, .. } => {
                color.iter_mut().chain(finish.iter_mut()).collect()
            }
        }
    }

    /// Renames every parameter the node reads or assigns: `i` becomes `f(i)`.
    pub fn map_params(&mut self, f: impl Fn(ParamId) -> ParamId + Copy) {
        if let Kind::Calc { assign, .. } = self {
            for (p, _) in assign.iter_mut() {
                *p = f(*p);
            }
        }
        for e in self.exprs_mut() {
            e.map_params(f);
        }
    }

    /// Whether this is the empty set.
    pub fn is_empty_set(&self) -> bool {
        matches!(self, Kind::Csg { op: Csg::Union, children } if children.is_empty())
    }
}

#[derive(Clone, Debug)]
pub struct Node {
    pub name: String,
    /// Written inline inside another node, not named by the user.
    pub anonymous: bool,
    /// The S-node that halves a `repeat`'s range: a loop, not a recursion into smaller
    /// detail, so level of detail never ends it (it would drop instances).
    pub repeat: bool,
    pub kind: Kind,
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

/// A lowered model.
#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    pub params: Vec<Param>,
    pub nodes: Vec<Node>,
    pub root: usize,
}

impl Model {
    /// Whether any expression of the model reads the instance identity (`hash`).
    pub fn reads_hash(&self) -> bool {
        self.nodes
            .iter()
            .any(|n| n.kind.exprs().into_iter().any(Expr::reads_hash))
    }

    /// Level of detail at S-node `k` (see [`crate::cycles`]): the node its recursion ends at
    /// (its terminal branch), and for each branch (`else` last) whether it recurses. `None` for
    /// other nodes and for an S-node whose every branch recurses.
    pub fn lod_branches(&self, k: usize) -> Option<(usize, Vec<bool>)> {
        let node = self.nodes.get(k)?;
        if node.repeat || !matches!(node.kind, Kind::Select { .. }) {
            return None;
        }
        let targets = self.nodes[k].kind.children();
        let edges = |i: usize| self.nodes[i].kind.children();
        let recursing = crate::cycles::recursing_branches(self.nodes.len(), edges, k, &targets);
        crate::cycles::terminal_branch(&recursing).map(|b| (targets[b], recursing))
    }
}

/// Where each node of a [`Model`] was written, by node index: the node (its name, or the inline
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
