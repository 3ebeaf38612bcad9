//! Dynamic vibration absorber tuning.
//!
//! The start is Den Hartog's classical tuning on the mode the absorber sits
//! on (the mode of the model without the absorber with the largest motion at
//! the attachment, its modal mass there giving the mass ratio μ). A BFGS
//! search over the logarithms of the absorber's natural frequency sqrt(k/m) and
//! damping ratio (and mass, up to a budget; in these coordinates the mass does
//! not detune the absorber) then minimises the real objective with analytic
//! gradients ([`crate::sensitivity`]), the frequency within a given range if one
//! is given ([`Limits`]). A peak objective is approached through
//! p-norms of |T| over the band with growing p (smooth, so gradients apply),
//! then measured exactly.
//!
//! Den Hartog's tuning targets the peak of one mode; for a band objective it
//! can be a poor start, from which a local search runs to a worse local
//! minimum (for a stiffness, the rigid limit). So the search also starts from
//! the model's own values and from the best point of a coarse scan of
//! absorber frequency and damping ratio, stays within two decades of Den
//! Hartog's frequency and four of his damping ratio, and the best exactly
//! measured end point wins. With a mass budget the searches with the mass fixed
//! at the budget and at fractions of it run first, and the joint search starts
//! from the best of them, so the result is never worse than those.

use havoc_model::expr::Expr;
use havoc_model::model::{Coupling, Point};
use havoc_model::{Equations, Model};
use rayon::prelude::*;

use crate::sensitivity::{self, SymbolicDerivatives};
use crate::solver::Solver;
use crate::sweep::Grid;
use havoc_core::SolveError;

/// What to minimise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Band RMS of |T|.
    Rms,
    /// Largest |T| in the band.
    Peak,
}

/// An objective: a kind, an output and a band (Hz).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Objective {
    /// RMS or peak.
    pub kind: Kind,
    /// Output index.
    pub output: usize,
    /// Band start (Hz).
    pub f1: f64,
    /// Band end (Hz).
    pub f2: f64,
}

/// A tuning problem that cannot be set up: the objective or the absorber does not fit the
/// model.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TuningError {
    /// The model has no output of that name.
    #[error("no output `{output}`; the outputs are {outputs}")]
    NoOutput {
        /// The name asked for.
        output: String,
        /// The model's outputs, listed.
        outputs: String,
    },
    /// The band is empty, reversed or reaches 0 Hz.
    #[error("the band must satisfy 0 < F1 < F2")]
    Band,
    /// The model has no element of that name.
    #[error("model `{model}` has no element `{element}`; its elements are {elements}")]
    NoElement {
        /// The model.
        model: String,
        /// The name asked for.
        element: String,
        /// Its elements, listed.
        elements: String,
    },
    /// The element does not join two point masses.
    #[error("the absorber link must join two masses")]
    NotBetweenMasses,
    /// Both ends of the element are held by other elements too.
    #[error("neither end is held by this link alone, so there is no absorber mass")]
    NoAbsorberMass,
    /// The absorber's mass, stiffness or damping is not a parameter of its own.
    #[error("its {0} must be a parameter of its own to be tuned")]
    NotOwnParameter(&'static str),
    /// An empty or reversed range for the absorber's frequency.
    #[error("the absorber's frequency range must satisfy 0 < F1 <= F2 (got {f1} to {f2} Hz)")]
    FrequencyRange {
        /// Its lower end (Hz).
        f1: f64,
        /// Its upper end (Hz).
        f2: f64,
    },
    /// The attachment is the absorber itself.
    #[error("the attachment DOF is the absorber")]
    AttachedToItself,
    /// Without the absorber no mode moves the attachment.
    #[error("the model without its absorber has no vibration mode at the attachment")]
    NoModeAtAttachment,
    /// The model without the absorber has no modes.
    #[error(transparent)]
    Modes(#[from] crate::modal::ModalError),
    /// A response could not be solved.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// No point of a search could be solved.
    #[error("the search found no point where the model can be solved")]
    NothingSolved,
}

impl Objective {
    /// The objective of `kind` on the output named `output` over `f1`..`f2` Hz.
    pub fn new(
        model: &Model,
        kind: Kind,
        output: &str,
        f1: f64,
        f2: f64,
    ) -> Result<Objective, TuningError> {
        let output = model
            .outputs
            .iter()
            .position(|o| o.name == output)
            .ok_or_else(|| TuningError::NoOutput {
                output: output.to_string(),
                outputs: model.output_list(),
            })?;
        if !(f1 > 0.0 && f2 > f1 && f2.is_finite()) {
            return Err(TuningError::Band);
        }
        Ok(Objective {
            kind,
            output,
            f1,
            f2,
        })
    }
}

/// The absorber's parameters in a model.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Absorber {
    /// The absorber's mass parameter.
    pub mass: usize,
    /// Its stiffness parameter.
    pub stiffness: usize,
    /// Its damping parameter.
    pub damping: usize,
    /// The absorber's DOF.
    pub dof: usize,
    /// The DOF it is attached to.
    pub attachment: usize,
}

