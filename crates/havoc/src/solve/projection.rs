//! The outputs of the batched walk without the backward substitution: an output term's
//! row · x, with Z = L D Lᵀ, is (L⁻¹ c)ᵀ (D⁻¹ L⁻¹ b) for the term's coefficients c, so the
//! walk substitutes c forward beside the right-hand side, column by column as it factors,
//! and sums the products. Nothing is kept for a backward pass: a column's multipliers and its
//! DOF's entries are dead once the column is done, and the entries of y and of each term's
//! z live in a ring, as the diagonals do. For a large model with few output terms, the
//! walk's working set is then the elimination's front instead of the whole factor (for a
//! chain of 10,000 DOFs, a ring of at most four entries instead of 5 MB a block of 2 × 8
//! frequencies).

use havoc_model::plan::Plan;

use super::program::{LanesProgram, SystemTerms};

/// One output term's share of one column's step: the term's entry z_k at the column (formed
/// from the coefficient where no earlier column's update reaches it) is final; it is added
/// times y_k to the term's sum and substituted into the column's rows.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TermStep {
    /// The term.
    pub term: u32,
    /// No earlier column reaches z_k: it is the term's coefficient at the column.
    pub fresh: bool,
    /// The term's coefficient at the column.
    pub coefficient: f64,
    /// The column's rows' (first reach, coefficient) in [`Projection::rows`], from here: a
    /// first reach sets z_i to the term's coefficient at row i less the update.
    pub rows: u32,
}

/// The terms' forward substitutions, column by column, for one parameter set's output
/// coefficients (their structural zeros decide which columns each term reaches).
#[derive(Clone, Debug, Default)]
pub(crate) struct Projection {
    /// Column k's steps are `steps[step_start[k]..step_start[k + 1]]`, by term.
    pub step_start: Vec<u32>,
    /// See `step_start`.
    pub steps: Vec<TermStep>,
    /// Each step's rows, in the column's order of them: (first reach, coefficient).
    pub rows: Vec<(bool, f64)>,
    /// Output terms.
    pub terms: usize,
    /// A term's coefficients at every DOF (permuted), zero between uses.
    dense: Vec<f64>,
    /// The DOFs a term's substitution has reached.
    reached: Vec<bool>,
    /// The steps by term, before they are sorted by column.
    unsorted: Vec<(u32, TermStep)>,
    /// Each column's next place while they are sorted.
    next: Vec<u32>,
}

impl Projection {
    /// The steps of `terms`' output terms on `plan` (laid out as `lanes`), in the
    /// allocations these steps have; false, with the steps left unfinished, as soon as their
    /// work — the terms' complex multiply-adds, one per reached column (its sum) and per row
    /// of each — passes `limit` (so that many terms over a large factor never build what
    /// would not be used).
    pub fn fill(
        &mut self,
        plan: &Plan,
        lanes: &LanesProgram,
        terms: &SystemTerms,
        limit: usize,
    ) -> bool {
        let n = plan.n;
        self.terms = terms.output_start.len() - 1;
        self.dense.clear();
        self.dense.resize(n, 0.0);
        // Per term, the columns its substitution reaches: those where its coefficient is
        // nonzero and every row of a column it reached (their ancestors in the elimination
        // tree), in the walk's order; then sorted by column, stably.
        self.unsorted.clear();
        self.rows.clear();
        for t in 0..self.terms {
            let coefficients = terms.term(t);
            for &(k, c) in coefficients {
                self.dense[k as usize] = c;
            }
            self.reached.clear();
            self.reached.resize(n, false);
            for (k, step) in lanes.columns.iter().enumerate() {
                let coefficient = self.dense[k];
                if coefficient == 0.0 && !self.reached[k] {
                    continue;
                }
                self.unsorted.push((
                    k as u32,
                    TermStep {
                        term: t as u32,
                        fresh: !self.reached[k],
                        coefficient,
                        rows: self.rows.len() as u32,
                    },
                ));
                let rows = step.below as usize..(step.below + step.rows) as usize;
                for &i in &lanes.row_of[rows] {
                    let i = i as usize;
                    let first = !std::mem::replace(&mut self.reached[i], true);
                    self.rows.push((first, self.dense[i]));
                }
                if self.rows.len() + self.unsorted.len() > limit {
                    return false;
                }
            }
            for &(k, _) in coefficients {
                self.dense[k as usize] = 0.0;
            }
        }
        self.step_start.clear();
        self.step_start.resize(n + 1, 0);
        for &(k, _) in &self.unsorted {
            self.step_start[k as usize + 1] += 1;
        }
        for k in 0..n {
            self.step_start[k + 1] += self.step_start[k];
        }
        self.steps.clear();
        self.steps
            .extend(self.unsorted.iter().map(|&(_, step)| step));
        // The next free place of each column's steps, counted in `reached`'s stead.
        let mut next = std::mem::take(&mut self.next);
        next.clear();
        next.extend_from_slice(&self.step_start[..n]);
        for &(k, step) in &self.unsorted {
            self.steps[next[k as usize] as usize] = step;
            next[k as usize] += 1;
        }
        self.next = next;
        true
    }

    /// Column k's term steps.
    #[inline(always)]
    pub fn column(&self, k: usize) -> &[TermStep] {
        &self.steps[self.step_start[k] as usize..self.step_start[k + 1] as usize]
    }
}
