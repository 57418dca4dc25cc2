//! Tests of the r–z penalty coupling: forces, momentum, energies, friction, the surface
//! bound, the stable steps and the agreement with the 3D coupling.
use super::*;
use crate::penalty::{EulerSide, LagrangeSide};
use approx::assert_relative_eq;
use coldspray_mesh::RectilinearGrid;
use std::f64::consts::PI;

/// Material that can carry any shear: friction is plain Coulomb.
const UNLIMITED: CellValues<'static> = CellValues(&|_| 1e30);

/// The material of an r–z grid: fraction and `Σ φ K` per cell.
struct Block {
    grid: RzGrid,
    phi: Vec<f64>,
    kphi: Vec<f64>,
}

/// A 4 × 4 grid of unit cells on `[0, 4] × [0, 4]` filled with fraction `phi` of bulk modulus `k`.
fn filled(k: f64, phi: f64) -> Block {
    let grid = RzGrid::uniform([4, 4], 4.0, [0.0, 4.0]);
    let n = grid.cell_count();
    Block {
        grid,
        phi: vec![phi; n],
        kphi: vec![phi * k; n],
    }
}

/// A 4 × 4 grid of unit cells full below `z = surface` (the cell it cuts holds the part below).
fn half_space(surface: f64, k: f64) -> Block {
    let grid = RzGrid::uniform([4, 4], 4.0, [0.0, 4.0]);
    let mut phi = vec![0.0; grid.cell_count()];
    for kz in 0..4 {
        let f = (surface - kz as f64).clamp(0.0, 1.0);
        for i in 0..4 {
            phi[grid.cell_index(i, kz)] = f;
        }
    }
    let kphi = phi.iter().map(|p| p * k).collect();
    Block { grid, phi, kphi }
}

/// A flat punch of radius `radius` at height `z` in `m` segments from the axis outwards; the
/// body above, the outward normal −z.
fn punch(radius: f64, z: f64, m: usize) -> (Vec<[f64; 2]>, Vec<[usize; 2]>) {
    let pos = (0..=m).map(|j| [radius * j as f64 / m as f64, z]).collect();
    let seg = (0..m).map(|j| [j, j + 1]).collect();
    (pos, seg)
}

/// The outline of a half disk of radius `radius` centred on the axis at `zc`, counter-clockwise
/// from its lowest point, in `m` segments.
fn half_disk(radius: f64, zc: f64, m: usize) -> (Vec<[f64; 2]>, Vec<[usize; 2]>) {
    let pos = (0..=m)
        .map(|j| {
            let t = -0.5 * PI + PI * j as f64 / m as f64;
            [(radius * t.cos()).max(0.0), zc + radius * t.sin()]
        })
        .collect();
    let seg = (0..m).map(|j| [j, j + 1]).collect();
    (pos, seg)
}

/// One coupling step of `c` on `block` with the outline at rest in `pos` moving at `vel`, the
/// grid at rest with unit node masses; returns the step and the two force buffers.
#[allow(clippy::type_complexity)]
fn step_on(
    c: &mut RzPenaltyCoupling,
    block: &Block,
    pos: &[[f64; 2]],
    vel: &[[f64; 2]],
    segments: &[[usize; 2]],
    dt: f64,
) -> (CouplingStep, Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let gn = block.grid.node_count();
    let ev = vec![[0.0; 2]; gn];
    let em = vec![1.0; gn];
    let lag = RzLagrangeSide {
        positions: pos,
        velocities: vel,
        masses: &vec![1.0; pos.len()],
        segments,
    };
    let eul = RzEulerSide {
        grid: &block.grid,
        velocities: &ev,
        masses: &em,
        inertia: &em,
        material_fraction: &block.phi,
        weighted_bulk_modulus: &block.kphi,
        shear_strength: UNLIMITED,
    };
    let mut fl = vec![[0.0; 2]; pos.len()];
    let mut fe = vec![[0.0; 2]; gn];
    let s = c.apply(&lag, &eul, dt, &mut fl, &mut fe).unwrap();
    (s, fl, fe)
}

