//! The interpreter back end: numeric equations at one parameter set, solved
//! per frequency by walking the elimination plan.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use havoc_model::{Equations, Evaluated};

use crate::plan::{Plan, SlotPlaces, Substitution};
use crate::solve::program::{Program, SystemTerms};

/// Why a frequency point could not be solved: havoc-core's, shared by every back end.
pub use havoc_core::SolveError;

/// The response at one frequency, per unit input motion.
#[derive(Clone, Debug, PartialEq)]
pub struct Response {
    /// Every DOF's motion over the input motion.
    pub dofs: Vec<Complex64>,
    /// Every output's ratio.
    pub outputs: Vec<Complex64>,
    /// The force the input exerts on the model, per unit input displacement (N/m).
    pub input_force: Complex64,
}

impl Response {
    /// Driving-point mechanical impedance F/V at the input (N·s/m).
    pub fn impedance(&self, omega: f64) -> Complex64 {
        impedance(self.input_force, omega)
    }

    /// Apparent mass F/A at the input (kg).
    pub fn apparent_mass(&self, omega: f64) -> Complex64 {
        apparent_mass(self.input_force, omega)
    }
}

/// Driving-point mechanical impedance F/V (N·s/m) from the input's force per unit input
/// displacement at ω (rad/s).
pub fn impedance(input_force: Complex64, omega: f64) -> Complex64 {
    input_force / Complex64::new(0.0, omega)
}

/// Apparent mass F/A (kg) from the input's force per unit input displacement at ω (rad/s).
pub fn apparent_mass(input_force: Complex64, omega: f64) -> Complex64 {
    input_force / Complex64::new(-omega * omega, 0.0)
}

/// Up to this many DOFs an unsafe pivot falls back to a dense LU; above, to a sparse one,
/// since a dense Z needs n² memory (1.6 GB at 10,000 DOFs).
pub const DENSE_FALLBACK_MAX_DOFS: usize = 400;

/// A model evaluated at one parameter set, ready to solve at any frequency.
#[derive(Clone, Debug)]
pub struct Solver {
    system: Evaluated,
    plan: std::sync::Arc<Plan>,
    program: std::sync::Arc<Program>,
    terms: SystemTerms,
    m: Vec<f64>,
    c: Vec<f64>,
    k: Vec<f64>,
    /// Where the slots read M, C and K.
    places: SystemPlaces,
    work: Vec<Complex64>,
    /// The pivots' reciprocals as the last factor formed them, one per column.
    recips: Vec<Complex64>,
    rhs: Vec<Complex64>,
    dofs: Vec<Complex64>,
    n_outputs: usize,
    /// The batched walk's buffers from its last pass, kept for the next (see
    /// [`WalkScratch`]).
    pub(crate) walk_scratch: WalkScratch,
    /// Pivots that failed the safety check since construction (dense fallbacks).
    pub fallbacks: usize,
    /// The work within which the batched walk projects the outputs, none where it keeps
    /// the factor ([`OutputWalk`] decided, see [`Solver::with_output_walk`]).
    projection_limit: Option<usize>,
}

/// Entries (of one block's registers of frequencies each) the projected walk's rings of term
/// values may hold whatever the kept factor's size: 1 MB at 2 × 8 lanes, so that the guard on
/// their memory (see [`OutputWalk::Projected`]) never turns a small model's projection away.
pub const PROJECTED_RING_ENTRIES: usize = 4_096;

/// The projected walk's work (its terms' multiply-adds per register), asked for, may be at
/// most this many times the kept factor's and DOFs' entries (or [`PROJECTED_RING_ENTRIES`]):
/// a step takes 16 to 24 bytes where a kept entry takes a block's registers (256 bytes at
/// 2 × 8 lanes), so the projection never needs more memory than the walk it replaces.
pub const PROJECTED_WORK_PER_ENTRY: usize = 8;

