//! The elimination plan laid out for the batched walk: flat arrays of 32-bit indices in the
//! order the walk reads them, so that a batch streams through the factor once (factor and
//! forward substitution column by column, each of Z's entries formed by the step that first
//! needs it) and once more backwards, instead
//! of chasing the plan's nested lists over the whole factor five times. For a large model
//! this is the difference between the factor's working set fitting a cache pass by pass and
//! being read from memory at every pass; for a small one, fewer loads and branches per update.

use havoc_model::plan::Plan;
use havoc_model::Evaluated;

use super::projection::Projection;

/// The plan's steps in the batched walk's order (indices permuted, as the plan's): made once
/// per plan and shared by the solvers of every parameter set.
#[derive(Clone, Debug)]
pub(crate) struct Program {
    /// Column c's slots are `column_start[c]..column_start[c + 1]`: its diagonal, then the
    /// rows below it in ascending order (the plan lays them out so).
    pub column_start: Vec<u32>,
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
    /// The same steps in the batched walk's own layout of the factor.
    pub lanes: LanesProgram,
}

/// The program in the batched walk's layout of the factor: the entries below the diagonal
/// column by column (as the plan's slots without the diagonals), then a ring of diagonal
/// entries, column k's at position k mod the ring's length. A diagonal entry lives from the
/// first update that reaches it until its own column is factored (the pivot is not read
/// after that: the forward sweep scales y by its reciprocal; a diagonal no update reaches is
/// never stored), so the ring holds only the columns between: at most three for a chain of
/// any length. For a large model the factor's stream through memory loses its diagonals, a
/// third of a chain's bytes.
#[derive(Clone, Debug)]
pub(crate) struct LanesProgram {
    /// Entries of the walk's factor: the plan's off-diagonal slots, then the ring.
    pub len: usize,
    /// Entries of a ring of vectors indexed by DOF (k's at k mod it, a power of two): as
    /// long as the ring of diagonals at least, so that y_k or a term's z_k, which live from
    /// the first update that reaches them until column k, never share a live entry (see
    /// [`Projection`](super::projection::Projection)).
    pub vector_ring: usize,
    /// Column k's step.
    pub columns: Vec<ColumnStep>,
    /// The updates, column by column (from [`ColumnStep::targets`]) in the walk's order: the
    /// column's rows below the diagonal from the last up, and for row a each b ≤ a, the entry
    /// of (row a, row b), with [`FIRST`] where the update is the first to reach it.
    pub targets: Vec<u32>,
    /// The plan's slots whose Z(ω) entries the walk forms, in the order it forms them (see
    /// [`SystemTerms::z_stream`]).
    pub z_order: Vec<u32>,
    /// [`Program::forward`]'s i of y_i −= l y_k, column by column (from
    /// [`ColumnStep::forward`], one per row below the diagonal, whose l each takes in
    /// turn), with [`FIRST`] where the update is the first to reach y_i.
    pub forward: Vec<u32>,
    /// The backward updates of the columns that update from some of their rows only, column
    /// by column (from [`ColumnStep::backward`], [`ColumnStep::backward_len`] of them): (i,
    /// entry) for y_k −= l y_i, each y_i already final; y_k is final after its own. A column
    /// with [`BACKWARD_ALL`] takes every row's, in the order of its entries.
    pub backward: Vec<[u32; 2]>,
    /// The row (permuted DOF) of each entry below the diagonal.
    pub row_of: Vec<u32>,
    /// Each plan slot's entry in this layout (for a diagonal slot its ring position, which
    /// holds the pivot only until the column is factored).
    pub entry_of_slot: Vec<u32>,
    /// Whether an entry below the diagonal is updated by no earlier column (indexed as the
    /// entries): its value before scaling is Z(ω)'s entry.
    pub fresh_below: Vec<bool>,
}

