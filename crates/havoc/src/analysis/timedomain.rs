//! Time-domain simulation of M q'' + C q' + K q = kb x0 + cb x0'.
//!
//! Massless nodes have no inertia, so their equations are first order:
//! C_nn q̇_n = kb_n x0 + cb_n ẋ0 − K_nm q_m − K_nn q_n − C_nm v_m, which needs
//! C_nn invertible (the checker's damping-path rule). The state is
//! z = (q_m, v_m, q_n), with ż = A z + B₀ x0 + B₁ ẋ0.
//!
//! Discretisation is exact by the matrix exponential: for a sampled input,
//! with the input linear between samples (first-order hold, Van Loan's block
//! exponential); for a sine, by appending the sine's own oscillator to the
//! state, so the stepping is exact at any step size.

use nalgebra::{DMatrix, DVector};

use havoc_model::Evaluated;

pub use crate::modal::ModalError;

/// Why a sampled record has no periodic steady state.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PeriodicError {
    /// A rigid-body or undamped mode never forgets the start.
    #[error("the model has a mode that does not decay (rigid-body or undamped), so a sampled record has no periodic steady state")]
    NonDecayingMode,
    /// More samples than the period's power can count.
    #[error("the record is too long")]
    TooLong,
    /// I − Φᴺ is singular.
    #[error("the periodic steady state is singular for this record length")]
    Singular,
}

/// What a sampled handle record measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputKind {
    /// Displacement x0 (m).
    Displacement,
    /// Velocity ẋ0 (m/s).
    Velocity,
    /// Acceleration ẍ0 (m/s²).
    Acceleration,
}

/// The time average of a record linear between its samples: the trapezoid rule over the
/// record's span, so the end samples count half (a record of whole periods of a sine averages
/// to zero however its ends fall on the samples).
pub fn time_average(samples: &[f64]) -> f64 {
    match samples {
        [] => 0.0,
        [only] => *only,
        [first, .., last] => {
            let inner: f64 = samples.iter().sum::<f64>() - 0.5 * (first + last);
            inner / (samples.len() - 1) as f64
        }
    }
}

/// The handle's displacement and velocity from a record of its `kind` sampled every `dt`,
/// integrated exactly for a record linear between samples (a velocity piecewise quadratic, a
/// displacement piecewise cubic), from the initial values `x_start` and `v_start`.
pub fn integrate_handle(
    kind: InputKind,
    record: &[f64],
    dt: f64,
    x_start: f64,
    v_start: f64,
) -> (Vec<f64>, Vec<f64>) {
    let n = record.len();
    let (mut x, mut v) = (vec![0.0; n], vec![0.0; n]);
    match kind {
        InputKind::Displacement => {
            x.copy_from_slice(record);
            for (k, rate) in v.iter_mut().enumerate() {
                // The rate of the segment that starts at the sample (the last: that ends there).
                let (a, b) = if k + 1 < n {
                    (k, k + 1)
                } else {
                    (k.saturating_sub(1), k)
                };
                *rate = if n > 1 {
                    (record[b] - record[a]) / dt
                } else {
                    0.0
                };
            }
        }
        InputKind::Velocity => {
            v.copy_from_slice(record);
            x[0] = x_start;
            for k in 1..n {
                x[k] = x[k - 1] + 0.5 * (record[k - 1] + record[k]) * dt;
            }
        }
        InputKind::Acceleration => {
            x[0] = x_start;
            v[0] = v_start;
            for k in 1..n {
                let (a0, a1) = (record[k - 1], record[k]);
                v[k] = v[k - 1] + 0.5 * (a0 + a1) * dt;
                x[k] = x[k - 1] + v[k - 1] * dt + (2.0 * a0 + a1) * dt * dt / 6.0;
            }
        }
    }
    (x, v)
}

/// The first-order form of a model's equations.
#[derive(Clone, Debug)]
pub struct StateSpace {
    /// Number of DOFs.
    pub n: usize,
    /// DOF indices of the massive DOFs (positions and velocities in the state).
    pub massive: Vec<usize>,
    /// DOF indices of the massless nodes (positions only in the state).
    pub nodes: Vec<usize>,
    /// State matrix.
    pub a: DMatrix<f64>,
    /// Input matrix, columns (x0, ẋ0).
    pub b: DMatrix<f64>,
}