/// How [`Solver::outputs_batched`] forms the outputs from the factorisation: the same values
/// to rounding either way.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OutputWalk {
    /// [`OutputWalk::Projected`] where the output terms' substitutions take no more
    /// complex multiply-adds than the backward pass and y's stores (one per entry of the
    /// factor below its diagonal and one per DOF), [`OutputWalk::KeptFactor`] otherwise:
    /// the same test at each parameter set the solver is renewed at. Measured on a Zen 5
    /// (2026-12-25, 2 × 8 lanes a block): a chain's one output projected took 0.73–0.75× the
    /// kept factor's time a point at 100 DOFs and 0.74–0.78× at 10,000; a tree's (its output's
    /// terms reach the path to the root only) 0.65–0.68× at 100 and 0.57× at 10,000;
    /// hand8_isolator_dva, 11 DOFs and six outputs of one term each, 1.11–1.22× (so it keeps
    /// the factor), and 1.36–1.38× (best and median of six alternated runs) once the kept
    /// factor's walk formed only the DOFs the outputs need.
    #[default]
    Auto,
    /// The factor kept for a backward substitution that gives the DOFs the outputs read
    /// (and those these depend on; the others are not formed, as in the compiled kernels),
    /// the outputs combined from them.
    KeptFactor,
    /// Each output term's coefficients substituted forward beside the right-hand side as the
    /// walk factors, its value the sum of their products with D⁻¹ L⁻¹ b: no backward pass
    /// and no factor kept. DOFs are not formed, so the test that each is finite becomes one
    /// of every value of D⁻¹ L⁻¹ b and every output. Not taken, even when asked for, where
    /// the terms' rings of values would hold more than [`PROJECTED_RING_ENTRIES`] entries
    /// and more than the kept factor and DOFs do (many output terms over a wide elimination
    /// tree), or their steps would be more than [`PROJECTED_WORK_PER_ENTRY`] times as many
    /// (many terms over a large factor): the kept factor's walk is then the one whose memory
    /// is bounded by the model's.
    Projected,
}

/// Where the plan's slots read M's, C's and K's stored values, found once for their patterns:
/// a solver renewed at another parameter set gathers its slots without a search per slot and
/// matrix (which took 3 % of an interpreted Monte Carlo).
#[derive(Clone, Debug)]
struct SystemPlaces([SlotPlaces; 3]);

impl SystemPlaces {
    fn new(plan: &Plan, system: &Evaluated) -> SystemPlaces {
        SystemPlaces([&system.m, &system.c, &system.k].map(|mat| SlotPlaces::new(plan, mat)))
    }

    /// Whether `system`'s matrices are on the patterns the places are of.
    fn fit(&self, plan: &Plan, system: &Evaluated) -> bool {
        let [m, c, k] = &self.0;
        m.fit(plan, &system.m) && c.fit(plan, &system.c) && k.fit(plan, &system.k)
    }

    /// M, C and K of `system` (on the places' patterns) on the slots, into `(m, c, k)`.
    fn gather(&self, system: &Evaluated, out: [&mut Vec<f64>; 3]) {
        let matrices = [&system.m, &system.c, &system.k];
        for ((mat, places), out) in matrices.into_iter().zip(&self.0).zip(out) {
            places.gather(mat, out);
        }
    }
}

/// The batched walk's buffers, typed by the instruction set they were made for, kept between
/// passes: a Monte Carlo solves one short grid per sample, where allocating and zeroing the
/// factor's registers cost as much as a tenth of the walk. Every entry is written before it
/// is read (see the walk's program), so a buffer's old values never reach a result; beside
/// them, the flags of the frequencies the scalar path solves again (each set by the walk). A
/// clone starts without them.
#[derive(Default)]
pub(crate) struct WalkScratch(
    pub(crate) Option<Box<dyn std::any::Any + Send + Sync>>,
    pub(crate) Vec<bool>,
);

impl Clone for WalkScratch {
    fn clone(&self) -> WalkScratch {
        WalkScratch(None, Vec::new())
    }
}

impl std::fmt::Debug for WalkScratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "WalkScratch(kept)"
        } else {
            "WalkScratch(none)"
        })
    }
}

impl Solver {
    /// Evaluates the equations at `values` and plans the elimination.
    pub fn new(eqs: &Equations, values: &[f64]) -> Solver {
        let plan = std::sync::Arc::new(Plan::for_equations(eqs));
        Solver::with_plan(eqs.evaluate(values), plan, eqs.outputs.len())
    }

    /// A solver for evaluated matrices with a plan made for their pattern.
    pub fn with_plan(system: Evaluated, plan: std::sync::Arc<Plan>, n_outputs: usize) -> Solver {
        let program = std::sync::Arc::new(Program::new(&plan));
        Solver::with_program(system, plan, program, n_outputs)
    }

