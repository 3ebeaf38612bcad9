//! Population uncertainty by Monte Carlo: parameters drawn from distributions,
//! percentile bands (5/50/95 %) of each output's |T| and of band RMS values.
//!
//! Sample i draws from its own ChaCha stream seeded by (seed, i), so results
//! are the same bit for bit whatever the number of threads.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, Uniform};
use rayon::prelude::*;

use havoc_core::FrequencyResponse;
use havoc_model::tape::EquationsTape;
use havoc_model::Equations;
use num_complex::Complex64;

mod order;
mod windows;

pub use windows::kept_values;

use crate::solve::family::{Family, Interpreted, SetWorker};
use crate::sweep::{band_rms, Grid, GridError};
use havoc_core::SolveError;

/// A parameter's distribution (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dist {
    /// Normal with mean and standard deviation, truncated to the parameter's
    /// support (see [`Varied::support`]).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
    },
    /// Uniform on [lo, hi].
    Uniform {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
}

/// One varied parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Varied {
    /// Parameter index.
    pub param: usize,
    /// Its distribution.
    pub dist: Dist,
    /// Where a draw may fall (SI, inclusive): the parameter's declared
    /// range, and not below zero for a quantity that cannot be negative
    /// (stiffness, mass, ...). Draws outside are drawn again.
    pub support: (f64, f64),
}

/// The percentile bands.
#[derive(Clone, Debug, PartialEq)]
pub struct Bands {
    /// Frequencies (Hz).
    pub freqs: Vec<f64>,
    /// `[percentile][freq][output]` for the 5th, 50th and 95th percentiles of |T|.
    pub magnitude: [Vec<Vec<f64>>; 3],
    /// Band RMS percentiles `[percentile][output]`, if a band was given.
    pub rms: Option<[Vec<f64>; 3]>,
    /// Number of samples.
    pub samples: usize,
    /// Draws rejected because the sampled parameter set was not a valid
    /// model (a derived value out of its domain) and drawn again.
    pub redrawn: usize,
    /// Samples at which the model is unstable (a preload buckles it): they have no steady
    /// state, so they are left out of every percentile.
    pub unstable: usize,
    /// The first unstable sample (by index) and its parameter values (SI, every parameter).
    pub first_unstable: Option<(usize, Vec<f64>)>,
}

/// A Monte Carlo that cannot be run to its end.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MonteCarloError {
    /// No samples asked for.
    #[error("a Monte Carlo needs at least one sample")]
    NoSamples,
    /// The model has no output.
    #[error("the model declares no output, so there are no bands to draw")]
    NoOutputs,
    /// The band RMS grid.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// A distribution that cannot be sampled (a normal with a negative spread, say).
    #[error("{0}")]
    Distribution(String),
    /// A distribution whose draws almost all fall outside the parameter's allowed values.
    #[error("a distribution puts almost all of its mass outside the parameter's allowed values")]
    OutsideSupport,
    /// 1,000 draws in a row gave sets that are not a valid model.
    #[error("sample {sample}: 1000 draws in a row gave parameter sets that are not a valid model")]
    NoValidDraw {
        /// The sample.
        sample: usize,
    },
    /// A sample's response could not be solved.
    #[error("sample {sample}: {error}")]
    Solve {
        /// The sample.
        sample: usize,
        /// Why.
        error: SolveError,
    },
    /// The model is unstable at every sample.
    #[error("the model is unstable at every one of the {samples} samples (a preload larger than the stiffness can carry), so there is no steady state to draw bands of")]
    AllUnstable {
        /// How many samples were drawn.
        samples: usize,
    },
}

/// The percentiles the bands report.
pub const PERCENTILES: [f64; 3] = [5.0, 50.0, 95.0];

/// Percentile of sorted values by linear interpolation between order statistics.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    let pos = p / 100.0 * (sorted.len() - 1) as f64;
    let (i, frac) = (pos.floor() as usize, pos - pos.floor());
    if i + 1 >= sorted.len() || frac == 0.0 {
        sorted[i.min(sorted.len() - 1)]
    } else {
        sorted[i] + frac * (sorted[i + 1] - sorted[i])
    }
}