fn pick(a: &DMatrix<f64>, rows: &[usize], cols: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), cols.len(), |i, j| a[(rows[i], cols[j])])
}

fn pick_vec(v: &[f64], rows: &[usize]) -> DVector<f64> {
    DVector::from_fn(rows.len(), |i, _| v[rows[i]])
}

impl StateSpace {
    /// Builds the state-space form; `massless[i]` marks junction nodes.
    pub fn new(sys: &Evaluated, massless: &[bool]) -> Result<StateSpace, ModalError> {
        let n = sys.n;
        crate::modal::require_dense("the time domain's state space", n)?;
        let m = DMatrix::from_row_slice(n, n, &sys.m.to_dense());
        let c = DMatrix::from_row_slice(n, n, &sys.c.to_dense());
        let k = DMatrix::from_row_slice(n, n, &sys.k.to_dense());
        let massive: Vec<usize> = (0..n).filter(|&i| !massless[i]).collect();
        let nodes: Vec<usize> = (0..n).filter(|&i| massless[i]).collect();
        let (nm, nn) = (massive.len(), nodes.len());
        let mmm = pick(&m, &massive, &massive);
        let minv = mmm.try_inverse().ok_or(ModalError::MassSingular)?;
        let (kmm, cmm) = (pick(&k, &massive, &massive), pick(&c, &massive, &massive));
        let (kbm, cbm) = (pick_vec(&sys.kb, &massive), pick_vec(&sys.cb, &massive));
        let size = 2 * nm + nn;
        let mut a = DMatrix::zeros(size, size);
        let mut b = DMatrix::zeros(size, 2);
        for i in 0..nm {
            a[(i, nm + i)] = 1.0;
        }
        // Rows of v̇ (before the nodes' contribution).
        let mut acc_q = -kmm;
        let mut acc_v = -cmm;
        let mut acc_n = DMatrix::zeros(nm, nn);
        let mut acc_x0 = kbm;
        let mut acc_dx0 = cbm;
        if nn > 0 {
            let cnn = pick(&c, &nodes, &nodes);
            let g = cnn.try_inverse().ok_or(ModalError::NodeWithoutDamping)?;
            let (knm, cnm, knn) = (
                pick(&k, &nodes, &massive),
                pick(&c, &nodes, &massive),
                pick(&k, &nodes, &nodes),
            );
            let (kmn, cmn) = (pick(&k, &massive, &nodes), pick(&c, &massive, &nodes));
            let (kbn, cbn) = (pick_vec(&sys.kb, &nodes), pick_vec(&sys.cb, &nodes));
            // q̇_n = G (kb_n x0 + cb_n ẋ0 − K_nm q_m − C_nm v_m − K_nn q_n)
            let dn_q = -(&g * &knm);
            let dn_v = -(&g * &cnm);
            let dn_n = -(&g * &knn);
            let dn_x0 = &g * &kbn;
            let dn_dx0 = &g * &cbn;
            // −C_mn q̇_n enters the massive rows.
            acc_q -= &cmn * &dn_q;
            acc_v -= &cmn * &dn_v;
            acc_n = -kmn - &cmn * &dn_n;
            acc_x0 -= &cmn * &dn_x0;
            acc_dx0 -= &cmn * &dn_dx0;
            let r0 = 2 * nm;
            a.view_mut((r0, 0), (nn, nm)).copy_from(&dn_q);
            a.view_mut((r0, nm), (nn, nm)).copy_from(&dn_v);
            a.view_mut((r0, r0), (nn, nn)).copy_from(&dn_n);
            b.view_mut((r0, 0), (nn, 1)).copy_from(&dn_x0);
            b.view_mut((r0, 1), (nn, 1)).copy_from(&dn_dx0);
        }
        a.view_mut((nm, 0), (nm, nm)).copy_from(&(&minv * acc_q));
        a.view_mut((nm, nm), (nm, nm)).copy_from(&(&minv * acc_v));
        if nn > 0 {
            a.view_mut((nm, 2 * nm), (nm, nn))
                .copy_from(&(&minv * acc_n));
        }
        b.view_mut((nm, 0), (nm, 1)).copy_from(&(&minv * acc_x0));
        b.view_mut((nm, 1), (nm, 1)).copy_from(&(&minv * acc_dx0));
        Ok(StateSpace {
            n,
            massive,
            nodes,
            a,
            b,
        })
    }

