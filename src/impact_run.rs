//! A case whose target is the Eulerian substrate: the paper's impact, from the case to
//! the coupled model, its time loop and its results.

use std::path::Path;
use std::time::Instant;

use coldspray_euler::{Boundaries, Boundary};
use coldspray_material::{Material, ZERO_CELSIUS_K};
use coldspray_mesh::sphere;
use coldspray_mesh::vtk::PvdEntry;
use coldspray_thermal::GapConductance;
use serde::{Deserialize, Serialize};

use crate::case::{Case, SubstrateBoundary, Target, ThermalMode};
use crate::error::{DriverError, Guard};
use crate::frames::{write_grid_frame, write_solid_frame};
use crate::heat::{CoolingPlan, CoolingReport, HOT_CELL_FRACTION, HeatAccount, HeatSettings};
use crate::impact::{ImpactModel, ImpactSetup, ModelEnergies};
use crate::output::write_atomic;
use crate::run::{Progress, ProgressInfo, load_material_for};

/// How the impact ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// At the end the particle touches no substrate material and moves away from it.
    Rebounded,
    /// At the end the particle is held by substrate material: at least one coupling point
    /// in contact, and not moving away faster than 1 % of the impact speed.
    Anchored,
    /// The end time is too short to tell; run longer: at the end the particle still touches
    /// material but moves away from it faster than 1 % of the impact speed, or it touches
    /// nothing and does not move away (still on its way in, or at rest out of contact).
    Undecided,
}

impl Outcome {
    /// The outcome from the contact and the mass-averaged velocity along z at the end.
    pub fn classify(contact_points: usize, velocity_z: f64, impact_speed: f64) -> Outcome {
        let leaving = velocity_z > 0.01 * impact_speed;
        match (contact_points, leaving) {
            (0, _) if velocity_z > 0.0 => Outcome::Rebounded,
            (0, _) | (_, true) => Outcome::Undecided,
            _ => Outcome::Anchored,
        }
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// It reached the end time.
    Completed,
    /// It was stopped by the user (Ctrl-C); a checkpoint lets it continue.
    Stopped,
    /// A solver error or a run-time guard stopped it; `failure` says why.
    Failed,
}

/// `summary.json` of an impact: the paper's results and the facts of the run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ImpactSummary {
    /// Version of coldspray.
    pub version: String,
    /// Case name.
    pub case: String,
    /// `completed`, `stopped` or `failed`: the results below are those of the end time
    /// only when completed.
    pub status: RunStatus,
    /// Why the run failed (step, time, place and cause), when it did.
    pub failure: Option<String>,
    /// Particle material.
    pub particle_material: String,
    /// Substrate material.
    pub substrate_material: String,
    /// Particle diameter (µm).
    pub diameter_um: f64,
    /// Impact velocity (m/s).
    pub velocity_m_s: f64,
    /// Initial particle temperature (°C).
    pub particle_temperature_c: f64,
    /// Initial substrate temperature (°C).
    pub substrate_temperature_c: f64,
    /// Cells across the particle diameter in the refined zone (–).
    pub cells_per_diameter: u32,
    /// Final crater depth on the impact axis below the original surface (µm).
    pub crater_depth_um: f64,
    /// Deepest point the particle reached below the original surface (µm).
    pub max_penetration_um: f64,
    /// When it got there (ns).
    pub time_of_max_penetration_ns: f64,
    /// Particle velocity at the end, positive away from the substrate (m/s).
    pub rebound_velocity_m_s: f64,
    /// `rebounded`, `anchored` or `undecided` (see [`Outcome`]).
    pub outcome: Outcome,
    /// Fraction of the particle's volume below the original surface at the end (–).
    pub embedded_fraction: f64,
    /// Coupling points in contact at the end (–).
    pub contact_points_at_end: usize,
    /// Thermal mode of the run (`adiabatic` or `coupled`).
    pub thermal_mode: ThermalMode,
    /// Melting temperature of the substrate (°C).
    pub substrate_melting_temperature_c: f64,
    /// Highest substrate temperature during the run (°C, every step), mass-averaged per
    /// cell over cells at least half full of material.
    pub max_substrate_temperature_c: f64,
    /// Largest volume of substrate at or above its melting temperature at one time during
    /// the impact (µm³, of the whole particle's impact: a quarter model's volume × 4).
    pub melted_volume_um3: f64,
    /// Largest thickness of melted substrate along the impact direction in any column of
    /// cells at an output time (µm).
    pub melt_depth_um: f64,
    /// Longest time one substrate cell spent at or above the melting temperature, impact
    /// and cooling (ns).
    pub time_above_tm_ns: f64,
    /// Longest time one substrate cell spent at or above the glass transition, impact and
    /// cooling (ns); none when the material has no glass transition.
    pub time_above_tg_ns: Option<f64>,
    /// Heat exchanged at the contact and through the boundaries (J, modelled part).
    pub heat: HeatAccount,
    /// The cooling phase, when `thermal.cooling_time_us > 0`.
    pub cooling: Option<CoolingReport>,
    /// Highest particle element temperature during the run (°C).
    pub max_particle_temperature_c: f64,
    /// Largest volume-averaged equivalent plastic strain of the substrate at the end (–).
    pub max_substrate_plastic_strain: f64,
    /// Largest equivalent plastic strain of the particle at the end (–).
    pub max_particle_plastic_strain: f64,
    /// Largest leakage at the output times: least substrate material volume inside the
    /// particle the cell data allow, over the particle volume (–).
    pub max_leakage_fraction: f64,
    /// Final energies of the modelled part (a quarter model holds a quarter) (J).
    pub energies: ModelEnergies,
    /// Final relative energy balance error (–).
    pub energy_error: f64,
    /// Largest energy balance error at the output times (–).
    pub max_energy_error: f64,
    /// Simulated time (ns).
    pub end_time_ns: f64,
    /// Substrate grid cells.
    pub cells: usize,
    /// Particle elements.
    pub elements: usize,
    /// Steps (the substrate's).
    pub cycles: u64,
    /// Particle steps, its substeps included.
    pub particle_cycles: u64,
    /// Wall-clock time of the time loop (s).
    pub wall_s: f64,
    /// Particle elements × particle steps / wall time (1/s).
    pub element_cycles_per_s: f64,
    /// Substrate cells × steps / wall time (1/s).
    pub cell_cycles_per_s: f64,
    /// Threads of the rayon pool.
    pub threads: usize,
}

