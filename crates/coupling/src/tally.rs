//! What both penalty couplings (3D and r–z) gather from their points after each step: the
//! energies, the friction heat of the open window, the springs' stiffness on every node
//! of both sides and from it the coupling's stable steps `√(m/k)`.

use serde::{Deserialize, Serialize};

/// Energies of the coupling, accumulated since the start (J).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CouplingEnergies {
    /// Work absorbed by the coupling forces from the relative motion of the two sides,
    /// trapezoidal in time: the normal part is the change of `k d²/2`, the tangential part
    /// `−(f_t^old + f_t^new)/2 · v_t Δt`; the elastic part is returned when contact opens.
    pub contact_work: f64,
    /// Energy dissipated by frictional slip, `Σ μ k d |slip|`.
    pub friction_dissipated: f64,
    /// Elastic energy stored in the penalty springs now, `Σ (k d² + |f_t|²/k) / 2`.
    pub stored: f64,
}

/// What one coupling step did.
///
/// The stable steps bound each side's step under the penalty springs. A node of mass `m`
/// carries the springs of the points whose weights reach it, `k = Σ w k_p`; alone on them it
/// would be stable under central differences for `Δt < 2√(m/k)`. Each side's limit is half
/// that, `√(m/k)`, at its least node: with the node's own elements or cells at a Courant
/// number of 0.8 the sum `(ω Δt)²` of both stays below 4.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CouplingStep {
    /// Points in contact.
    pub active_points: usize,
    /// Total normal force magnitude (N).
    pub normal_force: f64,
    /// Friction heat generated in this step (J).
    pub friction_heat: f64,
    /// Stable step of the Lagrangian side under the coupling springs (s); infinite
    /// without contact.
    pub lagrange_dt: f64,
    /// Stable step of the Eulerian side under the coupling springs (s); infinite without
    /// contact.
    pub euler_dt: f64,
}

impl Default for CouplingStep {
    fn default() -> Self {
        CouplingStep {
            active_points: 0,
            normal_force: 0.0,
            friction_heat: 0.0,
            lagrange_dt: f64::INFINITY,
            euler_dt: f64::INFINITY,
        }
    }
}

/// One point's share of a step: its energies, and where it is in contact the nodes its
/// spring reaches (`L` surface nodes and `E` grid nodes with their weights).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PointShare<const L: usize, const E: usize> {
    /// Work absorbed this step (J).
    pub work: f64,
    /// Friction dissipation this step (J).
    pub friction: f64,
    /// Stored spring energy now (J).
    pub stored: f64,
    /// Normal force magnitude (N).
    pub normal: f64,
    /// Spring stiffness (N/m).
    pub stiffness: f64,
    /// The point's contact; `None` when it is not in contact.
    pub contact: Option<ContactShare<L, E>>,
}

/// The nodes a point in contact reaches.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ContactShare<const L: usize, const E: usize> {
    /// Whether its force is finite.
    pub finite: bool,
    /// Surface nodes and their weights.
    pub surface: [(usize, f64); L],
    /// Grid nodes and their weights.
    pub grid: [(usize, f64); E],
}

/// The per-node and per-point sums of a coupling, kept between steps to reuse their
/// storage.
#[derive(Clone, Debug, Default)]
pub(crate) struct Tally {
    /// Friction heat of each point since the heat window opened (J).
    pub window_heat: Vec<f64>,
    /// Spring stiffness gathered on each Lagrangian node in the last step (N/m).
    lagrange_stiffness: Vec<f64>,
    /// Spring stiffness gathered on each grid node in the last step (N/m), and the nodes
    /// holding some (the others stay zero).
    euler_stiffness: Vec<f64>,
    euler_touched: Vec<usize>,
}

impl Tally {
    /// A tally for `points` coupling points.
    pub fn new(points: usize) -> Tally {
        Tally {
            window_heat: vec![0.0; points],
            ..Tally::default()
        }
    }

    /// Gather the shares of every point in point order (so the sums do not depend on the
    /// thread count) into `energies` and the step's result; the friction heat adds to the
    /// open window unless `new_window`. The error is the index of the first active point
    /// whose force is not finite.
    pub fn gather<const L: usize, const E: usize>(
        &mut self,
        shares: impl Iterator<Item = PointShare<L, E>>,
        new_window: bool,
        energies: &mut CouplingEnergies,
        lagrange_masses: &[f64],
        euler_inertia: &[f64],
    ) -> Result<CouplingStep, usize> {
        if new_window {
            self.window_heat.iter_mut().for_each(|q| *q = 0.0);
        }
        self.lagrange_stiffness.resize(lagrange_masses.len(), 0.0);
        self.lagrange_stiffness.iter_mut().for_each(|k| *k = 0.0);
        self.euler_stiffness.resize(euler_inertia.len(), 0.0);
        for &g in &self.euler_touched {
            self.euler_stiffness[g] = 0.0;
        }
        self.euler_touched.clear();
        let mut step = CouplingStep::default();
        let mut stored = 0.0;
        for (p, out) in shares.enumerate() {
            stored += out.stored;
            // The step that opens a contact returns its spring energy: count it too.
            energies.contact_work += out.work;
            let Some(contact) = out.contact else {
                continue;
            };
            self.window_heat[p] += out.friction;
            for (node, w) in contact.surface {
                self.lagrange_stiffness[node] += w * out.stiffness;
            }
            for (g, w) in contact.grid {
                if self.euler_stiffness[g] == 0.0 {
                    self.euler_touched.push(g);
                }
                self.euler_stiffness[g] += w * out.stiffness;
            }
            if !contact.finite {
                return Err(p);
            }
            step.active_points += 1;
            step.normal_force += out.normal;
            energies.friction_dissipated += out.friction;
            step.friction_heat += out.friction;
        }
        energies.stored = stored;
        let limit = |k: f64, m: f64| {
            if k > 0.0 {
                (m / k).sqrt()
            } else {
                f64::INFINITY
            }
        };
        for (&k, &m) in self.lagrange_stiffness.iter().zip(lagrange_masses) {
            step.lagrange_dt = step.lagrange_dt.min(limit(k, m));
        }
        for &g in &self.euler_touched {
            step.euler_dt = step
                .euler_dt
                .min(limit(self.euler_stiffness[g], euler_inertia[g]));
        }
        Ok(step)
    }
}
