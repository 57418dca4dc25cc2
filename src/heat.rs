//! Heat in the coupled impact: friction heat at the contact, heat conduction in the
//! particle and the substrate, heat across the contact through a gap conductance, the
//! melt bookkeeping, and the cooling after the impact.
//!
//! # Fields
//!
//! The mechanical solvers own the temperatures: one per particle element (plastic work
//! heats each element adiabatically) and one per material per substrate cell (carried with
//! the material by the remap). This module changes them only by adding heat, through each
//! material's enthalpy `h(T) = ∫ c_p dT`, so that PEEK's temperature-dependent heat
//! capacity conserves energy and a zero heat leaves a temperature's bits untouched.
//!
//! # One thermal step (after the mechanical step, same `Δt`)
//!
//! 1. Particle nodal temperatures from the element ones (`M_a h(T_a) = Σ_e m_e/8 h(T_e)`),
//!    substrate cell temperatures as the mixture of its materials (mass-averaged).
//! 2. Every coupling point in contact is a pair (particle facet point, substrate cell): its
//!    friction heat is split between the two sides (in a fixed fraction, or by the ratio of
//!    thermal effusivities, Blok's partition) and, in coupled mode, the gap conductance
//!    exchanges `Q = C*(T_b − T_a)(1 − e^{−λΔt})` (exact for the isolated pair). Pair
//!    capacities are the shares of the nodes' and cells' capacities, so that many points on
//!    one node or in one cell can never together overshoot.
//! 3. Coupled mode: one explicit conduction step in the particle (hex8, 2 × 2 × 2 Gauss on
//!    the current geometry) and in the substrate (finite volumes; mixed cells conduct by
//!    volume fraction, void insulates).
//! 4. The nodal heat changes go back to the elements in proportion to their share of each
//!    node's mass, the cell heat changes to the cell's materials in proportion to their heat
//!    capacity. Enthalpy is conserved to round-off apart from the fixed outer faces.
//!
//! Adiabatic mode keeps only the plastic heating the mechanical solvers do themselves, as an
//! adiabatic analysis of the commercial code the paper used: friction heat is counted as
//! dissipated energy but heats nothing, and the Johnson–Cook law caps every temperature at
//! the melting point (the paper's observation for its AH runs). Friction heat at the
//! interface is what takes the coupled analysis above it.

use coldspray_coupling::{CellLocation, PenaltyCoupling, PointView};
use coldspray_euler::EulerSolver;
use coldspray_lagrange::Solid;
use coldspray_mesh::{HexMesh, RectilinearGrid};
use coldspray_thermal::{
    FaceCondition, GapConductance, GapPair, GridBoundary, GridConduction, GridConductionSettings,
    GridFace, HexConduction, ImplicitGridConduction, ImplicitHexConduction, ImplicitSettings,
    MaterialField, ThermalError, ThermalMaterial, TimeAbove, effusivity_fraction, melt_profile,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Which heat paths are on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeatSettings {
    /// Conduction in both bodies and across the contact (coupled temperature–displacement).
    pub conduction: bool,
    /// Friction heat deposited at the contact (otherwise it is only counted as dissipated
    /// energy, as in an adiabatic analysis, where the Johnson–Cook law caps every
    /// temperature at the melting point).
    pub friction_heating: bool,
    /// Gap conductance across the contact.
    pub gap: GapConductance,
    /// Share of friction heat entering the particle (–); `None`: the effusivity ratio.
    pub friction_to_particle: Option<f64>,
    /// Fixed temperature (K) of the substrate's bottom and outer side faces in conduction;
    /// the symmetry planes and the top (void) are insulated.
    pub outer_temperature: f64,
    /// Which grid faces are cut by symmetry planes (x = 0, y = 0).
    pub symmetry_x0: bool,
    /// See `symmetry_x0`.
    pub symmetry_y0: bool,
}

impl HeatSettings {
    /// Adiabatic heating only: no conduction, no friction heating (the outer temperature
    /// and the symmetry flags are then unused).
    pub fn adiabatic() -> HeatSettings {
        HeatSettings {
            conduction: false,
            friction_heating: false,
            gap: GapConductance::default(),
            friction_to_particle: Some(0.5),
            outer_temperature: 293.15,
            symmetry_x0: false,
            symmetry_y0: false,
        }
    }
}

/// Heat exchanged so far (J, in the modelled part).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HeatAccount {
    /// Friction heat deposited in the particle.
    pub friction_to_particle_j: f64,
    /// Friction heat deposited in the substrate.
    pub friction_to_substrate_j: f64,
    /// Net heat from the substrate into the particle across the gap.
    pub gap_to_particle_j: f64,
    /// Heat into the substrate through its fixed-temperature faces.
    pub boundary_j: f64,
    /// Friction heat of points whose cell holds no material, given to the particle whole.
    pub friction_without_cell_j: f64,
}

