//! The elimination plan laid out for the batched walk: flat arrays of 32-bit indices in the
//! order the walk reads them, so that a batch streams through the factor once (set up Z's
//! entries, factor, forward substitution, column by column) and once more backwards, instead
//! of chasing the plan's nested lists over the whole factor five times. For a large model
//! this is the difference between the factor's working set fitting a cache pass by pass and
//! being read from memory at every pass; for a small one, fewer loads and branches per update.

use havoc_model::plan::Plan;
use havoc_model::Evaluated;

/// The plan's steps in the batched walk's order (indices permuted, as the plan's): made once
/// per plan and shared by the solvers of every parameter set.
#[derive(Clone, Debug)]
pub(crate) struct Program {
    /// Column c's slots are `column_start[c]..column_start[c + 1]`: its diagonal, then the
    /// rows below it in ascending order (the plan lays them out so).
    pub column_start: Vec<u32>,
    /// Before column k is eliminated, columns up to (not including) `ready_before[k]` must
    /// hold Z's entries: k's own and every column its updates reach.
    pub ready_before: Vec<u32>,
    /// Column k's updates are `targets[target_start[k]..target_start[k + 1]]`: for its a-th
    /// row below the diagonal and each b ≤ a, the slot of (row a, row b), which loses
    /// l_a · (column k's entry b).
    pub target_start: Vec<u32>,
    /// See `target_start`.
    pub targets: Vec<u32>,
    /// Column k's forward substitution is `forward[forward_start[k]..forward_start[k + 1]]`:
    /// (i, slot) for y_i −= l_slot y_k.
    pub forward_start: Vec<u32>,
    /// See `forward_start`.
    pub forward: Vec<[u32; 2]>,
    /// The backward updates in order: (k, i, slot) for y_k −= l_slot y_i.
    pub backward: Vec<[u32; 3]>,
}

/// What the batched walk reads of one parameter set's system besides the matrices' slots.
#[derive(Clone, Debug)]
pub(crate) struct SystemTerms {
    /// The right-hand side's (kb, cb) at each permuted position.
    pub rhs: Vec<(f64, f64)>,
    /// Output term t's nonzero coefficients are `outputs[output_start[t]..output_start[t + 1]]`:
    /// (permuted position, coefficient), ascending (see [`havoc_model::derive::OutputTerm`];
    /// for a model whose outputs are plain motions, term t is output t).
    pub output_start: Vec<u32>,
    /// See `output_start`.
    pub outputs: Vec<(u32, f64)>,
    /// Column k's pivot floor at x = ω² is `a + x (b + x c)` of `floors[k] = [a, b, c]`:
    /// [`PIVOT_TOLERANCE_SQ`](havoc_core::PIVOT_TOLERANCE_SQ) times Σ k², 2|k||m| + c², m²
    /// over the column's entries before elimination, an upper bound of its squared scale
    /// Σ |k − x m + i√x c|² that is exact unless an entry's stiffness and inertia cancel (as
    /// the generated kernels' floors). A bound can only make the pivot test stricter, and a
    /// lane that fails it is solved again by the scalar path, which tests the exact scale.
    pub floors: Vec<[f64; 3]>,
}

impl SystemTerms {
    /// The terms of `sys` in `plan`'s order; `slot_kmc` is K, M and C on the plan's slots.
    pub fn new(plan: &Plan, sys: &Evaluated, slot_kmc: (&[f64], &[f64], &[f64])) -> SystemTerms {
        let mut terms = SystemTerms {
            rhs: Vec::new(),
            output_start: Vec::new(),
            outputs: Vec::new(),
            floors: Vec::new(),
        };
        terms.fill(plan, sys, slot_kmc);
        terms
    }

    /// [`SystemTerms::new`] in the allocations these terms have.
    pub fn fill(&mut self, plan: &Plan, sys: &Evaluated, slot_kmc: (&[f64], &[f64], &[f64])) {
        let n = plan.n;
        let (zk, zm, zc) = slot_kmc;
        let tolerance = havoc_core::PIVOT_TOLERANCE_SQ;
        self.floors.clear();
        self.floors.extend((0..n).map(|k| {
            let slots =
                std::iter::once(plan.diag[k]).chain(plan.columns[k].iter().map(|&(_, s)| s));
            let mut floor = [0.0; 3];
            for s in slots {
                floor[0] += zk[s] * zk[s];
                floor[1] += 2.0 * zk[s].abs() * zm[s].abs() + zc[s] * zc[s];
                floor[2] += zm[s] * zm[s];
            }
            floor.map(|f| f * tolerance)
        }));
        self.rhs.clear();
        self.rhs
            .extend(plan.order.iter().map(|&i| (sys.kb[i], sys.cb[i])));
        self.output_start.clear();
        self.output_start.push(0);
        self.outputs.clear();
        for t in 0..sys.term_output.len() {
            let row = &sys.term_rows[t * n..(t + 1) * n];
            for (k, &i) in plan.order.iter().enumerate() {
                if row[i] != 0.0 {
                    self.outputs.push((k as u32, row[i]));
                }
            }
            self.output_start.push(self.outputs.len() as u32);
        }
    }

    /// Output term t's nonzero coefficients.
    pub fn term(&self, t: usize) -> &[(u32, f64)] {
        &self.outputs[self.output_start[t] as usize..self.output_start[t + 1] as usize]
    }
}

impl Program {
    /// Lays out `plan`.
    ///
    /// # Panics
    /// If the plan's indices do not fit 32 bits (a model's size is capped far below) or its
    /// slots are not laid out column by column, diagonal first.
    pub fn new(plan: &Plan) -> Program {
        let n = plan.n;
        let index = |i: usize| u32::try_from(i).expect("the plan's indices fit 32 bits");
        let mut column_start = Vec::with_capacity(n + 1);
        for k in 0..n {
            let end = plan.diag.get(k + 1).copied().unwrap_or(plan.slots.len());
            assert!(
                end == plan.diag[k] + 1 + plan.columns[k].len()
                    && plan.columns[k]
                        .iter()
                        .enumerate()
                        .all(|(a, &(_, s))| s == plan.diag[k] + 1 + a),
                "the plan's slots run column by column, diagonal first"
            );
            column_start.push(index(plan.diag[k]));
        }
        column_start.push(index(plan.slots.len()));
        let mut ready_before = Vec::with_capacity(n);
        let mut reach = 0;
        for (k, column) in plan.columns.iter().enumerate() {
            let deepest = column.last().map_or(k, |&(i, _)| i);
            reach = reach.max(deepest + 1);
            ready_before.push(index(reach));
        }
        let mut target_start = vec![0];
        let mut targets = Vec::new();
        for updates in &plan.updates {
            for (_, row_updates) in updates {
                targets.extend(row_updates.iter().map(|&(ij, _)| index(ij)));
            }
            target_start.push(index(targets.len()));
        }
        let steps = &plan.substitution;
        let mut forward_start = vec![0];
        let mut forward = Vec::new();
        for column in &steps.forward {
            forward.extend(column.iter().map(|&(i, s)| [index(i), index(s)]));
            forward_start.push(index(forward.len()));
        }
        let backward = steps
            .backward
            .iter()
            .map(|&(k, i, s)| [index(k), index(i), index(s)])
            .collect();
        Program {
            column_start,
            ready_before,
            target_start,
            targets,
            forward_start,
            forward,
            backward,
        }
    }
}
