//! Tests of the penalty coupling: forces, energies, friction, the surface bound.
use super::*;
use approx::assert_relative_eq;

/// Material that can carry any shear: friction is plain Coulomb.
const UNLIMITED: CellValues<'static> = CellValues(&|_| 1e30);

/// A 4 × 4 × 4 grid of unit cells on [0, 4]³ filled with material of bulk modulus `k`.
fn filled_grid(k: f64, phi: f64) -> (RectilinearGrid, Vec<f64>, Vec<f64>) {
    let g = RectilinearGrid::uniform([4, 4, 4], [0.0; 3], [4.0; 3]);
    let n = g.cell_count();
    (g, vec![phi; n], vec![phi * k; n])
}

/// One horizontal facet of side `a` at height `z`, outward normal −z (facing the material below).
fn facet(a: f64, z: f64) -> (Vec<[f64; 3]>, Vec<[usize; 4]>) {
    let (x0, y0) = (1.5, 1.5);
    let pos = vec![
        [x0, y0, z],
        [x0, y0 + a, z],
        [x0 + a, y0 + a, z],
        [x0 + a, y0, z],
    ];
    (pos, vec![[0, 1, 2, 3]])
}

#[test]
fn normal_force_is_stiffness_times_accumulated_penetration() {
    let (g, phi, kphi) = filled_grid(5e9, 1.0);
    let (pos, facets) = facet(1.0, 2.0);
    let vel = vec![[0.0, 0.0, -10.0]; 4];
    let settings = CouplingSettings {
        friction: 0.0,
        ..Default::default()
    };
    let mut c = PenaltyCoupling::new(&facets, 4, settings).unwrap();
    let ev = vec![[0.0; 3]; g.node_count()];
    let em = vec![1.0; g.node_count()];
    let dt = 1e-3;
    let mut fl = vec![[0.0; 3]; 4];
    let mut fe = vec![[0.0; 3]; g.node_count()];
    for _ in 0..5 {
        fl.iter_mut().for_each(|f| *f = [0.0; 3]);
        let lag = LagrangeSide {
            positions: &pos,
            masses: &vec![1.0; pos.len()],
            velocities: &vel,
            facets: &facets,
        };
        let eul = EulerSide {
            grid: &g,
            velocities: &ev,
            masses: &em,
            inertia: &em,
            material_fraction: &phi,
            weighted_bulk_modulus: &kphi,
            shear_strength: UNLIMITED,
        };
        c.apply(&lag, &eul, dt, &mut fl, &mut fe).unwrap();
    }
    let d = 5.0 * 10.0 * dt;
    // Total facet area 1, cell size 1: k_total = α K.
    let expected = settings.stiffness_factor * 5e9 * d;
    let fz: f64 = fl.iter().map(|f| f[2]).sum();
    assert_relative_eq!(fz, expected, max_relative = 1e-12);
    assert!(fl.iter().all(|f| f[0].abs() < 1e-6 && f[1].abs() < 1e-6));
}

#[test]
fn no_force_in_void_or_below_activation() {
    let (g, phi, kphi) = filled_grid(5e9, 0.05);
    let (pos, facets) = facet(1.0, 2.0);
    let vel = vec![[0.0, 0.0, -10.0]; 4];
    let mut c = PenaltyCoupling::new(&facets, 4, CouplingSettings::default()).unwrap();
    let ev = vec![[0.0; 3]; g.node_count()];
    let em = vec![1.0; g.node_count()];
    let mut fl = vec![[0.0; 3]; 4];
    let mut fe = vec![[0.0; 3]; g.node_count()];
    let lag = LagrangeSide {
        positions: &pos,
        masses: &vec![1.0; pos.len()],
        velocities: &vel,
        facets: &facets,
    };
    let eul = EulerSide {
        grid: &g,
        velocities: &ev,
        masses: &em,
        inertia: &em,
        material_fraction: &phi,
        weighted_bulk_modulus: &kphi,
        shear_strength: UNLIMITED,
    };
    let s = c.apply(&lag, &eul, 1e-3, &mut fl, &mut fe).unwrap();
    assert_eq!(s.active_points, 0);
    assert!(fl.iter().chain(fe.iter()).all(|f| *f == [0.0; 3]));
}

