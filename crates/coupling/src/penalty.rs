//! Penalty coupling of a Lagrangian surface with Eulerian material, in the manner of
//! LS-DYNA's constrained-Lagrange-in-solid penalty coupling (N. Aquelet, M. Souli &
//! L. Olovsson, CMAME 195 (2006) 110–132) and Abaqus's general contact with Eulerian
//! surfaces.
//!
//! Coupling points sit on every surface facet (`n × n` per quad, bilinear in the facet).
//! A point is in contact while the Eulerian material volume fraction interpolated at it
//! exceeds `activation_fraction`. While in contact its penetration `d ≥ 0` accumulates
//! from the normal relative velocity, `d ← min(max(0, d + (v_s − v_f)·n Δt), δ)`, with `n`
//! the outward normal of the Lagrangian surface, `v_s` the surface velocity, `v_f` the
//! material velocity interpolated from the grid nodes (mass weighted) and `δ` the point's
//! depth below the material's surface, `(φ − ½)/|∇φ|` of the interpolated fraction (zero
//! above it): no point keeps a penetration the material is no longer there for. The normal
//! force is `k d` with `k = α K A / h` (`K` the bulk modulus of the material at the point,
//! `A` the point's share of the facet area, `h` the cell size, `α` the stiffness factor).
//! Friction is Coulomb with an elastic-slip regularisation of the same stiffness:
//! `f_t ← f_t − k v_t Δt`, limited to `min(μ k d, β τ_y A)`, `τ_y = σ_y/√3` the shear
//! flow stress of the material beside the point. The force on the surface goes to the facet
//! nodes through the bilinear weights and its opposite to the eight nodes of the grid
//! cell through the trilinear weights scaled by the node masses (and renormalised), the
//! same weights that give the material velocity at the point; both sets of weights sum to
//! one, so momentum is conserved to round-off.

use coldspray_mesh::RectilinearGrid;
use coldspray_mesh::vec3::{axpy, cross, dot, sub};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::locate::{CellLocation, interpolate_cell_field, interpolate_cells};

mod point;

use crate::tally::{ContactShare, PointShare, Tally};
pub use crate::tally::{CouplingEnergies, CouplingStep};

use point::point_step;
pub(crate) use point::surface_depth;

/// Parameters of the penalty coupling.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CouplingSettings {
    /// Stiffness factor `α` of `k = α K A / h` (–); default 1. (LS-DYNA's default penalty
    /// factor, 0.1, let PEEK into a copper particle by about a cell at cold-spray pressures:
    /// the leakage of the coarse baseline impact was 31 % of the particle volume at 0.1 and
    /// 15 % at 1.)
    pub stiffness_factor: f64,
    /// Coulomb friction coefficient `μ` (–); default 0.35 (the paper).
    pub friction: f64,
    /// Coupling points per facet edge (`n²` per facet); default 2.
    pub points_per_edge: usize,
    /// Material volume fraction at a point above which it couples (–); default 0.1.
    pub activation_fraction: f64,
    /// Factor `β` of the shear-stress limit of friction (–); default 1: the tangential
    /// force at a point never exceeds `β τ_y A`, `τ_y = σ_y/√3` the shear flow stress of the
    /// material beside it (a contact cannot drag the material harder than it can shear;
    /// Abaqus's `TAUMAX` in the same role). 0 turns the limit off (plain Coulomb).
    pub shear_limit_factor: f64,
}

impl Default for CouplingSettings {
    fn default() -> Self {
        CouplingSettings {
            stiffness_factor: 1.0,
            friction: 0.35,
            points_per_edge: 2,
            activation_fraction: 0.1,
            shear_limit_factor: 1.0,
        }
    }
}

/// A bad coupling parameter or input.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CouplingError {
    /// A setting outside its allowed range.
    #[error("contact.{field} = {value} is out of range: allowed {allowed}")]
    Setting {
        /// Field name.
        field: &'static str,
        /// Offending value.
        value: f64,
        /// Allowed range, in words.
        allowed: &'static str,
    },
    /// A facet refers to a node that does not exist.
    #[error("coupling facet {facet} refers to node {node}, but the body has {nodes} nodes")]
    FacetNode {
        /// Facet index.
        facet: usize,
        /// Node index.
        node: usize,
        /// Number of nodes.
        nodes: usize,
    },
    /// Slices of one side disagree in length.
    #[error("coupling input {what} has length {got}, expected {expected}")]
    Length {
        /// Which slice.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The length it must have.
        expected: usize,
    },
    /// A non-finite force arose at a coupling point.
    #[error("coupling force at point {point} (facet {facet}) is not finite")]
    NonFinite {
        /// Point index.
        point: usize,
        /// Facet index.
        facet: usize,
    },
}

