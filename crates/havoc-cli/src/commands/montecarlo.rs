//! `havoc montecarlo FILE --vary NAME=normal:MEAN:SD|uniform:LO:HI ... (--freq A:B | --at ...) [--rms F1:F2]`:
//! percentile bands (5/50/95 %) of every output's |T| and of a band RMS
//! (either alone: `--rms` without a grid keeps one value per output and
//! sample, for campaigns of millions of samples).

use std::io::Write;

use havoc_model::units::format_exact;
use std::path::PathBuf;

use havoc::montecarlo::{self, Campaign, Dist, Varied};
use havoc_study::plot::{Chart, Series, Style};
use indicatif::ProgressBar;
use serde_json::json;

use crate::common::{fail, load, with_output, Failure, ModelArgs, TextOrJson};
use crate::frequencies::FrequencyArgs;

/// Arguments of `havoc montecarlo`.
#[derive(clap::Args, Debug)]
#[command(group(
    clap::ArgGroup::new("grid")
        .required(true)
        .multiple(true)
        .args(["freq", "at", "rms"])
))]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// A varied parameter: `Kw=normal:5e3N/m:10%` (mean, standard deviation as a value or % of the mean)
    /// or `mu=uniform:1.8kg:2.4kg`.
    #[arg(long = "vary", value_name = "NAME=DIST", required = true)]
    vary: Vec<String>,
    /// Number of samples.
    #[arg(long, default_value_t = 1000)]
    samples: usize,
    /// Seed (the same seed gives the same result on any number of threads).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads (default: one per core).
    #[arg(long)]
    jobs: Option<usize>,
    /// The grid of the percentile bands (the rule of every command: `--freq A:B` is 500
    /// even points unless `--points`, `--step` or `--log` say otherwise).
    #[command(flatten)]
    frequencies: FrequencyArgs,
    /// Also percentiles of the band RMS over `F1:F2` (0.05 Hz grid, or `F1:F2:STEP`).
    #[arg(long, value_name = "F1:F2[:STEP]")]
    rms: Option<String>,
    /// Write the bands as CSV (`freq_hz,<OUT>_p5,<OUT>_p50,<OUT>_p95,...`) here.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Draw the bands (SVG and PNG) at this path, without extension.
    #[arg(long, value_name = "PATH")]
    figure: Option<PathBuf>,
    /// Output format (`--json` is `--format json`).
    #[arg(long, value_enum, default_value_t = TextOrJson::Text)]
    format: TextOrJson,
    /// Print JSON instead of a summary (the same as `--format json`).
    #[arg(long)]
    json: bool,
}

fn parse_vary(model: &havoc_model::Model, spec: &str) -> Result<Varied, Failure> {
    let bad = |m: String| Failure::Error(format!("error: --vary {spec}: {m}"));
    let (name, dist) = spec
        .split_once('=')
        .ok_or_else(|| bad("expected NAME=normal:MEAN:SD or NAME=uniform:LO:HI".into()))?;
    let index = model.param_index(name.trim()).ok_or_else(|| {
        bad(format!(
            "model `{}` has no parameter `{}`",
            model.name,
            name.trim()
        ))
    })?;
    if model.params[index].fixed {
        return Err(bad(format!("`{name}` is fixed in the model")));
    }
    let parts: Vec<&str> = dist.split(':').collect();
    let q = |text: &str| havoc_model::parse_quantity(model, index, text).map_err(&bad);
    let dist = match parts.as_slice() {
        ["normal", mean, sd] => {
            let mean = q(mean)?;
            let sd = match sd.trim().strip_suffix('%') {
                Some(pct) => {
                    pct.trim()
                        .parse::<f64>()
                        .map_err(|_| bad(format!("`{sd}` is not a percentage")))?
                        / 100.0
                        * mean.abs()
                }
                None => q(sd)?,
            };
            if !(sd >= 0.0 && sd.is_finite()) {
                return Err(bad(
                    "the standard deviation must be finite and not negative".into(),
                ));
            }
            Dist::Normal { mean, sd }
        }
        ["uniform", lo, hi] => {
            let (lo, hi) = (q(lo)?, q(hi)?);
            if lo > hi {
                return Err(bad("the range is reversed".into()));
            }
            Dist::Uniform { lo, hi }
        }
        _ => return Err(bad("expected normal:MEAN:SD or uniform:LO:HI".into())),
    };
    // Draws stay where the parameter is valid: its declared range, and not
    // below zero for a quantity that cannot be negative.
    let p = &model.params[index];
    let floor = if p.kind.non_negative() {
        0.0
    } else {
        f64::NEG_INFINITY
    };
    let (lo, hi) = match p.range {
        Some((lo, hi)) => (lo.max(floor), hi),
        None => (floor, f64::INFINITY),
    };
    let allowed = || match (lo.is_finite(), hi.is_finite()) {
        (true, true) => format!("{} ..= {}", p.format(lo), p.format(hi)),
        (true, false) => format!("at least {}", p.format(lo)),
        _ => format!("at most {}", p.format(hi)),
    };
    match dist {
        Dist::Uniform { lo: a, hi: b } if a < lo || b > hi => {
            return Err(bad(format!(
                "the distribution reaches outside the values `{name}` may take ({})",
                allowed()
            )))
        }
        Dist::Normal { mean, .. } if mean < lo || mean > hi => {
            return Err(bad(format!(
                "the mean lies outside the values `{name}` may take ({})",
                allowed()
            )))
        }
        _ => {}
    }
    Ok(Varied {
        param: index,
        dist,
        support: (lo, hi),
    })
}

