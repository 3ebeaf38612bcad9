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

/// The back ends a campaign is timed on.
pub const BACK_ENDS: [&str; 2] = ["interpreted", "compiled"];

/// The rows of `samples` samples on the back ends named in `only` (every one of
/// [`BACK_ENDS`] when empty): seconds on each, per sample and per point. With both, their
/// medians are checked to agree.
pub fn rows(samples: usize, only: &[String]) -> Result<Vec<Value>, String> {
    if let Some(unknown) = only.iter().find(|o| !BACK_ENDS.contains(&o.as_str())) {
        return Err(format!(
            "`{unknown}` is not a back end; the back ends are: {}",
            BACK_ENDS.join(", ")
        ));
    }
    let wanted = |name: &str| only.is_empty() || only.iter().any(|o| o == name);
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
    let mut medians = Vec::new();
    if wanted("interpreted") {
        let start = Instant::now();
        let bands =
            havoc::montecarlo::run(&eqs, &base, &c, &valid, &tick).map_err(|e| e.to_string())?;
        rows.push((start.elapsed().as_secs_f64(), "montecarlo_interpreted"));
        medians.push(bands.magnitude[1].clone());
    }
    if wanted("compiled") {
        let family =
            havoc::solve::family::Compiled(|v: &[f64]| crate::compiled::Prepared::from_values(v));
        let start = Instant::now();
        let bands = havoc::montecarlo::run_on(&family, &eqs, &base, &c, &valid, &tick)
            .map_err(|e| e.to_string())?;
        rows.push((start.elapsed().as_secs_f64(), "montecarlo_compiled"));
        medians.push(bands.magnitude[1].clone());
    }
    if let [interpreted, compiled] = &medians[..] {
        for (a, b) in interpreted.iter().zip(compiled) {
            for (&x, &y) in a.iter().zip(b) {
                if (x - y).abs() > 1e-9 * x.abs().max(1e-12) {
                    return Err(format!("the back ends' medians differ: {x} vs {y}"));
                }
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
