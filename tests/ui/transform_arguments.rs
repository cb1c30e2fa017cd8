nlcsg::pl_system! {
    pub system Model {
        root top;
        node top = transform [translate(1, 2)] -> sphere(1);
    }
}

fn main() {}
