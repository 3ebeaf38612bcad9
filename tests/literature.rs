//! The published models of models/literature/, each checked against what its source reports.

use havoc_tests::{load, root};

#[test]
fn the_dri_model_has_the_published_natural_frequency_and_damping_ratio() {
    // Stech & Payne (1969): wn = 52.90 rad/s (8.419 Hz), zeta = 0.224.
    let model = load(&root().join("models/literature/dri.havoc"));
    let eqs = havoc_model::derive(&model);
    let sys = eqs.evaluate(&model.defaults());
    let modes = havoc::modal::damped_modes(&sys, &eqs.massless).unwrap();
    let mode = modes.iter().find(|m| m.damped_hz > 0.0).unwrap();
    assert!((mode.natural_hz - 52.90 / (2.0 * std::f64::consts::PI)).abs() < 1e-9);
    assert!((mode.natural_hz - 8.419).abs() < 5e-4);
    assert!((mode.damping_ratio - 0.224).abs() < 1e-12);
    // Its transmissibility is the SDOF's closed form, (1 + 2iζr) / (1 − r² + 2iζr).
    let mut solver = havoc::Solver::new(&eqs, &model.defaults());
    for f in [1.0, 8.419, 30.0] {
        let w = 2.0 * std::f64::consts::PI * f;
        let r = w / 52.90;
        let exact = num_complex::Complex64::new(1.0, 2.0 * 0.224 * r)
            / num_complex::Complex64::new(1.0 - r * r, 2.0 * 0.224 * r);
        let t = solver.response(w).unwrap().outputs[0];
        assert!((t - exact).norm() < 1e-12 * exact.norm(), "{f} Hz");
    }
}

/// The DRI is defined on the spinal compression X: X'' + 2ζωn X' + ωn² X = z0'' (Stech & Payne
/// 1969), so X over the seat's acceleration is 1 / (ωn² − ω² + 2iζωnω) and the dynamic
/// response index ωn² X / z0'' goes to 1 at low frequency and peaks near 1/(2ζ) = 2.23 at
/// resonance. The model's `compression = (seat - body) / seat` gives exactly that (from 0.1
/// Hz: below, the compression is formed as 1 − T with T near 1 and loses digits, which
/// `sweep` warns about past 8 — W0206; at 0.01 Hz the relative error is 1e-10).
#[test]
fn the_dri_compression_is_the_published_equation_of_the_spine() {
    let model = load(&root().join("models/literature/dri.havoc"));
    let eqs = havoc_model::derive(&model);
    let mut solver = havoc::Solver::new(&eqs, &model.defaults());
    let (wn, zeta) = (52.90, 0.224);
    let index = |f: f64, solver: &mut havoc::Solver| {
        let w = 2.0 * std::f64::consts::PI * f;
        // Over the seat's displacement; the seat's acceleration is −ω² times it.
        let x = solver.response(w).unwrap().outputs[1];
        let exact = num_complex::Complex64::new(-w * w, 0.0)
            / num_complex::Complex64::new(wn * wn - w * w, 2.0 * zeta * wn * w);
        // Formed as 1 − T, the compression keeps T's absolute error, a few ulps: one ulp is
        // 1.6e-12 of |x| at 0.1 Hz, where |x| is 1.4e-4.
        let cancellation = 4.0 * f64::EPSILON / exact.norm();
        assert!(
            (x - exact).norm() < (1e-12 + cancellation) * exact.norm(),
            "{f} Hz: {x} vs {exact}"
        );
        wn * wn * (x / (-w * w)).norm()
    };
    let r: f64 = 2.0 * std::f64::consts::PI * 0.1 / wn;
    let static_gain = 1.0 / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt();
    // The index is as accurate as the compression, |x| = ω² static_gain / ωn² at 0.1 Hz.
    let w = 2.0 * std::f64::consts::PI * 0.1;
    let cancellation = 4.0 * f64::EPSILON * wn * wn / (w * w * static_gain);
    assert!((index(0.1, &mut solver) - static_gain).abs() < (1e-12 + cancellation) * static_gain);
    assert!((static_gain - 1.0).abs() < 1e-3);
    let peak = (10..2000)
        .map(|i| index(0.01 * i as f64, &mut solver))
        .fold(0.0, f64::max);
    let exact_peak = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
    assert!((peak - exact_peak).abs() < 1e-3, "{peak} vs {exact_peak}");
}