/// One row of `history.csv`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImpactRow {
    /// Time (ns).
    pub time_ns: f64,
    /// Step.
    pub cycle: u64,
    /// Last step (ns).
    pub dt_ns: f64,
    /// Crater depth on the axis (µm).
    pub crater_depth_um: f64,
    /// Lowest particle point below the original surface (µm).
    pub penetration_um: f64,
    /// Particle velocity along z (m/s).
    pub particle_velocity_z_m_s: f64,
    /// Coupling points in contact.
    pub contact_points: usize,
    /// Total normal coupling force on the modelled part (N).
    pub normal_force_n: f64,
    /// Least substrate volume inside the particle the cell data allow, as a fraction of the
    /// particle's volume (–).
    pub leakage_fraction: f64,
    /// Highest substrate cell temperature (°C).
    pub max_substrate_temperature_c: f64,
    /// Substrate volume at or above its melting temperature (µm³, whole impact).
    pub melted_volume_um3: f64,
    /// Particle kinetic energy (J).
    pub particle_kinetic_j: f64,
    /// Particle internal energy (J).
    pub particle_internal_j: f64,
    /// Substrate kinetic energy (J).
    pub substrate_kinetic_j: f64,
    /// Substrate internal energy (J).
    pub substrate_internal_j: f64,
    /// Contact work (J).
    pub contact_j: f64,
    /// Boundary work (J).
    pub boundary_work_j: f64,
    /// Particle plastic work (J), part of its internal energy.
    pub particle_plastic_j: f64,
    /// Particle hourglass work (J).
    pub particle_hourglass_j: f64,
    /// Particle bulk-viscosity work (J).
    pub particle_bulk_viscosity_j: f64,
    /// Substrate plastic work (J), part of its internal energy.
    pub substrate_plastic_j: f64,
    /// Substrate hourglass work (J).
    pub substrate_hourglass_j: f64,
    /// Kinetic energy lost in the substrate's momentum remap (J).
    pub substrate_remap_loss_j: f64,
    /// Energy carried out of the grid by outflowing material (J).
    pub outflow_j: f64,
    /// Friction dissipation (J), part of the contact work.
    pub friction_j: f64,
    /// Heat generated: inelastic fraction of the plastic work plus friction (J).
    pub heat_j: f64,
    /// Initial total energy (J).
    pub initial_j: f64,
    /// Energy balance error (–).
    pub energy_error: f64,
}

/// A mid-plane section of the model for pictures: the substrate's first cell layer next to
/// the plane y = 0 (x, z in µm) and the particle outline on that plane.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SectionData {
    /// Node x coordinates of the section (µm).
    pub x_um: Vec<f64>,
    /// Node z coordinates of the section (µm).
    pub z_um: Vec<f64>,
    /// Substrate material volume fraction per section cell (–), x fastest.
    pub volume_fraction: Vec<f64>,
    /// Volume-averaged equivalent plastic strain per cell (–), NaN where less than half full.
    pub plastic_strain: Vec<f64>,
    /// Mass-averaged temperature per cell (°C), NaN where less than half full.
    pub temperature_c: Vec<f64>,
    /// Particle outline on y = 0 (µm), closed.
    pub outline: Vec<(f64, f64)>,
    /// Time of the section (ns).
    pub time_ns: f64,
}

/// What `check` reports about an impact model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ImpactInfo {
    /// Substrate grid cells `[nx, ny, nz]`.
    pub grid: [usize; 3],
    /// Substrate cells.
    pub cells: usize,
    /// Particle elements.
    pub elements: usize,
    /// Particle nodes.
    pub nodes: usize,
    /// Coupling points.
    pub coupling_points: usize,
    /// Refined cell size (µm).
    pub cell_size_um: f64,
    /// First time step of the coupled model, the substrate's (ns).
    pub time_step_ns: f64,
    /// First step of the particle (ns): its substep when subcycling.
    pub particle_step_ns: f64,
    /// Particle substeps in the first step (1 without subcycling).
    pub substeps: u64,
    /// Steps to the end time at that step (–).
    pub estimated_steps: u64,
    /// Approximate memory of the solvers (MB).
    pub memory_mb: f64,
}

