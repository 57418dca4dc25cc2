//! A Lagrangian body: nodal and element arrays and the explicit central-difference step.
//!
//! # The integrator's contract
//!
//! Central differences with velocities at half steps (Benson 1992, §3.1). Between
//! steps the body holds `x^n`, `v^{n−½}`, and element state at `t^{n−1}`;
//! [`Solid::last_dt`] is `Δt^{n−½} = t^n − t^{n−1}` (0 before the first step).
//!
//! 1. [`Solid::compute_forces`] advances every element's stress to `t^n` using
//!    `v^{n−½}` over `Δt^{n−½}`, writes the internal forces `f^n`, and returns the
//!    stable step estimate at `x^n` (without any Courant factor).
//! 2. A coupling may now read the state and add forces to
//!    [`Solid::external_forces_mut`].
//! 3. [`Solid::advance`]`(dt)` takes `dt = Δt^{n+½} = t^{n+1} − t^n` (the caller applies
//!    its Courant factor to the estimate) and sets
//!    `v^{n+½} = v^{n−½} + ½(Δt^{n−½} + Δt^{n+½}) (f_ext − f_int)/m`, applies the
//!    symmetry planes, prescribed velocities and the rigid wall, then
//!    `x^{n+1} = x^n + Δt^{n+½} v^{n+½}`, and zeroes the external forces.
//!
//! [`Solid::step`] does both. Results do not depend on the number of threads: elements
//! write their forces to their own buffer and each node gathers them in a fixed order.

use coldspray_material::{Material, SymTensor};
use coldspray_mesh::HexMesh;
use coldspray_mesh::vec3::dot;
use rayon::prelude::*;

use coldspray_simd::dispatch;

use crate::element::{Context, ElementEnergy, YieldCache};
use crate::element_lanes::{self, Batch, Estimate, LANES};
use crate::energy::Energies;
use crate::error::LagrangeError;
use crate::hex8::gradient;
use crate::node_update::{self, Nodes};
use crate::rigid_wall::RigidWall;
use crate::settings::SolverSettings;
use crate::stress_rate::{IDENTITY, Mat3};

mod state;

pub use state::SolidState;

/// A coordinate axis, for symmetry planes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

impl Axis {
    /// Index 0, 1 or 2.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// The stable step of a body: the smallest element estimate and where it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepEstimate {
    /// `min_e L_e / (Q_e + sqrt(Q_e² + c_e²))` (s), no Courant factor applied.
    pub dt: f64,
    /// The element that sets it.
    pub element: usize,
}

/// Bit of [`Solid`]'s per-node constraint mask for a prescribed velocity.
const PRESCRIBED: u8 = node_update::prescribed::<3>();

/// Element loops are split into pieces of at least this many elements.
const MIN_CHUNK: usize = 256;

/// An explicit Lagrangian body of 8-node hexahedra of one material.
#[derive(Debug, Clone)]
pub struct Solid {
    material: Material,
    settings: SolverSettings,
    /// `G` (Pa).
    shear_modulus: f64,
    /// `K + 4G/3` at the reference state (Pa).
    dilatational_modulus: f64,

    // Nodes.
    /// Reference (initial) positions `X` (m).
    reference_positions: Vec<[f64; 3]>,
    /// Current positions `x^n` (m).
    positions: Vec<[f64; 3]>,
    /// Half-step velocities `v^{n−½}` (m/s).
    velocities: Vec<[f64; 3]>,
    /// Lumped masses `Σ_e ρ0 V0_e / 8` (kg).
    masses: Vec<f64>,
    /// `1/m`, 0 for a node that no element touches (1/kg).
    inverse_masses: Vec<f64>,
    /// Internal forces `f^n` gathered from the elements (N).
    internal_forces: Vec<[f64; 3]>,
    /// External forces added by a coupling for the coming advance (N).
    external_forces: Vec<[f64; 3]>,
    /// Constraint bits: 1, 2, 4 = velocity component x, y, z held at 0; 8 = prescribed.
    constraints: Vec<u8>,
    /// Prescribed velocities where bit 8 is set (m/s).
    prescribed: Vec<[f64; 3]>,
    /// Cumulative work of the external forces and prescribed velocities per node (J).
    node_external_work: Vec<f64>,
    /// Cumulative work of the wall per node (J).
    node_wall_work: Vec<f64>,
    /// Cumulative normal wall impulse per node (N·s).
    node_wall_impulse: Vec<f64>,
    /// Node → (element · 8 + local node) adjacency, CSR offsets and entries.
    adjacency_offsets: Vec<usize>,
    adjacency: Vec<u32>,

