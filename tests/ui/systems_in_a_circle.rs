nlcsg::pl_system! {
    pub system A {
        root a;
        node a = transform [translate(0, 1, 0)] -> B();
    }

    pub system B {
        param r = 1;
        root b;
        node b = union { sphere(r), A() };
    }

    pub system C {
        root c;
        node c = union { D(), B(r: 2), Tree(x: 1, 3) };
    }

    pub system Tree {
        param h = 1;
        root t;
        node t = sphere(h);
    }
}

fn main() {}
