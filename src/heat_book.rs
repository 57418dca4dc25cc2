//! The heat bookkeeping the 3D ([`crate::heat`]) and the r–z ([`crate::rz_heat`]) heat
//! models share: the settings, the nodal and cell temperatures and heats of one thermal
//! step, the heat account, the melt watch and their checkpoint state. Each model adds its
//! own conduction kernels and contact pairing and orders the calls (the step of
//! [`crate::heat`]'s module documentation).

use coldspray_material::Material;
use coldspray_thermal::{
    CellMaterial, CellMaterialMut, CellSide, ContactHeat, ContactRule, ContactTotals,
    GapConductance, MaterialField, MeltState, MeltWatch, MixtureChange, ThermalError,
    ThermalMaterial, TimeAbove, heat_mixed_cells, mixture_temperature_into,
};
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
    /// Friction heat of points whose cell holds no material, given to the particle whole
    /// (part of `friction_to_particle_j`).
    pub friction_without_cell_j: f64,
}

impl HeatAccount {
    /// The contact's part of the account.
    pub(crate) fn contact(&self) -> ContactTotals {
        ContactTotals {
            friction_to_body: self.friction_to_particle_j,
            friction_to_cells: self.friction_to_substrate_j,
            friction_without_cell: self.friction_without_cell_j,
            gap_to_body: self.gap_to_particle_j,
        }
    }

