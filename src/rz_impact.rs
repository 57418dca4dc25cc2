//! The axisymmetric (r–z) impact model: the particle's half-section of ring elements, the
//! substrate on the r–z grid and the penalty coupling of the particle's outline with it,
//! stepped in the order of [`crate::impact`], with its heat model ([`crate::rz_heat`]).
//!
//! # One step, from `t^n` to `t^{n+1}`
//!
//! As the 3D model's multi-rate step (`solver.subcycling = auto`; with it off both take the
//! smaller step):
//!
//! 1. The particle advances its stresses to `t^n` and computes its internal forces
//!    ([`RzSolid::compute_forces`]).
//! 2. The coupling moves every coupling point of the outline over the particle's last
//!    (sub)step, accumulates the penetrations and computes the forces on the outline nodes
//!    and, opposite, on the grid nodes ([`RzPenaltyCoupling::compute_in`]).
//! 3. The step `Δt = min(dt_substrate, coupling limit of the substrate side)` is chosen
//!    (and, without subcycling, the particle's `cfl · dt_particle` and coupling limit).
//! 4. The particle takes `n = ⌈Δt / h_max⌉` equal substeps over what is left of `Δt`; at
//!    each after the first, steps 1 and 2 again with the substrate held at `t^n` at its
//!    velocities predicted from its last two. The particle takes each force with the
//!    impulse `F ½(h_{k−1} + h_k)`, the substrate the same impulse shared between its
//!    updates at `t^n` and `t^{n+1}` in proportion `1 − θ : θ` (`θ = τ_k / Δt`), so the
//!    axial momentum is exchanged exactly (Benson, CMAME 99 (1992) 235–394, §4 for the
//!    coupling of a Lagrangian surface with an Eulerian mesh).
//! 5. The substrate runs its Lagrangian phase (which applies the gathered forces) and its
//!    remap over `Δt`.
//! 6. The heat step over `Δt` ([`RzImpactHeat::step`]): in coupled mode friction heat, gap
//!    conductance and conduction in both bodies; in both modes the melt watch follows the
//!    substrate's cell temperatures. In coupled mode `Δt` also stays within
//!    `THERMAL_SAFETY` of the explicit conduction's stable step.
//!
//! Volumes, masses, axial momenta and energies are those of the whole body of revolution.

use coldspray_coupling::{
    CellValues, CouplingError, CouplingSettings, CouplingStep, RzCouplingState, RzEulerSide,
    RzLagrangeSide, RzPenaltyCoupling, Window, orient_outline, rz_material_volume_inside,
};
use coldspray_euler::rz::{RzBoundaries, RzEulerSolver, RzInitialState, RzSnapshot};
use coldspray_euler::{EulerError, EulerSettings};
use coldspray_lagrange::rz::solid::RzSolidState;
use coldspray_lagrange::{LagrangeError, RzSolid, SolverSettings};
use coldspray_material::{Material, SymTensor};
use coldspray_mesh::{QuadMesh, RectilinearGrid, RzGrid};
use coldspray_thermal::{MeltWatch, ThermalError};

use crate::heat::{CoolingPlan, CoolingReport, HeatAccount, HeatSettings, HeatState};
use crate::impact::{ModelEnergies, THERMAL_SAFETY};
use crate::rz_heat::{RzBodies, RzImpactHeat};

