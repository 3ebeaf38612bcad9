//! `havoc sweep FILE (--freq A:B [--points N | --step HZ] [--log] | --at F1,...)`:
//! transmissibility magnitude and phase of the outputs, as CSV or JSON.

use std::io::Write;
use std::path::PathBuf;

use havoc::sweep::Grid;
use havoc::Solver;
use num_complex::Complex64;
use serde_json::json;

use crate::common::{fail, load, parse_list, with_output, Failure, ModelArgs};

/// Output formats of `havoc sweep`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Format {
    /// `freq_hz,<OUT>_mag,<OUT>_phase_deg,...`
    #[default]
    Csv,
    /// `{"model", "freq_hz": [...], "outputs": [{"name", "mag", "phase_deg"}]}`
    Json,
}

/// Arguments of `havoc sweep`.
#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("grid").required(true).args(["freq", "at"])))]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Frequency range in Hz, `A:B`.
    #[arg(long, value_name = "A:B", allow_hyphen_values = true)]
    freq: Option<String>,
    /// Number of frequencies in the range (default 500).
    #[arg(long, requires = "freq", conflicts_with = "step")]
    points: Option<usize>,
    /// Spacing of a uniform range in Hz.
    #[arg(long, requires = "freq", value_name = "HZ", allow_hyphen_values = true)]
    step: Option<f64>,
    /// Space the range logarithmically.
    #[arg(long, requires = "freq", conflicts_with = "step")]
    log: bool,
    /// Explicit frequencies in Hz, `F1,F2,...`.
    #[arg(
        long,
        value_name = "F1,F2,...",
        conflicts_with = "freq",
        allow_hyphen_values = true
    )]
    at: Option<String>,
    /// Which outputs, `A,B` (default: all). `impedance` (N*s/m) and
    /// `apparent_mass` (kg) give the driving-point values at the input; a
    /// DOF's name (as `havoc info` lists them) its motion over the input's.
    #[arg(long, value_name = "A,B")]
    outputs: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    format: Format,
    /// Write to this file instead of standard output.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

/// Above this condition estimate more than 8 of f64's ~16 digits may be lost.
const CONDITION_WARNING: f64 = 1e8;

/// One column pair of the sweep.
#[derive(Clone, Copy)]
enum Column {
    Output(usize),
    /// A DOF's motion over the input motion, by its name in `havoc info`.
    Dof(usize),
    Impedance,
    ApparentMass,
}

/// The frequency grid of the arguments, validated.
fn grid(args: &Args) -> Result<Vec<f64>, Failure> {
    if let Some(at) = &args.at {
        let freqs = parse_list(at, "--at")?;
        if let Some(f) = freqs.iter().find(|f| **f < 0.0) {
            return fail(format!("--at: frequencies must not be negative, found {f}"));
        }
        return Ok(freqs);
    }
    let Some(spec) = &args.freq else {
        return fail("give frequencies with --freq A:B or --at F1,F2,...");
    };
    let Some((a, b)) = spec.split_once(':') else {
        return fail(format!("--freq {spec}: expected A:B in Hz, as in 1:500"));
    };
    let a = parse_list(a, "--freq")?;
    let b = parse_list(b, "--freq")?;
    let (&[a], &[b]) = (a.as_slice(), b.as_slice()) else {
        return fail(format!("--freq {spec}: expected A:B in Hz, as in 1:500"));
    };
    if a < 0.0 {
        return fail(format!("--freq {spec}: frequencies must not be negative"));
    }
    if b <= a {
        return fail(format!(
            "--freq {spec}: the range is empty or reversed (B must be above A)"
        ));
    }
    if let Some(step) = args.step {
        let g = Grid::with_step(a, b, step).map_err(|e| Failure(format!("error: --step: {e}")))?;
        return Ok(g.freqs());
    }
    let points = args.points.unwrap_or(500);
    if points < 2 {
        return fail(format!(
            "--points {points}: a range needs at least 2 points"
        ));
    }
    havoc::sweep::check_points(points as f64)
        .map_err(|e| Failure(format!("error: --points {points}: {e}")))?;
    if args.log && a <= 0.0 {
        return fail(format!(
            "--freq {spec} --log: a logarithmic range must start above 0 Hz"
        ));
    }
    Ok(Grid::Range {
        a,
        b,
        points,
        log: args.log,
    }
    .freqs())
}

fn columns(
    args: &Args,
    model: &havoc_model::Model,
    dofs: &[String],
) -> Result<Vec<(String, Column)>, Failure> {
    let names: Vec<&str> = model.outputs.iter().map(|o| o.name.as_str()).collect();
    let Some(list) = &args.outputs else {
        return Ok(names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.to_string(), Column::Output(i)))
            .collect());
    };
    let mut cols = Vec::new();
    for part in list.split(',').map(str::trim) {
        let dof = dofs.iter().position(|d| d == part);
        let col = match (names.iter().position(|n| *n == part), part, dof) {
            (Some(i), _, _) => Column::Output(i),
            (None, "impedance", _) => Column::Impedance,
            (None, "apparent_mass", _) => Column::ApparentMass,
            (None, _, Some(d)) => Column::Dof(d),
            (None, _, None) => {
                return fail(format!(
                    "--outputs: the model has no output `{part}`, nor a DOF of that name; its outputs are: {} (and impedance, apparent_mass), its DOFs: {}",
                    model.output_list(),
                    dofs.join(", ")
                ))
            }
        };
        cols.push((part.to_string(), col));
    }
    Ok(cols)
}