pub(crate) mod dri_compiled {
    havoc_macros::model!("../models/literature/dri.havoc");
}

#[test]
fn the_compiled_dri_model_agrees_with_the_interpreter() {
    let model = load(&root().join("models/literature/dri.havoc"));
    let eqs = havoc_model::derive(&model);
    let mut solver = havoc::Solver::new(&eqs, &model.defaults());
    let params = dri_compiled::dri::Params::default();
    for i in 0..200 {
        let f = 0.1 * 1.05f64.powi(i);
        let w = 2.0 * std::f64::consts::PI * f;
        let a = dri_compiled::dri::outputs(&params, w).T;
        let b = solver.response(w).unwrap().outputs[0];
        assert!((a - b).norm() <= 1e-12 * b.norm(), "{f} Hz: {a} vs {b}");
    }
}

/// Dong et al. (2013), Table 2, x_h, mean property-based set.
fn dong() -> (havoc_model::Model, havoc_model::Equations) {
    let model = load(&root().join("models/literature/dong2013_xh.havoc"));
    let eqs = havoc_model::derive(&model);
    (model, eqs)
}

/// With the handle held, the three hand-arm masses vibrate at 26.70, 90.84 and 188.27 Hz —
/// the published values' own solution; the paper prints 26.7, 90.9 and 188.5 Hz from its
/// unrounded parameters.
#[test]
fn dong_2013_x_h_has_its_published_natural_frequencies() {
    let (model, eqs) = dong();
    assert_eq!(model.dofs.len(), 3, "the skin masses ride on the handle");
    assert_eq!(model.input_masses.len(), 2);
    let sys = eqs.evaluate(&model.defaults());
    let modes = havoc::modal::undamped_modes(&sys, &eqs.massless).unwrap();
    let f = modes.freqs_hz;
    for (got, (solved, published)) in f
        .iter()
        .zip([(26.70, 26.7), (90.84, 90.9), (188.27, 188.5)])
    {
        assert!((got - solved).abs() < 0.005, "{f:?}");
        assert!((got - published).abs() < 1.5e-3 * published, "{f:?}");
    }
}

