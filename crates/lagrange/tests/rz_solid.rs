//! Verification of the axisymmetric (r–z) solid: patch test and rigid motion of the ring
//! element, momentum, stability of the axis nodes, the thick cylinder against Lamé, the
//! bar and dilatational wave speeds, the elastic bounce, thread independence.

use coldspray_lagrange::rz::quad4::{geometry, rate_of_deformation, velocity_gradient};
use coldspray_lagrange::{
    HourglassForm, LagrangeError, RigidWall, RzComponent, RzSolid, SolverSettings,
};
use coldspray_material::{HardeningLaw, Material, library};
use coldspray_mesh::{QuadMesh, half_disk, rod_section};

fn copper() -> Material {
    library::get("copper").expect("copper is in the library")
}

/// Copper whose yield stress is out of reach: an elastic solid with copper's moduli.
fn elastic_copper() -> Material {
    let mut m = copper();
    if let HardeningLaw::JohnsonCook(jc) = &mut m.hardening {
        jc.a = 1e15;
    }
    m
}

/// Deterministic pseudo-random numbers in [-1, 1] (64-bit LCG).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// A rod section with its interior nodes (and the axis nodes along z) moved at random by up
/// to a tenth of the element size.
fn distorted_rod(radius: f64, length: f64, h: f64, seed: u64) -> QuadMesh {
    let mut m = rod_section(radius, length, h).unwrap();
    let mut rng = Lcg(seed);
    for n in 0..m.nodes.len() {
        let [r, z] = m.nodes[n];
        let on_r = r == 0.0 || (r - radius).abs() < 1e-12 * radius;
        let on_z = z == 0.0 || (z - length).abs() < 1e-12 * length;
        if !on_r {
            m.nodes[n][0] += 0.1 * h * rng.next();
        }
        if !on_z {
            m.nodes[n][1] += 0.1 * h * rng.next();
        }
    }
    assert!(m.quality_min() > 0.3);
    m
}

#[test]
fn a_linear_velocity_field_gives_the_exact_strain_rate_with_the_hoop_term() {
    let mut rng = Lcg(3);
    let (a, b, c, d) = (-30.0, 12.0, 5.0, 20.0);
    for _ in 0..50 {
        let base = [[1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0]];
        let x: [[f64; 2]; 4] = base.map(|p| [p[0] + 0.3 * rng.next(), p[1] + 0.3 * rng.next()]);
        let v = x.map(|p| [a * p[0] + b * p[1], c * p[0] + d * p[1]]);
        let g = geometry(&x);
        assert!(g.area > 0.0);
        let (l, hoop) = velocity_gradient(&g, &v);
        let (dt, spin) = rate_of_deformation(&l, hoop);
        let centre = [0, 1].map(|k| 0.25 * x.iter().map(|p| p[k]).sum::<f64>());
        let expect_hoop = (a * centre[0] + b * centre[1]) / centre[0];
        let err = [
            dt.0[0] - a,
            dt.0[1] - expect_hoop,
            dt.0[2] - d,
            dt.0[5] - 0.5 * (b + c),
            spin - 0.5 * (c - b),
        ];
        for e in err {
            assert!(e.abs() < 1e-12 * 30.0, "{err:?}");
        }
        assert_eq!([dt.0[3], dt.0[4]], [0.0, 0.0]);
    }
}

fn run(solid: &mut RzSolid, end: f64, cfl: f64) {
    while solid.time() < end {
        let est = solid.compute_forces().unwrap();
        let dt = (cfl * est.dt).min(end - solid.time()).max(1e-300);
        solid.advance(dt).unwrap();
    }
}

