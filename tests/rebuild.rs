//! Editing a model file rebuilds the crate that uses it through `model!`
//! (the generated code `include_str!`s every file it read).

use std::path::Path;
use std::process::Command;

use havoc_tests::root;

fn cargo(dir: &Path, args: &[&str]) -> std::process::Output {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    Command::new(cargo)
        .args(args)
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", dir.join("target"))
        .env_remove("RUSTFLAGS")
        .output()
        .expect("cargo runs")
}

fn model(masses: usize) -> String {
    let mut s = String::from("model probe {\n    input base: x;\n    mass m0 = 1 kg;\n    link s0: base -- m0 { k = 1e4 N/m, c = 5 N*s/m }\n");
    for i in 1..masses {
        s.push_str(&format!(
            "    mass m{i} = 1 kg;\n    link s{i}: m{} -- m{i} {{ k = 1e4 N/m }}\n",
            i - 1
        ));
    }
    s.push_str("    output T = m0 / base;\n}\n");
    s
}

#[test]
fn editing_the_model_file_rebuilds_its_user() {
    let root = root().canonicalize().unwrap();
    let dir = root.join("target").join("rebuild-probe");
    std::fs::create_dir_all(dir.join("src")).unwrap();
    let manifest = format!(
        "[package]\nname = \"rebuild-probe\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n[workspace]\n\n[dependencies]\nhavoc-macros = {{ path = {:?} }}\nhavoc-core = {{ path = {:?} }}\n",
        root.join("crates/havoc-macros"),
        root.join("crates/havoc-core")
    );
    std::fs::write(dir.join("Cargo.toml"), manifest).unwrap();
    // The workspace's pinned versions, so the probe builds offline with what is cached.
    std::fs::copy(root.join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();
    std::fs::write(
        dir.join("src/main.rs"),
        "havoc_macros::model!(\"model.havoc\");\nfn main() { println!(\"{}\", probe::N_DOFS); }\n",
    )
    .unwrap();
    std::fs::write(dir.join("model.havoc"), model(1)).unwrap();
    let first = cargo(&dir, &["run", "--quiet", "--offline"]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&first.stdout).trim(), "1");
    // Nothing changed: no rebuild.
    let again = cargo(&dir, &["build", "--offline"]);
    assert!(!String::from_utf8_lossy(&again.stderr).contains("Compiling rebuild-probe"));
    // Only the model file changes; the crate must rebuild and see three DOFs.
    std::fs::write(dir.join("model.havoc"), model(3)).unwrap();
    let edited = cargo(&dir, &["build", "--offline"]);
    assert!(
        edited.status.success(),
        "{}",
        String::from_utf8_lossy(&edited.stderr)
    );
    assert!(
        String::from_utf8_lossy(&edited.stderr).contains("Compiling rebuild-probe"),
        "{}",
        String::from_utf8_lossy(&edited.stderr)
    );
    let run = cargo(&dir, &["run", "--quiet", "--offline"]);
    assert_eq!(String::from_utf8_lossy(&run.stdout).trim(), "3");
}
