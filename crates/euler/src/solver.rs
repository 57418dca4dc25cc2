//! The Eulerian solver: state, set-up, the step and its contract.
//!
//! # Time-step contract
//!
//! Explicit central differences with velocities at half steps. Between steps the solver
//! holds cell state at time `t` (stress, density, energy, fractions) and node velocities at
//! `t − dt_prev/2` (at `t` itself before the first step).
//!
//! `step(dt)` advances from `t` to `t + dt`:
//! 1. [`EulerSolver::lagrangian_phase`]`(dt)`: nodal forces from the stress at `t` (plus the
//!    hourglass forces, the dashpots and the external forces), velocities to
//!    `t + dt/2` with the centred step `(dt_prev + dt)/2` (`dt/2` on the first step),
//!    kinematic constraints, then strain rate, stress, density and energy to `t + dt` on
//!    the grid moving with the material. The external force buffer is zeroed.
//! 2. [`EulerSolver::remap`]`()`: the moved grid is mapped back onto the fixed grid with
//!    the velocities of step 1 (volume fluxes `u dt A`).
//!
//! Both return the stable-step estimate for the next step. A coupling reads the node
//! velocities (at `t − dt_prev/2`), masses and cell fractions before step 1 and writes its
//! forces into [`EulerSolver::external_forces_mut`].

use coldspray_material::Material;
use coldspray_mesh::RectilinearGrid;
use rayon::prelude::*;

use crate::boundary::{Boundaries, constrained_components};
use crate::error::EulerError;
use crate::geometry::{Geometry, gather_node_mass};
use crate::mixture::{Moduli, coupling_fields, norm, sound_speed};
use crate::model::{Model, Parts};
use crate::quiet::Quiet;
use crate::scratch::Scratch;
use crate::settings::EulerSettings;
use crate::state::{CellState, MAX_MATERIALS, MaterialFields, NodeState};
use crate::step::Ledger;
pub use crate::step::StableStep;
use crate::{lagrangian_phase, remap, tensile_failure};

/// Initial state of a region filled by [`EulerSolver::fill`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitialState {
    /// Velocity of the material (m/s), given to the nodes of the cells it occupies.
    pub velocity: [f64; 3],
    /// Temperature (K).
    pub temperature: f64,
}

/// Split borrow of what a coupling reads and writes, all at once: the read-only fields
/// beside the mutable external force buffer (so one call site can pass both).
#[derive(Debug)]
pub struct CouplingParts<'a> {
    /// The fixed grid.
    pub grid: &'a RectilinearGrid,
    /// Node velocities at the last half step (m/s).
    pub velocities: &'a [[f64; 3]],
    /// Lumped node masses (kg).
    pub node_masses: &'a [f64],
    /// `Σ φ_m` per cell (–).
    pub material_fraction: &'a [f64],
    /// `Σ φ_m K_m` per cell (Pa).
    pub weighted_bulk_modulus: &'a [f64],
    /// External nodal forces to add to (N), applied and zeroed by the next Lagrangian phase.
    pub external_forces: &'a mut [[f64; 3]],
}

/// One material's temperatures (write) beside its fractions and densities (read), from
/// [`EulerSolver::temperatures_mut`].
#[derive(Debug)]
pub struct MaterialTemperatures<'a> {
    /// Volume fraction `φ_m` per cell (–).
    pub volume_fraction: &'a [f64],
    /// Density per cell (kg/m³).
    pub density: &'a [f64],
    /// Temperature per cell (K); only the cells with `φ_m > 0` may be written.
    pub temperature: &'a mut [f64],
}

