//! Values as written in the language: integer powers against the products they stand for,
//! and their precedence against signs and units.

use havoc_tests::load_text;

/// A one-body model whose inertia, stiffness and damping are the given values.
fn model(inertia: &str, stiffness: &str, damping: &str) -> String {
    format!(
        "model powers {{
    param L: length = 30 cm;
    param f: frequency = 12 Hz;
    param k0: stiffness = 4 N/mm;
    input base: x;
    body arm {{ mass = 1.5 kg; inertia = {inertia}; axis = 30 deg; point p = L/2; }}
    link l: base -- arm.p along x {{ k = {stiffness}, c = {damping} }}
    torsion t: arm -- ground {{ k = 2 N*m/rad, c = 0.1 N*m*s/rad }}
    output T = arm.p.x / base;
}}"
    )
}

fn matrices(text: &str) -> havoc_model::Evaluated {
    let m = load_text(text);
    havoc_model::derive(&m).evaluate(&m.defaults())
}

#[test]
fn integer_powers_equal_repeated_products() {
    let powers = matrices(&model(
        "1.5 kg * L^2 / 12",
        "k0 * (f / 10 Hz)^3",
        "k0 * (2 * pi * f)^-1",
    ));
    let products = matrices(&model(
        "1.5 kg * L * L / 12",
        "k0 * (f / 10 Hz) * (f / 10 Hz) * (f / 10 Hz)",
        "k0 / (2 * pi * f)",
    ));
    assert_eq!(powers.m, products.m);
    assert_eq!(powers.k, products.k);
    assert_eq!(powers.c, products.c);
    // And the numbers themselves: I = m L²/12, k = k0 (f/10 Hz)³.
    let n = powers.n;
    assert!((powers.m.at(n - 1, n - 1) - 1.5 * 0.3 * 0.3 / 12.0).abs() < 1e-15);
    let want_k = 4000.0 * 1.2f64.powi(3);
    assert!((powers.kb.iter().map(|v| v.abs()).fold(0.0, f64::max) - want_k).abs() < 1e-9);
}

#[test]
fn a_power_binds_tighter_than_a_sign_and_a_unit_to_its_number() {
    // -L^2 is -(L^2), so this inertia is negative and rejected, whatever the sign's place.
    for inertia in ["-L^2 * 1 kg", "-(L^2) * 1 kg"] {
        let mut loader = havoc_model::Loader::new();
        let file = loader.load_str("p.havoc", &model(inertia, "k0", "1 N*s/m"), None);
        let name = loader.main_model(file).unwrap().to_string();
        let errors = loader.build(&name).unwrap_err();
        let text = loader.sources.render_all(&errors);
        assert!(
            text.contains("the inertia of body `arm` is -0.09 (SI)"),
            "{text}"
        );
    }
    // (L)^2 with a unit power after a number: 1 kg*m^2 is the unit, (L/1 m)^2 a pure number.
    let m = matrices(&model("1 kg*m^2 * (L / 1 m)^2", "k0", "1 N*s/m"));
    assert!((m.m.at(m.n - 1, m.n - 1) - 0.09).abs() < 1e-15);
}

#[test]
fn a_child_model_gives_inherited_parameters_new_defaults() {
    let text = format!(
        "{}\nmodel heavy extends hand8 {{\n    param beta = 135 deg;\n    param Fp = 50 N;\n}}\n\
         model heavier extends heavy {{\n    param Fp = 60 N;\n}}\n",
        std::fs::read_to_string(havoc_tests::model_path("hand8")).unwrap()
    );
    let build = |name: &str| {
        let mut loader = havoc_model::Loader::new();
        loader.load_str("variants.havoc", &text, None);
        loader
            .build(name)
            .unwrap_or_else(|e| panic!("{}", loader.sources.render_all(&e)))
    };
    let parent = build("hand8");
    for (name, fp) in [("heavy", 50.0), ("heavier", 60.0)] {
        let child = build(name);
        // Same parameters, in the same order: only the defaults moved.
        let names = |m: &havoc_model::Model| -> Vec<String> {
            m.params.iter().map(|p| p.name.clone()).collect()
        };
        assert_eq!(names(&child), names(&parent));
        let mut want = parent.defaults();
        want[parent.param_index("beta").unwrap()] = 135f64.to_radians();
        want[parent.param_index("Fp").unwrap()] = fp;
        assert_eq!(child.defaults(), want, "{name}");
        // And the equations at them are the parent's with those values set.
        let got = havoc_model::derive(&child).evaluate(&child.defaults());
        let set = havoc_model::derive(&parent).evaluate(&want);
        assert_eq!((got.m, got.c, got.k), (set.m, set.c, set.k), "{name}");
        // A tool that writes a tuned default (tune-dva -o) edits the child's own statement.
        let at = &child.params[child.param_index("Fp").unwrap()].default_loc;
        let statement = format!("    param Fp = {fp} N;");
        let line = 1 + text.lines().position(|l| l == statement).unwrap();
        assert_eq!((at.file, at.span.lo.start().line), (0, line), "{name}");
    }
}

