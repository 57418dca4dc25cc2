//! Point location and trilinear weights on a rectilinear grid (graded spacing allowed).

use coldspray_mesh::RectilinearGrid;

/// The interval of the node coordinates `nodes` holding `x`, or the first or last one for
/// an `x` outside them (at least two nodes).
#[inline]
pub fn nearest_interval(nodes: &[f64], x: f64) -> usize {
    nodes
        .partition_point(|&v| v <= x)
        .saturating_sub(1)
        .min(nodes.len().saturating_sub(2))
}

/// Where a point sits in one axis: the interval index and the local coordinate in `[0, 1]`.
#[inline]
pub(crate) fn locate_axis(nodes: &[f64], x: f64) -> Option<(usize, f64)> {
    let n = nodes.len();
    if n < 2 || !(x >= nodes[0] && x <= nodes[n - 1]) {
        return None;
    }
    let i = nearest_interval(nodes, x);
    let w = (x - nodes[i]) / (nodes[i + 1] - nodes[i]);
    Some((i, w.clamp(0.0, 1.0)))
}

/// The cell holding a point and the trilinear weights of its eight corner nodes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellLocation {
    /// Cell `(i, j, k)`.
    pub cell: [usize; 3],
    /// Local coordinates in `[0, 1]³`.
    pub local: [f64; 3],
}

impl CellLocation {
    /// Find the cell holding `p`; `None` outside the grid.
    #[inline]
    pub fn find(grid: &RectilinearGrid, p: [f64; 3]) -> Option<CellLocation> {
        let (i, u) = locate_axis(&grid.x, p[0])?;
        let (j, v) = locate_axis(&grid.y, p[1])?;
        let (k, w) = locate_axis(&grid.z, p[2])?;
        Some(CellLocation {
            cell: [i, j, k],
            local: [u, v, w],
        })
    }

    /// The eight corner nodes (linear indices) and their trilinear weights, which sum to 1.
    #[inline]
    pub fn node_weights(&self, grid: &RectilinearGrid) -> ([usize; 8], [f64; 8]) {
        let [i, j, k] = self.cell;
        let [u, v, w] = self.local;
        let mut nodes = [0usize; 8];
        let mut weights = [0.0; 8];
        for c in 0..8 {
            let (di, dj, dk) = (c & 1, (c >> 1) & 1, (c >> 2) & 1);
            nodes[c] = grid.node_index(i + di, j + dj, k + dk);
            weights[c] = (if di == 1 { u } else { 1.0 - u })
                * (if dj == 1 { v } else { 1.0 - v })
                * (if dk == 1 { w } else { 1.0 - w });
        }
        (nodes, weights)
    }
}

/// Trilinear interpolation of a cell-centred field at `p` over the dual cell of the eight
/// surrounding cell centres; beyond the outer half cells the nearest centre value holds.
pub fn interpolate_cell_field(grid: &RectilinearGrid, field: &[f64], p: [f64; 3]) -> f64 {
    interpolate_cells(grid, p, |c| field[c]).0
}

/// The dual cell of `x` on one axis: the two cell centres around it, the weight of the
/// second and the derivative of that weight along the axis (zero where the nearest centre
/// holds).
#[inline]
pub(crate) fn dual_axis(nodes: &[f64], x: f64) -> (usize, usize, f64, f64) {
    let n = nodes.len() - 1;
    let c = |i: usize| 0.5 * (nodes[i] + nodes[i + 1]);
    if x <= c(0) {
        return (0, 0, 0.0, 0.0);
    }
    if x >= c(n - 1) {
        return (n - 1, n - 1, 0.0, 0.0);
    }
    // The cell holding x, then the pair of centres around x.
    let mut lo_i = nodes
        .partition_point(|&v| v <= x)
        .saturating_sub(1)
        .min(n - 1);
    if x < c(lo_i) {
        lo_i -= 1;
    }
    let width = c(lo_i + 1) - c(lo_i);
    (lo_i, lo_i + 1, (x - c(lo_i)) / width, 1.0 / width)
}

