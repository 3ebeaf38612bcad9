//! Exact percentiles of a large campaign without keeping every sample: a pilot of the first
//! samples fixes, for each column and percentile, a window of values wide enough (six
//! standard deviations of the percentile's rank, and more) that the whole campaign's order
//! statistics fall inside it; every later value is then counted if below the window and
//! kept if inside, so the percentile is selected among the kept values at its rank less the
//! count below — the same order statistics, hence the same numbers, as selecting among all
//! the values. The windows narrow between stretches of the campaign as the values seen
//! place the percentiles more closely ([`Tally::narrow`]). A million samples of six outputs at
//! 181 frequencies hold the pilot's 43 MB (freed once tallied) and the kept values this way
//! (the benchmark's process peaks at 0.19 GB) instead of 8.7 GB.

use std::cmp::Ordering;

use super::{order, PERCENTILES};

/// The pilot's size: the first samples, kept whole, that place the windows. Small, since the
/// windows narrow as the campaign goes on: every pilot value is a |T| formed (`hypot`) and
/// kept, where later samples form it only near a window. Counting the values a campaign
/// forms |T| of (the pilot's, and each stretch's share of its windows), a million samples
/// form 30 per cent fewer with a pilot of 5,000 and stretches that double (see
/// [`STRETCH_GROWTH`]) than with 20,000 and stretches that triple (measured with the stability
/// check of K alone beside it, alternated runs of a compiled campaign: 3.3-3.8 s became
/// 3.0-3.3 s, peak RSS 237 -> 189 MB).
pub(super) const PILOT: usize = 5_000;

/// Each stretch of a windowed campaign ends at this many times where it starts: the windows
/// are narrowed this often (more often, each narrowing re-ranks the kept values again).
const STRETCH_GROWTH: usize = 2;

/// Campaigns of at least this many samples keep windows only: below, keeping everything
/// costs little more than a pilot and its first stretches.
pub(super) const WINDOWED_FROM: usize = 200_000;

/// Pilot rows a worker tallies at a time.
pub(super) const STREAM_CHUNK: usize = 4096;

/// The pilot's size for a campaign of `samples`, or None if it keeps every sample.
pub(super) fn pilot_size(samples: usize) -> Option<usize> {
    (samples >= WINDOWED_FROM).then_some(PILOT)
}

/// How many values a campaign keeps at once (for a memory check before it runs): every value
/// below 200,000 samples, else the most of the pilot's table beside its tally and of
/// what the windows hold in each stretch (the share of the windows placed from the values
/// before it, of every value up to its end).
pub fn kept_values(samples: usize, row: usize) -> f64 {
    match pilot_size(samples) {
        None => samples as f64 * row as f64,
        Some(pilot) => {
            // The three windows' share of n values: 2·(6σ of the rank + 3) each, σ² = n p (1 − p).
            let share = |n: usize| -> f64 {
                let n = n as f64;
                PERCENTILES
                    .iter()
                    .map(|p| {
                        let q = p / 100.0;
                        2.0 * (6.0 * (n * q * (1.0 - q)).sqrt() + 3.0) / n
                    })
                    .sum()
            };
            let most = phases(pilot, samples)
                .iter()
                .map(|phase| share(phase.start) * phase.end as f64)
                .fold(pilot as f64 * (1.0 + share(pilot)), f64::max);
            most * row as f64
        }
    }
}

/// Each column's window per percentile: the inclusive range (in `f64::total_cmp` order) of
/// the values kept.
pub(super) struct Windows {
    bounds: Vec<[(f64, f64); 3]>,
    /// Bounds of |z|² in single precision, rounded outwards from the squared bounds widened by
    /// [`SQUARE_SLACK`], in groups of [`GROUP`] columns: |z|² below a low bound (above a high
    /// one) puts |z| below (above) the window for certain, without computing |z|. Single
    /// precision halves what a sample's pass reads; rounding outwards only widens the band
    /// that gets a closer look.
    squared: Vec<GroupBounds>,
    /// The share of a column's values each percentile's window is expected to keep: its
    /// width in ranks among the values it was placed by.
    share: [f64; 3],
}

