//! The compiled back end (`model!`) against the interpreter, on every model in
//! models/, at seeded random parameter sets; and the solver's stability from
//! 0.01 Hz to 20 kHz.

use havoc::{OutputWalk, Solver};
use havoc_core::{Complex64, FrequencyResponse};
use havoc_tests::{load, model_path, SplitMix as Rng};

pub(crate) mod generated {
    havoc_macros::model!("../models/hand8.havoc");
    havoc_macros::model!("../models/hand8_isolator.havoc");
    havoc_macros::model!("../models/hand8_isolator_dva.havoc");
    havoc_macros::model!("../models/sdof.havoc");
    havoc_macros::model!("../models/chain2.havoc");
    havoc_macros::model!("../models/sdof_absorber.havoc");
    // Generated fixtures: random trees and a two-body model with every element kind.
    havoc_macros::model!("fixtures/tree_11.havoc");
    havoc_macros::model!("fixtures/tree_23.havoc");
    havoc_macros::model!("fixtures/tree_37.havoc");
    havoc_macros::model!("fixtures/bodies.havoc");
}

/// A random parameter set: inside a declared range, else within ×0.5..×2 of the default.
fn random_values(model: &havoc_model::Model, rng: &mut Rng) -> Vec<f64> {
    model
        .params
        .iter()
        .map(|p| match p.range {
            Some((lo, hi)) => lo + (hi - lo) * rng.unit(),
            None if p.default == 0.0 => 0.0,
            None => p.default * 2f64.powf(2.0 * rng.unit() - 1.0),
        })
        .collect()
}

trait Compiled {
    type Params: Default;
    type Prepared: FrequencyResponse;
    fn set(p: &mut Self::Params, name: &str, v: f64) -> bool;
    fn prepare(p: &Self::Params) -> Self::Prepared;
    /// Outputs (input force last) and DOF responses through the batched kernel,
    /// on the instruction set dispatch chooses and on every one [`on_every_instruction_set`] runs.
    fn batched(p: &Self::Prepared, omegas: &[f64]) -> Vec<Batched>;
}

/// One instruction set's batched outputs (input force last) and DOF responses.
struct Batched {
    instruction_set: &'static str,
    outputs: Vec<Vec<Complex64>>,
    dofs: Vec<Vec<Complex64>>,
}

/// Runs `$run(token)` with pulp's portable tokens of 1 and 8 lanes and each x86
/// level this CPU has.
macro_rules! on_every_instruction_set {
    ($run:expr) => {{
        let mut all = vec![$run(pulp::Scalar::new(), "portable")];
        all.push($run(pulp::Scalar512b, "portable, 8 lanes"));
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        {
            if let Some(v3) = pulp::x86::V3::try_new() {
                all.push($run(v3, "x86-64-v3"));
            }
            if let Some(v4) = pulp::x86::V4::try_new() {
                all.push($run(v4, "x86-64-v4"));
            }
        }
        all
    }};
}

macro_rules! compiled_model {
    ($tag:ident, $module:ident) => {
        struct $tag;
        impl Compiled for $tag {
            type Params = generated::$module::Params;
            type Prepared = generated::$module::Prepared;
            fn set(p: &mut Self::Params, name: &str, v: f64) -> bool {
                p.set(name, v)
            }
            fn prepare(p: &Self::Params) -> Self::Prepared {
                generated::$module::Prepared::new(p)
            }
            fn batched(p: &Self::Prepared, omegas: &[f64]) -> Vec<Batched> {
                use generated::$module as m;
                let collect = |outs: Vec<m::Outputs>, dofs: Vec<[Complex64; m::N_DOFS]>| {
                    let outputs = outs
                        .iter()
                        .map(|o| {
                            let mut v = o.to_array().to_vec();
                            v.push(o.input_force);
                            v
                        })
                        .collect();
                    (outputs, dofs.iter().map(|x| x.to_vec()).collect())
                };
                let zeros = || {
                    (
                        vec![m::Outputs::default(); omegas.len()],
                        vec![[Complex64::new(0.0, 0.0); m::N_DOFS]; omegas.len()],
                    )
                };
                let (mut outs, mut dofs) = zeros();
                p.outputs_batched(omegas, &mut outs);
                p.responses_batched(omegas, &mut dofs);
                let (outputs, dofs) = collect(outs, dofs);
                let mut all = vec![Batched {
                    instruction_set: "dispatched",
                    outputs,
                    dofs,
                }];
                all.extend(on_every_instruction_set!(|simd, instruction_set| {
                    let (mut outs, mut dofs) = zeros();
                    p.outputs_batched_on(simd, omegas, &mut outs);
                    p.responses_batched_on(simd, omegas, &mut dofs);
                    let (outputs, dofs) = collect(outs, dofs);
                    Batched {
                        instruction_set,
                        outputs,
                        dofs,
                    }
                }));
                all
            }
        }
    };
}

