nlcsg::pl_system! {
    pub system Model {
        param depth = 2;
        root top;
        node top = union { sphere(1), missing };
    }
}

fn main() {}
