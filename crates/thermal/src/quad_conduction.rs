//! Explicit heat conduction in a Lagrangian body of revolution meshed with 4-node
//! axisymmetric quadrilaterals in the r–z plane (the particle's half-disk): nodal
//! temperatures, lumped ring-weighted heat capacity and the conductance matrix of the bilinear
//! quad integrated by 2 × 2 Gauss quadrature over the ring (Hughes, "The finite element
//! method", 2000, §1.16 and §3.5 for the axisymmetric weight):
//!
//! `K_ab = Σ_g w_g 2π r_g det J_g k ∇N_a·∇N_b`,
//! `M_a = Σ_e m_{e,a}`,  `m_{e,a} = ρ Σ_g N_a(g) 2π r_g det J_g` (row sum of the consistent
//! ring mass on the reference geometry),
//! `H_a^{n+1} = H_a^n − Δt Σ_b K_ab T_b^n`  with `H_a = M_a h(T_a)`.
//!
//! The counterpart of [`crate::hex_conduction`]: full integration (the one-point quad has the
//! `ξη` hourglass temperature mode), the stable step from Gershgorin's bound
//! `Δt ≤ 2 min_a M_a c_p(T_a) / Σ_b |K_ab|`, and element ↔ node transfers by the element's
//! shares `m_{e,a}` of the lumped capacity, which conserve the total enthalpy exactly:
//! `Σ_e m_e h(T_e) = Σ_e Σ_a m_{e,a} h(T_a) = Σ_a M_a h(T_a)` with
//! `h(T_e) = Σ_a (m_{e,a}/m_e) h(T_a)`. Nodes on the axis need no condition (their ring
//! weight vanishes there). Energies are those of the whole body of revolution.

use std::f64::consts::PI;

use rayon::prelude::*;

use crate::error::{Result, ThermalError, check_finite, check_len};
use crate::nodal_kernel::{NodalCore, check_elements};
use crate::properties::ThermalMaterial;

const G: f64 = 0.577_350_269_189_625_8;

/// Natural coordinates of the four corners, counter-clockwise.
const QUAD_NATURAL: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];

/// Shape functions and their derivatives `∂N_a/∂ξ` at the four Gauss points `(±1/√3)²`.
#[derive(Clone, Debug)]
pub(crate) struct QuadGauss {
    pub n: [[f64; 4]; 4],
    pub dn: [[[f64; 2]; 4]; 4],
}

pub(crate) fn quad_gauss() -> QuadGauss {
    let mut n = [[0.0; 4]; 4];
    let mut dn = [[[0.0; 2]; 4]; 4];
    for g in 0..4 {
        let p = [QUAD_NATURAL[g][0] * G, QUAD_NATURAL[g][1] * G];
        for a in 0..4 {
            let [xa, ya] = QUAD_NATURAL[a];
            n[g][a] = 0.25 * (1.0 + xa * p[0]) * (1.0 + ya * p[1]);
            dn[g][a] = [0.25 * xa * (1.0 + ya * p[1]), 0.25 * ya * (1.0 + xa * p[0])];
        }
    }
    QuadGauss { n, dn }
}

/// Ring weight `2π r_g det J_g` and the gradients `∇N_a` at Gauss point `g`, or `det J` when
/// it is not positive.
#[inline]
fn gauss_point(
    q: &QuadGauss,
    x: &[[f64; 2]; 4],
    g: usize,
) -> std::result::Result<(f64, [[f64; 2]; 4]), f64> {
    let dg = &q.dn[g];
    let mut j = [[0.0; 2]; 2];
    let mut r = 0.0;
    for a in 0..4 {
        r += q.n[g][a] * x[a][0];
        for i in 0..2 {
            for c in 0..2 {
                j[i][c] += x[a][i] * dg[a][c];
            }
        }
    }
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    if det.is_nan() || det <= 0.0 {
        return Err(det);
    }
    // ∇N = J^{-T} ∂N/∂ξ.
    let mut grad = [[0.0; 2]; 4];
    for a in 0..4 {
        grad[a] = [
            (j[1][1] * dg[a][0] - j[1][0] * dg[a][1]) / det,
            (-j[0][1] * dg[a][0] + j[0][0] * dg[a][1]) / det,
        ];
    }
    Ok((2.0 * PI * r.max(0.0) * det, grad))
}