/// One column's step of the batched walk: where its entries and steps sit, and which of its
/// values it forms itself.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ColumnStep {
    /// Its first entry below the diagonal; the others follow, in the plan's order.
    pub below: u32,
    /// Its rows below the diagonal.
    pub rows: u32,
    /// Its first update in [`LanesProgram::targets`] (rows · (rows + 1) / 2 of them).
    pub targets: u32,
    /// Its first forward update in [`LanesProgram::forward`] (`rows` of them where y_k is
    /// scaled, none where it is exactly 0).
    pub forward: u32,
    /// Its diagonal's entry in the ring.
    pub diag: u32,
    /// Its first backward update in [`LanesProgram::backward`] (without [`BACKWARD_ALL`]).
    pub backward: u32,
    /// Its backward updates there.
    pub backward_len: u32,
    /// [`FRESH_DIAG`], [`FRESH_LAST`], [`FRESH_Y`], [`SCALED`], [`BACKWARD_ALL`].
    pub flags: u32,
}

/// In [`ColumnStep::flags`]: no earlier column updates the diagonal, so the pivot is Z(ω)'s
/// entry itself, formed where it is read instead of stored and loaded.
pub(crate) const FRESH_DIAG: u32 = 1;
/// In [`ColumnStep::flags`]: no earlier column updates the last row's entry.
pub(crate) const FRESH_LAST: u32 = 2;
/// In [`ColumnStep::flags`]: no earlier forward update reaches y_k, which is the right-hand
/// side's entry at the column.
pub(crate) const FRESH_Y: u32 = 4;
/// In [`ColumnStep::flags`]: y_k can be nonzero after the forward sweep and is scaled by
/// 1/d_k (without, it is exactly 0 and the column has no forward updates).
pub(crate) const SCALED: u32 = 8;

/// In [`ColumnStep::flags`]: y_k's backward updates come from every row below its diagonal,
/// in the order of the entries (the common case: each DOF below can be nonzero), and take
/// the rows from [`LanesProgram::row_of`] instead of a list of their own.
pub(crate) const BACKWARD_ALL: u32 = 16;

/// In [`SystemTerms::plain`]: the output combines terms.
pub(crate) const NOT_PLAIN: u32 = u32::MAX;

/// In [`LanesProgram::targets`] and the `i` of [`LanesProgram::forward`]: the step is the
/// first to reach its entry, which it sets to Z(ω)'s entry (the right-hand side's) less the
/// update instead of updating a value set up beforehand: Z's entries are formed where they
/// are first needed, never stored only to be loaded again.
pub(crate) const FIRST: u32 = 1 << 31;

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
    /// Output o's terms are `output_terms[output_term_start[o]..output_term_start[o + 1]]`,
    /// in the order of the system's terms.
    pub output_term_start: Vec<u32>,
    /// See `output_term_start`.
    pub output_terms: Vec<u32>,
    /// Output o is the DOF at permuted position `plain[o]` itself (one term, a unit
    /// coefficient, no offset, no power of iω), or [`NOT_PLAIN`]: copied, not combined.
    pub plain: Vec<u32>,
    /// (K, M, C) of the slots [`LanesProgram::z_order`] names, in that order: the batched
    /// walk reads Z(ω)'s entries from one stream instead of three arrays through indices.
    pub z_stream: Vec<[f64; 3]>,
    /// The output terms' forward substitutions where the batched walk projects its outputs
    /// instead of keeping the factor (see [`Projection`]).
    pub projection: Option<Projection>,
    /// The allocations of a projection that was not taken, for the next parameter set's.
    spare_projection: Option<Projection>,
    /// The limit and the output terms' pattern at which the projection was last not taken:
    /// its work depends on the pattern alone, so a set of the same pattern (every set of a
    /// Monte Carlo, mostly) is not tried again (trying took 5 % of an interpreted campaign
    /// on hand8_isolator_dva).
    rejected: Option<(usize, TermsPattern)>,
    /// Whether the outputs need DOF k (permuted position) formed: an output term reads it, or
    /// it is a row of a column whose DOF they need, as x_k = y_k − Σ l_ik x_i over the rows i
    /// of column k (ancestors in the elimination tree). The batched walk of the outputs forms
    /// these alone, as a compiled kernel's dead code leaves the others unformed.
    pub formed: Vec<bool>,
}