fn plain_param(e: Option<&Expr>) -> Option<usize> {
    match e {
        Some(Expr::Param(i)) => Some(*i),
        _ => None,
    }
}

/// Finds the absorber: a link `name` between two point masses, one of which
/// (the absorber) no other element touches, with a parameter as its stiffness,
/// damping and mass.
pub fn find_absorber(model: &Model, name: &str) -> Result<Absorber, TuningError> {
    let el = model
        .elements
        .iter()
        .find(|e| e.name == name)
        .ok_or_else(|| {
            let names: Vec<&str> = model.elements.iter().map(|e| e.name.as_str()).collect();
            TuningError::NoElement {
                model: model.name.clone(),
                element: name.to_string(),
                elements: names.join(", "),
            }
        })?;
    let Coupling::Linear(Point::Dof(a), Point::Dof(b), _) = el.coupling else {
        return Err(TuningError::NotBetweenMasses);
    };
    let touches = |d: usize| {
        model
            .elements
            .iter()
            .filter(|e| matches!(e.coupling, Coupling::Linear(p, q, _) if p == Point::Dof(d) || q == Point::Dof(d)))
            .count()
    };
    let (dof, attachment) = match (touches(a), touches(b)) {
        (_, 1) => (b, a),
        (1, _) => (a, b),
        _ => return Err(TuningError::NoAbsorberMass),
    };
    let own = TuningError::NotOwnParameter;
    Ok(Absorber {
        mass: plain_param(model.dofs[dof].mass.as_ref()).ok_or(own("mass"))?,
        stiffness: plain_param(el.k.as_ref()).ok_or(own("stiffness"))?,
        damping: plain_param(el.c.as_ref()).ok_or(own("damping"))?,
        dof,
        attachment,
    })
}

/// Den Hartog's tuning on the primary mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenHartog {
    /// The primary mode's natural frequency (Hz).
    pub primary_hz: f64,
    /// The primary's modal mass at the attachment (kg).
    pub modal_mass: f64,
    /// Mass ratio μ.
    pub mu: f64,
    /// Optimal absorber frequency (Hz), f_p/(1 + μ).
    pub absorber_hz: f64,
    /// Optimal damping ratio sqrt(3μ/(8(1+μ)³)).
    pub zeta: f64,
    /// Absorber stiffness (N/m).
    pub stiffness: f64,
    /// Absorber damping (N·s/m).
    pub damping: f64,
}

impl DenHartog {
    /// The classical formulas for an absorber of mass `m` on a primary of
    /// frequency `fp` (Hz) and modal mass `modal_mass`.
    pub fn new(fp: f64, modal_mass: f64, m: f64) -> DenHartog {
        let mu = m / modal_mass;
        let fa = fp / (1.0 + mu);
        let zeta = (3.0 * mu / (8.0 * (1.0 + mu).powi(3))).sqrt();
        let wa = 2.0 * std::f64::consts::PI * fa;
        DenHartog {
            primary_hz: fp,
            modal_mass,
            mu,
            absorber_hz: fa,
            zeta,
            stiffness: m * wa * wa,
            damping: 2.0 * zeta * m * wa,
        }
    }
}

