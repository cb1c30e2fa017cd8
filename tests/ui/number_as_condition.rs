nlcsg::pl_system! {
    pub system Model {
        param depth = 2;
        root top;
        node top = if depth { sphere(1) } else { sphere(2) };
    }
}

fn main() {}
