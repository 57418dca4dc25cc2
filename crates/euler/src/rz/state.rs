//! The state of the r–z solver, as structures of flat arrays.

use crate::state::MAX_MATERIALS;

/// Number of specific (per unit mass) cell quantities advected with the mass flux:
/// internal energy, equivalent plastic strain, temperature and the four deviatoric
/// stresses `[s_rr, s_zz, s_θθ, s_rz]`.
pub const RZ_SPECIFIC: usize = 7;

/// Cell-centred state of one real material on the r–z grid, one entry per cell.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RzMaterialFields {
    /// Volume fraction `φ_m` of the cell's ring occupied by this material (–).
    pub volume_fraction: Vec<f64>,
    /// Density of this material where present (kg/m³); cell mass is `ρ φ V`.
    pub density: Vec<f64>,
    /// Specific internal energy `e` (J/kg).
    pub energy: Vec<f64>,
    /// Equivalent plastic strain `ε_p` (–).
    pub plastic_strain: Vec<f64>,
    /// Temperature `T` (K).
    pub temperature: Vec<f64>,
    /// Deviatoric Cauchy stress `[s_rr, s_zz, s_θθ, s_rz]` (Pa); `s_rθ = s_zθ = 0` by symmetry.
    pub stress: [Vec<f64>; 4],
    /// Whether this material has failed in tension in the cell (as
    /// [`crate::MaterialFields::failed`]).
    pub failed: Vec<bool>,
}

impl RzMaterialFields {
    /// Empty (all-void) fields on `n` cells, with reference density `rho0` and temperature `t0`.
    pub(crate) fn new(n: usize, rho0: f64, t0: f64) -> Self {
        RzMaterialFields {
            volume_fraction: vec![0.0; n],
            density: vec![rho0; n],
            energy: vec![0.0; n],
            plastic_strain: vec![0.0; n],
            temperature: vec![t0; n],
            stress: std::array::from_fn(|_| vec![0.0; n]),
            failed: vec![false; n],
        }
    }

    /// Set the specific quantities of cell `c` (advection order).
    #[inline]
    pub(crate) fn set_specific(&mut self, c: usize, q: &[f64; RZ_SPECIFIC]) {
        self.energy[c] = q[0];
        self.plastic_strain[c] = q[1];
        self.temperature[c] = q[2];
        for k in 0..4 {
            self.stress[k][c] = q[3 + k];
        }
    }
}

/// Cell-centred state of all materials on the r–z grid.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RzCellState {
    /// One entry per real material, in the order given to the solver (at most
    /// [`MAX_MATERIALS`]).
    pub materials: Vec<RzMaterialFields>,
    /// Volume fraction of void `1 − Σ φ_m` (–).
    pub void_fraction: Vec<f64>,
    /// Bulk viscosity pressure `q` of the last Lagrangian phase, volume weighted (Pa).
    pub viscous_pressure: Vec<f64>,
}

/// Nodal state of the r–z grid.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RzNodeState {
    /// Velocity `[v_r, v_z]` at the half step `t − dt/2` between steps (m/s).
    pub velocity: Vec<[f64; 2]>,
    /// Lumped mass of the node's control ring (kg), see [`crate::rz::ring_weights`].
    pub mass: Vec<f64>,
    /// External forces `[f_r, f_z]` (whole ring) for the next Lagrangian phase, zeroed by it (N).
    pub external_force: Vec<[f64; 2]>,
}

const _: () = assert!(MAX_MATERIALS >= 1);
