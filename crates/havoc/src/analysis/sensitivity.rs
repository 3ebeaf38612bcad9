//! Analytic sensitivities of the response to the parameters.
//!
//! With Z x = b, Z = K − ω²M + iωC and b = kb + iω cb, a parameter p moves the
//! solution by dx/dp = Z⁻¹ (db/dp − dZ/dp x); an output T = r·x moves by
//! dr/dp·x + r·dx/dp, and its magnitude by Re(conj(T) dT/dp)/|T|. The input's
//! force F = Σⱼ fⱼ yⱼ, f = fk + iω fc − ω² fm the balance-of-momentum row
//! ([`havoc_model::ForceRow`]) over y = (x, 1), moves by Σⱼ dfⱼ/dp yⱼ + Σⱼ fⱼ dxⱼ/dp. The
//! derivatives of every entry come from the symbolic derivation. Over a grid
//! ([`EvaluatedDerivatives::each_at`], what fits, tuning and `havoc sensitivity` use) Z(ω)
//! is factored once per SIMD register of frequencies and every right-hand side solved on it.

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use havoc_model::expr::Expr;
use havoc_model::{Equations, SymSparse};

use crate::solve::derived::DerivedRhs;

/// The symbolic derivatives of the equations with respect to some parameters.
pub struct SymbolicDerivatives {
    /// The parameters, by index into the model's list.
    pub params: Vec<usize>,
    per_param: Vec<Derived>,
    /// The elimination plan every evaluation solves with (Z's pattern does not change with
    /// the values).
    plan: std::sync::Arc<havoc_model::plan::Plan>,
    /// The plan laid out for the batched walk, shared by every evaluation's solver.
    program: std::sync::Arc<crate::solve::program::Program>,
}

struct Derived {
    m: SymSparse<Expr>,
    c: SymSparse<Expr>,
    k: SymSparse<Expr>,
    kb: Vec<Expr>,
    cb: Vec<Expr>,
    outputs: Vec<Expr>,
    drive_point: Vec<Expr>,
    force_k: Vec<Expr>,
    force_c: Vec<Expr>,
    force_m: Vec<Expr>,
}

impl SymbolicDerivatives {
    /// Differentiates every entry of `eqs` with respect to each of `params`.
    pub fn new(eqs: &Equations, params: &[usize]) -> SymbolicDerivatives {
        let flat = |m: &SymSparse<Expr>, p: usize| m.map(|e| e.diff(p));
        let per_param = params
            .iter()
            .map(|&p| Derived {
                m: flat(&eqs.m, p),
                c: flat(&eqs.c, p),
                k: flat(&eqs.k, p),
                kb: eqs.kb.iter().map(|e| e.diff(p)).collect(),
                cb: eqs.cb.iter().map(|e| e.diff(p)).collect(),
                force_k: eqs.force.k.iter().map(|e| e.diff(p)).collect(),
                force_c: eqs.force.c.iter().map(|e| e.diff(p)).collect(),
                force_m: eqs.force.m.iter().map(|e| e.diff(p)).collect(),
                // Per output term, its row then its offset (n + 1).
                outputs: eqs
                    .output_terms
                    .iter()
                    .flat_map(|t| t.row.iter().chain([&t.offset]).map(move |e| e.diff(p)))
                    .collect(),
                drive_point: eqs
                    .drive_point
                    .iter()
                    .flatten()
                    .map(|e| e.diff(p))
                    .collect(),
            })
            .collect();
        let plan = havoc_model::plan::Plan::for_equations(eqs);
        SymbolicDerivatives {
            params: params.to_vec(),
            per_param,
            program: std::sync::Arc::new(crate::solve::program::Program::new(&plan)),
            plan: std::sync::Arc::new(plan),
        }
    }

    /// Derivatives with respect to every parameter of the model.
    pub fn all(eqs: &Equations) -> SymbolicDerivatives {
        let all: Vec<usize> = (0..eqs.params.len()).collect();
        SymbolicDerivatives::new(eqs, &all)
    }
}

/// The outputs and their derivatives at one frequency.
#[derive(Clone, Debug)]
pub struct OutputSensitivity {
    /// Output ratios T.
    pub outputs: Vec<Complex64>,
    /// dT/dp: `[param][output]`, in the order of [`SymbolicDerivatives::params`].
    pub d_outputs: Vec<Vec<Complex64>>,
    /// Every DOF's motion over the input's.
    pub dofs: Vec<Complex64>,
    /// dx/dp: `[param][dof]`.
    pub d_dofs: Vec<Vec<Complex64>>,
    /// The force the input exerts per unit input displacement (N/m).
    pub input_force: Complex64,
    /// dF/dp: `[param]`.
    pub d_input_force: Vec<Complex64>,
}

