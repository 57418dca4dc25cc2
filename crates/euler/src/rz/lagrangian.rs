//! The Lagrangian phase on the r–z grid (Benson 1992, §3, in the axisymmetric form).
//!
//! - Cell (ring) `(i, k)` of widths `h_r`, `h_z`, mid radius `r̄ = (r_i + r_{i+1})/2` and ring
//!   volume `V = 2π r̄ h_r h_z`, corners `a = 0..4` at `(i, k), (i+1, k), (i+1, k+1), (i, k+1)`
//!   with signs `s_r = (−1, 1, 1, −1)`, `s_z = (−1, −1, 1, 1)` and ring weights `w_a`
//!   ([`ring_weights`]: `w_L` at the inner corners 0, 3, `w_R` at the outer ones). Face
//!   velocities: `u_L, u_R` the means of the radial faces' two nodes, `w_B, w_T` the
//!   ring-weighted `w_L w_inner + w_R w_outer` of the axial faces' (the exact fluxes of the
//!   bilinear velocity field).
//! - Strain rates, the ring-volume averages of those of the bilinear field:
//!   `D_rr = (u_R − u_L)/h_r`, `D_zz = (w_T − w_B)/h_z`, the hoop rate `D_θθ = (u_L + u_R)/(2 r̄)`,
//!   `∂v_r/∂z = (w_L (v_3 − v_0) + w_R (v_2 − v_1)) / h_z` (radial components), `∂v_z/∂r` the mean of its
//!   two rows, `2 D_rz = ∂v_r/∂z + ∂v_z/∂r`, spin `W_rz = ½(∂v_r/∂z − ∂v_z/∂r)`. Then `D_rr + D_θθ = 2(r_{i+1} u_R − r_i u_L)/(r_{i+1}² − r_i²)`:
//!   the volume rate of the ring is exactly the flux through its faces. The Lagrangian
//!   volume is `V + Φ_R − Φ_L + Φ_T − Φ_B` with the faces' swept ring volumes
//!   ([`swept_radial`], [`swept_axial`]), the same the remap moves, so after the two sweeps
//!   every cell holds its own volume again.
//! - Nodal forces: the virtual power of the cell stress, `f_a = −V σ : ∂D/∂v_a`,
//!   `f_r = −V (σ_rr s_r/(2h_r) + σ_θθ/(4 r̄) + σ_rz w_a s_z/h_z)`,
//!   `f_z = −V (σ_zz w_a s_z/h_z + σ_rz s_r/(2h_r))` (the volume-weighted axisymmetric
//!   formulation with its hoop term; a uniform pressure is in equilibrium exactly), with
//!   `σ = Σ φ_m (s_m − p_m I) − q I`.
//! - Hourglass: the mode `Γ = s_r s_z` (orthogonal to every linear field on the
//!   rectangle; the ring weighting gives it a little stiffness of its own), rates `h = Σ_a Γ_a v_a`, forces `−C h Γ_a`. The ring is read as `2π r̄/√A`
//!   boxes of width `√A` (`A = h_r h_z`), each with the 3D cell's coefficient
//!   `κ ρc A / 4` ([`coldspray_mesh::hourglass::viscous_coefficient`]) on its in-plane mode,
//!   so [`hourglass_coefficient`] `C = 4 (2π r̄/√A) κ ρc A / 4` resists that mode with the
//!   forces of the 3D cell.
//! - Bulk viscosity, stable step, Jaumann rotation (in the r–z plane), radial return,
//!   energy (trapezoidal pressure with one predictor) and temperature as the 3D cell
//!   ([`crate::lagrangian_phase`]), and the same mixed-cell closure: the volumetric strain
//!   shared between the real materials, void closing first in compression and a real
//!   material expanding no further than its reference density where void is present.
//! - Node masses are lumped from the ring volumes ([`ring_weights`]); velocities
//!   `v^{n+1/2} = v^{n−1/2} + Δt F/m`, Lysmer–Kuhlemeyer dashpots implicitly, then the
//!   kinematic constraints (the axis, symmetry, fixed faces).
//! - Tensile failure as [`crate::tensile_failure`], applied cell by cell at the end of
//!   the stress update.

