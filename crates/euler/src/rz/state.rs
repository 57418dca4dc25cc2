//! The state of the r–z solver, as structures of flat arrays.

use crate::par::SplitMut;
use crate::state::MAX_MATERIALS;

/// One material's cell fields (and its Lagrangian volume and mass) over the cells of one
/// task's chunk of a parallel loop (entry `x` is cell `x` of the chunk; empty for a
/// material past the last). The chunks are split by [`SplitMut`], so each task owns its
/// cells.
#[derive(Default)]
pub(crate) struct FieldViews<'a> {
    pub vol: &'a mut [f64],
    pub mass: &'a mut [f64],
    pub rho: &'a mut [f64],
    pub e: &'a mut [f64],
    pub ep: &'a mut [f64],
    pub t: &'a mut [f64],
    pub s: [&'a mut [f64]; 4],
    pub failed: &'a mut [bool],
}

impl<'a> FieldViews<'a> {
    /// Views of `f` with the Lagrangian volume `vol` and mass `mass` of the same material.
    pub(crate) fn new(
        vol: &'a mut [f64],
        mass: &'a mut [f64],
        f: &'a mut RzMaterialFields,
    ) -> Self {
        let [s0, s1, s2, s3] = &mut f.stress;
        FieldViews {
            vol,
            mass,
            rho: &mut f.density,
            e: &mut f.energy,
            ep: &mut f.plastic_strain,
            t: &mut f.temperature,
            s: [s0, s1, s2, s3],
            failed: &mut f.failed,
        }
    }

    /// Write the specific quantities of entry `x` (advection order).
    #[inline]
    pub(crate) fn set_specific(&mut self, x: usize, q: &[f64; RZ_SPECIFIC]) {
        self.e[x] = q[0];
        self.ep[x] = q[1];
        self.t[x] = q[2];
        for k in 0..4 {
            self.s[k][x] = q[3 + k];
        }
    }
}

impl SplitMut for FieldViews<'_> {
    fn split(self, at: usize, len: usize) -> (Self, Self) {
        let (vol, vol_b) = self.vol.split(at, len);
        let (mass, mass_b) = self.mass.split(at, len);
        let (rho, rho_b) = self.rho.split(at, len);
        let (e, e_b) = self.e.split(at, len);
        let (ep, ep_b) = self.ep.split(at, len);
        let (t, t_b) = self.t.split(at, len);
        let (s, s_b) = self.s.split(at, len);
        let (failed, failed_b) = self.failed.split(at, len);
        (
            FieldViews {
                vol,
                mass,
                rho,
                e,
                ep,
                t,
                s,
                failed,
            },
            FieldViews {
                vol: vol_b,
                mass: mass_b,
                rho: rho_b,
                e: e_b,
                ep: ep_b,
                t: t_b,
                s: s_b,
                failed: failed_b,
            },
        )
    }
}

/// The views of every material (empty past the last).
pub(crate) fn field_views<'a>(
    vol: &'a mut [Vec<f64>],
    mass: &'a mut [Vec<f64>],
    fields: &'a mut [RzMaterialFields],
) -> [FieldViews<'a>; MAX_MATERIALS] {
    let mut out: [FieldViews; MAX_MATERIALS] = Default::default();
    for (m, ((v, ms), f)) in vol
        .iter_mut()
        .zip(mass.iter_mut())
        .zip(fields.iter_mut())
        .enumerate()
    {
        out[m] = FieldViews::new(v, ms, f);
    }
    out
}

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