compiled_model!(Hand8, hand8);
compiled_model!(Hand8Isolator, hand8_isolator);
compiled_model!(Hand8IsolatorDva, hand8_isolator_dva);
compiled_model!(Sdof, sdof);
compiled_model!(Chain2, chain2);
compiled_model!(SdofAbsorber, sdof_absorber);
compiled_model!(Tree11, tree_11);
compiled_model!(Tree23, tree_23);
compiled_model!(Tree37, tree_37);
compiled_model!(Bodies, bodies);

fn log_grid(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64))
        .collect()
}

fn differential<C: Compiled>(name: &str, seed: u64) {
    let path = if name.starts_with("tree_") || name == "bodies" {
        havoc_tests::root().join(format!("tests/fixtures/{name}.havoc"))
    } else {
        model_path(name)
    };
    let model = load(&path);
    let eqs = havoc_model::derive(&model);
    let mut rng = Rng(seed);
    let freqs = log_grid(0.5, 2000.0, 200);
    let mut worst: f64 = 0.0;
    for set in 0..20 {
        let values = if set == 0 {
            model.defaults()
        } else {
            random_values(&model, &mut rng)
        };
        let mut params = C::Params::default();
        for (p, v) in model.params.iter().zip(&values) {
            assert!(
                C::set(&mut params, &p.name, *v),
                "{name}: no field {}",
                p.name
            );
        }
        let mut compiled = C::prepare(&params);
        let mut interpreted = Solver::new(&eqs, &values);
        let n_out = interpreted.n_outputs();
        assert_eq!(compiled.n_outputs(), n_out);
        let (mut a, mut b) = (
            vec![Complex64::new(0.0, 0.0); n_out],
            vec![Complex64::new(0.0, 0.0); n_out],
        );
        let (mut xa, mut xb) = (
            vec![Complex64::new(0.0, 0.0); eqs.n()],
            vec![Complex64::new(0.0, 0.0); eqs.n()],
        );
        let omegas: Vec<f64> = freqs
            .iter()
            .map(|f| 2.0 * std::f64::consts::PI * f)
            .collect();
        // 200 points: 25 full batches; the last 3 also make a partial one.
        for omegas in [&omegas[..], &omegas[..3]] {
            for run in C::batched(&compiled, omegas) {
                for (k, &w) in omegas.iter().enumerate() {
                    interpreted.solve_outputs(w, &mut b).unwrap();
                    FrequencyResponse::solve_dofs(&mut interpreted, w, &mut xb).unwrap();
                    let force = interpreted.input_force_of(w, &xb);
                    let want = b.iter().chain(std::iter::once(&force)).chain(&xb);
                    for (x, y) in run.outputs[k].iter().chain(&run.dofs[k]).zip(want) {
                        let rel = (x - y).norm() / y.norm().max(1e-300);
                        worst = worst.max(rel);
                        assert!(
                            rel < 1e-10,
                            "{name} set {set} ω={w}: batched ({}) {x} vs interpreted {y}",
                            run.instruction_set
                        );
                    }
                }
            }
        }
        for &f in &freqs {
            let w = 2.0 * std::f64::consts::PI * f;
            compiled.solve_outputs(w, &mut a).unwrap();
            interpreted.solve_outputs(w, &mut b).unwrap();
            compiled.solve_dofs(w, &mut xa).unwrap();
            FrequencyResponse::solve_dofs(&mut interpreted, w, &mut xb).unwrap();
            for (x, y) in a.iter().zip(&b).chain(xa.iter().zip(&xb)) {
                let rel = (x - y).norm() / y.norm().max(1e-300);
                worst = worst.max(rel);
                assert!(
                    rel < 1e-10,
                    "{name} set {set} f={f}: compiled {x} vs interpreted {y}"
                );
            }
        }
    }
    eprintln!("{name}: worst relative difference {worst:e}");
}

