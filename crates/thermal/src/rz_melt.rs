//! Melt bookkeeping on the r–z grid: the hot volume of the rings and the hot zone along a line
//! of cells (the impact axis, or a radial line), by the 3D functions of [`crate::melt`].

use coldspray_mesh::{RectilinearGrid, RzGrid};

use crate::error::{Result, ThermalError, check_len};
use crate::melt::{MeltProfile, melt_profile};

/// Volume of one material at or above `threshold` on an r–z grid (m³, the whole body of
/// revolution): `Σ_i φ_i V_i [T_i ≥ threshold]` with the ring volumes `V_i`.
pub fn rz_grid_volume_above(
    grid: &RzGrid,
    temperature: &[f64],
    volume_fraction: &[f64],
    threshold: f64,
) -> Result<f64> {
    let n = grid.cell_count();
    check_len("temperature", n, temperature.len())?;
    check_len("volume_fraction", n, volume_fraction.len())?;
    let nr = grid.cells()[0];
    Ok((0..n)
        .filter(|&c| temperature[c] >= threshold && volume_fraction[c] > 0.0)
        .map(|c| volume_fraction[c] * grid.cell_volume(c % nr, c / nr))
        .sum())
}

/// Which line of r–z cells a hot-zone profile follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RzLine {
    /// Along `z` through column `i` (`Axial(0)` is the impact axis).
    Axial(usize),
    /// Along `r` through row `k`.
    Radial(usize),
}

/// Hot zone along a line of r–z cells, as [`melt_profile`] on a 3D grid (linear between the
/// centres of neighbouring material cells, constant over the outer half of a run's end cells);
/// the coordinates are `z` for an axial line and `r` for a radial one.
pub fn rz_melt_profile(
    grid: &RzGrid,
    temperature: &[f64],
    volume_fraction: &[f64],
    line: RzLine,
    threshold: f64,
    min_fraction: f64,
) -> Result<MeltProfile> {
    // The r–z cells in the storage order of a one-cell-thick 3D grid: cell (i, k) is (i, 0, k).
    if grid.r.len() < 2 || grid.z.len() < 2 {
        return Err(ThermalError::InvalidParameter {
            field: "r-z grid node coordinates along an axis",
            value: grid.r.len().min(grid.z.len()) as f64,
            allowed: "at least two (one cell) along r and z",
        });
    }
    let slab = RectilinearGrid {
        x: grid.r.clone(),
        y: vec![0.0, 1.0],
        z: grid.z.clone(),
    };
    let (axis, cells) = match line {
        RzLine::Axial(i) => (2, (i, 0)),
        RzLine::Radial(k) => (0, (0, k)),
    };
    melt_profile(
        &slab,
        temperature,
        volume_fraction,
        axis,
        cells,
        threshold,
        min_fraction,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn hot_ring_volume_counts_only_hot_material() {
        let grid = RzGrid::uniform([2, 2], 2.0, [0.0, 2.0]);
        let t = [700.0, 500.0, 650.0, 614.0];
        let phi = [1.0, 1.0, 0.5, 0.0];
        // Ring (0, 0): π; cell (0, 1) half full: π/2.
        let v = rz_grid_volume_above(&grid, &t, &phi, 614.0).unwrap();
        assert!((v - 1.5 * PI).abs() < 1e-14, "{v}");
        assert!(rz_grid_volume_above(&grid, &t[..3], &phi, 614.0).is_err());
    }

    #[test]
    fn hot_zone_along_the_axis_and_a_radius_of_a_linear_profile_is_exact() {
        // Material in z < 8, void above; T = 600 + 10 z on the axis column, 600 + 10 r on row 2.
        let grid = RzGrid::uniform([5, 10], 5.0, [0.0, 10.0]);
        let mut phi = vec![0.0; grid.cell_count()];
        let mut t = vec![300.0; grid.cell_count()];
        for k in 0..10 {
            for i in 0..5 {
                let c = grid.cell_index(i, k);
                phi[c] = if k < 8 { 1.0 } else { 0.0 };
                let [r, z] = grid.cell_center(i, k);
                t[c] = if i == 0 {
                    600.0 + 10.0 * z
                } else if k == 2 {
                    600.0 + 10.0 * r
                } else {
                    300.0
                };
            }
        }
        let p = rz_melt_profile(&grid, &t, &phi, RzLine::Axial(0), 642.0, 0.5).unwrap();
        assert!((p.thickness - 3.8).abs() < 1e-12, "{p:?}");
        assert!((p.lowest.unwrap() - 4.2).abs() < 1e-12);
        assert_eq!(p.highest, Some(8.0));
        // Row 2 (z = 2.5): the axis cell at 625 K, then 615, 625, 635, 645 K along r.
        let q = rz_melt_profile(&grid, &t, &phi, RzLine::Radial(2), 630.0, 0.5).unwrap();
        assert!((q.lowest.unwrap() - 3.0).abs() < 1e-12, "{q:?}");
        assert_eq!(q.highest, Some(5.0));
        assert!(rz_melt_profile(&grid, &t, &phi, RzLine::Axial(9), 630.0, 0.5).is_err());
    }
}
