//! Emit A: what the emitted code holds as data. The optimized IR itself is embedded as the
//! string `nlcsg_lang::encode` writes (`fn graph()` decodes it: the graph the runtime runs,
//! the same graph a model file lowers to); here are the literals and the scene block, quoted. No rule of the language is decided here.

use nlcsg_lang::ir::*;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

pub fn f64_lit(v: f64) -> TokenStream {
    // A value that is one of std's constants is written as that constant (`pi` folds to it,
    // and a literal would trip clippy's `approx_constant` in the user's crate).
    use std::f64::consts as c;
    let named = [
        (c::PI, "PI"),
        (c::TAU, "TAU"),
        (c::E, "E"),
        (c::FRAC_1_PI, "FRAC_1_PI"),
        (c::FRAC_2_PI, "FRAC_2_PI"),
        (c::FRAC_PI_2, "FRAC_PI_2"),
        (c::FRAC_PI_3, "FRAC_PI_3"),
        (c::FRAC_PI_4, "FRAC_PI_4"),
        (c::FRAC_PI_6, "FRAC_PI_6"),
        (c::FRAC_PI_8, "FRAC_PI_8"),
        (c::FRAC_1_SQRT_2, "FRAC_1_SQRT_2"),
        (c::FRAC_2_SQRT_PI, "FRAC_2_SQRT_PI"),
        (c::LN_2, "LN_2"),
        (c::LN_10, "LN_10"),
        (c::LOG2_E, "LOG2_E"),
        (c::LOG2_10, "LOG2_10"),
        (c::LOG10_E, "LOG10_E"),
        (c::LOG10_2, "LOG10_2"),
        (c::SQRT_2, "SQRT_2"),
    ];
    for (value, name) in named {
        if v.abs() == value {
            let n = ident(name);
            return if v < 0.0 {
                quote!((-::core::f64::consts::#n))
            } else {
                quote!(::core::f64::consts::#n)
            };
        }
    }
    if v.is_finite() {
        let l = Literal::f64_suffixed(v);
        quote!(#l)
    } else if v.is_nan() {
        quote!(f64::NAN)
    } else if v > 0.0 {
        quote!(f64::INFINITY)
    } else {
        quote!(f64::NEG_INFINITY)
    }
}

fn ident(s: &str) -> Ident {
    Ident::new(s, Span::call_site())
}

fn list(items: impl Iterator<Item = TokenStream>) -> TokenStream {
    quote!(::std::vec::Vec::from([#(#items),*]))
}

fn opt<T>(v: &Option<T>, f: impl Fn(&T) -> TokenStream) -> TokenStream {
    match v {
        Some(x) => {
            let x = f(x);
            quote!(::core::option::Option::Some(#x))
        }
        None => quote!(::core::option::Option::None),
    }
}

fn vec3(v: &[f64; 3]) -> TokenStream {
    let [a, b, c] = v.map(f64_lit);
    quote!([#a, #b, #c])
}

/// An expression that builds the evaluated scene block `s`.
pub fn scene(s: &Scene, lang: &TokenStream) -> TokenStream {
    let (camera, look_at, up) = (
        opt(&s.camera, vec3),
        opt(&s.look_at, vec3),
        opt(&s.up, vec3),
    );
    let fov = opt(&s.fov, |v| f64_lit(*v));
    let lights = list(s.lights.iter().map(|l| match l {
        Light::Point { position, color } => {
            let (p, c) = (vec3(position), vec3(color));
            quote!(Light::Point { position: #p, color: #c })
        }
        Light::Directional { direction, color } => {
            let (d, c) = (vec3(direction), vec3(color));
            quote!(Light::Directional { direction: #d, color: #c })
        }
    }));
    let ambient = opt(&s.ambient, vec3);
    let sky = opt(&s.sky, |(h, z)| {
        let (h, z) = (vec3(h), vec3(z));
        quote!((#h, #z))
    });
    let ground = opt(&s.ground, |g| match g {
        Ground::None => quote!(Ground::None),
        Ground::Studio { height } => {
            let h = f64_lit(*height);
            quote!(Ground::Studio { height: #h })
        }
        Ground::Plain { height, color } => {
            let (h, c) = (f64_lit(*height), vec3(color));
            quote!(Ground::Plain { height: #h, color: #c })
        }
        Ground::Grass { height } => {
            let h = f64_lit(*height);
            quote!(Ground::Grass { height: #h })
        }
        Ground::Checker { height, a, b, size } => {
            let (h, a, b, z) = (f64_lit(*height), vec3(a), vec3(b), f64_lit(*size));
            quote!(Ground::Checker { height: #h, a: #a, b: #b, size: #z })
        }
    });
    let ground_reflection = opt(&s.ground_reflection, |r| f64_lit(*r));
    let count = |v: &Option<u32>| opt(v, |n| quote!(#n));
    let (w, h, spp, b) = (
        count(&s.width),
        count(&s.height),
        count(&s.spp),
        count(&s.bounces),
    );
    quote! {{
        use #lang::ir::{Ground, Light, Scene};
        Scene {
            camera: #camera, look_at: #look_at, up: #up, fov: #fov,
            lights: #lights, ambient: #ambient, sky: #sky, ground: #ground,
            ground_reflection: #ground_reflection,
            width: #w, height: #h, spp: #spp, bounces: #b,
        }
    }}
}
