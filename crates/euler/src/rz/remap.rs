//! The remap of one r–z step back to the fixed grid (Benson 1992, §4): two directionally
//! split sweeps, r then z on even cycles and z then r on odd ones, each of the cell
//! quantities and then of the nodal momentum.
//!
//! Cell sweep along `d`: the volume through a face is its swept ring volume over the step
//! ([`super::swept_radial`]: `π h_z ((r + u dt)² − r²)` for a cylindrical face, zero on the
//! axis; [`super::swept_axial`]: `A w dt` for an annular one), `u` the mean of the face's two
//! node velocities, `w` their ring-weighted mean ([`super::ring_weights`]), the same volumes
//! that set the Lagrangian volumes. The donor
//! gives each material its share: all of it in a pure cell, in a mixed cell the ring
//! volume of the fluxed slab (the part of the donor next to the face holding the fluxed
//! fraction of its ring volume) on the material side of its Youngs line ([`super::plic`]),
//! the void the rest; mass with the donor's density and each specific quantity with the
//! mass, from van Leer limited slopes ([`crate::van_leer`]) at the centroid of the fluxed
//! part, clamped to the range of the cell and its neighbours along `d`. Each face flux is
//! computed once and subtracted from one cell as it is added to the other: mass is
//! conserved to round-off.
//!
//! Momentum sweep along `d`: node masses are the ring-weighted shares of the cell masses
//! ([`super::ring_weights`]: `w_L`, `w_R` of each ring to its inner and outer nodes, half
//! to each node along z). The mass moving between consecutive nodes of a line follows
//! from the cell face fluxes `F` so that the new node masses are exactly the shares of the
//! new cell masses: along z, `G = Σ_cols w ½ (F_lo + F_hi)` over the two columns around
//! the line; along r, `G = Σ_rows ½ (w_R F_lo + w_L F_hi)` of cell `i` between nodes `i` and
//! `i + 1` (and the face flux itself at the ends, zero at the axis). Both velocity components
//! move with these nodal fluxes and a van Leer limited upwind velocity, so the axial
//! momentum `Σ m v_z` is conserved to round-off apart from the end fluxes and a uniform
//! velocity stays uniform.

use coldspray_mesh::RzGrid;
use rayon::prelude::*;

use super::lagrangian::{swept_axial, swept_radial};
use super::plic::RingLine;
use super::solver::RzEulerSolver;
use super::state::{RZ_SPECIFIC, field_views};
use crate::boundary::Boundary;
use crate::par::{CHUNK, par_chunks};
use crate::state::MAX_MATERIALS;
use crate::sweep::FULL;
use crate::van_leer::{limited_slope, van_leer_slope};
use crate::youngs_plic::YOUNGS_WEIGHTS;

mod momentum;

/// What crosses one face in one sweep, signed along `+d`.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Face {
    phi: f64,
    void: f64,
    mass: f64,
    vol: [f64; MAX_MATERIALS],
    m: [f64; MAX_MATERIALS],
    /// Mass times each specific quantity.
    q: [[f64; RZ_SPECIFIC]; MAX_MATERIALS],
}

/// The next state of one cell after a sweep.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct CellNext {
    vol: [f64; MAX_MATERIALS],
    mass: [f64; MAX_MATERIALS],
    q: [[f64; RZ_SPECIFIC]; MAX_MATERIALS],
    void: f64,
    flo: f64,
    fhi: f64,
}

/// The next state of one node after a momentum sweep.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct NodeNext {
    v: [f64; 2],
    mass: f64,
    cutoff_momentum: f64,
}

