//! `havoc tune-dva FILE --absorber NAME --objective (rms|peak):OUTPUT:F1:F2`:
//! Den Hartog's tuning, then a gradient search on the real objective.

use std::io::Write;
use std::path::PathBuf;

use havoc::tuning::{self, Kind};
use havoc_model::units;

use crate::common::{fail, load, Failure, ModelArgs, TextOrJson};

/// Arguments of `havoc tune-dva`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// The absorber's link (its mass, stiffness and damping are tuned).
    #[arg(long)]
    absorber: String,
    /// What to minimise: `rms:OUTPUT:F1:F2` or `peak:OUTPUT:F1:F2` (Hz), or what to
    /// maximise: `reduction:OUTPUT:F1:F2:BASE.havoc`, the % drop of the band RMS against a
    /// base model at the same conditions (the base must not hold the absorber).
    #[arg(long)]
    objective: String,
    /// Tune the absorber's mass too, up to this mass: kg, or a value with
    /// its unit (`0.3`, `0.3 kg`, `250 g`).
    #[arg(long, value_name = "KG")]
    mass_max: Option<String>,
    /// Keep the absorber's natural frequency sqrt(k/m) within `F1:F2` (Hz).
    #[arg(long, value_name = "F1:F2")]
    freq_range: Option<String>,
    /// Write the model with the tuned values here.
    #[arg(short, long, value_name = "TUNED.havoc")]
    output: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = TextOrJson::Text)]
    format: TextOrJson,
}

/// Parses `--freq-range F1:F2` (Hz).
fn parse_range(text: &str) -> Result<(f64, f64), Failure> {
    use crate::common::parse_hz;
    match text
        .split_once(':')
        .map(|(a, b)| (parse_hz(a), parse_hz(b)))
    {
        Some((Some(f1), Some(f2))) if f1 > 0.0 && f2 >= f1 => Ok((f1, f2)),
        Some((Some(_), Some(_))) => Err(Failure::Error(format!(
            "error: --freq-range {text}: the range must satisfy 0 < F1 <= F2"
        ))),
        _ => Err(Failure::Error(format!(
            "error: --freq-range {text}: expected F1:F2, two frequencies in Hz"
        ))),
    }
}

