//! Penalty coupling of a Lagrangian outline with Eulerian material in the axisymmetric r–z
//! model: the counterpart of [`crate::penalty`] for a body of revolution, with the same
//! contact law (Aquelet, Souli & Olovsson, CMAME 195 (2006) 110–132; Benson, CMAME 99 (1992)
//! 235–394, §4 for the coupling of a Lagrangian surface with an Eulerian mesh).
//!
//! The coupled surface is the body's outline in the r–z plane, a list of segments `[a, b]` of
//! node indices, ordered so that the body lies on the left walking from `a` to `b` (counter-
//! clockwise about the body with `r` to the right and `z` up): the outward normal is
//! `n = (Δz, −Δr) / L`. Each segment carries `n_p` coupling points at the mid-points of its
//! `n_p` equal pieces, `s = (j + ½)/n_p`; a point at radius `r_p` stands for the surface of
//! revolution of its piece, `A = 2π r_p L / n_p` (exact for a straight piece).
//!
//! At each point, as in 3D: contact while the interpolated material fraction `φ` exceeds
//! `activation_fraction`; penetration `d ← min(max(0, d + (v_s − v_f)·n Δt), δ)` with `v_f` the
//! mass-weighted bilinear average of the four grid nodes of the cell and `δ = (φ − ½)/|∇φ|`
//! the point's depth below the material's surface; normal force `k d`, `k = α K A / h` with `K`
//! the bulk modulus at the point and `h = √(Δr Δz)` the size of its cell; friction
//! `f_t ← f_t − k v_t Δt` on the segment's tangent, limited to `min(μ k d, β τ_y A)`. The force
//! on the outline goes to the segment's two nodes with the linear weights `(1 − s, s)`, its
//! opposite to the cell's four nodes with the mass-weighted bilinear weights; both sets sum to
//! one, so the axial (and the radial) force sums cancel to round-off and the axial momentum of
//! the whole body of revolution is exchanged exactly.

use coldspray_mesh::RzGrid;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::penalty::{
    CellValues, CouplingEnergies, CouplingError, CouplingSettings, CouplingStep, PenaltyCoupling,
    Window, check_len, surface_depth,
};
use crate::rz_locate::{RzCellLocation, interpolate_rz_cells};
use crate::tally::{ContactShare, PointShare, Tally};

/// What the r–z coupling reads of the Lagrangian body: node positions, velocities and masses
/// (`[r, z]`, the whole body of revolution) and the outline segments.
#[derive(Clone, Copy, Debug)]
pub struct RzLagrangeSide<'a> {
    /// Node positions `[r, z]` (m).
    pub positions: &'a [[f64; 2]],
    /// Node velocities `[v_r, v_z]` (m/s).
    pub velocities: &'a [[f64; 2]],
    /// Lumped node masses (kg, ring masses), for the coupling's stable step on this side.
    pub masses: &'a [f64],
    /// Outline segments `[a, b]`, the body on the left from `a` to `b` (module documentation).
    pub segments: &'a [[usize; 2]],
}

/// What the r–z coupling reads of the Eulerian material on its [`RzGrid`].
#[derive(Clone, Copy, Debug)]
pub struct RzEulerSide<'a> {
    /// The fixed grid.
    pub grid: &'a RzGrid,
    /// Node velocities `[v_r, v_z]` (m/s), one per grid node.
    pub velocities: &'a [[f64; 2]],
    /// Node masses (kg), one per grid node: the weights of the material velocity at a point and
    /// of its force's share.
    pub masses: &'a [f64],
    /// Lumped node masses the forces act on (kg), one per grid node: for the stable step.
    pub inertia: &'a [f64],
    /// Volume fraction of (non-void) material per cell (–).
    pub material_fraction: &'a [f64],
    /// Volume-fraction-weighted bulk modulus `Σ φ_m K_m` per cell (Pa).
    pub weighted_bulk_modulus: &'a [f64],
    /// Volume-fraction-weighted shear flow stress `Σ φ_m σ_y,m/√3` per cell (Pa), read only
    /// around points in contact.
    pub shear_strength: CellValues<'a>,
}

