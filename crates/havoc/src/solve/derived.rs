//! The DOFs' and the sensitivities' solves over SIMD lanes of frequencies: at each frequency Z(ω) is
//! factored once ([`factor_and_solve`], the batched interpreter's walk), the model's
//! right-hand side solved, and then right-hand sides formed from that solution — a
//! parameter's db/dp − dZ/dp x — solved on the same factor. A lane whose pivot fails the
//! scalar solver's test, or with a value that is not finite, is left to the caller's scalar
//! path.

use havoc_core::lanes::pulp::WithSimd;
use havoc_core::lanes::{self as ln, CLanes, Simd};
use havoc_model::plan::Plan;
use num_complex::Complex64;

use super::batched::{block_registers, factor_and_solve, mark_redo, Takes, WIDE};
use crate::solver::{SolveError, Solver};

/// A right-hand side made from each frequency's solution x: b(ω) = kb + iω cb − D(ω) x, with
/// D(ω) = DK − ω² DM + iω DC sparse (for a parameter p, db/dp and dZ/dp: Z dx/dp = b).
#[derive(Clone, Debug)]
pub(crate) struct DerivedRhs {
    /// (kb, cb) at each of the plan's permuted positions.
    rhs: Vec<(f64, f64)>,
    /// D's nonzero entries as (row, column, dk, dm, dc) in permuted positions, both triangles.
    entries: Vec<(u32, u32, f64, f64, f64)>,
}

impl DerivedRhs {
    /// From `kb`, `cb` and D's entries (row, column, dk, dm, dc) in the model's DOF order.
    ///
    /// # Panics
    /// If an index is not a DOF of `plan`.
    pub fn new(
        plan: &Plan,
        kb: &[f64],
        cb: &[f64],
        entries: impl Iterator<Item = (usize, usize, f64, f64, f64)>,
    ) -> DerivedRhs {
        let mut position = vec![0u32; plan.n];
        for (k, &i) in plan.order.iter().enumerate() {
            position[i] = u32::try_from(k).expect("the plan's indices fit 32 bits");
        }
        DerivedRhs {
            rhs: plan.order.iter().map(|&i| (kb[i], cb[i])).collect(),
            entries: entries
                .map(|(i, j, dk, dm, dc)| (position[i], position[j], dk, dm, dc))
                .collect(),
        }
    }
}

impl Solver {
    /// At every ω of `omegas` (rad/s, finite): x = Z(ω)⁻¹ (kb + iω cb), then Z(ω)⁻¹ b(ω) for
    /// each of `derived`, into `out` — per frequency 1 + `derived.len()` vectors of n, each in
    /// the model's DOF order. `redo[i]` is set where frequency i's pivots fail the scalar
    /// solver's test or a value is not finite; its values are then unspecified.
    ///
    /// # Panics
    /// If `out` or `redo` is not of that size, or `derived` was made for another plan.
    pub(crate) fn solve_derived_batched(
        &self,
        omegas: &[f64],
        derived: &[DerivedRhs],
        out: &mut [Complex64],
        redo: &mut [bool],
    ) {
        let n = self.n();
        assert_eq!(out.len(), omegas.len() * (1 + derived.len()) * n);
        assert_eq!(redo.len(), omegas.len());
        assert!(derived.iter().all(|d| d.rhs.len() == n));
        if omegas.is_empty() {
            return;
        }
        ln::pulp::Arch::new().dispatch(DerivedPass {
            solver: self,
            omegas,
            derived,
            out,
            redo,
        });
    }
}

impl Solver {
    /// Frequencies whose DOFs take about 1 MB (at least one): a block for
    /// [`Solver::dofs_batched`] that bounds a sweep's memory whatever the model's size.
    pub fn dofs_block_len(&self) -> usize {
        ((1 << 16) / self.n().max(1)).max(1)
    }