    // Elements.
    connectivity: Vec<[usize; 8]>,
    /// Reference volumes `V0` (m³).
    reference_volumes: Vec<f64>,
    /// Current volumes `V^n` (m³).
    volumes: Vec<f64>,
    /// Cauchy stress `s − p I` without bulk viscosity (Pa).
    stress: Vec<SymTensor>,
    /// Equivalent plastic strain (–).
    eqps: Vec<f64>,
    /// Temperature (K).
    temperatures: Vec<f64>,
    /// Cumulative element energies (J).
    energies: Vec<ElementEnergy>,
    /// Hourglass generalised forces `Q_αi` of the stiffness form (N).
    hourglass: Vec<[[f64; 3]; 4]>,
    /// Rotation of the polar decomposition (Green–Naghdi rate only).
    rotations: Vec<Mat3>,
    /// Lower bound of the yield stress for the elastic shortcut.
    yield_cache: Vec<YieldCache>,
    /// Internal forces of each element on its eight nodes (N).
    element_forces: Vec<[[f64; 3]; 8]>,
    /// Whether the force pass runs [`LANES`] elements at a time (the same bits as one at a
    /// time; `false` for the tests that compare them).
    pub(crate) vector_kernels: bool,
    /// Stable step of each element at the last force pass (s).
    element_dt: Vec<f64>,

    // Boundaries and bookkeeping.
    wall: Option<RigidWall>,
    boundary_quads: Vec<[usize; 4]>,
    surface_quads: Vec<[usize; 4]>,
    time: f64,
    cycle: u64,
    last_dt: f64,
    initial_energy: Option<f64>,
    estimate: Option<StepEstimate>,
}

impl Solid {
    /// A body at rest at the material's reference temperature, from a mesh.
    pub fn new(
        mesh: &HexMesh,
        material: Material,
        settings: SolverSettings,
    ) -> Result<Solid, LagrangeError> {
        settings.validate()?;
        check_material(&material)?;
        if mesh.elements.is_empty() {
            return Err(LagrangeError::EmptyMesh);
        }
        let nn = mesh.nodes.len();
        let ne = mesh.elements.len();
        let mut volumes = Vec::with_capacity(ne);
        for (e, conn) in mesh.elements.iter().enumerate() {
            for &n in conn {
                if n >= nn {
                    return Err(LagrangeError::NodeOutOfRange { node: n, count: nn });
                }
            }
            let (_, v) = gradient(&conn.map(|n| mesh.nodes[n]));
            if !(v > 0.0) {
                return Err(LagrangeError::InvertedElement {
                    element: e,
                    volume: v,
                });
            }
            volumes.push(v);
        }
        let mut masses = vec![0.0; nn];
        let mut counts = vec![0usize; nn + 1];
        for (e, conn) in mesh.elements.iter().enumerate() {
            for &n in conn {
                masses[n] += material.density * volumes[e] / 8.0;
                counts[n + 1] += 1;
            }
        }
        for n in 0..nn {
            counts[n + 1] += counts[n];
        }
        let mut fill = counts.clone();
        let mut adjacency = vec![0u32; counts[nn]];
        for (e, conn) in mesh.elements.iter().enumerate() {
            for (l, &n) in conn.iter().enumerate() {
                adjacency[fill[n]] = (e * 8 + l) as u32;
                fill[n] += 1;
            }
        }
        let g = material.shear_modulus();
        let dilatational = material.bulk_modulus() + 4.0 / 3.0 * g;
        let t0 = material.reference_temperature();
        let boundary_quads = mesh.boundary_quads();
        Ok(Solid {
            shear_modulus: g,
            dilatational_modulus: dilatational,
            reference_positions: mesh.nodes.clone(),
            positions: mesh.nodes.clone(),
            velocities: vec![[0.0; 3]; nn],
            inverse_masses: masses
                .iter()
                .map(|&m| if m > 0.0 { 1.0 / m } else { 0.0 })
                .collect(),
            masses,
            internal_forces: vec![[0.0; 3]; nn],
            external_forces: vec![[0.0; 3]; nn],
            constraints: vec![0; nn],
            prescribed: vec![[0.0; 3]; nn],
            node_external_work: vec![0.0; nn],
            node_wall_work: vec![0.0; nn],
            node_wall_impulse: vec![0.0; nn],
            adjacency_offsets: counts,
            adjacency,
            connectivity: mesh.elements.clone(),
            reference_volumes: volumes.clone(),
            volumes,
            stress: vec![SymTensor::ZERO; ne],
            eqps: vec![0.0; ne],
            temperatures: vec![t0; ne],
            energies: vec![ElementEnergy::default(); ne],
            hourglass: vec![[[0.0; 3]; 4]; ne],
            rotations: vec![IDENTITY; ne],
            yield_cache: vec![YieldCache::default(); ne],
            element_forces: vec![[[0.0; 3]; 8]; ne],
            vector_kernels: true,
            element_dt: vec![0.0; ne],
            wall: None,
            surface_quads: boundary_quads.clone(),
            boundary_quads,
            material,
            settings,
            time: 0.0,
            cycle: 0,
            last_dt: 0.0,
            initial_energy: None,
            estimate: None,
        })
    }

