//! `havoc modes FILE`: undamped and damped natural frequencies, damping
//! ratios and mode shapes.

use std::io::Write;

use serde_json::json;

use crate::common::{fail, load, Failure, ModelArgs, TextOrJson};

/// Arguments of `havoc modes`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Also print the damped mode shapes (magnitude and phase per DOF).
    #[arg(long)]
    shapes: bool,
    /// `text` (a summary) or `json` (every mode with its full shape: undamped shapes
    /// mass-normalised, damped shapes complex as [re, im] per DOF).
    #[arg(long, value_enum, default_value_t = TextOrJson::Text)]
    format: TextOrJson,
    /// List only the lowest K modes of each kind. Models above 300 DOFs are solved for their
    /// lowest modes only (by shift-invert Arnoldi on the sparse factor), 20 unless told; a K of
    /// a tenth of the DOFs or more takes the dense solvers (up to 3,000 DOFs).
    #[arg(long, value_name = "K")]
    count: Option<usize>,
}

/// The modes `modes` lists and how they were found.
struct Listed {
    undamped: havoc::modal::UndampedModes,
    damped: Vec<havoc::modal::DampedMode>,
    /// None for the dense eigensolvers (every mode); the Arnoldi residuals otherwise.
    arnoldi: Option<(f64, f64)>,
}

fn listed(
    l: &crate::common::Loaded,
    num: &havoc_model::Evaluated,
    count: Option<usize>,
) -> Result<Listed, Failure> {
    use havoc::lowest_modes as lowest;
    let error = |e: havoc::modal::ModalError| Failure::Error(format!("error: {e}"));
    // Many of a large model's modes are cheaper from the dense solvers (within their size) than
    // from a subspace of that many Arnoldi steps: 10.6 s against 2 minutes for every mode of a
    // 1,000-DOF chain.
    let many = count.is_some_and(|k| k.saturating_mul(10) >= num.n)
        && num.n <= havoc::modal::DENSE_ANALYSIS_MAX_DOFS;
    if num.n <= lowest::DENSE_MODES_MAX_DOFS || many {
        let mut undamped = havoc::modal::undamped_modes(num, &l.eqs.massless).map_err(error)?;
        let mut damped = havoc::modal::damped_modes(num, &l.eqs.massless).map_err(error)?;
        if let Some(k) = count {
            damped.truncate(k);
            let k = k.min(undamped.freqs_hz.len());
            undamped.freqs_hz.truncate(k);
            undamped.omega_sq.truncate(k);
            undamped.shapes = undamped.shapes.columns(0, k).into_owned();
        }
        return Ok(Listed {
            undamped,
            damped,
            arnoldi: None,
        });
    }
    let k = count.unwrap_or(lowest::DEFAULT_COUNT);
    let solver = havoc::Solver::new(&l.eqs, &l.values);
    let u = lowest::lowest_undamped_modes(&solver, &l.eqs.massless, k).map_err(error)?;
    let d = lowest::lowest_damped_modes(&solver, k).map_err(error)?;
    Ok(Listed {
        undamped: u.modes,
        damped: d.modes,
        arnoldi: Some((u.residual, d.residual)),
    })
}

