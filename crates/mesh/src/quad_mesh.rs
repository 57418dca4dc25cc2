//! Quadrilateral meshes of the Lagrangian bodies of the axisymmetric model, in the r–z plane.
//!
//! Points are `[r, z]` (m), `r ≥ 0`, the axis of revolution is `r = 0`. The nodes of an element
//! go round it counter-clockwise in the (r, z) plane (r as the abscissa), so its signed area is
//! positive. Volumes are those of the body of revolution (the full 2π): an element of r–z area
//! `A` whose area centroid sits at radius `r̄` is a ring of volume `2π r̄ A` (Pappus).

use std::collections::{BTreeMap, HashMap};

use serde::{Deserialize, Serialize};

use crate::cylinder::{self, INNER_FRACTION};
use crate::error::MeshError;
use crate::sphere::{MAX_ELEMENTS, positive};
use crate::symmetry::Symmetry;

/// A quadrilateral mesh of a body's half-section `r ≥ 0` in the r–z plane.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct QuadMesh {
    /// Node coordinates `[r, z]` (m).
    pub nodes: Vec<[f64; 2]>,
    /// Element connectivity, four node indices each, counter-clockwise in the (r, z) plane.
    pub elements: Vec<[usize; 4]>,
    /// Named node sets: `"axis"` (nodes on `r = 0`), `"surface"` (nodes of the outline) and,
    /// for a rod, `"z0"`, `"z1"` (the end faces) and `"lateral"` (the face `r = R`).
    pub node_sets: BTreeMap<String, Vec<usize>>,
}

/// Signed area of the quad `p` (m²): half the cross product of its diagonals.
#[inline]
pub fn quad_area(p: &[[f64; 2]; 4]) -> f64 {
    0.5 * ((p[2][0] - p[0][0]) * (p[3][1] - p[1][1]) - (p[3][0] - p[1][0]) * (p[2][1] - p[0][1]))
}

/// `∫ r dA` over the quad `p` (m³), exact for its straight sides: the polygon moment
/// `⅙ Σ (r_a + r_{a+1}) (r_a z_{a+1} − r_{a+1} z_a)`. The ring volume is `2π` times it.
#[inline]
pub fn quad_radial_moment(p: &[[f64; 2]; 4]) -> f64 {
    let mut s = 0.0;
    for a in 0..4 {
        let (p0, p1) = (p[a], p[(a + 1) % 4]);
        s += (p0[0] + p1[0]) * (p0[0] * p1[1] - p1[0] * p0[1]);
    }
    s / 6.0
}

/// Smallest corner sine `e1 × e2 / (|e1| |e2|)` of the quad `p` (–): 1 for a rectangle,
/// ≤ 0 for a degenerate or inverted corner (the 2D scaled Jacobian).
#[inline]
pub fn quad_quality(p: &[[f64; 2]; 4]) -> f64 {
    let mut q = f64::INFINITY;
    for a in 0..4 {
        let (next, prev) = (p[(a + 1) % 4], p[(a + 3) % 4]);
        let e1 = [next[0] - p[a][0], next[1] - p[a][1]];
        let e2 = [prev[0] - p[a][0], prev[1] - p[a][1]];
        let cross = e1[0] * e2[1] - e1[1] * e2[0];
        q = q.min(cross / (e1[0].hypot(e1[1]) * e2[0].hypot(e2[1])));
    }
    q
}

impl QuadMesh {
    /// Corner coordinates of element `e`.
    #[inline]
    pub fn element_nodes(&self, e: usize) -> [[f64; 2]; 4] {
        self.elements[e].map(|n| self.nodes[n])
    }

    /// r–z area of each element (m²).
    pub fn element_areas(&self) -> Vec<f64> {
        (0..self.elements.len())
            .map(|e| quad_area(&self.element_nodes(e)))
            .collect()
    }

