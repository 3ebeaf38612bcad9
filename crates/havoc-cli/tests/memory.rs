//! Memory bounded as README promises: the `havoc` binary's peak resident set, measured by
//! the kernel (getrusage of the waited-for child), for outputs that grow with the work.

use std::process::Command;

/// Runs the built `havoc` with `args`; returns its exit code and peak RSS in MB.
fn peak_rss_mb(args: &[&str]) -> (i32, f64) {
    let status = Command::new(env!("CARGO_BIN_EXE_havoc"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .status()
        .expect("havoc runs");
    // SAFETY: getrusage writes into the struct it is given and nothing else.
    let usage = unsafe {
        let mut u: libc::rusage = std::mem::zeroed();
        libc::getrusage(libc::RUSAGE_CHILDREN, &mut u);
        u
    };
    // ru_maxrss is in kilobytes on Linux: the largest child waited for so far, which is
    // this one as long as the runs grow (the test runs them alone in this binary).
    (status.code().unwrap_or(-1), usage.ru_maxrss as f64 / 1024.0)
}

fn model(name: &str) -> String {
    format!("{}/../../models/{name}.havoc", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn three_million_points_of_json_and_a_long_simulation_stay_small() {
    // First (the peak is the largest child's so far): the apparent mass of a 2,000-DOF chain
    // at a chunk's 4,096 frequencies, whose DOFs are solved a block at a time (all of the
    // chunk's at once would be 131 MB).
    let n = 2000;
    let mut chain = String::from("model chain {\n    input base: x;\n");
    for i in 0..n {
        chain.push_str(&format!("    mass m{i} = 0.5 kg;\n"));
    }
    chain.push_str("    link l0: base -- m0 { k = 2e4 N/m, c = 15 N*s/m }\n");
    for i in 1..n {
        chain.push_str(&format!(
            "    link l{i}: m{} -- m{i} {{ k = 2e4 N/m, c = 15 N*s/m }}\n",
            i - 1
        ));
    }
    chain.push_str(&format!("    output T = m{} / base;\n}}\n", n - 1));
    let path =
        std::env::temp_dir().join(format!("havoc-memory-chain-{}.havoc", std::process::id()));
    std::fs::write(&path, chain).expect("the model is written");
    let (code, mb) = peak_rss_mb(&[
        "sweep",
        path.to_str().expect("a UTF-8 path"),
        "--freq",
        "1:500",
        "--points",
        "4096",
        "--outputs",
        "apparent_mass,T",
    ]);
    let _ = std::fs::remove_file(&path);
    assert_eq!(code, 0);
    assert!(
        mb < 60.0,
        "the apparent mass of a 2,000-DOF chain at 4,096 frequencies peaked at {mb:.0} MB"
    );
    let (code, mb) = peak_rss_mb(&[
        "sweep",
        &model("hand8_isolator_dva"),
        "--freq",
        "1:500",
        "--points",
        "3000000",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0);
    assert!(
        mb < 100.0,
        "sweep of 3 M points as JSON peaked at {mb:.0} MB"
    );
    let (code, mb) = peak_rss_mb(&[
        "simulate",
        &model("hand8_isolator_dva"),
        "--sine",
        "10:0.001:2000",
        "--dt",
        "0.001",
    ]);
    assert_eq!(code, 0);
    assert!(mb < 100.0, "simulate of 500,000 steps peaked at {mb:.0} MB");
}
