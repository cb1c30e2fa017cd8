nlcsg::pl_system! {
    pub system Model {
        root top;
        node top = union { material { color: (1, 0, 0) }, sphere(1), paint };
        node paint = material { color: (0, 1, 0) };
    }
}

fn main() {}
