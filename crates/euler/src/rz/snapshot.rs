//! A snapshot of the r–z solver's evolving state, for checkpoints, as
//! [`crate::EulerSnapshot`] is for the 3D solver: the solver is rebuilt from its grid,
//! materials, boundaries and settings, then [`RzEulerSolver::restore`] pours the snapshot
//! back in. The scratch buffers, which every step rewrites before reading, are not part of it.

use serde::{Deserialize, Serialize};

use super::solver::{RzEulerSolver, RzLedger};
use super::state::{RzCellState, RzNodeState};
use crate::error::EulerError;
use crate::step::StableStep;

/// Everything of an [`RzEulerSolver`] that changes during a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RzSnapshot {
    /// Cell state of every material and the void.
    pub cells: RzCellState,
    /// Node velocities, masses and pending external forces.
    pub nodes: RzNodeState,
    /// Running conservation totals.
    ledger: RzLedger,
    /// Simulated time (s).
    pub time: f64,
    /// Last step (s).
    pub previous_dt: f64,
    /// Completed steps.
    pub cycle: u64,
    /// Stable step reported by the last phase.
    pub last_stable: StableStep,
}

impl RzEulerSolver {
    /// A snapshot of the state that changes during a run; between steps only.
    pub fn state(&self) -> Result<RzSnapshot, EulerError> {
        if self.pending.is_some() {
            return Err(EulerError::PhaseOrder(
                "a snapshot cannot be taken between a Lagrangian phase and its remap",
            ));
        }
        Ok(RzSnapshot {
            cells: self.cells.clone(),
            nodes: self.nodes.clone(),
            ledger: self.ledger.clone(),
            time: self.time,
            previous_dt: self.previous_dt,
            cycle: self.cycle,
            last_stable: self.last_stable,
        })
    }

    /// Pour a snapshot back into a solver built on the same grid with the same materials;
    /// every array must have this solver's cell or node count.
    pub fn restore(&mut self, s: RzSnapshot) -> Result<(), EulerError> {
        let (nc, nn) = (self.grid.cell_count(), self.grid.node_count());
        let check = |what, got: usize, expected: usize| {
            if got == expected {
                Ok(())
            } else {
                Err(EulerError::SnapshotSize {
                    what,
                    got,
                    expected,
                })
            }
        };
        check("materials", s.cells.materials.len(), self.materials.len())?;
        for m in &s.cells.materials {
            check("volume_fraction", m.volume_fraction.len(), nc)?;
            check("density", m.density.len(), nc)?;
            check("energy", m.energy.len(), nc)?;
            check("plastic_strain", m.plastic_strain.len(), nc)?;
            check("temperature", m.temperature.len(), nc)?;
            for c in &m.stress {
                check("stress", c.len(), nc)?;
            }
            check("failed", m.failed.len(), nc)?;
        }
        check("void_fraction", s.cells.void_fraction.len(), nc)?;
        check("viscous_pressure", s.cells.viscous_pressure.len(), nc)?;
        check("node velocity", s.nodes.velocity.len(), nn)?;
        check("node mass", s.nodes.mass.len(), nn)?;
        check("node external_force", s.nodes.external_force.len(), nn)?;
        self.cells = s.cells;
        self.nodes = s.nodes;
        self.ledger = s.ledger;
        self.time = s.time;
        self.previous_dt = s.previous_dt;
        self.cycle = s.cycle;
        self.last_stable = s.last_stable;
        self.pending = None;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use coldspray_mesh::RzGrid;

    use crate::rz::{RzBoundaries, RzEulerSolver, RzInitialState};
    use crate::{EulerError, EulerSettings, testing};

    fn solver() -> RzEulerSolver {
        let grid = RzGrid::uniform([6, 8], 6e-3, [0.0, 8e-3]);
        let mut e = RzEulerSolver::new(
            grid,
            vec![testing::peek()],
            RzBoundaries::default(),
            EulerSettings::default(),
        )
        .unwrap();
        let init = RzInitialState {
            velocity: [0.0, -50.0],
            temperature: 300.0,
        };
        e.fill(0, |x| x[1] < 5e-3, 2, init).unwrap();
        e
    }

    #[test]
    fn a_restored_run_continues_with_the_same_bits() {
        let mut a = solver();
        for _ in 0..5 {
            let dt = a.stable_time_step().dt;
            a.step(dt).unwrap();
        }
        let snap = a.state().unwrap();
        let mut b = solver();
        b.restore(snap).unwrap();
        for _ in 0..5 {
            let dt = a.last_stable_step().dt;
            a.step(dt).unwrap();
            b.step(dt).unwrap();
        }
        assert_eq!(a.cells(), b.cells());
        assert_eq!(a.velocities(), b.velocities());
        assert_eq!(a.conservation(), b.conservation());
        // A snapshot of another grid is refused with the array named.
        let other = RzEulerSolver::new(
            RzGrid::uniform([3, 3], 3e-3, [0.0, 3e-3]),
            vec![testing::peek()],
            RzBoundaries::default(),
            EulerSettings::default(),
        )
        .unwrap();
        let err = b.restore(other.state().unwrap()).unwrap_err();
        assert!(matches!(
            err,
            EulerError::SnapshotSize {
                what: "volume_fraction",
                ..
            }
        ));
    }
}