impl OutputSensitivity {
    /// d|T_o|/dp for every parameter of the set.
    pub fn d_magnitude(&self, output: usize) -> Vec<f64> {
        let t = self.outputs[output];
        self.d_outputs
            .iter()
            .map(|d| (t.conj() * d[output]).re / t.norm())
            .collect()
    }
}

/// The equations and their derivatives evaluated at one parameter set: what
/// does not depend on ω, computed once for any number of frequencies.
pub struct EvaluatedDerivatives {
    /// How Z(ω) is solved at these values one frequency at a time, factored once per
    /// frequency for the response and every derivative.
    backend: Backend,
    /// The plan's solver at these values (it holds the evaluated equations): the batched
    /// walk of [`EvaluatedDerivatives::each_at`] (and the one-frequency solves above
    /// [`DENSE_SENSITIVITY_MAX_DOFS`]).
    solver: crate::Solver,
    /// Each parameter's right-hand side db/dp − dZ/dp x, for the batched walk.
    derived: Vec<DerivedRhs>,
    per_param: Vec<NumericDerived>,
}

/// Up to this many DOFs [`EvaluatedDerivatives::at`] solves Z(ω) by a dense LU with partial
/// pivoting (also where the batched walk of [`EvaluatedDerivatives::each_at`] meets an unsafe
/// pivot); above, by the plan's sparse factor, whose memory and time grow with the nonzeros
/// instead of n² and n³.
pub const DENSE_SENSITIVITY_MAX_DOFS: usize = crate::solver::DENSE_FALLBACK_MAX_DOFS;

/// How the sensitivities solve Z(ω) one frequency at a time.
enum Backend {
    /// K, M and C row-major: a dense LU at every frequency, the matrices made at the first
    /// (a grid's batched walk seldom needs them).
    Dense(std::sync::OnceLock<[Vec<f64>; 3]>),
    /// The plan's LDLᵀ (the solver of [`EvaluatedDerivatives`]), or faer's sparse LU where a
    /// pivot is unsafe.
    Sparse,
}

/// One parameter's derivatives, with dZ/dp as its nonzero entries only.
struct NumericDerived {
    /// (i, j, dk, dm, dc) for each entry of dZ/dp that is not zero.
    dz: Vec<(usize, usize, f64, f64, f64)>,
    kb: Vec<f64>,
    cb: Vec<f64>,
    outputs: Vec<f64>,
    drive_point: Vec<f64>,
    force_k: Vec<f64>,
    force_c: Vec<f64>,
    force_m: Vec<f64>,
}

impl SymbolicDerivatives {
    /// The equations and these derivatives at `values`.
    pub fn evaluate(&self, eqs: &Equations, values: &[f64]) -> EvaluatedDerivatives {
        let ev = |e: &[Expr]| -> Vec<f64> { e.iter().map(|x| x.eval(values)).collect() };
        let per_param: Vec<NumericDerived> = self
            .per_param
            .iter()
            .map(|d| {
                // dZ/dp's entries in row-major order (both triangles), as the right-hand
                // side accumulates them.
                let mut entries: BTreeMap<(usize, usize), [f64; 3]> = BTreeMap::new();
                for (which, mat) in [&d.k, &d.m, &d.c].into_iter().enumerate() {
                    for (i, j, e) in mat.upper() {
                        let v = e.eval(values);
                        entries.entry((i, j)).or_default()[which] = v;
                        if i != j {
                            entries.entry((j, i)).or_default()[which] = v;
                        }
                    }
                }
                let dz = entries
                    .into_iter()
                    .filter(|(_, v)| v.iter().any(|&x| x != 0.0))
                    .map(|((i, j), [dk, dm, dc])| (i, j, dk, dm, dc))
                    .collect();
                NumericDerived {
                    dz,
                    kb: ev(&d.kb),
                    cb: ev(&d.cb),
                    outputs: ev(&d.outputs),
                    drive_point: ev(&d.drive_point),
                    force_k: ev(&d.force_k),
                    force_c: ev(&d.force_c),
                    force_m: ev(&d.force_m),
                }
            })
            .collect();
        let derived = per_param
            .iter()
            .map(|d| DerivedRhs::new(&self.plan, &d.kb, &d.cb, d.dz.iter().copied()))
            .collect();
        EvaluatedDerivatives {
            backend: if eqs.n() <= DENSE_SENSITIVITY_MAX_DOFS {
                Backend::Dense(std::sync::OnceLock::new())
            } else {
                Backend::Sparse
            },
            solver: crate::Solver::with_program(
                eqs.evaluate(values),
                self.plan.clone(),
                self.program.clone(),
                eqs.outputs.len(),
            ),
            derived,
            per_param,
        }
    }
}

