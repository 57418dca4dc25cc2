//! Hexahedral mesh of a ball with an O-grid ("butterfly") core: an inner block, a cube of
//! half-width `a = INNER_FRACTION · R` meshed uniformly and bulged towards a sphere (`bulge`),
//! wrapped by six shell blocks that join each block face to the sphere along straight radial
//! lines. Outer nodes follow the equiangular gnomonic cube-to-sphere map (Ronchi, Iacono &
//! Paolucci, "The cubed sphere", J. Comput. Phys. 124 (1996) 93–114), so no element is
//! degenerate: the worst corner is where three shell blocks meet a block corner (minimum
//! scaled Jacobian ≈ 0.75, smallest `V / A_max` ≈ 0.4 h for R/h ≥ 2.5).

use std::collections::HashMap;

use crate::error::MeshError;
use crate::hex_mesh::HexMesh;
use crate::restrict::restrict;
pub use crate::symmetry::Symmetry;

/// Half-width of the inner cube as a fraction of the radius.
pub const INNER_FRACTION: f64 = 0.6;

/// How far the inner block's nested cube surfaces are pulled towards spheres, in [0, 1]
/// (0: flat cube, 1: sphere; see `bulge`).
pub const INNER_BULGE: f64 = 0.6;

/// Largest number of elements a full (uncut) particle or rod mesh may hold: about 2 GB of
/// connectivity and coordinates.
pub const MAX_ELEMENTS: u64 = 20_000_000;

/// Hexahedral mesh of the ball of radius `radius` (m) centred at the origin, with elements of
/// edge length at most about `element_size` (m), cut to `symmetry`.
///
/// The cube face carries `n = 2⌈πR / 4h⌉` elements per edge (so that the outer arc per
/// element, `πR / 2n`, is at most `h`, and `n` is even so the symmetry planes are mesh planes);
/// each shell has `⌈(R − a) / h⌉` radial layers. Node sets: `"x0"`, `"y0"` (symmetry planes
/// that are present) and `"surface"` (nodes of the spherical surface).
pub fn sphere(radius: f64, element_size: f64, symmetry: Symmetry) -> Result<HexMesh, MeshError> {
    symmetry.three_dimensional("the sphere mesh")?;
    positive("radius", radius)?;
    positive("element_size", element_size)?;
    let a = INNER_FRACTION * radius;
    let n_f = 2.0 * (std::f64::consts::PI * radius / (4.0 * element_size)).ceil();
    let nr_f = ((radius - a) / element_size).ceil().max(1.0);
    let count = n_f * n_f * n_f + 6.0 * n_f * n_f * nr_f;
    if count > MAX_ELEMENTS as f64 {
        return Err(MeshError::TooManyCells {
            requested: count.min(u64::MAX as f64) as u64,
            limit: MAX_ELEMENTS,
        });
    }
    let n = n_f as u32;
    let nr = nr_f as u32;
    let full = ball(radius, a, n, nr, symmetry);
    let mesh = restrict(full, symmetry);
    tracing::debug!(
        elements = mesh.elements.len(),
        nodes = mesh.nodes.len(),
        n,
        nr,
        "sphere mesh"
    );
    Ok(mesh)
}

pub(crate) fn positive(field: &'static str, value: f64) -> Result<(), MeshError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(MeshError::NonPositive { field, value })
    }
}

/// Natural coordinate `(2i − n) / n ∈ [−1, 1]`; exactly 0 at `i = n / 2`.
#[inline]
pub(crate) fn natural(i: u32, n: u32) -> f64 {
    (2.0 * i as f64 - n as f64) / n as f64
}

