nlcsg::pl_system! {
    pub system Model {
        root tree;
        node tree = union {
            cylinder(0, 1, 0.1),
            transform [translate(0, 1, 0), scale(0.5)] -> tree,
        };
    }
}

fn main() {}