#[test]
fn compiled_scalar_batched_and_interpreted_agree_on_every_bundled_model() {
    differential::<Hand8>("hand8", 1);
    differential::<Hand8Isolator>("hand8_isolator", 2);
    differential::<Hand8IsolatorDva>("hand8_isolator_dva", 3);
    differential::<Sdof>("sdof", 4);
    differential::<Chain2>("chain2", 5);
    differential::<SdofAbsorber>("sdof_absorber", 6);
}

#[test]
fn compiled_scalar_batched_and_interpreted_agree_on_generated_fixtures() {
    differential::<Tree11>("tree_11", 11);
    differential::<Tree23>("tree_23", 23);
    differential::<Tree37>("tree_37", 37);
    differential::<Bodies>("bodies", 41);
}

#[test]
fn compiled_matrices_equal_the_derivation() {
    let model = load(&model_path("hand8_isolator_dva"));
    let eqs = havoc_model::derive(&model);
    let p = generated::hand8_isolator_dva::Params {
        beta: 135f64.to_radians(),
        ..Default::default()
    };
    let mut values = model.defaults();
    values[model.param_index("beta").unwrap()] = p.beta;
    let m = generated::hand8_isolator_dva::matrices(&p);
    let num = eqs.evaluate(&values);
    let n = num.n;
    for i in 0..n {
        for j in 0..n {
            for (x, y) in [
                (m.m[i][j], num.m.at(i, j)),
                (m.c[i][j], num.c.at(i, j)),
                (m.k[i][j], num.k.at(i, j)),
            ] {
                assert!(
                    (x - y).abs() <= 1e-13 * y.abs().max(1.0),
                    "({i},{j}): {x} vs {y}"
                );
            }
        }
        assert_eq!(m.kb[i], num.kb[i]);
        assert_eq!(m.cb[i], num.cb[i]);
    }
    assert_eq!(
        generated::hand8_isolator_dva::DOF_NAMES,
        ["xq", "xr", "xf", "xw", "xa", "ux", "uy", "th", "n1", "n2", "xi"]
    );
    assert_eq!(generated::hand8_isolator_dva::N_DOFS, 11);
}

#[test]
fn the_generated_plan_is_stable_over_0_01_hz_to_20_khz_at_random_parameters() {
    // Against a dense pivoting solve of the same matrices, at 400 log-spaced frequencies.
    let model = load(&model_path("hand8_isolator_dva"));
    let mut rng = Rng(42);
    for _ in 0..20 {
        let values = random_values(&model, &mut rng);
        let mut params = generated::hand8_isolator_dva::Params::default();
        for (p, v) in model.params.iter().zip(&values) {
            params.set(&p.name, *v);
        }
        let prepared = generated::hand8_isolator_dva::Prepared::new(&params);
        for f in log_grid(0.01, 20_000.0, 400) {
            let w = 2.0 * std::f64::consts::PI * f;
            let x = prepared.try_response(w).unwrap();
            let y = prepared.solve_dense(w).unwrap();
            let scale = y.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for (a, b) in x.iter().zip(&y) {
                assert!(
                    (a - b).norm() <= 1e-9 * b.norm() + 1e-12 * scale,
                    "f={f}: {a} vs {b}"
                );
            }
        }
    }
}

