//! Design exploration: a goal (band RMS or peak of an output, as
//! [`crate::tuning::measure`] computes it, or a reduction against a base model:
//! [`crate::objective::Goal`]) at every point of a full factorial grid over some
//! parameters, in parallel. Tied parameters take another parameter's value in
//! every design.
//!
//! Design i takes its values from its digits in the mixed radix of the axes'
//! lengths, the last axis varying fastest; each design is computed on its
//! own, so results do not depend on the number of threads.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use rayon::prelude::*;

use havoc_model::tape::EquationsTape;
use havoc_model::Equations;

use crate::objective::{Goal, GoalError};
use crate::solve::family::{Family, Interpreted, SetWorker};
use crate::tuning::measure_with;

/// The most designs one exploration evaluates.
pub const MAX_DESIGNS: usize = 100_000_000;

/// An exploration that cannot be set up.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ExploreError {
    /// An axis with infinite ends or no point.
    #[error("needs finite ends and at least 1 point")]
    AxisEnds,
    /// One point between two different ends.
    #[error("one point needs LO = HI (or give at least 2 points)")]
    AxisOnePoint,
    /// Reversed or empty ends.
    #[error("needs LO < HI")]
    AxisReversed,
    /// A log-spaced axis reaching 0.
    #[error("a log-spaced axis must start above 0")]
    AxisLog,
    /// More designs than [`MAX_DESIGNS`].
    #[error("more than {MAX_DESIGNS} designs; use fewer points")]
    TooManyDesigns,
    /// The base model of a reduction cannot be measured.
    #[error(transparent)]
    Goal(#[from] GoalError),
}

/// One explored parameter and its values (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Parameter index.
    pub param: usize,
    /// The values it takes.
    pub values: Vec<f64>,
}

impl Axis {
    /// `points` values from `lo` to `hi` inclusive, evenly spaced, or evenly
    /// on a log scale (then `lo` must be above 0).
    pub fn spaced(
        param: usize,
        lo: f64,
        hi: f64,
        points: usize,
        log: bool,
    ) -> Result<Axis, ExploreError> {
        if points == 0 || !(lo.is_finite() && hi.is_finite()) {
            return Err(ExploreError::AxisEnds);
        }
        // Refused before its values are made: an axis alone above the bound of a whole
        // grid (10¹¹ points asked for 800 GB and aborted).
        if points > MAX_DESIGNS {
            return Err(ExploreError::TooManyDesigns);
        }
        if points == 1 && lo != hi {
            return Err(ExploreError::AxisOnePoint);
        }
        if points > 1 && hi <= lo {
            return Err(ExploreError::AxisReversed);
        }
        if log && lo <= 0.0 {
            return Err(ExploreError::AxisLog);
        }
        let at = |k: usize| {
            if points == 1 {
                return lo;
            }
            let t = k as f64 / (points - 1) as f64;
            if k == points - 1 {
                hi
            } else if log {
                lo * (hi / lo).powf(t)
            } else {
                lo + t * (hi - lo)
            }
        };
        Ok(Axis {
            param,
            values: (0..points).map(at).collect(),
        })
    }
}

/// Number of designs of a grid, or None above [`MAX_DESIGNS`].
pub fn design_count(axes: &[Axis]) -> Option<usize> {
    axes.iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
        .filter(|&n| n <= MAX_DESIGNS)
}

/// Design `i`'s values of the axes' parameters, in the order of `axes`.
pub fn design(axes: &[Axis], mut i: usize) -> Vec<f64> {
    let mut values = vec![0.0; axes.len()];
    for (v, axis) in values.iter_mut().zip(axes).rev() {
        let n = axis.values.len();
        *v = axis.values[i % n];
        i /= n;
    }
    values
}