impl EvaluatedDerivatives {
    /// The outputs and their derivatives at ω (rad/s); None if Z(ω) is singular.
    pub fn at(&self, omega: f64) -> Option<OutputSensitivity> {
        let num = self.solver.system();
        let n = num.n;
        let solver = Factor::new(&self.backend, &self.solver, n, omega)?;
        let x = solver.solve(DVector::from_fn(n, |i, _| {
            Complex64::new(num.kb[i], omega * num.cb[i])
        }))?;
        let d_dofs = self
            .per_param
            .iter()
            .map(|d| {
                let mut rhs = DVector::from_fn(n, |i, _| Complex64::new(d.kb[i], omega * d.cb[i]));
                for &(i, j, dk, dm, dc) in &d.dz {
                    rhs[i] -= Complex64::new(dk - omega * omega * dm, omega * dc) * x[j];
                }
                solver.solve(rhs).map(|dx| dx.iter().copied().collect())
            })
            .collect::<Option<Vec<Vec<Complex64>>>>()?;
        Some(self.assemble(omega, x.iter().copied().collect(), d_dofs))
    }

    /// [`EvaluatedDerivatives::at`] at every ω of `omegas` (rad/s), in order: `visit(i, s)`
    /// with frequency i's outputs and derivatives (None where Z(ω) is singular). Z(ω) is
    /// factored over SIMD lanes of frequencies (the batched interpreter's walk) and every
    /// right-hand side solved on that factor; a frequency whose pivots fail the scalar
    /// solver's test, or whose values are not finite, is solved by [`EvaluatedDerivatives::at`]
    /// (the same values to rounding).
    pub fn each_at(&self, omegas: &[f64], mut visit: impl FnMut(usize, Option<OutputSensitivity>)) {
        let n = self.solver.n();
        let per_frequency = (1 + self.derived.len()) * n;
        // Frequencies per pass, so that their solutions take about 1 MB (or one frequency's,
        // which is what its sensitivity holds anyway).
        let chunk = ((1 << 16) / per_frequency.max(1)).clamp(1, 4096);
        let mut values = Vec::new();
        let mut redo = Vec::new();
        for (c, part) in omegas.chunks(chunk).enumerate() {
            let first = c * chunk;
            if part.iter().any(|w| !w.is_finite()) || n == 0 {
                for (k, &w) in part.iter().enumerate() {
                    visit(first + k, self.at(w));
                }
                continue;
            }
            values.clear();
            values.resize(part.len() * per_frequency, Complex64::new(0.0, 0.0));
            redo.clear();
            redo.resize(part.len(), false);
            self.solver
                .solve_derived_batched(part, &self.derived, &mut values, &mut redo);
            for (k, (&w, solved)) in part
                .iter()
                .zip(values.chunks_exact(per_frequency))
                .enumerate()
            {
                let s = if redo[k] {
                    self.at(w)
                } else {
                    let mut vectors = solved.chunks_exact(n).map(<[Complex64]>::to_vec);
                    let x = vectors.next().unwrap_or_default();
                    Some(self.assemble(w, x, vectors.collect()))
                };
                visit(first + k, s);
            }
        }
    }