    /// Give every node the velocity `v` (m/s).
    pub fn set_velocity(&mut self, v: [f64; 3]) {
        self.velocities.iter_mut().for_each(|x| *x = v);
        self.apply_constraints_to_velocities();
    }

    /// Give every element the temperature `t` (K).
    pub fn set_temperature(&mut self, t: f64) {
        self.temperatures.iter_mut().for_each(|x| *x = t);
    }

    /// Hold the velocity component normal to the plane `axis = const` at zero on `nodes`
    /// (a symmetry plane). Faces lying wholly on such planes leave [`Solid::surface_quads`].
    pub fn add_symmetry_plane(&mut self, axis: Axis, nodes: &[usize]) -> Result<(), LagrangeError> {
        self.check_nodes(nodes)?;
        let bit = 1u8 << axis.index();
        for &n in nodes {
            self.constraints[n] |= bit;
        }
        self.apply_constraints_to_velocities();
        let c = &self.constraints;
        self.surface_quads = self
            .boundary_quads
            .iter()
            .filter(|q| (c[q[0]] & c[q[1]] & c[q[2]] & c[q[3]] & 7) == 0)
            .copied()
            .collect();
        Ok(())
    }

    /// Prescribe the velocity `v` (m/s) of `nodes` for all later steps.
    pub fn prescribe_velocity(
        &mut self,
        nodes: &[usize],
        v: [f64; 3],
    ) -> Result<(), LagrangeError> {
        self.check_nodes(nodes)?;
        for &n in nodes {
            self.constraints[n] |= PRESCRIBED;
            self.prescribed[n] = v;
            self.velocities[n] = v;
        }
        Ok(())
    }

    /// Put a rigid wall in (or take it out with `None`).
    pub fn set_rigid_wall(&mut self, wall: Option<RigidWall>) {
        self.wall = wall;
    }

    fn check_nodes(&self, nodes: &[usize]) -> Result<(), LagrangeError> {
        let count = self.positions.len();
        match nodes.iter().find(|&&n| n >= count) {
            Some(&node) => Err(LagrangeError::NodeOutOfRange { node, count }),
            None => Ok(()),
        }
    }

    fn apply_constraints_to_velocities(&mut self) {
        for (n, v) in self.velocities.iter_mut().enumerate() {
            let c = self.constraints[n];
            if c & PRESCRIBED != 0 {
                *v = self.prescribed[n];
            }
            for (d, vd) in v.iter_mut().enumerate() {
                if c & (1 << d) != 0 {
                    *vd = 0.0;
                }
            }
        }
    }