use std::f64::consts::PI;

use coldspray_material::{ReturnMapping, ReturnSettings, SymTensor, radial_return_warm};
use coldspray_mesh::RzGrid;
use coldspray_mesh::hourglass::viscous_coefficient;
use rayon::prelude::*;

use super::solver::RzEulerSolver;
use super::state::field_views;
use crate::boundary::Boundary;
use crate::error::EulerError;
use crate::lagrangian_phase::bulk_viscosity_pressure;
use crate::mixture::volume_ratios;
use crate::par::{CHUNK, par_chunks};
use crate::state::MAX_MATERIALS;
use crate::step::StableStep;

/// Corner signs of the r–z cell along r and z.
const SR: [f64; 4] = [-1.0, 1.0, 1.0, -1.0];
/// Corner signs along z.
const SZ: [f64; 4] = [-1.0, -1.0, 1.0, 1.0];

/// Swept ring volume `π h_z ((r + u dt)² − r²)` of a cylindrical face at radius `r` of height
/// `h_z` moving at `u` over `dt` (m³, signed along `+r`): zero on the axis.
#[inline]
pub fn swept_radial(r: f64, u: f64, dt: f64, hz: f64) -> f64 {
    let s = u * dt;
    PI * hz * s * (2.0 * r + s)
}

/// Swept volume `A w dt` of an annular face of area `A` moving at `w` along `z` (m³).
#[inline]
pub fn swept_axial(area: f64, w: f64, dt: f64) -> f64 {
    area * w * dt
}

/// Shares `(w_L, w_R)` of a ring `[r0, r1]` at its inner and outer nodes: the ring-volume
/// averages of the linear hat functions, `w_L = ∫ φ_L r dr / ∫ r dr = (2 r0 + r1)/(3 (r0 + r1))`,
/// `w_R = 1 − w_L` (⅓ and ⅔ on the axis). They lump the mass (the row sums of the
/// consistent ring mass matrix, half to each node along z), weigh the axial face velocity
/// (`A (w_L w_0 + w_R w_1)` is the exact flux of a velocity linear in r) and the z-gradients,
/// so the forces of a stress varying along z accelerate every node of a row alike.
#[inline]
pub fn ring_weights(r0: f64, r1: f64) -> (f64, f64) {
    let wl = (2.0 * r0 + r1) / (3.0 * (r0 + r1));
    (wl, 1.0 - wl)
}

/// Viscous hourglass coefficient of a ring (kg/s) from κ, the impedance `ρc`, the widths
/// and the mid radius (see the module docs).
#[inline]
pub fn hourglass_coefficient(kappa: f64, impedance: f64, hr: f64, hz: f64, r_mid: f64) -> f64 {
    let a = hr * hz;
    4.0 * (2.0 * PI * r_mid / a.sqrt()) * viscous_coefficient(kappa, impedance, a)
}

/// The forces of one cell on its four corners and its boundary impedances.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct CellForce {
    /// `[f_r, f_z]` on corner `a` (N).
    pub corner: [[f64; 2]; 4],
    /// `[ρ c_p, ρ c_s]`, volume-fraction weighted (kg/(m² s)).
    pub impedance: [f64; 2],
    /// Power absorbed by the hourglass forces (W).
    pub hourglass_power: f64,
}

/// The new state of one material in one cell.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct MatOut {
    pub rho: f64,
    pub e: f64,
    pub ep: f64,
    pub t: f64,
    pub s: [f64; 4],
    pub vol: f64,
    pub mass: f64,
    pub failed: bool,
}

/// The outcome of the stress update of one cell.
#[derive(Clone, Debug, Default)]
pub(crate) struct CellOut {
    pub m: [MatOut; MAX_MATERIALS],
    pub void_vol: f64,
    pub q: f64,
    pub work: f64,
    pub dt: f64,
    pub torn: usize,
    pub error: Option<EulerError>,
}

