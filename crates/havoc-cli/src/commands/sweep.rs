//! `havoc sweep FILE (--freq A:B [--points N | --step HZ] [--log] | --at F1,...)`:
//! transmissibility magnitude and phase of the outputs, as CSV or JSON.

use std::io::Write;
use std::path::PathBuf;

use havoc::sweep::Grid;
use havoc::Solver;
use num_complex::Complex64;

use crate::common::{fail, load, with_output, Failure, ModelArgs};
use crate::frequencies::FrequencyArgs;
use havoc_model::units::format_exact;

/// Output formats of `havoc sweep`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Format {
    /// `freq_hz,<OUT>_mag,<OUT>_phase_deg,...`
    #[default]
    Csv,
    /// `{"model", "freq_hz": [...], "outputs": [{"name", "mag", "phase_deg"}]}`
    Json,
    /// A MATLAB .mat file (needs `-o`): `freq_hz` and one complex column per output,
    /// named as the output, and `model`.
    Mat,
}

/// Arguments of `havoc sweep`.
#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("grid").required(true).args(["freq", "at"])))]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    frequencies: FrequencyArgs,
    /// Which outputs, `A,B` (default: all). `impedance` (N*s/m) and
    /// `apparent_mass` (kg) give the driving-point values at the input; a
    /// DOF's name (as `havoc info` lists them) its motion over the input's.
    #[arg(long, value_name = "A,B")]
    outputs: Option<String>,
    /// Synthetic measurement noise for testing fits: every value Q becomes Q·exp(e1 + i e2),
    /// e1 and e2 independent normal with this standard deviation (0.02: 2 % log-normal on
    /// the magnitude, 0.02 rad on the phase).
    #[arg(long, value_name = "SD")]
    noise: Option<f64>,
    /// Seed of --noise.
    #[arg(long, requires = "noise", default_value_t = 1)]
    seed: u64,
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

/// The frequency grid of the arguments, validated (the argument group requires one).
fn grid(args: &Args) -> Result<Grid, Failure> {
    match args.frequencies.grid()? {
        Some(grid) => Ok(grid),
        None => fail("give frequencies with --freq A:B or --at F1,F2,..."),
    }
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

/// The error of a batched solve that failed among `freqs`, naming the first frequency the
/// scalar solve fails at as the user wrote it.
fn first_failure(solver: &mut Solver, freqs: &[f64], error: havoc::SolveError) -> Failure {
    Failure::Error(match solver.first_failure(freqs) {
        Some((f, e)) => format!("error: at {} Hz: {e}", havoc_model::units::format_exact(f)),
        None => format!("error: {error}"),
    })
}

fn phase_deg(z: Complex64) -> f64 {
    z.arg().to_degrees()
}

/// Frequencies solved at a time: the sweep streams, so memory does not grow with the grid.
const CHUNK: usize = 4096;

/// Below this magnitude (per unit input motion) a motion relative to the input has lost more
/// than 8 digits to the difference that forms it.
const RELATIVE_DIGITS_WARNING: f64 = 1e-8;

/// The sweep's values chunk by chunk: the outputs, and the DOFs where a column needs them (a
/// DOF's motion, the input force of impedance and apparent mass), by the batched solves.
struct Sweeper<'a> {
    solver: Solver,
    grid: &'a Grid,
    cols: &'a [(String, Column)],
    freqs: Vec<f64>,
    omegas: Vec<f64>,
    outputs: Vec<Complex64>,
    /// The chunk's DOFs, frequency-major, where a column needs them.
    dofs: Vec<Complex64>,
    /// The chunk's values, frequency-major: `values[i * cols + c]`.
    values: Vec<Complex64>,
    /// `--noise` and `--seed`.
    noise: Option<(f64, u64)>,
    /// A model driven by a force and free along it has no static response: its 0 Hz rows are
    /// left empty.
    no_static: bool,
}

