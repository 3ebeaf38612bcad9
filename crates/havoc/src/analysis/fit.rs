//! Identification of a model's parameters from measured frequency responses.
//!
//! Each data set is a file of measured ratios Q̂(f) (outputs, DOF motions,
//! impedance or apparent mass) at its own conditions (the model's other
//! parameters) and weight w. With the model's Q(f; p), the residuals are, by
//! [`ResidualKind`]:
//!
//! - **log** (default): rₘ = √w (ln|Q| − ln|Q̂|)/σₗ and, where a phase is given,
//!   r_φ = √w wrap(arg Q − arg Q̂)/σ_φ: the real and imaginary parts of
//!   ln Q − ln Q̂. σₗ = sd(|Q̂|)/|Q̂| and σ_φ = sd(phase) in rad where the data give
//!   standard deviations, else 1;
//! - **complex**: r = √w (Q − Q̂)/s, its real and imaginary parts, with s = sd(|Q̂|)
//!   where given, else |Q̂| (relative error).
//!
//! The cost is SSR = Σ r². It is minimised by Levenberg–Marquardt (the
//! `levenberg-marquardt` crate, a port of MINPACK's lmder) over ℓ = ln p for
//! parameters that cannot be negative (p itself otherwise), with the analytic
//! Jacobian: d ln Q/dp = (dQ/dp)/Q from [`crate::sensitivity`]. Bounds are kept by
//! MINUIT's transformations (F. James and M. Roos, "Minuit — a system for function
//! minimization and analysis of the parameter errors and correlations", Comput.
//! Phys. Commun. 10 (1975) 343–367): ℓ = a + (b − a)(sin u + 1)/2 between two bounds,
//! ℓ = a − 1 + √(u² + 1) above one, and u itself without.
//!
//! Uncertainties are the linearised covariance σ² (JᵀJ)⁻¹ of ℓ at the optimum, with
//! σ² = 1 where every residual is scaled by a measured standard deviation and
//! SSR/(m − n) otherwise; J is taken by a singular value decomposition with its
//! columns scaled to unit norm, and a direction whose singular value is below
//! √ε (1.5e-8) of the largest changes the cost by less than rounding: the
//! parameters along it are reported as not determined, with the combination.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn};
use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;

mod target;
pub use target::{rounding_tolerance, Measured, Target, TargetKind};

use crate::sensitivity::{OutputSensitivity, SymbolicDerivatives};
use havoc_model::model::Validity;
use havoc_model::Equations;

/// The quantity a series of data measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// A declared output (by index).
    Output(usize),
    /// A DOF's motion over the input's (by index).
    Dof(usize),
    /// The driving-point impedance F/V (N·s/m).
    Impedance,
    /// The driving-point apparent mass F/A (kg).
    ApparentMass,
}

impl Quantity {
    /// Its value at ω (rad/s) from a solved sensitivity.
    pub fn value(self, s: &OutputSensitivity, omega: f64) -> Complex64 {
        match self {
            Quantity::Output(o) => s.outputs[o],
            Quantity::Dof(i) => s.dofs[i],
            Quantity::Impedance => s.input_force / Complex64::new(0.0, omega),
            Quantity::ApparentMass => s.input_force / Complex64::new(-omega * omega, 0.0),
        }
    }

    /// dQ/dp for the k-th parameter of the sensitivity's set.
    fn derivative(self, s: &OutputSensitivity, k: usize, omega: f64) -> Complex64 {
        match self {
            Quantity::Output(o) => s.d_outputs[k][o],
            Quantity::Dof(i) => s.d_dofs[k][i],
            Quantity::Impedance => s.d_input_force[k] / Complex64::new(0.0, omega),
            Quantity::ApparentMass => s.d_input_force[k] / Complex64::new(-omega * omega, 0.0),
        }
    }
}

/// One measured curve of a data set.
#[derive(Clone, Debug)]
pub struct Series {
    /// Its name (the column prefix).
    pub name: String,
    /// What it measures.
    pub quantity: Quantity,
    /// The measured values at the set's frequencies (a magnitude alone is a
    /// positive real value with `has_phase` false).
    pub values: Vec<Complex64>,
    /// Whether the phase was measured.
    pub has_phase: bool,
    /// Standard deviations of the magnitudes, if given.
    pub mag_sd: Option<Vec<f64>>,
    /// Standard deviations of the phases (rad), if given.
    pub phase_sd: Option<Vec<f64>>,
}

