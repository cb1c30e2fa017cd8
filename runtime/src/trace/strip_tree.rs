//! The strip tree (paper §5.2): a balanced tree of boxes over a refined polyline's segments,
//! built bottom-up in O(n) (the segments are ordered by `t`, so the tree is implicit), and
//! queried against a child's box front to back, stopping where the caller says.

use crate::geometry::bounds::Aabb;
use crate::trace::curve_scratch::CurveScratch;
use crate::trace::refine::{refine, Refine, RefineStats, Vertex};
use glam::DVec3;

impl CurveScratch {
    /// Refines `parent` through `warp` over `[t0, t1]` to `eps` and builds the strip tree.
    pub(crate) fn build(
        &mut self,
        curve: &dyn Fn(f64) -> DVec3,
        n: usize,
        span: (f64, f64),
        eps: f64,
        settings: &Refine,
        stats: &mut RefineStats,
    ) {
        let r = Refine {
            epsilon: eps,
            ..*settings
        };
        refine(curve, span, n, &r, &mut self.poly, &mut self.refine, stats);
        if !r.strip_tree {
            return;
        }
        // Strip tree, bottom-up: segments are ordered by t, so the tree is implicit.
        self.tree.clear();
        self.levels.clear();
        for w in self.poly.windows(2) {
            let mut b = Aabb::EMPTY;
            b.include(w[0].p);
            b.include(w[1].p);
            self.tree.push(b);
        }
        let mut start = 0;
        let mut len = self.tree.len();
        self.levels.push((start, len));
        while len > 1 {
            for i in (0..len).step_by(2) {
                let b = if i + 1 < len {
                    self.tree[start + i].union(&self.tree[start + i + 1])
                } else {
                    self.tree[start + i]
                };
                self.tree.push(b);
            }
            start += len;
            len = len.div_ceil(2);
            self.levels.push((start, len));
        }
    }

    /// Calls `f` with each segment whose box overlaps `target`, front to back, until it
    /// returns `true`.
    pub(crate) fn for_segments(
        &mut self,
        target: &Aabb,
        mut f: impl FnMut(usize, &Vertex, &Vertex) -> bool,
    ) {
        if self.poly.len() < 2 {
            return;
        }
        self.stack.clear();
        let top = self.levels.len() - 1;
        self.stack.push((top as u8, 0));
        while let Some((level, i)) = self.stack.pop() {
            let (start, len) = self.levels[level as usize];
            if i as usize >= len {
                continue;
            }
            let b = &self.tree[start + i as usize];
            if b.intersection(target).is_empty() {
                continue;
            }
            if level == 0 {
                let k = i as usize;
                if f(k, &self.poly[k], &self.poly[k + 1]) {
                    return;
                }
            } else {
                // Right first, so the left (earlier) child is visited first.
                self.stack.push((level - 1, 2 * i + 1));
                self.stack.push((level - 1, 2 * i));
            }
        }
    }
}
