//! Undamped modal analysis: natural frequencies and mode shapes of (K, M).
//!
//! Massless junction nodes carry no inertia, so they are condensed out
//! statically first (K_red = K_mm − K_mn K_nn⁻¹ K_nm); the symmetric-definite
//! problem K φ = ω² M φ on the massive DOFs is then reduced by the Cholesky
//! factor of M to a symmetric eigenproblem.

use nalgebra::{DMatrix, DVector};

use havoc_model::Evaluated;

/// Undamped modes, sorted by frequency.
#[derive(Clone, Debug)]
pub struct UndampedModes {
    /// Natural frequencies (Hz); 0 for a rigid-body mode.
    pub freqs_hz: Vec<f64>,
    /// Mass-normalised mode shapes over all DOFs (columns), massless nodes
    /// following statically.
    pub shapes: DMatrix<f64>,
}

fn matrix(n: usize, data: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(n, n, data)
}

/// Computes the undamped modes; `massless[i]` marks junction nodes.
pub fn undamped_modes(sys: &Evaluated, massless: &[bool]) -> Result<UndampedModes, String> {
    let n = sys.n;
    let k = matrix(n, &sys.k);
    let m = matrix(n, &sys.m);
    let massive: Vec<usize> = (0..n).filter(|&i| !massless[i]).collect();
    let nodes: Vec<usize> = (0..n).filter(|&i| massless[i]).collect();
    let pick = |a: &DMatrix<f64>, rows: &[usize], cols: &[usize]| {
        DMatrix::from_fn(rows.len(), cols.len(), |i, j| a[(rows[i], cols[j])])
    };
    let kmm = pick(&k, &massive, &massive);
    let mmm = pick(&m, &massive, &massive);
    // Static condensation: x_n = T x_m with T = −K_nn⁻¹ K_nm.
    let transfer = if nodes.is_empty() {
        DMatrix::zeros(0, massive.len())
    } else {
        let knn = pick(&k, &nodes, &nodes);
        let knm = pick(&k, &nodes, &massive);
        let lu = knn.lu();
        lu.solve(&(-knm)).ok_or(
            "a massless node has no static stiffness path, so it cannot be condensed out of the undamped problem",
        )?
    };
    let kred = if nodes.is_empty() {
        kmm
    } else {
        let kmn = pick(&k, &massive, &nodes);
        kmm + kmn * &transfer
    };
    let chol = nalgebra::Cholesky::new(mmm)
        .ok_or("the mass matrix is not positive definite on the massive DOFs")?;
    let l = chol.l();
    let linv = l
        .clone()
        .try_inverse()
        .ok_or("the mass matrix is singular")?;
    let a = &linv * kred * linv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = nalgebra::SymmetricEigen::new(a);
    let mut idx: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    idx.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let mut freqs = Vec::with_capacity(idx.len());
    let mut shapes = DMatrix::zeros(n, idx.len());
    for (col, &i) in idx.iter().enumerate() {
        let lambda = eig.eigenvalues[i].max(0.0);
        freqs.push(lambda.sqrt() / (2.0 * std::f64::consts::PI));
        // φ_m = L⁻ᵀ y, then the nodes follow statically.
        let y: DVector<f64> = eig.eigenvectors.column(i).into();
        let phi_m = linv.transpose() * y;
        let phi_n = &transfer * &phi_m;
        for (a, &dof) in massive.iter().enumerate() {
            shapes[(dof, col)] = phi_m[a];
        }
        for (a, &dof) in nodes.iter().enumerate() {
            shapes[(dof, col)] = phi_n[a];
        }
    }
    Ok(UndampedModes {
        freqs_hz: freqs,
        shapes,
    })
}