/// The 3-DOF system of the paper's figure, assembled by hand: the handle's force is the
/// skin masses' inertia plus the two tissue elements' forces, F = −ω²(M3 + M4) x0 +
/// (K3 + iωC3)(x0 − x1) + (K4 + iωC4)(x0 − x2); impedance F/V, V = iω x0. havoc's driving-point
/// impedance equals it to 1e-12 over 1–1000 Hz, and so does the compiled model's.
#[test]
fn dong_2013_x_h_impedance_includes_the_skin_masses_and_equals_an_independent_assembly() {
    use nalgebra::{Matrix3, Vector3};
    use num_complex::Complex64 as C;
    let (model, eqs) = dong();
    let p = |name: &str| model.defaults()[model.param_index(name).unwrap()];
    let (m0, m1, m2, m3, m4) = (p("M0"), p("M1"), p("M2"), p("M3"), p("M4"));
    let (k0, k1, k2, k3, k4) = (p("K0"), p("K1"), p("K2"), p("K3"), p("K4"));
    let (c0, c1, c2, c3, c4) = (p("C0"), p("C1"), p("C2"), p("C3"), p("C4"));
    assert_eq!((m3, k4, c2), (0.015, 109_271.0, 56.2));
    let mut solver = havoc::Solver::new(&eqs, &model.defaults());
    let compiled = dong_compiled::dong2013_xh::Prepared::new(&Default::default());
    for i in 0..=120 {
        let f = 10f64.powf(3.0 * i as f64 / 120.0);
        let w = 2.0 * std::f64::consts::PI * f;
        let e = |k: f64, c: f64| C::new(k, w * c);
        let (e0, e1, e2, e3, e4) = (e(k0, c0), e(k1, c1), e(k2, c2), e(k3, c3), e(k4, c4));
        let inertia = |m: f64| C::new(-w * w * m, 0.0);
        // DOFs wrist_forearm, palm, fingers.
        let z = Matrix3::new(
            e0 + e1 + inertia(m0),
            -e1,
            C::new(0.0, 0.0),
            -e1,
            e1 + e2 + e3 + inertia(m1),
            -e2,
            C::new(0.0, 0.0),
            -e2,
            e2 + e4 + inertia(m2),
        );
        let x = z
            .lu()
            .solve(&Vector3::new(C::new(0.0, 0.0), e3, e4))
            .unwrap();
        let force =
            inertia(m3 + m4) + e3 * (C::new(1.0, 0.0) - x[1]) + e4 * (C::new(1.0, 0.0) - x[2]);
        let want = force / C::new(0.0, w);
        let r = solver.response(w).unwrap();
        let got = r.input_force / C::new(0.0, w);
        assert!(
            (got - want).norm() <= 1e-12 * want.norm(),
            "{f} Hz: {got} vs {want}"
        );
        for (o, &xi) in r.outputs.iter().zip(x.iter()) {
            assert!((o - xi).norm() <= 1e-12 * xi.norm(), "{f} Hz");
        }
        let c = compiled.outputs(w);
        assert!(
            (c.impedance(w) - want).norm() <= 1e-12 * want.norm(),
            "{f} Hz: compiled"
        );
        // The skin masses are in it: without their inertia the impedance would differ by
        // iω(M3 + M4), 0.031 kg · ω — a visible share at high frequency.
        if f > 500.0 {
            let without = (force - inertia(m3 + m4)) / C::new(0.0, w);
            assert!((without - want).norm() > 1e-3 * want.norm(), "{f} Hz");
        }
    }
}

pub(crate) mod dong_compiled {
    havoc_macros::model!("../models/literature/dong2013_xh.havoc");
}

/// The batched SIMD kernel carries the skin masses' inertia too: its input force equals the
/// scalar solver's on every instruction set's grid (1e-12).
#[test]
fn dong_2013_x_h_batched_kernel_equals_the_scalar_solver() {
    let m = dong_compiled::dong2013_xh::Prepared::new(&Default::default());
    let omegas: Vec<f64> = (0..333)
        .map(|i| 2.0 * std::f64::consts::PI * 1.02f64.powi(i))
        .collect();
    let mut batched = vec![Default::default(); omegas.len()];
    m.outputs_batched(&omegas, &mut batched);
    for (w, b) in omegas.iter().zip(&batched) {
        let s = m.outputs(*w);
        assert!((b.input_force - s.input_force).norm() <= 1e-12 * s.input_force.norm());
        assert!((b.T_palm - s.T_palm).norm() <= 1e-12 * s.T_palm.norm());
    }
}

