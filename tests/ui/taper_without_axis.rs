nlcsg::pl_system! {
    pub system Model {
        root top;
        node top = transform [taper(w: 1 - 0.5 * w)] -> sphere(1);
    }
}

fn main() {}
