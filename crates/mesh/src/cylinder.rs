//! Hexahedral mesh of a circular cylinder (a rod) with an O-grid ("butterfly") core: the
//! cross-section is a square of half-width `a = INNER_FRACTION · R` meshed uniformly and bulged
//! towards a circle (as the sphere's inner block, `sphere::bulge`), wrapped by four
//! shell blocks joining each side to the circle at equiangular nodes, extruded along z. The
//! worst corner is where two shell blocks meet a square corner (minimum scaled Jacobian ≈ 0.79).

use std::collections::HashMap;

use crate::error::MeshError;
use crate::hex_mesh::HexMesh;
use crate::restrict::restrict;
use crate::sphere::{MAX_ELEMENTS, bulge, keeps, natural, positive};
pub use crate::symmetry::Symmetry;

/// Half-width of the inner square of the cross-section as a fraction of the radius.
pub const INNER_FRACTION: f64 = 0.6;

/// Hexahedral mesh of the cylinder `x² + y² ≤ R²`, `0 ≤ z ≤ length` (m), with elements of edge
/// length at most about `element_size` (m), cut to `symmetry`.
///
/// The square side carries `n = 2⌈πR / 4h⌉` elements (outer arc `πR / 2n ≤ h`, `n` even), each
/// shell `⌈(R − a) / h⌉` radial layers, and the axis `⌈L / h⌉` layers. Node sets: `"x0"`, `"y0"`
/// (symmetry planes that are present), `"z0"`, `"z1"` (the end faces), `"lateral"` (the curved
/// face) and `"surface"` (every node of the outer, non-symmetry boundary: lateral face and ends).
pub fn cylinder(
    radius: f64,
    length: f64,
    element_size: f64,
    symmetry: Symmetry,
) -> Result<HexMesh, MeshError> {
    symmetry.three_dimensional("the cylinder mesh")?;
    positive("radius", radius)?;
    positive("length", length)?;
    positive("element_size", element_size)?;
    let a = INNER_FRACTION * radius;
    let n_f = 2.0 * (std::f64::consts::PI * radius / (4.0 * element_size)).ceil();
    let nr_f = ((radius - a) / element_size).ceil().max(1.0);
    let nz_f = (length / element_size).ceil().max(1.0);
    let count = (n_f * n_f + 4.0 * n_f * nr_f) * nz_f;
    if count > MAX_ELEMENTS as f64 {
        return Err(MeshError::TooManyCells {
            requested: count.min(u64::MAX as f64) as u64,
            limit: MAX_ELEMENTS,
        });
    }
    let (n, nr, nz) = (n_f as u32, nr_f as u32, nz_f as usize);
    let (section, quads, rim) = cross_section(radius, a, n, nr, symmetry);
    let np = section.len();
    let mut nodes = Vec::with_capacity(np * (nz + 1));
    for k in 0..=nz {
        // The last layer is set to `length` exactly.
        let z = if k == nz {
            length
        } else {
            length * k as f64 / nz as f64
        };
        nodes.extend(section.iter().map(|p| [p[0], p[1], z]));
    }
    let mut elements = Vec::with_capacity(quads.len() * nz);
    for k in 0..nz {
        let (lo, hi) = (k * np, (k + 1) * np);
        for q in &quads {
            elements.push([
                q[0] + lo,
                q[1] + lo,
                q[2] + lo,
                q[3] + lo,
                q[0] + hi,
                q[1] + hi,
                q[2] + hi,
                q[3] + hi,
            ]);
        }
    }
    let mut node_sets = std::collections::BTreeMap::new();
    node_sets.insert("z0".to_string(), (0..np).collect());
    node_sets.insert("z1".to_string(), (nz * np..(nz + 1) * np).collect());
    node_sets.insert(
        "lateral".to_string(),
        (0..=nz)
            .flat_map(|k| rim.iter().map(move |&p| p + k * np))
            .collect(),
    );
    let mut full = HexMesh {
        nodes,
        elements,
        node_sets,
    };
    full.orient_elements();
    let mesh = restrict(full, symmetry);
    tracing::debug!(
        elements = mesh.elements.len(),
        nodes = mesh.nodes.len(),
        n,
        nr,
        nz,
        "cylinder mesh"
    );
    Ok(mesh)
}

