//! Properties of the numerics on random passive chain and tree models,
//! generated as model text: the plan against a dense solve, passivity of the
//! driving-point impedance, reciprocity, continuity, the static limit, and the
//! condition estimate against the exact condition number.

use havoc::Solver;
use havoc_tests::load_text;
use nalgebra::DMatrix;
use num_complex::Complex64;
use proptest::prelude::*;

/// A random tree: DOF i > 0 hangs from a parent below it (or from the input);
/// some DOFs are also grounded, some are massless nodes with a damper.
#[derive(Clone, Debug)]
struct Tree {
    /// (parent: None = input, stiffness, damping)
    links: Vec<(Option<usize>, f64, f64)>,
    masses: Vec<Option<f64>>,
    grounds: Vec<(usize, f64, f64)>,
}

fn tree() -> impl Strategy<Value = Tree> {
    tree_of(2..9)
}

/// A random tree of `sizes` DOFs.
fn tree_of(sizes: std::ops::Range<usize>) -> impl Strategy<Value = Tree> {
    sizes.prop_flat_map(|n| {
        let links = (0..n)
            .map(|i| {
                let parent = if i == 0 {
                    Just(None).boxed()
                } else {
                    prop_oneof![Just(None), (0..i).prop_map(Some)].boxed()
                };
                (parent, 1e2f64..1e5, 0.1f64..100.0)
            })
            .collect::<Vec<_>>();
        let masses = prop::collection::vec(
            prop_oneof![4 => (0.01f64..5.0).prop_map(Some), 1 => Just(None)],
            n,
        );
        let grounds = prop::collection::vec((0..n, 1e1f64..1e4, 0.1f64..50.0), 0..3);
        (links, masses, grounds).prop_map(|(links, masses, grounds)| Tree {
            links,
            masses,
            grounds,
        })
    })
}

impl Tree {
    /// The same tree with every number moved by ±δ relative, alternating.
    fn perturbed(&self, delta: f64) -> Tree {
        let mut sign = 1.0;
        let mut f = |x: f64| {
            sign = -sign;
            x * (1.0 + sign * delta)
        };
        Tree {
            links: self
                .links
                .iter()
                .map(|&(p, k, c)| (p, f(k), f(c)))
                .collect(),
            masses: self.masses.iter().map(|m| m.map(&mut f)).collect(),
            grounds: self
                .grounds
                .iter()
                .map(|&(i, k, c)| (i, f(k), f(c)))
                .collect(),
        }
    }

    fn text(&self) -> String {
        let mut s = String::from("model tree {\n    input base: x;\n");
        for (i, m) in self.masses.iter().enumerate() {
            match m {
                Some(m) => s.push_str(&format!("    mass d{i} = {m} kg;\n")),
                None => s.push_str(&format!("    node d{i};\n")),
            }
        }
        for (i, (parent, k, c)) in self.links.iter().enumerate() {
            let from = parent.map_or("base".to_string(), |p| format!("d{p}"));
            // Every element has a damper, so massless nodes always have a damping path.
            s.push_str(&format!(
                "    link l{i}: {from} -- d{i} {{ k = {k} N/m, c = {c} N*s/m }}\n"
            ));
        }
        for (g, (i, k, c)) in self.grounds.iter().enumerate() {
            s.push_str(&format!(
                "    link g{g}: d{i} -- ground {{ k = {k} N/m, c = {c} N*s/m }}\n"
            ));
        }
        for i in 0..self.masses.len() {
            s.push_str(&format!("    output T{i} = d{i} / base;\n"));
        }
        s.push_str("}\n");
        s
    }
}

fn z_of(num: &havoc_model::Evaluated, w: f64) -> DMatrix<Complex64> {
    let n = num.n;
    DMatrix::from_fn(n, n, |i, j| {
        Complex64::new(num.k.at(i, j) - w * w * num.m.at(i, j), w * num.c.at(i, j))
    })
}

