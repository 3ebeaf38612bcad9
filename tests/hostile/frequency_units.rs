//! Hz and rad/s are never silently equal: a frequency counts cycles, an angular frequency
//! radians, and a value of one given for the other is converted by 2π or refused.

use std::f64::consts::TAU;

use havoc_tests::{havoc, load_text, rel, scratch_file};

/// The DRI's spine (Stech & Payne): ω = 52.9 rad/s, ζ = 0.224, written with an angular
/// frequency, beside a frequency parameter given in rad/s.
const DRI: &str = "model dri {
    param wn: angular_frequency = 52.9 rad/s;
    param f0: frequency = 52.9 rad/s;
    param zeta: ratio = 0.224;
    param m: mass = 1 kg;
    input base: x;
    mass x1 = m;
    link spine: base -- x1 { k = m*wn^2, c = 2*zeta*m*wn }
    output T = x1 / base;
}";

fn sdof_with_stiffness(k: &str) -> String {
    format!(
        "model s {{
    param f: frequency = 8.419 Hz;
    param m: mass = 2 kg;
    input base: x;
    mass x1 = m;
    link l: base -- x1 {{ k = {k}, c = 1 N*s/m }}
    output T = x1 / base;
}}"
    )
}

fn check_errors(text: &str) -> String {
    let mut loader = havoc_model::Loader::new();
    let file = loader.load_str("f.havoc", text, None);
    let name = loader.main_model(file).unwrap().to_string();
    match loader.build(&name) {
        Ok(_) => String::new(),
        Err(e) => loader.sources.render_all(&e),
    }
}

#[test]
fn file_defaults_keep_each_quantity_in_its_own_unit() {
    let m = load_text(DRI);
    let wn = &m.params[m.param_index("wn").unwrap()];
    let f0 = &m.params[m.param_index("f0").unwrap()];
    assert_eq!(wn.default, 52.9);
    assert!(rel(f0.default, 52.9 / TAU) < 1e-15, "{}", f0.default);
    assert_eq!(wn.format(wn.default), "52.9 rad/s");
    assert_eq!(f0.format(f0.default), "8.41929648956 Hz");
    // k = m wn² gives the natural frequency 52.9 rad/s = 8.419 Hz.
    let k = havoc_model::derive(&m).evaluate(&m.defaults()).k.at(0, 0);
    assert!(rel(k, 52.9 * 52.9) < 1e-15);
}

#[test]
fn info_and_set_convert_by_two_pi() {
    let path = scratch_file("hostile-freq", "dri.havoc", DRI);
    let path = path.to_str().unwrap();
    let info = havoc(&["info", path]);
    assert_eq!(info.code, 0, "{}", info.stderr);
    assert!(info.stdout.contains("52.9 rad/s"), "{}", info.stdout);
    assert!(info.stdout.contains("8.41929648956 Hz"), "{}", info.stdout);
    // A frequency in Hz for the angular one is 2π times as large in rad/s: the mode stays.
    let set = havoc(&["info", path, "--set", "wn=8.419 Hz"]);
    assert_eq!(set.code, 0, "{}", set.stderr);
    assert!(set.stdout.contains("52.8981371011 rad/s"), "{}", set.stdout);
    let natural = set
        .stdout
        .split("undamped natural frequencies:")
        .nth(1)
        .unwrap();
    assert!(natural.trim_start().starts_with("1  8.419 Hz"), "{natural}");
    // And an angular frequency for the one in Hz is divided by 2π.
    let set = havoc(&["info", path, "--set", "f0=52.9 rad/s"]);
    assert!(set.stdout.contains("8.41929648956 Hz"), "{}", set.stdout);
}

#[test]
fn two_pi_f_is_angular_and_f_alone_is_refused_where_radians_are_meant() {
    let m = load_text(&sdof_with_stiffness("m*(2*pi*f)^2"));
    let k = havoc_model::derive(&m).evaluate(&m.defaults()).k.at(0, 0);
    assert!(rel(k, 2.0 * (TAU * 8.419f64).powi(2)) < 1e-15);
    let text = check_errors(&sdof_with_stiffness("m*f^2"));
    assert!(
        text.contains("uses a frequency in Hz as an angular frequency") && text.contains("2*pi*f"),
        "{text}"
    );
    // Neither adds to an angular frequency without the factor.
    let text = check_errors(&sdof_with_stiffness("m*f*(f + 3 rad/s)"));
    assert!(text.contains("cannot add"), "{text}");
}

#[test]
fn a_bare_inverse_second_is_not_taken_for_hertz() {
    // sqrt(k/m) is an angular frequency and 1/T may be a frequency in Hz: which one is
    // meant cannot be told, so a frequency parameter refuses it, naming the factor.
    let text = check_errors(
        "model s { param f: frequency = sqrt(4 N/m / 1 kg); input b: x; mass x1 = 1 kg;
          link l: b -- x1 { k = 1 N/m, c = 1 N*s/m } output T = x1 / b; }",
    );
    assert!(
        text.contains("must be a frequency in Hz") && text.contains("2*pi"),
        "{text}"
    );
    let m = load_text(
        "model s { param f: frequency = sqrt(4 N/m / 1 kg)/(2*pi); param w: angular_frequency = sqrt(4 N/m / 1 kg);
          input b: x; mass x1 = 1 kg; link l: b -- x1 { k = 1 N/m, c = 1 N*s/m } output T = x1 / b; }",
    );
    assert!(rel(m.defaults()[0], 2.0 / TAU) < 1e-15);
    assert_eq!(m.defaults()[1], 2.0);
}

mod inline {
    havoc_macros::model! {
        /// The DRI spine, inline.
        model dri_inline {
            param wn: angular_frequency = 52.9 rad/s;
            param f0: frequency = 52.9 rad/s;
            param zeta: ratio = 0.224;
            input base: x;
            mass x1 = 1 kg;
            link spine: base -- x1 { k = 1 kg * wn^2, c = 2*zeta*1 kg*wn }
            output T = x1 / base;
        }
    }
}

#[test]
fn inline_models_and_generated_params_hold_each_unit() {
    let p = inline::dri_inline::Params::default();
    assert_eq!(p.wn, 52.9);
    assert!(rel(p.f0, 52.9 / TAU) < 1e-15);
    // The generated Params document each field in its unit.
    let m = load_text(DRI);
    let eqs = havoc_model::derive(&m);
    let code = havoc_codegen::generate(&m, &eqs, &[]).tokens.to_string();
    assert!(
        code.contains("`wn`: angular frequency, in rad/s; default 52.9 rad/s."),
        "{code}"
    );
    assert!(
        code.contains("`f0`: frequency, in Hz; default 8.41929648956 Hz."),
        "{code}"
    );
}