/// What an exploration found.
#[derive(Clone, Debug, PartialEq)]
pub struct Exploration {
    /// The objective of each design, NaN where it was not evaluated.
    pub objective: Vec<f64>,
    /// Designs whose parameter set is not a valid model (a derived value
    /// out of its domain), not evaluated.
    pub invalid: usize,
    /// Designs whose response could not be solved.
    pub failed: usize,
    /// Designs at which the model is unstable (a preload buckles it): their response is no
    /// steady state, so they are not evaluated and never ranked.
    pub unstable: usize,
    /// The first unstable design (by index).
    pub first_unstable: Option<usize>,
    /// The first failure's message (by design index).
    pub first_failure: Option<String>,
}

impl Exploration {
    /// The `k` designs of lowest objective, best first (index, objective).
    pub fn best(&self, k: usize) -> Vec<(usize, f64)> {
        self.ranked(k, false)
    }

    /// The `k` best designs (index, objective): lowest first, or highest first when
    /// `maximize`; equal objectives by design index.
    pub fn ranked(&self, k: usize, maximize: bool) -> Vec<(usize, f64)> {
        let mut ranked: Vec<(usize, f64)> = self
            .objective
            .iter()
            .copied()
            .enumerate()
            .filter(|(_, j)| !j.is_nan())
            .collect();
        ranked.sort_by(|a, b| {
            let by_value = if maximize {
                b.1.total_cmp(&a.1)
            } else {
                a.1.total_cmp(&b.1)
            };
            by_value.then(a.0.cmp(&b.0))
        });
        ranked.truncate(k);
        ranked
    }
}

/// A parameter that takes another's value in every design (`Km2 = Km1`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tie {
    /// The parameter set.
    pub param: usize,
    /// The parameter whose value it takes.
    pub source: usize,
}

/// Design `i`'s full parameter values: `base`, the axes' values, then the ties.
pub fn design_values(base: &[f64], axes: &[Axis], ties: &[Tie], i: usize) -> Vec<f64> {
    let mut values = base.to_vec();
    set_design(&mut values, axes, ties, i);
    values
}

fn set_design(values: &mut [f64], axes: &[Axis], ties: &[Tie], i: usize) {
    for (axis, v) in axes.iter().zip(design(axes, i)) {
        values[axis.param] = v;
    }
    for t in ties {
        values[t.param] = values[t.source];
    }
}

/// The goal at every design of the grid around `base` (axes, then ties); a design that
/// `valid` rejects is counted and skipped, one that cannot be solved (a singular Z in the
/// band) counted with its message. `tick` is called after each design. Solved by the
/// interpreter.
pub fn explore(
    eqs: &Equations,
    base: &[f64],
    axes: &[Axis],
    ties: &[Tie],
    goal: &Goal,
    valid: &(dyn Fn(&[f64]) -> bool + Sync),
    tick: &(dyn Fn() + Sync),
) -> Result<Exploration, ExploreError> {
    explore_on(
        &Interpreted::new(eqs),
        eqs,
        base,
        axes,
        ties,
        goal,
        valid,
        tick,
    )
}

