//! The lowest modes of a large model without its dense matrices: shift-invert Arnoldi on the
//! sparse factor of Z at a shift σ near 0. The dense eigensolvers of [`crate::modal`] cost
//! O(n³) time and O(n²) memory (10 s for the damped modes of a 1,000-DOF chain); here each
//! step is one solve with the factor the frequency sweeps use, O(nonzeros of the factor), and
//! the lowest K modes need a few K steps.
//!
//! Damped modes: the pencil L z = λ B z of the first-order system over z = (q, q̇), with
//! L = [[0, I], [−K, −C]] and B = [[I, 0], [0, M]] (massless nodes included: M singular only
//! adds infinite eigenvalues), is inverted at σ: (L − σB)⁻¹ B (a, b) = (q, a + σq) with
//! (K + σC + σ²M) q = −M b − (C + σM) a, and K + σC + σ²M = Z(ω₀) for σ = iω₀. Its
//! eigenvalues are 1/(λ − σ), largest for the λ nearest σ. Undamped modes: (K − ω₀²M)⁻¹ M,
//! eigenvalues 1/(ω² − ω₀²); its range holds the nodes' static response, so they are
//! condensed as in the dense solver. σ = 0 wherever K's factor is safe; a model free along
//! some direction (K singular) is shifted to a small ω₀ instead.
//!
//! Each Ritz pair is accepted when its residual is below [`TOLERANCE`] of its eigenvalue; the
//! subspace grows until the K modes nearest σ have converged and none nearer is left
//! unconverged.

use nalgebra::DMatrix;
use num_complex::Complex64;

use havoc_model::SymSparse;

use crate::modal::{DampedMode, ModalError, StiffnessInertia, UndampedModes};
use crate::solver::{Factored, Solver};

/// Up to this many DOFs `modes` and `info` solve the dense eigenproblems (every mode); above,
/// the lowest ones by this module.
pub const DENSE_MODES_MAX_DOFS: usize = 300;

/// How many modes a large model's `modes` and `info` list unless told.
pub const DEFAULT_COUNT: usize = 20;

/// A Ritz pair is converged when ‖T x − θ x‖ ≤ TOLERANCE · |θ| (x of unit norm): the
/// eigenvalue's relative error is then about as small for the well-separated modes of a
/// damped structure.
pub const TOLERANCE: f64 = 1e-10;

/// An eigenvalue this small against the shift is a rigid mode's (0) after the rounding of the
/// shift-invert solve, whose relative accuracy is about [`TOLERANCE`].
const RIGID: f64 = 1e-8;

/// The most Arnoldi steps tried before giving up.
const MAX_STEPS: usize = 2000;

/// The most memory the Arnoldi basis may take (bytes): it bounds the steps of a large model
/// (a 100,000-DOF model's damped basis is 3.2 MB a vector).
const MAX_BASIS_BYTES: usize = 512 << 20;

/// The lowest modes and how well they converged.
#[derive(Clone, Debug)]
pub struct Lowest<T> {
    /// The modes, lowest first.
    pub modes: T,
    /// The largest relative residual ‖T x − θ x‖/|θ| among them.
    pub residual: f64,
    /// Arnoldi steps of the last (successful) run.
    pub steps: usize,
}