/// Per-point state carried from step to step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RzPointState {
    /// Accumulated penetration `d` (m).
    pub penetration: f64,
    /// Tangential (friction) force on the outline `[f_r, f_z]` (N).
    pub tangential: [f64; 2],
}

/// Everything of an [`RzPenaltyCoupling`] that changes during a run, for a checkpoint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RzCouplingState {
    /// State of each coupling point.
    pub points: Vec<RzPointState>,
    /// Energies accumulated so far.
    pub energies: CouplingEnergies,
    /// Grid nodes of the last computed step.
    pub grid_nodes: usize,
}

/// One coupling point as a thermal solver sees it ([`RzPenaltyCoupling::points`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RzPointView {
    /// Index of its segment in the outline.
    pub segment: usize,
    /// Linear weights `(1 − s, s)` of the segment's two nodes at the point.
    pub weights: [f64; 2],
    /// Position `[r, z]` (m) at the last step.
    pub position: [f64; 2],
    /// Surface of revolution it stands for, `2π r L / n_p` (m²); zero when not in contact.
    pub area: f64,
    /// Whether it was in contact at the last step.
    pub active: bool,
    /// Friction heat it generated since the heat window opened (J).
    pub friction_heat: f64,
}

/// Per-point result of one step, scattered afterwards in a fixed order.
#[derive(Clone, Copy, Debug, Default)]
struct RzPointOutput {
    force: [f64; 2],
    nodes: [usize; 4],
    weights: [f64; 4],
    active: bool,
    work: f64,
    friction: f64,
    stored: f64,
    normal: f64,
    position: [f64; 2],
    area: f64,
    stiffness: f64,
}

#[inline]
fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

#[inline]
fn axpy(a: f64, x: [f64; 2], y: [f64; 2]) -> [f64; 2] {
    [a * x[0] + y[0], a * x[1] + y[1]]
}

/// The outline `segments` oriented as the coupling needs them (the body on the left from `a`
/// to `b`, the outward normal `(Δz, −Δr)/L`): every segment reversed when the signed area
/// `½ Σ (r_a z_b − r_b z_a)` of the outline is negative. For an outline that runs from the axis
/// back to the axis (a particle's or a rod's section) the closing piece along the axis adds no
/// area, so the sign is that of the section; the segments must follow each other consistently.
pub fn orient_outline(
    positions: &[[f64; 2]],
    segments: &[[usize; 2]],
) -> Result<Vec<[usize; 2]>, CouplingError> {
    let mut twice_area = 0.0;
    for (f, q) in segments.iter().enumerate() {
        if let Some(&node) = q.iter().find(|&&n| n >= positions.len()) {
            return Err(CouplingError::FacetNode {
                facet: f,
                node,
                nodes: positions.len(),
            });
        }
        let (a, b) = (positions[q[0]], positions[q[1]]);
        twice_area += a[0] * b[1] - b[0] * a[1];
    }
    Ok(if twice_area < 0.0 {
        segments.iter().map(|&[a, b]| [b, a]).collect()
    } else {
        segments.to_vec()
    })
}

/// The penalty coupling between one Lagrangian outline and the Eulerian material of an r–z grid.
#[derive(Clone, Debug)]
pub struct RzPenaltyCoupling {
    settings: CouplingSettings,
    segments: Vec<[usize; 2]>,
    /// Segment of each point.
    point_segment: Vec<usize>,
    /// Parameter `s` of each point along its segment.
    point_param: Vec<f64>,
    state: Vec<RzPointState>,
    output: Vec<RzPointOutput>,
    energies: CouplingEnergies,
    /// The friction heat of the open window and the springs' stiffness per node.
    tally: Tally,
    grid_nodes: usize,
}

