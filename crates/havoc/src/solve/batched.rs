//! The interpreter over one SIMD register of frequencies at a time: the same
//! elimination plan as [`Solver`]'s scalar solve, walked once per batch of
//! frequencies (8 with AVX-512) in structure-of-arrays lanes
//! (`havoc_core::lanes`), so the cost of reading the plan is shared by the
//! lanes. For run-time models that were not compiled: sweeps over many
//! frequencies and parameter sets (Monte Carlo, tuning).
//!
//! A lane whose pivot fails the scalar solver's test (or with a DOF or an
//! output that is not finite) is solved again by the scalar path, which
//! pivots and reports; the other lanes keep their values. Only the DOFs the
//! outputs need are formed ([`SystemTerms::formed`]), as a compiled kernel's
//! dead code leaves the others out: one that no output depends on and that
//! alone overflows is not reported here (the scalar solve forms and tests
//! every DOF).
//!
//! [`SystemTerms::formed`]: super::program::SystemTerms::formed
//!
//! The outputs come from the DOFs after a backward pass over the kept factor,
//! or, where the solver projects them ([`OutputWalk`](crate::OutputWalk)),
//! from each output term's forward substitution beside the factorisation, with
//! nothing kept ([`Projection`]).

use havoc_core::lanes::pulp::WithSimd;
use havoc_core::lanes::{self as ln, CLanes, Simd};
use num_complex::Complex64;

use super::program::{BACKWARD_ALL, FIRST, FRESH_DIAG, FRESH_LAST, FRESH_Y, NOT_PLAIN, SCALED};
use super::projection::Projection;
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
        // An exponent of all ones is an infinity or a NaN: or-ed over the grid without an
        // exit, which the compiler vectorises (a search stops at each element).
        const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
        let not_finite = omegas
            .iter()
            .fold(false, |any, w| any | (w.to_bits() & EXPONENT == EXPONENT));
        if not_finite {
            let w = omegas.iter().find(|w| !w.is_finite()).copied();
            return Err(SolveError::NotFinite {
                freq_hz: w.unwrap_or(f64::NAN) / (2.0 * std::f64::consts::PI),
            });
        }
        if n_out == 0 || omegas.is_empty() {
            return Ok(());
        }
        let mut redo = std::mem::take(&mut self.walk_scratch.1);
        redo.clear();
        redo.resize(omegas.len(), false);
        let mut kept = self.walk_scratch.0.take();
        let mut any_redo = false;
        let pass = Pass {
            solver: self,
            omegas,
            out,
            redo: &mut redo,
            any_redo: &mut any_redo,
            n_out,
            kept: &mut kept,
        };
        ln::pulp::Arch::new().dispatch(pass);
        self.walk_scratch.0 = kept;
        let mut redone = Ok(());
        // Most calls have no lane to solve again: their flags are not scanned.
        let flagged = if any_redo { &redo[..] } else { &[] };
        for (i, &again) in flagged.iter().enumerate() {
            if again {
                redone = self.outputs_at(omegas[i], &mut out[i * n_out..(i + 1) * n_out]);
                if redone.is_err() {
                    break;
                }
            }
        }
        self.walk_scratch.1 = redo;
        redone
    }
}

/// One pass over the frequencies on one instruction set.
struct Pass<'a> {
    solver: &'a Solver,
    omegas: &'a [f64],
    out: &'a mut [Complex64],
    redo: &'a mut [bool],
    /// Whether the walk set some of `redo`.
    any_redo: &'a mut bool,
    n_out: usize,
    /// The buffers of the solver's last pass, taken and given back.
    kept: &'a mut Option<Box<dyn std::any::Any + Send + Sync>>,
}

/// Registers of frequencies one walk of the program carries: each step's indices are read
/// once for all of them, and their independent chains of operations keep the arithmetic units
/// busy where one batch would wait on its own latency. That holds at every size: a chain's
/// columns are one serial chain of divisions, and a factor beyond the L2 cache streams from L3
/// at one register as at two (measured on Zen 4, 2026-12-24: two registers were 1.3–1.4× faster
/// per point than one on chains of 2,000 to 10,000 DOFs, and no slower on dense models of 60 to
/// 140 DOFs).
pub(super) const WIDE: usize = 2;

