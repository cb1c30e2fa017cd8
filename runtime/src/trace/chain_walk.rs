//! The walk of a ray through a union chain's hierarchy ([`crate::graph::chain`] finds the
//! chains and builds their hierarchies when a graph is prepared): front to back through the
//! boxes, each level's ray, parameters and instance computed once and kept in the scratch for
//! the parts after.

use crate::expr::{child_instance, Env};
use crate::geometry::ray::Ray;
use crate::geometry::span::Surface;
use crate::geometry::transform;
use crate::graph::chain::{BvhNode, Chain, Chains, Level, Step, MAX_HEIGHT};
use crate::graph::prepared::{Prepared, StateId};
use crate::graph::NodeKind;
use crate::trace::model::Scratch;
use crate::trace::traverse::{count_box, Mode};

impl Chains {
    /// Whether a straight ray (or a curved ray's coarse chord) is traced through a chain as a
    /// hierarchy: where level of detail is off (it may end the recursion at any level).
    #[inline(always)]
    pub fn traces(cx: &Scratch) -> bool {
        !cx.footprint.is_on()
    }
}

/// Where a chain's levels are kept while a ray is traced through it: in the scratch, one
/// entry per level computed, after those of the chains it is nested in.
#[derive(Clone, Debug, Default)]
pub struct ChainScratch {
    rays: Vec<Ray>,
    instances: Vec<u64>,
    params: Vec<f64>,
}

/// Where one chain's levels start in the scratch: its rays' and instances' index, its
/// parameters' index, and how many parameters a level has.
struct Memo {
    base: usize,
    params: usize,
    np: usize,
}

/// The first hit of a chain (`ANY`: any hit, for shadow rays), front to back through its
/// hierarchy. `part(i, state, ray, t_min, t_max, cx)` traces the union's child `i` in
/// `state`, with `cx`'s parameters and instance those of its level. (Not inlined: its stack
/// is taken only where a chain is entered, not at every node a traversal visits.)
#[inline(never)]
pub fn first<const ANY: bool, M: Mode>(
    pre: &Prepared,
    chain: &Chain,
    ray: &Ray,
    t_min: f64,
    mut t_max: f64,
    cx: &mut Scratch,
    mut part: impl FnMut(usize, StateId, &Ray, f64, f64, &mut Scratch) -> Option<Surface>,
) -> Option<Surface> {
    let step = pre.chains().step(chain);
    if M::COUNT {
        cx.stats.chain_entries += 1;
    }
    let at = Memo {
        base: cx.chain.rays.len(),
        params: cx.chain.params.len(),
        np: cx.params.len(),
    };
    let (base, pbase, np) = (at.base, at.params, at.np);
    cx.chain.rays.push(*ray);
    cx.chain.instances.push(cx.instance);
    cx.chain.params.extend_from_slice(&cx.params);
    let mut best = None;
    let mut stack = [(0u32, 0f64); MAX_HEIGHT];
    let mut sp = 0;
    // The hierarchy's boxes are tested with the line, grown for a tube as each node says.
    let line = Ray {
        radius: 0.0,
        ..*ray
    };
    let hit = |n: &BvhNode, t_max: f64| {
        n.bounds
            .grown(ray.radius * f64::from(n.grow))
            .hit(&line, t_min, t_max)
    };
    count_box::<M>(cx);
    if let Some((t0, _)) = hit(&chain.bvh[0], t_max) {
        stack[0] = (0, t0);
        sp = 1;
    }
    'nodes: while sp > 0 {
        sp -= 1;
        let (n, t0) = stack[sp];
        if t0 >= t_max {
            continue;
        }
        let node = chain.bvh[n as usize];
        if node.count == 0 {
            let (a, b) = (node.first, node.first + 1);
            count_box::<M>(cx);
            count_box::<M>(cx);
            let ha = hit(&chain.bvh[a as usize], t_max);
            let hb = hit(&chain.bvh[b as usize], t_max);
            // The nearer is popped first.
            let (near, far) = match (ha, hb) {
                (Some(x), Some(y)) if y.0 < x.0 => ((b, y.0), Some((a, x.0))),
                (Some(x), Some(y)) => ((a, x.0), Some((b, y.0))),
                (Some(x), None) => ((a, x.0), None),
                (None, Some(y)) => ((b, y.0), None),
                (None, None) => continue,
            };
            if let Some(f) = far {
                stack[sp] = f;
                sp += 1;
            }
            stack[sp] = near;
            sp += 1;
            continue;
        }
        for p in &chain.parts[node.first as usize..][..node.count as usize] {
            let k = p.level as usize;
            reach(pre, step, chain, &at, k, cx);
            let r = cx.chain.rays[base + k];
            count_box::<M>(cx);
            if pre.box_of(p.state).hit(&r, t_min, t_max).is_none() {
                continue;
            }
            cx.params
                .copy_from_slice(&cx.chain.params[pbase + k * np..][..np]);
            cx.instance = child_instance(cx.chain.instances[base + k], p.child as usize);
            if let Some(mut h) = part(p.child as usize, p.state, &r, t_min, t_max, cx) {
                for level in chain.levels[..k].iter().rev() {
                    if let Some(m) = map_of(pre, step, level) {
                        h.normal = transform::normal_to_parent(&m, h.normal);
                    }
                }
                t_max = h.t;
                best = Some(h);
                if ANY {
                    break 'nodes;
                }
            }
        }
    }
    cx.params.copy_from_slice(&cx.chain.params[pbase..][..np]);
    cx.instance = cx.chain.instances[base];
    cx.chain.rays.truncate(base);
    cx.chain.instances.truncate(base);
    cx.chain.params.truncate(pbase);
    best
}

/// Computes the chain's levels down to `k` for this ray, each from the one above as the walk
/// down the chain would: the ray through the level's map, the instance of the recursive child,
/// the parameters through the C-nodes on the way.
#[inline]
fn reach(pre: &Prepared, step: &Step, chain: &Chain, at: &Memo, k: usize, cx: &mut Scratch) {
    let (base, pbase, np) = (at.base, at.params, at.np);
    let g = pre.graph();
    let c = &mut cx.chain;
    while c.rays.len() - base <= k {
        let j = c.rays.len() - base - 1;
        let ray = match map_of(pre, step, &chain.levels[j]) {
            Some(m) => transform::ray_to_local(&m, &c.rays[base + j]),
            None => c.rays[base + j],
        };
        let instance = child_instance(c.instances[base + j], step.rec);
        let start = c.params.len();
        c.params
            .extend_from_within(pbase + j * np..pbase + (j + 1) * np);
        for calc in &step.calcs {
            if let NodeKind::Calc { assign, .. } = &g.nodes[calc.index()].kind {
                for (p, e) in assign {
                    let v = e.eval(&Env::new(&c.params[start..], instance));
                    c.params[start + p.index()] = v;
                }
            }
        }
        c.rays.push(ray);
        c.instances.push(instance);
    }
}

/// The map of level `level`'s T-node into the next level, as the traversal reads it (`None`:
/// none, or the identity).
#[inline(always)]
fn map_of(pre: &Prepared, step: &Step, level: &Level) -> Option<glam::DAffine3> {
    let t = step.transform?;
    if !level.transform.is_cached() {
        return None;
    }
    pre.affine_way(t, level.transform).flatten()
}