/// Den Hartog's start: the primary mode from the model without the absorber.
pub fn den_hartog(
    eqs: &Equations,
    values: &[f64],
    abs: &Absorber,
    objective: &Objective,
) -> Result<DenHartog, TuningError> {
    let mut without = values.to_vec();
    without[abs.stiffness] = 0.0;
    without[abs.damping] = 0.0;
    let num = eqs.evaluate(&without);
    // Drop the (now free) absorber DOF.
    let keep: Vec<usize> = (0..num.n).filter(|&i| i != abs.dof).collect();
    let n = keep.len();
    let pick = |m: &havoc_model::SymSparse<f64>| m.restricted(&keep);
    let reduced = havoc_model::Evaluated {
        n,
        m: pick(&num.m),
        c: pick(&num.c),
        k: pick(&num.k),
        kb: keep.iter().map(|&i| num.kb[i]).collect(),
        cb: keep.iter().map(|&i| num.cb[i]).collect(),
        kbb: num.kbb,
        cbb: num.cbb,
        mbb: num.mbb,
        n_outputs: 0,
        term_rows: Vec::new(),
        term_offsets: Vec::new(),
        term_output: Vec::new(),
        term_order: Vec::new(),
        term_power: Vec::new(),
        drive_point: None,
        // The reduced system serves its modes only.
        force_k: vec![0.0; n + 1],
        force_c: vec![0.0; n + 1],
        force_m: vec![0.0; n + 1],
    };
    let massless: Vec<bool> = keep.iter().map(|&i| eqs.massless[i]).collect();
    let modes = crate::modal::undamped_modes(&reduced, &massless)?;
    let at = keep
        .iter()
        .position(|&i| i == abs.attachment)
        .ok_or(TuningError::AttachedToItself)?;
    let candidates: Vec<(f64, f64)> = modes
        .freqs_hz
        .iter()
        .enumerate()
        .filter(|(_, f)| **f > 1e-9)
        .map(|(k, f)| (*f, modes.shapes[(at, k)].powi(2)))
        .collect();
    let in_band: Vec<(f64, f64)> = candidates
        .iter()
        .copied()
        .filter(|(f, _)| *f >= objective.f1 && *f <= objective.f2)
        .collect();
    let pool = if in_band.is_empty() {
        &candidates
    } else {
        &in_band
    };
    let &(fp, phi2) = pool
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or(TuningError::NoModeAtAttachment)?;
    Ok(DenHartog::new(fp, 1.0 / phi2, values[abs.mass]))
}

/// What the search may vary, beyond the absorber's stiffness and damping.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Limits {
    /// Tune the mass too, up to this budget (kg).
    pub mass_max: Option<f64>,
    /// Keep the absorber's natural frequency sqrt(k/m) within this range (Hz).
    pub frequency_range: Option<(f64, f64)>,
}

/// A bound of the search that the result sits on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundHit {
    /// The absorber frequency at the low end of the allowed range.
    FrequencyLow,
    /// The absorber frequency at the high end of the allowed range.
    FrequencyHigh,
    /// The absorber damping ratio at the search's low or high end.
    Damping,
    /// The mass at its budget (the usual end: more mass, more effect).
    MassBudget,
    /// The mass at the search's low end (four decades under the budget).
    MassLow,
}

impl BoundHit {
    /// A short description.
    pub fn describe(self) -> &'static str {
        match self {
            BoundHit::FrequencyLow => "the absorber frequency is at the low end of its range",
            BoundHit::FrequencyHigh => "the absorber frequency is at the high end of its range",
            BoundHit::Damping => {
                "the damping ratio is at the search's bound (four decades around Den Hartog's)"
            }
            BoundHit::MassBudget => "the mass is at its budget",
            BoundHit::MassLow => {
                "the mass is at the search's low end (four decades under the budget)"
            }
        }
    }
}

