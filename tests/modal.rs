//! Modal analysis against closed forms and an independent eigen route.

use havoc::modal::{damped_modes, undamped_modes};
use havoc_tests::{havoc, load, model_path, rel};
use nalgebra::DMatrix;

const TAU: f64 = 2.0 * std::f64::consts::PI;

#[test]
fn sdof_natural_and_damped_frequency() {
    let model = load(&model_path("sdof"));
    let eqs = havoc_model::derive(&model);
    let num = eqs.evaluate(&model.defaults());
    let (m, k, c): (f64, f64, f64) = (1.0, 4.0e4, 40.0);
    let fn_ = (k / m).sqrt() / TAU;
    let zeta = c / (2.0 * (k * m).sqrt());
    let u = undamped_modes(&num, &eqs.massless).unwrap();
    assert!(rel(u.freqs_hz[0], fn_) < 1e-12);
    let d = damped_modes(&num, &eqs.massless).unwrap();
    assert_eq!(d.len(), 1);
    assert!(rel(d[0].natural_hz, fn_) < 1e-10);
    assert!(rel(d[0].damping_ratio, zeta) < 1e-10);
    assert!(rel(d[0].damped_hz, fn_ * (1.0 - zeta * zeta).sqrt()) < 1e-10);
}

#[test]
fn two_dof_chain_roots_of_the_characteristic_quadratic() {
    let model = load(&model_path("chain2"));
    let eqs = havoc_model::derive(&model);
    let num = eqs.evaluate(&model.defaults());
    let (m1, m2, k1, k2): (f64, f64, f64, f64) = (0.5, 0.2, 2.0e4, 8.0e3);
    // det(K − λM) = m1 m2 λ² − (m1 k2 + m2 (k1 + k2)) λ + k1 k2
    let (a, b, c) = (m1 * m2, -(m1 * k2 + m2 * (k1 + k2)), k1 * k2);
    let disc = (b * b - 4.0 * a * c).sqrt();
    let l1 = (-b - disc) / (2.0 * a);
    let l2 = (-b + disc) / (2.0 * a);
    let u = undamped_modes(&num, &eqs.massless).unwrap();
    assert!(rel(u.freqs_hz[0], l1.sqrt() / TAU) < 1e-12);
    assert!(rel(u.freqs_hz[1], l2.sqrt() / TAU) < 1e-12);
    // Mass-normalised shapes: φᵀ M φ = 1 and φᵀ K φ = ω².
    let mm = DMatrix::from_row_slice(2, 2, &num.m.to_dense());
    let kk = DMatrix::from_row_slice(2, 2, &num.k.to_dense());
    for (i, l) in [l1, l2].iter().enumerate() {
        let phi = u.shapes.column(i);
        assert!(((phi.transpose() * &mm * phi)[(0, 0)] - 1.0).abs() < 1e-12);
        assert!(rel((phi.transpose() * &kk * phi)[(0, 0)], *l) < 1e-10);
    }
}

/// ω² from the eigenvalues of K⁻¹M: μ = 1/ω², and massless DOFs give μ = 0.
fn independent_frequencies(num: &havoc_model::Evaluated) -> Vec<f64> {
    let n = num.n;
    let k = DMatrix::from_row_slice(n, n, &num.k.to_dense());
    let m = DMatrix::from_row_slice(n, n, &num.m.to_dense());
    let kinv_m = k.try_inverse().unwrap() * m;
    let mus = kinv_m.complex_eigenvalues();
    let largest = mus.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let mut f: Vec<f64> = mus
        .iter()
        .filter(|z| z.norm() > 1e-9 * largest)
        .map(|z| (1.0 / z.re).sqrt() / TAU)
        .collect();
    f.sort_by(f64::total_cmp);
    f
}

#[test]
fn reference_models_match_an_independent_eigen_computation() {
    for variant in ["hand8", "hand8_isolator", "hand8_isolator_dva"] {
        let model = load(&model_path(variant));
        let eqs = havoc_model::derive(&model);
        for beta in [0.0f64, 90.0, 135.0] {
            let mut v = model.defaults();
            v[model.param_index("beta").unwrap()] = beta.to_radians();
            let num = eqs.evaluate(&v);
            let want = independent_frequencies(&num);
            let got = undamped_modes(&num, &eqs.massless).unwrap().freqs_hz;
            assert_eq!(got.len(), want.len(), "{variant}");
            for (g, w) in got.iter().zip(&want) {
                assert!(rel(*g, *w) < 1e-9, "{variant} beta={beta}: {g} vs {w}");
            }
            // Damped modes: every eigenvalue λ makes Z(λ) = K + λC + λ²M singular.
            let n = num.n;
            for mode in damped_modes(&num, &eqs.massless).unwrap() {
                let l = mode.eigenvalue;
                let z = DMatrix::from_fn(n, n, |i, j| {
                    num.k.at(i, j) + l * num.c.at(i, j) + l * l * num.m.at(i, j)
                });
                let x = nalgebra::DVector::from_vec(mode.shape.clone());
                let residual = (&z * &x).norm() / (z.norm() * x.norm());
                assert!(residual < 1e-9, "{variant}: residual {residual} at {l}");
            }
        }
    }
}

