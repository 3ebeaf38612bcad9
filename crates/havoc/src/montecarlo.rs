//! Population uncertainty by Monte Carlo: parameters drawn from distributions,
//! percentile bands (5/50/95 %) of each output's |T| and of band RMS values.
//!
//! Sample i draws from its own ChaCha stream seeded by (seed, i), so results
//! are the same bit for bit whatever the number of threads.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, Uniform};
use rayon::prelude::*;

use havoc_model::Equations;

use crate::solver::Solver;
use crate::sweep::{band_rms, Grid};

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

fn draw(v: &Varied, rng: &mut ChaCha8Rng) -> Result<f64, String> {
    for _ in 0..1000 {
        // A zero spread returns the value itself, so it equals the deterministic run exactly.
        let x = match v.dist {
            Dist::Normal { mean, sd } => {
                if sd == 0.0 {
                    mean
                } else {
                    Normal::new(mean, sd)
                        .map_err(|e| e.to_string())?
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
    Err("a distribution puts almost all of its mass outside the parameter's allowed values".into())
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

// The percentile tables are indexed [percentile][freq][output] in parallel.
#[allow(clippy::needless_range_loop)]
/// Runs the Monte Carlo around the parameter values `base`; a sampled set
/// that `valid` rejects (e.g. a derived stiffness below zero) is drawn
/// again; `tick` is called after each sample.
pub fn run(
    eqs: &Equations,
    base: &[f64],
    c: &Campaign,
    valid: &(dyn Fn(&[f64]) -> bool + Sync),
    tick: &(dyn Fn() + Sync),
) -> Result<Bands, String> {
    let (varied, samples, seed, freqs, rms_band) =
        (&c.varied, c.samples, c.seed, &c.freqs[..], c.rms_band);
    let n_out = eqs.outputs.len();
    let rms_freqs = match rms_band {
        Some((a, b, step)) => Some(Grid::with_step(a, b, step)?.freqs()),
        None => None,
    };
    let per_sample: Vec<(Vec<Vec<f64>>, Vec<f64>, usize)> = (0..samples)
        .into_par_iter()
        .map(|i| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(i as u64);
            let mut values = base.to_vec();
            let mut redrawn = 0;
            loop {
                for v in varied {
                    values[v.param] = draw(v, &mut rng)?;
                }
                if valid(&values) {
                    break;
                }
                redrawn += 1;
                if redrawn == 1000 {
                    return Err(format!(
                        "sample {i}: 1000 draws in a row gave parameter sets that are not a valid model"
                    ));
                }
            }
            let mut s = Solver::new(eqs, &values);
            let mut mags = Vec::with_capacity(freqs.len());
            for &f in freqs {
                let r = s
                    .response(2.0 * std::f64::consts::PI * f)
                    .map_err(|e| format!("sample {i}: {e}"))?;
                mags.push(r.outputs.iter().map(|z| z.norm()).collect::<Vec<f64>>());
            }
            let rms = match &rms_freqs {
                Some(rf) => {
                    let mut table = Vec::with_capacity(rf.len());
                    for &f in rf {
                        let r = s
                            .response(2.0 * std::f64::consts::PI * f)
                            .map_err(|e| format!("sample {i}: {e}"))?;
                        table.push(r.outputs.iter().map(|z| z.norm()).collect::<Vec<f64>>());
                    }
                    (0..n_out)
                        .map(|o| band_rms(rf, &table.iter().map(|row| row[o]).collect::<Vec<_>>()))
                        .collect()
                }
                None => Vec::new(),
            };
            tick();
            Ok((mags, rms, redrawn))
        })
        .collect::<Result<_, String>>()?;
    let pick = |values: &mut Vec<f64>| -> [f64; 3] {
        values.sort_by(f64::total_cmp);
        PERCENTILES.map(|p| percentile(values, p))
    };
    let mut magnitude: [Vec<Vec<f64>>; 3] = [
        vec![vec![0.0; n_out]; freqs.len()],
        vec![vec![0.0; n_out]; freqs.len()],
        vec![vec![0.0; n_out]; freqs.len()],
    ];
    for fi in 0..freqs.len() {
        for o in 0..n_out {
            let mut v: Vec<f64> = per_sample.iter().map(|s| s.0[fi][o]).collect();
            let p = pick(&mut v);
            for k in 0..3 {
                magnitude[k][fi][o] = p[k];
            }
        }
    }
    let rms = rms_freqs.map(|_| {
        let mut out: [Vec<f64>; 3] = [vec![0.0; n_out], vec![0.0; n_out], vec![0.0; n_out]];
        for o in 0..n_out {
            let mut v: Vec<f64> = per_sample.iter().map(|s| s.1[o]).collect();
            let p = pick(&mut v);
            for k in 0..3 {
                out[k][o] = p[k];
            }
        }
        out
    });
    Ok(Bands {
        freqs: freqs.to_vec(),
        magnitude,
        rms,
        samples,
        redrawn: per_sample.iter().map(|s| s.2).sum(),
    })
}
