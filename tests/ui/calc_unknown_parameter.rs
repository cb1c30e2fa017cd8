nlcsg::pl_system! {
    pub system Model {
        param depth = 2;
        root top;
        node top = calc { size = depth * 2 } -> sphere(1);
    }
}

fn main() {}
