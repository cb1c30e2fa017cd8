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
    pub fn build(self) -> ::nlcsg::runtime::__private::Result<TinyModel> {
        TinyModel::new(self, ::nlcsg::runtime::__private::Options::default())
    }
    /// As [`Self::build`], with other preparation options (refinement, caps).
    pub fn build_with(
        self,
        options: ::nlcsg::runtime::__private::Options,
    ) -> ::nlcsg::runtime::__private::Result<TinyModel> {
        TinyModel::new(self, options)
    }
}
impl ::nlcsg::runtime::__private::System for Tiny {
    type Compiled = TinyModel;
    const NAME: &'static str = "tiny";
    fn graph() -> ::nlcsg::runtime::__private::Graph {
        ::nlcsg::runtime::__private::lang::encode::decode(
                "4:tiny 2 5:depth 4000000000000000 f f 6:spread 403e000000000000 f f 7 4:tree f f sel 1 o 6 p 0 n 0 1 5 6:tree.0 t f calc 1 0 o 1 p 0 n 3ff0000000000000 2 6:tree.1 t f csg 0 2 3 4 6:tree.2 t f prim 2 3 n 0 n 3ff0000000000000 n 3fb999999999999a 6:tree.3 t f tf 3 translate - 3 n 0 n 3ff0000000000000 n 0 rotate - 4 n 0 n 0 n 3ff0000000000000 p 1 scale - 3 n 3fe8000000000000 n 3fe8000000000000 n 3fe8000000000000 0 6:tree.4 t f mat 8 n 3fc999999999999a n 3fe3333333333333 n 3fb999999999999a n 3fbeb851eb851eb8 n 3fe8000000000000 n 3fd6666666666666 n 4044000000000000 n 0 6 6:tree.5 t f prim 0 1 n 3fc999999999999a 0 ",
            )
            .expect("the IR as pl_system! encoded it")
    }
    fn unoptimized_graph() -> ::nlcsg::runtime::__private::Graph {
        ::nlcsg::runtime::__private::lang::encode::decode(
                "4:tiny 2 5:depth 4000000000000000 f f 6:spread 403e000000000000 f f 8 4:tree f f sel 1 o 6 p 0 n 0 2 6 5:spare f f prim 0 1 n 3ff0000000000000 6:tree.0 t f calc 1 0 o 1 p 0 n 3ff0000000000000 3 6:tree.1 t f csg 0 2 4 5 6:tree.2 t f prim 2 3 n 0 n 3ff0000000000000 n 3fb999999999999a 6:tree.3 t f tf 3 translate - 3 n 0 n 3ff0000000000000 n 0 rotate - 4 n 0 n 0 n 3ff0000000000000 p 1 scale - 3 o 0 n 3fe0000000000000 n 3fd0000000000000 o 0 n 3fe0000000000000 n 3fd0000000000000 o 0 n 3fe0000000000000 n 3fd0000000000000 0 6:tree.4 t f mat 8 n 3fc999999999999a o 2 n 3fe3333333333333 n 3ff0000000000000 n 3fb999999999999a n 3fbeb851eb851eb8 n 3fe8000000000000 n 3fd6666666666666 n 4044000000000000 n 0 7 6:tree.5 t f prim 0 1 n 3fc999999999999a 0 ",
            )
            .expect("the IR as pl_system! encoded it")
    }
    fn scene_block() -> ::core::option::Option<
        ::nlcsg::runtime::__private::lang::ir::Scene,
    > {
        ::core::option::Option::None
    }
    fn values(&self) -> ::std::vec::Vec<f64> {
        ::std::vec::Vec::from([self.depth, self.spread])
    }
    fn from_values(values: &[f64]) -> Self {
        Tiny {
            depth: values.get(0usize).copied().unwrap_or(2f64),
            spread: values.get(1usize).copied().unwrap_or(30f64),
        }
    }
    fn build_with(
        self,
        options: ::nlcsg::runtime::__private::Options,
    ) -> ::nlcsg::runtime::__private::Result<TinyModel> {
        TinyModel::new(self, options)
    }
}
/// The specialized renderer of [`Tiny`], compiled by `pl_system!`.
pub struct TinyModel {
    p: Tiny,
    pre: ::nlcsg::runtime::__private::Prepared,
    maps: [::nlcsg::runtime::__private::DAffine3; 0usize],
}
impl ::core::fmt::Debug for TinyModel {
    fn fmt(&self, f: &mut ::core::fmt::Formatter<'_>) -> ::core::fmt::Result {
        f.debug_struct("TinyModel").field("params", &self.p).finish_non_exhaustive()
    }
}
impl TinyModel {
    /// Whether instance identities are tracked: only where the model reads `hash`.
    const INSTANCES: bool = false;
    fn new(
        p: Tiny,
        options: ::nlcsg::runtime::__private::Options,
    ) -> ::nlcsg::runtime::__private::Result<TinyModel> {
        let pre = ::nlcsg::runtime::__private::Prepared::new(
            &<Tiny as ::nlcsg::runtime::__private::System>::graph(),
            &::nlcsg::runtime::__private::System::values(&p),
            options,
        )?;
        let maps: [::nlcsg::runtime::__private::DAffine3; 0usize] = [];
        ::core::result::Result::Ok(TinyModel { p, pre, maps })
    }
    /// The state of child edge `k` (node `child`) below `state`.
    #[inline(always)]
    fn child_state(
        &self,
        state: ::nlcsg::runtime::__private::StateId,
        k: usize,
        child: u32,
        p: &Tiny,
        instance: u64,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
    ) -> ::nlcsg::runtime::__private::StateId {
        self.pre
            .child_state(
                state,
                k,
                ::nlcsg::runtime::__private::NodeId(child),
                instance,
                &mut cx.stats,
                || -> [f64; 2usize] { [p.depth, p.spread] },
            )
    }
    /// The state below a C-, S- or material node.
    #[inline(always)]
    fn pass_state(
        &self,
        state: ::nlcsg::runtime::__private::StateId,
        child: u32,
        p: &Tiny,
        instance: u64,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
    ) -> ::nlcsg::runtime::__private::StateId {
        self.pre
            .pass_state(
                state,
                ::nlcsg::runtime::__private::NodeId(child),
                instance,
                &mut cx.stats,
                || -> [f64; 2usize] { [p.depth, p.spread] },
            )
    }
    /// Node `tree`.
    #[inline]
    #[allow(unused_variables, unused_mut, clippy::needless_late_init)]
    fn n0<const __ANY: bool, __Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
    ) -> ::core::option::Option<::nlcsg::runtime::__private::Surface> {
        ::nlcsg::runtime::__private::traverse::visit::<
            __Mode,
        >(
            &self.pre,
            cx,
            |cx| {
                if (p.depth > 0f64) {
                    let at = ::nlcsg::runtime::__private::traverse::At {
                        pre: &self.pre,
                        id: ::nlcsg::runtime::__private::NodeId(0u32),
                        state,
                    };
                    if let ::core::option::Option::Some((_, cs)) = ::nlcsg::runtime::__private::traverse::lod_cut(
                        at,
                        0usize,
                        ray,
                        (t_min, t_max),
                        cx,
                        |_| -> [f64; 2usize] { [p.depth, p.spread] },
                    ) {
                        self.n5::<__ANY, __Mode>(p, cs, ray, t_min, t_max, cx)
                    } else {
                        let cs = self.pass_state(state, 1u32, &p, cx.instance, cx);
                        self.n1::<__ANY, __Mode>(p, cs, ray, t_min, t_max, cx)
                    }
                } else {
                    let cs = self.pass_state(state, 5u32, &p, cx.instance, cx);
                    self.n5::<__ANY, __Mode>(p, cs, ray, t_min, t_max, cx)
                }
            },
        )
    }
    #[allow(dead_code, unused_variables)]
    fn s0<__Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
        out: &mut ::nlcsg::runtime::__private::SpanList,
    ) {
        ::nlcsg::runtime::__private::traverse::visit_spans::<
            __Mode,
        >(&self.pre, cx, out, |cx, out| self.s0_body::<__Mode>(p, state, ray, cx, out))
    }
    #[inline(always)]
    #[allow(dead_code, unused_variables, unused_mut)]
    fn s0_body<__Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
        out: &mut ::nlcsg::runtime::__private::SpanList,
    ) {
        if (p.depth > 0f64) {
            let at = ::nlcsg::runtime::__private::traverse::At {
                pre: &self.pre,
                id: ::nlcsg::runtime::__private::NodeId(0u32),
                state,
            };
            if let ::core::option::Option::Some((_, cs)) = ::nlcsg::runtime::__private::traverse::lod_cut(
                at,
                0usize,
                ray,
                (f64::NEG_INFINITY, f64::INFINITY),
                cx,
                |_| -> [f64; 2usize] { [p.depth, p.spread] },
            ) {
                self.s5::<__Mode>(p, cs, ray, cx, out);
            } else {
                let cs = self.pass_state(state, 1u32, &p, cx.instance, cx);
                self.s1::<__Mode>(p, cs, ray, cx, out);
            }
        } else {
            let cs = self.pass_state(state, 5u32, &p, cx.instance, cx);
            self.s5::<__Mode>(p, cs, ray, cx, out);
        }
    }
    /// Node `tree.0`.
    #[inline]
    #[allow(unused_variables, unused_mut, clippy::needless_late_init)]
    fn n1<const __ANY: bool, __Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
    ) -> ::core::option::Option<::nlcsg::runtime::__private::Surface> {
        ::nlcsg::runtime::__private::traverse::visit::<
            __Mode,
        >(
            &self.pre,
            cx,
            |cx| {
                let p = {
                    let mut q = p;
                    q.depth = (p.depth - 1f64);
                    q
                };
                let cs = self.pass_state(state, 2u32, &p, cx.instance, cx);
                self.n2::<__ANY, __Mode>(p, cs, ray, t_min, t_max, cx)
            },
        )
    }
    #[allow(dead_code, unused_variables)]
    fn s1<__Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
        out: &mut ::nlcsg::runtime::__private::SpanList,
    ) {
        ::nlcsg::runtime::__private::traverse::visit_spans::<
            __Mode,
        >(&self.pre, cx, out, |cx, out| self.s1_body::<__Mode>(p, state, ray, cx, out))
    }
    #[inline(always)]
    #[allow(dead_code, unused_variables, unused_mut)]
    fn s1_body<__Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
        out: &mut ::nlcsg::runtime::__private::SpanList,
    ) {
        let p = {
            let mut q = p;
            q.depth = (p.depth - 1f64);
            q
        };
        let cs = self.pass_state(state, 2u32, &p, cx.instance, cx);
        self.s2::<__Mode>(p, cs, ray, cx, out);
    }
    /// Node `tree.1`.
    #[inline]
    #[allow(unused_variables, unused_mut, clippy::needless_late_init)]
    fn n2<const __ANY: bool, __Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
    ) -> ::core::option::Option<::nlcsg::runtime::__private::Surface> {
        ::nlcsg::runtime::__private::traverse::visit::<
            __Mode,
        >(
            &self.pre,
            cx,
            |cx| {
                const CHILDREN: [u32; 2usize] = [3u32, 4u32];
                let mut order = [::nlcsg::runtime::__private::traverse::Entry::UNSET; 2usize];
                let at = ::nlcsg::runtime::__private::traverse::At {
                    pre: &self.pre,
                    id: ::nlcsg::runtime::__private::NodeId(2u32),
                    state,
                };
                ::nlcsg::runtime::__private::union::union_node_first::<
                    __ANY,
                    { Self::INSTANCES },
                    __Mode,
                    _,
                    _,
                    _,
                    _,
                    _,
                >(
                    (at, true),
                    &mut order,
                    ray,
                    (t_min, t_max),
                    cx,
                    ::nlcsg::runtime::__private::union::Children {
                        state: |
                            i: usize,
                            inst: u64,
                            cx: &mut ::nlcsg::runtime::__private::Scratch|
                        self.child_state(state, i, CHILDREN[i], &p, inst, cx),
                        first: |
                            i: usize,
                            cs: ::nlcsg::runtime::__private::StateId,
                            t_min: f64,
                            t_max: f64,
                            cx: &mut ::nlcsg::runtime::__private::Scratch|
                        match i {
                            0usize => {
                                self.n3::<__ANY, __Mode>(p, cs, ray, t_min, t_max, cx)
                            }
                            1usize => {
                                self.n4::<__ANY, __Mode>(p, cs, ray, t_min, t_max, cx)
                            }
                            _ => ::core::option::Option::None,
                        },
                        enter_chain: |cx: &mut ::nlcsg::runtime::__private::Scratch| {
                            cx.params.clear();
                            cx.params.extend_from_slice(&[p.depth, p.spread]);
                        },
                        part: |
                            i: usize,
                            cs: ::nlcsg::runtime::__private::StateId,
                            r: &::nlcsg::runtime::__private::Ray,
                            t_min: f64,
                            t_max: f64,
                            cx: &mut ::nlcsg::runtime::__private::Scratch|
                        ::nlcsg::runtime::__private::first_below::<
                            __ANY,
                            __Mode,
                            ::nlcsg::runtime::__private::Ray,
                        >(
                            &self.pre,
                            ::nlcsg::runtime::__private::NodeId(CHILDREN[i]),
                            cs,
                            r,
                            t_min,
                            t_max,
                            cx,
                        ),
                    },
                )
            },
        )
    }
    #[allow(dead_code, unused_variables)]
    fn s2<__Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
        out: &mut ::nlcsg::runtime::__private::SpanList,
    ) {
        ::nlcsg::runtime::__private::traverse::visit_spans::<
            __Mode,
        >(&self.pre, cx, out, |cx, out| self.s2_body::<__Mode>(p, state, ray, cx, out))
    }
    #[inline(always)]
    #[allow(dead_code, unused_variables, unused_mut)]
    fn s2_body<__Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
        out: &mut ::nlcsg::runtime::__private::SpanList,
    ) {
        const CHILDREN: [u32; 2usize] = [3u32, 4u32];
        ::nlcsg::runtime::__private::traverse::csg_spans::<
            { Self::INSTANCES },
            __Mode,
        >(
            &self.pre,
            ::nlcsg::runtime::__private::traverse::CsgNode {
                op: ::nlcsg::runtime::__private::CsgOp::Union,
                children: 2usize,
            },
            ray,
            cx,
            out,
            |i, inst, cx| self.child_state(state, i, CHILDREN[i], &p, inst, cx),
            |i, cs, cx, out| match i {
                0usize => self.s3::<__Mode>(p, cs, ray, cx, out),
                1usize => self.s4::<__Mode>(p, cs, ray, cx, out),
                _ => {}
            },
        )
    }
    /// Node `tree.2`.
    #[inline]
    #[allow(unused_variables, unused_mut, clippy::needless_late_init)]
    fn n3<const __ANY: bool, __Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
    ) -> ::core::option::Option<::nlcsg::runtime::__private::Surface> {
        ::nlcsg::runtime::__private::traverse::visit::<
            __Mode,
        >(
            &self.pre,
            cx,
            |cx| {
                ::nlcsg::runtime::__private::traverse::primitive_hit::<
                    __Mode,
                >(
                    {
                        const SHAPE: ::nlcsg::runtime::__private::Shape = ::nlcsg::runtime::__private::Shape::of(
                            ::nlcsg::runtime::__private::ShapeKind::Cylinder,
                            &[0f64, 1f64, 0.1f64],
                        );
                        SHAPE.first_hit(ray, t_min, t_max)
                    },
                    cx,
                )
            },
        )
    }
    #[allow(dead_code, unused_variables)]
    fn s3<__Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
        out: &mut ::nlcsg::runtime::__private::SpanList,
    ) {
        ::nlcsg::runtime::__private::traverse::visit_spans::<
            __Mode,
        >(&self.pre, cx, out, |cx, out| self.s3_body::<__Mode>(p, state, ray, cx, out))
    }
    #[inline(always)]
    #[allow(dead_code, unused_variables, unused_mut)]
    fn s3_body<__Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
        out: &mut ::nlcsg::runtime::__private::SpanList,
    ) {
        ::nlcsg::runtime::__private::traverse::primitive_spans::<
            __Mode,
        >(self.pre.fixed_shape(::nlcsg::runtime::__private::NodeId(3u32)), ray, cx, out)
    }
    /// Node `tree.3`.
    #[inline]
    #[allow(unused_variables, unused_mut, clippy::needless_late_init)]
    fn n4<const __ANY: bool, __Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
    ) -> ::core::option::Option<::nlcsg::runtime::__private::Surface> {
        ::nlcsg::runtime::__private::traverse::visit::<
            __Mode,
        >(
            &self.pre,
            cx,
            |cx| {
                let cs = self.child_state(state, 0usize, 0u32, &p, cx.instance, cx);
                ::nlcsg::runtime::__private::traverse::transform_first::<
                    __ANY,
                    _,
                >(
                    ::nlcsg::runtime::__private::traverse::TNode::new(
                        &self.pre,
                        ::nlcsg::runtime::__private::NodeId(4u32),
                        state,
                        ::core::option::Option::None,
                        cs,
                    ),
                    ray,
                    (t_min, t_max),
                    cx,
                    |_| -> [f64; 2usize] { [p.depth, p.spread] },
                    |r, lo, hi, cx| self.n0::<__ANY, __Mode>(p, cs, r, lo, hi, cx),
                    ::nlcsg::runtime::__private::traverse::NO_TAPERED,
                )
            },
        )
    }
    #[allow(dead_code, unused_variables)]
    fn s4<__Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
        out: &mut ::nlcsg::runtime::__private::SpanList,
    ) {
        ::nlcsg::runtime::__private::traverse::visit_spans::<
            __Mode,
        >(&self.pre, cx, out, |cx, out| self.s4_body::<__Mode>(p, state, ray, cx, out))
    }
    #[inline(always)]
    #[allow(dead_code, unused_variables, unused_mut)]
    fn s4_body<__Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
        out: &mut ::nlcsg::runtime::__private::SpanList,
    ) {
        let cs = self.child_state(state, 0usize, 0u32, &p, cx.instance, cx);
        ::nlcsg::runtime::__private::traverse::transform_spans(
            ::nlcsg::runtime::__private::traverse::TNode::new(
                &self.pre,
                ::nlcsg::runtime::__private::NodeId(4u32),
                state,
                ::core::option::Option::None,
                cs,
            ),
            ray,
            cx,
            out,
            |_| -> [f64; 2usize] { [p.depth, p.spread] },
            |r, cx, out| self.s0::<__Mode>(p, cs, r, cx, out),
        )
    }
    /// Node `tree.4`.
    #[inline]
    #[allow(unused_variables, unused_mut, clippy::needless_late_init)]
    fn n5<const __ANY: bool, __Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
    ) -> ::core::option::Option<::nlcsg::runtime::__private::Surface> {
        ::nlcsg::runtime::__private::traverse::visit::<
            __Mode,
        >(
            &self.pre,
            cx,
            |cx| {
                let cs = self.pass_state(state, 6u32, &p, cx.instance, cx);
                let h = self.n6::<__ANY, __Mode>(p, cs, ray, t_min, t_max, cx);
                ::nlcsg::runtime::__private::traverse::material_first(
                    h,
                    || self.pre.fixed_shade(::nlcsg::runtime::__private::NodeId(5u32)),
                )
            },
        )
    }
    #[allow(dead_code, unused_variables)]
    fn s5<__Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
        out: &mut ::nlcsg::runtime::__private::SpanList,
    ) {
        ::nlcsg::runtime::__private::traverse::visit_spans::<
            __Mode,
        >(&self.pre, cx, out, |cx, out| self.s5_body::<__Mode>(p, state, ray, cx, out))
    }
    #[inline(always)]
    #[allow(dead_code, unused_variables, unused_mut)]
    fn s5_body<__Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
        out: &mut ::nlcsg::runtime::__private::SpanList,
    ) {
        let cs = self.pass_state(state, 6u32, &p, cx.instance, cx);
        self.s6::<__Mode>(p, cs, ray, cx, out);
        ::nlcsg::runtime::__private::traverse::material_spans(
            out,
            || self.pre.fixed_shade(::nlcsg::runtime::__private::NodeId(5u32)),
        );
    }
    /// Node `tree.5`.
    #[inline]
    #[allow(unused_variables, unused_mut, clippy::needless_late_init)]
    fn n6<const __ANY: bool, __Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
    ) -> ::core::option::Option<::nlcsg::runtime::__private::Surface> {
        ::nlcsg::runtime::__private::traverse::visit::<
            __Mode,
        >(
            &self.pre,
            cx,
            |cx| {
                ::nlcsg::runtime::__private::traverse::primitive_hit::<
                    __Mode,
                >(
                    {
                        const SHAPE: ::nlcsg::runtime::__private::Shape = ::nlcsg::runtime::__private::Shape::of(
                            ::nlcsg::runtime::__private::ShapeKind::Sphere,
                            &[0.2f64],
                        );
                        SHAPE.first_hit(ray, t_min, t_max)
                    },
                    cx,
                )
            },
        )
    }
    #[allow(dead_code, unused_variables)]
    fn s6<__Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
        out: &mut ::nlcsg::runtime::__private::SpanList,
    ) {
        ::nlcsg::runtime::__private::traverse::visit_spans::<
            __Mode,
        >(&self.pre, cx, out, |cx, out| self.s6_body::<__Mode>(p, state, ray, cx, out))
    }
    #[inline(always)]
    #[allow(dead_code, unused_variables, unused_mut)]
    fn s6_body<__Mode: ::nlcsg::runtime::__private::traverse::Mode>(
        &self,
        p: Tiny,
        state: ::nlcsg::runtime::__private::StateId,
        ray: &::nlcsg::runtime::__private::Ray,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
        out: &mut ::nlcsg::runtime::__private::SpanList,
    ) {
        ::nlcsg::runtime::__private::traverse::primitive_spans::<
            __Mode,
        >(self.pre.fixed_shape(::nlcsg::runtime::__private::NodeId(6u32)), ray, cx, out)
    }
}
impl ::nlcsg::runtime::__private::Model for TinyModel {
    fn name(&self) -> &str {
        <Tiny as ::nlcsg::runtime::__private::System>::NAME
    }
    fn scratch(&self) -> ::nlcsg::runtime::__private::Scratch {
        ::nlcsg::runtime::__private::Scratch {
            params: ::std::vec::Vec::with_capacity(2usize),
            ..::core::default::Default::default()
        }
    }
    fn intersect(
        &self,
        ray: &::nlcsg::runtime::__private::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
    ) -> ::core::option::Option<::nlcsg::runtime::__private::Hit> {
        let state = self.pre.root_state();
        ::nlcsg::runtime::__private::traverse::intersect(
            &self.pre,
            ray,
            t_min,
            t_max,
            cx,
            |cx| {
                self
                    .n0::<
                        false,
                        ::nlcsg::runtime::__private::traverse::Full,
                    >(self.p, state, ray, t_min, t_max, cx)
            },
            |cx| {
                self
                    .n0::<
                        false,
                        ::nlcsg::runtime::__private::traverse::Lean,
                    >(self.p, state, ray, t_min, t_max, cx)
            },
        )
    }
    fn occluded(
        &self,
        ray: &::nlcsg::runtime::__private::Ray,
        t_min: f64,
        t_max: f64,
        cx: &mut ::nlcsg::runtime::__private::Scratch,
    ) -> bool {
        let state = self.pre.root_state();
        ::nlcsg::runtime::__private::traverse::occluded(
            &self.pre,
            ray,
            t_min,
            t_max,
            cx,
            |cx| {
                self
                    .n0::<
                        true,
                        ::nlcsg::runtime::__private::traverse::Full,
                    >(self.p, state, ray, t_min, t_max, cx)
            },
            |cx| {
                self
                    .n0::<
                        true,
                        ::nlcsg::runtime::__private::traverse::Lean,
                    >(self.p, state, ray, t_min, t_max, cx)
            },
        )
    }
    fn bounds(&self) -> ::nlcsg::runtime::__private::Aabb {
        self.pre.root_bounds()
    }
    fn memory(&self) -> ::nlcsg::runtime::__private::ModelMemory {
        let mut m = self.pre.memory();
        m.graph_bytes += ::core::mem::size_of::<Self>();
        m
    }
    fn prepared(
        &self,
    ) -> ::core::option::Option<&::nlcsg::runtime::__private::Prepared> {
        ::core::option::Option::Some(&self.pre)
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