/// Columns a group of the tally's pass holds: one SIMD register of single-precision bounds
/// (AVX2; two groups an AVX-512 register).
const GROUP: usize = 8;

/// A group's squared bounds, `[k][column]` for the low bounds of windows k = 0, 1, 2 and
/// `[3 + k][column]` for the high ones: one stream through memory for the whole pass, where
/// a list per bound was six (measured no faster or slower, beyond the noise, in alternated
/// runs; a second pass over a sample with its bounds in L1 cost nearly as much as the first,
/// so the pass is bound by its instructions, not by what it reads).
type GroupBounds = [[f32; GROUP]; 6];

/// A group's counts below the windows, `[k][column]`.
type GroupCounts = [[u8; GROUP]; 3];

/// The relative error |z|² = re² + im² may have against the square of |z| as `hypot` rounds
/// it (a few units in the last place), with a wide margin.
const SQUARE_SLACK: f64 = 1e-12;

/// |z|² within which the square cannot have underflowed (nor been subnormal).
const SQUARE_FLOOR: f64 = 1e-280;

/// The largest `f32` at or below `x` (−∞ below the range).
fn f32_at_or_below(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x {
        f.next_down()
    } else {
        f
    }
}

/// The smallest `f32` at or above `x` (+∞ above the range).
fn f32_at_or_above(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x {
        f.next_up()
    } else {
        f
    }
}

impl Windows {
    /// The windows from a pilot's rows (`row` values a sample; NaN values, of unstable
    /// samples, left out).
    pub(super) fn from_pilot(table: &[f64], row: usize) -> Windows {
        let samples = table.len() / row;
        Windows::from_bounds(super::per_column(table, row, bounds_of), samples)
    }

    /// The windows of the given bounds, a column's three at a time, placed by `samples` rows.
    fn from_bounds(bounds: Vec<[(f64, f64); 3]>, samples: usize) -> Windows {
        let share = match samples {
            0 => [1.0; 3],
            n => window_ranks(n).map(|[lo, hi]| (hi + 1 - lo) as f64 / n as f64),
        };
        // Columns past the row (a last group's) compare false with everything: NaN bounds.
        let mut squared = vec![[[f32::NAN; GROUP]; 6]; bounds.len().div_ceil(GROUP)];
        for (c, b) in bounds.iter().enumerate() {
            let group = &mut squared[c / GROUP];
            for (k, &(lo, hi)) in b.iter().enumerate() {
                group[k][c % GROUP] = if lo > 0.0 {
                    f32_at_or_below(lo * lo * (1.0 - SQUARE_SLACK))
                } else {
                    f32::NEG_INFINITY
                };
                group[3 + k][c % GROUP] = f32_at_or_above(hi * hi * (1.0 + SQUARE_SLACK));
            }
        }
        Windows {
            bounds,
            squared,
            share,
        }
    }

    /// Column c's squared bounds of window k.
    fn squared(&self, c: usize, k: usize) -> (f32, f32) {
        let group = &self.squared[c / GROUP];
        (group[k][c % GROUP], group[3 + k][c % GROUP])
    }
}

/// The windows of one pilot column: around each percentile's rank, `margin` order statistics
/// either side and one more above (the next statistic that interpolation reads); `column`, a
/// scratch copy, is overwritten.
fn bounds_of(column: &mut [f64]) -> [(f64, f64); 3] {
    let n = column.len();
    if n == 0 {
        // Nothing to place a window by: an empty window, so every rank falls outside it
        // and the campaign keeps everything.
        return [(f64::INFINITY, f64::NEG_INFINITY); 3];
    }
    let ranks = window_ranks(n);
    let wanted: Vec<usize> = ranks.iter().flatten().copied().collect();
    let value = order::order_statistics(column, &wanted);
    ranks.map(|[lo, hi]| (value(lo), value(hi)))
}