/// The `count` lowest undamped modes of the model `solver` solves (`massless[i]` marks its
/// junction nodes; mass-normalised shapes, nodes following statically), sorted by ω² as
/// [`crate::modal::undamped_modes`] sorts them.
pub fn lowest_undamped_modes(
    solver: &Solver,
    massless: &[bool],
    count: usize,
) -> Result<Lowest<UndampedModes>, ModalError> {
    let sys = solver.system();
    let n = sys.n;
    let massive = massless.iter().filter(|m| !**m).count();
    let count = count.min(massive);
    if count == 0 {
        return Ok(Lowest {
            modes: UndampedModes {
                freqs_hz: Vec::new(),
                omega_sq: Vec::new(),
                shapes: DMatrix::zeros(n, 0),
            },
            residual: 0.0,
            steps: 0,
        });
    }
    let omega0 = shift(solver);
    let factor = factor(solver, omega0, false)?;
    let apply = |x: &[Complex64], out: &mut [Complex64]| {
        out.iter_mut().for_each(|v| *v = Complex64::new(0.0, 0.0));
        add_mul(&sys.m, x, out, Complex64::new(1.0, 0.0));
        factor.solve_in_place(out);
    };
    let accept = |theta: Complex64| -> Option<f64> {
        // ω² real; an unstable mode has ω² < 0. Massless directions give θ = 0. A rigid mode
        // comes out as rounding of the shift (about TOLERANCE · ω₀²): 0.
        (theta.norm() > 0.0).then(|| {
            let w2 = omega0 * omega0 + (1.0 / theta).re;
            if w2.abs() <= RIGID * omega0 * omega0 {
                0.0
            } else {
                w2
            }
        })
    };
    let (pairs, residual, steps) = converge(n, count, &apply, |t| accept(t).map(|_| true))?;
    let mut modes: Vec<(f64, Vec<Complex64>)> = pairs
        .into_iter()
        .filter_map(|(theta, x)| accept(theta).map(|w2| (w2, x)))
        .collect();
    modes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut shapes = DMatrix::zeros(n, modes.len());
    let mut freqs_hz = Vec::with_capacity(modes.len());
    let mut omega_sq = Vec::with_capacity(modes.len());
    for (col, (w2, x)) in modes.iter().enumerate() {
        // A real shape: turn the largest entry real, then scale to φᵀ M φ = 1.
        let largest = x
            .iter()
            .copied()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .unwrap_or(Complex64::new(1.0, 0.0));
        let phase = largest.conj() / largest.norm();
        let phi: Vec<f64> = x.iter().map(|v| (v * phase).re).collect();
        let mass: f64 = sys
            .m
            .upper()
            .map(|(i, j, &v)| {
                let term = v * phi[i] * phi[j];
                if i == j {
                    term
                } else {
                    2.0 * term
                }
            })
            .sum();
        let scale = if mass > 0.0 { 1.0 / mass.sqrt() } else { 1.0 };
        for (i, v) in phi.iter().enumerate() {
            shapes[(i, col)] = v * scale;
        }
        omega_sq.push(*w2);
        freqs_hz.push(w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI));
    }
    Ok(Lowest {
        modes: UndampedModes {
            freqs_hz,
            omega_sq,
            shapes,
        },
        residual,
        steps,
    })
}

/// The `count` lowest damped modes of the model `solver` solves (oscillatory ones once, with
/// positive imaginary part), sorted by natural frequency as [`crate::modal::damped_modes`]
/// sorts them.
pub fn lowest_damped_modes(
    solver: &Solver,
    count: usize,
) -> Result<Lowest<Vec<DampedMode>>, ModalError> {
    let sys = solver.system();
    let n = sys.n;
    let omega0 = shift(solver);
    let sigma = Complex64::new(0.0, omega0);
    let factor = factor(solver, omega0, true)?;
    // (a, b) ↦ (q, a + σq), (K + σC + σ²M) q = −M b − (C + σM) a.
    let apply = |z: &[Complex64], out: &mut [Complex64]| {
        let (a, b) = z.split_at(n);
        let (q, v) = out.split_at_mut(n);
        q.iter_mut().for_each(|x| *x = Complex64::new(0.0, 0.0));
        add_mul(&sys.m, b, q, Complex64::new(-1.0, 0.0));
        add_mul(&sys.c, a, q, Complex64::new(-1.0, 0.0));
        add_mul(&sys.m, a, q, -sigma);
        factor.solve_in_place(q);
        for ((vi, ai), qi) in v.iter_mut().zip(a).zip(q.iter()) {
            *vi = ai + sigma * qi;
        }
    };
    let eigenvalue = |theta: Complex64| -> Option<Complex64> {
        (theta.norm() > 0.0).then(|| {
            let lambda = sigma + 1.0 / theta;
            // A rigid mode comes out as rounding of the shift: 0.
            if lambda.norm() <= RIGID * omega0 {
                Complex64::new(0.0, 0.0)
            } else {
                lambda
            }
        })
    };
    // One of each conjugate pair counts (the one above the real axis, or a real one).
    let listed = |theta: Complex64| eigenvalue(theta).map(|l| l.im >= -1e-9 * l.norm());
    let (pairs, residual, steps) = converge(2 * n, count, &apply, listed)?;
    let mut modes: Vec<DampedMode> = pairs
        .into_iter()
        .filter_map(|(theta, z)| {
            let lambda = eigenvalue(theta)?;
            if lambda.im < -1e-9 * lambda.norm() {
                return None;
            }
            Some(DampedMode::new(lambda, z[..n].to_vec()))
        })
        .collect();
    modes.sort_by(|a, b| a.natural_hz.total_cmp(&b.natural_hz));
    modes.truncate(count);
    Ok(Lowest {
        modes,
        residual,
        steps,
    })
}