    /// Advance the stress of every element to `t^n` and compute the internal forces `f^n`;
    /// returns the stable step at `x^n`. Calling it again before [`Solid::advance`] returns
    /// the same estimate without changing anything.
    ///
    /// On an error the body is left part-way through the pass and must not be stepped on.
    pub fn compute_forces(&mut self) -> Result<StepEstimate, LagrangeError> {
        if let Some(e) = self.estimate {
            return Ok(e);
        }
        let ctx = Context {
            material: &self.material,
            settings: &self.settings,
            shear_modulus: self.shear_modulus,
            dilatational_modulus: self.dilatational_modulus,
            positions: &self.positions,
            velocities: &self.velocities,
            reference: &self.reference_positions,
            dt: self.last_dt,
        };
        const BATCH: usize = 16 * LANES;
        let lanes = self.vector_kernels;
        let result = (
            self.stress.par_chunks_mut(BATCH),
            self.eqps.par_chunks_mut(BATCH),
            self.temperatures.par_chunks_mut(BATCH),
            self.energies.par_chunks_mut(BATCH),
            self.volumes.par_chunks_mut(BATCH),
            self.hourglass.par_chunks_mut(BATCH),
            self.rotations.par_chunks_mut(BATCH),
            self.yield_cache.par_chunks_mut(BATCH),
            self.element_forces.par_chunks_mut(BATCH),
            self.element_dt.par_chunks_mut(BATCH),
            self.connectivity.par_chunks(BATCH),
            self.reference_volumes.par_chunks(BATCH),
        )
            .into_par_iter()
            .with_min_len(MIN_CHUNK / BATCH)
            .enumerate()
            .map(
                |(
                    ch,
                    (
                        stress,
                        eqps,
                        temperature,
                        energy,
                        volume,
                        hourglass,
                        rotation,
                        yield_cache,
                        forces,
                        dt_e,
                        conn,
                        v0,
                    ),
                )| {
                    dispatch(
                        #[inline(always)]
                        || {
                            let mut out: Estimate = Ok((f64::INFINITY, usize::MAX));
                            let width = if lanes { LANES } else { 1 };
                            let mut at = 0;
                            while at < conn.len() {
                                let to = (at + width).min(conn.len());
                                let batch = Batch {
                                    stress: &mut stress[at..to],
                                    eqps: &mut eqps[at..to],
                                    temperature: &mut temperature[at..to],
                                    energy: &mut energy[at..to],
                                    volume: &mut volume[at..to],
                                    hourglass: &mut hourglass[at..to],
                                    rotation: &mut rotation[at..to],
                                    yield_cache: &mut yield_cache[at..to],
                                    forces: &mut forces[at..to],
                                    dt: &mut dt_e[at..to],
                                    connectivity: &conn[at..to],
                                    reference_volume: &v0[at..to],
                                };
                                let first = ch * BATCH + at;
                                let e = if lanes {
                                    element_lanes::update(&ctx, first, batch)
                                } else {
                                    element_lanes::scalar_update(&ctx, first, batch)
                                };
                                out = combine(out, e);
                                at = to;
                            }
                            out
                        },
                    )
                },
            )
            .reduce(|| Ok((f64::INFINITY, usize::MAX)), combine)
            .map(|(dt, element)| StepEstimate { dt, element });
        let estimate = result?;
        let forces = &self.element_forces;
        let offsets = &self.adjacency_offsets;
        let adjacency = &self.adjacency;
        self.internal_forces
            .par_iter_mut()
            .with_min_len(MIN_CHUNK)
            .enumerate()
            .for_each(|(n, f)| {
                let mut s = [0.0; 3];
                for &entry in &adjacency[offsets[n]..offsets[n + 1]] {
                    let fe = forces[(entry >> 3) as usize][(entry & 7) as usize];
                    s[0] += fe[0];
                    s[1] += fe[1];
                    s[2] += fe[2];
                }
                *f = s;
            });
        if self.initial_energy.is_none() {
            let e = self.energy_terms();
            self.initial_energy = Some(e.total());
        }
        self.estimate = Some(estimate);
        Ok(estimate)
    }

    /// Repeat the force pass even if one was done since the last advance: the element state
    /// is advanced again over the same `Δt^{n−½}`. For benchmarks of the element loop, and
    /// for a caller that has restored the element state.
    pub fn recompute_forces(&mut self) -> Result<StepEstimate, LagrangeError> {
        self.estimate = None;
        self.compute_forces()
    }

