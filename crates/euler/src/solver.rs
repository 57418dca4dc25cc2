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
use crate::geometry::Geometry;
use crate::par::CHUNK;
use crate::quiet::Quiet;
use crate::settings::EulerSettings;
use crate::state::{CellState, MAX_MATERIALS, MaterialFields, NodeState, SPECIFIC};

/// Width of the per-node diagnostic records and of the reduction partials.
pub(crate) const DIAG: usize = 10;

/// Per-cell force ingredients of the Lagrangian phase: the forces of the cell on its
/// corners and its impedances.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct CellForce {
    /// Force on corner `a` by component, `corner[i][a]` (N): a quarter of the
    /// volume-fraction-weighted Cauchy stress (with bulk viscosity) times the areas of the
    /// faces through the corner, and the hourglass resistance.
    pub corner: [[f64; 8]; 3],
    /// Mixture impedances `Σ φ ρ c_p`, `Σ φ ρ c_s` (Pa·s/m).
    pub impedance: [f64; 2],
}

/// Remap buffers of one material: conserved volume and mass, and the next-sweep copies.
#[derive(Clone, Debug)]
pub(crate) struct RemapMaterial {
    pub vol: Vec<f64>,
    pub mass: Vec<f64>,
    pub next_vol: Vec<f64>,
    pub next_mass: Vec<f64>,
    pub next_q: [Vec<f64>; SPECIFIC],
    /// Current volume fraction in the sweep.
    pub frac: Vec<f64>,
    /// PLIC plane per cell `[n0, n1, n2, alpha]`, NaN in a mixed cell with no plane; set
    /// only in the cells that are mixed in the current sweep (stale elsewhere, never read).
    pub plane: Vec<[f64; 4]>,
    /// EOS pressure at the start of the Lagrangian phase (Pa).
    pub pressure: Vec<f64>,
}

impl RemapMaterial {
    fn new(n: usize) -> Self {
        RemapMaterial {
            vol: vec![0.0; n],
            mass: vec![0.0; n],
            next_vol: vec![0.0; n],
            next_mass: vec![0.0; n],
            next_q: std::array::from_fn(|_| vec![0.0; n]),
            frac: vec![0.0; n],
            plane: vec![[f64::NAN; 4]; n],
            pressure: vec![0.0; n],
        }
    }
}

/// Scratch space owned by the solver and reused every step (no allocation in the step).
#[derive(Clone, Debug)]
pub(crate) struct Scratch {
    pub force: Vec<CellForce>,
    pub remap: Vec<RemapMaterial>,
    pub void_vol: Vec<f64>,
    pub next_void: Vec<f64>,
    pub cell_mass_new: Vec<f64>,
    pub flux_lo: Vec<f64>,
    pub flux_hi: Vec<f64>,
    pub touched: Vec<bool>,
    /// Cells a sweep copied unchanged (see the cell sweep).
    pub copied: Vec<bool>,
    /// Per-cell diagnostics of a phase: plastic work, hourglass work (J).
    pub cell_diag: Vec<[f64; 2]>,
    pub mesh_velocity: Vec<[f64; 3]>,
    pub next_velocity: Vec<[f64; 3]>,
    pub node_mass_old: Vec<f64>,
    pub node_mass_new: Vec<f64>,
    /// Per-node diagnostics of a phase (meaning set by the phase).
    pub node_diag: Vec<[f64; DIAG]>,
    /// Which `node_diag` records a momentum sweep wrote (the others are zero).
    pub node_diag_set: Vec<bool>,
    /// Per-line state of the momentum sweeps.
    pub node_lines: Vec<crate::momentum_remap::NodeLine>,
    pub partials: Vec<[f64; DIAG]>,
    pub partials2: Vec<[f64; 2]>,
    /// Per-chunk external impulses of the velocity update.
    pub impulse_partials: Vec<[f64; 3]>,
    /// Face records of the sweeps: two rows of faces per sheet.
    pub faces: Vec<f64>,
    /// What crossed the end faces of a sweep, both ends, for the ledger.
    pub end_flux: Vec<crate::cell_remap::EndFlux>,
    /// Per x-row of cells: whether a cell of it is mixed (a cell sweep's fractions).
    pub row_mixed: Vec<bool>,
    /// The rows with a mixed cell, in order (capacity: every row).
    pub mixed_rows: Vec<usize>,
}

/// Running totals since the start (the conservation ledger).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct Ledger {
    pub outflow_mass: [f64; MAX_MATERIALS],
    pub outflow_momentum: [f64; 3],
    pub outflow_kinetic: f64,
    pub outflow_internal: f64,
    pub boundary_impulse: [f64; 3],
    pub external_impulse: [f64; 3],
    pub cutoff_momentum: [f64; 3],
    pub cutoff_kinetic: f64,
    pub external_work: f64,
    pub boundary_work: f64,
    pub plastic_work: f64,
    pub hourglass_work: f64,
    pub remap_kinetic_loss: f64,
    pub constraint_kinetic: f64,
}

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

/// Stable-step estimate of a kernel: `dt` and the cell that limits it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StableStep {
    /// Largest stable step (s); infinite when the grid holds no material.
    pub dt: f64,
    /// Limiting cell (`usize::MAX` if none).
    pub cell: usize,
}