/// Where percentile `p` of `n` values lies among their order statistics: its rank and, if
/// it is interpolated towards the next one, the weight of that one (as [`percentile`]).
fn rank_of(p: f64, n: usize) -> (usize, Option<f64>) {
    let pos = p / 100.0 * (n - 1) as f64;
    let (i, frac) = (pos.floor() as usize, pos - pos.floor());
    (i, (frac != 0.0 && i + 1 < n).then_some(frac))
}

/// The 5th, 50th and 95th percentiles of `values` (overwritten: a scratch copy), as
/// [`percentile`] gives them on the sorted values: by selection, O(n), of the order
/// statistics the interpolation reads.
fn percentiles(values: &mut [f64]) -> [f64; 3] {
    // No value to rank (every sample left out): no percentile either.
    if values.is_empty() {
        return [f64::NAN; 3];
    }
    let positions = PERCENTILES.map(|p| rank_of(p, values.len()));
    let ranks: Vec<usize> = positions
        .iter()
        .flat_map(|&(i, frac)| [Some(i), frac.map(|_| i + 1)])
        .flatten()
        .collect();
    let value = order::order_statistics(values, &ranks);
    positions.map(|(i, frac)| match frac {
        Some(frac) => value(i) + frac * (value(i + 1) - value(i)),
        None => value(i),
    })
}

/// Sample `i`'s outputs at `omegas`, output-minor, in the front of `buffer`.
fn solve_grid<'b, R: FrequencyResponse>(
    s: &mut R,
    omegas: &[f64],
    buffer: &'b mut [Complex64],
    i: usize,
) -> Result<&'b [Complex64], MonteCarloError> {
    let values = &mut buffer[..omegas.len() * s.n_outputs()];
    s.outputs_batched(omegas, values)
        .map_err(|error| MonteCarloError::Solve { sample: i, error })?;
    Ok(values)
}

/// Per-thread buffers of a campaign, and the response of its last sample (`R`), renewed at
/// the next.
struct Scratch<R> {
    /// The samples' equations, stability checks and responses.
    sets: SetWorker<R>,
    /// One sample's outputs over a grid, output-minor.
    batched: Vec<Complex64>,
    /// One output's |T| over the band-RMS frequencies.
    band: Vec<f64>,
    /// Each output's band RMS.
    rms: Vec<f64>,
    redrawn: usize,
}

impl<R> Scratch<R> {
    fn new(sets: SetWorker<R>, values: usize, band_points: usize, outputs: usize) -> Scratch<R> {
        Scratch {
            sets,
            batched: vec![Complex64::new(0.0, 0.0); values],
            band: vec![0.0; band_points],
            rms: vec![0.0; outputs],
            redrawn: 0,
        }
    }
}

/// Where a sample's values go: a row of the kept table, or a tally of values near the
/// percentiles.
enum Sink<'a> {
    Row(&'a mut [f64]),
    Tally(&'a mut windows::Tally, &'a windows::Windows),
}

/// Sample i's parameter values: drawn from its own stream until `valid`
/// accepts them, counting the rejected sets in `redrawn`.
fn draw_valid(
    varied: &[Varied],
    base: &[f64],
    seed: u64,
    i: usize,
    valid: &(dyn Fn(&[f64]) -> bool + Sync),
    redrawn: &mut usize,
) -> Result<Vec<f64>, MonteCarloError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(i as u64);
    let mut values = base.to_vec();
    for attempt in 0.. {
        for v in varied {
            values[v.param] = draw(v, &mut rng)?;
        }
        if valid(&values) {
            break;
        }
        if attempt + 1 == 1000 {
            return Err(MonteCarloError::NoValidDraw { sample: i });
        }
        *redrawn += 1;
    }
    Ok(values)
}

