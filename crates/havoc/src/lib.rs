//! havoc: the std toolkit for lumped biodynamic vibration models.
//!
//! The interpreter back end ([`Solver`]) evaluates a model's derived equations
//! at a parameter set and solves them per frequency by walking an elimination
//! [`plan::Plan`]; [`sweep`] builds frequency grids, response tables and band
//! RMS values on top of it.
#![forbid(unsafe_code)]

pub mod exposure;
pub mod isolator;
pub mod modal;
pub mod montecarlo;
/// The elimination plan (shared with the code generator).
pub use havoc_model::plan;
pub mod pipeline;
pub mod plot;
pub mod report;
pub mod sensitivity;
pub mod solver;
pub mod study;
pub mod sweep;
pub mod timedomain;
pub mod tuning;

pub use havoc_model as model;
pub use solver::{Response, SolveError, Solver};
