/// Two levels of a tiny tree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tiny {
    pub depth: f64,
    pub spread: f64,
}
impl ::core::default::Default for Tiny {
    fn default() -> Self {
        Tiny { depth: 2f64, spread: 30f64 }
    }
}
impl Tiny {
    /// The parameters at their defaults.
    pub fn new() -> Self {
        <Self as ::core::default::Default>::default()
    }
    /// Sets `depth` (default 2).
    pub fn depth(mut self, value: f64) -> Self {
        self.depth = value;
        self
    }
    /// Sets `spread` (default 30).
    pub fn spread(mut self, value: f64) -> Self {
        self.spread = value;
        self
    }
    /// Checks the model at these parameter values and builds its specialized renderer.
    pub fn build(self) -> ::nlcsg::runtime::error::Result<TinyModel> {
        TinyModel::new(self, ::nlcsg::runtime::prepared::Options::default())
    }
    /// As [`Self::build`], with other preparation options (refinement, caps).
    pub fn build_with(
        self,
        options: ::nlcsg::runtime::prepared::Options,
    ) -> ::nlcsg::runtime::error::Result<TinyModel> {
        TinyModel::new(self, options)
    }
}
impl ::nlcsg::runtime::system::System for Tiny {
    type Compiled = TinyModel;
    const NAME: &'static str = "tiny";
    fn graph() -> ::nlcsg::runtime::graph::Graph {
        ::nlcsg::runtime::graph::Graph::from_ir(
            &{
                #[allow(unused_imports)]
                use ::nlcsg::runtime::lang::ir::{
                    Axis, Csg, Finish, Func, Kind, Model, Node, Op, Param, Shape, TOp, E,
                };
                Model {
                    name: ::std::string::String::from("Tiny"),
                    params: ::std::vec::Vec::from([
                        Param {
                            name: ::std::string::String::from("depth"),
                            default: 2f64,
                        },
                        Param {
                            name: ::std::string::String::from("spread"),
                            default: 30f64,
                        },
                    ]),
                    nodes: ::std::vec::Vec::from([
                        Node {
                            name: ::std::string::String::from("tree"),
                            anonymous: false,
                            kind: Kind::Select {
                                branches: ::std::vec::Vec::from([
                                    (
                                        E::Bin(
                                            Op::Gt,
                                            ::std::boxed::Box::new(E::Param(0usize)),
                                            ::std::boxed::Box::new(E::Num(0f64)),
                                        ),
                                        1usize,
                                    ),
                                ]),
                                otherwise: 5usize,
                            },
                        },
                        Node {
                            name: ::std::string::String::from("tree.0"),
                            anonymous: true,
                            kind: Kind::Calc {
                                assign: ::std::vec::Vec::from([
                                    (
                                        0usize,
                                        E::Bin(
                                            Op::Sub,
                                            ::std::boxed::Box::new(E::Param(0usize)),
                                            ::std::boxed::Box::new(E::Num(1f64)),
                                        ),
                                    ),
                                ]),
                                child: 2usize,
                            },
                        },
                        Node {
                            name: ::std::string::String::from("tree.1"),
                            anonymous: true,
                            kind: Kind::Csg {
                                op: Csg::Union,
                                children: ::std::vec::Vec::from([3usize, 4usize]),
                            },
                        },
                        Node {
                            name: ::std::string::String::from("tree.2"),
                            anonymous: true,
                            kind: Kind::Prim {
                                shape: Shape::Cylinder,
                                args: ::std::vec::Vec::from([
                                    E::Num(0f64),
                                    E::Num(1f64),
                                    E::Num(0.1f64),
                                ]),
                            },
                        },
                        Node {
                            name: ::std::string::String::from("tree.3"),
                            anonymous: true,
                            kind: Kind::Transform {
                                ops: ::std::vec::Vec::from([
                                    TOp::Translate([E::Num(0f64), E::Num(1f64), E::Num(0f64)]),
                                    TOp::Rotate {
                                        axis: [E::Num(0f64), E::Num(0f64), E::Num(1f64)],
                                        degrees: E::Param(1usize),
                                    },
                                    TOp::Scale([
                                        E::Num(0.75f64),
                                        E::Num(0.75f64),
                                        E::Num(0.75f64),
                                    ]),
                                ]),
                                child: 0usize,
                            },
                        },
                        Node {
                            name: ::std::string::String::from("tree.4"),
                            anonymous: true,
                            kind: Kind::Material {
                                color: [E::Num(0.2f64), E::Num(0.6f64), E::Num(0.1f64)],
                                finish: Finish {
                                    ambient: 0.12f64,
                                    diffuse: 0.75f64,
                                    specular: 0.35f64,
                                    shininess: 40f64,
                                    reflection: 0f64,
                                },
                                child: 6usize,
                            },
                        },
                        Node {
                            name: ::std::string::String::from("tree.5"),
                            anonymous: true,
                            kind: Kind::Prim {
                                shape: Shape::Sphere,
                                args: ::std::vec::Vec::from([E::Num(0.2f64)]),
                            },
                        },
                    ]),
                    root: 0usize,
                }
            },
        )
    }
    fn unoptimized_graph() -> ::nlcsg::runtime::graph::Graph {
        ::nlcsg::runtime::graph::Graph::from_ir(
            &{
                #[allow(unused_imports)]
                use ::nlcsg::runtime::lang::ir::{
                    Axis, Csg, Finish, Func, Kind, Model, Node, Op, Param, Shape, TOp, E,
                };
                Model {
                    name: ::std::string::String::from("Tiny"),
                    params: ::std::vec::Vec::from([
                        Param {
                            name: ::std::string::String::from("depth"),
                            default: 2f64,
                        },
                        Param {
                            name: ::std::string::String::from("spread"),
                            default: 30f64,
                        },
                    ]),
                    nodes: ::std::vec::Vec::from([
                        Node {
                            name: ::std::string::String::from("tree"),
                            anonymous: false,
                            kind: Kind::Select {
                                branches: ::std::vec::Vec::from([
                                    (
                                        E::Bin(
                                            Op::Gt,
                                            ::std::boxed::Box::new(E::Param(0usize)),
                                            ::std::boxed::Box::new(E::Num(0f64)),
                                        ),
                                        2usize,
                                    ),
                                ]),
                                otherwise: 6usize,
                            },
                        },
                        Node {
                            name: ::std::string::String::from("spare"),
                            anonymous: false,
                            kind: Kind::Prim {
                                shape: Shape::Sphere,
                                args: ::std::vec::Vec::from([E::Num(1f64)]),
                            },
                        },
                        Node {
                            name: ::std::string::String::from("tree.0"),
                            anonymous: true,
                            kind: Kind::Calc {
                                assign: ::std::vec::Vec::from([
                                    (
                                        0usize,
                                        E::Bin(
                                            Op::Sub,
                                            ::std::boxed::Box::new(E::Param(0usize)),
                                            ::std::boxed::Box::new(E::Num(1f64)),
                                        ),
                                    ),
                                ]),
                                child: 3usize,
                            },
                        },
                        Node {
                            name: ::std::string::String::from("tree.1"),
                            anonymous: true,
                            kind: Kind::Csg {
                                op: Csg::Union,
                                children: ::std::vec::Vec::from([4usize, 5usize]),
                            },
                        },
                        Node {
                            name: ::std::string::String::from("tree.2"),
                            anonymous: true,
                            kind: Kind::Prim {
                                shape: Shape::Cylinder,
                                args: ::std::vec::Vec::from([
                                    E::Num(0f64),
                                    E::Num(1f64),
                                    E::Num(0.1f64),
                                ]),
                            },
                        },
                        Node {
                            name: ::std::string::String::from("tree.3"),
                            anonymous: true,
                            kind: Kind::Transform {
                                ops: ::std::vec::Vec::from([
                                    TOp::Translate([E::Num(0f64), E::Num(1f64), E::Num(0f64)]),
                                    TOp::Rotate {
                                        axis: [E::Num(0f64), E::Num(0f64), E::Num(1f64)],
                                        degrees: E::Param(1usize),
                                    },
                                    TOp::Scale([
                                        E::Bin(
                                            Op::Add,
                                            ::std::boxed::Box::new(E::Num(0.5f64)),
                                            ::std::boxed::Box::new(E::Num(0.25f64)),
                                        ),
                                        E::Bin(
                                            Op::Add,
                                            ::std::boxed::Box::new(E::Num(0.5f64)),
                                            ::std::boxed::Box::new(E::Num(0.25f64)),
                                        ),
                                        E::Bin(
                                            Op::Add,
                                            ::std::boxed::Box::new(E::Num(0.5f64)),
                                            ::std::boxed::Box::new(E::Num(0.25f64)),
                                        ),
                                    ]),
                                ]),
                                child: 0usize,
                            },
                        },
                        Node {
                            name: ::std::string::String::from("tree.4"),
                            anonymous: true,
                            kind: Kind::Material {
                                color: [
                                    E::Num(0.2f64),
                                    E::Bin(
                                        Op::Mul,
                                        ::std::boxed::Box::new(E::Num(0.6f64)),
                                        ::std::boxed::Box::new(E::Num(1f64)),
                                    ),
                                    E::Num(0.1f64),
                                ],
                                finish: Finish {
                                    ambient: 0.12f64,
                                    diffuse: 0.75f64,
                                    specular: 0.35f64,
                                    shininess: 40f64,
                                    reflection: 0f64,
                                },
                                child: 7usize,
                            },
                        },
                        Node {
                            name: ::std::string::String::from("tree.5"),
                            anonymous: true,
                            kind: Kind::Prim {
                                shape: Shape::Sphere,
                                args: ::std::vec::Vec::from([E::Num(0.2f64)]),
                            },
                        },
                    ]),
                    root: 0usize,
                }
            },
        )
    }
    fn scene_block() -> ::core::option::Option<::nlcsg::runtime::lang::ir::Scene> {
        ::core::option::Option::None
    }
    fn values(&self) -> ::std::vec::Vec<f64> {
        vec![self.depth, self.spread]
    }
    fn from_values(values: &[f64]) -> Self {
        Tiny {
            depth: values.get(0usize).copied().unwrap_or(2f64),
            spread: values.get(1usize).copied().unwrap_or(30f64),
        }
    }
    fn build_with(
        self,
        options: ::nlcsg::runtime::prepared::Options,
    ) -> ::nlcsg::runtime::error::Result<TinyModel> {
        TinyModel::new(self, options)
    }
}
/// The specialized renderer of [`Tiny`], compiled by `pl_system!`.
pub struct TinyModel {
    p: Tiny,
    pre: ::nlcsg::runtime::prepared::Prepared,
    maps: [::nlcsg::runtime::transform::AffineMap; 0usize],
}
impl ::core::fmt::Debug for TinyModel {
    fn fmt(&self, f: &mut ::core::fmt::Formatter<'_>) -> ::core::fmt::Result {
        f.debug_struct("TinyModel").field("params", &self.p).finish_non_exhaustive()
    }
}
impl TinyModel {
    fn new(
        p: Tiny,
        options: ::nlcsg::runtime::prepared::Options,
    ) -> ::nlcsg::runtime::error::Result<TinyModel> {
        let pre = ::nlcsg::runtime::prepared::Prepared::new(
            &<Tiny as ::nlcsg::runtime::system::System>::graph(),
            &::nlcsg::runtime::system::System::values(&p),
            options,
        )?;
        let maps: [::nlcsg::runtime::transform::AffineMap; 0usize] = [];
        Ok(TinyModel { p, pre, maps })
    }
    /// The state of child edge `k` (node `child`) below `state`, as the interpreter finds it.
    #[inline]
    fn child_state(
        &self,
        state: u32,
        k: usize,
        child: u32,
        p: &Tiny,
        instance: u64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> u32 {
        match self.pre.edge(state, k) {
            Some(s) => s,
            None => {
                self.pre
                    .find_state(
                        ::nlcsg::runtime::graph::NodeId(child),
                        &[p.depth, p.spread],
                        instance,
                        &mut cx.stats,
                    )
            }
        }
    }
    /// Node `tree`.
    #[inline]
    #[allow(unused_variables, unused_mut)]
    fn n0<const ANY: bool>(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> Option<::nlcsg::runtime::span::Surface> {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            return None;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        let r = self.n0_body::<ANY>(p, state, ray, t_min, t_max, cx);
        cx.depth -= 1;
        r
    }
    #[inline(always)]
    #[allow(unused_variables, unused_mut, clippy::needless_late_init)]
    fn n0_body<const ANY: bool>(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        mut t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> Option<::nlcsg::runtime::span::Surface> {
        if (p.depth > 0f64) {
            let cs = self.child_state(state, 0usize, 1u32, &p, cx.instance, cx);
            self.n1::<ANY>(p, cs, ray, t_min, t_max, cx)
        } else {
            let cs = self.child_state(state, 0usize, 5u32, &p, cx.instance, cx);
            self.n5::<ANY>(p, cs, ray, t_min, t_max, cx)
        }
    }
    #[allow(dead_code, unused_variables)]
    fn s0(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        cx: &mut ::nlcsg::runtime::model::Scratch,
        out: &mut ::nlcsg::runtime::span::SpanList,
    ) {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            out.clear();
            return;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        self.s0_body(p, state, ray, cx, out);
        cx.depth -= 1;
    }
    #[inline(always)]
    #[allow(dead_code, unused_variables, unused_mut)]
    fn s0_body(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        cx: &mut ::nlcsg::runtime::model::Scratch,
        out: &mut ::nlcsg::runtime::span::SpanList,
    ) {
        out.clear();
        if (p.depth > 0f64) {
            let cs = self.child_state(state, 0usize, 1u32, &p, cx.instance, cx);
            self.s1(p, cs, ray, cx, out);
        } else {
            let cs = self.child_state(state, 0usize, 5u32, &p, cx.instance, cx);
            self.s5(p, cs, ray, cx, out);
        }
    }
    /// Node `tree.0`.
    #[inline]
    #[allow(unused_variables, unused_mut)]
    fn n1<const ANY: bool>(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> Option<::nlcsg::runtime::span::Surface> {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            return None;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        let r = self.n1_body::<ANY>(p, state, ray, t_min, t_max, cx);
        cx.depth -= 1;
        r
    }
    #[inline(always)]
    #[allow(unused_variables, unused_mut, clippy::needless_late_init)]
    fn n1_body<const ANY: bool>(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        mut t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> Option<::nlcsg::runtime::span::Surface> {
        let p = {
            let mut q = p;
            q.depth = (p.depth - 1f64);
            q
        };
        let cs = self.child_state(state, 0usize, 2u32, &p, cx.instance, cx);
        self.n2::<ANY>(p, cs, ray, t_min, t_max, cx)
    }
    #[allow(dead_code, unused_variables)]
    fn s1(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        cx: &mut ::nlcsg::runtime::model::Scratch,
        out: &mut ::nlcsg::runtime::span::SpanList,
    ) {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            out.clear();
            return;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        self.s1_body(p, state, ray, cx, out);
        cx.depth -= 1;
    }
    #[inline(always)]
    #[allow(dead_code, unused_variables, unused_mut)]
    fn s1_body(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        cx: &mut ::nlcsg::runtime::model::Scratch,
        out: &mut ::nlcsg::runtime::span::SpanList,
    ) {
        out.clear();
        let p = {
            let mut q = p;
            q.depth = (p.depth - 1f64);
            q
        };
        let cs = self.child_state(state, 0usize, 2u32, &p, cx.instance, cx);
        self.s2(p, cs, ray, cx, out);
    }
    /// Node `tree.1`.
    #[inline]
    #[allow(unused_variables, unused_mut)]
    fn n2<const ANY: bool>(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> Option<::nlcsg::runtime::span::Surface> {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            return None;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        let r = self.n2_body::<ANY>(p, state, ray, t_min, t_max, cx);
        cx.depth -= 1;
        r
    }
    #[inline(always)]
    #[allow(unused_variables, unused_mut, clippy::needless_late_init)]
    fn n2_body<const ANY: bool>(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        mut t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> Option<::nlcsg::runtime::span::Surface> {
        const CHILDREN: [u32; 2usize] = [3u32, 4u32];
        let parent = cx.instance;
        let mut order = [(0.0f64, 0u32, 0u32); 2usize];
        let mut len = 0usize;
        for (i, &c) in CHILDREN.iter().enumerate() {
            let cs = self
                .child_state(
                    state,
                    i,
                    c,
                    &p,
                    ::nlcsg::runtime::expr::child_instance(parent, i),
                    cx,
                );
            cx.stats.box_tests += 1;
            if let Some((t0, _)) = self.pre.box_of(cs).hit(ray, t_min, t_max) {
                order[len] = (t0, i as u32, cs);
                len += 1;
            }
        }
        let order = &mut order[..len];
        order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut best = None;
        for &mut (t0, i, cs) in order.iter_mut() {
            if t0 >= t_max {
                break;
            }
            cx.instance = ::nlcsg::runtime::expr::child_instance(parent, i as usize);
            let h = match i {
                0u32 => self.n3::<ANY>(p, cs, ray, t_min, t_max, cx),
                1u32 => self.n4::<ANY>(p, cs, ray, t_min, t_max, cx),
                _ => None,
            };
            if let Some(h) = h {
                t_max = h.t;
                best = Some(h);
                if ANY {
                    break;
                }
            }
        }
        cx.instance = parent;
        best
    }
    #[allow(dead_code, unused_variables)]
    fn s2(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        cx: &mut ::nlcsg::runtime::model::Scratch,
        out: &mut ::nlcsg::runtime::span::SpanList,
    ) {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            out.clear();
            return;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        self.s2_body(p, state, ray, cx, out);
        cx.depth -= 1;
    }
    #[inline(always)]
    #[allow(dead_code, unused_variables, unused_mut)]
    fn s2_body(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        cx: &mut ::nlcsg::runtime::model::Scratch,
        out: &mut ::nlcsg::runtime::span::SpanList,
    ) {
        out.clear();
        let parent = cx.instance;
        let mut child = ::nlcsg::runtime::span::SpanList::new();
        let mut acc = ::nlcsg::runtime::span::SpanList::new();
        let inst = ::nlcsg::runtime::expr::child_instance(parent, 0usize);
        let cs = self.child_state(state, 0usize, 3u32, &p, inst, cx);
        cx.stats.box_tests += 1;
        child.clear();
        if self.pre.box_of(cs).hit(ray, f64::NEG_INFINITY, f64::INFINITY).is_some() {
            cx.instance = inst;
            self.s3(p, cs, ray, cx, &mut child);
        }
        ::core::mem::swap(out, &mut child);
        let inst = ::nlcsg::runtime::expr::child_instance(parent, 1usize);
        let cs = self.child_state(state, 1usize, 4u32, &p, inst, cx);
        cx.stats.box_tests += 1;
        child.clear();
        if self.pre.box_of(cs).hit(ray, f64::NEG_INFINITY, f64::INFINITY).is_some() {
            cx.instance = inst;
            self.s4(p, cs, ray, cx, &mut child);
        }
        ::nlcsg::runtime::span::union(out, &child, &mut acc);
        ::core::mem::swap(out, &mut acc);
        cx.instance = parent;
    }
    /// Node `tree.2`.
    #[inline]
    #[allow(unused_variables, unused_mut)]
    fn n3<const ANY: bool>(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> Option<::nlcsg::runtime::span::Surface> {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            return None;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        let r = self.n3_body::<ANY>(p, state, ray, t_min, t_max, cx);
        cx.depth -= 1;
        r
    }
    #[inline(always)]
    #[allow(unused_variables, unused_mut, clippy::needless_late_init)]
    fn n3_body<const ANY: bool>(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        mut t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> Option<::nlcsg::runtime::span::Surface> {
        cx.stats.primitive_tests += 1;
        ::nlcsg::runtime::primitive::cone_first_hit(
                0f64,
                0.1f64,
                1f64,
                0.1f64,
                ray,
                t_min,
                t_max,
            )
            .map(|(t, normal)| ::nlcsg::runtime::span::Surface::new(t, normal))
    }
    #[allow(dead_code, unused_variables)]
    fn s3(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        cx: &mut ::nlcsg::runtime::model::Scratch,
        out: &mut ::nlcsg::runtime::span::SpanList,
    ) {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            out.clear();
            return;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        self.s3_body(p, state, ray, cx, out);
        cx.depth -= 1;
    }
    #[inline(always)]
    #[allow(dead_code, unused_variables, unused_mut)]
    fn s3_body(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        cx: &mut ::nlcsg::runtime::model::Scratch,
        out: &mut ::nlcsg::runtime::span::SpanList,
    ) {
        out.clear();
        let Some(shape) = self.pre.fixed_shape(::nlcsg::runtime::graph::NodeId(3u32))
        else {
            return;
        };
        cx.stats.primitive_tests += 1;
        shape.spans(ray, out);
    }
    /// Node `tree.3`.
    #[inline]
    #[allow(unused_variables, unused_mut)]
    fn n4<const ANY: bool>(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> Option<::nlcsg::runtime::span::Surface> {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            return None;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        let r = self.n4_body::<ANY>(p, state, ray, t_min, t_max, cx);
        cx.depth -= 1;
        r
    }
    #[inline(always)]
    #[allow(unused_variables, unused_mut, clippy::needless_late_init)]
    fn n4_body<const ANY: bool>(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        mut t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> Option<::nlcsg::runtime::span::Surface> {
        let cs = self.child_state(state, 0usize, 0u32, &p, cx.instance, cx);
        if self.pre.is_identity(state) {
            return self.n0::<ANY>(p, cs, ray, t_min, t_max, cx);
        }
        if let Some(map) = self.pre.state_map(state) {
            let local = map.ray_to_local(ray);
            return self
                .n0::<ANY>(p, cs, &local, t_min, t_max, cx)
                .map(|h| ::nlcsg::runtime::span::Surface {
                    normal: map.normal_to_parent(h.normal),
                    ..h
                });
        }
        ::nlcsg::runtime::curved::transform_first_hit(
            &self.pre,
            ::nlcsg::runtime::graph::NodeId(4u32),
            state,
            &[p.depth, p.spread],
            cs,
            ray,
            t_min,
            t_max,
            cx,
            |r, lo, hi, cx| self.n0::<ANY>(p, cs, r, lo, hi, cx),
        )
    }
    #[allow(dead_code, unused_variables)]
    fn s4(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        cx: &mut ::nlcsg::runtime::model::Scratch,
        out: &mut ::nlcsg::runtime::span::SpanList,
    ) {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            out.clear();
            return;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        self.s4_body(p, state, ray, cx, out);
        cx.depth -= 1;
    }
    #[inline(always)]
    #[allow(dead_code, unused_variables, unused_mut)]
    fn s4_body(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        cx: &mut ::nlcsg::runtime::model::Scratch,
        out: &mut ::nlcsg::runtime::span::SpanList,
    ) {
        out.clear();
        let cs = self.child_state(state, 0usize, 0u32, &p, cx.instance, cx);
        if self.pre.is_identity(state) {
            self.s0(p, cs, ray, cx, out);
            return;
        }
        if let Some(map) = self.pre.state_map(state) {
            let local = map.ray_to_local(ray);
            self.s0(p, cs, &local, cx, out);
            for s in out.iter_mut() {
                s.enter.normal = map.normal_to_parent(s.enter.normal);
                s.exit.normal = map.normal_to_parent(s.exit.normal);
            }
            return;
        }
        ::nlcsg::runtime::curved::transform_spans(
            &self.pre,
            ::nlcsg::runtime::graph::NodeId(4u32),
            state,
            &[p.depth, p.spread],
            cs,
            ray,
            cx,
            out,
            |r, cx, out| self.s0(p, cs, r, cx, out),
        );
    }
    /// Node `tree.4`.
    #[inline]
    #[allow(unused_variables, unused_mut)]
    fn n5<const ANY: bool>(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> Option<::nlcsg::runtime::span::Surface> {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            return None;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        let r = self.n5_body::<ANY>(p, state, ray, t_min, t_max, cx);
        cx.depth -= 1;
        r
    }
    #[inline(always)]
    #[allow(unused_variables, unused_mut, clippy::needless_late_init)]
    fn n5_body<const ANY: bool>(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        mut t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> Option<::nlcsg::runtime::span::Surface> {
        let cs = self.child_state(state, 0usize, 6u32, &p, cx.instance, cx);
        let mut h = self.n6::<ANY>(p, cs, ray, t_min, t_max, cx)?;
        if h.shade.is_none() {
            h.shade = self.pre.fixed_shade(::nlcsg::runtime::graph::NodeId(5u32));
        }
        Some(h)
    }
    #[allow(dead_code, unused_variables)]
    fn s5(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        cx: &mut ::nlcsg::runtime::model::Scratch,
        out: &mut ::nlcsg::runtime::span::SpanList,
    ) {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            out.clear();
            return;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        self.s5_body(p, state, ray, cx, out);
        cx.depth -= 1;
    }
    #[inline(always)]
    #[allow(dead_code, unused_variables, unused_mut)]
    fn s5_body(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        cx: &mut ::nlcsg::runtime::model::Scratch,
        out: &mut ::nlcsg::runtime::span::SpanList,
    ) {
        out.clear();
        let cs = self.child_state(state, 0usize, 6u32, &p, cx.instance, cx);
        self.s6(p, cs, ray, cx, out);
        let mut shade = None;
        for s in out.iter_mut() {
            for surface in [&mut s.enter, &mut s.exit] {
                if surface.shade.is_none() {
                    if shade.is_none() {
                        shade = self
                            .pre
                            .fixed_shade(::nlcsg::runtime::graph::NodeId(5u32));
                    }
                    surface.shade = shade;
                }
            }
        }
    }
    /// Node `tree.5`.
    #[inline]
    #[allow(unused_variables, unused_mut)]
    fn n6<const ANY: bool>(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> Option<::nlcsg::runtime::span::Surface> {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            return None;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        let r = self.n6_body::<ANY>(p, state, ray, t_min, t_max, cx);
        cx.depth -= 1;
        r
    }
    #[inline(always)]
    #[allow(unused_variables, unused_mut, clippy::needless_late_init)]
    fn n6_body<const ANY: bool>(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        mut t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> Option<::nlcsg::runtime::span::Surface> {
        cx.stats.primitive_tests += 1;
        ::nlcsg::runtime::primitive::sphere_first_hit(0.2f64, ray, t_min, t_max)
            .map(|(t, normal)| ::nlcsg::runtime::span::Surface::new(t, normal))
    }
    #[allow(dead_code, unused_variables)]
    fn s6(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        cx: &mut ::nlcsg::runtime::model::Scratch,
        out: &mut ::nlcsg::runtime::span::SpanList,
    ) {
        if cx.depth >= self.pre.max_depth() {
            cx.stats.recursion_cutoffs += 1;
            out.clear();
            return;
        }
        cx.depth += 1;
        cx.stats.node_visits += 1;
        self.s6_body(p, state, ray, cx, out);
        cx.depth -= 1;
    }
    #[inline(always)]
    #[allow(dead_code, unused_variables, unused_mut)]
    fn s6_body(
        &self,
        p: Tiny,
        state: u32,
        ray: &::nlcsg::runtime::ray::Ray,
        cx: &mut ::nlcsg::runtime::model::Scratch,
        out: &mut ::nlcsg::runtime::span::SpanList,
    ) {
        out.clear();
        let Some(shape) = self.pre.fixed_shape(::nlcsg::runtime::graph::NodeId(6u32))
        else {
            return;
        };
        cx.stats.primitive_tests += 1;
        shape.spans(ray, out);
    }
}
impl ::nlcsg::runtime::model::Model for TinyModel {
    fn name(&self) -> &str {
        <Tiny as ::nlcsg::runtime::system::System>::NAME
    }
    fn scratch(&self) -> ::nlcsg::runtime::model::Scratch {
        ::nlcsg::runtime::model::Scratch::default()
    }
    fn intersect(
        &self,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> Option<::nlcsg::runtime::model::Hit> {
        cx.stats.rays += 1;
        cx.stats.box_tests += 1;
        self.pre.root_bounds().hit(ray, t_min, t_max)?;
        cx.instance = 0;
        self.n0::<false>(self.p, self.pre.root_state(), ray, t_min, t_max, cx)
            .map(|s| ::nlcsg::runtime::model::Hit {
                t: s.t,
                normal: s.normal,
                shade: s.shade.unwrap_or_default(),
            })
    }
    fn occluded(
        &self,
        ray: &::nlcsg::runtime::ray::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::model::Scratch,
    ) -> bool {
        cx.stats.rays += 1;
        cx.stats.box_tests += 1;
        if self.pre.root_bounds().hit(ray, t_min, t_max).is_none() {
            return false;
        }
        cx.instance = 0;
        self.n0::<true>(self.p, self.pre.root_state(), ray, t_min, t_max, cx).is_some()
    }
    fn bounds(&self) -> ::nlcsg::runtime::bounds::Aabb {
        self.pre.root_bounds()
    }
    fn memory(&self) -> ::nlcsg::runtime::model::ModelMemory {
        let mut m = self.pre.memory();
        m.graph_bytes += ::core::mem::size_of::<Self>();
        m
    }
}
const _: () = {
    #[deprecated(
        note = "node `spare` is unreachable from the root `tree` and is left out"
    )]
    #[allow(non_upper_case_globals)]
    const unreachable_node_0: () = ();
    unreachable_node_0
};