/// Where the search ended.
#[derive(Clone, Debug)]
pub struct Tuned {
    /// Den Hartog's start.
    pub start: DenHartog,
    /// The objective at the model's own values.
    pub objective_before: f64,
    /// The objective at Den Hartog's tuning.
    pub objective_start: f64,
    /// The objective after the search.
    pub objective_after: f64,
    /// The tuned mass, stiffness and damping (SI).
    pub mass: f64,
    /// Tuned stiffness (N/m).
    pub stiffness: f64,
    /// Tuned damping (N·s/m).
    pub damping: f64,
    /// The tuned absorber's natural frequency sqrt(k/m) (Hz).
    pub absorber_hz: f64,
    /// The tuned absorber's damping ratio c/(2 sqrt(k m)).
    pub absorber_zeta: f64,
    /// Gradient evaluations used.
    pub evaluations: usize,
    /// Which start the tuned values were found from.
    pub found_from: Start,
    /// Whether a tuned value ended on a bound of the search other than the mass budget
    /// (the frequency range, or the four decades around Den Hartog's values).
    pub at_bound: bool,
    /// Every bound the result sits on, the mass budget included.
    pub bounds: Vec<BoundHit>,
}

/// The starts of the search.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// Den Hartog's classical tuning.
    DenHartog,
    /// The values the model (with its settings) has.
    Model,
    /// The best point of a coarse scan of frequency ratio and damping ratio.
    Scan,
}

impl Start {
    /// A short description.
    pub fn describe(self) -> &'static str {
        match self {
            Start::DenHartog => "Den Hartog's tuning",
            Start::Model => "the model's values",
            Start::Scan => "a scan of frequency and damping ratio",
        }
    }
}

/// Frequencies of the band's grid (1500 evenly spaced points): where [`measure`] evaluates.
pub fn band(objective: &Objective) -> Vec<f64> {
    Grid::Range {
        a: objective.f1,
        b: objective.f2,
        points: 1500,
        log: false,
    }
    .freqs()
}

/// The exact objective: RMS on the grid, or the peak refined by golden section
/// around the grid's largest value.
pub fn measure(eqs: &Equations, values: &[f64], objective: &Objective) -> Result<f64, SolveError> {
    measure_with(&mut Solver::new(eqs, values), objective)
}

/// [`measure`] with a solver already made for the parameter set: the interpreter's or a
/// compiled model's ([`havoc_core::FrequencyResponse`]).
pub fn measure_with<R: havoc_core::FrequencyResponse + ?Sized>(
    s: &mut R,
    objective: &Objective,
) -> Result<f64, SolveError> {
    let freqs = band(objective);
    let mags: Vec<f64> = crate::sweep::output_table(s, &freqs)?
        .iter()
        .map(|row| row[objective.output].norm())
        .collect();
    let mut outputs = vec![num_complex::Complex64::new(0.0, 0.0); s.n_outputs()];
    let mut mag = |f: f64| -> Result<f64, SolveError> {
        s.solve_outputs(2.0 * std::f64::consts::PI * f, &mut outputs)
            .map(|()| outputs[objective.output].norm())
    };
    match objective.kind {
        Kind::Rms => Ok(crate::sweep::band_rms(&freqs, &mags)),
        Kind::Peak => {
            let (i, _) = mags
                .iter()
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |a, (i, m)| if *m > a.1 { (i, *m) } else { a },
                );
            let (mut lo, mut hi) = (
                freqs[i.saturating_sub(1)],
                freqs[(i + 1).min(freqs.len() - 1)],
            );
            let g = (5f64.sqrt() - 1.0) / 2.0;
            for _ in 0..60 {
                let (a, b) = (hi - g * (hi - lo), lo + g * (hi - lo));
                if mag(a)? > mag(b)? {
                    hi = b;
                } else {
                    lo = a;
                }
            }
            Ok(mag(0.5 * (lo + hi))?.max(mags[i]))
        }
    }
}

