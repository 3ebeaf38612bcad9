//! `cargo xtask codegen MODEL.havoc -o FILE.rs`, `cargo xtask bench [--quick] [--json]`,
//! `cargo xtask firmware` and `cargo xtask reproduce`.

use std::path::PathBuf;
use std::process::{Command, ExitCode};

use clap::{Parser, Subcommand};

mod macro_bench;
use serde_json::Value;

#[derive(Parser)]
#[command(name = "xtask", about = "havoc project tasks")]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

/// The language `cargo xtask codegen` writes.
#[derive(clap::ValueEnum, Clone, Copy, PartialEq, Eq)]
enum Lang {
    /// A Rust module, as `model!` emits it, formatted.
    Rust,
    /// A header-only C99 solver.
    C,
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
        /// The language: `rust` (the module `model!` emits) or `c` (a header-only C99 solver
        /// from the same plan, in double).
        #[arg(long, value_enum, default_value_t = Lang::Rust)]
        lang: Lang,
        /// Single precision: a Rust module whose frequency points are solved in f32 (as
        /// `model!(precision = f32, ...)`), or a C header in `float`. Warns where the model's
        /// conditioning over `--freq-range` makes f32 unsafe.
        #[arg(long)]
        float: bool,
        /// With `--float`: the frequencies (Hz) the conditioning check covers, `LO:HI`
        /// (default the ISO 5349-1 bands' 5.6:1400).
        #[arg(long, value_name = "LO:HI")]
        freq_range: Option<String>,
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
    /// Build the embedded example, run it in QEMU (mps2-an386, Cortex-M4F) and check its
    /// estimate against the host build's; report its cost per point, size and stack.
    Firmware {
        /// The QEMU system emulator for Arm.
        #[arg(long, default_value = "qemu-system-arm")]
        qemu: String,
        /// The default image only (both precisions of hand8_isolator_dva), not the table of
        /// every bundled hand-arm model and precision.
        #[arg(long)]
        quick: bool,
    },
    /// Run the reference study (`havoc reproduce`) in release mode.
    Reproduce {
        /// Arguments passed on to `havoc reproduce`.
        #[arg(trailing_var_arg = true)]
        args: Vec<String>,
    },
}

/// `cargo xtask codegen`'s text, its warnings printed.
fn codegen(
    model: &std::path::Path,
    manifest_dir: &std::path::Path,
    lang: Lang,
    float: bool,
    freq_range: Option<&str>,
) -> Result<String, String> {
    let range = match freq_range {
        None => havoc_codegen::conditioning::DEFAULT_RANGE_HZ,
        Some(_) if !float => {
            return Err(
                "error: --freq-range is the f32 conditioning check's: it needs --float".into(),
            )
        }
        Some(text) => text
            .split_once(':')
            .and_then(|(a, b)| Some((a.trim().parse::<f64>().ok()?, b.trim().parse::<f64>().ok()?)))
            .filter(|&(lo, hi)| lo > 0.0 && hi > lo && hi.is_finite())
            .ok_or_else(|| {
                format!("error: --freq-range `{text}`: expected LO:HI in Hz with 0 < LO < HI")
            })?,
    };
    let (text, warnings) = match lang {
        Lang::Rust => {
            let options = havoc_codegen::Options {
                precision: if float {
                    havoc_codegen::Precision::F32
                } else {
                    havoc_codegen::Precision::F64
                },
                frequencies_hz: range,
            };
            xtask::codegen_with(model, manifest_dir, &options)?
        }
        Lang::C => havoc_codegen::c_header_file_with(model, None, float, range)?,
    };
    for w in warnings {
        eprintln!("warning: {w}");
    }
    Ok(text)
}

