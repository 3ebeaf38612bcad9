//! The benchmark grid and the methods compared on it (hand8_isolator_dva,
//! beta = 135 deg, 1–500 Hz), shared by the criterion benches and `havoc-bench`.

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
