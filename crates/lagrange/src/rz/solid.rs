//! An axisymmetric Lagrangian body: 4-node ring elements in the r–z plane, the counterpart
//! of [`crate::Solid`] with the same integrator contract, settings and energy account.
//!
//! # The integrator's contract
//!
//! As [`crate::Solid`]'s (Benson 1992, §3.1): [`RzSolid::compute_forces`] advances every
//! element's stress to `t^n` with `v^{n−½}` over `Δt^{n−½}`, writes the internal forces `f^n`
//! and returns the stable step at `x^n`; a coupling may then add forces to
//! [`RzSolid::external_forces_mut`]; [`RzSolid::advance`]`(dt)` sets
//! `v^{n+½} = v^{n−½} + ½(Δt^{n−½} + Δt^{n+½}) (f_ext − f_int)/m`, applies the axis, the held
//! components, the prescribed velocities and the rigid wall, then `x^{n+1} = x^n + Δt v^{n+½}`.
//!
//! Positions and velocities are `[r, z]`; masses, forces, momenta and energies are those of
//! the whole body of revolution. Each element's ring mass `ρ0 2π ∫_e r dA` is shared equally
//! by its four nodes (as the hexahedron's by its eight), so a node on the axis gets as much
//! of an element as its neighbour off the axis, never zero; this is the split of the
//! one-point forces `2π r̄ σ·b_a`, so that a uniform column keeps its nodes together (the row
//! sums `ρ0 2π ∫ N_a r dA` would give the axis nodes half the mass for the same force, and a
//! shear wave between the axis column and the next). The stable step
//! ([`crate::rz::quad4::stable_length`]) bounds the highest frequency of the element with
//! these masses, the hoop row included. Nodes on the axis (`r = 0`) keep `v_r = 0`. Results do not depend on the number of threads: elements write their forces to
//! their own buffer and each node gathers them in a fixed order.

use coldspray_material::{Material, SymTensor};
use coldspray_mesh::QuadMesh;
use coldspray_mesh::quad_mesh::quad_radial_moment;
use rayon::prelude::*;

use crate::element::{ElementEnergy, YieldCache};
use crate::energy::Energies;
use crate::error::LagrangeError;
use crate::node_update::{self, Nodes};
use crate::rigid_wall::RigidWall;
use crate::rz::element::{self, Context, Fixed, State};
use crate::rz::quad4::geometry;
use crate::settings::SolverSettings;
use crate::solid::StepEstimate;
use crate::stress_rate::{IDENTITY, Mat3};

mod state;

pub use state::RzSolidState;

/// A velocity component of the r–z plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RzComponent {
    /// Radial, `v_r`.
    Radial,
    /// Axial, `v_z`.
    Axial,
}

impl RzComponent {
    /// Index 0 (r) or 1 (z).
    pub fn index(self) -> usize {
        match self {
            RzComponent::Radial => 0,
            RzComponent::Axial => 1,
        }
    }
}

/// Bit of the per-node constraint mask for a prescribed velocity.
const PRESCRIBED: u8 = node_update::prescribed::<2>();

/// Element loops are split into pieces of at least this many elements.
const MIN_CHUNK: usize = 256;

/// An explicit axisymmetric Lagrangian body of 4-node ring elements of one material.
#[derive(Debug, Clone)]
pub struct RzSolid {
    material: Material,
    settings: SolverSettings,
    /// `G` (Pa).
    shear_modulus: f64,
    /// `K + 4G/3` at the reference state (Pa).
    dilatational_modulus: f64,