/// A smooth objective and its gradient in the log-parameters θ = ln p.
fn smooth(
    eqs: &Equations,
    sd: &SymbolicDerivatives,
    values: &[f64],
    objective: &Objective,
    p_norm: f64,
) -> Option<(f64, Vec<f64>)> {
    let freqs = band(objective);
    let np = sd.params.len();
    let (j, grad) = match objective.kind {
        Kind::Rms => sensitivity::rms_gradient(eqs, sd, values, objective.output, &freqs)?,
        Kind::Peak => {
            let mut mags = Vec::with_capacity(freqs.len());
            let mut dmags = Vec::with_capacity(freqs.len());
            let evaluated = sd.evaluate(eqs, values);
            let omegas: Vec<f64> = freqs
                .iter()
                .map(|f| 2.0 * std::f64::consts::PI * f)
                .collect();
            let mut singular = false;
            evaluated.each_at(&omegas, |_, s| match s {
                Some(s) if !singular => {
                    mags.push(s.outputs[objective.output].norm());
                    dmags.push(s.d_magnitude(objective.output));
                }
                _ => singular = true,
            });
            if singular {
                return None;
            }
            // J = (mean |T|^p)^(1/p), computed on |T|/max so that it cannot overflow.
            let top = mags.iter().copied().fold(0.0, f64::max);
            let mean_u: f64 =
                mags.iter().map(|m| (m / top).powf(p_norm)).sum::<f64>() / mags.len() as f64;
            let j = top * mean_u.powf(1.0 / p_norm);
            let mut g = vec![0.0; np];
            for (m, d) in mags.iter().zip(&dmags) {
                let w = (m / top).powf(p_norm - 1.0);
                for k in 0..np {
                    g[k] += w * d[k];
                }
            }
            let scale = mean_u.powf(1.0 / p_norm - 1.0) / mags.len() as f64;
            (j, g.iter().map(|x| x * scale).collect())
        }
    };
    // d/dθ = p d/dp.
    let g = grad
        .iter()
        .zip(&sd.params)
        .map(|(d, &i)| d * values[i])
        .collect();
    Some((j, g))
}

/// An objective with its gradient, or None where the model is singular.
type Smooth<'a> = dyn FnMut(&[f64]) -> Option<(f64, Vec<f64>)> + 'a;

/// Minimises `f` over θ with BFGS and a backtracking line search, each
/// coordinate kept within its (lower, upper) bounds by projection. Returns
/// the best θ.
fn bfgs(
    mut theta: Vec<f64>,
    bounds: &[(f64, f64)],
    f: &mut Smooth<'_>,
    count: &mut usize,
) -> Vec<f64> {
    let n = theta.len();
    let project = |t: &mut Vec<f64>| {
        for (x, &(lo, hi)) in t.iter_mut().zip(bounds) {
            *x = x.clamp(lo, hi);
        }
    };
    project(&mut theta);
    let Some((mut fx, mut g)) = f(&theta) else {
        return theta;
    };
    *count += 1;
    let mut h: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 0.1 } else { 0.0 }).collect())
        .collect();
    for _ in 0..200 {
        let dir: Vec<f64> = (0..n)
            .map(|i| -(0..n).map(|j| h[i][j] * g[j]).sum::<f64>())
            .collect();
        let slope: f64 = dir.iter().zip(&g).map(|(d, g)| d * g).sum();
        let dir = if slope < 0.0 {
            dir
        } else {
            g.iter().map(|x| -x).collect()
        };
        let slope: f64 = dir.iter().zip(&g).map(|(d, g)| d * g).sum();
        let mut step = 1.0;
        let mut accepted = None;
        for _ in 0..40 {
            let mut t: Vec<f64> = theta.iter().zip(&dir).map(|(x, d)| x + step * d).collect();
            project(&mut t);
            if let Some((ft, gt)) = f(&t) {
                *count += 1;
                if ft <= fx + 1e-4 * step * slope {
                    accepted = Some((t, ft, gt));
                    break;
                }
            }
            step *= 0.5;
        }
        let Some((t, ft, gt)) = accepted else { break };
        let s: Vec<f64> = t.iter().zip(&theta).map(|(a, b)| a - b).collect();
        let y: Vec<f64> = gt.iter().zip(&g).map(|(a, b)| a - b).collect();
        let sy: f64 = s.iter().zip(&y).map(|(a, b)| a * b).sum();
        let improvement = (fx - ft) / fx.abs().max(1e-300);
        theta = t;
        fx = ft;
        g = gt;
        if sy > 1e-300 {
            // H ← (I − ρ s yᵀ) H (I − ρ y sᵀ) + ρ s sᵀ
            let rho = 1.0 / sy;
            let hy: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| h[i][j] * y[j]).sum())
                .collect();
            let yhy: f64 = y.iter().zip(&hy).map(|(a, b)| a * b).sum();
            for i in 0..n {
                for j in 0..n {
                    h[i][j] +=
                        rho * ((1.0 + rho * yhy) * s[i] * s[j] - hy[i] * s[j] - s[i] * hy[j]);
                }
            }
        }
        if improvement.abs() < 1e-13
            || g.iter().map(|x| x * x).sum::<f64>().sqrt() < 1e-12 * fx.abs()
        {
            break;
        }
    }
    theta
}

