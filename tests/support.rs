//! Helpers shared by the workspace tests: paths, loading, running the CLI in-process.

use std::path::PathBuf;

/// The workspace root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A bundled model file.
pub fn model_path(name: &str) -> PathBuf {
    root().join("models").join(format!("{name}.havoc"))
}

/// Loads and checks a model file, panicking with its rendered diagnostics.
pub fn load(path: &std::path::Path) -> havoc_model::Model {
    let (loader, result) = havoc_model::load_model(path, None);
    result.unwrap_or_else(|e| panic!("{}", loader.sources.render_all(&e)))
}

/// Loads a model from text, panicking with its diagnostics.
pub fn load_text(text: &str) -> havoc_model::Model {
    let mut loader = havoc_model::Loader::new();
    let file = loader.load_str("inline.havoc", text, None);
    let name = loader.main_model(file).expect("a model").to_string();
    loader
        .build(&name)
        .unwrap_or_else(|e| panic!("{}", loader.sources.render_all(&e)))
}

/// What one run of the CLI gave.
pub struct Run {
    /// The exit code.
    pub code: i32,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
}

/// Runs `havoc ARGS...` in-process.
pub fn havoc(args: &[&str]) -> Run {
    let mut argv = vec!["havoc".to_string()];
    argv.extend(args.iter().map(|s| s.to_string()));
    let mut out = Vec::new();
    let mut err = Vec::new();
    let code = havoc_cli::run(&argv, &mut out, &mut err);
    Run {
        code,
        stdout: String::from_utf8_lossy(&out).into_owned(),
        stderr: String::from_utf8_lossy(&err).into_owned(),
    }
}

/// Relative difference, guarded against zero.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}