/// A case with a substrate target, built into the coupled model.
pub struct ImpactRun {
    /// The case.
    pub case: Case,
    /// The coupled model.
    pub model: ImpactModel,
    /// Particle material.
    pub particle_material: Material,
    /// Substrate material.
    pub substrate_material: Material,
    /// Refined cell size (m).
    pub cell_size: f64,
}

impl ImpactRun {
    /// Validate the case and build the particle, the substrate and their coupling.
    pub fn build(case: &Case) -> Result<ImpactRun, DriverError> {
        case.validate()?;
        if case.target != Target::Substrate {
            return Err(DriverError::TargetKind {
                expected: "Substrate",
            });
        }
        let p = &case.particle;
        let s = &case.substrate;
        let particle_material = load_material_for("particle.material", &p.material)?;
        let substrate_material = load_material_for("substrate.material", &s.material)?;
        for (field, t, m) in [
            (
                "particle.temperature_c",
                p.temperature_c,
                &particle_material,
            ),
            (
                "substrate.temperature_c",
                s.temperature_c,
                &substrate_material,
            ),
        ] {
            let tm = m.melting_temperature() - ZERO_CELSIUS_K;
            if t >= tm {
                return Err(crate::case::CaseError::OutOfRange {
                    field: field.into(),
                    value: t.to_string(),
                    allowed: format!("below the melting point of {}, {tm} °C", m.name),
                }
                .into());
            }
        }
        let dp = p.diameter_um * 1e-6;
        let rp = 0.5 * dp;
        let n = case.mesh.cells_per_diameter as f64;
        let h = dp / n;
        let symmetry = case.mesh.symmetry;
        let particle = sphere(rp, h, symmetry)?;
        let grid = case.grid_spec().build()?;
        let coupled = case.thermal.mode == ThermalMode::Coupled;
        // Coupled mode fixes the outer faces, as the paper (non-reflecting faces would let
        // heat and material leave unaccounted).
        let outer = match (coupled, s.boundary) {
            (true, _) | (false, SubstrateBoundary::Fixed) => Boundary::Fixed,
            (false, SubstrateBoundary::NonReflecting) => Boundary::NonReflecting,
        };
        // Bottom and sides as asked, the top lets material and void out, symmetry planes
        // at x = 0 and y = 0 where the model is cut.
        let mut boundaries = Boundaries::all(outer).with(2, 1, Boundary::Outflow);
        if symmetry.has_x0() {
            boundaries = boundaries.with(0, 0, Boundary::Symmetry);
        }
        if symmetry.has_y0() {
            boundaries = boundaries.with(1, 0, Boundary::Symmetry);
        }
        let euler = case.substrate_settings();
        let setup = ImpactSetup {
            particle,
            particle_material: particle_material.clone(),
            velocity: p.velocity_m_s,
            particle_temperature: p.temperature_c + ZERO_CELSIUS_K,
            grid,
            substrate_material: substrate_material.clone(),
            substrate_box: None,
            substrate_temperature: s.temperature_c + ZERO_CELSIUS_K,
            symmetry,
            gap: 0.25 * h,
            cfl: case.solver.cfl,
            subcycling: case.solver.subcycling == crate::case::Subcycling::Auto,
            lagrange: case.solver.lagrange(),
            euler,
            boundaries,
            coupling: case.contact.settings(),
            heat: HeatSettings {
                conduction: coupled && case.thermal.conduction,
                friction_heating: coupled && case.thermal.conduction,
                gap: GapConductance {
                    conductance: case.thermal.gap_conductance_w_m2k,
                    ..GapConductance::default()
                },
                friction_to_particle: case.thermal.friction_heat_to_particle,
                outer_temperature: s.temperature_c + ZERO_CELSIUS_K,
                symmetry_x0: symmetry.has_x0(),
                symmetry_y0: symmetry.has_y0(),
            },
        };
        let mut model = ImpactModel::new(setup).map_err(DriverError::ImpactSetup)?;
        first_step_fits(&mut model, case)?;
        Ok(ImpactRun {
            case: case.clone(),
            model,
            particle_material,
            substrate_material,
            cell_size: h,
        })
    }

    /// Size, first step and memory of the model.
    pub fn info(&mut self) -> Result<ImpactInfo, DriverError> {
        let m = &mut self.model;
        let plan = m.planned_steps().map_err(DriverError::ImpactSetup)?;
        let dt = plan.substrate_dt;
        let grid = m.substrate.grid().cells();
        let cells = m.substrate.grid().cell_count();
        // About 60 doubles per cell and 40 per node of the substrate's state and scratch.
        let substrate_bytes = (cells * 60 + m.substrate.grid().node_count() * 40) * 8;
        Ok(ImpactInfo {
            grid,
            cells,
            elements: m.solid.element_count(),
            nodes: m.solid.node_count(),
            coupling_points: m.coupling().point_count(),
            cell_size_um: self.cell_size * 1e6,
            time_step_ns: dt * 1e9,
            particle_step_ns: plan.particle_dt * 1e9,
            substeps: plan.substeps,
            estimated_steps: (self.case.end_time_ns * 1e-9 / dt).ceil() as u64,
            memory_mb: (m.solid.memory_bytes() + substrate_bytes) as f64 / 1e6,
        })
    }