/// The ranks among `n` values (n > 0) of each percentile's window: six standard deviations
/// of the percentile's rank and two more either side of it, and one more above.
///
/// A later percentile of more values lies within that many of the `n` values' order
/// statistics but for a chance of about 2·10⁻⁹ a window: the rank of a percentile among the
/// first `n` of the samples has a standard deviation of at most √(n p (1 − p)).
fn window_ranks(n: usize) -> [[usize; 2]; 3] {
    PERCENTILES.map(|p| {
        let q = p / 100.0;
        let rank = q * (n - 1) as f64;
        let margin = (6.0 * (n as f64 * q * (1.0 - q)).sqrt()).ceil() as usize + 2;
        let lo_rank = (rank.floor() as usize).saturating_sub(margin);
        let hi_rank = (rank.ceil() as usize + 1 + margin).min(n - 1);
        [lo_rank, hi_rank]
    })
}

/// The stretches of a windowed campaign after its pilot of `pilot` samples: each ending at
/// [`STRETCH_GROWTH`] times where it starts, the windows narrowed between them (see
/// [`Tally::narrow`]), the last ending at `samples`.
pub(super) fn phases(pilot: usize, samples: usize) -> Vec<std::ops::Range<usize>> {
    let mut phases = Vec::new();
    let mut start = pilot;
    while start < samples {
        let end = start
            .saturating_mul(STRETCH_GROWTH)
            .min(samples)
            .max(start + 1);
        phases.push(start..end);
        start = end;
    }
    phases
}

/// The branch-free pass of [`Tally::add_magnitudes`] over one group of columns: |z|²,
/// counted below each window where it is surely below it, and the column marked where it
/// needs a closer look (|z|² near a window, not finite, or so small it may have underflowed).
#[inline(always)]
fn mark_and_count_group(
    values: &[num_complex::Complex64; GROUP],
    bounds: &GroupBounds,
    below: &mut GroupCounts,
    near: &mut [u8; GROUP],
) {
    for c in 0..GROUP {
        let z = values[c];
        let s = z.re * z.re + z.im * z.im;
        // Not finite, or small enough to have underflowed: NaN, which no compare below
        // counts, and left to the closer look whole.
        let plain = s < f64::INFINITY && s > SQUARE_FLOOR;
        // Compared in single precision, as the bounds are: rounding is monotone, so a
        // rounded square below a bound (an f32 itself) is from a square below it, and one
        // above from a square above it; one equal to a bound is looked at closer.
        let s = if plain { s as f32 } else { f32::NAN };
        let mut inside = false;
        for k in 0..3 {
            let (lo, hi) = (bounds[k][c], bounds[3 + k][c]);
            below[k][c] += u8::from(s < lo);
            inside |= (s >= lo) & (s <= hi);
        }
        near[c] = u8::from(inside | !plain);
    }
}

/// Counts below and values inside the windows, per column and percentile.
///
/// A sample's pass reads its values, the windows' single-precision bounds and the counts
/// below them once each, and writes the counts: 8-bit counts (a quarter of the traffic of
/// 32-bit ones, folded into 64-bit totals every 255 rows, before they could overflow), and no
/// count of valid values per column — a column's valid values are the rows added less its
/// NaN values, which are rare and counted apart.
pub(super) struct Tally {
    /// Rows added.
    rows: u64,
    /// NaN values (unstable samples are not added at all), per column.
    invalid: Vec<u64>,
    /// Values below each window since the last fold into `below_total`, in groups of
    /// columns as [`Windows`]' squared bounds.
    below: Vec<GroupCounts>,
    /// Rows added since `below` was last folded into `below_total`.
    pending: u8,
    /// Values below each window before the last fold.
    below_total: Vec<u64>,
    /// The values inside each window, `[c * 3 + k]`.
    kept: Vec<Vec<f64>>,
    /// Which of one sample's values need a closer look, a scratch row.
    near: Vec<u8>,
}

