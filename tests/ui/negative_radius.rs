nlcsg::pl_system! {
    pub system Model {
        root top;
        node top = union { sphere(1), transform [translate(2, 0, 0)] -> sphere(-0.5) };
    }
}

fn main() {}