    fn max_substrate_temperature(&self) -> f64 {
        let cells = self.model.substrate.cells();
        let phi = self.model.substrate.material_fraction();
        let mut tmax = f64::NEG_INFINITY;
        for (c, &f) in phi.iter().enumerate() {
            if f >= HOT_CELL_FRACTION {
                let (mut a, mut b) = (0.0, 0.0);
                for fm in &cells.materials {
                    let m = fm.density[c] * fm.volume_fraction[c];
                    a += m * fm.temperature[c];
                    b += m;
                }
                if b > 0.0 {
                    tmax = tmax.max(a / b);
                }
            }
        }
        tmax
    }

    fn row(&mut self, energies: &ModelEnergies, dt: f64, tmax_sub: f64, leakage: f64) -> ImpactRow {
        let m = &self.model;
        let c = m.last_coupling();
        ImpactRow {
            time_ns: m.time() * 1e9,
            cycle: m.cycle(),
            dt_ns: dt * 1e9,
            crater_depth_um: m.crater_depth() * 1e6,
            penetration_um: m.particle_penetration() * 1e6,
            particle_velocity_z_m_s: m.particle_velocity()[2],
            contact_points: c.active_points,
            normal_force_n: c.normal_force,
            leakage_fraction: leakage,
            max_substrate_temperature_c: tmax_sub - ZERO_CELSIUS_K,
            melted_volume_um3: m.heat.melted_volume_now(&m.substrate) * self.volume_scale(),
            particle_kinetic_j: energies.particle_kinetic_j,
            particle_internal_j: energies.particle_internal_j,
            substrate_kinetic_j: energies.substrate_kinetic_j,
            substrate_internal_j: energies.substrate_internal_j,
            contact_j: energies.contact_j,
            boundary_work_j: energies.boundary_work_j,
            particle_plastic_j: energies.particle_plastic_j,
            particle_hourglass_j: energies.particle_hourglass_j,
            particle_bulk_viscosity_j: energies.particle_bulk_viscosity_j,
            substrate_plastic_j: energies.substrate_plastic_j,
            substrate_hourglass_j: energies.substrate_hourglass_j,
            substrate_remap_loss_j: energies.substrate_remap_loss_j,
            outflow_j: energies.outflow_j,
            friction_j: energies.friction_j,
            heat_j: energies.heat_j,
            initial_j: energies.initial_j,
            energy_error: energies.error,
        }
    }

    /// Factor from the modelled part's volumes to the whole impact's, in µm³.
    fn volume_scale(&self) -> f64 {
        1e18 / self.case.mesh.symmetry.fraction()
    }

    /// The section at the present time.
    pub fn section(&self) -> Result<SectionData, DriverError> {
        let sub = &self.model.substrate;
        let grid = sub.grid();
        let [nx, ny, nz] = grid.cells();
        let n = grid.cell_count();
        let mut eqps = vec![0.0; n];
        let mut temp = vec![0.0; n];
        sub.plastic_strain_into(&mut eqps)?;
        sub.temperature_into(&mut temp, f64::NAN)?;
        let phi = sub.material_fraction();
        // The layer next to y = 0 (quarter and half models), else the middle layer.
        let j = if grid.y[0] >= 0.0 { 0 } else { ny / 2 };
        let mut section = SectionData {
            x_um: grid.x.iter().map(|v| v * 1e6).collect(),
            z_um: grid.z.iter().map(|v| v * 1e6).collect(),
            time_ns: self.model.time() * 1e9,
            ..SectionData::default()
        };
        for k in 0..nz {
            for i in 0..nx {
                let c = grid.cell_index(i, j, k);
                // Cells at least half full of material show its fields.
                let has = phi[c] >= 0.5;
                section.volume_fraction.push(phi[c]);
                section
                    .plastic_strain
                    .push(if has { eqps[c] } else { f64::NAN });
                section.temperature_c.push(if has {
                    temp[c] - ZERO_CELSIUS_K
                } else {
                    f64::NAN
                });
            }
        }
        section.outline = self.outline();
        Ok(section)
    }

    /// Particle outline on the plane y = 0: its surface nodes on that plane, ordered by
    /// angle about their centroid (the particle stays star-shaped about it).
    fn outline(&self) -> Vec<(f64, f64)> {
        let x = self.model.solid.positions();
        let x0 = self.model.solid.reference_positions();
        let tol = 1e-9 * self.cell_size;
        let mut nodes: Vec<usize> = Vec::new();
        for q in self.model.facets() {
            for &n in q {
                if x0[n][1].abs() <= tol {
                    nodes.push(n);
                }
            }
        }
        nodes.sort_unstable();
        nodes.dedup();
        if nodes.is_empty() {
            return Vec::new();
        }
        let (mut cx, mut cz) = (0.0, 0.0);
        for &n in &nodes {
            cx += x[n][0];
            cz += x[n][2];
        }
        cx /= nodes.len() as f64;
        cz /= nodes.len() as f64;
        let mut pts: Vec<(f64, f64, f64)> = nodes
            .iter()
            .map(|&n| {
                let (px, pz) = (x[n][0], x[n][2]);
                ((pz - cz).atan2(px - cx), px * 1e6, pz * 1e6)
            })
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut out: Vec<(f64, f64)> = pts.into_iter().map(|(_, a, b)| (a, b)).collect();
        // A model cut at x = 0 has an open outline (the picture mirrors it); a full one closes.
        if !self.case.mesh.symmetry.has_x0() {
            if let Some(&first) = out.first() {
                out.push(first);
            }
        }
        out
    }

