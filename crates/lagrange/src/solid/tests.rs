use super::*;
use crate::settings::StressRate;
use coldspray_mesh::vec3::norm;

fn rotation(axis: [f64; 3], t: f64) -> Mat3 {
    let n = norm(axis);
    let [x, y, z] = axis.map(|c| c / n);
    let (s, c) = t.sin_cos();
    let k = 1.0 - c;
    [
        [c + x * x * k, x * y * k - z * s, x * z * k + y * s],
        [y * x * k + z * s, c + y * y * k, y * z * k - x * s],
        [z * x * k - y * s, z * y * k + x * s, c + z * z * k],
    ]
}

fn apply(r: &Mat3, p: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2])
}

/// Drive a distorted block through a rigid rotation of 90° about a skew axis by
/// prescribing `x^n = R(θ_n) X` and the secant velocities; return the final stresses.
fn rotate_rigidly(rate: StressRate, initial: SymTensor) -> (Vec<SymTensor>, Mat3) {
    let mut mesh = HexMesh::block([2, 2, 2], [1e-3, 1e-3, 1e-3]);
    mesh.nodes[13][0] += 1e-4;
    mesh.nodes[13][2] -= 0.7e-4;
    let settings = SolverSettings {
        stress_rate: rate,
        ..SolverSettings::default()
    };
    let mut s = Solid::new(
        &mesh,
        coldspray_material::library::get("copper").unwrap(),
        settings,
    )
    .unwrap();
    s.stress.iter_mut().for_each(|x| *x = initial);
    let axis = [1.0, 2.0, 3.0];
    let steps = 200;
    let dtheta = std::f64::consts::FRAC_PI_2 / steps as f64;
    let dt = 1e-9;
    for n in 1..=steps {
        let r = rotation(axis, n as f64 * dtheta);
        for (i, x0) in mesh.nodes.iter().enumerate() {
            let x = apply(&r, *x0);
            let old = s.positions[i];
            s.velocities[i] = std::array::from_fn(|d| (x[d] - old[d]) / dt);
            s.positions[i] = x;
        }
        s.last_dt = dt;
        s.estimate = None;
        s.compute_forces().unwrap();
    }
    (
        s.stress.clone(),
        rotation(axis, std::f64::consts::FRAC_PI_2),
    )
}

#[test]
fn a_restored_body_steps_on_exactly_as_the_original() {
    let mesh = HexMesh::block([2, 2, 3], [1e-3, 1e-3, 1.5e-3]);
    let copper = coldspray_material::library::get("copper").unwrap();
    let build = || {
        let mut s = Solid::new(&mesh, copper.clone(), SolverSettings::default()).unwrap();
        s.set_velocity([0.0, 0.0, -200.0]);
        s.set_rigid_wall(Some(RigidWall::new([0.0; 3], [0.0, 0.0, 1.0]).unwrap()));
        s
    };
    let mut a = build();
    for _ in 0..20 {
        let e = a.compute_forces().unwrap();
        a.advance(0.5 * e.dt).unwrap();
    }
    let snapshot = a.state();
    let mut b = build();
    b.restore(snapshot).unwrap();
    for _ in 0..20 {
        let ea = a.compute_forces().unwrap();
        let eb = b.compute_forces().unwrap();
        assert_eq!(ea, eb);
        a.advance(0.5 * ea.dt).unwrap();
        b.advance(0.5 * eb.dt).unwrap();
    }
    assert_eq!(a.state(), b.state());
    let mut other = Solid::new(
        &HexMesh::block([1, 1, 1], [1e-3; 3]),
        copper,
        SolverSettings::default(),
    )
    .unwrap();
    let e = other.restore(a.state()).unwrap_err();
    assert!(
        matches!(
            e,
            LagrangeError::SnapshotSize {
                what: "positions",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn rigid_rotation_produces_no_stress() {
    for rate in [StressRate::Jaumann, StressRate::GreenNaghdi] {
        let (stress, _) = rotate_rigidly(rate, SymTensor::ZERO);
        let worst = stress.iter().map(|s| s.norm()).fold(0.0, f64::max);
        assert!(
            worst < 1e-3,
            "{rate:?}: |σ| = {worst:e} Pa after a rigid rotation"
        );
    }
}

#[test]
fn stress_rotates_with_a_rigidly_rotating_body() {
    // Deviatoric: the pressure comes from the equation of state, which sees no compression.
    let initial = SymTensor([50e6, 0.0, 0.0, 10e6, 0.0, 0.0]).deviator();
    for (rate, tol) in [(StressRate::GreenNaghdi, 1e-9), (StressRate::Jaumann, 1e-9)] {
        let (stress, r) = rotate_rigidly(rate, initial);
        let expect = crate::stress_rate::rotate(&initial, &r);
        for s in &stress {
            let err = (*s - expect).norm() / initial.norm();
            assert!(err < tol, "{rate:?}: relative error {err:e}");
        }
    }
}
