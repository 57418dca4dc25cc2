//! Cost of one coupled impact step in adiabatic and coupled thermal mode, on the baseline
//! case at 8 cells per diameter while the particle is in the substrate (60 ns in):
//! `cargo bench --bench impact_step`.

use coldspray::{Case, ImpactRun};
use criterion::{Criterion, criterion_group, criterion_main};

fn model(mode: &str) -> ImpactRun {
    let mut c = Case::default();
    for kv in [
        "mesh.cells_per_diameter=8",
        "output.paraview=false",
        &format!("thermal.mode={mode}"),
    ] {
        c.set(kv).unwrap();
    }
    let mut run = ImpactRun::build(&c).unwrap();
    while run.model.time() < 60e-9 {
        run.model.step().unwrap();
    }
    run
}

fn steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("impact_step_8_cells_per_diameter");
    group.sample_size(10);
    for mode in ["adiabatic", "coupled"] {
        let mut run = model(mode);
        group.bench_function(mode, |b| b.iter(|| run.model.step().unwrap()));
    }
    group.finish();
}

criterion_group!(benches, steps);
criterion_main!(benches);