/// The search's coordinates: θ = (ln f_a, ln ζ_a[, ln m]) with the absorber's natural
/// frequency f_a = sqrt(k/m)/2π and damping ratio ζ_a = c/(2 sqrt(k m)). In them the mass
/// does not detune the absorber, so a search over the mass is not held back by it.
struct Coordinates<'a> {
    abs: &'a Absorber,
    /// Whether θ has the mass.
    with_mass: bool,
    /// The mass when it is not searched.
    mass: f64,
}

impl Coordinates<'_> {
    fn apply(&self, theta: &[f64], values: &mut [f64]) {
        let m = if self.with_mass {
            theta[2].exp()
        } else {
            self.mass
        };
        let wa = 2.0 * std::f64::consts::PI * theta[0].exp();
        values[self.abs.mass] = m;
        values[self.abs.stiffness] = m * wa * wa;
        values[self.abs.damping] = 2.0 * theta[1].exp() * m * wa;
    }

    fn theta_of(&self, values: &[f64]) -> Vec<f64> {
        let (m, k, c) = (
            values[self.abs.mass],
            values[self.abs.stiffness],
            values[self.abs.damping],
        );
        let wa = (k / m).sqrt();
        let mut t = vec![
            (wa / (2.0 * std::f64::consts::PI)).ln(),
            (c / (2.0 * m * wa)).ln(),
        ];
        if self.with_mass {
            t.push(m.ln());
        }
        t
    }

    /// The gradient in θ from the gradient in (ln k, ln c[, ln m]): k = m ω², c = 2ζ m ω.
    fn gradient(&self, g: &[f64]) -> Vec<f64> {
        let mut out = vec![2.0 * g[0] + g[1], g[1]];
        if self.with_mass {
            out.push(g[0] + g[1] + g[2]);
        }
        out
    }
}

/// Tunes the absorber for the objective (see the module's description of the starts and
/// bounds), within `limits`: the mass too when a budget is given, the absorber frequency in
/// a range when one is given.
///
/// With a mass budget M the result is never worse than the search with the mass fixed at M
/// or at M/2, M/4, M/10: those searches run first, and the joint search over the mass
/// starts from the best of them.
pub fn tune(
    eqs: &Equations,
    values: &[f64],
    abs: &Absorber,
    objective: &Objective,
    limits: &Limits,
) -> Result<Tuned, TuningError> {
    if let Some((f1, f2)) = limits.frequency_range {
        if !(f1 > 0.0 && f2 >= f1 && f2.is_finite()) {
            return Err(TuningError::FrequencyRange { f1, f2 });
        }
    }
    let objective_before = measure(eqs, values, objective)?;
    let mut v = values.to_vec();
    if let Some(mm) = limits.mass_max {
        v[abs.mass] = v[abs.mass].min(mm);
    }
    let start = den_hartog(eqs, &v, abs, objective)?;
    let mut dh = v.clone();
    dh[abs.stiffness] = start.stiffness;
    dh[abs.damping] = start.damping;
    let objective_start = measure(eqs, &dh, objective)?;
    let Some(mm) = limits.mass_max else {
        let end = search(eqs, &v, abs, objective, limits, &start, false)?;
        return Ok(finish(start, objective_before, objective_start, end));
    };
    // Fixed masses first (the budget and below), then the joint search from the best.
    let fixed: Vec<Result<End, TuningError>> = [1.0, 0.5, 0.25, 0.1]
        .into_par_iter()
        .map(|share| {
            let mut w = v.clone();
            w[abs.mass] = mm * share;
            let dh = DenHartog::new(start.primary_hz, start.modal_mass, mm * share);
            search(eqs, &w, abs, objective, limits, &dh, false)
        })
        .collect();
    let mut best: Option<End> = None;
    let mut evaluations = 0;
    for end in fixed {
        let end = end?;
        evaluations += end.evaluations;
        if best.as_ref().is_none_or(|b| end.objective < b.objective) {
            best = Some(end);
        }
    }
    let best = best.ok_or(TuningError::NothingSolved)?;
    let mut from_best = v.clone();
    from_best[abs.mass] = best.values[0];
    from_best[abs.stiffness] = best.values[1];
    from_best[abs.damping] = best.values[2];
    let joint = search(eqs, &from_best, abs, objective, limits, &start, true);
    let mut end = match joint {
        Ok(j) if j.objective < best.objective => {
            let mut j = j;
            j.evaluations += evaluations;
            j
        }
        Ok(j) => End {
            evaluations: evaluations + j.evaluations,
            ..best
        },
        Err(_) => End {
            evaluations,
            ..best
        },
    };
    end.mass_max = Some(mm);
    Ok(finish(start, objective_before, objective_start, end))
}

