//! `havoc-bench [--quick]`: nanoseconds per frequency point of each solver on
//! one grid, measured in one run, then the full study sweep single-threaded and
//! with rayon (each in a child process, so its peak memory is its own), and the
//! arithmetic limit, and the fit benchmark (one local fit, 32 starts): one JSON line per row, which `cargo xtask bench` tabulates
//! beside the peers (`--json` is accepted and changes nothing).
//!
//! The solvers are timed round-robin, best of several repetitions each, so a
//! change in the machine's load during the run affects every row alike and the
//! ratios stay meaningful.
//!
//! `havoc-bench study [--parallel] [--quick] [--output FILE]` runs one study
//! sweep and prints its JSON row (the binary stream goes to FILE, or is
//! discarded).
//!
//! `havoc-bench solvers [--quick] [METHOD...]` prints the solver rows alone (those named).
//!
//! `havoc-bench montecarlo [SAMPLES] [interpreted|compiled]` times the Monte Carlo campaign
//! (100,000 samples unless told) on both back ends, or on the one named.
//!
//! `havoc-bench fit` and `havoc-bench calibration` print the fit rows alone (hand8's local
//! and 32-start fits; the seed calibration).

use std::hint::black_box;
use std::io::Write;
use std::process::{Command, ExitCode};
use std::time::Instant;

use havoc_bench::study::{self, StudyGrid};
use havoc_bench::{compiled, grid, interpreter, params, DenseLu};
use havoc_core::FrequencyResponse;
use serde_json::{json, Value};

/// One timed method: its name, the points one call solves, and the call.
struct Method<'a> {
    name: &'static str,
    points: usize,
    run: Box<dyn FnMut() -> f64 + 'a>,
}

/// Best ns per point of each method over `reps` round-robin repetitions.
fn time_round_robin(methods: &mut [Method], reps: usize) -> Vec<f64> {
    let mut best = vec![f64::INFINITY; methods.len()];
    let mut sink = 0.0;
    for _ in 0..reps {
        for (m, b) in methods.iter_mut().zip(best.iter_mut()) {
            let t = Instant::now();
            sink += (m.run)();
            *b = b.min(t.elapsed().as_secs_f64() / m.points as f64 * 1e9);
        }
    }
    black_box(sink);
    best
}

