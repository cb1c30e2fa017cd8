//! Generated code is hygienic: it must not depend on what the user's names shadow.

mod a {
    nlcsg::pl_system! {
        pub system Box { param depth = 1; root a; node a = union { sphere(1), transform [translate(1, 0, 0)] -> sphere(0.5) }; }
    }
}
mod b {
    nlcsg::pl_system! {
        pub system Vec { param k = 1; root a; node a = transform [taper(y: 1 - 0.1 * k * y)] -> box(0, 0, 0, 1, 1, 1); }
    }
}
mod c {
    nlcsg::pl_system! {
        pub system Option { root a; node a = material { color: (hash(1), 0.5, 0.5) } -> sphere(1); }
    }
}
mod d {
    #[allow(dead_code)]
    struct Some;
    #[allow(dead_code)]
    struct None;
    nlcsg::pl_system! {
        pub system String { param depth = 2; root a; node a = if depth > 0 { calc { depth = depth - 1 } -> union { sphere(1), transform [scale(0.5)] -> a } } else { sphere(1) }; }
    }
}

mod e {
    nlcsg::pl_system! {
        pub system M { param depth = 2; root a; node a = if depth > 0 { calc { depth = depth - 1 } -> union { sphere(1), transform [scale(0.5)] -> a } } else { sphere(1) }; }
    }
}
mod f {
    nlcsg::pl_system! {
        pub system ANY { root a; node a = union { sphere(1), box(0, 0, 0, 1, 1, 1) }; }
    }
}

/// Systems named like the standard prelude's types (and those types shadowed around the
/// macro) expand: emitted code names every path in full. These failed before ("expected 0
/// generic arguments" for `Option`, `Box::new` and `Vec::from` resolving to the user's types).
#[test]
fn systems_named_like_prelude_types_expand_and_build() {
    use nlcsg::model::Model;
    use nlcsg::system::System;
    let boxed = a::Box::new().build().unwrap();
    let vec = b::Vec::new().build().unwrap();
    let option = c::Option::new().build().unwrap();
    let string = d::String::new().build().unwrap();
    // Named like the generated traversal's generic parameters once were (`M`, `ANY`): they
    // shadowed the system's type in every node function ("expected `M`, found type
    // parameter `M`").
    let m = e::M::new().build().unwrap();
    let any = f::ANY::new().build().unwrap();
    for m in [&boxed as &dyn Model, &vec, &option, &string, &m, &any] {
        assert!(m.bounds().diagonal() > 0.5, "{}", m.name());
    }
    assert_eq!(<a::Box as System>::NAME, "box");
}