    fn write_frame(
        &self,
        dir: &Path,
        time: f64,
        pvd_particle: &mut Vec<PvdEntry>,
        pvd_substrate: &mut Vec<PvdEntry>,
    ) -> Result<(), DriverError> {
        write_solid_frame(dir, "particle", &self.model.solid, time, pvd_particle)?;
        write_grid_frame(dir, "substrate", &self.model.substrate, time, pvd_substrate)
    }
}

/// The result of an impact run: its summary, its history and the sections.
pub struct ImpactResult {
    /// `summary.json`.
    pub summary: ImpactSummary,
    /// `history.csv`, one row per output interval.
    pub history: Vec<ImpactRow>,
    /// Mid-plane section at the end of the impact.
    pub section: SectionData,
    /// Mid-plane section after the cooling phase, when there was one.
    pub cooled_section: Option<SectionData>,
    /// Mid-plane sections at `output.section_times_ns` (in increasing time, duplicates
    /// once), each taken at the first step at or after its time.
    pub sections: Vec<SectionData>,
}

fn csv_text(rows: &[ImpactRow]) -> Result<String, DriverError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| DriverError::Io {
            path: "history.csv".into(),
            source: std::io::Error::other(e.to_string()),
        })?;
    }
    let bytes = w.into_inner().map_err(|e| DriverError::Io {
        path: "history.csv".into(),
        source: std::io::Error::other(e.to_string()),
    })?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// The end time must allow at least one step: checked on the built model, whose first
/// stable step is known exactly.
fn first_step_fits(model: &mut ImpactModel, case: &Case) -> Result<(), DriverError> {
    let dt = model
        .planned_steps()
        .map_err(DriverError::ImpactSetup)?
        .substrate_dt;
    if case.end_time_ns * 1e-9 < dt {
        return Err(crate::case::CaseError::OutOfRange {
            field: "end_time_ns".into(),
            value: case.end_time_ns.to_string(),
            allowed: format!("at least one time step of this model, {:.4} ns", dt * 1e9),
        }
        .into());
    }
    Ok(())
}

/// What the time loop has gathered so far: the history, the ParaView collections, the
/// extremes and the output schedule. Saved in a checkpoint beside the model's snapshot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoopState {
    /// History rows so far.
    pub history: Vec<ImpactRow>,
    /// Particle frames so far.
    pub pvd_particle: Vec<PvdEntry>,
    /// Substrate frames so far.
    pub pvd_substrate: Vec<PvdEntry>,
    /// Time of the next output (s).
    pub next_output: f64,
    /// Largest energy error at the output times (–).
    pub max_error: f64,
    /// Deepest particle point (m) and when (s).
    pub max_penetration: f64,
    /// Time of the deepest point (s).
    pub time_of_max_penetration: f64,
    /// Highest substrate temperature at the output times (K).
    pub max_substrate_temperature: f64,
    /// Highest particle temperature at the output times (K).
    pub max_particle_temperature: f64,
    /// Largest leakage fraction at the output times (–).
    pub max_leakage: f64,
    /// Last step (s).
    pub dt: f64,
    /// First step of the run (s; 0 before it), the reference of the time-step guard.
    pub first_dt: f64,
    /// The particle's smallest substep in the last step (s).
    pub particle_dt: f64,
    /// The particle's first step (s; 0 before it), the reference of its time-step guard.
    pub first_particle_dt: f64,
    /// Wall-clock time of the loop before this segment of the run (s).
    pub wall_s: f64,
}

impl LoopState {
    /// The state at the start of a run.
    pub fn start(run: &ImpactRun) -> LoopState {
        LoopState {
            history: Vec::new(),
            pvd_particle: Vec::new(),
            pvd_substrate: Vec::new(),
            next_output: 0.0,
            max_error: 0.0,
            max_penetration: f64::NEG_INFINITY,
            time_of_max_penetration: 0.0,
            max_substrate_temperature: run.max_substrate_temperature(),
            max_particle_temperature: f64::NEG_INFINITY,
            max_leakage: 0.0,
            dt: 0.0,
            first_dt: 0.0,
            particle_dt: 0.0,
            first_particle_dt: 0.0,
            wall_s: 0.0,
        }
    }
}

/// How [`run_impact_with`] runs besides the case.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Write a checkpoint into the output folder every this much simulated time (s).
    pub checkpoint_every: Option<f64>,
    /// Continue from this loop state (the model restored from the same checkpoint).
    pub resume: Option<LoopState>,
}

/// Run an impact to the case's end time, writing `summary.json`, `history.csv` and the
/// ParaView files into `out` when given.
pub fn run_impact(
    run: ImpactRun,
    out: Option<&Path>,
    progress: &mut dyn Progress,
) -> Result<(ImpactResult, ImpactRun), DriverError> {
    run_impact_with(run, out, progress, RunOptions::default())
}