/// Melt and thermal extremes of the substrate, followed over the run.
#[derive(Clone, Debug)]
pub struct MeltWatch {
    /// Melting temperature of the substrate (K).
    pub tm: f64,
    /// Glass transition of the substrate (K), if it has one.
    pub tg: Option<f64>,
    above_tm: TimeAbove,
    above_tg: Option<TimeAbove>,
    /// Highest mixture temperature of a cell at least half full of material (K).
    pub max_temperature: f64,
    /// Largest melted substrate volume at one time (m³, modelled part).
    pub max_melted_volume: f64,
    /// Largest melted thickness along z in any column of cells (m).
    pub max_melt_depth: f64,
    before: Vec<f64>,
    now: Vec<f64>,
}

impl MeltWatch {
    /// Longest time a cell spent at or above the melting temperature (s).
    pub fn time_above_tm(&self) -> f64 {
        self.above_tm.max_time()
    }

    /// Longest time a cell spent at or above the glass transition (s), if there is one.
    pub fn time_above_tg(&self) -> Option<f64> {
        self.above_tg.as_ref().map(TimeAbove::max_time)
    }

    /// Moves the watched field on by a step of `dt` to the cell temperatures `cell_t` and
    /// adds the step to the times above `Tm` and `Tg`.
    fn advance(
        &mut self,
        substrate: &EulerSolver,
        cell_t: &[f64],
        dt: f64,
    ) -> Result<(), ThermalError> {
        std::mem::swap(&mut self.before, &mut self.now);
        watch_fill(&mut self.now, substrate, cell_t);
        self.above_tm.accumulate(&self.before, &self.now, dt)?;
        if let Some(tg) = &mut self.above_tg {
            tg.accumulate(&self.before, &self.now, dt)?;
        }
        Ok(())
    }

    /// Substrate volume of the watched field at or above `Tm` (m³, modelled part).
    fn melted_volume(&self, substrate: &EulerSolver, cell_volume: &[f64]) -> f64 {
        self.now
            .iter()
            .zip(substrate.material_fraction())
            .zip(cell_volume)
            .filter(|((t, _), _)| **t >= self.tm)
            .map(|((_, f), v)| f * v)
            .sum()
    }
}

/// The steps of the cooling phase: from `first_dt`, each `growth` times the last, at most
/// `duration / COOLING_MIN_STEPS`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoolingPlan {
    /// Cooled time (s).
    pub duration: f64,
    /// First step (s).
    pub first_dt: f64,
    /// Ratio of one step to the last (–).
    pub growth: f64,
}

impl CoolingPlan {
    /// The plan used by the driver: from 1 ns, growing by 20 % per step.
    pub fn new(duration: f64) -> CoolingPlan {
        CoolingPlan {
            duration,
            first_dt: 1e-9,
            growth: 1.2,
        }
    }
}

