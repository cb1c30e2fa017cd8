//! Union chains: a recursion through a union, as L-system tools write it
//! (`if n > 0 { calc { n = n - 1 } -> union { part, transform [ … ] -> self } } else { … }`),
//! traced as a balanced hierarchy over its instances, with the graph below each instance.
//!
//! Traced as written, each level of such a chain is a union of its parts and the rest, and the
//! rest's box holds every level below it: a ray near the chain tests every level's boxes in
//! turn, as many as the chain is deep. Here the prepared graph finds each chain once, from its
//! cached states: the union's states level by level, the affine map from each level to the
//! next, and every level's parts (the union's other children, and at the last level the
//! recursive child, where the recursion ends). A bounding-volume hierarchy over the parts'
//! boxes, mapped into the chain's first frame, finds the parts a ray may meet, front to back.
//!
//! The pictures are those of the chain traced as written. A part is traced with the very ray,
//! parameter values and instance the walk down the chain gives it: the level's ray is the ray
//! of the level above through the same map, its parameters those above through the same C-node
//! assignments (evaluated per ray, as a walk does: a colour that no box depends on may differ
//! between two walks of the same states), its instance the same `hash` identity. Each level is
//! computed once per ray that reaches a part of it, and kept in the scratch for the parts after.
//! A part is entered where its own box, in its own frame, is entered, as the union would test
//! it; the hierarchy's boxes only skip, and are grown by far more than the rounding of the maps
//! that place them (and, for a curved ray's coarse chord, by as much as its tube grows on the
//! way down). Only the order in which parts are visited differs: where a part is curved, its
//! hit is refined within the range left when it is visited, so it may move by up to ε (3 pixels
//! of 76 800 by 1/255 on the natural conifer).
//!
//! A union written out wide ([`WIDE_UNION`] children or more) that does not recurse is a chain
//! of one level: the same hierarchy over its children finds those a ray may meet.
//!
//! A chain is traced so only where nothing else happens on the way from one level to the next:
//! a union's one child leads back to it through C-, S- and at most one affine T-node (no
//! material, no other union), with level of detail off and every path's depth proven. Anywhere
//! else, for tapered rays, and for a chain entered part way down, the union is traced as
//! written. Compiled code traces a chain the same way, its parts interpreted.

use crate::geometry::bounds::Aabb;
use crate::graph::state::StateId;
use crate::graph::NodeId;
use glam::DVec3;
use rustc_hash::FxHashMap;

/// The fewest levels a chain has before it is traced as a hierarchy: shorter ones cost little
/// as written.
pub const MIN_LEVELS: usize = 8;

/// The most parts all chains of a model may have together (about 100 bytes each with the
/// hierarchy: 27 MB at most); past it the chains found later are traced as written.
pub const MAX_PARTS: usize = 1 << 18;

/// The most nodes the search for a union's way back to itself visits (a chain's step is a few
/// nodes; a union with more in between is traced as written).
pub(crate) const MAX_PATH_SEARCH: usize = 256;

/// Parts per leaf of the hierarchy.
pub(crate) const LEAF_PARTS: usize = 4;

/// How far the hierarchy's boxes are grown, relative to their reach from the origin: the maps
/// that place them, composed level by level, round to about `levels × 1e-16` of it.
pub(crate) const GROWTH: f64 = 1e-9;

/// The deepest the hierarchy is (median splits of at most [`MAX_PARTS`] parts in leaves of
/// [`LEAF_PARTS`]: 17 levels), with room to spare: the traversal's stack, which holds at most
/// one node a level.
pub(crate) const MAX_HEIGHT: usize = 32;
const _: () = assert!(MAX_PARTS <= LEAF_PARTS << (MAX_HEIGHT - 2));

/// How a union's recursion passes from one level to the next: its child that leads back to it,
/// and the nodes on the way. A wide union that does not recurse ([`WIDE_UNION`] children or
/// more) is a chain of one level, its step [`Step::WIDE`]: its parts are its children.
#[derive(Clone, Debug)]
pub(crate) struct Step {
    /// The union's child edge that leads back to it ([`NO_WAY_BACK`] for none).
    pub(crate) rec: usize,
    /// The T-node on the way, if any.
    pub(crate) transform: Option<NodeId>,
    /// The C-nodes on the way, in order: their assignments give the next level's parameters.
    pub(crate) calcs: Vec<NodeId>,
}

pub use nlcsg_lang::vocab::WIDE_UNION;

/// The recursive child of a union that has none.
pub(crate) const NO_WAY_BACK: usize = usize::MAX;