    /// The outputs, the input's force and their derivatives at ω from the DOFs' motion `x`
    /// and its derivatives `d_dofs` (`[param][dof]`).
    fn assemble(
        &self,
        omega: f64,
        x: Vec<Complex64>,
        d_dofs: Vec<Vec<Complex64>>,
    ) -> OutputSensitivity {
        let num = self.solver.system();
        let n = num.n;
        let n_out = self.solver.n_outputs();
        let mut outputs = vec![Complex64::new(0.0, 0.0); n_out];
        num.outputs_into(omega, &x, &mut outputs);
        let powers: Vec<Complex64> = num
            .term_power
            .iter()
            .map(|&p| havoc_model::derive::jw_power(omega, p))
            .collect();
        // The driving point's motion (a force input), to differentiate 1 / motion.
        let dot = |row: &[f64], v: &[Complex64]| -> Complex64 {
            row.iter().zip(v.iter()).map(|(c, x)| x * *c).sum()
        };
        // Σⱼ (fk + iω fc − ω² fm)ⱼ vⱼ over v = (x, last).
        let row = |fk: &[f64], fc: &[f64], fm: &[f64], v: &[Complex64], last: f64| -> Complex64 {
            let f = |j: usize| Complex64::new(fk[j] - omega * omega * fm[j], omega * fc[j]);
            (0..n).map(|j| f(j) * v[j]).sum::<Complex64>() + f(n) * last
        };
        let input_force = num.input_force(omega, &x);
        let np = self.per_param.len();
        let mut d_outputs = Vec::with_capacity(np);
        let mut d_input_force = Vec::with_capacity(np);
        for (d, dx) in self.per_param.iter().zip(&d_dofs) {
            // d/dp Σ (iω)^p (row·x + offset) = Σ (iω)^p (row·dx + drow·x + doffset).
            let mut d_out = vec![Complex64::new(0.0, 0.0); n_out];
            for (t, &o) in num.term_output.iter().enumerate() {
                let row = &num.term_rows[t * n..(t + 1) * n];
                let drow = &d.outputs[t * (n + 1)..(t + 1) * (n + 1)];
                let v: Complex64 = (0..n)
                    .map(|i| dx[i] * row[i] + x[i] * drow[i])
                    .sum::<Complex64>()
                    + drow[n];
                d_out[o] += v * powers[t];
            }
            d_outputs.push(d_out);
            d_input_force.push(match &num.drive_point {
                // F = 1 / u: dF = −(r·dx + dr·x) / u².
                Some(r) => {
                    let u = dot(r, &x);
                    -(dot(r, dx) + dot(&d.drive_point, &x)) / (u * u)
                }
                None => {
                    row(&d.force_k, &d.force_c, &d.force_m, &x, 1.0)
                        + row(&num.force_k, &num.force_c, &num.force_m, dx, 0.0)
                }
            });
        }
        OutputSensitivity {
            outputs,
            d_outputs,
            dofs: x,
            d_dofs,
            input_force,
            d_input_force,
        }
    }
}

/// Z(ω) factored for the response and the derivatives at one frequency.
enum Factor {
    Dense(nalgebra::LU<Complex64, nalgebra::Dyn, nalgebra::Dyn>),
    Sparse(Box<crate::solver::Factored>),
}

impl Factor {
    /// The factor at ω; None where Z(ω) is singular.
    fn new(backend: &Backend, solver: &crate::Solver, n: usize, omega: f64) -> Option<Factor> {
        match backend {
            Backend::Dense(dense) => {
                let [k, m, c] = dense.get_or_init(|| {
                    let s = solver.system();
                    [s.k.to_dense(), s.m.to_dense(), s.c.to_dense()]
                });
                let z = DMatrix::from_fn(n, n, |i, j| {
                    let e = i * n + j;
                    Complex64::new(k[e] - omega * omega * m[e], omega * c[e])
                });
                Some(Factor::Dense(z.lu()))
            }
            Backend::Sparse => solver
                .factored(omega, true)
                .ok()
                .map(|f| Factor::Sparse(Box::new(f))),
        }
    }

    /// Z(ω)⁻¹ b; None where Z(ω) is singular (or the solution overflows).
    fn solve(&self, b: DVector<Complex64>) -> Option<DVector<Complex64>> {
        match self {
            Factor::Dense(lu) => lu.solve(&b),
            Factor::Sparse(f) => {
                let mut v: Vec<Complex64> = b.iter().copied().collect();
                f.solve_in_place(&mut v);
                v.iter()
                    .all(|z| z.re.is_finite() && z.im.is_finite())
                    .then(|| DVector::from_vec(v))
            }
        }
    }
}

/// Evaluates the derivatives at a parameter set and solves them at ω (rad/s)
/// (for many frequencies, [`SymbolicDerivatives::evaluate`] once, then
/// [`EvaluatedDerivatives::at`]).
pub fn at(
    eqs: &Equations,
    sd: &SymbolicDerivatives,
    values: &[f64],
    omega: f64,
) -> Option<OutputSensitivity> {
    sd.evaluate(eqs, values).at(omega)
}