    /// Advance the nodes by `dt = Δt^{n+½}` (s): velocities, constraints, positions (see the
    /// module documentation). Computes the forces first if [`Solid::compute_forces`] was
    /// not called since the last advance. Zeroes the external forces.
    pub fn advance(&mut self, dt: f64) -> Result<(), LagrangeError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(LagrangeError::InvalidTimeStep { dt });
        }
        self.compute_forces()?;
        let dtv = 0.5 * (self.last_dt + dt);
        let nodes = Nodes {
            positions: &mut self.positions,
            velocities: &mut self.velocities,
            internal_forces: &self.internal_forces,
            external_forces: &mut self.external_forces,
            inverse_masses: &self.inverse_masses,
            masses: &self.masses,
            constraints: &self.constraints,
            prescribed: &self.prescribed,
            external_work: &mut self.node_external_work,
            wall_work: &mut self.node_wall_work,
            wall_impulse: &mut self.node_wall_impulse,
        };
        node_update::advance(nodes, dt, dtv, self.wall.as_ref());
        self.time += dt;
        self.last_dt = dt;
        self.cycle += 1;
        self.estimate = None;
        Ok(())
    }

    /// [`Solid::compute_forces`] then [`Solid::advance`]`(dt)`; returns the estimate of the
    /// force pass (at the start of the step).
    pub fn step(&mut self, dt: f64) -> Result<StepEstimate, LagrangeError> {
        let e = self.compute_forces()?;
        self.advance(dt)?;
        Ok(e)
    }

    fn energy_terms(&self) -> Energies {
        let mut e = Energies::default();
        for (m, v) in self.masses.iter().zip(&self.velocities) {
            e.kinetic += 0.5 * m * dot(*v, *v);
        }
        for en in &self.energies {
            e.internal += en.internal;
            e.plastic_work += en.plastic;
            e.hourglass += en.hourglass;
            e.bulk_viscosity += en.bulk_viscosity;
        }
        e.wall_work = self.node_wall_work.iter().sum();
        e.external_work = self.node_external_work.iter().sum();
        e
    }

    /// The energy account now (sums in a fixed order; O(nodes + elements)).
    pub fn energies(&self) -> Energies {
        let mut e = self.energy_terms();
        e.initial = self.initial_energy.unwrap_or_else(|| e.total());
        e.with_error()
    }

    /// Total normal impulse the wall has given the body (N·s).
    pub fn wall_impulse(&self) -> f64 {
        self.node_wall_impulse.iter().sum()
    }

    /// Simulated time `t^n` (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Number of completed steps.
    pub fn cycle(&self) -> u64 {
        self.cycle
    }

    /// The last step taken, `Δt^{n−½}` (s; 0 before the first).
    pub fn last_dt(&self) -> f64 {
        self.last_dt
    }

    /// The material.
    pub fn material(&self) -> &Material {
        &self.material
    }

    /// The settings.
    pub fn settings(&self) -> &SolverSettings {
        &self.settings
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of elements.
    pub fn element_count(&self) -> usize {
        self.connectivity.len()
    }

    /// Element connectivity (VTK hexahedron order).
    pub fn connectivity(&self) -> &[[usize; 8]] {
        &self.connectivity
    }

    /// Reference positions `X` (m).
    pub fn reference_positions(&self) -> &[[f64; 3]] {
        &self.reference_positions
    }

    /// Current positions `x^n` (m).
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }

    /// Half-step velocities `v^{n−½}` (m/s).
    pub fn velocities(&self) -> &[[f64; 3]] {
        &self.velocities
    }

    /// Mutable half-step velocities (m/s), for couplings that impose velocities.
    pub fn velocities_mut(&mut self) -> &mut [[f64; 3]] {
        &mut self.velocities
    }

    /// Lumped nodal masses (kg).
    pub fn masses(&self) -> &[f64] {
        &self.masses
    }

    /// Internal forces `f^n` of the last force pass (N).
    pub fn internal_forces(&self) -> &[[f64; 3]] {
        &self.internal_forces
    }

    /// External nodal forces for the coming [`Solid::advance`] (N); zeroed by it.
    pub fn external_forces_mut(&mut self) -> &mut [[f64; 3]] {
        &mut self.external_forces
    }

    /// Element Cauchy stresses without bulk viscosity (Pa).
    pub fn element_stress(&self) -> &[SymTensor] {
        &self.stress
    }

    /// Element equivalent plastic strains (–).
    pub fn element_eqps(&self) -> &[f64] {
        &self.eqps
    }

    /// Element temperatures (K).
    pub fn element_temperatures(&self) -> &[f64] {
        &self.temperatures
    }

    /// Mutable element temperatures (K), for a conduction solver.
    pub fn temperatures_mut(&mut self) -> &mut [f64] {
        &mut self.temperatures
    }

    /// Current element volumes (m³).
    pub fn element_volumes(&self) -> &[f64] {
        &self.volumes
    }

    /// Reference element volumes (m³).
    pub fn reference_volumes(&self) -> &[f64] {
        &self.reference_volumes
    }

    /// Element stable steps of the last force pass (s).
    pub fn element_stable_steps(&self) -> &[f64] {
        &self.element_dt
    }

    /// Von Mises stress of each element into `out` (Pa).
    pub fn von_mises_into(&self, out: &mut [f64]) {
        for (o, s) in out.iter_mut().zip(&self.stress) {
            *o = s.von_mises();
        }
    }

    /// Von Mises stress of each element (Pa).
    pub fn von_mises(&self) -> Vec<f64> {
        let mut v = vec![0.0; self.stress.len()];
        self.von_mises_into(&mut v);
        v
    }

    /// Pressure `−tr σ / 3` of each element (Pa, positive in compression).
    pub fn pressures(&self) -> Vec<f64> {
        self.stress.iter().map(|s| -s.trace() / 3.0).collect()
    }

    /// Outer surface: boundary quads (outward normals) not lying on a symmetry plane.
    pub fn surface_quads(&self) -> &[[usize; 4]] {
        &self.surface_quads
    }

    /// Bytes held by the body's arrays (approximate, for memory estimates).
    pub fn memory_bytes(&self) -> usize {
        let nn = self.positions.len();
        let ne = self.connectivity.len();
        nn * (6 * 24 + 4 * 8 + 1 + 8)
            + ne * (64 + 48 + 8 * 4 + 32 + 96 + 72 + 16 + 192 + 8 + 8)
            + self.adjacency.len() * 4
    }
}