/// The shift's frequency: 0 where K's factor is safe, else 1 % of a typical frequency of the
/// model (√(Σ K_ii / Σ M_ii)), where no mode of a free model sits but its rigid ones are near.
fn shift(solver: &Solver) -> f64 {
    let sys = solver.system();
    match crate::modal::stiffness_inertia(solver.plan(), &sys.k) {
        StiffnessInertia::PositiveDefinite | StiffnessInertia::Negative(_) => 0.0,
        StiffnessInertia::Undecided => {
            let trace = |m: &SymSparse<f64>| {
                m.upper()
                    .filter(|(i, j, _)| i == j)
                    .map(|(_, _, v)| v.abs())
                    .sum::<f64>()
            };
            let (k, m) = (trace(&sys.k), trace(&sys.m));
            let typical = if k > 0.0 && m > 0.0 {
                (k / m).sqrt()
            } else {
                1.0
            };
            1e-2 * typical
        }
    }
}

fn factor(solver: &Solver, omega0: f64, damped: bool) -> Result<Factored, ModalError> {
    solver.factored(omega0, damped).map_err(|e| {
        ModalError::NoConvergence(format!(
            "the shift-invert factor at {omega0} rad/s failed: {e}"
        ))
    })
}

/// out += scale · A x for a symmetric sparse A.
fn add_mul(a: &SymSparse<f64>, x: &[Complex64], out: &mut [Complex64], scale: Complex64) {
    for (i, j, &v) in a.upper() {
        let v = scale * v;
        out[i] += x[j] * v;
        if i != j {
            out[j] += x[i] * v;
        }
    }
}

/// A Ritz pair (θ, x) of T, x of unit norm.
type Pair = (Complex64, Vec<Complex64>);

/// Runs Arnoldi with a subspace that grows until the `count` listed pairs nearest the shift
/// (largest |θ|) have converged, none nearer left unconverged: `listed(θ)` says whether a pair
/// is counted (false: one of a conjugate pair already counted) or not a mode at all (None,
/// e.g. θ = 0). Returns the converged pairs up to the `count`-th listed one, the largest
/// relative residual, and the steps.
fn converge(
    size: usize,
    count: usize,
    apply: &dyn Fn(&[Complex64], &mut [Complex64]),
    listed: impl Fn(Complex64) -> Option<bool>,
) -> Result<(Vec<Pair>, f64, usize), ModalError> {
    let most = MAX_STEPS
        .min(MAX_BASIS_BYTES / (size * std::mem::size_of::<Complex64>()).max(1))
        .max(2)
        .min(size);
    let mut steps = (4 * count + 20).max(40).min(most);
    loop {
        let run = arnoldi(size, steps, apply)?;
        let mut order: Vec<(f64, bool, usize)> = run
            .ritz
            .iter()
            .enumerate()
            .filter_map(|(r, (theta, _, _))| listed(*theta).map(|l| (-theta.norm(), l, r)))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut chosen = Vec::new();
        let mut counted = 0;
        let mut worst = 0.0f64;
        let mut complete = true;
        for &(_, is_listed, r) in &order {
            if counted == count {
                break;
            }
            let (theta, _, residual) = &run.ritz[r];
            let relative = residual / theta.norm();
            if !(relative <= TOLERANCE || run.invariant) {
                complete = false;
                break;
            }
            worst = worst.max(relative);
            chosen.push(r);
            if is_listed {
                counted += 1;
            }
        }
        if complete && (counted == count || run.invariant || steps == size) {
            let pairs = chosen
                .into_iter()
                .map(|r| (run.ritz[r].0, run.vector(&run.ritz[r].1)))
                .collect();
            return Ok((pairs, worst, steps));
        }
        if steps >= most {
            return Err(ModalError::NoConvergence(format!(
                "the lowest {count} modes did not converge in {steps} Arnoldi steps (the most this model's size allows; ask for fewer with --count)"
            )));
        }
        steps = (2 * steps).min(most);
    }
}