#[test]
fn a_homogeneous_deformation_gives_the_same_stress_in_every_distorted_element() {
    // v_r = a R, v_z = c R + d Z at every node: x = X + t v is linear in X, so the strain
    // rate is uniform, with the hoop rate equal to the radial one; without shear (c = 0)
    // nothing rotates and σ_rr = σ_θθ.
    let h = 0.25e-3;
    let mesh = distorted_rod(1e-3, 1.5e-3, h, 11);
    for (a, c, d) in [(30.0, -12.0, 15.0), (30.0, 0.0, -20.0)] {
        let mut s = RzSolid::new(&mesh, copper(), SolverSettings::default()).unwrap();
        for (n, x) in mesh.nodes.iter().enumerate() {
            s.prescribe_velocity(&[n], [a * x[0], c * x[0] + d * x[1]])
                .unwrap();
        }
        run(&mut s, 2e-6, 0.5);
        let s0 = s.element_stress()[0];
        let scale = s0.norm();
        assert!(scale > 1e6, "the patch is stressed: {scale}");
        for (e, st) in s.element_stress().iter().enumerate() {
            let diff = (*st - s0).norm();
            assert!(diff < 1e-9 * scale, "element {e}: differs by {diff:e} Pa");
            if c == 0.0 {
                assert!(
                    (st.0[0] - st.0[1]).abs() < 1e-9 * scale,
                    "σ_rr = σ_θθ under equal radial and hoop rates: {st:?}"
                );
            }
        }
        let e = s.energies();
        assert!(e.hourglass.abs() < 1e-12 * e.internal.abs());
    }
}

#[test]
fn rigid_axial_translation_strains_nothing() {
    let mesh = distorted_rod(1e-3, 2e-3, 0.25e-3, 5);
    let mut s = RzSolid::new(&mesh, copper(), SolverSettings::default()).unwrap();
    s.set_velocity([0.0, -150.0]);
    run(&mut s, 1e-6, 0.8);
    // Σ_a b_a = 0 up to round-off: stresses of 1e-3 Pa against the 1e8 Pa of an impact.
    let worst = s
        .element_stress()
        .iter()
        .map(|t| t.norm())
        .fold(0.0, f64::max);
    let force = s
        .internal_forces()
        .iter()
        .map(|f| f[0].hypot(f[1]))
        .fold(0.0, f64::max);
    println!("rigid translation: largest stress {worst:.2e} Pa, force {force:.2e} N");
    assert!(worst < 1e-1 && force < 1e-7, "{worst} {force}");
    for (x, x0) in s.positions().iter().zip(&mesh.nodes) {
        assert!((x[0] - x0[0]).abs() < 1e-15);
        assert!((x[1] - (x0[1] - 150.0 * s.time())).abs() < 1e-15);
    }
}

#[test]
fn a_free_body_keeps_its_axial_momentum_to_round_off() {
    let mesh = distorted_rod(1e-3, 2e-3, 0.25e-3, 9);
    let mut s = RzSolid::new(&mesh, copper(), SolverSettings::default()).unwrap();
    let mut rng = Lcg(17);
    for v in s.velocities_mut() {
        *v = [60.0 * rng.next(), 20.0 + 60.0 * rng.next()];
    }
    // The axis keeps v_r = 0 from the first advance on.
    let p0 = s.axial_momentum();
    let scale: f64 = s
        .masses()
        .iter()
        .zip(s.velocities())
        .map(|(m, v)| m * v[1].abs())
        .sum();
    for _ in 0..400 {
        let dt = 0.8 * s.compute_forces().unwrap().dt;
        s.advance(dt).unwrap();
    }
    assert!(s.element_eqps().iter().any(|&e| e > 0.0), "it flowed");
    let drift = (s.axial_momentum() - p0).abs() / scale;
    println!("axial momentum drift {drift:.2e} after 400 steps");
    assert!(drift < 1e-13, "drift {drift:e}");
}

