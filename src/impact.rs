//! The coupled Eulerian–Lagrangian impact model: a Lagrangian particle, an Eulerian
//! substrate and the penalty coupling between them, stepped in a fixed order.
//!
//! # One step, from `t^n` to `t^{n+1}`
//!
//! The step is multi-rate: the substrate, which holds almost all of the work, takes its own
//! stable step and the particle as many substeps inside it as its own smaller stable step
//! needs (`solver.subcycling = auto`); with subcycling off both take the smaller one.
//!
//! 1. The particle advances its stresses to `t^n` and computes its internal forces.
//! 2. The coupling moves every coupling point over the particle's last (sub)step,
//!    accumulates the penetrations and computes the forces on the particle's surface nodes
//!    and, opposite, on the substrate's grid nodes.
//! 3. The step `Δt = min(dt_substrate, thermal limit, coupling limit of the substrate
//!    side)` is chosen (and, without subcycling, the particle's `cfl · dt_particle` and
//!    coupling limit).
//! 4. The particle takes `n = ⌈Δt / h_max⌉` equal substeps over what is left of `Δt`
//!    (`h_max` the smaller of `cfl · dt_particle` and the coupling limit of the particle
//!    side, re-chosen at every substep). At each, after the first, steps 1 and 2 are done
//!    again with the substrate held at `t^n`: its masses, and its velocities predicted over
//!    the step from its last two (the first substep covers the particle's last substep of
//!    the step before, at the velocities the substrate holds). The forces are evaluated at
//!    every substep. The particle takes each at once with the impulse `F ½(h_{k−1} + h_k)`;
//!    the substrate gets the same impulse, shared between its updates at `t^n` and
//!    `t^{n+1}` in proportion `1 − θ : θ` to where in the step it acts (`θ = τ_k / Δt`,
//!    `τ_k` the substep's start after `t^n`),
//!    so that the impulses are centred in time and momentum is exchanged exactly (the part
//!    still on its way is [`ImpactModel::momentum_in_flight`]). The friction heat of the
//!    substeps adds up.
//! 5. The substrate runs its Lagrangian phase (which applies the gathered forces) and its
//!    remap over `Δt`; the heat model takes the step.
//!
//! The model owns no physics of its own: each crate does its part and this module only
//! calls them in order and measures the results (crater, penetration, rebound: the
//! `measures` module).

use coldspray_coupling::{
    CellValues, CouplingError, CouplingSettings, CouplingState, CouplingStep, EulerSide,
    LagrangeSide, PenaltyCoupling, Window,
};
use coldspray_euler::{
    Boundaries, Boundary, EulerError, EulerSettings, EulerSnapshot, EulerSolver, InitialState,
};
use coldspray_lagrange::{Axis, LagrangeError, Solid, SolidState, SolverSettings};
use coldspray_material::{Material, SymTensor};
use coldspray_mesh::{HexMesh, RectilinearGrid, Symmetry};
use coldspray_thermal::ThermalError;

use crate::heat::{CoolingPlan, CoolingReport, HeatSettings, HeatState, ImpactHeat};

mod measures;

/// Everything the coupled model is built from (SI units).
#[derive(Clone, Debug)]
pub struct ImpactSetup {
    /// Particle mesh centred at the origin (the model lifts it above the substrate).
    pub particle: HexMesh,
    /// Particle material.
    pub particle_material: Material,
    /// Impact speed (m/s), along −z.
    pub velocity: f64,
    /// Initial particle temperature (K).
    pub particle_temperature: f64,
    /// Substrate grid; the substrate fills `z ≤ 0`, void above.
    pub grid: RectilinearGrid,
    /// Substrate material.
    pub substrate_material: Material,
    /// Box `[min, max]` (m) the substrate is cut to, inside `z ≤ 0`; `None` fills the whole
    /// grid below z = 0.
    pub substrate_box: Option<[[f64; 3]; 2]>,
    /// Initial substrate temperature (K).
    pub substrate_temperature: f64,
    /// Which part of the model is meshed (the symmetry planes are x = 0 and y = 0).
    pub symmetry: Symmetry,
    /// Distance between the particle's lowest point and the substrate at the start (m).
    pub gap: f64,
    /// Courant number applied to the particle's stable step (the substrate applies its own).
    pub cfl: f64,
    /// Whether the particle takes substeps inside the substrate's step (multi-rate) or
    /// both take one common step.
    pub subcycling: bool,
    /// Particle solver settings.
    pub lagrange: SolverSettings,
    /// Substrate solver settings.
    pub euler: EulerSettings,
    /// Substrate boundary conditions.
    pub boundaries: Boundaries,
    /// Coupling settings.
    pub coupling: CouplingSettings,
    /// Heat paths (friction heat, conduction, gap conductance).
    pub heat: HeatSettings,
}

