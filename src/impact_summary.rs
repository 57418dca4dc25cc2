//! `summary.json` of an impact: the paper's results (crater, penetration, rebound,
//! outcome, heat and melt) and the facts of the run, from the model and the loop's tally.

use coldspray_material::{Material, ZERO_CELSIUS_K};
use coldspray_thermal::MeltWatch;
use serde::Serialize;

use crate::case::{Case, ThermalMode};
use crate::error::DriverError;
use crate::heat::{CoolingReport, HeatAccount};
use crate::impact::ModelEnergies;
use crate::impact_setup::ImpactRun;
use crate::run_state::{ImpactTally, LoopState};
use crate::time_loop::RunStatus;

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
    /// Elements across the particle's diameter (–).
    pub particle_elements_per_diameter: u32,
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

/// What an impact model (3D or r–z) gives its summary at the end of a run, beside the case,
/// the materials and the loop's tally.
pub(crate) struct ModelEnd<'a> {
    /// How the run ended.
    pub status: RunStatus,
    /// Why it stopped, when it failed.
    pub failure: Option<String>,
    /// The cooling phase, when there was one.
    pub cooling: Option<CoolingReport>,
    /// Crater depth on the axis (m).
    pub crater_depth: f64,
    /// The particle's axial velocity (m/s).
    pub rebound_velocity: f64,
    /// Coupling points in contact.
    pub contact: usize,
    /// Fraction of the particle's volume below the original surface.
    pub embedded_fraction: f64,
    /// The melt record of the substrate.
    pub melt: &'a MeltWatch,
    /// µm³ per m³ of the model's volume, over the fraction of the body it holds.
    pub volume_scale: f64,
    /// The heat account.
    pub heat: HeatAccount,
    /// Largest equivalent plastic strain `[substrate, particle]`.
    pub max_plastic_strain: [f64; 2],
    /// The energy balance.
    pub energies: ModelEnergies,
    /// Model time at the end (s).
    pub end_time: f64,
    /// Substrate cells.
    pub cells: usize,
    /// Particle elements.
    pub elements: usize,
    /// Coupled steps.
    pub cycles: u64,
    /// Particle steps.
    pub particle_cycles: u64,
    /// Wall-clock time of the loop (s).
    pub wall_s: f64,
}

/// `n × cycles / wall_s`, the items advanced per second of wall time (0 without one).
fn per_second(n: usize, cycles: u64, wall_s: f64) -> f64 {
    if wall_s > 0.0 {
        n as f64 * cycles as f64 / wall_s
    } else {
        0.0
    }
}

/// The summary of an impact run from its case, materials, loop tally and model end.
pub(crate) fn impact_summary(
    case: &Case,
    particle_material: &Material,
    substrate_material: &Material,
    tally: &ImpactTally,
    end: ModelEnd,
) -> ImpactSummary {
    let melt = end.melt;
    let energies = end.energies;
    ImpactSummary {
        version: env!("CARGO_PKG_VERSION").into(),
        case: case.name.clone(),
        status: end.status,
        failure: end.failure,
        particle_material: particle_material.name.clone(),
        substrate_material: substrate_material.name.clone(),
        diameter_um: case.particle.diameter_um,
        velocity_m_s: case.particle.velocity_m_s,
        particle_temperature_c: case.particle.temperature_c,
        substrate_temperature_c: case.substrate.temperature_c,
        cells_per_diameter: case.mesh.cells_per_diameter,
        particle_elements_per_diameter: case.mesh.particle_elements(),
        crater_depth_um: end.crater_depth * 1e6,
        max_penetration_um: tally.max_penetration * 1e6,
        time_of_max_penetration_ns: tally.time_of_max_penetration * 1e9,
        rebound_velocity_m_s: end.rebound_velocity,
        outcome: Outcome::classify(
            end.contact,
            end.rebound_velocity,
            case.particle.velocity_m_s,
        ),
        embedded_fraction: end.embedded_fraction,
        contact_points_at_end: end.contact,
        thermal_mode: case.thermal.mode,
        substrate_melting_temperature_c: substrate_material.melting_temperature() - ZERO_CELSIUS_K,
        max_substrate_temperature_c: tally.max_substrate_temperature.max(melt.max_temperature)
            - ZERO_CELSIUS_K,
        melted_volume_um3: melt.max_melted_volume * end.volume_scale,
        melt_depth_um: melt.max_melt_depth * 1e6,
        time_above_tm_ns: melt.time_above_tm() * 1e9,
        time_above_tg_ns: melt.time_above_tg().map(|t| t * 1e9),
        heat: end.heat,
        cooling: end.cooling,
        max_particle_temperature_c: tally.max_particle_temperature - ZERO_CELSIUS_K,
        max_substrate_plastic_strain: end.max_plastic_strain[0],
        max_particle_plastic_strain: end.max_plastic_strain[1],
        max_leakage_fraction: tally.max_leakage,
        energies,
        energy_error: energies.error,
        max_energy_error: tally.max_error.max(energies.error),
        end_time_ns: end.end_time * 1e9,
        cells: end.cells,
        elements: end.elements,
        cycles: end.cycles,
        particle_cycles: end.particle_cycles,
        wall_s: end.wall_s,
        element_cycles_per_s: per_second(end.elements, end.particle_cycles, end.wall_s),
        cell_cycles_per_s: per_second(end.cells, end.cycles, end.wall_s),
        threads: rayon::current_num_threads(),
    }
}

impl ImpactRun {
    /// The summary of the run as it stands, from the loop's accumulators.
    pub(crate) fn summary(
        &mut self,
        st: &LoopState,
        status: RunStatus,
        failure: Option<String>,
        cooling: Option<CoolingReport>,
    ) -> Result<ImpactSummary, DriverError> {
        let energies = self.model.energies();
        let m = &self.model;
        let cells = m.substrate.grid().cell_count();
        let max_sub_eqps = {
            let mut e = vec![0.0; cells];
            m.substrate.plastic_strain_into(&mut e)?;
            e.iter().fold(0.0f64, |a, &b| a.max(b))
        };
        let end = ModelEnd {
            status,
            failure,
            cooling,
            crater_depth: m.crater_depth(),
            rebound_velocity: m.particle_velocity()[2],
            contact: m.last_coupling().active_points,
            embedded_fraction: m.embedded_fraction(),
            melt: m.heat.melt(),
            volume_scale: self.volume_scale(),
            heat: m.heat.account(),
            max_plastic_strain: [
                max_sub_eqps,
                m.solid.element_eqps().iter().fold(0.0, |a, &b| a.max(b)),
            ],
            energies,
            end_time: m.time(),
            cells,
            elements: m.solid.element_count(),
            cycles: m.cycle(),
            particle_cycles: m.solid.cycle(),
            wall_s: st.wall_s,
        };
        Ok(impact_summary(
            &self.case,
            &self.particle_material,
            &self.substrate_material,
            &st.tally,
            end,
        ))
    }
}