/// The cooling phase takes at least this many steps (–).
pub const COOLING_MIN_STEPS: f64 = 20.0;

/// Everything of the heat model that changes during a run, for a checkpoint: the
/// accumulators and the last cell temperatures the melt bookkeeping saw (the temperatures
/// themselves live in the mechanical solvers' states).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeatState {
    /// Heat exchanged so far.
    pub account: HeatAccount,
    /// Time above the melting temperature per cell.
    pub above_tm: TimeAbove,
    /// Time above the glass transition per cell.
    pub above_tg: Option<TimeAbove>,
    /// Highest substrate temperature so far (K).
    pub max_temperature: f64,
    /// Largest melted volume so far (m³).
    pub max_melted_volume: f64,
    /// Largest melt depth so far (m).
    pub max_melt_depth: f64,
    /// Cell temperatures of the melt bookkeeping after the last step (K).
    pub watched: Vec<f64>,
    /// Stable step of the conduction after the last step (s).
    pub stable_dt: f64,
}

/// What the cooling phase did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct CoolingReport {
    /// Implicit steps.
    pub steps: usize,
    /// Cooled time (s).
    pub duration_s: f64,
    /// Heat from the substrate into the particle across the contact (J).
    pub gap_to_particle_j: f64,
    /// Highest substrate temperature at the end (K).
    pub final_max_temperature_k: f64,
    /// Wall time (s).
    pub wall_s: f64,
}

/// The heat model of an impact (module documentation).
pub struct ImpactHeat {
    settings: HeatSettings,
    particle: HexConduction,
    substrate: GridConduction,
    /// Thermal data of each substrate material, in the Euler solver's order.
    materials: Vec<ThermalMaterial>,
    boundary: GridBoundary,
    cell_volume: Vec<f64>,
    node_t: Vec<f64>,
    node_t0: Vec<f64>,
    node_heat: Vec<f64>,
    /// Σ over coupling points of the point's weight at each node: a point's share of a
    /// node's capacity is its weight over this sum.
    node_share: Vec<f64>,
    cell_t: Vec<f64>,
    cell_t0: Vec<f64>,
    cell_heat: Vec<f64>,
    cell_points: Vec<u32>,
    touched: Vec<usize>,
    pairs: Vec<(PointView, usize)>,
    stable_dt: f64,
    account: HeatAccount,
    watch: MeltWatch,
}