    /// Ring volume `2π ∫ r dA = 2π r̄ A` of each element (m³).
    pub fn element_volumes(&self) -> Vec<f64> {
        (0..self.elements.len())
            .map(|e| 2.0 * std::f64::consts::PI * quad_radial_moment(&self.element_nodes(e)))
            .collect()
    }

    /// r–z area of the half-section (m²).
    pub fn area(&self) -> f64 {
        self.element_areas().iter().sum()
    }

    /// Volume of the body of revolution (m³).
    pub fn volume(&self) -> f64 {
        self.element_volumes().iter().sum()
    }

    /// Smallest corner sine of each element ([`quad_quality`]).
    pub fn qualities(&self) -> Vec<f64> {
        (0..self.elements.len())
            .map(|e| quad_quality(&self.element_nodes(e)))
            .collect()
    }

    /// Smallest corner sine over the mesh (–): > 0 when no element is degenerate or inverted.
    pub fn quality_min(&self) -> f64 {
        self.qualities().into_iter().fold(f64::INFINITY, f64::min)
    }

    /// Move every node by `dz` (m) along the axis.
    pub fn translate_axial(&mut self, dz: f64) {
        for p in &mut self.nodes {
            p[1] += dz;
        }
    }

    /// Whether node `n` lies on the axis `r = 0`.
    #[inline]
    pub fn on_axis(&self, n: usize) -> bool {
        self.nodes[n][0] == 0.0
    }

    /// The coupling surface: the boundary segments `[a, b]` not lying on the axis, each
    /// oriented so that its outward normal is `(z_b − z_a, r_a − r_b)` (the boundary runs
    /// counter-clockwise, the body on its left), chained head to tail. A body that touches the
    /// axis is followed from the axis node where the outline leaves it (the lowest, for the
    /// half disk and the rod) round to the axis again; a body off the axis from its lowest node.
    pub fn outline(&self) -> Vec<[usize; 2]> {
        let mut count: HashMap<[usize; 2], usize> = HashMap::new();
        for el in &self.elements {
            for a in 0..4 {
                let (p, q) = (el[a], el[(a + 1) % 4]);
                *count.entry([p.min(q), p.max(q)]).or_insert(0) += 1;
            }
        }
        let mut next: BTreeMap<usize, usize> = BTreeMap::new();
        for el in &self.elements {
            for a in 0..4 {
                let (p, q) = (el[a], el[(a + 1) % 4]);
                if count[&[p.min(q), p.max(q)]] == 1 && !(self.on_axis(p) && self.on_axis(q)) {
                    next.insert(p, q);
                }
            }
        }
        let heads: std::collections::BTreeSet<usize> = next.values().copied().collect();
        let lowest = |a: &usize, b: &usize| {
            let (pa, pb) = (self.nodes[*a], self.nodes[*b]);
            pa[1].total_cmp(&pb[1]).then(pa[0].total_cmp(&pb[0]))
        };
        // An open chain starts at a node no segment ends at; a closed one at its lowest node.
        let start = next
            .keys()
            .copied()
            .filter(|n| !heads.contains(n))
            .min_by(lowest)
            .or_else(|| next.keys().copied().min_by(lowest));
        let mut out = Vec::with_capacity(next.len());
        let Some(mut at) = start else {
            return out;
        };
        while let Some(to) = next.remove(&at) {
            out.push([at, to]);
            at = to;
        }
        out
    }

    /// Node positions as VTK points `[r, z, 0]` (r–z mapped to x–y).
    pub fn points_xy(&self) -> Vec<[f64; 3]> {
        self.nodes.iter().map(|p| [p[0], p[1], 0.0]).collect()
    }

    /// Reverse the node order of every element with a negative signed area.
    fn orient_elements(&mut self) {
        for e in 0..self.elements.len() {
            if quad_area(&self.element_nodes(e)) < 0.0 {
                self.elements[e].reverse();
            }
        }
    }

