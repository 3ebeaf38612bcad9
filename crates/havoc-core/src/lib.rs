//! no_std, allocation-free support for havoc's generated solvers.
//!
//! Generated code depends only on this crate: [`Complex64`], the scalar
//! functions of [`math`] (libm, so they work without std), the pivoting
//! fallback [`dense::solve`], and the [`FrequencyResponse`] trait that both
//! back ends implement so analyses are written once. [`wh`] is the ISO 5349-1
//! hand-arm frequency weighting, for in-tool exposure estimates.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod dense;
pub mod lanes;
pub mod math;
pub mod wh;

pub use num_complex::{Complex32, Complex64};

/// Why a frequency point could not be solved: the one error of every back end.
#[derive(Clone, Debug, PartialEq)]
pub enum SolveError {
    /// Z(ω) is singular: at ω = 0 a DOF with no static stiffness path (a free
    /// rigid-body mode), or a massless node with nothing to hold it.
    Singular {
        /// The frequency (Hz).
        freq_hz: f64,
    },
    /// A value is not finite (a parameter or frequency out of bounds).
    NotFinite {
        /// The frequency (Hz).
        freq_hz: f64,
    },
}

impl SolveError {
    /// A singular Z at ω (rad/s).
    pub fn singular_at(omega: f64) -> SolveError {
        SolveError::Singular {
            freq_hz: omega / (2.0 * core::f64::consts::PI),
        }
    }

    /// A value that is not finite at ω (rad/s).
    pub fn not_finite_at(omega: f64) -> SolveError {
        SolveError::NotFinite {
            freq_hz: omega / (2.0 * core::f64::consts::PI),
        }
    }
}

/// A frequency as a reader would write it: plain in 1e-5..1e16, in exponent form outside.
struct Hz(f64);

impl core::fmt::Display for Hz {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let a = self.0.abs();
        if self.0 != 0.0 && self.0.is_finite() && !(1e-5..1e16).contains(&a) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

impl core::fmt::Display for SolveError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SolveError::Singular { freq_hz } if *freq_hz == 0.0 => write!(
                f,
                "the static stiffness matrix is singular: the model has an unconstrained (rigid-body) mode, so there is no static (0 Hz) response"
            ),
            SolveError::Singular { freq_hz } => write!(
                f,
                "the dynamic stiffness is singular at {} Hz",
                Hz(*freq_hz)
            ),
            SolveError::NotFinite { freq_hz } => {
                write!(
                    f,
                    "the response at {} Hz is not finite in double precision",
                    Hz(*freq_hz)
                )
            }
        }
    }
}

impl core::error::Error for SolveError {}

/// A model's frequency response per unit input motion, at one parameter set: what the
/// analyses need from a back end. Implemented by the interpreter and by every generated
/// solver (f64 and f32), so sweeps, band RMS values, isolator assessments and tuning
/// objectives are written once. Methods take `&mut self` so an implementation may keep
/// scratch space.
pub trait FrequencyResponse {
    /// Number of DOFs.
    fn n_dofs(&self) -> usize;
    /// Number of named outputs.
    fn n_outputs(&self) -> usize;
    /// DOF responses at ω (rad/s) into `dofs` (length [`Self::n_dofs`]).
    fn solve_dofs(&mut self, omega: f64, dofs: &mut [Complex64]) -> Result<(), SolveError>;
    /// Output ratios at ω into `outputs` (length [`Self::n_outputs`]).
    fn solve_outputs(&mut self, omega: f64, outputs: &mut [Complex64]) -> Result<(), SolveError>;
    /// Output ratios at ω into `outputs`, and the force the input exerts per unit input
    /// displacement (N/m), from which impedance F/(iω) and apparent mass F/(−ω²) follow.
    fn solve_point(
        &mut self,
        omega: f64,
        outputs: &mut [Complex64],
    ) -> Result<Complex64, SolveError>;
    /// Outputs at every ω of `omegas` into `out`, row-major (`omegas.len()` rows of
    /// [`Self::n_outputs`]); the first failing frequency's error. By default one
    /// [`Self::solve_outputs`] per frequency; back ends with a batched kernel override it.
    fn outputs_batched(&mut self, omegas: &[f64], out: &mut [Complex64]) -> Result<(), SolveError> {
        let n_out = self.n_outputs();
        for (w, row) in omegas.iter().zip(out.chunks_mut(n_out.max(1))) {
            self.solve_outputs(*w, &mut row[..n_out])?;
        }
        Ok(())
    }
}

/// Smallest |pivot|² relative to its column's squared scale that the
/// elimination plan accepts without pivoting (a pivot of 1e-10 relative).
pub const PIVOT_TOLERANCE_SQ: f64 = 1e-20;

/// [`PIVOT_TOLERANCE_SQ`] of the single-precision solvers: a pivot of 1e-5
/// relative, since f32 resolves only about 7 digits. In f64 because the floors
/// are prepared in f64, once per parameter set.
pub const PIVOT_TOLERANCE_SQ_F32: f64 = 1e-10;

/// Whether a pivot is safe: finite and not small against its column's scale
/// (`scale_sq` is the sum of |entry|² of the column before elimination, or
/// an upper bound of it).
#[inline]
pub fn pivot_ok(pivot: Complex64, scale_sq: f64) -> bool {
    pivot_norm_ok(pivot.norm_sqr(), scale_sq)
}

/// [`pivot_ok`] on |pivot|², for callers that need |pivot|² anyway. `p` is
/// a squared norm, so `p < ∞` is exactly `p.is_finite()` (false for NaN too);
/// written as the two compares that `lanes::CLanes::recip_checked` makes
/// per lane.
#[inline(always)]
pub fn pivot_norm_ok(p: f64, scale_sq: f64) -> bool {
    pivot_norm_above(p, PIVOT_TOLERANCE_SQ * scale_sq)
}

/// [`pivot_norm_ok`] with the tolerance applied beforehand: `floor` is
/// [`PIVOT_TOLERANCE_SQ`] × the column's squared scale, which generated code
/// prepares once per parameter set instead of multiplying at every pivot.
#[inline(always)]
pub fn pivot_norm_above(p: f64, floor: f64) -> bool {
    p < f64::INFINITY && p > floor
}

/// 1 / pivot, or None where [`pivot_norm_above`] rejects |pivot|² against
/// `floor` (see there). One division: conj(pivot) / |pivot|², with
/// |pivot|² shared with the test.
#[inline(always)]
pub fn checked_recip(pivot: Complex64, floor: f64) -> Option<Complex64> {
    let p = pivot.norm_sqr();
    if pivot_norm_above(p, floor) {
        let r = 1.0 / p;
        Some(Complex64::new(pivot.re * r, -(pivot.im * r)))
    } else {
        None
    }
}

/// [`checked_recip`] in single precision, for the f32 solvers.
#[inline(always)]
pub fn checked_recip32(pivot: Complex32, floor: f32) -> Option<Complex32> {
    let p = pivot.norm_sqr();
    if p < f32::INFINITY && p > floor {
        let r = 1.0 / p;
        Some(Complex32::new(pivot.re * r, -(pivot.im * r)))
    } else {
        None
    }
}