    /// [`Solver::with_plan`] with the plan's batched layout made already (shared by the
    /// solvers of many parameter sets).
    pub(crate) fn with_program(
        system: Evaluated,
        plan: std::sync::Arc<Plan>,
        program: std::sync::Arc<Program>,
        n_outputs: usize,
    ) -> Solver {
        let n = system.n;
        let places = SystemPlaces::new(&plan, &system);
        let (mut m, mut c, mut k) = (Vec::new(), Vec::new(), Vec::new());
        places.gather(&system, [&mut m, &mut c, &mut k]);
        let slots = plan.slots.len();
        Solver {
            terms: SystemTerms::new(&plan, &program, &system, (&k, &m, &c)),
            program,
            system,
            m,
            c,
            k,
            places,
            work: vec![Complex64::new(0.0, 0.0); slots],
            recips: vec![Complex64::new(0.0, 0.0); n],
            rhs: vec![Complex64::new(0.0, 0.0); n],
            dofs: vec![Complex64::new(0.0, 0.0); n],
            plan,
            n_outputs,
            walk_scratch: WalkScratch::default(),
            fallbacks: 0,
            projection_limit: None,
        }
        .with_output_walk(OutputWalk::Auto)
    }

    /// This solver with the batched walk's outputs formed as `walk` says.
    pub fn with_output_walk(mut self, walk: OutputWalk) -> Solver {
        let (lanes, n) = (&self.program.lanes, self.system.n);
        let kept_entries = (lanes.len + n).max(PROJECTED_RING_ENTRIES);
        let rings_fit = self.system.term_output.len() * lanes.vector_ring <= kept_entries;
        self.projection_limit = match walk {
            OutputWalk::KeptFactor => None,
            _ if !rings_fit => None,
            OutputWalk::Auto => Some(lanes.row_of.len() + n),
            OutputWalk::Projected => Some(PROJECTED_WORK_PER_ENTRY * kept_entries),
        };
        self.terms
            .project(&self.plan, &self.program, self.projection_limit);
        self
    }

    /// Whether the batched walk projects the outputs (see [`OutputWalk`]).
    pub fn projects_outputs(&self) -> bool {
        self.terms.projection.is_some()
    }

    /// The solver of another parameter set's equations on the same plan, made in this one's
    /// allocations (`system` of the equations the plan was made for): as a new solver, its
    /// fallback count at zero.
    pub fn renew(&mut self, system: &Evaluated) {
        self.system.assign_from(system);
        let plan = &*self.plan;
        if !self.places.fit(plan, &self.system) {
            self.places = SystemPlaces::new(plan, &self.system);
        }
        self.places
            .gather(&self.system, [&mut self.m, &mut self.c, &mut self.k]);
        self.terms.fill(
            plan,
            &self.program,
            &self.system,
            (&self.k, &self.m, &self.c),
        );
        self.terms
            .project(plan, &self.program, self.projection_limit);
        self.fallbacks = 0;
    }

    /// The shared plan.
    pub fn plan(&self) -> &std::sync::Arc<Plan> {
        &self.plan
    }

    /// The numeric equations it solves.
    pub fn system(&self) -> &Evaluated {
        &self.system
    }

    /// The plan laid out for the batched walk.
    pub(crate) fn program(&self) -> &Program {
        &self.program
    }

    /// The system's right-hand side and outputs in the plan's order.
    pub(crate) fn terms(&self) -> &SystemTerms {
        &self.terms
    }

    /// K, M and C on the plan's slots (the order of [`Plan::slots`]).
    pub fn slot_values(&self) -> (&[f64], &[f64], &[f64]) {
        (&self.k, &self.m, &self.c)
    }

    /// Number of DOFs.
    pub fn n(&self) -> usize {
        self.system.n
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.n_outputs
    }

    /// Factors Z(ω) = L D Lᵀ in place along the plan; false if a pivot was
    /// not safe (the caller then solves densely). The steps are the batched walk's flat
    /// program (32-bit indices in the order they are read), the arithmetic the scalar one.
    #[inline(always)]
    fn factor(&mut self, omega: f64) -> bool {
        let w2 = omega * omega;
        // Local slices: a store into the factor cannot then be taken for one into the
        // solver's own fields, whose buffers would be reloaded after every update.
        let Solver {
            work,
            recips,
            k,
            m,
            c,
            program,
            terms,
            ..
        } = self;
        let (work, k, m, c) = (&mut work[..], &k[..], &m[..], &c[..]);
        for (((a, &ks), &ms), &cs) in work.iter_mut().zip(k).zip(m).zip(c) {
            *a = Complex64::new(ks - w2 * ms, omega * cs);
        }
        let program: &Program = program;
        let columns = program.column_start.windows(2);
        let updates = program.target_start.windows(2);
        for (col, (span, update_span)) in columns.zip(updates).enumerate() {
            let (diag, end) = (span[0] as usize, span[1] as usize);
            let column = diag..end;
            let Some(inv) = safe_pivot_recip(
                terms.floors[col],
                work[diag],
                omega,
                (&k[column.clone()], &m[column.clone()], &c[column]),
            ) else {
                return false;
            };
            recips[col] = inv;
            let targets = &program.targets[update_span[0] as usize..update_span[1] as usize];
            // Every update lands in a later column (checked as the program is laid out).
            let (this, later) = work.split_at_mut(end);
            let rows = &mut this[diag + 1..];
            if let ([a], &[target]) = (&mut *rows, targets) {
                // One row below the diagonal, as most of a chain's or a tree's columns: its
                // one update, without the general loop's bookkeeping.
                let l = *a * inv;
                later[target as usize - end] -= l * *a;
                *a = l;
                continue;
            }
            // Rows last first: row a's updates read the unscaled entries of rows b ≤ a only,
            // so each row's entry is scaled (to its multiplier) once its own updates are done.
            for row in (0..rows.len()).rev() {
                let l = rows[row] * inv;
                let first = row * (row + 1) / 2;
                for (&t, &target) in rows[..=row].iter().zip(&targets[first..=first + row]) {
                    later[target as usize - end] -= l * t;
                }
                rows[row] = l;
            }
        }
        true
    }