impl Sweeper<'_> {
    /// Solves frequencies `start..start + CHUNK` (or to the end of the grid).
    fn solve(&mut self, start: usize) -> Result<(), Failure> {
        let end = (start + CHUNK).min(self.grid.len());
        self.freqs.clear();
        self.freqs.extend((start..end).map(|i| self.grid.at(i)));
        self.omegas.clear();
        self.omegas
            .extend(self.freqs.iter().map(|f| 2.0 * std::f64::consts::PI * f));
        let n_out = self.solver.n_outputs();
        self.outputs
            .resize(self.freqs.len() * n_out, Complex64::new(0.0, 0.0));
        // Without a static response the 0 Hz rows are solved at another frequency and then
        // emptied, so that they do not stop the rest.
        if self.no_static {
            for w in self.omegas.iter_mut().filter(|w| **w == 0.0) {
                *w = 1.0;
            }
        }
        let n = self.solver.n();
        let needs_dofs = self
            .cols
            .iter()
            .any(|(_, c)| !matches!(c, Column::Output(_)));
        if let Err(e) = self.solver.outputs_batched(&self.omegas, &mut self.outputs) {
            return Err(first_failure(&mut self.solver, &self.freqs, e));
        }
        // The DOFs are solved a block of frequencies at a time (about 1 MB of them), so that
        // a large model's sweep does not hold a chunk's worth.
        let block = self.solver.dofs_block_len();
        self.values.clear();
        for (k, &f) in self.freqs.iter().enumerate() {
            let omega = self.omegas[k];
            if needs_dofs && k % block == 0 {
                let end = (k + block).min(self.freqs.len());
                self.dofs.resize((end - k) * n, Complex64::new(0.0, 0.0));
                if let Err(e) = self
                    .solver
                    .dofs_batched(&self.omegas[k..end], &mut self.dofs)
                {
                    return Err(first_failure(&mut self.solver, &self.freqs[k..end], e));
                }
            }
            let dofs = match needs_dofs {
                true => &self.dofs[(k % block) * n..(k % block + 1) * n],
                false => &[][..],
            };
            for (_, c) in self.cols {
                let v = match c {
                    _ if self.no_static && f == 0.0 => Complex64::new(f64::NAN, f64::NAN),
                    Column::Output(i) => self.outputs[k * n_out + i],
                    // F/V and F/A divide by the input's rate, which is 0 at 0 Hz: their limits
                    // where the model is free along the input, else no value, marked as an
                    // empty field (null in JSON), and the other rows stand.
                    Column::Impedance | Column::ApparentMass if f == 0.0 => {
                        match self
                            .solver
                            .driving_point_at_zero()
                            .map_err(|e| Failure::Error(format!("error: at 0 Hz: {e}")))?
                        {
                            Some((z, _)) if matches!(c, Column::Impedance) => z,
                            Some((_, am)) => am,
                            None => Complex64::new(f64::NAN, f64::NAN),
                        }
                    }
                    Column::Dof(d) => dofs[*d],
                    Column::Impedance => {
                        havoc::solver::impedance(self.solver.input_force_of(omega, dofs), omega)
                    }
                    Column::ApparentMass => {
                        havoc::solver::apparent_mass(self.solver.input_force_of(omega, dofs), omega)
                    }
                };
                self.values.push(v);
            }
        }
        if let Some((sd, seed)) = self.noise {
            self.add_noise(start, sd, seed);
        }
        Ok(())
    }

    /// Multiplies the chunk's values by exp(e1 + i e2): one random stream per frequency of
    /// the grid, so that every pass over the grid draws the same noise.
    fn add_noise(&mut self, start: usize, sd: f64, seed: u64) {
        use rand::SeedableRng;
        use rand_distr::Distribution;
        let Ok(normal) = rand_distr::Normal::new(0.0, sd) else {
            return;
        };
        let width = self.cols.len();
        for (k, row) in self.values.chunks_mut(width.max(1)).enumerate() {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream((start + k) as u64);
            for v in row.iter_mut() {
                let (e1, e2): (f64, f64) = (normal.sample(&mut rng), normal.sample(&mut rng));
                *v *= Complex64::new(e1, e2).exp();
            }
        }
    }

    /// Calls `each(frequency, row)` for every frequency of the grid, in order.
    fn for_each<E: From<Failure>>(
        &mut self,
        mut each: impl FnMut(&mut Solver, f64, &[Complex64]) -> Result<(), E>,
    ) -> Result<(), E> {
        let width = self.cols.len();
        for start in (0..self.grid.len()).step_by(CHUNK) {
            self.solve(start)?;
            for (k, &f) in self.freqs.iter().enumerate() {
                each(
                    &mut self.solver,
                    f,
                    &self.values[k * width..(k + 1) * width],
                )?;
            }
        }
        Ok(())
    }
}

/// Writes `values` as the items of a JSON array, one frequency a line.
fn json_items(w: &mut dyn Write, first: &mut bool, v: f64) -> std::io::Result<()> {
    let sep = if std::mem::take(first) { "" } else { "," };
    // serde_json writes a non-finite number as null, as the whole-document writer did.
    write!(w, "{sep}{}", serde_json::Value::from(v))
}