impl ImpactHeat {
    /// The heat model of a particle `mesh` (reference geometry) and a substrate solver.
    pub fn new(
        settings: HeatSettings,
        mesh: &HexMesh,
        solid: &Solid,
        substrate: &EulerSolver,
        coupling: &PenaltyCoupling,
        facets: &[[usize; 4]],
    ) -> Result<ImpactHeat, ThermalError> {
        settings.gap.validate()?;
        let particle = HexConduction::new(mesh, solid.material().into())?;
        let materials: Vec<ThermalMaterial> =
            substrate.materials().iter().map(Into::into).collect();
        let t_out = FaceCondition::FixedTemperature(settings.outer_temperature);
        let mut boundary = GridBoundary::insulated()
            .with(GridFace::XMax, t_out)
            .with(GridFace::YMax, t_out)
            .with(GridFace::ZMin, t_out);
        if !settings.symmetry_x0 {
            boundary = boundary.with(GridFace::XMin, t_out);
        }
        if !settings.symmetry_y0 {
            boundary = boundary.with(GridFace::YMin, t_out);
        }
        let grid = substrate.grid();
        let conduction = GridConduction::new(
            grid,
            materials.clone(),
            boundary,
            GridConductionSettings::default(),
        )?;
        let n = grid.cell_count();
        let cell_volume = cell_volumes(grid);
        let mut node_share = vec![0.0; solid.node_count()];
        for p in coupling.points() {
            for (c, &a) in facets[p.facet].iter().enumerate() {
                node_share[a] += p.weights[c];
            }
        }
        let melt = substrate.materials().first();
        let tm = melt.map_or(f64::INFINITY, |m| m.melting_temperature());
        let tg = melt.and_then(|m| m.glass_transition);
        let mut heat = ImpactHeat {
            settings,
            particle,
            substrate: conduction,
            materials,
            boundary,
            cell_volume,
            node_t: vec![0.0; solid.node_count()],
            node_t0: vec![0.0; solid.node_count()],
            node_heat: vec![0.0; solid.node_count()],
            node_share,
            cell_t: vec![0.0; n],
            cell_t0: vec![0.0; n],
            cell_heat: vec![0.0; n],
            cell_points: vec![0; n],
            touched: Vec::new(),
            pairs: Vec::new(),
            stable_dt: f64::INFINITY,
            account: HeatAccount::default(),
            watch: MeltWatch {
                tm,
                tg,
                above_tm: TimeAbove::new(tm, n),
                above_tg: tg.map(|t| TimeAbove::new(t, n)),
                max_temperature: f64::NEG_INFINITY,
                max_melted_volume: 0.0,
                max_melt_depth: 0.0,
                before: vec![0.0; n],
                now: vec![0.0; n],
            },
        };
        heat.read_temperatures(solid, substrate)?;
        if settings.conduction {
            let fields = fields(substrate);
            let sp = heat
                .particle
                .stable_time_step(solid.positions(), &heat.node_t)?;
            let ss = heat.substrate.stable_time_step(&fields, &heat.cell_t)?;
            heat.stable_dt = sp.min(ss);
        }
        watch_fill(&mut heat.watch.now, substrate, &heat.cell_t);
        heat.watch.before.copy_from_slice(&heat.watch.now);
        heat.watch.max_temperature = heat
            .watch
            .now
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        Ok(heat)
    }

    /// The state to checkpoint.
    pub fn state(&self) -> HeatState {
        let w = &self.watch;
        HeatState {
            account: self.account,
            above_tm: w.above_tm.clone(),
            above_tg: w.above_tg.clone(),
            max_temperature: w.max_temperature,
            max_melted_volume: w.max_melted_volume,
            max_melt_depth: w.max_melt_depth,
            watched: w.now.clone(),
            stable_dt: self.stable_dt,
        }
    }

    /// Pours a checkpointed state into a model built from the same case.
    pub fn restore(&mut self, state: HeatState) -> Result<(), ThermalError> {
        let n = self.cell_t.len();
        let lengths = [
            ("heat state: watched temperatures", state.watched.len()),
            ("heat state: time above Tm", state.above_tm.time.len()),
            (
                "heat state: time above Tg",
                state.above_tg.as_ref().map_or(n, |t| t.time.len()),
            ),
        ];
        for (what, got) in lengths {
            if got != n {
                return Err(ThermalError::InvalidParameter {
                    field: what,
                    value: got as f64,
                    allowed: "one entry per substrate cell of the model",
                });
            }
        }
        if state.above_tg.is_some() != self.watch.above_tg.is_some() {
            return Err(ThermalError::InvalidParameter {
                field: "heat state: time above Tg",
                value: f64::NAN,
                allowed: "present exactly when the substrate has a glass transition",
            });
        }
        self.account = state.account;
        let w = &mut self.watch;
        w.above_tm = state.above_tm;
        w.above_tg = state.above_tg;
        w.max_temperature = state.max_temperature;
        w.max_melted_volume = state.max_melted_volume;
        w.max_melt_depth = state.max_melt_depth;
        w.now = state.watched;
        w.before.copy_from_slice(&w.now);
        self.stable_dt = state.stable_dt;
        self.cell_heat.iter_mut().for_each(|q| *q = 0.0);
        self.cell_points.iter_mut().for_each(|c| *c = 0);
        self.touched.clear();
        Ok(())
    }