/// What the coupling reads of the Lagrangian body: node positions, velocities and masses
/// and the outer surface facets (quads, outward normal by the right-hand rule).
#[derive(Clone, Copy, Debug)]
pub struct LagrangeSide<'a> {
    /// Node positions (m).
    pub positions: &'a [[f64; 3]],
    /// Node velocities (m/s).
    pub velocities: &'a [[f64; 3]],
    /// Lumped node masses (kg), for the coupling's stable step on this side.
    pub masses: &'a [f64],
    /// Surface facets.
    pub facets: &'a [[usize; 4]],
}

/// What the coupling reads of the Eulerian material on its grid.
#[derive(Clone, Copy, Debug)]
pub struct EulerSide<'a> {
    /// The fixed grid.
    pub grid: &'a RectilinearGrid,
    /// Node velocities (m/s), one per grid node.
    pub velocities: &'a [[f64; 3]],
    /// Node masses (kg), one per grid node: the weights of the material velocity at a
    /// point and of its force's share (on a symmetry plane, the full model's masses).
    pub masses: &'a [f64],
    /// Lumped node masses of the grid as modelled (kg), one per grid node: the inertia
    /// the forces act on, for the coupling's stable step on this side.
    pub inertia: &'a [f64],
    /// Volume fraction of (non-void) material per cell (–).
    pub material_fraction: &'a [f64],
    /// Volume-fraction-weighted bulk modulus `Σ φ_m K_m` per cell (Pa).
    pub weighted_bulk_modulus: &'a [f64],
    /// Volume-fraction-weighted shear flow stress `Σ φ_m σ_y,m/√3` per cell (Pa), read
    /// only at the cells around points in contact: the limit of the friction traction.
    pub shear_strength: CellValues<'a>,
}

/// A per-cell quantity evaluated on demand, by linear cell index: for a field that is
/// costly to form everywhere and needed only next to the contact.
#[derive(Clone, Copy)]
pub struct CellValues<'a>(pub &'a (dyn Fn(usize) -> f64 + Sync));

impl std::fmt::Debug for CellValues<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("CellValues(..)")
    }
}

/// Per-point state carried from step to step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PointState {
    /// Accumulated penetration `d` (m).
    pub penetration: f64,
    /// Tangential (friction) force (N) on the surface.
    pub tangential: [f64; 3],
}

/// Everything of a [`PenaltyCoupling`] that changes during a run, for a checkpoint: the
/// per-point penetrations and friction forces and the accumulated energies.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CouplingState {
    /// State of each coupling point.
    pub points: Vec<PointState>,
    /// Energies accumulated so far.
    pub energies: CouplingEnergies,
    /// Grid nodes of the last computed step.
    pub grid_nodes: usize,
}

/// Per-point result of one step, scattered afterwards in a fixed order.
#[derive(Clone, Copy, Debug, Default)]
struct PointOutput {
    /// Force on the Lagrangian surface (N); zero when not in contact.
    force: [f64; 3],
    /// Grid nodes and trilinear weights receiving the opposite force.
    nodes: [usize; 8],
    weights: [f64; 8],
    /// Whether the point is in contact.
    active: bool,
    /// Work absorbed this step (J).
    work: f64,
    /// Friction dissipation this step (J): heat of the interface.
    friction: f64,
    /// Stored spring energy now (J).
    stored: f64,
    /// Normal force magnitude (N).
    normal: f64,
    /// Point position (m).
    position: [f64; 3],
    /// Surface area the point stands for (m²); zero when not in contact.
    area: f64,
    /// Stiffness of the point's spring (N/m).
    stiffness: f64,
}

/// One coupling point as a thermal solver sees it ([`PenaltyCoupling::points`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointView {
    /// Index of its facet in the coupled surface.
    pub facet: usize,
    /// Bilinear weights of the facet's four nodes at the point (sum to one).
    pub weights: [f64; 4],
    /// Position (m) at the last step.
    pub position: [f64; 3],
    /// Surface area it stands for (m²); zero when not in contact.
    pub area: f64,
    /// Whether it was in contact at the last step.
    pub active: bool,
    /// Friction heat it generated since the heat window opened (J): in the last step, or
    /// in all the steps since a [`Window::New`] ([`PenaltyCoupling::compute_in`]).
    pub friction_heat: f64,
}

