//! Diagnostics inside `model!` point at the offending span of the inline model
//! (trybuild compares the compiler's output with tests/ui/*.stderr).

#[test]
fn model_macro_errors_point_at_their_spans() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