/// [`run_impact`] with checkpoints and restart. With an output folder, a stop by the
/// caller writes a checkpoint and a summary marked `stopped`; a solver error or a
/// run-time guard writes the ParaView frame (when enabled) and a summary marked `failed`.
pub fn run_impact_with(
    mut run: ImpactRun,
    out: Option<&Path>,
    progress: &mut dyn Progress,
    options: RunOptions,
) -> Result<(ImpactResult, ImpactRun), DriverError> {
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).map_err(|source| DriverError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    let end = run.case.end_time_ns * 1e-9;
    let interval = run.case.output.interval_ns * 1e-9;
    let paraview = run.case.output.paraview;
    let mut st = match options.resume {
        Some(s) => s,
        None => LoopState::start(&run),
    };
    if let Some(dir) = out {
        crate::checkpoint::remove_stale_temporaries(dir);
    }
    let every = options.checkpoint_every.filter(|e| *e > 0.0);
    let mut next_checkpoint = every.map_or(f64::INFINITY, |e| {
        ((run.model.time() / e).floor() + 1.0) * e
    });
    let section_times = run.case.output.sorted_section_times();
    // A restarted run has taken the sections before its start already (they are not in
    // the checkpoint): it records only those still ahead.
    let mut next_section =
        section_times.partition_point(|&ts| run.model.time() > ts * 1e-9 * (1.0 + 1e-12));
    let mut sections = Vec::with_capacity(section_times.len());
    let started = Instant::now();
    let wall = |st: &LoopState| st.wall_s + started.elapsed().as_secs_f64();
    loop {
        let t = run.model.time();
        while next_section < section_times.len()
            && t >= section_times[next_section] * 1e-9 * (1.0 - 1e-12)
        {
            sections.push(run.section()?);
            next_section += 1;
        }
        let pen = run.model.particle_penetration();
        if pen > st.max_penetration {
            st.max_penetration = pen;
            st.time_of_max_penetration = t;
        }
        let finished = t >= end * (1.0 - 1e-12);
        if t >= st.next_output || finished {
            st.max_substrate_temperature = st
                .max_substrate_temperature
                .max(run.max_substrate_temperature());
            st.max_particle_temperature = run
                .model
                .solid
                .element_temperatures()
                .iter()
                .fold(st.max_particle_temperature, |a, &b| a.max(b));
            let e = run.model.energies();
            st.max_error = st.max_error.max(e.error);
            let leakage = run.model.leakage_fraction();
            st.max_leakage = st.max_leakage.max(leakage);
            let m = &mut run.model;
            m.heat
                .melt_depth_now(&m.substrate)
                .map_err(|e| DriverError::ImpactStep {
                    cycle: m.cycle(),
                    time_ns: m.time() * 1e9,
                    source: e.into(),
                })?;
            let row = run.row(&e, st.dt, st.max_substrate_temperature, leakage);
            st.history.push(row);
            if let Some(dir) = out {
                if paraview {
                    let t = run.model.time();
                    run.write_frame(dir, t, &mut st.pvd_particle, &mut st.pvd_substrate)?;
                }
                write_atomic(&dir.join("history.csv"), csv_text(&st.history)?.as_bytes())?;
            }
            while st.next_output <= t {
                st.next_output += interval;
            }
            let checked =
                finite_guard(&run).and_then(|_| energy_guard(&e, run.case.solver.max_energy_error));
            if let Err(cause) = checked {
                let error = guard_error(&run, cause);
                let w = wall(&st);
                return Err(fail(&mut run, out, &mut st, w, error));
            }
        }
        if finished {
            break;
        }
        if let (Some(dir), Some(e)) = (out, every) {
            if t >= next_checkpoint {
                let mut saved = st.clone();
                saved.wall_s = wall(&st);
                crate::checkpoint::save(dir, &run, &saved, every)?;
                while next_checkpoint <= t {
                    next_checkpoint += e;
                }
            }
        }
        let step = match run.model.step() {
            Ok(step) => step,
            Err(source) => {
                let error = DriverError::ImpactStep {
                    cycle: run.model.cycle(),
                    time_ns: run.model.time() * 1e9,
                    source,
                };
                let w = wall(&st);
                return Err(fail(&mut run, out, &mut st, w, error));
            }
        };
        st.dt = step.dt;
        st.particle_dt = step.particle_dt;
        if st.first_dt == 0.0 {
            st.first_dt = step.dt;
            st.first_particle_dt = step.particle_dt;
        }
        if let Err(cause) = step_guards(&run, &st) {
            let error = guard_error(&run, cause);
            let w = wall(&st);
            return Err(fail(&mut run, out, &mut st, w, error));
        }
        let info = ProgressInfo {
            time: run.model.time(),
            end_time: end,
            cycle: run.model.cycle(),
            dt: st.dt,
        };
        if !progress.update(&info) {
            if let Some(dir) = out {
                let mut saved = st.clone();
                saved.wall_s = wall(&st);
                crate::checkpoint::save(dir, &run, &saved, every)?;
                let summary = run.summary(&saved, RunStatus::Stopped, None, None)?;
                write_summary(dir, &summary)?;
            }
            return Err(DriverError::Stopped {
                time_ns: info.time * 1e9,
            });
        }
    }
    st.wall_s = wall(&st);
    let section = run.section()?;
    let cooling_time = run.case.thermal.cooling_time_us * 1e-6;
    let (cooling, cooled_section) = if cooling_time > 0.0 {
        let m = &mut run.model;
        let report =
            m.cool(CoolingPlan::new(cooling_time))
                .map_err(|source| DriverError::ImpactStep {
                    cycle: m.cycle(),
                    time_ns: m.time() * 1e9,
                    source,
                })?;
        if let Some(dir) = out
            && paraview
        {
            let t = run.model.time() + report.duration_s;
            run.write_frame(dir, t, &mut st.pvd_particle, &mut st.pvd_substrate)?;
        }
        let mut cooled = run.section()?;
        cooled.time_ns += report.duration_s * 1e9;
        (Some(report), Some(cooled))
    } else {
        (None, None)
    };
    let summary = run.summary(&st, RunStatus::Completed, None, cooling)?;
    if let Some(dir) = out {
        write_summary(dir, &summary)?;
    }
    Ok((
        ImpactResult {
            summary,
            history: st.history,
            section,
            cooled_section,
            sections,
        },
        run,
    ))
}