impl SystemTerms {
    /// The terms of `sys` in `plan`'s order; `slot_kmc` is K, M and C on the plan's slots.
    pub fn new(
        plan: &Plan,
        program: &Program,
        sys: &Evaluated,
        slot_kmc: (&[f64], &[f64], &[f64]),
    ) -> SystemTerms {
        let mut terms = SystemTerms {
            rhs: Vec::new(),
            output_start: Vec::new(),
            outputs: Vec::new(),
            floors: Vec::new(),
            output_term_start: Vec::new(),
            output_terms: Vec::new(),
            plain: Vec::new(),
            z_stream: Vec::new(),
            projection: None,
            spare_projection: None,
            rejected: None,
            formed: Vec::new(),
        };
        terms.fill(plan, program, sys, slot_kmc);
        terms
    }

    /// [`SystemTerms::new`] in the allocations these terms have.
    pub fn fill(
        &mut self,
        plan: &Plan,
        program: &Program,
        sys: &Evaluated,
        slot_kmc: (&[f64], &[f64], &[f64]),
    ) {
        let n = plan.n;
        let (zk, zm, zc) = slot_kmc;
        self.z_stream.clear();
        self.z_stream.extend(program.lanes.z_order.iter().map(|&s| {
            let s = s as usize;
            [zk[s], zm[s], zc[s]]
        }));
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
        self.output_terms.clear();
        self.output_terms.extend(0..sys.term_output.len() as u32);
        self.output_terms
            .sort_unstable_by_key(|&t| (sys.term_output[t as usize], t));
        self.output_term_start.clear();
        self.plain.clear();
        let mut next = 0;
        for o in 0..sys.n_outputs {
            self.output_term_start.push(next as u32);
            let first = next;
            while next < self.output_terms.len()
                && sys.term_output[self.output_terms[next] as usize] == o
            {
                next += 1;
            }
            let plain = match self.output_terms[first..next] {
                [t] => match *self.term(t as usize) {
                    [(k, coefficient)]
                        if coefficient == 1.0
                            && sys.term_offsets[t as usize] == 0.0
                            && sys.term_power[t as usize] == 0 =>
                    {
                        k
                    }
                    _ => NOT_PLAIN,
                },
                _ => NOT_PLAIN,
            };
            self.plain.push(plain);
        }
        self.output_term_start.push(self.output_terms.len() as u32);
        self.formed.clear();
        self.formed.resize(n, false);
        for &(k, _) in &self.outputs {
            self.formed[k as usize] = true;
        }
        // Rows lie below their column, so one pass in the plan's order closes the set.
        for k in 0..n {
            if self.formed[k] {
                for &(i, _) in &plan.columns[k] {
                    self.formed[i] = true;
                }
            }
        }
    }

    /// The batched walk's outputs projected, with the terms' substitutions made for these
    /// coefficients, if `limit` is given and their work is within it; else the factor kept
    /// for a backward pass.
    pub fn project(&mut self, plan: &Plan, program: &Program, limit: Option<usize>) {
        let Some(limit) = limit else {
            self.projection = None;
            return;
        };
        if let Some((at, pattern)) = &self.rejected {
            if *at == limit && pattern.is_of(self) {
                if let Some(projection) = self.projection.take() {
                    self.spare_projection = Some(projection);
                }
                return;
            }
        }
        let mut projection = self
            .projection
            .take()
            .or_else(|| self.spare_projection.take())
            .unwrap_or_default();
        if projection.fill(plan, &program.lanes, self, limit) {
            self.projection = Some(projection);
            self.rejected = None;
        } else {
            self.spare_projection = Some(projection);
            let mut rejected = self.rejected.take().unwrap_or_default();
            rejected.0 = limit;
            rejected.1.record(self);
            self.rejected = Some(rejected);
        }
    }

    /// Output term t's nonzero coefficients.
    pub fn term(&self, t: usize) -> &[(u32, f64)] {
        &self.outputs[self.output_start[t] as usize..self.output_start[t + 1] as usize]
    }
}

/// Where each output term's nonzero coefficients are (their permuted positions), which
/// decides its projection's work.
#[derive(Clone, Debug, Default)]
struct TermsPattern {
    output_start: Vec<u32>,
    positions: Vec<u32>,
}