/// Ledger terms of one node's velocity update.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct NodeOut {
    pub v: [f64; 2],
    pub external_work: f64,
    pub boundary_work: f64,
    pub boundary_impulse: f64,
    pub external_impulse: f64,
    pub cutoff_momentum: f64,
}

/// Corner node indices of cell `(i, k)`.
#[inline]
pub(crate) fn corners(g: &RzGrid, i: usize, k: usize) -> [usize; 4] {
    let n0 = g.node_index(i, k);
    let s = g.r.len();
    [n0, n0 + 1, n0 + 1 + s, n0 + s]
}

/// Rates of cell `(i, k)` from its corner velocities: `[D_rr, D_zz, D_θθ, D_rz]`, the spin
/// `W_rz` and the face velocities `[u_L, u_R, w_B, w_T]`.
#[inline]
fn rates(v: &[[f64; 2]; 4], hr: f64, hz: f64, r_mid: f64, wl: f64) -> ([f64; 4], f64, [f64; 4]) {
    let wr = 1.0 - wl;
    let ul = 0.5 * (v[0][0] + v[3][0]);
    let ur = 0.5 * (v[1][0] + v[2][0]);
    let wb = wl * v[0][1] + wr * v[1][1];
    let wt = wl * v[3][1] + wr * v[2][1];
    let dvr_dz = (wl * (v[3][0] - v[0][0]) + wr * (v[2][0] - v[1][0])) / hz;
    let dvz_dr = (0.5 * (v[1][1] + v[2][1]) - 0.5 * (v[0][1] + v[3][1])) / hr;
    (
        [
            (ur - ul) / hr,
            (wt - wb) / hz,
            0.5 * (ul + ur) / r_mid,
            0.5 * (dvr_dz + dvz_dr),
        ],
        0.5 * (dvr_dz - dvz_dr),
        [ul, ur, wb, wt],
    )
}

/// The Lagrangian volume ratio `V_lag / V` of cell `(i, k)` from its face velocities.
#[inline]
pub(crate) fn jacobian(g: &RzGrid, i: usize, k: usize, faces: [f64; 4], dt: f64) -> f64 {
    let hz = g.spacing(1, k);
    let area = g.axial_face_area(i);
    let v = area * hz;
    let dv = swept_radial(g.r[i + 1], faces[1], dt, hz) - swept_radial(g.r[i], faces[0], dt, hz)
        + swept_axial(area, faces[3], dt)
        - swept_axial(area, faces[2], dt);
    1.0 + dv / v
}

