//! MODEL.md's check values of |T|, from an independent derivation, reproduced
//! by the interpreter to 1e-9 relative.

use std::path::PathBuf;

use havoc::Solver;

fn models_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

/// (variant, beta deg, f Hz, HTW, HTF, HTU) as printed in MODEL.md (9 significant digits).
const CHECK_VALUES: &[(&str, f64, f64, &str, &str, &str)] = &[
    (
        "hand8",
        0.0,
        2.0,
        "0.968702987",
        "0.876292931",
        "0.635198317",
    ),
    (
        "hand8",
        0.0,
        30.0,
        "0.596075544",
        "0.301257689",
        "0.0386482034",
    ),
    (
        "hand8",
        90.0,
        2.0,
        "0.985660208",
        "0.932573735",
        "0.616544469",
    ),
    (
        "hand8",
        90.0,
        8.0,
        "1.08673917",
        "0.898733989",
        "0.781864795",
    ),
    (
        "hand8",
        90.0,
        30.0,
        "0.590177019",
        "0.295111159",
        "0.0380095661",
    ),
    (
        "hand8",
        90.0,
        120.0,
        "0.0995066269",
        "0.0141097975",
        "0.000454985932",
    ),
    (
        "hand8",
        90.0,
        400.0,
        "0.0202495334",
        "0.000871702338",
        "8.57063426e-06",
    ),
    (
        "hand8",
        135.0,
        8.0,
        "1.07452869",
        "0.870060097",
        "0.769473552",
    ),
    (
        "hand8_isolator",
        135.0,
        30.0,
        "0.487430973",
        "0.244731726",
        "0.0314042409",
    ),
    (
        "hand8_isolator",
        135.0,
        120.0,
        "0.0669996992",
        "0.00952314421",
        "0.000295779581",
    ),
    (
        "hand8_isolator_dva",
        135.0,
        8.0,
        "1.07912898",
        "0.876299741",
        "0.774991839",
    ),
    (
        "hand8_isolator_dva",
        135.0,
        30.0,
        "0.500837656",
        "0.249601418",
        "0.032029125",
    ),
];

/// A printed number and half a unit of its last digit.
fn printed(text: &str) -> (f64, f64) {
    let value: f64 = text.parse().unwrap();
    let (mantissa, exp) = match text.split_once(['e', 'E']) {
        Some((m, e)) => (m, e.parse::<i32>().unwrap()),
        None => (text, 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    (value, 0.5 * 10f64.powi(exp - decimals))
}

#[test]
fn interpreter_reproduces_the_check_values() {
    for &(variant, beta, f, htw, htf, htu) in CHECK_VALUES {
        let path = models_dir().join(format!("{variant}.havoc"));
        let (loader, model) = havoc_model::load_model(&path, None);
        let model = model.unwrap_or_else(|e| panic!("{}", loader.sources.render_all(&e)));
        let eqs = havoc_model::derive(&model);
        let mut values = model.defaults();
        values[model.param_index("beta").unwrap()] = beta.to_radians();
        let mut solver = Solver::new(&eqs, &values);
        let r = solver.response(2.0 * std::f64::consts::PI * f).unwrap();
        let names: Vec<&str> = model.outputs.iter().map(|o| o.name.as_str()).collect();
        for (name, want) in [("HTW", htw), ("HTF", htf), ("HTU", htu)] {
            let o = names.iter().position(|n| *n == name).unwrap();
            let got = r.outputs[o].norm();
            let (value, half_ulp) = printed(want);
            let rel = (got - value).abs() / value;
            // Agreement to the table's last printed digit (its rounding), which
            // is 1e-9 relative or better wherever 9 digits resolve it.
            assert!(
                (got - value).abs() <= half_ulp * (1.0 + 1e-6)
                    && (rel <= 1e-9 || half_ulp / value > 1e-9),
                "{variant} beta={beta} f={f} {name}: {got:.12e} vs {want} (rel {rel:e})"
            );
        }
    }
}
