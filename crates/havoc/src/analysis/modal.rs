//! Undamped modal analysis: natural frequencies and mode shapes of (K, M).
//!
//! Massless junction nodes carry no inertia, so they are condensed out
//! statically first (K_red = K_mm − K_mn K_nn⁻¹ K_nm); the symmetric-definite
//! problem K φ = ω² M φ on the massive DOFs is then reduced by the Cholesky
//! factor of M to a symmetric eigenproblem.

use nalgebra::{DMatrix, DVector};

use havoc_model::plan::SlotPlaces;
use havoc_model::Evaluated;

/// Why a model's matrices give no modes (or no state space: [`crate::timedomain`] shares it).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ModalError {
    /// A massless node's stiffness block is singular.
    #[error("a massless node has no static stiffness path, so it cannot be condensed out of the undamped problem")]
    NodeWithoutStiffness,
    /// A massless node's damping block is singular.
    #[error("a massless node has no damping path, so its first-order equation is singular")]
    NodeWithoutDamping,
    /// M is not positive definite on the DOFs that have mass.
    #[error("the mass matrix is not positive definite on the massive DOFs")]
    MassNotPositive,
    /// M is singular on the DOFs that have mass.
    #[error("the mass matrix is singular on the massive DOFs")]
    MassSingular,
    /// The eigenvalue solver gave up.
    #[error("the eigenvalue solver did not converge: {0}")]
    NoConvergence(String),
    /// A dense analysis of a model too large for it.
    #[error("{what} of a model with {dofs} DOFs would need dense matrices of {megabytes} MB or more; it is done up to {max} DOFs", max = DENSE_ANALYSIS_MAX_DOFS)]
    TooLarge {
        /// What was asked.
        what: &'static str,
        /// The model's DOFs.
        dofs: usize,
        /// The memory of one dense complex n × n matrix (MB).
        megabytes: u64,
    },
}

/// The largest model the dense analyses take (the time domain's state space, the dense
/// eigensolvers): their memory grows with n² and their time with n³ (3,000 DOFs: 144 MB a
/// complex matrix, minutes for the eigenvalues). Larger models have the sparse paths: sweeps,
/// band RMS, Monte Carlo, sensitivities and fits, `modes` by shift-invert Arnoldi.
pub const DENSE_ANALYSIS_MAX_DOFS: usize = 3000;

/// An error unless a model of `n` DOFs is within [`DENSE_ANALYSIS_MAX_DOFS`] for `what`.
pub fn require_dense(what: &'static str, n: usize) -> Result<(), ModalError> {
    if n <= DENSE_ANALYSIS_MAX_DOFS {
        Ok(())
    } else {
        Err(ModalError::TooLarge {
            what,
            dofs: n,
            megabytes: (n as u64).saturating_mul(n as u64).saturating_mul(16) / 1_000_000,
        })
    }
}

/// Undamped modes, sorted by frequency.
#[derive(Clone, Debug)]
pub struct UndampedModes {
    /// Natural frequencies (Hz); 0 for a rigid-body mode, and for an
    /// unstable one (see `omega_sq`).
    pub freqs_hz: Vec<f64>,
    /// The eigenvalues ω² (rad²/s²), in the same order: negative for a mode
    /// the preload makes unstable (buckling), 0 for a rigid-body mode.
    pub omega_sq: Vec<f64>,
    /// Mass-normalised mode shapes over all DOFs (columns), massless nodes
    /// following statically.
    pub shapes: DMatrix<f64>,
}

fn matrix(data: &havoc_model::SymSparse<f64>) -> DMatrix<f64> {
    DMatrix::from_row_slice(data.n(), data.n(), &data.to_dense())
}

