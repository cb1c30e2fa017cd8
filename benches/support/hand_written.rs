//! The reference of issue 7: a Sierpinski tracer written by hand for this one model — world
//! space, bounding spheres, children front to back with early exit, primary rays only — on the
//! built-in's geometry (`tet` of depth `d` at centre `c` and scale `s`: a sphere of radius `s`
//! at `d = 0`, else four `tet`s of depth `d - 1` at `c + s·corner`, scale `s / 2`).
//! Used by `benches/primary_rays.rs` (rays against rays) and `examples/hand_written.rs` (whole
//! process against `nlcsg render`).

use nlcsg::glam::DVec3;

const CORNERS: [DVec3; 4] = [
    DVec3::new(0.5, 0.5, 0.5),
    DVec3::new(0.5, -0.5, -0.5),
    DVec3::new(-0.5, 0.5, -0.5),
    DVec3::new(-0.5, -0.5, 0.5),
];

pub struct Sierpinski {
    depth: u32,
    /// `bound[d]`: the radius of a bounding sphere of a `tet` of depth `d` at scale 1.
    bound: Vec<f64>,
}

impl Sierpinski {
    pub fn new(depth: u32) -> Sierpinski {
        let mut bound = vec![1.0];
        for d in 1..=depth as usize {
            bound.push(CORNERS[0].length() + 0.5 * bound[d - 1]);
        }
        Sierpinski { depth, bound }
    }

    /// The nearest hit's parameter along the ray.
    pub fn intersect(&self, origin: DVec3, dir: DVec3) -> Option<f64> {
        let inv_a = 1.0 / dir.dot(dir);
        let mut best = f64::INFINITY;
        self.visit(origin, dir, inv_a, DVec3::ZERO, 1.0, self.depth, &mut best);
        best.is_finite().then_some(best)
    }

    /// Entry and exit of the ray into the sphere at `c` of radius `r`.
    #[inline(always)]
    fn sphere(o: DVec3, d: DVec3, inv_a: f64, c: DVec3, r: f64) -> Option<(f64, f64)> {
        let oc = o - c;
        let hb = oc.dot(d) * inv_a;
        let disc = hb * hb - (oc.dot(oc) - r * r) * inv_a;
        if disc < 0.0 {
            return None;
        }
        let sq = disc.sqrt();
        Some((-hb - sq, -hb + sq))
    }

    #[allow(clippy::too_many_arguments)]
    fn visit(&self, o: DVec3, d: DVec3, inv_a: f64, c: DVec3, s: f64, depth: u32, best: &mut f64) {
        if depth == 0 {
            if let Some((t0, t1)) = Self::sphere(o, d, inv_a, c, s) {
                let t = if t0 > 0.0 { t0 } else { t1 };
                if t > 0.0 && t < *best {
                    *best = t;
                }
            }
            return;
        }
        let half = 0.5 * s;
        let r = half * self.bound[depth as usize - 1];
        let mut near = [(0.0, DVec3::ZERO); 4];
        let mut n = 0;
        for corner in CORNERS {
            let cc = c + s * corner;
            if let Some((t0, t1)) = Self::sphere(o, d, inv_a, cc, r) {
                if t1 > 0.0 && t0 < *best {
                    // Insertion sort by entry.
                    let mut i = n;
                    while i > 0 && near[i - 1].0 > t0 {
                        near[i] = near[i - 1];
                        i -= 1;
                    }
                    near[i] = (t0, cc);
                    n += 1;
                }
            }
        }
        for &(t0, cc) in &near[..n] {
            if t0 >= *best {
                break;
            }
            self.visit(o, d, inv_a, cc, half, depth - 1, best);
        }
    }
}