    /// Every DOF's motion at every ω of `omegas` (rad/s) into `dofs`, frequency-major
    /// (`dofs[i * n + j]`, length `omegas.len() * n`): the values of [`Solver::solve_dofs`] to
    /// rounding, batched. A frequency whose pivots fail the batched test is solved by
    /// [`Solver::solve_dofs`]; the first frequency that cannot be solved is the error.
    ///
    /// # Panics
    /// If `dofs` does not hold one row of DOFs per frequency.
    pub fn dofs_batched(
        &mut self,
        omegas: &[f64],
        dofs: &mut [Complex64],
    ) -> Result<(), SolveError> {
        let n = self.n();
        assert_eq!(
            dofs.len(),
            omegas.len() * n,
            "one row of DOFs per frequency"
        );
        if let Some(&w) = omegas.iter().find(|w| !w.is_finite()) {
            return Err(SolveError::NotFinite {
                freq_hz: w / (2.0 * std::f64::consts::PI),
            });
        }
        if n == 0 || omegas.is_empty() {
            return Ok(());
        }
        let mut redo = vec![false; omegas.len()];
        self.solve_derived_batched(omegas, &[], dofs, &mut redo);
        for (i, _) in redo.iter().enumerate().filter(|(_, r)| **r) {
            self.solve_dofs(omegas[i], &mut dofs[i * n..(i + 1) * n])?;
        }
        Ok(())
    }
}

/// One pass over the frequencies on one instruction set.
struct DerivedPass<'a> {
    solver: &'a Solver,
    omegas: &'a [f64],
    derived: &'a [DerivedRhs],
    out: &'a mut [Complex64],
    redo: &'a mut [bool],
}

impl WithSimd for DerivedPass<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        derived_walk::<S, WIDE>(simd, self);
    }
}

/// Every block of `W` registers of frequencies: the factor and the model's solution by the
/// batched walk, then each derived right-hand side solved on that factor.
#[inline(always)]
fn derived_walk<S: Simd, const W: usize>(simd: S, pass: DerivedPass<'_>) {
    let s = pass.solver;
    let plan = s.plan();
    let n = s.n();
    let steps = &plan.general_substitution;
    let zero = [CLanes::zero(simd); W];
    let lanes_program = &s.program().lanes;
    let entry = &lanes_program.entry_of_slot;
    let mut a = vec![zero; lanes_program.len];
    let mut x = vec![zero; n];
    let mut b = vec![zero; n];
    let mut recips = vec![zero; n];
    let lanes = S::F64_LANES;
    let per_frequency = (1 + pass.derived.len()) * n;
    let infinity = ln::splat(simd, f64::INFINITY);
    for ((w, out), redo) in pass
        .omegas
        .chunks(lanes * W)
        .zip(pass.out.chunks_mut(lanes * W * per_frequency))
        .zip(pass.redo.chunks_mut(lanes * W))
    {
        let count = w.len();
        let registers = block_registers::<S, W>(simd, w);
        let mut w2 = registers;
        for r in 0..W {
            w2[r] = ln::mul(simd, registers[r], registers[r]);
        }
        // The pivots' reciprocals as the factorisation formed them, where the derived
        // right-hand sides are solved on the factor too.
        let recips_out = (!pass.derived.is_empty()).then_some(&mut recips[..]);
        let mut ok = factor_and_solve::<S, W, false>(
            simd,
            s,
            &mut a,
            &mut x,
            Takes::EveryDof(recips_out),
            None,
            registers,
        );
        write_lanes(&x, plan, out, 0, count);
        for (p, d) in pass.derived.iter().enumerate() {
            for (value, &(kb, cb)) in b.iter_mut().zip(&d.rhs) {
                for r in 0..W {
                    value[r] = CLanes::new(ln::splat(simd, kb), ln::scale(simd, registers[r], cb));
                }
            }
            for &(i, j, dk, dm, dc) in &d.entries {
                let xj = x[j as usize];
                let target = &mut b[i as usize];
                for r in 0..W {
                    let dz = CLanes::new(
                        ln::k_minus_xm(simd, dk, dm, w2[r]),
                        ln::scale(simd, registers[r], dc),
                    );
                    target[r].sub_mul(simd, &dz, &xj[r]);
                }
            }
            // L y = b, y ← D⁻¹ y, Lᵀ z = y, every entry touched (the scalar solver's
            // general substitution).
            for (k, forward) in steps.forward.iter().enumerate() {
                let bk = b[k];
                for &(i, slot) in forward {
                    let l = a[entry[slot] as usize];
                    for r in 0..W {
                        b[i][r].sub_mul(simd, &l[r], &bk[r]);
                    }
                }
                if steps.scaled[k] {
                    for r in 0..W {
                        b[k][r].mul_assign(simd, &recips[k][r]);
                    }
                }
            }
            for &(k, i, slot) in &steps.backward {
                let (bi, l) = (b[i], a[entry[slot] as usize]);
                for r in 0..W {
                    b[k][r].sub_mul(simd, &l[r], &bi[r]);
                }
            }
            for v in &b {
                for r in 0..W {
                    ok[r] =
                        simd.and_m64s(ok[r], simd.less_than_f64s(v[r].norm_sqr(simd), infinity));
                }
            }
            write_lanes(&b, plan, out, (1 + p) * n, count);
        }
        mark_redo(simd, &ok, redo);
    }
}