/// A block's values: allocated once per pass, `W` registers per entry.
struct Scratch<S: Simd, const W: usize> {
    a: Vec<[CLanes<S>; W]>,
    y: Vec<[CLanes<S>; W]>,
    /// The projected walk's terms' z, one ring of [`LanesProgram::vector_ring`] entries a
    /// term (see [`Projection`]).
    ///
    /// [`LanesProgram::vector_ring`]: super::program::LanesProgram::vector_ring
    z: Vec<[CLanes<S>; W]>,
    /// The projected walk's output terms' values.
    sums: Vec<[CLanes<S>; W]>,
}

/// The projected walk's buffers and its terms' steps (see [`Projection`]).
pub(super) struct Projected<'a, S: Simd, const W: usize> {
    projection: &'a Projection,
    z: &'a mut [[CLanes<S>; W]],
    sums: &'a mut [[CLanes<S>; W]],
}

impl WithSimd for Pass<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        walk::<S, WIDE>(simd, self);
    }
}

/// Every block of `W` registers of frequencies.
#[inline(always)]
fn walk<S: Simd, const W: usize>(simd: S, pass: Pass<'_>) {
    let (n, slots) = (pass.solver.n(), pass.solver.program().lanes.len);
    let zero = [CLanes::zero(simd); W];
    // The last pass's buffers if they were made for this instruction set (always, but for a
    // solver cloned or first used).
    let mut scratch: Box<Scratch<S, W>> = pass
        .kept
        .take()
        .and_then(|kept| kept.downcast().ok())
        .unwrap_or_else(|| {
            Box::new(Scratch {
                a: Vec::new(),
                y: Vec::new(),
                z: Vec::new(),
                sums: Vec::new(),
            })
        });
    scratch.a.resize(slots, zero);
    // The projected walk keeps y in a ring, the kept factor's backward pass all of it.
    match &pass.solver.terms().projection {
        Some(projection) => {
            let ring = pass.solver.program().lanes.vector_ring;
            scratch.y.resize(ring, zero);
            scratch.z.resize(projection.terms * ring, zero);
            scratch.sums.resize(projection.terms, zero);
        }
        None => scratch.y.resize(n, zero),
    }
    let lanes = S::F64_LANES;
    for ((w, out), redo) in pass
        .omegas
        .chunks(lanes * W)
        .zip(pass.out.chunks_mut(lanes * W * pass.n_out))
        .zip(pass.redo.chunks_mut(lanes * W))
    {
        let registers = block_registers::<S, W>(simd, w);
        *pass.any_redo |= solve_block(simd, pass.solver, &mut scratch, registers, out, redo);
    }
    *pass.kept = Some(scratch);
}

