//! One module per command.

pub mod check;
pub mod info;
pub mod matrices;
pub mod modes;
pub mod reproduce;
pub mod simulate;
pub mod sweep;
pub mod tune;
