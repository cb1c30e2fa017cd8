nlcsg::pl_system! {
    pub system Model {
        param depth = 2;
        param depth = 3;
        root top;
        node top = sphere(depth);
    }
}

fn main() {}