/// Band RMS of output `o` over a uniform grid and its gradient with respect
/// to the parameters of `sd` (trapezoid rule, as [`crate::sweep::band_rms`]).
pub fn rms_gradient(
    eqs: &Equations,
    sd: &SymbolicDerivatives,
    values: &[f64],
    output: usize,
    freqs: &[f64],
) -> Option<(f64, Vec<f64>)> {
    let np = sd.params.len();
    let mut integral = 0.0;
    let mut d_integral = vec![0.0; np];
    let mut prev: Option<(f64, f64, Vec<f64>)> = None;
    let evaluated = sd.evaluate(eqs, values);
    let omegas: Vec<f64> = freqs
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f)
        .collect();
    let mut singular = false;
    evaluated.each_at(&omegas, |i, s| {
        let Some(s) = s.filter(|_| !singular) else {
            singular = true;
            return;
        };
        let f = freqs[i];
        let mag = s.outputs[output].norm();
        let dmag = s.d_magnitude(output);
        if let Some((f0, m0, d0)) = &prev {
            let h = f - f0;
            integral += 0.5 * h * (m0 * m0 + mag * mag);
            for k in 0..np {
                d_integral[k] += h * (m0 * d0[k] + mag * dmag[k]);
            }
        }
        prev = Some((f, mag, dmag));
    });
    if singular {
        return None;
    }
    let span = freqs[freqs.len() - 1] - freqs[0];
    let rms = (integral / span).sqrt();
    let grad = d_integral.iter().map(|d| d / (2.0 * rms * span)).collect();
    Some((rms, grad))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(path: &str) -> (havoc_model::Model, Equations) {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let model = havoc_model::load_model(&root.join(path), None)
            .1
            .expect("the model loads");
        let eqs = havoc_model::derive(&model);
        (model, eqs)
    }

    /// Whether `a` and `b` agree to `rel` of the larger magnitude among them.
    fn close(a: &[Complex64], b: &[Complex64], rel: f64) -> bool {
        let scale = a.iter().chain(b).map(|z| z.norm()).fold(0.0, f64::max);
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).norm() <= rel * scale)
    }

    /// The batched walk gives the one-frequency solves' outputs, motions, input force and
    /// every derivative (a dense LU with partial pivoting up to 400 DOFs: an independent
    /// factorisation), at a count of frequencies that leaves a partial batch, on models with
    /// every output form and on hand8 at a posture; and where a pivot of the plan is exactly
    /// zero (the zero_pivot fixture at ω = 1 rad/s) the frequency is solved by the pivoting
    /// path, so the values are those of `at` exactly.
    #[test]
    fn the_batched_sensitivities_are_the_one_frequency_ones() {
        for (path, posture) in [
            ("models/hand8.havoc", Some(("beta", 135f64.to_radians()))),
            ("tests/fixtures/every_output.havoc", None),
            ("tests/fixtures/zero_pivot.havoc", None),
        ] {
            let (model, eqs) = load(path);
            let mut values = model.defaults();
            if let Some((name, value)) = posture {
                values[model.param_index(name).unwrap()] = value;
            }
            let sd = SymbolicDerivatives::all(&eqs);
            let evaluated = sd.evaluate(&eqs, &values);
            let mut omegas: Vec<f64> = (0..203)
                .map(|i| 2.0 * std::f64::consts::PI * 500f64.powf(i as f64 / 202.0))
                .collect();
            omegas.insert(7, 1.0);
            let mut visited = 0;
            evaluated.each_at(&omegas, |i, batched| {
                assert_eq!(i, visited, "{path}: in order");
                visited += 1;
                let batched = batched.expect("regular");
                let one = evaluated.at(omegas[i]).expect("regular");
                let tol = 1e-10;
                assert!(
                    close(&batched.outputs, &one.outputs, tol),
                    "{path} at {}",
                    omegas[i]
                );
                assert!(close(&batched.dofs, &one.dofs, tol), "{path}");
                assert!(
                    close(&[batched.input_force], &[one.input_force], tol),
                    "{path}"
                );
                assert!(
                    close(&batched.d_input_force, &one.d_input_force, tol),
                    "{path}"
                );
                for (a, b) in batched.d_outputs.iter().zip(&one.d_outputs) {
                    assert!(close(a, b, tol), "{path}: dT/dp at {}", omegas[i]);
                }
                for (a, b) in batched.d_dofs.iter().zip(&one.d_dofs) {
                    assert!(close(a, b, tol), "{path}: dx/dp at {}", omegas[i]);
                }
                if path.contains("zero_pivot") && omegas[i] == 1.0 {
                    assert_eq!(batched.outputs, one.outputs, "the pivoting path's values");
                }
            });
            assert_eq!(visited, omegas.len());
            assert!(!sd.params.is_empty() || path.contains("zero_pivot"));
        }
    }
}
