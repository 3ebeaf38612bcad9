//! Large models: a 10,000-DOF chain solved by the interpreter and the CLI against the chain's
//! closed-form recursion, and the size limits.

use num_complex::Complex64;

use havoc_tests::{havoc, load_text, rel, scratch_file};

const DOFS: usize = 10_000;

/// A chain whose masses and links vary along it (so no two cells are alike): mass i, then the
/// stiffness and damping of the link that holds it to the one before (the input for i = 0).
fn cell(i: usize) -> (f64, f64, f64) {
    let x = i as f64;
    (
        0.5 * (1.0 + 0.3 * (0.7 * x).sin()),
        2e4 * (1.0 + 0.2 * (1.3 * x).cos()),
        15.0 * (1.0 + 0.5 * (0.9 * x).sin()),
    )
}

/// The chain's model text; numbers printed so that they parse back exactly.
fn chain_text(n: usize, outputs: &[usize]) -> String {
    chain_text_of(n, outputs, cell)
}

/// [`chain_text`] of other cells.
fn chain_text_of(n: usize, outputs: &[usize], cell: fn(usize) -> (f64, f64, f64)) -> String {
    let mut text = String::from("model chain {\n    input base: x;\n");
    for i in 0..n {
        text.push_str(&format!("    mass m{i} = {:?} kg;\n", cell(i).0));
    }
    for i in 0..n {
        let (_, k, c) = cell(i);
        let from = if i == 0 {
            "base".to_string()
        } else {
            format!("m{}", i - 1)
        };
        text.push_str(&format!(
            "    link l{i}: {from} -- m{i} {{ k = {k:?} N/m, c = {c:?} N*s/m }}\n"
        ));
    }
    for &o in outputs {
        text.push_str(&format!("    output T{o} = m{o} / base;\n"));
    }
    text.push_str("}\n");
    text
}

/// Every mass's motion over the input's, by the chain's recursion from the free end: with
/// Dᵢ = kᵢ + iωcᵢ the link below mass i and Rᵢ = xᵢ/xᵢ₋₁, mass i's balance gives
/// Rᵢ = Dᵢ / (Dᵢ − ω²mᵢ + Dᵢ₊₁(1 − Rᵢ₊₁)), Rₙ₋₁ without the term above it; then
/// xᵢ = Rᵢ xᵢ₋₁ from the input (x₋₁ = 1). A continued fraction: no difference of large terms.
fn recursion(n: usize, omega: f64) -> Vec<Complex64> {
    recursion_of(n, omega, cell)
}

/// [`recursion`] of other cells.
fn recursion_of(n: usize, omega: f64, cell: fn(usize) -> (f64, f64, f64)) -> Vec<Complex64> {
    let link = |i: usize| {
        let (_, k, c) = cell(i);
        Complex64::new(k, omega * c)
    };
    let mut ratio = vec![Complex64::new(0.0, 0.0); n];
    for i in (0..n).rev() {
        let above = if i + 1 < n {
            link(i + 1) * (1.0 - ratio[i + 1])
        } else {
            Complex64::new(0.0, 0.0)
        };
        ratio[i] = link(i) / (link(i) - omega * omega * cell(i).0 + above);
    }
    let mut x = Complex64::new(1.0, 0.0);
    ratio
        .iter()
        .map(|r| {
            x *= r;
            x
        })
        .collect()
}