#[test]
fn the_light_axis_nodes_are_stable_at_the_full_stable_step() {
    // A free elastic half disk with a random velocity field (every mode, the highest too) at
    // the full estimate (cfl 1), with an energy-conserving hourglass and no bulk viscosity: a
    // mode beyond the limit would grow by orders of magnitude in 3000 steps; the energy stays
    // within 23 % (measured; the half-step kinetic energy of modes near the limit is not the
    // conserved one) and ends within 11 %. (The body blows up at about twice the estimate.)
    let mesh = half_disk(1e-3, 0.1e-3).unwrap();
    let mut settings = SolverSettings::default();
    settings.hourglass.form = HourglassForm::Stiffness;
    settings.bulk_viscosity.linear = 0.0;
    settings.bulk_viscosity.quadratic = 0.0;
    let mut s = RzSolid::new(&mesh, elastic_copper(), settings).unwrap();
    let mut rng = Lcg(23);
    for v in s.velocities_mut() {
        *v = [rng.next(), rng.next()];
    }
    let mut worst: f64 = 0.0;
    for _ in 0..3000 {
        let dt = s.compute_forces().unwrap().dt;
        s.advance(dt).unwrap();
        worst = worst.max(s.energies().error);
    }
    let e = s.energies();
    println!(
        "cfl 1 on {} elements: energy error {:.2e} at the end, worst {worst:.2e}",
        s.element_count(),
        e.error
    );
    assert!(worst < 0.4 && e.error < 0.15, "energy error {worst}");
}

/// Plane-strain thick cylinder `a ≤ r ≤ b` under internal pressure, loaded slowly and
/// damped to rest; returns the errors of the bore displacement and of the hoop stress
/// (largest over the element centres, relative to the largest) against Lamé.
fn lame(n: usize) -> (f64, f64) {
    let (a, b, p) = (1e-3, 2e-3, 1e4);
    let h = (b - a) / n as f64;
    let nodes: Vec<[f64; 2]> = (0..2)
        .flat_map(|k| (0..=n).map(move |i| [a + h * i as f64, h * k as f64]))
        .collect();
    let elements = (0..n).map(|i| [i, i + 1, n + 2 + i, n + 1 + i]).collect();
    let mesh = QuadMesh {
        nodes,
        elements,
        node_sets: Default::default(),
    };
    let m = elastic_copper();
    let (e_mod, nu) = (m.youngs_modulus, m.poisson_ratio);
    let mut s = RzSolid::new(&mesh, m, SolverSettings::default()).unwrap();
    let all: Vec<usize> = (0..mesh.nodes.len()).collect();
    s.hold_component(RzComponent::Axial, &all).unwrap();
    let (ramp, end, tau) = (4e-6, 20e-6, 0.5e-6);
    while s.time() < end {
        let dt = 0.8 * s.compute_forces().unwrap().dt;
        let load = p * (s.time() / ramp).min(1.0);
        // Mass-proportional damping `−m v / τ` as an external force, so that the motion and
        // the strain rate see the same velocities.
        for node in 0..s.node_count() {
            let f = -s.masses()[node] * s.velocities()[node][0] / tau;
            s.external_forces_mut()[node][0] = f;
        }
        for node in [0, n + 1] {
            let r = s.positions()[node][0];
            s.external_forces_mut()[node][0] += load * 2.0 * std::f64::consts::PI * r * 0.5 * h;
        }
        s.advance(dt).unwrap();
    }
    let k = p * a * a / (b * b - a * a);
    let u = |r: f64| (1.0 + nu) * k / e_mod * ((1.0 - 2.0 * nu) * r + b * b / r);
    let hoop = |r: f64| k * (1.0 + b * b / (r * r));
    let ua = s.positions()[0][0] - a;
    let u_err = (ua - u(a)).abs() / u(a);
    let mut s_err: f64 = 0.0;
    for e in 0..n {
        let r = a + h * (e as f64 + 0.5);
        s_err = s_err.max((s.element_stress()[e].0[1] - hoop(r)).abs() / hoop(a));
    }
    (u_err, s_err)
}