    /// The DOF displacements in a state vector.
    pub fn dofs_of(&self, z: &DVector<f64>, q: &mut [f64]) {
        let nm = self.massive.len();
        for (i, &d) in self.massive.iter().enumerate() {
            q[d] = z[i];
        }
        for (i, &d) in self.nodes.iter().enumerate() {
            q[d] = z[2 * nm + i];
        }
    }

    /// The slowest decay rate of the free response (1/s): −max Re λ(A).
    pub fn slowest_decay_rate(&self) -> f64 {
        let eig = self.a.clone().complex_eigenvalues();
        eig.iter().map(|l| -l.re).fold(f64::INFINITY, f64::min)
    }

    /// Simulates the response to a sampled input on a uniform grid of step
    /// `dt`, from rest; the input is linear between samples. Calls `sink`
    /// with (t, DOF displacements) at every sample.
    pub fn simulate_samples(&self, x0: &[f64], dt: f64, sink: impl FnMut(f64, &[f64])) {
        let step = SampledStep::new(self, dt);
        step.run(self, DVector::zeros(self.a.nrows()), x0, dt, sink);
    }

    /// The same system driven by the handle's velocity or acceleration instead of its
    /// displacement: the handle's displacement (and for an acceleration its velocity) become
    /// states, x0' = v0, v0' = a0, appended after the model's own, so that an input linear
    /// between samples is integrated exactly by the same first-order hold. Displacement gives
    /// the system itself.
    pub fn driven_by(&self, kind: InputKind) -> StateSpace {
        let size = self.a.nrows();
        let extra = match kind {
            InputKind::Displacement => return self.clone(),
            InputKind::Velocity => 1,
            InputKind::Acceleration => 2,
        };
        let mut a = DMatrix::zeros(size + extra, size + extra);
        let mut b = DMatrix::zeros(size + extra, 2);
        a.view_mut((0, 0), (size, size)).copy_from(&self.a);
        // ż = A z + B₀ x0 + B₁ ẋ0, with x0 the first appended state.
        a.view_mut((0, size), (size, 1))
            .copy_from(&self.b.column(0));
        match kind {
            InputKind::Velocity => {
                b.view_mut((0, 0), (size, 1)).copy_from(&self.b.column(1));
                b[(size, 0)] = 1.0;
            }
            _ => {
                a.view_mut((0, size + 1), (size, 1))
                    .copy_from(&self.b.column(1));
                a[(size, size + 1)] = 1.0;
                b[(size + 1, 0)] = 1.0;
            }
        }
        StateSpace {
            n: self.n,
            massive: self.massive.clone(),
            nodes: self.nodes.clone(),
            a,
            b,
        }
    }

    /// The DOF velocities in a state vector: the massive DOFs' velocity states, and the
    /// nodes' from their first-order equations (ż's node rows).
    pub fn velocities_of(&self, z: &DVector<f64>, zdot: &DVector<f64>, v: &mut [f64]) {
        let nm = self.massive.len();
        for (i, &d) in self.massive.iter().enumerate() {
            v[d] = z[nm + i];
        }
        for (i, &d) in self.nodes.iter().enumerate() {
            v[d] = zdot[2 * nm + i];
        }
    }

    /// ż = A z + B (u, u̇): the state's rate for the input value `u` and rate `rate`.
    pub fn rate_of(&self, z: &DVector<f64>, u: f64, rate: f64) -> DVector<f64> {
        &self.a * z + self.b.column(0) * u + self.b.column(1) * rate
    }