/// Buffers of the remap.
#[derive(Clone, Debug)]
pub(crate) struct RemapScratch {
    frac: Vec<Vec<f64>>,
    line: Vec<Vec<[f64; 3]>>,
    faces: Vec<Face>,
    next: Vec<CellNext>,
    flux_lo: Vec<f64>,
    flux_hi: Vec<f64>,
    pub(crate) cell_mass_new: Vec<f64>,
    node_mass_old: Vec<f64>,
    node_mass_new: Vec<f64>,
    mesh_velocity: Vec<[f64; 2]>,
    /// Per node line, per control-volume face: nodal mass flux and upwind velocity.
    cv: Vec<(f64, [f64; 2])>,
    node_next: Vec<NodeNext>,
    /// Node control widths along r and z.
    hn: [Vec<f64>; 2],
    /// Cell centres along r and z.
    xc: [Vec<f64>; 2],
}

impl RemapScratch {
    pub(crate) fn new(g: &RzGrid, nm: usize) -> Self {
        let [nr, nz] = g.cells();
        let (nc, nn) = (g.cell_count(), g.node_count());
        let nf = ((nr + 1) * nz).max(nr * (nz + 1));
        let hn = std::array::from_fn(|d| {
            let x = g.axis(d);
            let n = x.len() - 1;
            (0..=n)
                .map(|l| {
                    let a = if l > 0 { x[l] - x[l - 1] } else { 0.0 };
                    let b = if l < n { x[l + 1] - x[l] } else { 0.0 };
                    0.5 * (a + b)
                })
                .collect()
        });
        let xc = std::array::from_fn(|d| {
            let x = g.axis(d);
            (0..x.len() - 1).map(|l| 0.5 * (x[l] + x[l + 1])).collect()
        });
        let cv_len = ((nz + 1) * (nr + 2)).max((nr + 1) * (nz + 2));
        RemapScratch {
            frac: vec![vec![0.0; nc]; nm],
            line: vec![vec![[f64::NAN; 3]; nc]; nm],
            faces: vec![Face::default(); nf],
            next: vec![CellNext::default(); nc],
            flux_lo: vec![0.0; nc],
            flux_hi: vec![0.0; nc],
            cell_mass_new: vec![0.0; nc],
            node_mass_old: vec![0.0; nn],
            node_mass_new: vec![0.0; nn],
            mesh_velocity: vec![[0.0; 2]; nn],
            cv: vec![(0.0, [0.0; 2]); cv_len],
            node_next: vec![NodeNext::default(); nn],
            hn,
            xc,
        }
    }
}

/// Lumped mass of node `n` from the cell masses `cm`: half of the inner (`w_L`) or outer
/// (`w_R`) share of each adjacent ring.
pub(crate) fn gather_node_mass(g: &RzGrid, wl: &[f64], cm: &[f64], n: usize) -> f64 {
    let [nr, nz] = g.cells();
    let s = nr + 1;
    let (i, k) = (n % s, n / s);
    let mut m = 0.0;
    for ck in [k.wrapping_sub(1), k] {
        if ck >= nz {
            continue;
        }
        if i > 0 {
            m += 0.5 * (1.0 - wl[i - 1]) * cm[(i - 1) + nr * ck];
        }
        if i < nr {
            m += 0.5 * wl[i] * cm[i + nr * ck];
        }
    }
    m
}

/// Youngs' 9-cell gradient of `frac` at cell `(i, k)` (1/m), zero-gradient at the edges
/// (the mirror image at the axis).
fn youngs_gradient(g: &RzGrid, xc: &[Vec<f64>; 2], frac: &[f64], i: usize, k: usize) -> [f64; 2] {
    let [nr, nz] = g.cells();
    let n = [nr, nz];
    let ik = [i, k];
    let mut out = [0.0; 2];
    for d in 0..2 {
        let t = 1 - d;
        let il = ik[d].saturating_sub(1);
        let ir = (ik[d] + 1).min(n[d] - 1);
        if il == ir {
            continue;
        }
        let dx = xc[d][ir] - xc[d][il];
        let mut acc = 0.0;
        for (o, w) in YOUNGS_WEIGHTS.iter().enumerate() {
            let j = (ik[t] + o).saturating_sub(1).min(n[t] - 1);
            let cell = |a: usize| if d == 0 { a + nr * j } else { j + nr * a };
            acc += w * (frac[cell(ir)] - frac[cell(il)]);
        }
        out[d] = acc / dx;
    }
    out
}