    /// Fill `"axis"` and `"surface"` from the geometry.
    fn add_axis_and_surface_sets(&mut self) {
        let axis: Vec<usize> = (0..self.nodes.len()).filter(|&n| self.on_axis(n)).collect();
        let mut surface: Vec<usize> = self.outline().iter().flatten().copied().collect();
        surface.sort_unstable();
        surface.dedup();
        self.node_sets.insert("axis".into(), axis);
        self.node_sets.insert("surface".into(), surface);
    }
}

fn check_count(count: f64) -> Result<(), MeshError> {
    if count > MAX_ELEMENTS as f64 {
        return Err(MeshError::TooManyCells {
            requested: count.min(u64::MAX as f64) as u64,
            limit: MAX_ELEMENTS,
        });
    }
    Ok(())
}

/// Quadrilateral mesh of the half disk `r² + z² ≤ R², r ≥ 0` (the particle's half-section,
/// centred at the origin), elements of size at most about `element_size` (m).
///
/// It is the meridian section of [`crate::sphere()`] (and the cross-section of
/// [`crate::cylinder()`]) at the same `element_size`: an O-grid ("butterfly") of a bulged inner
/// square of half-width `0.6 R` and four shells joining it to the circle at equiangular
/// nodes, so no element is degenerate at the centre or on the axis (smallest corner sine
/// ≈ 0.79). Node sets `"axis"` and `"surface"` (the arc).
pub fn half_disk(radius: f64, element_size: f64) -> Result<QuadMesh, MeshError> {
    positive("radius", radius)?;
    positive("element_size", element_size)?;
    let a = INNER_FRACTION * radius;
    let n_f = 2.0 * (std::f64::consts::PI * radius / (4.0 * element_size)).ceil();
    let nr_f = ((radius - a) / element_size).ceil().max(1.0);
    check_count(0.5 * (n_f * n_f + 4.0 * n_f * nr_f))?;
    // The half y ≥ 0 of the cross-section, turned so that y becomes r and x becomes z.
    let (points, quads, _) =
        cylinder::cross_section(radius, a, n_f as u32, nr_f as u32, Symmetry::Half);
    let mut mesh = QuadMesh {
        nodes: points.iter().map(|p| [p[1], p[0]]).collect(),
        elements: quads,
        node_sets: BTreeMap::new(),
    };
    mesh.orient_elements();
    mesh.add_axis_and_surface_sets();
    tracing::debug!(
        elements = mesh.elements.len(),
        nodes = mesh.nodes.len(),
        "half-disk mesh"
    );
    Ok(mesh)
}