/// Runs `havoc modes`.
pub fn run(args: &Args, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Failure> {
    let l = load(&args.model, err)?;
    if args.count == Some(0) {
        return fail("--count must be at least 1");
    }
    let num = l.eqs.evaluate(&l.values);
    let Listed {
        undamped,
        damped,
        arnoldi,
    } = listed(&l, &num, args.count)?;
    if arnoldi.is_some() {
        // The lowest modes are those nearest ω = 0: a mode a preload makes unstable can lie
        // beyond them (ω² far below 0), where the dense list would show it first. Say so.
        crate::common::warn_if_unstable(&l, err);
    }
    let names = &l.eqs.dofs;
    if args.format == TextOrJson::Json {
        let undamped_json: Vec<_> = (0..undamped.freqs_hz.len())
            .map(|k| {
                let col = undamped.shapes.column(k);
                json!({
                    // An unstable mode (ω² < 0) has no frequency: null, with its ω².
                    "natural_hz": (undamped.omega_sq[k] >= 0.0).then_some(undamped.freqs_hz[k]),
                    "omega_sq": undamped.omega_sq[k],
                    "shape": (0..num.n).map(|i| col[i]).collect::<Vec<f64>>(),
                })
            })
            .collect();
        let damped_json: Vec<_> = damped
            .iter()
            .map(|m| {
                json!({
                    "natural_hz": m.natural_hz,
                    "damped_hz": m.damped_hz,
                    "damping_ratio": m.damping_ratio,
                    "shape": m.shape.iter().map(|v| [v.re, v.im]).collect::<Vec<_>>(),
                })
            })
            .collect();
        let doc = json!({
            "model": l.model.name,
            "dofs": names,
            "massless": l.eqs.massless,
            "undamped": undamped_json,
            "damped": damped_json,
            "method": if arnoldi.is_some() { "arnoldi" } else { "dense" },
            "relative_residual": arnoldi.map(|(u, d)| u.max(d)),
        });
        writeln!(
            out,
            "{}",
            serde_json::to_string_pretty(&doc).unwrap_or_default()
        )?;
        return Ok(());
    }
    let fmt = havoc_model::units::format_number;
    writeln!(
        out,
        "model {}: {} DOFs ({} massless)",
        l.model.name,
        num.n,
        l.eqs.massless.iter().filter(|m| **m).count()
    )?;
    if let Some((u, d)) = arnoldi {
        writeln!(
            out,
            "the lowest {} modes of each kind, by shift-invert Arnoldi on the sparse factor (relative residuals at most {u:.1e} undamped, {d:.1e} damped)",
            undamped.freqs_hz.len(),
        )?;
    }
    writeln!(
        out,
        "\nundamped modes (K phi = w^2 M phi, massless nodes condensed):"
    )?;
    writeln!(
        out,
        "  {:>3}  {:>14}  largest DOFs of the mass-normalised shape",
        "#", "f_n (Hz)"
    )?;
    if undamped.freqs_hz.is_empty() {
        writeln!(out, "  none: no DOF has mass")?;
    }
    for (k, f) in undamped.freqs_hz.iter().enumerate() {
        let col = undamped.shapes.column(k);
        let mut idx: Vec<usize> = (0..num.n).collect();
        idx.sort_by(|&a, &b| col[b].abs().total_cmp(&col[a].abs()));
        let top: Vec<String> = idx
            .iter()
            .take(3)
            .map(|&i| format!("{} {:+.4}", names[i], col[i]))
            .collect();
        let f = if undamped.omega_sq[k] < 0.0 {
            format!("unstable (w^2 = {})", fmt(undamped.omega_sq[k]))
        } else {
            fmt(*f)
        };
        writeln!(out, "  {:>3}  {:>14}  {}", k + 1, f, top.join(", "))?;
    }
    writeln!(
        out,
        "\ndamped modes (eigenvalues of the first-order system):"
    )?;
    writeln!(
        out,
        "  {:>3}  {:>14}  {:>14}  {:>12}",
        "#", "f_n (Hz)", "f_d (Hz)", "zeta"
    )?;
    for (k, m) in damped.iter().enumerate() {
        writeln!(
            out,
            "  {:>3}  {:>14}  {:>14}  {:>12}",
            k + 1,
            fmt(m.natural_hz),
            fmt(m.damped_hz),
            fmt(m.damping_ratio)
        )?;
        if args.shapes {
            for (i, v) in m.shape.iter().enumerate() {
                writeln!(
                    out,
                    "         {:<12} |phi| {:>10.6}  phase {:>9.3} deg",
                    names[i],
                    v.norm(),
                    v.arg().to_degrees()
                )?;
            }
        }
    }
    Ok(())
}
