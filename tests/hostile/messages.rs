//! Figures and messages a user can trust.

use havoc_tests::{havoc, model_path, scratch_file};

fn hand8() -> String {
    model_path("hand8").to_str().unwrap().to_string()
}

/// The located errors of `havoc check` on a file (`file:line:col: error` lines).
fn errors_of(text: &str) -> Vec<String> {
    let path = scratch_file("hostile-messages", "m.havoc", text);
    let run = havoc(&["check", path.to_str().unwrap()]);
    assert_eq!(run.code, 2);
    run.stderr
        .lines()
        .filter(|l| l.contains(": error["))
        .map(str::to_string)
        .collect()
}

#[test]
fn a_missing_semicolon_is_one_error_at_its_place() {
    let original = std::fs::read_to_string(model_path("hand8")).unwrap();
    for (statement, line) in [
        ("    mass xq = mq;", 49),
        ("    input handle: x;", 47),
        ("    param Kq: stiffness = 1.5e4 N/m;", 22),
        ("    output HTW = xw / handle;", 80),
    ] {
        let at = original
            .lines()
            .position(|l| l.starts_with(statement))
            .unwrap()
            + 1;
        assert_eq!(at, line, "{statement}");
        let broken = original.replacen(statement, statement.trim_end_matches(';'), 1);
        let errors = errors_of(&broken);
        assert_eq!(errors.len(), 1, "{statement}: {errors:#?}");
        // At the next statement's first token, before which the `;` is missing.
        let next = original
            .lines()
            .enumerate()
            .skip(line)
            .find(|(_, l)| !l.trim().is_empty() && !l.trim().starts_with("//"))
            .unwrap()
            .0
            + 1;
        assert!(
            errors[0].contains(&format!("m.havoc:{next}:5:")),
            "{}",
            errors[0]
        );
        assert!(errors[0].contains("`;` may be missing"), "{}", errors[0]);
    }
}

#[test]
fn nan_is_not_a_number_in_a_file_or_on_the_command_line() {
    let errors = errors_of(
        "model s { input b: x; mass x1 = 1 kg;\n  link l: b -- x1 { k = NaN N/m, c = 1 N*s/m } output T = x1 / b; }",
    );
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(errors[0].contains("m.havoc:2:25") && errors[0].contains("`NaN` is not a number"));
    let run = havoc(&["sweep", &hand8(), "--set", "Kw=NaN N/m", "--at", "10"]);
    assert_eq!(run.code, 2);
    assert!(
        run.stderr.contains("`NaN` is not a number"),
        "{}",
        run.stderr
    );
}

#[test]
fn huge_numbers_and_oversized_fields_stay_short() {
    let run = havoc(&["sweep", &hand8(), "--at", "1e150"]);
    assert_eq!(run.code, 2);
    assert!(
        run.stderr.contains("1e150 Hz") && run.stderr.len() < 300,
        "{}",
        run.stderr
    );
    // There ω²·M is beyond the square of double precision: the response cannot be formed,
    // which is what the message says (the matrix is not singular there).
    let dva = model_path("hand8_isolator_dva");
    let tune = [
        "tune-dva",
        dva.to_str().unwrap(),
        "--absorber",
        "absorber",
        "--objective",
        "rms:HTF:1e150:2e150",
    ];
    for run in [run, havoc(&tune)] {
        assert_eq!(run.code, 2);
        assert!(
            run.stderr.contains("not finite") && !run.stderr.contains("singular"),
            "{}",
            run.stderr
        );
    }
    let field = "9".repeat(100_000);
    let csv = scratch_file(
        "hostile-messages",
        "field.csv",
        format!("t,accel_ms2\n0,{field}\n1,2\n"),
    );
    let run = havoc(&["weighting", "--signal", csv.to_str().unwrap()]);
    assert_eq!(run.code, 2);
    assert!(
        run.stderr.len() < 300 && run.stderr.contains("100000 characters"),
        "{}",
        &run.stderr[..300.min(run.stderr.len())]
    );
    // Small values in a CSV are written in scientific notation, and read back exactly.
    let run = havoc(&["sweep", &hand8(), "--at", "4000", "--outputs", "HTU"]);
    let mag = havoc_tests::csv_column(&run.stdout, "HTU_mag")[0];
    assert!(mag.contains('e'), "{mag}");
}

#[test]
fn sensitivities_far_outside_the_model_range_are_an_error_not_nan() {
    // At 1e150 Hz |T| underflows to 0 and d|T|/dp has no value; over a band that reaches
    // 1e200 Hz the RMS overflows, and above 1e150 Hz it is 0, so no elasticity exists.
    let model = hand8();
    for args in [
        ["--objective", "rms:HTW:1:500", "--at", "10,1e150"],
        ["--objective", "rms:HTW:1:1e200", "--format", "text"],
        ["--objective", "rms:HTW:1e150:1e151", "--format", "text"],
    ] {
        let mut argv = vec!["sensitivity", &model[..]];
        argv.extend(args);
        let run = havoc(&argv);
        assert_eq!(run.code, 2, "{args:?}: {}", run.stdout);
        assert!(
            run.stderr.contains("not finite") || run.stderr.contains("not defined"),
            "{args:?}: {}",
            run.stderr
        );
        assert!(!run.stdout.contains("NaN"), "{args:?}: {}", run.stdout);
    }
}

