//! The elimination plan: a fill-reducing order and the exact list of
//! operations that factor Z(ω) = K − ω²M + iωC as L D Lᵀ (Z is complex
//! symmetric) touching only structural nonzeros.
//!
//! The plan depends only on the sparsity pattern, so it is made once per model
//! and executed at every frequency. It is the one description of the elimination: the
//! pivots, the updates, the right-hand side's fill ([`Substitution`]) and the order of the
//! unknowns. Four back ends execute it — the interpreter's scalar and batched walks and the
//! code generator's scalar and SIMD emitters (and the C header) — so a change to the
//! elimination is made here once.

use std::collections::{BTreeSet, HashMap};

/// Where each of a plan's slots reads one matrix's stored values (None where the matrix
/// stores none there, as at fill-in), found once for the matrix's pattern: a loop over
/// parameter sets gathers the slots of every matrix on that pattern without a search per
/// slot.
#[derive(Clone, Debug)]
pub struct SlotPlaces {
    /// The pattern the places are of.
    pattern: crate::SymSparse<()>,
    places: Vec<Option<usize>>,
}

impl SlotPlaces {
    /// The places of `plan`'s slots in matrices on `mat`'s pattern.
    pub fn new<T>(plan: &Plan, mat: &crate::SymSparse<T>) -> SlotPlaces {
        SlotPlaces {
            pattern: mat.map(|_| ()),
            places: plan
                .slots
                .iter()
                .map(|&(r, c)| mat.position(plan.order[r], plan.order[c]))
                .collect(),
        }
    }

    /// Whether `mat` is on the pattern the places are of, with as many slots as `plan`.
    pub fn fit<T>(&self, plan: &Plan, mat: &crate::SymSparse<T>) -> bool {
        mat.shares_pattern(&self.pattern) && self.places.len() == plan.slots.len()
    }

    /// `mat`'s values on the slots (0 at fill-in) into `out`, replacing what it held; `mat`
    /// on the places' pattern (see [`SlotPlaces::fit`]).
    pub fn gather(&self, mat: &crate::SymSparse<f64>, out: &mut Vec<f64>) {
        let values = mat.values();
        out.clear();
        out.extend(self.places.iter().map(|p| p.map_or(0.0, |p| values[p])));
    }
}

/// The updates of one sub-diagonal entry ik of a column: its slot and the
/// (slot ij, slot jk) pairs it updates.
pub type RowUpdates = (usize, Vec<(usize, usize)>);

/// A symbolic factorisation of a symmetric sparsity pattern.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Number of unknowns.
    pub n: usize,
    /// `order[k]` is the original index eliminated k-th.
    pub order: Vec<usize>,
    /// Packed slots of the lower triangle (permuted indices), fill included:
    /// `(row, col)` with row ≥ col.
    pub slots: Vec<(usize, usize)>,
    /// The slot of each permuted diagonal entry.
    pub diag: Vec<usize>,
    /// For each column k: the rows below the diagonal and their slots.
    pub columns: Vec<Vec<(usize, usize)>>,
    /// For each column k and each row i below the diagonal: the slot ik and
    /// the updates `a[ij] -= (a[ik] / d_k) * a[jk]` as (slot ij, slot jk).
    pub updates: Vec<Vec<RowUpdates>>,
    /// How many slots are fill-in (structurally zero in Z but not in L).
    pub fill: usize,
    /// Height of the elimination tree: the longest chain of pivots that
    /// must wait for one another, which bounds the latency of one solve.
    pub height: usize,
    /// The triangular solves for the model's right-hand side.
    pub substitution: Substitution,
    /// The triangular solves for a right-hand side with no known zeros (every entry touched),
    /// such as a condition estimator's.
    pub general_substitution: Substitution,
}

/// The triangular solves L y = b, y ← D⁻¹ y, Lᵀ x = y for right-hand sides b with a known
/// pattern (the input couples to few DOFs): only the entries of y that can be nonzero are
/// touched, in the order every back end executes them. Indices are permuted (the plan's).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Substitution {
    /// After column k is factored: the forward updates y_i −= l_s·y_k, as (i, s); empty
    /// where y_k is structurally zero.
    pub forward: Vec<Vec<(usize, usize)>>,
    /// Whether y_k is scaled by 1/d_k (false: it is exactly 0 after the forward sweep).
    pub scaled: Vec<bool>,
    /// The backward updates in the order they run: y_k −= l_s·y_i, as (k, i, s).
    pub backward: Vec<(usize, usize, usize)>,
}

