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
use havoc_model::tape::{EquationsTape, TapeWork};
use havoc_model::{Equations, Evaluated};

use crate::modal::{StiffnessCheck, StiffnessInertia};

use crate::plan::Plan;
use crate::solver::Solver;

/// Makes the response of a model at a parameter set.
pub trait Family: Sync {
    /// What it makes (kept by a worker thread from one parameter set to the next).
    type Response: FrequencyResponse + Send;
    /// The response at `values` (SI, in the model's parameter order), whose equations
    /// evaluate to `system` (borrowed: a campaign evaluates each set into one buffer).
    fn at(&self, values: &[f64], system: &Evaluated) -> Self::Response;

    /// `response` made the response at `values` (as [`Family::at`] makes it), in its
    /// allocations where the back end can: a worker's loop over parameter sets.
    fn renew(&self, response: &mut Self::Response, values: &[f64], system: &Evaluated) {
        *response = self.at(values, system);
    }

    /// Whether [`Family::at`] reads `system` beyond its stiffness matrix K (which the
    /// stability check reads): a back end that makes its equations itself from the values
    /// (a compiled model) is given K's entries alone where the set is stable.
    fn reads_equations(&self) -> bool {
        true
    }
}

/// One worker's loop over parameter sets: each set's equations evaluated in place through a
/// shared tape (K's entries alone where the family makes the rest itself and K proves the set
/// stable), its stability checked, and the family's response renewed in its allocations.
pub(crate) struct SetWorker<R> {
    /// The set's equations (after a K-only check, only K is of the current set).
    system: Evaluated,
    tape_work: TapeWork,
    stiffness: StiffnessCheck,
    response: Option<R>,
}

impl<R> SetWorker<R> {
    /// A worker for the equations of `tape`, whose first evaluation (at `values`) lays out
    /// its buffers.
    pub(crate) fn new(tape: &EquationsTape, plan: &Plan, values: &[f64]) -> SetWorker<R> {
        let system = tape.evaluate(values);
        SetWorker {
            stiffness: StiffnessCheck::new(plan, &system.k),
            system,
            tape_work: TapeWork::default(),
            response: None,
        }
    }

    /// Whether the model is unstable at `values` (as [`crate::modal::is_unstable`] decides),
    /// the set's equations evaluated as `family` needs them: in whole where it reads them or
    /// K cannot prove stability alone, else K's entries only.
    pub(crate) fn is_unstable<F: Family<Response = R>>(
        &mut self,
        family: &F,
        tape: &EquationsTape,
        plan: &Plan,
        massless: &[bool],
        values: &[f64],
    ) -> bool {
        let (work, system) = (&mut self.tape_work, &mut self.system);
        let whole = family.reads_equations();
        if whole {
            tape.evaluate_into(values, work, system);
        } else {
            tape.evaluate_stiffness_into(values, work, system);
        }
        let inertia = self.stiffness.inertia(plan, &system.k);
        if inertia == StiffnessInertia::PositiveDefinite {
            return false;
        }
        if !whole {
            tape.evaluate_into(values, work, system);
        }
        crate::modal::is_unstable_given(inertia, system, massless)
    }

    /// The response at `values`, whose stability [`SetWorker::is_unstable`] has just checked
    /// (so the equations `family` reads are of this set).
    pub(crate) fn response<F: Family<Response = R>>(
        &mut self,
        family: &F,
        values: &[f64],
    ) -> &mut R {
        if let Some(response) = &mut self.response {
            family.renew(response, values, &self.system);
        } else {
            self.response = Some(family.at(values, &self.system));
        }
        self.response
            .as_mut()
            .expect("a response, just made or renewed")
    }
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

    fn renew(&self, solver: &mut Solver, values: &[f64], system: &Evaluated) {
        if Arc::ptr_eq(solver.plan(), &self.plan) {
            solver.renew(system);
        } else {
            *solver = self.at(values, system);
        }
    }
}

/// A compiled model: `prepare` makes its response from the parameter values (a generated
/// module's `Prepared::from_values`, which reads them in the model's parameter order).
#[derive(Clone, Copy, Debug)]
pub struct Compiled<F>(pub F);

impl<F, R> Family for Compiled<F>
where
    F: Fn(&[f64]) -> R + Sync,
    R: FrequencyResponse + Send,
{
    type Response = R;

    fn at(&self, values: &[f64], _system: &Evaluated) -> R {
        (self.0)(values)
    }

    fn reads_equations(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An interpreter's solver renewed at another parameter set answers as one made there,
    /// bit for bit (its slots, right-hand side, outputs and pivot floors all re-made, and the
    /// same choice of walk: hand8_isolator_dva keeps its factor, renewed twice at sets of one
    /// pattern, and a chain's one output is projected).
    #[test]
    fn a_renewed_solver_is_a_new_one() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        for (path, projects) in [
            ("models/hand8_isolator_dva.havoc", false),
            ("chain.havoc", true),
        ] {
            let model = if projects {
                crate::solve::test_chain(50)
            } else {
                havoc_model::load_model(&root.join(path), None)
                    .1
                    .expect("the model loads")
            };
            let eqs = havoc_model::derive(&model);
            let family = Interpreted::new(&eqs);
            let first = model.defaults();
            let other = |scale: f64| -> Vec<f64> {
                first
                    .iter()
                    .enumerate()
                    .map(|(i, v)| v * (1.0 + scale * (i % 5) as f64))
                    .collect()
            };
            let omegas: Vec<f64> = (1..200)
                .map(|i| 2.0 * std::f64::consts::PI * i as f64 * 3.7)
                .collect();
            let outputs = |solver: &mut Solver| {
                let mut out =
                    vec![havoc_core::Complex64::new(0.0, 0.0); omegas.len() * solver.n_outputs()];
                solver
                    .outputs_batched(&omegas, &mut out)
                    .expect("it solves");
                out
            };
            let mut renewed = family.at(&first, &eqs.evaluate(&first));
            let mut before = outputs(&mut renewed);
            for scale in [0.03, 0.05] {
                let values = other(scale);
                family.renew(&mut renewed, &values, &eqs.evaluate(&values));
                let mut made = family.at(&values, &eqs.evaluate(&values));
                assert_eq!(renewed.projects_outputs(), projects, "{path}");
                assert_eq!(made.projects_outputs(), projects, "{path}");
                let after = outputs(&mut renewed);
                assert_eq!(after, outputs(&mut made), "{path}");
                assert_ne!(after, before, "{path}");
                before = after;
            }
        }
    }
}