    /// Largest stable step of the explicit conduction (s); infinite without conduction.
    pub fn stable_time_step(&self) -> f64 {
        self.stable_dt
    }

    /// Heat exchanged so far.
    pub fn account(&self) -> HeatAccount {
        self.account
    }

    /// The melt bookkeeping.
    pub fn melt(&self) -> &MeltWatch {
        &self.watch
    }

    /// The settings in force.
    pub fn settings(&self) -> &HeatSettings {
        &self.settings
    }

    /// Nodal temperatures from the element ones, cell mixture temperatures from the
    /// materials'.
    fn read_temperatures(
        &mut self,
        solid: &Solid,
        substrate: &EulerSolver,
    ) -> Result<(), ThermalError> {
        self.particle
            .nodal_temperatures_into(solid.element_temperatures(), &mut self.node_t)?;
        self.read_cell_temperatures(substrate);
        Ok(())
    }

    /// Cell mixture temperatures (mass-averaged over the cell's materials).
    fn read_cell_temperatures(&mut self, substrate: &EulerSolver) {
        let cells = substrate.cells();
        let vol = &self.cell_volume;
        self.cell_t.par_iter_mut().enumerate().for_each(|(c, t)| {
            let (mut mt, mut m) = (0.0, 0.0);
            for fm in &cells.materials {
                let mass = fm.volume_fraction[c] * fm.density[c] * vol[c];
                mt += mass * fm.temperature[c];
                m += mass;
            }
            *t = if m > 0.0 {
                mt / m
            } else {
                cells.materials.first().map_or(0.0, |fm| fm.temperature[c])
            };
        });
    }

    /// One thermal step of length `dt` after the mechanical step (module documentation).
    pub fn step(
        &mut self,
        solid: &mut Solid,
        substrate: &mut EulerSolver,
        coupling: &PenaltyCoupling,
        facets: &[[usize; 4]],
        dt: f64,
    ) -> Result<(), ThermalError> {
        if !(self.settings.conduction || self.settings.friction_heating) {
            // Adiabatic: only the melt bookkeeping, which reads the cells.
            self.read_cell_temperatures(substrate);
            return self.watch_step(substrate, dt);
        }
        self.read_temperatures(solid, substrate)?;
        self.node_t0.copy_from_slice(&self.node_t);
        self.cell_t0.copy_from_slice(&self.cell_t);
        self.clear_heat();
        self.contact_heat(substrate, coupling, facets, dt, true);
        if self.settings.conduction {
            let fields = fields(substrate);
            let rp = self
                .particle
                .step(solid.positions(), &mut self.node_t, dt)?;
            let rs = self.substrate.step(&fields, &mut self.cell_t, dt)?;
            self.account.boundary_j += rs.boundary_heat;
            self.stable_dt = rp.stable_dt.min(rs.stable_dt);
            // Conduction's enthalpy change of every node joins the contact heat.
            let c = &self.particle.material().specific_heat;
            let masses = self.particle.node_masses();
            for (((q, &m), &t0), &t1) in self
                .node_heat
                .iter_mut()
                .zip(masses)
                .zip(&self.node_t0)
                .zip(&self.node_t)
            {
                if t1 != t0 {
                    *q += m * (c.enthalpy(t1) - c.enthalpy(t0));
                }
            }
        }
        self.particle
            .add_nodal_heat_to_elements(solid.temperatures_mut(), &self.node_heat)?;
        self.heat_cells(substrate);
        // The melt bookkeeping reads the cells; the nodes are read again at the next step.
        self.read_cell_temperatures(substrate);
        self.watch_step(substrate, dt)
    }

