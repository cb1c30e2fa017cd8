nlcsg::pl_system! {
    pub system Model {
        param a = 1;
        root top;
        node top = sphere(sinh(a) + 2);
    }
}

fn main() {}
