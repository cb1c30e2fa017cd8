nlcsg::pl_system! {
    pub system Model {
        root top;
        root other;
        node top = sphere(1);
        node other = sphere(2);
    }
}

fn main() {}
