//! A fingerprint of the whole solver state (every cell and node field and the conservation
//! ledger, bit for bit) after a fixed number of steps of two cases: the benchmark's
//! substrate, and a copper sphere flying obliquely into PEEK with void above (two
//! materials, mixed cells in every orientation, every boundary kind). A change meant to be
//! pure speed or pure structure must not move either number; a change meant to move the
//! results updates them here and says why in its commit.
//!
//! Results are the same bits on every instruction set and thread count; the hash is of
//! the state's `Debug` text (every `f64` in its shortest round-trip form) through FNV-1a,
//! so it is stable across Rust releases. The Johnson–Cook laws' `exp`, `ln` and `pow` are
//! `coldspray_simd::math`'s, written with IEEE operations only; what is left of the C
//! library (e.g. a linear equation of state's `ln`) ties the constants to x86-64 Linux with
//! glibc.

use coldspray_euler::{Boundaries, Boundary, EulerSettings, EulerSolver, InitialState, testing};
use coldspray_mesh::RectilinearGrid;

/// FNV-1a, 64 bits.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

fn fingerprint(e: &EulerSolver) -> u64 {
    fnv1a(format!("{:?}", e.state().unwrap()).as_bytes())
}

fn run(e: &mut EulerSolver, steps: usize) {
    let mut dt = e.stable_time_step().dt;
    for _ in 0..steps {
        dt = e.step(dt).unwrap().dt;
    }
}

fn boundaries() -> Boundaries {
    Boundaries::all(Boundary::NonReflecting)
        .with(0, 0, Boundary::Symmetry)
        .with(1, 0, Boundary::Symmetry)
        .with(2, 0, Boundary::Fixed)
        .with(2, 1, Boundary::Outflow)
}

/// The bench's case at 20³ cells: PEEK in the lower two thirds moving onto the fixed
/// bottom at 100 m/s, void above, 30 steps.
fn substrate() -> EulerSolver {
    let (n, h) = (20, 10e-6);
    let l = n as f64 * h;
    let grid = RectilinearGrid::uniform([n; 3], [0.0; 3], [l; 3]);
    let mut e = EulerSolver::new(
        grid,
        vec![testing::peek()],
        boundaries(),
        EulerSettings::default(),
    )
    .unwrap();
    let init = InitialState {
        velocity: [0.0, 0.0, -100.0],
        temperature: 296.15,
    };
    e.fill(0, |x| x[2] < 2.0 / 3.0 * l + 0.3 * h, 2, init)
        .unwrap();
    run(&mut e, 30);
    e
}

/// A copper sphere of 5 cells' radius flying at (150, 100, −400) m/s into PEEK at rest,
/// void above, 24³ cells, 40 steps.
fn sphere() -> EulerSolver {
    let (n, h) = (24, 1e-6);
    let l = n as f64 * h;
    let grid = RectilinearGrid::uniform([n; 3], [0.0; 3], [l; 3]);
    let mats = vec![testing::peek(), testing::copper()];
    let mut e = EulerSolver::new(grid, mats, boundaries(), EulerSettings::default()).unwrap();
    let rest = InitialState {
        velocity: [0.0; 3],
        temperature: 296.15,
    };
    e.fill(0, |x| x[2] < 0.5 * l, 2, rest).unwrap();
    let c = [0.3 * l, 0.4 * l, 0.5 * l + 5.5 * h];
    let r = 5.0 * h;
    let inside = move |x: [f64; 3]| {
        (x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2) + (x[2] - c[2]).powi(2) < r * r
    };
    let flying = InitialState {
        velocity: [150.0, 100.0, -400.0],
        temperature: 296.15,
    };
    e.fill(1, inside, 3, flying).unwrap();
    e.set_velocity(|x| if inside(x) { flying.velocity } else { [0.0; 3] });
    run(&mut e, 40);
    e
}

#[test]
fn the_substrate_state_keeps_its_fingerprint() {
    let f = fingerprint(&substrate());
    println!("substrate {f:016x}");
    assert_eq!(f, 0x426f_0b8f_e072_53f4, "substrate fingerprint {f:016x}");
}

#[test]
fn the_sphere_in_peek_keeps_its_fingerprint() {
    let f = fingerprint(&sphere());
    println!("sphere {f:016x}");
    assert_eq!(f, 0xe8d1_ac1d_fdfc_2916, "sphere fingerprint {f:016x}");
}
