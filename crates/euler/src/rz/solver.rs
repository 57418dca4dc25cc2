//! The r–z Eulerian solver: its set-up, state and the step.

use coldspray_material::Material;
use coldspray_mesh::RzGrid;
use rayon::prelude::*;

use super::boundary::RzBoundaries;
use super::lagrangian::{CellForce, CellOut, NodeOut, ring_weights};
use super::remap::RemapScratch;
use super::state::{RzCellState, RzMaterialFields, RzNodeState};
use crate::error::EulerError;
use crate::mixture::{Moduli, sound_speed};
use crate::settings::EulerSettings;
use crate::state::MAX_MATERIALS;
use crate::step::StableStep;

/// Initial state of material placed by [`RzEulerSolver::fill`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RzInitialState {
    /// Velocity `[v_r, v_z]` (m/s).
    pub velocity: [f64; 2],
    /// Temperature (K).
    pub temperature: f64,
}

/// Running totals since the start (the conservation ledger); momenta are axial.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct RzLedger {
    pub outflow_mass: [f64; MAX_MATERIALS],
    pub outflow_momentum: f64,
    pub outflow_kinetic: f64,
    pub outflow_internal: f64,
    pub boundary_impulse: f64,
    pub external_impulse: f64,
    pub cutoff_momentum: f64,
    pub external_work: f64,
    pub boundary_work: f64,
    pub plastic_work: f64,
    pub hourglass_work: f64,
    pub remap_kinetic_loss: f64,
    pub constraint_kinetic: f64,
}

/// Buffers of the step, sized once.
#[derive(Clone, Debug)]
pub(crate) struct Scratch {
    pub force: Vec<CellForce>,
    pub stress_out: Vec<CellOut>,
    pub node_out: Vec<NodeOut>,
    /// Per material: EOS pressure at `t`, Lagrangian volume and mass.
    pub pressure: Vec<Vec<f64>>,
    pub lag_vol: Vec<Vec<f64>>,
    pub lag_mass: Vec<Vec<f64>>,
    /// Lagrangian void volume per cell.
    pub void_vol: Vec<f64>,
    pub remap: RemapScratch,
}

/// The multi-material Eulerian solver on an r–z grid (see [`crate::rz`]).
#[derive(Clone, Debug)]
pub struct RzEulerSolver {
    pub(super) grid: RzGrid,
    pub(super) materials: Vec<Material>,
    pub(super) boundaries: RzBoundaries,
    pub(super) settings: EulerSettings,
    pub(super) moduli: [Moduli; MAX_MATERIALS],
    pub(super) cells: RzCellState,
    pub(super) nodes: RzNodeState,
    /// Mass below which a node counts as empty (kg).
    pub(super) node_cutoff: Vec<f64>,
    pub(super) constraint: Vec<[bool; 2]>,
    /// Inner-node share `w_L` of each column's ring ([`ring_weights`]).
    pub(super) wl: Vec<f64>,
    pub(super) scratch: Scratch,
    pub(super) ledger: RzLedger,
    pub(super) time: f64,
    pub(super) previous_dt: f64,
    pub(super) cycle: u64,
    pub(super) pending: Option<f64>,
    pub(super) last_stable: StableStep,
    pub(super) torn_last_phase: usize,
}