    /// Whether some entry of Z(ω) is beyond the square of double precision (ω²·m, k or ω·c
    /// above about 1e154: far outside any model's range, such as 1e150 Hz), where no pivot can
    /// be tested: the response there is reported as not finite, not as a singular matrix.
    fn entries_overflow(&self, omega: f64) -> bool {
        let w2 = omega * omega;
        (0..self.k.len()).any(|s| {
            !Complex64::new(self.k[s] - w2 * self.m[s], omega * self.c[s])
                .norm_sqr()
                .is_finite()
        })
    }

    /// Solves with the current factors, in place on a vector in the plan's order, along a
    /// [`Substitution`]: the plan's own for the model's right-hand side (its structural zeros
    /// stay zero and are not touched), [`Plan::general_substitution`](havoc_model::plan::Plan::general_substitution) for any other.
    fn substitute(&self, steps: &Substitution, y: &mut [Complex64]) {
        // Forward: L y = b; diagonal; backward: Lᵀ z = y.
        for (k, forward) in steps.forward.iter().enumerate() {
            let yk = y[k];
            for &(i, s) in forward {
                y[i] -= self.work[s] * yk;
            }
        }
        for ((yk, &inv), &scaled) in y.iter_mut().zip(&self.recips).zip(&steps.scaled) {
            if scaled {
                *yk *= inv;
            }
        }
        for &(k, i, s) in &steps.backward {
            let t = self.work[s] * y[i];
            y[k] -= t;
        }
    }

    /// [`Solver::substitute`] along the plan's own substitution (the model's right-hand side),
    /// read from the flat program: the same steps in the same order.
    #[inline(always)]
    fn substitute_model_rhs(&self, y: &mut [Complex64]) {
        let program = &*self.program;
        let (work, scaled) = (&self.work[..], &self.plan.substitution.scaled[..]);
        let forward = &program.forward[..];
        for (k, span) in program.forward_start.windows(2).enumerate() {
            let yk = y[k];
            for &[i, s] in &forward[span[0] as usize..span[1] as usize] {
                y[i as usize] -= work[s as usize] * yk;
            }
        }
        for ((yk, &inv), &scaled) in y.iter_mut().zip(&self.recips).zip(scaled) {
            if scaled {
                *yk *= inv;
            }
        }
        for &[k, i, s] in &program.backward {
            let t = work[s as usize] * y[i as usize];
            y[k as usize] -= t;
        }
    }

    /// The factor at ω and the model's right-hand side solved on it into `x` (the DOFs in the
    /// model's order); false, with `x` untouched, where a pivot is not safe.
    #[inline(always)]
    fn factor_and_substitute(&mut self, omega: f64, x: &mut [Complex64]) -> bool {
        if !self.factor(omega) {
            return false;
        }
        let mut y = std::mem::take(&mut self.rhs);
        for (yk, &(kb, cb)) in y.iter_mut().zip(&self.terms.rhs) {
            *yk = Complex64::new(kb, omega * cb);
        }
        self.substitute_model_rhs(&mut y);
        for (&k, &yk) in self.plan.order.iter().zip(&y) {
            x[k] = yk;
        }
        self.rhs = y;
        true
    }

