use super::*;
use crate::rz_test_support::cylinder_cooling;
use crate::test_support::{Rng, copper, peek, peek_constant};

/// A structured quad mesh of the rectangle `[0, r_max] × [0, height]` with `n = [nr, nz]`
/// elements: node `(i, k)` is `i + (nr + 1) k`, elements counter-clockwise.
pub(crate) fn rectangle(
    n: [usize; 2],
    r_max: f64,
    height: f64,
) -> (Vec<[f64; 2]>, Vec<[usize; 4]>) {
    let [nr, nz] = n;
    let mut nodes = Vec::new();
    for k in 0..=nz {
        for i in 0..=nr {
            nodes.push([r_max * i as f64 / nr as f64, height * k as f64 / nz as f64]);
        }
    }
    let id = |i: usize, k: usize| i + (nr + 1) * k;
    let mut elements = Vec::new();
    for k in 0..nz {
        for i in 0..nr {
            elements.push([id(i, k), id(i + 1, k), id(i + 1, k + 1), id(i, k + 1)]);
        }
    }
    (nodes, elements)
}

/// Max nodal error of an infinite cylinder (one element along z) cooled from its surface
/// held at 300 K, against the Bessel series, at `α t / R² = 0.1`.
fn cylinder_error(nr: usize) -> f64 {
    let (t0, ts, radius) = (500.0, 300.0, 10e-6);
    let mat = peek_constant();
    let alpha = mat.diffusivity(t0);
    let (nodes, elements) = rectangle([nr, 1], radius, 1e-6);
    let mut body = QuadConduction::new(&nodes, &elements, mat).unwrap();
    let surface: Vec<usize> = (0..nodes.len())
        .filter(|&a| nodes[a][0] == radius)
        .collect();
    body.fix_nodes(&surface, ts).unwrap();
    let mut t = vec![t0; nodes.len()];
    let t_end = 0.1 * radius * radius / alpha;
    let dt_max = 0.4 * body.stable_time_step(&nodes, &t).unwrap();
    let steps = (t_end / dt_max).ceil() as usize;
    let dt = t_end / steps as f64;
    for _ in 0..steps {
        body.step(&nodes, &mut t, dt).unwrap();
    }
    nodes
        .iter()
        .zip(&t)
        .map(|(p, &v)| (v - cylinder_cooling(p[0], t_end, radius, alpha, t0, ts)).abs())
        .fold(0.0, f64::max)
}

#[test]
fn cooling_cylinder_matches_the_bessel_series_at_second_order() {
    let ns = [10, 20, 40];
    let errs: Vec<f64> = ns.iter().map(|&n| cylinder_error(n)).collect();
    for w in 0..ns.len() - 1 {
        let order = (errs[w] / errs[w + 1]).log2();
        eprintln!(
            "quad cylinder: nr {} -> {}: max error {:.3e} -> {:.3e} K, observed order {order:.2}",
            ns[w],
            ns[w + 1],
            errs[w],
            errs[w + 1]
        );
        assert!(order > 1.8 && order < 2.3, "observed order {order}");
    }
    assert!(errs[2] < 0.1, "error {} K on a 200 K drop", errs[2]);
}

/// A rectangle mesh with its interior nodes moved at random by up to a fifth of a cell.
fn distorted(rng: &mut Rng, n: [usize; 2]) -> (Vec<[f64; 2]>, Vec<[usize; 4]>) {
    let h = 1e-6;
    let (mut nodes, elements) = rectangle(n, n[0] as f64 * h, n[1] as f64 * h);
    for p in nodes.iter_mut() {
        if p[0] > 0.0 && p[0] < n[0] as f64 * h * (1.0 - 1e-9) {
            p[0] += 0.4 * h * (rng.uniform() - 0.5);
        }
        if p[1] > 0.0 && p[1] < n[1] as f64 * h * (1.0 - 1e-9) {
            p[1] += 0.4 * h * (rng.uniform() - 0.5);
        }
    }
    (nodes, elements)
}