/// Computes the undamped modes; `massless[i]` marks junction nodes.
pub fn undamped_modes(sys: &Evaluated, massless: &[bool]) -> Result<UndampedModes, ModalError> {
    let n = sys.n;
    require_dense("the dense undamped modes", n)?;
    let k = matrix(&sys.k);
    let m = matrix(&sys.m);
    let massive: Vec<usize> = (0..n).filter(|&i| !massless[i]).collect();
    let nodes: Vec<usize> = (0..n).filter(|&i| massless[i]).collect();
    if massive.is_empty() {
        // Only massless nodes: nothing can oscillate.
        return Ok(UndampedModes {
            freqs_hz: Vec::new(),
            omega_sq: Vec::new(),
            shapes: DMatrix::zeros(n, 0),
        });
    }
    let pick = |a: &DMatrix<f64>, rows: &[usize], cols: &[usize]| {
        DMatrix::from_fn(rows.len(), cols.len(), |i, j| a[(rows[i], cols[j])])
    };
    let kmm = pick(&k, &massive, &massive);
    let mmm = pick(&m, &massive, &massive);
    // Static condensation: x_n = T x_m with T = −K_nn⁻¹ K_nm.
    let transfer = if nodes.is_empty() {
        DMatrix::zeros(0, massive.len())
    } else {
        let knn = pick(&k, &nodes, &nodes);
        let knm = pick(&k, &nodes, &massive);
        let lu = knn.lu();
        lu.solve(&(-knm)).ok_or(ModalError::NodeWithoutStiffness)?
    };
    let kred = if nodes.is_empty() {
        kmm
    } else {
        let kmn = pick(&k, &massive, &nodes);
        kmm + kmn * &transfer
    };
    let chol = nalgebra::Cholesky::new(mmm).ok_or(ModalError::MassNotPositive)?;
    let l = chol.l();
    let linv = l.clone().try_inverse().ok_or(ModalError::MassSingular)?;
    let a = &linv * kred * linv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = nalgebra::SymmetricEigen::new(a);
    let mut idx: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    idx.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let mut freqs = Vec::with_capacity(idx.len());
    let mut omega_sq = Vec::with_capacity(idx.len());
    let mut shapes = DMatrix::zeros(n, idx.len());
    let noise = rounding_floor(eig.eigenvalues.iter().map(|l| l.abs()));
    for (col, &i) in idx.iter().enumerate() {
        // A rigid-body mode's ω² comes out as rounding noise of either sign.
        let lambda = eig.eigenvalues[i];
        let lambda = if lambda.abs() <= noise { 0.0 } else { lambda };
        omega_sq.push(lambda);
        freqs.push(lambda.max(0.0).sqrt() / (2.0 * std::f64::consts::PI));
        // φ_m = L⁻ᵀ y, then the nodes follow statically.
        let y: DVector<f64> = eig.eigenvectors.column(i).into();
        let phi_m = linv.transpose() * y;
        let phi_n = &transfer * &phi_m;
        for (a, &dof) in massive.iter().enumerate() {
            shapes[(dof, col)] = phi_m[a];
        }
        for (a, &dof) in nodes.iter().enumerate() {
            shapes[(dof, col)] = phi_n[a];
        }
    }
    Ok(UndampedModes {
        freqs_hz: freqs,
        omega_sq,
        shapes,
    })
}

/// Models up to this many DOFs are checked for instability: the check is dense, O(n³) (a
/// Cholesky factor of K, and an eigenvalue problem of twice the size where that fails), too
/// slow to run for every parameter set of larger ones.
pub const STABILITY_CHECK_MAX_DOFS: usize = 300;

/// A free motion that grows: the model is unstable at these values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unstable {
    /// The largest growth rate Re λ (1/s) of the first-order system.
    pub growth_rate: f64,
    /// The frequency of that motion, Im λ / 2π (Hz; 0 for a divergence).
    pub freq_hz: f64,
}

/// The fastest-growing free motion, if any eigenvalue of the first-order
/// system has a positive real part beyond rounding. Dampers and springs are
/// passive, so only a preload (geometric stiffness beyond what the springs
/// carry: buckling) makes a model unstable.
pub fn instability(sys: &Evaluated, massless: &[bool]) -> Result<Option<Unstable>, ModalError> {
    // With symmetric M, C ≥ 0 and K, a free motion can grow only if K has a negative
    // eigenvalue (Kelvin–Tait–Chetaev): a Cholesky factor of K proves stability at a fraction
    // of the eigenvalue problem's cost, which matters where thousands of designs are checked.
    let k = matrix(&sys.k);
    if nalgebra::Cholesky::new(k).is_some() {
        return Ok(None);
    }
    let modes = damped_modes(sys, massless)?;
    let scale = modes
        .iter()
        .map(|m| m.eigenvalue.norm())
        .fold(0.0, f64::max);
    Ok(modes
        .iter()
        .filter(|m| m.eigenvalue.re > 1e-9 * scale)
        .max_by(|a, b| a.eigenvalue.re.total_cmp(&b.eigenvalue.re))
        .map(|m| Unstable {
            growth_rate: m.eigenvalue.re,
            freq_hz: m.eigenvalue.im.abs() / (2.0 * std::f64::consts::PI),
        }))
}

/// What a sparse LDLᵀ factor of K says about its eigenvalues' signs (Sylvester's law of
/// inertia: D has as many negative entries as K has negative eigenvalues).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StiffnessInertia {
    /// Every pivot positive: K is positive definite, so no free motion grows.
    PositiveDefinite,
    /// This many negative pivots, every pivot clear of zero: K has this many negative
    /// eigenvalues, so a static deflection grows.
    Negative(usize),
    /// A pivot too small to trust (K singular or nearly so, as for a model free along some
    /// direction): the factor cannot tell.
    Undecided,
}