/// One file of data: frequencies, curves, the conditions they were measured at.
#[derive(Clone, Debug)]
pub struct Dataset {
    /// Its label (the file's path).
    pub label: String,
    /// Frequencies in Hz, increasing.
    pub freqs: Vec<f64>,
    /// The curves.
    pub series: Vec<Series>,
    /// Every parameter's value (SI) for this set; the free ones are replaced by the fit's.
    pub values: Vec<f64>,
    /// Its weight (the residuals are scaled by its square root).
    pub weight: f64,
}

impl Dataset {
    /// Whether every residual of the set is scaled by a measured standard deviation.
    fn fully_weighted(&self, kind: ResidualKind) -> bool {
        self.series.iter().all(|s| match kind {
            ResidualKind::Complex => s.mag_sd.is_some(),
            ResidualKind::Log => s.mag_sd.is_some() && (!s.has_phase || s.phase_sd.is_some()),
        })
    }

    /// The number of residuals the set gives.
    fn residual_count(&self, kind: ResidualKind) -> usize {
        let points = self.freqs.len();
        self.series
            .iter()
            .map(|s| match kind {
                ResidualKind::Complex => 2 * points,
                ResidualKind::Log => points * (1 + usize::from(s.has_phase)),
            })
            .sum()
    }
}

/// How model and data are compared.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ResidualKind {
    /// Log-magnitude and phase (the module's formula).
    #[default]
    Log,
    /// Real and imaginary parts, relative to the measured magnitude.
    Complex,
}

/// A free parameter: its index, bounds (SI, possibly infinite) and space.
#[derive(Clone, Debug)]
pub struct Free {
    /// The parameter's index in the model.
    pub param: usize,
    /// Lower bound (SI; −∞ for none).
    pub lo: f64,
    /// Upper bound (SI; +∞ for none).
    pub hi: f64,
    /// Fitted as ln p (for quantities that cannot be negative and start above 0).
    pub log: bool,
}

impl Free {
    /// The bounds in the fitted variable ℓ.
    fn ell_bounds(&self) -> (f64, f64) {
        if self.log {
            let a = if self.lo > 0.0 {
                self.lo.ln()
            } else {
                f64::NEG_INFINITY
            };
            (a, self.hi.ln())
        } else {
            (self.lo, self.hi)
        }
    }

    fn ell_of(&self, p: f64) -> f64 {
        if self.log {
            p.ln()
        } else {
            p
        }
    }

    fn p_of(&self, ell: f64) -> f64 {
        if self.log {
            ell.exp()
        } else {
            ell
        }
    }

    /// ℓ(u) and dℓ/du (MINUIT's transformations).
    fn ell_of_u(&self, u: f64) -> (f64, f64) {
        let (a, b) = self.ell_bounds();
        match (a.is_finite(), b.is_finite()) {
            (true, true) => (a + (b - a) * (u.sin() + 1.0) / 2.0, (b - a) * u.cos() / 2.0),
            (true, false) => {
                let r = (u * u + 1.0).sqrt();
                (a - 1.0 + r, u / r)
            }
            (false, true) => {
                let r = (u * u + 1.0).sqrt();
                (b + 1.0 - r, -u / r)
            }
            (false, false) => (u, 1.0),
        }
    }

    /// u(ℓ), a start a hair inside a bound so that the transformation's slope is not 0.
    fn u_of_ell(&self, ell: f64) -> f64 {
        let (a, b) = self.ell_bounds();
        match (a.is_finite(), b.is_finite()) {
            (true, true) => {
                let s = (2.0 * (ell - a) / (b - a) - 1.0).clamp(-1.0 + 1e-6, 1.0 - 1e-6);
                s.asin()
            }
            (true, false) => (((ell - a + 1.0).max(1.0 + 1e-6)).powi(2) - 1.0).sqrt(),
            (false, true) => -(((b + 1.0 - ell).max(1.0 + 1e-6)).powi(2) - 1.0).sqrt(),
            (false, false) => ell,
        }
    }

    /// Whether a value lies at one of the bounds (within 1e-6 of the range in ℓ, or of ℓ).
    pub fn at_bound(&self, p: f64) -> bool {
        let (a, b) = self.ell_bounds();
        let ell = self.ell_of(p);
        let tol = if a.is_finite() && b.is_finite() {
            1e-6 * (b - a)
        } else {
            1e-6 * ell.abs().max(1.0)
        };
        (a.is_finite() && ell - a <= tol) || (b.is_finite() && b - ell <= tol)
    }

