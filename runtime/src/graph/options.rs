//! What a model is prepared with: the [`Options`] of a prepared graph, and the settings of the
//! refinement of curved rays it carries down to them ([`Refine`]). They live below the trace
//! that reads them, so that the prepared graph needs nothing from the trace.

use crate::graph::packed_maps::PackMaps;

/// The most linear tapers about one axis that a tapered ray follows in closed form, one inside
/// another (each state records how many stand above it, in 3 bits).
pub const MAX_TAPERS: usize = 6;

/// How a model is prepared.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// The deepest a path through a recursion may go (in nodes), at most
    /// [`DEPTH_LIMIT`](crate::graph::depth::DEPTH_LIMIT). Deeper paths are an error when the
    /// model is built, and a counted cutoff while rendering. A graph without cycles may have
    /// paths as long as its nodes are many, up to the limit.
    pub max_depth: u32,
    /// The most (node, state) boxes kept; states beyond it are bounded with others of their
    /// node (see `graph::past_cap`), looked up by key and counted.
    pub bounds_cap: usize,
    /// Fold constants and fuse constant transform lists once, here. Off only to measure what
    /// that buys: every expression and every list is then evaluated per visit.
    pub precompute: bool,
    /// How curved rays below nonlinear T-nodes are refined.
    pub refine: Refine,
    /// Grid samples per face edge for the bounds of nonlinear T-nodes.
    pub warp_grid: usize,
    /// Whether the states' affine maps are packed (the same pictures, less memory, a little
    /// slower; see [`crate::graph::packed_maps`]).
    pub pack_maps: PackMaps,
    /// Trace recursions through unions as balanced hierarchies over their instances (the
    /// same pictures; off only to measure what that buys; see [`crate::graph::chain`]).
    pub chains: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_depth: 512,
            bounds_cap: 1 << 16,
            precompute: true,
            refine: Refine::default(),
            warp_grid: 16,
            pack_maps: PackMaps::Auto,
            chains: true,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// The paper's triple chord-height test, from the initial segments given.
    Paper,
    /// A segment per π/4 of rotation, then each segment's midpoint tested against its chord.
    Guarded,
}

/// When a curved ray is refined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// The paper's: the whole clipped ray is refined to ε first, then a strip tree of its
    /// segments is queried against the child's box.
    UpFront,
    /// Bound-guided: a segment is split only while its box, grown by its error bound, meets
    /// the box of a leaf below the T-node (a primitive, or a nested nonlinear T-node); it is
    /// refined to ε only there, and segments that meet nothing are dropped unrefined.
    Lazy,
}

/// What ε is measured in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Unit {
    /// The T-node's own frame (the paper's; 1e-5 suits a unit object).
    Local,
    /// World units, taken into the T-node's frame by the ray's scale there.
    World,
    /// A fraction of the ray's footprint (its pixel's width, `crate::graph::lod::Footprint`,
    /// which the renderer sets for camera, shadow and mirror rays alike) where the ray enters
    /// the T-node's box; never finer than 1e-7 world units.
    Pixel,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refine {
    /// Largest allowed deviation of the polyline from the curve, in `unit`s.
    pub epsilon: f64,
    pub unit: Unit,
    pub method: Method,
    pub strategy: Strategy,
    /// Query the up-front polyline through a strip tree (off: every segment's box is tested).
    pub strip_tree: bool,
    /// Lazy: hand a segment whose tube reaches only nested curved T-nodes down as a coarse
    /// chord, the nested T-nodes evaluating the true curve through it (off: refine it to ε
    /// first, as up front, so every nested level starts from a chord).
    pub coarse_chords: bool,
    /// Trace the parts of a ray beyond a bend's region straight, through the rigid motion the
    /// bend is there (off: the whole ray through the T-node is curved, for comparison).
    pub rigid_parts: bool,
    /// Trace a straight ray through a linear taper in closed form, walking the child's subtree
    /// once and refining only at primitives, where the subtree's maps allow it (off: as any
    /// curved ray, for comparison; see `trace::tapered`).
    pub exact_tapers: bool,
    /// Most vertices of one polyline.
    pub max_points: usize,
    /// Most rounds of splitting (each round at most halves a segment): the depth cap.
    pub max_rounds: u32,
}

/// The default tolerance of curved rays, in the T-node's frame (see `nlcsg chart` for why).
pub const DEFAULT_EPSILON: f64 = 1e-5;

impl Default for Refine {
    fn default() -> Self {
        Refine {
            epsilon: DEFAULT_EPSILON,
            unit: Unit::Local,
            method: Method::Guarded,
            strategy: Strategy::Lazy,
            strip_tree: true,
            coarse_chords: true,
            rigid_parts: true,
            exact_tapers: true,
            max_points: 1 << 14,
            max_rounds: 40,
        }
    }
}

/// The most vertices a polyline may be allowed (`Refine::max_points`): 16 bytes of scratch
/// each, per nesting level and thread.
pub const MAX_POINTS: usize = 1 << 20;

/// The most rounds of splitting (`Refine::max_rounds`): a segment halved this often is below
/// f64's resolution of any ray.
pub const MAX_ROUNDS: u32 = 64;

impl Refine {
    /// Refuses settings no render can follow: an ε that is not a positive number, caps of no
    /// points or past [`MAX_POINTS`] and [`MAX_ROUNDS`]. (A NaN ε refined every curve to its
    /// caps and left holes.)
    pub fn check(&self) -> Result<(), crate::error::Error> {
        use crate::error::Error;
        if !(self.epsilon > 0.0 && self.epsilon.is_finite()) {
            return Err(Error::setting(
                "epsilon",
                format!("ε must be a positive number, got {}", self.epsilon),
            ));
        }
        if !(2..=MAX_POINTS).contains(&self.max_points) {
            return Err(Error::setting(
                "max_points",
                format!(
                    "a curved ray's polyline may have 2 to {MAX_POINTS} points, not {}",
                    self.max_points
                ),
            ));
        }
        if !(1..=MAX_ROUNDS).contains(&self.max_rounds) {
            return Err(Error::setting(
                "max_rounds",
                format!(
                    "a curved ray is split 1 to {MAX_ROUNDS} rounds, not {}",
                    self.max_rounds
                ),
            ));
        }
        Ok(())
    }

    /// ε in the frame of a T-node whose parent-frame ray is `ray` (world `t`, so `|d|` is the
    /// frame's scale against the world), entered at `t_enter`, the ray's footprint being
    /// `footprint`.
    pub fn local_epsilon(
        &self,
        ray: &crate::geometry::ray::Ray,
        t_enter: f64,
        footprint: &crate::graph::lod::Footprint,
    ) -> f64 {
        let scale = ray.dir.length();
        match self.unit {
            Unit::Local => self.epsilon,
            Unit::World => self.epsilon * scale,
            Unit::Pixel => (self.epsilon * footprint.width_at(t_enter)).max(1e-7) * scale,
        }
    }

    /// The tolerance in a frame below one where it is `eps`, lengths there being `stretch()`
    /// times as long: the same in the T-node's own frame (`stretch` not asked), scaled for
    /// world or pixel units.
    pub fn epsilon_below(&self, eps: f64, stretch: impl FnOnce() -> f64) -> f64 {
        match self.unit {
            Unit::Local => eps,
            Unit::World | Unit::Pixel => eps * stretch(),
        }
    }
}