#[test]
fn elastic_contact_returns_its_work_when_it_opens() {
    let (g, phi, kphi) = filled_grid(1e9, 1.0);
    let (pos, facets) = facet(1.0, 2.0);
    let settings = CouplingSettings {
        friction: 0.0,
        ..Default::default()
    };
    let mut c = PenaltyCoupling::new(&facets, 4, settings).unwrap();
    let ev = vec![[0.0; 3]; g.node_count()];
    let em = vec![1.0; g.node_count()];
    let mut fe = vec![[0.0; 3]; g.node_count()];
    let mut fl = vec![[0.0; 3]; 4];
    let run = |c: &mut PenaltyCoupling, v: f64, fl: &mut Vec<[f64; 3]>, fe: &mut Vec<[f64; 3]>| {
        let vel = vec![[0.0, 0.0, v]; 4];
        let lag = LagrangeSide {
            positions: &pos,
            masses: &vec![1.0; pos.len()],
            velocities: &vel,
            facets: &facets,
        };
        let eul = EulerSide {
            grid: &g,
            velocities: &ev,
            masses: &em,
            inertia: &em,
            material_fraction: &phi,
            weighted_bulk_modulus: &kphi,
            shear_strength: UNLIMITED,
        };
        c.apply(&lag, &eul, 1e-3, fl, fe).unwrap()
    };
    for _ in 0..10 {
        run(&mut c, -1.0, &mut fl, &mut fe);
    }
    let loaded = c.energies();
    assert!(loaded.contact_work > 0.0);
    for _ in 0..20 {
        run(&mut c, 1.0, &mut fl, &mut fe);
    }
    let opened = c.energies();
    assert_eq!(opened.stored, 0.0);
    // The trapezoidal work of a spring returns exactly what loading stored.
    assert!(
        opened.contact_work.abs() <= 1e-9 * loaded.contact_work,
        "{opened:?}"
    );
    assert_relative_eq!(loaded.contact_work, loaded.stored, max_relative = 1e-12);
    assert!(c.penetrations().all(|d| d == 0.0));
}

#[test]
fn friction_saturates_at_coulomb_limit_and_dissipates_mu_fn_times_slip() {
    let (g, phi, kphi) = filled_grid(1e9, 1.0);
    let (pos, facets) = facet(1.0, 2.0);
    let settings = CouplingSettings {
        friction: 0.35,
        ..Default::default()
    };
    let mut c = PenaltyCoupling::new(&facets, 4, settings).unwrap();
    let ev = vec![[0.0; 3]; g.node_count()];
    let em = vec![1.0; g.node_count()];
    let mut fe = vec![[0.0; 3]; g.node_count()];
    let mut fl = vec![[0.0; 3]; 4];
    let dt = 1e-3;
    let mut step = |c: &mut PenaltyCoupling, v: [f64; 3], fl: &mut Vec<[f64; 3]>| {
        fl.iter_mut().for_each(|f| *f = [0.0; 3]);
        let vel = vec![v; 4];
        let lag = LagrangeSide {
            positions: &pos,
            masses: &vec![1.0; pos.len()],
            velocities: &vel,
            facets: &facets,
        };
        let eul = EulerSide {
            grid: &g,
            velocities: &ev,
            masses: &em,
            inertia: &em,
            material_fraction: &phi,
            weighted_bulk_modulus: &kphi,
            shear_strength: UNLIMITED,
        };
        c.apply(&lag, &eul, dt, fl, &mut fe).unwrap()
    };
    for _ in 0..10 {
        step(&mut c, [0.0, 0.0, -1.0], &mut fl);
    }
    // Slide along x at 2 m/s for 100 steps: penetration unchanged.
    let before = c.energies().friction_dissipated;
    let mut last = CouplingStep::default();
    for _ in 0..100 {
        last = step(&mut c, [2.0, 0.0, 0.0], &mut fl);
    }
    let fx: f64 = fl.iter().map(|f| f[0]).sum();
    let fz: f64 = fl.iter().map(|f| f[2]).sum();
    assert_relative_eq!(fx, -0.35 * fz, max_relative = 1e-12);
    assert_relative_eq!(last.normal_force, fz, max_relative = 1e-12);
    // After the stick phase, each step dissipates μ F_n v dt.
    let per_step = 0.35 * fz * 2.0 * dt;
    let dissipated = c.energies().friction_dissipated - before;
    assert!(
        dissipated > 90.0 * per_step && dissipated < 100.0 * per_step,
        "{dissipated} vs {per_step}"
    );
}

