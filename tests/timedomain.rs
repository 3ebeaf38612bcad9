//! Time domain against frequency domain: the steady state of a simulation from
//! rest (exact matrix-exponential stepping) has the gain and phase of the
//! frequency response, on all three reference models (massless nodes included).

use havoc::timedomain::{steady_state_gains, StateSpace};
use havoc::Solver;
use havoc_tests::{load, model_path};

#[test]
fn steady_state_gain_and_phase_match_the_frequency_response() {
    let freqs: Vec<f64> = (0..21)
        .map(|i| 2.0 * (200.0f64).powf(i as f64 / 20.0))
        .collect();
    for variant in ["hand8", "hand8_isolator", "hand8_isolator_dva", "bodies"] {
        let path = if variant == "bodies" {
            havoc_tests::root().join("tests/fixtures/bodies.havoc")
        } else {
            model_path(variant)
        };
        let model = load(&path);
        let eqs = havoc_model::derive(&model);
        let mut values = model.defaults();
        if let Some(b) = model.param_index("beta") {
            values[b] = 135f64.to_radians();
        }
        let num = eqs.evaluate(&values);
        let ss = StateSpace::new(&num, &eqs.massless).unwrap();
        let mut solver = Solver::new(&eqs, &values);
        for &f in &freqs {
            let td = steady_state_gains(&ss, f);
            let fd = solver
                .response(2.0 * std::f64::consts::PI * f)
                .unwrap()
                .dofs;
            for (i, name) in eqs.dofs.iter().enumerate() {
                let (a, b) = (td[i], fd[i]);
                let gain = (a.norm() - b.norm()).abs() / b.norm();
                let mut dphase = (a.arg() - b.arg()).to_degrees();
                dphase = (dphase + 540.0) % 360.0 - 180.0;
                assert!(
                    gain < 0.005,
                    "{variant} f={f:.2} {name}: gain {} vs {}",
                    a.norm(),
                    b.norm()
                );
                assert!(
                    dphase.abs() < 0.5,
                    "{variant} f={f:.2} {name}: phase off by {dphase} deg"
                );
            }
        }
    }
}
