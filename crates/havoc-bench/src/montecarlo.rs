//! A Monte Carlo campaign on the benchmark model: every stiffness and damping parameter of
//! hand8_isolator_dva (β = 135°) drawn normal with a 10 % standard deviation, |T| bands of
//! every output at 181 frequencies (5 to 905 Hz in 5 Hz steps), on all cores; timed on the
//! interpreter and on the compiled model (`Prepared::from_values`), which give the same
//! bands (checked here to 1e-9 on the medians).

use std::time::Instant;

use serde_json::{json, Value};

use havoc::montecarlo::{Campaign, Dist, Varied};

/// The campaign of `samples` samples.
fn campaign(model: &havoc_model::Model, base: &[f64], samples: usize) -> Campaign {
    let varied = model
        .params
        .iter()
        .enumerate()
        .filter(|(_, p)| matches!(p.kind.name, "stiffness" | "damping"))
        .map(|(i, _)| Varied {
            param: i,
            dist: Dist::Normal {
                mean: base[i],
                sd: 0.1 * base[i],
            },
            support: (0.0, f64::INFINITY),
        })
        .collect();
    Campaign {
        varied,
        samples,
        seed: 2026,
        freqs: (1..=181).map(|i| 5.0 * i as f64).collect(),
        rms_band: None,
    }
}

/// The rows of `samples` samples: seconds on each back end, per sample and per point.
pub fn rows(samples: usize) -> Result<Vec<Value>, String> {
    let (loader, model) = havoc_model::load_model(std::path::Path::new(crate::MODEL), None);
    let model = model.map_err(|e| loader.sources.render_all(&e))?;
    let eqs = havoc_model::derive(&model);
    let mut base = model.defaults();
    if let Some(beta) = model.param_index("beta") {
        base[beta] = 135f64.to_radians();
    }
    let c = campaign(&model, &base, samples);
    let valid = |_: &[f64]| true;
    let tick = || {};
    let threads = rayon::current_num_threads();
    let mut rows = Vec::new();
    let start = Instant::now();
    let interpreted =
        havoc::montecarlo::run(&eqs, &base, &c, &valid, &tick).map_err(|e| e.to_string())?;
    let seconds = start.elapsed().as_secs_f64();
    rows.push((seconds, "montecarlo_interpreted"));
    let family =
        havoc::solve::family::Compiled(|v: &[f64]| crate::compiled::Prepared::from_values(v));
    let start = Instant::now();
    let compiled = havoc::montecarlo::run_on(&family, &eqs, &base, &c, &valid, &tick)
        .map_err(|e| e.to_string())?;
    let seconds_compiled = start.elapsed().as_secs_f64();
    rows.push((seconds_compiled, "montecarlo_compiled"));
    for (a, b) in interpreted.magnitude[1].iter().zip(&compiled.magnitude[1]) {
        for (&x, &y) in a.iter().zip(b) {
            if (x - y).abs() > 1e-9 * x.abs().max(1e-12) {
                return Err(format!("the back ends' medians differ: {x} vs {y}"));
            }
        }
    }
    let points = samples * c.freqs.len();
    Ok(rows
        .into_iter()
        .map(|(s, method)| {
            json!({
                "method": method,
                "samples": samples,
                "freqs": c.freqs.len(),
                "varied": c.varied.len(),
                "threads": threads,
                "seconds": s,
                "us_per_sample": s / samples as f64 * 1e6,
                "ns_per_point": s / points as f64 * 1e9,
            })
        })
        .collect())
}
