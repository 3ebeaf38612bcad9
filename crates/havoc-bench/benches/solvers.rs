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
    let prepared = compiled::Prepared::new(&p);
    g.bench_function("compiled_batched", |b| {
        b.iter(|| prepared.outputs_batched(&omegas, &mut out))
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

criterion_group!(benches, solvers, study);
criterion_main!(benches);

fn study(c: &mut Criterion) {
    use havoc_bench::study::{self, StudyGrid};
    // A tenth of the angles of the full study: 3 variants x 19 angles x 5,000 freqs.
    let grid = StudyGrid::new(19, 5_000);
    let mut g = c.benchmark_group("study_sweep_19_angles");
    g.throughput(Throughput::Elements(grid.points() as u64));
    g.sample_size(20);
    for (name, parallel) in [("one_core", false), ("rayon", true)] {
        g.bench_function(name, |b| {
            b.iter(|| study::sweep(&grid, parallel, &mut std::io::sink()).unwrap())
        });
    }
    g.finish();
}