fn frictionless() -> CouplingSettings {
    CouplingSettings {
        friction: 0.0,
        ..Default::default()
    }
}

#[test]
fn a_flat_punch_pressed_into_a_block_feels_alpha_k_pi_r2_over_h_times_its_penetration() {
    let block = filled(5e9, 1.0);
    let (pos, seg) = punch(1.5, 2.0, 5);
    let vel = vec![[0.0, -10.0]; pos.len()];
    let mut c = RzPenaltyCoupling::new(&seg, pos.len(), frictionless()).unwrap();
    let dt = 1e-3;
    let mut out = step_on(&mut c, &block, &pos, &vel, &seg, dt);
    for _ in 0..4 {
        out = step_on(&mut c, &block, &pos, &vel, &seg, dt);
    }
    let (step, fl, fe) = out;
    let d = 5.0 * 10.0 * dt;
    // Σ 2π r_p L / n_p over the points is the disk's area π R² exactly; cell size 1.
    let expected = 5e9 * PI * 1.5 * 1.5 * d;
    let fz: f64 = fl.iter().map(|f| f[1]).sum();
    let fr: f64 = fl.iter().map(|f| f[0]).sum();
    assert_relative_eq!(fz, expected, max_relative = 1e-12);
    assert_relative_eq!(step.normal_force, expected, max_relative = 1e-12);
    assert!(fr.abs() < 1e-12 * expected);
    let ez: f64 = fe.iter().map(|f| f[1]).sum();
    assert!((fz + ez).abs() < 1e-13 * expected, "axial forces {fz} {ez}");
    assert_eq!(step.active_points, 10);
}

#[test]
fn no_force_without_material_or_below_activation() {
    let (pos, seg) = punch(1.5, 2.0, 3);
    let vel = vec![[0.0, -10.0]; pos.len()];
    for block in [filled(5e9, 0.05), filled(5e9, 0.0)] {
        let mut c = RzPenaltyCoupling::new(&seg, pos.len(), CouplingSettings::default()).unwrap();
        let (s, fl, fe) = step_on(&mut c, &block, &pos, &vel, &seg, 1e-3);
        assert_eq!(s.active_points, 0);
        assert!(fl.iter().chain(fe.iter()).all(|f| *f == [0.0; 2]));
        assert!(c.points().all(|p| !p.active && p.area == 0.0));
    }
}

#[test]
fn axial_and_radial_forces_cancel_to_round_off_on_a_sphere_in_mixed_material() {
    // A half disk half sunk into a graded, partly filled grid, everything moving at random.
    let mut seed = 0x2545_f491_u64;
    let mut uniform = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let grid = RzGrid {
        r: vec![0.0, 0.3, 0.7, 1.0, 1.6, 2.4],
        z: vec![0.0, 0.5, 0.9, 1.2, 1.6, 2.2, 3.0],
    };
    let nc = grid.cell_count();
    let gn = grid.node_count();
    let phi: Vec<f64> = (0..nc)
        .map(|c| {
            let k = c / 5;
            if k < 3 {
                1.0
            } else if k == 3 {
                0.3 + 0.6 * uniform()
            } else {
                0.0
            }
        })
        .collect();
    let kphi: Vec<f64> = phi.iter().map(|p| p * 4e9).collect();
    let (pos, seg) = half_disk(0.8, 1.9, 16);
    let vel: Vec<[f64; 2]> = pos
        .iter()
        .map(|_| [uniform() - 0.5, -20.0 + uniform()])
        .collect();
    let ev: Vec<[f64; 2]> = (0..gn)
        .map(|_| [uniform() - 0.5, uniform() - 0.5])
        .collect();
    let em: Vec<f64> = (0..gn).map(|_| 0.5 + uniform()).collect();
    let settings = CouplingSettings {
        points_per_edge: 3,
        ..Default::default()
    };
    let mut c = RzPenaltyCoupling::new(&seg, pos.len(), settings).unwrap();
    let strength = |_: usize| 2e7;
    let shear = CellValues(&strength);
    let lm = vec![1.0; pos.len()];
    let lag = RzLagrangeSide {
        positions: &pos,
        velocities: &vel,
        masses: &lm,
        segments: &seg,
    };
    let eul = RzEulerSide {
        grid: &grid,
        velocities: &ev,
        masses: &em,
        inertia: &em,
        material_fraction: &phi,
        weighted_bulk_modulus: &kphi,
        shear_strength: shear,
    };
    let mut worst: f64 = 0.0;
    let mut active = 0;
    for _ in 0..20 {
        let mut fl = vec![[0.0; 2]; pos.len()];
        let mut fe = vec![[0.0; 2]; gn];
        let s = c.apply(&lag, &eul, 1e-3, &mut fl, &mut fe).unwrap();
        active = active.max(s.active_points);
        for d in 0..2 {
            let sum: f64 = fl.iter().chain(&fe).map(|f| f[d]).sum();
            let scale: f64 = fl.iter().map(|f| f[d].abs()).sum::<f64>().max(1.0);
            worst = worst.max(sum.abs() / scale);
        }
    }
    eprintln!("r-z coupling: {active} points in contact, relative force imbalance {worst:.2e}");
    assert!(active > 10);
    assert!(worst < 1e-14, "relative force imbalance {worst}");
}

