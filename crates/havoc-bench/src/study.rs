//! The full study sweep as a benchmark: |HTW|, |HTF|, |HTU| of the three
//! compiled variants at every elbow angle and frequency, streamed to a writer
//! one (variant, angle) row block at a time so memory stays flat.

use std::io::{self, Write};

use rayon::prelude::*;

use crate::hand8_isolator_dva;

havoc_macros::model!("../../models/hand8.havoc");
havoc_macros::model!("../../models/hand8_isolator.havoc");

/// The three variants, in the order they are streamed.
pub const VARIANTS: [&str; 3] = ["hand8", "hand8_isolator", "hand8_isolator_dva"];

/// The sweep's grid.
#[derive(Clone, Debug)]
pub struct StudyGrid {
    /// Elbow angles (deg).
    pub angles_deg: Vec<f64>,
    /// Frequencies (Hz).
    pub freqs_hz: Vec<f64>,
}

impl StudyGrid {
    /// The full study: every degree 0–180, 5,000 log-spaced frequencies 1–500 Hz.
    pub fn full() -> StudyGrid {
        StudyGrid::new(181, 5_000)
    }

    /// `angles` angles evenly over 0–180° and `freqs` log-spaced 1–500 Hz.
    pub fn new(angles: usize, freqs: usize) -> StudyGrid {
        let spread = |k: usize, n: usize| k as f64 / (n.max(2) - 1) as f64;
        StudyGrid {
            angles_deg: (0..angles).map(|k| 180.0 * spread(k, angles)).collect(),
            freqs_hz: (0..freqs).map(|k| 500f64.powf(spread(k, freqs))).collect(),
        }
    }

    /// Number of (variant, angle, frequency) points.
    pub fn points(&self) -> usize {
        VARIANTS.len() * self.angles_deg.len() * self.freqs_hz.len()
    }
}

/// |HTW|, |HTF|, |HTU| of one variant at one angle over `omegas`, encoded as
/// little-endian f64 triples into `bytes` (replacing what it held).
fn block(variant: usize, beta: f64, omegas: &[f64], bytes: &mut Vec<u8>) {
    bytes.clear();
    macro_rules! run {
        ($m:ident) => {{
            let p = $m::Params {
                beta,
                ..Default::default()
            };
            let prepared = $m::Prepared::new(&p);
            let mut out = [$m::Outputs::default(); $m::LANES * 64];
            for w in omegas.chunks(out.len()) {
                prepared.outputs_batched(w, &mut out);
                for o in &out[..w.len()] {
                    // |z| as sqrt(|z|²): hypot's overflow guard is not needed
                    // for ratios of order one and costs more than the solve.
                    for z in [o.HTW, o.HTF, o.HTU] {
                        bytes.extend_from_slice(&z.norm_sqr().sqrt().to_le_bytes());
                    }
                }
            }
        }};
    }
    match variant {
        0 => run!(hand8),
        1 => run!(hand8_isolator),
        _ => run!(hand8_isolator_dva),
    }
}

/// Runs the sweep, writing for each variant (in [`VARIANTS`] order), each angle
/// and each frequency |HTW|, |HTF|, |HTU| as little-endian f64 to `sink`.
/// `parallel` spreads the (variant, angle) blocks over rayon's pool; the
/// stream's order is the same either way. Memory: a few blocks of rows.
pub fn sweep(grid: &StudyGrid, parallel: bool, sink: &mut impl Write) -> io::Result<()> {
    let omegas: Vec<f64> = grid
        .freqs_hz
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f)
        .collect();
    let tasks: Vec<(usize, f64)> = (0..VARIANTS.len())
        .flat_map(|v| grid.angles_deg.iter().map(move |a| (v, a.to_radians())))
        .collect();
    if parallel {
        // Blocks are computed a window at a time in parallel, then written in
        // order; each slot keeps its buffer across windows.
        let window = 4 * rayon::current_num_threads();
        let mut slots = vec![Vec::new(); window];
        for chunk in tasks.chunks(window) {
            slots
                .par_iter_mut()
                .zip(chunk)
                .for_each(|(bytes, &(v, beta))| block(v, beta, &omegas, bytes));
            for bytes in &slots[..chunk.len()] {
                sink.write_all(bytes)?;
            }
        }
    } else {
        let mut bytes = Vec::new();
        for &(v, beta) in &tasks {
            block(v, beta, &omegas, &mut bytes);
            sink.write_all(&bytes)?;
        }
    }
    sink.flush()
}

/// Peak resident memory of this process so far (bytes), from /proc; None
/// where that is not available.
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}
