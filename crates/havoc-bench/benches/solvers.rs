//! Criterion benches of the solvers on the benchmark grid.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use havoc_bench::{compiled, grid, interpreter, params, DenseLu};

fn solvers(c: &mut Criterion) {
    let omegas = grid(2_000);
    let p = params();
    let mut g = c.benchmark_group("hand8_isolator_dva_2000_points");
    g.throughput(Throughput::Elements(omegas.len() as u64));
    let mut out = vec![compiled::Outputs::default(); omegas.len()];
    g.bench_function("compiled", |b| {
        b.iter(|| compiled::sweep(&p, &omegas, &mut out))
    });
    let mut s = interpreter();
    let mut x = vec![num_complex::Complex64::new(0.0, 0.0); s.n()];
    g.bench_function("interpreted", |b| {
        b.iter(|| {
            omegas
                .iter()
                .filter(|&&w| s.solve_dofs(w, &mut x).is_ok())
                .count()
        })
    });
    let dense = DenseLu::new(&p);
    g.bench_function("nalgebra_lu", |b| {
        b.iter(|| omegas.iter().filter_map(|&w| dense.solve(w)).count())
    });
    g.finish();
}

criterion_group!(benches, solvers);
criterion_main!(benches);
