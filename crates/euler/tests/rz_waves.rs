//! Elastic waves on the r–z grid: a plane wave along z (uniform in r) against the
//! longitudinal sound speed, as the 3D solver's `tests/waves.rs`; its reflection from a
//! symmetry face and its absorption by a non-reflecting (Lysmer–Kuhlemeyer) face; and a
//! cylindrical wave running out along r.

use std::f64::consts::PI;

use coldspray_euler::rz::{RzBoundaries, RzEulerSolver, RzInitialState};
use coldspray_euler::{Boundary, EulerSettings, testing};
use coldspray_mesh::RzGrid;

const H: f64 = 1e-3;
const N: usize = 160;
const V0: f64 = 1.0;

fn pulse(x: f64, x0: f64, w: f64) -> f64 {
    let s = (x - x0) / w;
    if s.abs() < 1.0 {
        V0 * (0.5 + 0.5 * (PI * s).cos())
    } else {
        0.0
    }
}

fn settings() -> EulerSettings {
    EulerSettings {
        linear_viscosity: 0.0,
        ..EulerSettings::default()
    }
}

/// A copper can of 4 columns (symmetry on the outer face) and `N` rows holding an upward
/// smooth compression pulse centred at `z0` of half-width `w`, uniform in r.
fn column(top: Boundary, z0: f64, w: f64) -> (RzEulerSolver, f64) {
    let grid = RzGrid::uniform([4, N], 4.0 * H, [0.0, N as f64 * H]);
    let bc = RzBoundaries::all(Boundary::Symmetry).with_top(top);
    let mut e = RzEulerSolver::new(grid, vec![testing::copper()], bc, settings()).unwrap();
    let init = RzInitialState {
        velocity: [0.0; 2],
        temperature: 298.15,
    };
    e.fill(0, |_| true, 1, init).unwrap();
    let mat = e.materials()[0].clone();
    let (g, k) = (mat.shear_modulus(), mat.bulk_modulus());
    let c = ((k + 4.0 / 3.0 * g) / mat.density).sqrt();
    {
        let f = &mut e.cells_mut().materials[0];
        for kz in 0..N {
            let eps = -pulse((kz as f64 + 0.5) * H, z0, w) / c;
            for i in 0..4 {
                let cell = i + 4 * kz;
                f.density[cell] = mat.density * (-eps).exp();
                f.stress[0][cell] = -2.0 / 3.0 * g * eps;
                f.stress[1][cell] = 4.0 / 3.0 * g * eps;
                f.stress[2][cell] = -2.0 / 3.0 * g * eps;
            }
        }
    }
    e.set_velocity(|x| [0.0, pulse(x[1], z0, w)]);
    (e, c)
}

/// Centroid of `v_z²` over the nodes along z (m), weighted by node mass, and the axial momentum.
fn pulse_state(e: &RzEulerSolver) -> (f64, f64) {
    let (mut a, mut b, mut p) = (0.0, 0.0, 0.0);
    for (n, v) in e.velocities().iter().enumerate() {
        let m = e.node_masses()[n];
        let w = m * v[1] * v[1];
        a += w * e.node_position(n)[1];
        b += w;
        p += m * v[1];
    }
    (a / b, p)
}

/// Kinetic plus elastic strain energy `s:s/(4G) + p²/(2K)` (J, whole can).
fn wave_energy(e: &RzEulerSolver) -> f64 {
    let mat = e.materials()[0].clone();
    let (g, k) = (mat.shear_modulus(), mat.bulk_modulus());
    let grid = e.grid();
    let f = &e.cells().materials[0];
    let mut w = 0.0;
    for kz in 0..N {
        for i in 0..4 {
            let c = i + 4 * kz;
            let s: Vec<f64> = (0..4).map(|j| f.stress[j][c]).collect();
            let ss = s[0] * s[0] + s[1] * s[1] + s[2] * s[2] + 2.0 * s[3] * s[3];
            let p = k * (f.density[c] / mat.density).ln();
            w += (ss / (4.0 * g) + p * p / (2.0 * k))
                * f.volume_fraction[c]
                * grid.cell_volume(i, kz);
        }
    }
    e.conservation().kinetic_energy + w
}

fn run_until(e: &mut RzEulerSolver, end: f64) {
    while e.time() < end {
        let dt = e.stable_time_step().dt.min(end - e.time());
        e.step(dt).unwrap();
    }
}

#[test]
fn plane_wave_along_z_travels_at_the_longitudinal_sound_speed() {
    let (mut e, c) = column(Boundary::Symmetry, 30.0 * H, 12.0 * H);
    let (z0, _) = pulse_state(&e);
    run_until(&mut e, 60.0 * H / c);
    let (z1, _) = pulse_state(&e);
    let speed = (z1 - z0) / e.time();
    let err = (speed - c).abs() / c;
    let vr = e
        .velocities()
        .iter()
        .map(|v| v[0].abs())
        .fold(0.0, f64::max);
    eprintln!(
        "r-z plane wave speed {speed:.1} m/s vs c = {c:.1} m/s: error {:.3} %, max |v_r| {vr:.1e}",
        100.0 * err
    );
    // The 3D solver's band (its measured error 0.18 %; here 0.18 % as well).
    assert!(err < 6e-3, "wave speed error {err}");
    // Uniform in r: no radial motion.
    assert!(vr < 1e-9 * V0, "radial velocity {vr}");
}