    // Nodes.
    /// Reference positions `[R, Z]` (m).
    reference_positions: Vec<[f64; 2]>,
    /// Current positions `x^n = [r, z]` (m).
    positions: Vec<[f64; 2]>,
    /// Half-step velocities `v^{n−½} = [v_r, v_z]` (m/s).
    velocities: Vec<[f64; 2]>,
    /// Lumped ring masses `Σ_e ρ0 2π ∫_e r dA / 4` (kg).
    masses: Vec<f64>,
    /// `1/m`, 0 for a node no element touches (1/kg).
    inverse_masses: Vec<f64>,
    /// Internal forces `f^n` gathered from the elements (N).
    internal_forces: Vec<[f64; 2]>,
    /// External forces added by a coupling for the coming advance (N).
    external_forces: Vec<[f64; 2]>,
    /// Constraint bits: 1, 2 = v_r, v_z held at 0; 4 = prescribed.
    constraints: Vec<u8>,
    /// Prescribed velocities where bit 4 is set (m/s).
    prescribed: Vec<[f64; 2]>,
    /// Cumulative work of the external forces and prescribed velocities per node (J).
    node_external_work: Vec<f64>,
    /// Cumulative work of the wall per node (J).
    node_wall_work: Vec<f64>,
    /// Cumulative axial wall impulse per node (N·s).
    node_wall_impulse: Vec<f64>,
    /// Node → (element · 4 + local node) adjacency, CSR offsets and entries.
    adjacency_offsets: Vec<usize>,
    adjacency: Vec<u32>,

    // Elements.
    /// Connectivity, one-point reference volume and nodal mass shares.
    fixed: Vec<Fixed>,
    /// Current one-point ring volumes `V^n = 2π r̄ A` (m³).
    volumes: Vec<f64>,
    /// Cauchy stress `[rr, θθ, zz, rθ, θz, zr]` without bulk viscosity (Pa).
    stress: Vec<SymTensor>,
    /// Equivalent plastic strain (–).
    eqps: Vec<f64>,
    /// Temperature (K).
    temperatures: Vec<f64>,
    /// Cumulative element energies (J).
    energies: Vec<ElementEnergy>,
    /// Hourglass generalised force `[Q_r, Q_z]` of the stiffness form (N).
    hourglass: Vec<[f64; 2]>,
    /// Rotation of the polar decomposition (Green–Naghdi rate only).
    rotations: Vec<Mat3>,
    /// Lower bound of the yield stress for the elastic shortcut.
    yield_cache: Vec<YieldCache>,
    /// Internal forces of each element on its four nodes (N).
    element_forces: Vec<[[f64; 2]; 4]>,
    /// Stable step of each element at the last force pass (s).
    element_dt: Vec<f64>,

    // Boundaries and bookkeeping.
    wall: Option<RigidWall>,
    outline: Vec<[usize; 2]>,
    time: f64,
    cycle: u64,
    last_dt: f64,
    initial_energy: Option<f64>,
    estimate: Option<StepEstimate>,
}

