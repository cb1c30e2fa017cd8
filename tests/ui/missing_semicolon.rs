nlcsg::pl_system! {
    pub system Model {
        param depth = 2
        root top;
        node top = sphere(1);
    }
}

fn main() {}
