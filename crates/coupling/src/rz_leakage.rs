//! How much Eulerian material sits inside a Lagrangian body of revolution ("leakage") in the
//! r–z model: the bound of [`crate::leakage`] (a ring cell of volume `V` holding material
//! fraction `φ` and covered to fraction `c` by the body holds at least `max(0, φ + c − 1) V` of
//! material inside it) with the body's quads sampled over their rings, `dV = 2π r det J dξ dη`.

use std::collections::BTreeMap;
use std::f64::consts::PI;

use coldspray_mesh::RzGrid;

use crate::leakage::Leakage;
use crate::rz_locate::RzCellLocation;

/// Natural coordinates of the four corners of a quad, counter-clockwise.
const QUAD: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];

/// Measure the material inside an axisymmetric body of 4-node quads (`positions` `[r, z]`,
/// elements counter-clockwise), sampling each element with `samples²` midpoint sub-cells;
/// volumes are those of the whole body of revolution.
pub fn rz_material_volume_inside(
    grid: &RzGrid,
    material_fraction: &[f64],
    positions: &[[f64; 2]],
    elements: &[[usize; 4]],
    samples: usize,
) -> Leakage {
    let (body_volume, cells) =
        rz_cell_overlaps(grid, material_fraction, positions, elements, samples);
    Leakage {
        body_volume,
        overlap: cells.iter().map(|&(_, v)| v).sum(),
    }
}

/// The body's volume (m³) and, for every ring cell it covers in part, the cell's index and its
/// least overlap `max(0, φ + c − 1) V` (m³), in the order of the cell index: the terms of
/// [`rz_material_volume_inside`], for a study of where the overlap lies.
pub fn rz_cell_overlaps(
    grid: &RzGrid,
    material_fraction: &[f64],
    positions: &[[f64; 2]],
    elements: &[[usize; 4]],
    samples: usize,
) -> (f64, Vec<(usize, f64)>) {
    let samples = samples.max(1);
    let mut coverage: BTreeMap<usize, f64> = BTreeMap::new();
    let mut body_volume = 0.0;
    let step = 2.0 / samples as f64;
    for e in elements {
        let x: [[f64; 2]; 4] = std::array::from_fn(|c| positions[e[c]]);
        for a in 0..samples {
            for b in 0..samples {
                let xi = [
                    -1.0 + step * (a as f64 + 0.5),
                    -1.0 + step * (b as f64 + 0.5),
                ];
                let mut p = [0.0; 2];
                let mut jac = [[0.0; 2]; 2];
                for (n, c) in QUAD.iter().enumerate() {
                    let f = [1.0 + c[0] * xi[0], 1.0 + c[1] * xi[1]];
                    let shape = 0.25 * f[0] * f[1];
                    let dshape = [0.25 * c[0] * f[1], 0.25 * f[0] * c[1]];
                    for d in 0..2 {
                        p[d] += shape * x[n][d];
                        for q in 0..2 {
                            jac[d][q] += x[n][d] * dshape[q];
                        }
                    }
                }
                let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
                let dv = 2.0 * PI * p[0].max(0.0) * det * step * step;
                body_volume += dv;
                if let Some(loc) = RzCellLocation::find(grid, p) {
                    *coverage.entry(loc.cell_index(grid)).or_insert(0.0) += dv;
                }
            }
        }
    }
    let nr = grid.cells()[0];
    let cells = coverage
        .iter()
        .map(|(&cell, &covered)| {
            let v = grid.cell_volume(cell % nr, cell / nr);
            let overlap = (material_fraction[cell] + (covered / v).min(1.0) - 1.0).max(0.0) * v;
            (cell, overlap)
        })
        .collect();
    (body_volume, cells)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Quads of the rectangle `[r0, r0 + 2] × [z0, z0 + 2]` in 2 × 2 unit elements.
    fn block(r0: f64, z0: f64) -> (Vec<[f64; 2]>, Vec<[usize; 4]>) {
        let mut nodes = Vec::new();
        for k in 0..3 {
            for i in 0..3 {
                nodes.push([r0 + i as f64, z0 + k as f64]);
            }
        }
        let id = |i: usize, k: usize| i + 3 * k;
        let mut el = Vec::new();
        for k in 0..2 {
            for i in 0..2 {
                el.push([id(i, k), id(i + 1, k), id(i + 1, k + 1), id(i, k + 1)]);
            }
        }
        (nodes, el)
    }

    #[test]
    fn ring_volume_is_exact_and_overlap_follows_the_cell_data() {
        let g = RzGrid::uniform([4, 4], 4.0, [0.0, 4.0]);
        // The body fills the rings of cells 1..3 along r and z exactly: π (3² − 1²) 2.
        let (nodes, el) = block(1.0, 1.0);
        let ring = PI * 8.0 * 2.0;
        let full = vec![1.0; g.cell_count()];
        let l = rz_material_volume_inside(&g, &full, &nodes, &el, 2);
        assert_relative_eq!(l.body_volume, ring, max_relative = 1e-12);
        assert_relative_eq!(l.overlap, ring, max_relative = 1e-12);
        let half = vec![0.5; g.cell_count()];
        let l = rz_material_volume_inside(&g, &half, &nodes, &el, 2);
        assert_relative_eq!(l.overlap, 0.5 * ring, max_relative = 1e-12);
        let empty = vec![0.0; g.cell_count()];
        assert_eq!(
            rz_material_volume_inside(&g, &empty, &nodes, &el, 2).overlap,
            0.0
        );
        // Shifted by half a cell it covers nine cells partly: less forced overlap at φ = ½.
        let (nodes, el) = block(1.5, 1.5);
        let l = rz_material_volume_inside(&g, &half, &nodes, &el, 4);
        assert_relative_eq!(
            l.body_volume,
            PI * (3.5f64.powi(2) - 1.5f64.powi(2)) * 2.0,
            max_relative = 1e-12
        );
        assert!(l.overlap < 0.5 * l.body_volume);
        assert_relative_eq!(
            l.fraction(),
            l.overlap / l.body_volume,
            max_relative = 1e-12
        );
        // The terms: nine partly covered cells, each overlap within its cell, summing to the total.
        let (body, cells) = rz_cell_overlaps(&g, &half, &nodes, &el, 4);
        assert_eq!(body, l.body_volume);
        assert_eq!(cells.len(), 9);
        assert!(
            cells.iter().all(|&(c, v)| {
                v >= 0.0 && v <= 0.5 * g.cell_volume(c % 4, c / 4) * (1.0 + 1e-12)
            })
        );
        assert_eq!(cells.iter().map(|&(_, v)| v).sum::<f64>(), l.overlap);
    }
}