/// The interpreter's transmissibilities of a 10,000-DOF chain, at its far end and inside it,
/// equal the recursion to 1e-10 from below the first mode to above the cells' cut-off, where
/// the response has fallen by orders of magnitude along the chain.
#[test]
fn a_ten_thousand_dof_chain_matches_its_recursion() {
    let outputs = [0, 2_500, 7_777, DOFS - 1];
    let model = load_text(&chain_text(DOFS, &outputs));
    let eqs = havoc_model::derive(&model);
    assert_eq!(eqs.n(), DOFS);
    let mut solver = havoc::Solver::new(&eqs, &model.defaults());
    let mut worst = 0.0f64;
    for f in [0.05, 0.4, 1.0, 2.5, 6.0] {
        let omega = 2.0 * std::f64::consts::PI * f;
        let want = recursion(DOFS, omega);
        let got = solver.response(omega).unwrap();
        for (o, &dof) in outputs.iter().enumerate() {
            let e = (got.outputs[o] - want[dof]).norm() / want[dof].norm();
            assert!(
                e < 1e-10,
                "T{dof} at {f} Hz: {} vs {} ({e:e})",
                got.outputs[o],
                want[dof]
            );
            worst = worst.max(e);
        }
    }
    // The plan eliminated the chain without fill, on one factor slot per entry.
    assert_eq!(solver.plan().fill, 0);
    assert_eq!(solver.plan().slots.len(), 2 * DOFS - 1);
    assert_eq!(solver.fallbacks, 0);
    eprintln!("10,000-DOF chain: worst relative error {worst:e}");
}

/// The batched walk's transmissibilities of the same chain, at its far end and inside it,
/// equal the recursion to 1e-10 with the factor kept for a backward pass and with each
/// output projected (its coefficients substituted forward beside the right-hand side, no
/// backward pass): over blocks of frequencies from 0.05 to 6 Hz, the last one partial. The chain's one output
/// alone is projected unless told otherwise (its substitution costs what the backward pass
/// does), its four are not.
#[test]
fn the_batched_walks_of_a_ten_thousand_dof_chain_match_its_recursion() {
    let outputs = [0, 2_500, 7_777, DOFS - 1];
    let omegas: Vec<f64> = (0..27)
        .map(|i| 2.0 * std::f64::consts::PI * 0.05 * 1.2f64.powi(i))
        .collect();
    let wants: Vec<Vec<Complex64>> = omegas.iter().map(|&w| recursion(DOFS, w)).collect();
    for outputs in [&outputs[..], &outputs[3..]] {
        let model = load_text(&chain_text(DOFS, outputs));
        let eqs = havoc_model::derive(&model);
        let solver = havoc::Solver::new(&eqs, &model.defaults());
        assert_eq!(solver.projects_outputs(), outputs.len() == 1, "{outputs:?}");
        for walk in [havoc::OutputWalk::KeptFactor, havoc::OutputWalk::Projected] {
            let mut solver = solver.clone().with_output_walk(walk);
            let mut got = vec![Complex64::new(0.0, 0.0); omegas.len() * outputs.len()];
            solver.outputs_batched(&omegas, &mut got).unwrap();
            assert_rows_match(&got, outputs, &omegas, &wants, &format!("{walk:?}"));
            assert_eq!(solver.fallbacks, 0);
        }
    }
}

/// The projected walk's steps stay within the kept factor's memory: asked for on a chain of
/// 600 DOFs with every DOF an output (600 terms, each substituted over the columns between it
/// and the middle, where the ordering meets: 150 columns of two steps on average, some
/// 180,000 steps, more than 8 × the 4,096 entries it may take), the solver keeps the factor;
/// with 20 of them (some 6,000 steps) it projects; the outputs equal the recursion either way.
#[test]
fn the_projected_walk_is_not_taken_where_its_steps_outgrow_the_factor() {
    let n = 600;
    let omegas: Vec<f64> = (1..=20)
        .map(|i| 2.0 * std::f64::consts::PI * 0.3 * i as f64)
        .collect();
    for (outputs, projects) in [
        ((0..n).step_by(30).collect::<Vec<_>>(), true),
        ((0..n).collect(), false),
    ] {
        let model = load_text(&chain_text(n, &outputs));
        let eqs = havoc_model::derive(&model);
        let mut solver = havoc::Solver::new(&eqs, &model.defaults())
            .with_output_walk(havoc::OutputWalk::Projected);
        assert_eq!(
            solver.projects_outputs(),
            projects,
            "{} outputs",
            outputs.len()
        );
        let mut got = vec![Complex64::new(0.0, 0.0); omegas.len() * outputs.len()];
        solver.outputs_batched(&omegas, &mut got).unwrap();
        let wants: Vec<Vec<Complex64>> = omegas.iter().map(|&w| recursion(n, w)).collect();
        assert_rows_match(
            &got,
            &outputs,
            &omegas,
            &wants,
            &format!("{} outputs", outputs.len()),
        );
    }
}

