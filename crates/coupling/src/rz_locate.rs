//! Point location, bilinear node weights and cell-field interpolation on the r–z grid of the
//! axisymmetric model (graded spacing allowed): the two-axis counterpart of [`crate::locate`],
//! on the same one-axis searches.

use coldspray_mesh::RzGrid;

use crate::locate::{dual_axis, locate_axis};

/// The cell of an r–z grid holding a point and its local coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RzCellLocation {
    /// Cell `(i, k)` (radial, axial).
    pub cell: [usize; 2],
    /// Local coordinates in `[0, 1]²`.
    pub local: [f64; 2],
}

impl RzCellLocation {
    /// Find the cell holding `p = [r, z]`; `None` outside the grid.
    #[inline]
    pub fn find(grid: &RzGrid, p: [f64; 2]) -> Option<RzCellLocation> {
        let (i, u) = locate_axis(&grid.r, p[0])?;
        let (k, w) = locate_axis(&grid.z, p[1])?;
        Some(RzCellLocation {
            cell: [i, k],
            local: [u, w],
        })
    }

    /// Linear index of the cell.
    #[inline]
    pub fn cell_index(&self, grid: &RzGrid) -> usize {
        grid.cell_index(self.cell[0], self.cell[1])
    }

    /// The four corner nodes (linear indices, corner `c` at `(i + c & 1, k + c >> 1)`) and their
    /// bilinear weights, which sum to 1.
    #[inline]
    pub fn node_weights(&self, grid: &RzGrid) -> ([usize; 4], [f64; 4]) {
        let [i, k] = self.cell;
        let [u, w] = self.local;
        let mut nodes = [0usize; 4];
        let mut weights = [0.0; 4];
        for c in 0..4 {
            let (di, dk) = (c & 1, c >> 1);
            nodes[c] = grid.node_index(i + di, k + dk);
            weights[c] = (if di == 1 { u } else { 1.0 - u }) * (if dk == 1 { w } else { 1.0 - w });
        }
        (nodes, weights)
    }
}

/// Bilinear interpolation at `p = [r, z]` of a cell quantity given cell by cell (`value` of a
/// linear cell index) over the dual cell of the four surrounding cell centres, with its
/// gradient (per metre); beyond the outer half cells the nearest centre value holds along
/// that axis (as [`crate::interpolate_cells`] in 3D).
pub fn interpolate_rz_cells(
    grid: &RzGrid,
    p: [f64; 2],
    value: impl Fn(usize) -> f64,
) -> (f64, [f64; 2]) {
    let [nr, nz] = grid.cells();
    let (i0, i1, u, du) = dual_axis(&grid.r, p[0]);
    let (k0, k1, w, dw) = dual_axis(&grid.z, p[1]);
    let f = |i: usize, k: usize| value(i.min(nr - 1) + nr * k.min(nz - 1));
    let lerp = |a: f64, b: f64, t: f64| a + (b - a) * t;
    let (f00, f10, f01, f11) = (f(i0, k0), f(i1, k0), f(i0, k1), f(i1, k1));
    let b0 = lerp(f00, f10, u);
    let b1 = lerp(f01, f11, u);
    let value = lerp(b0, b1, w);
    let gr = lerp(f10 - f00, f11 - f01, w) * du;
    let gz = (b1 - b0) * dw;
    (value, [gr, gz])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn graded() -> RzGrid {
        RzGrid {
            r: vec![0.0, 1.0, 2.5, 4.5],
            z: vec![-2.0, 0.0, 0.5, 1.0, 2.0],
        }
    }

    #[test]
    fn bilinear_weights_reproduce_a_linear_field_and_sum_to_one() {
        let g = graded();
        let f = |p: [f64; 2]| 2.0 * p[0] - 3.0 * p[1] + 1.0;
        let [nr, nz] = g.nodes();
        let mut nodal = vec![0.0; nr * nz];
        for k in 0..nz {
            for i in 0..nr {
                nodal[g.node_index(i, k)] = f([g.r[i], g.z[k]]);
            }
        }
        for p in [[0.3, -0.2], [2.0, 1.9], [4.5, 2.0], [0.0, -2.0]] {
            let loc = RzCellLocation::find(&g, p).unwrap();
            let (nodes, w) = loc.node_weights(&g);
            assert_relative_eq!(w.iter().sum::<f64>(), 1.0, epsilon = 1e-14);
            let v: f64 = nodes.iter().zip(w).map(|(&n, w)| nodal[n] * w).sum();
            assert_relative_eq!(v, f(p), epsilon = 1e-12);
        }
        assert!(RzCellLocation::find(&g, [5.0, 0.0]).is_none());
        assert!(RzCellLocation::find(&g, [-0.1, 0.0]).is_none());
        assert!(RzCellLocation::find(&g, [f64::NAN, 0.0]).is_none());
        let loc = RzCellLocation::find(&g, [2.0, 0.7]).unwrap();
        assert_eq!(loc.cell, [1, 2]);
        assert_eq!(loc.cell_index(&g), 1 + 3 * 2);
    }

    #[test]
    fn cell_interpolation_and_its_gradient_are_exact_for_linear_fields_between_centres() {
        let g = graded();
        let f = |p: [f64; 2]| 1.5 * p[0] - 0.25 * p[1];
        let [nr, nz] = g.cells();
        let mut cells = vec![0.0; nr * nz];
        for k in 0..nz {
            for i in 0..nr {
                let c = g.cell_center(i, k);
                cells[g.cell_index(i, k)] = f(c) + 0.3 * c[0] * c[1];
            }
        }
        let p = [2.0, 0.6];
        let (v, grad) = interpolate_rz_cells(&g, p, |c| cells[c]);
        let h = 1e-6;
        for d in 0..2 {
            let (mut a, mut b) = (p, p);
            a[d] -= h;
            b[d] += h;
            let fd = (interpolate_rz_cells(&g, b, |c| cells[c]).0
                - interpolate_rz_cells(&g, a, |c| cells[c]).0)
                / (2.0 * h);
            assert_relative_eq!(grad[d], fd, epsilon = 1e-7);
        }
        // Without the bilinear term the interpolation is exact.
        let lin: Vec<f64> = (0..nr * nz)
            .map(|c| f(g.cell_center(c % nr, c / nr)))
            .collect();
        assert_relative_eq!(
            interpolate_rz_cells(&g, p, |c| lin[c]).0,
            f(p),
            epsilon = 1e-12
        );
        assert!(v.is_finite());
        // Beyond the last centre along r the field is constant along r.
        let (_, grad) = interpolate_rz_cells(&g, [4.4, 0.6], |c| cells[c]);
        assert_eq!(grad[0], 0.0);
    }
}
