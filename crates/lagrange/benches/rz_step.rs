//! Element-force pass and whole step of the axisymmetric solid: Johnson–Cook copper on a
//! half disk of about 10 000 ring elements in plastic flow, in element-cycles per second,
//! on 1 and 2 threads.

use std::time::{Duration, Instant};

use coldspray_lagrange::{RzSolid, SolverSettings};
use coldspray_material::library;
use coldspray_mesh::half_disk;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

/// Steps after which the body is replaced by a fresh copy (so it never distorts too far).
const RESET: u64 = 100;

/// A 20 µm particle's half-section at R/h = 64 in isochoric compression at 10⁷ 1/s, stepped
/// until (nearly) every element flows plastically.
fn particle() -> RzSolid {
    let radius = 10e-6;
    let mesh = half_disk(radius, radius / 64.0).unwrap();
    let mut s = RzSolid::new(
        &mesh,
        library::get("copper").unwrap(),
        SolverSettings::default(),
    )
    .unwrap();
    let rate = 1e7;
    for (v, x) in s.velocities_mut().iter_mut().zip(&mesh.nodes) {
        *v = [0.5 * rate * x[0], -rate * x[1]];
    }
    for _ in 0..40 {
        let dt = 0.8 * s.compute_forces().unwrap().dt;
        s.advance(dt).unwrap();
    }
    let plastic = s.element_eqps().iter().filter(|&&e| e > 0.0).count();
    eprintln!(
        "{plastic} of {} elements have flowed plastically",
        s.element_count()
    );
    assert!(
        10 * plastic >= 9 * s.element_count(),
        "the body is in plastic flow"
    );
    s
}

fn bench(c: &mut Criterion) {
    let fresh = particle();
    let mut group = c.benchmark_group("lagrange_rz");
    group.throughput(Throughput::Elements(fresh.element_count() as u64));
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(6));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        group.bench_function(format!("element_forces_threads{threads}"), |b| {
            b.iter_custom(|iters| {
                pool.install(|| {
                    let mut s = fresh.clone();
                    let start = Instant::now();
                    for _ in 0..iters {
                        s.recompute_forces().unwrap();
                    }
                    start.elapsed()
                })
            })
        });
        group.bench_function(format!("step_threads{threads}"), |b| {
            b.iter_custom(|iters| {
                pool.install(|| {
                    let mut s = fresh.clone();
                    let mut total = Duration::ZERO;
                    let mut done = 0;
                    for _ in 0..iters {
                        if done == RESET {
                            s = fresh.clone();
                            done = 0;
                        }
                        let start = Instant::now();
                        let dt = 0.8 * s.compute_forces().unwrap().dt;
                        s.advance(dt).unwrap();
                        total += start.elapsed();
                        done += 1;
                    }
                    total
                })
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
