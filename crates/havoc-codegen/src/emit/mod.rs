//! Emitting one model's module.
//!
//! [`generate_with`] computes the module's [`parts::Parts`] from the model, its equations and
//! the elimination plan (`parts`), and each item of the module is made by its own function
//! (`items`: params, matrices, prepared, scalar solve, batched solve, API, and the module
//! around them), each checked against a golden file (`golden_tests`).

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

use havoc_model::expr::{Expr, Func};
use havoc_model::plan::Plan;
use havoc_model::{Equations, Model};

use crate::locals::Locals;

/// What was generated, with the numbers the header reports.
pub struct Generated {
    /// The module.
    pub tokens: TokenStream,
    /// Number of DOFs.
    pub n_dofs: usize,
    /// Slots of the factor (structural nonzeros of the lower triangle, fill included).
    pub slots: usize,
    /// Fill-in slots.
    pub fill: usize,
    /// Real floating-point operations per frequency point (exact, as emitted).
    pub flops: usize,
    /// The elimination order (DOF names).
    pub order: Vec<String>,
    /// Warnings about the module (an f32 solver of an ill-conditioned model).
    pub warnings: Vec<String>,
}

pub(crate) fn lit(v: f64) -> TokenStream {
    if v < 0.0 {
        let l = Literal::f64_unsuffixed(-v);
        quote!((-#l))
    } else {
        let l = Literal::f64_unsuffixed(v);
        quote!(#l)
    }
}

/// The Rust identifier of a model's name (a parameter, an output, the model): itself; a Rust
/// keyword as a raw identifier (`r#fn`); the four keywords that cannot be raw (`self`,
/// `Self`, `super`, `crate`) with a trailing underscore (`self_`).
pub fn param_ident(name: &str) -> Ident {
    if syn::parse_str::<Ident>(name).is_ok() {
        return Ident::new(name, Span::call_site());
    }
    match name {
        "self" | "Self" | "super" | "crate" | "_" => format_ident!("{}_", name),
        _ => Ident::new_raw(name, Span::call_site()),
    }
}

/// What a generated expression names: the parameters' `let` bindings, and the functions'
/// calls (sin, cos, ...), each distinct one bound once before the entries. A model's rotary
/// links repeat cos β in dozens of entries, and the compiler does not merge calls of a
/// function it cannot see is pure: unmerged, hand8's `Prepared::new` made 88 calls.
pub(crate) struct Names<'a> {
    params: &'a [String],
    /// Each distinct call, by its text (its argument's calls already named), and its local.
    calls: std::collections::HashMap<String, Ident>,
}

impl<'a> Names<'a> {
    /// The names of `params` and of every distinct call in `exprs`, with the bindings of
    /// the calls (to follow the parameters' bindings), inner calls first.
    pub(crate) fn new<'e>(
        params: &'a [String],
        exprs: impl IntoIterator<Item = &'e Expr>,
    ) -> (Names<'a>, Vec<TokenStream>) {
        let mut names = Names {
            params,
            calls: std::collections::HashMap::new(),
        };
        let mut bindings = Vec::new();
        for e in exprs {
            names.bind_calls(e, &mut bindings);
        }
        (names, bindings)
    }

    /// Binds the calls of `e` not bound yet, inner ones first.
    fn bind_calls(&mut self, e: &Expr, bindings: &mut Vec<TokenStream>) {
        match e {
            Expr::Const(_) | Expr::Param(_) => {}
            Expr::Add(ts) | Expr::Mul(ts) => {
                for t in ts {
                    self.bind_calls(t, bindings);
                }
            }
            Expr::Div(a, b) => {
                self.bind_calls(a, bindings);
                self.bind_calls(b, bindings);
            }
            Expr::Call(f, a) => {
                self.bind_calls(a, bindings);
                let call = call(*f, expr(a, self));
                let key = call.to_string();
                if !self.calls.contains_key(&key) {
                    let id = format_ident!("__call{}", self.calls.len());
                    bindings.push(quote!(let #id: f64 = #call;));
                    self.calls.insert(key, id);
                }
            }
        }
    }
}

/// `(a op b op c)`.
fn join(items: &[Expr], names: &Names, op: TokenStream) -> TokenStream {
    let mut out = TokenStream::new();
    for (k, e) in items.iter().enumerate() {
        if k > 0 {
            out.extend(op.clone());
        }
        out.extend(expr(e, names));
    }
    quote!((#out))
}

/// A call of havoc-core's `f` on `arg`.
fn call(f: Func, arg: TokenStream) -> TokenStream {
    let name = match f {
        Func::Sin => "sin",
        Func::Cos => "cos",
        Func::Tan => "tan",
        Func::Sqrt => "sqrt",
        Func::Exp => "exp",
        Func::Ln => "ln",
        Func::Abs => "abs",
    };
    let f = format_ident!("{}", name);
    quote!(::havoc_core::math::#f(#arg))
}

/// An expression as Rust, over `let` bindings named like the parameters and the calls
/// [`Names`] bound (a call not bound is made where it stands).
fn expr(e: &Expr, names: &Names) -> TokenStream {
    match e {
        Expr::Const(c) => lit(*c),
        Expr::Param(i) => {
            let id = param_ident(&names.params[*i]);
            quote!(#id)
        }
        Expr::Add(ts) => join(ts, names, quote!(+)),
        Expr::Mul(fs) => join(fs, names, quote!(*)),
        Expr::Div(a, b) => {
            let (a, b) = (expr(a, names), expr(b, names));
            quote!((#a / #b))
        }
        Expr::Call(f, a) => {
            let call = call(*f, expr(a, names));
            match names.calls.get(&call.to_string()) {
                Some(id) => quote!(#id),
                None => call,
            }
        }
    }
}

/// Packs the nonzero entries of a list of expressions: (values, index of each entry or None).
pub(crate) fn pack<'a>(
    entries: impl Iterator<Item = &'a Expr>,
) -> (Vec<&'a Expr>, Vec<Option<usize>>) {
    let mut values = Vec::new();
    let mut index = Vec::new();
    for e in entries {
        if e.is_zero() {
            index.push(None);
        } else {
            index.push(Some(values.len()));
            values.push(e);
        }
    }
    (values, index)
}
/// The arithmetic of a generated solver's frequency points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Precision {
    /// f64 throughout, with the batched SIMD kernel.
    #[default]
    F64,
    /// f32 per frequency point (for single-precision FPUs such as the Cortex-M4F's):
    /// parameters, matrices and the once-per-parameter-set preparation stay f64, and are
    /// rounded to f32 once; the solve, the outputs and the pivot tests are f32. No SIMD
    /// kernel: the batched methods loop the scalar solve.
    F32,
}

/// The names a precision's code is written in.
struct Float {
    /// `f64` or `f32`.
    real: Ident,
    /// `Complex64` or `Complex32`.
    complex: Ident,
    /// `checked_recip` or `checked_recip32`.
    recip: Ident,
    /// The pivot tolerance constant of havoc-core.
    tolerance: TokenStream,
}

impl Float {
    fn new(precision: Precision) -> Float {
        match precision {
            Precision::F64 => Float {
                real: format_ident!("f64"),
                complex: format_ident!("Complex64"),
                recip: format_ident!("checked_recip"),
                tolerance: quote!(::havoc_core::PIVOT_TOLERANCE_SQ),
            },
            Precision::F32 => Float {
                real: format_ident!("f32"),
                complex: format_ident!("Complex32"),
                recip: format_ident!("checked_recip32"),
                tolerance: quote!(::havoc_core::PIVOT_TOLERANCE_SQ_F32),
            },
        }
    }
}

#[cfg(test)]
mod golden_tests;
mod items;
mod parts;

pub use parts::{generate, generate_with};