/// `--format mat`: the whole grid in memory (a .mat array is written whole), then the file.
fn write_mat(
    args: &Args,
    model: &str,
    sweep: &mut Sweeper<'_>,
    cols: &[(String, Column)],
    points: usize,
    out: &mut dyn Write,
) -> Result<(), Failure> {
    let Some(path) = args.output.as_deref() else {
        return fail("--format mat writes a binary file: give it with -o FILE.mat");
    };
    crate::common::check_writable(path)?;
    let mut freqs = Vec::with_capacity(points);
    let mut columns: Vec<Vec<Complex64>> = vec![Vec::with_capacity(points); cols.len()];
    sweep.for_each(|_, f, row| {
        freqs.push(f);
        for (c, v) in columns.iter_mut().zip(row) {
            c.push(*v);
        }
        Ok::<(), Failure>(())
    })?;
    let mut vars = vec![
        ("model".to_string(), crate::mat::text(model)),
        ("freq_hz".to_string(), crate::mat::column(&freqs)?),
    ];
    for ((name, _), values) in cols.iter().zip(&columns) {
        vars.push((name.clone(), crate::mat::complex_column(values)?));
    }
    crate::mat::write(path, vars)?;
    writeln!(out, "wrote {}", path.display())?;
    Ok(())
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
    let grid = grid(args)?;
    if let Some(sd) = args.noise {
        if !(sd.is_finite() && (0.0..=1.0).contains(&sd)) {
            return fail(format!(
                "--noise {sd}: the noise's standard deviation is a number from 0 to 1 (0.02 for 2 %)"
            ));
        }
    }
    crate::common::warn_if_unstable(&l, err);
    crate::common::warn_undriven(&l.model, &l.eqs, err);
    let cols = columns(args, &l.model, &l.eqs.dofs)?;
    let mut sweep = Sweeper {
        solver: Solver::new(&l.eqs, &l.values),
        grid: &grid,
        cols: &cols,
        freqs: Vec::with_capacity(CHUNK),
        omegas: Vec::with_capacity(CHUNK),
        outputs: Vec::new(),
        dofs: Vec::new(),
        values: Vec::new(),
        noise: args.noise.map(|sd| (sd, args.seed)),
        no_static: false,
    };
    let at_zero = (0..grid.len()).any(|i| grid.at(i) == 0.0);
    if at_zero && l.model.has_force_input() {
        sweep.no_static = matches!(
            sweep.solver.response(0.0),
            Err(havoc::SolveError::Singular { .. })
        );
        if sweep.no_static {
            let _ = writeln!(
                err,
                "warning[W0205]: model `{}` is driven by a force and nothing holds it along it, so it has no static response: the 0 Hz row is left empty (null in JSON); the other rows stand",
                l.model.name
            );
        }
    }
    // A first pass checks every frequency and the conditioning before anything is written,
    // so a failure leaves no partial output; then the output is written as it is solved.
    let (mut ill, mut worst) = (0usize, (0.0f64, 0.0f64));
    // A motion relative to the input is formed as its ratio less 1 (a spring's force at the
    // input likewise, k times that): where it is tiny against the input's own share (far
    // below the first resonance) that difference loses digits. Each output's terms in the
    // input's motion: (offset, power of iω).
    let system = sweep.solver.system();
    let input_shares: Vec<Vec<(f64, i8)>> = (0..system.n_outputs)
        .map(|o| {
            (0..system.term_output.len())
                .filter(|&t| system.term_output[t] == o && system.term_offsets[t] != 0.0)
                .map(|t| (system.term_offsets[t], system.term_power[t]))
                .collect()
        })
        .collect();
    let mut cancelled: Vec<(String, usize, f64)> = Vec::new();
    let no_static = sweep.no_static;
    sweep.for_each(|solver, f, values| {
        // A row with no value (no static response) has no conditioning to report.
        if no_static && f == 0.0 {
            return Ok::<(), Failure>(());
        }
        let kappa = solver.condition_estimate(2.0 * std::f64::consts::PI * f);
        if kappa > CONDITION_WARNING {
            ill += 1;
        }
        if kappa > worst.0 {
            worst = (kappa, f);
        }
        for ((name, c), v) in cols.iter().zip(values) {
            if let Column::Output(i) = c {
                let w = 2.0 * std::f64::consts::PI * f;
                let share: f64 = input_shares[*i]
                    .iter()
                    .map(|&(offset, power)| offset.abs() * w.powi(power as i32))
                    .sum();
                let lost =
                    share > 0.0 && share.is_finite() && v.norm() < RELATIVE_DIGITS_WARNING * share;
                if lost {
                    match cancelled.iter_mut().find(|(n, _, _)| n == name) {
                        Some(entry) => entry.1 += 1,
                        None => cancelled.push((name.clone(), 1, f)),
                    }
                }
            }
        }
        Ok::<(), Failure>(())
    })?;
    for (name, count, first) in &cancelled {
        let _ = writeln!(
            err,
            "warning[W0206]: output `{name}` (formed against the input's own motion: a motion relative to the input, or a force of an element at it) is below 1e-8 of the input's share at {count} of {} frequencies (the first at {} Hz): formed as a difference, it has lost more than 8 of its 16 significant digits there",
            grid.len(),
            format_exact(*first)
        );
    }
    let driving_point = cols
        .iter()
        .any(|(_, c)| matches!(c, Column::Impedance | Column::ApparentMass));
    if driving_point
        && (0..grid.len()).any(|i| grid.at(i) == 0.0)
        && !sweep.solver.is_free_along_input()
        && !sweep.no_static
    {
        let _ = writeln!(
            err,
            "warning[W0205]: impedance and apparent mass have no value at 0 Hz: the ground holds the model, so F/V and F/A grow without bound as the input's rate goes to 0; those fields are left empty (null in JSON)"
        );
    }
    let over_rate: Vec<&str> = cols
        .iter()
        .filter(|(_, c)| matches!(c, Column::Output(i) if l.eqs.output_over_rate(*i)))
        .map(|(name, _)| name.as_str())
        .collect();
    if !over_rate.is_empty() && (0..grid.len()).any(|i| grid.at(i) == 0.0) {
        let _ = writeln!(
            err,
            "warning[W0205]: {} over the input's velocity or acceleration, which is 0 at 0 Hz: no value there; those fields are left empty (null in JSON)",
            match over_rate.as_slice() {
                [one] => format!("output `{one}` is"),
                many => format!(
                    "outputs {} are",
                    many.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
                ),
            }
        );
    }
    if ill > 0 {
        let _ = writeln!(
            err,
            "warning[W0204]: Z(ω) is ill-conditioned at {ill} of {} frequencies (worst condition estimate {:.1e} at {} Hz): up to {:.0} significant digits of those responses may be lost",
            grid.len(),
            worst.0,
            format_exact(worst.1),
            worst.0.log10()
        );
    }
    if args.format == Format::Mat {
        return write_mat(args, &l.model.name, &mut sweep, &cols, grid.len(), out);
    }
    with_output(args.output.as_deref(), out, |w| {
        // The second pass solves what the first one solved, so only writing can fail.
        match args.format {
            Format::Mat => unreachable!("written above"),
            Format::Csv => {
                let mut header = vec!["freq_hz".to_string()];
                for (name, _) in &cols {
                    header.push(format!("{name}_mag"));
                    header.push(format!("{name}_phase_deg"));
                }
                writeln!(w, "{}", header.join(","))?;
                sweep.for_each(|_, f, row| {
                    write!(w, "{}", format_exact(f))?;
                    for v in row {
                        if v.re.is_nan() {
                            write!(w, ",,")?;
                        } else {
                            write!(
                                w,
                                ",{},{}",
                                format_exact(v.norm()),
                                format_exact(phase_deg(*v))
                            )?;
                        }
                    }
                    writeln!(w)
                })
            }
            Format::Json => {
                // Column by column, as the layout is: the grid is solved once per array,
                // which costs time, not memory.
                write!(
                    w,
                    "{{\"model\": {},\n\"freq_hz\": [",
                    serde_json::Value::from(l.model.name.as_str())
                )?;
                let mut first = true;
                for i in 0..grid.len() {
                    json_items(w, &mut first, grid.at(i))?;
                }
                write!(w, "],\n\"outputs\": [")?;
                for (c, (name, _)) in cols.iter().enumerate() {
                    let sep = if c == 0 { "" } else { "," };
                    write!(
                        w,
                        "{sep}\n{{\"name\": {}, \"mag\": [",
                        serde_json::Value::from(name.as_str())
                    )?;
                    let mut first = true;
                    sweep.for_each(|_, _, row| json_items(w, &mut first, row[c].norm()))?;
                    write!(w, "], \"phase_deg\": [")?;
                    let mut first = true;
                    sweep.for_each(|_, _, row| json_items(w, &mut first, phase_deg(row[c])))?;
                    write!(w, "]}}")?;
                }
                writeln!(w, "\n]}}")
            }
        }
    })
}
