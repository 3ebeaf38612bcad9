//! havoc's Python module (`havoc._havoc`, re-exported by the `havoc` package): models are
//! loaded and checked by havoc-model, solved by the interpreter back end of `havoc`, and
//! every array crosses as numpy. Errors are the CLI's: a model's diagnostics raise
//! `havoc.ModelError` with the rendered, located text; a bad argument raises `ValueError`
//! or `TypeError` with the CLI's wording.

use std::path::Path;
use std::rc::Rc;
use std::sync::Arc;

use num_complex::Complex64;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use havoc::fit::{self, Dataset, Free, Problem, Quantity, ResidualKind, Series};
use havoc::Solver;
use havoc_model::{Equations, Loader, Model as Checked};

create_exception!(
    _havoc,
    ModelError,
    PyException,
    "A model that cannot be loaded: the message is havoc's rendered diagnostics; \
     `.diagnostics` lists them as dicts (severity, message, file, line, column)."
);

/// Frequencies solved at a time, as `havoc sweep` does.
const CHUNK: usize = 4096;

/// Raises ModelError for a loader's diagnostics.
fn model_error(py: Python<'_>, loader: &Loader, diags: &[havoc_model::Diagnostic]) -> PyErr {
    let text = loader.sources.render_all(diags);
    let err = ModelError::new_err(text);
    let list = PyList::empty(py);
    for d in diags {
        let entry = PyDict::new(py);
        let _ = entry.set_item("severity", if d.is_error() { "error" } else { "warning" });
        let _ = entry.set_item("message", &d.message);
        // `path:line:column`, split from the right (a path may hold colons).
        let place = loader.sources.location(d);
        let mut parts = place
            .as_deref()
            .map(|p| p.rsplitn(3, ':').collect::<Vec<_>>());
        let (file, line, column) = match parts.as_mut() {
            Some(p) if p.len() == 3 => (
                Some(p[2].to_string()),
                p[1].parse::<usize>().ok(),
                p[0].parse::<usize>().ok(),
            ),
            _ => (
                d.file
                    .and_then(|f| loader.sources.get(f))
                    .map(|(path, _)| path.to_string()),
                None,
                None,
            ),
        };
        let _ = entry.set_item("file", file);
        let _ = entry.set_item("line", line);
        let _ = entry.set_item("column", column);
        let _ = entry.set_item("code", d.code.as_str());
        let _ = list.append(entry);
    }
    let _ = err.value(py).setattr("diagnostics", list);
    err
}

/// `set={"beta": "135 deg", "Kw": 6000.0}` as the CLI's `--set` strings (a bare number is
/// SI: written with the kind's SI unit, so the CLI's checks apply unchanged).
fn settings(model: &Checked, set: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let mut out = Vec::new();
    let Some(set) = set else { return Ok(out) };
    for (k, v) in set.iter() {
        let name: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err("set: parameter names must be strings"))?;
        if let Ok(text) = v.extract::<String>() {
            out.push(format!("{name}={text}"));
        } else if let Ok(x) = v.extract::<f64>() {
            let unit = model
                .param_index(&name)
                .map_or("", |i| model.params[i].kind.si_unit());
            out.push(format!(
                "{name}={} {unit}",
                havoc_model::units::format_exact(x)
            ));
        } else {
            return Err(PyTypeError::new_err(format!(
                "set: the value of `{name}` must be a number (SI) or a string with its unit"
            )));
        }
    }
    Ok(out)
}

/// A checked model with its parameter values and derived equations.
// `unsendable`: a checked model keeps its source spans (proc-macro2, not Send), so a Model
// stays on the thread that made it; the solves themselves run without the GIL.
#[pyclass(module = "havoc", frozen, unsendable)]
pub struct Model {
    model: Rc<Checked>,
    eqs: Arc<Equations>,
    values: Vec<f64>,
}

fn with_settings(
    model: Rc<Checked>,
    eqs: Arc<Equations>,
    base: &[f64],
    set: &[String],
) -> PyResult<Model> {
    // Settings on top of `base` (the defaults or a model's current values).
    let values = havoc_model::settings::apply_settings_to(&model, base, set).map_err(|es| {
        let lines: Vec<String> = es
            .iter()
            .map(|e| match &e.problem {
                havoc_model::settings::SettingProblem::Invalid(_) => e.problem.to_string(),
                _ => format!("set {e}"),
            })
            .collect();
        PyValueError::new_err(lines.join("\n"))
    })?;
    Ok(Model { model, eqs, values })
}