#[test]
fn thick_cylinder_under_pressure_converges_to_lame() {
    // The bore displacement is nodally exact to the geometric non-linearity of the loading
    // (u/a ≈ 1.5e-7; measured 2.1e-7 to 2.2e-7 at every mesh); the hoop stress at the element
    // centres converges at an observed order ≈ 1.7 (7.9e-3, 2.5e-3, 7.3e-4).
    let mut previous: Option<f64> = None;
    for n in [4, 8, 16] {
        let (u, s) = lame(n);
        println!(
            "Lamé, {n} elements through the wall: bore displacement error {u:.3e}, hoop stress error {s:.3e}"
        );
        assert!(u < 1e-6, "bore displacement error {u}");
        if let Some(ps) = previous {
            println!("  observed order of the hoop stress {:.2}", (ps / s).log2());
            assert!(s < 0.4 * ps, "the hoop stress error falls at second order");
        }
        previous = Some(s);
    }
    assert!(previous.unwrap() < 2e-3);
}

#[test]
fn fundamental_mode_of_a_free_thin_rod_rings_at_the_bar_speed() {
    // Free–free rod, L/R = 40: v_z = V cos(πZ/L) is its first longitudinal mode, period
    // 2L/c with c = c0 (1 − ν²k²R²/4) (Rayleigh's lateral-inertia correction), c0 = √(E/ρ).
    let (radius, length, h) = (0.5e-3, 20e-3, 0.25e-3);
    let mesh = rod_section(radius, length, h).unwrap();
    let m = elastic_copper();
    let k = std::f64::consts::PI / length;
    let c0 = (m.youngs_modulus / m.density).sqrt();
    let c = c0 * (1.0 - (m.poisson_ratio * k * radius).powi(2) / 4.0);
    let mut s = RzSolid::new(&mesh, m, SolverSettings::default()).unwrap();
    for (v, x) in s.velocities_mut().iter_mut().zip(&mesh.nodes) {
        *v = [0.0, (k * x[1]).cos()];
    }
    // The axial momentum of the upper half, ∝ cos(ωt): an integral, blind to the radial
    // ringing that the start without lateral velocity sets off.
    let upper: Vec<usize> = (0..mesh.nodes.len())
        .filter(|&n| mesh.nodes[n][1] > 0.5 * length)
        .collect();
    let momentum = |s: &RzSolid| -> f64 {
        upper
            .iter()
            .map(|&n| s.masses()[n] * s.velocities()[n][1])
            .sum()
    };
    let mut crossings = Vec::new();
    let mut previous = (0.0, momentum(&s));
    while crossings.len() < 5 {
        let dt = 0.8 * s.compute_forces().unwrap().dt;
        s.advance(dt).unwrap();
        // The half-step velocity belongs to t − Δt/2.
        let t = s.time() - 0.5 * dt;
        let v = momentum(&s);
        if v * previous.1 < 0.0 {
            crossings.push(previous.0 + previous.1 / (previous.1 - v) * (t - previous.0));
        }
        previous = (t, v);
    }
    let period = (crossings[4] - crossings[0]) / 2.0;
    let measured = 2.0 * length / period;
    let error = (measured - c).abs() / c;
    println!(
        "bar speed: measured {measured:.2} m/s, theory {c:.2} m/s (c0 = {c0:.2}), error {:.4} %",
        100.0 * error
    );
    assert!(error < 1e-3, "bar speed error {error}");
}