#[test]
fn insulated_distorted_body_conserves_enthalpy_with_tabulated_capacity() {
    let mut rng = Rng(5);
    let (nodes, elements) = distorted(&mut rng, [7, 6]);
    let mut body = QuadConduction::new(&nodes, &elements, peek()).unwrap();
    let mut t: Vec<f64> = (0..nodes.len())
        .map(|_| 300.0 + 300.0 * rng.uniform())
        .collect();
    let h0 = body.total_enthalpy(&t).unwrap();
    let t_init = t.clone();
    for _ in 0..100 {
        let dt = 0.9 * body.stable_time_step(&nodes, &t).unwrap();
        assert_eq!(body.step(&nodes, &mut t, dt).unwrap().boundary_heat, 0.0);
    }
    let h1 = body.total_enthalpy(&t).unwrap();
    let moved: f64 = t.iter().zip(&t_init).map(|(a, b)| (a - b).abs()).sum();
    assert!(moved > 1.0);
    let rel = (h1 - h0).abs() / h0.abs();
    eprintln!("quad insulated body: relative enthalpy change {rel:.2e} after 100 steps");
    assert!(rel < 1e-13, "relative enthalpy change {rel}");
    // The ring masses sum to ρ π R² H.
    let total: f64 = body.node_masses().iter().sum();
    let exact = peek().density * PI * 49e-12 * 6e-6;
    assert!((total - exact).abs() < 1e-12 * exact, "{total} vs {exact}");
}

#[test]
fn a_linear_axial_field_on_a_sheared_mesh_has_no_interior_heat_flow() {
    // A sheared (parallelogram) mesh: a field linear in z has no interior heat flow.
    let (mut nodes, elements) = rectangle([5, 4], 5e-6, 4e-6);
    for p in nodes.iter_mut() {
        p[1] += 0.2 * p[0];
    }
    let mat = copper();
    let mut body = QuadConduction::new(&nodes, &elements, mat.clone()).unwrap();
    let t: Vec<f64> = nodes.iter().map(|p| 400.0 + 1e7 * p[1]).collect();
    let mut t1 = t.clone();
    let dt = body.stable_time_step(&nodes, &t).unwrap();
    body.step(&nodes, &mut t1, dt).unwrap();
    let [nr, nz] = [5, 4];
    for k in 1..nz {
        for i in 0..nr {
            // Interior rows, and the axis nodes, which have no face there.
            let a = i + (nr + 1) * k;
            assert!(
                (t1[a] - t[a]).abs() < 1e-9,
                "node {a}: {} -> {}",
                t[a],
                t1[a]
            );
        }
    }
}

/// `M⁻¹ K x` of the insulated body, from one step of a constant-`c_p` body.
fn apply(body: &mut QuadConduction, nodes: &[[f64; 2]], x: &[f64], dt: f64) -> Vec<f64> {
    let mut t: Vec<f64> = x.iter().map(|v| 1000.0 + v).collect();
    body.step(nodes, &mut t, dt).unwrap();
    t.iter()
        .zip(x)
        .map(|(t1, v)| (1000.0 + v - t1) / dt)
        .collect()
}

