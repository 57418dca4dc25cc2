//! A case whose target is the Eulerian substrate: the paper's impact, from the case to
//! the coupled model, its time loop and its results.

use std::path::Path;
use std::time::Instant;

use coldspray_euler::{Boundaries, Boundary, EulerSettings};
use coldspray_material::{Material, ZERO_CELSIUS_K};
use coldspray_mesh::vtk::{Field, NamedField, PvdEntry, write_pvd, write_vtr, write_vtu};
use coldspray_mesh::{GridSpec, sphere};
use serde::Serialize;

use crate::case::{Case, SubstrateBoundary, Target};
use crate::error::DriverError;
use crate::impact::{ImpactModel, ImpactSetup, ModelEnergies};
use crate::output::write_atomic;
use crate::run::{Progress, ProgressInfo, load_material};

/// How the impact ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// At the end the particle touches no substrate material and moves away from it.
    Rebounded,
    /// At the end the particle is held by substrate material: in contact and not moving
    /// away faster than 1 % of the impact speed.
    Anchored,
    /// At the end the particle still touches material but moves away from it faster than
    /// 1 % of the impact speed: the end time is too short to tell; run longer.
    Undecided,
}

impl Outcome {
    /// The outcome from the contact and the mass-averaged velocity along z at the end.
    pub fn classify(contact_points: usize, velocity_z: f64, impact_speed: f64) -> Outcome {
        let leaving = velocity_z > 0.01 * impact_speed;
        match (contact_points, leaving) {
            (0, _) if velocity_z > 0.0 => Outcome::Rebounded,
            (_, true) => Outcome::Undecided,
            _ => Outcome::Anchored,
        }
    }
}

/// `summary.json` of an impact: the paper's results and the facts of the run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ImpactSummary {
    /// Version of coldspray.
    pub version: String,
    /// Case name.
    pub case: String,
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
    /// Highest substrate temperature during the run (°C), mass-averaged per cell over cells
    /// at least half full of material.
    pub max_substrate_temperature_c: f64,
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
    /// Steps.
    pub cycles: u64,
    /// Wall-clock time of the time loop (s).
    pub wall_s: f64,
    /// Particle elements × steps / wall time (1/s).
    pub element_cycles_per_s: f64,
    /// Substrate cells × steps / wall time (1/s).
    pub cell_cycles_per_s: f64,
    /// Threads of the rayon pool.
    pub threads: usize,
}