/// Whether a [`PenaltyCoupling::compute_in`] starts a new window of friction heat or adds
/// to the open one (the substeps of one step of a slower thermal or Eulerian side).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Window {
    /// Forget the friction heat of the steps before.
    New,
    /// Add this step's friction heat to the window's.
    Continue,
}

/// An input slice of the wrong length, as an error naming it.
pub(crate) fn check_len(
    what: &'static str,
    got: usize,
    expected: usize,
) -> Result<(), CouplingError> {
    if got == expected {
        Ok(())
    } else {
        Err(CouplingError::Length {
            what,
            got,
            expected,
        })
    }
}

/// Bilinear weights of a facet's four nodes at its parameters `(s, t)` (they sum to one).
#[inline]
fn facet_weights(s: f64, t: f64) -> [f64; 4] {
    [(1.0 - s) * (1.0 - t), s * (1.0 - t), s * t, (1.0 - s) * t]
}

/// The penalty coupling between one Lagrangian surface and the Eulerian material.
#[derive(Clone, Debug)]
pub struct PenaltyCoupling {
    settings: CouplingSettings,
    facets: Vec<[usize; 4]>,
    /// Facet of each point.
    point_facet: Vec<usize>,
    /// Bilinear parameters `(s, t)` of each point in its facet.
    point_param: Vec<[f64; 2]>,
    state: Vec<PointState>,
    output: Vec<PointOutput>,
    energies: CouplingEnergies,
    /// The friction heat of the open window and the springs' stiffness per node.
    tally: Tally,
    /// Grid nodes of the last computed step (length of the Euler force buffer).
    grid_nodes: usize,
}