impl Substitution {
    /// The solves for right-hand sides that may be nonzero where `rhs` (permuted) is true.
    fn new(columns: &[Vec<(usize, usize)>], rhs: &[bool]) -> Substitution {
        let n = columns.len();
        let mut nonzero = rhs.to_vec();
        let mut forward = vec![Vec::new(); n];
        for k in 0..n {
            if nonzero[k] {
                forward[k] = columns[k].clone();
                for &(i, _) in &columns[k] {
                    nonzero[i] = true;
                }
            }
        }
        let scaled = nonzero.clone();
        let mut backward = Vec::new();
        for k in (0..n).rev() {
            for &(i, s) in &columns[k] {
                if nonzero[i] {
                    backward.push((k, i, s));
                    nonzero[k] = true;
                }
            }
        }
        Substitution {
            forward,
            scaled,
            backward,
        }
    }

    /// Complex operations (a multiply-subtract or a scaling each) one solve performs.
    pub fn operations(&self) -> usize {
        self.forward.iter().map(Vec::len).sum::<usize>()
            + self.scaled.iter().filter(|s| **s).count()
            + self.backward.len()
    }
}

/// Patterns are ordered by [`min_fill_low_height`] while its work, about Σ degree² ·
/// (max degree)² steps (each elimination recomputes the fill of the vertices around the
/// pivot), stays under this many (milliseconds); denser ones by plain minimum degree, whose
/// work does not grow with the square of the degrees.
const MIN_FILL_BUDGET: usize = 20_000_000;

impl Plan {
    /// Plans the factorisation of a symmetric pattern (`pattern[i][j]` true
    /// where Z may be nonzero): least fill first, then the shortest chain of
    /// dependent pivots (see `min_fill_low_height`); minimum degree for
    /// large or dense patterns.
    pub fn new(pattern: &[Vec<bool>]) -> Plan {
        Plan::with_rhs(pattern, &vec![true; pattern.len()])
    }

    /// The plan of a model's equations: Z(ω)'s pattern, and the input's coupling (kb, cb) as
    /// the right-hand side's.
    pub fn for_equations(eqs: &crate::Equations) -> Plan {
        let rhs: Vec<bool> = eqs
            .kb
            .iter()
            .zip(&eqs.cb)
            .map(|(k, c)| !(k.is_zero() && c.is_zero()))
            .collect();
        Plan::for_graph(&eqs.adjacency(), &rhs)
    }

    /// [`Plan::new`] for right-hand sides that may be nonzero only where `rhs` (original
    /// indices) is true.
    pub fn with_rhs(pattern: &[Vec<bool>], rhs: &[bool]) -> Plan {
        let adjacency: Vec<Vec<usize>> = pattern
            .iter()
            .enumerate()
            .map(|(i, row)| {
                let mut nbrs: BTreeSet<usize> = BTreeSet::new();
                for (j, _) in row.iter().enumerate().filter(|(j, nz)| **nz && *j != i) {
                    nbrs.insert(j);
                }
                for (j, other) in pattern.iter().enumerate() {
                    if j != i && other[i] {
                        nbrs.insert(j);
                    }
                }
                nbrs.into_iter().collect()
            })
            .collect();
        Plan::for_graph(&adjacency, rhs)
    }