    /// Friction heat (when `friction`) and gap heat (in conduction) of the coupling points
    /// in contact over `dt`, into `node_heat` and `cell_heat`.
    fn contact_heat(
        &mut self,
        substrate: &EulerSolver,
        coupling: &PenaltyCoupling,
        facets: &[[usize; 4]],
        dt: f64,
        friction: bool,
    ) {
        let grid = substrate.grid();
        let cells = substrate.cells();
        self.pairs.clear();
        // A point that slid out of contact in an earlier substep of the step still brings
        // its friction heat.
        for v in coupling
            .points()
            .filter(|v| v.active || v.friction_heat > 0.0)
        {
            let Some(loc) = CellLocation::find(grid, v.position) else {
                continue;
            };
            let [i, j, k] = loc.cell;
            let c = grid.cell_index(i, j, k);
            if self.cell_points[c] == 0 {
                self.touched.push(c);
            }
            self.cell_points[c] += 1;
            self.pairs.push((v, c));
        }
        let pm = self.particle.material();
        let node_mass = self.particle.node_masses();
        for &(v, c) in &self.pairs {
            let q = &facets[v.facet];
            let (mut t_a, mut c_a) = (0.0, 0.0);
            for (n, &a) in q.iter().enumerate() {
                t_a += v.weights[n] * self.node_t[a];
                if self.node_share[a] > 0.0 {
                    c_a += v.weights[n] / self.node_share[a]
                        * node_mass[a]
                        * pm.specific_heat.value(self.node_t[a]);
                }
            }
            let t_b = self.cell_t[c];
            let (mut c_b, mut dominant, mut dominant_mass) = (0.0, 0, 0.0);
            for (m, fm) in cells.materials.iter().enumerate() {
                let mass = fm.volume_fraction[c] * fm.density[c] * self.cell_volume[c];
                c_b += mass * self.materials[m].specific_heat.value(t_b);
                if mass > dominant_mass {
                    dominant = m;
                    dominant_mass = mass;
                }
            }
            c_b /= f64::from(self.cell_points[c]);
            let mut to_particle = 0.0;
            let mut to_cell = 0.0;
            if friction && self.settings.friction_heating && v.friction_heat > 0.0 {
                if c_b > 0.0 {
                    let f = self.settings.friction_to_particle.unwrap_or_else(|| {
                        effusivity_fraction(pm, t_a, &self.materials[dominant], t_b)
                    });
                    let qa = f.clamp(0.0, 1.0) * v.friction_heat;
                    to_particle += qa;
                    to_cell += v.friction_heat - qa;
                    self.account.friction_to_particle_j += qa;
                    self.account.friction_to_substrate_j += v.friction_heat - qa;
                } else {
                    to_particle += v.friction_heat;
                    self.account.friction_to_particle_j += v.friction_heat;
                    self.account.friction_without_cell_j += v.friction_heat;
                }
            }
            if self.settings.conduction && c_a > 0.0 && c_b > 0.0 {
                let pair = GapPair {
                    area: v.area,
                    t_a,
                    t_b,
                    c_a,
                    c_b,
                };
                let qg = self.settings.gap.exchange(&pair, dt);
                to_particle += qg;
                to_cell -= qg;
                self.account.gap_to_particle_j += qg;
            }
            for (n, &a) in q.iter().enumerate() {
                self.node_heat[a] += v.weights[n] * to_particle;
            }
            self.cell_heat[c] += to_cell;
        }
    }

    /// Zeroes the heat buffers of a step.
    fn clear_heat(&mut self) {
        self.node_heat.iter_mut().for_each(|q| *q = 0.0);
        for &c in &self.touched {
            self.cell_heat[c] = 0.0;
            self.cell_points[c] = 0;
        }
        self.touched.clear();
    }