impl PenaltyCoupling {
    /// Coupling points on `facets` of a body with `node_count` nodes.
    pub fn new(
        facets: &[[usize; 4]],
        node_count: usize,
        settings: CouplingSettings,
    ) -> Result<PenaltyCoupling, CouplingError> {
        let check = |field, value: f64, ok: bool, allowed| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(CouplingError::Setting {
                    field,
                    value,
                    allowed,
                })
            }
        };
        let s = &settings;
        check(
            "stiffness_factor",
            s.stiffness_factor,
            s.stiffness_factor > 0.0 && s.stiffness_factor <= 10.0,
            "0 < stiffness_factor <= 10",
        )?;
        check(
            "friction",
            s.friction,
            s.friction >= 0.0 && s.friction <= 2.0,
            "0 <= friction <= 2",
        )?;
        check(
            "points_per_edge",
            s.points_per_edge as f64,
            (1..=8).contains(&s.points_per_edge),
            "1 <= points_per_edge <= 8",
        )?;
        check(
            "activation_fraction",
            s.activation_fraction,
            s.activation_fraction > 0.0 && s.activation_fraction < 1.0,
            "0 < activation_fraction < 1",
        )?;
        check(
            "shear_limit_factor",
            s.shear_limit_factor,
            (0.0..=10.0).contains(&s.shear_limit_factor),
            "0 <= shear_limit_factor <= 10 (0: no limit)",
        )?;
        for (f, q) in facets.iter().enumerate() {
            if let Some(&node) = q.iter().find(|&&n| n >= node_count) {
                return Err(CouplingError::FacetNode {
                    facet: f,
                    node,
                    nodes: node_count,
                });
            }
        }
        let n = s.points_per_edge;
        let count = facets.len() * n * n;
        let mut point_facet = Vec::with_capacity(count);
        let mut point_param = Vec::with_capacity(count);
        for f in 0..facets.len() {
            for b in 0..n {
                for a in 0..n {
                    point_facet.push(f);
                    point_param.push([(a as f64 + 0.5) / n as f64, (b as f64 + 0.5) / n as f64]);
                }
            }
        }
        Ok(PenaltyCoupling {
            settings,
            facets: facets.to_vec(),
            point_facet,
            point_param,
            state: vec![PointState::default(); count],
            output: vec![PointOutput::default(); count],
            energies: CouplingEnergies::default(),
            tally: Tally::new(count),
            grid_nodes: 0,
        })
    }

    /// The settings in force.
    pub fn settings(&self) -> &CouplingSettings {
        &self.settings
    }

    /// Number of coupling points.
    pub fn point_count(&self) -> usize {
        self.state.len()
    }

    /// Energies accumulated so far.
    pub fn energies(&self) -> CouplingEnergies {
        self.energies
    }

    /// Friction heat (J) and position of every point in the last step: the interface
    /// heat source of a thermal solver.
    pub fn friction_heat(&self) -> impl Iterator<Item = ([f64; 3], f64)> + '_ {
        self.output
            .iter()
            .filter(|o| o.friction > 0.0)
            .map(|o| (o.position, o.friction))
    }

    /// Every coupling point after the last [`PenaltyCoupling::compute`]: where it sits on
    /// its facet, whether it is in contact and its friction heat, for a thermal solver
    /// that exchanges heat across the contact.
    pub fn points(&self) -> impl Iterator<Item = PointView> + '_ {
        self.output
            .iter()
            .zip(&self.point_facet)
            .zip(&self.point_param)
            .zip(&self.tally.window_heat)
            .map(|(((o, &f), &[s, t]), &q)| PointView {
                facet: f,
                weights: facet_weights(s, t),
                position: o.position,
                area: if o.active { o.area } else { 0.0 },
                active: o.active,
                friction_heat: q,
            })
    }

    /// A snapshot of the state that changes during a run (see [`CouplingState`]).
    pub fn state(&self) -> CouplingState {
        CouplingState {
            points: self.state.clone(),
            energies: self.energies,
            grid_nodes: self.grid_nodes,
        }
    }

    /// Pour a snapshot back into a coupling built on the same facets and settings.
    pub fn restore(&mut self, s: CouplingState) -> Result<(), CouplingError> {
        if s.points.len() != self.state.len() {
            return Err(CouplingError::Length {
                what: "snapshot coupling points",
                got: s.points.len(),
                expected: self.state.len(),
            });
        }
        self.state = s.points;
        self.energies = s.energies;
        self.grid_nodes = s.grid_nodes;
        Ok(())
    }

    /// Penetration of every point (m); zero where not in contact.
    pub fn penetrations(&self) -> impl Iterator<Item = f64> + '_ {
        self.state.iter().map(|s| s.penetration)
    }

    /// One coupling step of length `dt`: [`PenaltyCoupling::compute`] then
    /// [`PenaltyCoupling::scatter`].
    pub fn apply(
        &mut self,
        lag: &LagrangeSide<'_>,
        eul: &EulerSide<'_>,
        dt: f64,
        lagrange_forces: &mut [[f64; 3]],
        euler_forces: &mut [[f64; 3]],
    ) -> Result<CouplingStep, CouplingError> {
        let step = self.compute(lag, eul, dt)?;
        self.scatter(lagrange_forces, euler_forces)?;
        Ok(step)
    }

    /// Update every coupling point over a step of length `dt` (the step that moved the
    /// two sides to their present positions) and compute its force; accumulates the
    /// energies. The forces reach the nodes through [`PenaltyCoupling::scatter`]. The
    /// friction heat of the points is this step's ([`Window::New`]).
    pub fn compute(
        &mut self,
        lag: &LagrangeSide<'_>,
        eul: &EulerSide<'_>,
        dt: f64,
    ) -> Result<CouplingStep, CouplingError> {
        self.compute_in(lag, eul, dt, Window::New)
    }

    /// [`PenaltyCoupling::compute`], adding the friction heat of the points to that of the
    /// steps before since the last [`Window::New`] when `window` is [`Window::Continue`].
    pub fn compute_in(
        &mut self,
        lag: &LagrangeSide<'_>,
        eul: &EulerSide<'_>,
        dt: f64,
        window: Window,
    ) -> Result<CouplingStep, CouplingError> {
        let nn = lag.positions.len();
        check_len("lagrange velocities", lag.velocities.len(), nn)?;
        check_len("lagrange masses", lag.masses.len(), nn)?;
        check_len("lagrange facets", lag.facets.len(), self.facets.len())?;
        if let Some((f, &node)) = lag
            .facets
            .iter()
            .enumerate()
            .find_map(|(f, q)| q.iter().find(|&&n| n >= nn).map(|n| (f, n)))
        {
            return Err(CouplingError::FacetNode {
                facet: f,
                node,
                nodes: nn,
            });
        }
        let gn = eul.grid.node_count();
        let gc = eul.grid.cell_count();
        check_len("euler material fraction", eul.material_fraction.len(), gc)?;
        check_len("euler bulk modulus", eul.weighted_bulk_modulus.len(), gc)?;
        check_len("euler velocities", eul.velocities.len(), gn)?;
        check_len("euler masses", eul.masses.len(), gn)?;
        check_len("euler inertia", eul.inertia.len(), gn)?;
        self.grid_nodes = gn;

        let settings = self.settings;
        let n = settings.points_per_edge as f64;
        let facets = &self.facets;
        self.state
            .par_iter_mut()
            .zip(self.output.par_iter_mut())
            .zip(self.point_facet.par_iter().zip(self.point_param.par_iter()))
            .for_each(|((st, out), (&f, &[s, t]))| {
                *out = point_step(st, lag, eul, &facets[f], s, t, n, dt, &settings);
            });

        let shares = self
            .output
            .iter()
            .enumerate()
            .map(|(p, out)| PointShare::<4, 8> {
                work: out.work,
                friction: out.friction,
                stored: out.stored,
                normal: out.normal,
                stiffness: out.stiffness,
                contact: out.active.then(|| {
                    let q = &self.facets[self.point_facet[p]];
                    let [s, t] = self.point_param[p];
                    let w = facet_weights(s, t);
                    ContactShare {
                        finite: out.force.iter().all(|v| v.is_finite()),
                        surface: std::array::from_fn(|c| (q[c], w[c])),
                        grid: std::array::from_fn(|c| (out.nodes[c], out.weights[c])),
                    }
                }),
            });
        let step = self
            .tally
            .gather(
                shares,
                window == Window::New,
                &mut self.energies,
                lag.masses,
                eul.inertia,
            )
            .map_err(|p| CouplingError::NonFinite {
                point: p,
                facet: self.point_facet[p],
            })?;
        Ok(step)
    }

    /// Add the forces of the last [`PenaltyCoupling::compute`] to the surface nodes
    /// (`lagrange_forces`) and their opposites to the grid nodes (`euler_forces`), in a
    /// fixed order (the result does not depend on the thread count).
    pub fn scatter(
        &self,
        lagrange_forces: &mut [[f64; 3]],
        euler_forces: &mut [[f64; 3]],
    ) -> Result<(), CouplingError> {
        self.scatter_lagrange(lagrange_forces)?;
        self.scatter_euler(euler_forces, 1.0)
    }

    /// Add the forces of the last [`PenaltyCoupling::compute`] to the surface nodes, in a
    /// fixed order.
    pub fn scatter_lagrange(&self, lagrange_forces: &mut [[f64; 3]]) -> Result<(), CouplingError> {
        let max_node = self
            .facets
            .iter()
            .flatten()
            .copied()
            .max()
            .map_or(0, |n| n + 1);
        if lagrange_forces.len() < max_node {
            return Err(CouplingError::Length {
                what: "lagrange forces",
                got: lagrange_forces.len(),
                expected: max_node,
            });
        }
        for (p, out) in self.output.iter().enumerate() {
            if !out.active {
                continue;
            }
            let f = out.force;
            let [s, t] = self.point_param[p];
            let q = &self.facets[self.point_facet[p]];
            let w = facet_weights(s, t);
            for c in 0..4 {
                let fl = &mut lagrange_forces[q[c]];
                for d in 0..3 {
                    fl[d] += w[c] * f[d];
                }
            }
        }
        Ok(())
    }

    /// Add the opposites of the forces of the last [`PenaltyCoupling::compute`], scaled by
    /// `weight`, to the grid nodes, in a fixed order. When the Eulerian side takes one step
    /// over several Lagrangian substeps, each substep's forces reach it weighted by the
    /// ratio of the two sides' velocity-update intervals, so that the impulses the two
    /// sides receive are equal (or with a weight of the interval alone, as an impulse).
    pub fn scatter_euler(
        &self,
        euler_forces: &mut [[f64; 3]],
        weight: f64,
    ) -> Result<(), CouplingError> {
        if euler_forces.len() != self.grid_nodes {
            return Err(CouplingError::Length {
                what: "euler forces",
                got: euler_forces.len(),
                expected: self.grid_nodes,
            });
        }
        for out in self.output.iter().filter(|o| o.active) {
            let f = out.force;
            let f = [weight * f[0], weight * f[1], weight * f[2]];
            for c in 0..8 {
                let fe = &mut euler_forces[out.nodes[c]];
                for d in 0..3 {
                    fe[d] -= out.weights[c] * f[d];
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
