//! `havoc sensitivity FILE --objective rms:OUTPUT:F1:F2 [--at F1,...]`: the
//! parameters ranked by their normalised effect on a band RMS, from analytic
//! derivatives; with `--at`, d|T|/dp of every parameter at each frequency.

use std::io::Write;

use havoc::sensitivity::{self, SymbolicDerivatives};
use havoc::sweep::Grid;
use havoc::tuning::Kind;
use havoc_model::units::format_exact;
use serde_json::json;

use crate::common::{fail, load, parse_list, Failure, ModelArgs, TextOrJson};

/// Arguments of `havoc sensitivity`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// The band RMS ranked against: `rms:OUTPUT:F1:F2` (Hz).
    #[arg(long)]
    objective: String,
    /// Instead: d|OUTPUT|/dp of every parameter at these frequencies (Hz), as CSV.
    #[arg(long, value_name = "F1,F2,...")]
    at: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = TextOrJson::Text)]
    format: TextOrJson,
}

/// Runs `havoc sensitivity`.
pub fn run(args: &Args, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Failure> {
    let l = load(&args.model, err)?;
    crate::common::warn_if_unstable(&l, err);
    let obj = crate::goal::band_objective("--objective", &args.objective, &l.model)?;
    if obj.kind != Kind::Rms {
        return fail(format!(
            "--objective {}: sensitivity ranks a band RMS; use rms:OUTPUT:F1:F2",
            args.objective
        ));
    }
    let sd = SymbolicDerivatives::all(&l.eqs);
    let names = l.model.param_names();
    if let Some(list) = &args.at {
        let freqs = parse_list(list, "--at")?;
        let evaluated = sd.evaluate(&l.eqs, &l.values);
        let omegas: Vec<f64> = freqs
            .iter()
            .map(|f| 2.0 * std::f64::consts::PI * f)
            .collect();
        let mut rows = Vec::with_capacity(freqs.len());
        let mut first_singular = None;
        evaluated.each_at(&omegas, |i, s| match s {
            Some(s) if first_singular.is_none() => rows.push(s.d_magnitude(obj.output)),
            _ => {
                first_singular.get_or_insert(i);
            }
        });
        if let Some(i) = first_singular {
            return fail(format!(
                "singular at {} Hz",
                havoc_model::units::format_exact(freqs[i])
            ));
        }
        // Far outside the model's range |T| underflows to 0 or ω² overflows, and d|T|/dp
        // has no value there: an error, not a row of NaN.
        if let Some((f, _)) = freqs
            .iter()
            .zip(&rows)
            .find(|(_, d)| d.iter().any(|v| !v.is_finite()))
        {
            return fail(format!(
                "at {} Hz: d|{}|/dp is not finite (the response underflows or overflows at this frequency)",
                havoc_model::units::format_exact(*f),
                l.model.outputs[obj.output].name
            ));
        }
        match args.format {
            TextOrJson::Json => {
                let by_param: serde_json::Map<String, serde_json::Value> = names
                    .iter()
                    .enumerate()
                    .map(|(p, n)| {
                        (
                            n.clone(),
                            json!(rows.iter().map(|d| d[p]).collect::<Vec<_>>()),
                        )
                    })
                    .collect();
                let out_name = &l.model.outputs[obj.output].name;
                writeln!(
                    out,
                    "{}",
                    serde_json::to_string_pretty(&json!({
                        "output": out_name,
                        "freq_hz": freqs,
                        "d_magnitude": by_param,
                    }))
                    .unwrap_or_default()
                )?;
            }
            TextOrJson::Text => {
                writeln!(
                    out,
                    "freq_hz,{}",
                    names
                        .iter()
                        .map(|n| format!("d|T|/d{n}"))
                        .collect::<Vec<_>>()
                        .join(",")
                )?;
                for (f, d) in freqs.iter().zip(&rows) {
                    writeln!(
                        out,
                        "{},{}",
                        format_exact(*f),
                        d.iter()
                            .map(|v| format_exact(*v))
                            .collect::<Vec<_>>()
                            .join(",")
                    )?;
                }
            }
        }
        return Ok(());
    }
    let freqs = Grid::Range {
        a: obj.f1,
        b: obj.f2,
        points: 1000,
        log: false,
    }
    .freqs();
    let (rms, grad) = sensitivity::rms_gradient(&l.eqs, &sd, &l.values, obj.output, &freqs)
        .ok_or_else(|| Failure::Error("error: the response is singular in the band".into()))?;
    // Normalised effect (elasticity): (p / R) dR/dp, the % change of R per % of p.
    let mut rows: Vec<(usize, f64, f64)> = grad
        .iter()
        .enumerate()
        .map(|(i, g)| (i, *g, g * l.values[i] / rms))
        .collect();
    let out_name = &l.model.outputs[obj.output].name;
    if !rms.is_finite()
        || rows
            .iter()
            .any(|(_, g, e)| !g.is_finite() || !e.is_finite())
    {
        return fail(format!(
            "the band RMS of |{out_name}| over {}-{} Hz is {}: its elasticities are not defined (the response underflows or overflows in the band)",
            format_exact(obj.f1),
            format_exact(obj.f2),
            format_exact(rms)
        ));
    }
    rows.sort_by(|a, b| b.2.abs().total_cmp(&a.2.abs()));
    match args.format {
        TextOrJson::Json => {
            let list: Vec<_> = rows.iter().map(|(i, g, e)| json!({"param": names[*i], "value": l.values[*i], "d_rms": g, "elasticity": e})).collect();
            writeln!(
                out,
                "{}",
                serde_json::to_string_pretty(
                    &json!({"objective": args.objective, "rms": rms, "ranking": list})
                )
                .unwrap_or_default()
            )?;
        }
        TextOrJson::Text => {
            writeln!(
                out,
                "RMS of |{out_name}| over {}-{} Hz = {rms:.6}",
                obj.f1, obj.f2
            )?;
            writeln!(
                out,
                "{:>4}  {:<10}  {:>12}  {:>14}",
                "rank", "param", "elasticity", "dRMS/dp (SI)"
            )?;
            for (k, (i, g, e)) in rows.iter().enumerate() {
                writeln!(
                    out,
                    "{:>4}  {:<10}  {:>12.6}  {:>14.6e}",
                    k + 1,
                    names[*i],
                    e,
                    g
                )?;
            }
        }
    }
    Ok(())
}