/// Everything the r–z model is built from (SI units).
#[derive(Clone, Debug)]
pub struct RzImpactSetup {
    /// Particle half-section centred at the origin (the model lifts it above the substrate).
    pub particle: QuadMesh,
    /// Particle material.
    pub particle_material: Material,
    /// Impact speed (m/s), along −z.
    pub velocity: f64,
    /// Initial particle temperature (K).
    pub particle_temperature: f64,
    /// Substrate grid; the substrate fills `z ≤ 0`, void above.
    pub grid: RzGrid,
    /// Substrate material.
    pub substrate_material: Material,
    /// Initial substrate temperature (K).
    pub substrate_temperature: f64,
    /// Distance between the particle's lowest point and the substrate at the start (m).
    pub gap: f64,
    /// Courant number applied to the particle's stable step (the substrate applies its own).
    pub cfl: f64,
    /// Whether the particle takes substeps inside the substrate's step (multi-rate, as
    /// [`crate::impact`]) or both take one common step.
    pub subcycling: bool,
    /// Particle solver settings.
    pub lagrange: SolverSettings,
    /// Substrate solver settings.
    pub euler: EulerSettings,
    /// Substrate boundary conditions (outer radius, bottom, top).
    pub boundaries: RzBoundaries,
    /// Coupling settings.
    pub coupling: CouplingSettings,
    /// Heat paths (friction heat, conduction, gap conductance); the symmetry flags are
    /// unused (the axis needs no condition).
    pub heat: HeatSettings,
}