impl StableStep {
    pub(crate) const NONE: StableStep = StableStep {
        dt: f64::INFINITY,
        cell: usize::MAX,
    };

    /// The smaller of two estimates (ties by the lower cell index: deterministic).
    #[inline]
    pub(crate) fn min(self, o: StableStep) -> StableStep {
        if o.dt < self.dt || (o.dt == self.dt && o.cell < self.cell) {
            o
        } else {
            self
        }
    }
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
    pub(crate) moduli: [crate::lagrangian_phase::Moduli; MAX_MATERIALS],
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
        let chunks = nc.max(nn).div_ceil(CHUNK);
        let quiet = Quiet::new(geo.n);
        let scratch = Scratch {
            force: vec![CellForce::default(); nc],
            remap: (0..materials.len())
                .map(|_| RemapMaterial::new(nc))
                .collect(),
            void_vol: vec![0.0; nc],
            next_void: vec![0.0; nc],
            cell_mass_new: vec![0.0; nc],
            flux_lo: vec![0.0; nc],
            flux_hi: vec![0.0; nc],
            touched: vec![false; nc],
            copied: vec![false; nc],
            cell_diag: vec![[0.0; 2]; nc],
            mesh_velocity: vec![[0.0; 3]; nn],
            next_velocity: vec![[0.0; 3]; nn],
            node_mass_old: vec![0.0; nn],
            node_mass_new: vec![0.0; nn],
            node_diag: vec![[0.0; DIAG]; nn],
            node_diag_set: vec![false; nn],
            node_lines: vec![
                crate::momentum_remap::NodeLine::default();
                crate::cell_remap::max_lines(geo.nn)
            ],
            partials: vec![[0.0; DIAG]; chunks],
            partials2: vec![[0.0; 2]; chunks],
            impulse_partials: vec![[0.0; 3]; chunks],
            faces: vec![0.0; crate::cell_remap::face_buffer_len(geo.n, materials.len())],
            end_flux: vec![[0.0; 2 * MAX_MATERIALS]; 2 * crate::cell_remap::max_lines(geo.n)],
            row_mixed: vec![false; geo.n[1] * geo.n[2]],
            mixed_rows: Vec::with_capacity(geo.n[1] * geo.n[2]),
        };
        Ok(EulerSolver {
            moduli: crate::lagrangian_phase::Moduli::all(&materials),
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

/// `Σ φ_m` and `Σ φ_m K_m` of one cell, the fields a coupling reads, from each material's
/// `(φ_m, ρ_m)` given by `at(m)`; `K_m` is the tangent bulk modulus at `ρ_m`.
#[inline]
pub(crate) fn coupling_fields(mats: &[Material], at: impl Fn(usize) -> (f64, f64)) -> (f64, f64) {
    let mut s = 0.0;
    let mut kk = 0.0;
    for (m, mat) in mats.iter().enumerate() {
        let (phi, rho) = at(m);
        s += phi;
        if phi > 0.0 {
            kk += phi * mat.eos.tangent_bulk_modulus(rho / mat.density);
        }
    }
    (s, kk)
}

/// Node mass gathered from the cell masses: an eighth of each adjacent cell.
#[inline]
pub(crate) fn gather_node_mass(geo: &Geometry, cell_mass: &[f64], n: usize) -> f64 {
    gather_node_mass_at(geo, cell_mass, geo.node_ijk(n))
}

/// [`gather_node_mass`] of the node with indices `nijk`.
#[inline]
pub(crate) fn gather_node_mass_at(geo: &Geometry, cell_mass: &[f64], nijk: [usize; 3]) -> f64 {
    if (0..3).all(|d| nijk[d] >= 1 && nijk[d] < geo.n[d]) {
        // Interior node: the eight cells in the loop order below.
        let (sy, sz) = (geo.n[0], geo.n[0] * geo.n[1]);
        let c = geo.cell([nijk[0] - 1, nijk[1] - 1, nijk[2] - 1]);
        let m = &cell_mass[c..=c + sz + sy + 1];
        let s =
            0.0 + m[0] + m[1] + m[sy] + m[sy + 1] + m[sz] + m[sz + 1] + m[sz + sy] + m[sz + sy + 1];
        return 0.125 * s;
    }
    let lo = [
        nijk[0].saturating_sub(1),
        nijk[1].saturating_sub(1),
        nijk[2].saturating_sub(1),
    ];
    let hi = [
        nijk[0].min(geo.n[0] - 1),
        nijk[1].min(geo.n[1] - 1),
        nijk[2].min(geo.n[2] - 1),
    ];
    let mut m = 0.0;
    for k in lo[2]..=hi[2] {
        for j in lo[1]..=hi[1] {
            let row = geo.n[0] * (j + geo.n[1] * k);
            for i in lo[0]..=hi[0] {
                m += cell_mass[row + i];
            }
        }
    }
    0.125 * m
}

/// Longitudinal sound speed `sqrt((K_t + 4G/3)/ρ)` at density `rho` (m/s).
#[inline]
pub(crate) fn sound_speed(m: &Material, rho: f64) -> f64 {
    let k = m.eos.tangent_bulk_modulus(rho / m.density);
    ((k + 4.0 / 3.0 * m.shear_modulus()) / rho).sqrt()
}

#[inline]
pub(crate) fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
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