/// A grid of unit cells, `nx × 4 × 4`, full below `z = surface` (cells wholly below it;
/// the one it cuts holds the part below), void above; bulk modulus `k`.
fn half_space(nx: usize, surface: f64, k: f64) -> (RectilinearGrid, Vec<f64>, Vec<f64>) {
    let g = RectilinearGrid::uniform([nx, 4, 4], [0.0; 3], [nx as f64, 4.0, 4.0]);
    let phi: Vec<f64> = (0..g.cell_count())
        .map(|c| (surface - (c / (nx * 4)) as f64).clamp(0.0, 1.0))
        .collect();
    let kphi = phi.iter().map(|p| p * k).collect();
    (g, phi, kphi)
}

/// One step of `c` with the body at `pos` moving at `vel` over a resting grid.
fn step_on(
    c: &mut PenaltyCoupling,
    grid: &(RectilinearGrid, Vec<f64>, Vec<f64>),
    shear: CellValues<'_>,
    pos: &[[f64; 3]],
    vel: &[[f64; 3]],
    facets: &[[usize; 4]],
    dt: f64,
) -> (CouplingStep, Vec<[f64; 3]>) {
    let (g, phi, kphi) = grid;
    let ev = vec![[0.0; 3]; g.node_count()];
    let em = vec![1.0; g.node_count()];
    let mut fl = vec![[0.0; 3]; pos.len()];
    let mut fe = vec![[0.0; 3]; g.node_count()];
    let lag = LagrangeSide {
        positions: pos,
        masses: &vec![1.0; pos.len()],
        velocities: vel,
        facets,
    };
    let eul = EulerSide {
        grid: g,
        velocities: &ev,
        masses: &em,
        inertia: &em,
        material_fraction: phi,
        weighted_bulk_modulus: kphi,
        shear_strength: shear,
    };
    let step = c.apply(&lag, &eul, dt, &mut fl, &mut fe).unwrap();
    (step, fl)
}

/// Regression: the penetration grew with the normal relative velocity alone, so a
/// sphere sliding along a flat surface at a constant depth pushed harder with every
/// step on its leading side, where the material it had pressed was long behind it.
#[test]
fn stale_penetration_a_sphere_sliding_along_a_surface_feels_its_real_depth() {
    let grid = half_space(12, 2.0, 1e9);
    let mesh = coldspray_mesh::sphere(1.0, 0.25, coldspray_mesh::Symmetry::Full).unwrap();
    let facets = mesh.outer_surface(coldspray_mesh::Symmetry::Full);
    // Lowest point touching the surface at x = 3, then pressed 0.4 deep, then slid
    // four cells along x at the same depth.
    let mut pos: Vec<[f64; 3]> = mesh
        .nodes
        .iter()
        .map(|p| [p[0] + 3.0, p[1] + 2.0, p[2] + 3.0])
        .collect();
    let settings = CouplingSettings {
        friction: 0.0,
        ..Default::default()
    };
    let mut c = PenaltyCoupling::new(&facets, pos.len(), settings).unwrap();
    let dt = 0.01;
    let run = |c: &mut PenaltyCoupling, pos: &mut Vec<[f64; 3]>, v: [f64; 3], steps: usize| {
        let vel = vec![v; pos.len()];
        let mut forces = Vec::new();
        for _ in 0..steps {
            for p in pos.iter_mut() {
                for d in 0..3 {
                    p[d] += v[d] * dt;
                }
            }
            forces.push(
                step_on(c, &grid, UNLIMITED, pos, &vel, &facets, dt)
                    .0
                    .normal_force,
            );
        }
        forces
    };
    let pressed = run(&mut c, &mut pos, [0.0, 0.0, -1.0], 40);
    let f0 = *pressed.last().unwrap();
    assert!(f0 > 0.0);
    let slid = run(&mut c, &mut pos, [1.0, 0.0, 0.0], 400);
    let highest = slid.iter().cloned().fold(0.0, f64::max);
    // The depth is the same all along: the leading side pushes no harder than the
    // pressed sphere did (fivefold before the fix). The trailing side, moving away from
    // the material along its normals, unloads: on this rigid surface the force falls
    // to about 0.6 of the pressed one, where a deforming substrate follows the sphere.
    assert!(highest < 1.01 * f0, "pressed {f0}, sliding up to {highest}");
    // No point is deeper than it lies below the surface.
    for (p, d) in c.points().zip(c.penetrations()) {
        let depth = (2.0 - p.position[2]).max(0.0);
        assert!(d <= depth + 1e-12, "penetration {d} at depth {depth}");
    }
}

