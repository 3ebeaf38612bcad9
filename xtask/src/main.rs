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