impl RzSolid {
    /// A body at rest at the material's reference temperature, from an r–z mesh. Every node
    /// must have `r ≥ 0`; the nodes on `r = 0` get `v_r = 0`.
    pub fn new(
        mesh: &QuadMesh,
        material: Material,
        settings: SolverSettings,
    ) -> Result<RzSolid, LagrangeError> {
        settings.validate()?;
        crate::solid::check_material(&material)?;
        if mesh.elements.is_empty() {
            return Err(LagrangeError::EmptyMesh);
        }
        if let Some(p) = mesh
            .nodes
            .iter()
            .find(|p| !(p[0] >= 0.0) || !p[1].is_finite())
        {
            return Err(LagrangeError::InvalidParameter {
                name: "node radius r of the r–z mesh",
                value: p[0],
                range: "[0, ∞) (the axis is r = 0), with a finite z",
            });
        }
        let nn = mesh.nodes.len();
        let ne = mesh.elements.len();
        let mut fixed = Vec::with_capacity(ne);
        let mut masses = vec![0.0; nn];
        let mut counts = vec![0usize; nn + 1];
        for (e, conn) in mesh.elements.iter().enumerate() {
            for &n in conn {
                if n >= nn {
                    return Err(LagrangeError::NodeOutOfRange { node: n, count: nn });
                }
            }
            let x = conn.map(|n| mesh.nodes[n]);
            let g = geometry(&x);
            let v = g.volume();
            if !(g.area > 0.0 && g.radius > 0.0) {
                return Err(LagrangeError::InvertedElement {
                    element: e,
                    volume: v,
                });
            }
            let ring = 2.0 * std::f64::consts::PI * quad_radial_moment(&x);
            for &n in conn {
                masses[n] += material.density * ring / 4.0;
                counts[n + 1] += 1;
            }
            fixed.push(Fixed {
                nodes: *conn,
                reference_volume: v,
                inverse_shares: [4.0; 4],
            });
        }
        for n in 0..nn {
            counts[n + 1] += counts[n];
        }
        let mut fill = counts.clone();
        let mut adjacency = vec![0u32; counts[nn]];
        for (e, conn) in mesh.elements.iter().enumerate() {
            for (l, &n) in conn.iter().enumerate() {
                adjacency[fill[n]] = (e * 4 + l) as u32;
                fill[n] += 1;
            }
        }
        let g = material.shear_modulus();
        let dilatational = material.bulk_modulus() + 4.0 / 3.0 * g;
        let t0 = material.reference_temperature();
        let constraints = mesh
            .nodes
            .iter()
            .map(|p| if p[0] == 0.0 { 1 } else { 0 })
            .collect();
        let volumes: Vec<f64> = fixed.iter().map(|f| f.reference_volume).collect();
        Ok(RzSolid {
            shear_modulus: g,
            dilatational_modulus: dilatational,
            reference_positions: mesh.nodes.clone(),
            positions: mesh.nodes.clone(),
            velocities: vec![[0.0; 2]; nn],
            inverse_masses: masses
                .iter()
                .map(|&m| if m > 0.0 { 1.0 / m } else { 0.0 })
                .collect(),
            masses,
            internal_forces: vec![[0.0; 2]; nn],
            external_forces: vec![[0.0; 2]; nn],
            constraints,
            prescribed: vec![[0.0; 2]; nn],
            node_external_work: vec![0.0; nn],
            node_wall_work: vec![0.0; nn],
            node_wall_impulse: vec![0.0; nn],
            adjacency_offsets: counts,
            adjacency,
            fixed,
            volumes,
            stress: vec![SymTensor::ZERO; ne],
            eqps: vec![0.0; ne],
            temperatures: vec![t0; ne],
            energies: vec![ElementEnergy::default(); ne],
            hourglass: vec![[0.0; 2]; ne],
            rotations: vec![IDENTITY; ne],
            yield_cache: vec![YieldCache::default(); ne],
            element_forces: vec![[[0.0; 2]; 4]; ne],
            element_dt: vec![0.0; ne],
            wall: None,
            outline: mesh.outline(),
            material,
            settings,
            time: 0.0,
            cycle: 0,
            last_dt: 0.0,
            initial_energy: None,
            estimate: None,
        })
    }

    /// Give every node the velocity `v = [v_r, v_z]` (m/s); the constraints then apply.
    pub fn set_velocity(&mut self, v: [f64; 2]) {
        self.velocities.iter_mut().for_each(|x| *x = v);
        self.apply_constraints_to_velocities();
    }

    /// Give every element the temperature `t` (K).
    pub fn set_temperature(&mut self, t: f64) {
        self.temperatures.iter_mut().for_each(|x| *x = t);
    }

    /// Hold the velocity component `component` at zero on `nodes` (a symmetry plane
    /// `z = const` for [`RzComponent::Axial`]; the axis holds `v_r` by itself).
    pub fn hold_component(
        &mut self,
        component: RzComponent,
        nodes: &[usize],
    ) -> Result<(), LagrangeError> {
        self.check_nodes(nodes)?;
        for &n in nodes {
            self.constraints[n] |= 1 << component.index();
        }
        self.apply_constraints_to_velocities();
        Ok(())
    }

    /// Prescribe the velocity `v = [v_r, v_z]` (m/s) of `nodes` for all later steps
    /// (`v_r` stays 0 on the axis).
    pub fn prescribe_velocity(
        &mut self,
        nodes: &[usize],
        v: [f64; 2],
    ) -> Result<(), LagrangeError> {
        self.check_nodes(nodes)?;
        for &n in nodes {
            self.constraints[n] |= PRESCRIBED;
            self.prescribed[n] = v;
        }
        self.apply_constraints_to_velocities();
        Ok(())
    }

