nlcsg::pl_system! {
    pub system Model {
        root top;
        node top = cube(1);
    }
}

fn main() {}
