//! Heat in the coupled impact: the order of the heat calls of one step and of the cooling
//! after the impact, and the run's heat bookkeeping (settings, account, checkpoint state).
//! The physics lives in `coldspray-thermal`: the contact heat (`contact_heat`), the mixed
//! cells (`mixed_cells`), the conduction kernels and the melt watch (`melt_watch`).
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
//! 2. Contact heat: every coupling point in contact is paired with its substrate cell; its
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
//! 5. The melt watch follows the substrate's cell temperatures.
//!
//! Adiabatic mode keeps only the plastic heating the mechanical solvers do themselves, as an
//! adiabatic analysis of the commercial code the paper used: friction heat is counted as
//! dissipated energy but heats nothing, and the Johnson–Cook law caps every temperature at
//! the melting point (the paper's observation for its AH runs). Friction heat at the
//! interface is what takes the coupled analysis above it.

use coldspray_coupling::PenaltyCoupling;
use coldspray_euler::EulerSolver;
use coldspray_lagrange::Solid;
use coldspray_mesh::{HexMesh, RectilinearGrid};
use coldspray_thermal::{
    BodySide, CellMaterial, CellMaterialMut, ContactPairs, ContactRule, FaceCondition,
    GridBoundary, GridConduction, GridConductionSettings, GridFace, HexConduction,
    ImplicitGridConduction, ImplicitHexConduction, ImplicitSettings, MaterialField, ThermalError,
};

pub use crate::heat_book::{
    COOLING_MIN_STEPS, CoolingPlan, CoolingReport, HOT_CELL_FRACTION, HeatAccount, HeatModel,
    HeatSettings, HeatState,
};
use crate::heat_book::{HeatBook, HeatSides, set_present};

/// The heat model of an impact (module documentation).
pub type ImpactHeat = HeatModel<HexKernels>;

/// The 3D kernels of [`ImpactHeat`].
pub struct HexKernels {
    particle: HexConduction,
    substrate: GridConduction,
    boundary: GridBoundary,
    /// The coupling points paired with the cells holding them.
    contact: ContactPairs,
}

impl HeatModel<HexKernels> {
    /// The heat model of a particle `mesh` (reference geometry) and a substrate solver.
    pub fn new(
        settings: HeatSettings,
        mesh: &HexMesh,
        solid: &Solid,
        substrate: &EulerSolver,
        coupling: &PenaltyCoupling,
        facets: &[[usize; 4]],
    ) -> Result<ImpactHeat, ThermalError> {
        let particle = HexConduction::new(mesh, solid.material().into())?;
        let book = HeatBook::new(
            settings,
            substrate.materials(),
            cell_volumes(substrate.grid()),
            solid.node_count(),
        )?;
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
            book.materials.clone(),
            boundary,
            GridConductionSettings::default(),
        )?;
        let n = grid.cell_count();
        let contact = ContactPairs::new(facets, coupling.points(), solid.node_count(), n)?;
        let kernels = HexKernels {
            particle,
            substrate: conduction,
            boundary,
            contact,
        };
        let mut heat = HeatModel { book, kernels };
        let k = &mut heat.kernels;
        read_nodes(&k.particle, solid, &mut heat.book)?;
        read_cells(substrate, &mut heat.book)?;
        if settings.conduction {
            let fields = fields(substrate);
            let sp = k
                .particle
                .stable_time_step(solid.positions(), &heat.book.node_t)?;
            let ss = k.substrate.stable_time_step(&fields, &heat.book.cell_t)?;
            heat.book.stable_dt = sp.min(ss);
        }
        heat.book.watch_from(substrate.material_fraction())?;
        Ok(heat)
    }

    /// The bodies of a step or the cooling, borrowed with the model's kernels.
    fn sides<'a>(
        &'a mut self,
        solid: &'a mut Solid,
        substrate: &'a mut EulerSolver,
        coupling: &'a PenaltyCoupling,
        facets: &'a [[usize; 4]],
    ) -> (&'a mut HeatBook, Sides<'a>) {
        let k = &mut self.kernels;
        let sides = Sides {
            particle: &mut k.particle,
            kernel: &mut k.substrate,
            contact: &mut k.contact,
            boundary: k.boundary,
            solid,
            substrate,
            coupling,
            facets,
        };
        (&mut self.book, sides)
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
        let (book, mut sides) = self.sides(solid, substrate, coupling, facets);
        book.step(&mut sides, dt)
    }

    /// Largest melted thickness along z over the columns of cells now (m); refreshes the
    /// running maximum (a pass over the grid: call it at output times).
    pub fn melt_depth_now(&mut self, substrate: &EulerSolver) -> Result<f64, ThermalError> {
        let phi = substrate.material_fraction();
        self.book.watch.melt_depth(substrate.grid(), phi)
    }

    /// Melted substrate volume now (m³, modelled part).
    pub fn melted_volume_now(&self, substrate: &EulerSolver) -> f64 {
        self.melted_volume_at(substrate.material_fraction())
    }

    /// Cooling after the impact (`HeatBook::cool`); the temperatures of both bodies are
    /// updated in place.
    pub fn cool(
        &mut self,
        solid: &mut Solid,
        substrate: &mut EulerSolver,
        coupling: &PenaltyCoupling,
        facets: &[[usize; 4]],
        plan: CoolingPlan,
    ) -> Result<CoolingReport, ThermalError> {
        let (book, mut sides) = self.sides(solid, substrate, coupling, facets);
        book.cool(&mut sides, plan)
    }
}