/// Inner-block node for natural coordinates `xi ∈ [−1, 1]ᴰ`: the uniform cube point `q = a ξ`
/// moved radially to the distance `(1 − β)|q| + β a |ξ|∞` (β = [`INNER_BULGE`]), so that each
/// nested cube surface `|ξ|∞ = s` bulges towards the sphere of radius `a s`. Face centres stay
/// put and corners move in from `a√D` to `a ((1 − β)√D + β)`, which thickens the shell layers at
/// the cube corners and opens the 90° block corners towards 120°. Exact 0 where `ξ` has 0 entries.
pub(crate) fn bulge<const D: usize>(xi: [f64; D], a: f64) -> [f64; D] {
    let q = xi.map(|s| a * s);
    let s = xi.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let d = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if d == 0.0 {
        return [0.0; D];
    }
    let t = (1.0 - INNER_BULGE) * d + INNER_BULGE * a * s;
    q.map(|v| v * (t / d) + 0.0)
}

/// Whether an element with corner keys `keys` (first two entries the x and y indices on the
/// `n`-cell natural grid) lies in the part `symmetry` keeps. Every map used here preserves the
/// sign of each coordinate, so the sign of the natural centroid is that of the element's.
pub(crate) fn keeps<const K: usize, const C: usize>(
    keys: &[[u32; K]; C],
    n: u32,
    symmetry: Symmetry,
) -> bool {
    let c = |d: usize| keys.iter().map(|k| 2 * k[d] as i64 - n as i64).sum::<i64>() as f64;
    symmetry.keeps([c(0), c(1), 0.0])
}