/// Rows of batched outputs (`got`, one row of `outputs`' DOFs per frequency of `omegas`)
/// equal to 1e-10 the recursion's motions `wants` (every DOF's, per frequency).
fn assert_rows_match(
    got: &[Complex64],
    outputs: &[usize],
    omegas: &[f64],
    wants: &[Vec<Complex64>],
    label: &str,
) {
    for ((row, want), w) in got.chunks(outputs.len()).zip(wants).zip(omegas) {
        for (&got, &dof) in row.iter().zip(outputs) {
            let e = (got - want[dof]).norm() / want[dof].norm();
            assert!(
                e < 1e-10,
                "{label}: T{dof} at {w} rad/s: {got} vs {} ({e:e})",
                want[dof]
            );
        }
    }
}

/// The CLI sweeps the same chain: `havoc sweep` prints the far end's transmissibility as the
/// recursion gives it.
#[test]
fn the_cli_sweeps_a_ten_thousand_dof_chain() {
    let path = scratch_file("scale", "chain.havoc", chain_text(DOFS, &[DOFS - 1]));
    let run = havoc(&[
        "sweep",
        path.to_str().unwrap(),
        "--freq",
        "0.5:2",
        "--points",
        "4",
        "--format",
        "json",
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let json: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let freqs = json["freq_hz"].as_array().unwrap();
    let mags = json["outputs"][0]["mag"].as_array().unwrap();
    assert_eq!(freqs.len(), 4);
    for (f, m) in freqs.iter().zip(mags) {
        let f = f.as_f64().unwrap();
        let want = recursion(DOFS, 2.0 * std::f64::consts::PI * f)[DOFS - 1].norm();
        assert!(rel(m.as_f64().unwrap(), want) < 1e-10, "{f} Hz");
    }
}

/// Many outputs over many DOFs are refused before their rows are built, with the limit named.
#[test]
fn too_many_output_coefficients_is_a_located_error() {
    let n = 3_200;
    let outputs: Vec<usize> = (0..n).collect();
    let path = scratch_file("scale", "wide.havoc", chain_text(n, &outputs));
    let run = havoc(&["check", path.to_str().unwrap()]);
    assert_ne!(run.code, 0);
    assert!(
        run.stderr.contains("error[E1002]")
            && run
                .stderr
                .contains("3200 outputs over 3200 DOFs: 10240000 output coefficients"),
        "{}",
        run.stderr
    );
    assert!(run.stderr.contains("wide.havoc:1:7"), "{}", run.stderr);
}

/// The demo of W0201 (a preload buckling a body) with a chain of `extra` masses hanging from
/// the body, so that the model can be made larger than the dense stability check's limit.
fn buckling_text(extra: usize, preload_n: f64) -> String {
    let mut text = String::from(
        "model buckle {\n    input base: x;\n    body arm { mass = 1 kg; inertia = 0.01 kg*m^2; point tip = 0.5 m; }\n    link a: base -- arm along x { k = 1e4 N/m, c = 10 N*s/m }\n    link b: arm -- ground along y { k = 1e4 N/m, c = 10 N*s/m }\n    torsion t: arm -- ground { k = 1 N*m/rad, c = 0.1 N*m*s/rad }\n",
    );
    text.push_str(&format!(
        "    preload push: arm.tip = {preload_n:?} N along x;\n"
    ));
    for i in 0..extra {
        let from = if i == 0 {
            "arm.tip".to_string()
        } else {
            format!("m{}", i - 1)
        };
        text.push_str(&format!(
            "    mass m{i} = 0.1 kg;\n    link l{i}: {from} -- m{i} along x {{ k = 1e4 N/m, c = 5 N*s/m }}\n"
        ));
    }
    text.push_str("    output T = arm.x / base;\n}\n");
    text
}

/// Above the dense check's size, instability is read from the signs of K's sparse LDLᵀ
/// factor: the buckled model warns (as the eigenvalue check does for the same model at a
/// small size), the same model under a preload the torsion spring carries does not.
#[test]
fn large_models_are_checked_for_instability_by_the_stiffness_factor() {
    let large = 400;
    assert!(large + 3 > havoc::modal::STABILITY_CHECK_MAX_DOFS);
    for (extra, preload, warns) in [
        (5, -100.0, true),
        (large, -100.0, true),
        (large, -1.0, false),
    ] {
        let path = scratch_file("scale", "buckle.havoc", buckling_text(extra, preload));
        let run = havoc(&[
            "sweep",
            path.to_str().unwrap(),
            "--freq",
            "1:2",
            "--points",
            "2",
        ]);
        assert_eq!(run.code, 0, "{}", run.stderr);
        assert_eq!(
            run.stderr.contains("warning[W0201]"),
            warns,
            "{extra} masses, {preload} N: {}",
            run.stderr
        );
        if warns && extra == large {
            assert!(
                run.stderr
                    .contains("a negative eigenvalue (counted from the signs"),
                "{}",
                run.stderr
            );
            // The lowest modes are nearest ω = 0 and do not reach the buckling mode
            // (ω² ≈ −4900 against the chain's ≈ 1.5): `modes` warns instead.
            let modes = havoc(&["modes", path.to_str().unwrap(), "--count", "3"]);
            assert_eq!(modes.code, 0, "{}", modes.stderr);
            assert!(modes.stderr.contains("warning[W0201]"), "{}", modes.stderr);
        }
    }
    // The factor's count against the eigenvalues of K, on the small model.
    let model = load_text(&buckling_text(5, -100.0));
    let eqs = havoc_model::derive(&model);
    let k = eqs.k.map(|e| e.eval(&model.defaults()));
    let plan = havoc_model::plan::Plan::for_equations(&eqs);
    let dense = nalgebra::DMatrix::from_row_slice(eqs.n(), eqs.n(), &k.to_dense());
    let negative = nalgebra::SymmetricEigen::new(dense)
        .eigenvalues
        .iter()
        .filter(|&&v| v < 0.0)
        .count();
    assert_eq!(negative, 1);
    assert_eq!(
        havoc::modal::stiffness_inertia(&plan, &k),
        havoc::modal::StiffnessInertia::Negative(negative)
    );
}

/// A chain whose first mass (1 kg between two undamped 2e4 N/m links) makes the first pivot
/// exactly 0 at ω = 200 rad/s: above the dense fallback's size, the solve falls back to the
/// sparse LU with partial pivoting and still gives the recursion's answer.
#[test]
fn an_unsafe_pivot_in_a_large_model_falls_back_to_the_sparse_lu() {
    fn cells(i: usize) -> (f64, f64, f64) {
        if i < 2 {
            (if i == 0 { 1.0 } else { 0.5 }, 2e4, 0.0)
        } else {
            cell(i)
        }
    }
    let n = 2 * havoc::solver::DENSE_FALLBACK_MAX_DOFS;
    let model = load_text(&chain_text_of(n, &[0, n - 1], cells));
    let eqs = havoc_model::derive(&model);
    let mut solver = havoc::Solver::new(&eqs, &model.defaults());
    assert_eq!(solver.plan().order[0], 0, "DOF 0 is the first pivot");
    let omega = 200.0;
    let got = solver.response(omega).unwrap();
    assert_eq!(solver.fallbacks, 1);
    let want = recursion_of(n, omega, cells);
    for (o, dof) in [0, n - 1].into_iter().enumerate() {
        let e = (got.outputs[o] - want[dof]).norm() / want[dof].norm();
        assert!(
            e < 1e-9,
            "T{dof}: {} vs {} ({e:e})",
            got.outputs[o],
            want[dof]
        );
    }
    // The condition estimate there comes from the same factor, finite and not small.
    let kappa = solver.condition_estimate(omega);
    assert!(kappa.is_finite() && kappa > 1.0, "{kappa}");
}

/// A uniform chain of `n` masses m on springs k with dampers c (the first to the input).
fn uniform_chain(n: usize, first_link: &str) -> String {
    let mut text = String::from("model uniform {\n    input base: x;\n");
    for i in 0..n {
        text.push_str(&format!("    mass m{i} = 0.5 kg;\n"));
    }
    text.push_str(&format!("    link l0: base -- m0 {{ {first_link} }}\n"));
    for i in 1..n {
        text.push_str(&format!(
            "    link l{i}: m{} -- m{i} {{ k = 2e4 N/m, c = 15 N*s/m }}\n",
            i - 1
        ));
    }
    text.push_str(&format!("    output T = m{} / base;\n}}\n", n - 1));
    text
}

/// The lowest modes of a 1,000-DOF uniform chain by shift-invert Arnoldi against the chain's
/// closed forms: ω_j = 2√(k/m) sin((2j − 1)π / (2(2n + 1))) held at one end, and, since its
/// damping is proportional to its stiffness (C = (c/k) K), ζ_j = (c/k) ω_j / 2.
#[test]
fn the_lowest_modes_of_a_large_chain_match_its_closed_forms() {
    let n = 1000;
    let model = load_text(&uniform_chain(n, "k = 2e4 N/m, c = 15 N*s/m"));
    let eqs = havoc_model::derive(&model);
    let count = 12;
    let solver = havoc::Solver::new(&eqs, &model.defaults());
    let undamped =
        havoc::lowest_modes::lowest_undamped_modes(&solver, &eqs.massless, count).unwrap();
    let damped = havoc::lowest_modes::lowest_damped_modes(&solver, count).unwrap();
    assert_eq!(undamped.modes.freqs_hz.len(), count);
    assert_eq!(damped.modes.len(), count);
    let (k, m, c): (f64, f64, f64) = (2e4, 0.5, 15.0);
    for j in 1..=count {
        let angle = (2 * j - 1) as f64 * std::f64::consts::PI / (2.0 * (2 * n + 1) as f64);
        let omega = 2.0 * (k / m).sqrt() * angle.sin();
        let f = omega / (2.0 * std::f64::consts::PI);
        let got = undamped.modes.freqs_hz[j - 1];
        assert!(rel(got, f) < 1e-9, "undamped mode {j}: {got} vs {f} Hz");
        let mode = &damped.modes[j - 1];
        assert!(
            rel(mode.natural_hz, f) < 1e-9,
            "damped mode {j}: {} vs {f}",
            mode.natural_hz
        );
        let zeta = c / k * omega / 2.0;
        assert!(
            rel(mode.damping_ratio, zeta) < 1e-8,
            "zeta {j}: {} vs {zeta}",
            mode.damping_ratio
        );
        // Mass-normalised: φᵀ M φ = m Σ φ² = 1.
        let shape = undamped.modes.shapes.column(j - 1);
        assert!((m * shape.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-9);
    }
    assert!(undamped.residual <= havoc::lowest_modes::TOLERANCE);
    assert!(damped.residual <= havoc::lowest_modes::TOLERANCE);
}

/// On the bundled models, the lowest modes equal the dense eigensolvers' (frequencies,
/// damping ratios, undamped shapes up to sign); and on a model that only a damper holds to
/// the input (K singular: a rigid mode), the shifted path finds the 0 Hz mode and the rest.
#[test]
fn the_lowest_modes_equal_the_dense_ones() {
    let free = scratch_file("scale", "free.havoc", uniform_chain(30, "c = 15 N*s/m"));
    let mut paths: Vec<std::path::PathBuf> = ["hand8", "hand8_isolator", "hand8_isolator_dva"]
        .iter()
        .map(|m| havoc_tests::model_path(m))
        .collect();
    paths.push(free);
    for path in paths {
        let model = havoc_tests::load(&path);
        let eqs = havoc_model::derive(&model);
        let values = model.defaults();
        let num = eqs.evaluate(&values);
        let dense_u = havoc::modal::undamped_modes(&num, &eqs.massless).unwrap();
        let dense_d = havoc::modal::damped_modes(&num, &eqs.massless).unwrap();
        let count = 6;
        let solver = havoc::Solver::new(&eqs, &values);
        let u = havoc::lowest_modes::lowest_undamped_modes(&solver, &eqs.massless, count).unwrap();
        let d = havoc::lowest_modes::lowest_damped_modes(&solver, count).unwrap();
        for (j, want_d) in dense_d.iter().enumerate().take(count) {
            let (got, want) = (u.modes.freqs_hz[j], dense_u.freqs_hz[j]);
            assert!(
                (got - want).abs() <= 1e-8 * want.max(1e-6),
                "{path:?} undamped {j}: {got} vs {want}"
            );
            let (gs, ws) = (u.modes.shapes.column(j), dense_u.shapes.column(j));
            let sign = if gs.dot(&ws) < 0.0 { -1.0 } else { 1.0 };
            let scale = ws.amax();
            assert!(
                (gs * sign - ws).amax() <= 1e-6 * scale,
                "{path:?} undamped shape {j}"
            );
            let (got, want) = (&d.modes[j], want_d);
            assert!(
                (got.eigenvalue - want.eigenvalue).norm()
                    <= 1e-8 * want.eigenvalue.norm().max(1e-6),
                "{path:?} damped {j}: {} vs {}",
                got.eigenvalue,
                want.eigenvalue
            );
        }
    }
}

/// `havoc modes` of a model above the dense solvers' size lists its lowest modes by Arnoldi
/// (`--count`, 20 unless told), as the closed form gives them; `--count` truncates a small
/// model's dense list; `--count 0` is an error.
#[test]
fn modes_lists_the_lowest_modes_of_a_large_model() {
    let n = 400;
    let path = scratch_file(
        "scale",
        "uniform.havoc",
        uniform_chain(n, "k = 2e4 N/m, c = 15 N*s/m"),
    );
    let doc = havoc_tests::havoc_json(&[
        "modes",
        path.to_str().unwrap(),
        "--count",
        "5",
        "--format",
        "json",
    ]);
    assert_eq!(doc["method"], "arnoldi");
    assert!(doc["relative_residual"].as_f64().unwrap() <= havoc::lowest_modes::TOLERANCE);
    let undamped = doc["undamped"].as_array().unwrap();
    let damped = doc["damped"].as_array().unwrap();
    assert_eq!((undamped.len(), damped.len()), (5, 5));
    for (j, (u, d)) in undamped.iter().zip(damped).enumerate() {
        let angle = (2 * j + 1) as f64 * std::f64::consts::PI / (2.0 * (2 * n + 1) as f64);
        let f = 2.0 * (2e4f64 / 0.5).sqrt() * angle.sin() / (2.0 * std::f64::consts::PI);
        assert!(rel(u["natural_hz"].as_f64().unwrap(), f) < 1e-9, "mode {j}");
        assert!(rel(d["natural_hz"].as_f64().unwrap(), f) < 1e-9, "mode {j}");
    }
    let run = havoc(&["modes", path.to_str().unwrap()]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run
        .stdout
        .contains("the lowest 20 modes of each kind, by shift-invert Arnoldi"));
    // A tenth of the modes or more: the dense solvers, truncated.
    let many = havoc_tests::havoc_json(&[
        "modes",
        path.to_str().unwrap(),
        "--count",
        "40",
        "--format",
        "json",
    ]);
    assert_eq!(many["method"], "dense");
    assert_eq!(many["undamped"].as_array().unwrap().len(), 40);
    let (dense_f, arnoldi_f) = (
        many["undamped"][4]["natural_hz"].as_f64().unwrap(),
        undamped[4]["natural_hz"].as_f64().unwrap(),
    );
    assert!(rel(dense_f, arnoldi_f) < 1e-9, "{dense_f} vs {arnoldi_f}");
    let small = havoc_tests::model_path("hand8");
    let doc = havoc_tests::havoc_json(&[
        "modes",
        small.to_str().unwrap(),
        "--count",
        "2",
        "--format",
        "json",
    ]);
    assert_eq!(doc["method"], "dense");
    assert_eq!(doc["undamped"].as_array().unwrap().len(), 2);
    assert_eq!(doc["damped"].as_array().unwrap().len(), 2);
    let run = havoc(&["modes", small.to_str().unwrap(), "--count", "0"]);
    assert_ne!(run.code, 0);
    assert!(
        run.stderr.contains("--count must be at least 1"),
        "{}",
        run.stderr
    );
    let text = havoc(&["info", path.to_str().unwrap()]);
    assert!(
        text.stdout
            .contains("(400 DOFs in all; `--format json` lists the order)")
            && text
                .stdout
                .contains("the lowest 20, by shift-invert Arnoldi"),
        "{}",
        text.stdout
    );
    let info = havoc_tests::havoc_json(&["info", path.to_str().unwrap(), "--format", "json"]);
    assert_eq!(info["undamped_modes_listed"], "lowest");
    assert_eq!(info["plan"]["order"].as_array().unwrap().len(), n);
    assert_eq!(
        info["undamped_natural_hz"].as_array().unwrap().len(),
        havoc::lowest_modes::DEFAULT_COUNT
    );
}

/// The dense analyses refuse a model above their size with a clear error instead of trying to
/// allocate its dense matrices; the sparse ones run.
#[test]
fn dense_analyses_refuse_models_above_their_size() {
    let n = havoc::modal::DENSE_ANALYSIS_MAX_DOFS + 1;
    let path = scratch_file("scale", "big.havoc", chain_text(n, &[n - 1]));
    let p = path.to_str().unwrap();
    for args in [
        vec!["matrices", p],
        vec!["simulate", p, "--sine", "10:0.001:0.1"],
    ] {
        let run = havoc(&args);
        assert_ne!(run.code, 0, "{args:?}");
        assert!(
            run.stderr.contains(&format!(
                "of a model with {n} DOFs would need dense matrices"
            )) && run.stderr.contains("it is done up to 3000 DOFs"),
            "{args:?}: {}",
            run.stderr
        );
    }
    let run = havoc(&["modes", p, "--count", "3"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    // The sensitivities factor Z(ω) sparse once per frequency for the response and every
    // derivative.
    let run = havoc(&["sensitivity", p, "--objective", "rms:T3000:1:20"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
}

/// Above `DENSE_SENSITIVITY_MAX_DOFS` the sensitivities solve with the plan's sparse factor:
/// on a 450-DOF chain whose links share a stiffness and a damping parameter, d|T|/dp equals a
/// central difference of the solver (1e-6).
#[test]
fn sensitivities_of_a_large_model_use_the_sparse_factor_and_equal_finite_differences() {
    let n = 450;
    assert!(n > havoc::sensitivity::DENSE_SENSITIVITY_MAX_DOFS);
    let mut text = String::from(
        "model big { param K: stiffness = 4e5 N/m; param C: damping = 20 N*s/m; param M: mass = 0.1 kg; input base: x;\n",
    );
    for i in 0..n {
        text.push_str(&format!("mass m{i} = M;\n"));
        let from = if i == 0 {
            "base".to_string()
        } else {
            format!("m{}", i - 1)
        };
        text.push_str(&format!("link l{i}: {from} -- m{i} {{ k = K, c = C }}\n"));
    }
    text.push_str(&format!("output T = m{} / base;\n}}\n", n - 1));
    let model = havoc_tests::load_text(&text);
    let eqs = havoc_model::derive(&model);
    let sd = havoc::sensitivity::SymbolicDerivatives::all(&eqs);
    let values = model.defaults();
    for f in [2.0, 30.0] {
        let w = 2.0 * std::f64::consts::PI * f;
        let s = havoc::sensitivity::at(&eqs, &sd, &values, w).unwrap();
        let plain = havoc::Solver::new(&eqs, &values).response(w).unwrap();
        assert!((s.outputs[0] - plain.outputs[0]).norm() <= 1e-12 * plain.outputs[0].norm());
        for k in 0..values.len() {
            let h = 1e-6 * values[k];
            let at = |delta: f64| {
                let mut v = values.clone();
                v[k] += delta;
                havoc::Solver::new(&eqs, &v).response(w).unwrap().outputs[0]
            };
            let fd = (at(h) - at(-h)) / (2.0 * h);
            let d = s.d_outputs[k][0];
            assert!(
                (d - fd).norm() <= 1e-6 * fd.norm().max(s.outputs[0].norm() / values[k]),
                "{f} Hz d T / d {}: {d} vs {fd}",
                model.params[k].name
            );
        }
    }
}