    /// Solves Z(ω) x = kb + iω cb for the DOF responses, into `x`.
    pub fn solve_dofs(&mut self, omega: f64, x: &mut [Complex64]) -> Result<(), SolveError> {
        let freq_hz = omega / (2.0 * std::f64::consts::PI);
        if !omega.is_finite() {
            return Err(SolveError::NotFinite { freq_hz });
        }
        // Compiled for the widest instruction set the CPU has, as the compiled models' scalar
        // solve: the same arithmetic (no operation is fused), in fewer instructions.
        let factored = havoc_core::lanes::dispatch(
            #[inline(always)]
            || self.factor_and_substitute(omega, x),
        );
        if !factored {
            self.fallbacks += 1;
            return self.solve_pivoted(omega, x);
        }
        if x.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()) {
            return Err(SolveError::NotFinite { freq_hz });
        }
        Ok(())
    }

    /// Z(ω) = K − ω²M + iωC as a dense matrix.
    /// ‖Z(ω)‖₁ from the plan's slots (the structural nonzeros, each entry of
    /// the lower triangle standing for its mirror too): O(nonzeros), where a
    /// dense Z would cost n² per frequency.
    fn sparse_one_norm(&self, omega: f64) -> f64 {
        let mut columns = vec![0.0; self.n()];
        for (i, j, z) in self.z_entries(omega) {
            let v = z.norm();
            columns[j] += v;
            if i != j {
                columns[i] += v;
            }
        }
        columns.into_iter().fold(0.0, f64::max)
    }

    /// Z(ω)'s entries on the plan's slots, (row, column, value) in the model's DOF order, one
    /// per slot: the lower triangle of the permuted factor, each standing for its mirror too.
    fn z_entries(&self, omega: f64) -> impl Iterator<Item = (usize, usize, Complex64)> + '_ {
        let order = &self.plan.order;
        self.plan.slots.iter().enumerate().map(move |(s, &(r, c))| {
            let z = Complex64::new(self.k[s] - omega * omega * self.m[s], omega * self.c[s]);
            (order[r], order[c], z)
        })
    }

    fn dense_z(&self, omega: f64) -> DMatrix<Complex64> {
        let n = self.n();
        let s = &self.system;
        DMatrix::from_fn(n, n, |i, j| {
            Complex64::new(
                s.k.at(i, j) - omega * omega * s.m.at(i, j),
                omega * s.c.at(i, j),
            )
        })
    }

    /// An estimate of the 1-norm condition number κ₁(Z(ω)) = ‖Z‖₁‖Z⁻¹‖₁
    /// (Hager and Higham's estimator on the factors: a few substitutions).
    /// log10 of it is about the number of digits the solve may lose.
    pub fn condition_estimate(&mut self, omega: f64) -> f64 {
        let n = self.n();
        let z_norm = self.sparse_one_norm(omega);
        if !self.factor(omega) {
            if n <= DENSE_FALLBACK_MAX_DOFS {
                let z = self.dense_z(omega);
                return match z.try_inverse() {
                    Some(inv) => z_norm * one_norm(&inv),
                    None => f64::INFINITY,
                };
            }
            return match self.sparse_lu(omega) {
                Ok(lu) => z_norm * hager_inverse_norm(n, |v| lu.solve_in_place(v)),
                Err(_) => f64::INFINITY,
            };
        }
        // Vectors in the plan's order: the norms do not depend on it.
        let plan = std::sync::Arc::clone(&self.plan);
        let general = &plan.general_substitution;
        z_norm * hager_inverse_norm(n, |v| self.substitute(general, v))
    }

    /// The solve when a pivot of the plan is unsafe (none where an entry of Z(ω) overflows its
    /// square: see [`Solver::entries_overflow`]): [`Solver::solve_dense`] up to
    /// [`DENSE_FALLBACK_MAX_DOFS`], a sparse LU with partial pivoting above.
    fn solve_pivoted(&self, omega: f64, x: &mut [Complex64]) -> Result<(), SolveError> {
        if self.entries_overflow(omega) {
            return Err(SolveError::not_finite_at(omega));
        }
        if self.n() <= DENSE_FALLBACK_MAX_DOFS {
            return self.solve_dense(omega, x);
        }
        let freq_hz = omega / (2.0 * std::f64::consts::PI);
        let s = &self.system;
        let b: Vec<Complex64> = (0..self.n())
            .map(|i| Complex64::new(s.kb[i], omega * s.cb[i]))
            .collect();
        let lu = self.sparse_lu(omega)?;
        x.copy_from_slice(&b);
        lu.solve_in_place(x);
        // A singular Z shows as a solution that does not satisfy the equations (or is not
        // finite); the dense path reads it from the pivots' spread instead.
        let z_norm = self.sparse_one_norm(omega);
        let x_norm = x.iter().map(|v| v.norm()).sum::<f64>();
        let b_norm = b.iter().map(|v| v.norm()).sum::<f64>();
        let residual = self.sparse_residual_norm(omega, x, &b);
        if !(x_norm.is_finite() && residual <= 1e-10 * (z_norm * x_norm + b_norm)) {
            return Err(SolveError::Singular { freq_hz });
        }
        Ok(())
    }

    /// ‖Z x − b‖₁ from the plan's slots.
    fn sparse_residual_norm(&self, omega: f64, x: &[Complex64], b: &[Complex64]) -> f64 {
        let mut r = b.iter().map(|v| -v).collect::<Vec<_>>();
        for (i, j, z) in self.z_entries(omega) {
            r[i] += z * x[j];
            if i != j {
                r[j] += z * x[i];
            }
        }
        r.iter().map(|v| v.norm()).sum()
    }

    /// Z(ω) from the plan's slots, factored by faer's sparse LU.
    fn sparse_lu(&self, omega: f64) -> Result<SparseLu, SolveError> {
        use faer::sparse::{SparseColMat, Triplet};
        let singular = SolveError::singular_at(omega);
        let mut triplets = Vec::with_capacity(2 * self.plan.slots.len());
        for (i, j, z) in self.z_entries(omega) {
            triplets.push(Triplet::new(i, j, z));
            if i != j {
                triplets.push(Triplet::new(j, i, z));
            }
        }
        let z =
            SparseColMat::<usize, Complex64>::try_new_from_triplets(self.n(), self.n(), &triplets)
                .map_err(|_| singular.clone())?;
        let lu = z.sp_lu().map_err(|_| singular)?;
        Ok(SparseLu { lu })
    }

    /// Dense LU with partial pivoting: the reference solve, and the fallback when a pivot of
    /// the plan is unsafe in a model of at most [`DENSE_FALLBACK_MAX_DOFS`].
    pub fn solve_dense(&self, omega: f64, x: &mut [Complex64]) -> Result<(), SolveError> {
        let freq_hz = omega / (2.0 * std::f64::consts::PI);
        let n = self.n();
        let s = &self.system;
        let z = self.dense_z(omega);
        let b = DVector::from_fn(n, |i, _| Complex64::new(s.kb[i], omega * s.cb[i]));
        let lu = z.lu();
        // Pivots spread beyond what f64 resolves mean a singular Z (at 0 Hz: a
        // free rigid-body mode), not a large answer.
        let u = lu.u();
        let (lo, hi) = (0..n)
            .map(|i| u[(i, i)].norm())
            .fold((f64::INFINITY, 0.0f64), |(a, b), p| (a.min(p), b.max(p)));
        if lo.is_nan() || lo <= 1e-14 * hi {
            return Err(SolveError::Singular { freq_hz });
        }
        let sol = lu.solve(&b).ok_or(SolveError::Singular { freq_hz })?;
        if sol.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()) {
            return Err(SolveError::Singular { freq_hz });
        }
        x.copy_from_slice(sol.as_slice());
        Ok(())
    }

    /// The full response at ω (rad/s).
    pub fn response(&mut self, omega: f64) -> Result<Response, SolveError> {
        let n = self.n();
        let mut dofs = vec![Complex64::new(0.0, 0.0); n];
        self.solve_dofs(omega, &mut dofs)?;
        let outputs = self.outputs_of(omega, &dofs);
        let input_force = self.input_force_of(omega, &dofs);
        Ok(Response {
            dofs,
            outputs,
            input_force,
        })
    }

    /// The first of `freqs_hz` (Hz) at which the scalar solve fails, with its error: what
    /// names, as the user wrote it, the frequency a batched solve over them failed at.
    pub fn first_failure(&mut self, freqs_hz: &[f64]) -> Option<(f64, SolveError)> {
        freqs_hz.iter().find_map(|&f| {
            self.response(2.0 * std::f64::consts::PI * f)
                .err()
                .map(|e| (f, e))
        })
    }

    /// Output ratios from DOF responses.
    pub fn outputs_of(&self, omega: f64, dofs: &[Complex64]) -> Vec<Complex64> {
        let mut outputs = vec![Complex64::new(0.0, 0.0); self.n_outputs];
        self.outputs_into(omega, dofs, &mut outputs);
        outputs
    }

    /// Output ratios from DOF responses, into `outputs` (one per output).
    pub fn outputs_into(&self, omega: f64, dofs: &[Complex64], outputs: &mut [Complex64]) {
        self.system
            .outputs_into(omega, dofs, &mut outputs[..self.n_outputs]);
    }

    /// The outputs at ω (rad/s) into `outputs`, without allocating: for loops
    /// over many frequencies or parameter sets.
    pub fn outputs_at(&mut self, omega: f64, outputs: &mut [Complex64]) -> Result<(), SolveError> {
        let mut dofs = std::mem::take(&mut self.dofs);
        let solved = self.solve_dofs(omega, &mut dofs);
        if solved.is_ok() {
            self.outputs_into(omega, &dofs, outputs);
        }
        self.dofs = dofs;
        solved
    }

    /// Whether nothing but the input holds the model along the input's axis (no element to
    /// the ground takes force along it): then the apparent mass has a limit at 0 Hz.
    pub fn is_free_along_input(&self) -> bool {
        let s = &self.system;
        s.drive_point.is_none() && s.force_k.iter().chain(&s.force_c).all(|&v| v == 0.0)
    }

    /// The driving-point impedance and apparent mass at 0 Hz where they have limits: for a
    /// model free along the input, F = −ω²(Σ fm·x + fm_input) exactly, so the apparent mass
    /// tends to Σ fm·x(0) + fm_input (the mass that moves with the input; x(0) the static
    /// response, a rigid translation) and the impedance F/(iω) to 0. None for a model held
    /// by the ground, whose F/V and F/A grow without bound.
    pub fn driving_point_at_zero(&mut self) -> Result<Option<(Complex64, Complex64)>, SolveError> {
        if !self.is_free_along_input() {
            return Ok(None);
        }
        let n = self.n();
        let mut x = vec![Complex64::new(0.0, 0.0); n];
        self.solve_dofs(0.0, &mut x)?;
        let s = &self.system;
        let mass: Complex64 = (0..n).map(|j| x[j] * s.force_m[j]).sum::<Complex64>() + s.force_m[n];
        Ok(Some((Complex64::new(0.0, 0.0), mass)))
    }

    /// The input's force per unit input displacement, by the balance of momentum
    /// ([`havoc_model::ForceRow`]): the inertia of what moves along the input's axis and the
    /// forces into the ground, so nothing cancels at low frequency.
    pub fn input_force_of(&self, omega: f64, dofs: &[Complex64]) -> Complex64 {
        self.system.input_force(omega, dofs)
    }
}