#[test]
fn a_point_whose_material_recedes_sheds_its_force_within_one_cell() {
    let (pos, facets) = facet(1.0, 1.7);
    let vel = vec![[0.0, 0.0, -1.0]; 4];
    let settings = CouplingSettings {
        friction: 0.0,
        ..Default::default()
    };
    let mut c = PenaltyCoupling::new(&facets, 4, settings).unwrap();
    // Surface at z = 2: the facet lies 0.3 deep and accumulates 0.1 of penetration.
    let full = half_space(4, 2.0, 1e9);
    let mut last = CouplingStep::default();
    for _ in 0..10 {
        last = step_on(&mut c, &full, UNLIMITED, &pos, &vel, &facets, 0.01).0;
    }
    assert_relative_eq!(last.normal_force, 1e9 * 0.1, max_relative = 1e-9);
    // The material recedes half a cell (torn away, or flowed off): the facet now lies
    // 0.2 above the surface, where the interpolated fraction is still 0.4.
    let receded = half_space(4, 1.5, 1e9);
    let rest = vec![[0.0; 3]; 4];
    let (step, fl) = step_on(&mut c, &receded, UNLIMITED, &pos, &rest, &facets, 0.01);
    assert_eq!(step.normal_force, 0.0);
    assert!(fl.iter().all(|f| *f == [0.0; 3]));
    assert!(c.penetrations().all(|d| d == 0.0));
}

#[test]
fn friction_on_a_flat_surface_is_coulomb_below_the_shear_limit() {
    let grid = half_space(4, 2.0, 1e9);
    let (pos, facets) = facet(1.0, 1.9);
    let dt = 1e-3;
    let slide = [2.0, 0.0, 0.0];
    // Touching (inside the activation band) but not below the surface: no normal force,
    // so no friction however it slides.
    let (above, _) = facet(1.0, 2.2);
    let mut c = PenaltyCoupling::new(&facets, 4, CouplingSettings::default()).unwrap();
    for _ in 0..20 {
        let (step, fl) = step_on(&mut c, &grid, UNLIMITED, &above, &[slide; 4], &facets, dt);
        assert_eq!(step.normal_force, 0.0);
        assert!(fl.iter().all(|f| *f == [0.0; 3]));
    }
    // Pressed 0.05 deep, then slid: with ample shear strength the traction is μ F_n
    // and the dissipation μ F_n × slip; with little, it is β τ A and β τ A × slip.
    for (tau, beta) in [(1e30, 1.0), (2e6, 1.0), (2e6, 0.5)] {
        // Σ φ τ per cell, as the substrate gives it.
        let shear = |c: usize| grid.1[c] * tau;
        let settings = CouplingSettings {
            shear_limit_factor: beta,
            ..Default::default()
        };
        let mut c = PenaltyCoupling::new(&facets, 4, settings).unwrap();
        for _ in 0..50 {
            step_on(
                &mut c,
                &grid,
                CellValues(&shear),
                &pos,
                &[[0.0, 0.0, -1.0]; 4],
                &facets,
                dt,
            );
        }
        let before = c.energies().friction_dissipated;
        let mut fl = Vec::new();
        for _ in 0..200 {
            fl = step_on(
                &mut c,
                &grid,
                CellValues(&shear),
                &pos,
                &[slide; 4],
                &facets,
                dt,
            )
            .1;
        }
        let fx: f64 = fl.iter().map(|f| f[0]).sum();
        let fz: f64 = fl.iter().map(|f| f[2]).sum();
        let traction = (0.35 * fz).min(beta * tau * 1.0);
        assert_relative_eq!(-fx, traction, max_relative = 1e-9);
        assert_relative_eq!(fz, 1e9 * 0.05, max_relative = 1e-9);
        // Once sliding, every step dissipates the traction times the slip v Δt.
        let per_step = traction * 2.0 * dt;
        let dissipated = c.energies().friction_dissipated - before;
        assert!(
            dissipated > 190.0 * per_step && dissipated <= 200.0 * per_step * (1.0 + 1e-9),
            "{dissipated} vs {per_step}"
        );
    }
}

