//! The interpreter over one SIMD register of frequencies at a time: the same
//! elimination plan as [`Solver`]'s scalar solve, walked once per batch of
//! frequencies (8 with AVX-512) in structure-of-arrays lanes
//! (`havoc_core::lanes`), so the cost of reading the plan is shared by the
//! lanes. For run-time models that were not compiled: sweeps over many
//! frequencies and parameter sets (Monte Carlo, tuning).
//!
//! A lane whose pivot fails the scalar solver's test (or with a DOF or an
//! output that is not finite) is solved again by the scalar path, which
//! pivots and reports; the other lanes keep their values.

use havoc_core::lanes::pulp::WithSimd;
use havoc_core::lanes::{self as ln, CLanes, Simd};
use num_complex::Complex64;

use crate::solver::{SolveError, Solver};

impl Solver {
    /// The outputs at every ω of `omegas` (rad/s) into `out`, output-minor
    /// (`out[i * n_outputs + o]`, length `omegas.len() * n_outputs`): the
    /// values of [`Solver::outputs_at`] to rounding, batched. The first
    /// frequency the scalar path cannot solve either is the error.
    ///
    /// # Panics
    /// If `out` does not hold one row of outputs per frequency.
    pub fn outputs_batched(
        &mut self,
        omegas: &[f64],
        out: &mut [Complex64],
    ) -> Result<(), SolveError> {
        let n_out = self.n_outputs();
        assert_eq!(
            out.len(),
            omegas.len() * n_out,
            "one row of outputs per frequency"
        );
        if let Some(&w) = omegas.iter().find(|w| !w.is_finite()) {
            return Err(SolveError::NotFinite {
                freq_hz: w / (2.0 * std::f64::consts::PI),
            });
        }
        if n_out == 0 || omegas.is_empty() {
            return Ok(());
        }
        let mut redo = vec![false; omegas.len()];
        let pass = Pass {
            solver: self,
            omegas,
            out,
            redo: &mut redo,
            n_out,
        };
        ln::pulp::Arch::new().dispatch(pass);
        for (i, _) in redo.iter().enumerate().filter(|(_, r)| **r) {
            self.outputs_at(omegas[i], &mut out[i * n_out..(i + 1) * n_out])?;
        }
        Ok(())
    }
}

/// One pass over the frequencies on one instruction set.
struct Pass<'a> {
    solver: &'a Solver,
    omegas: &'a [f64],
    out: &'a mut [Complex64],
    redo: &'a mut [bool],
    n_out: usize,
}

/// A batch's values: allocated once per pass.
struct Scratch<S: Simd> {
    a: Vec<CLanes<S>>,
    floors: Vec<S::f64s>,
    y: Vec<CLanes<S>>,
    outputs: Vec<CLanes<S>>,
}

impl WithSimd for Pass<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let (n, slots) = (self.solver.n(), self.solver.plan().slots.len());
        let zero = CLanes::zero(simd);
        let mut scratch = Scratch::<S> {
            a: vec![zero; slots],
            floors: vec![ln::splat(simd, 0.0); n],
            y: vec![zero; n],
            outputs: vec![zero; self.n_out],
        };
        let lanes = S::F64_LANES;
        for ((w, out), redo) in self
            .omegas
            .chunks(lanes)
            .zip(self.out.chunks_mut(lanes * self.n_out))
            .zip(self.redo.chunks_mut(lanes))
        {
            solve_batch(
                simd,
                self.solver,
                &mut scratch,
                ln::padded(simd, w),
                out,
                redo,
            );
        }
    }
}