    /// Cell heat (contact heat plus, in conduction, the conduction's enthalpy change) to the
    /// cell's materials in proportion to their heat capacity.
    // One cell's materials are read and written by index, as the formulas are written.
    #[allow(clippy::needless_range_loop)]
    fn heat_cells(&mut self, substrate: &mut EulerSolver) {
        let conduction = self.settings.conduction;
        let n = self.cell_t.len();
        let vol = &self.cell_volume;
        let mats = &self.materials;
        // Only cells holding material are written, so the steps keep skipping calm void.
        let mut cells: Vec<_> = substrate.temperatures_mut().collect();
        for c in 0..n {
            let mut dh = self.cell_heat[c];
            let mut masses = [0.0; coldspray_thermal::MAX_MATERIALS];
            let mut total = 0.0;
            for (m, fm) in cells.iter().enumerate() {
                masses[m] = fm.volume_fraction[c] * fm.density[c] * vol[c];
                total += masses[m];
            }
            if total <= 0.0 {
                continue;
            }
            let (t0, t1) = (self.cell_t0[c], self.cell_t[c]);
            if conduction && t1 != t0 {
                for (m, mat) in mats.iter().enumerate() {
                    let c = &mat.specific_heat;
                    dh += masses[m] * (c.enthalpy(t1) - c.enthalpy(t0));
                }
            }
            if dh == 0.0 {
                continue;
            }
            let mut cap = 0.0;
            for (m, fm) in cells.iter().enumerate() {
                cap += masses[m] * mats[m].specific_heat.value(fm.temperature[c]);
            }
            for (m, fm) in cells.iter_mut().enumerate() {
                if masses[m] > 0.0 {
                    let sh = &mats[m].specific_heat;
                    let share = masses[m] * sh.value(fm.temperature[c]) / cap;
                    fm.temperature[c] = sh.heat(fm.temperature[c], share * dh / masses[m]);
                }
            }
        }
    }

    /// Time above `Tm`/`Tg`, the largest temperature and melted volume after a step.
    fn watch_step(&mut self, substrate: &EulerSolver, dt: f64) -> Result<(), ThermalError> {
        self.watch.advance(substrate, &self.cell_t, dt)?;
        let w = &mut self.watch;
        let tmax = w.now.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        w.max_temperature = w.max_temperature.max(tmax);
        if tmax >= w.tm {
            let melted = w.melted_volume(substrate, &self.cell_volume);
            w.max_melted_volume = w.max_melted_volume.max(melted);
        }
        Ok(())
    }

    /// Largest melted thickness along z over the columns of cells now (m); refreshes the
    /// running maximum (a pass over the grid: call it at output times).
    pub fn melt_depth_now(&mut self, substrate: &EulerSolver) -> Result<f64, ThermalError> {
        let w = &mut self.watch;
        if !w.now.iter().any(|&t| t >= w.tm) {
            return Ok(0.0);
        }
        let grid = substrate.grid();
        let [nx, ny, _] = grid.cells();
        let phi = substrate.material_fraction();
        let mut depth: f64 = 0.0;
        for j in 0..ny {
            for i in 0..nx {
                let p = melt_profile(grid, &w.now, phi, 2, (i, j), w.tm, 0.5)?;
                depth = depth.max(p.thickness);
            }
        }
        w.max_melt_depth = w.max_melt_depth.max(depth);
        Ok(depth)
    }

    /// Melted substrate volume now (m³, modelled part).
    pub fn melted_volume_now(&self, substrate: &EulerSolver) -> f64 {
        self.watch.melted_volume(substrate, &self.cell_volume)
    }