    /// The range a space-filling design of starts covers in ℓ: the bounds, or a decade
    /// either side of `p` (±max(|p|, 1) for a parameter fitted as itself) where one is
    /// missing.
    fn design_range(&self, p: f64) -> (f64, f64) {
        let (a, b) = self.ell_bounds();
        let ell = self.ell_of(p);
        let spread = if self.log {
            std::f64::consts::LN_10
        } else {
            p.abs().max(1.0)
        };
        (
            if a.is_finite() { a } else { ell - spread },
            if b.is_finite() { b } else { ell + spread },
        )
    }
}

/// A fitting problem: the equations, the data and the free parameters.
pub struct Problem<'a> {
    eqs: &'a Equations,
    derivatives: SymbolicDerivatives,
    no_derivatives: SymbolicDerivatives,
    /// The data sets.
    pub data: Vec<Dataset>,
    /// The free parameters.
    pub free: Vec<Free>,
    /// How model and data are compared.
    pub kind: ResidualKind,
    /// Scalar targets, one residual each after the data's.
    pub targets: Vec<Target>,
    prepared: Vec<target::Prepared>,
    validity: Validity,
}

/// Why an evaluation or a fit failed.
#[derive(Clone, Debug, PartialEq)]
pub struct FitError(pub String);

impl std::fmt::Display for FitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Residuals (and their Jacobian with respect to ℓ) at one parameter set.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// The residuals, data set by data set.
    pub residuals: Vec<f64>,
    /// dr/dℓ (residuals × free parameters), when asked for.
    pub jacobian: Option<DMatrix<f64>>,
}

fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let w = (a + std::f64::consts::PI).rem_euclid(two_pi) - std::f64::consts::PI;
    if w.is_finite() {
        w
    } else {
        a
    }
}

