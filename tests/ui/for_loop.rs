nlcsg::pl_system! {
    pub system Model {
        root top;
        node top = for i in 0..3 { sphere(1) };
    }
}

fn main() {}