impl RzEulerSolver {
    /// A solver on `grid` holding `materials` (all cells void at first).
    pub fn new(
        grid: RzGrid,
        materials: Vec<Material>,
        boundaries: RzBoundaries,
        settings: EulerSettings,
    ) -> Result<Self, EulerError> {
        settings.validate()?;
        if materials.is_empty() || materials.len() > MAX_MATERIALS {
            return Err(EulerError::MaterialCount {
                count: materials.len(),
                max: MAX_MATERIALS,
            });
        }
        let axis_ok = grid.r.first() == Some(&0.0)
            && grid.r.len() >= 2
            && grid.z.len() >= 2
            && grid.r.windows(2).all(|w| w[1] > w[0])
            && grid.z.windows(2).all(|w| w[1] > w[0])
            && grid.r.iter().chain(&grid.z).all(|x| x.is_finite());
        if !axis_ok {
            return Err(EulerError::InvalidSetting {
                field: "grid",
                value: grid.r.first().copied().unwrap_or(f64::NAN),
                allowed: "node radii from r = 0 and axial coordinates, finite and strictly increasing, at least one cell each",
            });
        }
        for (m, mat) in materials.iter().enumerate() {
            let spall = mat.tensile_failure.map(|t| t.spall_strength);
            for (field, value) in [
                ("density", mat.density),
                ("shear modulus", mat.shear_modulus()),
                ("bulk modulus", mat.bulk_modulus()),
                ("spall strength", spall.unwrap_or(1.0)),
            ] {
                if !(value > 0.0 && value.is_finite()) {
                    return Err(EulerError::InvalidMaterial {
                        material: m,
                        field,
                        value,
                    });
                }
            }
        }
        let (nc, nn) = (grid.cell_count(), grid.node_count());
        let [nr, nz] = grid.cells();
        let nm = materials.len();
        let wl: Vec<f64> = (0..nr)
            .map(|i| ring_weights(grid.r[i], grid.r[i + 1]).0)
            .collect();
        let rho_min = materials
            .iter()
            .map(|m| m.density)
            .fold(f64::INFINITY, f64::min);
        let eps = settings.cutoff_fraction;
        let mut node_cutoff = vec![0.0; nn];
        let mut constraint = vec![[false; 2]; nn];
        for k in 0..=nz {
            for i in 0..=nr {
                let n = grid.node_index(i, k);
                let mut vmin = f64::INFINITY;
                for (ci, ck) in [
                    (i.wrapping_sub(1), k.wrapping_sub(1)),
                    (i, k.wrapping_sub(1)),
                    (i.wrapping_sub(1), k),
                    (i, k),
                ] {
                    if ci < nr && ck < nz {
                        vmin = vmin.min(grid.cell_volume(ci, ck));
                    }
                }
                node_cutoff[n] = eps / 16.0 * rho_min * vmin;
                constraint[n] = boundaries.constrained(i, k, [nr + 1, nz + 1]);
            }
        }
        let cells = RzCellState {
            materials: materials
                .iter()
                .map(|m| RzMaterialFields::new(nc, m.density, m.reference_temperature()))
                .collect(),
            void_fraction: vec![1.0; nc],
            viscous_pressure: vec![0.0; nc],
        };
        let nodes = RzNodeState {
            velocity: vec![[0.0; 2]; nn],
            mass: vec![0.0; nn],
            external_force: vec![[0.0; 2]; nn],
        };
        let scratch = Scratch {
            force: vec![CellForce::default(); nc],
            stress_out: vec![CellOut::default(); nc],
            node_out: vec![NodeOut::default(); nn],
            pressure: vec![vec![0.0; nc]; nm],
            lag_vol: vec![vec![0.0; nc]; nm],
            lag_mass: vec![vec![0.0; nc]; nm],
            void_vol: vec![0.0; nc],
            remap: RemapScratch::new(&grid, nm),
        };
        Ok(RzEulerSolver {
            moduli: Moduli::all(&materials),
            grid,
            materials,
            boundaries,
            settings,
            cells,
            nodes,
            node_cutoff,
            constraint,
            wl,
            scratch,
            ledger: RzLedger::default(),
            time: 0.0,
            previous_dt: 0.0,
            cycle: 0,
            pending: None,
            last_stable: StableStep::NONE,
            torn_last_phase: 0,
        })
    }