#[test]
fn elastic_contact_returns_its_work_when_it_opens() {
    // The lower quarter of a disk's outline in material up to its centre. (A point above the
    // surface moving towards it would count the spring energy the surface bound removes as
    // dissipated work, as in 3D: the test keeps every point below the surface.)
    let block = half_space(3.0, 1e9);
    let (pos, seg) = half_disk(1.0, 3.0, 8);
    let seg = seg[..4].to_vec();
    let mut c = RzPenaltyCoupling::new(&seg, pos.len(), frictionless()).unwrap();
    let down = vec![[0.0, -1.0]; pos.len()];
    let up = vec![[0.0, 1.0]; pos.len()];
    for _ in 0..10 {
        step_on(&mut c, &block, &pos, &down, &seg, 1e-3);
    }
    let loaded = c.energies();
    assert!(loaded.contact_work > 0.0);
    assert_relative_eq!(loaded.contact_work, loaded.stored, max_relative = 1e-12);
    for _ in 0..20 {
        step_on(&mut c, &block, &pos, &up, &seg, 1e-3);
    }
    let opened = c.energies();
    assert_eq!(opened.stored, 0.0);
    assert!(
        opened.contact_work.abs() <= 1e-9 * loaded.contact_work,
        "{opened:?}"
    );
    assert!(c.penetrations().all(|d| d == 0.0));
}

#[test]
fn friction_opposes_sliding_is_bounded_by_mu_normal_and_closes_the_energy_account() {
    let block = filled(1e9, 1.0);
    let (pos, seg) = punch(1.5, 2.0, 4);
    let settings = CouplingSettings {
        friction: 0.35,
        ..Default::default()
    };
    let mut c = RzPenaltyCoupling::new(&seg, pos.len(), settings).unwrap();
    let dt = 1e-3;
    for _ in 0..10 {
        step_on(
            &mut c,
            &block,
            &pos,
            &vec![[0.0, -1.0]; pos.len()],
            &seg,
            dt,
        );
    }
    for v in [2.0, -2.0] {
        let slide = vec![[v, 0.0]; pos.len()];
        let mut fl = Vec::new();
        let mut last = CouplingStep::default();
        let mut marks = Vec::new();
        for i in 0..100 {
            if i == 50 {
                marks.push(c.energies());
            }
            let (s, f, _) = step_on(&mut c, &block, &pos, &slide, &seg, dt);
            last = s;
            fl = f;
        }
        marks.push(c.energies());
        let fr: f64 = fl.iter().map(|f| f[0]).sum();
        let fz: f64 = fl.iter().map(|f| f[1]).sum();
        // Opposes the slide, at the Coulomb limit, never above it point by point.
        assert!(fr * v < 0.0, "friction {fr} against sliding at {v}");
        assert_relative_eq!(fr.abs(), 0.35 * fz, max_relative = 1e-12);
        assert_relative_eq!(last.normal_force, fz, max_relative = 1e-12);
        for f in &fl {
            assert!(f[0].abs() <= 0.35 * f[1] * (1.0 + 1e-12));
        }
        // In steady sliding the work absorbed is the heat plus the change of stored energy,
        // and each step dissipates μ F_n |v| Δt.
        let (a, b) = (marks[0], marks[1]);
        let work = b.contact_work - a.contact_work;
        let heat = b.friction_dissipated - a.friction_dissipated;
        let stored = b.stored - a.stored;
        assert_relative_eq!(work, heat + stored, max_relative = 1e-12);
        assert_relative_eq!(heat, 50.0 * 0.35 * fz * 2.0 * dt, max_relative = 1e-12);
    }
}