impl RzEulerSolver {
    /// Pass 1: pressures, cell stresses and hourglass forces at `t` into the corner forces.
    pub(super) fn cell_forces(&mut self) {
        let g = &self.grid;
        let nr = g.cells()[0];
        let (mats, moduli, cells) = (&self.materials, &self.moduli, &self.cells);
        let vel = &self.nodes.velocity;
        let eps = self.settings.cutoff_fraction;
        let kappa = self.settings.hourglass;
        let nm = mats.len();
        let wl = &self.wl;
        let press = &mut self.scratch.pressure;
        // Pressures first (stored for the energy update), per material.
        for (m, p) in press.iter_mut().enumerate() {
            let f = &cells.materials[m];
            let mat = &mats[m];
            p.par_iter_mut().enumerate().for_each(|(c, p)| {
                *p = if f.volume_fraction[c] > 0.0 {
                    mat.eos
                        .pressure(f.density[c] / mat.density, mat.density * f.energy[c])
                } else {
                    0.0
                };
            });
        }
        let press = &self.scratch.pressure;
        self.scratch
            .force
            .par_iter_mut()
            .enumerate()
            .for_each(|(c, out)| {
                let (i, k) = (c % nr, c / nr);
                let mut sig = [0.0; 4];
                let (mut zp, mut zs) = (0.0, 0.0);
                for m in 0..nm {
                    let f = &cells.materials[m];
                    let phi = f.volume_fraction[c];
                    if phi < eps {
                        continue;
                    }
                    let p = press[m][c];
                    for (j, s) in sig.iter_mut().enumerate() {
                        *s += phi * f.stress[j][c];
                    }
                    for s in sig.iter_mut().take(3) {
                        *s -= phi * p;
                    }
                    let rho = f.density[c];
                    zp += phi * rho * moduli[m].sound_speed(&mats[m], rho);
                    zs += phi * (rho * moduli[m].shear).sqrt();
                }
                if zp == 0.0 {
                    *out = CellForce::default();
                    return;
                }
                let q = cells.viscous_pressure[c];
                for s in sig.iter_mut().take(3) {
                    *s -= q;
                }
                let (hr, hz) = (g.spacing(0, i), g.spacing(1, k));
                let r_mid = 0.5 * (g.r[i] + g.r[i + 1]);
                let v = g.cell_volume(i, k);
                let cn = corners(g, i, k);
                let cv: [[f64; 2]; 4] = std::array::from_fn(|a| vel[cn[a]]);
                let cc = hourglass_coefficient(kappa, zp, hr, hz, r_mid);
                let gam: [f64; 4] = std::array::from_fn(|a| SR[a] * SZ[a]);
                let hg: [f64; 2] =
                    std::array::from_fn(|d| (0..4).map(|a| gam[a] * cv[a][d]).sum::<f64>());
                let wa = [wl[i], 1.0 - wl[i], 1.0 - wl[i], wl[i]];
                for a in 0..4 {
                    out.corner[a] = [
                        -v * (sig[0] * SR[a] / (2.0 * hr)
                            + sig[2] / (4.0 * r_mid)
                            + sig[3] * wa[a] * SZ[a] / hz)
                            - cc * hg[0] * gam[a],
                        -v * (sig[1] * wa[a] * SZ[a] / hz + sig[3] * SR[a] / (2.0 * hr))
                            - cc * hg[1] * gam[a],
                    ];
                }
                out.impedance = [zp, zs];
                out.hourglass_power = cc * (hg[0] * hg[0] + hg[1] * hg[1]);
            });
    }

    /// Pass 2: node velocities to `t + dt/2` over `dt_v`, with dashpots and constraints.
    pub(super) fn node_update(&mut self, dt_v: f64) {
        let g = &self.grid;
        let [nr, nz] = g.cells();
        let force = &self.scratch.force;
        let bnd = self.boundaries;
        let (mass, vel, ext) = (
            &self.nodes.mass,
            &self.nodes.velocity,
            &self.nodes.external_force,
        );
        let (cutoff, constraint, wl) = (&self.node_cutoff, &self.constraint, &self.wl);
        let s = nr + 1;
        self.scratch
            .node_out
            .par_iter_mut()
            .enumerate()
            .for_each(|(n, out)| {
                let (i, k) = (n % s, n / s);
                let mut f = ext[n];
                let mut damp = [0.0; 2];
                // Cells around the node and the node's corner index in each.
                let around = [
                    (i < nr && k < nz, 0usize, 0usize, 0usize),
                    (i > 0 && k < nz, 1, 1, 0),
                    (i > 0 && k > 0, 2, 1, 1),
                    (i < nr && k > 0, 3, 0, 1),
                ];
                for &(ok, a, bi, bk) in &around {
                    if !ok {
                        continue;
                    }
                    let (ci, ck) = (i - bi, k - bk);
                    let c = ci + nr * ck;
                    let cf = &force[c];
                    f[0] += cf.corner[a][0];
                    f[1] += cf.corner[a][1];
                    let z = cf.impedance;
                    if i == nr && bnd.outer == Boundary::NonReflecting {
                        let area = 0.5 * g.radial_face_area(nr, ck);
                        damp[0] += area * z[0];
                        damp[1] += area * z[1];
                    }
                    let share = if bi == 0 { wl[ci] } else { 1.0 - wl[ci] };
                    let axial = share * g.axial_face_area(ci);
                    if (k == 0 && bnd.bottom == Boundary::NonReflecting)
                        || (k == nz && bnd.top == Boundary::NonReflecting)
                    {
                        damp[0] += axial * z[1];
                        damp[1] += axial * z[0];
                    }
                }
                let (m, v) = (mass[n], vel[n]);
                let mut o = NodeOut {
                    external_impulse: dt_v * ext[n][1],
                    ..NodeOut::default()
                };
                if m < cutoff[n] {
                    o.cutoff_momentum = m * v[1] + dt_v * f[1];
                    *out = o;
                    return;
                }
                for d in 0..2 {
                    let kk = 0.5 * damp[d] * dt_v;
                    let mut nv = (v[d] * (m - kk) + dt_v * f[d]) / (m + kk);
                    let mean = 0.5 * (v[d] + nv);
                    let imp = -damp[d] * mean * dt_v;
                    o.boundary_work += imp * mean;
                    o.external_work += ext[n][d] * mean * dt_v;
                    let mut reaction = imp;
                    if constraint[n][d] {
                        reaction -= m * nv;
                        nv = 0.0;
                    }
                    if d == 1 {
                        o.boundary_impulse = reaction;
                    }
                    o.v[d] = nv;
                }
                *out = o;
            });
        let l = &mut self.ledger;
        self.nodes
            .velocity
            .par_iter_mut()
            .zip(self.scratch.node_out.par_iter())
            .for_each(|(v, o)| *v = o.v);
        for o in &self.scratch.node_out {
            l.external_work += o.external_work;
            l.boundary_work += o.boundary_work;
            l.boundary_impulse += o.boundary_impulse;
            l.external_impulse += o.external_impulse;
            l.cutoff_momentum += o.cutoff_momentum;
        }
        for f in self.nodes.external_force.iter_mut() {
            *f = [0.0; 2];
        }
    }