#[test]
fn dividing_by_a_number_with_a_unit_is_explained() {
    // `pi/2 rad` is pi / (2 rad): the wrong unit comes with the reason and the fix.
    let text = model("0.1 kg*m^2", "k0", "1 N*s/m").replace("axis = 30 deg", "axis = pi/2 rad");
    let mut loader = havoc_model::Loader::new();
    let file = loader.load_str("axis.havoc", &text, None);
    let name = loader.main_model(file).unwrap().to_string();
    let rendered = loader.sources.render_all(&loader.build(&name).unwrap_err());
    assert!(
        rendered.contains("found a value of dimension 1/rad")
            && rendered.contains("`pi/2 rad` is pi / (2 rad)"),
        "{rendered}"
    );
    // The fix it gives is a valid axis of 90°.
    let fixed = text.replace("axis = pi/2 rad", "axis = pi/2 * 1 rad");
    let model = load_text(&fixed);
    let axis = model.bodies[0].axis.eval(&model.defaults());
    assert_eq!(axis, std::f64::consts::FRAC_PI_2);
}

/// Rust keywords are ordinary names in the language: a natural frequency `fn`, a `type`, an
/// `in`, even `self`.
const KEYWORDS: &str = "model r#loop {
    param fn: frequency = 8 Hz;
    param type: mass = 2 kg;
    param in: ratio = 0.1;
    param self: ratio = 1;
    input base: x;
    mass r#move = type * self;
    link r#where: base -- r#move { k = type*(2*pi*fn)^2, c = 2*in*type*2*pi*fn }
    output r#return = r#move / base;
}";

mod keywords {
    havoc_macros::model! {
        model r#loop {
            param fn: frequency = 8 Hz;
            param type: mass = 2 kg;
            param in: ratio = 0.1;
            param self: ratio = 1;
            input base: x;
            mass r#move = type * self;
            link r#where: base -- r#move { k = type*(2*pi*fn)^2, c = 2*in*type*2*pi*fn }
            output r#return = r#move / base;
        }
    }
}