/// Z(ω) factored once, to solve with any right-hand side: what a shift-invert eigensolver
/// applies at every step. The plan's LDLᵀ where its pivots are safe, else faer's sparse LU.
#[derive(Clone, Debug)]
pub struct Factored {
    /// A copy of the solver whose work holds the factor (or, with `lu`, its matrices).
    solver: Solver,
    lu: Option<SparseLu>,
}

impl Factored {
    /// Overwrites `v` (one entry per DOF, in the model's order) with Z(ω)⁻¹ v.
    pub fn solve_in_place(&self, v: &mut [Complex64]) {
        if let Some(lu) = &self.lu {
            lu.solve_in_place(v);
            return;
        }
        let plan = &self.solver.plan;
        let mut y: Vec<Complex64> = plan.order.iter().map(|&i| v[i]).collect();
        self.solver.substitute(&plan.general_substitution, &mut y);
        for (k, &i) in plan.order.iter().enumerate() {
            v[i] = y[k];
        }
    }
}

impl Solver {
    /// Z(ω) = K − ω²M + iωC factored for solves with any right-hand side; without C where
    /// `damped` is false (K − ω²M, for the undamped modes' shift).
    pub fn factored(&self, omega: f64, damped: bool) -> Result<Factored, SolveError> {
        let mut solver = self.clone();
        if !damped {
            solver.c.iter_mut().for_each(|c| *c = 0.0);
        }
        if solver.factor(omega) {
            return Ok(Factored { solver, lu: None });
        }
        let lu = solver.sparse_lu(omega)?;
        Ok(Factored {
            solver,
            lu: Some(lu),
        })
    }
}