fn load_checked(
    py: Python<'_>,
    loader: Loader,
    file: usize,
    name: Option<&str>,
    set: Option<&Bound<'_, PyDict>>,
) -> PyResult<Model> {
    let mut loader = loader;
    loader.load_missing_parents();
    let chosen = match name {
        Some(n) => n.to_string(),
        None => match loader.main_model(file) {
            Some(n) => n.to_string(),
            None => {
                let mut diags = loader.diagnostics.clone();
                if diags.is_empty() {
                    diags.push(havoc_model::Diagnostic::unlocated(
                        havoc_model::Code::File,
                        "the text declares no model",
                    ));
                }
                return Err(model_error(py, &loader, &diags));
            }
        },
    };
    let model = loader
        .build(&chosen)
        .map_err(|d| model_error(py, &loader, &d))?;
    let set = settings(&model, set)?;
    let eqs = Arc::new(havoc_model::derive(&model));
    let model = Rc::new(model);
    let defaults = model.defaults();
    with_settings(model, eqs, &defaults, &set)
}

/// load(path, model=None, set=None) -> Model
///
/// Loads and checks a model file. `model` picks a model of the file (default: its last);
/// `set` gives parameter values, `{"beta": "135 deg", "Kw": 6000.0}` (a bare number is SI).
/// A model error raises havoc.ModelError with the located diagnostics; a bad setting raises
/// ValueError with the CLI's message.
#[pyfunction]
#[pyo3(signature = (path, model=None, set=None))]
fn load(
    py: Python<'_>,
    path: &str,
    model: Option<&str>,
    set: Option<&Bound<'_, PyDict>>,
) -> PyResult<Model> {
    let mut loader = Loader::new();
    let Some(file) = loader.load_file(Path::new(path)) else {
        let diags = loader.diagnostics.clone();
        return Err(model_error(py, &loader, &diags));
    };
    load_checked(py, loader, file, model, set)
}

/// loads(text, model=None, set=None, name="<string>") -> Model
///
/// Loads and checks a model from its text (imports are read relative to the working
/// directory); otherwise as load().
#[pyfunction]
#[pyo3(signature = (text, model=None, set=None, name="<string>"))]
fn loads(
    py: Python<'_>,
    text: &str,
    model: Option<&str>,
    set: Option<&Bound<'_, PyDict>>,
    name: &str,
) -> PyResult<Model> {
    let mut loader = Loader::new();
    let file = loader.load_str(name, text, None);
    load_checked(py, loader, file, model, set)
}

/// Frequencies from a numpy array or a sequence, each finite and >= 0.
fn frequencies(freqs: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let v: Vec<f64> = if let Ok(a) = freqs.extract::<PyReadonlyArray1<'_, f64>>() {
        a.as_slice()?.to_vec()
    } else {
        freqs
            .extract()
            .map_err(|_| PyTypeError::new_err("freqs: expected a 1-D sequence of numbers (Hz)"))?
    };
    for &f in &v {
        if !f.is_finite() || f < 0.0 {
            return Err(PyValueError::new_err(format!(
                "freqs: {f} is not a frequency (finite and >= 0 Hz)"
            )));
        }
    }
    Ok(v)
}

/// What a sweep column is.
#[derive(Clone, Copy)]
enum Column {
    Output(usize),
    Dof(usize),
    Impedance,
    ApparentMass,
}

impl Model {
    fn solver(&self) -> Solver {
        Solver::new(&self.eqs, &self.values)
    }

    fn columns(&self, names: Option<Vec<String>>) -> PyResult<Vec<(String, Column)>> {
        let Some(names) = names else {
            return Ok(self
                .model
                .outputs
                .iter()
                .enumerate()
                .map(|(i, o)| (o.name.clone(), Column::Output(i)))
                .collect());
        };
        names
            .into_iter()
            .map(|n| {
                let c = if let Some(i) = self.model.outputs.iter().position(|o| o.name == n) {
                    Column::Output(i)
                } else if let Some(d) = self.eqs.dofs.iter().position(|d| *d == n) {
                    Column::Dof(d)
                } else if n == "impedance" {
                    Column::Impedance
                } else if n == "apparent_mass" {
                    Column::ApparentMass
                } else {
                    return Err(PyValueError::new_err(format!(
                        "--outputs {n}: no output or DOF `{n}`; the outputs are {}, the DOFs {}, and impedance, apparent_mass",
                        self.model.output_list(),
                        self.eqs.dofs.join(", ")
                    )));
                };
                Ok((n, c))
            })
            .collect()
    }
}