/// Read-only view of what a cell sweep needs.
struct Sweep<'a> {
    g: &'a RzGrid,
    d: usize,
    dt: f64,
    nm: usize,
    eps: f64,
    bnd: Option<Boundary>,
    bnd_hi: Option<Boundary>,
    mv: &'a [[f64; 2]],
    vol: &'a [Vec<f64>],
    mass: &'a [Vec<f64>],
    q: [[&'a [f64]; RZ_SPECIFIC]; MAX_MATERIALS],
    void: &'a [f64],
    line: &'a [Vec<[f64; 3]>],
    xc: &'a [f64],
    wl: &'a [f64],
}

impl Sweep<'_> {
    fn nr(&self) -> usize {
        self.g.cells()[0]
    }

    /// Cell at position `l` along `d` on transverse line `t`.
    #[inline]
    fn cell(&self, l: usize, t: usize) -> usize {
        if self.d == 0 {
            l + self.nr() * t
        } else {
            t + self.nr() * l
        }
    }

    /// (i, k) of a cell.
    #[inline]
    fn ik(&self, c: usize) -> (usize, usize) {
        (c % self.nr(), c / self.nr())
    }

    /// Flux through face `l` (0..=n_d) of transverse line `t`.
    fn face(&self, l: usize, t: usize, out: &mut Face) {
        *out = Face::default();
        let g = self.g;
        let nr = self.nr();
        let s = nr + 1;
        let nd = g.cells()[self.d];
        let phi = if self.d == 0 {
            if l == 0 {
                return;
            }
            let u = 0.5 * (self.mv[l + s * t][0] + self.mv[l + s * (t + 1)][0]);
            swept_radial(g.r[l], u, self.dt, g.spacing(1, t))
        } else {
            let wl = self.wl[t];
            let w = wl * self.mv[t + s * l][1] + (1.0 - wl) * self.mv[t + 1 + s * l][1];
            swept_axial(g.axial_face_area(t), w, self.dt)
        };
        if phi == 0.0 {
            return;
        }
        if l == 0 || l == nd {
            let b = if l == 0 { self.bnd } else { self.bnd_hi };
            let inner = self.cell(if l == 0 { 0 } else { nd - 1 }, t);
            let outward = (l == 0 && phi < 0.0) || (l == nd && phi > 0.0);
            match b {
                None | Some(Boundary::Symmetry) | Some(Boundary::Fixed) => {}
                Some(Boundary::Outflow) => {
                    if outward {
                        self.donor(inner, l == nd, phi, out);
                    } else {
                        out.phi = phi;
                        out.void = phi;
                    }
                }
                Some(Boundary::NonReflecting) => {
                    if outward {
                        self.donor(inner, l == nd, phi, out);
                    } else {
                        self.ghost(inner, phi, out);
                    }
                }
            }
        } else {
            let donor = self.cell(if phi > 0.0 { l - 1 } else { l }, t);
            self.donor(donor, phi > 0.0, phi, out);
        }
    }

    /// Inflow from outside a non-reflecting face: the boundary cell's own mixture.
    fn ghost(&self, c: usize, phi: f64, out: &mut Face) {
        let vtot = self.void[c] + (0..self.nm).map(|m| self.vol[m][c]).sum::<f64>();
        out.phi = phi;
        if vtot.is_nan() || vtot <= 0.0 {
            out.void = phi;
            return;
        }
        out.void = phi * self.void[c] / vtot;
        for m in 0..self.nm {
            let vm = self.vol[m][c];
            if vm <= 0.0 {
                continue;
            }
            let fl = phi * vm / vtot;
            let mu = fl * self.mass[m][c] / vm;
            out.vol[m] = fl;
            out.m[m] = mu;
            for k in 0..RZ_SPECIFIC {
                out.q[m][k] = mu * self.q[m][k][c];
            }
            out.mass += mu;
        }
    }

    /// Outflow of donor cell `c` through its upper (`upper`) or lower face along `d`.
    fn donor(&self, c: usize, upper: bool, phi: f64, out: &mut Face) {
        let (g, d, nm) = (self.g, self.d, self.nm);
        let (i, k) = self.ik(c);
        let a = phi.abs();
        let sgn = phi.signum();
        let void = self.void[c];
        let vtot = void + (0..nm).map(|m| self.vol[m][c]).sum::<f64>();
        out.phi = phi;
        if vtot.is_nan() || vtot <= 0.0 {
            out.void = phi;
            return;
        }
        let s = (a / vtot).min(1.0);
        let (r0, r1) = (g.r[i], g.r[i + 1]);
        let h = [r1 - r0, g.spacing(1, k)];
        let vg = g.cell_volume(i, k);
        // The fluxed slab, holding the fraction s of the ring volume, next to the face.
        let (mut lo, mut hi) = ([0.0; 2], h);
        if d == 0 {
            let (a2, b2) = (r0 * r0, r1 * r1);
            if upper {
                lo[0] = ((b2 - s * (b2 - a2)).max(a2).sqrt() - r0).max(0.0);
            } else {
                hi[0] = ((a2 + s * (b2 - a2)).min(b2).sqrt() - r0).min(h[0]);
            }
        } else if upper {
            lo[1] = h[1] * (1.0 - s);
        } else {
            hi[1] = h[1] * s;
        }
        let mut fl = [0.0; MAX_MATERIALS];
        for m in 0..nm {
            let vm = self.vol[m][c];
            if vm <= 0.0 {
                continue;
            }
            let f = vm / vtot;
            let p = self.line[m][c];
            fl[m] = if f >= FULL || p[0].is_nan() {
                f * a
            } else {
                let line = RingLine {
                    normal: [p[0], p[1]],
                    alpha: p[2],
                };
                (line.volume_in(r0, lo, hi) / vg * vtot).min(vm)
            };
        }
        let sum: f64 = fl.iter().sum();
        let mut fvoid = a - sum;
        if fvoid < 0.0 {
            let kk = a / sum;
            for x in fl.iter_mut() {
                *x *= kk;
            }
            fvoid = 0.0;
        } else if fvoid > void {
            let excess = fvoid - void;
            fvoid = void;
            let room: f64 = (0..nm).map(|m| self.vol[m][c] - fl[m]).sum();
            if room > 0.0 {
                for m in 0..nm {
                    fl[m] += excess * (self.vol[m][c] - fl[m]) / room;
                }
            }
        }
        out.void = sgn * fvoid;
        let ld = if d == 0 { i } else { k };
        let nd = g.cells()[d];
        let stride = if d == 0 { 1 } else { self.nr() };
        let (has_l, has_r) = (ld > 0, ld + 1 < nd);
        let dir = if upper { 1.0 } else { -1.0 };
        let hd = h[d];
        for m in 0..nm {
            if fl[m] <= 0.0 {
                continue;
            }
            let (vm, mm) = (self.vol[m][c], self.mass[m][c]);
            if mm <= 0.0 {
                out.vol[m] = sgn * fl[m];
                continue;
            }
            let present = |cc: usize| {
                let (ci, ck) = self.ik(cc);
                self.vol[m][cc] > self.eps * g.cell_volume(ci, ck) && self.mass[m][cc] > 0.0
            };
            let nbrs = (has_l && has_r && present(c - stride) && present(c + stride))
                .then(|| (c - stride, c + stride));
            let (inv_l, inv_r) = match nbrs {
                Some(_) => (
                    1.0 / (self.xc[ld] - self.xc[ld - 1]),
                    1.0 / (self.xc[ld + 1] - self.xc[ld]),
                ),
                None => (0.0, 0.0),
            };
            let rho = mm / vm;
            let slope = match nbrs {
                Some((cl, cr)) => van_leer_slope(
                    (rho - self.mass[m][cl] / self.vol[m][cl]) * inv_l,
                    (self.mass[m][cr] / self.vol[m][cr] - rho) * inv_r,
                ),
                None => 0.0,
            };
            let r = (fl[m] / vm).min(1.0);
            let rho_f = (rho + slope * (1.0 - r) * 0.5 * hd * dir).max(0.0);
            let mu = (fl[m] * rho_f).min(mm);
            let off = (1.0 - mu / mm) * 0.5 * hd * dir;
            out.vol[m] = sgn * fl[m];
            out.m[m] = sgn * mu;
            out.mass += sgn * mu;
            for kq in 0..RZ_SPECIFIC {
                let q = self.q[m][kq];
                let qc = q[c];
                let sl = match nbrs {
                    Some((cl, cr)) => van_leer_slope((qc - q[cl]) * inv_l, (q[cr] - qc) * inv_r),
                    None => 0.0,
                };
                out.q[m][kq] = sgn * mu * (qc + sl * off);
            }
        }
    }

    /// New state of cell `c` from its lower and upper face records.
    fn update(&self, c: usize, lo: &Face, hi: &Face, out: &mut CellNext) {
        let nm = self.nm;
        let (i, k) = self.ik(c);
        let (ld, nd) = if self.d == 0 {
            (i, self.nr())
        } else {
            (k, self.g.cells()[1])
        };
        let stride = if self.d == 0 { 1 } else { self.nr() };
        for m in 0..nm {
            let mass = &self.mass[m];
            let m_old = mass[c];
            out.vol[m] = (self.vol[m][c] + lo.vol[m] - hi.vol[m]).max(0.0);
            let m_new = (m_old + lo.m[m] - hi.m[m]).max(0.0);
            out.mass[m] = m_new;
            let moved = lo.m[m] != 0.0 || hi.m[m] != 0.0;
            let take_l = ld > 0 && mass[c - stride] > 0.0;
            let take_r = ld + 1 < nd && mass[c + stride] > 0.0;
            for kq in 0..RZ_SPECIFIC {
                let q = self.q[m][kq];
                let qc = q[c];
                out.q[m][kq] = if m_new > 0.0 && moved {
                    let raw = (m_old * qc + lo.q[m][kq] - hi.q[m][kq]) / m_new;
                    let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
                    if m_old > 0.0 {
                        (a, b) = (qc, qc);
                    }
                    if take_l {
                        (a, b) = (a.min(q[c - stride]), b.max(q[c - stride]));
                    }
                    if take_r {
                        (a, b) = (a.min(q[c + stride]), b.max(q[c + stride]));
                    }
                    if a <= b { raw.clamp(a, b) } else { raw }
                } else {
                    qc
                };
            }
        }
        out.void = (self.void[c] + lo.void - hi.void).max(0.0);
        out.flo = lo.mass;
        out.fhi = hi.mass;
    }
}

