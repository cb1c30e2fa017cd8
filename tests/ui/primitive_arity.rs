nlcsg::pl_system! {
    pub system Model {
        root top;
        node top = cylinder(0, 1);
    }
}

fn main() {}