/// The error of a batched solve that failed among `freqs`: the first frequency the scalar
/// solve fails at, as the CLI names it.
fn first_failure(solver: &mut Solver, freqs: &[f64], error: havoc::SolveError) -> String {
    match solver.first_failure(freqs) {
        Some((f, e)) => format!("at {} Hz: {e}", havoc_model::units::format_exact(f)),
        None => error.to_string(),
    }
}

/// Solves every column at every frequency, as `havoc sweep` does (outputs, and the DOFs
/// where a column needs them, by the batched solves; the input force from the DOFs).
fn sweep_columns(
    mut solver: Solver,
    freqs: &[f64],
    cols: &[(String, Column)],
) -> Result<Vec<Vec<Complex64>>, String> {
    let n_out = solver.n_outputs();
    let n = solver.n();
    let needs_dofs = cols.iter().any(|c| !matches!(c.1, Column::Output(_)));
    let mut table = vec![Vec::with_capacity(freqs.len()); cols.len()];
    let mut outputs = Vec::new();
    let mut dofs = Vec::new();
    let tau = 2.0 * std::f64::consts::PI;
    for chunk in freqs.chunks(CHUNK) {
        let omegas: Vec<f64> = chunk.iter().map(|f| tau * f).collect();
        outputs.resize(chunk.len() * n_out, Complex64::new(0.0, 0.0));
        if cols.iter().any(|c| matches!(c.1, Column::Output(_))) {
            if let Err(e) = solver.outputs_batched(&omegas, &mut outputs) {
                return Err(first_failure(&mut solver, chunk, e));
            }
        }
        // The DOFs a block of frequencies at a time (about 1 MB of them), as the CLI.
        let block = solver.dofs_block_len();
        for (k, &f) in chunk.iter().enumerate() {
            let omega = omegas[k];
            if needs_dofs && k % block == 0 {
                let end = (k + block).min(chunk.len());
                dofs.resize((end - k) * n, Complex64::new(0.0, 0.0));
                if let Err(e) = solver.dofs_batched(&omegas[k..end], &mut dofs) {
                    return Err(first_failure(&mut solver, &chunk[k..end], e));
                }
            }
            let x = if needs_dofs {
                &dofs[(k % block) * n..(k % block + 1) * n]
            } else {
                &[][..]
            };
            for (c, (_, col)) in cols.iter().enumerate() {
                let v = match col {
                    Column::Output(i) => outputs[k * n_out + i],
                    // The limits at 0 Hz where the model is free along the input, as the CLI.
                    Column::Impedance | Column::ApparentMass if f == 0.0 => {
                        match solver
                            .driving_point_at_zero()
                            .map_err(|e| format!("at 0 Hz: {e}"))?
                        {
                            Some((z, _)) if matches!(col, Column::Impedance) => z,
                            Some((_, am)) => am,
                            None => Complex64::new(f64::NAN, f64::NAN),
                        }
                    }
                    Column::Dof(d) => x[*d],
                    Column::Impedance => {
                        havoc::solver::impedance(solver.input_force_of(omega, x), omega)
                    }
                    Column::ApparentMass => {
                        havoc::solver::apparent_mass(solver.input_force_of(omega, x), omega)
                    }
                };
                table[c].push(v);
            }
        }
    }
    Ok(table)
}

#[pymethods]
impl Model {
    /// The model's name.
    #[getter]
    fn name(&self) -> String {
        self.model.name.clone()
    }

    /// The DOFs' names, in the order of the matrices.
    #[getter]
    fn dofs(&self) -> Vec<String> {
        self.eqs.dofs.clone()
    }

    /// The outputs' names.
    #[getter]
    fn outputs(&self) -> Vec<String> {
        self.model.outputs.iter().map(|o| o.name.clone()).collect()
    }