    /// Put a rigid wall in (or take it out with `None`). A wall of a body of revolution is a
    /// plane `z = const`: its normal must be `[0, 0, ±1]` (the r–z point `[r, z]` is the 3D
    /// point `[r, 0, z]`).
    pub fn set_rigid_wall(&mut self, wall: Option<RigidWall>) -> Result<(), LagrangeError> {
        if let Some(w) = &wall {
            if w.normal[0] != 0.0 || w.normal[1] != 0.0 {
                return Err(LagrangeError::InvalidParameter {
                    name: "rigid wall normal, r and y components",
                    value: w.normal[0].hypot(w.normal[1]),
                    range: "0 (a wall of the r–z model is a plane z = const)",
                });
            }
        }
        self.wall = wall;
        Ok(())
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
    /// returns the stable step at `x^n`. Calling it again before [`RzSolid::advance`] returns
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
        const CHUNK: usize = 64;
        type Estimate = Result<(f64, usize), LagrangeError>;
        let estimate: Estimate = (
            self.stress.par_chunks_mut(CHUNK),
            self.eqps.par_chunks_mut(CHUNK),
            self.temperatures.par_chunks_mut(CHUNK),
            self.energies.par_chunks_mut(CHUNK),
            self.volumes.par_chunks_mut(CHUNK),
            self.hourglass.par_chunks_mut(CHUNK),
            self.rotations.par_chunks_mut(CHUNK),
            self.yield_cache.par_chunks_mut(CHUNK),
            self.element_forces.par_chunks_mut(CHUNK),
            self.element_dt.par_chunks_mut(CHUNK),
            self.fixed.par_chunks(CHUNK),
        )
            .into_par_iter()
            .with_min_len(MIN_CHUNK / CHUNK)
            .enumerate()
            .map(
                |(
                    ch,
                    (stress, eqps, temp, energy, volume, hg, rot, cache, forces, dt_e, fixed),
                )| {
                    let mut out: Estimate = Ok((f64::INFINITY, usize::MAX));
                    for k in 0..fixed.len() {
                        let e = ch * CHUNK + k;
                        let r = element::update(
                            &ctx,
                            e,
                            &fixed[k],
                            State {
                                stress: &mut stress[k],
                                eqps: &mut eqps[k],
                                temperature: &mut temp[k],
                                energy: &mut energy[k],
                                volume: &mut volume[k],
                                hourglass: &mut hg[k],
                                rotation: &mut rot[k],
                                yield_cache: &mut cache[k],
                                forces: &mut forces[k],
                            },
                        );
                        match r {
                            Ok(dt) => {
                                dt_e[k] = dt;
                                out = crate::solid::combine(out, Ok((dt, e)));
                            }
                            Err(err) => return crate::solid::combine(out, Err(err)),
                        }
                    }
                    out
                },
            )
            .reduce(|| Ok((f64::INFINITY, usize::MAX)), crate::solid::combine);
        let (dt, element) = estimate?;
        let estimate = StepEstimate { dt, element };
        let forces = &self.element_forces;
        let offsets = &self.adjacency_offsets;
        let adjacency = &self.adjacency;
        self.internal_forces
            .par_iter_mut()
            .with_min_len(MIN_CHUNK)
            .enumerate()
            .for_each(|(n, f)| {
                let mut s = [0.0; 2];
                for &entry in &adjacency[offsets[n]..offsets[n + 1]] {
                    let fe = forces[(entry >> 2) as usize][(entry & 3) as usize];
                    s[0] += fe[0];
                    s[1] += fe[1];
                }
                *f = s;
            });
        if self.initial_energy.is_none() {
            self.initial_energy = Some(self.energy_terms().total());
        }
        self.estimate = Some(estimate);
        Ok(estimate)
    }

    /// Repeat the force pass even if one was done since the last advance (for benchmarks of
    /// the element loop, and for a caller that has restored the element state).
    pub fn recompute_forces(&mut self) -> Result<StepEstimate, LagrangeError> {
        self.estimate = None;
        self.compute_forces()
    }

