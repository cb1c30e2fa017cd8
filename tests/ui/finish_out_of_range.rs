nlcsg::pl_system! {
    pub system Model {
        param s = 0.5;
        root top;
        node top = material { color: (1, 1, 1), specular: s, diffuse: -0.5, reflection: 2 } -> sphere(1);
    }
}

fn main() {}