/// A failure of the r–z model, naming the part that failed.
#[derive(Debug, thiserror::Error)]
pub enum RzImpactError {
    /// The particle solver failed.
    #[error("particle: {0}")]
    Particle(#[from] LagrangeError),
    /// The substrate solver failed.
    #[error("substrate: {0}")]
    Substrate(#[from] EulerError),
    /// The coupling failed.
    #[error("coupling: {0}")]
    Coupling(#[from] CouplingError),
    /// The heat model failed.
    #[error("heat: {0}")]
    Thermal(#[from] ThermalError),
    /// The particle mesh has no outline to couple.
    #[error("the particle mesh has no outline to couple")]
    NoSurface,
    /// One substrate step would take more than [`MAX_SUBSTEPS`] particle substeps.
    #[error(
        "the particle's step collapsed to {dt:e} s against the substrate's {substrate_dt:e} s \
         (more than {MAX_SUBSTEPS} substeps) at cycle {cycle}"
    )]
    Substeps {
        /// The particle's step (s).
        dt: f64,
        /// The substrate's step (s).
        substrate_dt: f64,
        /// Cycle.
        cycle: u64,
    },
    /// The chosen step is not positive and finite.
    #[error("the time step collapsed to {dt:e} s at cycle {cycle}")]
    TimeStep {
        /// Step (s).
        dt: f64,
        /// Cycle.
        cycle: u64,
    },
    /// A snapshot array does not fit the model (a snapshot of another mesh or grid).
    #[error("snapshot {what} has length {got}, the model {expected}")]
    Snapshot {
        /// The array.
        what: &'static str,
        /// Its length in the snapshot.
        got: usize,
        /// The model's.
        expected: usize,
    },
}

pub use crate::subcycle::MAX_SUBSTEPS;
use crate::subcycle::{SubcycleHistory, Subcycled, add_forces, coupled_step};

/// What one r–z step did: the 3D model's record of a step, since both models take the
/// same subcycled step.
pub type RzImpactStep = crate::impact::ImpactStep;

/// Everything of an [`RzImpactModel`] that changes during a run: the model is rebuilt from
/// its case, then [`RzImpactModel::restore`] pours this back in. A checkpoint holds it in
/// the postcard encoding of this derived serialization (field order is the layout).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RzImpactSnapshot {
    /// The particle.
    pub solid: RzSolidState,
    /// The substrate.
    pub substrate: RzSnapshot,
    /// The coupling.
    pub coupling: RzCouplingState,
    /// The heat model.
    pub heat: HeatState,
    /// Substrate stable step for the next step (s).
    pub substrate_dt: f64,
    /// The substrate's node velocities of the step before and that step's velocity
    /// interval (s), the history of the predicted velocities.
    pub previous_velocities: Vec<[f64; 2]>,
    /// See `previous_velocities`.
    pub previous_interval: f64,
    /// Impulses on their way to the substrate's grid nodes (N s).
    pub pending: Vec<[f64; 2]>,
    /// Simulated time (s).
    pub time: f64,
    /// Completed steps.
    pub cycle: u64,
    /// Coupling summary of the last step.
    pub last: CouplingStep,
}

/// The r–z coupled model.
pub struct RzImpactModel {
    /// The particle.
    pub solid: RzSolid,
    /// The substrate.
    pub substrate: RzEulerSolver,
    coupling: RzPenaltyCoupling,
    segments: Vec<[usize; 2]>,
    connectivity: Vec<[usize; 4]>,
    lagrange_forces: Vec<[f64; 2]>,
    /// `Σ φ_m` and `Σ φ_m K_m` per cell at `t^n` (scratch of the coupling).
    fraction: Vec<f64>,
    bulk: Vec<f64>,
    /// The grid as a one-cell-thick 3D slab, for the melt depth along the axial lines.
    slab: RectilinearGrid,
    heat: RzImpactHeat,
    cfl: f64,
    subcycling: bool,
    /// The substrate's velocity history and the impulses of the particle's substeps still
    /// to reach it.
    history: SubcycleHistory<2>,
    substrate_dt: f64,
    time: f64,
    cycle: u64,
    last: CouplingStep,
    radius: f64,
    substrate_initial: f64,
    initial_momentum: f64,
}

impl RzImpactModel {
    /// Build the model: particle above the substrate surface moving down, substrate at rest.
    pub fn new(setup: RzImpactSetup) -> Result<RzImpactModel, RzImpactError> {
        let mut mesh = setup.particle;
        let lo = mesh
            .nodes
            .iter()
            .map(|p| p[1])
            .fold(f64::INFINITY, f64::min);
        let hi = mesh
            .nodes
            .iter()
            .map(|p| p[1])
            .fold(f64::NEG_INFINITY, f64::max);
        mesh.translate_axial(setup.gap - lo);
        let radius = 0.5 * (hi - lo);
        let mut solid = RzSolid::new(&mesh, setup.particle_material, setup.lagrange)?;
        solid.set_velocity([0.0, -setup.velocity]);
        solid.set_temperature(setup.particle_temperature);
        let segments = orient_outline(solid.positions(), solid.outline())?;
        if segments.is_empty() {
            return Err(RzImpactError::NoSurface);
        }
        let mut substrate = RzEulerSolver::new(
            setup.grid,
            vec![setup.substrate_material],
            setup.boundaries,
            setup.euler,
        )?;
        substrate.fill(
            0,
            |p| p[1] <= 0.0,
            1,
            RzInitialState {
                velocity: [0.0; 2],
                temperature: setup.substrate_temperature,
            },
        )?;
        let coupling = RzPenaltyCoupling::new(&segments, solid.node_count(), setup.coupling)?;
        let grid = substrate.grid().clone();
        let slab = RectilinearGrid {
            x: grid.r.clone(),
            y: vec![0.0, 1.0],
            z: grid.z.clone(),
        };
        let fraction = substrate.material_fraction();
        let heat = RzImpactHeat::new(
            setup.heat, &solid, &substrate, &coupling, &segments, &fraction,
        )?;
        let substrate_dt = substrate.stable_time_step().dt;
        let c0 = substrate.conservation();
        let substrate_initial = c0.kinetic_energy + c0.internal_energy;
        let initial_momentum = solid.axial_momentum() + c0.axial_momentum;
        let n = fraction.len();
        let history = SubcycleHistory::new(substrate.velocities());
        Ok(RzImpactModel {
            lagrange_forces: vec![[0.0; 2]; solid.node_count()],
            connectivity: solid.connectivity(),
            solid,
            substrate,
            coupling,
            segments,
            fraction,
            bulk: vec![0.0; n],
            slab,
            heat,
            cfl: setup.cfl,
            subcycling: setup.subcycling,
            history,
            substrate_dt,
            time: 0.0,
            cycle: 0,
            last: CouplingStep::default(),
            radius,
            substrate_initial,
            initial_momentum,
        })
    }