    /// Cooling after the impact: heat conduction alone on the final geometry, backward
    /// Euler (sparse Cholesky) with the steps of `plan`; heat crosses the last contact
    /// through the gap conductance (exponential pair relaxation, split from the
    /// conduction). The temperatures of both bodies are updated in place.
    pub fn cool(
        &mut self,
        solid: &mut Solid,
        substrate: &mut EulerSolver,
        coupling: &PenaltyCoupling,
        facets: &[[usize; 4]],
        plan: CoolingPlan,
    ) -> Result<CoolingReport, ThermalError> {
        let CoolingPlan {
            duration,
            first_dt,
            growth,
        } = plan;
        let started = std::time::Instant::now();
        let mut report = CoolingReport::default();
        if duration <= 0.0 {
            return Ok(report);
        }
        self.read_temperatures(solid, substrate)?;
        let fields_now = fields(substrate);
        let mut grid_solver = ImplicitGridConduction::new(
            substrate.grid(),
            self.materials.clone(),
            self.boundary,
            GridConductionSettings::default(),
            &fields_now,
            ImplicitSettings::default(),
        )?;
        let mut hex_solver = ImplicitHexConduction::new(
            &self.particle,
            solid.positions(),
            ImplicitSettings::default(),
        )?;
        let gap_before = self.account.gap_to_particle_j;
        let max_dt = duration / COOLING_MIN_STEPS;
        let mut dt = first_dt.min(max_dt);
        let mut t = 0.0;
        // The contact as it was at the end of the impact; no friction any more.
        let conduction = self.settings.conduction;
        self.settings.conduction = true;
        while t < duration * (1.0 - 1e-12) {
            let h = dt.min(duration - t);
            self.clear_heat();
            self.contact_heat(substrate, coupling, facets, h, false);
            self.particle
                .add_nodal_heat(&mut self.node_t, &self.node_heat)?;
            let f = fields(substrate);
            self.substrate
                .add_heat(&f, &mut self.cell_t, &self.cell_heat)?;
            hex_solver.step(&mut self.node_t, h)?;
            grid_solver.step(&mut self.cell_t, h)?;
            self.watch.advance(substrate, &self.cell_t, h)?;
            t += h;
            report.steps += 1;
            dt = (dt * growth).min(max_dt);
        }
        self.settings.conduction = conduction;
        // Back into the solvers: element temperatures from the nodes, each material of a
        // cell to the cell's temperature (conduction alone equalises a cell).
        self.particle
            .element_temperatures_into(&self.node_t, solid.temperatures_mut())?;
        for fm in substrate.temperatures_mut() {
            for (c, t) in fm.temperature.iter_mut().enumerate() {
                if fm.volume_fraction[c] > 0.0 {
                    *t = self.cell_t[c];
                }
            }
        }
        report.duration_s = t;
        report.gap_to_particle_j = self.account.gap_to_particle_j - gap_before;
        report.final_max_temperature_k = self
            .watch
            .now
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        report.wall_s = started.elapsed().as_secs_f64();
        Ok(report)
    }
}

/// The substrate's materials as the conduction kernels read them.
fn fields(substrate: &EulerSolver) -> Vec<MaterialField<'_>> {
    substrate
        .cells()
        .materials
        .iter()
        .map(|fm| MaterialField {
            volume_fraction: &fm.volume_fraction,
            density: Some(&fm.density),
        })
        .collect()
}

/// Cell temperatures where a cell is at least half full of material, else zero (K): the
/// field the melt bookkeeping reads.
fn watch_fill(out: &mut [f64], substrate: &EulerSolver, cell_t: &[f64]) {
    let phi = substrate.material_fraction();
    out.par_iter_mut()
        .zip(phi.par_iter().zip(cell_t.par_iter()))
        .for_each(|(o, (&f, &t))| *o = if f >= HOT_CELL_FRACTION { t } else { 0.0 });
}

/// Least substrate fraction of a cell whose temperature counts for the hottest substrate
/// temperature and the melt watch (–): every cell holding PEEK, the one-cell layer at the
/// particle included, as the paper's mass-averaged temperature fields show it, but not the
/// traces of material the remap leaves in a void cell.
pub const HOT_CELL_FRACTION: f64 = 0.01;

/// Volume of every cell of `grid` (m³), in cell order.
fn cell_volumes(grid: &RectilinearGrid) -> Vec<f64> {
    let [nx, ny, _] = grid.cells();
    (0..grid.cell_count())
        .map(|c| grid.cell_volume(c % nx, (c / nx) % ny, c / (nx * ny)))
        .collect()
}