impl<'a> Problem<'a> {
    /// A problem over `data` with `free` parameters; `validity` is the model's
    /// [`havoc_model::Model::validity`].
    pub fn new(
        eqs: &'a Equations,
        validity: Validity,
        data: Vec<Dataset>,
        free: Vec<Free>,
        kind: ResidualKind,
    ) -> Problem<'a> {
        let indices: Vec<usize> = free.iter().map(|f| f.param).collect();
        Problem {
            eqs,
            derivatives: SymbolicDerivatives::new(eqs, &indices),
            no_derivatives: SymbolicDerivatives::new(eqs, &[]),
            data,
            free,
            kind,
            targets: Vec::new(),
            prepared: Vec::new(),
            validity,
        }
    }

    /// The problem with scalar targets besides its data.
    pub fn with_targets(mut self, targets: Vec<Target>) -> Problem<'a> {
        let indices: Vec<usize> = self.free.iter().map(|f| f.param).collect();
        self.prepared = targets
            .iter()
            .map(|t| target::Prepared::new(self.eqs, t, &indices))
            .collect();
        self.targets = targets;
        self
    }

    /// The target values (RMS or reduction %) at the free values `p`.
    pub fn target_values(&self, p: &[f64]) -> Result<Vec<f64>, FitError> {
        self.targets
            .iter()
            .zip(&self.prepared)
            .map(|(t, prepared)| {
                prepared
                    .value(self.eqs, &self.target_parameters(t, p))
                    .map(|v| v.0)
                    .map_err(FitError)
            })
            .collect()
    }

    fn target_parameters(&self, t: &Target, p: &[f64]) -> Vec<f64> {
        let mut values = t.values.clone();
        for (f, &v) in self.free.iter().zip(p) {
            values[f.param] = v;
        }
        values
    }

    /// The total number of residuals.
    pub fn residual_count(&self) -> usize {
        self.data
            .iter()
            .map(|d| d.residual_count(self.kind))
            .sum::<usize>()
            + self.targets.len()
    }

    /// Whether every residual is scaled by a measured standard deviation (σ² = 1); a
    /// target's tolerance counts as one.
    pub fn fully_weighted(&self) -> bool {
        self.data.iter().all(|d| d.fully_weighted(self.kind))
    }

    /// The parameter values of data set `d` with the free ones at `p`.
    pub fn values_of(&self, d: usize, p: &[f64]) -> Vec<f64> {
        let mut values = self.data[d].values.clone();
        for (f, &v) in self.free.iter().zip(p) {
            values[f.param] = v;
        }
        values
    }

    /// The model's value of every series of data set `d` at the free values `p`:
    /// `[series][frequency]`.
    pub fn model_curves(&self, d: usize, p: &[f64]) -> Result<Vec<Vec<Complex64>>, FitError> {
        let set = &self.data[d];
        let evaluated = self
            .no_derivatives
            .evaluate(self.eqs, &self.values_of(d, p));
        let mut curves = vec![Vec::with_capacity(set.freqs.len()); set.series.len()];
        let omegas: Vec<f64> = set
            .freqs
            .iter()
            .map(|f| 2.0 * std::f64::consts::PI * f)
            .collect();
        let mut first_singular = None;
        evaluated.each_at(&omegas, |i, s| match s {
            Some(s) if first_singular.is_none() => {
                for (c, series) in curves.iter_mut().zip(&set.series) {
                    c.push(series.quantity.value(&s, omegas[i]));
                }
            }
            _ => {
                first_singular.get_or_insert(i);
            }
        });
        match first_singular {
            Some(i) => Err(singular(set, set.freqs[i])),
            None => Ok(curves),
        }
    }

    /// The residuals at the free values `p` (SI), with dr/dℓ if `jacobian`.
    pub fn evaluate(&self, p: &[f64], jacobian: bool) -> Result<Evaluation, FitError> {
        let n = self.free.len();
        let m = self.residual_count();
        let mut residuals = Vec::with_capacity(m);
        let mut jac = jacobian.then(|| DMatrix::zeros(m, n));
        // dp/dℓ: p for a parameter fitted in logs.
        let scale: Vec<f64> = self
            .free
            .iter()
            .zip(p)
            .map(|(f, &v)| if f.log { v } else { 1.0 })
            .collect();
        for (d, set) in self.data.iter().enumerate() {
            let values = self.values_of(d, p);
            if !self.validity.holds(&values) {
                return Err(FitError(format!(
                    "{}: the parameters leave the model's valid range",
                    set.label
                )));
            }
            let sd = if jacobian {
                &self.derivatives
            } else {
                &self.no_derivatives
            };
            let evaluated = sd.evaluate(self.eqs, &values);
            let root_w = set.weight.sqrt();
            let omegas: Vec<f64> = set
                .freqs
                .iter()
                .map(|f| 2.0 * std::f64::consts::PI * f)
                .collect();
            let mut solved: Vec<OutputSensitivity> = Vec::with_capacity(omegas.len());
            let mut first_singular = None;
            evaluated.each_at(&omegas, |i, s| match s {
                Some(s) if first_singular.is_none() => solved.push(s),
                _ => {
                    first_singular.get_or_insert(i);
                }
            });
            if let Some(i) = first_singular {
                return Err(singular(set, set.freqs[i]));
            }
            for series in &set.series {
                for (i, (&f, s)) in set.freqs.iter().zip(&solved).enumerate() {
                    let omega = 2.0 * std::f64::consts::PI * f;
                    let q = series.quantity.value(s, omega);
                    let measured = series.values[i];
                    let row = residuals.len();
                    match self.kind {
                        ResidualKind::Log => {
                            if q.norm() == 0.0 || !q.norm().is_finite() {
                                return Err(FitError(format!(
                                    "{}: the model's {} is {} at {f} Hz, which has no logarithm",
                                    set.label,
                                    series.name,
                                    q.norm()
                                )));
                            }
                            let sigma_l = series
                                .mag_sd
                                .as_ref()
                                .map_or(1.0, |sd| sd[i] / measured.norm());
                            residuals
                                .push(root_w * (q.norm().ln() - measured.norm().ln()) / sigma_l);
                            let sigma_phi = series.phase_sd.as_ref().map_or(1.0, |sd| sd[i]);
                            if series.has_phase {
                                residuals.push(
                                    root_w * wrap_angle(q.arg() - measured.arg()) / sigma_phi,
                                );
                            }
                            if let Some(j) = jac.as_mut() {
                                for k in 0..n {
                                    let dln =
                                        series.quantity.derivative(s, k, omega) / q * scale[k];
                                    j[(row, k)] = root_w * dln.re / sigma_l;
                                    if series.has_phase {
                                        j[(row + 1, k)] = root_w * dln.im / sigma_phi;
                                    }
                                }
                            }
                        }
                        ResidualKind::Complex => {
                            let s_abs = series.mag_sd.as_ref().map_or(measured.norm(), |sd| sd[i]);
                            let r = (q - measured) * (root_w / s_abs);
                            residuals.push(r.re);
                            residuals.push(r.im);
                            if let Some(j) = jac.as_mut() {
                                for k in 0..n {
                                    let dq = series.quantity.derivative(s, k, omega)
                                        * (scale[k] * root_w / s_abs);
                                    j[(row, k)] = dq.re;
                                    j[(row + 1, k)] = dq.im;
                                }
                            }
                        }
                    }
                }
            }
        }
        for (t, prepared) in self.targets.iter().zip(&self.prepared) {
            let values = self.target_parameters(t, p);
            if !self.validity.holds(&values) {
                return Err(FitError(format!(
                    "target {}: the parameters leave the model's valid range",
                    t.label
                )));
            }
            let (y, dy) = prepared.value(self.eqs, &values).map_err(FitError)?;
            let row = residuals.len();
            residuals.push((y - t.value) / t.tolerance);
            if let Some(j) = jac.as_mut() {
                for k in 0..n {
                    j[(row, k)] = dy[k] * scale[k] / t.tolerance;
                }
            }
        }
        if residuals.iter().any(|r| !r.is_finite()) {
            return Err(FitError("a residual is not finite".into()));
        }
        Ok(Evaluation {
            residuals,
            jacobian: jac,
        })
    }

    /// The first data set at whose conditions the model at `p` is unstable, as a message.
    pub fn instability(&self, p: &[f64]) -> Option<String> {
        if self.eqs.n() > crate::modal::STABILITY_CHECK_MAX_DOFS {
            return None;
        }
        let conditions = self
            .data
            .iter()
            .enumerate()
            .map(|(d, set)| (set.label.clone(), self.values_of(d, p)))
            .chain(
                self.targets
                    .iter()
                    .map(|t| (format!("target {}", t.label), self.target_parameters(t, p))),
            );
        for (label, values) in conditions {
            let sys = self.eqs.evaluate(&values);
            match crate::modal::instability(&sys, &self.eqs.massless) {
                Ok(None) => {}
                Ok(Some(u)) => {
                    return Some(format!(
                        "{label}: the model is unstable there (a free motion grows at {:.4} 1/s)",
                        u.growth_rate
                    ))
                }
                Err(e) => return Some(format!("{label}: {e}")),
            }
        }
        None
    }

    /// The cost at `values` without a descent: a [`LocalFit`] that stays where it is, its
    /// termination [`NOT_FITTED`].
    pub fn evaluate_at(&self, values: &[f64]) -> Result<LocalFit, FitError> {
        if let Some(why) = self.instability(values) {
            return Err(FitError(why));
        }
        let e = self.evaluate(values, false)?;
        Ok(LocalFit {
            values: values.to_vec(),
            ssr: e.residuals.iter().map(|r| r * r).sum(),
            evaluations: 1,
            converged: false,
            termination: NOT_FITTED.into(),
        })
    }

    /// One Levenberg–Marquardt descent from `start` (SI values of the free parameters).
    pub fn fit_from(&self, start: &[f64]) -> Result<LocalFit, FitError> {
        if let Some(why) = self.instability(start) {
            return Err(FitError(why));
        }
        // The start must be solvable: a failure there is the start's, not the method's.
        self.evaluate(start, false)?;
        let u0: Vec<f64> = self
            .free
            .iter()
            .zip(start)
            .map(|(f, &p)| f.u_of_ell(f.ell_of(p)))
            .collect();
        let local = Local {
            problem: self,
            u: DVector::from_vec(u0),
        };
        let (done, report) = LevenbergMarquardt::new()
            .with_ftol(1e-12)
            .with_xtol(1e-12)
            .with_gtol(1e-12)
            .with_patience(50)
            // Steps of about one unit of ℓ (a factor e in a parameter) at first, not MINPACK's
            // 100, which in logs reaches 1e-300 before it learns the scale.
            .with_stepbound(1.0)
            .minimize(local);
        let values = done.values();
        let evaluation = self.evaluate(&values, false)?;
        if let Some(why) = self.instability(&values) {
            return Err(FitError(format!("the fit ended where {why}")));
        }
        let ssr = evaluation.residuals.iter().map(|r| r * r).sum();
        Ok(LocalFit {
            values,
            ssr,
            evaluations: report.number_of_evaluations,
            converged: report.termination.was_successful(),
            termination: format!("{:?}", report.termination),
        })
    }
}

