//! The checkpoint state of an [`RzSolid`]: what changes during a run, taken out and poured
//! back in.

use super::*;

/// Everything of an [`RzSolid`] that changes during a run, for a checkpoint: the body is
/// rebuilt from its mesh and settings, then [`RzSolid::restore`] pours this back in (as
/// [`crate::SolidState`] for the 3D body). Scratch arrays every step rewrites are not in it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RzSolidState {
    /// Positions `x^n` (m).
    pub positions: Vec<[f64; 2]>,
    /// Half-step velocities `v^{n−½}` (m/s).
    pub velocities: Vec<[f64; 2]>,
    /// Internal forces `f^n` of the last force pass (N).
    pub internal_forces: Vec<[f64; 2]>,
    /// External forces waiting for the next advance (N).
    pub external_forces: Vec<[f64; 2]>,
    /// Cumulative external work per node (J).
    pub node_external_work: Vec<f64>,
    /// Cumulative wall work per node (J).
    pub node_wall_work: Vec<f64>,
    /// Cumulative axial wall impulse per node (N·s).
    pub node_wall_impulse: Vec<f64>,
    /// Element ring volumes `V^n` (m³).
    pub volumes: Vec<f64>,
    /// Element Cauchy stresses (Pa).
    pub stress: Vec<SymTensor>,
    /// Element equivalent plastic strains (–).
    pub eqps: Vec<f64>,
    /// Element temperatures (K).
    pub temperatures: Vec<f64>,
    /// Cumulative element energies (J).
    pub energies: Vec<ElementEnergy>,
    /// Hourglass generalised forces (N).
    pub hourglass: Vec<[f64; 2]>,
    /// Polar rotations (Green–Naghdi rate).
    pub rotations: Vec<Mat3>,
    /// Return-mapping caches.
    pub yield_cache: Vec<YieldCache>,
    /// Simulated time (s).
    pub time: f64,
    /// Completed steps.
    pub cycle: u64,
    /// Last step `Δt^{n−½}` (s).
    pub last_dt: f64,
    /// Initial total energy, once known (J).
    pub initial_energy: Option<f64>,
}

impl RzSolid {
    /// A snapshot of the state that changes during a run (see [`RzSolidState`]).
    pub fn state(&self) -> RzSolidState {
        RzSolidState {
            positions: self.positions.clone(),
            velocities: self.velocities.clone(),
            internal_forces: self.internal_forces.clone(),
            external_forces: self.external_forces.clone(),
            node_external_work: self.node_external_work.clone(),
            node_wall_work: self.node_wall_work.clone(),
            node_wall_impulse: self.node_wall_impulse.clone(),
            volumes: self.volumes.clone(),
            stress: self.stress.clone(),
            eqps: self.eqps.clone(),
            temperatures: self.temperatures.clone(),
            energies: self.energies.clone(),
            hourglass: self.hourglass.clone(),
            rotations: self.rotations.clone(),
            yield_cache: self.yield_cache.clone(),
            time: self.time,
            cycle: self.cycle,
            last_dt: self.last_dt,
            initial_energy: self.initial_energy,
        }
    }

    /// Pour a snapshot back into a body built from the same mesh; every array must have this
    /// body's node or element count. The next [`RzSolid::compute_forces`] starts afresh.
    pub fn restore(&mut self, s: RzSolidState) -> Result<(), LagrangeError> {
        let (nn, ne) = (self.positions.len(), self.fixed.len());
        for (what, got, expected) in [
            ("positions", s.positions.len(), nn),
            ("velocities", s.velocities.len(), nn),
            ("internal_forces", s.internal_forces.len(), nn),
            ("external_forces", s.external_forces.len(), nn),
            ("node_external_work", s.node_external_work.len(), nn),
            ("node_wall_work", s.node_wall_work.len(), nn),
            ("node_wall_impulse", s.node_wall_impulse.len(), nn),
            ("volumes", s.volumes.len(), ne),
            ("stress", s.stress.len(), ne),
            ("eqps", s.eqps.len(), ne),
            ("temperatures", s.temperatures.len(), ne),
            ("energies", s.energies.len(), ne),
            ("hourglass", s.hourglass.len(), ne),
            ("rotations", s.rotations.len(), ne),
            ("yield_cache", s.yield_cache.len(), ne),
        ] {
            if got != expected {
                return Err(LagrangeError::SnapshotSize {
                    what,
                    got,
                    expected,
                });
            }
        }
        self.positions = s.positions;
        self.velocities = s.velocities;
        self.internal_forces = s.internal_forces;
        self.external_forces = s.external_forces;
        self.node_external_work = s.node_external_work;
        self.node_wall_work = s.node_wall_work;
        self.node_wall_impulse = s.node_wall_impulse;
        self.volumes = s.volumes;
        self.stress = s.stress;
        self.eqps = s.eqps;
        self.temperatures = s.temperatures;
        self.energies = s.energies;
        self.hourglass = s.hourglass;
        self.rotations = s.rotations;
        self.yield_cache = s.yield_cache;
        self.time = s.time;
        self.cycle = s.cycle;
        self.last_dt = s.last_dt;
        self.initial_energy = s.initial_energy;
        self.estimate = None;
        Ok(())
    }
}
