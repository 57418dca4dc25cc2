//! One whole r–z Eulerian step (Lagrangian phase + remap) on the paper's substrate grid
//! (`GridSpec::paper(20e-6, 50.0).build_rz()`: 20 µm particle, 50 cells per diameter, graded
//! outside the refined zone), PEEK below z = 0 and void above it, non-reflecting outer face
//! and bottom, outflow top. A disc of the surface under the particle (r < 10 µm, the top
//! 4 µm) is given −400 m/s, so a plastic wave runs into the substrate. Throughput in cells
//! per second = cell-cycles per second, with 1 and 2 threads.

use std::time::Duration;

use coldspray_euler::rz::{RzBoundaries, RzEulerSolver, RzInitialState};
use coldspray_euler::{Boundary, EulerSettings, testing};
use coldspray_mesh::GridSpec;
use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};

fn substrate() -> RzEulerSolver {
    let grid = GridSpec::paper(20e-6, 50.0).build_rz().unwrap();
    let bc = RzBoundaries::all(Boundary::NonReflecting).with_top(Boundary::Outflow);
    let mut e =
        RzEulerSolver::new(grid, vec![testing::peek()], bc, EulerSettings::default()).unwrap();
    let init = RzInitialState {
        velocity: [0.0, 0.0],
        temperature: 296.15,
    };
    e.fill(0, |x| x[1] < 0.0, 2, init).unwrap();
    e.set_velocity(|x| {
        if x[0] < 10e-6 && x[1] > -4e-6 && x[1] <= 0.0 {
            [0.0, -400.0]
        } else {
            [0.0, 0.0]
        }
    });
    // Warm up, each step at the stable step the previous one returned, as a run steps.
    let mut dt = e.stable_time_step().dt;
    for _ in 0..20 {
        dt = e.step(dt).unwrap().dt;
    }
    e
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("rz_euler_step_paper_50");
    g.sampling_mode(SamplingMode::Flat);
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(10));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut e = pool.install(substrate);
        g.throughput(Throughput::Elements(e.grid().cell_count() as u64));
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
