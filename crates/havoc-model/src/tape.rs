//! Straight-line evaluation of many expressions at once: each distinct
//! subexpression (a `cos(beta)`, a `Lu - du`) is computed once per parameter
//! set instead of once per entry it appears in. For loops over many parameter
//! sets (Monte Carlo, optimisation), where walking every entry's tree
//! dominated the cost of a sample.
//!
//! Sums and products are evaluated left to right as [`Expr::eval`] does, so
//! the values are the same bit for bit.

use std::collections::HashMap;

use crate::derive::{Equations, Evaluated};
use crate::expr::{Expr, Func};

/// One instruction; operands are indices of earlier instructions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Op {
    /// A constant, by its bits (so that it can be hashed).
    Const(u64),
    Param(usize),
    Add(usize, usize),
    Mul(usize, usize),
    Div(usize, usize),
    Call(Func, usize),
}

/// Expressions compiled to one list of instructions with shared
/// subexpressions, and the instruction of each expression's value.
#[derive(Clone, Debug)]
pub struct Tape {
    ops: Vec<Op>,
    roots: Vec<usize>,
}

impl Tape {
    /// Compiles `exprs`, in order: [`Tape::eval`] writes their values in the same order.
    pub fn new<'a>(exprs: impl IntoIterator<Item = &'a Expr>) -> Tape {
        let mut builder = Builder::default();
        let roots = exprs.into_iter().map(|e| builder.push(e)).collect();
        Tape {
            ops: builder.ops,
            roots,
        }
    }

    /// Number of expressions.
    pub fn len(&self) -> usize {
        self.roots.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.roots.is_empty()
    }

    /// Number of distinct instructions (the work of one evaluation).
    pub fn instructions(&self) -> usize {
        self.ops.len()
    }

    /// The values of the expressions at `params` into `out` (length
    /// [`Tape::len`]), using `scratch` for the intermediate values.
    pub fn eval_into(&self, params: &[f64], scratch: &mut Vec<f64>, out: &mut [f64]) {
        scratch.clear();
        scratch.reserve(self.ops.len());
        for op in &self.ops {
            let at = |i: usize| scratch[i];
            let v = match *op {
                Op::Const(bits) => f64::from_bits(bits),
                Op::Param(p) => params[p],
                Op::Add(a, b) => at(a) + at(b),
                Op::Mul(a, b) => at(a) * at(b),
                Op::Div(a, b) => at(a) / at(b),
                Op::Call(f, a) => f.apply(at(a)),
            };
            scratch.push(v);
        }
        for (o, &r) in out.iter_mut().zip(&self.roots) {
            *o = scratch[r];
        }
    }

    /// The tape with every instruction that reads only the parameters for which `fixed` is
    /// true (and constants) computed once at `params` and stored as a constant, and the
    /// instructions no longer read dropped: for evaluating at many parameter sets that differ
    /// only in the other parameters, where it gives the same values bit for bit.
    pub fn with_fixed(&self, params: &[f64], fixed: impl Fn(usize) -> bool) -> Tape {
        let count = self.ops.len();
        // Each instruction's value where it is constant.
        let mut constant: Vec<Option<f64>> = Vec::with_capacity(count);
        for op in &self.ops {
            let at = |i: usize| constant[i];
            let value = match *op {
                Op::Const(bits) => Some(f64::from_bits(bits)),
                Op::Param(p) => fixed(p).then(|| params[p]),
                Op::Add(a, b) => at(a).zip(at(b)).map(|(a, b)| a + b),
                Op::Mul(a, b) => at(a).zip(at(b)).map(|(a, b)| a * b),
                Op::Div(a, b) => at(a).zip(at(b)).map(|(a, b)| a / b),
                Op::Call(f, a) => at(a).map(|a| f.apply(a)),
            };
            constant.push(value);
        }
        // What the roots still read (operands are earlier instructions, so one pass back).
        let mut read = vec![false; count];
        for &r in &self.roots {
            read[r] = true;
        }
        for i in (0..count).rev() {
            if read[i] && constant[i].is_none() {
                match self.ops[i] {
                    Op::Add(a, b) | Op::Mul(a, b) | Op::Div(a, b) => {
                        read[a] = true;
                        read[b] = true;
                    }
                    Op::Call(_, a) => read[a] = true,
                    Op::Const(_) | Op::Param(_) => {}
                }
            }
        }
        let mut builder = Builder::default();
        let mut new_index = vec![usize::MAX; count];
        for i in 0..count {
            if !read[i] {
                continue;
            }
            let at = |j: usize| new_index[j];
            let op = match (constant[i], self.ops[i]) {
                (Some(v), _) => Op::Const(v.to_bits()),
                (None, Op::Add(a, b)) => Op::Add(at(a), at(b)),
                (None, Op::Mul(a, b)) => Op::Mul(at(a), at(b)),
                (None, Op::Div(a, b)) => Op::Div(at(a), at(b)),
                (None, Op::Call(f, a)) => Op::Call(f, at(a)),
                (None, op) => op,
            };
            new_index[i] = builder.op(op);
        }
        Tape {
            roots: self.roots.iter().map(|&r| new_index[r]).collect(),
            ops: builder.ops,
        }
    }

    /// The values of the expressions at `params`.
    pub fn eval(&self, params: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.len()];
        self.eval_into(params, &mut Vec::new(), &mut out);
        out
    }
}

