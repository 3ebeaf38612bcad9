//! The derivation against an explicit assembly written here from docs/reference-model.md's
//! point-displacement formulas (not by calling the derivation), for every
//! reference model at several elbow angles; and the matrices' structure.

use havoc_tests::{load, model_path};
use nalgebra::{DMatrix, SymmetricEigen};

const XQ: usize = 0;
const XR: usize = 1;
const XF: usize = 2;
const XW: usize = 3;
const XA: usize = 4;
const UX: usize = 5;
const UY: usize = 6;
const TH: usize = 7;
const N1: usize = 8;
const N2: usize = 9;
const XI: usize = 10;
/// The handle's column in the extended coordinates.
const X0: usize = 11;

struct Assembled {
    m: DMatrix<f64>,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
    kb: Vec<f64>,
    cb: Vec<f64>,
}

/// One element: its stretch as coefficients over (q, x0).
fn add(k_ext: &mut DMatrix<f64>, c_ext: &mut DMatrix<f64>, k: f64, c: f64, g: &[(usize, f64)]) {
    for &(i, gi) in g {
        for &(j, gj) in g {
            k_ext[(i, j)] += k * gi * gj;
            c_ext[(i, j)] += c * gi * gj;
        }
    }
}

fn assemble(variant: &str, beta_deg: f64, fp: f64, p: &dyn Fn(&str) -> f64) -> Assembled {
    let n = match variant {
        "hand8" => 8,
        "hand8_isolator" => 10,
        _ => 11,
    };
    let mut k = DMatrix::zeros(12, 12);
    let mut c = DMatrix::zeros(12, 12);
    let mut m = DMatrix::zeros(n, n);
    let (sb, cbeta) = (beta_deg.to_radians().sin(), beta_deg.to_radians().cos());
    let (du, lu) = (p("du"), p("Lu"));
    for (i, name) in [
        (XQ, "mq"),
        (XR, "mr"),
        (XF, "mf"),
        (XW, "mw"),
        (XA, "ma"),
        (UX, "mu"),
        (UY, "mu"),
    ] {
        m[(i, i)] = p(name);
    }
    m[(TH, TH)] = p("Iu");
    if n == 11 {
        m[(XI, XI)] = p("mi");
    }
    // Point displacements (docs/reference-model.md), as coefficient lists.
    let elbow_x = [(UX, 1.0), (TH, du * sb)];
    let elbow_y = [(UY, 1.0), (TH, -du * cbeta)];
    let shoulder_x = [(UX, 1.0), (TH, -(lu - du) * sb)];
    let shoulder_y = [(UY, 1.0), (TH, (lu - du) * cbeta)];
    let mut el = |kn: &str, cn: &str, g: Vec<(usize, f64)>| add(&mut k, &mut c, p(kn), p(cn), &g);
    if variant == "hand8" {
        el("Kq", "Cq", vec![(XQ, 1.0), (X0, -1.0)]);
        el("Kr", "Cr", vec![(XR, 1.0), (X0, -1.0)]);
    } else {
        el("Km1", "Cm1", vec![(N1, 1.0), (X0, -1.0)]);
        el("Km2", "Cm2", vec![(N2, 1.0), (X0, -1.0)]);
        el("Kq", "Cq", vec![(XQ, 1.0), (N1, -1.0)]);
        el("Kr", "Cr", vec![(XR, 1.0), (N2, -1.0)]);
    }
    el("Kqf", "Cqf", vec![(XF, 1.0), (XQ, -1.0)]);
    el("Krw", "Crw", vec![(XW, 1.0), (XR, -1.0)]);
    el("Kf", "Cf", vec![(XW, 1.0), (XF, -1.0)]);
    el("Kw", "Cw", vec![(XA, 1.0), (XW, -1.0)]);
    // Ka along x: elbow point x minus the forearm's elbow end (xa, 0).
    let mut ka: Vec<(usize, f64)> = elbow_x.to_vec();
    ka.push((XA, -1.0));
    el("Ka", "Ca", ka);
    // Ku across the upper arm, n = (−sin β, cos β).
    let mut ku: Vec<(usize, f64)> = Vec::new();
    for &(i, v) in &elbow_x {
        ku.push((i, -sb * v));
    }
    ku.push((XA, sb));
    for &(i, v) in &elbow_y {
        ku.push((i, cbeta * v));
    }
    // Merge the two TH contributions of Ku.
    let th: f64 = ku.iter().filter(|e| e.0 == TH).map(|e| e.1).sum();
    ku.retain(|e| e.0 != TH);
    ku.push((TH, th));
    el("Ku", "Cu", ku);
    el("Kv", "Cv", shoulder_x.to_vec());
    el("Kv", "Cv", shoulder_y.to_vec());
    el("Kt1", "Ct1", vec![(TH, 1.0)]);
    el("Kt2", "Ct2", vec![(TH, 1.0)]);
    if n == 11 {
        el("Ki", "Ci", vec![(XI, 1.0), (XA, -1.0)]);
    }
    // Preload: Fp Lu cos β on θ–θ, nothing else.
    k[(TH, TH)] += fp * lu * cbeta;
    let block = |a: &DMatrix<f64>| a.view((0, 0), (n, n)).into_owned();
    Assembled {
        m,
        kb: (0..n).map(|i| -k[(i, X0)]).collect(),
        cb: (0..n).map(|i| -c[(i, X0)]).collect(),
        k: block(&k),
        c: block(&c),
    }
}