/// Trilinear interpolation at `p` of a cell quantity given cell by cell (`value` of a
/// linear cell index), as [`interpolate_cell_field`], with its gradient (per metre) on
/// the same dual cell: the value and the gradient of one continuous trilinear field.
pub fn interpolate_cells(
    grid: &RectilinearGrid,
    p: [f64; 3],
    value: impl Fn(usize) -> f64,
) -> (f64, [f64; 3]) {
    let [nx, ny, nz] = grid.cells();
    let (i0, i1, u, du) = dual_axis(&grid.x, p[0]);
    let (j0, j1, v, dv) = dual_axis(&grid.y, p[1]);
    let (k0, k1, w, dw) = dual_axis(&grid.z, p[2]);
    let f = |i: usize, j: usize, k: usize| {
        value(i.min(nx - 1) + nx * (j.min(ny - 1) + ny * k.min(nz - 1)))
    };
    let lerp = |a: f64, b: f64, t: f64| a + (b - a) * t;
    let (f000, f100, f010, f110) = (f(i0, j0, k0), f(i1, j0, k0), f(i0, j1, k0), f(i1, j1, k0));
    let (f001, f101, f011, f111) = (f(i0, j0, k1), f(i1, j0, k1), f(i0, j1, k1), f(i1, j1, k1));
    let c00 = lerp(f000, f100, u);
    let c10 = lerp(f010, f110, u);
    let c01 = lerp(f001, f101, u);
    let c11 = lerp(f011, f111, u);
    let (b0, b1) = (lerp(c00, c10, v), lerp(c01, c11, v));
    let value = lerp(b0, b1, w);
    let gx = lerp(
        lerp(f100 - f000, f110 - f010, v),
        lerp(f101 - f001, f111 - f011, v),
        w,
    ) * du;
    let gy = lerp(c10 - c00, c11 - c01, w) * dv;
    let gz = (b1 - b0) * dw;
    (value, [gx, gy, gz])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn graded() -> RectilinearGrid {
        RectilinearGrid {
            x: vec![0.0, 1.0, 2.5, 4.5],
            y: vec![-1.0, 0.0, 1.0],
            z: vec![0.0, 0.5, 1.0, 2.0, 4.0],
        }
    }

    #[test]
    fn trilinear_weights_reproduce_a_linear_field_and_sum_to_one() {
        let g = graded();
        let f = |p: [f64; 3]| 2.0 * p[0] - 3.0 * p[1] + 0.5 * p[2] + 1.0;
        let [nx, ny, nz] = g.nodes();
        let mut nodal = vec![0.0; nx * ny * nz];
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    nodal[g.node_index(i, j, k)] = f([g.x[i], g.y[j], g.z[k]]);
                }
            }
        }
        for p in [
            [0.3, -0.2, 0.1],
            [2.0, 0.9, 3.9],
            [4.5, 1.0, 4.0],
            [0.0, -1.0, 0.0],
        ] {
            let loc = CellLocation::find(&g, p).unwrap();
            let (nodes, w) = loc.node_weights(&g);
            assert_relative_eq!(w.iter().sum::<f64>(), 1.0, epsilon = 1e-14);
            let v: f64 = nodes.iter().zip(w).map(|(&n, w)| nodal[n] * w).sum();
            assert_relative_eq!(v, f(p), epsilon = 1e-12);
        }
        assert!(CellLocation::find(&g, [5.0, 0.0, 0.0]).is_none());
        assert!(CellLocation::find(&g, [f64::NAN, 0.0, 0.0]).is_none());
    }

    #[test]
    fn cell_field_interpolation_is_exact_for_linear_fields_between_centres() {
        let g = graded();
        let f = |p: [f64; 3]| 1.5 * p[0] + 0.25 * p[2];
        let [nx, ny, nz] = g.cells();
        let mut cells = vec![0.0; nx * ny * nz];
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    cells[g.cell_index(i, j, k)] = f(g.cell_center(i, j, k));
                }
            }
        }
        // Between the first and last centres along each axis.
        let p = [2.0, 0.0, 1.2];
        assert_relative_eq!(interpolate_cell_field(&g, &cells, p), f(p), epsilon = 1e-12);
        // Beyond the last centre the nearest value holds along that axis.
        let q = [4.4, 0.0, 1.2];
        let edge = [0.5 * (2.5 + 4.5), 0.0, 1.2];
        assert_relative_eq!(
            interpolate_cell_field(&g, &cells, q),
            f(edge),
            epsilon = 1e-12
        );
    }

    #[test]
    fn cell_interpolation_gradient_is_exact_for_linear_fields_and_matches_differences() {
        let g = graded();
        let f = |p: [f64; 3]| 1.5 * p[0] - 0.75 * p[1] + 0.25 * p[2];
        let [nx, ny, nz] = g.cells();
        let mut cells = vec![0.0; nx * ny * nz];
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let c = g.cell_center(i, j, k);
                    cells[g.cell_index(i, j, k)] = f(c) + 0.3 * c[0] * c[2];
                }
            }
        }
        // A bilinear term makes the gradient vary inside the dual cell: compare with
        // central differences of the interpolated value.
        let p = [2.0, -0.1, 1.2];
        let (_, grad) = interpolate_cells(&g, p, |c| cells[c]);
        let h = 1e-6;
        for d in 0..3 {
            let (mut a, mut b) = (p, p);
            a[d] -= h;
            b[d] += h;
            let fd = (interpolate_cell_field(&g, &cells, b)
                - interpolate_cell_field(&g, &cells, a))
                / (2.0 * h);
            assert_relative_eq!(grad[d], fd, epsilon = 1e-7);
        }
        // Beyond the last centre along x the field is constant along x.
        let (_, grad) = interpolate_cells(&g, [4.4, 0.0, 1.2], |c| cells[c]);
        assert_eq!(grad[0], 0.0);
    }
}