fn singular(set: &Dataset, f: f64) -> FitError {
    FitError(format!(
        "{}: the model cannot be solved at {f} Hz (its dynamic stiffness is singular)",
        set.label
    ))
}

/// The residual norm given for a step the model cannot be evaluated at.
const REJECTED: f64 = 1e100;

/// The least-squares problem in the transformed variables u, as the optimiser sees it.
struct Local<'p, 'a> {
    problem: &'p Problem<'a>,
    u: DVector<f64>,
}

impl Local<'_, '_> {
    fn values(&self) -> Vec<f64> {
        self.problem
            .free
            .iter()
            .zip(self.u.iter())
            .map(|(f, &u)| f.p_of(f.ell_of_u(u).0))
            .collect()
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Local<'_, '_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, u: &DVector<f64>) {
        self.u.copy_from(u);
    }

    fn params(&self) -> DVector<f64> {
        self.u.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        match self.problem.evaluate(&self.values(), false) {
            Ok(e) => Some(DVector::from_vec(e.residuals)),
            // A trial step that leaves the solvable or valid region (the start was checked):
            // a cost far above any reachable one makes the optimiser reject it and shorten
            // its step, instead of ending the descent.
            Err(_) => {
                let m = self.problem.residual_count();
                Some(DVector::from_element(
                    m,
                    REJECTED / (m.max(1) as f64).sqrt(),
                ))
            }
        }
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        // Asked for at accepted points only, which were evaluated: a failure ends the descent.
        let e = self.problem.evaluate(&self.values(), true).ok()?;
        let mut j = e.jacobian?;
        for (k, (f, &u)) in self.problem.free.iter().zip(self.u.iter()).enumerate() {
            let slope = f.ell_of_u(u).1;
            j.column_mut(k).scale_mut(slope);
        }
        Some(j)
    }
}