impl RzEulerSolver {
    /// The remap of a step of length `dt` (see the module docs).
    pub(super) fn remap_step(&mut self, dt: f64) {
        let ke0 = {
            let rs = &mut self.scratch.remap;
            rs.mesh_velocity.copy_from_slice(&self.nodes.velocity);
            kinetic(&self.nodes.mass, &self.nodes.velocity)
        };
        let outflow_ke0 = self.ledger.outflow_kinetic;
        let order = if self.cycle % 2 == 0 { [0, 1] } else { [1, 0] };
        for (j, d) in order.into_iter().enumerate() {
            self.cell_sweep(d, dt);
            self.momentum_sweep(d, j == 0);
        }
        self.finish_cells();
        std::mem::swap(&mut self.nodes.mass, &mut self.scratch.remap.node_mass_new);
        let (mut imp, mut ke_c) = (0.0, 0.0);
        for (n, v) in self.nodes.velocity.iter_mut().enumerate() {
            let m = self.nodes.mass[n];
            for d in 0..2 {
                if self.constraint[n][d] && v[d] != 0.0 {
                    if d == 1 {
                        imp -= m * v[d];
                    }
                    ke_c += 0.5 * m * v[d] * v[d];
                    v[d] = 0.0;
                }
            }
        }
        self.ledger.boundary_impulse += imp;
        self.ledger.constraint_kinetic += ke_c;
        let ke1 = kinetic(&self.nodes.mass, &self.nodes.velocity);
        self.ledger.remap_kinetic_loss +=
            ke0 - ke1 - (self.ledger.outflow_kinetic - outflow_ke0) - ke_c;
    }