impl Tally {
    /// An empty tally of `row` columns.
    pub(super) fn new(row: usize) -> Tally {
        Tally {
            rows: 0,
            invalid: vec![0; row],
            below: vec![[[0; GROUP]; 3]; row.div_ceil(GROUP)],
            pending: 0,
            below_total: vec![0; row * 3],
            kept: (0..row * 3).map(|_| Vec::new()).collect(),
            near: Vec::new(),
        }
    }

    /// An empty tally of the columns of `windows`, its kept values' vectors reserved for what
    /// the windows can be expected to keep of `samples` rows (and a quarter more), so that
    /// they are not grown and copied as they fill.
    pub(super) fn reserved(windows: &Windows, samples: usize) -> Tally {
        let mut tally = Tally::new(windows.bounds.len());
        let capacity = windows
            .share
            .map(|share| (1.25 * share * samples as f64).ceil() as usize + 8);
        for (w, kept) in tally.kept.iter_mut().enumerate() {
            kept.reserve_exact(capacity[w % 3]);
        }
        tally
    }

    /// Starts a row: the counts of the rows before it are folded into the totals if another
    /// row could overflow them.
    fn start_row(&mut self) {
        if self.pending == u8::MAX {
            self.fold();
        }
        self.pending += 1;
        self.rows += 1;
    }

    /// Folds the 8-bit counts into the totals.
    fn fold(&mut self) {
        let row = self.invalid.len();
        for c in 0..row {
            for k in 0..3 {
                let count = &mut self.below[c / GROUP][k][c % GROUP];
                self.below_total[k * row + c] += u64::from(std::mem::take(count));
            }
        }
        self.pending = 0;
    }

    /// Adds one sample's whole row.
    pub(super) fn add(&mut self, windows: &Windows, values: &[f64]) {
        self.start_row();
        self.add_rest(windows, 0, values);
    }

    /// Adds the values of the columns from `first` to the row [`Tally::add_magnitudes`]
    /// started.
    pub(super) fn add_rest(&mut self, windows: &Windows, first: usize, values: &[f64]) {
        for (c, &v) in (first..).zip(values) {
            if v.is_nan() {
                self.invalid[c] += 1;
                continue;
            }
            // As `place`, but the count below without a branch (below the median's window is
            // a coin toss); a branch only for the few values inside.
            for (k, &(lo, hi)) in windows.bounds[c].iter().enumerate() {
                let below = v.total_cmp(&lo) == Ordering::Less;
                self.below[c / GROUP][k][c % GROUP] += u8::from(below);
                if !below & (v.total_cmp(&hi) != Ordering::Greater) {
                    self.kept[c * 3 + k].push(v);
                }
            }
        }
    }

    /// Starts a sample's row with the magnitudes |z| of its columns from 0 (the rest, if
    /// any, follow by [`Tally::add_rest`]): |z| is formed (as `hypot`, the value a kept row
    /// holds) only where |z|² may be near a window.
    ///
    /// One pass column after column without a branch (so the compiler keeps several columns
    /// in one SIMD register, and whether a value is below the median's window — a coin toss —
    /// is not a branch mispredicted half the time): |z|², counted below each window where it
    /// is surely below it, and the column marked where it needs a closer look (|z|² near a
    /// window, not finite, or so small it may have underflowed). The marked columns (by the
    /// windows' shares, some 3 in 100 over a million samples) are then settled one by one.
    pub(super) fn add_magnitudes(&mut self, windows: &Windows, values: &[num_complex::Complex64]) {
        self.start_row();
        // Compiled for the widest SIMD unit the CPU has, as the batched solvers.
        havoc_core::lanes::dispatch(
            #[inline(always)]
            || self.mark_and_count(windows, values),
        );
        self.look_closer(windows, values);
    }

