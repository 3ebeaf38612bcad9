//! The elimination plan: a fill-reducing order and the exact list of
//! operations that factor Z(ω) = K − ω²M + iωC as L D Lᵀ (Z is complex
//! symmetric) touching only structural nonzeros.
//!
//! The plan depends only on the sparsity pattern, so it is made once per model
//! and executed at every frequency. The code generator emits the same plan as
//! straight-line code; the interpreter walks it.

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
}

impl Plan {
    /// Plans the factorisation of a symmetric pattern (`pattern[i][j]` true
    /// where Z may be nonzero), ordering by minimum degree.
    pub fn new(pattern: &[Vec<bool>]) -> Plan {
        let n = pattern.len();
        let order = minimum_degree(pattern);
        let mut pos = vec![0; n];
        for (k, &i) in order.iter().enumerate() {
            pos[i] = k;
        }
        // Permuted lower pattern, then symbolic elimination to add fill.
        let mut lower = vec![vec![false; n]; n];
        for i in 0..n {
            for j in 0..n {
                if pattern[i][j] || i == j {
                    let (pi, pj) = (pos[i], pos[j]);
                    let (r, c) = if pi >= pj { (pi, pj) } else { (pj, pi) };
                    lower[r][c] = true;
                }
            }
        }
        let original: Vec<Vec<bool>> = lower.clone();
        for k in 0..n {
            let rows: Vec<usize> = (k + 1..n).filter(|&i| lower[i][k]).collect();
            for (a, &i) in rows.iter().enumerate() {
                for &j in &rows[..=a] {
                    lower[i][j] = true;
                }
            }
        }
        let mut slot_of = vec![vec![usize::MAX; n]; n];
        let mut slots = Vec::new();
        let mut fill = 0;
        for c in 0..n {
            for (r, row) in lower.iter().enumerate().skip(c) {
                if row[c] {
                    slot_of[r][c] = slots.len();
                    slots.push((r, c));
                    if !original[r][c] {
                        fill += 1;
                    }
                }
            }
        }
        let diag = (0..n).map(|k| slot_of[k][k]).collect();
        let mut columns = Vec::with_capacity(n);
        let mut updates = Vec::with_capacity(n);
        for k in 0..n {
            let rows: Vec<usize> = (k + 1..n).filter(|&i| lower[i][k]).collect();
            columns.push(rows.iter().map(|&i| (i, slot_of[i][k])).collect());
            let ups = rows
                .iter()
                .enumerate()
                .map(|(a, &i)| {
                    let row_updates = rows[..=a]
                        .iter()
                        .map(|&j| (slot_of[i][j], slot_of[j][k]))
                        .collect();
                    (slot_of[i][k], row_updates)
                })
                .collect();
            updates.push(ups);
        }
        Plan {
            n,
            order,
            slots,
            diag,
            columns,
            updates,
            fill,
        }
    }

    /// Complex operations per frequency point for factor and solve:
    /// (multiplications, additions/subtractions, divisions).
    pub fn op_counts(&self) -> (usize, usize, usize) {
        let below: usize = self.columns.iter().map(Vec::len).sum();
        let ups: usize = self.updates.iter().flatten().map(|(_, u)| u.len()).sum();
        // factor: one reciprocal per pivot, a multiply per sub-diagonal entry,
        // a multiply-subtract per update; solve: two passes over L and a
        // scaling by the reciprocal pivot.
        let muls = below + ups + 2 * below + self.n;
        let adds = ups + 2 * below;
        (muls, adds, self.n)
    }

    /// Real floating-point operations per frequency point (complex multiply 6,
    /// add 2, reciprocal 9), assembly of Z included (6 per slot).
    pub fn flops(&self) -> usize {
        let (m, a, d) = self.op_counts();
        6 * m + 2 * a + 9 * d + 6 * self.slots.len()
    }
}

/// Greedy minimum-degree ordering of a symmetric pattern (ties by index, so
/// the order is deterministic).
fn minimum_degree(pattern: &[Vec<bool>]) -> Vec<usize> {
    let n = pattern.len();
    let mut adj: Vec<Vec<bool>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| i != j && (pattern[i][j] || pattern[j][i]))
                .collect()
        })
        .collect();
    let mut done = vec![false; n];
    let mut order = Vec::with_capacity(n);
    for _ in 0..n {
        let Some(v) = (0..n)
            .filter(|&i| !done[i])
            .min_by_key(|&i| (0..n).filter(|&j| !done[j] && adj[i][j]).count())
        else {
            break;
        };
        let nbrs: Vec<usize> = (0..n).filter(|&j| !done[j] && adj[v][j]).collect();
        for &a in &nbrs {
            for &b in &nbrs {
                if a != b {
                    adj[a][b] = true;
                }
            }
        }
        done[v] = true;
        order.push(v);
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chain_needs_no_fill() {
        let n: usize = 6;
        let pattern: Vec<Vec<bool>> = (0..n)
            .map(|i| (0..n).map(|j| i.abs_diff(j) <= 1).collect())
            .collect();
        let plan = Plan::new(&pattern);
        assert_eq!(plan.fill, 0);
        assert_eq!(plan.slots.len(), n + (n - 1));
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