    /// One sweep of the cell quantities along `d`.
    fn cell_sweep(&mut self, d: usize, dt: f64) {
        let g = &self.grid;
        let [nr, nz] = g.cells();
        let nm = self.materials.len();
        let sc = &mut self.scratch;
        let rs = &mut sc.remap;
        // Fractions, then the Youngs lines of the mixed cells.
        {
            let (vol, void) = (&sc.lag_vol, &sc.void_vol);
            for m in 0..nm {
                rs.frac[m].par_iter_mut().enumerate().for_each(|(c, f)| {
                    let vtot = void[c] + (0..nm).map(|j| vol[j][c]).sum::<f64>();
                    *f = if vtot > 0.0 { vol[m][c] / vtot } else { 0.0 };
                });
            }
            let xc = &rs.xc;
            for m in 0..nm {
                let frac = &rs.frac[m];
                rs.line[m].par_iter_mut().enumerate().for_each(|(c, p)| {
                    let f = frac[c];
                    if !(f > 0.0 && f < FULL) {
                        return;
                    }
                    let (i, k) = (c % nr, c / nr);
                    let gr = youngs_gradient(g, xc, frac, i, k);
                    let h = [g.spacing(0, i), g.spacing(1, k)];
                    *p = match RingLine::for_fraction([-gr[0], -gr[1]], f, g.r[i], h) {
                        Some(l) => [l.normal[0], l.normal[1], l.alpha],
                        None => [f64::NAN; 3],
                    };
                });
            }
        }
        let mut q: [[&[f64]; RZ_SPECIFIC]; MAX_MATERIALS] = [[&[]; RZ_SPECIFIC]; MAX_MATERIALS];
        for (qm, f) in q.iter_mut().zip(&self.cells.materials) {
            let s = &f.stress;
            *qm = [
                &f.energy[..],
                &f.plastic_strain[..],
                &f.temperature[..],
                &s[0][..],
                &s[1][..],
                &s[2][..],
                &s[3][..],
            ];
        }
        let view = Sweep {
            g,
            d,
            dt,
            nm,
            eps: self.settings.cutoff_fraction,
            bnd: self.boundaries.face(d, 0),
            bnd_hi: self.boundaries.face(d, 1),
            mv: &rs.mesh_velocity,
            vol: &sc.lag_vol,
            mass: &sc.lag_mass,
            q,
            void: &sc.void_vol,
            line: &rs.line,
            xc: &rs.xc[d],
            wl: &self.wl,
        };
        let (nl, nt) = if d == 0 { (nr + 1, nz) } else { (nz + 1, nr) };
        // Faces: index l + nl t along r, t + nr l along z (so both are the face's own index).
        let faces = &mut rs.faces[..nl * nt];
        faces.par_iter_mut().enumerate().for_each(|(f, out)| {
            let (l, t) = if d == 0 {
                (f % nl, f / nl)
            } else {
                (f / nr, f % nr)
            };
            view.face(l, t, out);
        });
        let faces = &rs.faces;
        let nc = nr * nz;
        rs.next[..nc]
            .par_iter_mut()
            .enumerate()
            .for_each(|(c, out)| {
                let (i, k) = (c % nr, c / nr);
                let (lo, hi) = if d == 0 {
                    let f = i + (nr + 1) * k;
                    (f, f + 1)
                } else {
                    (c, c + nr)
                };
                view.update(c, &faces[lo], &faces[hi], out);
            });
        // Outflow ledger through the end faces, in face order.
        for t in 0..nt {
            for (side, l) in [(0usize, 0usize), (1, nl - 1)] {
                if matches!(
                    self.boundaries.face(d, side),
                    None | Some(Boundary::Symmetry) | Some(Boundary::Fixed)
                ) {
                    continue;
                }
                let f = if d == 0 { l + nl * t } else { t + nr * l };
                let face = &faces[f];
                let sign = if side == 0 { -1.0 } else { 1.0 };
                for m in 0..nm {
                    self.ledger.outflow_mass[m] += sign * face.m[m];
                    self.ledger.outflow_internal += sign * face.q[m][0];
                }
            }
        }
        let views = field_views(&mut sc.lag_vol, &mut sc.lag_mass, &mut self.cells.materials);
        let next = &rs.next[..nc];
        // Each task owns one chunk of `CHUNK` cells of every field it writes (`par_chunks`).
        let pieces = (
            (views, &mut sc.void_vol[..nc]),
            (
                (&mut rs.flux_lo[..nc], &mut rs.flux_hi[..nc]),
                &mut rs.cell_mass_new[..nc],
            ),
        );
        par_chunks(pieces, nc, CHUNK).for_each(|(ch, ((mut views, void), ((flo, fhi), cmn)))| {
            let first = ch * CHUNK;
            for (x, n) in next[first..first + void.len()].iter().enumerate() {
                let mut mt = 0.0;
                for (m, w) in views.iter_mut().take(nm).enumerate() {
                    w.vol[x] = n.vol[m];
                    w.mass[x] = n.mass[m];
                    mt += n.mass[m];
                    w.set_specific(x, &n.q[m]);
                }
                void[x] = n.void;
                flo[x] = n.flo;
                fhi[x] = n.fhi;
                cmn[x] = mt;
            }
        });
    }