fn draw(v: &Varied, rng: &mut ChaCha8Rng) -> Result<f64, MonteCarloError> {
    for _ in 0..1000 {
        // A zero spread returns the value itself, so it equals the deterministic run exactly.
        let x = match v.dist {
            Dist::Normal { mean, sd } => {
                if sd == 0.0 {
                    mean
                } else {
                    Normal::new(mean, sd)
                        .map_err(|e| MonteCarloError::Distribution(e.to_string()))?
                        .sample(rng)
                }
            }
            Dist::Uniform { lo, hi } => {
                if lo == hi {
                    lo
                } else {
                    Uniform::new_inclusive(lo, hi).sample(rng)
                }
            }
        };
        if x >= v.support.0 && x <= v.support.1 {
            return Ok(x);
        }
    }
    Err(MonteCarloError::OutsideSupport)
}

/// What to sample and where to look.
#[derive(Clone, Debug, PartialEq)]
pub struct Campaign {
    /// The varied parameters.
    pub varied: Vec<Varied>,
    /// Number of samples.
    pub samples: usize,
    /// Seed of every sample's stream.
    pub seed: u64,
    /// Frequencies of the |T| bands (Hz).
    pub freqs: Vec<f64>,
    /// (f1, f2, step) of a band RMS, if wanted.
    pub rms_band: Option<(f64, f64, f64)>,
}

/// Runs the Monte Carlo around the parameter values `base`; a sampled set
/// that `valid` rejects (e.g. a derived stiffness below zero) is drawn
/// again; `tick` is called after each sample. Solved by the interpreter.
pub fn run(
    eqs: &Equations,
    base: &[f64],
    c: &Campaign,
    valid: &(dyn Fn(&[f64]) -> bool + Sync),
    tick: &(dyn Fn() + Sync),
) -> Result<Bands, MonteCarloError> {
    run_on(&Interpreted::new(eqs), eqs, base, c, valid, tick)
}

/// [`run`] solved by `family` at each sample (the interpreter, or a compiled model of the
/// same equations); the draws, the validity and the stability checks are the same.
pub fn run_on<F: Family>(
    family: &F,
    eqs: &Equations,
    base: &[f64],
    c: &Campaign,
    valid: &(dyn Fn(&[f64]) -> bool + Sync),
    tick: &(dyn Fn() + Sync),
) -> Result<Bands, MonteCarloError> {
    let pilot = windows::pilot_size(c.samples);
    run_with_pilot(family, eqs, base, c, valid, tick, pilot)
}