/// Conductance matrix of one ring element, `K_ab = Σ_g 2π r_g det J_g k ∇N_a·∇N_b` (W/K), or
/// the Gauss point and Jacobian of the first point with `det J ≤ 0`.
pub(crate) fn quad_conductance(
    q: &QuadGauss,
    x: &[[f64; 2]; 4],
    k: f64,
) -> std::result::Result<[[f64; 4]; 4], (usize, f64)> {
    let mut ke = [[0.0; 4]; 4];
    for g in 0..4 {
        let (w, grad) = gauss_point(q, x, g).map_err(|det| (g, det))?;
        let w = k * w;
        for a in 0..4 {
            for b in a..4 {
                ke[a][b] += w * (grad[a][0] * grad[b][0] + grad[a][1] * grad[b][1]);
            }
        }
    }
    for a in 0..4 {
        for b in 0..a {
            ke[a][b] = ke[b][a];
        }
    }
    Ok(ke)
}

/// Ring volume shares `Σ_g N_a(g) 2π r_g det J_g` of the four nodes of one element (m³).
fn quad_shares(q: &QuadGauss, x: &[[f64; 2]; 4]) -> std::result::Result<[f64; 4], (usize, f64)> {
    let mut v = [0.0; 4];
    for g in 0..4 {
        let (w, _) = gauss_point(q, x, g).map_err(|det| (g, det))?;
        for a in 0..4 {
            v[a] += q.n[g][a] * w;
        }
    }
    Ok(v)
}

#[inline]
pub(crate) fn gather2(nodes: &[[f64; 2]], el: &[usize; 4]) -> [[f64; 2]; 4] {
    [nodes[el[0]], nodes[el[1]], nodes[el[2]], nodes[el[3]]]
}

/// What an explicit quad step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadStepReport {
    /// Heat that entered the body through fixed-temperature nodes during the step (J).
    pub boundary_heat: f64,
    /// Largest stable step for the geometry and state at the start of the step (s).
    pub stable_dt: f64,
}

/// Explicit conduction in one axisymmetric body of 4-node quads of one material; owns its
/// scratch, so a step never allocates.
#[derive(Clone, Debug)]
pub struct QuadConduction {
    /// Masses, adjacency, fixed nodes and scratch.
    core: NodalCore<4>,
    /// Element shares `m_{e,a}` of the nodal masses (kg), constant under deformation.
    shares: Vec<[f64; 4]>,
    gauss: QuadGauss,
}

impl QuadConduction {
    /// A solver for the quads `elements` (counter-clockwise in the r–z plane) on the reference
    /// `nodes` `[r, z]` (m, which fix the masses) of one `material`.
    pub fn new(
        nodes: &[[f64; 2]],
        elements: &[[usize; 4]],
        material: ThermalMaterial,
    ) -> Result<QuadConduction> {
        material.validate()?;
        let n = nodes.len();
        check_elements(elements, n)?;
        if let Some(a) = nodes
            .iter()
            .position(|p| !(p[0] >= 0.0 && p[0].is_finite() && p[1].is_finite()))
        {
            return Err(ThermalError::InvalidParameter {
                field: "quad node radius",
                value: nodes[a][0],
                allowed: "finite and >= 0 (the axis is r = 0)",
            });
        }
        let gauss = quad_gauss();
        let mut shares = Vec::with_capacity(elements.len());
        for (e, el) in elements.iter().enumerate() {
            let v = quad_shares(&gauss, &gather2(nodes, el)).map_err(|(point, det_j)| {
                ThermalError::InvertedElement {
                    element: e,
                    point,
                    det_j,
                }
            })?;
            shares.push(v.map(|x| material.density * x));
        }
        let element_mass: Vec<f64> = shares.iter().map(|s| s.iter().sum()).collect();
        let mut node_mass = vec![0.0; n];
        for (el, s) in elements.iter().zip(&shares) {
            for (l, &a) in el.iter().enumerate() {
                node_mass[a] += s[l];
            }
        }
        let core = NodalCore::new(material, elements.to_vec(), element_mass, node_mass);
        Ok(QuadConduction {
            core,
            shares,
            gauss,
        })
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.core.node_count()
    }