    /// Simulates from state `z0` the response to samples `u` (linear between them) on a
    /// uniform grid of step `dt`; calls `sink(k, state)` at every sample.
    pub fn simulate_states(
        &self,
        z0: DVector<f64>,
        u: &[f64],
        dt: f64,
        mut sink: impl FnMut(usize, &DVector<f64>),
    ) {
        let step = SampledStep::new(self, dt);
        let mut z = z0;
        for (k, &now) in u.iter().enumerate() {
            sink(k, &z);
            let Some(&next) = u.get(k + 1) else { break };
            z = step.advance(&z, now, next, dt);
        }
    }

    /// The periodic steady state of the response to a sampled input taken as
    /// one period of a stationary signal (after the last sample the input
    /// returns linearly to the first one, one step later): the state z₀ at
    /// the start of the period that the period carries back to itself,
    /// z₀ = Φᴺ z₀ + z_N (Φᴺ the transition over the period's N steps, z_N
    /// the period's response from rest), so no start-up transient. Calls `sink` at every sample like
    /// [`StateSpace::simulate_samples`]. Fails when a mode does not decay
    /// (a rigid-body or undamped mode), which has no periodic steady state.
    pub fn simulate_samples_periodic(
        &self,
        x0: &[f64],
        dt: f64,
        sink: impl FnMut(f64, &[f64]),
    ) -> Result<(), PeriodicError> {
        let size = self.a.nrows();
        let Some(&first) = x0.first() else {
            return Ok(());
        };
        // A mode whose decay over the period is below rounding makes I − Φᴺ
        // singular in all but name.
        let period_s = x0.len() as f64 * dt;
        let decays = self.slowest_decay_rate() * period_s > 1e-9; // false for NaN too
        if !decays {
            return Err(PeriodicError::NonDecayingMode);
        }
        let step = SampledStep::new(self, dt);
        let mut period: Vec<f64> = x0.to_vec();
        period.push(first);
        let mut z_end = DVector::zeros(size);
        for pair in period.windows(2) {
            z_end = step.advance(&z_end, pair[0], pair[1], dt);
        }
        let steps = u32::try_from(x0.len()).map_err(|_| PeriodicError::TooLong)?;
        let phi_period = step.phi.pow(steps);
        let z0 = (DMatrix::identity(size, size) - phi_period)
            .lu()
            .solve(&z_end)
            .filter(|z| z.iter().all(|v| v.is_finite()))
            .ok_or(PeriodicError::Singular)?;
        step.run(self, z0, x0, dt, sink);
        Ok(())
    }

    /// Simulates x0 = amplitude · sin(2π f t) from rest, exactly: the sine's
    /// oscillator is part of the state. Calls `sink` with (t, DOFs) at each of
    /// `steps + 1` samples spaced `dt`.
    pub fn simulate_sine(
        &self,
        freq_hz: f64,
        amplitude: f64,
        dt: f64,
        steps: usize,
        mut sink: impl FnMut(f64, &[f64]),
    ) {
        let size = self.a.nrows();
        let w = 2.0 * std::f64::consts::PI * freq_hz;
        // Extra states s = sin(ωt), c = cos(ωt): ṡ = ω c, ċ = −ω s; x0 = a s, ẋ0 = a ω c.
        let mut big = DMatrix::zeros(size + 2, size + 2);
        big.view_mut((0, 0), (size, size)).copy_from(&self.a);
        for i in 0..size {
            big[(i, size)] = self.b[(i, 0)] * amplitude;
            big[(i, size + 1)] = self.b[(i, 1)] * amplitude * w;
        }
        big[(size, size + 1)] = w;
        big[(size + 1, size)] = -w;
        let step = (big * dt).exp();
        let mut z = DVector::zeros(size + 2);
        z[size + 1] = 1.0; // s(0) = 0, c(0) = 1
        let mut q = vec![0.0; self.n];
        let mut state = DVector::zeros(size);
        for k in 0..=steps {
            state.copy_from(&z.rows(0, size));
            self.dofs_of(&state, &mut q);
            sink(k as f64 * dt, &q);
            z = &step * &z;
        }
    }
}

