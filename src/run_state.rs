//! What a checkpoint holds: the case, the model's snapshot and the time loop's record of
//! each kind of run that takes checkpoints (the 3D impact, the body on a wall, the r–z
//! impact), with the tallies the models keep in it.
//!
//! The model is rebuilt from the case and the snapshot poured in, so that the run goes on
//! bit for bit as if it had never stopped (with the same thread count or not: the solvers
//! do not depend on it). The payload is encoded by position (postcard): the order of the
//! fields below is the checkpoint layout of [`crate::checkpoint_file::FORMAT_VERSION`].

use coldspray_lagrange::SolidState;
use coldspray_mesh::vtk::PvdEntry;
use serde::{Deserialize, Serialize};

use crate::error::DriverError;
use crate::impact::ImpactSnapshot;
use crate::output::{HistoryRow, ImpactRow};
use crate::rz_impact::RzImpactSnapshot;
use crate::time_loop::LoopRecord;

/// What a checkpoint holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The case, as RON text.
    pub case_ron: String,
    /// The model's evolving state and the loop's accumulators.
    pub state: RunState,
    /// Checkpoint interval of the run that wrote it (s), reused on restart.
    pub checkpoint_every: Option<f64>,
}

impl Checkpoint {
    /// The bytes of the checkpoint file, taken at step `cycle` and time `time`.
    pub fn encode(&self, cycle: u64, time: f64) -> Result<Vec<u8>, DriverError> {
        crate::checkpoint_file::encode(self, cycle, time)
    }
}

/// The evolving state of a run of either kind. A new kind of run goes last (the variant
/// index is part of the layout).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum RunState {
    /// The coupled impact on the substrate.
    Impact {
        /// The model's snapshot.
        model: Box<ImpactSnapshot>,
        /// The time loop's accumulators.
        loop_state: LoopState,
    },
    /// A Lagrangian body on a rigid wall (the Taylor rod).
    Rod {
        /// The body's snapshot.
        solid: Box<SolidState>,
        /// The time loop's accumulators.
        loop_state: RodLoopState,
    },
    /// The axisymmetric (r–z) impact on the substrate (`mesh.symmetry: axisymmetric`).
    RzImpact {
        /// The r–z model's snapshot.
        model: Box<RzImpactSnapshot>,
        /// The time loop's accumulators.
        loop_state: RzLoopState,
    },
}

/// What an impact gathers over its run beside the history rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImpactTally {
    /// Largest energy error at the output times (–).
    pub max_error: f64,
    /// Deepest particle point (m).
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
}

/// What the impact's time loop has gathered so far: the history, the particle's and the
/// substrate's ParaView series, the output schedule and the [`ImpactTally`].
pub type LoopState = LoopRecord<ImpactRow, ImpactTally, [Vec<PvdEntry>; 2]>;

/// The loop record of an r–z run.
pub type RzLoopState = LoopRecord<ImpactRow, ImpactTally, [Vec<PvdEntry>; 2]>;

/// What a body on a rigid wall gathers over its run beside the history rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RodTally {
    /// Largest energy error so far (–).
    pub max_error: f64,
    /// Length of the body at the start (m).
    pub initial_length: f64,
}

/// What the rod's time loop has gathered so far: the history, the body's ParaView series,
/// the output schedule and the [`RodTally`].
pub type RodLoopState = LoopRecord<HistoryRow, RodTally, [Vec<PvdEntry>; 1]>;

#[cfg(test)]
mod tests {
    use super::*;

    /// The loop state of format 3 as its own struct, field by field.
    #[derive(Serialize)]
    struct ImpactLoopStateV3 {
        history: Vec<ImpactRow>,
        pvd_particle: Vec<PvdEntry>,
        pvd_substrate: Vec<PvdEntry>,
        next_output: f64,
        max_error: f64,
        max_penetration: f64,
        time_of_max_penetration: f64,
        max_substrate_temperature: f64,
        max_particle_temperature: f64,
        max_leakage: f64,
        dt: f64,
        first_dt: f64,
        particle_dt: f64,
        first_particle_dt: f64,
        wall_s: f64,
    }

    /// The rod's loop state of format 3.
    #[derive(Serialize)]
    struct RodLoopStateV3 {
        history: Vec<HistoryRow>,
        pvd: Vec<PvdEntry>,
        next_output: f64,
        max_error: f64,
        initial_length: f64,
        wall_s: f64,
    }