/// The solver rows, timed round-robin; `only` (when not empty) keeps the methods it names,
/// and a name that is not a method is the error.
fn solvers(quick: bool, only: &[String]) -> Result<Vec<(&'static str, f64)>, String> {
    let points = if quick { 10_000 } else { 100_000 };
    // The best of 25 (each method's 100,000 points take 1.5 to 16 ms, 1 s in all): a host
    // whose load comes and goes in bursts reaches every method's unloaded time more surely
    // than in 7.
    let reps = if quick { 3 } else { 25 };
    let omegas = grid(points);
    let p = params();
    let prepared = compiled::Prepared::new(&p);
    let mut scalar_out = vec![compiled::Outputs::default(); points];
    let mut batched_out = vec![compiled::Outputs::default(); points];
    let mut solver = interpreter();
    let mut dofs = vec![num_complex::Complex64::new(0.0, 0.0); solver.n()];
    let mut batched_solver = interpreter();
    let mut interpreted_out =
        vec![num_complex::Complex64::new(0.0, 0.0); points * batched_solver.n_outputs()];
    let mut rows_prepared = compiled::Prepared::new(&p);
    let n_outputs = FrequencyResponse::n_outputs(&rows_prepared);
    let mut rows_out = vec![num_complex::Complex64::new(0.0, 0.0); points * n_outputs];
    let dense = DenseLu::new(&p);
    // The dense LU is slow; a tenth of the grid measures it as well.
    let dense_points = points / 10;
    let methods = [
        Method {
            name: "compiled",
            points,
            run: Box::new(|| {
                compiled::sweep(&p, &omegas, &mut scalar_out);
                scalar_out[points / 2].HTW.norm()
            }),
        },
        Method {
            name: "compiled_batched",
            points,
            run: Box::new(|| {
                prepared.outputs_batched(&omegas, &mut batched_out);
                batched_out[points / 2].HTW.norm()
            }),
        },
        Method {
            // The trait's batched outputs (rows of complex values, each tested finite), 181
            // frequencies a call as a Monte Carlo's sample asks for them.
            name: "compiled_batched_rows",
            points,
            run: Box::new(|| {
                let rows = &mut rows_out[..];
                for (w, out) in omegas.chunks(181).zip(rows.chunks_mut(181 * n_outputs)) {
                    if FrequencyResponse::outputs_batched(&mut rows_prepared, w, out).is_err() {
                        return f64::NAN;
                    }
                }
                rows[points / 2 * n_outputs].norm()
            }),
        },
        Method {
            name: "interpreted",
            points,
            run: Box::new(|| {
                let mut acc = 0.0;
                for &w in &omegas {
                    if solver.solve_dofs(w, &mut dofs).is_ok() {
                        acc += dofs[3].norm();
                    }
                }
                acc
            }),
        },
        Method {
            name: "interpreted_batched",
            points,
            run: Box::new(|| {
                batched_solver
                    .outputs_batched(&omegas, &mut interpreted_out)
                    .map_or(f64::NAN, |()| interpreted_out[points / 2].norm())
            }),
        },
        Method {
            name: "nalgebra_lu",
            points: dense_points,
            run: Box::new(|| {
                omegas[..dense_points]
                    .iter()
                    .filter_map(|&w| dense.solve(w))
                    .map(|x| x[3].norm())
                    .sum()
            }),
        },
    ];
    if let Some(unknown) = only
        .iter()
        .find(|o| !methods.iter().any(|m| m.name == o.as_str()))
    {
        let names: Vec<&str> = methods.iter().map(|m| m.name).collect();
        return Err(format!(
            "no solver method `{unknown}` (the methods: {})",
            names.join(", ")
        ));
    }
    let mut methods: Vec<Method> = methods
        .into_iter()
        .filter(|m| only.is_empty() || only.iter().any(|o| o == m.name))
        .collect();
    let best = time_round_robin(&mut methods, reps);
    Ok(methods.iter().map(|m| m.name).zip(best).collect())
}

/// One study sweep in this process: its JSON row.
fn study_row(parallel: bool, quick: bool, output: Option<&str>) -> Result<Value, String> {
    let grid = if quick {
        StudyGrid::new(19, 1_000)
    } else {
        StudyGrid::full()
    };
    let mut sink: Box<dyn Write> = match output {
        Some(path) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(path).map_err(|e| format!("{path}: {e}"))?,
        )),
        None => Box::new(std::io::sink()),
    };
    let t = Instant::now();
    study::sweep(&grid, parallel, &mut sink).map_err(|e| e.to_string())?;
    let seconds = t.elapsed().as_secs_f64();
    let threads = if parallel {
        rayon::current_num_threads()
    } else {
        1
    };
    Ok(json!({
        "method": if parallel { "study_rayon" } else { "study_1core" },
        "ns_per_point": seconds * 1e9 / grid.points() as f64,
        "seconds": seconds,
        "threads": threads,
        "points": grid.points(),
        "angles": grid.angles_deg.len(),
        "freqs": grid.freqs_hz.len(),
        "peak_rss_mb": study::peak_rss_bytes().map(|b| b as f64 / 1048576.0),
    }))
}

/// Runs `havoc-bench study ...` as a child process and reads its row.
fn study_in_child(parallel: bool, quick: bool) -> Result<Value, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let mut cmd = Command::new(exe);
    cmd.arg("study");
    if parallel {
        cmd.arg("--parallel");
    }
    if quick {
        cmd.arg("--quick");
    }
    let out = cmd.output().map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    serde_json::from_slice(&out.stdout).map_err(|e| e.to_string())
}