proptest! {
    // A fixed seed keeps CI deterministic; change it to explore new cases.
    #![proptest_config(ProptestConfig { cases: 120, rng_seed: proptest::test_runner::RngSeed::Fixed(0x4a55_1e55), ..ProptestConfig::default() })]

    #[test]
    fn plan_and_dense_solves_agree(t in tree(), f in 0.01f64..5000.0) {
        let model = load_text(&t.text());
        let eqs = havoc_model::derive(&model);
        let mut s = Solver::new(&eqs, &model.defaults());
        let w = 2.0 * std::f64::consts::PI * f;
        let mut x = vec![Complex64::new(0.0, 0.0); s.n()];
        let mut y = x.clone();
        s.solve_dofs(w, &mut x).unwrap();
        s.solve_dense(w, &mut y).unwrap();
        let scale = y.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let kappa = s.condition_estimate(w);
        for (a, b) in x.iter().zip(&y) {
            // Both are backward stable: they agree to the condition number times ε.
            prop_assert!((a - b).norm() <= (1e-12 + kappa * 1e-15) * scale, "{a} vs {b}, kappa {kappa:e}");
        }
    }

    /// The batched walk (SIMD lanes, its own layout of the factor with a ring of diagonals)
    /// gives the scalar solve's DOFs and outputs on trees large enough to wrap around the
    /// ring, at a grid that ends in a partial block.
    #[test]
    fn batched_solves_are_the_scalar_ones(t in tree_of(2..40), f in 0.01f64..2000.0) {
        let model = load_text(&t.text());
        let eqs = havoc_model::derive(&model);
        let mut s = Solver::new(&eqs, &model.defaults());
        let (n, n_out) = (s.n(), s.n_outputs());
        let omegas: Vec<f64> = (0..37).map(|i| 2.0 * std::f64::consts::PI * f * (1.0 + 0.1 * i as f64)).collect();
        let mut dofs = vec![Complex64::new(0.0, 0.0); omegas.len() * n];
        let mut outputs = vec![Complex64::new(0.0, 0.0); omegas.len() * n_out];
        s.dofs_batched(&omegas, &mut dofs).unwrap();
        s.outputs_batched(&omegas, &mut outputs).unwrap();
        let (mut x, mut o) = (vec![Complex64::new(0.0, 0.0); n], vec![Complex64::new(0.0, 0.0); n_out]);
        for (i, &w) in omegas.iter().enumerate() {
            s.solve_dofs(w, &mut x).unwrap();
            s.outputs_at(w, &mut o).unwrap();
            let kappa = s.condition_estimate(w);
            let tolerance = 1e-12 + kappa * 1e-15;
            let scale = x.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for (a, b) in dofs[i * n..(i + 1) * n].iter().zip(&x) {
                prop_assert!((a - b).norm() <= tolerance * scale, "DOF {a} vs {b} at {w} rad/s");
            }
            for (a, b) in outputs[i * n_out..(i + 1) * n_out].iter().zip(&o) {
                prop_assert!((a - b).norm() <= tolerance * scale, "output {a} vs {b} at {w} rad/s");
            }
        }
    }

    #[test]
    fn driving_point_impedance_of_a_passive_model_has_a_nonnegative_real_part(t in tree(), f in 0.01f64..5000.0) {
        let model = load_text(&t.text());
        let eqs = havoc_model::derive(&model);
        let mut s = Solver::new(&eqs, &model.defaults());
        let w = 2.0 * std::f64::consts::PI * f;
        let r = s.response(w).unwrap();
        let z = r.impedance(w);
        // The power the handle puts in, ½ Re(Z)|V|², cannot be negative. Z is
        // a difference of terms as large as the input's own coupling
        // (kbb + iω cbb)/ω, to whose rounding it is compared (a tree of
        // massless nodes alone moves with the input: Z is exactly 0).
        let num = eqs.evaluate(&model.defaults());
        let coupling = Complex64::new(num.kbb, w * num.cbb).norm() / w;
        prop_assert!(z.re >= -1e-9 * z.norm().max(1e-6 * coupling), "Re Z = {} at {f} Hz", z.re);
    }

    #[test]
    fn reciprocity_and_continuity(t in tree(), f in 0.05f64..2000.0) {
        let model = load_text(&t.text());
        let eqs = havoc_model::derive(&model);
        let values = model.defaults();
        let num = eqs.evaluate(&values);
        let w = 2.0 * std::f64::consts::PI * f;
        // Reciprocity: the receptance Z⁻¹ is symmetric (force at i, motion at j).
        let h = z_of(&num, w).try_inverse().unwrap();
        let scale = h.iter().map(|v| v.norm()).fold(0.0, f64::max);
        for i in 0..num.n {
            for j in 0..num.n {
                prop_assert!((h[(i, j)] - h[(j, i)]).norm() <= 1e-9 * scale);
            }
        }
        // Continuity: relative changes of ±1e-7 to every number of the model
        // (alternating, so Z and b do not just scale together) move the
        // response by a comparably small amount.
        let mut s = Solver::new(&eqs, &values);
        let base = s.response(w).unwrap().outputs;
        let moved = load_text(&t.perturbed(1e-7).text());
        let eqs2 = havoc_model::derive(&moved);
        let mut s2 = Solver::new(&eqs2, &moved.defaults());
        let after = s2.response(w).unwrap().outputs;
        let kappa = s.condition_estimate(w);
        let scale = base.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let numbers = 3 * t.links.len() + 3 * t.grounds.len();
        let bound = 1e-7 * numbers as f64 * (10.0 + kappa);
        for (a, b) in base.iter().zip(&after) {
            prop_assert!((a - b).norm() <= bound * scale, "{a} -> {b}");
        }
        // And not identically: the perturbation does reach the response,
        // unless nothing resists the input (massless nodes only, no ground:
        // everything moves with it, T = 1 exactly).
        let resisted = t.masses.iter().any(|m| m.is_some()) || !t.grounds.is_empty();
        prop_assert!(!resisted || base.iter().zip(&after).any(|(a, b)| a != b));
    }

    #[test]
    fn the_static_limit_is_the_static_stiffness_solution(t in tree()) {
        let model = load_text(&t.text());
        let eqs = havoc_model::derive(&model);
        let num = eqs.evaluate(&model.defaults());
        let n = num.n;
        // Every DOF hangs from the input or the ground through a spring, so K is invertible.
        let k = DMatrix::from_row_slice(n, n, &num.k.to_dense());
        let x_static = k.lu().solve(&nalgebra::DVector::from_column_slice(&num.kb)).unwrap();
        let mut s = Solver::new(&eqs, &model.defaults());
        let r0 = s.response(0.0).unwrap();
        // At 1e-9 Hz the damping terms ωc/k are below 1e-7 for every generated model.
        let r = s.response(2.0 * std::f64::consts::PI * 1e-9).unwrap();
        for i in 0..n {
            prop_assert!((r0.dofs[i].re - x_static[i]).abs() <= 1e-9 * x_static[i].abs().max(1e-12));
            prop_assert!((r.dofs[i] - r0.dofs[i]).norm() <= 1e-6 * r0.dofs[i].norm().max(1e-12));
        }
    }
}