#[test]
fn inline_models_compile_too() {
    havoc_macros::model! {
        /// An inline SDOF.
        model inline_sdof {
            param k: stiffness = 2.5e4 N/m;
            param c: damping = 30 N*s/m fixed;
            input base: x;
            mass m1 = 0.8 kg;
            link support: base -- m1 { k = k, c = c }
            output T = m1 / base;
        }
    }
    let p = inline_sdof::Params::default();
    assert_eq!(inline_sdof::PARAM_NAMES, ["k"]); // the fixed `c` is a constant
    let w = 2.0 * std::f64::consts::PI * 12.0;
    let t = inline_sdof::outputs(&p, w).T;
    let want = Complex64::new(2.5e4, w * 30.0) / Complex64::new(2.5e4 - 0.8 * w * w, w * 30.0);
    assert!((t - want).norm() < 1e-13 * want.norm());
}

/// Frequencies (rad/s) for the zero-pivot fixture: its singular-pivot ω = 1 three times, in
/// full and partial batches.
const ZERO_PIVOT_OMEGAS: [f64; 11] = [0.5, 1.0, 1.5, 0.25, 2.0, 3.0, 1.0, 0.75, 1.25, 1.0, 4.0];

/// The zero-pivot fixture's (x1, x2) at ω, from the closed form of its 2×2
/// solve: det = (2 − 2ω²)(1 − ω²/2) − 1.
fn zero_pivot_exact(w: f64) -> (f64, f64) {
    let (z11, z22) = (2.0 - 2.0 * w * w, 1.0 - 0.5 * w * w);
    let det = z11 * z22 - 1.0;
    (z22 / det, 1.0 / det)
}

#[test]
fn batched_lanes_with_an_unsafe_pivot_take_the_pivoting_path() {
    // Z = [[0, −1], [−1, 0.5]] at ω = 1 rad/s, b = [1, 0], so x1 = −0.5, x2 = −1.
    havoc_macros::model!("fixtures/zero_pivot.havoc");
    let prepared = zero_pivot::Prepared::new(&zero_pivot::Params::default());
    let omegas = ZERO_PIVOT_OMEGAS;
    let mut out = [zero_pivot::Outputs::default(); 11];
    prepared.outputs_batched(&omegas, &mut out);
    let mut runs = vec![(out, "dispatched")];
    runs.extend(on_every_instruction_set!(|simd, instruction_set| {
        let mut out = [zero_pivot::Outputs::default(); 11];
        prepared.outputs_batched_on(simd, &omegas, &mut out);
        (out, instruction_set)
    }));
    for (out, instruction_set) in runs {
        for (&w, o) in omegas.iter().zip(&out) {
            let (x1, x2) = zero_pivot_exact(w);
            assert!(
                (o.T1 - Complex64::new(x1, 0.0)).norm() < 1e-14,
                "{instruction_set} ω={w}: {}",
                o.T1
            );
            assert!(
                (o.T2 - Complex64::new(x2, 0.0)).norm() < 1e-14,
                "{instruction_set} ω={w}: {}",
                o.T2
            );
        }
        assert_eq!(
            (out[1].T1, out[1].T2),
            (Complex64::new(-0.5, 0.0), Complex64::new(-1.0, 0.0)),
            "{instruction_set}"
        );
    }
}