/// Dong et al.'s 3-DOF system assembled by hand at ω: the DOFs' motions per unit handle
/// motion and the forces the handle exerts at the palm and at the fingers (each skin's
/// inertia plus its tissue's force).
fn dong_by_hand(
    model: &havoc_model::Model,
    w: f64,
) -> (
    nalgebra::Vector3<num_complex::Complex64>,
    num_complex::Complex64,
    num_complex::Complex64,
) {
    use nalgebra::{Matrix3, Vector3};
    use num_complex::Complex64 as C;
    let p = |name: &str| model.defaults()[model.param_index(name).unwrap()];
    let e = |k: &str, c: &str| C::new(p(k), w * p(c));
    let (e0, e1, e2, e3, e4) = (
        e("K0", "C0"),
        e("K1", "C1"),
        e("K2", "C2"),
        e("K3", "C3"),
        e("K4", "C4"),
    );
    let inertia = |m: &str| C::new(-w * w * p(m), 0.0);
    let zero = C::new(0.0, 0.0);
    let z = Matrix3::new(
        e0 + e1 + inertia("M0"),
        -e1,
        zero,
        -e1,
        e1 + e2 + e3 + inertia("M1"),
        -e2,
        zero,
        -e2,
        e2 + e4 + inertia("M2"),
    );
    let x = z.lu().solve(&Vector3::new(zero, e3, e4)).unwrap();
    let one = C::new(1.0, 0.0);
    let palm = inertia("M3") + e3 * (one - x[1]);
    let fingers = inertia("M4") + e4 * (one - x[2]);
    (x, palm, fingers)
}

/// The paper's distributed responses: the palm's and the fingers' impedance (the force the
/// handle exerts at each over its velocity, `force(skin, tissue) / velocity(handle)`) equal
/// the hand assembly's (1e-12) over 1–1000 Hz and sum to the total driving-point impedance
/// (1e-12): in the interpreter, the compiled model and its batched kernel.
#[test]
fn dong_2013_x_h_palm_and_finger_impedances_sum_to_the_total() {
    use num_complex::Complex64 as C;
    let (model, eqs) = dong();
    let index = |name: &str| model.outputs.iter().position(|o| o.name == name).unwrap();
    let (palm, fingers) = (index("Z_palm"), index("Z_fingers"));
    assert_eq!(
        model.output_quantity(palm),
        ("impedance", "N*s/m".to_string())
    );
    let mut solver = havoc::Solver::new(&eqs, &model.defaults());
    let compiled = dong_compiled::dong2013_xh::Prepared::new(&Default::default());
    let omegas: Vec<f64> = (0..=120)
        .map(|i| 2.0 * std::f64::consts::PI * 10f64.powf(3.0 * i as f64 / 120.0))
        .collect();
    let mut batched = vec![Default::default(); omegas.len()];
    compiled.outputs_batched(&omegas, &mut batched);
    let close = |a: C, b: C| (a - b).norm() <= 1e-12 * b.norm();
    for (&w, b) in omegas.iter().zip(&batched) {
        let v = C::new(0.0, w);
        let (_, palm_force, finger_force) = dong_by_hand(&model, w);
        let r = solver.response(w).unwrap();
        let total = r.input_force / v;
        assert!(close(r.outputs[palm], palm_force / v), "{w} rad/s: palm");
        assert!(
            close(r.outputs[fingers], finger_force / v),
            "{w} rad/s: fingers"
        );
        assert!(
            close(r.outputs[palm] + r.outputs[fingers], total),
            "{w} rad/s: sum"
        );
        let c = compiled.outputs(w);
        assert!(close(c.Z_palm, r.outputs[palm]), "{w} rad/s: compiled palm");
        assert!(
            close(c.Z_fingers, r.outputs[fingers]),
            "{w} rad/s: compiled fingers"
        );
        assert!(close(b.Z_palm, r.outputs[palm]), "{w} rad/s: batched palm");
        assert!(
            close(b.Z_fingers, r.outputs[fingers]),
            "{w} rad/s: batched fingers"
        );
        assert!(
            close(c.Z_palm + c.Z_fingers, c.impedance(w)),
            "{w} rad/s: compiled sum"
        );
    }
    // Batched through the interpreter as well.
    let mut out = vec![C::new(0.0, 0.0); omegas.len() * model.outputs.len()];
    solver.outputs_batched(&omegas, &mut out).unwrap();
    for (k, &w) in omegas.iter().enumerate() {
        let (_, palm_force, _) = dong_by_hand(&model, w);
        let got = out[k * model.outputs.len() + palm];
        assert!(
            close(got, palm_force / C::new(0.0, w)),
            "{w} rad/s: batched interpreter"
        );
    }
}
