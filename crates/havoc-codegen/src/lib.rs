//! The havoc code generator.
//!
//! Turns a checked model's equations into a Rust module of straight-line,
//! allocation-free, `no_std` code: the elimination plan of
//! [`havoc_model::plan::Plan`] unrolled over the structural nonzeros of
//! Z(ω) = K − ω²M + iωC, with ω-independent values prepared once per
//! parameter set. [`expand`] is the whole of the `model!` macro; [`expand_file`]
//! serves `cargo xtask codegen`, which formats the same tokens.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod batched;
mod emit;
mod expand;

pub use emit::{generate, Generated};
pub use expand::{expand, expand_file, expand_with_core, format_file, rebase_core};
