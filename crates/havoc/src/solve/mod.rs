//! The interpreter back end: the scalar solver that walks the elimination plan per
//! frequency ([`solver`]), its batched walk over SIMD lanes of frequencies and the
//! sensitivities' solves on the same walk (private), the
//! frequency grids, response tables and band RMS values built on them ([`sweep`]), and the
//! choice of back end for analyses that solve at many parameter sets ([`family`]).

pub(crate) mod batched;
pub(crate) mod derived;
pub mod family;
pub(crate) mod program;
pub(crate) mod projection;
pub mod solver;
pub mod sweep;