    fn entry(time: f64, file: &str) -> PvdEntry {
        PvdEntry {
            time,
            part: 0,
            file: file.into(),
        }
    }

    /// A row whose every value differs.
    fn row(time_ns: f64) -> ImpactRow {
        ImpactRow {
            cycle: 7,
            contact_points: 3,
            time_ns: time_ns + 0.5,
            dt_ns: time_ns + 1.5,
            crater_depth_um: time_ns + 2.5,
            penetration_um: time_ns + 3.5,
            particle_velocity_z_m_s: time_ns + 4.5,
            normal_force_n: time_ns + 5.5,
            leakage_fraction: time_ns + 6.5,
            max_substrate_temperature_c: time_ns + 7.5,
            melted_volume_um3: time_ns + 8.5,
            particle_kinetic_j: time_ns + 9.5,
            particle_internal_j: time_ns + 10.5,
            substrate_kinetic_j: time_ns + 11.5,
            substrate_internal_j: time_ns + 12.5,
            contact_j: time_ns + 13.5,
            boundary_work_j: time_ns + 14.5,
            particle_plastic_j: time_ns + 15.5,
            particle_hourglass_j: time_ns + 16.5,
            particle_bulk_viscosity_j: time_ns + 17.5,
            substrate_plastic_j: time_ns + 18.5,
            substrate_hourglass_j: time_ns + 19.5,
            substrate_remap_loss_j: time_ns + 20.5,
            outflow_j: time_ns + 21.5,
            friction_j: time_ns + 22.5,
            heat_j: time_ns + 23.5,
            initial_j: time_ns + 24.5,
            energy_error: time_ns + 25.5,
        }
    }

    #[test]
    fn the_loop_states_keep_the_layout_of_format_3() {
        let tally = ImpactTally {
            max_error: 0.01,
            max_penetration: 2e-6,
            time_of_max_penetration: 3e-8,
            max_substrate_temperature: 500.0,
            max_particle_temperature: 400.0,
            max_leakage: 0.02,
            dt: 4e-10,
            first_dt: 5e-10,
            particle_dt: 1e-10,
            first_particle_dt: 1.2e-10,
        };
        let frames = [
            vec![entry(0.0, "particle_00000.vtu")],
            vec![entry(0.0, "substrate_00000.vtr"), entry(1e-9, "b")],
        ];
        let now = LoopState {
            history: vec![row(0.0), row(2.0)],
            frames: frames.clone(),
            next_output: 4e-9,
            tally: tally.clone(),
            wall_s: 12.5,
        };
        let v3 = ImpactLoopStateV3 {
            history: now.history.clone(),
            pvd_particle: frames[0].clone(),
            pvd_substrate: frames[1].clone(),
            next_output: 4e-9,
            max_error: tally.max_error,
            max_penetration: tally.max_penetration,
            time_of_max_penetration: tally.time_of_max_penetration,
            max_substrate_temperature: tally.max_substrate_temperature,
            max_particle_temperature: tally.max_particle_temperature,
            max_leakage: tally.max_leakage,
            dt: tally.dt,
            first_dt: tally.first_dt,
            particle_dt: tally.particle_dt,
            first_particle_dt: tally.first_particle_dt,
            wall_s: 12.5,
        };
        let bytes = postcard::to_stdvec(&now).unwrap();
        assert_eq!(bytes, postcard::to_stdvec(&v3).unwrap());
        assert_eq!(postcard::from_bytes::<LoopState>(&bytes).unwrap(), now);

        let rod = RodLoopState {
            history: vec![HistoryRow {
                time_ns: 1.0,
                cycle: 3,
                length_mm: 25.4,
                ..HistoryRow::default()
            }],
            frames: [vec![entry(1e-9, "particle_00000.vtu")]],
            next_output: 2e-9,
            tally: RodTally {
                max_error: 1e-4,
                initial_length: 0.0254,
            },
            wall_s: 3.0,
        };
        let v3 = RodLoopStateV3 {
            history: rod.history.clone(),
            pvd: rod.frames[0].clone(),
            next_output: 2e-9,
            max_error: 1e-4,
            initial_length: 0.0254,
            wall_s: 3.0,
        };
        let bytes = postcard::to_stdvec(&rod).unwrap();
        assert_eq!(bytes, postcard::to_stdvec(&v3).unwrap());
        assert_eq!(postcard::from_bytes::<RodLoopState>(&bytes).unwrap(), rod);
    }
}