/// Runs `havoc tune-dva`.
pub fn run(args: &Args, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Failure> {
    let l = load(&args.model, err)?;
    havoc::modal::require_dense("absorber tuning (dense modes and sensitivities)", l.eqs.n())
        .map_err(|e| Failure::Error(format!("error: {e}")))?;
    crate::common::warn_if_unstable(&l, err);
    let goal = crate::goal::parse("--objective", &args.objective, &l.model, err)?;
    let objective = *goal.band();
    let abs = tuning::find_absorber(&l.model, &args.absorber)
        .map_err(|e| Failure::Error(format!("error: --absorber {}: {e}", args.absorber)))?;
    // With a base that the absorber does not change, the largest reduction is the
    // smallest RMS of the model, which is what the search minimises.
    if let havoc::objective::Goal::Reduction { base, .. } = &goal {
        if let Some(p) = [abs.mass, abs.stiffness, abs.damping]
            .into_iter()
            .find(|&p| base.depends_on(p))
        {
            return fail(format!(
                "--objective {}: the base model `{}` has the absorber's parameter `{}`, so the reduction is not measured against a fixed base",
                args.objective, base.name, l.model.params[p].name
            ));
        }
    }
    let mass_max = match &args.mass_max {
        None => None,
        Some(text) => {
            let m = match text.trim().parse::<f64>() {
                Ok(kg) => kg,
                Err(_) => havoc_model::settings::parse_quantity(&l.model, abs.mass, text)
                    .map_err(|e| Failure::Error(format!("error: --mass-max {text}: {e}")))?,
            };
            if !(m.is_finite() && m > 0.0) {
                return fail(format!(
                    "--mass-max {text}: the mass budget must be a positive mass"
                ));
            }
            Some(m)
        }
    };
    let frequency_range = match &args.freq_range {
        None => None,
        Some(text) => Some(parse_range(text)?),
    };
    if let Some(path) = &args.output {
        // Before the search, which takes a while: never write over the model read.
        crate::common::check_writable(path)?;
    }
    let limits = tuning::Limits {
        mass_max,
        frequency_range,
    };
    let t = tuning::tune(&l.eqs, &l.values, &abs, &objective, &limits)
        .map_err(|e| Failure::Error(format!("error: {e}")))?;
    let name = |i: usize| l.model.params[i].name.clone();
    // The reduction against the base before and after (the base does not move).
    let reduction = match goal.base_rms(&l.values) {
        None => None,
        Some(b) => {
            let b = b.map_err(|e| Failure::Error(format!("error: {e}")))?;
            Some((
                goal.combine(t.objective_before, Some(b)),
                goal.combine(t.objective_after, Some(b)),
            ))
        }
    };
    let kind = if objective.kind == Kind::Rms {
        "rms"
    } else {
        "peak"
    };
    let out_name = &l.model.outputs[objective.output].name;
    if let Some(path) = &args.output {
        // The conditions tuned under (`--set`) become the written model's defaults too, so
        // that the file evaluates to the reported objective as it is.
        let mut written: Vec<(usize, f64)> = args
            .model
            .set
            .iter()
            .filter_map(|s| havoc_model::settings::parse_setting(&l.model, s).ok())
            .map(|(i, _)| (i, l.values[i]))
            .collect();
        written.retain(|&(i, _)| ![abs.mass, abs.stiffness, abs.damping].contains(&i));
        written.extend([
            (abs.mass, t.mass),
            (abs.stiffness, t.stiffness),
            (abs.damping, t.damping),
        ]);
        let conditions = if args.model.set.is_empty() {
            String::new()
        } else {
            format!(" under --set {}", args.model.set.join(" --set "))
        };
        crate::common::write_with_defaults(
            &args.model.file,
            path,
            &l.model,
            &written,
            &format!(
                "// Tuned by `havoc tune-dva` for {}{conditions}.",
                args.objective
            ),
        )?;
    }
    match args.format {
        TextOrJson::Json => {
            let doc = serde_json::json!({
                "objective": args.objective,
                "primary_hz": t.start.primary_hz,
                "modal_mass_kg": t.start.modal_mass,
                "mu": t.start.mu,
                "den_hartog": {"stiffness": t.start.stiffness, "damping": t.start.damping, "zeta": t.start.zeta, "absorber_hz": t.start.absorber_hz},
                "before": t.objective_before,
                "den_hartog_objective": t.objective_start,
                "after": t.objective_after,
                "tuned": {name(abs.mass): t.mass, name(abs.stiffness): t.stiffness, name(abs.damping): t.damping},
                "evaluations": t.evaluations,
                "found_from": t.found_from.describe(),
                "absorber_hz": t.absorber_hz,
                "absorber_zeta": t.absorber_zeta,
                "at_bound": t.at_bound,
                "bounds": t.bounds.iter().map(|b| b.describe()).collect::<Vec<_>>(),
                "reduction_before_pct": reduction.map(|r| r.0),
                "reduction_after_pct": reduction.map(|r| r.1),
            });
            writeln!(
                out,
                "{}",
                serde_json::to_string_pretty(&doc)
                    .map_err(|e| Failure::Error(format!("error: {e}")))?
            )?;
        }
        TextOrJson::Text => {
            let f = units::format_number;
            writeln!(
                out,
                "absorber `{}` on `{}`: {kind} of |{out_name}| over {}-{} Hz",
                args.absorber,
                l.model.dofs[abs.attachment].name,
                f(objective.f1),
                f(objective.f2)
            )?;
            writeln!(
                out,
                "primary mode {} Hz, modal mass {} kg, mass ratio {}",
                f(t.start.primary_hz),
                f(t.start.modal_mass),
                f(t.start.mu)
            )?;
            writeln!(
                out,
                "Den Hartog: {} = {} N/m, {} = {} N*s/m (f_a {} Hz, zeta {})",
                name(abs.stiffness),
                f(t.start.stiffness),
                name(abs.damping),
                f(t.start.damping),
                f(t.start.absorber_hz),
                f(t.start.zeta)
            )?;
            writeln!(
                out,
                "tuned:      {} = {} kg, {} = {} N/m, {} = {} N*s/m",
                name(abs.mass),
                f(t.mass),
                name(abs.stiffness),
                f(t.stiffness),
                name(abs.damping),
                f(t.damping)
            )?;
            writeln!(
                out,
                "objective:  before {}, Den Hartog {}, after {} ({} gradient evaluations)",
                f(t.objective_before),
                f(t.objective_start),
                f(t.objective_after),
                t.evaluations
            )?;
            writeln!(
                out,
                "            absorber frequency {} Hz, damping ratio {}; found from {}",
                f(t.absorber_hz),
                f(t.absorber_zeta),
                t.found_from.describe(),
            )?;
            if let Some((before, after)) = reduction {
                writeln!(
                    out,
                    "reduction:  before {} %, after {} % (of the band RMS against the base)",
                    f(before),
                    f(after)
                )?;
            }
            for b in &t.bounds {
                let note = if *b == tuning::BoundHit::MassBudget {
                    ""
                } else {
                    " (a wider range may do better)"
                };
                writeln!(out, "            at a bound: {}{note}", b.describe())?;
            }
            if let Some(p) = &args.output {
                writeln!(out, "wrote {}", p.display())?;
            }
        }
    }
    Ok(())
}