/// K's inertia from an LDLᵀ factor along the elimination plan of Z's pattern (which holds
/// K's), without pivoting: O(nonzeros of the factor), where the eigenvalues cost O(n³). A
/// pivot is trusted under the same test as the frequency solves'.
pub fn stiffness_inertia(
    plan: &havoc_model::plan::Plan,
    k: &havoc_model::SymSparse<f64>,
) -> StiffnessInertia {
    StiffnessCheck::new(plan, k).inertia(plan, k)
}

/// [`stiffness_inertia`] of many matrices K of one pattern along one plan (a loop over
/// parameter sets): where each slot of the factor reads K's stored values found once, and
/// the factor's buffers kept.
#[derive(Clone, Debug)]
pub struct StiffnessCheck {
    /// Each slot's place in K's stored values.
    places: SlotPlaces,
    work: Vec<f64>,
    scale_sq: Vec<f64>,
}

impl StiffnessCheck {
    /// The check of matrices on `k`'s pattern along `plan`.
    pub fn new<T>(plan: &havoc_model::plan::Plan, k: &havoc_model::SymSparse<T>) -> Self {
        StiffnessCheck {
            places: SlotPlaces::new(plan, k),
            work: Vec::with_capacity(plan.slots.len()),
            scale_sq: Vec::with_capacity(plan.n),
        }
    }

    /// `k`'s inertia, as [`stiffness_inertia`] gives it (`k` on another pattern than the
    /// check's: the check made again for it).
    pub fn inertia(
        &mut self,
        plan: &havoc_model::plan::Plan,
        k: &havoc_model::SymSparse<f64>,
    ) -> StiffnessInertia {
        if !self.places.fit(plan, k) {
            *self = StiffnessCheck::new(plan, k);
        }
        self.places.gather(k, &mut self.work);
        let work = &mut self.work;
        self.scale_sq.clear();
        self.scale_sq.extend((0..plan.n).map(|col| {
            plan.columns[col]
                .iter()
                .map(|&(_, s)| work[s] * work[s])
                .sum::<f64>()
                + work[plan.diag[col]].powi(2)
        }));
        let mut negative = 0;
        for col in 0..plan.n {
            let d = work[plan.diag[col]];
            if !havoc_core::pivot_ok(num_complex::Complex64::new(d, 0.0), self.scale_sq[col]) {
                return StiffnessInertia::Undecided;
            }
            if d < 0.0 {
                negative += 1;
            }
            for (ik, row_updates) in &plan.updates[col] {
                let l = work[*ik] / d;
                for &(ij, jk) in row_updates {
                    work[ij] -= l * work[jk];
                }
            }
            for &(_, s) in &plan.columns[col] {
                work[s] /= d;
            }
        }
        if negative == 0 {
            StiffnessInertia::PositiveDefinite
        } else {
            StiffnessInertia::Negative(negative)
        }
    }
}

/// Whether a free motion grows at these values, for loops over many parameter sets: K's
/// sparse factor along `plan` proves stability where K is positive definite (the common case,
/// at O(nonzeros)); otherwise [`instability`]'s eigenvalues decide up to
/// [`STABILITY_CHECK_MAX_DOFS`], and above it a negative pivot does (a singular K is taken
/// as stable there: its factor cannot tell).
pub fn is_unstable(plan: &havoc_model::plan::Plan, sys: &Evaluated, massless: &[bool]) -> bool {
    is_unstable_given(stiffness_inertia(plan, &sys.k), sys, massless)
}

/// [`is_unstable`] where K's inertia (of `sys.k`, along the plan) is known already.
pub fn is_unstable_given(inertia: StiffnessInertia, sys: &Evaluated, massless: &[bool]) -> bool {
    match inertia {
        StiffnessInertia::PositiveDefinite => false,
        _ if sys.n <= STABILITY_CHECK_MAX_DOFS => {
            matches!(instability(sys, massless), Ok(Some(_)))
        }
        StiffnessInertia::Negative(_) => true,
        StiffnessInertia::Undecided => false,
    }
}

