nlcsg::pl_system! {
    pub system Model {
        root top;
        node top = material { color: (1, 0, 0), shine: 3 } -> sphere(1);
    }
}

fn main() {}
