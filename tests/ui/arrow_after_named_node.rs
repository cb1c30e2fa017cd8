nlcsg::pl_system! {
    pub system Model {
        root top;
        node top = union { bark -> sphere(1.0), sphere(2) };
        node bark = material { color: (0.4, 0.3, 0.2) } -> sphere(1);
    }
}

fn main() {}