    /// Advance the nodes by `dt = Δt^{n+½}` (s): velocities, constraints, positions (see the
    /// module documentation). Computes the forces first if [`RzSolid::compute_forces`] was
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

    /// [`RzSolid::compute_forces`] then [`RzSolid::advance`]`(dt)`; returns the estimate of
    /// the force pass (at the start of the step).
    pub fn step(&mut self, dt: f64) -> Result<StepEstimate, LagrangeError> {
        let e = self.compute_forces()?;
        self.advance(dt)?;
        Ok(e)
    }

    fn energy_terms(&self) -> Energies {
        let mut e = Energies::default();
        for (m, v) in self.masses.iter().zip(&self.velocities) {
            e.kinetic += 0.5 * m * (v[0] * v[0] + v[1] * v[1]);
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

    /// The energy account of the body of revolution now (sums in a fixed order), with the
    /// balance error of [`Energies`].
    pub fn energies(&self) -> Energies {
        let mut e = self.energy_terms();
        e.initial = self.initial_energy.unwrap_or_else(|| e.total());
        e.with_error()
    }

    /// Axial momentum `Σ m v_z` of the body (kg m/s), the one conserved vector component.
    pub fn axial_momentum(&self) -> f64 {
        self.masses
            .iter()
            .zip(&self.velocities)
            .map(|(m, v)| m * v[1])
            .sum()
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
        self.fixed.len()
    }

    /// Connectivity of element `e` (counter-clockwise in the r–z plane).
    pub fn element_nodes(&self, e: usize) -> [usize; 4] {
        self.fixed[e].nodes
    }

    /// Connectivity of every element.
    pub fn connectivity(&self) -> Vec<[usize; 4]> {
        self.fixed.iter().map(|f| f.nodes).collect()
    }

    /// Reference positions `[R, Z]` (m).
    pub fn reference_positions(&self) -> &[[f64; 2]] {
        &self.reference_positions
    }

    /// Current positions `x^n = [r, z]` (m).
    pub fn positions(&self) -> &[[f64; 2]] {
        &self.positions
    }

    /// Half-step velocities `v^{n−½} = [v_r, v_z]` (m/s).
    pub fn velocities(&self) -> &[[f64; 2]] {
        &self.velocities
    }

    /// Mutable half-step velocities (m/s), for couplings that impose velocities.
    pub fn velocities_mut(&mut self) -> &mut [[f64; 2]] {
        &mut self.velocities
    }

    /// Lumped ring masses, a quarter of each element's ring mass (kg).
    pub fn masses(&self) -> &[f64] {
        &self.masses
    }

    /// Internal forces `f^n` of the last force pass (N).
    pub fn internal_forces(&self) -> &[[f64; 2]] {
        &self.internal_forces
    }

    /// External nodal forces `[F_r, F_z]` for the coming [`RzSolid::advance`] (N, on the whole
    /// ring); zeroed by it.
    pub fn external_forces_mut(&mut self) -> &mut [[f64; 2]] {
        &mut self.external_forces
    }

    /// Element Cauchy stresses `[rr, θθ, zz, rθ, θz, zr]` without bulk viscosity (Pa).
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

    /// Current one-point ring volumes `2π r̄ A` (m³).
    pub fn element_volumes(&self) -> &[f64] {
        &self.volumes
    }

    /// Reference one-point ring volumes (m³).
    pub fn reference_volumes(&self) -> Vec<f64> {
        self.fixed.iter().map(|f| f.reference_volume).collect()
    }

    /// Cumulative energies of each element (J).
    pub fn element_energies(&self) -> &[ElementEnergy] {
        &self.energies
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

    /// Pressure `−tr σ / 3` of each element (Pa, positive in compression).
    pub fn pressures(&self) -> Vec<f64> {
        self.stress.iter().map(|s| -s.trace() / 3.0).collect()
    }

    /// The coupling surface: the outline segments off the axis, outward normal
    /// `(z_b − z_a, r_a − r_b)`, chained from the axis ([`QuadMesh::outline`]).
    pub fn outline(&self) -> &[[usize; 2]] {
        &self.outline
    }
}

#[cfg(test)]
mod tests;
