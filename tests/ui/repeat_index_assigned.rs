nlcsg::pl_system! {
    pub system Model {
        param d = 2;
        root top;
        node top = repeat i in 0..3 { calc { i = 1 } -> sphere(d) };
    }
}

fn main() {}