/// Runs `havoc-bench montecarlo SAMPLES` as a child process and reads its rows.
fn montecarlo_in_child(samples: usize) -> Result<Vec<Value>, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let out = Command::new(exe)
        .args(["montecarlo", &samples.to_string()])
        .output()
        .map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).map_err(|e| e.to_string()))
        .collect()
}

/// Runs `havoc-bench scaling SHAPE N` as a child process and reads its row.
fn scaling_in_child(shape: havoc_bench::scaling::Shape, n: usize) -> Result<Value, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let out = Command::new(exe)
        .args(["scaling", shape.name(), &n.to_string()])
        .output()
        .map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    serde_json::from_slice(&out.stdout).map_err(|e| e.to_string())
}

/// A positive count given on the command line, or `default` when it is absent.
fn count_argument(arg: Option<&String>, default: usize) -> Result<usize, String> {
    match arg {
        None => Ok(default),
        Some(a) => match a.parse::<usize>() {
            Ok(n) if n > 0 => Ok(n),
            _ => Err(format!("`{a}` is not a positive whole number")),
        },
    }
}

/// What the binary runs, for `--help` and for an argument it does not know.
const USAGE: &str = "usage: havoc-bench [--quick] [--json]   every row, as JSON lines (what `cargo xtask bench` reads)
       havoc-bench solvers [--quick] [METHOD...]
       havoc-bench study [--parallel] [--quick] [--output FILE]
       havoc-bench montecarlo [SAMPLES] [interpreted|compiled]
       havoc-bench scaling [chain|tree] [DOFS]
       havoc-bench fit
       havoc-bench calibration";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let has = |flag: &str| args.iter().any(|a| a == flag);
    let quick = has("--quick");
    if args.first().map(String::as_str) == Some("scaling") {
        let shape = match args.get(1) {
            None => havoc_bench::scaling::Shape::Chain,
            Some(a) => match havoc_bench::scaling::Shape::parse(a) {
                Some(shape) => shape,
                None => {
                    eprintln!("havoc-bench scaling: `{a}` is not a shape (chain or tree)");
                    return ExitCode::FAILURE;
                }
            },
        };
        let n = match count_argument(args.get(2), 100) {
            Ok(n) => n,
            Err(e) => {
                eprintln!("havoc-bench scaling: {e}");
                return ExitCode::FAILURE;
            }
        };
        return match havoc_bench::scaling::row(shape, n) {
            Ok(row) => {
                println!("{row}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("havoc-bench scaling: {e}");
                ExitCode::FAILURE
            }
        };
    }
    if args.first().map(String::as_str) == Some("montecarlo") {
        let run = count_argument(args.get(1), 100_000)
            .and_then(|samples| havoc_bench::montecarlo::rows(samples, &args[2.min(args.len())..]));
        return match run {
            Ok(rows) => {
                for row in rows {
                    println!("{row}");
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("havoc-bench montecarlo: {e}");
                ExitCode::FAILURE
            }
        };
    }
    // The calibration row alone (what `cargo xtask bench` reports as fit_calibration).
    if args.first().map(String::as_str) == Some("calibration") {
        return match havoc_bench::calibration::row() {
            Ok(row) => {
                println!("{row}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("havoc-bench calibration: {e}");
                ExitCode::FAILURE
            }
        };
    }
    // The hand8 fit rows alone (one local fit, 32 starts), as `cargo xtask bench` reports them.
    if args.first().map(String::as_str) == Some("fit") {
        return match havoc_bench::fit::rows() {
            Ok(rows) => {
                for row in rows {
                    println!("{row}");
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("havoc-bench fit: {e}");
                ExitCode::FAILURE
            }
        };
    }
    if args.first().map(String::as_str) == Some("study") {
        let output = args
            .iter()
            .position(|a| a == "--output")
            .and_then(|i| args.get(i + 1))
            .map(String::as_str);
        return match study_row(has("--parallel"), quick, output) {
            Ok(row) => {
                println!("{row}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("havoc-bench study: {e}");
                ExitCode::FAILURE
            }
        };
    }

    // The solver rows alone (what the full run times first), for quick comparisons.
    if args.first().map(String::as_str) == Some("solvers") {
        if let Some(flag) = args[1..]
            .iter()
            .find(|a| a.starts_with("--") && *a != "--quick")
        {
            eprintln!("havoc-bench solvers: unknown option `{flag}` (only --quick)");
            return ExitCode::FAILURE;
        }
        let only: Vec<String> = args[1..]
            .iter()
            .filter(|a| !a.starts_with("--"))
            .cloned()
            .collect();
        return match solvers(quick, &only) {
            Ok(rows) => {
                for (name, ns) in rows {
                    println!("{}", json!({"method": name, "ns_per_point": ns}));
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("havoc-bench solvers: {e}");
                ExitCode::FAILURE
            }
        };
    }
    // The full run takes --quick (and --json, its only format): anything else is a mistake to
    // say, not nine minutes of benchmarks to start.
    if has("--help") || has("-h") {
        println!("{USAGE}");
        return ExitCode::SUCCESS;
    }
    if let Some(unknown) = args
        .iter()
        .find(|a| !["--quick", "--json"].contains(&a.as_str()))
    {
        eprintln!("havoc-bench: unknown argument `{unknown}`\n{USAGE}");
        return ExitCode::FAILURE;
    }
    let rows = match solvers(quick, &[]) {
        Ok(rows) => rows,
        Err(e) => {
            eprintln!("havoc-bench: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut studies = Vec::new();
    for parallel in [false, true] {
        match study_in_child(parallel, quick) {
            Ok(row) => studies.push(row),
            Err(e) => {
                eprintln!("havoc-bench: the study sweep failed: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    let mut fits = match havoc_bench::fit::rows() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("havoc-bench: the fit benchmark failed: {e}");
            return ExitCode::FAILURE;
        }
    };
    match havoc_bench::calibration::row() {
        Ok(r) => fits.push(r),
        Err(e) => {
            eprintln!("havoc-bench: the calibration benchmark failed: {e}");
            return ExitCode::FAILURE;
        }
    }
    // The Monte Carlo campaign, in its own process (its table is samples x 1,086 values).
    match montecarlo_in_child(if quick { 100_000 } else { 1_000_000 }) {
        Ok(rows) => fits.extend(rows),
        Err(e) => {
            eprintln!("havoc-bench: the Monte Carlo benchmark failed: {e}");
            return ExitCode::FAILURE;
        }
    }
    // Chains and trees of 100 to 10,000 DOFs (the quick run stops at 1,000).
    let sizes: &[usize] = if quick {
        &[100, 1000]
    } else {
        &[100, 1000, 10_000]
    };
    for shape in [
        havoc_bench::scaling::Shape::Chain,
        havoc_bench::scaling::Shape::Tree,
    ] {
        for &n in sizes {
            match scaling_in_child(shape, n) {
                Ok(row) => fits.push(row),
                Err(e) => {
                    eprintln!(
                        "havoc-bench: the scaling benchmark of a {} of {n} DOFs failed: {e}",
                        shape.name()
                    );
                    return ExitCode::FAILURE;
                }
            }
        }
    }
    let peak = havoc_bench::peak_gflops();
    for (m, ns) in &rows {
        println!("{}", json!({"method": m, "ns_per_point": ns}));
    }
    for row in studies.iter().chain(&fits) {
        println!("{row}");
    }
    println!(
        "{}",
        json!({
            "method": "arithmetic_limit",
            "ns_per_point": compiled::FLOPS_PER_POINT as f64 / peak,
            "flops_per_point": compiled::FLOPS_PER_POINT,
            "peak_gflops": peak,
            "instruction_set": havoc_core::lanes::instruction_set(),
        })
    );
    ExitCode::SUCCESS
}