/// A failure of the coupled model, naming the part that failed.
#[derive(Debug, thiserror::Error)]
pub enum ImpactError {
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
    /// The particle mesh has no outer surface to couple.
    #[error("the particle mesh has no outer surface to couple")]
    NoSurface,
    /// The chosen step is not positive and finite.
    #[error("the time step collapsed to {dt:e} s at cycle {cycle}")]
    TimeStep {
        /// Step (s).
        dt: f64,
        /// Cycle.
        cycle: u64,
    },
    /// A snapshot array does not fit the model.
    #[error("snapshot {what} has length {got}, the model {expected}")]
    Snapshot {
        /// Which array.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The model's.
        expected: usize,
    },
    /// The particle's step fell so far below the substrate's that one substrate step would
    /// take more than [`MAX_SUBSTEPS`] particle substeps.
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
}

/// Fraction of the explicit conduction's stable step the coupled step may take (–).
pub const THERMAL_SAFETY: f64 = 0.9;

/// Energies of the whole model (J) and their balance.
///
/// The total, the particle's kinetic, internal, hourglass and bulk-viscosity energies plus
/// the substrate's kinetic, internal, hourglass and remap-loss energies plus the contact
/// work, must equal the initial energy plus the boundary work minus the outflow;
/// `error = |total − expected| / initial`.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct ModelEnergies {
    /// Particle kinetic energy (J).
    pub particle_kinetic_j: f64,
    /// Particle internal energy, elastic + plastic (J).
    pub particle_internal_j: f64,
    /// Particle plastic work (J), part of its internal energy.
    pub particle_plastic_j: f64,
    /// Particle hourglass work (J).
    pub particle_hourglass_j: f64,
    /// Particle bulk-viscosity work (J).
    pub particle_bulk_viscosity_j: f64,
    /// Substrate kinetic energy (J).
    pub substrate_kinetic_j: f64,
    /// Substrate internal energy (J).
    pub substrate_internal_j: f64,
    /// Substrate plastic work (J), part of its internal energy.
    pub substrate_plastic_j: f64,
    /// Substrate hourglass work (J).
    pub substrate_hourglass_j: f64,
    /// Kinetic energy dissipated by the substrate's momentum remap (J).
    pub substrate_remap_loss_j: f64,
    /// Work of the substrate's boundaries (dashpots, J, ≤ 0).
    pub boundary_work_j: f64,
    /// Energy carried out of the grid by outflowing material (J).
    pub outflow_j: f64,
    /// Work absorbed by the coupling (J): stored spring energy plus friction.
    pub contact_j: f64,
    /// Energy dissipated by friction (J), part of the contact work.
    pub friction_j: f64,
    /// Heat generated so far (J): the inelastic heat fraction of each side's plastic work
    /// (adiabatic heating, part of the internal energies) plus the friction dissipation.
    pub heat_j: f64,
    /// Initial total energy (J).
    pub initial_j: f64,
    /// Relative balance error (–).
    pub error: f64,
}

/// What one coupled step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpactStep {
    /// Step taken (s): the substrate's, and the sum of the particle's substeps.
    pub dt: f64,
    /// The particle's smallest substep (s).
    pub particle_dt: f64,
    /// Particle substeps in the step (1 without subcycling).
    pub substeps: u32,
    /// Coupling summary of the last substep, with the friction heat of all of them.
    pub coupling: CouplingStep,
}

/// The steps the next coupled step takes ([`ImpactModel::planned_steps`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepPlan {
    /// The substrate's step, the step of the coupled model (s).
    pub substrate_dt: f64,
    /// The particle's step (s).
    pub particle_dt: f64,
    /// Particle substeps in one substrate step.
    pub substeps: u64,
}

pub use crate::subcycle::MAX_SUBSTEPS;
use crate::subcycle::{SubcycleHistory, Subcycled, add_forces, coupled_step};