/// The end of one local descent.
#[derive(Clone, Debug)]
pub struct LocalFit {
    /// The free parameters' values (SI).
    pub values: Vec<f64>,
    /// Σ r² there.
    pub ssr: f64,
    /// Residual evaluations used.
    pub evaluations: usize,
    /// Whether the optimiser's convergence test passed.
    pub converged: bool,
    /// The optimiser's reason for stopping.
    pub termination: String,
}

/// The termination of a [`LocalFit`] made by [`Problem::evaluate_at`].
pub const NOT_FITTED: &str = "evaluated at the start, not fitted";

/// `count` starts for a multi-start fit: the given values first, then a Latin
/// hypercube over each free parameter's [`Free`] design range (in ℓ),
/// deterministic in `seed`.
pub fn starts(free: &[Free], given: &[f64], count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let extra = count.saturating_sub(1);
    // One permutation of the strata per parameter.
    let strata: Vec<Vec<usize>> = free
        .iter()
        .map(|_| {
            let mut s: Vec<usize> = (0..extra).collect();
            for i in (1..s.len()).rev() {
                s.swap(i, rng.gen_range(0..=i));
            }
            s
        })
        .collect();
    let mut out = vec![given.to_vec()];
    for i in 0..extra {
        out.push(
            free.iter()
                .zip(given)
                .zip(&strata)
                .map(|((f, &p), s)| {
                    let (a, b) = f.design_range(p);
                    let t = (s[i] as f64 + rng.gen::<f64>()) / extra as f64;
                    f.p_of(a + (b - a) * t)
                })
                .collect(),
        );
    }
    out
}

/// Runs local fits from every start (in parallel on rayon's current pool), calling
/// `tick` after each.
pub fn multistart(
    problem: &Problem,
    starts: &[Vec<f64>],
    tick: &(dyn Fn() + Sync),
) -> Vec<Result<LocalFit, FitError>> {
    starts
        .par_iter()
        .map(|s| {
            let r = problem.fit_from(s);
            if std::env::var("FITDBG").is_ok() {
                if let Ok(f) = &r {
                    eprintln!("evals {} ssr {} {}", f.evaluations, f.ssr, f.termination);
                }
            }
            tick();
            r
        })
        .collect()
}

/// Local minima told apart by their cost: fits whose SSR agree within 1e-6 relative
/// are one minimum (a valley of equal cost along an undetermined combination is one).
#[derive(Clone, Debug)]
pub struct Minimum {
    /// Its SSR.
    pub ssr: f64,
    /// How many starts ended there.
    pub count: usize,
    /// The values of the first start that ended there.
    pub values: Vec<f64>,
}

