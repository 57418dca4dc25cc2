//! Heat in the axisymmetric (r–z) impact: the steps of [`crate::heat`] (its module
//! documentation) on the r–z pieces of `coldspray-thermal`: the particle's ring quads
//! ([`QuadConduction`], 2 × 2 Gauss with the ring weight `2π r`), the substrate's ring
//! finite volumes ([`RzGridConduction`]), the outline's coupling points paired with their
//! ring cells ([`RzContactPairs`]) and, for the cooling phase, the backward-Euler solvers
//! [`ImplicitQuadConduction`] and [`ImplicitRzGridConduction`].
//!
//! The substrate's outer cylinder and bottom are held at the substrate's initial
//! temperature in conduction, its top (void) is insulated and the axis needs no condition
//! (its faces have no area). Heats and enthalpies are those of the whole body of
//! revolution, conserved to round-off apart from the fixed outer faces.

use coldspray_coupling::RzPenaltyCoupling;
use coldspray_euler::rz::RzEulerSolver;
use coldspray_lagrange::RzSolid;
use coldspray_thermal::{
    CellMaterial, CellMaterialMut, CellSide, ContactHeat, ContactRule, FaceCondition,
    GridConductionSettings, ImplicitQuadConduction, ImplicitRzGridConduction, ImplicitSettings,
    MaterialField, MeltWatch, QuadConduction, RzBodySide, RzBoundary, RzContactPairs, RzFace,
    RzGridConduction, ThermalError, ThermalMaterial,
};

use crate::heat::{CoolingPlan, CoolingReport, HeatAccount, HeatSettings, HeatState, set_present};
use crate::heat_book::HeatBook;

/// The heat model of an r–z impact (module documentation).
pub struct RzImpactHeat {
    book: HeatBook,
    particle: QuadConduction,
    substrate: RzGridConduction,
    boundary: RzBoundary,
    /// The coupling points paired with the ring cells holding them.
    contact: RzContactPairs,
}

impl RzImpactHeat {
    /// The heat model of a particle `solid` (its reference geometry) coupled along
    /// `segments` with a substrate solver whose cells have material fraction `phi`.
    pub fn new(
        settings: HeatSettings,
        solid: &RzSolid,
        substrate: &RzEulerSolver,
        coupling: &RzPenaltyCoupling,
        segments: &[[usize; 2]],
        phi: &[f64],
    ) -> Result<RzImpactHeat, ThermalError> {
        let particle = QuadConduction::new(
            solid.reference_positions(),
            &solid.connectivity(),
            solid.material().into(),
        )?;
        let materials: Vec<ThermalMaterial> =
            substrate.materials().iter().map(Into::into).collect();
        let t_out = FaceCondition::FixedTemperature(settings.outer_temperature);
        let boundary = RzBoundary::insulated()
            .with(RzFace::RMax, t_out)
            .with(RzFace::ZMin, t_out);
        let grid = substrate.grid();
        let conduction = RzGridConduction::new(
            grid,
            materials.clone(),
            boundary,
            GridConductionSettings::default(),
        )?;
        let n = grid.cell_count();
        let mut volumes = vec![0.0; n];
        conduction.cell_volumes_into(&mut volumes)?;
        let contact = RzContactPairs::new(segments, coupling.points(), solid.node_count(), n)?;
        let melt = substrate.materials().first();
        let melting = (
            melt.map_or(f64::INFINITY, |m| m.melting_temperature()),
            melt.and_then(|m| m.glass_transition),
        );
        let book = HeatBook::new(settings, materials, volumes, solid.node_count(), melting)?;
        let mut heat = RzImpactHeat {
            book,
            particle,
            substrate: conduction,
            boundary,
            contact,
        };
        heat.read_temperatures(solid, substrate)?;
        if settings.conduction {
            let fields = fields(substrate);
            let sp = heat
                .particle
                .stable_time_step(solid.positions(), &heat.book.node_t)?;
            let ss = heat
                .substrate
                .stable_time_step(&fields, &heat.book.cell_t)?;
            heat.book.stable_dt = sp.min(ss);
        }
        heat.book.watch_from(phi)?;
        Ok(heat)
    }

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

    /// Heat exchanged so far (J, whole body of revolution).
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

    /// Melted substrate volume now at material fraction `phi` (m³).
    pub fn melted_volume_now(&self, phi: &[f64]) -> f64 {
        self.book.melted_volume(phi)
    }

    /// Nodal temperatures from the element ones, cell mixture temperatures from the
    /// materials'.
    fn read_temperatures(
        &mut self,
        solid: &RzSolid,
        substrate: &RzEulerSolver,
    ) -> Result<(), ThermalError> {
        self.particle
            .nodal_temperatures_into(solid.element_temperatures(), &mut self.book.node_t)?;
        self.read_cell_temperatures(substrate)
    }

    /// Cell mixture temperatures (mass-averaged over the cell's materials).
    fn read_cell_temperatures(&mut self, substrate: &RzEulerSolver) -> Result<(), ThermalError> {
        let materials: Vec<CellMaterial<'_>> = (substrate.cells().materials.iter())
            .map(|fm| CellMaterial {
                volume_fraction: &fm.volume_fraction,
                density: &fm.density,
                temperature: &fm.temperature,
            })
            .collect();
        self.book.read_cells(&materials)
    }