#[test]
fn the_shear_limit_caps_friction_below_coulomb() {
    let block = filled(1e9, 1.0);
    let (pos, seg) = punch(1.5, 2.0, 4);
    let mut c = RzPenaltyCoupling::new(&seg, pos.len(), CouplingSettings::default()).unwrap();
    let gn = block.grid.node_count();
    let (ev, em) = (vec![[0.0; 2]; gn], vec![1.0; gn]);
    let tau = 1e5;
    let strength = move |_: usize| tau;
    let shear = CellValues(&strength);
    let mut run = |v: [f64; 2]| {
        let vel = vec![v; pos.len()];
        let lm = vec![1.0; pos.len()];
        let lag = RzLagrangeSide {
            positions: &pos,
            velocities: &vel,
            masses: &lm,
            segments: &seg,
        };
        let eul = RzEulerSide {
            grid: &block.grid,
            velocities: &ev,
            masses: &em,
            inertia: &em,
            material_fraction: &block.phi,
            weighted_bulk_modulus: &block.kphi,
            shear_strength: shear,
        };
        let mut fl = vec![[0.0; 2]; pos.len()];
        let mut fe = vec![[0.0; 2]; gn];
        c.apply(&lag, &eul, 1e-3, &mut fl, &mut fe).unwrap();
        fl
    };
    for _ in 0..10 {
        run([0.0, -1.0]);
    }
    let mut fl = Vec::new();
    for _ in 0..50 {
        fl = run([2.0, 0.0]);
    }
    let fr: f64 = fl.iter().map(|f| f[0]).sum();
    let fz: f64 = fl.iter().map(|f| f[1]).sum();
    // τ_y times the area of revolution π R², far below μ F_n.
    assert_relative_eq!(-fr, tau * PI * 1.5 * 1.5, max_relative = 1e-12);
    assert!(-fr < 0.35 * fz);
}

#[test]
fn a_point_whose_material_recedes_sheds_its_force_within_one_cell() {
    let (pos, seg) = punch(1.0, 1.7, 4);
    let vel = vec![[0.0, -1.0]; pos.len()];
    let mut c = RzPenaltyCoupling::new(&seg, pos.len(), frictionless()).unwrap();
    // Surface at z = 2: the punch lies 0.3 deep and accumulates 0.1 of penetration.
    let full = half_space(2.0, 1e9);
    let mut last = CouplingStep::default();
    for _ in 0..10 {
        last = step_on(&mut c, &full, &pos, &vel, &seg, 0.01).0;
    }
    assert_relative_eq!(last.normal_force, 1e9 * PI * 0.1, max_relative = 1e-9);
    // Pushed on at 10 m/s the penetration stops at the depth below the surface, 0.3.
    for _ in 0..10 {
        last = step_on(
            &mut c,
            &full,
            &pos,
            &vec![[0.0, -10.0]; pos.len()],
            &seg,
            0.01,
        )
        .0;
    }
    assert_relative_eq!(last.normal_force, 1e9 * PI * 0.3, max_relative = 1e-9);
    // The material recedes half a cell: the punch now lies 0.2 above the surface.
    let receded = half_space(1.5, 1e9);
    let rest = vec![[0.0; 2]; pos.len()];
    let (step, fl, _) = step_on(&mut c, &receded, &pos, &rest, &seg, 0.01);
    assert_eq!(step.normal_force, 0.0);
    assert!(fl.iter().all(|f| *f == [0.0; 2]));
    assert!(c.penetrations().all(|d| d == 0.0));
}

