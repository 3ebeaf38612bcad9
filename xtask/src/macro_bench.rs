//! `model!`'s compile time and code size for generated chains of 10, 100 and 500 DOFs: a
//! crate outside the workspace (its own target folder under `target/`, the workspace's
//! Cargo.lock, so nothing is fetched) whose whole source is one `havoc_macros::model!` of the
//! chain; its dependencies are built once first, then each size is a rebuild of that crate
//! alone (the macro's expansion and rustc's release build of what it emits), timed.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use serde_json::{json, Value};

/// A chain of `n` masses, each linked to the next, the first to the input.
fn chain_text(n: usize) -> String {
    let mut text = String::from("model chain {\n    input base: x;\n");
    for i in 0..n {
        text.push_str(&format!("    mass m{i} = 0.5 kg;\n"));
    }
    text.push_str("    link l0: base -- m0 { k = 2e4 N/m, c = 15 N*s/m }\n");
    for i in 1..n {
        text.push_str(&format!(
            "    link l{i}: m{} -- m{i} {{ k = 2e4 N/m, c = 15 N*s/m }}\n",
            i - 1
        ));
    }
    text.push_str(&format!("    output T = m{} / base;\n}}\n", n - 1));
    text
}

fn build(cargo: &str, dir: &Path) -> Result<(), String> {
    let out = Command::new(cargo)
        .args(["build", "--release", "--offline", "--quiet"])
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", dir.join("target"))
        .output()
        .map_err(|e| e.to_string())?;
    if out.status.success() {
        Ok(())
    } else {
        Err(String::from_utf8_lossy(&out.stderr).into_owned())
    }
}

/// One row per size: seconds to rebuild, the rlib's bytes, the emitted source's bytes.
pub fn rows(cargo: &str, root: &Path, sizes: &[usize]) -> Result<Vec<Value>, String> {
    let dir = root.join("target/macro-bench");
    std::fs::create_dir_all(dir.join("src")).map_err(|e| e.to_string())?;
    let crates = root.join("crates");
    let manifest = format!(
        "[package]\nname = \"macrobench\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n[dependencies]\nhavoc-core = {{ path = {:?} }}\nhavoc-macros = {{ path = {:?} }}\n\n[workspace]\n",
        crates.join("havoc-core"),
        crates.join("havoc-macros")
    );
    let write = |name: &str, text: &str| {
        std::fs::write(dir.join(name), text).map_err(|e| format!("{name}: {e}"))
    };
    write("Cargo.toml", &manifest)?;
    std::fs::copy(root.join("Cargo.lock"), dir.join("Cargo.lock")).map_err(|e| e.to_string())?;
    write("src/lib.rs", "havoc_macros::model!(\"model.havoc\");\n")?;
    // The dependencies, once.
    write("model.havoc", &chain_text(2))?;
    build(cargo, &dir)?;
    let mut rows = Vec::new();
    for &n in sizes {
        write("model.havoc", &chain_text(n))?;
        let start = Instant::now();
        build(cargo, &dir)?;
        let seconds = start.elapsed().as_secs_f64();
        let rlib = std::fs::metadata(dir.join("target/release/libmacrobench.rlib"))
            .map_err(|e| e.to_string())?
            .len();
        let options = havoc_codegen::Options {
            precision: havoc_codegen::Precision::F64,
            frequencies_hz: havoc_codegen::conditioning::DEFAULT_RANGE_HZ,
        };
        let (source, _) = xtask::codegen_with(&dir.join("model.havoc"), &dir, &options)?;
        let source = source.len();
        rows.push(json!({
            "method": "model_macro",
            "dofs": n,
            "seconds": seconds,
            "rlib_bytes": rlib,
            "source_bytes": source,
        }));
    }
    Ok(rows)
}