/// Groups successful fits into minima, best first.
pub fn minima(fits: &[&LocalFit]) -> Vec<Minimum> {
    let mut sorted: Vec<&LocalFit> = fits.to_vec();
    sorted.sort_by(|a, b| a.ssr.total_cmp(&b.ssr));
    let mut out: Vec<Minimum> = Vec::new();
    for f in sorted {
        match out.last_mut() {
            Some(m) if same_cost(m.ssr, f.ssr) => m.count += 1,
            _ => out.push(Minimum {
                ssr: f.ssr,
                count: 1,
                values: f.values.clone(),
            }),
        }
    }
    out
}

/// Whether two costs are the same minimum's.
pub fn same_cost(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * a.abs().max(b.abs()) + 1e-300
}

/// The uncertainty of a fit at its optimum.
#[derive(Clone, Debug)]
pub struct Uncertainty {
    /// σ² of the residuals (1 where the data give standard deviations).
    pub sigma2: f64,
    /// Whether σ² came from the data's standard deviations (else from the residuals).
    pub sigma_from_data: bool,
    /// Standard error of each free parameter (SI, linearised: p·se(ln p) for a
    /// parameter fitted in logs); `None` where the data cannot determine it.
    pub standard_errors: Vec<Option<f64>>,
    /// 95 % interval of each (normal approximation in ℓ, so asymmetric for logs).
    pub intervals: Vec<Option<(f64, f64)>>,
    /// Correlation matrix of ℓ (NaN for undetermined parameters).
    pub correlation: Vec<Vec<f64>>,
    /// The directions in ℓ along which the fit does not change (the data cannot
    /// determine the parameters along them): a unit vector of coefficients per free
    /// parameter, components under 1e-3 set to 0.
    pub undetermined: Vec<Vec<f64>>,
    /// Largest over smallest singular value of the column-scaled Jacobian.
    pub condition: f64,
}

/// Relative singular value below which a direction is not determined (√ε).
pub const UNDETERMINED: f64 = 1.4901161193847656e-8;

/// The 97.5 % point of the standard normal distribution.
const Z_975: f64 = 1.959963984540054;

/// The linearised uncertainty of the free parameters at `values`.
pub fn uncertainty(problem: &Problem, values: &[f64]) -> Result<Uncertainty, FitError> {
    let e = problem.evaluate(values, true)?;
    let j = e.jacobian.unwrap_or_else(|| DMatrix::zeros(0, 0));
    let (m, n) = j.shape();
    let ssr: f64 = e.residuals.iter().map(|r| r * r).sum();
    let sigma_from_data = problem.fully_weighted();
    let sigma2 = if sigma_from_data {
        1.0
    } else if m > n {
        ssr / (m - n) as f64
    } else {
        f64::NAN
    };
    let norms: Vec<f64> = (0..n).map(|k| j.column(k).norm()).collect();
    let mut scaled = j.clone();
    for (k, &c) in norms.iter().enumerate() {
        if c > 0.0 {
            scaled.column_mut(k).scale_mut(1.0 / c);
        }
    }
    // A wide Jacobian (fewer residuals than parameters, as with a few scalar targets) is
    // padded with zero rows, so that its null space shows as zero singular values.
    if m < n {
        scaled = scaled.resize_vertically(n, 0.0);
    }
    let svd = scaled.svd(false, true);
    let v_t = svd
        .v_t
        .ok_or_else(|| FitError("the SVD did not converge".into()))?;
    let s = &svd.singular_values;
    let s_max = s.iter().copied().fold(0.0, f64::max);
    let s_min = s.iter().copied().fold(f64::INFINITY, f64::min);
    let mut undetermined = Vec::new();
    let mut involved = vec![false; n];
    // Covariance of the scaled variables over the determined directions.
    let mut cov = DMatrix::<f64>::zeros(n, n);
    for (i, &si) in s.iter().enumerate() {
        let v = v_t.row(i);
        if si <= UNDETERMINED * s_max || si == 0.0 {
            // Back from the scaled variables to ℓ, as a unit vector.
            let mut comb: Vec<f64> = v
                .iter()
                .zip(&norms)
                .map(|(&c, &d)| if d > 0.0 { c / d } else { c })
                .collect();
            let length = comb.iter().map(|c| c * c).sum::<f64>().sqrt();
            comb.iter_mut().for_each(|c| *c /= length);
            for (k, c) in comb.iter_mut().enumerate() {
                if c.abs() < 1e-3 {
                    *c = 0.0;
                } else {
                    involved[k] = true;
                }
            }
            undetermined.push(comb);
        } else {
            cov += v.transpose() * v / (si * si);
        }
    }
    let mut standard_errors = vec![None; n];
    let mut intervals = vec![None; n];
    let mut se_ell = vec![f64::NAN; n];
    for k in 0..n {
        if involved[k] || norms[k] == 0.0 {
            continue;
        }
        let se = (sigma2 * cov[(k, k)]).sqrt() / norms[k];
        if !se.is_finite() {
            continue;
        }
        se_ell[k] = se;
        let f = &problem.free[k];
        let ell = f.ell_of(values[k]);
        standard_errors[k] = Some(if f.log { values[k] * se } else { se });
        intervals[k] = Some((f.p_of(ell - Z_975 * se), f.p_of(ell + Z_975 * se)));
    }
    let correlation = (0..n)
        .map(|a| {
            (0..n)
                .map(|b| {
                    if se_ell[a].is_finite() && se_ell[b].is_finite() {
                        (cov[(a, b)] / (cov[(a, a)] * cov[(b, b)]).sqrt()).clamp(-1.0, 1.0)
                    } else {
                        f64::NAN
                    }
                })
                .collect()
        })
        .collect();
    Ok(Uncertainty {
        sigma2,
        sigma_from_data,
        standard_errors,
        intervals,
        correlation,
        undetermined,
        condition: if s_min > 0.0 {
            s_max / s_min
        } else {
            f64::INFINITY
        },
    })
}