impl RzPenaltyCoupling {
    /// Coupling points on the outline `segments` of a body with `node_count` nodes; the
    /// settings obey the ranges of [`PenaltyCoupling::new`], `points_per_edge` is the number
    /// of points per segment.
    pub fn new(
        segments: &[[usize; 2]],
        node_count: usize,
        settings: CouplingSettings,
    ) -> Result<RzPenaltyCoupling, CouplingError> {
        // The same settings, checked by the same rules as the 3D coupling.
        PenaltyCoupling::new(&[], node_count, settings)?;
        for (f, q) in segments.iter().enumerate() {
            if let Some(&node) = q.iter().find(|&&n| n >= node_count) {
                return Err(CouplingError::FacetNode {
                    facet: f,
                    node,
                    nodes: node_count,
                });
            }
        }
        let n = settings.points_per_edge;
        let count = segments.len() * n;
        let mut point_segment = Vec::with_capacity(count);
        let mut point_param = Vec::with_capacity(count);
        for f in 0..segments.len() {
            for a in 0..n {
                point_segment.push(f);
                point_param.push((a as f64 + 0.5) / n as f64);
            }
        }
        Ok(RzPenaltyCoupling {
            settings,
            segments: segments.to_vec(),
            point_segment,
            point_param,
            state: vec![RzPointState::default(); count],
            output: vec![RzPointOutput::default(); count],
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

    /// Energies accumulated so far (J, the whole body of revolution).
    pub fn energies(&self) -> CouplingEnergies {
        self.energies
    }

    /// Penetration of every point (m); zero where not in contact.
    pub fn penetrations(&self) -> impl Iterator<Item = f64> + '_ {
        self.state.iter().map(|s| s.penetration)
    }

    /// Every coupling point after the last [`RzPenaltyCoupling::compute`], for a thermal
    /// solver that exchanges heat across the contact.
    pub fn points(&self) -> impl Iterator<Item = RzPointView> + '_ {
        self.output
            .iter()
            .zip(&self.point_segment)
            .zip(&self.point_param)
            .zip(&self.tally.window_heat)
            .map(|(((o, &f), &s), &q)| RzPointView {
                segment: f,
                weights: [1.0 - s, s],
                position: o.position,
                area: if o.active { o.area } else { 0.0 },
                active: o.active,
                friction_heat: q,
            })
    }

    /// A snapshot of the state that changes during a run.
    pub fn state(&self) -> RzCouplingState {
        RzCouplingState {
            points: self.state.clone(),
            energies: self.energies,
            grid_nodes: self.grid_nodes,
        }
    }

    /// Pour a snapshot back into a coupling built on the same outline and settings.
    pub fn restore(&mut self, s: RzCouplingState) -> Result<(), CouplingError> {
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

    /// One coupling step of length `dt`: [`RzPenaltyCoupling::compute`] then
    /// [`RzPenaltyCoupling::scatter`].
    pub fn apply(
        &mut self,
        lag: &RzLagrangeSide<'_>,
        eul: &RzEulerSide<'_>,
        dt: f64,
        lagrange_forces: &mut [[f64; 2]],
        euler_forces: &mut [[f64; 2]],
    ) -> Result<CouplingStep, CouplingError> {
        let step = self.compute(lag, eul, dt)?;
        self.scatter(lagrange_forces, euler_forces)?;
        Ok(step)
    }

    /// Update every coupling point over a step of length `dt` and compute its force;
    /// accumulates the energies; the friction heat of the points is this step's.
    pub fn compute(
        &mut self,
        lag: &RzLagrangeSide<'_>,
        eul: &RzEulerSide<'_>,
        dt: f64,
    ) -> Result<CouplingStep, CouplingError> {
        self.compute_in(lag, eul, dt, Window::New)
    }

    /// [`RzPenaltyCoupling::compute`], adding the friction heat to the open window when
    /// `window` is [`Window::Continue`]. The stable steps of the result are those of
    /// [`CouplingStep`]: `√(m/k)` at the least node of each side under the springs it carries.
    pub fn compute_in(
        &mut self,
        lag: &RzLagrangeSide<'_>,
        eul: &RzEulerSide<'_>,
        dt: f64,
        window: Window,
    ) -> Result<CouplingStep, CouplingError> {
        let nn = lag.positions.len();
        check_len("lagrange velocities", lag.velocities.len(), nn)?;
        check_len("lagrange masses", lag.masses.len(), nn)?;
        check_len("lagrange segments", lag.segments.len(), self.segments.len())?;
        if let Some((f, &node)) = lag
            .segments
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
        let segments = &self.segments;
        self.state
            .par_iter_mut()
            .zip(self.output.par_iter_mut())
            .zip(
                self.point_segment
                    .par_iter()
                    .zip(self.point_param.par_iter()),
            )
            .for_each(|((st, out), (&f, &s))| {
                *out = rz_point_step(st, lag, eul, &segments[f], s, n, dt, &settings);
            });

        let shares = self
            .output
            .iter()
            .enumerate()
            .map(|(p, out)| PointShare::<2, 4> {
                work: out.work,
                friction: out.friction,
                stored: out.stored,
                normal: out.normal,
                stiffness: out.stiffness,
                contact: out.active.then(|| {
                    let q = &self.segments[self.point_segment[p]];
                    let s = self.point_param[p];
                    ContactShare {
                        finite: out.force.iter().all(|v| v.is_finite()),
                        surface: [(q[0], 1.0 - s), (q[1], s)],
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
                facet: self.point_segment[p],
            })?;
        Ok(step)
    }

    /// Add the forces of the last compute to the outline nodes and their opposites to the
    /// grid nodes, in a fixed order (the result does not depend on the thread count).
    pub fn scatter(
        &self,
        lagrange_forces: &mut [[f64; 2]],
        euler_forces: &mut [[f64; 2]],
    ) -> Result<(), CouplingError> {
        self.scatter_lagrange(lagrange_forces)?;
        self.scatter_euler(euler_forces, 1.0)
    }

    /// Add the forces of the last compute to the outline nodes, `(1 − s, s)` to a segment's
    /// two nodes, in a fixed order.
    pub fn scatter_lagrange(&self, lagrange_forces: &mut [[f64; 2]]) -> Result<(), CouplingError> {
        let max_node = self
            .segments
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
            let s = self.point_param[p];
            let q = &self.segments[self.point_segment[p]];
            for (node, w) in [(q[0], 1.0 - s), (q[1], s)] {
                let fl = &mut lagrange_forces[node];
                fl[0] += w * out.force[0];
                fl[1] += w * out.force[1];
            }
        }
        Ok(())
    }

    /// Add the opposites of the forces of the last compute, scaled by `weight` (the ratio of
    /// the two sides' velocity-update intervals when the Lagrangian side subcycles, as in
    /// [`PenaltyCoupling::scatter_euler`]), to the grid nodes, in a fixed order.
    pub fn scatter_euler(
        &self,
        euler_forces: &mut [[f64; 2]],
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
            let f = [weight * out.force[0], weight * out.force[1]];
            for c in 0..4 {
                let fe = &mut euler_forces[out.nodes[c]];
                fe[0] -= out.weights[c] * f[0];
                fe[1] -= out.weights[c] * f[1];
            }
        }
        Ok(())
    }
}

/// The coupling at one point of the outline: geometry, contact test, normal and friction forces.
#[allow(clippy::too_many_arguments)]
#[inline]
fn rz_point_step(
    st: &mut RzPointState,
    lag: &RzLagrangeSide<'_>,
    eul: &RzEulerSide<'_>,
    q: &[usize; 2],
    s: f64,
    n: f64,
    dt: f64,
    settings: &CouplingSettings,
) -> RzPointOutput {
    let (xa, xb) = (lag.positions[q[0]], lag.positions[q[1]]);
    let (va, vb) = (lag.velocities[q[0]], lag.velocities[q[1]]);
    let pos = axpy(s, xb, axpy(1.0 - s, xa, [0.0; 2]));
    let vs = axpy(s, vb, axpy(1.0 - s, va, [0.0; 2]));
    let mut out = RzPointOutput {
        position: pos,
        ..RzPointOutput::default()
    };
    let release = |st: &mut RzPointState| *st = RzPointState::default();
    let Some(loc) = RzCellLocation::find(eul.grid, pos) else {
        release(st);
        return out;
    };
    let (phi, grad) = interpolate_rz_cells(eul.grid, pos, |c| eul.material_fraction[c]);
    if phi < settings.activation_fraction {
        release(st);
        return out;
    }
    let tangent = [xb[0] - xa[0], xb[1] - xa[1]];
    let length = dot(tangent, tangent).sqrt();
    let area = 2.0 * std::f64::consts::PI * pos[0] * length / n;
    if !(length > 0.0 && length.is_finite() && area > 0.0) {
        release(st);
        return out;
    }
    let normal = [tangent[1] / length, -tangent[0] / length];
    out.area = area;
    let (nodes, mut weights) = loc.node_weights(eul.grid);
    let mut total = 0.0;
    for c in 0..4 {
        weights[c] *= eul.masses[nodes[c]];
        total += weights[c];
    }
    if total.is_nan() || total <= 0.0 {
        release(st);
        return out;
    }
    let mut vf = [0.0; 2];
    for c in 0..4 {
        weights[c] /= total;
        vf = axpy(weights[c], eul.velocities[nodes[c]], vf);
    }
    let rel = [vs[0] - vf[0], vs[1] - vf[1]];
    let vn = dot(rel, normal);
    let d_old = st.penetration;
    let d_free = (d_old + vn * dt).max(0.0);
    st.penetration = d_free.min(surface_depth(phi, [grad[0], grad[1], 0.0]));
    let bulk = interpolate_rz_cells(eul.grid, pos, |c| eul.weighted_bulk_modulus[c]).0 / phi;
    let [i, k] = loc.cell;
    let h = eul.grid.cell_area(i, k).sqrt();
    let stiffness = settings.stiffness_factor * bulk.max(0.0) * area / h;
    let fn_mag = stiffness * st.penetration;
    let vt = axpy(-vn, normal, rel);
    let old = axpy(-dot(st.tangential, normal), normal, st.tangential);
    let trial = axpy(-stiffness * dt, vt, old);
    let trial_mag = dot(trial, trial).sqrt();
    let coulomb = settings.friction * fn_mag;
    let limit = if settings.shear_limit_factor > 0.0 && coulomb > 0.0 {
        let tau = interpolate_rz_cells(eul.grid, pos, eul.shear_strength.0).0 / phi;
        coulomb.min(settings.shear_limit_factor * tau.max(0.0) * area)
    } else {
        coulomb
    };
    let (ft, slip) = if trial_mag > limit && trial_mag > 0.0 {
        let r = limit / trial_mag;
        (
            [trial[0] * r, trial[1] * r],
            (trial_mag - limit) / stiffness.max(f64::MIN_POSITIVE),
        )
    } else {
        (trial, 0.0)
    };
    st.tangential = ft;
    out.force = axpy(-fn_mag, normal, ft);
    out.nodes = nodes;
    out.weights = weights;
    out.active = fn_mag > 0.0 || dot(ft, ft) > 0.0;
    out.normal = fn_mag;
    out.stiffness = stiffness;
    let normal_work = 0.5 * stiffness * (d_free * d_free - d_old * d_old);
    let tangential_work = -0.5 * dot([old[0] + ft[0], old[1] + ft[1]], vt) * dt;
    out.work = normal_work + tangential_work;
    out.friction = limit * slip;
    out.stored = if stiffness > 0.0 {
        0.5 * (fn_mag * st.penetration + dot(ft, ft) / stiffness)
    } else {
        0.0
    };
    out
}

#[cfg(test)]
mod tests;