fn close(name: &str, a: &[f64], b: &[f64], scale: f64) {
    assert_eq!(a.len(), b.len(), "{name}: sizes");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let tol = 1e-12 * x.abs().max(y.abs()) + 1e-15 * scale;
        assert!(
            (x - y).abs() <= tol,
            "{name}[{i}]: derived {x} vs assembled {y}"
        );
    }
}

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

#[test]
fn derived_equations_equal_the_explicit_assembly() {
    for variant in ["hand8", "hand8_isolator", "hand8_isolator_dva"] {
        let model = load(&model_path(variant));
        let eqs = havoc_model::derive(&model);
        for beta in [0.0f64, 30.0, 90.0, 135.0, 180.0] {
            for fp in [30.0, 0.0, 55.0] {
                let mut values = model.defaults();
                values[model.param_index("beta").unwrap()] = beta.to_radians();
                values[model.param_index("Fp").unwrap()] = fp;
                let p = |n: &str| values[model.param_index(n).unwrap()];
                let want = assemble(variant, beta, fp, &p);
                let got = eqs.evaluate(&values);
                let scale = |m: &DMatrix<f64>| m.amax();
                let tag = format!("{variant} beta={beta} Fp={fp}");
                close(
                    &format!("{tag} M"),
                    &got.m.to_dense(),
                    &row_major(&want.m),
                    scale(&want.m),
                );
                close(
                    &format!("{tag} C"),
                    &got.c.to_dense(),
                    &row_major(&want.c),
                    scale(&want.c),
                );
                close(
                    &format!("{tag} K"),
                    &got.k.to_dense(),
                    &row_major(&want.k),
                    scale(&want.k),
                );
                close(&format!("{tag} kb"), &got.kb, &want.kb, scale(&want.k));
                close(&format!("{tag} cb"), &got.cb, &want.cb, scale(&want.c));
            }
        }
    }
}

#[test]
fn matrices_are_symmetric_mass_definite_and_stiffness_semidefinite_without_preload() {
    for variant in ["hand8", "hand8_isolator", "hand8_isolator_dva"] {
        let model = load(&model_path(variant));
        let eqs = havoc_model::derive(&model);
        let n = eqs.n();
        for beta in [0.0, 30.0, 90.0, 135.0, 180.0] {
            let mut values = model.defaults();
            values[model.param_index("beta").unwrap()] = f64::to_radians(beta);
            values[model.param_index("Fp").unwrap()] = 0.0;
            let num = eqs.evaluate(&values);
            let massive: Vec<usize> = (0..n).filter(|&i| !eqs.massless[i]).collect();
            let mm = DMatrix::from_fn(massive.len(), massive.len(), |i, j| {
                num.m.at(massive[i], massive[j])
            });
            assert!(
                nalgebra::Cholesky::new(mm).is_some(),
                "{variant}: M not positive definite on massive DOFs"
            );
            for i in (0..n).filter(|&i| eqs.massless[i]) {
                assert!(
                    (0..n).all(|j| num.m.at(i, j) == 0.0),
                    "{variant}: a node has mass"
                );
            }
            let k = DMatrix::from_row_slice(n, n, &num.k.to_dense());
            let eig = SymmetricEigen::new(k.clone());
            let min = eig.eigenvalues.min();
            assert!(
                min >= -1e-12 * k.amax(),
                "{variant} beta={beta}: K has eigenvalue {min}"
            );
        }
    }
}

#[test]
fn the_preload_is_what_separates_beta_from_its_supplement() {
    // With Fp = 0, β and 180° − β mirror each other (same |T|); the push breaks that.
    let model = load(&model_path("hand8"));
    let eqs = havoc_model::derive(&model);
    let at = |beta: f64, fp: f64| {
        let mut v = model.defaults();
        v[model.param_index("beta").unwrap()] = f64::to_radians(beta);
        v[model.param_index("Fp").unwrap()] = fp;
        let mut s = havoc::Solver::new(&eqs, &v);
        s.response(2.0 * std::f64::consts::PI * 4.0)
            .unwrap()
            .outputs[2]
            .norm()
    };
    let (a, b) = (at(60.0, 0.0), at(120.0, 0.0));
    assert!((a - b).abs() < 1e-12 * a, "{a} vs {b}");
    let (a, b) = (at(60.0, 30.0), at(120.0, 30.0));
    assert!(
        (a - b).abs() > 1e-4 * a,
        "the preload should break the mirror: {a} vs {b}"
    );
}