#[test]
fn elastic_wave_in_a_confined_rod_arrives_at_the_dilatational_speed() {
    // The lateral face held radially: uniaxial strain, front at c = √((K + 4G/3)/ρ); the end
    // z = 0 is pushed at 1 m/s (as the 3D confined bar).
    // One radial element four times as wide as it is long, so that the axis element's stable
    // step is near the axial Courant limit. Measured 0.79 % slow: the lumped chain at an
    // axial Courant number below 1 spreads the front and its half-amplitude point lags (the
    // error grows as the step shrinks: 0.75 % at cfl 1, 1.1 % at cfl 0.4, before the last
    // tightening of the estimate); the 3D bar steps at 0.8 h/c and lags 0.04 %.
    let (h, n) = (0.05e-3, 200);
    let mesh = QuadMesh {
        nodes: (0..=n)
            .flat_map(|k| [[0.0, k as f64 * h], [4.0 * h, k as f64 * h]])
            .collect(),
        elements: (0..n)
            .map(|k| [2 * k, 2 * k + 1, 2 * k + 3, 2 * k + 2])
            .collect(),
        node_sets: [
            ("lateral".to_string(), (0..=n).map(|k| 2 * k + 1).collect()),
            ("z0".to_string(), vec![0, 1]),
        ]
        .into_iter()
        .collect(),
    };
    let m = copper();
    let c = m.longitudinal_wave_speed();
    let mut s = RzSolid::new(&mesh, m, SolverSettings::default()).unwrap();
    s.hold_component(RzComponent::Radial, &mesh.node_sets["lateral"])
        .unwrap();
    s.prescribe_velocity(&mesh.node_sets["z0"], [0.0, 1.0])
        .unwrap();
    let station_z = 150.0 * h;
    let station = mesh
        .nodes
        .iter()
        .position(|p| (p[1] - station_z).abs() < 1e-12 && p[0] == 0.0)
        .unwrap();
    let mut arrival = None;
    let mut previous = (0.0, 0.0);
    while s.time() < 1.2 * station_z / c {
        let est = s.compute_forces().unwrap();
        s.advance(0.8 * est.dt).unwrap();
        let t1 = s.time() - 0.5 * s.last_dt();
        let vz = s.velocities()[station][1];
        if vz >= 0.5 && arrival.is_none() {
            let (t0, v_prev) = previous;
            arrival = Some(t0 + (0.5 - v_prev) / (vz - v_prev) * (t1 - t0));
        }
        previous = (t1, vz);
    }
    let measured = station_z / arrival.expect("the wave arrived");
    let error = (measured - c).abs() / c;
    println!(
        "dilatational speed: measured {measured:.1} m/s, theory {c:.1} m/s, error {:.3} %",
        100.0 * error
    );
    assert!(error < 2e-2, "wave speed error {error}");
}

#[test]
fn elastic_rod_bounces_off_the_wall_with_its_energy_and_speed() {
    let (radius, length, h) = (0.2e-3, 20e-3, 0.1e-3);
    let mut mesh = rod_section(radius, length, h).unwrap();
    mesh.translate_axial(1e-9);
    let m = elastic_copper();
    let mut settings = SolverSettings::default();
    settings.hourglass.form = HourglassForm::Stiffness;
    let mut s = RzSolid::new(&mesh, m.clone(), settings).unwrap();
    let v0 = 10.0;
    s.set_velocity([0.0, -v0]);
    s.set_rigid_wall(Some(RigidWall::new([0.0; 3], [0.0, 0.0, 1.0]).unwrap()))
        .unwrap();
    let contact = 2.0 * length / (m.youngs_modulus / m.density).sqrt();
    run(&mut s, 1.5 * contact, 0.8);
    let mass: f64 = s.masses().iter().sum();
    let exit = s.axial_momentum() / mass;
    let e = s.energies();
    let speed_error = (exit - v0).abs() / v0;
    println!(
        "bounce: exit speed {exit:.4} m/s, error {:.3} %; energy error {:.4} %; impulse {:.4e} N s vs 2 m v0 = {:.4e}",
        100.0 * speed_error,
        100.0 * e.error,
        s.wall_impulse(),
        2.0 * mass * v0
    );
    assert!((mass - m.density * mesh.volume()).abs() < 1e-12 * mass);
    assert!(s.positions().iter().all(|p| p[1] > 0.0), "it left the wall");
    assert!(e.error < 0.005, "energy balance error {}", e.error);
    // Measured 1.36 %: the thin rod's small radial elements set a step of a third of the
    // axial Courant limit, and the dispersed front leaves the rod ringing.
    assert!(speed_error < 0.03, "exit speed error {speed_error}");
}