/// The end of one search.
#[derive(Clone, Debug)]
struct End {
    objective: f64,
    values: Vec<f64>,
    found_from: Start,
    evaluations: usize,
    /// The bounds of θ the search used, and θ at the end.
    theta: Vec<f64>,
    bounds: Vec<(f64, f64)>,
    mass_max: Option<f64>,
}

fn finish(start: DenHartog, objective_before: f64, objective_start: f64, end: End) -> Tuned {
    let mut bounds = Vec::new();
    let on = |x: f64, b: f64| (x - b).abs() < 1e-9;
    if on(end.theta[0], end.bounds[0].0) {
        bounds.push(BoundHit::FrequencyLow);
    }
    if on(end.theta[0], end.bounds[0].1) {
        bounds.push(BoundHit::FrequencyHigh);
    }
    if on(end.theta[1], end.bounds[1].0) || on(end.theta[1], end.bounds[1].1) {
        bounds.push(BoundHit::Damping);
    }
    let (m, k, c) = (end.values[0], end.values[1], end.values[2]);
    if let Some(mm) = end.mass_max {
        if (m - mm).abs() <= 1e-9 * mm {
            bounds.push(BoundHit::MassBudget);
        } else if end.theta.len() > 2 && on(end.theta[2], end.bounds[2].0) {
            bounds.push(BoundHit::MassLow);
        }
    }
    let wa = (k / m).sqrt();
    Tuned {
        start,
        objective_before,
        objective_start,
        objective_after: end.objective,
        mass: m,
        stiffness: k,
        damping: c,
        absorber_hz: wa / (2.0 * std::f64::consts::PI),
        absorber_zeta: c / (2.0 * m * wa),
        evaluations: end.evaluations,
        found_from: end.found_from,
        at_bound: bounds.iter().any(|b| *b != BoundHit::MassBudget),
        bounds,
    }
}