    /// One coupled step (module documentation); returns the step taken.
    pub fn step(&mut self) -> Result<RzImpactStep, RzImpactError> {
        let taken = coupled_step(self, self.cfl, self.subcycling)?;
        self.time += taken.dt;
        self.cycle += 1;
        self.last = taken.coupling;
        Ok(taken)
    }

    /// `Σ φ_m` and `Σ φ_m K_m` of every cell from the substrate now.
    fn refresh_fields(&mut self) {
        for (c, (f, k)) in self.fraction.iter_mut().zip(&mut self.bulk).enumerate() {
            (*f, *k) = self.substrate.coupling_fields(c);
        }
    }

    /// The coupling over the particle's last step, with the substrate as it stands; its
    /// forces wait in the coupling for the scatter.
    fn couple(&mut self, window: Window, predicted: bool) -> Result<CouplingStep, RzImpactError> {
        if !predicted {
            self.refresh_fields();
        }
        let lag = RzLagrangeSide {
            positions: self.solid.positions(),
            velocities: self.solid.velocities(),
            masses: self.solid.masses(),
            segments: &self.segments,
        };
        let shear = |c: usize| shear_strength(&self.substrate, c);
        let eul = RzEulerSide {
            grid: self.substrate.grid(),
            velocities: if predicted {
                &self.history.predicted
            } else {
                self.substrate.velocities()
            },
            masses: self.substrate.node_masses(),
            inertia: self.substrate.node_masses(),
            material_fraction: &self.fraction,
            weighted_bulk_modulus: &self.bulk,
            shear_strength: CellValues(&shear),
        };
        Ok(self
            .coupling
            .compute_in(&lag, &eul, self.solid.last_dt(), window)?)
    }

    /// The substrate's step limit (s): its own stable step, the conduction's and the
    /// coupling's on the substrate side (from the last coupling evaluation).
    fn substrate_limit(&self) -> f64 {
        self.substrate_dt
            .min(THERMAL_SAFETY * self.heat.stable_time_step())
            .min(self.last.euler_dt)
    }

    /// The step the next [`RzImpactModel::step`] would take from the present state and the
    /// particle's (sub)step in it (s).
    pub fn planned_step(&mut self) -> Result<(f64, f64), RzImpactError> {
        let estimate = self.solid.compute_forces()?;
        let particle = (self.cfl * estimate.dt).min(self.last.lagrange_dt);
        let mut substrate = self.substrate_limit();
        if !self.subcycling {
            substrate = substrate.min(particle);
        }
        Ok((substrate, particle.min(substrate)))
    }

    /// The energy account of the whole body of revolution now (sums in a fixed order), as
    /// [`crate::impact::ImpactModel::energies`].
    pub fn energies(&self) -> ModelEnergies {
        let p = self.solid.energies();
        let c = self.substrate.conservation();
        let k = self.coupling.energies();
        let mut e = ModelEnergies {
            particle_kinetic_j: p.kinetic,
            particle_internal_j: p.internal,
            particle_plastic_j: p.plastic_work,
            particle_hourglass_j: p.hourglass,
            particle_bulk_viscosity_j: p.bulk_viscosity,
            substrate_kinetic_j: c.kinetic_energy,
            substrate_internal_j: c.internal_energy,
            substrate_plastic_j: c.plastic_work,
            substrate_hourglass_j: c.hourglass_work,
            substrate_remap_loss_j: c.remap_kinetic_loss,
            boundary_work_j: c.boundary_work,
            outflow_j: c.outflow_energy,
            contact_j: k.contact_work,
            friction_j: k.friction_dissipated,
            heat_j: self.solid.material().inelastic_heat_fraction * p.plastic_work
                + self.substrate.materials()[0].inelastic_heat_fraction * c.plastic_work
                + k.friction_dissipated,
            initial_j: p.initial + self.substrate_initial,
            error: 0.0,
        };
        let total = e.particle_kinetic_j
            + e.particle_internal_j
            + e.particle_hourglass_j
            + e.particle_bulk_viscosity_j
            + e.substrate_kinetic_j
            + e.substrate_internal_j
            + e.substrate_hourglass_j
            + e.substrate_remap_loss_j
            + e.contact_j;
        let expected = e.initial_j + e.boundary_work_j - e.outflow_j;
        e.error = if e.initial_j > 0.0 {
            (total - expected).abs() / e.initial_j
        } else {
            0.0
        };
        e
    }