/// [`run_on`] keeping every sample (`pilot` None) or, past a pilot of that many samples, only
/// the values near the percentiles: the same bands either way.
fn run_with_pilot<F: Family>(
    family: &F,
    eqs: &Equations,
    base: &[f64],
    c: &Campaign,
    valid: &(dyn Fn(&[f64]) -> bool + Sync),
    tick: &(dyn Fn() + Sync),
    pilot: Option<usize>,
) -> Result<Bands, MonteCarloError> {
    let (varied, samples, seed, freqs, rms_band) =
        (&c.varied, c.samples, c.seed, &c.freqs[..], c.rms_band);
    if samples == 0 {
        return Err(MonteCarloError::NoSamples);
    }
    let n_out = eqs.outputs.len();
    if n_out == 0 {
        return Err(MonteCarloError::NoOutputs);
    }
    let rms_freqs = match rms_band {
        Some((a, b, step)) => Some(Grid::with_step(a, b, step)?.freqs()),
        None => None,
    };
    // One row per sample, |T| output-minor over the frequencies, then the
    // band RMS of each output.
    let rms_columns = if rms_freqs.is_some() { n_out } else { 0 };
    let row = (freqs.len() * n_out + rms_columns).max(1);
    // The entries are evaluated through one tape of their shared subexpressions, with what
    // reads only parameters that are not varied computed once.
    let tape = EquationsTape::new(eqs).with_fixed(base, |p| !varied.iter().any(|v| v.param == p));
    let to_omegas =
        |f: &[f64]| -> Vec<f64> { f.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect() };
    let omegas = to_omegas(freqs);
    let rms_omegas = rms_freqs.as_deref().map(to_omegas);
    let most_points = freqs.len().max(rms_omegas.as_ref().map_or(0, Vec::len));
    let plan = crate::plan::Plan::for_equations(eqs);
    let first_unstable: std::sync::Mutex<Option<(usize, Vec<f64>)>> = Default::default();
    let new_scratch = || {
        Scratch::new(
            SetWorker::new(&tape, &plan, base),
            n_out * most_points,
            rms_freqs.as_ref().map_or(0, Vec::len),
            n_out,
        )
    };
    // Sample i's row into `sink` (a row of NaN where the model is unstable there, which a
    // tally leaves out): the draws it rejected and whether it was unstable.
    let sample = |scratch: &mut Scratch<F::Response>, i: usize, sink: Sink<'_>| {
        let values = draw_valid(varied, base, seed, i, valid, &mut scratch.redrawn)?;
        if scratch
            .sets
            .is_unstable(family, &tape, &plan, &eqs.massless, &values)
        {
            if let Sink::Row(out) = sink {
                out.fill(f64::NAN);
            }
            let mut first = first_unstable.lock().unwrap_or_else(|p| p.into_inner());
            if first.as_ref().is_none_or(|(k, _)| i < *k) {
                *first = Some((i, values));
            }
            tick();
            return Ok::<_, MonteCarloError>((std::mem::take(&mut scratch.redrawn), 1usize));
        }
        let s = scratch.sets.response(family, &values);
        let grid = freqs.len() * n_out;
        let table = solve_grid(s, &omegas, &mut scratch.batched, i)?;
        let sink = match sink {
            Sink::Row(out) => {
                for (cell, z) in out.iter_mut().zip(table) {
                    *cell = z.norm();
                }
                Sink::Row(out)
            }
            Sink::Tally(tally, windows) => {
                tally.add_magnitudes(windows, table);
                Sink::Tally(tally, windows)
            }
        };
        if let (Some(rf), Some(rw)) = (&rms_freqs, &rms_omegas) {
            let table = solve_grid(s, rw, &mut scratch.batched, i)?;
            for (o, cell) in scratch.rms.iter_mut().enumerate() {
                let band = &mut scratch.band;
                for (b, row) in band.iter_mut().zip(table.chunks_exact(n_out)) {
                    *b = row[o].norm();
                }
                *cell = band_rms(rf, band);
            }
            match sink {
                Sink::Row(out) => out[grid..].copy_from_slice(&scratch.rms),
                Sink::Tally(tally, windows) => tally.add_rest(windows, grid, &scratch.rms),
            }
        }
        tick();
        Ok((std::mem::take(&mut scratch.redrawn), 0))
    };
    // Every sample's row of `samples`, kept: (table, redrawn, unstable).
    let keep_all = |samples: std::ops::Range<usize>| {
        let mut table = vec![0.0; samples.len() * row];
        let start = samples.start;
        let (redrawn, unstable) = table
            .par_chunks_mut(row)
            .enumerate()
            .map_init(new_scratch, |scratch, (k, out)| {
                sample(scratch, start + k, Sink::Row(out))
            })
            .try_reduce(|| (0, 0), |a, b| Ok((a.0 + b.0, a.1 + b.1)))?;
        Ok::<_, MonteCarloError>((table, redrawn, unstable))
    };
    // A large campaign keeps only the values near its percentiles (see `windows`); should a
    // percentile fall outside its window (which the pilot's margin makes all but
    // impossible), the campaign is run again keeping everything, so that the bands are
    // the exact percentiles either way.
    let windowed = match pilot.filter(|&p| p < samples) {
        None => None,
        Some(pilot) => {
            let (table, pilot_redrawn, pilot_unstable) = keep_all(0..pilot)?;
            let mut windows = windows::Windows::from_pilot(&table, row);
            // The pilot's rows first, in parallel blocks of rows; then its table is freed.
            let pilot_tallies: Vec<windows::Tally> = table
                .par_chunks(row * windows::STREAM_CHUNK)
                .map(|rows| {
                    let mut tally = windows::Tally::new(row);
                    for values in rows.chunks_exact(row) {
                        tally.add(&windows, values);
                    }
                    tally
                })
                .collect();
            let mut tally = windows::Tally::merge_all(pilot_tallies);
            drop(table);
            let (mut redrawn, mut unstable) = (pilot_redrawn, pilot_unstable);
            // Stretch after stretch, the windows narrowed between them from every value
            // so far (each stretch keeps a smaller share of its values).
            for phase in windows::phases(pilot, samples) {
                let last = phase.end == samples;
                // The stretch in a few parts a thread, each tallied in order into a tally
                // reserved for what its windows can be expected to keep.
                let parts = 4 * rayon::current_num_threads();
                let part_len = phase.len().div_ceil(parts).max(1);
                let parts: Vec<std::ops::Range<usize>> = phase
                    .clone()
                    .step_by(part_len)
                    .map(|start| start..(start + part_len).min(phase.end))
                    .collect();
                let folded: Vec<(windows::Tally, usize, usize)> = parts
                    .into_par_iter()
                    .map(|part| {
                        let mut tally = windows::Tally::reserved(&windows, part.len());
                        let mut scratch = new_scratch();
                        let (mut redrawn, mut unstable) = (0, 0);
                        for i in part {
                            let (r, u) =
                                sample(&mut scratch, i, Sink::Tally(&mut tally, &windows))?;
                            redrawn += r;
                            unstable += u;
                        }
                        Ok::<_, MonteCarloError>((tally, redrawn, unstable))
                    })
                    .collect::<Result<_, _>>()?;
                // Every worker's tally and the running one merged at once.
                let mut tallies = Vec::with_capacity(folded.len() + 1);
                for (phase_tally, r, u) in folded {
                    tallies.push(phase_tally);
                    redrawn += r;
                    unstable += u;
                }
                tallies.push(tally);
                tally = windows::Tally::merge_all(tallies);
                if !last {
                    windows = tally.narrow(&windows);
                }
            }
            tally
                .percentiles()
                .map(|columns| (columns, redrawn, unstable))
        }
    };
    let (columns, redrawn, unstable) = match windowed {
        Some(done) => done,
        None => {
            #[cfg(test)]
            if pilot.is_some_and(|p| p < samples) {
                tests::WINDOW_MISSES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
            let (table, redrawn, unstable) = keep_all(0..samples)?;
            (column_percentiles(&table, row), redrawn, unstable)
        }
    };
    if unstable == samples {
        return Err(MonteCarloError::AllUnstable { samples });
    }
    let magnitude: [Vec<Vec<f64>>; 3] = std::array::from_fn(|k| {
        (0..freqs.len())
            .map(|fi| (0..n_out).map(|o| columns[fi * n_out + o][k]).collect())
            .collect()
    });
    let rms = rms_freqs.map(|_| -> [Vec<f64>; 3] {
        std::array::from_fn(|k| {
            (0..n_out)
                .map(|o| columns[freqs.len() * n_out + o][k])
                .collect()
        })
    });
    Ok(Bands {
        freqs: freqs.to_vec(),
        magnitude,
        rms,
        samples,
        redrawn,
        unstable,
        first_unstable: first_unstable
            .into_inner()
            .unwrap_or_else(|p| p.into_inner()),
    })
}

