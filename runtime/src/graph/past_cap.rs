//! Boxes for the states the bounds cache has no room for (the cache's cap).
//!
//! Past the cap the build still walks every reachable state once (checking its arguments as
//! it does below the cap) but keeps no entry for it. Instead each state's box is added to
//! two unions that traversals can find again from what they hold at a state they cannot look
//! up, its node and parameter values:
//!
//! - its **group**, the states of its node with the same values of the parameters its
//!   geometry reads, differing only in their instance (the `hash`-varied copies of one level of
//!   a recursion: the twig's branches at one depth, turned differently); groups are kept up to
//!   a bound, and
//! - its **node**, every state of the node past the cap, always.
//!
//! Both hold every state that falls in them, because the walk meets every state a ray can
//! reach (the same expressions choose the same branches). The walk has a limit of its own, a
//! multiple of the cap: a model with more states is an error when it is built, not a render
//! that never ends.

use crate::geometry::bounds::Aabb;
use crate::graph::NodeId;
use rustc_hash::FxHashMap;
use std::hash::Hash;

/// The boxes of the states past the cap, by slot: one slot per node (the node's union), then
/// one per group (`K`, the key of a group).
pub(crate) struct PastCap<K> {
    boxes: Vec<Aabb>,
    groups: FxHashMap<K, u32>,
}

impl<K> Default for PastCap<K> {
    fn default() -> Self {
        PastCap {
            boxes: vec![],
            groups: FxHashMap::default(),
        }
    }
}

impl<K: Hash + Eq> PastCap<K> {
    /// The slot bounding a state past the cap of node `node` in group `group` (its key without
    /// the instance): the group's when it was kept, else the node's.
    #[inline]
    pub(crate) fn slot(&self, node: NodeId, group: &K) -> u32 {
        self.groups.get(group).copied().unwrap_or(node.0)
    }

    #[inline]
    pub(crate) fn box_of(&self, slot: u32) -> Aabb {
        self.boxes[slot as usize]
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }

    pub(crate) fn heap_bytes(&self) -> usize {
        let group = std::mem::size_of::<K>() + 4 + 8;
        self.boxes.capacity() * std::mem::size_of::<Aabb>() + self.groups.capacity() * group
    }
}

/// The unions as the build walk fills them.
pub(crate) struct PastCapWalk<K> {
    nodes: Vec<Option<Aabb>>,
    groups: FxHashMap<K, u32>,
    group_boxes: Vec<Aabb>,
    max_groups: usize,
}

impl<K: Hash + Eq> PastCapWalk<K> {
    pub(crate) fn new(nodes: usize, max_groups: usize) -> PastCapWalk<K> {
        PastCapWalk {
            nodes: vec![None; nodes],
            groups: FxHashMap::default(),
            group_boxes: vec![],
            max_groups,
        }
    }

    /// Adds state box `b` of node `node` in group `group`.
    pub(crate) fn add(&mut self, node: NodeId, group: K, b: Aabb) {
        let n = &mut self.nodes[node.index()];
        *n = Some(n.map_or(b, |a| a.union(&b)));
        if let Some(&g) = self.groups.get(&group) {
            let g = &mut self.group_boxes[g as usize];
            *g = g.union(&b);
        } else if self.groups.len() < self.max_groups {
            // A group is kept from its first state on, or never: a kept one has them all.
            self.groups.insert(group, self.group_boxes.len() as u32);
            self.group_boxes.push(b);
        }
    }

    /// The boxes (everything for a node it never met past the cap); empty when no state
    /// was past the cap.
    pub(crate) fn finish(self) -> PastCap<K> {
        if self.nodes.iter().all(Option::is_none) {
            return PastCap::default();
        }
        let mut boxes: Vec<Aabb> = self
            .nodes
            .into_iter()
            .map(|b| b.unwrap_or(Aabb::EVERYTHING))
            .collect();
        let mut groups = self.groups;
        for slot in groups.values_mut() {
            boxes.push(self.group_boxes[*slot as usize]);
            *slot = boxes.len() as u32 - 1;
        }
        boxes.shrink_to_fit();
        groups.shrink_to_fit();
        PastCap { boxes, groups }
    }
}