#[test]
fn modes_command_prints_both_kinds() {
    let run = havoc(&["modes", model_path("sdof").to_str().unwrap()]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run.stdout.contains("31.8309886184"), "{}", run.stdout);
    assert!(run.stdout.contains("damped modes"));
}

#[test]
fn a_rigid_body_mode_is_exactly_zero() {
    // Two masses joined by a spring, held to the base by a damper only: the
    // translation of the pair has no stiffness. det(λ²M + λC + K) =
    // λ (2λ³ + 10·2λ² + 3kλ + 10k) for m = 1, 2 kg, c = 10 N·s/m, k = 1000 N/m.
    let model = load(&havoc_tests::root().join("tests/fixtures/free_pair.havoc"));
    let eqs = havoc_model::derive(&model);
    let num = eqs.evaluate(&model.defaults());
    let u = undamped_modes(&num, &eqs.massless).unwrap();
    assert_eq!(u.freqs_hz[0], 0.0);
    assert!(rel(u.freqs_hz[1], 1500f64.sqrt() / TAU) < 1e-12);
    let d = damped_modes(&num, &eqs.massless).unwrap();
    assert_eq!(d[0].natural_hz, 0.0);
    assert_eq!(d[0].eigenvalue, num_complex::Complex64::new(0.0, 0.0));
    let cubic = |l: num_complex::Complex64| 2.0 * l * l * l + 20.0 * l * l + 3000.0 * l + 10000.0;
    // The cubic's roots: one real, one pair, listed once each.
    assert_eq!(d.len(), 3);
    for mode in &d[1..] {
        let l = mode.eigenvalue;
        assert!(cubic(l).norm() < 1e-9 * 10000.0, "{l}");
    }
}

#[test]
fn a_model_of_massless_nodes_has_first_order_modes_only() {
    let path = havoc_tests::root().join("tests/fixtures/nodes_only.havoc");
    let model = load(&path);
    let eqs = havoc_model::derive(&model);
    let num = eqs.evaluate(&model.defaults());
    let u = undamped_modes(&num, &eqs.massless).unwrap();
    assert!(u.freqs_hz.is_empty());
    assert_eq!(u.shapes.shape(), (2, 0));
    // Each node: c q' + k q = k x0 + c x0', eigenvalue -k/c.
    let d = damped_modes(&num, &eqs.massless).unwrap();
    let mut got: Vec<f64> = d.iter().map(|m| m.eigenvalue.re).collect();
    got.sort_by(f64::total_cmp);
    for (g, want) in got.iter().zip([-100.0 / 0.1, -100.0 / 92.0]) {
        assert!(rel(*g, want) < 1e-12, "{g} vs {want}");
    }
    assert!(d
        .iter()
        .all(|m| m.eigenvalue.im == 0.0 && m.damped_hz == 0.0));
    for cmd in ["info", "modes"] {
        let run = havoc(&[cmd, path.to_str().unwrap()]);
        assert_eq!(run.code, 0, "{cmd}: {}", run.stderr);
        assert!(
            run.stdout.contains("none: no DOF has mass"),
            "{cmd}: {}",
            run.stdout
        );
    }
}

#[test]
fn a_preload_beyond_the_critical_load_is_reported_unstable() {
    // The fixture buckles above F = kt / 2a = 25 N (see its header).
    let path = havoc_tests::root().join("tests/fixtures/buckling_bar.havoc");
    let model = load(&path);
    let eqs = havoc_model::derive(&model);
    let f = model.param_index("F").unwrap();
    for (force, unstable) in [(24.0, false), (26.0, true), (500.0, true)] {
        let mut v = model.defaults();
        v[f] = force;
        let num = eqs.evaluate(&v);
        let u = undamped_modes(&num, &eqs.massless).unwrap();
        assert_eq!(
            u.omega_sq[0] < 0.0,
            unstable,
            "F = {force}: {:?}",
            u.omega_sq
        );
        let grows = havoc::modal::instability(&num, &eqs.massless).unwrap();
        assert_eq!(grows.is_some(), unstable, "F = {force}: {grows:?}");
        if let Some(g) = grows {
            // A divergence (real eigenvalue), not an oscillation.
            assert!(g.growth_rate > 0.0 && g.freq_hz == 0.0, "{g:?}");
        }
        let set = format!("F={force}N");
        let run = havoc(&["sweep", path.to_str().unwrap(), "--at", "10", "--set", &set]);
        assert_eq!(run.code, 0, "{}", run.stderr);
        assert_eq!(
            run.stderr.contains("is unstable"),
            unstable,
            "{}",
            run.stderr
        );
    }
}