    /// name -> {"value" (SI), "unit" (SI), "kind", "range" ((lo, hi) in SI or None),
    /// "fixed", "doc" (None: parameters carry no doc comment of their own)}.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for (i, p) in self.model.params.iter().enumerate() {
            let d = PyDict::new(py);
            d.set_item("value", self.values[i])?;
            d.set_item("unit", p.kind.si_unit())?;
            d.set_item("kind", p.kind.name)?;
            d.set_item("range", p.range)?;
            d.set_item("fixed", p.fixed)?;
            d.set_item("doc", py.None())?;
            out.set_item(&p.name, d)?;
        }
        Ok(out)
    }

    /// with_params(set) -> Model: a new model with these parameter values on top of this
    /// one's (`{"Kw": 6000.0, "beta": "135 deg"}`, a bare number SI).
    fn with_params(&self, set: &Bound<'_, PyDict>) -> PyResult<Model> {
        let set = settings(&self.model, Some(set))?;
        with_settings(self.model.clone(), self.eqs.clone(), &self.values, &set)
    }

    /// sweep(freqs, outputs=None) -> dict[str, numpy.ndarray[complex128]]
    ///
    /// Each output's ratio at the frequencies (Hz), as `havoc sweep` computes it (the same
    /// numbers bit for bit). `outputs` may also name DOFs, "impedance" (N*s/m) and
    /// "apparent_mass" (kg); at 0 Hz those two are their limits for a model free along the
    /// input (impedance 0, apparent mass the moving mass) and NaN for one the ground holds,
    /// where the CLI leaves the field empty. The solve runs without the GIL.
    #[pyo3(signature = (freqs, outputs=None))]
    fn sweep<'py>(
        &self,
        py: Python<'py>,
        freqs: &Bound<'py, PyAny>,
        outputs: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let freqs = frequencies(freqs)?;
        let cols = self.columns(outputs)?;
        let solver = self.solver();
        let table = py
            .allow_threads(|| sweep_columns(solver, &freqs, &cols))
            .map_err(PyValueError::new_err)?;
        let out = PyDict::new(py);
        for ((name, _), values) in cols.iter().zip(table) {
            out.set_item(name, values.into_pyarray(py))?;
        }
        Ok(out)
    }

    /// band_rms(output, f1, f2, step=0.05) -> float
    ///
    /// sqrt(1/(f2-f1) * integral of |T|^2 df) by the trapezoid rule on a uniform grid of
    /// `step` Hz, as `havoc rms --band F1:F2:STEP`.
    #[pyo3(signature = (output, f1, f2, step=0.05))]
    fn band_rms(&self, py: Python<'_>, output: &str, f1: f64, f2: f64, step: f64) -> PyResult<f64> {
        if !(f1.is_finite() && f2.is_finite() && f1 >= 0.0 && f2 > f1) {
            return Err(PyValueError::new_err(format!(
                "--band {f1}:{f2}: the band must satisfy 0 <= F1 < F2 (Hz)"
            )));
        }
        let o = self
            .model
            .outputs
            .iter()
            .position(|x| x.name == output)
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "no output `{output}`; the outputs are {}",
                    self.model.output_list()
                ))
            })?;
        let freqs = havoc::sweep::Grid::with_step(f1, f2, step)
            .map_err(|e| PyValueError::new_err(format!("--band {f1}:{f2}:{step}: {e}")))?
            .freqs();
        let mut solver = self.solver();
        if f1 == 0.0 && self.eqs.output_over_rate(o) {
            return Err(PyValueError::new_err(format!(
                "output `{output}` is over the input's velocity or acceleration, which is 0 at 0 Hz, so it has no value there; start the band above 0 Hz"
            )));
        }
        let table = py
            .allow_threads(|| havoc::sweep::output_table(&mut solver, &freqs))
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let mags: Vec<f64> = table.iter().map(|row| row[o].norm()).collect();
        Ok(havoc::sweep::band_rms(&freqs, &mags))
    }

    /// matrices() -> dict: "M", "C", "K" (n x n), "kb", "cb" (n), "kbb", "cbb", "mbb" (floats), SI,
    /// in the order of `dofs`; M q'' + C q' + K q = kb x0 + cb x0'.
    fn matrices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        havoc::modal::require_dense("matrices() (dense M, C and K)", self.eqs.n())
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let e = self.eqs.evaluate(&self.values);
        let n = e.n;
        let square = |m: &[f64]| -> PyResult<Bound<'py, PyArray2<f64>>> {
            let rows: Vec<Vec<f64>> = (0..n).map(|i| m[i * n..(i + 1) * n].to_vec()).collect();
            PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))
        };
        let out = PyDict::new(py);
        out.set_item("M", square(&e.m.to_dense())?)?;
        out.set_item("C", square(&e.c.to_dense())?)?;
        out.set_item("K", square(&e.k.to_dense())?)?;
        out.set_item("kb", e.kb.clone().into_pyarray(py))?;
        out.set_item("cb", e.cb.clone().into_pyarray(py))?;
        out.set_item("kbb", e.kbb)?;
        out.set_item("cbb", e.cbb)?;
        out.set_item("mbb", e.mbb)?;
        Ok(out)
    }

    /// modes() -> dict: "natural_hz" (undamped, massless nodes condensed), "shapes"
    /// (mass-normalised, one column per mode), and "damped": a list of dicts with
    /// "natural_hz", "damped_hz", "damping_ratio", "shape" (complex).
    fn modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sys = self.eqs.evaluate(&self.values);
        let undamped = havoc::modal::undamped_modes(&sys, &self.eqs.massless)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let damped = havoc::modal::damped_modes(&sys, &self.eqs.massless)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let out = PyDict::new(py);
        out.set_item("natural_hz", undamped.freqs_hz.clone().into_pyarray(py))?;
        let s = &undamped.shapes;
        let rows: Vec<Vec<f64>> = (0..s.nrows())
            .map(|i| (0..s.ncols()).map(|j| s[(i, j)]).collect())
            .collect();
        out.set_item(
            "shapes",
            PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))?,
        )?;
        let list = PyList::empty(py);
        for m in damped {
            let d = PyDict::new(py);
            d.set_item("natural_hz", m.natural_hz)?;
            d.set_item("damped_hz", m.damped_hz)?;
            d.set_item("damping_ratio", m.damping_ratio)?;
            d.set_item("shape", m.shape.into_pyarray(py))?;
            list.append(d)?;
        }
        out.set_item("damped", list)?;
        Ok(out)
    }

    /// simulate(t, x0) -> dict: every DOF's displacement (m, rad for a rotation) at the
    /// times `t` (uniform, starting at 0), from rest, for the handle displacement `x0` (m)
    /// sampled at `t` and linear between samples (exact matrix-exponential stepping, as
    /// `havoc simulate --input`).
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        x0: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let t: Vec<f64> = t
            .extract()
            .map_err(|_| PyTypeError::new_err("t: expected a 1-D sequence of times (s)"))?;
        let x0: Vec<f64> = x0.extract().map_err(|_| {
            PyTypeError::new_err("x0: expected a 1-D sequence of displacements (m)")
        })?;
        if t.len() != x0.len() || t.len() < 2 {
            return Err(PyValueError::new_err(
                "t and x0 must have the same length, at least 2",
            ));
        }
        let dt = t[1] - t[0];
        if !(dt > 0.0 && dt.is_finite()) || t[0] != 0.0 {
            return Err(PyValueError::new_err(
                "t must start at 0 and increase by a positive step",
            ));
        }
        for (k, w) in t.windows(2).enumerate() {
            if ((w[1] - w[0]) - dt).abs() > 1e-9 * dt {
                return Err(PyValueError::new_err(format!(
                    "t is not uniform: the step at sample {} is {} s, the first {dt} s",
                    k + 1,
                    w[1] - w[0]
                )));
            }
        }
        if x0.iter().any(|x| !x.is_finite()) {
            return Err(PyValueError::new_err("x0: every sample must be finite"));
        }
        let sys = self.eqs.evaluate(&self.values);
        if let Ok(Some(u)) = havoc::modal::instability(&sys, &self.eqs.massless) {
            return Err(PyValueError::new_err(format!(
                "the model is unstable at its values (a free motion grows at {:.4} 1/s): its response diverges",
                u.growth_rate
            )));
        }
        let ss = havoc::timedomain::StateSpace::new(&sys, &self.eqs.massless)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let n = self.eqs.dofs.len();
        let rows = py.allow_threads(|| {
            let mut rows: Vec<Vec<f64>> = vec![Vec::with_capacity(t.len()); n];
            ss.simulate_samples(&x0, dt, |_, q| {
                for (r, v) in rows.iter_mut().zip(q) {
                    r.push(*v);
                }
            });
            rows
        });
        let out = PyDict::new(py);
        out.set_item("t", t.into_pyarray(py))?;
        for (name, r) in self.eqs.dofs.iter().zip(rows) {
            out.set_item(name, r.into_pyarray(py))?;
        }
        Ok(out)
    }

    /// fit(freqs, measured, free, starts=1, seed=1) -> dict
    ///
    /// Fits the `free` parameters (names, or (name, lo, hi) with SI bounds) to measured
    /// complex ratios `measured` = {output: array at `freqs`} by havoc fit's log residuals
    /// (magnitude and phase); returns "values", "standard_errors" (None where the data
    /// cannot determine a parameter), "ssr" and "converged".
    #[pyo3(signature = (freqs, measured, free, starts=1, seed=1))]
    fn fit<'py>(
        &self,
        py: Python<'py>,
        freqs: &Bound<'py, PyAny>,
        measured: &Bound<'py, PyDict>,
        free: &Bound<'py, PyList>,
        starts: usize,
        seed: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let freqs = frequencies(freqs)?;
        if freqs.iter().any(|f| *f <= 0.0) || freqs.windows(2).any(|w| w[1] <= w[0]) {
            return Err(PyValueError::new_err(
                "freqs: frequencies must be above 0 and increase",
            ));
        }
        let mut series = Vec::new();
        for (k, v) in measured.iter() {
            let name: String = k.extract()?;
            let o = self
                .model
                .outputs
                .iter()
                .position(|x| x.name == name)
                .ok_or_else(|| {
                    PyValueError::new_err(format!(
                        "measured: no output `{name}`; the outputs are {}",
                        self.model.output_list()
                    ))
                })?;
            let values: Vec<Complex64> =
                if let Ok(a) = v.extract::<PyReadonlyArray1<'_, Complex64>>() {
                    a.as_slice()?.to_vec()
                } else {
                    v.extract().map_err(|_| {
                        PyTypeError::new_err(format!("measured[{name}]: expected complex values"))
                    })?
                };
            if values.len() != freqs.len() {
                return Err(PyValueError::new_err(format!(
                    "measured[{name}]: {} values for {} frequencies",
                    values.len(),
                    freqs.len()
                )));
            }
            if values
                .iter()
                .any(|z| !(z.norm() > 0.0 && z.norm().is_finite()))
            {
                return Err(PyValueError::new_err(format!(
                    "measured[{name}]: every value must be finite and nonzero"
                )));
            }
            series.push(Series {
                name: name.clone(),
                quantity: Quantity::Output(o),
                values,
                has_phase: true,
                mag_sd: None,
                phase_sd: None,
            });
        }
        let mut frees = Vec::new();
        for item in free.iter() {
            let (name, lo, hi): (String, Option<f64>, Option<f64>) =
                if let Ok(n) = item.extract::<String>() {
                    (n, None, None)
                } else {
                    let (n, lo, hi): (String, f64, f64) = item.extract().map_err(|_| {
                        PyTypeError::new_err("free: each item is a name or (name, lo, hi)")
                    })?;
                    (n, Some(lo), Some(hi))
                };
            let i = self.model.param_index(&name).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "--free {name}: model `{}` has no parameter `{name}`",
                    self.model.name
                ))
            })?;
            let p = &self.model.params[i];
            let (dlo, dhi) = p.range.unwrap_or(if p.kind.non_negative() {
                (0.0, f64::INFINITY)
            } else {
                (f64::NEG_INFINITY, f64::INFINITY)
            });
            let (lo, hi) = (lo.unwrap_or(dlo), hi.unwrap_or(dhi));
            if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less)
                || self.values[i] < lo
                || self.values[i] > hi
            {
                return Err(PyValueError::new_err(format!(
                    "--free {name}: the bounds must hold the start {} with lo < hi",
                    self.values[i]
                )));
            }
            frees.push(Free {
                param: i,
                lo,
                hi,
                log: self.values[i] > 0.0 && lo >= 0.0,
            });
        }
        let data = vec![Dataset {
            label: "measured".into(),
            freqs,
            series,
            values: self.values.clone(),
            weight: 1.0,
        }];
        let problem = Problem::new(
            &self.eqs,
            self.model.validity(),
            data,
            frees,
            ResidualKind::Log,
        );
        let given: Vec<f64> = problem.free.iter().map(|f| self.values[f.param]).collect();
        let start_points = fit::starts(&problem.free, &given, starts.max(1), seed);
        let (best, uncertainty) = py.allow_threads(|| {
            let results = fit::multistart(&problem, &start_points, &|| {});
            let best = results
                .into_iter()
                .filter_map(Result::ok)
                .min_by(|a, b| a.ssr.total_cmp(&b.ssr));
            let u = best.as_ref().map(|b| fit::uncertainty(&problem, &b.values));
            (best, u)
        });
        let best = best.ok_or_else(|| PyValueError::new_err("no start could be fitted"))?;
        let uncertainty = uncertainty
            .expect("computed with the best fit")
            .map_err(|e| PyValueError::new_err(e.0))?;
        let out = PyDict::new(py);
        let values = PyDict::new(py);
        let errors = PyDict::new(py);
        for (k, f) in problem.free.iter().enumerate() {
            let name = &self.model.params[f.param].name;
            values.set_item(name, best.values[k])?;
            errors.set_item(name, uncertainty.standard_errors[k])?;
        }
        out.set_item("values", values)?;
        out.set_item("standard_errors", errors)?;
        out.set_item("ssr", best.ssr)?;
        out.set_item("converged", best.converged)?;
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!(
            "<havoc.Model {}: {} DOFs, outputs {}>",
            self.model.name,
            self.eqs.dofs.len(),
            self.model.output_list()
        )
    }
}