/// The exact one-step update for an input linear between samples:
/// z ← Φ z + Γ₀B (x0, ẋ0) + Γ₁B₀ ẋ0 with ẋ0 the slope of the step
/// (Van Loan's block exponential).
struct SampledStep {
    phi: DMatrix<f64>,
    g0b: DMatrix<f64>,
    g1b0: DMatrix<f64>,
}

impl SampledStep {
    fn new(ss: &StateSpace, dt: f64) -> SampledStep {
        let size = ss.a.nrows();
        // exp([[A, B, 0], [0, 0, I], [0, 0, 0]] dt) = [[Φ, Γ₀B, Γ₁B], ...]
        let aug = size + 4;
        let mut big = DMatrix::zeros(aug, aug);
        big.view_mut((0, 0), (size, size)).copy_from(&ss.a);
        big.view_mut((0, size), (size, 2)).copy_from(&ss.b);
        big[(size, size + 2)] = 1.0;
        big[(size + 1, size + 3)] = 1.0;
        let e = (big * dt).exp();
        SampledStep {
            phi: e.view((0, 0), (size, size)).into_owned(),
            g0b: e.view((0, size), (size, 2)).into_owned(),
            g1b0: e.view((0, size + 2), (size, 1)).into_owned(),
        }
    }

    /// The state one step later, the input going linearly from `u` to `next`.
    fn advance(&self, z: &DVector<f64>, u: f64, next: f64, dt: f64) -> DVector<f64> {
        let rate = (next - u) / dt;
        let forced =
            self.g0b.column(0) * u + self.g0b.column(1) * rate + self.g1b0.column(0) * rate;
        &self.phi * z + forced
    }

    /// Steps from `z` through the samples, calling `sink` at each.
    fn run(
        &self,
        ss: &StateSpace,
        mut z: DVector<f64>,
        x0: &[f64],
        dt: f64,
        mut sink: impl FnMut(f64, &[f64]),
    ) {
        let mut q = vec![0.0; ss.n];
        for (k, &u) in x0.iter().enumerate() {
            ss.dofs_of(&z, &mut q);
            sink(k as f64 * dt, &q);
            let Some(&next) = x0.get(k + 1) else { break };
            z = self.advance(&z, u, next, dt);
        }
    }
}

/// Steady-state complex gain of every DOF for x0 = sin(2π f t), from a
/// simulation from rest: run until the transient has decayed below `1e-7`
/// of its start, then fit a·sin + b·cos over a whole number of periods.
pub fn steady_state_gains(ss: &StateSpace, freq_hz: f64) -> Vec<num_complex::Complex64> {
    let per_period = 64usize;
    let dt = 1.0 / (freq_hz * per_period as f64);
    let decay = ss.slowest_decay_rate().max(1e-3);
    let settle = (1e7f64.ln() / decay).min(600.0);
    let settle_periods = (settle * freq_hz).ceil() as usize;
    let fit_periods = 4usize;
    let steps = (settle_periods + fit_periods) * per_period;
    let fit_from = settle_periods * per_period;
    let w = 2.0 * std::f64::consts::PI * freq_hz;
    let n = ss.n;
    // Normal equations of the 2-parameter least-squares fit, per DOF.
    let (mut ss_, mut sc, mut cc) = (0.0, 0.0, 0.0);
    let mut ys = vec![0.0; n];
    let mut yc = vec![0.0; n];
    ss.simulate_sine(freq_hz, 1.0, dt, steps, |t, q| {
        let k = (t / dt).round() as usize;
        if k < fit_from {
            return;
        }
        let (s, c) = (w * t).sin_cos();
        ss_ += s * s;
        sc += s * c;
        cc += c * c;
        for i in 0..n {
            ys[i] += q[i] * s;
            yc[i] += q[i] * c;
        }
    });
    let det = ss_ * cc - sc * sc;
    (0..n)
        .map(|i| {
            // y = α sin + β cos = Im(H e^{iωt}) with H = α + iβ.
            let alpha = (ys[i] * cc - yc[i] * sc) / det;
            let beta = (yc[i] * ss_ - ys[i] * sc) / det;
            num_complex::Complex64::new(alpha, beta)
        })
        .collect()
}