/// One row of `history.csv`.
#[derive(Clone, Debug, PartialEq, Serialize)]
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
    /// Highest substrate cell temperature (°C).
    pub max_substrate_temperature_c: f64,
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
    /// First time step (ns).
    pub time_step_ns: f64,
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
        let particle_material = load_material(&p.material)?;
        let substrate_material = load_material(&s.material)?;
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
        let grid = GridSpec {
            spacing: h,
            refined_half_width: [s.refined_half_width_radii * rp; 2],
            refined_depth: s.refined_depth_diameters * dp,
            refined_height: s.void_height_diameters * dp,
            half_width: [s.width_radii * rp; 2],
            depth: s.depth_radii * rp,
            void_height: s.void_height_diameters * dp,
            grading_ratio: s.grading_ratio,
            symmetry,
        }
        .build()?;
        let outer = match s.boundary {
            SubstrateBoundary::NonReflecting => Boundary::NonReflecting,
            SubstrateBoundary::Fixed => Boundary::Fixed,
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
        let euler = EulerSettings {
            cfl: case.solver.cfl.min(0.9),
            ..EulerSettings::default()
        };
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
            lagrange: case.solver.lagrange(),
            euler,
            boundaries,
            coupling: case.contact.settings(),
        };
        let model = ImpactModel::new(setup).map_err(DriverError::ImpactSetup)?;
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
        let est = m
            .solid
            .compute_forces()
            .map_err(|e| DriverError::ImpactSetup(e.into()))?;
        let dt = (self.case.solver.cfl * est.dt).min(m.substrate.stable_time_step().dt);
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
            estimated_steps: (self.case.end_time_ns * 1e-9 / dt).ceil() as u64,
            memory_mb: (m.solid.memory_bytes() + substrate_bytes) as f64 / 1e6,
        })
    }

    fn max_substrate_temperature(&self) -> f64 {
        let cells = self.model.substrate.cells();
        let phi = self.model.substrate.material_fraction();
        let mut tmax = f64::NEG_INFINITY;
        for (c, &f) in phi.iter().enumerate() {
            if f >= 0.5 {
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

    fn row(&mut self, energies: &ModelEnergies, dt: f64, tmax_sub: f64) -> ImpactRow {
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
            max_substrate_temperature_c: tmax_sub - ZERO_CELSIUS_K,
            particle_kinetic_j: energies.particle_kinetic_j,
            particle_internal_j: energies.particle_internal_j,
            substrate_kinetic_j: energies.substrate_kinetic_j,
            substrate_internal_j: energies.substrate_internal_j,
            contact_j: energies.contact_j,
            boundary_work_j: energies.boundary_work_j,
            energy_error: energies.error,
        }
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
        index: usize,
        pvd_particle: &mut Vec<PvdEntry>,
        pvd_substrate: &mut Vec<PvdEntry>,
    ) -> Result<(), DriverError> {
        let s = &self.model.solid;
        let sub = &self.model.substrate;
        let time = self.model.time();
        let file = format!("particle_{index:05}.vtu");
        let temperature_c: Vec<f64> = s
            .element_temperatures()
            .iter()
            .map(|t| t - ZERO_CELSIUS_K)
            .collect();
        write_vtu(
            &dir.join(&file),
            s.positions(),
            s.connectivity(),
            &[NamedField {
                name: "velocity_m_s",
                field: Field::Vector(s.velocities()),
            }],
            &[
                NamedField {
                    name: "equivalent_plastic_strain",
                    field: Field::Scalar(s.element_eqps()),
                },
                NamedField {
                    name: "temperature_c",
                    field: Field::Scalar(&temperature_c),
                },
                NamedField {
                    name: "von_mises_pa",
                    field: Field::Scalar(&s.von_mises()),
                },
            ],
        )?;
        pvd_particle.push(PvdEntry {
            time,
            part: 0,
            file,
        });
        write_pvd(&dir.join("particle.pvd"), pvd_particle)?;

        let grid = sub.grid();
        let n = grid.cell_count();
        let mut eqps = vec![0.0; n];
        let mut temp = vec![0.0; n];
        sub.plastic_strain_into(&mut eqps)?;
        sub.temperature_into(&mut temp, f64::NAN)?;
        let temp_c: Vec<f64> = temp.iter().map(|t| t - ZERO_CELSIUS_K).collect();
        let file = format!("substrate_{index:05}.vtr");
        write_vtr(
            &dir.join(&file),
            grid,
            &[NamedField {
                name: "velocity_m_s",
                field: Field::Vector(sub.velocities()),
            }],
            &[
                NamedField {
                    name: "volume_fraction",
                    field: Field::Scalar(sub.material_fraction()),
                },
                NamedField {
                    name: "equivalent_plastic_strain",
                    field: Field::Scalar(&eqps),
                },
                NamedField {
                    name: "temperature_c",
                    field: Field::Scalar(&temp_c),
                },
            ],
        )?;
        pvd_substrate.push(PvdEntry {
            time,
            part: 0,
            file,
        });
        write_pvd(&dir.join("substrate.pvd"), pvd_substrate)?;
        Ok(())
    }
}

/// The result of an impact run: its summary, its history and the sections.
pub struct ImpactResult {
    /// `summary.json`.
    pub summary: ImpactSummary,
    /// `history.csv`, one row per output interval.
    pub history: Vec<ImpactRow>,
    /// Mid-plane section at the end.
    pub section: SectionData,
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

/// Run an impact to the case's end time, writing `summary.json`, `history.csv` and the
/// ParaView files into `out` when given.
pub fn run_impact(
    mut run: ImpactRun,
    out: Option<&Path>,
    progress: &mut dyn Progress,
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
    let mut history = Vec::new();
    let (mut pvd_p, mut pvd_s) = (Vec::new(), Vec::new());
    let mut next_output = 0.0;
    let mut max_error: f64 = 0.0;
    let mut max_pen = f64::NEG_INFINITY;
    let mut t_max_pen = 0.0;
    let mut tmax_sub = run.max_substrate_temperature();
    let mut tmax_particle = f64::NEG_INFINITY;
    let mut max_leak: f64 = 0.0;
    let mut dt = 0.0;
    let section_times = run.case.output.sorted_section_times();
    let mut sections = Vec::with_capacity(section_times.len());
    let started = Instant::now();
    loop {
        let t = run.model.time();
        while sections.len() < section_times.len()
            && t >= section_times[sections.len()] * 1e-9 * (1.0 - 1e-12)
        {
            sections.push(run.section()?);
        }
        let pen = run.model.particle_penetration();
        if pen > max_pen {
            max_pen = pen;
            t_max_pen = t;
        }
        let finished = t >= end * (1.0 - 1e-12);
        if t >= next_output || finished {
            tmax_sub = tmax_sub.max(run.max_substrate_temperature());
            tmax_particle = run
                .model
                .solid
                .element_temperatures()
                .iter()
                .fold(tmax_particle, |a, &b| a.max(b));
            let e = run.model.energies();
            max_error = max_error.max(e.error);
            max_leak = max_leak.max(run.model.leakage_fraction());
            let row = run.row(&e, dt, tmax_sub);
            history.push(row);
            if let Some(dir) = out {
                if paraview {
                    run.write_frame(dir, pvd_p.len(), &mut pvd_p, &mut pvd_s)?;
                }
                write_atomic(&dir.join("history.csv"), csv_text(&history)?.as_bytes())?;
            }
            while next_output <= t {
                next_output += interval;
            }
        }
        if finished {
            break;
        }
        let step = run.model.step().map_err(|source| DriverError::ImpactStep {
            cycle: run.model.cycle(),
            time_ns: run.model.time() * 1e9,
            source,
        })?;
        dt = step.dt;
        let info = ProgressInfo {
            time: run.model.time(),
            end_time: end,
            cycle: run.model.cycle(),
            dt,
        };
        if !progress.update(&info) {
            return Err(DriverError::Stopped {
                time_ns: info.time * 1e9,
            });
        }
    }
    let wall_s = started.elapsed().as_secs_f64();
    let energies = run.model.energies();
    let m = &run.model;
    let v = m.particle_velocity();
    let contact = m.last_coupling().active_points;
    let outcome = Outcome::classify(contact, v[2], run.case.particle.velocity_m_s);
    let cells = m.substrate.grid().cell_count();
    let elements = m.solid.element_count();
    let cycles = m.cycle();
    let per_s = |n: usize| {
        if wall_s > 0.0 {
            n as f64 * cycles as f64 / wall_s
        } else {
            0.0
        }
    };
    let section = run.section()?;
    let max_sub_eqps = {
        let mut e = vec![0.0; cells];
        m.substrate.plastic_strain_into(&mut e)?;
        e.iter().fold(0.0f64, |a, &b| a.max(b))
    };
    let summary = ImpactSummary {
        version: env!("CARGO_PKG_VERSION").into(),
        case: run.case.name.clone(),
        particle_material: run.particle_material.name.clone(),
        substrate_material: run.substrate_material.name.clone(),
        diameter_um: run.case.particle.diameter_um,
        velocity_m_s: run.case.particle.velocity_m_s,
        particle_temperature_c: run.case.particle.temperature_c,
        substrate_temperature_c: run.case.substrate.temperature_c,
        cells_per_diameter: run.case.mesh.cells_per_diameter,
        crater_depth_um: m.crater_depth() * 1e6,
        max_penetration_um: max_pen * 1e6,
        time_of_max_penetration_ns: t_max_pen * 1e9,
        rebound_velocity_m_s: v[2],
        outcome,
        embedded_fraction: m.embedded_fraction(),
        contact_points_at_end: contact,
        max_substrate_temperature_c: tmax_sub - ZERO_CELSIUS_K,
        max_particle_temperature_c: tmax_particle - ZERO_CELSIUS_K,
        max_substrate_plastic_strain: max_sub_eqps,
        max_particle_plastic_strain: m.solid.element_eqps().iter().fold(0.0, |a, &b| a.max(b)),
        max_leakage_fraction: max_leak,
        energies,
        energy_error: energies.error,
        max_energy_error: max_error.max(energies.error),
        end_time_ns: m.time() * 1e9,
        cells,
        elements,
        cycles,
        wall_s,
        element_cycles_per_s: per_s(elements),
        cell_cycles_per_s: per_s(cells),
        threads: rayon::current_num_threads(),
    };
    if let Some(dir) = out {
        let json = serde_json::to_string_pretty(&summary).unwrap_or_default();
        write_atomic(&dir.join("summary.json"), json.as_bytes())?;
    }
    Ok((
        ImpactResult {
            summary,
            history,
            section,
            sections,
        },
        run,
    ))
}