    /// Axial momentum of particle and substrate now (with the impulses of the last step's
    /// substeps still on their way to the substrate), and what the initial momentum with
    /// the boundaries' impulses, the outflow and the cut-off predicts (kg m/s): equal to
    /// round-off, the coupling's forces being equal and opposite.
    pub fn axial_momentum(&self) -> (f64, f64) {
        let c = self.substrate.conservation();
        let in_flight: f64 = self.history.pending.iter().map(|p| p[1]).sum();
        let now = self.solid.axial_momentum() + c.axial_momentum + in_flight;
        let expected =
            self.initial_momentum + c.boundary_impulse - c.outflow_momentum - c.cutoff_momentum;
        (now, expected)
    }

    /// Height of the substrate surface on the impact axis (m, negative below the original
    /// surface): in the column of cells next to the axis, where the material fraction falls
    /// through one half ([`RzEulerSolver::surface_height`]); the grid's bottom when the
    /// column holds no material.
    pub fn surface_height_on_axis(&self) -> f64 {
        self.substrate
            .surface_height(0)
            .unwrap_or(self.substrate.grid().z[0])
    }

    /// Crater depth (m): how far the substrate surface on the impact axis lies below the
    /// original surface, zero or positive.
    pub fn crater_depth(&self) -> f64 {
        (-self.surface_height_on_axis()).max(0.0)
    }

    /// Lowest point of the particle's outline below the original surface (m; negative above
    /// it), as the lowest mid-point of its segments (the r–z counterpart of the 3D facet
    /// centroids).
    pub fn particle_penetration(&self) -> f64 {
        let x = self.solid.positions();
        -self
            .segments
            .iter()
            .map(|&[a, b]| 0.5 * (x[a][1] + x[b][1]))
            .fold(f64::INFINITY, f64::min)
    }

    /// Mass-averaged axial velocity of the particle (m/s), positive away from the substrate.
    pub fn particle_velocity(&self) -> f64 {
        let m: f64 = self.solid.masses().iter().sum();
        self.solid.axial_momentum() / m
    }

    /// Least substrate material volume inside the particle the cell data allow, as a
    /// fraction of the particle's volume (3² samples per element).
    pub fn leakage_fraction(&self) -> f64 {
        rz_material_volume_inside(
            self.substrate.grid(),
            &self.fraction,
            self.solid.positions(),
            &self.connectivity,
            3,
        )
        .fraction()
    }

    /// Fraction of the particle's volume below the original surface (–), from its elements'
    /// centroids.
    pub fn embedded_fraction(&self) -> f64 {
        let x = self.solid.positions();
        let v = self.solid.element_volumes();
        let (mut below, mut total) = (0.0, 0.0);
        for (e, conn) in self.connectivity.iter().enumerate() {
            let z: f64 = conn.iter().map(|&n| x[n][1]).sum::<f64>() / 4.0;
            total += v[e];
            if z < 0.0 {
                below += v[e];
            }
        }
        if total > 0.0 { below / total } else { 0.0 }
    }

    /// Highest cell temperature of the substrate in cells at least half full (K).
    pub fn max_substrate_temperature(&self) -> f64 {
        self.heat.melt().hottest()
    }

    /// Volume of substrate at or above its melting point now (m³).
    pub fn melted_volume_now(&self) -> f64 {
        self.heat.melted_volume_at(&self.fraction)
    }