/// Send the pulse into the top face; return (energy ratio after/before, momentum ratio).
fn reflect(top: Boundary) -> (f64, f64) {
    let (mut e, c) = column(top, 100.0 * H, 12.0 * H);
    let e0 = wave_energy(&e);
    let (_, p0) = pulse_state(&e);
    run_until(&mut e, 100.0 * H / c);
    let e1 = wave_energy(&e);
    let (_, p1) = pulse_state(&e);
    (e1 / e0, p1 / p0)
}

#[test]
fn non_reflecting_top_absorbs_a_normally_incident_wave() {
    let (energy, momentum) = reflect(Boundary::NonReflecting);
    let amplitude = energy.sqrt();
    eprintln!(
        "r-z non-reflecting: reflected energy {:.3} %, amplitude {:.3} %, momentum ratio {momentum:.4}",
        100.0 * energy,
        100.0 * amplitude
    );
    // The 3D solver's band; measured 0.2 %.
    assert!(amplitude < 0.05, "reflected amplitude {amplitude}");
}

#[test]
fn symmetry_top_reflects_the_wave_fully() {
    let (energy, momentum) = reflect(Boundary::Symmetry);
    eprintln!(
        "r-z symmetry: energy kept {:.3} %, momentum ratio {momentum:.4}",
        100.0 * energy
    );
    assert!(energy > 0.97 && energy < 1.01, "energy ratio {energy}");
    assert!(
        momentum < -0.97 && momentum > -1.03,
        "momentum ratio {momentum}"
    );
}

/// Radius of the largest `v_r` beyond `from` on the bottom row of nodes, refined by a
/// parabola (m).
fn peak_radius(e: &RzEulerSolver, from: f64) -> f64 {
    let nr = e.grid().cells()[0];
    let v: Vec<f64> = (0..=nr).map(|i| e.velocities()[i][0]).collect();
    let first = (from / H) as usize;
    let (i, _) =
        v.iter().enumerate().skip(first).fold(
            (0, 0.0),
            |(bi, bv), (i, &x)| if x > bv { (i, x) } else { (bi, bv) },
        );
    let (a, b, c) = (v[i - 1], v[i], v[i + 1]);
    e.grid().r[i] + 0.5 * (a - c) / (a - 2.0 * b + c) * H
}

#[test]
fn cylindrical_wave_runs_out_at_the_longitudinal_sound_speed() {
    // A thin slab (two rows, symmetry above and below): plane strain in r–θ.
    let nr = 200;
    let grid = RzGrid::uniform([nr, 2], nr as f64 * H, [0.0, 2.0 * H]);
    let bc = RzBoundaries::all(Boundary::Symmetry).with_outer(Boundary::NonReflecting);
    let mut e = RzEulerSolver::new(grid, vec![testing::copper()], bc, settings()).unwrap();
    let init = RzInitialState {
        velocity: [0.0; 2],
        temperature: 298.15,
    };
    e.fill(0, |_| true, 1, init).unwrap();
    let mat = e.materials()[0].clone();
    let c = ((mat.bulk_modulus() + 4.0 / 3.0 * mat.shear_modulus()) / mat.density).sqrt();
    // An outgoing pulse from r = 40 mm.
    e.set_velocity(|x| [pulse(x[0], 40.0 * H, 8.0 * H), 0.0]);
    run_until(&mut e, 20.0 * H / c);
    let (r1, t1) = (peak_radius(&e, 40.0 * H), e.time());
    run_until(&mut e, 120.0 * H / c);
    let (r2, t2) = (peak_radius(&e, 40.0 * H), e.time());
    let speed = (r2 - r1) / (t2 - t1);
    let err = (speed - c).abs() / c;
    eprintln!(
        "r-z cylindrical wave: peak {:.2} -> {:.2} mm, speed {speed:.1} m/s vs c = {c:.1} m/s: error {:.3} %",
        r1 * 1e3,
        r2 * 1e3,
        100.0 * err
    );
    // Measured 0.52 % (the peak of a cylindrical pulse lags its front a little).
    assert!(err < 0.015, "cylindrical wave speed error {err}");
    // Both halves (the inward one through the axis) then leave through the non-reflecting
    // outer face: what stays on the grid is what the dashpots reflect.
    let e_mid = e.conservation().kinetic_energy;
    run_until(&mut e, 300.0 * H / c);
    let e_end = e.conservation().kinetic_energy;
    eprintln!(
        "r-z cylindrical wave: kinetic energy {e_mid:.3e} J at the second look, {e_end:.3e} J after both halves left ({:.3} %)",
        100.0 * e_end / e_mid
    );
    // Measured 0.03 %.
    assert!(
        e_end < 1e-3 * e_mid,
        "kinetic energy left {e_end} of {e_mid}"
    );
}
