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
    CellMaterial, CellMaterialMut, ContactRule, FaceCondition, GridConductionSettings,
    ImplicitQuadConduction, ImplicitRzGridConduction, ImplicitSettings, MaterialField,
    QuadConduction, RzBodySide, RzBoundary, RzContactPairs, RzFace, RzGridConduction, ThermalError,
};

use crate::heat::{CoolingPlan, CoolingReport, HeatSettings};
use crate::heat_book::{HeatBook, HeatModel, HeatSides, set_present};

/// The heat model of an r–z impact (module documentation).
pub type RzImpactHeat = HeatModel<RzKernels>;

/// The r–z kernels of [`RzImpactHeat`].
pub struct RzKernels {
    particle: QuadConduction,
    substrate: RzGridConduction,
    boundary: RzBoundary,
    /// The coupling points paired with the ring cells holding them.
    contact: RzContactPairs,
}

impl HeatModel<RzKernels> {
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
        let t_out = FaceCondition::FixedTemperature(settings.outer_temperature);
        let boundary = RzBoundary::insulated()
            .with(RzFace::RMax, t_out)
            .with(RzFace::ZMin, t_out);
        let grid = substrate.grid();
        let conduction = RzGridConduction::new(
            grid,
            substrate.materials().iter().map(Into::into).collect(),
            boundary,
            GridConductionSettings::default(),
        )?;
        let n = grid.cell_count();
        let mut volumes = vec![0.0; n];
        conduction.cell_volumes_into(&mut volumes)?;
        let book = HeatBook::new(settings, substrate.materials(), volumes, solid.node_count())?;
        let contact = RzContactPairs::new(segments, coupling.points(), solid.node_count(), n)?;
        let kernels = RzKernels {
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
        heat.book.watch_from(phi)?;
        Ok(heat)
    }

    /// One thermal step of length `dt` after the mechanical step, the substrate's cells at
    /// material fraction `phi` (the steps of [`crate::heat`]).
    pub fn step(&mut self, bodies: RzBodies<'_>, dt: f64) -> Result<(), ThermalError> {
        let (book, mut sides) = self.sides(bodies);
        book.step(&mut sides, dt)
    }

    /// Cooling after the impact, as the 3D model's ([`crate::heat::ImpactHeat::cool`]);
    /// the temperatures of both bodies are updated in place.
    pub fn cool(
        &mut self,
        bodies: RzBodies<'_>,
        plan: CoolingPlan,
    ) -> Result<CoolingReport, ThermalError> {
        let (book, mut sides) = self.sides(bodies);
        book.cool(&mut sides, plan)
    }

    /// The bodies of a step or the cooling, borrowed with the model's kernels.
    fn sides<'a>(&'a mut self, bodies: RzBodies<'a>) -> (&'a mut HeatBook, Sides<'a>) {
        let k = &mut self.kernels;
        let sides = Sides {
            particle: &mut k.particle,
            kernel: &mut k.substrate,
            contact: &mut k.contact,
            boundary: k.boundary,
            b: bodies,
        };
        (&mut self.book, sides)
    }
}

/// The bodies an r–z heat step works on: the particle, the substrate, their coupling along
/// the outline `segments`, and the substrate's `Σ φ_m` per cell.
pub struct RzBodies<'a> {
    /// The particle.
    pub solid: &'a mut RzSolid,
    /// The substrate.
    pub substrate: &'a mut RzEulerSolver,
    /// The coupling.
    pub coupling: &'a RzPenaltyCoupling,
    /// The coupled outline segments.
    pub segments: &'a [[usize; 2]],
    /// `Σ φ_m` per substrate cell.
    pub phi: &'a [f64],
}

/// The particle's nodal temperatures from its element ones.
fn read_nodes(
    p: &QuadConduction,
    solid: &RzSolid,
    book: &mut HeatBook,
) -> Result<(), ThermalError> {
    p.nodal_temperatures_into(solid.element_temperatures(), &mut book.node_t)
}

/// Cell mixture temperatures (mass-averaged over the cell's materials).
fn read_cells(substrate: &RzEulerSolver, book: &mut HeatBook) -> Result<(), ThermalError> {
    let materials: Vec<CellMaterial<'_>> = (substrate.cells().materials.iter())
        .map(|fm| CellMaterial {
            volume_fraction: &fm.volume_fraction,
            density: &fm.density,
            temperature: &fm.temperature,
        })
        .collect();
    book.read_cells(&materials)
}

