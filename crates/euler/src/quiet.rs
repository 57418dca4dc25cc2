//! Quiet rows: the x-rows of cells (and of nodes) a step can leave alone because nothing
//! in them can change.
//!
//! A row of cells is *live* when one of its cells holds material (`φ_m > 0`) or one of its
//! corner nodes moves or carries an external force. A row is *calm* when neither it nor
//! any of the eight rows around it (one row away in y and z) is live. In a calm row every
//! pass of the step has a known result:
//!
//! - the cells are void with no stress or bulk viscosity, and their corner nodes rest and
//!   carry no mass, so the cell forces are zero, the nodes stay at rest and the cells keep
//!   their volume (the Lagrangian phase);
//! - every face of the cells has zero velocity (its nodes are corners of calm or dead
//!   rows only), so no volume, mass or momentum crosses it and each sweep copies the
//!   cells unchanged (the remap).
//!
//! A calm row is skipped when it was also calm in the previous step: it was then worked
//! (or skipped) with the same inputs, so its scratch entries (cell forces, fluxes, node
//! masses, fractions) hold exactly these results, and the two buffers of every swapped
//! field hold the same copy. A node row is skipped when all the cell rows around it are.
//! Whatever reads a skipped row (the neighbours' slopes, donors, upwind velocities and
//! node masses) finds the numbers the pass would have written, so skipping changes no bit
//! of the result. Editing the state by hand ([`crate::EulerSolver::cells_mut`], ...)
//! forgets the history, so the next step works every row again.
//!
//! The void above a substrate is the case this is for: a step there costs nothing beyond
//! the rows next to the material.

use rayon::prelude::*;

use crate::geometry::Geometry;
use crate::state::MaterialFields;

/// Which rows the current step skips, and the calm rows of the previous step.
#[derive(Clone, Debug)]
pub(crate) struct Quiet {
    /// Skip calm rows at all (off: every row is worked, for tests).
    pub enabled: bool,
    /// Per cell row `(j, k)` at `j + n_y k`: live this step.
    live: Vec<bool>,
    /// Per cell row: calm in the previous step.
    calm_before: Vec<bool>,
    /// Per cell row: skipped by this step.
    pub cell: Vec<bool>,
    /// Per node row `(j, k)` at `j + (n_y + 1) k`: skipped by this step.
    pub node: Vec<bool>,
}

impl Quiet {
    /// No history on a grid of `n` cells per axis: the first step works every row.
    pub(crate) fn new(n: [usize; 3]) -> Self {
        let (rows, node_rows) = (n[1] * n[2], (n[1] + 1) * (n[2] + 1));
        Quiet {
            enabled: true,
            live: vec![false; rows],
            calm_before: vec![false; rows],
            cell: vec![false; rows],
            node: vec![false; node_rows],
        }
    }

    /// Forget the history (after the state was edited by hand): no row is skipped until a
    /// step has worked it.
    pub(crate) fn forget(&mut self) {
        self.calm_before.fill(false);
        self.cell.fill(false);
        self.node.fill(false);
    }

    /// Rows the step starting from this state skips: from the materials' volume
    /// fractions, the node velocities and the external node forces.
    pub(crate) fn plan(
        &mut self,
        geo: &Geometry,
        materials: &[MaterialFields],
        velocity: &[[f64; 3]],
        external: &[[f64; 3]],
    ) {
        let (n, nn) = (geo.n, geo.nn);
        let node_live = |j: usize, k: usize| {
            let base = geo.node([0, j, k]);
            let zero = [0.0; 3];
            velocity[base..base + nn[0]]
                .iter()
                .zip(&external[base..base + nn[0]])
                .any(|(v, f)| *v != zero || *f != zero)
        };
        self.live.par_iter_mut().enumerate().for_each(|(r, live)| {
            let (j, k) = (r % n[1], r / n[1]);
            let base = geo.cell([0, j, k]);
            *live = materials.iter().any(|f| {
                f.volume_fraction[base..base + n[0]]
                    .iter()
                    .any(|&x| x > 0.0)
            }) || (0..4).any(|a| node_live(j + (a & 1), k + (a >> 1)));
        });
        let (live, on) = (&self.live, self.enabled);
        self.cell
            .par_iter_mut()
            .zip(self.calm_before.par_iter_mut())
            .enumerate()
            .for_each(|(r, (skip, before))| {
                let (j, k) = (r % n[1], r / n[1]);
                let calm = (k.saturating_sub(1)..(k + 2).min(n[2])).all(|kk| {
                    (j.saturating_sub(1)..(j + 2).min(n[1])).all(|jj| !live[jj + n[1] * kk])
                });
                *skip = on && calm && *before;
                *before = calm;
            });
        let cell = &self.cell;
        self.node.par_iter_mut().enumerate().for_each(|(r, skip)| {
            let (j, k) = (r % nn[1], r / nn[1]);
            *skip = (k.saturating_sub(1)..k.min(n[2] - 1) + 1).all(|kk| {
                (j.saturating_sub(1)..j.min(n[1] - 1) + 1).all(|jj| cell[jj + n[1] * kk])
            });
        });
    }

    /// Whether the step skips the x-row of cells `(·, j, k)`.
    #[inline]
    pub(crate) fn cell_row(&self, n: [usize; 3], j: usize, k: usize) -> bool {
        self.cell[j + n[1] * k]
    }

    /// Whether the step skips the x-row of nodes `(·, j, k)`.
    #[inline]
    pub(crate) fn node_row(&self, nn: [usize; 3], j: usize, k: usize) -> bool {
        self.node[j + nn[1] * k]
    }