/// The trait's batched outputs (rows stored from the kernel's registers, each tested finite)
/// are the kernel's `Outputs` bit for bit — full and partial batches, lanes an unsafe pivot
/// sends to the pivoting path — and a frequency where Z is singular is the interpreter's
/// error, at the same frequency.
#[test]
fn the_traits_batched_rows_are_the_kernels_outputs() {
    havoc_macros::model!("fixtures/zero_pivot.havoc");
    let prepared = zero_pivot::Prepared::new(&zero_pivot::Params::default());
    let omegas = ZERO_PIVOT_OMEGAS;
    let mut outputs = [zero_pivot::Outputs::default(); 11];
    prepared.outputs_batched(&omegas, &mut outputs);
    let mut rows = vec![Complex64::new(f64::NAN, 0.0); 2 * omegas.len()];
    let mut through_trait = prepared;
    FrequencyResponse::outputs_batched(&mut through_trait, &omegas, &mut rows).unwrap();
    for (o, row) in outputs.iter().zip(rows.chunks_exact(2)) {
        assert_eq!(row, o.to_array());
    }

    let mut dva = generated::hand8_isolator_dva::Prepared::new(&Default::default());
    // 37 frequencies: four full batches of 8 lanes and a partial one.
    let omegas: Vec<f64> = (0..37).map(|i| 12.0 * 1.16f64.powi(i)).collect();
    let mut outputs = vec![generated::hand8_isolator_dva::Outputs::default(); omegas.len()];
    dva.outputs_batched(&omegas, &mut outputs);
    let n_out = FrequencyResponse::n_outputs(&dva);
    let mut rows = vec![Complex64::new(f64::NAN, 0.0); n_out * omegas.len()];
    FrequencyResponse::outputs_batched(&mut dva, &omegas, &mut rows).unwrap();
    for (o, row) in outputs.iter().zip(rows.chunks_exact(n_out)) {
        assert_eq!(row, o.to_array());
    }

    // Undamped, k − ω²m is exactly 0 at ω = 2 rad/s: singular, the fifth of six frequencies.
    havoc_macros::model! {
        model undamped {
            input base: x;
            mass m1 = 1 kg;
            link spring: base -- m1 { k = 4 N/m }
            output T = m1 / base;
        }
    }
    let text = "model undamped { input base: x; mass m1 = 1 kg; link spring: base -- m1 { k = 4 N/m } output T = m1 / base; }";
    let model = havoc_tests::load_text(text);
    let mut interpreted = Solver::new(&havoc_model::derive(&model), &model.defaults());
    let mut compiled = undamped::Prepared::new(&undamped::Params::default());
    let omegas = [0.5, 1.0, 1.5, 1.75, 2.0, 3.0];
    let mut rows = [Complex64::new(0.0, 0.0); 6];
    let e1 = FrequencyResponse::outputs_batched(&mut interpreted, &omegas, &mut rows).unwrap_err();
    let e2 = FrequencyResponse::outputs_batched(&mut compiled, &omegas, &mut rows).unwrap_err();
    assert_eq!(e1, e2);
    assert_eq!(e2, havoc_core::SolveError::singular_at(2.0));
}

#[test]
fn the_flop_count_is_the_kernels_arithmetic() {
    // SDOF, counted by hand from the kernel's operations: ω² 1; assembly
    // k − ω²m + iωc 3; pivot floor A + ω²(B + ω²C) 4 (the tolerance is in
    // A, B, C); checked reciprocal 6 (|d|² 3, division 1, conj·1/|d|² 2);
    // right-hand side iω cb 1; y ×= r 6; output x / handle 0 (a unit
    // coefficient is not multiplied); input force by the balance of momentum,
    // −ω² (m x): ω² 1, m x 2, force −= ω² (m x) 4.
    assert_eq!(generated::sdof::FLOPS_PER_POINT, 28);
}

/// `havoc::model!` is the same compiler reached through the std crate, its
/// generated code rooted at havoc's re-export of havoc-core: same values bit
/// for bit as `havoc_macros::model!`, scalar and batched.
#[test]
fn the_macro_through_havoc_generates_the_same_solver() {
    mod via_havoc {
        havoc::model!("../models/hand8_isolator_dva.havoc");
    }
    use generated::hand8_isolator_dva as direct;
    use via_havoc::hand8_isolator_dva as through;
    let (mut a, mut b) = (direct::Params::default(), through::Params::default());
    a.beta = 120f64.to_radians();
    b.beta = 120f64.to_radians();
    let omegas = log_grid(0.5, 2000.0, 37);
    for &w in &omegas {
        assert_eq!(direct::outputs(&a, w).HTF, through::outputs(&b, w).HTF);
    }
    let mut out_a = vec![direct::Outputs::default(); omegas.len()];
    let mut out_b = vec![through::Outputs::default(); omegas.len()];
    direct::Prepared::new(&a).outputs_batched(&omegas, &mut out_a);
    through::Prepared::new(&b).outputs_batched(&omegas, &mut out_b);
    for (x, y) in out_a.iter().zip(&out_b) {
        assert_eq!(x.to_array(), y.to_array());
        assert_eq!(x.input_force, y.input_force);
    }
    assert_eq!(direct::FLOPS_PER_POINT, through::FLOPS_PER_POINT);
}

