//! What the time loops of the 3D and the r–z impact do alike: the tally's start and its
//! updates (deepest penetration every step, extremes at the output times, the step
//! lengths), the sections due at `output.section_times_ns`, and the energy and time-step
//! guards.

use coldspray_euler::StableStep;

use crate::error::{DriverError, Guard};
use crate::run_state::ImpactTally;
use crate::section::SectionData;

impl ImpactTally {
    /// The tally at the start of a run, the substrate at `max_substrate_temperature` (K).
    pub(crate) fn start(max_substrate_temperature: f64) -> ImpactTally {
        ImpactTally {
            max_error: 0.0,
            max_penetration: f64::NEG_INFINITY,
            time_of_max_penetration: 0.0,
            max_substrate_temperature,
            max_particle_temperature: f64::NEG_INFINITY,
            max_leakage: 0.0,
            dt: 0.0,
            first_dt: 0.0,
            particle_dt: 0.0,
            first_particle_dt: 0.0,
        }
    }

    /// Keep the particle's penetration `pen` (m) at time `t` (s) when it is the deepest.
    pub(crate) fn note_penetration(&mut self, pen: f64, t: f64) {
        if pen > self.max_penetration {
            self.max_penetration = pen;
            self.time_of_max_penetration = t;
        }
    }

    /// Keep the extremes of an output time: the substrate's highest temperature (K), the
    /// particle's element temperatures (K), the energy error and the leakage fraction.
    pub(crate) fn note_output(
        &mut self,
        substrate_temperature: f64,
        particle_temperatures: &[f64],
        energy_error: f64,
        leakage: f64,
    ) {
        self.max_substrate_temperature = self.max_substrate_temperature.max(substrate_temperature);
        self.max_particle_temperature = particle_temperatures
            .iter()
            .fold(self.max_particle_temperature, |a, &b| a.max(b));
        self.max_error = self.max_error.max(energy_error);
        self.max_leakage = self.max_leakage.max(leakage);
    }

    /// Keep the step `dt` and the particle's smallest substep `particle_dt` (s), and the
    /// first of each.
    pub(crate) fn note_step(&mut self, dt: f64, particle_dt: f64) {
        self.dt = dt;
        self.particle_dt = particle_dt;
        if self.first_dt == 0.0 {
            self.first_dt = dt;
            self.first_particle_dt = particle_dt;
        }
    }
}

/// The sections of `output.section_times_ns` (sorted, ns) due at time `t` (s), from
/// `*next` on, each taken by `take` and pushed onto `sections`.
pub(crate) fn take_due_sections(
    t: f64,
    section_times: &[f64],
    next: &mut usize,
    sections: &mut Vec<SectionData>,
    mut take: impl FnMut() -> Result<SectionData, DriverError>,
) -> Result<(), DriverError> {
    while *next < section_times.len() && t >= section_times[*next] * 1e-9 * (1.0 - 1e-12) {
        sections.push(take()?);
        *next += 1;
    }
    Ok(())
}

/// The energy balance error must be finite and within `limit`.
pub(crate) fn energy_guard(error: f64, limit: f64) -> Result<(), Guard> {
    if !error.is_finite() {
        return Err(Guard::NonFinite {
            what: "the energy balance",
            place: "the model".into(),
        });
    }
    if error > limit {
        return Err(Guard::EnergyBalance { error, limit });
    }
    Ok(())
}

/// Neither the step nor the particle's substep collapsed below `fraction` of its first;
/// the error names the particle element of the smallest stable step (of
/// `element_steps`) or the substrate's limiting cell (of `substrate`, named by
/// `cell_name`), whichever limits at the Courant number `cfl`.
pub(crate) fn collapse_guard(
    tally: &ImpactTally,
    fraction: f64,
    cfl: f64,
    element_steps: &[f64],
    substrate: StableStep,
    cell_name: impl Fn(usize) -> String,
) -> Result<(), Guard> {
    let particle = tally.particle_dt < fraction * tally.first_particle_dt;
    if particle || tally.dt < fraction * tally.first_dt {
        // Where the step is smallest: the particle element or the substrate cell.
        let (e, dt_e) = element_steps
            .iter()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |a, (i, &d)| if d < a.1 { (i, d) } else { a },
            );
        let place = if particle || cfl * dt_e <= substrate.dt {
            format!("particle element {e}")
        } else {
            cell_name(substrate.cell)
        };
        let (dt, first) = if particle {
            (tally.particle_dt, tally.first_particle_dt)
        } else {
            (tally.dt, tally.first_dt)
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