impl TermsPattern {
    /// `terms`' pattern, in these allocations.
    fn record(&mut self, terms: &SystemTerms) {
        self.output_start.clone_from(&terms.output_start);
        self.positions.clear();
        self.positions.extend(terms.outputs.iter().map(|&(k, _)| k));
    }

    /// Whether `terms` have this pattern.
    fn is_of(&self, terms: &SystemTerms) -> bool {
        self.output_start == terms.output_start
            && self.positions.len() == terms.outputs.len()
            && self
                .positions
                .iter()
                .zip(&terms.outputs)
                .all(|(&k, &(position, _))| k == position)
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
        let mut target_start = vec![0];
        let mut targets = Vec::new();
        for (k, updates) in plan.updates.iter().enumerate() {
            for (_, row_updates) in updates {
                targets.extend(row_updates.iter().map(|&(ij, _)| index(ij)));
            }
            // The scalar factor splits the slots after column k to update the later ones.
            assert!(
                targets[target_start[k] as usize..]
                    .iter()
                    .all(|&t| t >= column_start[k + 1]),
                "a column's updates land in later columns"
            );
            target_start.push(index(targets.len()));
        }
        let steps = &plan.substitution;
        let mut forward_start = vec![0];
        let mut forward = Vec::new();
        for column in &steps.forward {
            forward.extend(column.iter().map(|&(i, s)| [index(i), index(s)]));
            forward_start.push(index(forward.len()));
        }
        let backward: Vec<[u32; 3]> = steps
            .backward
            .iter()
            .map(|&(k, i, s)| [index(k), index(i), index(s)])
            .collect();
        let lanes = LanesProgram::new(plan, &forward, &backward);
        Program {
            column_start,
            target_start,
            targets,
            forward_start,
            forward,
            backward,
            lanes,
        }
    }
}