impl Step {
    /// A wide union's: one level, every child a part.
    pub(crate) const WIDE: Step = Step {
        rec: NO_WAY_BACK,
        transform: None,
        calcs: vec![],
    };
}

/// One level of a chain: the union's state there, and the state of the T-node on the way to
/// the next level (`UNCACHED` where there is none, or at the last level), whose map the
/// traversal reads as it would there.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Level {
    pub(crate) state: StateId,
    pub(crate) transform: StateId,
}

/// A part of a chain: child `child` of the union at level `level`, in state `state`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Part {
    pub(crate) state: StateId,
    pub(crate) level: u16,
    pub(crate) child: u16,
}

/// A box of the hierarchy in single precision, rounded outwards: it only skips, so it may be
/// a little larger than the boxes it holds, never smaller. Half the bytes of an [`Aabb`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Box32 {
    pub(crate) min: [f32; 3],
    pub(crate) max: [f32; 3],
}

impl Box32 {
    pub(crate) fn of(b: &Aabb) -> Box32 {
        let down = |x: f64| {
            let f = x as f32;
            if f64::from(f) > x {
                f.next_down()
            } else {
                f
            }
        };
        let up = |x: f64| {
            let f = x as f32;
            if f64::from(f) < x {
                f.next_up()
            } else {
                f
            }
        };
        Box32 {
            min: b.min.to_array().map(down),
            max: b.max.to_array().map(up),
        }
    }

    /// The box, grown by `g` on every side.
    #[inline(always)]
    pub(crate) fn grown(&self, g: f64) -> Aabb {
        let v = |a: [f32; 3]| DVec3::new(a[0].into(), a[1].into(), a[2].into());
        Aabb::new(v(self.min) - g, v(self.max) + g)
    }
}

/// A node of the hierarchy: a box, and either `count` parts from `first` (a leaf) or, where
/// `count` is 0, two nodes from `first`. A coarse chord of a curved ray (a tube of radius `r`)
/// tests the box grown by `r × grow`: the most a tube's radius grows on the way down to a part
/// below, mapped back into the first level's frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BvhNode {
    pub(crate) bounds: Box32,
    pub(crate) grow: f32,
    pub(crate) first: u32,
    pub(crate) count: u32,
}

// What a node costs: 36 bytes, about one a part.
const _: () = assert!(std::mem::size_of::<BvhNode>() == 36);

/// One chain: the levels of a union's recursion from a state that no level above leads to.
#[derive(Debug)]
pub struct Chain {
    pub(crate) step: u32,
    pub(crate) levels: Vec<Level>,
    pub(crate) parts: Vec<Part>,
    pub(crate) bvh: Vec<BvhNode>,
}

/// The chains of a prepared graph, found once when it is built.
#[derive(Debug, Default)]
pub struct Chains {
    pub(crate) steps: Vec<Step>,
    /// Chains by the state of their first level.
    pub(crate) by_head: FxHashMap<StateId, u32>,
    pub(crate) chains: Vec<Chain>,
    /// Per node, whether it is a union that recurses as a chain (where to look at all).
    pub(crate) unions: Vec<bool>,
}

impl Chains {
    /// The chain that starts at union `id` in `state`, if any.
    #[inline(always)]
    pub fn at(&self, id: NodeId, state: StateId) -> Option<&Chain> {
        if !self.unions.get(id.index()).copied().unwrap_or(false) {
            return None;
        }
        self.by_head.get(&state).map(|&c| &self.chains[c as usize])
    }

    /// Whether the recursions through union `id` are traced as hierarchies (where they are
    /// long enough, and met from their first level).
    pub fn balances(&self, id: NodeId) -> bool {
        self.unions.get(id.index()).copied().unwrap_or(false)
    }

    /// Chains found, and their parts.
    pub fn counts(&self) -> (usize, usize) {
        (
            self.chains.len(),
            self.chains.iter().map(|c| c.parts.len()).sum(),
        )
    }

    /// Bytes kept.
    pub fn bytes(&self) -> usize {
        self.chains
            .iter()
            .map(|c| {
                std::mem::size_of::<Chain>()
                    + c.levels.len() * std::mem::size_of::<Level>()
                    + c.parts.len() * std::mem::size_of::<Part>()
                    + c.bvh.len() * std::mem::size_of::<BvhNode>()
            })
            .sum::<usize>()
            + self.by_head.len() * (std::mem::size_of::<(StateId, u32)>() + 8)
            + self.unions.len()
    }

    pub(crate) fn step(&self, chain: &Chain) -> &Step {
        &self.steps[chain.step as usize]
    }
}
