nlcsg::pl_system! {
    pub system Model {
        param a = 1;
        root top;
        node top = sphere(max(a));
    }
}

fn main() {}