    /// The branch-free pass of [`Tally::add_magnitudes`], on the instruction set it is
    /// inlined into.
    #[inline(always)]
    fn mark_and_count(&mut self, windows: &Windows, values: &[num_complex::Complex64]) {
        let count = values.len();
        let groups = count.div_ceil(GROUP);
        self.near.resize(groups * GROUP, 0);
        let zero = num_complex::Complex64::new(0.0, 0.0);
        for (((z, bounds), below), near) in values
            .chunks(GROUP)
            .zip(&windows.squared)
            .zip(&mut self.below)
            .zip(self.near.chunks_exact_mut(GROUP))
        {
            let near: &mut [u8; GROUP] = near.try_into().expect("a group of marks");
            match <&[num_complex::Complex64; GROUP]>::try_from(z) {
                Ok(z) => mark_and_count_group(z, bounds, below, near),
                Err(_) => {
                    // The last, short group: zeros after the values are not counted (their
                    // square is below the floor), and their marks are cleared below.
                    let mut padded = [zero; GROUP];
                    padded[..z.len()].copy_from_slice(z);
                    mark_and_count_group(&padded, bounds, below, near);
                }
            }
        }
        self.near[count..].fill(0);
    }

    /// Settles the columns [`Tally::mark_and_count`] marked, by |z| itself.
    fn look_closer(&mut self, windows: &Windows, values: &[num_complex::Complex64]) {
        let near = std::mem::take(&mut self.near);
        // Eight marks (0 or 1) a word: most words are all zero and skipped at once.
        let words = near.chunks_exact(8);
        let tail = words.remainder();
        let mut last = [0u8; 8];
        last[..tail.len()].copy_from_slice(tail);
        let words = words
            .map(|w| u64::from_le_bytes(w.try_into().expect("eight marks")))
            .chain([u64::from_le_bytes(last)]);
        for (word, mut bits) in words.enumerate() {
            while bits != 0 {
                let c = word * 8 + bits.trailing_zeros() as usize / 8;
                bits &= bits - 1;
                let z = values[c];
                let square = z.re * z.re + z.im * z.im;
                let v = z.norm();
                if !(square < f64::INFINITY && square > SQUARE_FLOOR) {
                    // Neither counted nor placed yet: the value as `hypot` gives it decides.
                    self.add_one(windows, c, v);
                    continue;
                }
                // The same single-precision test as the pass that marked it.
                let square = square as f32;
                for (k, &window) in windows.bounds[c].iter().enumerate() {
                    let (lo2, hi2) = windows.squared(c, k);
                    // Counted already if surely below; otherwise decided by |z| itself.
                    if square < lo2 || square > hi2 {
                        continue;
                    }
                    self.place(c, k, window, v);
                }
            }
        }
        self.near = near;
    }

    /// Counts `v` below window k of column c, or keeps it if inside the window (its bounds).
    fn place(&mut self, c: usize, k: usize, (lo, hi): (f64, f64), v: f64) {
        if v.total_cmp(&lo) == Ordering::Less {
            self.below[c / GROUP][k][c % GROUP] += 1;
        } else if v.total_cmp(&hi) != Ordering::Greater {
            self.kept[c * 3 + k].push(v);
        }
    }

    /// Adds value `v` of column c to the current row.
    fn add_one(&mut self, windows: &Windows, c: usize, v: f64) {
        if v.is_nan() {
            self.invalid[c] += 1;
            return;
        }
        for (k, &window) in windows.bounds[c].iter().enumerate() {
            self.place(c, k, window, v);
        }
    }

    /// Column c's values that are not NaN.
    fn valid(&self, c: usize) -> u64 {
        self.rows - self.invalid[c]
    }

    /// Values below window k of column c.
    fn below(&self, c: usize, k: usize) -> u64 {
        let i = k * self.invalid.len() + c;
        self.below_total[i] + u64::from(self.below[c / GROUP][k][c % GROUP])
    }