fn main() -> ExitCode {
    match Cli::parse().task {
        Task::Codegen {
            model,
            output,
            manifest_dir,
            lang,
            float,
            freq_range,
        } => match xtask::refuse_overwriting_a_source(&model, &output)
            .and_then(|()| codegen(&model, &manifest_dir, lang, float, freq_range.as_deref()))
        {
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
        Task::Firmware { qemu, quick } => match xtask::firmware::firmware(&qemu, quick) {
            Ok(report) => {
                println!("{report}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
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

/// `cargo xtask bench`: havoc-bench's rows, then the peers' on the same matrices
/// and grid, then (without `--json`) a table with the ratios the performance
/// targets are stated in.
fn bench(quick: bool, json: bool) -> ExitCode {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut args = vec![
        "run",
        "--release",
        "--quiet",
        "-p",
        "havoc-bench",
        "--",
        "--json",
    ];
    if quick {
        args.push("--quick");
    }
    let out = match Command::new(&cargo).args(&args).output() {
        Ok(o) if o.status.success() => o,
        Ok(o) => {
            eprintln!(
                "havoc-bench failed:\n{}",
                String::from_utf8_lossy(&o.stderr)
            );
            return ExitCode::from(2);
        }
        Err(e) => {
            eprintln!("error: cannot run cargo: {e}");
            return ExitCode::from(2);
        }
    };
    let mut rows: Vec<Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect();
    match peers(&cargo, quick) {
        Ok(peer_rows) => rows.extend(peer_rows),
        Err(why) => eprintln!("peers skipped: {why}"),
    }
    // model!'s compile time: the full run to 500 DOFs (minutes), the quick one to 100.
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let sizes: &[usize] = if quick { &[10, 100] } else { &[10, 100, 500] };
    match macro_bench::rows(&cargo, &root, sizes) {
        Ok(macro_rows) => rows.extend(macro_rows),
        Err(why) => eprintln!("model! compile times skipped: {why}"),
    }
    if json {
        for row in &rows {
            println!("{row}");
        }
    } else {
        print_table(&rows, quick);
    }
    ExitCode::SUCCESS
}

/// The numpy and python-control rows of ../shared/peers/bench_peers.py, on the
/// benchmark model's matrices (from `havoc matrices`) and the same grid.
fn peers(cargo: &str, quick: bool) -> Result<Vec<Value>, String> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let script = root.join("../shared/peers/bench_peers.py");
    if !script.exists() {
        return Err("../shared/peers/bench_peers.py is not there".into());
    }
    let has_numpy = Command::new("python3")
        .args(["-c", "import numpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_numpy {
        return Err(
            "python3 with numpy is not available (python3 -m pip install numpy control)".into(),
        );
    }
    let matrices = std::env::temp_dir().join("havoc-bench-matrices.json");
    let model = root.join("models/hand8_isolator_dva.havoc");
    let ok = Command::new(cargo)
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
        return Err("`havoc matrices` failed".into());
    }
    let points = if quick { "10000" } else { "100000" };
    let out = Command::new("python3")
        .arg(&script)
        .arg(&matrices)
        .arg(points)
        .output()
        .map_err(|e| format!("cannot run python3: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "bench_peers.py failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let mut rows = Vec::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let mut row: Value = serde_json::from_str(line)
            .map_err(|e| format!("bench_peers.py printed {line:?}: {e}"))?;
        let name = match row["method"].as_str() {
            Some("loop") => "numpy_loop",
            Some("batched") => "numpy_batched",
            Some("control") => "python_control",
            _ => "peer",
        };
        row["method"] = Value::from(name);
        if let Some(why) = row.get("skipped") {
            eprintln!("{name} skipped by bench_peers.py: {why}");
            continue;
        }
        rows.push(row);
    }
    Ok(rows)
}

fn print_table(rows: &[Value], quick: bool) {
    let ns = |name: &str| {
        rows.iter()
            .find(|r| r["method"] == name)
            .and_then(|r| r["ns_per_point"].as_f64())
    };
    let points = if quick { "10,000" } else { "100,000" };
    println!(
        "hand8_isolator_dva, beta = 135 deg, 1-500 Hz, {points} points: ns per frequency point"
    );
    let batched = ns("compiled_batched");
    for row in rows {
        let (Some(name), Some(t)) = (row["method"].as_str(), row["ns_per_point"].as_f64()) else {
            continue;
        };
        // Rows of other grids have their own tables below.
        let other = ["study", "fit", "scaling_", "montecarlo_"];
        if other.iter().any(|p| name.starts_with(p)) || name == "arithmetic_limit" {
            continue;
        }
        let ratio = batched.map_or(String::new(), |b| {
            format!("{:>8.1}x compiled_batched", t / b)
        });
        println!("  {name:<18} {t:>10.1}  {ratio}");
    }
    if let (Some(i), Some(c)) = (ns("interpreted_batched"), batched) {
        println!(
            "  interpreted_batched is {:.2}x compiled_batched (target 1.5x)",
            i / c
        );
    }
    if let (Some(i), Some(c)) = (ns("interpreted"), ns("compiled")) {
        println!("  interpreted is {:.2}x compiled (target 2x)", i / c);
    }
    if let Some(limit) = rows.iter().find(|r| r["method"] == "arithmetic_limit") {
        let l = limit["ns_per_point"].as_f64().unwrap_or(f64::NAN);
        println!(
            "generated solver: {} flops per point; one core's measured peak {:.1} GFLOP/s ({}) -> arithmetic limit {l:.1} ns/point",
            limit["flops_per_point"],
            limit["peak_gflops"].as_f64().unwrap_or(f64::NAN),
            limit["instruction_set"].as_str().unwrap_or("?")
        );
        for name in ["compiled", "compiled_batched"] {
            if let Some(t) = ns(name) {
                println!("  {name:<18} at {:.2}x the arithmetic limit", t / l);
            }
        }
    }
    let targets = [
        ("compiled_batched", "numpy_batched", 150.0),
        ("compiled_batched", "nalgebra_lu", 50.0),
        ("compiled", "nalgebra_lu", 10.0),
    ];
    for (fast, slow, target) in targets {
        if let (Some(f), Some(s)) = (ns(fast), ns(slow)) {
            println!(
                "  {fast} is {:.1}x faster than {slow} (target {target}x)",
                s / f
            );
        }
    }
    for row in rows
        .iter()
        .filter(|r| r["method"].as_str().is_some_and(|m| m.starts_with("study")))
    {
        println!(
            "{}: 3 variants x {} angles x {} freqs on {} thread(s), output streamed: {:.3} s ({:.1} ns/point), peak RSS {:.1} MB",
            row["method"].as_str().unwrap_or("?"),
            row["angles"],
            row["freqs"],
            row["threads"],
            row["seconds"].as_f64().unwrap_or(f64::NAN),
            row["ns_per_point"].as_f64().unwrap_or(f64::NAN),
            row["peak_rss_mb"].as_f64().unwrap_or(f64::NAN)
        );
    }
    let scaling: Vec<&serde_json::Value> = rows
        .iter()
        .filter(|r| {
            r["method"]
                .as_str()
                .is_some_and(|m| m.starts_with("scaling_"))
        })
        .collect();
    if !scaling.is_empty() {
        println!("scaling: generated chains and binary trees of N masses, interpreter (setup: parse, check, derive, plan, evaluate; ns/point of a batched sweep of 1,000 points; sweep s: `havoc sweep --freq 1:500 --points 1000` from the file, setup included; modes s: `havoc modes`, every mode up to 300 DOFs, the lowest 20 of each kind above)");
        println!(
            "  {:>6} {:>6} {:>10} {:>12} {:>10} {:>12} {:>10} {:>10} {:>10}",
            "shape",
            "DOFs",
            "setup s",
            "ns/point",
            "slots",
            "ns/slot",
            "peak MB",
            "sweep s",
            "modes s"
        );
        for r in &scaling {
            println!(
                "  {:>6} {:>6} {:>10.3} {:>12.1} {:>10} {:>12.3} {:>10.1} {:>10.3} {:>10.3}",
                r["method"]
                    .as_str()
                    .unwrap_or("?")
                    .trim_start_matches("scaling_"),
                r["dofs"],
                r["setup_s"].as_f64().unwrap_or(f64::NAN),
                r["ns_per_point"].as_f64().unwrap_or(f64::NAN),
                r["factor_slots"],
                r["ns_per_slot"].as_f64().unwrap_or(f64::NAN),
                r["peak_rss_mb"].as_f64().unwrap_or(f64::NAN),
                r["sweep_1000_s"].as_f64().unwrap_or(f64::NAN),
                r["modes_s"].as_f64().unwrap_or(f64::NAN)
            );
        }
        for shape in ["scaling_chain", "scaling_tree"] {
            let at = |n: u64| {
                scaling
                    .iter()
                    .find(|r| r["method"] == shape && r["dofs"].as_u64() == Some(n))
                    .and_then(|r| r["ns_per_point"].as_f64())
            };
            if let (Some(small), Some(large)) = (at(1000), at(10_000)) {
                println!(
                    "  {}: per point t(10,000)/t(1,000) = {:.1} (target 12)",
                    shape.trim_start_matches("scaling_"),
                    large / small
                );
            }
        }
    }
    for row in rows.iter().filter(|r| r["method"] == "model_macro") {
        println!(
            "model! of a {}-DOF chain: {:.1} s to build the crate (expansion and release build), {} KB of emitted source, {} KB rlib",
            row["dofs"],
            row["seconds"].as_f64().unwrap_or(f64::NAN),
            row["source_bytes"].as_u64().unwrap_or(0) / 1024,
            row["rlib_bytes"].as_u64().unwrap_or(0) / 1024
        );
    }
    for row in rows.iter().filter(|r| {
        r["method"]
            .as_str()
            .is_some_and(|m| m.starts_with("montecarlo_"))
    }) {
        println!(
            "{}: {} samples x {} freqs ({} parameters varied, every output), {} threads: {:.3} s ({:.1} us per sample, {:.1} ns per point)",
            row["method"].as_str().unwrap_or("?"),
            row["samples"],
            row["freqs"],
            row["varied"],
            row["threads"],
            row["seconds"].as_f64().unwrap_or(f64::NAN),
            row["us_per_sample"].as_f64().unwrap_or(f64::NAN),
            row["ns_per_point"].as_f64().unwrap_or(f64::NAN)
        );
    }
    for row in rows
        .iter()
        .filter(|r| r["method"].as_str().is_some_and(|m| m.starts_with("fit")))
    {
        let seconds = row["seconds"].as_f64().unwrap_or(f64::NAN);
        if row["method"] == "fit_calibration" {
            println!(
                "calibration: havoc fit to the seed's {} numbers, {} free parameters, from the reference defaults: {seconds:.3} s on one core, cost {:e} (the seed-calibrated set's: {:e})",
                row["targets"],
                row["free"],
                row["ssr"].as_f64().unwrap_or(f64::NAN),
                row["seed_calibrated_ssr"].as_f64().unwrap_or(f64::NAN)
            );
        } else if row["method"] == "fit_local" {
            println!(
                "fit: hand8, {} free parameters, {} residuals, from the defaults: {seconds:.3} s on one core ({} evaluations; target 0.2 s)",
                row["free"], row["residuals"], row["evaluations"]
            );
        } else {
            println!(
                "fit: {} starts on {} threads: {seconds:.3} s ({} fitted; target 3 s)",
                row["starts"], row["threads"], row["fitted"]
            );
        }
    }
}
