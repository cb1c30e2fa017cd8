nlcsg::pl_system! {
    pub system Model {
        param depth = 2;
        root top;
        node top = union { sphere(depht), box(0, 0, 0, 1, 1) };
    }
}

fn main() {}