    /// Narrower windows from the values this tally holds (every sample's so far), and the
    /// tally re-counted in them: each window shrinks to [`window_ranks`] of the values seen,
    /// within its old bounds. Exact as the first windows are: a value below a window is
    /// counted, one above dropped, one inside kept, and a percentile that falls outside is
    /// found when the percentiles are read.
    pub(super) fn narrow(&mut self, windows: &Windows) -> Windows {
        use rayon::prelude::*;
        self.fold();
        let row = self.invalid.len();
        let valid: Vec<u64> = (0..row).map(|c| self.valid(c)).collect();
        let below: Vec<[u64; 3]> = (0..row)
            .map(|c| [0, 1, 2].map(|k| self.below(c, k)))
            .collect();
        // Per column: the new bounds and how many kept values fell below them.
        type Narrowed = ([(f64, f64); 3], [u64; 3]);
        let narrowed: Vec<Narrowed> = self
            .kept
            .par_chunks_mut(3)
            .zip(&windows.bounds)
            .zip(valid.par_iter().zip(&below))
            .map(|((kept, &old), (&n, below))| {
                let mut bounds = old;
                let mut newly_below = [0; 3];
                if n == 0 {
                    return (bounds, newly_below);
                }
                let ranks = window_ranks(n as usize);
                for k in 0..3 {
                    let kept = &mut kept[k];
                    let at = |rank: usize| {
                        rank.checked_sub(below[k] as usize)
                            .filter(|&j| j < kept.len())
                    };
                    let [lo_rank, hi_rank] = ranks[k];
                    let (lo, hi) = (at(lo_rank), at(hi_rank));
                    let wanted: Vec<usize> = [lo, hi].into_iter().flatten().collect();
                    let value = order::order_statistics_reordering(kept, &wanted);
                    // A rank outside the old window leaves that bound where it was.
                    let (lo, hi) = (lo.map_or(old[k].0, &value), hi.map_or(old[k].1, &value));
                    let mut fell_below = 0;
                    kept.retain(|v| match (v.total_cmp(&lo), v.total_cmp(&hi)) {
                        (Ordering::Less, _) => {
                            fell_below += 1;
                            false
                        }
                        (_, Ordering::Greater) => false,
                        _ => true,
                    });
                    newly_below[k] = fell_below;
                    bounds[k] = (lo, hi);
                }
                (bounds, newly_below)
            })
            .collect();
        let mut bounds = Vec::with_capacity(row);
        for (c, (b, newly_below)) in narrowed.into_iter().enumerate() {
            for (k, n) in newly_below.into_iter().enumerate() {
                self.below_total[k * row + c] += n;
            }
            bounds.push(b);
        }
        Windows::from_bounds(bounds, self.rows as usize)
    }

    /// Tallies (of the same windows, at least one) as one: each window's kept values moved
    /// once into the largest of its vectors, grown to its total at once — where merging them
    /// in pairs would grow and copy them again at every level (measured: a Monte Carlo spent
    /// 6 % of its time growing vectors in pairwise merges).
    pub(super) fn merge_all(mut tallies: Vec<Tally>) -> Tally {
        for tally in &mut tallies {
            tally.fold();
        }
        let mut merged = tallies.pop().expect("a tally to merge into");
        for tally in &tallies {
            merged.rows += tally.rows;
            for (a, b) in merged.invalid.iter_mut().zip(&tally.invalid) {
                *a += b;
            }
            for (a, b) in merged.below_total.iter_mut().zip(&tally.below_total) {
                *a += b;
            }
        }
        for (w, kept) in merged.kept.iter_mut().enumerate() {
            let mut parts: Vec<&mut Vec<f64>> =
                tallies.iter_mut().map(|t| &mut t.kept[w]).collect();
            let total = kept.len() + parts.iter().map(|p| p.len()).sum::<usize>();
            if let Some(largest) = parts.iter_mut().max_by_key(|p| p.len()) {
                if largest.len() > kept.len() {
                    std::mem::swap(*largest, kept);
                }
            }
            kept.reserve_exact(total - kept.len());
            for part in parts {
                kept.append(part);
            }
        }
        merged
    }