#[derive(Default)]
struct Builder {
    ops: Vec<Op>,
    seen: HashMap<Op, usize>,
}

impl Builder {
    fn op(&mut self, op: Op) -> usize {
        if let Some(&i) = self.seen.get(&op) {
            return i;
        }
        let i = self.ops.len();
        self.ops.push(op);
        self.seen.insert(op, i);
        i
    }

    /// A left-to-right chain over `terms`, as `Iterator::sum` / `product` evaluate.
    fn chain(&mut self, terms: &[Expr], join: fn(usize, usize) -> Op) -> usize {
        let first = self.push(&terms[0]);
        terms[1..].iter().fold(first, |acc, t| {
            let t = self.push(t);
            self.op(join(acc, t))
        })
    }

    fn push(&mut self, e: &Expr) -> usize {
        match e {
            Expr::Const(c) => self.op(Op::Const(c.to_bits())),
            Expr::Param(p) => self.op(Op::Param(*p)),
            Expr::Add(ts) if ts.is_empty() => self.op(Op::Const(0f64.to_bits())),
            Expr::Mul(fs) if fs.is_empty() => self.op(Op::Const(1f64.to_bits())),
            Expr::Add(ts) => self.chain(ts, Op::Add),
            Expr::Mul(fs) => self.chain(fs, Op::Mul),
            Expr::Div(a, b) => {
                let (a, b) = (self.push(a), self.push(b));
                self.op(Op::Div(a, b))
            }
            Expr::Call(f, a) => {
                let a = self.push(a);
                self.op(Op::Call(*f, a))
            }
        }
    }
}

/// [`Equations::evaluate`] through one [`Tape`] of every entry: for
/// evaluating the same equations at many parameter sets.
#[derive(Clone, Debug)]
pub struct EquationsTape {
    tape: Tape,
    /// K's entries alone (what a stability check reads).
    stiffness: Tape,
    /// The matrices' patterns, to lay their values on.
    patterns: [crate::SymSparse<()>; 3],
    n: usize,
    n_outputs: usize,
    /// The terms' outputs, orders and powers (not parameters: copied into each evaluation).
    terms: crate::derive::TermShape,
    has_drive_point: bool,
}

impl EquationsTape {
    /// Compiles every entry of `eqs`.
    pub fn new(eqs: &Equations) -> EquationsTape {
        EquationsTape {
            tape: Tape::new(eqs.expressions()),
            stiffness: Tape::new(eqs.k.values()),
            patterns: [&eqs.m, &eqs.c, &eqs.k].map(|mat| mat.map(|_| ())),
            n: eqs.n(),
            n_outputs: eqs.outputs.len(),
            terms: eqs.term_shape(),
            has_drive_point: eqs.drive_point.is_some(),
        }
    }

    /// [`EquationsTape::with_fixed`] as [`Tape::with_fixed`] does it: the entries that read
    /// only fixed parameters computed once at `params`.
    pub fn with_fixed(&self, params: &[f64], fixed: impl Fn(usize) -> bool) -> EquationsTape {
        EquationsTape {
            tape: self.tape.with_fixed(params, &fixed),
            stiffness: self.stiffness.with_fixed(params, &fixed),
            ..self.clone()
        }
    }