/// The outputs at one batch of frequencies into `out` (`redo` set for the
/// lanes the scalar path must solve); the same arithmetic as the scalar solver, in the
/// program's order: column by column, Z's entries are set where the column's updates first
/// need them, the column is factored and its forward substitution done, then one backward
/// pass.
#[inline(always)]
fn solve_batch<S: Simd>(
    simd: S,
    s: &Solver,
    scratch: &mut Scratch<S>,
    w: S::f64s,
    out: &mut [Complex64],
    redo: &mut [bool],
) {
    let program = s.program();
    let n = s.n();
    let (zk, zm, zc) = s.slot_values();
    let Scratch {
        a,
        floors,
        y,
        outputs,
    } = scratch;
    let w2 = ln::mul(simd, w, w);
    let starts = &program.column_start;
    let mut ok = ln::all_ok(simd);
    let mut ready = 0;
    for k in 0..n {
        // Z(ω) on the columns this one's updates reach, each column's squared scale before
        // elimination for the pivot test (as the scalar factorisation), and the right-hand
        // side there.
        let reach = program.ready_before[k] as usize;
        while ready < reach {
            let slots = starts[ready] as usize..starts[ready + 1] as usize;
            let mut scale = ln::splat(simd, 0.0);
            for ((entry, (&k_s, &m_s)), &c_s) in a[slots.clone()]
                .iter_mut()
                .zip(zk[slots.clone()].iter().zip(&zm[slots.clone()]))
                .zip(&zc[slots])
            {
                *entry = CLanes::new(ln::k_minus_xm(simd, k_s, m_s, w2), ln::scale(simd, w, c_s));
                scale = simd.add_f64s(scale, entry.norm_sqr(simd));
            }
            floors[ready] = ln::scale(simd, scale, havoc_core::PIVOT_TOLERANCE_SQ);
            let (kb, cb) = program.rhs[ready];
            y[ready] = CLanes::new(ln::splat(simd, kb), ln::scale(simd, w, cb));
            ready += 1;
        }
        let diag = starts[k] as usize;
        let end = starts[k + 1] as usize;
        let r = a[diag].recip_checked(simd, floors[k], &mut ok);
        // The updates use the unscaled column; it is scaled afterwards.
        let targets = &program.targets
            [program.target_start[k] as usize..program.target_start[k + 1] as usize];
        let mut next = 0;
        for row in 0..end - diag - 1 {
            let l = a[diag + 1 + row].mul(simd, &r);
            for (b, &target) in targets[next..next + row + 1].iter().enumerate() {
                let t = a[diag + 1 + b];
                a[target as usize].sub_mul(simd, &l, &t);
            }
            next += row + 1;
        }
        for entry in &mut a[diag + 1..end] {
            entry.mul_assign(simd, &r);
        }
        // L y = b: column k's share, now that y_k and the column are final; then y_k ← y_k/d_k.
        let yk = y[k];
        for &[i, slot] in &program.forward
            [program.forward_start[k] as usize..program.forward_start[k + 1] as usize]
        {
            y[i as usize].sub_mul(simd, &a[slot as usize], &yk);
        }
        if program.scaled[k] {
            y[k].mul_assign(simd, &r);
        }
    }
    // Lᵀ x = y, in the plan's order.
    for &[k, i, slot] in &program.backward {
        let yi = y[i as usize];
        y[k as usize].sub_mul(simd, &a[slot as usize], &yi);
    }
    // As the scalar solve, every DOF must be finite, not only those the
    // outputs combine (|x|² overflowing sends a finite lane to it as well).
    let infinity = ln::splat(simd, f64::INFINITY);
    for yk in y.iter() {
        ok = simd.and_m64s(ok, simd.less_than_f64s(yk.norm_sqr(simd), infinity));
    }
    let n_out = outputs.len();
    let sys = s.system();
    for (o, value) in outputs.iter_mut().enumerate() {
        *value = CLanes::zero(simd);
        for &(k, coefficient) in &program.output_terms[o] {
            value.add_scaled(simd, &y[k as usize], coefficient);
        }
        // The offset of a motion relative to the input, last as in the scalar solve.
        let offset = sys.output_offsets[o];
        if offset != 0.0 {
            value.add_real(simd, offset);
        }
    }
    for (l, (row, redo)) in out.chunks_exact_mut(n_out).zip(redo.iter_mut()).enumerate() {
        let mut again = !ln::lane_ok(simd, ok, l);
        for (v, value) in row.iter_mut().zip(outputs.iter()) {
            *v = value.lane(l);
            again |= !(v.re.is_finite() && v.im.is_finite());
        }
        *redo = again;
    }
}