/// The interpreter's batched solve gives the scalar solve's outputs (to
/// rounding: it multiplies by reciprocals where the scalar path divides) on
/// every bundled model and fixture and the published models (outputs of every
/// form: relative motions, velocities, forces, impedances), at random parameter
/// sets, over full and partial batches from 0 Hz to 20 kHz, with the factor kept
/// for a backward pass and with the outputs projected (each term substituted
/// forward).
#[test]
fn the_batched_interpreter_agrees_with_the_scalar_one() {
    let mut files: Vec<_> = havoc_tests::BUNDLED.iter().map(|m| model_path(m)).collect();
    for fixture in [
        "tree_11",
        "tree_23",
        "tree_37",
        "bodies",
        "free_pair",
        "buckling_bar",
        "every_output",
        "relative",
        "nodes_only",
    ] {
        files.push(havoc_tests::root().join(format!("tests/fixtures/{fixture}.havoc")));
    }
    for published in ["dri", "dong2013_xh"] {
        files.push(havoc_tests::root().join(format!("models/literature/{published}.havoc")));
    }
    let mut omegas: Vec<f64> = log_grid(0.01, 20_000.0, 203)
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f)
        .collect();
    omegas.insert(0, 0.0);
    let mut rng = Rng(11);
    let mut worst: f64 = 0.0;
    for path in &files {
        let model = load(path);
        let eqs = havoc_model::derive(&model);
        for set in 0..5 {
            let values = if set == 0 {
                model.defaults()
            } else {
                random_values(&model, &mut rng)
            };
            // Both walks of the outputs, each against the scalar solve.
            for walk in [OutputWalk::KeptFactor, OutputWalk::Projected] {
                let mut solver = Solver::new(&eqs, &values).with_output_walk(walk);
                assert_eq!(solver.projects_outputs(), walk == OutputWalk::Projected);
                let n_out = solver.n_outputs();
                let mut batched = vec![Complex64::new(0.0, 0.0); omegas.len() * n_out];
                let mut scalar = vec![Complex64::new(0.0, 0.0); n_out];
                match solver.outputs_batched(&omegas, &mut batched) {
                    Ok(()) => {
                        for (i, &w) in omegas.iter().enumerate() {
                            solver.outputs_at(w, &mut scalar).unwrap();
                            let row = &batched[i * n_out..(i + 1) * n_out];
                            // An output undefined there (an impedance at 0 Hz) is NaN on both.
                            let scale = scalar
                                .iter()
                                .map(|z| z.norm())
                                .filter(|z| z.is_finite())
                                .fold(1e-300, f64::max);
                            for (x, y) in row.iter().zip(&scalar) {
                                if y.is_nan() {
                                    assert!(x.is_nan(), "{path:?} set {set} ({walk:?}) ω={w}: {x}");
                                    continue;
                                }
                                let rel = (x - y).norm() / scale;
                                worst = worst.max(rel);
                                assert!(
                                    rel < 1e-12,
                                    "{path:?} set {set} ({walk:?}) ω={w}: {x} vs {y}"
                                );
                            }
                        }
                    }
                    // A model singular somewhere (a free body at 0 Hz): the scalar
                    // solve fails there too.
                    Err(e) => {
                        let fails = omegas
                            .iter()
                            .any(|&w| solver.outputs_at(w, &mut scalar).is_err());
                        assert!(
                            fails,
                            "{path:?} set {set} ({walk:?}): batched failed ({e}), scalar did not"
                        );
                    }
                }
            }
        }
    }
    eprintln!("batched interpreter: worst relative difference {worst:e}");
}