    /// The plan of the symmetric pattern whose off-diagonal nonzeros are `adjacency` (each
    /// unknown's neighbours; the diagonal is always kept), for right-hand sides nonzero only
    /// where `rhs` is true. Time and memory grow with the factor's nonzeros (times log n).
    pub fn for_graph(adjacency: &[Vec<usize>], rhs: &[bool]) -> Plan {
        let n = adjacency.len();
        let graph = EliminationGraph::new(adjacency);
        let degrees = (0..n).map(|v| graph.adj[v].len());
        let degree_sq: usize = degrees.clone().map(|d| d * d).sum();
        let max_degree = degrees.max().unwrap_or(0);
        let order = if degree_sq.saturating_mul(max_degree * max_degree) <= MIN_FILL_BUDGET {
            min_fill_low_height(graph)
        } else {
            minimum_degree(graph)
        };
        let mut pos = vec![0; n];
        for (k, &i) in order.iter().enumerate() {
            pos[i] = k;
        }
        // The permuted lower pattern by column (the rows below the diagonal, ascending), then
        // the symbolic elimination that adds the fill: sparse, O(nonzeros of the factor).
        let mut below: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); n];
        for (i, nbrs) in adjacency.iter().enumerate() {
            for &j in nbrs {
                let (pi, pj) = (pos[i], pos[j]);
                if pi != pj {
                    below[pi.min(pj)].insert(pi.max(pj));
                }
            }
        }
        let original: Vec<BTreeSet<usize>> = below.clone();
        for k in 0..n {
            let rows: Vec<usize> = below[k].iter().copied().collect();
            for (a, &i) in rows.iter().enumerate() {
                for &j in &rows[..a] {
                    below[j].insert(i);
                }
            }
        }
        // Slots column by column: the diagonal, then the rows below it in order.
        let mut slot_of: HashMap<(usize, usize), usize> = HashMap::new();
        let mut slots = Vec::new();
        let mut fill = 0;
        for c in 0..n {
            slot_of.insert((c, c), slots.len());
            slots.push((c, c));
            for &r in &below[c] {
                slot_of.insert((r, c), slots.len());
                slots.push((r, c));
                if !original[c].contains(&r) {
                    fill += 1;
                }
            }
        }
        let slot = |r: usize, c: usize| slot_of[&(r, c)];
        let diag = (0..n).map(|k| slot(k, k)).collect();
        // Level of each pivot: one more than the deepest pivot that updates it.
        let mut level = vec![1usize; n];
        for k in 0..n {
            for &i in &below[k] {
                level[i] = level[i].max(level[k] + 1);
            }
        }
        let height = level.iter().copied().max().unwrap_or(0);
        let mut columns = Vec::with_capacity(n);
        let mut updates = Vec::with_capacity(n);
        for (k, column) in below.iter().enumerate() {
            let rows: Vec<usize> = column.iter().copied().collect();
            columns.push(rows.iter().map(|&i| (i, slot(i, k))).collect());
            let ups = rows
                .iter()
                .enumerate()
                .map(|(a, &i)| {
                    let row_updates = rows[..=a]
                        .iter()
                        .map(|&j| (slot(i, j), slot(j, k)))
                        .collect();
                    (slot(i, k), row_updates)
                })
                .collect();
            updates.push(ups);
        }
        let permuted_rhs: Vec<bool> = order.iter().map(|&i| rhs[i]).collect();
        let substitution = Substitution::new(&columns, &permuted_rhs);
        let general_substitution = Substitution::new(&columns, &vec![true; n]);
        Plan {
            n,
            order,
            slots,
            diag,
            columns,
            updates,
            fill,
            height,
            substitution,
            general_substitution,
        }
    }
}

/// The graph of a symmetric pattern as elimination proceeds: eliminating a
/// vertex joins its remaining neighbours pairwise (the fill) and removes it.
struct EliminationGraph {
    /// Each vertex's remaining neighbours (eliminated ones are removed), ascending.
    adj: Vec<BTreeSet<usize>>,
    /// The level each remaining pivot would get if eliminated now, minus one.
    waits: Vec<usize>,
}

/// Which vertices' keys an elimination can change.
#[derive(Clone, Copy)]
enum Reach {
    /// The pivot's neighbours (their degrees and waits change).
    Neighbours,
    /// Also their neighbours (whose fill counts edges among vertices that gained some).
    Second,
}

impl EliminationGraph {
    fn new(adjacency: &[Vec<usize>]) -> EliminationGraph {
        let n = adjacency.len();
        let mut adj = vec![BTreeSet::new(); n];
        for (i, nbrs) in adjacency.iter().enumerate() {
            for &j in nbrs {
                if i != j {
                    adj[i].insert(j);
                    adj[j].insert(i);
                }
            }
        }
        EliminationGraph {
            adj,
            waits: vec![0; n],
        }
    }

