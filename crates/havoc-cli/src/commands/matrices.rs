//! `havoc matrices FILE --format json`: the evaluated equations in SI.

use std::io::Write;
use std::path::PathBuf;

use serde_json::json;

use crate::common::{load, with_output, Failure, ModelArgs};

/// Output formats of `havoc matrices`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default)]
pub enum Format {
    /// `{"dofs", "M", "C", "K", "kb", "cb", ...}`
    #[default]
    Json,
    /// A MATLAB .mat file (needs `-o`): `M`, `C`, `K`, `kb`, `cb`, `kbb`, `cbb`, `mbb`, `dofs`
    /// (a cell array), `model`, and each output's coefficient row `out_<NAME>`.
    Mat,
}

/// Arguments of `havoc matrices`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Json)]
    format: Format,
    /// Write to this file instead of standard output.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

/// Runs `havoc matrices`.
pub fn run(args: &Args, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Failure> {
    let l = load(&args.model, err)?;
    havoc::modal::require_dense("`havoc matrices` (dense M, C and K)", l.eqs.n())
        .map_err(|e| Failure::Error(format!("error: {e}")))?;
    let num = l.eqs.evaluate(&l.values);
    let n = num.n;
    let rows =
        |flat: &[f64]| -> Vec<Vec<f64>> { flat.chunks(n.max(1)).map(<[f64]>::to_vec).collect() };
    let outputs: serde_json::Map<String, serde_json::Value> = l
        .model
        .outputs
        .iter()
        .enumerate()
        .map(|(o, out)| (out.name.clone(), json!(num.outputs[o * n..(o + 1) * n])))
        .collect();
    if matches!(args.format, Format::Mat) {
        let Some(path) = args.output.as_deref() else {
            return crate::common::fail(
                "--format mat writes a binary file: give it with -o FILE.mat",
            );
        };
        crate::common::check_writable(path)?;
        let mat = crate::mat::matrix;
        let mut vars = vec![
            ("model".to_string(), crate::mat::text(&l.model.name)),
            (
                "dofs".to_string(),
                crate::mat::strings(&l.model.dof_names())?,
            ),
            ("M".to_string(), mat(n, n, &num.m.to_dense())?),
            ("C".to_string(), mat(n, n, &num.c.to_dense())?),
            ("K".to_string(), mat(n, n, &num.k.to_dense())?),
            ("kb".to_string(), crate::mat::column(&num.kb)?),
            ("cb".to_string(), crate::mat::column(&num.cb)?),
            ("kbb".to_string(), crate::mat::scalar(num.kbb)?),
            ("cbb".to_string(), crate::mat::scalar(num.cbb)?),
            ("mbb".to_string(), crate::mat::scalar(num.mbb)?),
        ];
        for (o, output) in l.model.outputs.iter().enumerate() {
            vars.push((
                format!("out_{}", output.name),
                mat(1, n, &num.outputs[o * n..(o + 1) * n])?,
            ));
            if num.output_offsets[o] != 0.0 {
                vars.push((
                    format!("offset_{}", output.name),
                    crate::mat::scalar(num.output_offsets[o])?,
                ));
            }
        }
        crate::mat::write(path, vars)?;
        writeln!(out, "wrote {}", path.display())?;
        return Ok(());
    }
    let doc = json!({
        "model": l.model.name,
        "dofs": l.model.dof_names(),
        "M": rows(&num.m.to_dense()),
        "C": rows(&num.c.to_dense()),
        "K": rows(&num.k.to_dense()),
        "kb": num.kb,
        "cb": num.cb,
        "kbb": num.kbb,
        "cbb": num.cbb,
        "mbb": num.mbb,
        "outputs": outputs,
        // Each output is its row over the DOFs plus this times the input's own motion
        // (−1 for a motion relative to the input).
        "output_offsets": l
            .model
            .outputs
            .iter()
            .zip(&num.output_offsets)
            .map(|(o, v)| (o.name.clone(), json!(v)))
            .collect::<serde_json::Map<_, _>>(),
        "massless": l.eqs.massless,
    });
    with_output(args.output.as_deref(), out, |w| {
        serde_json::to_writer_pretty(&mut *w, &doc)?;
        writeln!(w)
    })
}