/// Hager and Higham's estimate of ‖Z⁻¹‖₁ for a complex symmetric Z of size n, from a
/// routine that overwrites a vector with Z⁻¹ times it: a few solves, where the inverse would
/// cost n of them.
fn hager_inverse_norm(n: usize, mut solve: impl FnMut(&mut [Complex64])) -> f64 {
    let mut x = vec![Complex64::new(1.0 / n as f64, 0.0); n];
    let mut estimate = 0.0;
    for _ in 0..5 {
        let mut y = x.clone();
        solve(&mut y);
        estimate = y.iter().map(|v| v.norm()).sum::<f64>();
        // ξ = sign(y); z = Z⁻ᴴ ξ = conj(Z⁻¹ conj ξ), Z being complex symmetric.
        let mut z: Vec<Complex64> = y
            .iter()
            .map(|v| {
                if v.norm() > 0.0 {
                    (v / v.norm()).conj()
                } else {
                    Complex64::new(1.0, 0.0)
                }
            })
            .collect();
        solve(&mut z);
        let z: Vec<Complex64> = z.iter().map(|v| v.conj()).collect();
        let (j, zmax) = z
            .iter()
            .enumerate()
            .map(|(i, v)| (i, v.norm()))
            .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        let ztx: f64 = z.iter().zip(&x).map(|(a, b)| (a.conj() * b).re).sum();
        if zmax <= ztx {
            break;
        }
        x = vec![Complex64::new(0.0, 0.0); n];
        x[j] = Complex64::new(1.0, 0.0);
    }
    estimate
}

