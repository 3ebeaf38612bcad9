//! One module per command.

pub mod check;
pub mod info;
pub mod matrices;
pub mod sweep;