/// One multi-start search from the model's values `v` (the mass searched when `with_mass`,
/// up to the budget in `limits`). Returns the best exactly measured end; its `values` are
/// (mass, stiffness, damping).
fn search(
    eqs: &Equations,
    v: &[f64],
    abs: &Absorber,
    objective: &Objective,
    limits: &Limits,
    start: &DenHartog,
    with_mass: bool,
) -> Result<End, TuningError> {
    let coords = Coordinates {
        abs,
        with_mass,
        mass: v[abs.mass],
    };
    let ln_f = |f: f64| f.ln();
    let decades = 4.0 * std::f64::consts::LN_10;
    // Four decades of stiffness around Den Hartog's are two of frequency.
    let mut f_bounds = (
        ln_f(start.absorber_hz) - decades / 2.0,
        ln_f(start.absorber_hz) + decades / 2.0,
    );
    if let Some((f1, f2)) = limits.frequency_range {
        f_bounds = (ln_f(f1), ln_f(f2));
    }
    let mut bounds = vec![
        f_bounds,
        (start.zeta.ln() - decades, start.zeta.ln() + decades),
    ];
    if with_mass {
        let mm = limits.mass_max.unwrap_or(v[abs.mass]);
        bounds.push((mm.ln() - decades, mm.ln()));
    }
    let clamp = |t: &mut Vec<f64>| {
        for (x, &(lo, hi)) in t.iter_mut().zip(&bounds) {
            *x = x.clamp(lo, hi);
        }
    };
    let inside = |t: &[f64]| {
        t.iter()
            .zip(&bounds)
            .all(|(x, &(lo, hi))| *x >= lo && *x <= hi)
    };
    let mut dh = v.to_vec();
    dh[abs.stiffness] = start.stiffness;
    dh[abs.damping] = start.damping;
    let mut first = coords.theta_of(&dh);
    clamp(&mut first);
    let mut starts = vec![(Start::DenHartog, first)];
    let own = coords.theta_of(v);
    if own.iter().all(|x| x.is_finite()) && inside(&own) {
        starts.push((Start::Model, own));
    }
    if let Some(scan) = scan(eqs, v, abs, objective, start, &bounds) {
        starts.push((Start::Scan, coords.theta_of(&scan)));
    }

    let mut params = vec![abs.stiffness, abs.damping];
    if with_mass {
        params.push(abs.mass);
    }
    let sd = SymbolicDerivatives::new(eqs, &params);
    let stages: &[f64] = match objective.kind {
        Kind::Rms => &[1.0],
        Kind::Peak => &[8.0, 32.0, 128.0, 512.0, 2048.0],
    };
    // The searches are independent: one per core.
    let ends: Vec<(Option<f64>, Vec<f64>, Start, usize)> = starts
        .into_par_iter()
        .map(|(from, mut theta)| {
            let mut evaluations = 0;
            let base = v.to_vec();
            for &p_norm in stages {
                let mut f = |t: &[f64]| {
                    let mut x = base.clone();
                    coords.apply(t, &mut x);
                    smooth(eqs, &sd, &x, objective, p_norm).map(|(j, g)| (j, coords.gradient(&g)))
                };
                theta = bfgs(theta, &bounds, &mut f, &mut evaluations);
            }
            let mut w = base;
            coords.apply(&theta, &mut w);
            (measure(eqs, &w, objective).ok(), theta, from, evaluations)
        })
        .collect();
    let evaluations = ends.iter().map(|e| e.3).sum();
    // The first of equal ends wins, so the order of the starts breaks ties.
    let (objective, theta, found_from) = ends
        .into_iter()
        .filter_map(|(o, theta, from, _)| o.map(|o| (o, theta, from)))
        .reduce(|a, b| if b.0 < a.0 { b } else { a })
        .ok_or(TuningError::NothingSolved)?;
    let mut w = v.to_vec();
    coords.apply(&theta, &mut w);
    Ok(End {
        objective,
        values: vec![w[abs.mass], w[abs.stiffness], w[abs.damping]],
        found_from,
        evaluations,
        theta,
        bounds,
        mass_max: None,
    })
}

/// The best point, by the exact objective, of a coarse scan around Den Hartog's tuning:
/// absorber frequency ratio 1/4 to 4 (within the frequency bounds) and damping ratio 0.01
/// to 1, each in log steps.
fn scan(
    eqs: &Equations,
    values: &[f64],
    abs: &Absorber,
    objective: &Objective,
    start: &DenHartog,
    bounds: &[(f64, f64)],
) -> Option<Vec<f64>> {
    let m = values[abs.mass];
    let (lo, hi) = bounds[0];
    let mut best: Option<(f64, Vec<f64>)> = None;
    for i in 0..9 {
        let ratio = 4f64.powf(-1.0 + 2.0 * i as f64 / 8.0);
        let fa = (start.absorber_hz * ratio).ln().clamp(lo, hi).exp();
        let wa = 2.0 * std::f64::consts::PI * fa;
        for j in 0..5 {
            let zeta = 10f64.powf(-2.0 + 2.0 * j as f64 / 4.0);
            let mut w = values.to_vec();
            w[abs.stiffness] = m * wa * wa;
            w[abs.damping] = 2.0 * zeta * m * wa;
            if let Ok(o) = measure(eqs, &w, objective) {
                if best.as_ref().is_none_or(|(b, _)| o < *b) {
                    best = Some((o, w));
                }
            }
        }
    }
    best.map(|(_, w)| w)
}