/// Z(ω) factored by faer's sparse LU with partial pivoting: the fallback for large models,
/// where a dense one would need n² memory.
#[derive(Clone)]
struct SparseLu {
    lu: faer::sparse::linalg::solvers::Lu<usize, Complex64>,
}

impl std::fmt::Debug for SparseLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SparseLu")
    }
}

impl SparseLu {
    /// Overwrites `v` with Z⁻¹ v.
    fn solve_in_place(&self, v: &mut [Complex64]) {
        use faer::linalg::solvers::SolveCore;
        let n = v.len();
        let mut rhs = faer::Mat::<Complex64>::from_fn(n, 1, |i, _| v[i]);
        self.lu
            .solve_in_place_with_conj(faer::Conj::No, rhs.as_mut());
        for (i, x) in v.iter_mut().enumerate() {
            *x = rhs[(i, 0)];
        }
    }
}

/// The largest column sum of magnitudes.
fn one_norm(a: &DMatrix<Complex64>) -> f64 {
    a.column_iter()
        .map(|c| c.iter().map(|v| v.norm()).sum::<f64>())
        .fold(0.0, f64::max)
}

impl havoc_core::FrequencyResponse for Solver {
    fn n_dofs(&self) -> usize {
        self.n()
    }

    fn n_outputs(&self) -> usize {
        self.n_outputs
    }

    fn solve_dofs(&mut self, omega: f64, dofs: &mut [Complex64]) -> Result<(), SolveError> {
        Solver::solve_dofs(self, omega, dofs)
    }

    fn solve_outputs(&mut self, omega: f64, outputs: &mut [Complex64]) -> Result<(), SolveError> {
        self.outputs_at(omega, outputs)
    }

    fn solve_point(
        &mut self,
        omega: f64,
        outputs: &mut [Complex64],
    ) -> Result<Complex64, SolveError> {
        let mut dofs = std::mem::take(&mut self.dofs);
        let solved = Solver::solve_dofs(self, omega, &mut dofs);
        let force = solved.map(|()| {
            self.outputs_into(omega, &dofs, outputs);
            self.input_force_of(omega, &dofs)
        });
        self.dofs = dofs;
        force
    }

    fn outputs_batched(&mut self, omegas: &[f64], out: &mut [Complex64]) -> Result<(), SolveError> {
        Solver::outputs_batched(self, omegas, out)
    }
}

/// 1 / `d` (one division, [`havoc_core::checked_recip`], as the batched walk and the compiled
/// models), or None where the column's pivot `d` fails [`havoc_core::pivot_ok`] against the
/// column's scale before elimination, Σ |Z(ω)ᵢₖ|² over its entries (`column`: their K, M and
/// C). The floor prepared per parameter set (an upper bound of that scale, see
/// [`SystemTerms::floors`]) decides when the pivot clears it; only a pivot below it is tested
/// against the exact scale, so the decision is the exact test's without summing every column
/// at every frequency.
#[inline(always)]
fn safe_pivot_recip(
    [fa, fb, fc]: [f64; 3],
    d: Complex64,
    omega: f64,
    (k, m, c): (&[f64], &[f64], &[f64]),
) -> Option<Complex64> {
    let w2 = omega * omega;
    havoc_core::checked_recip(d, fa + w2 * (fb + w2 * fc)).or_else(|| {
        let scale_sq: f64 = k
            .iter()
            .zip(m)
            .zip(c)
            .map(|((&k, &m), &c)| Complex64::new(k - w2 * m, omega * c).norm_sqr())
            .sum();
        // pivot_ok(d, scale_sq), with the reciprocal.
        havoc_core::checked_recip(d, havoc_core::PIVOT_TOLERANCE_SQ * scale_sq)
    })
}