    /// Whether a sweep along `d` skips the points at position `l` along its axis in
    /// sheet `t` (see `cell_remap::sheets`), from the per-row flags `rows` of a lattice
    /// with `ny` rows along y (cells: [`Self::cell`], nodes: [`Self::node`]). Along x a
    /// sheet is one row, so its index is the row's.
    #[inline]
    pub(crate) fn in_sweep(rows: &[bool], ny: usize, d: usize, t: usize, l: usize) -> bool {
        match d {
            0 => rows[t],
            1 => rows[l + ny * t],
            _ => rows[t + ny * l],
        }
    }

    /// Cell rows the step skips (for tests and reports).
    pub(crate) fn skipped_rows(&self) -> usize {
        self.cell.iter().filter(|&&s| s).count()
    }
}

#[cfg(test)]
mod tests {
    use coldspray_mesh::RectilinearGrid;

    use crate::{Boundaries, Boundary, EulerSettings, EulerSolver, InitialState, testing};

    /// A PEEK block with calm void above and beside it, and a piston layer at its bottom
    /// that sends a plane wave up: the wave sets the whole top and side faces moving next
    /// to calm rows at once. With
    /// `sphere`, a copper sphere also flies obliquely into the block and splash rises into
    /// the void. On the way a force on a resting void node and a velocity set by hand wake
    /// rows. Returns the whole state as text (every number in its shortest round-trip form:
    /// equal text, equal bits) and the rows skipped per step.
    fn run(skip: bool, with_sphere: bool) -> (String, Vec<usize>) {
        let (n, h) = ([16, 10, 20], 1e-6);
        let l = n.map(|k| k as f64 * h);
        let grid = RectilinearGrid::uniform(n, [0.0; 3], l);
        let bc = Boundaries::all(Boundary::NonReflecting)
            .with(0, 0, Boundary::Symmetry)
            .with(1, 0, Boundary::Symmetry)
            .with(2, 0, Boundary::Fixed)
            .with(2, 1, Boundary::Outflow);
        let mats = vec![testing::peek(), testing::copper()];
        let mut e = EulerSolver::new(grid, mats, bc, EulerSettings::default()).unwrap();
        e.quiet.enabled = skip;
        let rest = InitialState {
            velocity: [0.0; 3],
            temperature: 296.15,
        };
        e.fill(0, |x| x[1] < 6.5 * h && x[2] < 6.5 * h, 2, rest)
            .unwrap();
        let (c, r) = ([3.0 * h, 2.5 * h, 9.0 * h], 2.5 * h);
        let sphere = move |x: [f64; 3]| {
            (x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2) + (x[2] - c[2]).powi(2) < r * r
        };
        let v = [300.0, 150.0, -800.0];
        let flying = InitialState {
            velocity: v,
            temperature: 296.15,
        };
        if with_sphere {
            e.fill(1, sphere, 3, flying).unwrap();
        }
        e.set_velocity(|x| match x[2] {
            _ if with_sphere && sphere(x) => v,
            z if z < 1.5 * h => [0.0, 0.0, 40.0],
            _ => [0.0; 3],
        });
        let mut dt = e.stable_time_step().dt;
        let mut skipped = Vec::new();
        for step in 0..70 {
            if step == 25 {
                let node = e.grid().node_index(14, 8, 19);
                e.external_forces_mut()[node] = [1e-3, 0.0, -2e-3];
            }
            if step == 30 {
                // A heat coupling's write keeps the history.
                for t in e.temperatures_mut() {
                    for (c, temp) in t.temperature.iter_mut().enumerate() {
                        if t.volume_fraction[c] > 0.0 {
                            *temp += 1.0;
                        }
                    }
                }
            }
            if step == 40 {
                let node = e.grid().node_index(1, 9, 18);
                e.velocities_mut()[node] = [0.0, 0.0, 5.0];
            }
            e.lagrangian_phase(dt).unwrap();
            // What makes skipping exact: the corners of a skipped row stay at rest.
            let g = e.grid().clone();
            for (r, _) in e.quiet.cell.iter().enumerate().filter(|(_, s)| **s) {
                let (j, k) = (r % n[1], r / n[1]);
                for a in 0..4 {
                    for i in 0..=n[0] {
                        let node = g.node_index(i, j + (a & 1), k + (a >> 1));
                        assert_eq!(e.velocities()[node], [0.0; 3], "step {step} row {j} {k}");
                    }
                }
            }
            dt = e.remap().unwrap().dt;
            skipped.push(e.skipped_rows());
        }
        (format!("{:?}", e.state().unwrap()), skipped)
    }

    #[test]
    fn skipping_calm_rows_changes_no_bit() {
        for with_sphere in [false, true] {
            let (with, skipped) = run(true, with_sphere);
            let (without, none) = run(false, with_sphere);
            assert!(none.iter().all(|&s| s == 0));
            assert_eq!(with, without, "sphere {with_sphere}");
            // Nothing is skipped without a history, the calm void is skipped from the
            // second step, rows wake (and calm down), heating the material keeps the
            // history, and editing by hand forgets it once.
            let (lo, hi) = (skipped[1..40].iter().min(), skipped[1..40].iter().max());
            assert_eq!(skipped[0], 0, "{skipped:?}");
            assert!(lo < hi && lo > Some(&40), "{skipped:?}");
            assert!(skipped[30] > 40, "{skipped:?}");
            assert_eq!(skipped[40], 0, "{skipped:?}");
            assert!(skipped[41] > 40, "{skipped:?}");
        }
    }
}