    /// Pass 3: strain rates, closure, stress, density, energy and temperature to `t + dt`,
    /// the tensile failure of each cell; writes the Lagrangian volumes and masses for the
    /// remap. Returns the stable step, the plastic work (J) and the cells torn.
    pub(super) fn stress_update(
        &mut self,
        dt: f64,
    ) -> Result<(StableStep, f64, usize), EulerError> {
        let mut outs = std::mem::take(&mut self.scratch.stress_out);
        let g = &self.grid;
        let nr = g.cells()[0];
        let vel = &self.nodes.velocity;
        let solver = &*self;
        outs.par_iter_mut().enumerate().for_each(|(c, out)| {
            let (i, k) = (c % nr, c / nr);
            let cn = corners(g, i, k);
            let cv: [[f64; 2]; 4] = std::array::from_fn(|a| vel[cn[a]]);
            solver.cell_stress(c, i, k, &cv, dt, out);
        });
        let mut stable = StableStep::NONE;
        let (mut work, mut torn) = (0.0, 0);
        for (c, o) in outs.iter_mut().enumerate() {
            if let Some(e) = o.error.take() {
                self.scratch.stress_out = outs;
                return Err(e);
            }
            stable = stable.min(StableStep { dt: o.dt, cell: c });
            work += o.work;
            torn += o.torn;
        }
        let nm = self.materials.len();
        let sc = &mut self.scratch;
        let views = field_views(&mut sc.lag_vol, &mut sc.lag_mass, &mut self.cells.materials);
        let nc = outs.len();
        // Each task owns one chunk of `CHUNK` cells of every field it writes (`par_chunks`).
        let pieces = (
            views,
            (
                &mut sc.void_vol[..nc],
                &mut self.cells.viscous_pressure[..nc],
            ),
        );
        par_chunks(pieces, nc, CHUNK).for_each(|(ch, (mut views, (void, qv)))| {
            let first = ch * CHUNK;
            for (x, o) in outs[first..first + void.len()].iter().enumerate() {
                void[x] = o.void_vol;
                qv[x] = o.q;
                for (w, mo) in views.iter_mut().zip(&o.m).take(nm) {
                    w.vol[x] = mo.vol;
                    w.mass[x] = mo.mass;
                    w.rho[x] = mo.rho;
                    w.e[x] = mo.e;
                    w.ep[x] = mo.ep;
                    w.t[x] = mo.t;
                    for j in 0..4 {
                        w.s[j][x] = mo.s[j];
                    }
                    w.failed[x] = mo.failed;
                }
            }
        });
        self.scratch.stress_out = outs;
        Ok((stable, work, torn))
    }

