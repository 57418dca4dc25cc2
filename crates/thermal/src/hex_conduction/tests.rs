use super::*;
use crate::test_support::{Rng, copper, erfc, peek, peek_constant};

/// Max nodal error of a bar heated from its fixed end `z = 0`, against erfc.
fn bar_error(nz: usize) -> f64 {
    let (t0, ts, length) = (300.0, 600.0, 20e-6);
    let mat = peek_constant();
    let alpha = mat.diffusivity(t0);
    let h = length / nz as f64;
    let mesh = HexMesh::block([1, 1, nz], [h, h, length]);
    let mut body = HexConduction::new(&mesh, mat).unwrap();
    body.fix_nodes(&mesh.node_sets["z0"], ts).unwrap();
    let mut t = vec![t0; mesh.nodes.len()];
    let t_end = (length / 5.0).powi(2) / (4.0 * alpha);
    let dt_max = 0.4 * body.stable_time_step(&mesh.nodes, &t).unwrap();
    let steps = (t_end / dt_max).ceil() as usize;
    let dt = t_end / steps as f64;
    for _ in 0..steps {
        body.step(&mesh.nodes, &mut t, dt).unwrap();
    }
    mesh.nodes
        .iter()
        .zip(&t)
        .map(|(p, &v)| (v - (t0 + (ts - t0) * erfc(p[2] / (2.0 * (alpha * t_end).sqrt())))).abs())
        .fold(0.0, f64::max)
}

#[test]
fn semi_infinite_bar_matches_erfc_at_second_order() {
    let ns = [20, 40, 80, 160];
    let errs: Vec<f64> = ns.iter().map(|&n| bar_error(n)).collect();
    for w in 0..ns.len() - 1 {
        let order = (errs[w] / errs[w + 1]).log2();
        eprintln!(
            "hex erfc: n {} -> {}: max error {:.3e} -> {:.3e} K, observed order {order:.2}",
            ns[w],
            ns[w + 1],
            errs[w],
            errs[w + 1]
        );
        assert!(order > 1.8, "observed order {order}");
    }
    assert!(errs[3] < 0.05);
}

fn distorted_block(rng: &mut Rng, n: [usize; 3]) -> HexMesh {
    let h = 1e-6;
    let mut mesh = HexMesh::block(n, [n[0] as f64 * h, n[1] as f64 * h, n[2] as f64 * h]);
    for p in &mut mesh.nodes {
        for x in p.iter_mut() {
            *x += 0.2 * h * (rng.uniform() - 0.5);
        }
    }
    mesh
}

#[test]
fn insulated_distorted_body_conserves_enthalpy_with_tabulated_capacity() {
    let mut rng = Rng(3);
    let mesh = distorted_block(&mut rng, [5, 4, 6]);
    let mut body = HexConduction::new(&mesh, peek()).unwrap();
    let mut t: Vec<f64> = (0..mesh.nodes.len())
        .map(|_| 300.0 + 400.0 * rng.uniform())
        .collect();
    let h0 = body.total_enthalpy(&t).unwrap();
    let spread0 =
        t.iter().copied().fold(f64::MIN, f64::max) - t.iter().copied().fold(f64::MAX, f64::min);
    for _ in 0..200 {
        let dt = 0.9 * body.stable_time_step(&mesh.nodes, &t).unwrap();
        body.step(&mesh.nodes, &mut t, dt).unwrap();
    }
    let spread1 =
        t.iter().copied().fold(f64::MIN, f64::max) - t.iter().copied().fold(f64::MAX, f64::min);
    assert!(
        spread1 < 0.5 * spread0,
        "must diffuse: {spread0} -> {spread1}"
    );
    let rel = (body.total_enthalpy(&t).unwrap() - h0).abs() / h0.abs();
    eprintln!("hex insulated body, c_p(T): relative enthalpy change {rel:.2e} after 200 steps");
    assert!(rel < 1e-13, "{rel}");
}

