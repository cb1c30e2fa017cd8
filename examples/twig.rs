//! A user's own model, compiled into its own renderer: a twig that branches three ways at every
//! level, with per-instance variation from `hash`, leaves at the tips.
//!
//! ```sh
//! cargo run --release --example twig            # writes twig.png
//! cargo run --release --example twig -- -D depth=8 -o deep.png --stats
//! cargo run --release --example twig -- --help
//! ```

use nlcsg::pl_system;

pl_system! {
    /// A branching twig: a slightly tapered stem, three children turned about it, leaves at the
    /// tips. Every instance turns a little differently (`hash`).
    pub system Twig {
        param depth = 6;
        param angle = 34;
        root twig;

        node twig = material { color: (0.42, 0.28, 0.16), specular: 0.08 } -> branch;
        node branch = if depth > 0 {
            calc { depth = depth - 1 } -> union {
                cone(0, 0.07, 1, 0.05),
                transform [translate(0, 1, 0), rotate(y: 100 * hash(1)), rotate(z: angle + 12 * hash(2)), scale(0.74)] -> branch,
                transform [translate(0, 1, 0), rotate(y: 120 + 100 * hash(3)), rotate(z: angle), scale(0.7)] -> branch,
                transform [translate(0, 0.92, 0), rotate(y: 240 + 80 * hash(4)), rotate(z: angle * 0.8), scale(0.64)] -> branch,
            }
        } else {
            leaf
        };
        node leaf = material { color: (0.2 + 0.25 * hash(5), 0.5 + 0.25 * hash(6), 0.12), specular: 0.2 }
            -> transform [scale(1, 0.4, 1)] -> sphere(0.22);
    }

    scene {
        camera: (0.5, 1.7, 5.6), look_at: (0, 1.45, 0), fov: 42,
        ground: checker(0),
    }
}

/// Every flag of `nlcsg render` (`-D`, `--width`, `--spp`, `--stats`, `--interpret`, …).
fn main() {
    nlcsg::cli::main::<Twig>();
}
