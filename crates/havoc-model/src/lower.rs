//! Lowering values: units to SI factors, names to parameters, with dimension checks.

use crate::ast::{BinOp, Value, ValueExpr};
use crate::diag::Diagnostic;
use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::expr::{Expr, Func};
use crate::model::Param;
use crate::units::{self, Dim};

/// Turns written values into SI expressions over a parameter list.
pub struct Lowerer<'a> {
    /// The parameters names may refer to (empty where only constants are allowed).
    pub params: &'a [Param],
    /// Whether parameters may be named (false for parameter defaults and ranges).
    pub allow_params: bool,
}

/// An example unit for a dimension, for messages (`N/m` for a stiffness).
pub fn example_unit(dim: Dim) -> String {
    units::KINDS
        .iter()
        .find(|k| k.dim == dim)
        .map(|k| {
            if k.display_unit.is_empty() {
                "no unit".to_string()
            } else {
                k.display_unit.to_string()
            }
        })
        .unwrap_or_else(|| dim.to_string())
}

/// Help for a name that is a unit symbol followed by digits (`mm2`, `s2`):
/// a unit's power is written with `^`, and without it the name is read as a
/// parameter.
fn unit_power_typo(name: &str) -> Option<String> {
    let digits = name.trim_start_matches(|c: char| !c.is_ascii_digit());
    let symbol = &name[..name.len() - digits.len()];
    let is_power = !digits.is_empty()
        && digits.chars().all(|c| c.is_ascii_digit())
        && units::lookup(symbol).is_some();
    is_power.then(|| format!("a unit's power is written with `^`: `{symbol}^{digits}`"))
}

fn describe(dim: Dim) -> String {
    match units::KINDS.iter().find(|k| k.dim == dim) {
        Some(k) if k.name == "ratio" => "a pure number".to_string(),
        Some(k) => {
            let name = k.name.replace('_', " ");
            let article = if name.starts_with(['a', 'e', 'i', 'o', 'u']) {
                "an"
            } else {
                "a"
            };
            format!("{article} {name} ({})", k.display_unit)
        }
        None => format!("a value of dimension {dim}"),
    }
}