/// W0201 at the model's name where it is unstable at `values` ([`instability`], from the
/// eigenvalues of the whole system, up to [`STABILITY_CHECK_MAX_DOFS`]; above, from K's
/// inertia by [`stiffness_inertia`]); None where it is stable, where the eigenvalues cannot be
/// computed (the caller reports its own errors), and above the limit where K's factor cannot
/// tell.
pub fn instability_warning(
    model: &havoc_model::Model,
    eqs: &havoc_model::Equations,
    values: &[f64],
) -> Option<havoc_model::Diagnostic> {
    if eqs.n() > STABILITY_CHECK_MAX_DOFS {
        let plan = havoc_model::plan::Plan::for_equations(eqs);
        let k = eqs.k.map(|e| e.eval(values));
        return match stiffness_inertia(&plan, &k) {
            StiffnessInertia::Negative(count) => {
                Some(havoc_model::warnings::negative_stiffness(model, count))
            }
            StiffnessInertia::PositiveDefinite | StiffnessInertia::Undecided => None,
        };
    }
    let u = instability(&eqs.evaluate(values), &eqs.massless).ok()??;
    Some(havoc_model::warnings::unstable(
        model,
        u.growth_rate,
        u.freq_hz,
    ))
}

/// Eigenvalues this small against the largest are indistinguishable from 0
/// after the rounding of a backward-stable eigensolver (about ε × the
/// largest, with room for the size of the problem): rigid-body modes.
fn rounding_floor(magnitudes: impl Iterator<Item = f64>) -> f64 {
    1e3 * f64::EPSILON * magnitudes.fold(0.0, f64::max)
}

/// One damped mode: a complex eigenvalue pair of the first-order system.
#[derive(Clone, Debug)]
pub struct DampedMode {
    /// Undamped-equivalent natural frequency |λ|/2π (Hz).
    pub natural_hz: f64,
    /// Damped natural frequency Im λ/2π (Hz); 0 for an overdamped (real) mode.
    pub damped_hz: f64,
    /// Damping ratio −Re λ/|λ|.
    pub damping_ratio: f64,
    /// The eigenvalue (1/s).
    pub eigenvalue: num_complex::Complex64,
    /// The mode shape over all DOFs, scaled so its largest entry is 1.
    pub shape: Vec<num_complex::Complex64>,
}

impl DampedMode {
    /// The mode of eigenvalue `lambda` (1/s) and shape `shape` over the DOFs, which is scaled
    /// so that its largest entry is 1.
    pub fn new(
        lambda: num_complex::Complex64,
        mut shape: Vec<num_complex::Complex64>,
    ) -> DampedMode {
        let largest = shape
            .iter()
            .copied()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .unwrap_or(num_complex::Complex64::new(1.0, 0.0));
        if largest.norm() > 0.0 {
            for s in &mut shape {
                *s /= largest;
            }
        }
        let norm = lambda.norm();
        DampedMode {
            natural_hz: norm / (2.0 * std::f64::consts::PI),
            damped_hz: lambda.im.max(0.0) / (2.0 * std::f64::consts::PI),
            // `+ 0.0` turns the −0 of an undamped mode into 0.
            damping_ratio: if norm > 0.0 {
                -lambda.re / norm + 0.0
            } else {
                0.0
            },
            eigenvalue: lambda,
            shape,
        }
    }
}

/// Damped modes from the eigenvalues of the state matrix (massless nodes are
/// first-order states there, see [`crate::timedomain`]). Oscillatory modes
/// are listed once (positive imaginary part), sorted by natural frequency.
pub fn damped_modes(sys: &Evaluated, massless: &[bool]) -> Result<Vec<DampedMode>, ModalError> {
    use num_complex::Complex64;
    require_dense("the dense damped modes", sys.n)?;
    let ss = crate::timedomain::StateSpace::new(sys, massless)?;
    let size = ss.a.nrows();
    let a = faer::Mat::<f64>::from_fn(size, size, |i, j| ss.a[(i, j)]);
    let eig = a
        .eigen()
        .map_err(|e| ModalError::NoConvergence(format!("{e:?}")))?;
    let values = eig.S();
    let vectors = eig.U();
    let mut modes = Vec::new();
    let noise =
        rounding_floor((0..size).map(|k| Complex64::new(values[k].re, values[k].im).norm()));
    for k in 0..size {
        let l = values[k];
        let lambda = Complex64::new(l.re, l.im);
        let lambda = if lambda.norm() <= noise {
            Complex64::new(0.0, 0.0)
        } else {
            lambda
        };
        if lambda.im < -1e-9 * lambda.norm() {
            continue; // the conjugate of a listed mode
        }
        let mut shape = vec![Complex64::new(0.0, 0.0); ss.n];
        let nm = ss.massive.len();
        for (i, &d) in ss.massive.iter().enumerate() {
            let v = vectors[(i, k)];
            shape[d] = Complex64::new(v.re, v.im);
        }
        for (i, &d) in ss.nodes.iter().enumerate() {
            let v = vectors[(2 * nm + i, k)];
            shape[d] = Complex64::new(v.re, v.im);
        }
        modes.push(DampedMode::new(lambda, shape));
    }
    modes.sort_by(|a, b| a.natural_hz.total_cmp(&b.natural_hz));
    Ok(modes)
}