/// The Eulerian multi-material solver on a fixed rectilinear grid (Benson 1992, §3–4:
/// Lagrangian phase plus directionally split second-order remap).
#[derive(Clone, Debug)]
pub struct EulerSolver {
    pub(crate) grid: RectilinearGrid,
    pub(crate) geo: Geometry,
    pub(crate) materials: Vec<Material>,
    pub(crate) boundaries: Boundaries,
    pub(crate) settings: EulerSettings,
    pub(crate) cells: CellState,
    pub(crate) nodes: NodeState,
    /// Mass below which a node counts as empty (kg).
    pub(crate) node_cutoff: Vec<f64>,
    /// Kinematic constraints per node.
    pub(crate) constraint: Vec<[bool; 3]>,
    /// Σ φ_m per cell (–), kept current for a coupling.
    pub(crate) material_fraction: Vec<f64>,
    /// Σ φ_m K_m per cell (Pa), kept current for a coupling.
    pub(crate) bulk_modulus: Vec<f64>,
    pub(crate) scratch: Scratch,
    pub(crate) ledger: Ledger,
    pub(crate) time: f64,
    pub(crate) previous_dt: f64,
    pub(crate) cycle: u64,
    /// Step of a Lagrangian phase waiting for its remap.
    pub(crate) pending: Option<f64>,
    pub(crate) last_stable: StableStep,
    /// Rows the current step leaves alone (see [`crate::quiet`]).
    pub(crate) quiet: Quiet,
    /// Let the cell and momentum sweeps use their vector kernels ([`crate::pure_rows`])
    /// (off: the scalar kernels everywhere, for tests).
    pub(crate) vector_kernels: bool,
    /// Per material: the moduli and the flow-stress floor of the Lagrangian phase.
    pub(crate) moduli: [Moduli; MAX_MATERIALS],
    /// Cells in which a material failed in tension in the last Lagrangian phase.
    pub(crate) torn_last_phase: usize,
}