#[test]
fn stable_step_bounds_the_spectrum_and_the_scheme_grows_beyond_it() {
    let mut rng = Rng(9);
    let (nodes, elements) = distorted(&mut rng, [6, 5]);
    let mut body = QuadConduction::new(&nodes, &elements, peek_constant()).unwrap();
    let n = nodes.len();
    let x0: Vec<f64> = (0..n)
        .map(|a| if (a % 7 + a / 7) % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    let t0: Vec<f64> = x0.iter().map(|v| 350.0 + 50.0 * v).collect();
    let dt = body.stable_time_step(&nodes, &t0).unwrap();
    let mut x = x0.clone();
    let mut lambda = 0.0;
    for _ in 0..400 {
        let y = apply(&mut body, &nodes, &x, dt);
        let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        let xn = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        lambda = norm / xn;
        x = y.iter().map(|v| v / norm).collect();
    }
    let limit = 2.0 / lambda;
    eprintln!(
        "quad stable step {dt:.4e} s, spectral limit 2/λ_max {limit:.4e} s, ratio {:.3}",
        dt / limit
    );
    assert!(dt <= limit * (1.0 + 1e-9), "step beyond the spectral limit");
    assert!(dt > 0.3 * limit, "step needlessly small");
    let run = |step: f64, body: &mut QuadConduction| {
        let mut t = t0.clone();
        for _ in 0..300 {
            body.step(&nodes, &mut t, step).unwrap();
        }
        t.iter().map(|v| (v - 350.0).abs()).fold(0.0, f64::max)
    };
    assert!(run(dt, &mut body) <= 60.0, "bounded at the limit");
    assert!(
        run(1.1 * limit, &mut body) > 1e3,
        "grows beyond the spectral limit"
    );
}

#[test]
fn element_node_transfers_conserve_enthalpy() {
    let mut rng = Rng(3);
    let (nodes, elements) = distorted(&mut rng, [5, 4]);
    let body = QuadConduction::new(&nodes, &elements, peek()).unwrap();
    let te: Vec<f64> = (0..elements.len())
        .map(|_| 300.0 + 300.0 * rng.uniform())
        .collect();
    let c = &body.material().specific_heat;
    let he: f64 = te
        .iter()
        .zip(body.element_masses())
        .map(|(&t, m)| m * c.enthalpy(t))
        .sum();
    let mut tn = vec![0.0; nodes.len()];
    body.nodal_temperatures_into(&te, &mut tn).unwrap();
    let hn = body.total_enthalpy(&tn).unwrap();
    assert!((hn - he).abs() < 1e-13 * he.abs(), "{hn} vs {he}");
    let mut back = vec![0.0; elements.len()];
    body.element_temperatures_into(&tn, &mut back).unwrap();
    let hb: f64 = back
        .iter()
        .zip(body.element_masses())
        .map(|(&t, m)| m * c.enthalpy(t))
        .sum();
    assert!((hb - hn).abs() < 1e-13 * hn.abs());
    // Element heat reaches the nodes in full.
    let q: Vec<f64> = (0..elements.len())
        .map(|e| 1e-9 * (1.0 + e as f64))
        .collect();
    let mut t = tn.clone();
    body.add_element_heat(&mut t, &q).unwrap();
    let gained = body.total_enthalpy(&t).unwrap() - hn;
    let given: f64 = q.iter().sum();
    assert!(
        (gained - given).abs() < 1e-12 * given,
        "{gained} vs {given}"
    );
    // Nodal heat reaches the elements in full, and only those around a heated node.
    let mut qn = vec![0.0; nodes.len()];
    qn[7] = 3e-9;
    qn[0] = 1e-9;
    let mut te2 = te.clone();
    body.add_nodal_heat_to_elements(&mut te2, &qn).unwrap();
    let he2: f64 = te2
        .iter()
        .zip(body.element_masses())
        .map(|(&t, m)| m * c.enthalpy(t))
        .sum();
    let (e_nodes, e_elements) = (
        (gained - given).abs() / given,
        ((he2 - he) - 4e-9).abs() / 4e-9,
    );
    eprintln!(
        "quad transfers: element heat to nodes, relative error {e_nodes:.2e}; nodal heat to elements {e_elements:.2e}"
    );
    assert!(e_elements < 1e-12, "{} vs 4e-9", he2 - he);
    for (e, el) in elements.iter().enumerate() {
        if !el.contains(&7) && !el.contains(&0) {
            assert_eq!(te2[e], te[e]);
        }
    }
}

#[test]
fn step_gives_the_same_bits_on_any_thread_count() {
    let mut rng = Rng(13);
    let (nodes, elements) = distorted(&mut rng, [9, 8]);
    let t0: Vec<f64> = (0..nodes.len())
        .map(|_| 300.0 + 300.0 * rng.uniform())
        .collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut body = QuadConduction::new(&nodes, &elements, peek()).unwrap();
            body.fix_nodes(&[0, 1, 2], 500.0).unwrap();
            let mut t = t0.clone();
            let mut heat = 0.0;
            for _ in 0..20 {
                let dt = body.stable_time_step(&nodes, &t).unwrap();
                heat += body.step(&nodes, &mut t, dt).unwrap().boundary_heat;
            }
            (t, heat)
        })
    };
    let (a, ha) = run(1);
    let (b, hb) = run(3);
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert_eq!(ha.to_bits(), hb.to_bits());
}

#[test]
fn inverted_element_and_bad_nodes_are_reported() {
    let (nodes, mut elements) = rectangle([2, 1], 2e-6, 1e-6);
    elements[1].swap(1, 3);
    assert!(matches!(
        QuadConduction::new(&nodes, &elements, peek()),
        Err(ThermalError::InvertedElement { element: 1, .. })
    ));
    let (mut nodes, elements) = rectangle([2, 1], 2e-6, 1e-6);
    assert!(matches!(
        QuadConduction::new(&nodes, &[[0, 1, 2, 9]], peek()),
        Err(ThermalError::IndexOutOfRange { reference: 9, .. })
    ));
    let mut body = QuadConduction::new(&nodes, &elements, peek()).unwrap();
    let t = vec![300.0; nodes.len()];
    nodes[4][0] = 10e-6;
    assert!(matches!(
        body.stable_time_step(&nodes, &t),
        Err(ThermalError::InvertedElement { .. })
    ));
    nodes[0][0] = -1e-6;
    assert!(matches!(
        QuadConduction::new(&nodes, &elements, peek()),
        Err(ThermalError::InvalidParameter {
            field: "quad node radius",
            ..
        })
    ));
}