    /// Stress update of cell `c = (i, k)` from its corner velocities `v` (see the module docs).
    fn cell_stress(
        &self,
        c: usize,
        i: usize,
        k: usize,
        v: &[[f64; 2]; 4],
        dt: f64,
        out: &mut CellOut,
    ) {
        let g = &self.grid;
        let nm = self.materials.len();
        let cells = &self.cells;
        let (hr, hz) = (g.spacing(0, i), g.spacing(1, k));
        let r_mid = 0.5 * (g.r[i] + g.r[i + 1]);
        let v_cell = g.cell_volume(i, k);
        let (d, w, faces) = rates(v, hr, hz, r_mid, self.wl[i]);
        let jac = jacobian(g, i, k, faces, dt);
        out.error = None;
        out.work = 0.0;
        out.torn = 0;
        out.dt = f64::INFINITY;
        let phi: [f64; MAX_MATERIALS] = std::array::from_fn(|m| {
            if m < nm {
                cells.materials[m].volume_fraction[c]
            } else {
                0.0
            }
        });
        for m in 0..nm {
            let f = &cells.materials[m];
            out.m[m] = MatOut {
                rho: f.density[c],
                e: f.energy[c],
                ep: f.plastic_strain[c],
                t: f.temperature[c],
                s: std::array::from_fn(|j| f.stress[j][c]),
                vol: phi[m] * v_cell,
                mass: f.density[c] * phi[m] * v_cell,
                failed: f.failed[c],
            };
        }
        if !phi.iter().any(|&p| p > 0.0) {
            out.void_vol = (v_cell * jac).max(0.0);
            out.q = 0.0;
            for mo in out.m.iter_mut().take(nm) {
                mo.vol = 0.0;
                mo.mass = 0.0;
                mo.failed = false;
            }
            return;
        }
        if jac.is_nan() || jac <= 0.0 {
            out.error = Some(EulerError::InvertedCell {
                cell: c,
                jacobian: jac,
            });
            return;
        }
        let vmax = v
            .iter()
            .map(|x| (x[0] * x[0] + x[1] * x[1]).sqrt())
            .fold(0.0, f64::max);
        let eps = self.settings.cutoff_fraction;
        let active: [bool; MAX_MATERIALS] = std::array::from_fn(|m| m < nm && phi[m] >= eps);
        let vm: [f64; MAX_MATERIALS] = std::array::from_fn(|m| phi[m] * v_cell);
        let rho: [f64; MAX_MATERIALS] = std::array::from_fn(|m| out.m[m].rho);
        let ratios = volume_ratios(
            &self.materials,
            eps,
            cells.void_fraction[c] * v_cell,
            v_cell,
            jac,
            &active,
            &vm,
            &rho,
        );
        let div = d[0] + d[1] + d[2];
        let m3 = div / 3.0;
        // Voigt order of the material crate [xx, yy, zz, xy, yz, zx] with x = r, y = z, z = θ.
        let d_dev = SymTensor([d[0] - m3, d[1] - m3, d[2] - m3, d[3], 0.0, 0.0]);
        let ell = hr.min(hz);
        let st = &self.settings;
        let (mut v_new_sum, mut q_sum) = (0.0, 0.0);
        for m in 0..nm {
            let v_new = vm[m] * ratios[m];
            v_new_sum += v_new;
            out.m[m].vol = v_new;
            if !active[m] {
                continue;
            }
            let mat = &self.materials[m];
            let rho_new = rho[m] / ratios[m];
            let cs = self.moduli[m].sound_speed(mat, rho_new);
            let ev = ratios[m] - 1.0;
            let evr = ev / dt;
            let q = bulk_viscosity_pressure(st, rho_new, ell, cs, evr);
            let qq = if evr < 0.0 {
                st.linear_viscosity * cs
                    + st.quadratic_viscosity * st.quadratic_viscosity * ell * (-evr)
            } else {
                0.0
            };
            let unstrained = ratios[m] == 1.0 && d_dev.0.iter().all(|&x| x == 0.0) && w == 0.0;
            if !unstrained {
                match self.material_update(
                    c,
                    m,
                    &d_dev,
                    w,
                    rho[m],
                    rho_new,
                    q,
                    ev,
                    dt,
                    &mut out.m[m],
                ) {
                    Ok(wp) => out.work += wp * v_new,
                    Err(e) => {
                        out.error = Some(e);
                        return;
                    }
                }
            }
            q_sum += q * v_new;
            let dtc = st.cfl * ell / ((qq * qq + cs * cs).sqrt() + qq + vmax);
            out.dt = out.dt.min(dtc);
        }
        let v_lag = v_cell * jac;
        out.void_vol = (v_lag - v_new_sum).max(0.0);
        out.q = q_sum / v_lag;
        out.torn = self.tensile_failure(out, nm);
    }

