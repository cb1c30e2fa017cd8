//! The expansion snapshot, and errors as compile errors.

use proc_macro2::TokenStream;
use quote::quote;

fn tiny() -> TokenStream {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/snapshots/tiny.nlcsg");
    std::fs::read_to_string(path)
        .expect("the tiny model exists")
        .parse()
        .expect("the tiny model lexes")
}

fn pretty(ts: TokenStream) -> String {
    let file: syn::File = syn::parse2(ts).expect("the expansion parses as a file");
    prettyplease::unparse(&file)
}

/// The expansion of a small model, pretty-printed, against `snapshots/tiny.rs`. Refresh on
/// purpose with `NLCSG_BLESS=1 cargo test -p nlcsg-macro`, then read the diff.
#[test]
fn expansion_snapshot_is_stable() {
    let out = pretty(crate::generate(tiny()));
    let again = pretty(crate::generate(tiny()));
    assert_eq!(out, again, "the expansion is not deterministic");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("snapshots/tiny.rs");
    if std::env::var("NLCSG_BLESS").as_deref() == Ok("1") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &out).unwrap();
    }
    let want =
        std::fs::read_to_string(&path).expect("snapshot exists (NLCSG_BLESS=1 to create it)");
    assert!(
        want == out,
        "the expansion changed; NLCSG_BLESS=1 to accept:\n{out}"
    );
}

#[test]
fn errors_are_emitted_as_compile_errors() {
    let out = crate::generate(quote! { system S { root a; node a = sphere(b); } }).to_string();
    assert!(out.contains("compile_error"), "{out}");
    assert!(out.contains("unknown parameter `b`"), "{out}");
    assert!(!out.contains("struct"), "nothing else is emitted: {out}");
}