    /// The numeric equations at `params`, equal bit for bit to
    /// [`Equations::evaluate`].
    pub fn evaluate(&self, params: &[f64]) -> Evaluated {
        let mut out = self.blank();
        self.evaluate_into(params, &mut TapeWork::default(), &mut out);
        out
    }

    /// [`EquationsTape::evaluate`] into `out`, in place where `out` was made by this tape
    /// (or one of the same equations), with `work`'s buffers: no allocation in a loop over
    /// parameter sets.
    pub fn evaluate_into(&self, params: &[f64], work: &mut TapeWork, out: &mut Evaluated) {
        if !self.made(out) {
            *out = self.blank();
        }
        work.values.resize(self.tape.len(), 0.0);
        self.tape
            .eval_into(params, &mut work.scratch, &mut work.values);
        let mut rest = work.values.as_slice();
        let mut take = |len: usize| {
            let (head, tail) = rest.split_at(len);
            rest = tail;
            head
        };
        let n = self.n;
        for mat in [&mut out.m, &mut out.c, &mut out.k] {
            let len = mat.stored();
            mat.values_mut().copy_from_slice(take(len));
        }
        out.kb.copy_from_slice(take(n));
        out.cb.copy_from_slice(take(n));
        let own = take(3);
        (out.kbb, out.cbb, out.mbb) = (own[0], own[1], own[2]);
        // Each term's row, then its offset.
        for t in 0..out.term_offsets.len() {
            out.term_rows[t * n..(t + 1) * n].copy_from_slice(take(n));
            out.term_offsets[t] = take(1)[0];
        }
        for row in [&mut out.force_k, &mut out.force_c, &mut out.force_m] {
            row.copy_from_slice(take(n + 1));
        }
        if let Some(drive_point) = &mut out.drive_point {
            drive_point.copy_from_slice(take(n));
        }
    }

    /// K's entries alone at `params` into `out.k` (the rest of `out` left as it was, or
    /// zero where `out` is not of this tape's layout), equal bit for bit to
    /// [`EquationsTape::evaluate_into`]'s: what a stability check reads, for a back end that
    /// makes the rest of the equations itself (a compiled model).
    pub fn evaluate_stiffness_into(
        &self,
        params: &[f64],
        work: &mut TapeWork,
        out: &mut Evaluated,
    ) {
        if !self.made(out) {
            *out = self.blank();
        }
        self.stiffness
            .eval_into(params, &mut work.scratch, out.k.values_mut());
    }

    /// Whether `out` has this tape's layout: its matrices on the same patterns.
    fn made(&self, out: &Evaluated) -> bool {
        let [pm, pc, pk] = &self.patterns;
        out.n == self.n
            && out.m.shares_pattern(pm)
            && out.c.shares_pattern(pc)
            && out.k.shares_pattern(pk)
            && out.term_output == self.terms.output
            && out.term_order == self.terms.order
            && out.term_power == self.terms.power
            && out.drive_point.is_some() == self.has_drive_point
    }

    /// Equations of this tape's layout with every value zero.
    fn blank(&self) -> Evaluated {
        let n = self.n;
        let n_terms = self.terms.output.len();
        let [pm, pc, pk] = &self.patterns;
        let zeros = |p: &crate::SymSparse<()>| p.map(|_| 0.0);
        Evaluated {
            n,
            m: zeros(pm),
            c: zeros(pc),
            k: zeros(pk),
            kb: vec![0.0; n],
            cb: vec![0.0; n],
            kbb: 0.0,
            cbb: 0.0,
            mbb: 0.0,
            n_outputs: self.n_outputs,
            term_rows: vec![0.0; n_terms * n],
            term_offsets: vec![0.0; n_terms],
            term_output: self.terms.output.clone(),
            term_order: self.terms.order.clone(),
            term_power: self.terms.power.clone(),
            drive_point: self.has_drive_point.then(|| vec![0.0; n]),
            force_k: vec![0.0; n + 1],
            force_c: vec![0.0; n + 1],
            force_m: vec![0.0; n + 1],
        }
    }
}

/// The buffers of [`EquationsTape::evaluate_into`], kept between calls.
#[derive(Clone, Debug, Default)]
pub struct TapeWork {
    scratch: Vec<f64>,
    values: Vec<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn models() -> Vec<std::path::PathBuf> {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let mut files = Vec::new();
        for dir in ["models", "tests/fixtures"] {
            for entry in std::fs::read_dir(root.join(dir)).unwrap() {
                let path = entry.unwrap().path();
                if path.extension().is_some_and(|e| e == "havoc") {
                    files.push(path);
                }
            }
        }
        files
    }