/// The scalar response at `f` Hz (DOFs and the input force), solved once
/// per frequency for the columns that need it.
fn solved<'a>(
    slot: &'a mut Option<havoc::Response>,
    solver: &mut Solver,
    f: f64,
) -> Result<&'a havoc::Response, Failure> {
    let response = match slot.take() {
        Some(r) => r,
        None => solver
            .response(2.0 * std::f64::consts::PI * f)
            .map_err(|e| Failure(format!("error: at {f} Hz: {e}")))?,
    };
    Ok(slot.insert(response))
}

fn phase_deg(z: Complex64) -> f64 {
    z.arg().to_degrees()
}

/// Runs `havoc sweep`.
pub fn run(args: &Args, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Failure> {
    let l = load(&args.model, err)?;
    if l.model.input.is_none() {
        return fail(format!(
            "model `{}` declares no input, so it has no response to sweep",
            l.model.name
        ));
    }
    let freqs = grid(args)?;
    crate::common::warn_if_unstable(&l, err);
    crate::common::warn_undriven(&l.model, &l.eqs, err);
    let cols = columns(args, &l.model, &l.eqs.dofs)?;
    let mut solver = Solver::new(&l.eqs, &l.values);
    // The outputs by the batched solve (as every other grid of havoc's), the
    // input force for impedance and apparent mass by the scalar one.
    let outputs = match havoc::sweep::output_table(&mut solver, &freqs) {
        Ok(table) => table,
        // Name the first failing frequency as the user wrote it.
        Err(e) => {
            for &f in &freqs {
                solver
                    .response(2.0 * std::f64::consts::PI * f)
                    .map_err(|e| Failure(format!("error: at {f} Hz: {e}")))?;
            }
            return fail(e.to_string());
        }
    };
    // rows[f][col] = complex value
    let mut rows: Vec<Vec<Complex64>> = Vec::with_capacity(freqs.len());
    let (mut ill, mut worst) = (0usize, (0.0f64, 0.0f64));
    for (&f, outputs) in freqs.iter().zip(&outputs) {
        let omega = 2.0 * std::f64::consts::PI * f;
        let kappa = solver.condition_estimate(omega);
        if kappa > CONDITION_WARNING {
            ill += 1;
        }
        if kappa > worst.0 {
            worst = (kappa, f);
        }
        let mut scalar = None;
        let mut row = Vec::with_capacity(cols.len());
        for (name, c) in &cols {
            let v = match c {
                Column::Output(i) => outputs[*i],
                Column::Impedance | Column::ApparentMass if f == 0.0 => {
                    return fail(format!(
                        "{name} is not defined at 0 Hz (the input does not move at zero frequency)"
                    ))
                }
                Column::Dof(d) => solved(&mut scalar, &mut solver, f)?.dofs[*d],
                Column::Impedance => solved(&mut scalar, &mut solver, f)?.impedance(omega),
                Column::ApparentMass => solved(&mut scalar, &mut solver, f)?.apparent_mass(omega),
            };
            row.push(v);
        }
        rows.push(row);
    }
    if ill > 0 {
        let _ = writeln!(
            err,
            "warning: Z(ω) is ill-conditioned at {ill} of {} frequencies (worst condition estimate {:.1e} at {} Hz): up to {:.0} significant digits of those responses may be lost",
            freqs.len(),
            worst.0,
            worst.1,
            worst.0.log10()
        );
    }
    with_output(args.output.as_deref(), out, |w| match args.format {
        Format::Csv => {
            let mut csv = csv::Writer::from_writer(w);
            let mut header = vec!["freq_hz".to_string()];
            for (name, _) in &cols {
                header.push(format!("{name}_mag"));
                header.push(format!("{name}_phase_deg"));
            }
            csv.write_record(&header)?;
            for (f, row) in freqs.iter().zip(&rows) {
                let mut rec = vec![f.to_string()];
                for v in row {
                    rec.push(v.norm().to_string());
                    rec.push(phase_deg(*v).to_string());
                }
                csv.write_record(&rec)?;
            }
            csv.flush()
        }
        Format::Json => {
            let outputs: Vec<serde_json::Value> = cols
                .iter()
                .enumerate()
                .map(|(c, (name, _))| {
                    json!({
                        "name": name,
                        "mag": rows.iter().map(|r| r[c].norm()).collect::<Vec<_>>(),
                        "phase_deg": rows.iter().map(|r| phase_deg(r[c])).collect::<Vec<_>>(),
                    })
                })
                .collect();
            let doc = json!({"model": l.model.name, "freq_hz": freqs, "outputs": outputs});
            serde_json::to_writer_pretty(&mut *w, &doc)?;
            writeln!(w)
        }
    })
}