/// Everything of an [`ImpactModel`] that changes during a run, for a checkpoint: the model
/// is rebuilt from its case, then [`ImpactModel::restore`] pours this back in.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImpactSnapshot {
    /// The particle.
    pub solid: SolidState,
    /// The substrate.
    pub substrate: EulerSnapshot,
    /// The coupling.
    pub coupling: CouplingState,
    /// The heat model's accumulators.
    pub heat: HeatState,
    /// Substrate stable step for the next step (s).
    pub substrate_dt: f64,
    /// The substrate's node velocities of the step before (m/s) and that step's velocity
    /// interval (s), the history of the predicted velocities.
    pub previous_velocities: Vec<[f64; 3]>,
    /// See `previous_velocities`.
    pub previous_interval: f64,
    /// Impulses on their way to the substrate's grid nodes (N s).
    pub pending: Vec<[f64; 3]>,
    /// Simulated time (s).
    pub time: f64,
    /// Completed steps.
    pub cycle: u64,
    /// Coupling summary of the last step.
    pub last: CouplingStep,
}

/// The coupled model.
pub struct ImpactModel {
    /// The particle.
    pub solid: Solid,
    /// The substrate.
    pub substrate: EulerSolver,
    coupling: PenaltyCoupling,
    /// Friction heat, conduction and the melt bookkeeping.
    pub heat: ImpactHeat,
    facets: Vec<[usize; 4]>,
    lagrange_forces: Vec<[f64; 3]>,
    /// Per grid node, how many copies of it the symmetry planes through it stand for
    /// (1, 2 or 4): a node on a symmetry plane carries half the mass of the full model's.
    mirror_factor: Vec<f64>,
    /// Node masses as the full model would have them, the coupling's weights (kg).
    coupling_masses: Vec<f64>,
    cfl: f64,
    subcycling: bool,
    /// The substrate's velocity history and the impulses of the particle's substeps on
    /// the grid nodes still to reach it, at its next update.
    history: SubcycleHistory<3>,
    substrate_dt: f64,
    time: f64,
    cycle: u64,
    last: CouplingStep,
    radius: f64,
    substrate_initial: f64,
}

