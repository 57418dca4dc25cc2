//! The Taylor test in r–z: the copper rod of Johnson & Cook (1983), L0 = 25.4 mm,
//! D0 = 7.6 mm, 190 m/s at 25 °C onto a rigid wall, 80 µs, cfl 0.8 — the rod, material,
//! impact and measures of the 3D driver test (`tests/taylor.rs` at the root), whose quarter
//! model gives L = 17.4060 / 17.3400 / 17.3363 mm and foot diameters 13.2707 / 13.8355 /
//! 14.0183 mm at 4 / 6 / 8 cells per diameter. The r–z mesh at the same cells per diameter
//! has the 3D mesh's meridian radii and axial layers (`coldspray_mesh::rod_section`).

use coldspray_lagrange::{RigidWall, RzSolid, SolverSettings};
use coldspray_material::library;
use coldspray_mesh::rod_section;

/// What one run gave.
#[derive(Debug, Clone, Copy)]
struct Taylor {
    elements: usize,
    cycles: u64,
    length_mm: f64,
    foot_mm: f64,
    max_eqps: f64,
    energy_error: f64,
    kinetic_fraction: f64,
    /// Hourglass work over the initial kinetic energy (–).
    hourglass_fraction: f64,
    /// Largest radius of the nodes of the original bottom face, doubled (mm).
    bottom_face_mm: f64,
}

fn taylor(cells: u32) -> Taylor {
    let (diameter, length, speed) = (7.6e-3, 25.4e-3, 190.0);
    let h = diameter / cells as f64;
    let mesh = rod_section(0.5 * diameter, length, h).unwrap();
    let copper = library::get("copper").unwrap();
    let mut rod = RzSolid::new(&mesh, copper, SolverSettings::default()).unwrap();
    rod.set_temperature(25.0 + 273.15);
    rod.set_velocity([0.0, -speed]);
    rod.set_rigid_wall(Some(RigidWall::new([0.0; 3], [0.0, 0.0, 1.0]).unwrap()))
        .unwrap();
    let end = 80e-6;
    let mut energy_error: f64 = 0.0;
    let mut next_check = 0.0;
    while rod.time() < end {
        let est = rod.compute_forces().unwrap();
        let dt = (0.8 * est.dt).min(end - rod.time());
        rod.advance(dt).unwrap();
        if rod.time() >= next_check {
            energy_error = energy_error.max(rod.energies().error);
            next_check += 2e-6;
        }
    }
    let e = rod.energies();
    energy_error = energy_error.max(e.error);
    let x = rod.positions();
    let (mut zmin, mut zmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in x {
        zmin = zmin.min(p[1]);
        zmax = zmax.max(p[1]);
    }
    let foot = x
        .iter()
        .filter(|p| p[1] <= zmin + 1e-2 * h)
        .map(|p| p[0])
        .fold(0.0, f64::max);
    let bottom = mesh.node_sets["z0"]
        .iter()
        .map(|&n| x[n][0])
        .fold(0.0, f64::max);
    Taylor {
        hourglass_fraction: e.hourglass / e.initial,
        bottom_face_mm: 2.0 * bottom * 1e3,
        elements: rod.element_count(),
        cycles: rod.cycle(),
        length_mm: (zmax - zmin) * 1e3,
        foot_mm: 2.0 * foot * 1e3,
        max_eqps: rod.element_eqps().iter().cloned().fold(0.0, f64::max),
        energy_error,
        kinetic_fraction: e.kinetic / e.initial,
    }
}

fn report(cells: u32, t: &Taylor) {
    println!(
        "{cells:>3} cells/D: {:>6} elements, {:>6} cycles, length {:.4} mm, foot {:.4} mm (bottom face {:.4} mm), max eqps {:.3}, energy error {:.2e}, hourglass {:.2e}",
        t.elements,
        t.cycles,
        t.length_mm,
        t.foot_mm,
        t.bottom_face_mm,
        t.max_eqps,
        t.energy_error,
        t.hourglass_fraction
    );
}

/// The 3D quarter model's final length and foot diameter (mm) at `cells` per diameter.
fn three_d(cells: u32) -> (f64, f64) {
    match cells {
        4 => (17.4060, 13.2707),
        6 => (17.3400, 13.8355),
        _ => (17.3363, 14.0183),
    }
}

#[test]
fn taylor_rod_in_rz_matches_the_3d_model_at_the_same_resolution() {
    for cells in [4, 6, 8] {
        let t = taylor(cells);
        report(cells, &t);
        let (l3, f3) = three_d(cells);
        let dl = (t.length_mm - l3) / l3;
        let df = (t.foot_mm - f3) / f3;
        println!(
            "      3D: length {l3} mm ({:+.3} %), foot {f3} mm ({:+.2} %)",
            100.0 * dl,
            100.0 * df
        );
        assert!(
            dl.abs() < 0.01,
            "{cells} cells: length {} mm vs 3D {l3}",
            t.length_mm
        );
        assert!(t.kinetic_fraction < 0.01, "the rod has come to rest");
        assert!(t.energy_error < 0.01, "energy error {}", t.energy_error);
        assert!(t.foot_mm > 7.6 && t.max_eqps > 1.0);
    }
}

/// Fine meshes, 8, 16, 32 and 64 cells per diameter, which the r–z model makes cheap:
/// 150 s in release on two shared cores (2026-12-18; the 64-cell run is most of it). Run:
/// `cargo test --release -p coldspray-lagrange --test rz_taylor -- --ignored --nocapture`.
///
/// Measured: length 17.3057, 17.3219, 17.3373, 17.3529 mm (0.09 % per doubling, not yet in
/// the asymptotic range); the original bottom face spreads to 14.219, 14.513, 14.644,
/// 14.711 mm (increments halving, first order). The foot measured on the wall as the 3D
/// driver measures it (nodes within h/100 of the lowest: 13.76, 13.16, 13.35 mm at 16, 32,
/// 64) falls from 16 cells on because the resolved rim curls off the wall.
#[test]
#[ignore]
fn taylor_rod_in_rz_converges_on_fine_meshes() {
    let runs: Vec<(u32, Taylor)> = [8, 16, 32, 64].iter().map(|&c| (c, taylor(c))).collect();
    for (c, t) in &runs {
        report(*c, t);
    }
    let l: Vec<f64> = runs.iter().map(|(_, t)| t.length_mm).collect();
    let b: Vec<f64> = runs.iter().map(|(_, t)| t.bottom_face_mm).collect();
    for w in l.windows(2) {
        assert!((w[1] - w[0]).abs() < 2e-3 * w[0], "length {l:?}");
    }
    for w in b.windows(3) {
        assert!(
            (w[2] - w[1]).abs() < 0.7 * (w[1] - w[0]).abs(),
            "bottom face {b:?}"
        );
    }
    for (_, t) in &runs {
        assert!(t.energy_error < 0.01 && t.kinetic_fraction < 0.01);
        assert!(t.hourglass_fraction < 0.01);
    }
}