/// wh(f) -> numpy.ndarray: the ISO 5349-1 Wh frequency weighting's factor at each f (Hz).
#[pyfunction]
fn wh<'py>(py: Python<'py>, f: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let f = frequencies(f)?;
    Ok(f.iter()
        .map(|&x| havoc_core::wh::factor(x))
        .collect::<Vec<_>>()
        .into_pyarray(py))
}

/// Tasks [(a_hv in m/s^2, hours)], each checked as `havoc exposure --task` checks it.
fn tasks_of(tasks: Vec<(f64, f64)>) -> PyResult<Vec<havoc::exposure::Task>> {
    if tasks.is_empty() {
        return Err(PyValueError::new_err("tasks: at least one (a_hv, hours)"));
    }
    let mut out = Vec::new();
    for (a, h) in tasks {
        if !(a.is_finite() && a >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "--task {a}:{h}h: the vibration total value must be a finite number >= 0 m/s^2"
            )));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(PyValueError::new_err(format!(
                "--task {a}:{h}h: the duration must be a positive number of hours"
            )));
        }
        out.push(havoc::exposure::Task::total(a, h));
    }
    havoc::exposure::check_day(&out).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(out)
}

/// a8(tasks) -> float: the daily exposure A(8) (m/s^2) of tasks [(a_hv in m/s^2, hours)],
/// sqrt(sum a_i^2 T_i / 8 h), as `havoc exposure --task`.
#[pyfunction]
fn a8(tasks: Vec<(f64, f64)>) -> PyResult<f64> {
    Ok(havoc::exposure::a8(&tasks_of(tasks)?))
}