/// The particle's nodal temperatures from its element ones.
fn read_nodes(p: &HexConduction, solid: &Solid, book: &mut HeatBook) -> Result<(), ThermalError> {
    p.nodal_temperatures_into(solid.element_temperatures(), &mut book.node_t)
}

/// Cell mixture temperatures (mass-averaged over the cell's materials).
fn read_cells(substrate: &EulerSolver, book: &mut HeatBook) -> Result<(), ThermalError> {
    let materials: Vec<CellMaterial<'_>> = (substrate.cells().materials.iter())
        .map(|fm| CellMaterial {
            volume_fraction: &fm.volume_fraction,
            density: &fm.density,
            temperature: &fm.temperature,
        })
        .collect();
    book.read_cells(&materials)
}

/// The 3D bodies of a heat step ([`HeatSides`]).
struct Sides<'a> {
    particle: &'a mut HexConduction,
    kernel: &'a mut GridConduction,
    contact: &'a mut ContactPairs,
    boundary: GridBoundary,
    solid: &'a mut Solid,
    substrate: &'a mut EulerSolver,
    coupling: &'a PenaltyCoupling,
    facets: &'a [[usize; 4]],
}

impl HeatSides for Sides<'_> {
    type Cooling = (ImplicitHexConduction, ImplicitGridConduction);

    fn fraction(&self) -> &[f64] {
        self.substrate.material_fraction()
    }

    fn read_nodes(&mut self, book: &mut HeatBook) -> Result<(), ThermalError> {
        read_nodes(self.particle, self.solid, book)
    }

    fn read_cells(&mut self, book: &mut HeatBook) -> Result<(), ThermalError> {
        read_cells(self.substrate, book)
    }

    fn exchange(
        &mut self,
        b: &mut HeatBook,
        rule: &ContactRule,
        dt: f64,
    ) -> Result<(), ThermalError> {
        b.clear_heat(self.contact.cells());
        self.contact
            .pair(self.substrate.grid(), self.coupling.points())?;
        let fields = fields(self.substrate);
        b.contact_exchange(&fields, |node_t, cells, heat| {
            let body = BodySide {
                facets: self.facets,
                temperature: node_t,
                mass: self.particle.node_masses(),
                material: self.particle.material(),
            };
            self.contact.exchange(&body, cells, rule, dt, heat)
        })
    }

    fn conduct(&mut self, b: &mut HeatBook, dt: f64) -> Result<(), ThermalError> {
        let fields = fields(self.substrate);
        let rp = self
            .particle
            .step(self.solid.positions(), &mut b.node_t, dt)?;
        let rs = self.kernel.step(&fields, &mut b.cell_t, dt)?;
        b.account.boundary_j += rs.boundary_heat;
        b.stable_dt = rp.stable_dt.min(rs.stable_dt);
        b.add_conduction_to_nodes(self.particle.node_masses(), self.particle.material());
        Ok(())
    }

    fn heat_bodies(&mut self, b: &HeatBook) -> Result<(), ThermalError> {
        self.particle
            .add_nodal_heat_to_elements(self.solid.temperatures_mut(), &b.node_heat)?;
        // Only cells holding material are written, so the steps keep skipping calm void.
        let mut materials: Vec<CellMaterialMut<'_>> = (self.substrate.temperatures_mut())
            .map(|fm| CellMaterialMut {
                volume_fraction: fm.volume_fraction,
                density: fm.density,
                temperature: fm.temperature,
            })
            .collect();
        b.heat_cells(&mut materials)
    }

    fn start_cooling(&mut self, b: &HeatBook) -> Result<Self::Cooling, ThermalError> {
        let grid = ImplicitGridConduction::new(
            self.substrate.grid(),
            b.materials.clone(),
            self.boundary,
            GridConductionSettings::default(),
            &fields(self.substrate),
            ImplicitSettings::default(),
        )?;
        let hex = ImplicitHexConduction::new(
            self.particle,
            self.solid.positions(),
            ImplicitSettings::default(),
        )?;
        Ok((hex, grid))
    }

    fn cooling_step(
        &mut self,
        (hex, grid): &mut Self::Cooling,
        b: &mut HeatBook,
        h: f64,
    ) -> Result<(), ThermalError> {
        self.particle.add_nodal_heat(&mut b.node_t, &b.node_heat)?;
        let f = fields(self.substrate);
        self.kernel.add_heat(&f, &mut b.cell_t, &b.cell_heat)?;
        hex.step(&mut b.node_t, h)?;
        grid.step(&mut b.cell_t, h)?;
        Ok(())
    }

    fn end_cooling(&mut self, b: &HeatBook) -> Result<(), ThermalError> {
        self.particle
            .element_temperatures_into(&b.node_t, self.solid.temperatures_mut())?;
        for fm in self.substrate.temperatures_mut() {
            set_present(fm.volume_fraction, fm.temperature, &b.cell_t);
        }
        Ok(())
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

/// Volume of every cell of `grid` (m³), in cell order.
fn cell_volumes(grid: &RectilinearGrid) -> Vec<f64> {
    let [nx, ny, _] = grid.cells();
    (0..grid.cell_count())
        .map(|c| grid.cell_volume(c % nx, (c / nx) % ny, c / (nx * ny)))
        .collect()
}
