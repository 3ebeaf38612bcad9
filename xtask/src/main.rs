//! `cargo xtask codegen MODEL.havoc -o FILE.rs` and `cargo xtask reproduce`.

use std::path::PathBuf;
use std::process::{Command, ExitCode};

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "xtask", about = "havoc project tasks")]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Write the code `model!` emits for a model file, formatted.
    Codegen {
        /// The model file.
        model: PathBuf,
        /// The output file.
        #[arg(short, long)]
        output: PathBuf,
        /// The crate the file will be part of (for `include_str!` paths); default: the current folder.
        #[arg(long, default_value = ".")]
        manifest_dir: PathBuf,
    },
    /// Time the solvers on one grid in one run (and the numpy/python-control peers when available).
    Bench {
        /// Fewer points.
        #[arg(long)]
        quick: bool,
        /// One JSON line per row: {"method": NAME, "ns_per_point": X}.
        #[arg(long)]
        json: bool,
    },
    /// Run the reference study (`havoc reproduce`) in release mode.
    Reproduce {
        /// Arguments passed on to `havoc reproduce`.
        #[arg(trailing_var_arg = true)]
        args: Vec<String>,
    },
}

fn main() -> ExitCode {
    match Cli::parse().task {
        Task::Codegen {
            model,
            output,
            manifest_dir,
        } => match xtask::codegen(&model, &manifest_dir) {
            Ok(text) => match std::fs::write(&output, text) {
                Ok(()) => {
                    println!("wrote {}", output.display());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: cannot write {}: {e}", output.display());
                    ExitCode::from(2)
                }
            },
            Err(e) => {
                eprintln!("{e}");
                ExitCode::from(2)
            }
        },
        Task::Bench { quick, json } => bench(quick, json),
        Task::Reproduce { args } => {
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let status = Command::new(cargo)
                .args([
                    "run",
                    "--release",
                    "--quiet",
                    "-p",
                    "havoc-cli",
                    "--",
                    "reproduce",
                ])
                .args(args)
                .status();
            match status {
                Ok(s) if s.success() => ExitCode::SUCCESS,
                Ok(_) => ExitCode::from(2),
                Err(e) => {
                    eprintln!("error: cannot run cargo: {e}");
                    ExitCode::from(2)
                }
            }
        }
    }
}

fn bench(quick: bool, json: bool) -> ExitCode {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut args = vec!["run", "--release", "--quiet", "-p", "havoc-bench", "--"];
    if quick {
        args.push("--quick");
    }
    if json {
        args.push("--json");
    }
    match Command::new(&cargo).args(&args).status() {
        Ok(s) if s.success() => {}
        _ => return ExitCode::from(2),
    }
    // The peers, on the same matrices.
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let script = root.join("../shared/peers/bench_peers.py");
    let has_numpy = Command::new("python3")
        .args(["-c", "import numpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !script.exists() || !has_numpy {
        let why = if script.exists() {
            "python3 with numpy is not available"
        } else {
            "../shared/peers/bench_peers.py is not there"
        };
        eprintln!("peers skipped: {why} (python3 -m pip install numpy control)");
        return ExitCode::SUCCESS;
    }
    let matrices = std::env::temp_dir().join("havoc-bench-matrices.json");
    let model = root.join("models/hand8_isolator_dva.havoc");
    let ok = Command::new(&cargo)
        .args([
            "run",
            "--release",
            "--quiet",
            "-p",
            "havoc-cli",
            "--",
            "matrices",
        ])
        .arg(&model)
        .args(["--set", "beta=135deg", "--format", "json", "-o"])
        .arg(&matrices)
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        return ExitCode::from(2);
    }
    let points = if quick { "10000" } else { "100000" };
    let out = Command::new("python3")
        .arg(&script)
        .arg(&matrices)
        .arg(points)
        .output();
    match out {
        Ok(o) if o.status.success() => {
            for line in String::from_utf8_lossy(&o.stdout).lines() {
                if json {
                    // Peer rows as {"method": "numpy_<name>", "ns_per_point": X}.
                    let method = line
                        .split("\"method\": \"")
                        .nth(1)
                        .and_then(|r| r.split('"').next())
                        .unwrap_or("?");
                    match line
                        .split("\"ns_per_point\": ")
                        .nth(1)
                        .and_then(|r| r.split([',', '}']).next())
                    {
                        Some(ns) => println!(
                            "{{\"method\": \"peer_{method}\", \"ns_per_point\": {}}}",
                            ns.trim()
                        ),
                        None => eprintln!("peer {method}: {line}"),
                    }
                } else {
                    println!("  peer {line}");
                }
            }
            ExitCode::SUCCESS
        }
        _ => {
            eprintln!("peers failed to run");
            ExitCode::SUCCESS
        }
    }
}
