//! Symmetric sparse matrices: the upper triangle's structural nonzeros, row by row
//! (compressed rows). The matrices of a model have a few entries per row, so storing them
//! densely would make memory and every pass over them grow with the square of the model.

use crate::expr::Expr;

/// A symmetric n × n matrix holding only the upper triangle's entries (row ≤ column), each
/// standing for its mirror too. Rows are compressed: row i's entries are
/// `columns[starts[i]..starts[i + 1]]`, ascending, with their values alongside.
#[derive(Clone, Debug, PartialEq)]
pub struct SymSparse<T> {
    n: usize,
    /// Shared by every matrix mapped from this one (the evaluations at many parameter sets).
    pattern: std::sync::Arc<Pattern>,
    values: Vec<T>,
}

/// Where the entries are: row i's columns are `columns[starts[i]..starts[i + 1]]`.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Pattern {
    starts: Vec<usize>,
    columns: Vec<usize>,
}

impl<T> SymSparse<T> {
    /// The matrix of `entries` (row, column, value), in any order and either triangle; an
    /// entry below the diagonal stands for its mirror. Each position at most once.
    ///
    /// # Panics
    /// If an index is out of range or a position (or its mirror) is given twice: the
    /// derivation builds each position once, so either is a bug.
    pub fn from_entries(n: usize, entries: impl IntoIterator<Item = (usize, usize, T)>) -> Self {
        let mut upper: Vec<(usize, usize, T)> = entries
            .into_iter()
            .map(|(i, j, v)| if i <= j { (i, j, v) } else { (j, i, v) })
            .collect();
        upper.sort_unstable_by_key(|&(i, j, _)| (i, j));
        let mut starts = vec![0; n + 1];
        for (a, &(i, j, _)) in upper.iter().enumerate() {
            assert!(j < n, "entry ({i}, {j}) outside a {n} × {n} matrix");
            if a > 0 {
                let (pi, pj, _) = upper[a - 1];
                assert!((pi, pj) != (i, j), "entry ({i}, {j}) given twice");
            }
            starts[i + 1] += 1;
        }
        for i in 0..n {
            starts[i + 1] += starts[i];
        }
        let (columns, values) = upper.into_iter().map(|(_, j, v)| (j, v)).unzip();
        SymSparse {
            n,
            pattern: std::sync::Arc::new(Pattern { starts, columns }),
            values,
        }
    }

    /// The size n.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of stored entries (the upper triangle's, diagonal included).
    pub fn stored(&self) -> usize {
        self.values.len()
    }

    /// The entry at (i, j) or (j, i), if stored.
    pub fn get(&self, i: usize, j: usize) -> Option<&T> {
        self.position(i, j).map(|at| &self.values[at])
    }

    /// Where the entry at (i, j) or (j, i) is in [`SymSparse::values`], if stored: the same
    /// place in every matrix of this pattern.
    pub fn position(&self, i: usize, j: usize) -> Option<usize> {
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        let p = &*self.pattern;
        let range = p.starts[i]..p.starts[i + 1];
        let at = p.columns[range.clone()].binary_search(&j).ok()?;
        Some(range.start + at)
    }

    /// The stored entries (row ≤ column), row by row, columns ascending.
    pub fn upper(&self) -> impl Iterator<Item = (usize, usize, &T)> + '_ {
        let p = &*self.pattern;
        (0..self.n).flat_map(move |i| {
            (p.starts[i]..p.starts[i + 1]).map(move |a| (i, p.columns[a], &self.values[a]))
        })
    }

    /// The stored values, in the order of [`SymSparse::upper`].
    pub fn values(&self) -> &[T] {
        &self.values
    }

    /// The stored values, to overwrite in place (the pattern stays).
    pub fn values_mut(&mut self) -> &mut [T] {
        &mut self.values
    }

    /// Whether `other` is stored on the very same pattern (one mapped from the other, or both
    /// from a third), so that their values correspond position by position.
    pub fn shares_pattern<U>(&self, other: &SymSparse<U>) -> bool {
        std::sync::Arc::ptr_eq(&self.pattern, &other.pattern)
    }

    /// The same pattern with each value mapped.
    pub fn map<U>(&self, f: impl FnMut(&T) -> U) -> SymSparse<U> {
        SymSparse {
            n: self.n,
            pattern: std::sync::Arc::clone(&self.pattern),
            values: self.values.iter().map(f).collect(),
        }
    }

    /// The same pattern with the values given in the order of [`SymSparse::upper`].
    ///
    /// # Panics
    /// If `values` has another length than [`SymSparse::stored`].
    pub fn with_values<U>(&self, values: Vec<U>) -> SymSparse<U> {
        assert_eq!(
            values.len(),
            self.values.len(),
            "one value per stored entry"
        );
        SymSparse {
            n: self.n,
            pattern: std::sync::Arc::clone(&self.pattern),
            values,
        }
    }
}

impl<T: Clone> SymSparse<T> {
    /// The principal submatrix of the rows and columns `keep` (ascending), renumbered in
    /// that order.
    pub fn restricted(&self, keep: &[usize]) -> SymSparse<T> {
        let mut new_index = vec![usize::MAX; self.n];
        for (new, &old) in keep.iter().enumerate() {
            new_index[old] = new;
        }
        let entries = self
            .upper()
            .filter(|&(i, j, _)| new_index[i] != usize::MAX && new_index[j] != usize::MAX)
            .map(|(i, j, v)| (new_index[i], new_index[j], v.clone()));
        SymSparse::from_entries(keep.len(), entries)
    }
}

impl SymSparse<f64> {
    /// The entry at (i, j), 0 where none is stored.
    pub fn at(&self, i: usize, j: usize) -> f64 {
        self.get(i, j).copied().unwrap_or(0.0)
    }

    /// The whole matrix, row-major n × n: for small models and checks.
    pub fn to_dense(&self) -> Vec<f64> {
        let n = self.n;
        let mut dense = vec![0.0; n * n];
        for (i, j, &v) in self.upper() {
            dense[i * n + j] = v;
            dense[j * n + i] = v;
        }
        dense
    }
}

impl SymSparse<Expr> {
    /// The entry at (i, j), [`Expr::ZERO`] where none is stored.
    pub fn at(&self, i: usize, j: usize) -> Expr {
        self.get(i, j).cloned().unwrap_or(Expr::ZERO)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_are_found_from_either_triangle() {
        let m = SymSparse::from_entries(3, [(2, 0, 5.0), (0, 0, 1.0), (1, 2, 7.0)]);
        assert_eq!(m.stored(), 3);
        assert_eq!(
            (m.at(0, 2), m.at(2, 0), m.at(2, 1), m.at(1, 1)),
            (5.0, 5.0, 7.0, 0.0)
        );
        assert_eq!(
            m.upper().map(|(i, j, &v)| (i, j, v)).collect::<Vec<_>>(),
            [(0, 0, 1.0), (0, 2, 5.0), (1, 2, 7.0)]
        );
        assert_eq!(m.to_dense(), [1.0, 0.0, 5.0, 0.0, 0.0, 7.0, 5.0, 7.0, 0.0]);
        assert_eq!(m.map(|v| 2.0 * v).at(1, 2), 14.0);
    }

    #[test]
    #[should_panic(expected = "given twice")]
    fn a_position_given_twice_is_a_bug() {
        SymSparse::from_entries(2, [(0, 1, 1.0), (1, 0, 2.0)]);
    }
}