    /// Number of elements.
    pub fn element_count(&self) -> usize {
        self.core.elements.len()
    }

    /// The material.
    pub fn material(&self) -> &ThermalMaterial {
        &self.core.material
    }

    /// Lumped nodal ring masses (kg).
    pub fn node_masses(&self) -> &[f64] {
        &self.core.node_mass
    }

    /// Element ring masses (kg).
    pub fn element_masses(&self) -> &[f64] {
        &self.core.element_mass
    }

    /// Element connectivity.
    pub fn elements(&self) -> &[[usize; 4]] {
        &self.core.elements
    }

    /// Holds `nodes` at temperature `t` (K) from now on (Dirichlet condition).
    pub fn fix_nodes(&mut self, nodes: &[usize], t: f64) -> Result<()> {
        self.core.fix_nodes(nodes, t)
    }

    /// Releases every fixed node.
    pub fn clear_fixed(&mut self) {
        self.core.clear_fixed();
    }

    /// Fixed nodes and their temperatures (K).
    pub fn fixed_nodes(&self) -> &[(usize, f64)] {
        &self.core.fixed
    }

    /// One explicit step of length `dt` (s) on the current geometry `positions` (`[r, z]`, m):
    /// updates the nodal `temperature` (K) in place.
    pub fn step(
        &mut self,
        positions: &[[f64; 2]],
        temperature: &mut [f64],
        dt: f64,
    ) -> Result<QuadStepReport> {
        let (gauss, k) = (&self.gauss, self.core.material.conductivity);
        let ke = |el: &[usize; 4]| quad_conductance(gauss, &gather2(positions, el), k);
        let (boundary_heat, stable_dt) = self.core.step(positions, temperature, dt, ke)?;
        Ok(QuadStepReport {
            boundary_heat,
            stable_dt,
        })
    }

    /// Largest stable explicit step (Gershgorin bound, s) for the geometry and temperatures.
    pub fn stable_time_step(&mut self, positions: &[[f64; 2]], temperature: &[f64]) -> Result<f64> {
        let (gauss, k) = (&self.gauss, self.core.material.conductivity);
        let ke = |el: &[usize; 4]| quad_conductance(gauss, &gather2(positions, el), k);
        self.core.stable_time_step(positions, temperature, ke)
    }

    /// Adds heat `heat[a]` (J) to each node through its enthalpy (gap or friction heat).
    /// Heat on fixed nodes is absorbed by the boundary.
    pub fn add_nodal_heat(&self, temperature: &mut [f64], heat: &[f64]) -> Result<()> {
        self.core.add_nodal_heat(temperature, heat)
    }

    /// Adds element heat `heat[e]` (J; plastic work times the inelastic heat fraction) to the
    /// nodes in proportion to the element's shares of their masses, `Q_a = Σ_e (m_{e,a}/m_e) Q_e`.
    pub fn add_element_heat(&self, temperature: &mut [f64], heat: &[f64]) -> Result<()> {
        let n = self.node_count();
        check_len("temperature", n, temperature.len())?;
        check_len("element heat", self.element_count(), heat.len())?;
        let (adj_ptr, adj, shares, em) = (
            &self.core.adj_ptr,
            &self.core.adj,
            &self.shares,
            &self.core.element_mass,
        );
        let (mass, fixed, mat) = (
            &self.core.node_mass,
            &self.core.is_fixed,
            &self.core.material,
        );
        temperature.par_iter_mut().enumerate().for_each(|(a, t)| {
            let q: f64 = adj[adj_ptr[a]..adj_ptr[a + 1]]
                .iter()
                .map(|&ev| heat[ev / 4] * shares[ev / 4][ev % 4] / em[ev / 4])
                .sum();
            if !fixed[a] && mass[a] > 0.0 && q != 0.0 {
                *t = mat.specific_heat.heat(*t, q / mass[a]);
            }
        });
        check_finite("node", temperature)
    }