#[test]
fn the_coupling_stable_steps_are_those_of_the_stiffest_node() {
    // One point at r = 1.5, z = 2.5 (a cell centre): area 2π 1.5, k = 5e9 · 3π.
    let block = filled(5e9, 1.0);
    let pos = vec![[1.0, 2.5], [2.0, 2.5]];
    let seg = vec![[0, 1]];
    let settings = CouplingSettings {
        points_per_edge: 1,
        ..Default::default()
    };
    let mut c = RzPenaltyCoupling::new(&seg, 2, settings).unwrap();
    let gn = block.grid.node_count();
    let (ev, em) = (vec![[0.0; 2]; gn], vec![1.0; gn]);
    let lm = vec![2.0; 2];
    let vel = vec![[0.0, -10.0]; 2];
    let lag = RzLagrangeSide {
        positions: &pos,
        velocities: &vel,
        masses: &lm,
        segments: &seg,
    };
    let eul = RzEulerSide {
        grid: &block.grid,
        velocities: &ev,
        masses: &em,
        inertia: &em,
        material_fraction: &block.phi,
        weighted_bulk_modulus: &block.kphi,
        shear_strength: UNLIMITED,
    };
    let step = c.compute(&lag, &eul, 1e-3).unwrap();
    let k = 5e9 * 3.0 * PI;
    assert_eq!(step.active_points, 1);
    assert_relative_eq!(
        step.lagrange_dt,
        (2.0 / (0.5 * k)).sqrt(),
        max_relative = 1e-12
    );
    assert_relative_eq!(
        step.euler_dt,
        (1.0 / (0.25 * k)).sqrt(),
        max_relative = 1e-12
    );
}

#[test]
fn a_uniform_layer_in_rz_agrees_with_the_3d_coupling_of_the_same_area() {
    // A punch of radius 1 in r–z; a square facet of side √π in 3D: the same area, the same
    // unit cells, the same material. Pressed, slid and lifted, both give the same forces and
    // energies.
    let k = 2e9;
    let block = filled(k, 1.0);
    let (pos, seg) = punch(1.0, 2.0, 4);
    let settings = CouplingSettings::default();
    let mut rz = RzPenaltyCoupling::new(&seg, pos.len(), settings).unwrap();
    let g3 = RectilinearGrid::uniform([4, 4, 4], [0.0; 3], [4.0; 3]);
    let (phi3, kphi3) = (vec![1.0; g3.cell_count()], vec![k; g3.cell_count()]);
    let a = PI.sqrt();
    let p3 = vec![
        [1.0, 1.0, 2.0],
        [1.0, 1.0 + a, 2.0],
        [1.0 + a, 1.0 + a, 2.0],
        [1.0 + a, 1.0, 2.0],
    ];
    let facets = vec![[0, 1, 2, 3]];
    let mut c3 = PenaltyCoupling::new(&facets, 4, settings).unwrap();
    let (ev3, em3) = (vec![[0.0; 3]; g3.node_count()], vec![1.0; g3.node_count()]);
    let dt = 1e-3;
    let phases: [([f64; 2], usize); 3] = [([0.0, -1.0], 10), ([2.0, 0.0], 30), ([0.0, 1.0], 15)];
    for (v, steps) in phases {
        for _ in 0..steps {
            let (s2, fl2, _) = step_on(&mut rz, &block, &pos, &vec![v; pos.len()], &seg, dt);
            let vel3 = vec![[v[0], 0.0, v[1]]; 4];
            let lag = LagrangeSide {
                positions: &p3,
                velocities: &vel3,
                masses: &[1.0; 4],
                facets: &facets,
            };
            let eul = EulerSide {
                grid: &g3,
                velocities: &ev3,
                masses: &em3,
                inertia: &em3,
                material_fraction: &phi3,
                weighted_bulk_modulus: &kphi3,
                shear_strength: UNLIMITED,
            };
            let mut fl3 = vec![[0.0; 3]; 4];
            let mut fe3 = vec![[0.0; 3]; g3.node_count()];
            let s3 = c3.apply(&lag, &eul, dt, &mut fl3, &mut fe3).unwrap();
            let scale = s3.normal_force.max(1.0);
            assert!((s2.normal_force - s3.normal_force).abs() < 1e-12 * scale);
            for (d2, d3) in [(0, 0), (1, 2)] {
                let f2: f64 = fl2.iter().map(|f| f[d2]).sum();
                let f3: f64 = fl3.iter().map(|f| f[d3]).sum();
                assert!((f2 - f3).abs() < 1e-11 * scale, "{f2} vs {f3}");
            }
        }
    }
    let (e2, e3) = (rz.energies(), c3.energies());
    eprintln!("r-z vs 3D coupling energies: {e2:?} / {e3:?}");
    assert!(e3.friction_dissipated > 0.0);
    assert_relative_eq!(
        e2.friction_dissipated,
        e3.friction_dissipated,
        max_relative = 1e-10
    );
    assert_relative_eq!(e2.contact_work, e3.contact_work, max_relative = 1e-10);
    assert_eq!(e2.stored, 0.0);
}