/// The outputs at one block of frequencies into `out` (`redo` set for the lanes the scalar
/// path must solve, and whether there is one); the same arithmetic as the scalar solver
/// ([`factor_and_solve`], then each output's combination of the DOFs).
#[inline(always)]
fn solve_block<S: Simd, const W: usize>(
    simd: S,
    s: &Solver,
    scratch: &mut Scratch<S, W>,
    w: [S::f64s; W],
    out: &mut [Complex64],
    redo: &mut [bool],
) -> bool {
    let terms = s.terms();
    let Scratch { a, y, z, sums } = scratch;
    let projected = terms.projection.as_ref().map(|projection| {
        sums.fill([CLanes::zero(simd); W]);
        Projected {
            projection,
            z: &mut z[..],
            sums: &mut sums[..],
        }
    });
    let projects = projected.is_some();
    // Each walk compiled on its own: the kept factor's without the projection's tests.
    let mut ok = if projects {
        factor_and_solve::<S, W, true>(simd, s, a, y, Takes::Outputs, projected, w)
    } else {
        factor_and_solve::<S, W, false>(simd, s, a, y, Takes::Outputs, None, w)
    };
    let infinity = ln::splat(simd, f64::INFINITY);
    let n_out = terms.plain.len();
    let sys = s.system();
    let lanes = S::F64_LANES;
    let frequencies = redo.len();
    let mut o = 0;
    while o < n_out {
        let plain = terms.plain[o];
        // Two plain outputs side by side go out together, each frequency's pair as one
        // group of four values: a quarter of the shuffles of handing out one by one.
        if !projects && plain != NOT_PLAIN && o + 1 < n_out && terms.plain[o + 1] != NOT_PLAIN {
            let (first, second) = (&y[plain as usize], &y[terms.plain[o + 1] as usize]);
            for r in 0..W {
                let from = r * lanes;
                if from >= frequencies {
                    break;
                }
                let count = lanes.min(frequencies - from);
                ln::store_strided_pairs(
                    simd,
                    &first[r],
                    &second[r],
                    &mut out[from * n_out + o..],
                    n_out,
                    count,
                );
            }
            o += 2;
            continue;
        }
        let output = if plain != NOT_PLAIN && !projects {
            // A DOF itself, tested finite with the others.
            y[plain as usize]
        } else {
            let mut output = [CLanes::zero(simd); W];
            let group =
                terms.output_term_start[o] as usize..terms.output_term_start[o + 1] as usize;
            // Each output term's row·x + offset, added to its output times (iω)^power.
            for &t in &terms.output_terms[group] {
                let t = t as usize;
                // The first coefficient's product (a unit one copies), then the rest added:
                // the values of adding them all to zero, up to the sign of a zero. The
                // projected walk has summed the term already.
                let (mut value, rest) = match terms.term(t) {
                    _ if projects => (sums[t], &[][..]),
                    [] => ([CLanes::zero(simd); W], &[][..]),
                    [(k, coefficient), rest @ ..] => {
                        let yk = y[*k as usize];
                        let mut value = yk;
                        if *coefficient != 1.0 {
                            for r in 0..W {
                                value[r] = CLanes::scaled(simd, &yk[r], *coefficient);
                            }
                        }
                        (value, rest)
                    }
                };
                for &(k, coefficient) in rest {
                    let yk = y[k as usize];
                    for r in 0..W {
                        value[r].add_scaled(simd, &yk[r], coefficient);
                    }
                }
                // The offset of a motion relative to the input, last as in the scalar solve.
                let offset = sys.term_offsets[t];
                if offset != 0.0 {
                    for v in value.iter_mut() {
                        v.add_real(simd, offset);
                    }
                }
                let power = sys.term_power[t];
                for r in 0..W {
                    output[r].add_jw_power(simd, &value[r], w[r], power);
                }
            }
            // An output that is not finite (or whose |·|² overflows) sends its lane to the
            // scalar path, which solves it again and reports.
            for r in 0..W {
                ok[r] = simd.and_m64s(
                    ok[r],
                    simd.less_than_f64s(output[r].norm_sqr(simd), infinity),
                );
            }
            output
        };
        for (r, value) in output.iter().enumerate() {
            let from = r * lanes;
            if from >= frequencies {
                break;
            }
            let count = lanes.min(frequencies - from);
            ln::store_strided::<S>(
                &value.interleaved(simd),
                &mut out[from * n_out + o..],
                n_out,
                count,
            );
        }
        o += 1;
    }
    mark_redo(simd, &ok, redo)
}

/// One block's frequencies `w` (at most `W` registers of lanes, at least one frequency) in
/// registers; a partial block repeats its last frequency in the lanes and registers left over.
#[inline(always)]
pub(super) fn block_registers<S: Simd, const W: usize>(simd: S, w: &[f64]) -> [S::f64s; W] {
    let lanes = S::F64_LANES;
    let mut registers = [ln::splat(simd, w[w.len() - 1]); W];
    for (r, register) in registers.iter_mut().enumerate() {
        let from = (r * lanes).min(w.len());
        let part = &w[from..(from + lanes).min(w.len())];
        if !part.is_empty() {
            *register = ln::padded(simd, part);
        }
    }
    registers
}

/// `redo[f]` set for each frequency of the block whose lane failed a test in `ok` (one mask
/// per register, `redo` one entry per frequency of the block), cleared for the others;
/// whether any is set.
#[inline(always)]
pub(super) fn mark_redo<S: Simd, const W: usize>(
    simd: S,
    ok: &[S::m64s; W],
    redo: &mut [bool],
) -> bool {
    let mut any = false;
    for (register, redo) in ok.iter().zip(redo.chunks_mut(S::F64_LANES)) {
        let all = ln::all_lanes(simd, *register);
        any |= !all;
        for (l, again) in redo.iter_mut().enumerate() {
            *again = !(all || ln::lane_ok(simd, *register, l));
        }
    }
    any
}

/// What a caller of [`factor_and_solve`] takes from the walk besides its mask.
pub(super) enum Takes<'r, S: Simd, const W: usize> {
    /// The DOFs the outputs need
    /// ([`SystemTerms::formed`](super::program::SystemTerms::formed)); the others' entries of
    /// y are left unspecified.
    Outputs,
    /// Every DOF, and the pivots' reciprocals into the slice (one per column) if one is given.
    EveryDof(Option<&'r mut [[CLanes<S>; W]]>),
}