    /// Element temperatures from nodal ones (K): `h(T_e) = Σ_a (m_{e,a}/m_e) h(T_a)`, the
    /// transfer that keeps `Σ_e m_e h(T_e) = Σ_a M_a h(T_a)`.
    pub fn element_temperatures_into(&self, nodal: &[f64], out: &mut [f64]) -> Result<()> {
        check_len("temperature", self.node_count(), nodal.len())?;
        check_len("element temperature", self.element_count(), out.len())?;
        let c = &self.core.material.specific_heat;
        out.par_iter_mut()
            .zip(self.core.elements.par_iter())
            .zip(
                self.shares
                    .par_iter()
                    .zip(self.core.element_mass.par_iter()),
            )
            .for_each(|((o, el), (s, &m))| {
                let t0 = nodal[el[0]];
                let h0 = c.enthalpy(t0);
                let dh: f64 = (0..4)
                    .map(|l| s[l] * (c.enthalpy(nodal[el[l]]) - h0))
                    .sum::<f64>()
                    / m;
                *o = c.heat(t0, dh);
            });
        check_finite("element", out)
    }

    /// Nodal temperatures from element ones (K): `M_a h(T_a) = Σ_e m_{e,a} h(T_e)`, which
    /// keeps the total enthalpy (initial conditions, or the adiabatic state before coupling).
    pub fn nodal_temperatures_into(&self, element: &[f64], out: &mut [f64]) -> Result<()> {
        check_len("element temperature", self.element_count(), element.len())?;
        check_len("temperature", self.node_count(), out.len())?;
        let c = &self.core.material.specific_heat;
        let (adj_ptr, adj, shares, nm) = (
            &self.core.adj_ptr,
            &self.core.adj,
            &self.shares,
            &self.core.node_mass,
        );
        out.par_iter_mut().enumerate().for_each(|(a, o)| {
            let list = &adj[adj_ptr[a]..adj_ptr[a + 1]];
            let Some(&first) = list.first() else {
                return;
            };
            let t0 = element[first / 4];
            let h0 = c.enthalpy(t0);
            let dh: f64 = list
                .iter()
                .map(|&ev| shares[ev / 4][ev % 4] * (c.enthalpy(element[ev / 4]) - h0))
                .sum();
            *o = c.heat(t0, dh / nm[a]);
        });
        check_finite("node", out)
    }

    /// Adds nodal heat `heat[a]` (J: a conduction increment, gap or friction heat) to the
    /// elements around each node in proportion to their shares of its lumped mass,
    /// `Q_e = Σ_{a ∈ e} (m_{e,a} / M_a) Q_a`, through each element's enthalpy, for a solid that
    /// keeps its temperatures per element; `Σ_e Q_e = Σ_a Q_a` and a node without heat changes
    /// nothing.
    pub fn add_nodal_heat_to_elements(&self, element: &mut [f64], heat: &[f64]) -> Result<()> {
        check_len("element temperature", self.element_count(), element.len())?;
        check_len("heat", self.node_count(), heat.len())?;
        let c = &self.core.material.specific_heat;
        let nm = &self.core.node_mass;
        element
            .par_iter_mut()
            .zip(self.core.elements.par_iter())
            .zip(
                self.shares
                    .par_iter()
                    .zip(self.core.element_mass.par_iter()),
            )
            .for_each(|((t, el), (s, &m))| {
                let q: f64 = (0..4)
                    .filter(|&l| heat[el[l]] != 0.0 && nm[el[l]] > 0.0)
                    .map(|l| s[l] / nm[el[l]] * heat[el[l]])
                    .sum();
                if q != 0.0 && m > 0.0 {
                    *t = c.heat(*t, q / m);
                }
            });
        check_finite("element", element)
    }

    /// Nodal heat capacity `M_a c_p(T_a)` (J/K) into `out` (for the gap exchange).
    pub fn heat_capacity_into(&self, temperature: &[f64], out: &mut [f64]) -> Result<()> {
        self.core.heat_capacity_into(temperature, out)
    }

    /// Total enthalpy `Σ_a M_a h(T_a)` (J, the whole body of revolution), in node order.
    pub fn total_enthalpy(&self, temperature: &[f64]) -> Result<f64> {
        self.core.total_enthalpy(temperature)
    }

    pub(crate) fn gauss(&self) -> &QuadGauss {
        &self.gauss
    }
}

#[cfg(test)]
pub(crate) mod tests;