/// An Arnoldi run: its orthonormal basis and Ritz triples (θ, y of unit norm over the basis,
/// ‖T x − θ x‖ for x = V y).
struct Run {
    basis: Vec<Vec<Complex64>>,
    ritz: Vec<(Complex64, Vec<Complex64>, f64)>,
    /// Whether the subspace became invariant (the pairs are then exact to rounding).
    invariant: bool,
}

impl Run {
    /// The Ritz vector V y, of unit norm.
    fn vector(&self, y: &[Complex64]) -> Vec<Complex64> {
        let size = self.basis[0].len();
        let mut x = vec![Complex64::new(0.0, 0.0); size];
        for (v, &c) in self.basis.iter().zip(y) {
            x.iter_mut().zip(v).for_each(|(xi, vi)| *xi += vi * c);
        }
        let nx = x.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
        x.iter_mut().for_each(|xi| *xi /= nx);
        x
    }
}

/// `steps` Arnoldi steps on T from a fixed start vector, two passes of classical Gram–Schmidt
/// each.
fn arnoldi(
    size: usize,
    steps: usize,
    apply: &dyn Fn(&[Complex64], &mut [Complex64]),
) -> Result<Run, ModalError> {
    let dot = |a: &[Complex64], b: &[Complex64]| -> Complex64 {
        a.iter().zip(b).map(|(x, y)| x.conj() * y).sum()
    };
    let norm = |a: &[Complex64]| a.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
    // A start vector with every component, deterministic so that runs repeat.
    let mut start: Vec<Complex64> = (0..size)
        .map(|i| Complex64::new(1.0 + 0.5 * ((i * 7919) % 13) as f64 / 13.0, 0.0))
        .collect();
    let s = norm(&start);
    start.iter_mut().for_each(|x| *x /= s);
    let mut basis: Vec<Vec<Complex64>> = vec![start];
    let mut h = vec![vec![Complex64::new(0.0, 0.0); steps]; steps + 1];
    let mut last_beta = 0.0;
    let mut used = steps;
    let mut invariant = false;
    let mut w = vec![Complex64::new(0.0, 0.0); size];
    for j in 0..steps {
        apply(&basis[j], &mut w);
        if w.iter().any(|x| !x.re.is_finite() || !x.im.is_finite()) {
            return Err(ModalError::NoConvergence(
                "the shift-invert solve gave a value that is not finite (the shift is a mode)"
                    .into(),
            ));
        }
        let scale = norm(&w);
        for _ in 0..2 {
            for (i, v) in basis.iter().enumerate() {
                let c = dot(v, &w);
                h[i][j] += c;
                w.iter_mut().zip(v).for_each(|(x, y)| *x -= c * y);
            }
        }
        let beta = norm(&w);
        h[j + 1][j] = Complex64::new(beta, 0.0);
        last_beta = beta;
        if beta <= 1e-13 * scale || j + 1 == size {
            used = j + 1;
            invariant = beta <= 1e-13 * scale || j + 1 == size;
            break;
        }
        if j + 1 < steps {
            basis.push(w.iter().map(|x| x / beta).collect());
        }
    }
    let hm = faer::Mat::<Complex64>::from_fn(used, used, |i, j| h[i][j]);
    let eig = hm
        .eigen()
        .map_err(|e| ModalError::NoConvergence(format!("{e:?}")))?;
    let (values, vectors) = (eig.S(), eig.U());
    let ritz = (0..used)
        .map(|k| {
            let y: Vec<Complex64> = (0..used).map(|i| vectors[(i, k)]).collect();
            let ny = norm(&y);
            let y: Vec<Complex64> = y.iter().map(|v| v / ny).collect();
            let residual = if invariant {
                0.0
            } else {
                last_beta * y[used - 1].norm()
            };
            (values[k], y, residual)
        })
        .collect();
    Ok(Run {
        basis,
        ritz,
        invariant,
    })
}
