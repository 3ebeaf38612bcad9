//! The havoc model language.
//!
//! A model of masses, rigid bodies, springs, dampers, torsion elements,
//! preloads and outputs is parsed (with syn, from a file or a macro's tokens),
//! checked with located diagnostics, and turned into symbolic linear equations
//! of motion `M q'' + C q' + K q = kb x0 + cb x0'` whose entries are
//! expressions in the model's parameters.
//!
//! ```
//! let text = r#"
//!     model sdof {
//!         param k: stiffness = 1.0e4 N/m;
//!         input base: x;
//!         mass m1 = 1 kg;
//!         link spring: base -- m1 { k = k, c = 20 N*s/m }
//!         output T = m1 / base;
//!     }
//! "#;
//! let mut loader = havoc_model::Loader::new();
//! loader.load_str("sdof.havoc", text, None);
//! let model = loader.build("sdof").expect("a valid model");
//! let eqs = havoc_model::derive(&model);
//! let num = eqs.evaluate(&model.defaults());
//! assert_eq!(num.k.to_dense(), vec![1.0e4]);
//! assert_eq!(num.kb, vec![1.0e4]);
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// Diagnostics are the cold path and carry their text, help and related places.
#![allow(clippy::result_large_err)]

pub mod ast;
mod check;
pub mod codes;
pub mod derive;
pub mod diag;
pub mod expr;
pub mod loader;
mod lower;
pub mod model;
pub mod parse;
pub mod plan;
pub mod settings;
pub mod span;
pub mod sparse;
pub mod suggest;
pub mod tape;
pub mod units;
pub mod warnings;

pub use codes::Code;
pub use derive::{derive, Equations, Evaluated, ForceRow};
pub use diag::{Diagnostic, MessageFormat, Severity, Sources};
pub use loader::{load_model, Loader};
pub use model::Model;
pub use parse::parse_value_str;
pub use settings::{apply_settings, parse_quantity, parse_setting};
pub use sparse::SymSparse;