/// The error with the lowest element index, else the smallest step (lowest index on ties).
pub(crate) fn combine(a: Estimate, b: Estimate) -> Estimate {
    match (a, b) {
        (Err(x), Err(y)) => Err(if error_element(&x) <= error_element(&y) {
            x
        } else {
            y
        }),
        (Err(x), Ok(_)) | (Ok(_), Err(x)) => Err(x),
        (Ok(p), Ok(q)) => Ok(if q < p { q } else { p }),
    }
}

fn error_element(e: &LagrangeError) -> usize {
    match e {
        LagrangeError::InvertedElement { element, .. }
        | LagrangeError::NonFinite { element, .. } => *element,
        _ => usize::MAX,
    }
}

pub(crate) fn check_material(m: &Material) -> Result<(), LagrangeError> {
    let positive = |name, value: f64| {
        if value > 0.0 && value.is_finite() {
            Ok(())
        } else {
            Err(LagrangeError::InvalidParameter {
                name,
                value,
                range: "(0, ∞)",
            })
        }
    };
    positive("density", m.density)?;
    positive("youngs_modulus", m.youngs_modulus)?;
    positive("bulk modulus", m.bulk_modulus())?;
    if !(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5) {
        return Err(LagrangeError::InvalidParameter {
            name: "poisson_ratio",
            value: m.poisson_ratio,
            range: "(-1, 0.5)",
        });
    }
    if !(0.0..=1.0).contains(&m.inelastic_heat_fraction) {
        return Err(LagrangeError::InvalidParameter {
            name: "inelastic_heat_fraction",
            value: m.inelastic_heat_fraction,
            range: "[0, 1]",
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests;
