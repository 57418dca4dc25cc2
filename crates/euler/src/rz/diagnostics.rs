//! Conservation sums and output fields of the r–z solver (whole body of revolution, SI).

use serde::{Deserialize, Serialize};

use super::solver::RzEulerSolver;

/// Conservation sums of the r–z grid and the running totals of what crossed its boundary.
/// Momenta are axial: the radial momentum of a body of revolution is zero by symmetry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RzConservation {
    /// Mass of each material on the grid (kg).
    pub mass: Vec<f64>,
    /// Axial momentum `Σ m v_z` of the nodes (kg·m/s).
    pub axial_momentum: f64,
    /// Kinetic energy `½ Σ m (v_r² + v_z²)` (J).
    pub kinetic_energy: f64,
    /// Internal energy `Σ M_m e_m` (J).
    pub internal_energy: f64,
    /// Mass of each material that left through the boundaries, net (kg).
    pub outflow_mass: Vec<f64>,
    /// Axial momentum carried out through the boundaries, net (kg·m/s).
    pub outflow_momentum: f64,
    /// Kinetic and internal energy carried out through the boundaries, net (J).
    pub outflow_energy: f64,
    /// Axial impulse of the boundary reactions and dashpots on the grid (N·s).
    pub boundary_impulse: f64,
    /// Axial impulse of the external (coupling) forces (N·s).
    pub external_impulse: f64,
    /// Axial momentum dropped at nodes below the mass cut-off (kg·m/s).
    pub cutoff_momentum: f64,
    /// Work of the external forces (J).
    pub external_work: f64,
    /// Work of the dashpots on the grid (J, ≤ 0).
    pub boundary_work: f64,
    /// Plastic work dissipated (J).
    pub plastic_work: f64,
    /// Work of the hourglass forces (J, dissipated).
    pub hourglass_work: f64,
    /// Kinetic energy lost in the momentum remap (J).
    pub remap_kinetic_loss: f64,
    /// Kinetic energy removed by the kinematic constraints after the remap (J).
    pub constraint_kinetic: f64,
}

impl RzConservation {
    /// Axial momentum the ledger predicts: initial `p0` plus impulses, minus outflow and cut-off.
    pub fn expected_axial_momentum(&self, p0: f64) -> f64 {
        p0 + self.boundary_impulse + self.external_impulse
            - self.outflow_momentum
            - self.cutoff_momentum
    }
}

impl RzEulerSolver {
    /// The conservation sums now (sums in index order: independent of the thread count).
    pub fn conservation(&self) -> RzConservation {
        let g = &self.grid;
        let nr = g.cells()[0];
        let nm = self.materials.len();
        let mut mass = vec![0.0; nm];
        let mut internal = 0.0;
        for c in 0..g.cell_count() {
            let v = g.cell_volume(c % nr, c / nr);
            for (m, f) in self.cells.materials.iter().enumerate() {
                let mc = f.density[c] * f.volume_fraction[c] * v;
                mass[m] += mc;
                internal += mc * f.energy[c];
            }
        }
        let (mut p, mut ke) = (0.0, 0.0);
        for (m, v) in self.nodes.mass.iter().zip(&self.nodes.velocity) {
            p += m * v[1];
            ke += 0.5 * m * (v[0] * v[0] + v[1] * v[1]);
        }
        let l = &self.ledger;
        RzConservation {
            mass,
            axial_momentum: p,
            kinetic_energy: ke,
            internal_energy: internal,
            outflow_mass: l.outflow_mass[..nm].to_vec(),
            outflow_momentum: l.outflow_momentum,
            outflow_energy: l.outflow_kinetic + l.outflow_internal,
            boundary_impulse: l.boundary_impulse,
            external_impulse: l.external_impulse,
            cutoff_momentum: l.cutoff_momentum,
            external_work: l.external_work,
            boundary_work: l.boundary_work,
            plastic_work: l.plastic_work,
            hourglass_work: l.hourglass_work,
            remap_kinetic_loss: l.remap_kinetic_loss,
            constraint_kinetic: l.constraint_kinetic,
        }
    }

    /// Height of the material surface in column `i` (m): the highest point where `Σ φ_m`
    /// falls through ½, linearly between cell centres; `None` if the column holds no cell
    /// at least half full or `i` is outside the grid.
    pub fn surface_height(&self, i: usize) -> Option<f64> {
        let g = &self.grid;
        let [nr, nz] = g.cells();
        if i >= nr {
            return None;
        }
        let frac = |k: usize| -> f64 {
            let c = g.cell_index(i, k);
            self.cells
                .materials
                .iter()
                .map(|f| f.volume_fraction[c])
                .sum()
        };
        for k in (0..nz).rev() {
            let f = frac(k);
            if f >= 0.5 {
                if k + 1 == nz {
                    return Some(g.z[nz]);
                }
                let f1 = frac(k + 1);
                let (z0, z1) = (g.cell_center(i, k)[1], g.cell_center(i, k + 1)[1]);
                return Some(z0 + (f - 0.5) / (f - f1) * (z1 - z0));
            }
        }
        None
    }

    /// Volume-averaged equivalent plastic strain `Σ φ_m ε_p,m` of each cell (–).
    pub fn plastic_strain_field(&self) -> Vec<f64> {
        (0..self.grid.cell_count())
            .map(|c| {
                self.cells
                    .materials
                    .iter()
                    .map(|f| f.volume_fraction[c] * f.plastic_strain[c])
                    .sum()
            })
            .collect()
    }
}