/// Z(ω) factored in `a` at one block of frequencies `w` and the model's right-hand side
/// solved into `y` (in the plan's order), in the program's order: column by column, the
/// column is factored and its forward substitution done, then one backward pass. Z's entries
/// and the right-hand side's are formed by the step that first reads or updates them
/// ([`FIRST`]): none is stored only to be loaded again. The lanes whose pivot fails the
/// scalar solver's test, or with a DOF that is not finite, are cleared in the mask returned.
/// Which DOFs are formed is what the caller `takes`.
/// `a` is in the walk's layout ([`LanesProgram`](super::program::LanesProgram), `len`
/// entries): each multiplier ends in its entry below the diagonal; the pivots do not stay
/// (their ring is reused), so a caller that solves again on the factor takes their
/// reciprocals ([`Takes::EveryDof`]).
///
/// With `projected`, the walk keeps nothing for a backward pass: y is a ring of
/// [`vector_ring`](super::program::LanesProgram::vector_ring) entries, the output terms'
/// values end in the projection's sums ([`Projection`]), and the test is that every
/// value of y and the outputs (tested by the caller) are finite.
#[inline(always)]
pub(super) fn factor_and_solve<S: Simd, const W: usize, const PROJECTS: bool>(
    simd: S,
    s: &Solver,
    a: &mut [[CLanes<S>; W]],
    y: &mut [[CLanes<S>; W]],
    takes: Takes<'_, S, W>,
    mut projected: Option<Projected<'_, S, W>>,
    w: [S::f64s; W],
) -> [S::m64s; W] {
    let (every_dof, mut recips) = match takes {
        Takes::Outputs => (false, None),
        Takes::EveryDof(recips) => (true, recips),
    };
    let (program, terms) = (s.program(), s.terms());
    let lanes = &program.lanes;
    // y_k's entry: its own, or its place in the ring.
    debug_assert_eq!(
        projected.is_some(),
        PROJECTS,
        "a projection where it projects"
    );
    let (keep, mask) = if PROJECTS {
        (false, lanes.vector_ring - 1)
    } else {
        (true, usize::MAX)
    };
    // The projected walk's sums take every scaled y_k.
    let every_dof = every_dof || !keep;
    let mut parts = [CLanes::zero(simd); W];
    // No closures here: they would not inherit the instruction set `simd` was compiled for.
    let mut w2 = w;
    for r in 0..W {
        w2[r] = ln::mul(simd, w[r], w[r]);
    }
    // Z(ω)'s next entry in the walk's order of them, formed where the walk first needs it.
    let z_stream = &terms.z_stream[..];
    let mut z_next = 0;
    macro_rules! z_entry {
        () => {{
            let [zk, zm, zc] = z_stream[z_next];
            z_next += 1;
            let mut value = [CLanes::zero(simd); W];
            for r in 0..W {
                value[r] = CLanes::new(
                    ln::k_minus_xm(simd, zk, zm, w2[r]),
                    ln::scale(simd, w[r], zc),
                );
            }
            value
        }};
    }
    // The right-hand side's entry at permuted position `k`.
    macro_rules! rhs_entry {
        ($k:expr) => {{
            let (kb, cb) = terms.rhs[$k];
            let mut value = [CLanes::zero(simd); W];
            for r in 0..W {
                value[r] = CLanes::new(ln::splat(simd, kb), ln::scale(simd, w[r], cb));
            }
            value
        }};
    }
    let mut ok = [ln::all_ok(simd); W];
    let columns = lanes.columns.iter().zip(&terms.floors).zip(&terms.formed);
    for (k, ((step, &[fa, fb, fc]), &formed)) in columns.enumerate() {
        // A DOF the caller does not need formed keeps no multiplier for the backward pass
        // and needs no y_k scaled: its forward updates are all it gives.
        let form = every_dof || formed;
        let column = step.below as usize;
        let rows = step.rows as usize;
        // The rows that other rows' updates read unscaled, where no update has stored them.
        for row in 0..rows.saturating_sub(1) {
            if lanes.fresh_below[column + row] {
                a[column + row] = z_entry!();
            }
        }
        let pivot = if step.flags & FRESH_DIAG != 0 {
            z_entry!()
        } else {
            a[step.diag as usize]
        };
        // The column's pivot floor at these frequencies, formed where it is tested (an array
        // of them would be one more stream through memory for a large model).
        let mut recip = pivot;
        for r in 0..W {
            let floor = ln::quadratic(simd, fa, fb, fc, w2[r]);
            recip[r] = pivot[r].recip_checked(simd, floor, &mut ok[r]);
        }
        if let Some(recips) = recips.as_deref_mut() {
            recips[k] = recip;
        }
        // The updates use the unscaled column. Rows are taken last first: row a's updates read
        // the unscaled entries of rows b ≤ a only, so each row's entry can be scaled (to l_a,
        // the multiplier itself) as soon as its own updates are done.
        if rows == 1 {
            // One row (every column of a chain, most of a tree's): its update reaches the
            // diagonal of its own column only.
            let unscaled = if step.flags & FRESH_LAST != 0 {
                z_entry!()
            } else {
                a[column]
            };
            let target = lanes.targets[step.targets as usize];
            let mut value = if target & FIRST != 0 {
                z_entry!()
            } else {
                a[target as usize]
            };
            let mut l = unscaled;
            for r in 0..W {
                l[r] = l[r].mul(simd, &recip[r]);
                value[r].sub_mul(simd, &l[r], &unscaled[r]);
            }
            a[(target & !FIRST) as usize] = value;
            if keep && form {
                a[column] = l;
            }
            // Its forward update with the multiplier at hand.
            let mut scaled = None;
            if step.flags & SCALED != 0 {
                let yk = if step.flags & FRESH_Y != 0 {
                    rhs_entry!(k)
                } else {
                    y[k & mask]
                };
                let i = lanes.forward[step.forward as usize];
                let i_entry = (i & !FIRST) as usize;
                let mut target = if i & FIRST != 0 {
                    rhs_entry!(i_entry)
                } else {
                    y[i_entry & mask]
                };
                for r in 0..W {
                    target[r].sub_mul(simd, &l[r], &yk[r]);
                }
                y[i_entry & mask] = target;
                if form {
                    let mut value = yk;
                    for r in 0..W {
                        value[r] = yk[r].mul(simd, &recip[r]);
                    }
                    scaled = Some(value);
                }
            }
            match (projected.as_mut(), scaled) {
                (Some(projected), _) if PROJECTS => {
                    let rows = &lanes.row_of[column..column + 1];
                    project_column(simd, projected, k, rows, &[l], scaled.as_ref(), mask);
                    add_parts(simd, &mut parts, scaled.as_ref());
                }
                (_, Some(value)) => y[k] = value,
                _ => {}
            }
            continue;
        }
        let mut steps = &lanes.targets[step.targets as usize..];
        for row in (0..rows).rev() {
            let unscaled = if row + 1 == rows && step.flags & FRESH_LAST != 0 {
                z_entry!()
            } else {
                a[column + row]
            };
            let mut l = unscaled;
            for r in 0..W {
                l[r] = l[r].mul(simd, &recip[r]);
            }
            let (row_steps, rest) = steps.split_at(row + 1);
            steps = rest;
            for (b, &target) in row_steps.iter().enumerate() {
                let t = if b == row { unscaled } else { a[column + b] };
                let mut value = if target & FIRST != 0 {
                    z_entry!()
                } else {
                    a[target as usize]
                };
                for r in 0..W {
                    value[r].sub_mul(simd, &l[r], &t[r]);
                }
                a[(target & !FIRST) as usize] = value;
            }
            a[column + row] = l;
        }
        // L y = b: column k's share, now that y_k and the column are final; then y_k ← y_k/d_k.
        // A y_k that is not scaled is exactly 0 (no right-hand side or update reaches it).
        let mut scaled = None;
        if step.flags & SCALED != 0 {
            let yk = if step.flags & FRESH_Y != 0 {
                rhs_entry!(k)
            } else {
                y[k & mask]
            };
            let forward = &lanes.forward[step.forward as usize..][..rows];
            for (&i, l) in forward.iter().zip(&a[column..column + rows]) {
                let i_entry = (i & !FIRST) as usize;
                let mut target = if i & FIRST != 0 {
                    rhs_entry!(i_entry)
                } else {
                    y[i_entry & mask]
                };
                for r in 0..W {
                    target[r].sub_mul(simd, &l[r], &yk[r]);
                }
                y[i_entry & mask] = target;
            }
            if form {
                let mut value = yk;
                for r in 0..W {
                    value[r] = yk[r].mul(simd, &recip[r]);
                }
                scaled = Some(value);
            }
        }
        match (projected.as_mut(), scaled) {
            (Some(projected), _) if PROJECTS => {
                let (ls, rows) = (
                    &a[column..column + rows],
                    &lanes.row_of[column..column + rows],
                );
                project_column(simd, projected, k, rows, ls, scaled.as_ref(), mask);
                add_parts(simd, &mut parts, scaled.as_ref());
            }
            (_, Some(value)) => y[k] = value,
            _ => {}
        }
    }
    debug_assert_eq!(
        z_next,
        z_stream.len(),
        "the walk forms every entry of the stream"
    );
    // Lᵀ x = y, in the plan's order, k from the last DOF down: y_k's updates summed in
    // registers, then y_k is final and added to the test while it is at hand (not in one
    // more pass over y, which a large model reads from memory). Every DOF formed must be
    // finite, not only those the outputs combine: the sum of their parts per lane is finite
    // unless some part is not (or finite ones overflow the sum, a lane the scalar path then
    // solves as well), in adds that leave the multiply units alone.
    let infinity = ln::splat(simd, f64::INFINITY);
    let backward = if keep { &lanes.columns[..] } else { &[] };
    for (k, (step, &formed)) in backward.iter().zip(&terms.formed).enumerate().rev() {
        if !(every_dof || formed) {
            continue;
        }
        let mut target = if step.flags & SCALED != 0 {
            y[k]
        } else {
            [CLanes::zero(simd); W]
        };
        if step.flags & BACKWARD_ALL != 0 {
            let column = step.below as usize..(step.below + step.rows) as usize;
            for (l, &i) in a[column.clone()].iter().zip(&lanes.row_of[column]) {
                let yi = y[i as usize];
                for r in 0..W {
                    target[r].sub_mul(simd, &l[r], &yi[r]);
                }
            }
        } else {
            for &[i, entry] in
                &lanes.backward[step.backward as usize..][..step.backward_len as usize]
            {
                let (yi, l) = (y[i as usize], a[entry as usize]);
                for r in 0..W {
                    target[r].sub_mul(simd, &l[r], &yi[r]);
                }
            }
        }
        y[k] = target;
        add_parts(simd, &mut parts, Some(&target));
    }
    for r in 0..W {
        let sum = simd.abs_f64s(simd.add_f64s(parts[r].re, parts[r].im));
        ok[r] = simd.and_m64s(ok[r], simd.less_than_f64s(sum, infinity));
    }
    ok
}

