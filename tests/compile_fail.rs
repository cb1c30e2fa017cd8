//! pl_system!'s compile errors: one message per mistake, at the culprit's span. The expected
//! messages are rustc's rendering, which changes between compiler versions, so they are pinned
//! to the toolchain they were written with (as rust-peg does); on another toolchain this test
//! says so and checks nothing. Refresh on purpose with `TRYBUILD=overwrite cargo test --test
//! compile_fail`, then read every `.stderr` file.

const PINNED: &str = "rustc 1.95.";

#[test]
fn mistakes_give_one_clear_error_each() {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let version = std::process::Command::new(rustc)
        .arg("--version")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
        .unwrap_or_default();
    if !version.starts_with(PINNED) {
        eprintln!("compile-fail messages are pinned to {PINNED}x; this is {version}: not checked");
        return;
    }
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