#[test]
fn results_do_not_depend_on_the_number_of_threads() {
    let solve = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let mesh = half_disk(1e-3, 0.05e-3).unwrap();
                let mut s = RzSolid::new(&mesh, copper(), SolverSettings::default()).unwrap();
                s.set_velocity([0.0, -300.0]);
                s.set_rigid_wall(Some(
                    RigidWall::new([0.0, 0.0, -1e-3], [0.0, 0.0, 1.0]).unwrap(),
                ))
                .unwrap();
                for _ in 0..100 {
                    let dt = 0.8 * s.compute_forces().unwrap().dt;
                    s.advance(dt).unwrap();
                }
                (
                    s.positions().to_vec(),
                    s.element_eqps().to_vec(),
                    s.energies(),
                )
            })
    };
    let (p1, e1, en1) = solve(1);
    let (p2, e2, en2) = solve(2);
    assert!(e1.iter().any(|&e| e > 0.0));
    assert_eq!(p1, p2);
    assert_eq!(e1, e2);
    assert_eq!(en1, en2);
}

#[test]
fn bad_input_is_named() {
    let mut mesh = rod_section(1e-3, 1e-3, 0.5e-3).unwrap();
    let mut s = RzSolid::new(&mesh, copper(), SolverSettings::default()).unwrap();
    let e = s
        .set_rigid_wall(Some(RigidWall::new([0.0; 3], [1.0, 0.0, 1.0]).unwrap()))
        .unwrap_err();
    assert!(matches!(e, LagrangeError::InvalidParameter { .. }), "{e}");
    assert!(matches!(
        s.prescribe_velocity(&[10_000], [0.0; 2]),
        Err(LagrangeError::NodeOutOfRange { node: 10_000, .. })
    ));
    mesh.nodes[3][0] = -1e-6;
    let e = RzSolid::new(&mesh, copper(), SolverSettings::default()).unwrap_err();
    assert!(e.to_string().contains("radius"), "{e}");
    let mut inverted = rod_section(1e-3, 1e-3, 0.5e-3).unwrap();
    inverted.elements[1].reverse();
    assert!(matches!(
        RzSolid::new(&inverted, copper(), SolverSettings::default()),
        Err(LagrangeError::InvertedElement { element: 1, .. })
    ));
}

#[test]
fn plastic_work_heats_the_rod_adiabatically() {
    // Copper at 150 m/s onto the wall for 4 µs: the heat in the rings, Σ ρ0 V0 (H(T) − H(T0)),
    // is the inelastic heat fraction of the plastic work (the one-point mass ρ0 V0 = ρ V;
    // measured 1.4e-5 apart: the work is taken on the mid-step volume, the heat per mass at
    // the current density).
    let mesh = rod_section(1e-3, 4e-3, 0.25e-3).unwrap();
    let m = copper();
    let beta = m.inelastic_heat_fraction;
    let mut s = RzSolid::new(&mesh, m.clone(), SolverSettings::default()).unwrap();
    let t0 = 300.0;
    s.set_temperature(t0);
    s.set_velocity([0.0, -150.0]);
    s.set_rigid_wall(Some(RigidWall::new([0.0; 3], [0.0, 0.0, 1.0]).unwrap()))
        .unwrap();
    run(&mut s, 4e-6, 0.8);
    let heat: f64 = s
        .element_temperatures()
        .iter()
        .zip(s.reference_volumes())
        .map(|(&t, v0)| {
            m.density * v0 * (m.specific_heat.enthalpy(t) - m.specific_heat.enthalpy(t0))
        })
        .sum();
    let work = s.energies().plastic_work;
    let hottest = s.element_temperatures().iter().cloned().fold(0.0, f64::max);
    let error = (heat - beta * work).abs() / (beta * work);
    println!(
        "heat {heat:.4e} J, β W_p {:.4e} J, error {error:.2e}, hottest {hottest:.1} K",
        beta * work
    );
    assert!(hottest > t0 + 10.0, "the foot heats up: {hottest} K");
    assert!(error < 1e-4, "heat error {error}");
}