impl Lowerer<'_> {
    /// Lowers a value and checks that its dimension is `want`; `what` names the
    /// value for the message (`the stiffness of link wrist`).
    pub fn lower_as(&self, v: &Value, want: Dim, what: &str) -> Result<Expr, Diagnostic> {
        let (e, dim) = self.lower(v)?;
        if units::compatible(want, dim) {
            return Ok(e);
        }
        let has_unit = contains_unit_or_param(v);
        let d = if dim == Dim::NONE && !has_unit {
            Diagnostic::error(
                format!("{what} needs a unit: expected {}", describe(want)),
                v.span,
            )
            .with_label("no unit")
            .with_help(format!(
                "write the unit after the number, as in `1.0 {}`",
                example_unit(want)
            ))
        } else {
            Diagnostic::error(
                format!(
                    "{what} has the wrong unit: expected {}, found {}",
                    describe(want),
                    describe(dim)
                ),
                v.span,
            )
            .with_label(format!("this is {}", describe(dim)))
        };
        let d = if divides_by_a_number_with_unit(v) {
            d.with_help(
                "a unit binds to the number before it: `pi/2 rad` is pi / (2 rad); to divide first, write `pi/2 * 1 rad`",
            )
        } else {
            d
        };
        Err(d)
    }

    /// Lowers a value to an SI expression and its dimension.
    pub fn lower(&self, v: &Value) -> Result<(Expr, Dim), Diagnostic> {
        match &v.expr {
            ValueExpr::Number { value, unit } => {
                let (factor, dim) = match unit {
                    None => (1.0, Dim::NONE),
                    Some(u) => {
                        let mut factor = 1.0;
                        let mut dim = Dim::NONE;
                        for (sym, p) in &u.factors {
                            let unit = units::lookup(&sym.text).ok_or_else(|| {
                                Diagnostic::error(format!("unknown unit `{}`", sym.text), sym.span)
                            })?;
                            factor *= unit.factor.powi(i32::from(*p));
                            dim = dim.times(unit.dim.powi(*p));
                        }
                        (factor, dim)
                    }
                };
                let si = value * factor;
                if !si.is_finite() {
                    return Err(Diagnostic::error(
                        format!("the number {value} is too large to represent"),
                        v.span,
                    ));
                }
                Ok((Expr::Const(si), dim))
            }
            ValueExpr::Ident(n) => {
                if n.text == "pi" {
                    return Ok((Expr::Const(std::f64::consts::PI), Dim::NONE));
                }
                let found = self.params.iter().position(|p| p.name == n.text);
                match found {
                    Some(i) if self.allow_params => Ok((Expr::Param(i), self.params[i].kind.dim)),
                    Some(_) => Err(Diagnostic::error(
                        format!(
                            "`{}` is a parameter; here only a constant value is allowed",
                            n.text
                        ),
                        n.span,
                    )),
                    None if !self.allow_params => {
                        let d = Diagnostic::error(
                            format!("`{}` is not a number: this value must be a finite constant with its unit, such as 5000 N/m", n.text),
                            n.span,
                        );
                        Err(match unit_power_typo(&n.text) {
                            Some(help) => d.with_help(help),
                            None => d,
                        })
                    }
                    None => {
                        let names: Vec<&str> =
                            self.params.iter().map(|p| p.name.as_str()).collect();
                        let mut d =
                            Diagnostic::error(format!("unknown parameter `{}`", n.text), n.span)
                                .with_label("not a parameter of this model");
                        if let Some(help) = unit_power_typo(&n.text) {
                            d = d.with_help(help);
                        } else if let Some(s) =
                            crate::suggest::closest(&n.text, names.iter().copied())
                        {
                            d = d.with_help(format!("did you mean `{s}`?"));
                        } else if units::lookup(&n.text).is_some() {
                            d = d.with_help("a unit follows a number, as in `2 kg`");
                        }
                        Err(d)
                    }
                }
            }
            ValueExpr::Neg(a) => {
                let (e, d) = self.lower(a)?;
                Ok((Expr::neg(e), d))
            }
            ValueExpr::Binary(op, a, b) => {
                let (ea, da) = self.lower(a)?;
                let (eb, db) = self.lower(b)?;
                match op {
                    BinOp::Add | BinOp::Sub => {
                        if da != db && !(da.same_mlt(db) && da != Dim::ANGLE && db != Dim::ANGLE) {
                            return Err(Diagnostic::error(
                                format!(
                                    "cannot {} {} and {}",
                                    if *op == BinOp::Add { "add" } else { "subtract" },
                                    describe(da),
                                    describe(db)
                                ),
                                v.span,
                            ));
                        }
                        let e = if *op == BinOp::Add {
                            Expr::add(ea, eb)
                        } else {
                            Expr::sub(ea, eb)
                        };
                        Ok((e, da))
                    }
                    BinOp::Mul => Ok((Expr::mul(ea, eb), da.times(db))),
                    BinOp::Div => Ok((Expr::div(ea, eb), da.per(db))),
                }
            }
            ValueExpr::Call(name, arg) => {
                let func = Func::named(&name.text).ok_or_else(|| {
                    let known: Vec<&str> = Func::ALL.iter().map(|(_, n)| *n).collect();
                    Diagnostic::error(format!("unknown function `{}`", name.text), name.span)
                        .with_help(format!("known functions: {}", known.join(", ")))
                })?;
                let (e, d) = self.lower(arg)?;
                let dim = match func {
                    Func::Sin | Func::Cos | Func::Tan => {
                        if d != Dim::ANGLE {
                            return Err(Diagnostic::error(
                                format!("`{}` takes an angle, found {}", name.text, describe(d)),
                                arg.span,
                            )
                            .with_help("give the angle a unit, as in `30 deg`"));
                        }
                        Dim::NONE
                    }
                    Func::Sqrt => d.sqrt().ok_or_else(|| {
                        Diagnostic::error(
                            format!("the square root of {} has no unit", describe(d)),
                            arg.span,
                        )
                    })?,
                    Func::Exp | Func::Ln => {
                        if d != Dim::NONE {
                            return Err(Diagnostic::error(
                                format!(
                                    "`{}` takes a pure number, found {}",
                                    name.text,
                                    describe(d)
                                ),
                                arg.span,
                            ));
                        }
                        Dim::NONE
                    }
                    Func::Abs => d,
                };
                Ok((Expr::call(func, e), dim))
            }
            ValueExpr::Power(base, power) => {
                let (e, d) = self.lower(base)?;
                // Repeated products keep the expression language (and so the derivatives,
                // the tape and the generated code) free of a power function.
                let magnitude =
                    (1..power.unsigned_abs()).fold(e.clone(), |acc, _| Expr::mul(acc, e.clone()));
                let expr = match power.signum() {
                    0 => Expr::ONE,
                    1 => magnitude,
                    _ => Expr::div(Expr::ONE, magnitude),
                };
                Ok((expr, d.powi(*power)))
            }
        }
    }
}

/// Whether a value divides by a number written with a unit anywhere (`a / 2 rad`), the usual
/// cause of a wrong unit when the writer meant `(a / 2) rad`.
fn divides_by_a_number_with_unit(v: &Value) -> bool {
    match &v.expr {
        ValueExpr::Binary(BinOp::Div, _, b)
            if matches!(b.expr, ValueExpr::Number { unit: Some(_), .. }) =>
        {
            true
        }
        ValueExpr::Binary(_, a, b) => {
            divides_by_a_number_with_unit(a) || divides_by_a_number_with_unit(b)
        }
        ValueExpr::Neg(a) | ValueExpr::Call(_, a) | ValueExpr::Power(a, _) => {
            divides_by_a_number_with_unit(a)
        }
        ValueExpr::Number { .. } | ValueExpr::Ident(_) => false,
    }
}

/// Whether a value mentions a unit or a parameter anywhere (a bare `3` does not).
fn contains_unit_or_param(v: &Value) -> bool {
    match &v.expr {
        ValueExpr::Number { unit, .. } => unit.is_some(),
        ValueExpr::Ident(n) => n.text != "pi",
        ValueExpr::Neg(a) => contains_unit_or_param(a),
        ValueExpr::Binary(_, a, b) => contains_unit_or_param(a) || contains_unit_or_param(b),
        ValueExpr::Call(_, a) | ValueExpr::Power(a, _) => contains_unit_or_param(a),
    }
}