proptest::proptest! {
    #![proptest_config(proptest::test_runner::Config::with_cases(64))]
    /// Momentum: the forces on the two sides sum to zero for any geometry and motion.
    #[test]
    fn forces_on_the_two_sides_cancel(
        z in 0.2f64..3.8, tilt in -0.5f64..0.5, vx in -50.0f64..50.0, vz in -50.0f64..50.0,
        gx in -20.0f64..20.0, phi0 in 0.0f64..1.0, steps in 1usize..6,
    ) {
        let g = RectilinearGrid {
            x: vec![0.0, 0.7, 1.5, 2.6, 4.0],
            y: vec![0.0, 1.0, 2.2, 3.1, 4.0],
            z: vec![0.0, 0.5, 1.5, 2.0, 3.0, 4.0],
        };
        let nc = g.cell_count();
        let phi: Vec<f64> = (0..nc).map(|c| ((c * 37 % 11) as f64 / 10.0 + phi0).min(1.0)).collect();
        let kphi: Vec<f64> = phi.iter().map(|p| p * 3e9).collect();
        let ev: Vec<[f64; 3]> = (0..g.node_count()).map(|n| [gx * (n % 3) as f64, 0.0, -gx]).collect();
        let em: Vec<f64> = (0..g.node_count()).map(|n| (n % 5) as f64 * 0.5).collect();
        let pos = vec![[0.5, 0.5, z], [0.5, 3.0, z + tilt], [3.0, 3.0, z + tilt], [3.0, 0.5, z],
                       [0.5, 0.5, z - 0.1], [0.5, 3.0, z - 0.1]];
        let facets = vec![[0, 1, 2, 3], [4, 5, 1, 0]];
        let vel: Vec<[f64; 3]> = (0..6).map(|i| [vx, 0.1 * i as f64, vz]).collect();
        let mut c = PenaltyCoupling::new(&facets, 6, CouplingSettings { points_per_edge: 3, ..Default::default() }).unwrap();
        let mut fl = vec![[0.0; 3]; 6];
        let mut fe = vec![[0.0; 3]; g.node_count()];
        for _ in 0..steps {
            let lag = LagrangeSide { positions: &pos, masses: &vec![1.0; pos.len()], velocities: &vel, facets: &facets };
            let eul = EulerSide { grid: &g, velocities: &ev,
            masses: &em,
            inertia: &em, material_fraction: &phi, weighted_bulk_modulus: &kphi, shear_strength: UNLIMITED };
            c.apply(&lag, &eul, 1e-4, &mut fl, &mut fe).unwrap();
        }
        let scale: f64 = fl.iter().map(|f| f.iter().map(|v| v.abs()).sum::<f64>()).sum::<f64>().max(1.0);
        for d in 0..3 {
            let total: f64 = fl.iter().chain(fe.iter()).map(|f| f[d]).sum();
            proptest::prop_assert!(total.abs() <= 1e-13 * scale, "axis {} imbalance {} of {}", d, total, scale);
        }
    }
}

