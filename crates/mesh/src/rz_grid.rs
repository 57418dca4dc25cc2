//! Fixed rectilinear grid of the axisymmetric r–z model: node coordinates along the radius `r`
//! (from the axis, `r[0] = 0`) and along the axis `z`.
//!
//! Indexing: cell `(i, k)` is `i + nr k`; node `(i, k)` is `i + (nr + 1) k`; node `(i, k)` is the
//! lower corner (smaller `r`, smaller `z`) of cell `(i, k)`.
//!
//! Volumes and areas are those of the full body of revolution (the whole 2π about the axis):
//! the ring of cell `(i, k)` has volume `π (r_{i+1}² − r_i²) Δz_k`, its radial face at `r_i` the
//! area `2π r_i Δz_k`, its axial face the area `π (r_{i+1}² − r_i²)`. A mass or an energy on this
//! grid is that of the whole body, not of a radian of it.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

/// An r–z grid given by its node coordinates along `r` (from 0) and `z` (m), strictly increasing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RzGrid {
    /// Node radii (m); `r[0] = 0` is the axis.
    pub r: Vec<f64>,
    /// Node coordinates along the axis (m).
    pub z: Vec<f64>,
}

impl RzGrid {
    /// A uniform grid of `n = [nr, nz]` cells spanning `0 ≤ r ≤ r_max`, `z_min ≤ z ≤ z_max`.
    pub fn uniform(n: [usize; 2], r_max: f64, z: [f64; 2]) -> RzGrid {
        let line = |n: usize, a: f64, b: f64| -> Vec<f64> {
            (0..=n).map(|i| a + (b - a) * i as f64 / n as f64).collect()
        };
        RzGrid {
            r: line(n[0], 0.0, r_max),
            z: line(n[1], z[0], z[1]),
        }
    }

    /// Node coordinates of axis `d` (0 = r, 1 = z).
    #[inline]
    pub fn axis(&self, d: usize) -> &[f64] {
        if d == 0 { &self.r } else { &self.z }
    }

    /// Cells per axis `[nr, nz]`.
    #[inline]
    pub fn cells(&self) -> [usize; 2] {
        [self.r.len() - 1, self.z.len() - 1]
    }

    /// Nodes per axis `[nr + 1, nz + 1]`.
    #[inline]
    pub fn nodes(&self) -> [usize; 2] {
        [self.r.len(), self.z.len()]
    }

    /// Number of cells.
    #[inline]
    pub fn cell_count(&self) -> usize {
        let [a, b] = self.cells();
        a * b
    }

    /// Number of nodes.
    #[inline]
    pub fn node_count(&self) -> usize {
        let [a, b] = self.nodes();
        a * b
    }

    /// Linear index of cell `(i, k)`.
    #[inline]
    pub fn cell_index(&self, i: usize, k: usize) -> usize {
        i + (self.r.len() - 1) * k
    }

    /// Linear index of node `(i, k)`.
    #[inline]
    pub fn node_index(&self, i: usize, k: usize) -> usize {
        i + self.r.len() * k
    }

    /// Width of cell `i` along axis `d` (m).
    #[inline]
    pub fn spacing(&self, d: usize, i: usize) -> f64 {
        let a = self.axis(d);
        a[i + 1] - a[i]
    }

    /// Centre of cell `(i, k)` in the r–z plane (m): the mid-point, not the centroid of the ring.
    #[inline]
    pub fn cell_center(&self, i: usize, k: usize) -> [f64; 2] {
        [
            0.5 * (self.r[i] + self.r[i + 1]),
            0.5 * (self.z[k] + self.z[k + 1]),
        ]
    }

    /// Area of cell `(i, k)` in the r–z plane (m²).
    #[inline]
    pub fn cell_area(&self, i: usize, k: usize) -> f64 {
        self.spacing(0, i) * self.spacing(1, k)
    }

    /// Volume of the ring of cell `(i, k)`, `π (r_{i+1}² − r_i²) Δz` (m³).
    #[inline]
    pub fn cell_volume(&self, i: usize, k: usize) -> f64 {
        self.axial_face_area(i) * self.spacing(1, k)
    }

    /// Area of the cylindrical face at node radius `r_i` of a cell of row `k`, `2π r_i Δz_k` (m²);
    /// zero on the axis.
    #[inline]
    pub fn radial_face_area(&self, i: usize, k: usize) -> f64 {
        2.0 * PI * self.r[i] * self.spacing(1, k)
    }

    /// Area of the annular face of a cell of column `i` normal to the axis,
    /// `π (r_{i+1}² − r_i²)` (m²).
    #[inline]
    pub fn axial_face_area(&self, i: usize) -> f64 {
        PI * (self.r[i + 1] * self.r[i + 1] - self.r[i] * self.r[i])
    }

    /// Radius of the centroid of the ring section of column `i`,
    /// `(2/3)(r_{i+1}³ − r_i³)/(r_{i+1}² − r_i²)` (m): where the ring's volume sits.
    #[inline]
    pub fn centroid_radius(&self, i: usize) -> f64 {
        let (a, b) = (self.r[i], self.r[i + 1]);
        2.0 / 3.0 * (b * b * b - a * a * a) / (b * b - a * a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GridSpec;

    #[test]
    fn ring_volumes_sum_to_the_cylinder() {
        let g = RzGrid::uniform([7, 5], 3.0, [-1.0, 1.5]);
        let [nr, nz] = g.cells();
        let total: f64 = (0..nz)
            .flat_map(|k| (0..nr).map(move |i| (i, k)))
            .map(|(i, k)| g.cell_volume(i, k))
            .sum();
        let exact = PI * 9.0 * 2.5;
        assert!((total - exact).abs() < 1e-12 * exact, "{total} vs {exact}");
        // The divergence theorem on one ring: the flux of the field r e_r (divergence 2) out of
        // its faces is twice its volume.
        let (i, k) = (3, 2);
        let out = g.radial_face_area(i + 1, k) * g.r[i + 1] - g.radial_face_area(i, k) * g.r[i];
        assert!((out - 2.0 * g.cell_volume(i, k)).abs() < 1e-12 * out);
        assert_eq!(g.radial_face_area(0, k), 0.0);
        assert_eq!(g.cell_index(2, 3), 2 + 7 * 3);
        assert_eq!(g.node_index(2, 3), 2 + 8 * 3);
    }

    #[test]
    fn centroid_radius_is_where_the_volume_sits() {
        let g = RzGrid::uniform([4, 1], 2.0, [0.0, 1.0]);
        assert!((g.centroid_radius(0) - 2.0 / 3.0 * 0.5).abs() < 1e-15);
        let c = g.centroid_radius(3);
        assert!(c > g.cell_center(3, 0)[0] && c < g.r[4]);
    }

    #[test]
    fn the_paper_substrate_in_rz_matches_the_3d_axes() {
        let spec = GridSpec::paper(20e-6, 10.0);
        let rz = spec.build_rz().unwrap();
        let grid = spec.build().unwrap();
        assert_eq!(rz.r, grid.x);
        assert_eq!(rz.z, grid.z);
        assert_eq!(rz.r[0], 0.0);
        assert_eq!(spec.planned_rz_cells().unwrap(), rz.cell_count() as u64);
        // 200 cells per diameter: tens of millions of cells in 3D, a hundred thousand in r-z.
        let fine = GridSpec::paper(20e-6, 200.0);
        assert!(fine.build_rz().unwrap().cell_count() < 200_000);
    }
}
