//! Order statistics of f64 values by selection, shared by the percentiles of a kept table and
//! the windows of a large campaign: the values as integers in `f64::total_cmp`'s order, and
//! several ranks selected at once.

/// The order statistics of `values` (overwritten by their keys) at `ranks` (each below
/// `values.len()`, in any order, repeats allowed), in `f64::total_cmp`'s order: a function
/// from each of those ranks to its value.
pub(super) fn order_statistics(values: &mut [f64], ranks: &[usize]) -> impl Fn(usize) -> f64 {
    let mut wanted = ranks.to_vec();
    wanted.sort_unstable();
    wanted.dedup();
    let mut found = vec![0; wanted.len()];
    select_ranks(total_order_keys(values), &wanted, &mut found);
    move |rank| from_total_order_key(found[wanted.partition_point(|&r| r < rank)])
}

/// [`order_statistics`] leaving `values` as they were but for their order.
pub(super) fn order_statistics_reordering(
    values: &mut [f64],
    ranks: &[usize],
) -> impl Fn(usize) -> f64 {
    let value = order_statistics(values, ranks);
    // The keys' transformation is its own inverse.
    total_order_keys(values);
    value
}

/// The values as integers that order as `f64::total_cmp` orders the values (its own
/// transformation of the bits), in place: selection then compares integers.
fn total_order_keys(values: &mut [f64]) -> &mut [i64] {
    let keys = havoc_core::lanes::pulp::bytemuck::cast_slice_mut::<f64, i64>(values);
    for key in keys.iter_mut() {
        *key ^= (((*key >> 63) as u64) >> 1) as i64;
    }
    keys
}

/// The value of a key of [`total_order_keys`] (the transformation is its own inverse).
fn from_total_order_key(key: i64) -> f64 {
    f64::from_bits((key ^ ((((key >> 63) as u64) >> 1) as i64)) as u64)
}

/// The order statistics of `keys` at `ranks` (ascending, each below `keys.len()`) into
/// `found`: the middle rank selected on the whole slice, then the lower ranks in the part
/// below it and the higher ones above, so that k ranks cost about log₂ k passes, not k.
fn select_ranks(keys: &mut [i64], ranks: &[usize], found: &mut [i64]) {
    if ranks.is_empty() {
        return;
    }
    let mid = ranks.len() / 2;
    let rank = ranks[mid];
    let (below, &mut at, above) = keys.select_nth_unstable(rank);
    let lower = ranks.partition_point(|&r| r < rank);
    let upper = ranks.partition_point(|&r| r <= rank);
    found[lower..upper].fill(at);
    select_ranks(below, &ranks[..lower], &mut found[..lower]);
    let shifted: Vec<usize> = ranks[upper..].iter().map(|&r| r - rank - 1).collect();
    select_ranks(above, &shifted, &mut found[upper..]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Order statistics at several ranks at once are those of the sorted values (negative
    /// values, −0 and +0, ties, repeated and extreme ranks).
    #[test]
    fn several_ranks_are_selected_as_sorting_gives_them() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        for n in [1usize, 2, 3, 10, 1_000] {
            let values: Vec<f64> = (0..n)
                .map(|i| match i % 7 {
                    0 => -0.0,
                    1 => 0.0,
                    2 => (rng.gen_range(-5.0f64..5.0)).round(),
                    _ => rng.gen_range(-1e3..1e3),
                })
                .collect();
            let mut sorted = values.clone();
            sorted.sort_by(f64::total_cmp);
            let mut ranks: Vec<usize> = vec![0, n / 3, n / 3, n / 2, n - 1, n - 1, (n * 9) / 10];
            ranks.iter_mut().for_each(|r| *r = (*r).min(n - 1));
            ranks.sort_unstable();
            let mut column = values.clone();
            let value = order_statistics(&mut column, &ranks);
            for &r in &ranks {
                assert_eq!(value(r).to_bits(), sorted[r].to_bits(), "n {n}, rank {r}");
            }
        }
    }
}
