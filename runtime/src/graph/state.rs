//! The name of a (node, parameter state) of a prepared graph.

/// A (node, parameter state) of a prepared graph: an index into its state table (a cached
/// state); a state past the cache's cap, which carries the slot of a box holding it and
/// others like it (see `graph::past_cap`); or [`StateId::UNCACHED`], a state nothing
/// is known of (not culled).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(transparent)]
pub struct StateId(pub(crate) u32);

impl StateId {
    /// A state nothing is known of: its box is everything.
    pub const UNCACHED: StateId = StateId(u32::MAX);

    /// The bit that marks a state past the cap (the rest is its box's slot).
    pub(crate) const PAST_CAP: u32 = 1 << 31;

    #[inline]
    pub(crate) fn new(index: usize) -> StateId {
        StateId(index as u32)
    }

    /// A state past the cache's cap, bounded by the box in slot `slot`.
    #[inline]
    pub(crate) fn past_cap(slot: u32) -> StateId {
        StateId(StateId::PAST_CAP | slot)
    }

    /// Whether it is in the state table.
    #[inline]
    pub fn is_cached(self) -> bool {
        self.0 < StateId::PAST_CAP
    }

    /// Its index in the state table (of a cached state).
    #[inline]
    pub(crate) fn index(self) -> usize {
        self.0 as usize
    }

    /// Its box's slot, for a state past the cap.
    #[inline]
    pub(crate) fn past_cap_slot(self) -> Option<u32> {
        (!self.is_cached() && self != StateId::UNCACHED).then_some(self.0 & !StateId::PAST_CAP)
    }
}
