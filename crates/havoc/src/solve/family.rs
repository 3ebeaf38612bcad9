//! The back end an analysis solves with at each of many parameter sets.
//!
//! Monte Carlo and design exploration solve a model at thousands of parameter sets. They
//! evaluate each set's equations once (for the validity and stability checks every back end
//! shares), then ask a [`Family`] for the response there: [`Interpreted`], a [`Solver`] on
//! the shared elimination plan, or [`Compiled`], a `model!` module's `Prepared` made from the
//! values (`Compiled(|v: &[f64]| m::Prepared::from_values(v))`). Both give the same numbers
//! to rounding; the compiled one is faster per frequency.

use std::sync::Arc;

use havoc_core::FrequencyResponse;
use havoc_model::{Equations, Evaluated};

use crate::plan::Plan;
use crate::solver::Solver;

/// Makes the response of a model at a parameter set.
pub trait Family: Sync {
    /// What it makes.
    type Response: FrequencyResponse;
    /// The response at `values` (SI, in the model's parameter order), whose equations
    /// evaluate to `system` (borrowed: a campaign evaluates each set into one buffer).
    fn at(&self, values: &[f64], system: &Evaluated) -> Self::Response;
}

/// The interpreter: a [`Solver`] per parameter set on one plan.
#[derive(Clone, Debug)]
pub struct Interpreted {
    plan: Arc<Plan>,
    program: Arc<crate::solve::program::Program>,
    n_outputs: usize,
}

impl Interpreted {
    /// The interpreter of a model's equations.
    pub fn new(eqs: &Equations) -> Interpreted {
        let plan = Plan::for_equations(eqs);
        Interpreted {
            program: Arc::new(crate::solve::program::Program::new(&plan)),
            plan: Arc::new(plan),
            n_outputs: eqs.outputs.len(),
        }
    }
}

impl Family for Interpreted {
    type Response = Solver;

    fn at(&self, _values: &[f64], system: &Evaluated) -> Solver {
        Solver::with_program(
            system.clone(),
            Arc::clone(&self.plan),
            Arc::clone(&self.program),
            self.n_outputs,
        )
    }
}

/// A compiled model: `prepare` makes its response from the parameter values (a generated
/// module's `Prepared::from_values`, which reads them in the model's parameter order).
#[derive(Clone, Copy, Debug)]
pub struct Compiled<F>(pub F);

impl<F, R> Family for Compiled<F>
where
    F: Fn(&[f64]) -> R + Sync,
    R: FrequencyResponse,
{
    type Response = R;

    fn at(&self, values: &[f64], _system: &Evaluated) -> R {
        (self.0)(values)
    }
}
