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
    /// The same steps in the batched walk's own layout of the factor.
    pub lanes: LanesProgram,
}

/// The program in the batched walk's layout of the factor: the entries below the diagonal
/// column by column (as the plan's slots without the diagonals), then a ring of diagonal
/// entries, column k's at position k mod the ring's length. A diagonal entry lives from the
/// set-up of the column's entries until its own column is factored (the pivot is not read
/// after that: the forward sweep scales y by its reciprocal), so the ring holds only the
/// columns between: at most three for a chain of any length. For a large model the factor's
/// stream through memory loses its diagonals, a third of a chain's bytes.
#[derive(Clone, Debug)]
pub(crate) struct LanesProgram {
    /// Entries of the walk's factor: the plan's off-diagonal slots, then the ring.
    pub len: usize,
    /// Column k's diagonal entry.
    pub diag: Vec<u32>,
    /// Column k's rows below the diagonal are `below_start[k]..below_start[k + 1]`, in the
    /// plan's order of its slots.
    pub below_start: Vec<u32>,
    /// [`Program::targets`] in this layout.
    pub targets: Vec<u32>,
    /// [`Program::forward`] in this layout.
    pub forward: Vec<[u32; 2]>,
    /// The backward updates, k from the last DOF down: y_{n−1−j}'s are
    /// `backward[backward_start[j]..backward_start[j + 1]]`, (i, entry) for y_k −= l y_i,
    /// each y_i already final; y_k is final after its own.
    pub backward_start: Vec<u32>,
    /// See `backward_start`.
    pub backward: Vec<[u32; 2]>,
    /// Each plan slot's entry in this layout (for a diagonal slot its ring position, which
    /// holds the pivot only until the column is factored).
    pub entry_of_slot: Vec<u32>,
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
        let backward: Vec<[u32; 3]> = steps
            .backward
            .iter()
            .map(|&(k, i, s)| [index(k), index(i), index(s)])
            .collect();
        let lanes = LanesProgram::new(plan, &ready_before, &targets, &forward, &backward);
        Program {
            column_start,
            ready_before,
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
    /// `backward` in the plan's slots; `ready_before` as [`Program::ready_before`]).
    fn new(
        plan: &Plan,
        ready_before: &[u32],
        targets: &[u32],
        forward: &[[u32; 2]],
        backward: &[[u32; 3]],
    ) -> LanesProgram {
        let n = plan.n;
        let index = |i: usize| u32::try_from(i).expect("the plan's indices fit 32 bits");
        // Column c's diagonal is set up before column `set_at(c)` (the first whose
        // `ready_before` passes c) and read last at column c; the ring must not give c's
        // position to a later column before then: ring − 1 ≥ c − set_at(c) for every c.
        let mut ring = 1;
        let mut set_at = 0;
        for c in 0..n {
            while ready_before[set_at] as usize <= c {
                set_at += 1;
            }
            ring = ring.max(c - set_at + 1);
        }
        let below = plan.slots.len() - n;
        let mut entry_of_slot = vec![0; plan.slots.len()];
        let mut below_start = Vec::with_capacity(n + 1);
        let mut diag = Vec::with_capacity(n);
        let mut next = 0;
        for k in 0..n {
            below_start.push(index(next));
            diag.push(index(below + k % ring));
            entry_of_slot[plan.diag[k]] = index(below + k % ring);
            for &(_, s) in &plan.columns[k] {
                entry_of_slot[s] = index(next);
                next += 1;
            }
        }
        below_start.push(index(next));
        let entry = |s: u32| entry_of_slot[s as usize];
        let mut backward_start = Vec::with_capacity(n + 1);
        let mut grouped = Vec::with_capacity(backward.len());
        let mut steps = backward.iter().peekable();
        for k in (0..n).rev() {
            backward_start.push(index(grouped.len()));
            while let Some(&[_, i, s]) = steps.next_if(|&&[target, _, _]| target as usize == k) {
                grouped.push([i, entry(s)]);
            }
        }
        backward_start.push(index(grouped.len()));
        assert!(
            steps.next().is_none(),
            "the plan's backward updates run k from n - 1 down, grouped by k"
        );
        LanesProgram {
            len: below + ring.min(n),
            diag,
            below_start,
            targets: targets.iter().map(|&s| entry(s)).collect(),
            forward: forward.iter().map(|&[i, s]| [i, entry(s)]).collect(),
            backward_start,
            backward: grouped,
            entry_of_slot,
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
        let mut text = String::from("model chain {\n    input base: x;\n");
        for i in 0..n {
            text.push_str(&format!("    mass m{i} = 0.5 kg;\n"));
        }
        text.push_str("    link l0: base -- m0 { k = 2e4 N/m, c = 15 N*s/m }\n");
        for i in 1..n {
            let parent = i - 1;
            text.push_str(&format!(
                "    link l{i}: m{parent} -- m{i} {{ k = 2e4 N/m, c = 15 N*s/m }}\n"
            ));
        }
        text.push_str(&format!("    output T = m{} / base;\n}}\n", n - 1));
        let mut loader = havoc_model::Loader::new();
        loader.load_str("chain.havoc", &text, None);
        let model = loader.build("chain").expect("the chain builds");
        Plan::for_equations(&havoc_model::derive(&model))
    }

    /// Walks the program's steps as the batched walk does, keeping which column each ring
    /// position holds: every diagonal the walk updates or reads is its own column's, and the
    /// entries below the diagonal are the plan's slots in column order. Returns the ring's
    /// length.
    fn check_layout(plan: &Plan) -> usize {
        let p = Program::new(plan);
        let (n, lanes) = (plan.n, &p.lanes);
        let below = plan.slots.len() - n;
        let ring = lanes.len - below;
        let column_of_diagonal: std::collections::HashMap<usize, usize> =
            plan.diag.iter().enumerate().map(|(k, &d)| (d, k)).collect();
        let mut holder = vec![usize::MAX; lanes.len];
        let mut ready = 0;
        for k in 0..n {
            while ready < p.ready_before[k] as usize {
                holder[lanes.diag[ready] as usize] = ready;
                ready += 1;
            }
            assert_eq!(holder[lanes.diag[k] as usize], k, "column {k}'s pivot");
            let steps = p.target_start[k] as usize..p.target_start[k + 1] as usize;
            for (&slot, &entry) in p.targets[steps.clone()].iter().zip(&lanes.targets[steps]) {
                match column_of_diagonal.get(&(slot as usize)) {
                    Some(&c) => assert_eq!(holder[entry as usize], c, "column {c}'s diagonal"),
                    None => assert_eq!(entry, lanes.entry_of_slot[slot as usize]),
                }
            }
        }
        for k in 0..n {
            let rows: Vec<u32> = (lanes.below_start[k]..lanes.below_start[k + 1]).collect();
            let slots: Vec<u32> = plan.columns[k]
                .iter()
                .map(|&(_, s)| lanes.entry_of_slot[s])
                .collect();
            assert_eq!(rows, slots, "column {k}'s rows below the diagonal");
        }
        ring
    }

    /// The ring holds each diagonal from its set-up to its pivot: at most three for a chain of
    /// any length (the next column's diagonal is set up with the current one; the ordering
    /// may start from both ends), fewer than the DOFs for the shipped model and the fixtures
    /// the batched tests solve, so those wrap around it.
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