#[test]
fn bad_settings_name_the_field() {
    let err = PenaltyCoupling::new(
        &[],
        0,
        CouplingSettings {
            friction: -1.0,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert_eq!(
        err.to_string(),
        "contact.friction = -1 is out of range: allowed 0 <= friction <= 2"
    );
    let err = PenaltyCoupling::new(&[[0, 1, 2, 9]], 4, CouplingSettings::default()).unwrap_err();
    assert!(matches!(err, CouplingError::FacetNode { node: 9, .. }));
}

/// A facet of side 2 on [1, 3]² at z = 2.5, in contact with the filled grid after one step
/// down: its four points sit at the centres of four cells, so each sends 1/8 of its force
/// to each corner of its cell.
fn centred_contact(
    c: &mut PenaltyCoupling,
    window: Window,
    weight: f64,
    vel: [f64; 3],
) -> (CouplingStep, Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let (g, phi, kphi) = filled_grid(5e9, 1.0);
    let pos = vec![
        [1.0, 1.0, 2.5],
        [1.0, 3.0, 2.5],
        [3.0, 3.0, 2.5],
        [3.0, 1.0, 2.5],
    ];
    let vel = vec![vel; 4];
    let ev = vec![[0.0; 3]; g.node_count()];
    let em = vec![1.0; g.node_count()];
    let lag = LagrangeSide {
        positions: &pos,
        velocities: &vel,
        masses: &[2.0; 4],
        facets: &[[0, 1, 2, 3]],
    };
    let eul = EulerSide {
        grid: &g,
        velocities: &ev,
        masses: &em,
        inertia: &em,
        material_fraction: &phi,
        weighted_bulk_modulus: &kphi,
        shear_strength: UNLIMITED,
    };
    let step = c.compute_in(&lag, &eul, 1e-3, window).unwrap();
    let mut fl = vec![[0.0; 3]; 4];
    let mut fe = vec![[0.0; 3]; g.node_count()];
    c.scatter_lagrange(&mut fl).unwrap();
    c.scatter_euler(&mut fe, weight).unwrap();
    (step, fl, fe)
}

/// Each side's stable step under the springs is `√(m/k)` at its stiffest node: every
/// facet node gathers one point's stiffness `K A / h = 5e9` N/m (its weights over the four
/// points sum to one) on 2 kg; the grid nodes at the facet's centre gather four eighths of
/// it on 1 kg.
#[test]
fn the_coupling_stable_steps_are_those_of_the_stiffest_node() {
    let mut c = PenaltyCoupling::new(&[[0, 1, 2, 3]], 4, CouplingSettings::default()).unwrap();
    let (step, _, _) = centred_contact(&mut c, Window::New, 1.0, [0.0, 0.0, -10.0]);
    assert_eq!(step.active_points, 4);
    assert_relative_eq!(
        step.lagrange_dt,
        (2.0 / 5e9f64).sqrt(),
        max_relative = 1e-12
    );
    assert_relative_eq!(step.euler_dt, (1.0 / 2.5e9f64).sqrt(), max_relative = 1e-12);
    assert_eq!(CouplingStep::default().euler_dt, f64::INFINITY);
}

/// The grid's share of the forces is scaled by the weight, the surface's is not; and the
/// friction heat of a window adds up over its steps.
#[test]
fn weighted_scatter_and_the_friction_heat_window() {
    let mut a = PenaltyCoupling::new(&[[0, 1, 2, 3]], 4, CouplingSettings::default()).unwrap();
    let mut b = a.clone();
    let (_, fl_a, fe_a) = centred_contact(&mut a, Window::New, 1.0, [0.0, 0.0, -10.0]);
    let (_, fl_b, fe_b) = centred_contact(&mut b, Window::New, 0.25, [0.0, 0.0, -10.0]);
    assert_eq!(fl_a, fl_b);
    for (x, y) in fe_a.iter().zip(&fe_b) {
        for d in 0..3 {
            assert_relative_eq!(0.25 * x[d], y[d], max_relative = 1e-15);
        }
    }
    // Slide: each step dissipates friction heat; a window keeps the sum, a new one forgets.
    let slide = [5.0, 0.0, 0.0];
    let heat = |c: &PenaltyCoupling| c.points().map(|p| p.friction_heat).sum::<f64>();
    let mut per_step = Vec::new();
    for _ in 0..3 {
        let (s, _, _) = centred_contact(&mut a, Window::New, 1.0, slide);
        per_step.push(s.friction_heat);
        assert_relative_eq!(heat(&a), s.friction_heat, max_relative = 1e-12);
    }
    assert!(per_step[2] > 0.0, "{per_step:?}");
    let mut sum = 0.0;
    for k in 0..3 {
        let window = if k == 0 {
            Window::New
        } else {
            Window::Continue
        };
        sum += centred_contact(&mut b, window, 1.0, slide).0.friction_heat;
    }
    assert!(sum > 2.0 * per_step[2]);
    assert_relative_eq!(heat(&b), sum, max_relative = 1e-12);
}