    /// Fill the part of each cell where `inside([r, z])` holds with material `material`,
    /// sampling `samples²` points per cell placed at equal ring-volume steps in `r` (so the
    /// count measures the ring volume); the material takes volume from the void only. Nodes
    /// of the cells it reaches get `init.velocity`. Densities start at `ρ0`, stresses at zero.
    pub fn fill(
        &mut self,
        material: usize,
        inside: impl Fn([f64; 2]) -> bool,
        samples: usize,
        init: RzInitialState,
    ) -> Result<(), EulerError> {
        if material >= self.materials.len() {
            return Err(EulerError::UnknownMaterial {
                index: material,
                count: self.materials.len(),
            });
        }
        if !(init.temperature > 0.0 && init.temperature.is_finite()) {
            return Err(EulerError::InvalidSetting {
                field: "temperature",
                value: init.temperature,
                allowed: "(0, inf) K",
            });
        }
        let s = samples.max(1);
        let g = &self.grid;
        let [nr, nz] = g.cells();
        let rho0 = self.materials[material].density;
        let f = &mut self.cells.materials[material];
        let void = &mut self.cells.void_fraction;
        let mut reached = vec![false; g.cell_count()];
        for k in 0..nz {
            for i in 0..nr {
                let c = g.cell_index(i, k);
                let (r0, r1) = (g.r[i], g.r[i + 1]);
                let mut count = 0usize;
                for a in 0..s {
                    // Equal ring volumes: r² evenly spaced.
                    let t = (a as f64 + 0.5) / s as f64;
                    let r = (r0 * r0 + t * (r1 * r1 - r0 * r0)).sqrt();
                    for b in 0..s {
                        let z = g.z[k] + (b as f64 + 0.5) / s as f64 * g.spacing(1, k);
                        if inside([r, z]) {
                            count += 1;
                        }
                    }
                }
                let frac = (count as f64 / (s * s) as f64).min(void[c]);
                if frac > 0.0 {
                    let old = f.volume_fraction[c];
                    f.volume_fraction[c] = old + frac;
                    void[c] = if frac == void[c] { 0.0 } else { void[c] - frac };
                    f.density[c] = rho0;
                    f.temperature[c] =
                        (f.temperature[c] * old + init.temperature * frac) / (old + frac);
                    reached[c] = true;
                }
            }
        }
        for k in 0..nz {
            for i in 0..nr {
                if reached[g.cell_index(i, k)] {
                    for n in super::lagrangian::corners(g, i, k) {
                        self.nodes.velocity[n] = init.velocity;
                    }
                }
            }
        }
        self.refresh_nodes();
        Ok(())
    }

    /// Set every node's velocity from `v([r, z])` at the node position.
    pub fn set_velocity(&mut self, v: impl Fn([f64; 2]) -> [f64; 2]) {
        for n in 0..self.grid.node_count() {
            self.nodes.velocity[n] = v(self.node_position(n));
        }
        self.refresh_nodes();
    }

    /// Recompute the node masses, zero empty nodes and constrained components. Call after
    /// editing the state by hand.
    pub fn refresh_nodes(&mut self) {
        let g = &self.grid;
        let cells = &self.cells;
        let nr = g.cells()[0];
        let cm = &mut self.scratch.remap.cell_mass_new;
        cm.par_iter_mut().enumerate().for_each(|(c, mc)| {
            let v = g.cell_volume(c % nr, c / nr);
            *mc = cells
                .materials
                .iter()
                .map(|f| f.density[c] * f.volume_fraction[c] * v)
                .sum();
        });
        let cm = &self.scratch.remap.cell_mass_new;
        let (wl, cutoff, constraint) = (&self.wl, &self.node_cutoff, &self.constraint);
        self.nodes
            .mass
            .par_iter_mut()
            .zip(self.nodes.velocity.par_iter_mut())
            .enumerate()
            .for_each(|(n, (m, v))| {
                *m = super::remap::gather_node_mass(g, wl, cm, n);
                if *m < cutoff[n] {
                    *v = [0.0; 2];
                }
                for d in 0..2 {
                    if constraint[n][d] {
                        v[d] = 0.0;
                    }
                }
            });
    }

    /// Position `[r, z]` of node `n` (m).
    #[inline]
    pub fn node_position(&self, n: usize) -> [f64; 2] {
        let s = self.grid.r.len();
        [self.grid.r[n % s], self.grid.z[n / s]]
    }