/// Each column's percentiles from every sample's row (`row` values a sample); NaN values
/// (unstable samples) are left out.
fn column_percentiles(table: &[f64], row: usize) -> Vec<[f64; 3]> {
    per_column(table, row, percentiles)
}

/// `each` of every column of a table of `row` values a sample (NaN values left out), in
/// parallel over blocks of columns that share cache lines: a block's values are gathered
/// from each row at once (one cache line per row, where a column at a time reads a line per
/// value and uses 8 bytes of it).
fn per_column<T: Send>(
    table: &[f64],
    row: usize,
    each: impl Fn(&mut [f64]) -> T + Sync + Send,
) -> Vec<T> {
    const BLOCK: usize = 8;
    let samples = table.len() / row;
    let blocks = row.div_ceil(BLOCK);
    let run_len = blocks.div_ceil(4 * rayon::current_num_threads()).max(1);
    (0..blocks)
        .into_par_iter()
        .with_min_len(run_len)
        .map_init(
            || {
                (0..BLOCK)
                    .map(|_| Vec::with_capacity(samples))
                    .collect::<Vec<_>>()
            },
            |gathered, block| {
                let first = block * BLOCK;
                let width = BLOCK.min(row - first);
                for column in gathered.iter_mut() {
                    column.clear();
                }
                for values in table.chunks_exact(row) {
                    for (column, &v) in gathered.iter_mut().zip(&values[first..first + width]) {
                        if !v.is_nan() {
                            column.push(v);
                        }
                    }
                }
                gathered[..width]
                    .iter_mut()
                    .map(|column| each(column))
                    .collect::<Vec<_>>()
            },
        )
        .flatten_iter()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    /// Windowed campaigns that fell back to keeping every value.
    pub(super) static WINDOW_MISSES: std::sync::atomic::AtomicUsize =
        std::sync::atomic::AtomicUsize::new(0);

    /// A campaign that keeps only the values near its percentiles (a pilot of 300 of its
    /// 4,000 samples placing the windows) gives the bands of one that keeps every value, bit
    /// for bit, band RMS included; with the spread so wide that some samples are unstable.
    #[test]
    fn windowed_percentiles_equal_the_kept_ones() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
        let model = havoc_model::load_model(&root.join("hand8.havoc"), None)
            .1
            .expect("hand8 loads");
        let eqs = havoc_model::derive(&model);
        let param = |name: &str| model.param_index(name).unwrap();
        let mut base = model.defaults();
        base[param("beta")] = 135f64.to_radians();
        let normal = |name: &str, sd: f64| Varied {
            param: param(name),
            dist: Dist::Normal {
                mean: base[param(name)],
                sd: sd * base[param(name)],
            },
            support: (0.0, f64::INFINITY),
        };
        let c = Campaign {
            varied: vec![
                normal("Kw", 0.3),
                normal("mw", 0.2),
                // A preload up to 1 kN buckles the arm in some samples.
                Varied {
                    param: param("Fp"),
                    dist: Dist::Uniform {
                        lo: 0.0,
                        hi: 1000.0,
                    },
                    support: (0.0, f64::INFINITY),
                },
            ],
            samples: 4000,
            seed: 3,
            freqs: vec![5.0, 31.5, 100.0, 400.0],
            rms_band: Some((6.3, 200.0, 0.5)),
        };
        let valid = |_: &[f64]| true;
        let family = Interpreted::new(&eqs);
        let all = run_with_pilot(&family, &eqs, &base, &c, &valid, &|| {}, None).unwrap();
        let windowed = run_with_pilot(&family, &eqs, &base, &c, &valid, &|| {}, Some(300)).unwrap();
        assert_eq!(all, windowed);
        assert_eq!(WINDOW_MISSES.load(std::sync::atomic::Ordering::Relaxed), 0);
        assert!(all.unstable > 0 && all.magnitude[1][0][0] > 0.0, "{all:?}");
    }

    /// Selection gives what interpolating the sorted values gives, for sizes
    /// where the interpolation weights are 0, fractional and at the ends, and
    /// with repeated values.
    #[test]
    fn selected_percentiles_equal_sorted_ones() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for n in [1, 2, 3, 20, 21, 101, 1000] {
            for repeats in [false, true] {
                let values: Vec<f64> = (0..n)
                    .map(|_| {
                        let x: f64 = rng.gen_range(-5.0..5.0);
                        if repeats {
                            x.round()
                        } else {
                            x
                        }
                    })
                    .collect();
                let mut sorted = values.clone();
                sorted.sort_by(f64::total_cmp);
                let expected = PERCENTILES.map(|p| percentile(&sorted, p));
                let mut scratch = values.clone();
                assert_eq!(percentiles(&mut scratch), expected, "n = {n}");
                // Magnitudes too.
                let magnitudes: Vec<f64> = values.iter().map(|v| v.abs()).collect();
                let mut sorted = magnitudes.clone();
                sorted.sort_by(f64::total_cmp);
                let expected = PERCENTILES.map(|p| percentile(&sorted, p));
                let mut scratch = magnitudes;
                assert_eq!(percentiles(&mut scratch), expected, "n = {n}, magnitudes");
            }
        }
    }
}