impl ImpactModel {
    /// Build the model: particle above the substrate surface moving down, substrate at rest.
    pub fn new(setup: ImpactSetup) -> Result<ImpactModel, ImpactError> {
        let mut mesh = setup.particle;
        let (lo, hi) = mesh.bounding_box();
        mesh.translate([0.0, 0.0, setup.gap - lo[2]]);
        let radius = 0.5 * (hi[2] - lo[2]);
        let facets = mesh.outer_surface(setup.symmetry);
        if facets.is_empty() {
            return Err(ImpactError::NoSurface);
        }
        let mut solid = Solid::new(&mesh, setup.particle_material, setup.lagrange)?;
        solid.set_velocity([0.0, 0.0, -setup.velocity]);
        solid.set_temperature(setup.particle_temperature);
        if setup.symmetry.has_x0() {
            solid.add_symmetry_plane(Axis::X, &mesh.nodes_on_plane(0, 0.0))?;
        }
        if setup.symmetry.has_y0() {
            solid.add_symmetry_plane(Axis::Y, &mesh.nodes_on_plane(1, 0.0))?;
        }
        let mut substrate = EulerSolver::new(
            setup.grid,
            vec![setup.substrate_material],
            setup.boundaries,
            setup.euler,
        )?;
        let region = setup.substrate_box;
        let inside = move |p: [f64; 3]| {
            p[2] <= 0.0
                && region.is_none_or(|[lo, hi]| (0..3).all(|d| p[d] >= lo[d] && p[d] <= hi[d]))
        };
        substrate.fill(
            0,
            inside,
            1,
            InitialState {
                velocity: [0.0; 3],
                temperature: setup.substrate_temperature,
            },
        )?;
        let coupling = PenaltyCoupling::new(&facets, solid.node_count(), setup.coupling)?;
        let heat = ImpactHeat::new(setup.heat, &mesh, &solid, &substrate, &coupling, &facets)?;
        let grid = substrate.grid();
        let [nx, ny, nz] = grid.nodes();
        let on_x0 = setup.symmetry.has_x0() && setup.boundaries.face(0, 0) == Boundary::Symmetry;
        let on_y0 = setup.symmetry.has_y0() && setup.boundaries.face(1, 0) == Boundary::Symmetry;
        let mut mirror_factor = Vec::with_capacity(nx * ny * nz);
        for _k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let mut f = 1.0;
                    if on_x0 && i == 0 {
                        f *= 2.0;
                    }
                    if on_y0 && j == 0 {
                        f *= 2.0;
                    }
                    mirror_factor.push(f);
                }
            }
        }
        let coupling_masses = vec![0.0; mirror_factor.len()];
        let substrate_dt = substrate.stable_time_step().dt;
        let history = SubcycleHistory::new(substrate.velocities());
        let c0 = substrate.conservation();
        let substrate_initial = c0.kinetic_energy + c0.internal_energy;
        Ok(ImpactModel {
            lagrange_forces: vec![[0.0; 3]; solid.node_count()],
            mirror_factor,
            coupling_masses,
            solid,
            substrate,
            coupling,
            heat,
            facets,
            cfl: setup.cfl,
            subcycling: setup.subcycling,
            history,
            substrate_dt,
            time: 0.0,
            cycle: 0,
            last: CouplingStep::default(),
            radius,
            substrate_initial,
        })
    }

    /// One coupled step (module documentation); returns the step taken.
    pub fn step(&mut self) -> Result<ImpactStep, ImpactError> {
        // The substrate stays at `t^n` over the particle's substeps: its masses and
        // velocities are the coupling's for all of them.
        for ((w, &m), &f) in self
            .coupling_masses
            .iter_mut()
            .zip(self.substrate.node_masses())
            .zip(&self.mirror_factor)
        {
            *w = m * f;
        }
        let taken = coupled_step(self, self.cfl, self.subcycling)?;
        self.time += taken.dt;
        self.cycle += 1;
        self.last = taken.coupling;
        Ok(taken)
    }

    /// The coupling over the particle's last step, with the substrate as it stands (at its
    /// predicted velocities when `predicted`); its forces wait in the coupling for the
    /// scatter.
    fn couple(&mut self, window: Window, predicted: bool) -> Result<CouplingStep, ImpactError> {
        let lag = LagrangeSide {
            positions: self.solid.positions(),
            velocities: self.solid.velocities(),
            masses: self.solid.masses(),
            facets: &self.facets,
        };
        let shear = |c: usize| shear_strength(&self.substrate, c);
        let eul = EulerSide {
            grid: self.substrate.grid(),
            velocities: if predicted {
                &self.history.predicted
            } else {
                self.substrate.velocities()
            },
            masses: &self.coupling_masses,
            inertia: self.substrate.node_masses(),
            material_fraction: self.substrate.material_fraction(),
            weighted_bulk_modulus: self.substrate.weighted_bulk_modulus(),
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

    /// The steps the next [`ImpactModel::step`] would take from the present state: the
    /// substrate's step, the particle's and the number of particle substeps.
    pub fn planned_steps(&mut self) -> Result<StepPlan, ImpactError> {
        let estimate = self.solid.compute_forces()?;
        let particle = (self.cfl * estimate.dt).min(self.last.lagrange_dt);
        let mut substrate = self.substrate_limit();
        if !self.subcycling {
            substrate = substrate.min(particle);
        }
        Ok(StepPlan {
            substrate_dt: substrate,
            particle_dt: particle.min(substrate),
            substeps: (substrate / particle).ceil().max(1.0) as u64,
        })
    }

    /// The energy account of the whole model now (sums in a fixed order).
    pub fn energies(&mut self) -> ModelEnergies {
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

    /// Cooling after the impact ([`ImpactHeat::cool`]): conduction alone with the implicit
    /// steps of `plan`; the mechanics stay frozen.
    pub fn cool(&mut self, plan: CoolingPlan) -> Result<CoolingReport, ImpactError> {
        Ok(self.heat.cool(
            &mut self.solid,
            &mut self.substrate,
            &self.coupling,
            &self.facets,
            plan,
        )?)
    }

    /// A snapshot of the state that changes during a run (between steps).
    pub fn state(&self) -> Result<ImpactSnapshot, ImpactError> {
        Ok(ImpactSnapshot {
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

    /// Pour a snapshot into a model built from the same case; a snapshot of another mesh
    /// or grid is refused with the array that does not fit (the model may then be partly
    /// restored: build it anew).
    pub fn restore(&mut self, s: ImpactSnapshot) -> Result<(), ImpactError> {
        self.solid.restore(s.solid)?;
        self.substrate.restore(s.substrate)?;
        self.coupling.restore(s.coupling)?;
        self.heat.restore(s.heat)?;
        for (what, got) in [
            ("substrate previous velocities", s.previous_velocities.len()),
            ("pending impulses", s.pending.len()),
        ] {
            if got != self.history.pending.len() {
                return Err(ImpactError::Snapshot {
                    what,
                    got,
                    expected: self.history.pending.len(),
                });
            }
        }
        self.substrate_dt = s.substrate_dt;
        self.history.previous_velocities = s.previous_velocities;
        self.history.previous_interval = s.previous_interval;
        self.history.pending = s.pending;
        self.time = s.time;
        self.cycle = s.cycle;
        self.last = s.last;
        Ok(())
    }

    /// Momentum on its way from the particle to the substrate (N s): the part of the
    /// impulses of the last step's substeps that reaches the substrate at its next update
    /// (zero without subcycling). Particle, substrate and this together are conserved.
    pub fn momentum_in_flight(&self) -> [f64; 3] {
        let mut p = [0.0; 3];
        for q in &self.history.pending {
            for d in 0..3 {
                p[d] += q[d];
            }
        }
        p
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
    pub fn coupling(&self) -> &PenaltyCoupling {
        &self.coupling
    }

    /// The coupled surface facets of the particle.
    pub fn facets(&self) -> &[[usize; 4]] {
        &self.facets
    }

    /// Half the particle's initial height (its radius for a sphere) (m).
    pub fn particle_radius(&self) -> f64 {
        self.radius
    }
}

impl Subcycled<3> for ImpactModel {
    type Error = ImpactError;

    fn particle_forces(&mut self) -> Result<f64, ImpactError> {
        Ok(self.solid.compute_forces()?.dt)
    }

    fn couple(&mut self, window: Window, predicted: bool) -> Result<CouplingStep, ImpactError> {
        ImpactModel::couple(self, window, predicted)
    }

    fn substrate_limit(&self, _: &CouplingStep) -> f64 {
        ImpactModel::substrate_limit(self)
    }

    fn particle_last_dt(&self) -> f64 {
        self.solid.last_dt()
    }

    fn velocity_interval(&self, dt: f64) -> f64 {
        self.substrate.velocity_interval(dt)
    }

    fn history(&mut self) -> (&[[f64; 3]], &mut [[f64; 3]], &mut SubcycleHistory<3>) {
        let (velocities, forces) = self.substrate.velocities_and_external_forces();
        (velocities, forces, &mut self.history)
    }

    fn scatter(&mut self, now: f64, later: Option<f64>) -> Result<(), ImpactError> {
        self.lagrange_forces.iter_mut().for_each(|f| *f = [0.0; 3]);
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

    fn advance_particle(&mut self, h: f64) -> Result<(), ImpactError> {
        Ok(self.solid.advance(h)?)
    }

    fn advance_substrate(&mut self, dt: f64) -> Result<(), ImpactError> {
        self.substrate_dt = self.substrate.step(dt)?.dt;
        self.heat.step(
            &mut self.solid,
            &mut self.substrate,
            &self.coupling,
            &self.facets,
            dt,
        )?;
        Ok(())
    }

    fn time_step_error(&self, dt: f64) -> ImpactError {
        ImpactError::TimeStep {
            dt,
            cycle: self.cycle,
        }
    }

    fn substeps_error(&self, dt: f64, substrate_dt: f64) -> ImpactError {
        ImpactError::Substeps {
            dt,
            substrate_dt,
            cycle: self.cycle,
        }
    }
}

/// Shear flow stress of the substrate in cell `c`, `Σ φ_m σ_m/√3` (Pa): for each material
/// the larger of its von Mises stress now (the flow stress where it flows) and its flow
/// stress at its plastic strain and temperature and the reference rate (what it can carry
/// where it is elastic). The coupling's limit of the friction traction.
fn shear_strength(substrate: &EulerSolver, c: usize) -> f64 {
    let cells = substrate.cells();
    let mut tau = 0.0;
    for (m, fm) in substrate.materials().iter().zip(&cells.materials) {
        let phi = fm.volume_fraction[c];
        if phi <= 0.0 {
            continue;
        }
        let vm = SymTensor(std::array::from_fn(|i| fm.stress[i][c])).von_mises();
        let flow = m
            .flow_stress(fm.plastic_strain[c], 0.0, fm.temperature[c])
            .yield_stress;
        tau += phi * vm.max(flow) / 3f64.sqrt();
    }
    tau
}