    /// One whole step of length `dt` (s): [`Self::lagrangian_phase`] then [`Self::remap`].
    pub fn step(&mut self, dt: f64) -> Result<StableStep, EulerError> {
        let a = self.lagrangian_phase(dt)?;
        let b = self.remap()?;
        Ok(a.min(b))
    }

    /// The Lagrangian phase of a step of length `dt` (s) ([`crate::rz::lagrangian`]); must
    /// be followed by [`Self::remap`]. Returns the stable step of the updated state.
    pub fn lagrangian_phase(&mut self, dt: f64) -> Result<StableStep, EulerError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(EulerError::InvalidTimeStep { dt });
        }
        if self.pending.is_some() {
            return Err(EulerError::PhaseOrder(
                "lagrangian_phase called twice without remap",
            ));
        }
        let dt_v = self.velocity_interval(dt);
        self.cell_forces();
        let hg: f64 = self.scratch.force.iter().map(|f| f.hourglass_power).sum();
        self.ledger.hourglass_work += hg * dt_v;
        self.node_update(dt_v);
        let (stable, work, torn) = self.stress_update(dt)?;
        self.ledger.plastic_work += work;
        self.torn_last_phase = torn;
        self.pending = Some(dt);
        self.last_stable = stable;
        Ok(stable)
    }

    /// The remap of one step back to the fixed grid ([`crate::rz::remap`]). Returns the
    /// stable step of the last Lagrangian phase.
    pub fn remap(&mut self) -> Result<StableStep, EulerError> {
        let dt = self.pending.take().ok_or(EulerError::PhaseOrder(
            "remap called without a Lagrangian phase",
        ))?;
        self.remap_step(dt);
        self.time += dt;
        self.previous_dt = dt;
        self.cycle += 1;
        Ok(self.last_stable)
    }

    /// Stable step of the current state: `cfl · min h / (c + |v|)` over the cells holding
    /// material (bulk viscosity not included).
    pub fn stable_time_step(&self) -> StableStep {
        let g = &self.grid;
        let nr = g.cells()[0];
        let (cells, mats, vel) = (&self.cells, &self.materials, &self.nodes.velocity);
        let eps = self.settings.cutoff_fraction;
        let cfl = self.settings.cfl;
        (0..g.cell_count())
            .into_par_iter()
            .map(|c| {
                let (i, k) = (c % nr, c / nr);
                let mut cmax: f64 = 0.0;
                for (m, f) in cells.materials.iter().enumerate() {
                    if f.volume_fraction[c] >= eps {
                        cmax = cmax.max(sound_speed(&mats[m], f.density[c]));
                    }
                }
                if cmax == 0.0 {
                    return StableStep::NONE;
                }
                let vmax = super::lagrangian::corners(g, i, k)
                    .iter()
                    .map(|&n| (vel[n][0] * vel[n][0] + vel[n][1] * vel[n][1]).sqrt())
                    .fold(0.0, f64::max);
                let h = g.spacing(0, i).min(g.spacing(1, k));
                StableStep {
                    dt: cfl * h / (cmax + vmax),
                    cell: c,
                }
            })
            .reduce(|| StableStep::NONE, StableStep::min)
    }

    /// The interval over which a step of `dt` turns node forces into velocity (s): the mean
    /// of the previous step and this one (half of this one at the first step).
    pub fn velocity_interval(&self, dt: f64) -> f64 {
        if self.cycle == 0 {
            0.5 * dt
        } else {
            0.5 * (self.previous_dt + dt)
        }
    }

    /// The grid.
    pub fn grid(&self) -> &RzGrid {
        &self.grid
    }

    /// The real materials, in index order.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// The boundary conditions.
    pub fn boundaries(&self) -> &RzBoundaries {
        &self.boundaries
    }

    /// The numerical settings.
    pub fn settings(&self) -> &EulerSettings {
        &self.settings
    }

    /// Cell state (read).
    pub fn cells(&self) -> &RzCellState {
        &self.cells
    }

    /// Cell state (write); call [`Self::refresh_nodes`] after editing.
    pub fn cells_mut(&mut self) -> &mut RzCellState {
        &mut self.cells
    }

    /// Nodal state (read).
    pub fn nodes(&self) -> &RzNodeState {
        &self.nodes
    }

    /// Node velocities `[v_r, v_z]` (m/s).
    pub fn velocities(&self) -> &[[f64; 2]] {
        &self.nodes.velocity
    }

    /// Node velocities (write).
    pub fn velocities_mut(&mut self) -> &mut [[f64; 2]] {
        &mut self.nodes.velocity
    }

    /// Lumped node masses (kg, whole ring).
    pub fn node_masses(&self) -> &[f64] {
        &self.nodes.mass
    }

    /// External forces `[f_r, f_z]` (N, whole ring) for the next Lagrangian phase.
    pub fn external_forces_mut(&mut self) -> &mut [[f64; 2]] {
        &mut self.nodes.external_force
    }

    /// The node velocities (m/s) with the external forces (write, N) beside them, in one
    /// borrow.
    pub fn velocities_and_external_forces(&mut self) -> (&[[f64; 2]], &mut [[f64; 2]]) {
        (&self.nodes.velocity, &mut self.nodes.external_force)
    }

    /// `Σ φ_m` of each cell (–).
    pub fn material_fraction(&self) -> Vec<f64> {
        (0..self.grid.cell_count())
            .map(|c| {
                self.cells
                    .materials
                    .iter()
                    .map(|f| f.volume_fraction[c])
                    .sum()
            })
            .collect()
    }

    /// `(Σ φ_m, Σ φ_m K_m)` of cell `c` (–, Pa), `K_m` the tangent bulk modulus at the
    /// material's density: the fields a penalty coupling reads, as the 3D solver's
    /// [`crate::EulerSolver::material_fraction`] and
    /// [`crate::EulerSolver::weighted_bulk_modulus`].
    pub fn coupling_fields(&self, c: usize) -> (f64, f64) {
        let f = &self.cells.materials;
        crate::mixture::coupling_fields(&self.materials, |m| {
            (f[m].volume_fraction[c], f[m].density[c])
        })
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Completed steps.
    pub fn cycle(&self) -> u64 {
        self.cycle
    }

    /// Stable step reported by the last phase (infinite before the first step).
    pub fn last_stable_step(&self) -> StableStep {
        self.last_stable
    }

    /// Cells in which a material failed in tension in the last Lagrangian phase.
    pub fn tensile_failures(&self) -> usize {
        self.torn_last_phase
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::Boundary;
    use crate::testing;

    #[test]
    fn bad_input_gives_one_typed_error() {
        let off_axis = RzGrid {
            r: vec![1e-3, 2e-3],
            z: vec![0.0, 1e-3],
        };
        let bc = RzBoundaries::all(Boundary::Symmetry);
        let err = RzEulerSolver::new(
            off_axis,
            vec![testing::peek()],
            bc,
            EulerSettings::default(),
        )
        .unwrap_err();
        assert!(matches!(
            err,
            EulerError::InvalidSetting { field: "grid", .. }
        ));
        let g = RzGrid::uniform([2, 2], 1e-3, [0.0, 1e-3]);
        let err = RzEulerSolver::new(g.clone(), vec![], bc, EulerSettings::default()).unwrap_err();
        assert!(matches!(err, EulerError::MaterialCount { count: 0, .. }));
        let mut e =
            RzEulerSolver::new(g, vec![testing::peek()], bc, EulerSettings::default()).unwrap();
        let init = RzInitialState {
            velocity: [0.0; 2],
            temperature: 300.0,
        };
        assert!(matches!(
            e.fill(3, |_| true, 1, init).unwrap_err(),
            EulerError::UnknownMaterial { index: 3, .. }
        ));
        assert!(matches!(
            e.step(-1.0).unwrap_err(),
            EulerError::InvalidTimeStep { .. }
        ));
        assert!(matches!(e.remap().unwrap_err(), EulerError::PhaseOrder(_)));
    }
}