    /// The melt depth now (m), the largest thickness of melted substrate along z in any
    /// column, kept as the largest so far.
    pub fn melt_depth_now(&mut self) -> Result<f64, RzImpactError> {
        Ok(self
            .heat
            .melt_mut()
            .melt_depth(&self.slab, &self.fraction)?)
    }

    /// The melt bookkeeping.
    pub fn melt(&self) -> &MeltWatch {
        self.heat.melt()
    }

    /// Heat exchanged so far (J, whole body of revolution).
    pub fn heat_account(&self) -> HeatAccount {
        self.heat.account()
    }

    /// Cooling after the impact ([`RzImpactHeat::cool`]): conduction alone with the
    /// implicit steps of `plan`; the mechanics stay frozen.
    pub fn cool(&mut self, plan: CoolingPlan) -> Result<CoolingReport, RzImpactError> {
        let (heat, bodies) = self.heat_and_bodies();
        Ok(heat.cool(bodies, plan)?)
    }

    /// Volume-averaged equivalent plastic strain of each substrate cell (–).
    pub fn substrate_plastic_strain(&self) -> Vec<f64> {
        self.substrate.plastic_strain_field()
    }

    /// A snapshot of the state that changes during a run (between steps).
    pub fn state(&self) -> Result<RzImpactSnapshot, RzImpactError> {
        Ok(RzImpactSnapshot {
            solid: self.solid.state(),
            substrate: self.substrate.state()?,
            coupling: self.coupling.state(),
            heat: self.heat.state(),
            substrate_dt: self.substrate_dt,
            previous_velocities: self.history.previous_velocities.clone(),
            previous_interval: self.history.previous_interval,
            pending: self.history.pending.clone(),
            time: self.time,
            cycle: self.cycle,
            last: self.last,
        })
    }

    /// The heat model and the bodies it works on.
    fn heat_and_bodies(&mut self) -> (&mut RzImpactHeat, RzBodies<'_>) {
        let bodies = RzBodies {
            solid: &mut self.solid,
            substrate: &mut self.substrate,
            coupling: &self.coupling,
            segments: &self.segments,
            phi: &self.fraction,
        };
        (&mut self.heat, bodies)
    }

    /// Pour a snapshot into a model built from the same case; a snapshot of another mesh
    /// or grid is refused with the array that does not fit (the model may then be partly
    /// restored: build it anew).
    pub fn restore(&mut self, s: RzImpactSnapshot) -> Result<(), RzImpactError> {
        let expected = self.history.pending.len();
        for (what, got) in [
            ("previous velocities", s.previous_velocities.len()),
            ("pending impulses", s.pending.len()),
        ] {
            if got != expected {
                return Err(RzImpactError::Snapshot {
                    what,
                    got,
                    expected,
                });
            }
        }
        self.solid.restore(s.solid)?;
        self.substrate.restore(s.substrate)?;
        self.coupling.restore(s.coupling)?;
        self.heat.restore(s.heat)?;
        self.substrate_dt = s.substrate_dt;
        self.history.previous_velocities = s.previous_velocities;
        self.history.previous_interval = s.previous_interval;
        self.history.pending = s.pending;
        self.time = s.time;
        self.cycle = s.cycle;
        self.last = s.last;
        self.refresh_fields();
        Ok(())
    }

    /// The substrate's material fraction `Σ φ_m` per cell as the last coupling step read it.
    pub fn material_fraction(&self) -> &[f64] {
        &self.fraction
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Completed steps.
    pub fn cycle(&self) -> u64 {
        self.cycle
    }

    /// The coupling summary of the last step.
    pub fn last_coupling(&self) -> CouplingStep {
        self.last
    }

    /// The coupling.
    pub fn coupling(&self) -> &RzPenaltyCoupling {
        &self.coupling
    }

    /// The coupled outline segments of the particle (the body on their left).
    pub fn segments(&self) -> &[[usize; 2]] {
        &self.segments
    }

    /// The particle's elements (counter-clockwise node quadruples).
    pub fn connectivity(&self) -> &[[usize; 4]] {
        &self.connectivity
    }

    /// Half the particle's initial height (its radius) (m).
    pub fn particle_radius(&self) -> f64 {
        self.radius
    }
}

impl Subcycled<2> for RzImpactModel {
    type Error = RzImpactError;