    /// One thermal step of length `dt` after the mechanical step, the substrate's cells at
    /// material fraction `phi` (the steps of [`crate::heat`]).
    pub fn step(
        &mut self,
        solid: &mut RzSolid,
        substrate: &mut RzEulerSolver,
        coupling: &RzPenaltyCoupling,
        segments: &[[usize; 2]],
        phi: &[f64],
        dt: f64,
    ) -> Result<(), ThermalError> {
        if !self.book.exchanges_heat() {
            // Adiabatic: only the melt bookkeeping, which reads the cells.
            self.read_cell_temperatures(substrate)?;
            return self.book.watch_step(phi, dt);
        }
        self.read_temperatures(solid, substrate)?;
        self.book.begin_step();
        let rule = self.book.impact_rule();
        self.contact_heat(substrate, coupling, segments, dt, &rule)?;
        if self.book.settings.conduction {
            let fields = fields(substrate);
            let b = &mut self.book;
            let rp = self.particle.step(solid.positions(), &mut b.node_t, dt)?;
            let rs = self.substrate.step(&fields, &mut b.cell_t, dt)?;
            b.account.boundary_j += rs.boundary_heat;
            b.stable_dt = rp.stable_dt.min(rs.stable_dt);
            b.add_conduction_to_nodes(self.particle.node_masses(), self.particle.material());
        }
        self.particle
            .add_nodal_heat_to_elements(solid.temperatures_mut(), &self.book.node_heat)?;
        self.heat_cells(substrate)?;
        self.read_cell_temperatures(substrate)?;
        self.book.watch_step(phi, dt)
    }

    /// Zeroes the heat buffers, pairs the coupling points with their ring cells and adds the
    /// contact heat of `rule` over `dt` into the book's node and cell heats.
    fn contact_heat(
        &mut self,
        substrate: &RzEulerSolver,
        coupling: &RzPenaltyCoupling,
        segments: &[[usize; 2]],
        dt: f64,
        rule: &ContactRule,
    ) -> Result<(), ThermalError> {
        self.book.clear_heat(self.contact.cells());
        self.contact.pair(substrate.grid(), coupling.points())?;
        let b = &mut self.book;
        let body = RzBodySide {
            segments,
            temperature: &b.node_t,
            mass: self.particle.node_masses(),
            material: self.particle.material(),
        };
        let fields = fields(substrate);
        let cells = CellSide {
            temperature: &b.cell_t,
            volume: &b.cell_volume,
            fields: &fields,
            materials: &b.materials,
        };
        let mut totals = b.account.contact();
        let heat = ContactHeat {
            node_heat: &mut b.node_heat,
            cell_heat: &mut b.cell_heat,
            totals: &mut totals,
        };
        self.contact.exchange(&body, &cells, rule, dt, heat)?;
        b.account.set_contact(totals);
        Ok(())
    }

    /// Cell heat to the cells' materials ([`HeatBook::heat_cells`]).
    fn heat_cells(&mut self, substrate: &mut RzEulerSolver) -> Result<(), ThermalError> {
        let mut materials: Vec<CellMaterialMut<'_>> = (substrate.cells_mut().materials)
            .iter_mut()
            .map(|fm| CellMaterialMut {
                volume_fraction: &fm.volume_fraction,
                density: &fm.density,
                temperature: &mut fm.temperature,
            })
            .collect();
        self.book.heat_cells(&mut materials)
    }

    /// Cooling after the impact, as [`crate::heat::ImpactHeat::cool`]: conduction alone on
    /// the final geometry, backward Euler with the steps of `plan`, heat crossing the last
    /// contact through the gap conductance; the temperatures of both bodies are updated in
    /// place.
    pub fn cool(
        &mut self,
        solid: &mut RzSolid,
        substrate: &mut RzEulerSolver,
        coupling: &RzPenaltyCoupling,
        segments: &[[usize; 2]],
        phi: &[f64],
        plan: CoolingPlan,
    ) -> Result<CoolingReport, ThermalError> {
        let started = std::time::Instant::now();
        if plan.duration <= 0.0 {
            return Ok(CoolingReport::default());
        }
        self.read_temperatures(solid, substrate)?;
        let fields_now = fields(substrate);
        let mut grid_solver = ImplicitRzGridConduction::new(
            substrate.grid(),
            self.book.materials.clone(),
            self.boundary,
            GridConductionSettings::default(),
            &fields_now,
            ImplicitSettings::default(),
        )?;
        let mut quad_solver = ImplicitQuadConduction::new(
            &self.particle,
            solid.positions(),
            ImplicitSettings::default(),
        )?;
        let gap_before = self.book.account.gap_to_particle_j;
        let rule = self.book.cooling_rule();
        let mut report = CoolingReport::default();
        for h in plan.steps() {
            self.contact_heat(substrate, coupling, segments, h, &rule)?;
            let b = &mut self.book;
            self.particle.add_nodal_heat(&mut b.node_t, &b.node_heat)?;
            let f = fields(substrate);
            self.substrate.add_heat(&f, &mut b.cell_t, &b.cell_heat)?;
            quad_solver.step(&mut b.node_t, h)?;
            grid_solver.step(&mut b.cell_t, h)?;
            b.watch.advance(phi, &b.cell_t, h)?;
            report.duration_s += h;
            report.steps += 1;
        }
        self.particle
            .element_temperatures_into(&self.book.node_t, solid.temperatures_mut())?;
        for fm in &mut substrate.cells_mut().materials {
            set_present(&fm.volume_fraction, &mut fm.temperature, &self.book.cell_t);
        }
        report.gap_to_particle_j = self.book.account.gap_to_particle_j - gap_before;
        report.final_max_temperature_k = self.book.watch.hottest();
        report.wall_s = started.elapsed().as_secs_f64();
        Ok(report)
    }
}

/// The substrate's materials as the conduction kernels read them.
fn fields(substrate: &RzEulerSolver) -> Vec<MaterialField<'_>> {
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