/// The ball (only the elements `symmetry` keeps): inner-block nodes keyed `(i, j, k, 0)`, shell
/// nodes `(i, j, k, r)` with `(i, j, k)` on the cube surface and `r = 1..=nr` the radial layer.
fn ball(radius: f64, a: f64, n: u32, nr: u32, symmetry: Symmetry) -> HexMesh {
    let quarter_pi = std::f64::consts::FRAC_PI_4;
    let position = |key: [u32; 4]| -> [f64; 3] {
        let xi = [natural(key[0], n), natural(key[1], n), natural(key[2], n)];
        let inner = bulge(xi, a);
        if key[3] == 0 {
            return inner;
        }
        let g = xi.map(|s| (quarter_pi * s).tan());
        let len = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        let t = key[3] as f64 / nr as f64;
        let mut p = [0.0; 3];
        for d in 0..3 {
            p[d] = (1.0 - t) * inner[d] + t * radius * g[d] / len + 0.0;
        }
        p
    };
    let (nu, nru) = (n as usize, nr as usize);
    let n_elem = ((nu * nu * nu + 6 * nu * nu * nru) as f64 * symmetry.fraction()) as usize + 1;
    let mut ids: HashMap<[u32; 4], usize> = HashMap::with_capacity(n_elem + 6 * nu * nu);
    let mut nodes: Vec<[f64; 3]> = Vec::with_capacity(n_elem + 6 * nu * nu);
    let mut id = |key: [u32; 4]| -> usize {
        *ids.entry(key).or_insert_with(|| {
            nodes.push(position(key));
            nodes.len() - 1
        })
    };
    const LOCAL: [[u32; 3]; 8] = [
        [0, 0, 0],
        [1, 0, 0],
        [1, 1, 0],
        [0, 1, 0],
        [0, 0, 1],
        [1, 0, 1],
        [1, 1, 1],
        [0, 1, 1],
    ];
    let mut elements = Vec::with_capacity(n_elem);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let keys = LOCAL.map(|l| [i + l[0], j + l[1], k + l[2], 0]);
                if keeps(&keys, n, symmetry) {
                    elements.push(keys.map(&mut id));
                }
            }
        }
    }
    for m in 0..3usize {
        for side in [0, n] {
            for r in 0..nr {
                for q in 0..n {
                    for p in 0..n {
                        let keys = LOCAL.map(|l| {
                            let mut key = [0u32; 4];
                            key[m] = side;
                            key[(m + 1) % 3] = p + l[0];
                            key[(m + 2) % 3] = q + l[1];
                            key[3] = r + l[2];
                            key
                        });
                        if keeps(&keys, n, symmetry) {
                            elements.push(keys.map(&mut id));
                        }
                    }
                }
            }
        }
    }
    let mut mesh = HexMesh {
        nodes,
        elements,
        node_sets: Default::default(),
    };
    mesh.orient_elements();
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::{flux_volume, observed_order};
    use std::f64::consts::PI;

    const ALL: [Symmetry; 3] = [Symmetry::Quarter, Symmetry::Half, Symmetry::Full];

    #[test]
    fn volume_and_area_converge_at_second_order() {
        let r = 1.0;
        let (exact_v, exact_a) = (4.0 / 3.0 * PI * r * r * r, 4.0 * PI * r * r);
        let mut rows = Vec::new();
        for h in [0.25, 0.125, 0.0625] {
            let m = sphere(r, h, Symmetry::Quarter).unwrap();
            let n = 2.0 * (PI * r / (4.0 * h)).ceil();
            let v = 4.0 * m.volume();
            let a = 4.0 * m.surface_area(&m.outer_surface(Symmetry::Quarter));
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
                "sphere: 1/n {:.4} -> {:.4}: volume error {:.3e} -> {:.3e} (order {pv:.3}), area error {:.3e} -> {:.3e} (order {pa:.3})",
                w[0].0, w[1].0, w[0].1, w[1].1, w[0].2, w[1].2
            );
            assert!((1.8..2.3).contains(&pv), "volume order {pv}");
            assert!((1.8..2.3).contains(&pa), "area order {pa}");
        }
        assert!(rows[2].1 < 3e-3 && rows[2].2 < 2e-3);
    }

    #[test]
    fn every_element_is_valid_with_scaled_jacobian_above_0_3() {
        let mut worst = f64::INFINITY;
        for h in [3.0, 1.0, 0.6, 0.35, 0.2, 0.13, 0.08] {
            for s in ALL {
                let m = sphere(2.0, 2.0 * h, s).unwrap();
                assert!(m.element_volumes().iter().all(|&v| v > 0.0));
                let sj = m.scaled_jacobian_min();
                assert!(sj >= 0.3, "h/R {h} {s:?}: min scaled Jacobian {sj}");
                worst = worst.min(sj);
            }
        }
        println!("sphere min scaled Jacobian over R/h from 0.33 to 12.5: {worst:.4}");
    }

    #[test]
    fn elements_are_neither_thin_nor_oversized() {
        // The explicit stable step scales with the smallest V / A_max; the bulged block keeps
        // it near 0.4 h (a flat cube of half-width R/2 gave 0.18 h at R/h = 25).
        for rh in [2.5, 5.0, 12.0, 25.0] {
            let h = 1.0 / rh;
            let m = sphere(1.0, h, Symmetry::Quarter).unwrap();
            let (l, _, emax) = crate::test_util::lengths(&m);
            println!(
                "sphere R/h {rh}: min V/A_max {:.3} h, max edge {:.3} h, min scaled Jacobian {:.3}",
                l / h,
                emax / h,
                m.scaled_jacobian_min()
            );
            assert!(l >= 0.35 * h, "R/h {rh}: V/A_max {l}");
            assert!(emax <= 1.01 * h, "R/h {rh}: edge {emax}");
        }
    }

    #[test]
    fn quarter_half_and_full_agree() {
        let (q, h, f) = (
            sphere(1.5, 0.2, Symmetry::Quarter).unwrap(),
            sphere(1.5, 0.2, Symmetry::Half).unwrap(),
            sphere(1.5, 0.2, Symmetry::Full).unwrap(),
        );
        assert_eq!(f.elements.len(), 4 * q.elements.len());
        assert_eq!(f.elements.len(), 2 * h.elements.len());
        let vf = f.volume();
        assert!((vf - 4.0 * q.volume()).abs() < 1e-12 * vf);
        assert!((vf - 2.0 * h.volume()).abs() < 1e-12 * vf);
        let af = f.surface_area(&f.outer_surface(Symmetry::Full));
        let aq = q.surface_area(&q.outer_surface(Symmetry::Quarter));
        let ah = h.surface_area(&h.outer_surface(Symmetry::Half));
        assert!((af - 4.0 * aq).abs() < 1e-12 * af);
        assert!((af - 2.0 * ah).abs() < 1e-12 * af);
        assert!((q.scaled_jacobian_min() - f.scaled_jacobian_min()).abs() < 1e-12);
    }

    #[test]
    fn node_sets_and_surfaces_are_where_they_belong() {
        let r = 1.0e-5;
        for s in ALL {
            let m = sphere(r, 2.0e-6, s).unwrap();
            assert_eq!(m.node_sets.contains_key("x0"), s.has_x0());
            assert_eq!(m.node_sets.contains_key("y0"), s.has_y0());
            for (name, d) in [("x0", 0), ("y0", 1)] {
                if let Some(set) = m.node_sets.get(name) {
                    assert!(!set.is_empty());
                    assert!(set.iter().all(|&n| m.nodes[n][d] == 0.0));
                    let on_plane = m.nodes.iter().filter(|p| p[d] == 0.0).count();
                    assert_eq!(on_plane, set.len());
                }
            }
            assert!(
                m.nodes
                    .iter()
                    .all(|p| s.keeps([p[0] + 1e-30, p[1] + 1e-30, 0.0]))
            );
            let surface = &m.node_sets["surface"];
            for &n in surface {
                let p = m.nodes[n];
                let rad = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                assert!((rad - r).abs() < 1e-12 * r);
            }
            let on_sphere = m
                .nodes
                .iter()
                .filter(|p| {
                    ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - r).abs() < 1e-12 * r
                })
                .count();
            assert_eq!(on_sphere, surface.len());
            // Outer faces point away from the centre; the closed boundary encloses the volume.
            for q in m.outer_surface(s) {
                let c = q.iter().fold([0.0; 3], |acc, &n| {
                    [0, 1, 2].map(|d| acc[d] + m.nodes[n][d])
                });
                let nrm = crate::test_util::quad_normal(&m, &q);
                assert!(c[0] * nrm[0] + c[1] * nrm[1] + c[2] * nrm[2] > 0.0);
            }
            let v = m.volume();
            assert!((flux_volume(&m, &m.boundary_quads()) - v).abs() < 1e-12 * v);
        }
    }

    #[test]
    fn bad_requests_are_errors() {
        assert_eq!(
            sphere(-1.0, 0.1, Symmetry::Full),
            Err(MeshError::NonPositive {
                field: "radius",
                value: -1.0
            })
        );
        assert!(matches!(
            sphere(1.0, 0.0, Symmetry::Full),
            Err(MeshError::NonPositive {
                field: "element_size",
                ..
            })
        ));
        assert!(matches!(
            sphere(f64::NAN, 0.1, Symmetry::Full),
            Err(MeshError::NonPositive {
                field: "radius",
                ..
            })
        ));
        assert!(matches!(
            sphere(1.0, f64::INFINITY, Symmetry::Full),
            Err(MeshError::NonPositive {
                field: "element_size",
                ..
            })
        ));
        match sphere(1.0, 1e-4, Symmetry::Quarter) {
            Err(MeshError::TooManyCells { requested, limit }) => {
                assert!(requested > limit && limit == MAX_ELEMENTS)
            }
            other => panic!("expected TooManyCells, got {other:?}"),
        }
        assert!(matches!(
            sphere(1.0, 1e-300, Symmetry::Quarter),
            Err(MeshError::TooManyCells { .. })
        ));
    }

    #[test]
    fn symmetry_serialises_in_lowercase() {
        assert_eq!(
            serde_json::to_string(&Symmetry::Quarter).unwrap(),
            "\"quarter\""
        );
        assert_eq!(
            serde_json::from_str::<Symmetry>("\"half\"").unwrap(),
            Symmetry::Half
        );
        assert_eq!(
            serde_json::from_str::<Symmetry>("\"full\"").unwrap(),
            Symmetry::Full
        );
        assert!(serde_json::from_str::<Symmetry>("\"Quarter\"").is_err());
    }
}