fn write_summary(dir: &Path, summary: &ImpactSummary) -> Result<(), DriverError> {
    let json = serde_json::to_string_pretty(summary).unwrap_or_default();
    write_atomic(&dir.join("summary.json"), json.as_bytes())
}

fn guard_error(run: &ImpactRun, cause: Guard) -> DriverError {
    DriverError::Guard {
        cycle: run.model.cycle(),
        time_ns: run.model.time() * 1e9,
        cause,
    }
}

/// The energy balance error must be finite and within `limit`.
fn energy_guard(e: &ModelEnergies, limit: f64) -> Result<(), Guard> {
    if !e.error.is_finite() {
        return Err(Guard::NonFinite {
            what: "the energy balance",
            place: "the model".into(),
        });
    }
    if e.error > limit {
        return Err(Guard::EnergyBalance {
            error: e.error,
            limit,
        });
    }
    Ok(())
}

/// Finite particle positions and velocities and substrate node velocities; the error
/// names the first node that is not.
fn finite_guard(run: &ImpactRun) -> Result<(), Guard> {
    let m = &run.model;
    let finite = |v: &[f64; 3]| v.iter().all(|c| c.is_finite());
    for (what, values) in [
        ("position", m.solid.positions()),
        ("velocity", m.solid.velocities()),
    ] {
        if let Some(n) = values.iter().position(|v| !finite(v)) {
            return Err(Guard::NonFinite {
                what,
                place: format!("particle node {n}"),
            });
        }
    }
    if let Some(n) = m.substrate.velocities().iter().position(|v| !finite(v)) {
        return Err(Guard::NonFinite {
            what: "velocity",
            place: format!("substrate node {n}"),
        });
    }
    Ok(())
}

/// After every step: [`finite_guard`], and neither the step nor the particle's substep
/// collapsed below `solver.min_dt_fraction` of its first.
fn step_guards(run: &ImpactRun, st: &LoopState) -> Result<(), Guard> {
    finite_guard(run)?;
    let m = &run.model;
    let fraction = run.case.solver.min_dt_fraction;
    let particle = st.particle_dt < fraction * st.first_particle_dt;
    if particle || st.dt < fraction * st.first_dt {
        // Where the step is smallest: the particle element or the substrate cell.
        let (e, dt_e) = m.solid.element_stable_steps().iter().enumerate().fold(
            (0, f64::INFINITY),
            |a, (i, &d)| if d < a.1 { (i, d) } else { a },
        );
        let sub = m.substrate.last_stable_step();
        let place = if particle || run.case.solver.cfl * dt_e <= sub.dt {
            format!("particle element {e}")
        } else {
            let [nx, ny, _] = m.substrate.grid().cells();
            let c = sub.cell;
            let (i, j, k) = (c % nx, (c / nx) % ny, c / (nx * ny));
            format!("substrate cell {c} (i, j, k = {i}, {j}, {k})")
        };
        let (dt, first) = if particle {
            (st.particle_dt, st.first_particle_dt)
        } else {
            (st.dt, st.first_dt)
        };
        return Err(Guard::TimeStepCollapse {
            dt,
            first,
            fraction,
            place,
        });
    }
    Ok(())
}

/// Write what there is of a failed run for inspection, the ParaView frame of the state
/// it stopped in (when enabled) and a summary marked `failed`, and return the error.
fn fail(
    run: &mut ImpactRun,
    out: Option<&Path>,
    st: &mut LoopState,
    wall_s: f64,
    error: DriverError,
) -> DriverError {
    let Some(dir) = out else {
        return error;
    };
    st.wall_s = wall_s;
    let message = error.to_string();
    let written = (|| {
        // The frame of this state, unless the output just written shows it already.
        let shown = st.pvd_particle.last().map(|e| e.time) == Some(run.model.time());
        if run.case.output.paraview && !shown {
            let t = run.model.time();
            run.write_frame(dir, t, &mut st.pvd_particle, &mut st.pvd_substrate)?;
        }
        let summary = run.summary(st, RunStatus::Failed, Some(message), None)?;
        write_summary(dir, &summary)
    })();
    if let Err(e) = written {
        tracing::warn!("the failed state could not be written: {e}");
    }
    error
}