    /// Jaumann rotation (spin `w = W_rz`), radial return, energy and temperature of material
    /// `m` in cell `c`; writes into `o` and returns the plastic work per volume (J/m³).
    #[allow(clippy::too_many_arguments)]
    fn material_update(
        &self,
        c: usize,
        m: usize,
        d_dev: &SymTensor,
        w: f64,
        rho: f64,
        rho_new: f64,
        q: f64,
        ev: f64,
        dt: f64,
        o: &mut MatOut,
    ) -> Result<f64, EulerError> {
        let mat = &self.materials[m];
        let s = o.s;
        let s_old = SymTensor([s[0], s[1], s[2], s[3], 0.0, 0.0]);
        let (e_old, ep_old, t_old) = (o.e, o.ep, o.t);
        let p_old = self.scratch.pressure[m][c];
        // Jaumann rate s + dt (W s − s W) with W = [[0, w], [−w, 0]] in the r–z plane.
        let rot_rr = s[0] + dt * 2.0 * w * s[3];
        let rot_zz = s[1] - dt * 2.0 * w * s[3];
        let rot_rz = s[3] + dt * w * (s[1] - s[0]);
        let g = self.moduli[m].shear;
        let dv = d_dev.0;
        let trial = SymTensor([
            rot_rr + 2.0 * g * dt * dv[0],
            rot_zz + 2.0 * g * dt * dv[1],
            s[2] + 2.0 * g * dt * dv[2],
            rot_rz + 2.0 * g * dt * dv[3],
            0.0,
            0.0,
        ]);
        let floor = self.moduli[m].floor.at(t_old);
        let rr = if 1.5 * trial.dot(&trial) <= floor * floor {
            ReturnMapping {
                deviatoric_stress: trial,
                plastic_increment: 0.0,
                plastic_work: 0.0,
                yield_stress: floor,
                iterations: 0,
            }
        } else {
            let mises = |s: &SymTensor| (1.5 * s.dot(s)).sqrt();
            let over = mises(&trial) - mises(&s_old);
            radial_return_warm(
                &mat.hardening,
                trial,
                g,
                ep_old,
                t_old,
                dt,
                &[],
                &ReturnSettings::default(),
                over / (3.0 * g),
            )
        };
        let s_new = rr.deviatoric_stress;
        let dw_dev = 0.5 * (s_old + s_new).dot(d_dev) * dt;
        let rho_mid = 0.5 * (rho + rho_new);
        let e_pred = e_old + (dw_dev - (p_old + q) * ev) / rho_mid;
        let p_new = mat
            .eos
            .pressure(rho_new / mat.density, mat.density * e_pred);
        let e_new = e_old + (dw_dev - (0.5 * (p_old + p_new) + q) * ev) / rho_mid;
        let t_new = if rr.plastic_work > 0.0 {
            mat.specific_heat.heat(
                t_old,
                mat.inelastic_heat_fraction * rr.plastic_work / rho_new,
            )
        } else {
            t_old
        };
        if rho_new.is_nan() || rho_new <= 0.0 {
            return Err(EulerError::NonPositiveDensity {
                cell: c,
                material: m,
                density: rho_new,
            });
        }
        for (field, ok) in [
            ("deviatoric stress", s_new.is_finite()),
            ("internal energy", e_new.is_finite()),
            ("temperature", t_new.is_finite()),
            ("density", rho_new.is_finite()),
        ] {
            if !ok {
                return Err(EulerError::NonFinite {
                    cell: c,
                    material: m,
                    field,
                });
            }
        }
        let sn = s_new.0;
        o.s = [sn[0], sn[1], sn[2], sn[3]];
        o.e = e_new;
        o.ep = ep_old + rr.plastic_increment;
        o.t = t_new;
        o.rho = rho_new;
        Ok(rr.plastic_work)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_weights_are_the_volume_averages_of_the_hat_functions() {
        let (wl, wr) = ring_weights(0.0, 1.0);
        assert!((wl - 1.0 / 3.0).abs() < 1e-15 && (wr - 2.0 / 3.0).abs() < 1e-15);
        // Far from the axis the ring is nearly a box: half and half.
        let (wl, _) = ring_weights(1000.0, 1001.0);
        assert!((wl - 0.5).abs() < 1e-4);
        // The midpoint rule on 1000 strips of ∫ φ_L r dr / ∫ r dr.
        let (r0, r1) = (0.3, 0.8);
        let n = 1000;
        let (mut a, mut b) = (0.0, 0.0);
        for j in 0..n {
            let r = r0 + (j as f64 + 0.5) / n as f64 * (r1 - r0);
            a += (r1 - r) / (r1 - r0) * r;
            b += r;
        }
        assert!((ring_weights(r0, r1).0 - a / b).abs() < 1e-7);
    }

    #[test]
    fn lagrangian_volume_is_the_exact_ring_under_a_homologous_expansion() {
        let g = RzGrid::uniform([4, 3], 4e-3, [0.0, 3e-3]);
        let (s, dt) = (1e4, 1e-6);
        for i in 0..4 {
            let (r0, r1) = (g.r[i], g.r[i + 1]);
            let v = [[s * r0, 0.0], [s * r1, 0.0], [s * r1, 0.0], [s * r0, 0.0]];
            let (hr, hz) = (g.spacing(0, i), g.spacing(1, 1));
            let (d, w, faces) = rates(&v, hr, hz, 0.5 * (r0 + r1), ring_weights(r0, r1).0);
            let jac = jacobian(&g, i, 1, faces, dt);
            let grown = 1.0 + s * dt;
            assert!((jac - grown * grown).abs() < 1e-14, "{jac}");
            // D_rr = D_θθ = s, no shear or spin.
            assert!((d[0] - s).abs() < 1e-9 && (d[2] - s).abs() < 1e-9, "{d:?}");
            assert!(d[1] == 0.0 && d[3] == 0.0 && w == 0.0);
        }
    }

    #[test]
    fn the_hourglass_mode_is_orthogonal_to_linear_fields() {
        let (r0, r1, z0, z1) = (0.2, 0.5, -0.1, 0.3);
        let pos = [[r0, z0], [r1, z0], [r1, z1], [r0, z1]];
        for f in [|_: [f64; 2]| 1.0, |p: [f64; 2]| p[0], |p: [f64; 2]| p[1]] {
            let h: f64 = (0..4).map(|a| SR[a] * SZ[a] * f(pos[a])).sum();
            assert!(h.abs() < 1e-15);
        }
        // The coefficient of a ring far from the axis is that of its 2π r̄/√A boxes.
        let c = hourglass_coefficient(0.1, 1e6, 1.0, 1.0, 100.0);
        let boxes = 2.0 * PI * 100.0;
        assert!((c - 4.0 * boxes * 0.1 * 1e6 / 4.0).abs() < 1e-9 * c);
    }
}