#[test]
fn condition_estimate_brackets_the_exact_condition_number() {
    for name in ["hand8", "hand8_isolator_dva", "chain2"] {
        let model = havoc_tests::load(&havoc_tests::model_path(name));
        let eqs = havoc_model::derive(&model);
        let num = eqs.evaluate(&model.defaults());
        let mut s = Solver::new(&eqs, &model.defaults());
        for f in [0.0, 1.0, 8.0, 60.0, 500.0, 5000.0] {
            let w = 2.0 * std::f64::consts::PI * f;
            let z = z_of(&num, w);
            let one = |m: &DMatrix<Complex64>| {
                (0..m.ncols())
                    .map(|j| m.column(j).iter().map(|v| v.norm()).sum::<f64>())
                    .fold(0.0, f64::max)
            };
            let exact = one(&z) * one(&z.clone().try_inverse().unwrap());
            let est = s.condition_estimate(w);
            // Hager's estimator is a lower bound, in practice within a small factor.
            assert!(
                est <= exact * (1.0 + 1e-9) && est >= exact / 10.0,
                "{name} f={f}: estimate {est:e} vs exact {exact:e}"
            );
        }
    }
}

#[test]
fn sweep_warns_when_digits_may_be_lost() {
    let dir = havoc_tests::scratch_dir("ill");
    let path = dir.join("ill.havoc");
    std::fs::write(
        &path,
        "model ill {\n input base: x;\n mass m1 = 1 kg;\n mass m2 = 1 kg;\n link a: base -- m1 { k = 1e13 N/m, c = 1 N*s/m }\n link b: m1 -- m2 { k = 1e-2 N/m }\n output T = m2 / base;\n}\n",
    )
    .unwrap();
    let run = havoc_tests::havoc(&["sweep", path.to_str().unwrap(), "--at", "0.001,1"]);
    assert_eq!(run.code, 0);
    assert!(
        run.stderr
            .contains("warning[W0204]: Z(ω) is ill-conditioned at 2 of 2 frequencies"),
        "{}",
        run.stderr
    );
    let fine = havoc_tests::havoc(&[
        "sweep",
        havoc_tests::model_path("hand8").to_str().unwrap(),
        "--freq",
        "0:500",
        "--points",
        "50",
    ]);
    assert!(!fine.stderr.contains("ill-conditioned"), "{}", fine.stderr);
    // A free rigid-body mode: no static response, a clear error.
    let free = dir.join("free.havoc");
    std::fs::write(&free, "model free {\n input base: x;\n mass m1 = 1 kg;\n mass m2 = 1 kg;\n mass m3 = 2 kg;\n link a: base -- m1 { k = 1e4 N/m, c = 1 N*s/m }\n link b: m2 -- m3 { k = 1e3 N/m }\n output T = m1 / base;\n}\n").unwrap();
    let run = havoc_tests::havoc(&["sweep", free.to_str().unwrap(), "--at", "0"]);
    assert_eq!(run.code, 2);
    assert!(
        run.stderr.contains("unconstrained (rigid-body) mode"),
        "{}",
        run.stderr
    );
    assert_eq!(
        havoc_tests::havoc(&["sweep", free.to_str().unwrap(), "--at", "5"]).code,
        0
    );
}
