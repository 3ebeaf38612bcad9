//! How the interpreter's setup and per-point cost grow with the model: generated chains of N
//! masses (each linked to the next, the first to the input, one output at the far end) and
//! binary trees (mass i hangs from mass (i − 1)/2, the root from the input, one output at the
//! last leaf), timed in a child process per size so that its peak memory is its own: setup
//! (parse, check, derivation, plan, evaluation) and peak RSS, the batched solve per frequency
//! point against the factor's nonzeros, and a whole 1,000-point sweep (setup included).

use std::time::Instant;

use serde_json::{json, Value};

/// A generated model's shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// Each mass linked to the next.
    Chain,
    /// Mass i linked to mass (i − 1)/2.
    Tree,
}

impl Shape {
    /// The shape named `chain` or `tree`.
    pub fn parse(name: &str) -> Option<Shape> {
        match name {
            "chain" => Some(Shape::Chain),
            "tree" => Some(Shape::Tree),
            _ => None,
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Chain => "chain",
            Shape::Tree => "tree",
        }
    }

    /// The model text of `n` (at least 1) masses: mass i > 0 linked to its parent (i − 1 in a chain,
    /// (i − 1)/2 in a tree), mass 0 to the input, the output at the last mass.
    pub fn text(self, n: usize) -> String {
        let name = self.name();
        let mut text = format!("model {name} {{\n    input base: x;\n");
        for i in 0..n {
            text.push_str(&format!("    mass m{i} = 0.5 kg;\n"));
        }
        text.push_str("    link l0: base -- m0 { k = 2e4 N/m, c = 15 N*s/m }\n");
        for i in 1..n {
            let parent = match self {
                Shape::Chain => i - 1,
                Shape::Tree => (i - 1) / 2,
            };
            text.push_str(&format!(
                "    link l{i}: m{parent} -- m{i} {{ k = 2e4 N/m, c = 15 N*s/m }}\n"
            ));
        }
        text.push_str(&format!("    output T = m{} / base;\n}}\n", n - 1));
        text
    }
}

/// One size's row: setup seconds, ns per point of a 1,000-point batched sweep, the factor's
/// slots, peak RSS.
pub fn row(shape: Shape, n: usize) -> Result<Value, String> {
    if n == 0 {
        return Err("a generated model needs at least 1 mass".into());
    }
    let text = shape.text(n);
    let start = Instant::now();
    let mut loader = havoc_model::Loader::new();
    loader.load_str("scaling.havoc", &text, None);
    let model = loader
        .build(shape.name())
        .map_err(|e| loader.sources.render_all(&e))?;
    let check = start.elapsed().as_secs_f64();
    let eqs = havoc_model::derive(&model);
    let derive = start.elapsed().as_secs_f64() - check;
    let plan = std::sync::Arc::new(havoc_model::plan::Plan::for_equations(&eqs));
    let planned = start.elapsed().as_secs_f64() - check - derive;
    let system = eqs.evaluate(&model.defaults());
    let mut solver = havoc::Solver::with_plan(system, plan, eqs.outputs.len());
    let setup = start.elapsed().as_secs_f64();
    let points = 1000;
    let omegas: Vec<f64> = (0..points)
        .map(|i| 2.0 * std::f64::consts::PI * (1.0 + 499.0 * i as f64 / (points - 1) as f64))
        .collect();
    let mut out = vec![num_complex::Complex64::new(0.0, 0.0); points];
    // The best of at least 3 sweeps and of at least 0.2 s of them: a small model's sweep
    // takes a millisecond or two, which one interruption of the machine can double, so it is
    // repeated until the best one is likely an undisturbed one (a large model's, some 20 ms,
    // stops at 10 or so).
    let (mut best, mut spent, mut sweeps) = (f64::INFINITY, 0.0, 0);
    while sweeps < 3 || spent < 0.2 {
        let t = Instant::now();
        havoc_core::FrequencyResponse::outputs_batched(&mut solver, &omegas, &mut out)
            .map_err(|e| e.to_string())?;
        let seconds = t.elapsed().as_secs_f64();
        best = best.min(seconds);
        spent += seconds;
        sweeps += 1;
    }
    let slots = solver.plan().slots.len();
    let ns_per_point = best / points as f64 * 1e9;
    // Peak memory of the setup and solve, before the CLI's sweep loads its own copy.
    let peak_rss_mb = crate::study::peak_rss_bytes().map(|b| b as f64 / 1048576.0);
    drop(solver);
    let path = std::env::temp_dir().join(format!("havoc-scaling-{}.havoc", std::process::id()));
    std::fs::write(&path, &text).map_err(|e| e.to_string())?;
    let timed = cli_seconds(&path, &["sweep", "--freq", "1:500", "--points", "1000"])
        .and_then(|sweep| Ok((sweep, cli_seconds(&path, &["modes"])?)));
    let _ = std::fs::remove_file(&path);
    let (sweep_s, modes_s) = timed?;
    Ok(json!({
        "method": format!("scaling_{}", shape.name()),
        "dofs": n,
        "sweep_1000_s": sweep_s,
        "modes_s": modes_s,
        "setup_s": setup,
        "check_s": check,
        "derive_s": derive,
        "plan_s": planned,
        "evaluate_s": setup - check - derive - planned,
        "ns_per_point": ns_per_point,
        "sweeps_timed": sweeps,
        "factor_slots": slots,
        "ns_per_slot": ns_per_point / slots as f64,
        "peak_rss_mb": peak_rss_mb,
    }))
}

/// Wall time of `havoc COMMAND FILE FLAGS...` (e.g. a 1,000-point sweep, or `modes`) in this
/// process, from reading the file to the last line written (to a sink): what a user waits for.
fn cli_seconds(path: &std::path::Path, command: &[&str]) -> Result<f64, String> {
    let mut argv: Vec<String> = vec!["havoc".into(), command[0].into()];
    argv.push(path.to_str().unwrap_or("").into());
    argv.extend(command[1..].iter().map(|s| s.to_string()));
    let (mut out, mut err) = (std::io::sink(), Vec::new());
    let start = Instant::now();
    let code = havoc_cli::run(&argv, &mut out, &mut err);
    let seconds = start.elapsed().as_secs_f64();
    if code != 0 {
        return Err(String::from_utf8_lossy(&err).into_owned());
    }
    Ok(seconds)
}