/// The first `count` frequencies of `v` (`W` registers of lanes per entry, in the plan's
/// order) into each frequency's vector at `offset` of its values in `out`, in the model's
/// DOF order.
#[inline(always)]
fn write_lanes<S: Simd, const W: usize>(
    v: &[[CLanes<S>; W]],
    plan: &Plan,
    out: &mut [Complex64],
    offset: usize,
    count: usize,
) {
    let per_frequency = out.len() / count;
    let lanes = S::F64_LANES;
    for (value, &i) in v.iter().zip(&plan.order) {
        for f in 0..count {
            out[f * per_frequency + offset + i] = value[f / lanes].lane(f % lanes);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solver(path: &str, posture: Option<(&str, f64)>) -> Solver {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let model = havoc_model::load_model(&root.join(path), None)
            .1
            .expect("the model loads");
        let eqs = havoc_model::derive(&model);
        let mut values = model.defaults();
        if let Some((name, value)) = posture {
            values[model.param_index(name).unwrap()] = value;
        }
        Solver::new(&eqs, &values)
    }

    /// The batched DOFs are the scalar solve's (the plan's walk per frequency, or its pivoting
    /// fallback) to rounding, at a count of frequencies that leaves a partial batch and 0 Hz;
    /// at the zero_pivot fixture's exactly zero pivot (ω = 1 rad/s) the frequency is the
    /// pivoting path's exactly; a frequency that is not finite is an error.
    #[test]
    fn the_batched_dofs_are_the_scalar_ones() {
        for (path, posture) in [
            (
                "models/hand8_isolator_dva.havoc",
                Some(("beta", 135f64.to_radians())),
            ),
            ("tests/fixtures/every_output.havoc", None),
            ("tests/fixtures/zero_pivot.havoc", None),
        ] {
            let mut s = solver(path, posture);
            let n = s.n();
            let mut omegas: Vec<f64> = (0..101)
                .map(|i| 2.0 * std::f64::consts::PI * 500f64.powf(i as f64 / 100.0))
                .collect();
            omegas.insert(3, 1.0);
            omegas.push(0.0);
            let mut batched = vec![Complex64::new(0.0, 0.0); omegas.len() * n];
            s.dofs_batched(&omegas, &mut batched).expect("regular");
            let mut one = vec![Complex64::new(0.0, 0.0); n];
            for (i, &w) in omegas.iter().enumerate() {
                s.solve_dofs(w, &mut one).expect("regular");
                let row = &batched[i * n..(i + 1) * n];
                let scale = one.iter().map(|z| z.norm()).fold(0.0, f64::max);
                for (a, b) in row.iter().zip(&one) {
                    assert!((a - b).norm() <= 1e-12 * scale, "{path} at {w} rad/s");
                }
                if path.contains("zero_pivot") && w == 1.0 {
                    assert_eq!(row, &one[..], "the pivoting path's values");
                }
            }
            let error =
                s.dofs_batched(&[1.0, f64::NAN], &mut vec![Complex64::new(0.0, 0.0); 2 * n]);
            assert!(matches!(error, Err(SolveError::NotFinite { .. })), "{path}");
        }
    }
}
