nlcsg::pl_system! {
    pub system Model {
        param n = 3;
        root top;
        node top = union {
            repeat i in 0..2.5 { sphere(1) },
            repeat j in 5..n { sphere(1) },
            repeat k in 0..5000 { sphere(1) },
        };
    }
}

fn main() {}