    /// Same values as walking each entry's tree, bit for bit, at the defaults
    /// and at parameters spread over ×0.5..×2 of them, for every bundled model
    /// and test fixture; K's entries alone too.
    #[test]
    fn the_tape_evaluates_the_equations_exactly() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let files = models();
        assert!(files.len() >= 10, "{files:?}");
        for file in files {
            let (loader, model) = crate::load_model(&file, None);
            let model = model.unwrap_or_else(|e| panic!("{}", loader.sources.render_all(&e)));
            let eqs = crate::derive(&model);
            let tape = EquationsTape::new(&eqs);
            let defaults = model.defaults();
            for trial in 0..20 {
                let values: Vec<f64> = if trial == 0 {
                    defaults.clone()
                } else {
                    defaults
                        .iter()
                        .map(|v| v * 2f64.powf(2.0 * next() - 1.0))
                        .collect()
                };
                let expected = eqs.evaluate(&values);
                assert_eq!(tape.evaluate(&values), expected, "{file:?}");
                // In place over another parameter set's equations, and with every other
                // parameter fixed at these values (the varied ones read from a set that
                // differs only in them).
                let mut reused = tape.evaluate(&defaults);
                let mut work = TapeWork::default();
                tape.evaluate_into(&values, &mut work, &mut reused);
                assert_eq!(reused, expected, "{file:?}");
                let fixed = tape.with_fixed(&values, |p| p % 3 != trial % 3);
                let mut others = defaults.clone();
                for (p, v) in others.iter_mut().enumerate() {
                    if p % 3 == trial % 3 {
                        *v = values[p];
                    }
                }
                fixed.evaluate_into(&others, &mut work, &mut reused);
                assert_eq!(reused, expected, "{file:?} with fixed parameters");
                // K alone, over another set's equations: its entries, the rest untouched.
                let mut stiffness = tape.evaluate(&defaults);
                let untouched = stiffness.clone();
                fixed.evaluate_stiffness_into(&others, &mut work, &mut stiffness);
                assert_eq!(stiffness.k, expected.k, "{file:?}: K alone");
                stiffness.k = untouched.k.clone();
                assert_eq!(stiffness, untouched, "{file:?}: only K written");
            }
        }
    }

    /// Fixing a parameter folds what reads only it (and constants) into constants and drops
    /// what is no longer read; the values stay those of the whole tape.
    #[test]
    fn fixed_parameters_are_folded() {
        let (b, k) = (Expr::Param(0), Expr::Param(1));
        let c = Expr::call(Func::Cos, b.clone());
        let entries = [c.clone() * k.clone(), c.clone() * k.clone() + k.clone(), b];
        let tape = Tape::new(&entries);
        let x = [0.3f64, 2.0];
        let fixed = tape.with_fixed(&x, |p| p == 0);
        // cos(beta), beta, k, cos(beta)*k, (cos(beta)*k)+k: beta itself is still an output.
        assert_eq!(fixed.instructions(), 5);
        assert!(fixed.ops.iter().all(|op| !matches!(op, Op::Call(..))));
        for k in [2.0, -1.5, 1e300] {
            let y = [0.3, k];
            assert_eq!(fixed.eval(&y), tape.eval(&y));
        }
        // Everything fixed: constants only, one per distinct value.
        let all = tape.with_fixed(&x, |_| true);
        assert!(all.ops.iter().all(|op| matches!(op, Op::Const(_))));
        assert_eq!(all.eval(&[9.0, 9.0]), tape.eval(&x));
    }

    #[test]
    fn shared_subexpressions_are_computed_once() {
        let (b, k) = (Expr::Param(0), Expr::Param(1));
        let c = Expr::call(Func::Cos, b);
        let entries = [c.clone() * k.clone(), c.clone() * k.clone() + k.clone(), c];
        let tape = Tape::new(&entries);
        // beta, cos(beta), k, cos(beta)*k, (cos(beta)*k)+k.
        assert_eq!(tape.instructions(), 5);
        let x = [0.3f64, 2.0];
        assert_eq!(
            tape.eval(&x),
            entries.iter().map(|e| e.eval(&x)).collect::<Vec<_>>()
        );
    }
}
