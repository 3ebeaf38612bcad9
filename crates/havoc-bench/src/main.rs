//! `havoc-bench [--quick] [--json]`: nanoseconds per frequency point of each
//! solver on one grid, measured in one run (best of several repetitions).

use std::hint::black_box;
use std::time::Instant;

use havoc_bench::{compiled, grid, interpreter, params, DenseLu};

fn best_ns_per_point(reps: usize, points: usize, mut run: impl FnMut() -> f64) -> f64 {
    let mut best = f64::INFINITY;
    let mut sink = 0.0;
    for _ in 0..reps {
        let t = Instant::now();
        sink += run();
        best = best.min(t.elapsed().as_secs_f64());
    }
    black_box(sink);
    best / points as f64 * 1e9
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    let json = args.iter().any(|a| a == "--json");
    let points = if quick { 10_000 } else { 100_000 };
    let reps = if quick { 3 } else { 5 };
    let omegas = grid(points);
    let p = params();
    let mut out = vec![compiled::Outputs::default(); points];
    let compiled_ns = best_ns_per_point(reps, points, || {
        compiled::sweep(&p, &omegas, &mut out);
        out[points / 2].HTW.norm()
    });
    let mut solver = interpreter();
    let interpreted_ns = best_ns_per_point(reps, points, || {
        let mut x = vec![num_complex::Complex64::new(0.0, 0.0); solver.n()];
        let mut acc = 0.0;
        for &w in &omegas {
            if solver.solve_dofs(w, &mut x).is_ok() {
                acc += x[3].norm();
            }
        }
        acc
    });
    let dense = DenseLu::new(&p);
    let dense_points = points / 10;
    let nalgebra_ns = best_ns_per_point(reps, dense_points, || {
        omegas[..dense_points]
            .iter()
            .filter_map(|&w| dense.solve(w))
            .map(|x| x[3].norm())
            .sum()
    });
    let rows = [
        ("compiled", compiled_ns),
        ("interpreted", interpreted_ns),
        ("nalgebra_lu", nalgebra_ns),
    ];
    if json {
        for (m, ns) in rows {
            println!("{}", serde_json::json!({"method": m, "ns_per_point": ns}));
        }
    } else {
        println!("hand8_isolator_dva, beta = 135 deg, 1-500 Hz, {points} points (best of {reps})");
        for (m, ns) in rows {
            println!("  {m:<12} {ns:>10.1} ns/point");
        }
        let flops = compiled::FLOPS_PER_POINT as f64;
        println!(
            "generated solver: {flops} flops per point -> {:.2} GFLOP/s achieved by `compiled`",
            flops / compiled_ns
        );
    }
}
