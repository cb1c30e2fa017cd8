#![deny(deprecated)]

nlcsg::pl_system! {
    pub system Model {
        root top;
        node top = sphere(1);
        node forgotten = box(0, 0, 0, 1, 1, 1);
    }
}

fn main() {}