#[test]
fn cube_mesh_stable_step_is_three_rho_c_h2_over_8k() {
    let h = 1e-6;
    let mesh = HexMesh::block([4, 4, 4], [4.0 * h; 3]);
    let mat = copper();
    let mut body = HexConduction::new(&mesh, mat.clone()).unwrap();
    let t = vec![300.0; mesh.nodes.len()];
    let dt = body.stable_time_step(&mesh.nodes, &t).unwrap();
    let expect = 3.0 * mat.density * 383.0 * h * h / (8.0 * mat.conductivity);
    assert!((dt - expect).abs() < 1e-10 * expect, "{dt} vs {expect}");
}

#[test]
fn hourglass_temperature_pattern_diffuses() {
    // Nodal checkerboard: zero gradient at every element centroid, so a one-point
    // conductance would leave it untouched.
    let mesh = HexMesh::block([4, 4, 4], [4e-6; 3]);
    let mut body = HexConduction::new(&mesh, peek_constant()).unwrap();
    let mut t: Vec<f64> = (0..mesh.nodes.len())
        .map(|a| {
            let (i, j, k) = (a % 5, (a / 5) % 5, a / 25);
            if (i + j + k) % 2 == 0 { 310.0 } else { 290.0 }
        })
        .collect();
    let dt = 0.5 * body.stable_time_step(&mesh.nodes, &t).unwrap();
    for _ in 0..50 {
        body.step(&mesh.nodes, &mut t, dt).unwrap();
    }
    let dev = t.iter().map(|v| (v - 300.0).abs()).fold(0.0, f64::max);
    assert!(dev < 1.0, "checkerboard amplitude {dev} K of 10 K left");
}

#[test]
fn linear_field_on_the_sphere_o_grid_has_no_interior_heat_flow() {
    // Patch test: the conductance of any valid trilinear mesh reproduces a uniform flux,
    // so a linear temperature leaves interior nodes in balance.
    let mesh = coldspray_mesh::sphere(10e-6, 2e-6, coldspray_mesh::Symmetry::Full).unwrap();
    let mut body = HexConduction::new(&mesh, copper()).unwrap();
    let t: Vec<f64> = mesh
        .nodes
        .iter()
        .map(|p| 300.0 + 1e6 * (p[0] + 2.0 * p[1] - p[2]))
        .collect();
    let surface: std::collections::HashSet<usize> =
        mesh.node_sets["surface"].iter().copied().collect();
    body.stable_time_step(&mesh.nodes, &t).unwrap();
    let scale = body
        .core
        .node_flux
        .iter()
        .map(|f| f.abs())
        .fold(0.0, f64::max);
    let interior = (0..mesh.nodes.len())
        .filter(|a| !surface.contains(a))
        .map(|a| body.core.node_flux[a].abs())
        .fold(0.0, f64::max);
    assert!(scale > 0.0);
    assert!(
        interior <= 1e-10 * scale,
        "interior imbalance {interior} vs surface {scale}"
    );
}

#[test]
fn element_node_transfers_conserve_enthalpy() {
    let mut rng = Rng(5);
    let mesh = distorted_block(&mut rng, [3, 3, 3]);
    let body = HexConduction::new(&mesh, peek()).unwrap();
    let te: Vec<f64> = (0..mesh.elements.len())
        .map(|_| 300.0 + 350.0 * rng.uniform())
        .collect();
    let he: f64 = body
        .element_masses()
        .iter()
        .zip(&te)
        .map(|(m, &t)| m * body.material().specific_heat.enthalpy(t))
        .sum();
    let mut tn = vec![0.0; mesh.nodes.len()];
    body.nodal_temperatures_into(&te, &mut tn).unwrap();
    let hn = body.total_enthalpy(&tn).unwrap();
    assert!((hn - he).abs() < 1e-13 * he.abs(), "element -> node");
    let mut back = vec![0.0; te.len()];
    body.element_temperatures_into(&tn, &mut back).unwrap();
    let hb: f64 = body
        .element_masses()
        .iter()
        .zip(&back)
        .map(|(m, &t)| m * body.material().specific_heat.enthalpy(t))
        .sum();
    assert!((hb - hn).abs() < 1e-13 * hn.abs(), "node -> element");
    // Element heat lands on the nodes in full.
    let q: Vec<f64> = (0..te.len()).map(|_| 1e-9 * rng.uniform()).collect();
    let mut t2 = tn.clone();
    body.add_element_heat(&mut t2, &q).unwrap();
    let added = body.total_enthalpy(&t2).unwrap() - hn;
    let total: f64 = q.iter().sum();
    assert!((added - total).abs() < 1e-9 * total, "{added} vs {total}");
}

