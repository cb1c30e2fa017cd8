//! pl_system!'s compile errors: one message per mistake, at the culprit's span. The expected
//! messages are rustc's rendering, which changes between compiler versions, so they are pinned
//! to the toolchain they were written with (as rust-peg does); on another toolchain this test
//! says so and checks nothing. Refresh on purpose with `TRYBUILD=overwrite
//! NLCSG_COMPILE_FAIL_TEST=1 cargo test --test suite compile_fail`, then read every `.stderr`
//! file.
//!
//! trybuild builds the whole stack a second time, in a target folder of its own, and again
//! after every change to the runtime: a minute or more, most of the test loop. So the test runs
//! when `NLCSG_COMPILE_FAIL_TEST=1` (CI sets it; so should a change to the macro's messages)
//! and otherwise says that it skipped.

const PINNED: &str = "rustc 1.95.";

#[test]
fn mistakes_give_one_clear_error_each() {
    if std::env::var("NLCSG_COMPILE_FAIL_TEST").as_deref() != Ok("1") {
        eprintln!("skipped: the compile-fail cases run with NLCSG_COMPILE_FAIL_TEST=1");
        return;
    }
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