    /// Edges eliminating `v` would add.
    fn fill(&self, v: usize) -> usize {
        let nbrs: Vec<usize> = self.adj[v].iter().copied().collect();
        nbrs.iter()
            .enumerate()
            .map(|(a, &x)| {
                nbrs[a + 1..]
                    .iter()
                    .filter(|&&y| !self.adj[x].contains(&y))
                    .count()
            })
            .sum()
    }

    /// Eliminates `v`; returns its neighbours.
    fn eliminate(&mut self, v: usize) -> Vec<usize> {
        let nbrs: Vec<usize> = std::mem::take(&mut self.adj[v]).into_iter().collect();
        for &a in &nbrs {
            self.waits[a] = self.waits[a].max(self.waits[v] + 1);
            for &b in &nbrs {
                if a != b {
                    self.adj[a].insert(b);
                }
            }
            self.adj[a].remove(&v);
        }
        nbrs
    }

    /// Eliminates every vertex, each time the remaining one of least `key` (the lowest index
    /// of equal keys, so the order is deterministic). The keys live in an ordered set and
    /// only those an elimination can change (`reach`) are recomputed, so the work follows
    /// the graph's edges rather than n per step.
    fn order_by<K: Ord + Clone>(
        mut self,
        reach: Reach,
        key: impl Fn(&EliminationGraph, usize) -> K,
    ) -> Vec<usize> {
        let n = self.adj.len();
        let mut keys: Vec<K> = (0..n).map(|v| key(&self, v)).collect();
        let mut queue: BTreeSet<(K, usize)> = keys
            .iter()
            .cloned()
            .enumerate()
            .map(|(v, k)| (k, v))
            .collect();
        let mut done = vec![false; n];
        let mut order = Vec::with_capacity(n);
        while let Some((_, v)) = queue.pop_first() {
            done[v] = true;
            order.push(v);
            let nbrs = self.eliminate(v);
            let mut touched: BTreeSet<usize> = nbrs.iter().copied().collect();
            if let Reach::Second = reach {
                for &a in &nbrs {
                    touched.extend(self.adj[a].iter().copied());
                }
            }
            for u in touched.into_iter().filter(|&u| !done[u]) {
                let new = key(&self, u);
                if new != keys[u] {
                    queue.remove(&(keys[u].clone(), u));
                    queue.insert((new.clone(), u));
                    keys[u] = new;
                }
            }
        }
        order
    }
}

/// Greedy ordering for small patterns: eliminate the vertex whose elimination
/// adds the least fill; among those, the one whose pivot can be computed
/// earliest (the lowest level in the elimination tree so far); then the lowest
/// degree, then the lowest index. On a chain this eliminates from both ends
/// towards the middle, halving the chain of dependent pivots that minimum
/// degree alone builds, at the same (zero) fill; independent frequencies are
/// latency-bound exactly on that chain.
fn min_fill_low_height(graph: EliminationGraph) -> Vec<usize> {
    graph.order_by(Reach::Second, |g, v| {
        (g.fill(v), g.waits[v], g.adj[v].len())
    })
}

