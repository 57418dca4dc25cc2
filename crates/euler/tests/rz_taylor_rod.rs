//! The Taylor test as Eulerian material in r–z: a copper rod (L0 = 25.4 mm, D0 = 7.6 mm,
//! Table 1 copper) at 190 m/s onto the fixed (sticking) bottom of the grid, 80 µs, as
//! `tests/taylor_rod.rs` does in 3D (17.55 / 17.51 / 17.49 mm at 1.0 / 0.76 / 0.5 mm
//! cells there; the Lagrangian rod 17.34 mm).

use coldspray_euler::rz::{RzBoundaries, RzEulerSolver, RzInitialState};
use coldspray_euler::{Boundary, EulerSettings, testing};
use coldspray_mesh::RzGrid;

const L0: f64 = 25.4e-3;
const R0: f64 = 3.8e-3;
const LAGRANGIAN: f64 = 17.34e-3;

struct RodResult {
    final_length: f64,
    mass_error: f64,
    momentum_error: f64,
    foot_radius: f64,
    max_plastic_strain: f64,
    energy_error: f64,
}

fn rod(h: f64, bottom: Boundary) -> RodResult {
    let (w, top) = (12e-3, 27e-3);
    let n = [(w / h).round() as usize, (top / h).round() as usize];
    let grid = RzGrid::uniform(n, n[0] as f64 * h, [0.0, n[1] as f64 * h]);
    let bc = RzBoundaries::all(Boundary::Outflow).with_bottom(bottom);
    let mut e = RzEulerSolver::new(
        grid.clone(),
        vec![testing::copper()],
        bc,
        EulerSettings::default(),
    )
    .unwrap();
    let init = RzInitialState {
        velocity: [0.0, -190.0],
        temperature: 298.15,
    };
    e.fill(0, |x| x[0] < R0 && x[1] < L0, 4, init).unwrap();
    let c0 = e.conservation();
    let m0 = c0.mass[0];
    let end = 80e-6;
    while e.time() < end {
        let dt = e
            .stable_time_step()
            .dt
            .min(e.last_stable_step().dt)
            .min(end - e.time());
        e.step(dt).unwrap();
    }
    let c = e.conservation();
    let f = e.material_fraction();
    let mut foot = 0.0;
    for i in 0..n[0] {
        if f[grid.cell_index(i, 0)] >= 0.5 {
            foot = grid.r[i + 1];
        }
    }
    let eqps = &e.cells().materials[0].plastic_strain;
    let r = RodResult {
        final_length: e.surface_height(0).unwrap(),
        mass_error: (c.mass[0] + c.outflow_mass[0] - m0).abs() / m0,
        momentum_error: (c.axial_momentum - c.expected_axial_momentum(c0.axial_momentum)).abs()
            / c0.axial_momentum.abs(),
        foot_radius: foot,
        max_plastic_strain: eqps.iter().cloned().fold(0.0, f64::max),
        energy_error: (c.kinetic_energy
            + c.internal_energy
            + c.hourglass_work
            + c.remap_kinetic_loss
            + c.constraint_kinetic
            + c.outflow_energy
            - c0.kinetic_energy)
            / c0.kinetic_energy,
    };
    eprintln!(
        "r-z rod, h = {:.3} mm, bottom {bottom:?}: length {:.3} mm ({:+.2} % of the Lagrangian rod), foot radius {:.2} mm, max eqps {:.2}, mass error {:.1e}, axial momentum error {:.1e}, energy balance {:+.2} %, cycles {}",
        h * 1e3,
        r.final_length * 1e3,
        100.0 * (r.final_length - LAGRANGIAN) / LAGRANGIAN,
        r.foot_radius * 1e3,
        r.max_plastic_strain,
        r.mass_error,
        r.momentum_error,
        100.0 * r.energy_error,
        e.cycle()
    );
    r
}

fn check(r: &RodResult) {
    assert!(r.mass_error < 1e-12, "mass error {}", r.mass_error);
    assert!(
        r.momentum_error < 1e-10,
        "axial momentum error {}",
        r.momentum_error
    );
    assert!(r.foot_radius > R0 + 1e-3, "foot radius {}", r.foot_radius);
    assert!(r.max_plastic_strain > 0.5);
    assert!(
        r.energy_error.abs() < 0.05,
        "energy balance {}",
        r.energy_error
    );
}

/// At 1 mm cells (12 × 27 cells, under a second in debug): measured 17.38 mm (+0.2 %).
#[test]
fn rz_copper_rod_shortens_on_the_fixed_bottom_as_the_lagrangian_rod() {
    let r = rod(1e-3, Boundary::Fixed);
    check(&r);
    assert!(
        (r.final_length - 17.38e-3).abs() < 0.05e-3,
        "length {}",
        r.final_length
    );
    assert!(
        (r.final_length - LAGRANGIAN).abs() < 0.03 * LAGRANGIAN,
        "{} m against the Lagrangian rod's {LAGRANGIAN} m",
        r.final_length
    );
}

/// The r–z rod at cells far finer than the 3D grid affords: measured 17.54 / 17.48 / 17.52 /
/// 17.59 mm at 0.76 / 0.5 / 0.25 / 0.125 mm cells (+1.2 / +0.8 / +1.0 / +1.4 % of the
/// Lagrangian rod; the 3D Eulerian rod 17.51 / 17.49 mm at 0.76 / 0.5 mm). The bands: 0.05 mm
/// about each measured length (as the 3D test), and the 3 % of the Lagrangian rod.
/// About two minutes in release on two cores (the 0.125 mm run, 20 736 cells over 5 343
/// cycles, takes most of it). Run:
/// `cargo test --release -p coldspray-euler --test rz_taylor_rod -- --ignored --nocapture`.
#[test]
#[ignore = "about two minutes in release on two cores"]
fn rz_copper_rod_length_against_cell_size() {
    let hs = [
        (0.76e-3, 17.54e-3),
        (0.5e-3, 17.48e-3),
        (0.25e-3, 17.52e-3),
        (0.125e-3, 17.59e-3),
    ];
    let lengths: Vec<f64> = hs
        .iter()
        .map(|&(h, measured)| {
            let r = rod(h, Boundary::Fixed);
            check(&r);
            assert!(
                (r.final_length - measured).abs() < 0.05e-3,
                "h = {h}: length {} m, measured {measured} m",
                r.final_length
            );
            assert!(
                (r.final_length - LAGRANGIAN).abs() < 0.03 * LAGRANGIAN,
                "h = {h}: {} m against the Lagrangian rod's {LAGRANGIAN} m",
                r.final_length
            );
            r.final_length
        })
        .collect();
    eprintln!(
        "lengths (mm): {:?}",
        lengths.iter().map(|l| l * 1e3).collect::<Vec<_>>()
    );
}

/// On a frictionless (symmetry) bottom at 0.76 mm cells the 3D Eulerian rod measures
/// 17.30 mm; the r–z rod 17.36 mm (+0.3 %). The band, 0.15 mm, is a few times the difference.
#[test]
fn rz_copper_rod_on_a_frictionless_bottom_against_the_3d_rod() {
    let r = rod(0.76e-3, Boundary::Symmetry);
    check(&r);
    assert!(
        (r.final_length - 17.30e-3).abs() < 0.15e-3,
        "frictionless bottom: length {} m",
        r.final_length
    );
}