    /// Final fractions `φ_m = V_m / Σ V` and densities `ρ_m = M_m / (φ_m V)`.
    fn finish_cells(&mut self) {
        let g = &self.grid;
        let nr = g.cells()[0];
        let nm = self.materials.len();
        let sc = &self.scratch;
        let mats = &self.materials;
        let cells = &mut self.cells;
        let nc = cells.void_fraction.len();
        let mut views: [FinishViews; MAX_MATERIALS] = Default::default();
        for (w, f) in views.iter_mut().zip(cells.materials.iter_mut()) {
            *w = (
                (&mut f.volume_fraction[..nc], &mut f.density[..nc]),
                &mut f.failed[..nc],
            );
        }
        // Each task owns one chunk of `CHUNK` cells of every field it writes (`par_chunks`).
        par_chunks((&mut cells.void_fraction[..], views), nc, CHUNK).for_each(
            |(ch, (void, mut views))| {
                let first = ch * CHUNK;
                for (x, void) in void.iter_mut().enumerate() {
                    let c = first + x;
                    let v = g.cell_volume(c % nr, c / nr);
                    let vtot: f64 = sc.void_vol[c] + sc.lag_vol.iter().map(|lv| lv[c]).sum::<f64>();
                    let mut filled = 0.0;
                    for (m, ((phi_w, rho_w), failed_w)) in views.iter_mut().take(nm).enumerate() {
                        let (vm, mm) = (sc.lag_vol[m][c], sc.lag_mass[m][c]);
                        if vtot > 0.0 && vm > 0.0 && mm > 0.0 {
                            let phi = vm / vtot;
                            phi_w[x] = phi;
                            rho_w[x] = mm / (phi * v);
                            filled += phi;
                        } else {
                            phi_w[x] = 0.0;
                            rho_w[x] = mats[m].density;
                            failed_w[x] = false;
                        }
                    }
                    *void = (1.0 - filled).max(0.0);
                }
            },
        );
    }
}

/// Volume fraction, density and failure flag of one material over one task's chunk of
/// cells, written by the final pass.
type FinishViews<'a> = ((&'a mut [f64], &'a mut [f64]), &'a mut [bool]);

/// `½ Σ m |v|²` (J).
fn kinetic(m: &[f64], v: &[[f64; 2]]) -> f64 {
    m.iter()
        .zip(v)
        .map(|(m, v)| 0.5 * m * (v[0] * v[0] + v[1] * v[1]))
        .sum()
}
