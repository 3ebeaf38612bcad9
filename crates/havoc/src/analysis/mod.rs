//! Analyses built on the back ends: modal analysis and time-domain simulation, parameter
//! sensitivities and fitting, the standards (ISO 10819-style isolator assessment, ISO 5349-1
//! exposure), and design tools (Monte Carlo, design exploration, absorber tuning, with the
//! objective they share in [`objective`]).

pub mod explore;
pub mod exposure;
pub mod fit;
pub mod isolator;
pub mod lowest_modes;
pub mod modal;
pub mod montecarlo;
pub mod objective;
pub mod sensitivity;
pub mod timedomain;
pub mod tuning;