#[test]
fn rust_keywords_are_names_in_files_and_inline() {
    // In a file the `r#` is not needed; both spellings name the same thing.
    let file = KEYWORDS.replace("r#", "");
    let m = load_text(&file);
    assert_eq!(m.name, "loop");
    assert_eq!(m.param_names(), ["fn", "type", "in", "self"]);
    assert_eq!(m.outputs[0].name, "return");
    let eqs = havoc_model::derive(&m);
    let mut solver = havoc::Solver::new(&eqs, &m.defaults());
    let w = 2.0 * std::f64::consts::PI * 5.0;
    let interpreted = solver.response(w).unwrap().outputs[0];
    // The generated code: raw identifiers (`r#fn`), and `self_` for the one that cannot be raw.
    let p = keywords::r#loop::Params::default();
    assert_eq!(p.r#fn, 8.0);
    assert_eq!(p.self_, 1.0);
    let compiled = keywords::r#loop::outputs(&p, w).r#return;
    assert!((compiled - interpreted).norm() <= 1e-12 * interpreted.norm());
    // SDOF closed form at 5 Hz: ζ = 0.1, fn = 8 Hz.
    let r = 5.0 / 8.0;
    let want = ((1.0 + (0.2f64 * r).powi(2)) / ((1.0 - r * r).powi(2) + (0.2 * r).powi(2))).sqrt();
    assert!(
        (interpreted.norm() - want).abs() < 1e-12,
        "{} vs {want}",
        interpreted.norm()
    );
    let from_file = load_text(KEYWORDS);
    assert_eq!(from_file.param_names(), m.param_names());
}

#[test]
fn real_powers_of_pure_numbers_follow_allometric_laws() {
    // m = 0.6949 kg (M / 1 kg)^1.0485, an allometric law, and a root of a ratio.
    let m = load_text(
        "model allometric {
    param M: mass = 70 kg;
    input seat: x;
    mass body = 0.6949 kg * (M / 1 kg)^1.0485;
    link l: seat -- body { k = 1e4 N/m * (M/70 kg)^0.5, c = 200 N*s/m * (M/70 kg)^-0.25 }
    output T = body / seat;
}",
    );
    let eqs = havoc_model::derive(&m);
    for mass in [50.0, 70.0, 95.5] {
        let e = eqs.evaluate(&[mass]);
        let want = 0.6949 * mass.powf(1.0485);
        assert!(
            (e.m.at(0, 0) - want).abs() <= 1e-14 * want,
            "{} vs {want}",
            e.m.at(0, 0)
        );
        let k = 1e4 * (mass / 70.0).sqrt();
        assert!((e.k.at(0, 0) - k).abs() <= 1e-12 * k);
        let c = 200.0 * (mass / 70.0).powf(-0.25);
        assert!((e.c.at(0, 0) - c).abs() <= 1e-12 * c);
    }
    // The derivative of the law, by the symbolic derivation, against its closed form.
    let dm = eqs.m.at(0, 0).diff(0).eval(&[70.0]);
    let want = 0.6949 * 1.0485 * 70f64.powf(0.0485);
    assert!((dm - want).abs() <= 1e-12 * want, "{dm} vs {want}");
    // A whole power written as a float is the product it stands for.
    let a = matrices(&model("1.5 kg * L^2.0 / 12", "k0", "1 N*s/m"));
    let b = matrices(&model("1.5 kg * L * L / 12", "k0", "1 N*s/m"));
    assert_eq!(a.m, b.m);
}

#[test]
fn an_input_along_y_drives_a_vertical_model_as_x_drives_a_horizontal_one() {
    // A seated body's vertical SDOF written with y up is the same model as along x: equal to
    // the last digit.
    let bare = |axis: &str| {
        format!(
            "model seat {{ input floor: {axis}; mass torso: {axis} = 50 kg;
               link spine: floor -- torso {{ k = 5e4 N/m, c = 1500 N*s/m }} output T = torso / floor; }}"
        )
    };
    let (a, b) = (load_text(&bare("y")), load_text(&bare("x")));
    let (ea, eb) = (havoc_model::derive(&a), havoc_model::derive(&b));
    let (na, nb) = (ea.evaluate(&a.defaults()), eb.evaluate(&b.defaults()));
    assert_eq!(
        (na.k, na.c, na.kb, na.cb, na.kbb),
        (nb.k, nb.c, nb.kb, nb.cb, nb.kbb)
    );
    let w = 2.0 * std::f64::consts::PI * 4.0;
    let ta = havoc::Solver::new(&ea, &a.defaults()).response(w).unwrap();
    let tb = havoc::Solver::new(&eb, &b.defaults()).response(w).unwrap();
    assert_eq!(ta.outputs[0], tb.outputs[0]);
    assert_eq!(ta.impedance(w), tb.impedance(w));
    // And a y input with a link along x to an x mass does not couple: no path drives it.
    let cross = load_text(
        "model cross { input floor: y; mass a: x = 1 kg;
           link l: floor -- a along x { k = 1e3 N/m, c = 1 N*s/m } output T = a / floor; }",
    );
    let ec = havoc_model::derive(&cross);
    assert!(ec.evaluate(&cross.defaults()).kb.iter().all(|v| *v == 0.0));
}
