//! Prints a fingerprint of the whole solver state (every cell and node field and the
//! conservation ledger, bit for bit) after a fixed number of steps of two cases: the
//! benchmark's substrate, and a copper sphere flying obliquely into PEEK with void above
//! (two materials, mixed cells in every orientation, every boundary kind). A change meant
//! to be pure speed must not move either number:
//!
//! ```text
//! cargo run --release -p coldspray-euler --example fingerprint
//! ```

use std::hash::{DefaultHasher, Hash, Hasher};

use coldspray_euler::{Boundaries, Boundary, EulerSettings, EulerSolver, InitialState, testing};
use coldspray_mesh::RectilinearGrid;

fn fingerprint(e: &EulerSolver) -> Result<u64, Box<dyn std::error::Error>> {
    // Debug prints every f64 in its shortest round-trip form: equal text, equal bits.
    let mut h = DefaultHasher::new();
    format!("{:?}", e.state()?).hash(&mut h);
    Ok(h.finish())
}

fn run(e: &mut EulerSolver, steps: usize) -> Result<(), Box<dyn std::error::Error>> {
    let mut dt = e.stable_time_step().dt;
    for _ in 0..steps {
        dt = e.step(dt)?.dt;
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let bc = Boundaries::all(Boundary::NonReflecting)
        .with(0, 0, Boundary::Symmetry)
        .with(1, 0, Boundary::Symmetry)
        .with(2, 0, Boundary::Fixed)
        .with(2, 1, Boundary::Outflow);

    let (n, h) = (20, 10e-6);
    let l = n as f64 * h;
    let grid = RectilinearGrid::uniform([n; 3], [0.0; 3], [l; 3]);
    let mut e = EulerSolver::new(grid, vec![testing::peek()], bc, EulerSettings::default())?;
    let init = InitialState {
        velocity: [0.0, 0.0, -100.0],
        temperature: 296.15,
    };
    e.fill(0, |x| x[2] < 2.0 / 3.0 * l + 0.3 * h, 2, init)?;
    run(&mut e, 30)?;
    println!("substrate {:016x}", fingerprint(&e)?);

    let (n, h) = (24, 1e-6);
    let l = n as f64 * h;
    let grid = RectilinearGrid::uniform([n; 3], [0.0; 3], [l; 3]);
    let mats = vec![testing::peek(), testing::copper()];
    let mut e = EulerSolver::new(grid, mats, bc, EulerSettings::default())?;
    let rest = InitialState {
        velocity: [0.0; 3],
        temperature: 296.15,
    };
    e.fill(0, |x| x[2] < 0.5 * l, 2, rest)?;
    let c = [0.3 * l, 0.4 * l, 0.5 * l + 5.5 * h];
    let r = 5.0 * h;
    let sphere = move |x: [f64; 3]| {
        (x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2) + (x[2] - c[2]).powi(2) < r * r
    };
    let flying = InitialState {
        velocity: [150.0, 100.0, -400.0],
        temperature: 296.15,
    };
    e.fill(1, sphere, 3, flying)?;
    e.set_velocity(|x| {
        if sphere(x) {
            [150.0, 100.0, -400.0]
        } else {
            [0.0; 3]
        }
    });
    run(&mut e, 40)?;
    println!("sphere    {:016x}", fingerprint(&e)?);
    Ok(())
}
