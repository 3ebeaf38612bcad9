//! The benchmark grid and the methods compared on it (hand8_isolator_dva,
//! beta = 135 deg, 1–500 Hz), shared by the criterion benches and `havoc-bench`;
//! the full study sweep ([`study`]); the measured peak flop rate.
#![warn(missing_docs)]

pub mod calibration;
pub mod fit;
pub mod montecarlo;
pub mod scaling;
pub mod study;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

havoc_macros::model!("../../models/hand8_isolator_dva.havoc");

/// The compiled model.
pub use hand8_isolator_dva as compiled;

/// The path of the benchmarked model.
pub const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../models/hand8_isolator_dva.havoc"
);

/// Angular frequencies of `points` uniform points from 1 to 500 Hz.
pub fn grid(points: usize) -> Vec<f64> {
    (0..points)
        .map(|i| 2.0 * std::f64::consts::PI * (1.0 + 499.0 * i as f64 / (points - 1) as f64))
        .collect()
}

/// The model's parameters at beta = 135 deg.
pub fn params() -> compiled::Params {
    compiled::Params {
        beta: 135f64.to_radians(),
        ..Default::default()
    }
}

/// The interpreter at the same parameters.
pub fn interpreter() -> havoc::Solver {
    let (loader, model) = havoc_model::load_model(std::path::Path::new(MODEL), None);
    let model = model.unwrap_or_else(|e| panic!("{}", loader.sources.render_all(&e)));
    let eqs = havoc_model::derive(&model);
    let mut v = model.defaults();
    v[model.param_index("beta").unwrap_or(0)] = 135f64.to_radians();
    havoc::Solver::new(&eqs, &v)
}

/// A plain dense LU of Z(ω) per point: the in-project baseline.
pub struct DenseLu {
    m: DMatrix<f64>,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
    kb: DVector<f64>,
    cb: DVector<f64>,
}

impl DenseLu {
    /// From the compiled model's matrices.
    pub fn new(p: &compiled::Params) -> DenseLu {
        let mats = compiled::matrices(p);
        let n = compiled::N_DOFS;
        let dm = |a: &[[f64; compiled::N_DOFS]; compiled::N_DOFS]| {
            DMatrix::from_fn(n, n, |i, j| a[i][j])
        };
        DenseLu {
            m: dm(&mats.m),
            c: dm(&mats.c),
            k: dm(&mats.k),
            kb: DVector::from_column_slice(&mats.kb),
            cb: DVector::from_column_slice(&mats.cb),
        }
    }

    /// |x_wrist| at ω.
    pub fn solve(&self, w: f64) -> Option<DVector<Complex64>> {
        let n = self.kb.len();
        let z = DMatrix::from_fn(n, n, |i, j| {
            Complex64::new(self.k[(i, j)] - w * w * self.m[(i, j)], w * self.c[(i, j)])
        });
        let b = DVector::from_fn(n, |i, _| Complex64::new(self.kb[i], w * self.cb[i]));
        z.lu().solve(&b)
    }
}

/// Independent accumulator chains per kernel of [`peak_gflops`]: enough to
/// cover the latency of the floating-point pipes.
const CHAINS: usize = 12;

/// The measured peak floating-point rate of one core, GFLOP/s: the best of
/// three mixes of independent vector operations — multiplies beside adds,
/// fused multiply-adds (two flops each), and fused multiply-adds beside adds
/// (which on CPUs with separate add pipes, such as AMD Zen, run at once) —
/// run through the same runtime dispatch as the batched solver so they use
/// the same SIMD width.
pub fn peak_gflops() -> f64 {
    use havoc_core::lanes::Simd;
    use pulp::WithSimd;
    use std::hint::black_box;
    use std::time::Instant;
    const ITERS: usize = 2_000_000;

    /// The operations of one step of each accumulator chain.
    #[derive(Clone, Copy, PartialEq)]
    enum Mix {
        MulBesideAdd,
        Fused,
        FusedBesideAdd,
    }
    /// Flops per second of one mix on the widest instruction set.
    struct Rate(Mix);
    impl WithSimd for Rate {
        type Output = f64;
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) -> f64 {
            let m = black_box(simd.splat_f64s(0.999_999_9));
            let a = black_box(simd.splat_f64s(1e-9));
            let flops_per_step = match self.0 {
                Mix::MulBesideAdd | Mix::Fused => 2,
                Mix::FusedBesideAdd => 3,
            };
            // Plain loops: a closure here would be compiled outside the
            // target-feature function and without its vector unit.
            let mut best = f64::INFINITY;
            for _ in 0..5 {
                let t = Instant::now();
                let mut p = [simd.splat_f64s(1.0); CHAINS];
                let mut s = [simd.splat_f64s(0.0); CHAINS];
                for _ in 0..ITERS {
                    for k in 0..CHAINS {
                        match self.0 {
                            Mix::MulBesideAdd => {
                                p[k] = simd.mul_f64s(p[k], m);
                                s[k] = simd.add_f64s(s[k], a);
                            }
                            Mix::Fused => p[k] = simd.mul_add_e_f64s(p[k], m, a),
                            Mix::FusedBesideAdd => {
                                p[k] = simd.mul_add_e_f64s(p[k], m, a);
                                s[k] = simd.add_f64s(s[k], a);
                            }
                        }
                    }
                }
                black_box((p, s));
                best = best.min(t.elapsed().as_secs_f64());
            }
            (flops_per_step * ITERS * CHAINS * S::F64_LANES) as f64 / best
        }
    }
    let arch = pulp::Arch::new();
    [Mix::MulBesideAdd, Mix::Fused, Mix::FusedBesideAdd]
        .into_iter()
        .map(|mix| arch.dispatch(Rate(mix)))
        .fold(0.0, f64::max)
        / 1e9
}