/// Quadrilateral mesh of a rod's half-section `0 ≤ r ≤ R`, `0 ≤ z ≤ length` (m), the r–z
/// counterpart of [`crate::cylinder()`] at the same `element_size`: its node radii are those of
/// the cylinder's mesh on its symmetry plane (`n/2` equal elements over the inner square's
/// half-width `0.6 R` with `n = 2⌈πR / 4h⌉`, then `⌈0.4 R / h⌉` equal shell layers), and it has
/// the cylinder's `⌈L / h⌉` axial layers. Node sets `"axis"`, `"surface"`, `"z0"`, `"z1"`,
/// `"lateral"`.
pub fn rod_section(radius: f64, length: f64, element_size: f64) -> Result<QuadMesh, MeshError> {
    positive("radius", radius)?;
    positive("length", length)?;
    positive("element_size", element_size)?;
    let a = INNER_FRACTION * radius;
    let n_f = 2.0 * (std::f64::consts::PI * radius / (4.0 * element_size)).ceil();
    let nr_f = ((radius - a) / element_size).ceil().max(1.0);
    let nz_f = (length / element_size).ceil().max(1.0);
    check_count((0.5 * n_f + nr_f) * nz_f)?;
    let (half, nr, nz) = ((n_f / 2.0) as usize, nr_f as usize, nz_f as usize);
    let mut radii: Vec<f64> = (0..=half).map(|i| a * i as f64 / half as f64).collect();
    radii.extend((1..=nr).map(|j| {
        if j == nr {
            radius
        } else {
            a + (radius - a) * j as f64 / nr as f64
        }
    }));
    let ni = radii.len();
    let id = |i: usize, k: usize| k * ni + i;
    let mut nodes = Vec::with_capacity(ni * (nz + 1));
    for k in 0..=nz {
        let z = if k == nz {
            length
        } else {
            length * k as f64 / nz as f64
        };
        nodes.extend(radii.iter().map(|&r| [r, z]));
    }
    let mut elements = Vec::with_capacity((ni - 1) * nz);
    for k in 0..nz {
        for i in 0..ni - 1 {
            elements.push([id(i, k), id(i + 1, k), id(i + 1, k + 1), id(i, k + 1)]);
        }
    }
    let mut mesh = QuadMesh {
        nodes,
        elements,
        node_sets: BTreeMap::new(),
    };
    mesh.node_sets
        .insert("z0".into(), (0..ni).map(|i| id(i, 0)).collect());
    mesh.node_sets
        .insert("z1".into(), (0..ni).map(|i| id(i, nz)).collect());
    mesh.node_sets
        .insert("lateral".into(), (0..=nz).map(|k| id(ni - 1, k)).collect());
    mesh.add_axis_and_surface_sets();
    tracing::debug!(
        elements = mesh.elements.len(),
        nodes = mesh.nodes.len(),
        "rod section mesh"
    );
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// `∮ r n_r ds` over the outline with the normal of [`QuadMesh::outline`]: the r–z area
    /// when the outline and the axis (where `r = 0`) close the section with outward normals.
    fn outline_flux(m: &QuadMesh) -> f64 {
        m.outline()
            .iter()
            .map(|&[a, b]| {
                let (pa, pb) = (m.nodes[a], m.nodes[b]);
                // ∫ r n_r ds over the segment: n_r ds = dz, r linear.
                0.5 * (pa[0] + pb[0]) * (pb[1] - pa[1])
            })
            .sum()
    }

    fn check_outline(m: &QuadMesh) {
        let o = m.outline();
        assert!(!o.is_empty());
        for w in o.windows(2) {
            assert_eq!(w[0][1], w[1][0], "the outline is one chain");
        }
        let (first, last) = (o[0][0], o.last().unwrap()[1]);
        assert!(m.on_axis(first) && m.on_axis(last), "axis to axis");
        assert!(m.nodes[first][1] < m.nodes[last][1], "from the bottom up");
        let flux = outline_flux(m);
        assert!(
            (flux - m.area()).abs() < 1e-12 * m.area(),
            "∮ r n_r ds = {flux} vs area {}",
            m.area()
        );
    }

    #[test]
    fn half_disk_area_and_volume_converge_at_second_order_with_no_bad_element() {
        let r = 1.0;
        let mut previous: Option<(f64, f64, f64)> = None;
        for h in [0.25, 0.125, 0.0625, 0.03125] {
            let m = half_disk(r, h).unwrap();
            let area_err = (m.area() - 0.5 * PI * r * r).abs() / (0.5 * PI * r * r);
            let vol_err = (m.volume() - 4.0 / 3.0 * PI * r.powi(3)).abs() / (4.0 / 3.0 * PI);
            let q = m.quality_min();
            println!(
                "h = {h}: {} elements, area error {area_err:.3e}, volume error {vol_err:.3e}, min corner sine {q:.3}",
                m.elements.len()
            );
            assert!(q > 0.75, "quality {q}");
            assert!(m.element_areas().iter().all(|&a| a > 0.0));
            // A polygon inscribed in the circle: the error is about (π²/6) (h/R)²/4 and
            // falls by four per halving.
            assert!(area_err < 0.5 * h * h && vol_err < 0.5 * h * h);
            // The arc length per outline segment is the size that sets the error.
            let arc = PI * r / m.outline().len() as f64;
            if let Some((hp, ap, vp)) = previous {
                let pa = (ap / area_err).ln() / (hp / arc).ln();
                let pv = (vp / vol_err).ln() / (hp / arc).ln();
                println!("  observed orders: area {pa:.2}, volume {pv:.2}");
                assert!(pa > 1.8 && pv > 1.8, "orders {pa} {pv}");
            }
            previous = Some((arc, area_err, vol_err));
            check_outline(&m);
            let axis = &m.node_sets["axis"];
            assert!(axis.iter().all(|&n| m.nodes[n][0] == 0.0));
            assert!(m.nodes.iter().all(|p| p[0] >= 0.0));
            // Every surface node lies on the circle.
            for &n in &m.node_sets["surface"] {
                let p = m.nodes[n];
                assert!((p[0].hypot(p[1]) - r).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn half_disk_is_the_meridian_section_of_the_sphere_mesh() {
        let (r, h) = (10e-6, 1.3e-6);
        let disk = half_disk(r, h).unwrap();
        let ball = crate::sphere(r, h, Symmetry::Quarter).unwrap();
        // The sphere's nodes on its plane y = 0, x ≥ 0 are the disk's nodes (r = x).
        let mut meridian: Vec<[f64; 2]> = ball
            .nodes
            .iter()
            .filter(|p| p[1] == 0.0)
            .map(|p| [p[0], p[2]])
            .collect();
        let mut nodes = disk.nodes.clone();
        let key = |a: &[f64; 2], b: &[f64; 2]| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1]));
        meridian.sort_by(key);
        nodes.sort_by(key);
        assert_eq!(meridian.len(), nodes.len());
        for (a, b) in meridian.iter().zip(&nodes) {
            assert!((a[0] - b[0]).abs() < 1e-18 && (a[1] - b[1]).abs() < 1e-18);
        }
    }

    #[test]
    fn rod_section_has_the_exact_area_and_volume_and_the_cylinder_radii() {
        let (r, l, h) = (3.8e-3, 25.4e-3, 7.6e-3 / 6.0);
        let m = rod_section(r, l, h).unwrap();
        let area = r * l;
        let volume = PI * r * r * l;
        assert!((m.area() - area).abs() < 1e-12 * area);
        assert!((m.volume() - volume).abs() < 1e-12 * volume);
        assert!(m.quality_min() > 0.999);
        check_outline(&m);
        let cyl = crate::cylinder(r, l, h, Symmetry::Quarter).unwrap();
        let mut radii: Vec<f64> = cyl
            .nodes
            .iter()
            .filter(|p| p[1] == 0.0 && p[2] == 0.0)
            .map(|p| p[0])
            .collect();
        radii.sort_by(f64::total_cmp);
        let mine: Vec<f64> = m.node_sets["z0"].iter().map(|&n| m.nodes[n][0]).collect();
        assert_eq!(radii.len(), mine.len());
        for (a, b) in radii.iter().zip(&mine) {
            assert!((a - b).abs() < 1e-15, "{a} vs {b}");
        }
        let layers = cyl
            .nodes
            .iter()
            .filter(|p| p[0] == 0.0 && p[1] == 0.0)
            .count();
        assert_eq!(layers, m.node_sets["axis"].len());
        assert_eq!(m.node_sets["lateral"].len(), layers);
    }

    #[test]
    fn bad_sizes_are_named() {
        assert_eq!(
            half_disk(1.0, 0.0).unwrap_err(),
            MeshError::NonPositive {
                field: "element_size",
                value: 0.0
            }
        );
        assert!(matches!(
            rod_section(1.0, f64::NAN, 0.1),
            Err(MeshError::NonPositive {
                field: "length",
                ..
            })
        ));
        assert!(matches!(
            half_disk(1.0, 1e-6),
            Err(MeshError::TooManyCells { .. })
        ));
    }
}