/// Goodness of fit of one data set.
#[derive(Clone, Debug)]
pub struct Goodness {
    /// √(Σ r² / m) over the set's residuals.
    pub rms_residual: f64,
    /// 1 − SSR/SST, SST the data's scatter about each curve's mean in the
    /// residuals' own terms (ln|Q̂| and phase, or real and imaginary parts).
    pub r_squared: f64,
    /// The set's number of residuals.
    pub residuals: usize,
}

/// Goodness of fit of every data set at `values`.
pub fn goodness(problem: &Problem, values: &[f64]) -> Result<Vec<Goodness>, FitError> {
    let e = problem.evaluate(values, false)?;
    let mut out = Vec::new();
    let mut at = 0;
    for set in &problem.data {
        let count = set.residual_count(problem.kind);
        let r = &e.residuals[at..at + count];
        at += count;
        let ssr: f64 = r.iter().map(|x| x * x).sum();
        let root_w = set.weight.sqrt();
        let mut sst = 0.0;
        for s in &set.series {
            // The data in the residuals' terms, by component.
            let mut groups: Vec<Vec<f64>> = Vec::new();
            match problem.kind {
                ResidualKind::Log => {
                    groups.push(
                        s.values
                            .iter()
                            .enumerate()
                            .map(|(i, z)| {
                                let sigma = s.mag_sd.as_ref().map_or(1.0, |sd| sd[i] / z.norm());
                                root_w * z.norm().ln() / sigma
                            })
                            .collect(),
                    );
                    if s.has_phase {
                        groups.push(
                            s.values
                                .iter()
                                .enumerate()
                                .map(|(i, z)| {
                                    let sigma = s.phase_sd.as_ref().map_or(1.0, |sd| sd[i]);
                                    root_w * z.arg() / sigma
                                })
                                .collect(),
                        );
                    }
                }
                ResidualKind::Complex => {
                    let scaled: Vec<Complex64> = s
                        .values
                        .iter()
                        .enumerate()
                        .map(|(i, z)| {
                            let sd = s.mag_sd.as_ref().map_or(z.norm(), |sd| sd[i]);
                            z * (root_w / sd)
                        })
                        .collect();
                    groups.push(scaled.iter().map(|z| z.re).collect());
                    groups.push(scaled.iter().map(|z| z.im).collect());
                }
            }
            for g in groups {
                let mean = g.iter().sum::<f64>() / g.len() as f64;
                sst += g.iter().map(|y| (y - mean).powi(2)).sum::<f64>();
            }
        }
        out.push(Goodness {
            rms_residual: (ssr / count as f64).sqrt(),
            r_squared: if sst > 0.0 { 1.0 - ssr / sst } else { f64::NAN },
            residuals: count,
        });
    }
    Ok(out)
}
