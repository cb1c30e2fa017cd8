nlcsg::pl_system! {
    pub system Model {
        param build_with = 1;
        root top;
        node top = sphere(1);
    }
}

fn main() {}