    /// Each column's percentiles as [`super::percentile`] gives them on all its values, or
    /// None if an order statistic they need is outside its window.
    pub(super) fn percentiles(mut self) -> Option<Vec<[f64; 3]>> {
        let row = self.invalid.len();
        (0..row)
            .map(|c| {
                let n = self.valid(c) as usize;
                if n == 0 {
                    return Some([f64::NAN; 3]);
                }
                let mut out = [0.0; 3];
                for (k, &p) in PERCENTILES.iter().enumerate() {
                    let (i, frac) = super::rank_of(p, n);
                    let below = self.below(c, k) as usize;
                    let kept = &mut self.kept[c * 3 + k];
                    // The rank among the kept values, and the next one if it is read too.
                    let j = i.checked_sub(below)?;
                    let last = j + usize::from(frac.is_some());
                    if last >= kept.len() {
                        return None;
                    }
                    let value = order::order_statistics(kept, &[j, last]);
                    out[k] = match frac {
                        Some(frac) => value(j) + frac * (value(last) - value(j)),
                        None => value(j),
                    };
                }
                Some(out)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// `samples` rows of four columns — continuous values, values with ties, a constant, and
    /// continuous again — NaN in the rows `unstable` picks.
    fn test_table(seed: u64, samples: usize, unstable: impl Fn(usize) -> bool) -> Vec<f64> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..samples)
            .flat_map(|i| {
                let x: f64 = rng.gen_range(0.0..1.0);
                let y: f64 = rng.gen_range(0.0..1.0);
                [x * x, (y * 20.0).round(), 2.5, x.exp()].map(|v| {
                    if unstable(i) {
                        f64::NAN
                    } else {
                        v
                    }
                })
            })
            .collect()
    }

    /// Windows placed by a pilot of 400 rows give every column's percentiles of all 20,000
    /// rows exactly (continuous values, values with ties, a constant column, NaN rows), and a
    /// pilot that misplaces them says so instead of answering.
    #[test]
    fn tallied_percentiles_are_the_exact_ones() {
        let (samples, row) = (20_000, 4);
        let table = test_table(11, samples, |i| i % 97 == 5);
        let windows = Windows::from_pilot(&table[..400 * row], row);
        let mut tally = Tally::new(row);
        for values in table.chunks_exact(row) {
            tally.add(&windows, values);
        }
        let got = tally
            .percentiles()
            .expect("the windows hold the percentiles");
        for (c, got) in got.iter().enumerate() {
            let mut column: Vec<f64> = table
                .chunks_exact(row)
                .map(|v| v[c])
                .filter(|v| !v.is_nan())
                .collect();
            assert_eq!(*got, super::super::percentiles(&mut column), "column {c}");
        }
        // A pilot of the smallest values only: the median is far above its window.
        let mut sorted: Vec<f64> = table
            .chunks_exact(row)
            .map(|v| v[0])
            .filter(|v| !v.is_nan())
            .collect();
        sorted.sort_by(f64::total_cmp);
        let low: Vec<f64> = sorted[..400].to_vec();
        let windows = Windows::from_pilot(&low, 1);
        let mut tally = Tally::new(1);
        for &v in &sorted {
            tally.add(&windows, &[v]);
        }
        assert!(tally.percentiles().is_none());
    }

    /// Windows narrowed twice along the way (after 1,200 and 3,600 of 20,000 rows, pilot of
    /// 400) still give every column's exact percentiles, keep less than half the values the
    /// pilot's windows alone keep of a continuous column, and lie within them.
    #[test]
    fn narrowed_windows_give_the_exact_percentiles() {
        let (samples, row) = (20_000, 4);
        let table = test_table(13, samples, |i| i % 89 == 3);
        let first = Windows::from_pilot(&table[..400 * row], row);
        let run = |narrow_at: &[usize]| {
            let mut windows = Windows::from_pilot(&table[..400 * row], row);
            let mut tally = Tally::new(row);
            for (i, values) in table.chunks_exact(row).enumerate() {
                if narrow_at.contains(&i) {
                    windows = tally.narrow(&windows);
                }
                tally.add(&windows, values);
            }
            // The continuous columns' kept values (ties keep whole groups either way).
            let kept: usize = [0, 3]
                .iter()
                .flat_map(|&c| &tally.kept[c * 3..c * 3 + 3])
                .map(Vec::len)
                .sum();
            (tally.percentiles(), kept, windows)
        };
        let (wide, kept_wide, _) = run(&[]);
        let (narrow, kept_narrow, windows) = run(&[1200, 3600]);
        assert_eq!(wide, narrow);
        let got = narrow.expect("the windows hold the percentiles");
        for (c, got) in got.iter().enumerate() {
            let mut column: Vec<f64> = table
                .chunks_exact(row)
                .map(|v| v[c])
                .filter(|v| !v.is_nan())
                .collect();
            assert_eq!(*got, super::super::percentiles(&mut column), "column {c}");
        }
        assert!(kept_narrow * 2 < kept_wide, "{kept_narrow} of {kept_wide}");
        for (narrowed, pilot) in windows.bounds.iter().zip(&first.bounds) {
            for (&(lo, hi), &(plo, phi)) in narrowed.iter().zip(pilot) {
                assert!(
                    lo >= plo && hi <= phi && lo <= hi,
                    "{lo} {hi} in {plo} {phi}"
                );
            }
        }
    }

    /// The tally of complex values by |z|² (columns compared side by side, a closer look only
    /// near a window) equals the tally of their magnitudes one by one: continuous values,
    /// ties, a constant column, values exactly on the windows' bounds, zeros, subnormal and
    /// huge parts whose square under- or overflows, infinities and NaN.
    #[test]
    fn complex_tallies_equal_the_magnitudes_tallies() {
        use num_complex::Complex64;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let (samples, row) = (20_000, 7);
        let table: Vec<Complex64> = (0..samples)
            .flat_map(|i| {
                let x: f64 = rng.gen_range(0.0..1.0);
                let angle: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
                let polar = |r: f64| Complex64::from_polar(r, angle);
                let odd = match i % 50 {
                    0 => Complex64::new(f64::NAN, 0.0),
                    1 => Complex64::new(f64::INFINITY, 1.0),
                    2 => Complex64::new(1e-300, 1e-310),
                    3 => Complex64::new(1e200, -1e200),
                    4 => Complex64::new(0.0, 0.0),
                    _ => polar(x),
                };
                [
                    polar(x * x),
                    polar((x * 20.0).round()),
                    Complex64::new(2.5, 0.0),
                    polar(x.exp()),
                    odd,
                    Complex64::new(0.0, x * 1e-150),
                    Complex64::new(x * 1e160, 1e160),
                ]
            })
            .collect();
        let magnitudes: Vec<f64> = table.iter().map(|z| z.norm()).collect();
        let windows = Windows::from_pilot(&magnitudes[..400 * row], row);
        let mut by_square = Tally::new(row);
        let mut by_magnitude = Tally::new(row);
        for (values, norms) in table.chunks_exact(row).zip(magnitudes.chunks_exact(row)) {
            by_square.add_magnitudes(&windows, values);
            by_magnitude.add(&windows, norms);
        }
        // Values exactly on every bound, too.
        for b in &windows.bounds {
            for &(lo, hi) in b {
                for v in [lo, hi] {
                    let values = vec![Complex64::new(v, 0.0); row];
                    by_square.add_magnitudes(&windows, &values);
                    by_magnitude.add(&windows, &vec![v; row]);
                }
            }
        }
        for c in 0..row {
            assert_eq!(by_square.valid(c), by_magnitude.valid(c), "column {c}");
            for k in 0..3 {
                assert_eq!(
                    by_square.below(c, k),
                    by_magnitude.below(c, k),
                    "column {c}"
                );
            }
        }
        assert_eq!(by_square.kept, by_magnitude.kept);
    }
}
