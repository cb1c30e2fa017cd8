nlcsg::pl_system! {
    pub system Model {
        root top;
        node top = transform [shear(1, 0, 0)] -> sphere(1);
    }
}

fn main() {}
