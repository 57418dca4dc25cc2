//! One whole Eulerian step (Lagrangian phase + remap) on a PEEK substrate with a void
//! layer: 64³ cells, PEEK in the lower two thirds moving down at 100 m/s onto the fixed
//! bottom (a plastic wave runs up the substrate), void above. Throughput in cells per
//! second = cell-cycles per second, with 1 and 2 threads.

use std::time::Duration;

use coldspray_euler::{Boundaries, Boundary, EulerSettings, EulerSolver, InitialState, testing};
use coldspray_mesh::RectilinearGrid;
use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};

fn substrate(n: usize) -> EulerSolver {
    let h = 10e-6;
    let l = n as f64 * h;
    let grid = RectilinearGrid::uniform([n; 3], [0.0; 3], [l; 3]);
    let bc = Boundaries::all(Boundary::NonReflecting)
        .with(0, 0, Boundary::Symmetry)
        .with(1, 0, Boundary::Symmetry)
        .with(2, 0, Boundary::Fixed)
        .with(2, 1, Boundary::Outflow);
    let mut e =
        EulerSolver::new(grid, vec![testing::peek()], bc, EulerSettings::default()).unwrap();
    e.fill(
        0,
        |x| x[2] < 2.0 / 3.0 * l + 0.3 * h,
        2,
        InitialState {
            velocity: [0.0, 0.0, -100.0],
            temperature: 296.15,
        },
    )
    .unwrap();
    // Warm up until the plastic wave is well inside the substrate, each step at the
    // stable step the previous one returned (with bulk viscosity), as a run steps.
    let mut dt = e.stable_time_step().dt;
    for _ in 0..10 {
        dt = e.step(dt).unwrap().dt;
    }
    e
}

fn bench(c: &mut Criterion) {
    let n = 64;
    let mut g = c.benchmark_group("euler_step_peek_64");
    g.sampling_mode(SamplingMode::Flat);
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(15));
    g.throughput(Throughput::Elements((n * n * n) as u64));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut e = pool.install(|| substrate(n));
        g.bench_function(format!("{threads}_threads"), |b| {
            b.iter(|| {
                pool.install(|| {
                    let dt = e.last_stable_step().dt;
                    e.step(dt).unwrap()
                })
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