impl LanesProgram {
    /// The layout of `plan`'s slots for the program's steps (`targets`, `forward`,
    /// `backward` in the plan's slots).
    fn new(plan: &Plan, forward: &[[u32; 2]], backward: &[[u32; 3]]) -> LanesProgram {
        let n = plan.n;
        let index = |i: usize| u32::try_from(i).expect("the plan's indices fit 32 bits");
        // Column c's diagonal is first written by the first column whose update reaches it
        // (a diagonal no update reaches is formed where it is read, never stored) and read
        // last at column c; the ring must not give c's position to a later column before
        // then: ring − 1 ≥ c − first_update(c) for every c.
        let mut first_update = vec![usize::MAX; n];
        for (j, column) in plan.columns.iter().enumerate() {
            for &(i, _) in column {
                first_update[i] = first_update[i].min(j);
            }
        }
        let ring = (0..n)
            .filter(|&c| first_update[c] != usize::MAX)
            .map(|c| c - first_update[c] + 1)
            .max()
            .unwrap_or(1);
        let below = plan.slots.len() - n;
        let mut entry_of_slot = vec![0; plan.slots.len()];
        let mut below_start = Vec::with_capacity(n);
        let mut next = 0;
        for k in 0..n {
            below_start.push(next);
            entry_of_slot[plan.diag[k]] = index(below + k % ring);
            for &(_, s) in &plan.columns[k] {
                entry_of_slot[s] = index(next);
                next += 1;
            }
        }
        assert!(
            below + n < FIRST as usize && n < FIRST as usize,
            "the walk's entries leave the flag's bit free"
        );
        let entry = |s: u32| entry_of_slot[s as usize];
        // Each column's backward updates, from the plan's (k from n − 1 down, grouped by k).
        let mut backward_of: Vec<Vec<[u32; 2]>> = vec![Vec::new(); n];
        let mut last_k = n;
        for &[k, i, s] in backward {
            assert!(
                k as usize <= last_k,
                "the plan's backward updates run k from n - 1 down, grouped by k"
            );
            last_k = k as usize;
            backward_of[k as usize].push([i, entry(s)]);
        }
        let mut row_of = Vec::with_capacity(below);
        for column in &plan.columns {
            row_of.extend(column.iter().map(|&(i, _)| index(i)));
        }
        // The plan's slots and y's entries reached by some earlier step, in the walk's order.
        let mut touched = vec![false; plan.slots.len()];
        for updates in &plan.updates {
            for (_, row_updates) in updates {
                for &(s, _) in row_updates {
                    touched[s] = true;
                }
            }
        }
        let fresh = |s: usize| !touched[s];
        // The walk's order, column by column: the rows other rows read unscaled that no
        // update stores, the pivot, then rows from the last up, each its own entry (the last
        // row only) and its updates' first reaches.
        let mut reached = vec![false; plan.slots.len()];
        let mut targets = Vec::new();
        let mut z_order = Vec::new();
        for (k, updates) in plan.updates.iter().enumerate() {
            let column = &plan.columns[k];
            let rows = column.len();
            for &(_, s) in column.iter().take(rows.saturating_sub(1)) {
                if fresh(s) {
                    z_order.push(index(s));
                }
            }
            if fresh(plan.diag[k]) {
                z_order.push(index(plan.diag[k]));
            }
            for (a, (_, row_updates)) in updates.iter().enumerate().rev() {
                if a + 1 == rows && fresh(column[a].1) {
                    z_order.push(index(column[a].1));
                }
                for &(s, _) in row_updates {
                    let first = !std::mem::replace(&mut reached[s], true);
                    if first {
                        z_order.push(index(s));
                    }
                    targets.push(entry(index(s)) | if first { FIRST } else { 0 });
                }
            }
        }
        let mut fresh_y = vec![true; n];
        let forward = forward
            .iter()
            .map(|&[i, _]| {
                let first = std::mem::replace(&mut fresh_y[i as usize], false);
                i | if first { FIRST } else { 0 }
            })
            .collect();
        let mut fresh_below = Vec::with_capacity(below);
        for column in &plan.columns {
            fresh_below.extend(column.iter().map(|&(_, s)| fresh(s)));
        }
        let scaled = &plan.substitution.scaled;
        let (mut first_target, mut first_forward) = (0, 0);
        let mut grouped = Vec::new();
        let columns = (0..n)
            .map(|k| {
                let rows = plan.columns[k].len();
                let flag = |set: bool, flag: u32| if set { flag } else { 0 };
                let every_row: Vec<[u32; 2]> = (below_start[k]..below_start[k] + rows)
                    .map(|e| [row_of[e], index(e)])
                    .collect();
                let all_rows = backward_of[k] == every_row;
                let backward_start = grouped.len();
                if !all_rows {
                    grouped.extend_from_slice(&backward_of[k]);
                }
                let step = ColumnStep {
                    below: index(below_start[k]),
                    rows: index(rows),
                    targets: index(first_target),
                    forward: index(first_forward),
                    diag: entry_of_slot[plan.diag[k]],
                    backward: index(backward_start),
                    backward_len: index(grouped.len() - backward_start),
                    flags: flag(fresh(plan.diag[k]), FRESH_DIAG)
                        | flag(
                            plan.columns[k].last().is_some_and(|&(_, s)| fresh(s)),
                            FRESH_LAST,
                        )
                        | flag(fresh_y[k], FRESH_Y)
                        | flag(scaled[k], SCALED)
                        | flag(all_rows, BACKWARD_ALL),
                };
                first_target += rows * (rows + 1) / 2;
                first_forward += plan.substitution.forward[k].len();
                assert!(
                    plan.substitution.forward[k].len() == if scaled[k] { rows } else { 0 },
                    "a column forward-substitutes each row where y_k is scaled"
                );
                step
            })
            .collect();
        LanesProgram {
            len: below + ring.min(n),
            vector_ring: ring.min(n).next_power_of_two(),
            columns,
            targets,
            forward,
            backward: grouped,
            row_of,
            entry_of_slot,
            fresh_below,
            z_order,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan_of(path: &str) -> Plan {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let model = havoc_model::load_model(&root.join(path), None)
            .1
            .expect("the model loads");
        Plan::for_equations(&havoc_model::derive(&model))
    }

    fn chain(n: usize) -> Plan {
        Plan::for_equations(&havoc_model::derive(&crate::solve::test_chain(n)))
    }

    /// Walks the program's steps as the batched walk does, keeping which plan slot each entry
    /// holds and whether it is scaled yet: every entry the walk reads holds the slot the plan
    /// reads there (an updated diagonal its own column's, in a ring that never gives a live
    /// one away), every entry set from Z(ω) takes the next of the stream and is one no
    /// earlier step reached, the unscaled rows the updates read are not scaled yet, and the
    /// backward pass reads multipliers. Returns the ring's length.
    fn check_layout(plan: &Plan) -> usize {
        let p = Program::new(plan);
        let (n, lanes) = (plan.n, &p.lanes);
        let below = plan.slots.len() - n;
        let ring = lanes.len - below;
        let mut holder: Vec<Option<(usize, bool)>> = vec![None; lanes.len];
        let mut z = lanes.z_order.iter().map(|&s| s as usize);
        let mut y_set = vec![false; n];
        let mut formed = std::collections::HashSet::new();
        let mut form = |slot: usize, z: &mut dyn Iterator<Item = usize>| {
            assert_eq!(z.next(), Some(slot), "Z's stream in the walk's order");
            assert!(formed.insert(slot), "slot {slot} formed twice");
        };
        for (k, step) in lanes.columns.iter().enumerate() {
            let (column, rows) = (step.below as usize, step.rows as usize);
            let slots: Vec<usize> = plan.columns[k].iter().map(|&(_, s)| s).collect();
            let entries: Vec<u32> = slots.iter().map(|&s| lanes.entry_of_slot[s]).collect();
            let layout: Vec<u32> = (step.below..step.below + step.rows).collect();
            assert_eq!(entries, layout, "column {k}'s rows below the diagonal");
            for row in 0..rows.saturating_sub(1) {
                if lanes.fresh_below[column + row] {
                    form(slots[row], &mut z);
                    holder[column + row] = Some((slots[row], false));
                }
            }
            if step.flags & FRESH_DIAG != 0 {
                form(plan.diag[k], &mut z);
            } else {
                assert_eq!(
                    holder[step.diag as usize],
                    Some((plan.diag[k], false)),
                    "column {k}'s pivot"
                );
            }
            let mut targets = lanes.targets[step.targets as usize..].iter();
            for row in (0..rows).rev() {
                if row + 1 == rows && step.flags & FRESH_LAST != 0 {
                    form(slots[row], &mut z);
                } else {
                    assert_eq!(holder[column + row], Some((slots[row], false)), "row {row}");
                }
                for (b, &(slot, _)) in plan.updates[k][row].1.iter().enumerate() {
                    let target = *targets.next().expect("an update per (a, b ≤ a)");
                    let entry = (target & !FIRST) as usize;
                    if b < row {
                        assert_eq!(holder[column + b], Some((slots[b], false)), "unscaled b");
                    }
                    if target & FIRST != 0 {
                        form(slot, &mut z);
                    } else {
                        assert_eq!(holder[entry], Some((slot, false)), "update of {slot}");
                    }
                    assert_eq!(lanes.entry_of_slot[slot] as usize, entry);
                    holder[entry] = Some((slot, false));
                }
                holder[column + row] = Some((slots[row], true));
            }
            if step.flags & SCALED != 0 {
                assert_eq!(step.flags & FRESH_Y != 0, !y_set[k], "y_{k} formed once");
                y_set[k] = true;
                let forward = &lanes.forward[step.forward as usize..][..rows];
                for (&i, &(row_i, _)) in forward.iter().zip(&plan.columns[k]) {
                    assert_eq!((i & !FIRST) as usize, row_i);
                    assert_eq!(i & FIRST != 0, !y_set[row_i], "y_{row_i} formed once");
                    y_set[row_i] = true;
                }
            } else {
                assert!(!y_set[k] && step.flags & FRESH_Y != 0, "y_{k} is exactly 0");
            }
        }
        assert_eq!(z.next(), None, "the walk forms every entry of Z's stream");
        for (k, step) in lanes.columns.iter().enumerate().rev() {
            let column = step.below as usize..(step.below + step.rows) as usize;
            let steps: Vec<[u32; 2]> = if step.flags & BACKWARD_ALL != 0 {
                assert_eq!(step.backward_len, 0);
                column
                    .clone()
                    .map(|e| [lanes.row_of[e], e as u32])
                    .collect()
            } else {
                lanes.backward[step.backward as usize..][..step.backward_len as usize].to_vec()
            };
            let plan_steps: Vec<[u32; 2]> = p
                .backward
                .iter()
                .filter(|&&[target, _, _]| target as usize == k)
                .map(|&[_, i, s]| [i, lanes.entry_of_slot[s as usize]])
                .collect();
            assert_eq!(steps, plan_steps, "y_{k}'s backward updates");
            for [i, entry] in steps {
                let slot = plan.columns[k]
                    .iter()
                    .find(|&&(row, _)| row == i as usize)
                    .map(|&(_, s)| s);
                assert_eq!(
                    holder[entry as usize],
                    slot.map(|s| (s, true)),
                    "l of y_{k}"
                );
            }
        }
        ring
    }

    /// The ring holds each diagonal from its first update to its pivot: at most three for a
    /// chain of any length (the ordering may start from both ends), fewer than the DOFs for
    /// the shipped model and the fixtures the batched tests solve, so those wrap around it;
    /// and every step of the walk reads what the plan reads there (see `check_layout`).
    #[test]
    fn the_ring_of_diagonals_never_gives_a_live_one_away() {
        for n in [1, 2, 3, 4, 50, 10_000] {
            let ring = check_layout(&chain(n));
            assert!(ring <= n.min(3), "a chain of {n}: a ring of {ring}");
        }
        for path in [
            "models/hand8_isolator_dva.havoc",
            "tests/fixtures/every_output.havoc",
            "tests/fixtures/tree_37.havoc",
        ] {
            let plan = plan_of(path);
            assert!(check_layout(&plan) < plan.n, "{path} wraps around the ring");
        }
        for path in ["models/tool_hand8.havoc", "tests/fixtures/bodies.havoc"] {
            check_layout(&plan_of(path));
        }
    }
}

#[cfg(test)]
mod formed_tests {
    use crate::solver::Solver;

    /// The DOFs the batched walk forms for the outputs are exactly those an output term reads
    /// and, as x_k = y_k − Σ l_ik x_i, the rows of a formed column: every one of those is
    /// formed (closed) and nothing else is (minimal).
    #[test]
    fn the_outputs_need_their_dofs_and_the_rows_of_their_columns_alone() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let mut some_closure = false;
        for path in [
            "models/hand8_isolator_dva.havoc",
            "models/tool_hand8.havoc",
            "tests/fixtures/every_output.havoc",
            "tests/fixtures/relative.havoc",
            "tests/fixtures/nodes_only.havoc",
            "tests/fixtures/tree_37.havoc",
            "tests/fixtures/bodies.havoc",
        ] {
            let model = havoc_model::load_model(&root.join(path), None)
                .1
                .expect("the model loads");
            let solver = Solver::new(&havoc_model::derive(&model), &model.defaults());
            let (plan, terms) = (solver.plan(), solver.terms());
            let read: Vec<bool> = (0..plan.n)
                .map(|k| terms.outputs.iter().any(|&(i, _)| i as usize == k))
                .collect();
            let row_of_formed = |i: usize| {
                (0..plan.n).any(|k| terms.formed[k] && plan.columns[k].iter().any(|c| c.0 == i))
            };
            for (k, (&formed, &read)) in terms.formed.iter().zip(&read).enumerate() {
                assert_eq!(
                    formed,
                    read || row_of_formed(k),
                    "{path}: DOF {k} (permuted)"
                );
                some_closure |= formed && !read;
            }
            if path.contains("hand8_isolator_dva") {
                // Its six outputs' DOFs, which are closed already: 6 of 11 formed.
                assert_eq!(terms.formed.iter().filter(|f| **f).count(), 6);
            }
        }
        assert!(some_closure, "some model forms a DOF no output reads");
    }
}