impl EulerSolver {
    /// A solver on `grid` holding `materials` (all cells void at first).
    pub fn new(
        grid: RectilinearGrid,
        materials: Vec<Material>,
        boundaries: Boundaries,
        settings: EulerSettings,
    ) -> Result<Self, EulerError> {
        settings.validate()?;
        if materials.is_empty() || materials.len() > MAX_MATERIALS {
            return Err(EulerError::MaterialCount {
                count: materials.len(),
                max: MAX_MATERIALS,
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
        let geo = Geometry::new(&grid);
        let (nc, nn) = (geo.cell_count(), geo.node_count());
        let cells = CellState {
            materials: materials
                .iter()
                .map(|m| MaterialFields::new(nc, m.density, m.reference_temperature()))
                .collect(),
            void_fraction: vec![1.0; nc],
            viscous_pressure: vec![0.0; nc],
        };
        let nodes = NodeState {
            velocity: vec![[0.0; 3]; nn],
            mass: vec![0.0; nn],
            external_force: vec![[0.0; 3]; nn],
        };
        let rho_min = materials
            .iter()
            .map(|m| m.density)
            .fold(f64::INFINITY, f64::min);
        let eps = settings.cutoff_fraction;
        let node_cutoff = (0..nn)
            .map(|n| {
                let v = geo
                    .node_cells(geo.node_ijk(n))
                    .iter()
                    .flatten()
                    .map(|&(c, _)| geo.volume(geo.cell_ijk(c)))
                    .fold(f64::INFINITY, f64::min);
                eps / 16.0 * rho_min * v
            })
            .collect();
        let constraint = (0..nn)
            .map(|n| constrained_components(&boundaries, geo.node_ijk(n), geo.nn))
            .collect();
        let quiet = Quiet::new(geo.n);
        let scratch = Scratch::new(&geo, materials.len());
        Ok(EulerSolver {
            moduli: Moduli::all(&materials),
            grid,
            geo,
            materials,
            boundaries,
            settings,
            cells,
            nodes,
            node_cutoff,
            constraint,
            material_fraction: vec![0.0; nc],
            bulk_modulus: vec![0.0; nc],
            scratch,
            ledger: Ledger::default(),
            time: 0.0,
            previous_dt: 0.0,
            cycle: 0,
            pending: None,
            last_stable: StableStep::NONE,
            quiet,
            vector_kernels: true,
            torn_last_phase: 0,
        })
    }

    /// Fill the part of each cell where `inside(x)` holds with material `material`, sampling
    /// `samples³` points per cell; the material takes volume from the void only. Nodes of the
    /// cells it reaches get `init.velocity`. Densities start at `ρ0`, stresses at zero.
    pub fn fill(
        &mut self,
        material: usize,
        inside: impl Fn([f64; 3]) -> bool,
        samples: usize,
        init: InitialState,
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
        let geo = &self.geo;
        let rho0 = self.materials[material].density;
        let f = &mut self.cells.materials[material];
        let void = &mut self.cells.void_fraction;
        let mut reached = vec![false; geo.cell_count()];
        for c in 0..geo.cell_count() {
            let ijk = geo.cell_ijk(c);
            let mut count = 0usize;
            for a in 0..s {
                for b in 0..s {
                    for e in 0..s {
                        let p = [
                            geo.x[0][ijk[0]] + (a as f64 + 0.5) / s as f64 * geo.h[0][ijk[0]],
                            geo.x[1][ijk[1]] + (b as f64 + 0.5) / s as f64 * geo.h[1][ijk[1]],
                            geo.x[2][ijk[2]] + (e as f64 + 0.5) / s as f64 * geo.h[2][ijk[2]],
                        ];
                        if inside(p) {
                            count += 1;
                        }
                    }
                }
            }
            let frac = (count as f64 / (s * s * s) as f64).min(void[c]);
            if frac > 0.0 {
                // Mix with any earlier fill of the same material by mass.
                let old = f.volume_fraction[c];
                f.volume_fraction[c] = old + frac;
                void[c] = if frac == void[c] { 0.0 } else { void[c] - frac };
                f.density[c] = rho0;
                f.temperature[c] =
                    (f.temperature[c] * old + init.temperature * frac) / (old + frac);
                reached[c] = true;
            }
        }
        for c in 0..geo.cell_count() {
            if reached[c] {
                for n in geo.corners(geo.cell_ijk(c)) {
                    self.nodes.velocity[n] = init.velocity;
                }
            }
        }
        self.refresh_nodes();
        Ok(())
    }

    /// Set every node's velocity from `v(x)` at the node position (empty nodes get zero).
    pub fn set_velocity(&mut self, v: impl Fn([f64; 3]) -> [f64; 3]) {
        for n in 0..self.geo.node_count() {
            self.nodes.velocity[n] = v(self.node_position(n));
        }
        self.refresh_nodes();
    }

    /// Recompute node masses, zero empty nodes and constrained components, refresh the
    /// coupling fields. Call after editing the state by hand.
    pub fn refresh_nodes(&mut self) {
        self.quiet.forget();
        let geo = &self.geo;
        let cells = &self.cells;
        let mats = &self.materials;
        let mf = &mut self.material_fraction;
        let bk = &mut self.bulk_modulus;
        mf.par_iter_mut()
            .zip(bk.par_iter_mut())
            .enumerate()
            .for_each(|(c, (f, k))| {
                let fm = &cells.materials;
                (*f, *k) = coupling_fields(mats, |m| (fm[m].volume_fraction[c], fm[m].density[c]));
            });
        let cell_mass = &mut self.scratch.cell_mass_new;
        cell_mass.par_iter_mut().enumerate().for_each(|(c, mc)| {
            let v = geo.volume(geo.cell_ijk(c));
            *mc = cells
                .materials
                .iter()
                .map(|fm| fm.density[c] * fm.volume_fraction[c] * v)
                .sum();
        });
        let cell_mass = &self.scratch.cell_mass_new;
        let cutoff = &self.node_cutoff;
        let constraint = &self.constraint;
        self.nodes
            .mass
            .par_iter_mut()
            .zip(self.nodes.velocity.par_iter_mut())
            .enumerate()
            .for_each(|(n, (m, v))| {
                *m = gather_node_mass(geo, cell_mass, n);
                if *m < cutoff[n] {
                    *v = [0.0; 3];
                }
                for d in 0..3 {
                    if constraint[n][d] {
                        v[d] = 0.0;
                    }
                }
            });
    }

    /// Position of node `n` (m).
    #[inline]
    pub fn node_position(&self, n: usize) -> [f64; 3] {
        let ijk = self.geo.node_ijk(n);
        [
            self.geo.x[0][ijk[0]],
            self.geo.x[1][ijk[1]],
            self.geo.x[2][ijk[2]],
        ]
    }

    /// One whole step of length `dt` (s): [`Self::lagrangian_phase`] then [`Self::remap`].
    /// Returns the stable step for the next one.
    pub fn step(&mut self, dt: f64) -> Result<StableStep, EulerError> {
        let a = self.lagrangian_phase(dt)?;
        let b = self.remap()?;
        Ok(a.min(b))
    }

    /// The Lagrangian phase of one step of length `dt` (s); see the module docs of
    /// [`crate::lagrangian_phase`] and the time-step contract of [`crate::solver`]. Must be
    /// followed by [`Self::remap`]. Returns the stable step estimate of the updated state.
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
        let (model, mut parts) = self.split();
        let stable = lagrangian_phase::run(model, &mut parts, dt, dt_v)?;
        let torn = tensile_failure::run(model, &mut parts);
        self.torn_last_phase = torn;
        self.pending = Some(dt);
        self.last_stable = stable;
        Ok(stable)
    }

    /// The remap of one step (after [`Self::lagrangian_phase`]): three split sweeps of the
    /// cell quantities and of the nodal momentum, then the new volume fractions
    /// `φ_m = V_m / Σ V` and densities `ρ_m = M_m / (φ_m V)` ([`crate::remap`]). Returns
    /// the stable step.
    pub fn remap(&mut self) -> Result<StableStep, EulerError> {
        let dt = self.pending.take().ok_or(EulerError::PhaseOrder(
            "remap called without a Lagrangian phase",
        ))?;
        let cycle = self.cycle;
        let (model, mut parts) = self.split();
        remap::run(model, &mut parts, dt, cycle);
        self.time += dt;
        self.previous_dt = dt;
        self.cycle += 1;
        Ok(self.last_stable)
    }

    /// The solver as the stages see it: its fixed set-up beside its state and scratch.
    fn split(&mut self) -> (Model<'_>, Parts<'_>) {
        (
            Model {
                geo: &self.geo,
                materials: &self.materials,
                boundaries: &self.boundaries,
                settings: &self.settings,
                node_cutoff: &self.node_cutoff,
                constraint: &self.constraint,
                moduli: &self.moduli,
                vector_kernels: self.vector_kernels,
            },
            Parts {
                cells: &mut self.cells,
                nodes: &mut self.nodes,
                material_fraction: &mut self.material_fraction,
                bulk_modulus: &mut self.bulk_modulus,
                scratch: &mut self.scratch,
                ledger: &mut self.ledger,
                quiet: &mut self.quiet,
            },
        )
    }

    /// Stable step of the current state without stepping: `cfl · min h / (c + |v|)` over
    /// the cells holding material (bulk viscosity not included).
    pub fn stable_time_step(&self) -> StableStep {
        let geo = &self.geo;
        let cells = &self.cells;
        let mats = &self.materials;
        let vel = &self.nodes.velocity;
        let eps = self.settings.cutoff_fraction;
        let cfl = self.settings.cfl;
        (0..geo.cell_count())
            .into_par_iter()
            .map(|c| {
                let ijk = geo.cell_ijk(c);
                let mut cmax: f64 = 0.0;
                for (m, fm) in cells.materials.iter().enumerate() {
                    if fm.volume_fraction[c] >= eps {
                        cmax = cmax.max(sound_speed(&mats[m], fm.density[c]));
                    }
                }
                if cmax == 0.0 {
                    return StableStep::NONE;
                }
                let vmax = geo
                    .corners(ijk)
                    .iter()
                    .map(|&n| norm(vel[n]))
                    .fold(0.0, f64::max);
                let h = geo.size(ijk);
                let hmin = h[0].min(h[1]).min(h[2]);
                StableStep {
                    dt: cfl * hmin / (cmax + vmax),
                    cell: c,
                }
            })
            .reduce(|| StableStep::NONE, StableStep::min)
    }

    /// The grid.
    pub fn grid(&self) -> &RectilinearGrid {
        &self.grid
    }

    /// The real materials, in index order.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// Boundary conditions.
    pub fn boundaries(&self) -> &Boundaries {
        &self.boundaries
    }

    /// Numerical settings.
    pub fn settings(&self) -> &EulerSettings {
        &self.settings
    }

    /// Cell state (read).
    pub fn cells(&self) -> &CellState {
        &self.cells
    }

    /// Cell state (write). Keep `Σ φ_m + φ_void = 1`, then call [`Self::refresh_nodes`].
    /// The next step works every row of the grid, also the calm void it skips otherwise.
    pub fn cells_mut(&mut self) -> &mut CellState {
        self.quiet.forget();
        &mut self.cells
    }

    /// The temperature of each material (write) beside its volume fractions and densities
    /// (read), in material order: what a heat coupling changes. Write only where the
    /// material is present (`φ_m > 0`): a cell without the material has no temperature of
    /// it, and a step need not keep one written there. Unlike [`Self::cells_mut`] this
    /// keeps the calm rows the steps skip.
    pub fn temperatures_mut(&mut self) -> impl Iterator<Item = MaterialTemperatures<'_>> {
        self.cells
            .materials
            .iter_mut()
            .map(|f| MaterialTemperatures {
                volume_fraction: &f.volume_fraction,
                density: &f.density,
                temperature: &mut f.temperature,
            })
    }

    /// Node state (read): velocities, masses, pending external forces.
    pub fn nodes(&self) -> &NodeState {
        &self.nodes
    }

    /// Node velocities (m/s) at the last half step.
    pub fn velocities(&self) -> &[[f64; 3]] {
        &self.nodes.velocity
    }

    /// Node velocities (write), e.g. to impose an initial field; constraints are re-applied
    /// by the next Lagrangian phase, which works every row of the grid.
    pub fn velocities_mut(&mut self) -> &mut [[f64; 3]] {
        self.quiet.forget();
        &mut self.nodes.velocity
    }

    /// Lumped node masses (kg).
    pub fn node_masses(&self) -> &[f64] {
        &self.nodes.mass
    }

    /// External nodal forces (N) added by a coupling before the next Lagrangian phase;
    /// applied in its velocity update and then zeroed.
    pub fn external_forces_mut(&mut self) -> &mut [[f64; 3]] {
        &mut self.nodes.external_force
    }

    /// The node velocities (m/s) with the external forces (write, N) beside them, in one
    /// borrow.
    pub fn velocities_and_external_forces(&mut self) -> (&[[f64; 3]], &mut [[f64; 3]]) {
        (&self.nodes.velocity, &mut self.nodes.external_force)
    }

    /// Everything a coupling needs in one split borrow (see [`CouplingParts`]).
    pub fn coupling_parts(&mut self) -> CouplingParts<'_> {
        CouplingParts {
            grid: &self.grid,
            velocities: &self.nodes.velocity,
            node_masses: &self.nodes.mass,
            material_fraction: &self.material_fraction,
            weighted_bulk_modulus: &self.bulk_modulus,
            external_forces: &mut self.nodes.external_force,
        }
    }

