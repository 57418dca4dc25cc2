//! What the impact model measures of its state: the crater on the axis, the particle's
//! penetration, velocity and embedded fraction, and the leakage through the coupling.

use super::ImpactModel;

impl ImpactModel {
    /// Height of the substrate surface on the impact axis (m, negative below the original
    /// surface): in the column of cells next to the axis, the height where the material
    /// volume fraction, rising from the bottom, first falls through one half, linear
    /// between cell centres.
    pub fn surface_height_on_axis(&self) -> f64 {
        let grid = self.substrate.grid();
        let phi = self.substrate.material_fraction();
        let nz = grid.cells()[2];
        let (i, j) = match (grid.x[0] < 0.0, grid.y[0] < 0.0) {
            // Quarter and half models have the axis on the grid's corner or edge.
            (false, false) => (0, 0),
            (true, false) => (axis_cell(&grid.x), 0),
            _ => (axis_cell(&grid.x), axis_cell(&grid.y)),
        };
        let zc = |k: usize| 0.5 * (grid.z[k] + grid.z[k + 1]);
        let at = |k: usize| phi[grid.cell_index(i, j, k)];
        if at(0) < 0.5 {
            return grid.z[0];
        }
        for k in 1..nz {
            let (a, b) = (at(k - 1), at(k));
            if b < 0.5 {
                let w = (a - 0.5) / (a - b);
                return zc(k - 1) + w * (zc(k) - zc(k - 1));
            }
        }
        grid.z[nz]
    }

    /// Crater depth (m): how far the substrate surface on the impact axis lies below the
    /// original surface (the paper's definition), zero or positive.
    pub fn crater_depth(&self) -> f64 {
        (-self.surface_height_on_axis()).max(0.0)
    }

    /// Lowest point of the particle's surface below the original surface (m; negative
    /// above it), as the lowest centroid of its surface facets: each averages four nodes,
    /// so no single distorted node sets it.
    pub fn particle_penetration(&self) -> f64 {
        let x = self.solid.positions();
        -self
            .facets
            .iter()
            .map(|q| 0.25 * q.iter().map(|&n| x[n][2]).sum::<f64>())
            .fold(f64::INFINITY, f64::min)
    }

    /// Mass-averaged velocity of the particle (m/s).
    pub fn particle_velocity(&self) -> [f64; 3] {
        let mut p = [0.0; 3];
        let mut m = 0.0;
        for (mi, v) in self.solid.masses().iter().zip(self.solid.velocities()) {
            m += mi;
            for d in 0..3 {
                p[d] += mi * v[d];
            }
        }
        [p[0] / m, p[1] / m, p[2] / m]
    }

    /// Least substrate material volume inside the particle the cell data allow, as a
    /// fraction of the particle's volume ([`coldspray_coupling::material_volume_inside`],
    /// 3³ samples per element): how much material leaks through the coupling.
    pub fn leakage_fraction(&self) -> f64 {
        coldspray_coupling::material_volume_inside(
            self.substrate.grid(),
            self.substrate.material_fraction(),
            self.solid.positions(),
            self.solid.connectivity(),
            3,
        )
        .fraction()
    }

    /// Fraction of the particle's volume below the original surface (–), from its elements'
    /// centroids.
    pub fn embedded_fraction(&self) -> f64 {
        let x = self.solid.positions();
        let v = self.solid.element_volumes();
        let mut below = 0.0;
        let mut total = 0.0;
        for (e, conn) in self.solid.connectivity().iter().enumerate() {
            let z: f64 = conn.iter().map(|&n| x[n][2]).sum::<f64>() / 8.0;
            total += v[e];
            if z < 0.0 {
                below += v[e];
            }
        }
        if total > 0.0 { below / total } else { 0.0 }
    }
}

/// Index of the cell whose lower face is the plane through 0 on an axis that spans it.
fn axis_cell(nodes: &[f64]) -> usize {
    nodes.partition_point(|&v| v < 0.0).min(nodes.len() - 2)
}