#[test]
fn forces_are_the_same_bits_on_any_thread_count_and_survive_a_checkpoint() {
    let block = half_space(2.3, 3e9);
    let (pos, seg) = half_disk(1.0, 3.0, 24);
    let vel: Vec<[f64; 2]> = (0..pos.len()).map(|j| [0.01 * j as f64, -30.0]).collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut c =
                RzPenaltyCoupling::new(&seg, pos.len(), CouplingSettings::default()).unwrap();
            let mut out = Vec::new();
            for _ in 0..15 {
                let (_, fl, fe) = step_on(&mut c, &block, &pos, &vel, &seg, 2e-3);
                out = fl.into_iter().chain(fe).flatten().collect::<Vec<f64>>();
            }
            (out, c)
        })
    };
    let (a, ca) = run(1);
    let (b, _) = run(3);
    assert!(a.iter().any(|v| *v != 0.0));
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    let mut restored =
        RzPenaltyCoupling::new(&seg, pos.len(), CouplingSettings::default()).unwrap();
    restored.restore(ca.state()).unwrap();
    assert_eq!(restored.state(), ca.state());
    assert!(matches!(
        RzPenaltyCoupling::new(&seg[..1], pos.len(), CouplingSettings::default())
            .unwrap()
            .restore(ca.state()),
        Err(CouplingError::Length { .. })
    ));
}

#[test]
fn bad_input_names_the_field() {
    let bad = CouplingSettings {
        friction: 3.0,
        ..Default::default()
    };
    assert!(matches!(
        RzPenaltyCoupling::new(&[[0, 1]], 2, bad),
        Err(CouplingError::Setting {
            field: "friction",
            ..
        })
    ));
    assert!(matches!(
        RzPenaltyCoupling::new(&[[0, 5]], 2, CouplingSettings::default()),
        Err(CouplingError::FacetNode { node: 5, .. })
    ));
    let block = filled(1e9, 1.0);
    let mut c = RzPenaltyCoupling::new(&[[0, 1]], 2, CouplingSettings::default()).unwrap();
    let gn = block.grid.node_count();
    let (ev, em) = (vec![[0.0; 2]; gn - 1], vec![1.0; gn]);
    let lag = RzLagrangeSide {
        positions: &[[1.0, 2.0], [2.0, 2.0]],
        velocities: &[[0.0; 2]; 2],
        masses: &[1.0; 2],
        segments: &[[0, 1]],
    };
    let eul = RzEulerSide {
        grid: &block.grid,
        velocities: &ev,
        masses: &em,
        inertia: &em,
        material_fraction: &block.phi,
        weighted_bulk_modulus: &block.kphi,
        shear_strength: UNLIMITED,
    };
    assert!(matches!(
        c.compute(&lag, &eul, 1e-3),
        Err(CouplingError::Length {
            what: "euler velocities",
            ..
        })
    ));
}