/// Runs `havoc montecarlo`.
/// The most samples a campaign draws: the memory a large one keeps is bounded (the values near
/// the percentiles, see `montecarlo::kept_values`), so this bounds its time.
const MAX_SAMPLES: usize = 100_000_000;

pub fn run(args: &Args, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Failure> {
    if args.samples == 0 {
        return fail("--samples 0: at least one sample is needed");
    }
    if args.samples > MAX_SAMPLES {
        return fail(format!(
            "--samples {}: at most {MAX_SAMPLES} samples (that many take minutes even on a small model, and their percentiles' sampling error is far below any model's own)",
            args.samples
        ));
    }
    let pool = crate::common::worker_pool(args.jobs, err)?;
    let l = load(&args.model, err)?;
    crate::common::warn_if_unstable(&l, err);
    let varied: Vec<Varied> = args
        .vary
        .iter()
        .map(|v| parse_vary(&l.model, v))
        .collect::<Result<_, _>>()?;
    for (k, v) in varied.iter().enumerate() {
        if let Some(j) = varied[..k].iter().position(|w| w.param == v.param) {
            return fail(format!(
                "--vary {}: `{}` is already varied by --vary {}; give each parameter once",
                args.vary[k], l.model.params[v.param].name, args.vary[j]
            ));
        }
    }
    // A band RMS alone has no grid (the argument group requires one of the three).
    let freqs = args
        .frequencies
        .grid()?
        .map_or_else(Vec::new, |g| g.freqs());
    if freqs.is_empty() && (args.output.is_some() || args.figure.is_some()) {
        return fail("-o and --figure write the |T| bands: give --freq A:B or --at F1,...");
    }
    let rms_band = match &args.rms {
        None => None,
        Some(spec) => Some(crate::common::parse_band(spec, "--rms")?),
    };
    // Every output is in the bands, so none may be over the input's rate at 0 Hz.
    crate::common::refuse_rate_outputs_at_zero(
        &l,
        0..l.model.outputs.len(),
        freqs.contains(&0.0) || rms_band.is_some_and(|b| b.0 == 0.0),
        "the frequencies (and --rms)",
    )?;
    let bar = ProgressBar::new(args.samples as u64);
    let tick = || bar.inc(1);
    // The percentiles are exact: every sample's |T| at every frequency is kept, or for a
    // large campaign the values near the percentiles (montecarlo::kept_values).
    let columns = freqs.len() + usize::from(rms_band.is_some());
    let kept = montecarlo::kept_values(args.samples, columns * l.model.outputs.len().max(1));
    const MAX_KEPT: f64 = 2e8;
    if kept > MAX_KEPT {
        return fail(format!(
            "--samples {}: {} samples x {} frequencies (and band RMS) x {} outputs would keep {kept:.2e} values; at most {MAX_KEPT:e} (fewer samples or frequencies)",
            args.samples,
            args.samples,
            columns,
            l.model.outputs.len()
        ));
    }
    let campaign = Campaign {
        varied,
        samples: args.samples,
        seed: args.seed,
        freqs,
        rms_band,
    };
    // Each draw is checked like a --set would be (the model itself holds
    // source spans, which are not shared between threads).
    let validity = l.model.validity();
    let valid = |values: &[f64]| validity.holds(values);
    let (eqs, values) = (&l.eqs, &l.values);
    let bands = pool
        .install(|| montecarlo::run(eqs, values, &campaign, &valid, &tick))
        .map_err(|e| Failure::Error(format!("error: {e}")))?;
    bar.finish_and_clear();
    let names: Vec<&str> = l.model.outputs.iter().map(|o| o.name.as_str()).collect();
    if let Some(path) = &args.output {
        with_output(Some(path), out, |w| {
            let mut header = vec!["freq_hz".to_string()];
            for n in &names {
                for p in ["p5", "p50", "p95"] {
                    header.push(format!("{n}_{p}"));
                }
            }
            writeln!(w, "{}", header.join(","))?;
            for (i, f) in bands.freqs.iter().enumerate() {
                let mut row = vec![format_exact(*f)];
                for o in 0..names.len() {
                    for k in 0..3 {
                        row.push(format_exact(bands.magnitude[k][i][o]));
                    }
                }
                writeln!(w, "{}", row.join(","))?;
            }
            Ok(())
        })?;
    }
    if let Some(fig) = &args.figure {
        for ext in ["svg", "png"] {
            crate::common::check_writable(&fig.with_extension(ext))?;
        }
        // Every output: its 5-95 % band shaded, its median a line of the same colour.
        let mut series = Vec::new();
        let mut shaded = Vec::new();
        for (o, n) in names.iter().enumerate() {
            let at = |k: usize, i: usize| bands.magnitude[k][i][o];
            shaded.push(havoc_study::plot::Band {
                name: format!("{n} 5-95 %"),
                points: (0..bands.freqs.len())
                    .map(|i| (bands.freqs[i], at(0, i), at(2, i)))
                    .collect(),
                color: o,
            });
            series.push(Series {
                name: format!("{n} median"),
                points: (0..bands.freqs.len())
                    .map(|i| (bands.freqs[i], at(1, i)))
                    .collect(),
                style: Style::Line,
                color: o,
            });
        }
        Chart {
            title: format!(
                "{}: population bands ({} stable samples)",
                l.model.name,
                bands.samples - bands.unstable
            ),
            x_label: "frequency (Hz)".into(),
            y_label: "|T|".into(),
            log_x: true,
            log_y: true,
            series,
            bands: shaded,
        }
        .write(fig)
        .map_err(|e| Failure::Error(format!("error: {e}")))?;
    }
    let rms = bands.rms.as_ref().map(|r| {
        names
            .iter()
            .enumerate()
            .map(|(o, n)| {
                (
                    n.to_string(),
                    json!({"p5": r[0][o], "p50": r[1][o], "p95": r[2][o]}),
                )
            })
            .collect::<serde_json::Map<_, _>>()
    });
    let varied_values = |values: &[f64]| -> Vec<(&havoc_model::model::Param, f64)> {
        campaign
            .varied
            .iter()
            .map(|v| (&l.model.params[v.param], values[v.param]))
            .collect()
    };
    let first_unstable_json = bands.first_unstable.as_ref().map(|(i, values)| {
        let values: serde_json::Map<String, serde_json::Value> = varied_values(values)
            .into_iter()
            .map(|(p, v)| (p.name.clone(), json!(v)))
            .collect();
        json!({"sample": i, "values": values})
    });
    if args.json || args.format == TextOrJson::Json {
        let mags: serde_json::Map<String, serde_json::Value> = names
            .iter()
            .enumerate()
            .map(|(o, n)| {
                let col = |k: usize| {
                    bands
                        .freqs
                        .iter()
                        .enumerate()
                        .map(|(i, _)| bands.magnitude[k][i][o])
                        .collect::<Vec<_>>()
                };
                (
                    n.to_string(),
                    json!({"p5": col(0), "p50": col(1), "p95": col(2)}),
                )
            })
            .collect();
        writeln!(
            out,
            "{}",
            json!({"samples": bands.samples, "seed": args.seed, "redrawn": bands.redrawn, "unstable": bands.unstable, "first_unstable": first_unstable_json, "freq_hz": bands.freqs, "magnitude": mags, "rms": rms})
        )?;
    } else {
        writeln!(out, "{} samples, seed {}", bands.samples, args.seed)?;
        if bands.redrawn > 0 {
            writeln!(
                out,
                "  {} draws were not a valid model (a derived value out of its domain) and were drawn again",
                bands.redrawn
            )?;
        }
        if let Some((i, values)) = &bands.first_unstable {
            let shown: Vec<String> = varied_values(values)
                .iter()
                .map(|(p, v)| format!("{} = {}", p.name, p.format(*v)))
                .collect();
            writeln!(
                out,
                "  {} samples are unstable (a preload larger than the stiffness can carry: no steady state) and are left out of the percentiles, which describe the other {}; the first: sample {i}, {}",
                bands.unstable,
                bands.samples - bands.unstable,
                shown.join(", ")
            )?;
        }
        // A few frequencies are listed; a range goes to the CSV, JSON or figure.
        const LISTED: usize = 12;
        if bands.freqs.len() <= LISTED {
            for (i, f) in bands.freqs.iter().enumerate() {
                for (o, n) in names.iter().enumerate() {
                    writeln!(
                        out,
                        "  |{n}| at {} Hz: 5 % {:.6}  50 % {:.6}  95 % {:.6}",
                        havoc_model::units::format_number(*f),
                        bands.magnitude[0][i][o],
                        bands.magnitude[1][i][o],
                        bands.magnitude[2][i][o]
                    )?;
                }
            }
        } else if args.output.is_none() && args.figure.is_none() {
            writeln!(
                out,
                "  |T| bands at {} frequencies: write them with -o FILE.csv, --figure PATH or --json",
                bands.freqs.len()
            )?;
        }
        if let Some(r) = &bands.rms {
            for (o, n) in names.iter().enumerate() {
                writeln!(
                    out,
                    "  RMS |{n}|: 5 % {:.6}  50 % {:.6}  95 % {:.6}",
                    r[0][o], r[1][o], r[2][o]
                )?;
            }
        }
        if let Some(p) = &args.output {
            writeln!(out, "wrote {}", p.display())?;
        }
    }
    Ok(())
}
