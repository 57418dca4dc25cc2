//! The heat bookkeeping the 3D ([`crate::heat`]) and the r–z ([`crate::rz_heat`]) heat
//! models share: the settings, the nodal and cell temperatures and heats of one thermal
//! step, the heat account, the melt watch and their checkpoint state. Each model adds its
//! own conduction kernels and contact pairing and orders the calls (the step of
//! [`crate::heat`]'s module documentation).

use coldspray_thermal::{
    CellMaterial, CellMaterialMut, ContactRule, MeltState, MeltWatch, MixtureChange, ThermalError,
    ThermalMaterial, heat_mixed_cells, mixture_temperature_into,
};

use crate::heat::{HOT_CELL_FRACTION, HeatAccount, HeatSettings, HeatState};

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
    /// The book of a particle of `nodes` nodes on a substrate of `materials` whose cells
    /// have volumes `cell_volume`; the melt watch follows the first material and starts
    /// watching at the first [`HeatBook::watch_from`].
    pub fn new(
        settings: HeatSettings,
        materials: Vec<ThermalMaterial>,
        cell_volume: Vec<f64>,
        nodes: usize,
        melting: (f64, Option<f64>),
    ) -> Result<HeatBook, ThermalError> {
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
}