/// vibration_total(axes) -> float: a_hv = sqrt(ax^2 + ay^2 + az^2) (ISO 5349-1).
#[pyfunction]
fn vibration_total(axes: Vec<f64>) -> PyResult<f64> {
    if axes.is_empty() || axes.len() > 3 || axes.iter().any(|a| !(a.is_finite() && *a >= 0.0)) {
        return Err(PyValueError::new_err(
            "axes: one to three weighted accelerations, each finite and >= 0",
        ));
    }
    Ok(havoc::exposure::vibration_total(&axes))
}

/// hours_to(tasks, value) -> float: hours of the tasks' mix that reach an A(8) of `value`
/// (2.5 the EU action value, 5 the limit value).
#[pyfunction]
fn hours_to(tasks: Vec<(f64, f64)>, value: f64) -> PyResult<f64> {
    if !(value.is_finite() && value > 0.0) {
        return Err(PyValueError::new_err(format!(
            "value: {value} is not an A(8) to reach (a positive number of m/s^2)"
        )));
    }
    Ok(havoc::exposure::hours_to(&tasks_of(tasks)?, value))
}

/// instruction_set() -> str: the SIMD instruction set the batched solver uses on this CPU.
#[pyfunction]
fn instruction_set() -> &'static str {
    havoc_core::lanes::instruction_set()
}

/// The module.
#[pymodule]
fn _havoc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ModelError", m.py().get_type::<ModelError>())?;
    m.add_class::<Model>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(loads, m)?)?;
    m.add_function(wrap_pyfunction!(wh, m)?)?;
    m.add_function(wrap_pyfunction!(a8, m)?)?;
    m.add_function(wrap_pyfunction!(vibration_total, m)?)?;
    m.add_function(wrap_pyfunction!(hours_to, m)?)?;
    m.add_function(wrap_pyfunction!(instruction_set, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
