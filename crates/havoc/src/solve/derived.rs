//! The sensitivities' solves over SIMD lanes of frequencies: at each frequency Z(ω) is
//! factored once ([`factor_and_solve`], the batched interpreter's walk), the model's
//! right-hand side solved, and then right-hand sides formed from that solution — a
//! parameter's db/dp − dZ/dp x — solved on the same factor. A lane whose pivot fails the
//! scalar solver's test, or with a value that is not finite, is left to the caller's scalar
//! path.

use havoc_core::lanes::pulp::WithSimd;
use havoc_core::lanes::{self as ln, CLanes, Simd};
use havoc_model::plan::Plan;
use num_complex::Complex64;

use super::batched::factor_and_solve;
use crate::solver::Solver;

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
        let s = self.solver;
        let plan = s.plan();
        let n = s.n();
        let steps = &plan.general_substitution;
        let zero = CLanes::zero(simd);
        let mut a = vec![[zero]; plan.slots.len()];
        let mut x = vec![[zero]; n];
        let mut b = vec![zero; n];
        let mut recips = vec![zero; n];
        let lanes = S::F64_LANES;
        let per_frequency = (1 + self.derived.len()) * n;
        let infinity = ln::splat(simd, f64::INFINITY);
        for ((w, out), redo) in self
            .omegas
            .chunks(lanes)
            .zip(self.out.chunks_mut(lanes * per_frequency))
            .zip(self.redo.chunks_mut(lanes))
        {
            let count = w.len();
            let w = ln::padded(simd, w);
            let w2 = ln::mul(simd, w, w);
            let [mut ok] = factor_and_solve::<S, 1>(simd, s, &mut a, &mut x, [w]);
            // The pivots' reciprocals, as the factorisation formed them (its test is done).
            let mut tested = ln::all_ok(simd);
            for (recip, &d) in recips.iter_mut().zip(&plan.diag) {
                *recip = a[d][0].recip_checked(simd, ln::splat(simd, 0.0), &mut tested);
            }
            write_lanes(x.iter().map(|v| v[0]), plan, out, 0, count);
            for (p, d) in self.derived.iter().enumerate() {
                for (entry, &(kb, cb)) in b.iter_mut().zip(&d.rhs) {
                    *entry = CLanes::new(ln::splat(simd, kb), ln::scale(simd, w, cb));
                }
                for &(i, j, dk, dm, dc) in &d.entries {
                    let dz = CLanes::new(ln::k_minus_xm(simd, dk, dm, w2), ln::scale(simd, w, dc));
                    b[i as usize].sub_mul(simd, &dz, &x[j as usize][0]);
                }
                // L y = b, y ← D⁻¹ y, Lᵀ z = y, every entry touched (the scalar solver's
                // general substitution).
                for (k, forward) in steps.forward.iter().enumerate() {
                    let bk = b[k];
                    for &(i, slot) in forward {
                        b[i].sub_mul(simd, &a[slot][0], &bk);
                    }
                    if steps.scaled[k] {
                        b[k].mul_assign(simd, &recips[k]);
                    }
                }
                for &(k, i, slot) in &steps.backward {
                    let bi = b[i];
                    b[k].sub_mul(simd, &a[slot][0], &bi);
                }
                for v in &b {
                    ok = simd.and_m64s(ok, simd.less_than_f64s(v.norm_sqr(simd), infinity));
                }
                write_lanes(b.iter().copied(), plan, out, (1 + p) * n, count);
            }
            let all = ln::all_lanes(simd, ok);
            for (l, again) in redo.iter_mut().enumerate() {
                *again = !(all || ln::lane_ok(simd, ok, l));
            }
        }
    }
}

/// The first `count` lanes of `v` (in the plan's order) into each lane's vector at `offset`
/// of its frequency's values in `out`, in the model's DOF order.
#[inline(always)]
fn write_lanes<S: Simd>(
    v: impl Iterator<Item = CLanes<S>>,
    plan: &Plan,
    out: &mut [Complex64],
    offset: usize,
    count: usize,
) {
    let per_frequency = out.len() / count;
    for (value, &i) in v.zip(&plan.order) {
        for l in 0..count {
            out[l * per_frequency + offset + i] = value.lane(l);
        }
    }
}