#[test]
fn a_reversed_outline_is_oriented_back_and_feels_the_same_forces() {
    let block = half_space(2.5, 1e9);
    let (pos, seg) = half_disk(1.0, 3.0, 12);
    assert_eq!(orient_outline(&pos, &seg).unwrap(), seg);
    let reversed: Vec<[usize; 2]> = seg.iter().rev().map(|&[a, b]| [b, a]).collect();
    let fixed = orient_outline(&pos, &reversed).unwrap();
    assert!(fixed.iter().all(|&[a, b]| seg.contains(&[a, b])));
    let vel = vec![[0.0, -5.0]; pos.len()];
    let mut a = RzPenaltyCoupling::new(&seg, pos.len(), CouplingSettings::default()).unwrap();
    let mut b = RzPenaltyCoupling::new(&fixed, pos.len(), CouplingSettings::default()).unwrap();
    let mut wrong =
        RzPenaltyCoupling::new(&reversed, pos.len(), CouplingSettings::default()).unwrap();
    let (mut fa, mut fb, mut fw) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..5 {
        fa = step_on(&mut a, &block, &pos, &vel, &seg, 1e-3).1;
        fb = step_on(&mut b, &block, &pos, &vel, &fixed, 1e-3).1;
        fw = step_on(&mut wrong, &block, &pos, &vel, &reversed, 1e-3).1;
    }
    let up = |f: &[[f64; 2]]| f.iter().map(|v| v[1]).sum::<f64>();
    assert!(up(&fa) > 0.0, "the material pushes the sphere up");
    assert!((up(&fa) - up(&fb)).abs() <= 1e-12 * up(&fa));
    // Reversed, the normals point inwards and a sphere moving down feels nothing.
    assert_eq!(up(&fw), 0.0);
    assert!(matches!(
        orient_outline(&pos, &[[0, 99]]),
        Err(CouplingError::FacetNode { node: 99, .. })
    ));
}

/// Axial force on a sphere (a half disk's outline in `m` chords) pushed a depth `δ` into a
/// full block, against `α K δ ∫ n_z² dA / h = α K δ (2π R²/3) / h` over the lower hemisphere
/// (each point pushed `δ |n_z|` along its normal): the relative error of the chord outline.
fn sphere_force_error(m: usize) -> f64 {
    let k = 2e9;
    let block = filled(k, 1.0);
    let (pos, seg) = half_disk(1.0, 2.0, m);
    let mut c = RzPenaltyCoupling::new(&seg, pos.len(), frictionless()).unwrap();
    let vel = vec![[0.0, -1.0]; pos.len()];
    let mut fl = Vec::new();
    for _ in 0..10 {
        fl = step_on(&mut c, &block, &pos, &vel, &seg, 1e-3).1;
    }
    let delta = 10.0 * 1e-3;
    let exact = k * delta * 2.0 * PI / 3.0;
    let fz: f64 = fl.iter().map(|f| f[1]).sum();
    (fz - exact).abs() / exact
}

#[test]
fn a_sphere_pressed_into_a_block_feels_the_analytic_penalty_force_at_second_order() {
    let ms = [8, 16, 32];
    let errs: Vec<f64> = ms.iter().map(|&m| sphere_force_error(m)).collect();
    for w in 0..ms.len() - 1 {
        let order = (errs[w] / errs[w + 1]).log2();
        eprintln!(
            "r-z sphere force: {} -> {} chords: relative error {:.3e} -> {:.3e}, order {order:.2}",
            ms[w],
            ms[w + 1],
            errs[w],
            errs[w + 1]
        );
        assert!(order > 1.8 && order < 2.3, "observed order {order}");
    }
    assert!(errs[2] < 1e-3, "relative error {}", errs[2]);
}