    fn particle_forces(&mut self) -> Result<f64, RzImpactError> {
        Ok(self.solid.compute_forces()?.dt)
    }

    fn couple(&mut self, window: Window, predicted: bool) -> Result<CouplingStep, RzImpactError> {
        RzImpactModel::couple(self, window, predicted)
    }

    /// The substrate's own limit and the coupling's on the substrate side now.
    fn substrate_limit(&self, coupling: &CouplingStep) -> f64 {
        RzImpactModel::substrate_limit(self).min(coupling.euler_dt)
    }

    fn particle_last_dt(&self) -> f64 {
        self.solid.last_dt()
    }

    fn velocity_interval(&self, dt: f64) -> f64 {
        self.substrate.velocity_interval(dt)
    }

    fn history(&mut self) -> (&[[f64; 2]], &mut [[f64; 2]], &mut SubcycleHistory<2>) {
        let (velocities, forces) = self.substrate.velocities_and_external_forces();
        (velocities, forces, &mut self.history)
    }

    fn scatter(&mut self, now: f64, later: Option<f64>) -> Result<(), RzImpactError> {
        self.lagrange_forces.iter_mut().for_each(|f| *f = [0.0; 2]);
        self.coupling.scatter_lagrange(&mut self.lagrange_forces)?;
        self.coupling
            .scatter_euler(self.substrate.external_forces_mut(), now)?;
        if let Some(later) = later {
            self.coupling
                .scatter_euler(&mut self.history.pending, later)?;
        }
        add_forces(self.solid.external_forces_mut(), &self.lagrange_forces);
        Ok(())
    }

    fn advance_particle(&mut self, h: f64) -> Result<(), RzImpactError> {
        Ok(self.solid.advance(h)?)
    }

    fn advance_substrate(&mut self, dt: f64) -> Result<(), RzImpactError> {
        self.substrate_dt = self.substrate.step(dt)?.dt;
        self.refresh_fields();
        let (heat, bodies) = self.heat_and_bodies();
        heat.step(bodies, dt)?;
        Ok(())
    }

    fn time_step_error(&self, dt: f64) -> RzImpactError {
        RzImpactError::TimeStep {
            dt,
            cycle: self.cycle,
        }
    }

    fn substeps_error(&self, dt: f64, substrate_dt: f64) -> RzImpactError {
        RzImpactError::Substeps {
            dt,
            substrate_dt,
            cycle: self.cycle,
        }
    }
}

/// Shear flow stress of the substrate in cell `c`, `Σ φ_m σ_m/√3` (Pa), as the 3D model's:
/// for each material the larger of its von Mises stress now and its flow stress at its
/// plastic strain and temperature and the reference rate. The r–z deviator
/// `[s_rr, s_zz, s_θθ, s_rz]` is the 3D one with `s_rθ = s_zθ = 0`.
fn shear_strength(substrate: &RzEulerSolver, c: usize) -> f64 {
    let cells = substrate.cells();
    let mut tau = 0.0;
    for (m, fm) in substrate.materials().iter().zip(&cells.materials) {
        let phi = fm.volume_fraction[c];
        if phi <= 0.0 {
            continue;
        }
        let s = &fm.stress;
        let vm = SymTensor([s[0][c], s[1][c], s[2][c], s[3][c], 0.0, 0.0]).von_mises();
        let flow = m
            .flow_stress(fm.plastic_strain[c], 0.0, fm.temperature[c])
            .yield_stress;
        tau += phi * vm.max(flow) / 3f64.sqrt();
    }
    tau
}