impl ImpactRun {
    /// The summary of the run as it stands, from the loop's accumulators.
    fn summary(
        &mut self,
        st: &LoopState,
        status: RunStatus,
        failure: Option<String>,
        cooling: Option<CoolingReport>,
    ) -> Result<ImpactSummary, DriverError> {
        let energies = self.model.energies();
        let m = &self.model;
        let v = m.particle_velocity();
        let contact = m.last_coupling().active_points;
        let outcome = Outcome::classify(contact, v[2], self.case.particle.velocity_m_s);
        let cells = m.substrate.grid().cell_count();
        let elements = m.solid.element_count();
        let cycles = m.cycle();
        let particle_cycles = m.solid.cycle();
        let wall_s = st.wall_s;
        let per_s = |n: usize, cycles: u64| {
            if wall_s > 0.0 {
                n as f64 * cycles as f64 / wall_s
            } else {
                0.0
            }
        };
        let max_sub_eqps = {
            let mut e = vec![0.0; cells];
            m.substrate.plastic_strain_into(&mut e)?;
            e.iter().fold(0.0f64, |a, &b| a.max(b))
        };
        Ok(ImpactSummary {
            version: env!("CARGO_PKG_VERSION").into(),
            case: self.case.name.clone(),
            status,
            failure,
            particle_material: self.particle_material.name.clone(),
            substrate_material: self.substrate_material.name.clone(),
            diameter_um: self.case.particle.diameter_um,
            velocity_m_s: self.case.particle.velocity_m_s,
            particle_temperature_c: self.case.particle.temperature_c,
            substrate_temperature_c: self.case.substrate.temperature_c,
            cells_per_diameter: self.case.mesh.cells_per_diameter,
            crater_depth_um: m.crater_depth() * 1e6,
            max_penetration_um: st.max_penetration * 1e6,
            time_of_max_penetration_ns: st.time_of_max_penetration * 1e9,
            rebound_velocity_m_s: v[2],
            outcome,
            embedded_fraction: m.embedded_fraction(),
            contact_points_at_end: contact,
            thermal_mode: self.case.thermal.mode,
            substrate_melting_temperature_c: self.substrate_material.melting_temperature()
                - ZERO_CELSIUS_K,
            max_substrate_temperature_c: st
                .max_substrate_temperature
                .max(m.heat.melt().max_temperature)
                - ZERO_CELSIUS_K,
            melted_volume_um3: m.heat.melt().max_melted_volume * self.volume_scale(),
            melt_depth_um: m.heat.melt().max_melt_depth * 1e6,
            time_above_tm_ns: m.heat.melt().time_above_tm() * 1e9,
            time_above_tg_ns: m.heat.melt().time_above_tg().map(|t| t * 1e9),
            heat: m.heat.account(),
            cooling,
            max_particle_temperature_c: st.max_particle_temperature - ZERO_CELSIUS_K,
            max_substrate_plastic_strain: max_sub_eqps,
            max_particle_plastic_strain: m.solid.element_eqps().iter().fold(0.0, |a, &b| a.max(b)),
            max_leakage_fraction: st.max_leakage,
            energies,
            energy_error: energies.error,
            max_energy_error: st.max_error.max(energies.error),
            end_time_ns: m.time() * 1e9,
            cells,
            elements,
            cycles,
            particle_cycles,
            wall_s,
            element_cycles_per_s: per_s(elements, particle_cycles),
            cell_cycles_per_s: per_s(cells, cycles),
            threads: rayon::current_num_threads(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> ImpactRun {
        let mut case = Case::default();
        case.mesh.cells_per_diameter = 4;
        case.end_time_ns = 5.0;
        case.output.interval_ns = 1.0;
        ImpactRun::build(&case).unwrap()
    }

    #[test]
    fn the_step_guards_name_the_node_and_the_limiting_place() {
        let mut run = tiny();
        let mut st = LoopState::start(&run);
        st.first_dt = 1e-12;
        st.dt = 1e-12;
        assert_eq!(step_guards(&run, &st), Ok(()));
        st.dt = 0.5e-15;
        match step_guards(&run, &st) {
            Err(Guard::TimeStepCollapse { place, .. }) => {
                assert!(
                    place.starts_with("particle element") || place.starts_with("substrate cell")
                )
            }
            other => panic!("{other:?}"),
        }
        st.dt = 1e-12;
        run.model.substrate.velocities_mut()[123][1] = f64::INFINITY;
        assert_eq!(
            step_guards(&run, &st),
            Err(Guard::NonFinite {
                what: "velocity",
                place: "substrate node 123".into()
            })
        );
    }

    #[test]
    fn the_energy_guard_refuses_a_non_finite_or_large_error() {
        let mut e = ModelEnergies {
            error: 0.01,
            ..ModelEnergies::default()
        };
        assert_eq!(energy_guard(&e, 0.05), Ok(()));
        e.error = 0.06;
        assert!(matches!(
            energy_guard(&e, 0.05),
            Err(Guard::EnergyBalance { .. })
        ));
        e.error = f64::NAN;
        assert!(matches!(
            energy_guard(&e, 0.05),
            Err(Guard::NonFinite { .. })
        ));
    }
}