/// Greedy minimum-degree ordering (ties by index).
fn minimum_degree(graph: EliminationGraph) -> Vec<usize> {
    graph.order_by(Reach::Neighbours, |g, v| g.adj[v].len())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sparsity pattern of a path of `n` DOFs (tridiagonal).
    fn path(n: usize) -> Vec<Vec<bool>> {
        (0..n)
            .map(|i| (0..n).map(|j| i.abs_diff(j) <= 1).collect())
            .collect()
    }

    /// The sparse substitution gives the dense triangular solves' result exactly for a right-
    /// hand side of its pattern, and skips the entries that stay zero: on a path of 7 driven at
    /// one end (order 0, 6, 1, 5, 2, 4, 3), y₆ stays 0 until the backward sweep reaches it.
    #[test]
    fn the_substitution_touches_only_what_can_be_nonzero() {
        let n = 7;
        let mut rhs = vec![false; n];
        rhs[0] = true;
        let plan = Plan::with_rhs(&path(n), &rhs);
        let steps = &plan.substitution;
        // Permuted position 1 is DOF 6: nothing reaches it going forward.
        assert!(steps.forward[1].is_empty() && !steps.scaled[1]);
        assert!(steps.operations() < Substitution::new(&plan.columns, &[true; 7]).operations());
        // A unit lower L with deterministic multipliers, D = 2, b = e₀.
        let l: Vec<f64> = (0..plan.slots.len())
            .map(|s| 0.1 + 0.01 * s as f64)
            .collect();
        let mut b = vec![0.0; n];
        b[plan.order.iter().position(|&i| i == 0).unwrap()] = 1.0;
        let mut dense = b.clone();
        for k in 0..n {
            for &(i, s) in &plan.columns[k] {
                dense[i] -= l[s] * dense[k];
            }
        }
        dense.iter_mut().for_each(|y| *y /= 2.0);
        for k in (0..n).rev() {
            for &(i, s) in &plan.columns[k] {
                dense[k] -= l[s] * dense[i];
            }
        }
        let mut sparse = b;
        for (k, forward) in steps.forward.iter().enumerate() {
            for &(i, s) in forward {
                sparse[i] -= l[s] * sparse[k];
            }
        }
        for (y, &scaled) in sparse.iter_mut().zip(&steps.scaled) {
            if scaled {
                *y /= 2.0;
            }
        }
        for &(k, i, s) in &steps.backward {
            sparse[k] -= l[s] * sparse[i];
        }
        assert_eq!(sparse, dense);
    }

    #[test]
    fn a_chain_needs_no_fill() {
        let n: usize = 6;
        let plan = Plan::new(&path(n));
        assert_eq!(plan.fill, 0);
        assert_eq!(plan.slots.len(), n + (n - 1));
    }

    #[test]
    fn a_chain_is_eliminated_from_both_ends() {
        // A path of 7: minimum degree alone would make a chain of 7 dependent
        // pivots; from both ends inwards it is 4, still without fill.
        let pattern = path(7);
        let plan = Plan::new(&pattern);
        assert_eq!((plan.fill, plan.height), (0, 4));
        assert_eq!(plan.order, [0, 6, 1, 5, 2, 4, 3]);
        let adjacency: Vec<Vec<usize>> = (0..7)
            .map(|i: usize| {
                (0..7)
                    .filter(|&j: &usize| j != i && i.abs_diff(j) <= 1)
                    .collect()
            })
            .collect();
        let by_degree = minimum_degree(EliminationGraph::new(&adjacency));
        assert_eq!(by_degree, [0, 1, 2, 3, 4, 5, 6]);
    }

    #[test]
    fn a_clique_hanging_off_a_chain_is_eliminated_beside_it() {
        // 0-1-2-3 with a triangle {3, 4, 5} on 3: the triangle's members are
        // simplicial, so they go beside the chain and the tree is 4 high, not 6.
        let edges = [(0, 1), (1, 2), (2, 3), (3, 4), (3, 5), (4, 5)];
        let n = 6;
        let mut pattern = vec![vec![false; n]; n];
        for (i, row) in pattern.iter_mut().enumerate() {
            row[i] = true;
        }
        for (a, b) in edges {
            pattern[a][b] = true;
            pattern[b][a] = true;
        }
        let plan = Plan::new(&pattern);
        assert_eq!((plan.fill, plan.height), (0, 4));
    }

    #[test]
    fn a_large_dense_pattern_is_one_chain_without_fill() {
        // 400 fully coupled unknowns (over the min-fill budget, so ordered by
        // minimum degree): index order, no fill, every pivot waits for the last.
        let n = 400;
        let pattern = vec![vec![true; n]; n];
        let plan = Plan::new(&pattern);
        assert_eq!(plan.order, (0..n).collect::<Vec<_>>());
        assert_eq!((plan.fill, plan.height), (0, n));
    }

    #[test]
    fn an_arrow_is_ordered_hub_last() {
        // Entry 0 couples to all: eliminating it first would fill everything.
        let n = 5;
        let pattern: Vec<Vec<bool>> = (0..n)
            .map(|i| (0..n).map(|j| i == j || i == 0 || j == 0).collect())
            .collect();
        let plan = Plan::new(&pattern);
        assert_eq!(plan.fill, 0);
        // Once only the hub and one leaf remain they tie; before that the hub waits.
        let hub_at = plan.order.iter().position(|&i| i == 0).unwrap();
        assert!(hub_at >= n - 2, "hub eliminated at step {hub_at}");
    }
}
