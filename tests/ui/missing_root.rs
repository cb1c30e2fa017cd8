nlcsg::pl_system! {
    pub system Model {
        node top = sphere(1);
    }
}

fn main() {}