/// `value` added to the parts whose sum is tested finite.
#[inline(always)]
fn add_parts<S: Simd, const W: usize>(
    simd: S,
    parts: &mut [CLanes<S>; W],
    value: Option<&[CLanes<S>; W]>,
) {
    if let Some(value) = value {
        for r in 0..W {
            parts[r].re = simd.add_f64s(parts[r].re, value[r].re);
            parts[r].im = simd.add_f64s(parts[r].im, value[r].im);
        }
    }
}

/// Column k's share of the output terms' forward substitutions (the column factored, its
/// multipliers `ls` of the DOFs `rows`): each term that reaches the column adds z_k · y_k
/// (`scaled`, D⁻¹ L⁻¹ b at k; none where it is exactly 0) to its sum and takes l_i z_k
/// from each row's z_i.
#[inline(always)]
fn project_column<S: Simd, const W: usize>(
    simd: S,
    projected: &mut Projected<'_, S, W>,
    k: usize,
    rows: &[u32],
    ls: &[[CLanes<S>; W]],
    scaled: Option<&[CLanes<S>; W]>,
    mask: usize,
) {
    let Projected {
        projection,
        z,
        sums,
    } = projected;
    let ring = mask + 1;
    for step in projection.column(k) {
        let term = step.term as usize;
        let z = &mut z[term * ring..(term + 1) * ring];
        let zk = if step.fresh {
            real_lanes(simd, step.coefficient)
        } else {
            z[k & mask]
        };
        if let Some(yk) = scaled {
            for r in 0..W {
                sums[term][r].add_mul(simd, &zk[r], &yk[r]);
            }
        }
        let firsts = &projection.rows[step.rows as usize..][..rows.len()];
        for ((l, &i), &(first, coefficient)) in ls.iter().zip(rows).zip(firsts) {
            let entry = i as usize & mask;
            let mut target = if first {
                real_lanes(simd, coefficient)
            } else {
                z[entry]
            };
            for r in 0..W {
                target[r].sub_mul(simd, &l[r], &zk[r]);
            }
            z[entry] = target;
        }
    }
}

/// The real number `c` in every lane of `W` registers.
#[inline(always)]
fn real_lanes<S: Simd, const W: usize>(simd: S, c: f64) -> [CLanes<S>; W] {
    [CLanes::new(ln::splat(simd, c), ln::splat(simd, 0.0)); W]
}