    /// Σ of the real materials' volume fractions per cell (–).
    pub fn material_fraction(&self) -> &[f64] {
        &self.material_fraction
    }

    /// Volume-fraction-weighted tangent bulk modulus `Σ φ_m K_m` per cell (Pa).
    pub fn weighted_bulk_modulus(&self) -> &[f64] {
        &self.bulk_modulus
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Completed steps.
    pub fn cycle(&self) -> u64 {
        self.cycle
    }

    /// The interval over which a step of `dt` turns the node forces into velocity (s): the
    /// mean of the previous step and this one (half of this one at the first step), as
    /// the central-difference update has it. A force `F` held over the step gives its node
    /// the impulse `F` times this.
    pub fn velocity_interval(&self, dt: f64) -> f64 {
        if self.cycle == 0 {
            0.5 * dt
        } else {
            0.5 * (self.previous_dt + dt)
        }
    }

    /// Rows of cells (x-rows) the last step left alone: void rows with no material, moving
    /// node or external force in them or in the rows around them, calm in the step before
    /// too. Nothing in them could change, so skipping them changes no bit of the result.
    pub fn skipped_rows(&self) -> usize {
        self.quiet.skipped_rows()
    }

    /// Stable step reported by the last phase (infinite before the first step).
    pub fn last_stable_step(&self) -> StableStep {
        self.last_stable
    }

    /// Cells in which a material failed in tension (reached its spall strength) in the
    /// last Lagrangian phase ([`crate::tensile_failure`]); 0 before the first step.
    pub fn tensile_failures(&self) -> usize {
        self.torn_last_phase
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::Boundary;
    use crate::testing;

    fn small() -> EulerSolver {
        let grid = RectilinearGrid::uniform([4, 4, 6], [0.0; 3], [4e-3, 4e-3, 6e-3]);
        EulerSolver::new(
            grid,
            vec![testing::peek()],
            Boundaries::default(),
            EulerSettings::default(),
        )
        .unwrap()
    }

    #[test]
    fn bad_requests_return_typed_errors() {
        let mut e = small();
        let init = InitialState {
            velocity: [0.0; 3],
            temperature: 300.0,
        };
        assert!(matches!(
            e.fill(3, |_| true, 1, init),
            Err(EulerError::UnknownMaterial { index: 3, .. })
        ));
        assert!(matches!(
            e.step(-1.0),
            Err(EulerError::InvalidTimeStep { .. })
        ));
        assert!(matches!(
            e.step(f64::NAN),
            Err(EulerError::InvalidTimeStep { .. })
        ));
        assert!(matches!(e.remap(), Err(EulerError::PhaseOrder(_))));
        e.lagrangian_phase(1e-9).unwrap();
        assert!(matches!(
            e.lagrangian_phase(1e-9),
            Err(EulerError::PhaseOrder(_))
        ));
        let grid = RectilinearGrid::uniform([2, 2, 2], [0.0; 3], [1.0; 3]);
        let bad = EulerSettings {
            cfl: 1.5,
            ..EulerSettings::default()
        };
        assert!(matches!(
            EulerSolver::new(
                grid.clone(),
                vec![testing::peek()],
                Boundaries::default(),
                bad
            ),
            Err(EulerError::InvalidSetting { field: "cfl", .. })
        ));
        let mut torn = testing::peek();
        torn.tensile_failure = Some(coldspray_material::TensileFailure {
            spall_strength: -1.0,
        });
        assert!(matches!(
            EulerSolver::new(
                grid.clone(),
                vec![torn],
                Boundaries::default(),
                EulerSettings::default()
            ),
            Err(EulerError::InvalidMaterial {
                field: "spall strength",
                ..
            })
        ));
        assert!(matches!(
            EulerSolver::new(
                grid,
                vec![],
                Boundaries::default(),
                EulerSettings::default()
            ),
            Err(EulerError::MaterialCount { count: 0, .. })
        ));
    }

    #[test]
    fn fill_splits_cells_and_surface_height_interpolates_the_half_crossing() {
        let mut e = small();
        let init = InitialState {
            velocity: [0.0, 0.0, -1.0],
            temperature: 300.0,
        };
        e.fill(0, |x| x[2] < 2.5e-3, 4, init).unwrap();
        let f = e.volume_fraction(0).unwrap();
        let g = e.grid().clone();
        assert_eq!(f[g.cell_index(1, 1, 1)], 1.0);
        assert!((f[g.cell_index(1, 1, 2)] - 0.5).abs() < 1e-12);
        assert_eq!(f[g.cell_index(1, 1, 3)], 0.0);
        let h = e.surface_height(1, 1).unwrap();
        assert!((h - 2.5e-3).abs() < 1e-12, "{h}");
        // Nodes of filled cells move, the bottom symmetry plane holds z, empty nodes rest.
        let n_mid = g.node_index(2, 2, 2);
        assert_eq!(e.velocities()[n_mid], [0.0, 0.0, -1.0]);
        assert_eq!(e.velocities()[g.node_index(2, 2, 0)], [0.0; 3]);
        assert_eq!(e.velocities()[g.node_index(2, 2, 5)], [0.0; 3]);
        let total: f64 = e.node_masses().iter().sum();
        assert!((total - 1300.0 * 4e-3 * 4e-3 * 2.5e-3).abs() < 1e-12 * total);
    }

    #[test]
    fn constraints_follow_the_face_conditions() {
        let b = Boundaries::all(Boundary::Outflow)
            .with(0, 0, Boundary::Symmetry)
            .with(2, 0, Boundary::Fixed);
        assert_eq!(
            constrained_components(&b, [0, 3, 3], [5, 5, 5]),
            [true, false, false]
        );
        assert_eq!(constrained_components(&b, [0, 3, 0], [5, 5, 5]), [true; 3]);
        assert_eq!(constrained_components(&b, [4, 4, 4], [5, 5, 5]), [false; 3]);
    }
}
