//! The hardened command line: every bad input is one line naming the problem,
//! exit code 2, and nothing on standard output. One case per protection.

use havoc_tests::{havoc, model_path};

fn tmp(name: &str, body: impl AsRef<[u8]>) -> String {
    let p = havoc_tests::scratch_file("hard", name, body);
    p.to_str().unwrap().to_string()
}

fn one_line_error(args: &[&str], names: &str) {
    let run = havoc(args);
    assert_eq!(run.code, 2, "{args:?} exited {}", run.code);
    assert!(run.stdout.is_empty(), "{args:?} printed {}", run.stdout);
    let lines: Vec<&str> = run.stderr.lines().collect();
    assert_eq!(
        lines.len(),
        1,
        "{args:?}: expected one line, got:\n{}",
        run.stderr
    );
    assert!(
        (lines[0].starts_with("error: ") || lines[0].starts_with("error["))
            && lines[0].contains(names),
        "{args:?}: {}",
        lines[0]
    );
}

#[test]
fn each_bad_input_is_one_line_and_exit_2() {
    let m = model_path("hand8");
    let m = m.to_str().unwrap();
    let sdof = model_path("sdof");
    let sdof = sdof.to_str().unwrap();
    // Values in --set.
    one_line_error(
        &["sweep", m, "--set", "Kw=NaN", "--at", "10"],
        "`NaN` is not a number",
    );
    one_line_error(
        &["sweep", m, "--set", "Kw=inf", "--at", "10"],
        "`inf` is not a number",
    );
    one_line_error(
        &["sweep", m, "--set", "Kw=-3N/m", "--at", "10"],
        "cannot be negative",
    );
    one_line_error(
        &["sweep", m, "--set", "Kq=1e999N/m", "--at", "10"],
        "too large",
    );
    one_line_error(
        &["sweep", m, "--set", "beta=-5deg", "--at", "10"],
        "outside its range",
    );
    one_line_error(
        &["sweep", m, "--set", "Kz=5N/m", "--at", "10"],
        "no parameter `Kz`",
    );
    // Ranges and grids.
    one_line_error(&["sweep", m, "--freq", "10:1"], "empty or reversed");
    one_line_error(&["sweep", m, "--freq", "10:10"], "empty or reversed");
    one_line_error(
        &["sweep", m, "--freq", "1:10", "--points", "0"],
        "at least 2 points",
    );
    one_line_error(
        &["sweep", m, "--freq", "1:10", "--step", "0"],
        "step must be a positive",
    );
    one_line_error(
        &["sweep", m, "--freq", "1:10", "--step", "-0.5e-3"],
        "step must be a positive number of Hz, not -0.0005",
    );
    one_line_error(&["sweep", m, "--freq", "-1:10"], "must not be negative");
    one_line_error(&["sweep", m, "--at", "1,,2"], "empty entry");
    one_line_error(&["sweep", m, "--at", "nan"], "not a finite number");
    // Outputs.
    one_line_error(
        &["sweep", m, "--at", "10", "--outputs", "HTQ"],
        "no output `HTQ`",
    );
    // Files.
    one_line_error(
        &["sweep", "/no/such/model.havoc", "--at", "1"],
        "cannot read /no/such/model.havoc",
    );
    one_line_error(&["check", "/dev/null/x.havoc"], "cannot read");
    one_line_error(
        &["sweep", m, "--at", "10", "-o", "/no/such/dir/out.csv"],
        "cannot write /no/such/dir/out.csv",
    );
    one_line_error(
        &["matrices", m, "-o", "/no/such/dir/m.json"],
        "cannot write",
    );
    // Malformed CSV inputs.
    one_line_error(
        &[
            "simulate",
            sdof,
            "--input",
            &tmp("h.csv", "time,x\n0,0\n1,1\n"),
        ],
        "columns `t,x0`",
    );
    one_line_error(
        &[
            "simulate",
            sdof,
            "--input",
            &tmp("v.csv", "t,x0\n0,0\n0.1,zz\n"),
        ],
        "`zz` is not a finite number",
    );
    one_line_error(
        &[
            "simulate",
            sdof,
            "--input",
            &tmp("r.csv", "t,x0\n0,0\n0.1\n"),
        ],
        "r.csv:3",
    );
    one_line_error(
        &["simulate", sdof, "--input", "/no/such.csv"],
        "cannot read /no/such.csv",
    );
    one_line_error(
        &["simulate", sdof, "--sine", "0:1:1"],
        "frequency must be above 0",
    );
    one_line_error(
        &["simulate", sdof, "--sine", "10:1:1", "--dt", "-1"],
        "time step must be a positive",
    );
    one_line_error(
        &["exposure", "--task", "5:2parsecs"],
        "unknown unit `parsecs`",
    );
    one_line_error(
        &[
            "exposure",
            "--spectrum",
            &tmp("s.csv", "freq_hz,accel_ms2\n10,-1\n20,1\n"),
        ],
        "must not be negative",
    );
    one_line_error(
        &[
            "weighting",
            "--signal",
            &tmp("slow.csv", "t,accel_ms2\n0,0\n0.01,1\n0.02,0\n"),
        ],
        "too low for Wh",
    );
    one_line_error(
        &[
            "montecarlo",
            m,
            "--vary",
            "Kw=normal:5e3N/m:-1N/m",
            "--at",
            "10",
        ],
        "standard deviation",
    );
    // A campaign of no samples, no workers or too many values to hold.
    let campaign = |flag: &str, value: &str, names: &str| {
        let args = [
            "montecarlo",
            m,
            "--vary",
            "Kw=normal:5e3N/m:10%",
            "--at",
            "10",
            flag,
            value,
        ];
        one_line_error(&args, names);
    };
    campaign("--samples", "0", "--samples 0: at least one sample");
    campaign("--jobs", "0", "--jobs 0: at least one worker");
    // At most 10^8 samples; and below 200,000 a campaign keeps every |T|: 150,000 samples of
    // 5 outputs at 2,000 frequencies would keep 1.5e9 values.
    campaign("--samples", "10000000000", "at most 100000000 samples");
    one_line_error(
        &[
            "montecarlo",
            m,
            "--vary",
            "Kw=normal:5e3N/m:10%",
            "--freq",
            "1:500",
            "--points",
            "2000",
            "--samples",
            "150000",
        ],
        "would keep 1.50e9 values",
    );
    // A model without an input has nothing to sweep or to drive.
    let no_input = tmp(
        "no_input.havoc",
        "model grounded {\n mass m = 1 kg;\n link l: ground -- m { k = 1e4 N/m, c = 1 N*s/m }\n}\n",
    );
    one_line_error(
        &["sweep", &no_input, "--at", "10"],
        "declares no input, so it has no response to sweep",
    );
    one_line_error(
        &["simulate", &no_input, "--sine", "10:0.001:0.1"],
        "declares no input, so there is no handle motion",
    );
    one_line_error(
        &["exposure", "--task", "5:20h", "--task", "3:5h"],
        "more than a day",
    );
    // Grids and campaigns too large to hold: refused before any allocation.
    one_line_error(
        &["sweep", sdof, "--freq", "1:1e12", "--step", "0.001"],
        "a grid may have at most 50000000",
    );
    one_line_error(
        &["sweep", sdof, "--freq", "1:10", "--points", "1000000000"],
        "a grid may have at most 50000000",
    );
    one_line_error(
        &["simulate", sdof, "--sine", "10:0.001:1e300"],
        "steps is too many",
    );
    // One explore axis beyond the grid's bound: refused before its values are made.
    one_line_error(
        &[
            "explore",
            m,
            "--grid",
            "Kw=1e3N/m:1e4N/m:100000000000",
            "--objective",
            "rms:HTW:5:200",
        ],
        "more than 100000000 designs",
    );
    // A model file that is not UTF-8: located at its first bad byte.
    one_line_error(
        &[
            "check",
            &tmp("latin1.havoc", b"model m {\n    // K\xf6rper\n}\n"),
        ],
        "latin1.havoc:2:9: not UTF-8 text (byte 0xf6)",
    );
}
