nlcsg::pl_system! {
    pub system Model {
        param k = 2;
        root top;
        node top = transform [taper(y: k * 0)] -> sphere(1);
    }
}

fn main() {}