#[test]
fn nodal_heat_reaches_the_elements_in_full_and_in_place() {
    let mut rng = Rng(11);
    let mesh = distorted_block(&mut rng, [3, 3, 3]);
    let body = HexConduction::new(&mesh, peek()).unwrap();
    let c = &body.material().specific_heat;
    let te: Vec<f64> = (0..mesh.elements.len())
        .map(|_| 300.0 + 200.0 * rng.uniform())
        .collect();
    let enthalpy = |t: &[f64]| -> f64 {
        body.element_masses()
            .iter()
            .zip(t)
            .map(|(m, &t)| m * c.enthalpy(t))
            .sum()
    };
    // Heat on one node only: the elements around it warm, all others keep their bits.
    let mut q = vec![0.0; mesh.nodes.len()];
    q[13] = 2e-9;
    let mut t = te.clone();
    body.add_nodal_heat_to_elements(&mut t, &q).unwrap();
    let added = enthalpy(&t) - enthalpy(&te);
    assert!((added - 2e-9).abs() < 1e-9 * 2e-9, "{added}");
    for (e, el) in mesh.elements.iter().enumerate() {
        if el.contains(&13) {
            assert!(t[e] > te[e]);
        } else {
            assert_eq!(t[e].to_bits(), te[e].to_bits());
        }
    }
    // Random heat everywhere (either sign): the total is kept.
    let q: Vec<f64> = (0..mesh.nodes.len())
        .map(|_| 1e-9 * (rng.uniform() - 0.3))
        .collect();
    let mut t = te.clone();
    body.add_nodal_heat_to_elements(&mut t, &q).unwrap();
    let total: f64 = q.iter().sum();
    let added = enthalpy(&t) - enthalpy(&te);
    assert!(
        (added - total).abs() < 1e-9 * total.abs(),
        "{added} vs {total}"
    );
}

#[test]
fn step_gives_the_same_bits_on_any_thread_count() {
    let mut rng = Rng(9);
    let mesh = distorted_block(&mut rng, [6, 5, 4]);
    let t0: Vec<f64> = (0..mesh.nodes.len())
        .map(|_| 300.0 + 100.0 * rng.uniform())
        .collect();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let mut body = HexConduction::new(&mesh, peek()).unwrap();
                body.fix_nodes(&mesh.node_sets["x0"], 350.0).unwrap();
                let mut t = t0.clone();
                let mut q = 0.0;
                for _ in 0..10 {
                    let dt = body.stable_time_step(&mesh.nodes, &t).unwrap();
                    q += body.step(&mesh.nodes, &mut t, dt).unwrap().boundary_heat;
                }
                (t, q)
            })
    };
    let (a, qa) = run(1);
    let (b, qb) = run(3);
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert_eq!(qa.to_bits(), qb.to_bits());
}

#[test]
fn inverted_element_is_reported() {
    let mesh = HexMesh::block([2, 1, 1], [2e-6, 1e-6, 1e-6]);
    let mut body = HexConduction::new(&mesh, copper()).unwrap();
    let mut x = mesh.nodes.clone();
    // Push the far top corner of element 1 through its opposite face.
    let el = mesh.elements[1];
    x[el[6]][0] -= 3e-6;
    let mut t = vec![300.0; x.len()];
    match body.step(&x, &mut t, 1e-12) {
        Err(ThermalError::InvertedElement { element, .. }) => assert_eq!(element, 1),
        other => panic!("expected an inverted element, got {other:?}"),
    }
}