    /// Takes the contact's part of the account from `t`.
    pub(crate) fn set_contact(&mut self, t: ContactTotals) {
        self.friction_to_particle_j = t.friction_to_body;
        self.friction_to_substrate_j = t.friction_to_cells;
        self.friction_without_cell_j = t.friction_without_cell;
        self.gap_to_particle_j = t.gap_to_body;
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
    /// The step lengths of the plan, in order (s): from `first_dt`, each `growth` times the
    /// last, at most `duration / COOLING_MIN_STEPS`, the last cut to end at `duration`.
    pub fn steps(self) -> impl Iterator<Item = f64> {
        let max_dt = self.duration / COOLING_MIN_STEPS;
        let (mut t, mut dt) = (0.0, self.first_dt.min(max_dt));
        std::iter::from_fn(move || {
            if t >= self.duration * (1.0 - 1e-12) {
                return None;
            }
            let h = dt.min(self.duration - t);
            t += h;
            dt = (dt * self.growth).min(max_dt);
            Some(h)
        })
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

/// Least substrate fraction of a cell whose temperature counts for the hottest substrate
/// temperature and the melt watch (–): every cell holding PEEK, the one-cell layer at the
/// particle included, as the paper's mass-averaged temperature fields show it, but not the
/// traces of material the remap leaves in a void cell.
pub const HOT_CELL_FRACTION: f64 = 0.01;

/// The bodies of one heat model, borrowed for a step or the cooling: what differs between
/// the 3D and the r–z models (their kernels, pairing and solvers). [`HeatBook::step`] and
/// [`HeatBook::cool`] order the calls once for both.
pub(crate) trait HeatSides {
    /// The implicit solvers of the cooling phase.
    type Cooling;
    /// `Σ φ_m` of every substrate cell now.
    fn fraction(&self) -> &[f64];
    /// The particle's nodal temperatures from its element ones into `book.node_t`.
    fn read_nodes(&mut self, book: &mut HeatBook) -> Result<(), ThermalError>;
    /// The cells' mixture temperatures into `book.cell_t`.
    fn read_cells(&mut self, book: &mut HeatBook) -> Result<(), ThermalError>;
    /// Clears the book's heats, pairs the coupling points with their cells and adds the
    /// contact heat of `rule` over `dt` ([`HeatBook::clear_heat`], then the exchange).
    fn exchange(
        &mut self,
        book: &mut HeatBook,
        rule: &ContactRule,
        dt: f64,
    ) -> Result<(), ThermalError>;
    /// One explicit conduction step in both bodies over `dt`: the temperatures, the boundary
    /// heat and the stable step in `book`, the nodes' enthalpy change added to their heat
    /// ([`HeatBook::add_conduction_to_nodes`]).
    fn conduct(&mut self, book: &mut HeatBook, dt: f64) -> Result<(), ThermalError>;
    /// The book's node heats to the particle's elements, its cell heats to the cells'
    /// materials ([`HeatBook::heat_cells`]).
    fn heat_bodies(&mut self, book: &HeatBook) -> Result<(), ThermalError>;
    /// The implicit solvers of both bodies on their present geometry and content.
    fn start_cooling(&mut self, book: &HeatBook) -> Result<Self::Cooling, ThermalError>;
    /// The book's heats into its node and cell temperatures, then one backward-Euler step
    /// of `h` in each body.
    fn cooling_step(
        &mut self,
        cooling: &mut Self::Cooling,
        book: &mut HeatBook,
        h: f64,
    ) -> Result<(), ThermalError>;
    /// The book's temperatures back into the solvers: the elements' from the nodes, each
    /// present material of a cell to the cell's.
    fn end_cooling(&mut self, book: &HeatBook) -> Result<(), ThermalError>;
}

/// A heat model: the shared book and the kernels `K` of its geometry (the 3D
/// [`crate::heat::ImpactHeat`], the r–z [`crate::rz_heat::RzImpactHeat`]).
pub struct HeatModel<K> {
    pub(crate) book: HeatBook,
    pub(crate) kernels: K,
}

impl<K> HeatModel<K> {
    /// The state to checkpoint.
    pub fn state(&self) -> HeatState {
        self.book.state()
    }

    /// Pours a checkpointed state into a model built from the same case.
    pub fn restore(&mut self, state: HeatState) -> Result<(), ThermalError> {
        self.book.restore(state)
    }

    /// Largest stable step of the explicit conduction (s); infinite without conduction.
    pub fn stable_time_step(&self) -> f64 {
        self.book.stable_dt
    }

    /// Heat exchanged so far (J, in the modelled part).
    pub fn account(&self) -> HeatAccount {
        self.book.account
    }

    /// The melt bookkeeping.
    pub fn melt(&self) -> &MeltWatch {
        &self.book.watch
    }

    /// The melt bookkeeping (write), for the melt depth at output times.
    pub fn melt_mut(&mut self) -> &mut MeltWatch {
        &mut self.book.watch
    }

    /// The settings in force.
    pub fn settings(&self) -> &HeatSettings {
        &self.book.settings
    }

    /// Melted substrate volume now at material fraction `phi` (m³, modelled part).
    pub fn melted_volume_at(&self, phi: &[f64]) -> f64 {
        self.book.melted_volume(phi)
    }
}

/// Temperatures, heats and accumulators of one heat model (module documentation).
#[derive(Clone, Debug)]
pub(crate) struct HeatBook {
    pub settings: HeatSettings,
    /// Thermal data of each substrate material, in the Euler solver's order.
    pub materials: Vec<ThermalMaterial>,
    /// Volume of each substrate cell (m³).
    pub cell_volume: Vec<f64>,
    /// Particle nodal temperatures (K) now and at the start of the step.
    pub node_t: Vec<f64>,
    pub node_t0: Vec<f64>,
    /// Heat into each particle node over the step (J).
    pub node_heat: Vec<f64>,
    /// Substrate cell mixture temperatures (K) now and at the start of the step.
    pub cell_t: Vec<f64>,
    pub cell_t0: Vec<f64>,
    /// Heat into each substrate cell over the step (J).
    pub cell_heat: Vec<f64>,
    /// Stable step of the explicit conduction (s); infinite without conduction.
    pub stable_dt: f64,
    pub account: HeatAccount,
    pub watch: MeltWatch,
}

impl HeatBook {
    /// The book of a particle of `nodes` nodes on a substrate of `materials` (in the Euler
    /// solver's order) whose cells have volumes `cell_volume`; the melt watch follows the
    /// first material and starts watching at the first [`HeatBook::watch_from`].
    pub fn new(
        settings: HeatSettings,
        materials: &[Material],
        cell_volume: Vec<f64>,
        nodes: usize,
    ) -> Result<HeatBook, ThermalError> {
        let melt = materials.first();
        let melting = (
            melt.map_or(f64::INFINITY, |m| m.melting_temperature()),
            melt.and_then(|m| m.glass_transition),
        );
        let materials: Vec<ThermalMaterial> = materials.iter().map(Into::into).collect();
        settings.gap.validate()?;
        let n = cell_volume.len();
        let watch = MeltWatch::new(melting.0, melting.1, HOT_CELL_FRACTION, &[], &[])?;
        Ok(HeatBook {
            settings,
            materials,
            cell_volume,
            node_t: vec![0.0; nodes],
            node_t0: vec![0.0; nodes],
            node_heat: vec![0.0; nodes],
            cell_t: vec![0.0; n],
            cell_t0: vec![0.0; n],
            cell_heat: vec![0.0; n],
            stable_dt: f64::INFINITY,
            account: HeatAccount::default(),
            watch,
        })
    }

    /// Starts the melt watch on the cell temperatures read last, at material fraction `phi`.
    pub fn watch_from(&mut self, phi: &[f64]) -> Result<(), ThermalError> {
        let w = &self.watch;
        self.watch = MeltWatch::new(w.tm, w.tg, HOT_CELL_FRACTION, phi, &self.cell_t)?;
        Ok(())
    }

    /// Whether any heat moves besides the solvers' own adiabatic heating.
    pub fn exchanges_heat(&self) -> bool {
        self.settings.conduction || self.settings.friction_heating
    }

    /// The contact rule of an impact step.
    pub fn impact_rule(&self) -> ContactRule {
        ContactRule {
            friction_heating: self.settings.friction_heating,
            friction_to_body: self.settings.friction_to_particle,
            gap: self.settings.conduction.then_some(self.settings.gap),
        }
    }

    /// The contact rule of the cooling: the last contact, no friction any more.
    pub fn cooling_rule(&self) -> ContactRule {
        ContactRule {
            friction_heating: false,
            friction_to_body: self.settings.friction_to_particle,
            gap: Some(self.settings.gap),
        }
    }

    /// The state to checkpoint.
    pub fn state(&self) -> HeatState {
        let w = self.watch.state();
        HeatState {
            account: self.account,
            above_tm: w.above_tm,
            above_tg: w.above_tg,
            max_temperature: w.max_temperature,
            max_melted_volume: w.max_melted_volume,
            max_melt_depth: w.max_melt_depth,
            watched: w.watched,
            stable_dt: self.stable_dt,
        }
    }

    /// Pours a checkpointed state into a book built from the same case.
    pub fn restore(&mut self, state: HeatState) -> Result<(), ThermalError> {
        self.watch.restore(MeltState {
            above_tm: state.above_tm,
            above_tg: state.above_tg,
            max_temperature: state.max_temperature,
            max_melted_volume: state.max_melted_volume,
            max_melt_depth: state.max_melt_depth,
            watched: state.watched,
        })?;
        self.account = state.account;
        self.stable_dt = state.stable_dt;
        self.cell_heat.iter_mut().for_each(|q| *q = 0.0);
        Ok(())
    }

    /// Cell mixture temperatures (mass-averaged over the cell's `materials`).
    pub fn read_cells(&mut self, materials: &[CellMaterial<'_>]) -> Result<(), ThermalError> {
        mixture_temperature_into(materials, &self.cell_volume, &mut self.cell_t)
    }

    /// Keeps the temperatures at the start of a step.
    pub fn begin_step(&mut self) {
        self.node_t0.copy_from_slice(&self.node_t);
        self.cell_t0.copy_from_slice(&self.cell_t);
    }

    /// Zeroes the heat buffers before a contact exchange: every node, and the `cells` the
    /// last pairing wrote (the only ones written).
    pub fn clear_heat(&mut self, cells: &[usize]) {
        self.node_heat.iter_mut().for_each(|q| *q = 0.0);
        for &c in cells {
            self.cell_heat[c] = 0.0;
        }
    }

    /// Adds the conduction's enthalpy change of every particle node of capacity `masses`
    /// (kg) and `material` to its contact heat.
    pub fn add_conduction_to_nodes(&mut self, masses: &[f64], material: &ThermalMaterial) {
        let c = &material.specific_heat;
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

    /// The contact exchange of a step: the cells' side from the book and `fields`, the
    /// running totals of the account; `exchange` is given the nodal temperatures, the
    /// cells' side and the heat buffers, and calls the geometry's pairing exchange.
    pub fn contact_exchange(
        &mut self,
        fields: &[MaterialField<'_>],
        exchange: impl FnOnce(&[f64], &CellSide<'_>, ContactHeat<'_>) -> Result<(), ThermalError>,
    ) -> Result<(), ThermalError> {
        let cells = CellSide {
            temperature: &self.cell_t,
            volume: &self.cell_volume,
            fields,
            materials: &self.materials,
        };
        let mut totals = self.account.contact();
        let heat = ContactHeat {
            node_heat: &mut self.node_heat,
            cell_heat: &mut self.cell_heat,
            totals: &mut totals,
        };
        exchange(&self.node_t, &cells, heat)?;
        self.account.set_contact(totals);
        Ok(())
    }

    /// Cell heat (contact heat plus, in conduction, the conduction's enthalpy change) to the
    /// cells' `materials` in proportion to their heat capacity.
    pub fn heat_cells(&self, materials: &mut [CellMaterialMut<'_>]) -> Result<(), ThermalError> {
        let change = self.settings.conduction.then_some(MixtureChange {
            before: &self.cell_t0,
            after: &self.cell_t,
        });
        heat_mixed_cells(
            &self.materials,
            materials,
            &self.cell_volume,
            &self.cell_heat,
            change,
        )
    }

    /// Time above `Tm`/`Tg`, the largest temperature and melted volume after a step, at
    /// material fraction `phi`.
    pub fn watch_step(&mut self, phi: &[f64], dt: f64) -> Result<(), ThermalError> {
        self.watch.step(phi, &self.cell_t, &self.cell_volume, dt)
    }

    /// Melted substrate volume now at material fraction `phi` (m³).
    pub fn melted_volume(&self, phi: &[f64]) -> f64 {
        // The watch and the volumes are the substrate's, one entry per cell.
        self.watch
            .melted_volume(phi, &self.cell_volume)
            .unwrap_or(0.0)
    }

    /// One thermal step of length `dt` after the mechanical step (the steps of
    /// [`crate::heat`]'s module documentation).
    pub fn step(&mut self, s: &mut impl HeatSides, dt: f64) -> Result<(), ThermalError> {
        if !self.exchanges_heat() {
            // Adiabatic: only the melt bookkeeping, which reads the cells.
            s.read_cells(self)?;
            return self.watch_step(s.fraction(), dt);
        }
        s.read_nodes(self)?;
        s.read_cells(self)?;
        self.begin_step();
        let rule = self.impact_rule();
        s.exchange(self, &rule, dt)?;
        if self.settings.conduction {
            s.conduct(self, dt)?;
        }
        s.heat_bodies(self)?;
        // The melt bookkeeping reads the cells; the nodes are read again at the next step.
        s.read_cells(self)?;
        self.watch_step(s.fraction(), dt)
    }

    /// Cooling after the impact: heat conduction alone on the final geometry, backward
    /// Euler (sparse Cholesky) with the steps of `plan`; heat crosses the last contact
    /// through the gap conductance (exponential pair relaxation, split from the
    /// conduction). The temperatures of both bodies are updated in place.
    pub fn cool(
        &mut self,
        s: &mut impl HeatSides,
        plan: CoolingPlan,
    ) -> Result<CoolingReport, ThermalError> {
        let started = std::time::Instant::now();
        if plan.duration <= 0.0 {
            return Ok(CoolingReport::default());
        }
        s.read_nodes(self)?;
        s.read_cells(self)?;
        let mut cooling = s.start_cooling(self)?;
        let gap_before = self.account.gap_to_particle_j;
        let rule = self.cooling_rule();
        let mut report = CoolingReport::default();
        for h in plan.steps() {
            s.exchange(self, &rule, h)?;
            s.cooling_step(&mut cooling, self, h)?;
            self.watch.advance(s.fraction(), &self.cell_t, h)?;
            report.duration_s += h;
            report.steps += 1;
        }
        s.end_cooling(self)?;
        report.gap_to_particle_j = self.account.gap_to_particle_j - gap_before;
        report.final_max_temperature_k = self.watch.hottest();
        report.wall_s = started.elapsed().as_secs_f64();
        Ok(report)
    }
}

/// Each cell's temperature where the material is present (`φ > 0`) to the cell's `t`.
pub(crate) fn set_present(fraction: &[f64], temperature: &mut [f64], t: &[f64]) {
    for ((x, &f), &tc) in temperature.iter_mut().zip(fraction).zip(t) {
        if f > 0.0 {
            *x = tc;
        }
    }
}