#[test]
fn a_parameter_is_given_once() {
    let run = havoc(&[
        "sweep",
        &hand8(),
        "--set",
        "Kw=5000N/m",
        "--set",
        "Kw = 6000 N/m",
        "--at",
        "10",
    ]);
    assert_eq!(run.code, 2);
    assert!(
        run.stderr.contains("already set by --set Kw=5000N/m"),
        "{}",
        run.stderr
    );
    let run = havoc(&[
        "montecarlo",
        &hand8(),
        "--vary",
        "Kw=normal:5e3N/m:10%",
        "--vary",
        "Kw=uniform:4e3N/m:6e3N/m",
        "--samples",
        "10",
        "--at",
        "10",
    ]);
    assert_eq!(run.code, 2);
    assert!(run.stderr.contains("already varied"), "{}", run.stderr);
}

#[test]
fn every_summary_command_writes_json_when_asked() {
    let j = havoc_tests::havoc_json(&[
        "sensitivity",
        &hand8(),
        "--objective",
        "rms:HTW:1:100",
        "--at",
        "10,20",
        "--format",
        "json",
    ]);
    assert_eq!(j["freq_hz"].as_array().unwrap().len(), 2);
    assert_eq!(j["d_magnitude"]["Kw"].as_array().unwrap().len(), 2);
    let j = havoc_tests::havoc_json(&[
        "montecarlo",
        &hand8(),
        "--vary",
        "Kw=normal:5e3N/m:10%",
        "--samples",
        "20",
        "--at",
        "10",
        "--format",
        "json",
    ]);
    assert_eq!(j["samples"], 20);
}

#[test]
fn the_montecarlo_figure_draws_every_output() {
    let dir = havoc_tests::scratch_dir("hostile-figure");
    let fig = dir.join("bands");
    let run = havoc(&[
        "montecarlo",
        &hand8(),
        "--set",
        "beta=135deg",
        "--vary",
        "Kw=normal:5e3N/m:20%",
        "--samples",
        "50",
        "--freq",
        "1:500",
        "--points",
        "60",
        "--figure",
        fig.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let svg = std::fs::read_to_string(fig.with_extension("svg")).unwrap();
    // Each of the five outputs has its band and its median in the legend.
    for o in ["HTW", "HTF", "HTU", "HTUy", "HTUrot"] {
        assert!(svg.contains(&format!("{o} 5-95 %")), "{o}");
        assert!(svg.contains(&format!("{o} median")), "{o}");
    }
    // The shaded bands are filled polygons, drawn translucent.
    assert!(svg.matches("<polygon").count() >= 4, "bands not drawn");
}

#[test]
fn a_huge_worker_count_is_capped_with_a_warning() {
    let run = havoc(&[
        "explore",
        &hand8(),
        "--grid",
        "Kw=4000N/m:6000N/m:3",
        "--objective",
        "rms:HTW:5:50",
        "--jobs",
        "100000",
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    assert!(
        run.stderr
            .contains(&format!("--jobs 100000: using {} workers", 8 * cores)),
        "{}",
        run.stderr
    );
    assert!(run.stdout.contains("3 designs"), "{}", run.stdout);
}

/// At 0 Hz a model free along the input (the SDOF on its base) has the limits of its
/// driving-point values (impedance 0, apparent mass its mass); one held by the ground has
/// none: empty fields with a warning, and the other rows stand.
#[test]
fn a_zero_hertz_row_of_driving_point_columns_has_its_limit_or_is_empty_and_the_rest_stand() {
    let sdof = model_path("sdof");
    let run = havoc(&[
        "sweep",
        sdof.to_str().unwrap(),
        "--freq",
        "0:10",
        "--points",
        "3",
        "--outputs",
        "T,impedance",
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let rows: Vec<&str> = run.stdout.lines().collect();
    assert_eq!(rows[1], "0,1,0,0,0");
    assert_eq!(rows.len(), 4);
    assert!(!run.stderr.contains("no value at 0 Hz"), "{}", run.stderr);
    let hand8 = model_path("hand8");
    let run = havoc(&[
        "sweep",
        hand8.to_str().unwrap(),
        "--freq",
        "0:10",
        "--points",
        "3",
        "--outputs",
        "HTW,impedance",
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let rows: Vec<&str> = run.stdout.lines().collect();
    assert!(rows[1].ends_with(",,"), "{}", rows[1]);
    assert_eq!(rows.len(), 4);
    assert!(rows[2].split(',').all(|f| !f.is_empty()));
    assert!(run.stderr.contains("no value at 0 Hz"), "{}", run.stderr);
}
