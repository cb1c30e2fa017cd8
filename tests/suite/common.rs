//! Helpers shared by the integration tests.

use nlcsg::glam::DVec3;
use nlcsg::ray::Ray;

/// A small deterministic generator (SplitMix64), so failures reproduce exactly.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        nlcsg::expr::mix64(self.0)
    }
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    pub fn unit_vector(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            let l = v.length();
            if l > 0.1 && l <= 1.0 {
                return v / l;
            }
        }
    }
    /// A ray from a point on a sphere of radius `r` around the origin towards a point within
    /// `spread` of the origin, with a direction of random length (t is not a distance).
    pub fn ray_at_origin(&mut self, r: f64, spread: f64) -> Ray {
        let o = self.unit_vector() * r;
        let target = self.unit_vector() * spread * self.uniform();
        let d = (target - o) * self.range(0.3, 3.0);
        Ray::new(o, d)
    }
}

/// Runs the `nlcsg` binary with `args` and the environment variables `env`: its exit code
/// and what it wrote on stderr.
pub fn nlcsg_with(args: &[&str], env: &[(&str, &str)]) -> (i32, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_nlcsg"))
        .args(args)
        .envs(env.iter().copied())
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `nlcsg` with `args`, which must succeed.
pub fn nlcsg_ok(args: &[&str]) {
    let (code, err) = nlcsg_with(args, &[]);
    assert_eq!(code, 0, "{args:?}: {err}");
}

/// A new empty folder for test `name` of this process.
pub fn temp_folder(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("nlcsg-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
