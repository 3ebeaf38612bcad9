//! havoc: the std toolkit for lumped biodynamic vibration models.
//!
//! Two layers, one folder each: [`solve`], the interpreter back end — [`Solver`] evaluates a
//! model's derived equations at a parameter set and solves them per frequency by walking an
//! elimination [`plan::Plan`], and [`sweep`] builds frequency grids, response tables and band
//! RMS values on top of it — and [`analysis`], what is computed from responses (modes, time
//! histories, sensitivities and fits, the standards, design tools). The reference study, its
//! report and figures are the crate `havoc-study`; the compiled back end is `model!`.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod analysis;
// Support for the fuzz target and the robustness tests, not an API for users.
#[doc(hidden)]
pub mod pipeline;
pub mod solve;

/// The elimination plan (shared with the code generator).
pub use havoc_model::plan;
// The layers' modules at the crate root too, where every user has found them.
pub use analysis::{
    explore, exposure, fit, isolator, lowest_modes, modal, montecarlo, objective, sensitivity,
    timedomain, tuning,
};
pub use solve::{solver, sweep};

pub use havoc_model as model;
pub use solver::{OutputWalk, Response, SolveError, Solver};

/// Compiles a model file (a string literal path relative to the using
/// crate's `CARGO_MANIFEST_DIR`) or an inline model into one module of
/// specialised, allocation-free solver code per model: `havoc_macros::model!`
/// through this crate, so a crate that depends on havoc needs nothing else.
///
/// ```
/// havoc::model! {
///     model sdof {
///         input base: x;
///         mass m1 = 1 kg;
///         link s: base -- m1 { k = 1e4 N/m, c = 10 N*s/m }
///         output T = m1 / base;
///     }
/// }
/// let w = 2.0 * std::f64::consts::PI * 5.0;
/// let t = sdof::outputs(&sdof::Params::default(), w).T;
/// // The base-excited oscillator: |T| = |k + iωc| / |k − ω²m + iωc|.
/// let (k, c, m) = (1e4, 10.0, 1.0);
/// let exact = (k * k + (w * c).powi(2)).sqrt() / ((k - w * w * m).powi(2) + (w * c).powi(2)).sqrt();
/// assert!((t.norm() - exact).abs() < 1e-12 * exact);
/// ```
#[macro_export]
macro_rules! model {
    ($($input:tt)*) => {
        $crate::__private::model_with_core! { [$crate::__private::havoc_core] $($input)* }
    };
}

/// What [`model!`]'s expansion refers to.
#[doc(hidden)]
pub mod __private {
    pub use havoc_core;
    pub use havoc_macros::model_with_core;
}