/// The projected walk's rings of term values stay within the kept factor's memory: asked for
/// on a star (a hub mass on the input, each leaf on the hub, every leaf an output), whose hub
/// every leaf's column updates so that the ring spans the model, it is taken for 30 leaves
/// (30 terms × 32 entries, below `PROJECTED_RING_ENTRIES`) and not for 100 (100 × 128, above
/// both that and the kept factor and DOFs), and the values are the scalar solve's either way.
#[test]
fn the_projected_walk_is_not_taken_where_its_terms_outgrow_the_factor() {
    for (leaves, projects) in [(30, true), (100, false)] {
        let mut text = String::from(
            "model star {\n    input base: x;\n    mass hub = 1 kg;\n    \
             link h: base -- hub { k = 1e5 N/m, c = 20 N*s/m }\n",
        );
        for i in 0..leaves {
            let k = 1e4 * (1.0 + 0.01 * i as f64);
            text.push_str(&format!(
                "    mass m{i} = 0.1 kg;\n    link l{i}: hub -- m{i} {{ k = {k:?} N/m, c = 3 N*s/m }}\n    output T{i} = m{i} / base;\n"
            ));
        }
        text.push_str("}\n");
        let model = havoc_tests::load_text(&text);
        let eqs = havoc_model::derive(&model);
        let mut solver =
            Solver::new(&eqs, &model.defaults()).with_output_walk(OutputWalk::Projected);
        assert_eq!(solver.projects_outputs(), projects, "{leaves} leaves");
        assert!(
            !Solver::new(&eqs, &model.defaults()).projects_outputs(),
            "{leaves} leaves: the terms' substitutions cost more than the backward pass"
        );
        let omegas: Vec<f64> = (1..=20).map(|i| 37.0 * i as f64).collect();
        let mut batched = vec![Complex64::new(0.0, 0.0); omegas.len() * leaves];
        solver.outputs_batched(&omegas, &mut batched).unwrap();
        let mut scalar = vec![Complex64::new(0.0, 0.0); leaves];
        for (i, &w) in omegas.iter().enumerate() {
            solver.outputs_at(w, &mut scalar).unwrap();
            let scale = scalar.iter().map(|z| z.norm()).fold(1e-300, f64::max);
            for (x, y) in batched[i * leaves..(i + 1) * leaves].iter().zip(&scalar) {
                assert!((x - y).norm() <= 1e-12 * scale, "ω={w}: {x} vs {y}");
            }
        }
    }
}

/// A pivot that is exactly zero in one lane sends that lane to the pivoting
/// scalar path: the zero-pivot chain of the compiled test, interpreted.
#[test]
fn the_batched_interpreter_pivots_where_a_lane_needs_it() {
    let model = load(&havoc_tests::root().join("tests/fixtures/zero_pivot.havoc"));
    let eqs = havoc_model::derive(&model);
    for walk in [OutputWalk::KeptFactor, OutputWalk::Projected] {
        let mut solver = Solver::new(&eqs, &model.defaults()).with_output_walk(walk);
        let omegas = ZERO_PIVOT_OMEGAS;
        let mut out = vec![Complex64::new(0.0, 0.0); 2 * omegas.len()];
        let fallbacks = solver.fallbacks;
        solver.outputs_batched(&omegas, &mut out).unwrap();
        assert_eq!(
            solver.fallbacks - fallbacks,
            3,
            "the three lanes at ω = 1 rad/s"
        );
        for (i, &w) in omegas.iter().enumerate() {
            let (x1, x2) = zero_pivot_exact(w);
            assert!(
                (out[2 * i] - Complex64::new(x1, 0.0)).norm() < 1e-14,
                "ω={w} ({walk:?})"
            );
            assert!(
                (out[2 * i + 1] - Complex64::new(x2, 0.0)).norm() < 1e-14,
                "ω={w} ({walk:?})"
            );
        }
    }
}