/// [`explore`] solved by `family` at each design (the interpreter, or a compiled model of the
/// same equations; a reduction's base model is interpreted).
#[allow(clippy::too_many_arguments)]
pub fn explore_on<F: Family>(
    family: &F,
    eqs: &Equations,
    base: &[f64],
    axes: &[Axis],
    ties: &[Tie],
    goal: &Goal,
    valid: &(dyn Fn(&[f64]) -> bool + Sync),
    tick: &(dyn Fn() + Sync),
) -> Result<Exploration, ExploreError> {
    let objective = goal.band();
    // A base model that no explored parameter reaches is solved once.
    let varies_base = match goal {
        Goal::Band(_) => false,
        Goal::Reduction { base: b, .. } => axes
            .iter()
            .map(|a| a.param)
            .chain(ties.iter().map(|t| t.param))
            .any(|p| b.depends_on(p)),
    };
    let base_once = if varies_base {
        None
    } else {
        goal.base_rms(base).transpose()?
    };
    let count = design_count(axes).ok_or(ExploreError::TooManyDesigns)?;
    let tape = EquationsTape::new(eqs);
    // One f64 per design (NaN where not evaluated), the counts and the
    // first failure beside it, so a grid of millions of designs stays small.
    let invalid = AtomicUsize::new(0);
    let failed = AtomicUsize::new(0);
    let unstable = AtomicUsize::new(0);
    let first_unstable = AtomicUsize::new(usize::MAX);
    let plan = crate::plan::Plan::for_equations(eqs);
    let first_failure: Mutex<Option<(usize, String)>> = Mutex::new(None);
    let objective_values: Vec<f64> = (0..count)
        .into_par_iter()
        .map_init(
            || (base.to_vec(), SetWorker::new(&tape, &plan, base)),
            |(values, sets), i| {
                set_design(values, axes, ties, i);
                let j = if !valid(values) {
                    invalid.fetch_add(1, Ordering::Relaxed);
                    f64::NAN
                } else if sets.is_unstable(family, &tape, &plan, &eqs.massless, values) {
                    unstable.fetch_add(1, Ordering::Relaxed);
                    first_unstable.fetch_min(i, Ordering::Relaxed);
                    f64::NAN
                } else {
                    let s = sets.response(family, values);
                    let base_rms = if varies_base {
                        goal.base_rms(values).transpose()
                    } else {
                        Ok(base_once)
                    };
                    base_rms
                        .and_then(|b| {
                            measure_with(s, objective)
                                .map(|m| goal.combine(m, b))
                                .map_err(GoalError::from)
                        })
                        .unwrap_or_else(|e| {
                            failed.fetch_add(1, Ordering::Relaxed);
                            let mut first = first_failure.lock().unwrap_or_else(|p| p.into_inner());
                            if first.as_ref().is_none_or(|(k, _)| i < *k) {
                                *first = Some((i, format!("design {i}: {e}")));
                            }
                            f64::NAN
                        })
                };
                tick();
                j
            },
        )
        .collect();
    let out = Exploration {
        objective: objective_values,
        invalid: invalid.into_inner(),
        failed: failed.into_inner(),
        unstable: unstable.into_inner(),
        first_unstable: Some(first_unstable.into_inner()).filter(|&i| i != usize::MAX),
        first_failure: first_failure
            .into_inner()
            .unwrap_or_else(|p| p.into_inner())
            .map(|(_, message)| message),
    };
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_span_their_ends() {
        let a = Axis::spaced(0, 1.0, 3.0, 5, false).unwrap();
        assert_eq!(a.values, [1.0, 1.5, 2.0, 2.5, 3.0]);
        let l = Axis::spaced(0, 1.0, 1000.0, 4, true).unwrap();
        for (v, want) in l.values.iter().zip([1.0, 10.0, 100.0, 1000.0]) {
            assert!((v - want).abs() <= 1e-12 * want, "{v}");
        }
        assert_eq!(l.values[3], 1000.0);
        assert_eq!(Axis::spaced(0, 2.0, 2.0, 1, false).unwrap().values, [2.0]);
        assert!(Axis::spaced(0, 1.0, 2.0, 1, false).is_err());
        assert!(Axis::spaced(0, 2.0, 1.0, 3, false).is_err());
        assert!(Axis::spaced(0, 0.0, 1.0, 3, true).is_err());
        assert!(Axis::spaced(0, 0.0, f64::INFINITY, 3, false).is_err());
    }

    /// Every design once, the last axis fastest.
    #[test]
    fn designs_enumerate_the_grid() {
        let axes = [
            Axis {
                param: 3,
                values: vec![1.0, 2.0],
            },
            Axis {
                param: 0,
                values: vec![10.0, 20.0, 30.0],
            },
        ];
        assert_eq!(design_count(&axes), Some(6));
        let all: Vec<Vec<f64>> = (0..6).map(|i| design(&axes, i)).collect();
        assert_eq!(
            all,
            [
                [1.0, 10.0],
                [1.0, 20.0],
                [1.0, 30.0],
                [2.0, 10.0],
                [2.0, 20.0],
                [2.0, 30.0]
            ]
        );
        let huge = vec![
            Axis {
                param: 0,
                values: vec![0.0; 100_000]
            };
            2
        ];
        assert_eq!(design_count(&huge), None);
    }
}