/// The r–z bodies of a heat step ([`HeatSides`]).
struct Sides<'a> {
    particle: &'a mut QuadConduction,
    kernel: &'a mut RzGridConduction,
    contact: &'a mut RzContactPairs,
    boundary: RzBoundary,
    b: RzBodies<'a>,
}

impl HeatSides for Sides<'_> {
    type Cooling = (ImplicitQuadConduction, ImplicitRzGridConduction);

    fn fraction(&self) -> &[f64] {
        self.b.phi
    }

    fn read_nodes(&mut self, book: &mut HeatBook) -> Result<(), ThermalError> {
        read_nodes(self.particle, self.b.solid, book)
    }

    fn read_cells(&mut self, book: &mut HeatBook) -> Result<(), ThermalError> {
        read_cells(self.b.substrate, book)
    }

    fn exchange(
        &mut self,
        b: &mut HeatBook,
        rule: &ContactRule,
        dt: f64,
    ) -> Result<(), ThermalError> {
        b.clear_heat(self.contact.cells());
        let sub = &*self.b.substrate;
        self.contact.pair(sub.grid(), self.b.coupling.points())?;
        let fields = fields(sub);
        b.contact_exchange(&fields, |node_t, cells, heat| {
            let body = RzBodySide {
                segments: self.b.segments,
                temperature: node_t,
                mass: self.particle.node_masses(),
                material: self.particle.material(),
            };
            self.contact.exchange(&body, cells, rule, dt, heat)
        })
    }

    fn conduct(&mut self, b: &mut HeatBook, dt: f64) -> Result<(), ThermalError> {
        let fields = fields(self.b.substrate);
        let x = self.b.solid.positions();
        let rp = self.particle.step(x, &mut b.node_t, dt)?;
        let rs = self.kernel.step(&fields, &mut b.cell_t, dt)?;
        b.account.boundary_j += rs.boundary_heat;
        b.stable_dt = rp.stable_dt.min(rs.stable_dt);
        b.add_conduction_to_nodes(self.particle.node_masses(), self.particle.material());
        Ok(())
    }

    fn heat_bodies(&mut self, b: &HeatBook) -> Result<(), ThermalError> {
        self.particle
            .add_nodal_heat_to_elements(self.b.solid.temperatures_mut(), &b.node_heat)?;
        let mut materials: Vec<CellMaterialMut<'_>> = (self.b.substrate.cells_mut().materials)
            .iter_mut()
            .map(|fm| CellMaterialMut {
                volume_fraction: &fm.volume_fraction,
                density: &fm.density,
                temperature: &mut fm.temperature,
            })
            .collect();
        b.heat_cells(&mut materials)
    }

    fn start_cooling(&mut self, b: &HeatBook) -> Result<Self::Cooling, ThermalError> {
        let grid = ImplicitRzGridConduction::new(
            self.b.substrate.grid(),
            b.materials.clone(),
            self.boundary,
            GridConductionSettings::default(),
            &fields(self.b.substrate),
            ImplicitSettings::default(),
        )?;
        let quad = ImplicitQuadConduction::new(
            self.particle,
            self.b.solid.positions(),
            ImplicitSettings::default(),
        )?;
        Ok((quad, grid))
    }

    fn cooling_step(
        &mut self,
        (quad, grid): &mut Self::Cooling,
        b: &mut HeatBook,
        h: f64,
    ) -> Result<(), ThermalError> {
        self.particle.add_nodal_heat(&mut b.node_t, &b.node_heat)?;
        let f = fields(self.b.substrate);
        self.kernel.add_heat(&f, &mut b.cell_t, &b.cell_heat)?;
        quad.step(&mut b.node_t, h)?;
        grid.step(&mut b.cell_t, h)?;
        Ok(())
    }

    fn end_cooling(&mut self, b: &HeatBook) -> Result<(), ThermalError> {
        self.particle
            .element_temperatures_into(&b.node_t, self.b.solid.temperatures_mut())?;
        for fm in &mut self.b.substrate.cells_mut().materials {
            set_present(&fm.volume_fraction, &mut fm.temperature, &b.cell_t);
        }
        Ok(())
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