/// The disc cross-section (only the quads `symmetry` keeps): points `(x, y)`, quads (node indices) and the indices of the
/// points on the circle. Square nodes are keyed `(i, j, 0)`, shell nodes `(i, j, r)` with
/// `(i, j)` on the square's boundary and `r = 1..=nr`.
pub(crate) fn cross_section(
    radius: f64,
    a: f64,
    n: u32,
    nr: u32,
    symmetry: Symmetry,
) -> (Vec<[f64; 2]>, Vec<[usize; 4]>, Vec<usize>) {
    let quarter_pi = std::f64::consts::FRAC_PI_4;
    let position = |key: [u32; 3]| -> [f64; 2] {
        let xi = [natural(key[0], n), natural(key[1], n)];
        let inner = bulge(xi, a);
        if key[2] == 0 {
            return inner;
        }
        let g = xi.map(|s| (quarter_pi * s).tan());
        let len = (g[0] * g[0] + g[1] * g[1]).sqrt();
        let t = key[2] as f64 / nr as f64;
        [0, 1].map(|d| (1.0 - t) * inner[d] + t * radius * g[d] / len + 0.0)
    };
    let mut ids: HashMap<[u32; 3], usize> = HashMap::new();
    let mut points = Vec::new();
    let mut id = |key: [u32; 3]| -> usize {
        *ids.entry(key).or_insert_with(|| {
            points.push(position(key));
            points.len() - 1
        })
    };
    const LOCAL: [[u32; 2]; 4] = [[0, 0], [1, 0], [1, 1], [0, 1]];
    let mut quads = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let keys = LOCAL.map(|l| [i + l[0], j + l[1], 0]);
            if keeps(&keys, n, symmetry) {
                quads.push(keys.map(&mut id));
            }
        }
    }
    for m in 0..2usize {
        for side in [0, n] {
            for r in 0..nr {
                for p in 0..n {
                    let keys = LOCAL.map(|l| {
                        let mut key = [0u32; 3];
                        key[m] = side;
                        key[1 - m] = p + l[0];
                        key[2] = r + l[1];
                        key
                    });
                    if keeps(&keys, n, symmetry) {
                        quads.push(keys.map(&mut id));
                    }
                }
            }
        }
    }
    let mut rim: Vec<usize> = ids
        .iter()
        .filter(|(k, _)| k[2] == nr)
        .map(|(_, &v)| v)
        .collect();
    rim.sort_unstable();
    (points, quads, rim)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::{flux_volume, observed_order, quad_normal};
    use std::f64::consts::PI;

    const ALL: [Symmetry; 3] = [Symmetry::Quarter, Symmetry::Half, Symmetry::Full];

    #[test]
    fn volume_and_lateral_area_converge_at_second_order() {
        let (r, l) = (1.0, 2.5);
        let (exact_v, exact_a) = (PI * r * r * l, 2.0 * PI * r * l);
        let mut rows = Vec::new();
        for h in [0.25, 0.125, 0.0625] {
            let m = cylinder(r, l, h, Symmetry::Quarter).unwrap();
            let n = 2.0 * (PI * r / (4.0 * h)).ceil();
            let lateral: Vec<[usize; 4]> = m
                .outer_surface(Symmetry::Quarter)
                .into_iter()
                .filter(|q| {
                    let z = |c: f64| q.iter().all(|&i| m.nodes[i][2] == c);
                    !z(0.0) && !z(l)
                })
                .collect();
            let v = 4.0 * m.volume();
            let a = 4.0 * m.surface_area(&lateral);
            rows.push((
                1.0 / n,
                (v - exact_v).abs() / exact_v,
                (a - exact_a).abs() / exact_a,
            ));
        }
        for w in rows.windows(2) {
            let pv = observed_order(w[0].0, w[0].1, w[1].0, w[1].1);
            let pa = observed_order(w[0].0, w[0].2, w[1].0, w[1].2);
            println!(
                "cylinder: 1/n {:.4} -> {:.4}: volume error {:.3e} -> {:.3e} (order {pv:.3}), lateral area error {:.3e} -> {:.3e} (order {pa:.3})",
                w[0].0, w[1].0, w[0].1, w[1].1, w[0].2, w[1].2
            );
            assert!((1.8..2.3).contains(&pv), "volume order {pv}");
            assert!((1.8..2.3).contains(&pa), "area order {pa}");
        }
    }

    #[test]
    fn every_element_is_valid_with_scaled_jacobian_above_0_3() {
        let mut worst = f64::INFINITY;
        for h in [3.0, 1.0, 0.6, 0.35, 0.2, 0.1] {
            for s in ALL {
                let m = cylinder(1.0, 4.0, h, s).unwrap();
                assert!(m.element_volumes().iter().all(|&v| v > 0.0));
                let sj = m.scaled_jacobian_min();
                assert!(sj >= 0.3, "h/R {h} {s:?}: min scaled Jacobian {sj}");
                worst = worst.min(sj);
            }
        }
        println!("cylinder min scaled Jacobian over R/h from 0.33 to 10: {worst:.4}");
    }

    #[test]
    fn elements_are_neither_thin_nor_oversized() {
        for rh in [2.5, 5.0, 12.0, 25.0] {
            let h = 1.0 / rh;
            let m = cylinder(1.0, 1.0, h, Symmetry::Quarter).unwrap();
            let (l, _, emax) = crate::test_util::lengths(&m);
            println!(
                "cylinder R/h {rh}: min V/A_max {:.3} h, max edge {:.3} h, min scaled Jacobian {:.3}",
                l / h,
                emax / h,
                m.scaled_jacobian_min()
            );
            assert!(l >= 0.4 * h && emax <= 1.01 * h);
        }
    }

    #[test]
    fn quarter_half_and_full_agree_and_sets_are_right() {
        let (r, l) = (3.2e-3, 25.4e-3);
        let f = cylinder(r, l, 0.8e-3, Symmetry::Full).unwrap();
        let vf = f.volume();
        for s in ALL {
            let m = cylinder(r, l, 0.8e-3, s).unwrap();
            assert_eq!(
                m.elements.len() as f64,
                f.elements.len() as f64 * s.fraction()
            );
            assert!((m.volume() - s.fraction() * vf).abs() < 1e-12 * vf);
            let sets = &m.node_sets;
            assert!(sets["z0"].iter().all(|&n| m.nodes[n][2] == 0.0));
            assert!(sets["z1"].iter().all(|&n| m.nodes[n][2] == l));
            assert_eq!(sets["z0"].len(), sets["z1"].len());
            assert_eq!(sets.contains_key("x0"), s.has_x0());
            assert_eq!(sets.contains_key("y0"), s.has_y0());
            for &n in &sets["lateral"] {
                let p = m.nodes[n];
                assert!(((p[0] * p[0] + p[1] * p[1]).sqrt() - r).abs() < 1e-12 * r);
            }
            let surface = &sets["surface"];
            for &n in &sets["lateral"] {
                assert!(surface.binary_search(&n).is_ok());
            }
            for &n in &sets["z0"] {
                assert!(surface.binary_search(&n).is_ok());
            }
            for q in m.outer_surface(s) {
                let c = q.iter().fold([0.0; 3], |acc, &n| {
                    [0, 1, 2].map(|d| acc[d] + m.nodes[n][d] / 4.0)
                });
                let nrm = quad_normal(&m, &q);
                let out = c[0] * nrm[0] + c[1] * nrm[1] + (c[2] - 0.5 * l) * nrm[2];
                assert!(out > 0.0);
            }
            let v = m.volume();
            assert!((flux_volume(&m, &m.boundary_quads()) - v).abs() < 1e-12 * v);
        }
    }

    #[test]
    fn bad_requests_are_errors() {
        assert!(matches!(
            cylinder(1.0, -2.0, 0.1, Symmetry::Full),
            Err(MeshError::NonPositive {
                field: "length",
                ..
            })
        ));
        assert!(matches!(
            cylinder(0.0, 2.0, 0.1, Symmetry::Full),
            Err(MeshError::NonPositive {
                field: "radius",
                ..
            })
        ));
        assert!(matches!(
            cylinder(1.0, 2.0, f64::NAN, Symmetry::Full),
            Err(MeshError::NonPositive {
                field: "element_size",
                ..
            })
        ));
        assert!(matches!(
            cylinder(1.0, 1000.0, 1e-3, Symmetry::Full),
            Err(MeshError::TooManyCells { .. })
        ));
    }
}
