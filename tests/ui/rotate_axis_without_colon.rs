nlcsg::pl_system! {
    pub system Model {
        root top;
        node top = transform [rotate(y, 30)] -> sphere(1);
    }
}

fn main() {}
