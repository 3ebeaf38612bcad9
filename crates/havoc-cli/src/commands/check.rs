//! `havoc check FILE`: diagnostics, or a summary.

use std::io::Write;
use std::path::PathBuf;

use havoc_model::model::{Coupling, DofKind};

use crate::common::{load_checked, Failure};

/// Arguments of `havoc check`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The model file (.havoc).
    pub file: PathBuf,
    /// Which model of the file (default: the last one it declares).
    #[arg(long)]
    pub model: Option<String>,
}

/// Runs `havoc check`.
pub fn run(args: &Args, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Failure> {
    let model = load_checked(&args.file, args.model.as_deref(), err)?;
    crate::common::warn_undriven(&model, &havoc_model::derive(&model), err);
    crate::common::warn_inert_preloads(&model, err);
    let lineage = if model.lineage.len() > 1 {
        format!(
            " (extends {})",
            model.lineage[..model.lineage.len() - 1].join(" <- ")
        )
    } else {
        String::new()
    };
    writeln!(
        out,
        "{}: model `{}`{lineage} is valid",
        args.file.display(),
        model.name
    )?;
    let massless = model
        .dofs
        .iter()
        .filter(|d| matches!(d.kind, DofKind::Node(_)))
        .count();
    writeln!(
        out,
        "  {}{}: {}",
        plural(model.dofs.len(), "DOF"),
        if massless > 0 {
            format!(" ({massless} massless)")
        } else {
            String::new()
        },
        model.dof_names().join(", ")
    )?;
    writeln!(
        out,
        "  {}: {}",
        plural(model.params.len(), "parameter"),
        model.param_names().join(", ")
    )?;
    let torsion = model
        .elements
        .iter()
        .filter(|e| matches!(e.coupling, Coupling::Torsion(..)))
        .count();
    writeln!(
        out,
        "  {} ({} translational, {torsion} torsional), {}, {}",
        plural(model.elements.len(), "element"),
        model.elements.len() - torsion,
        plural(model.bodies.len(), "body"),
        plural(model.preloads.len(), "preload")
    )?;
    writeln!(
        out,
        "  {}: {}",
        plural(model.outputs.len(), "output"),
        model
            .outputs
            .iter()
            .map(|o| o.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    )?;
    Ok(())
}

fn plural(n: usize, word: &str) -> String {
    match (n, word) {
        (1, _) => format!("1 {word}"),
        (_, "body") => format!("{n} bodies"),
        _ => format!("{n} {word}s"),
    }
}
