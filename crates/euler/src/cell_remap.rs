//! Remap of the cell quantities back onto the fixed grid (Benson 1992, §4: directionally
//! split advection), one sweep per axis, the order alternating between steps
//! (x y z, then z y x).
//!
//! In a sweep along `d` the volume through a face is `Φ = ū dt A` with `ū` the mean
//! Lagrangian velocity of the face's four nodes, the same velocities whose divergence
//! set the Lagrangian volumes, so after the three sweeps every cell holds exactly its own
//! volume again. The donor cell gives each material its share of `Φ`: the whole flux
//! in a pure cell, the part of the fluxed slab on the material side of the Youngs plane
//! in a mixed cell ([`crate::youngs_plic`]), the void takes the rest. Mass follows with
//! the donor's density, and each specific quantity (energy, plastic strain, temperature,
//! deviatoric stress) with the mass flux, both from van Leer limited slopes evaluated at
//! the centroid of the fluxed part (in volume, then mass, coordinates), so the scheme is
//! second order in smooth regions and monotone at jumps. Each face flux is computed
//! once and subtracted from one cell as it is added to the other, so mass is conserved
//! to round-off with no scatter.
//!
//! # Loops
//!
//! A sweep along x gives each rayon task a plane of x-rows: it computes a row's faces into
//! one row of face records, then updates the row's cells. A sweep along y or z gives each
//! task the plane of constant z or y, marched row by row so that the inner loop runs along
//! x in memory order, holding the face records of the current and the next row of faces.
//! Every face is computed once, while the donor's neighbours are still in cache, and the
//! end faces are kept for the outflow ledger. The records are stored by field, so the
//! vector kernels of `pure_rows` take several faces or cells of one material at
//! a time; the scalar kernels take the rest. The kernels are monomorphised over the number
//! of materials. A cell through which nothing flows is copied to the next buffer, once per
//! step: the next sweep finds it in both buffers.

use rayon::prelude::*;

use coldspray_simd::dispatch;

use crate::boundary::{Boundaries, Boundary};
use crate::error::EulerError;
use crate::geometry::Geometry;
use crate::par::{Shared, chunked_sum, par_rows};
use crate::pure_rows::{self, FaceRow, LANES, Lane, PureInput, PureOutput, Records, SideGeometry};
use crate::quiet::Quiet;
use crate::solver::{DIAG, EulerSolver, StableStep, coupling_fields};
use crate::state::{MAX_MATERIALS, SPECIFIC};
use crate::van_leer::van_leer_slope;
use crate::youngs_plic::{Plane, YOUNGS_WEIGHTS};

/// Packed record of what crosses one face in one sweep, signed along `+d`:
/// `[Φ (m³), void volume (m³), total mass (kg)]`, then per material
/// `[volume (m³), mass (kg), mass × each specific quantity]`. Written in place (no
/// large temporaries).
pub(crate) mod packed {
    use crate::state::SPECIFIC;

    /// Total volume.
    pub const PHI: usize = 0;
    /// Void volume.
    pub const VOID: usize = 1;
    /// Total mass.
    pub const MASS: usize = 2;
    /// Record length for `nm` materials.
    #[inline]
    pub fn len(nm: usize) -> usize {
        3 + nm * (2 + SPECIFIC)
    }
    /// Offset of material `m`'s volume; its mass follows, then the specific fluxes.
    #[inline]
    pub fn mat(m: usize) -> usize {
        3 + m * (2 + SPECIFIC)
    }
}

/// A material filling at least this fraction of a cell fills it: the cell is pure for it,
/// with no Youngs plane, and the donor gives it the whole flux (scalar and vector kernels).
pub(crate) const FULL: f64 = 1.0 - 1e-12;

/// Whether a cell with volume fraction `f` of a material is mixed: it then has a Youngs
/// plane for the material, which the donor reads ([`SweepView::face_flux`]).
#[inline]
fn is_mixed(f: f64) -> bool {
    f > 0.0 && f < FULL
}

/// Read-only view of the state a sweep needs.
#[derive(Clone, Copy)]
pub(crate) struct SweepView<'a> {
    pub geo: &'a Geometry,
    pub bnd: &'a Boundaries,
    pub d: usize,
    /// The two other axes, `(d + 1) % 3` and `(d + 2) % 3`.
    pub d1: usize,
    pub d2: usize,
    /// Node strides along `d1` and `d2`, cell stride along `d`.
    pub node_s1: usize,
    pub node_s2: usize,
    pub cell_s: usize,
    pub dt: f64,
    pub nm: usize,
    pub eps: f64,
    pub uvel: &'a [[f64; 3]],
    pub vol: [&'a [f64]; MAX_MATERIALS],
    pub mass: [&'a [f64]; MAX_MATERIALS],
    pub q: [[&'a [f64]; SPECIFIC]; MAX_MATERIALS],
    pub plane: [&'a [[f64; 4]]; MAX_MATERIALS],
    pub void: &'a [f64],
}

impl SweepView<'_> {
    /// The fields of the one material, for the vector kernels.
    fn pure_input(&self) -> PureInput<'_> {
        PureInput {
            vol: self.vol[0],
            mass: self.mass[0],
            void: self.void,
            q: self.q[0],
            uvel: self.uvel,
            s1: self.node_s1,
            s2: self.node_s2,
            d: self.d,
            dt: self.dt,
            eps: self.eps,
        }
    }

    /// Flux through the face whose lower corner node has indices `face` (`face[d]` in
    /// `0..=n_d`), packed into `out` (see [`packed`]).
    pub(crate) fn face_flux<const NM: usize>(&self, face: [usize; 3], out: &mut [f64]) {
        debug_assert_eq!(NM, self.nm);
        out.fill(0.0);
        let (geo, d, d1, d2) = (self.geo, self.d, self.d1, self.d2);
        let nb = geo.node(face);
        let (s1, s2) = (self.node_s1, self.node_s2);
        let u = 0.25
            * (self.uvel[nb][d]
                + self.uvel[nb + s1][d]
                + self.uvel[nb + s2][d]
                + self.uvel[nb + s1 + s2][d]);
        let area = geo.h[d1][face[d1]] * geo.h[d2][face[d2]];
        let phi = u * self.dt * area;
        if phi == 0.0 {
            return;
        }
        let l = face[d];
        let nd = geo.n[d];
        if l == 0 || l == nd {
            let side = usize::from(l == nd);
            let mut inner = face;
            if l == nd {
                inner[d] = nd - 1;
            }
            let outward = (l == 0 && phi < 0.0) || (l == nd && phi > 0.0);
            match self.bnd.face(d, side) {
                Boundary::Symmetry | Boundary::Fixed => {}
                Boundary::Outflow => {
                    if outward {
                        self.donor::<NM>(inner, l == nd, phi, out)
                    } else {
                        out[packed::PHI] = phi;
                        out[packed::VOID] = phi;
                    }
                }
                Boundary::NonReflecting => {
                    if outward {
                        self.donor::<NM>(inner, l == nd, phi, out)
                    } else {
                        self.ghost::<NM>(inner, phi, out)
                    }
                }
            }
        } else {
            let mut donor = face;
            if phi > 0.0 {
                donor[d] = l - 1;
            }
            self.donor::<NM>(donor, phi > 0.0, phi, out)
        }
    }

    /// Inflow from outside a non-reflecting face: the boundary cell's own mixture, first order.
    fn ghost<const NM: usize>(&self, ijk: [usize; 3], phi: f64, out: &mut [f64]) {
        let c = self.geo.cell(ijk);
        let vtot = self.void[c] + (0..NM).map(|m| self.vol[m][c]).sum::<f64>();
        out[packed::PHI] = phi;
        if vtot.is_nan() || vtot <= 0.0 {
            out[packed::VOID] = phi;
            return;
        }
        out[packed::VOID] = phi * self.void[c] / vtot;
        for m in 0..NM {
            let vm = self.vol[m][c];
            if vm <= 0.0 {
                continue;
            }
            let fl = phi * vm / vtot;
            let mu = fl * self.mass[m][c] / vm;
            let o = packed::mat(m);
            out[o] = fl;
            out[o + 1] = mu;
            for k in 0..SPECIFIC {
                out[o + 2 + k] = mu * self.q[m][k][c];
            }
            out[packed::MASS] += mu;
        }
    }

    /// Outflow of the donor cell `ijk` through its upper (`upper`) or lower face.
    fn donor<const NM: usize>(&self, ijk: [usize; 3], upper: bool, phi: f64, out: &mut [f64]) {
        let (geo, d, nm) = (self.geo, self.d, NM);
        let c = geo.cell(ijk);
        let a = phi.abs();
        let sgn = phi.signum();
        let void = self.void[c];
        let vtot = void + (0..nm).map(|m| self.vol[m][c]).sum::<f64>();
        out[packed::PHI] = phi;
        if vtot.is_nan() || vtot <= 0.0 {
            out[packed::VOID] = phi;
            return;
        }
        let s = (a / vtot).min(1.0);
        let h = geo.size(ijk);
        let vg = h[0] * h[1] * h[2];
        let mut fl = [0.0; NM];
        for m in 0..nm {
            let vm = self.vol[m][c];
            if vm <= 0.0 {
                continue;
            }
            let f = vm / vtot;
            let p = self.plane[m][c];
            fl[m] = if f >= FULL || p[0].is_nan() {
                f * a
            } else {
                let plane = Plane {
                    normal: [p[0], p[1], p[2]],
                    alpha: p[3],
                };
                let mut lo = [0.0; 3];
                let mut hi = h;
                if upper {
                    lo[d] = h[d] * (1.0 - s);
                } else {
                    hi[d] = h[d] * s;
                }
                (plane.volume_in(lo, hi) / vg * vtot).min(vm)
            };
        }
        let sum: f64 = fl.iter().sum();
        let mut fvoid = a - sum;
        if fvoid < 0.0 {
            let k = a / sum;
            for x in fl.iter_mut() {
                *x *= k;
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
        out[packed::VOID] = sgn * fvoid;
        let stride = self.cell_s;
        let has_l = ijk[d] > 0;
        let has_r = ijk[d] + 1 < geo.n[d];
        let inv_dxc = &geo.inv_dxc[d];
        let dir = if upper { 1.0 } else { -1.0 };
        for m in 0..nm {
            if fl[m] <= 0.0 {
                continue;
            }
            let o = packed::mat(m);
            let vm = self.vol[m][c];
            let mm = self.mass[m][c];
            if mm <= 0.0 {
                out[o] = sgn * fl[m];
                continue;
            }
            let present = |cc: usize| self.vol[m][cc] > self.eps * vg && self.mass[m][cc] > 0.0;
            // Both neighbours must hold the material for a slope; otherwise first order.
            let nbrs = if has_l && has_r && present(c - stride) && present(c + stride) {
                Some((c - stride, c + stride))
            } else {
                None
            };
            let (inv_l, inv_r) = if nbrs.is_some() {
                (inv_dxc[ijk[d]], inv_dxc[ijk[d] + 1])
            } else {
                (0.0, 0.0)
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
            let rho_f = (rho + slope * (1.0 - r) * 0.5 * h[d] * dir).max(0.0);
            let mu = (fl[m] * rho_f).min(mm);
            let rm = mu / mm;
            let off = (1.0 - rm) * 0.5 * h[d] * dir;
            out[o] = sgn * fl[m];
            out[o + 1] = sgn * mu;
            out[packed::MASS] += sgn * mu;
            let smu = sgn * mu;
            let out_q = &mut out[o + 2..o + 2 + SPECIFIC];
            match nbrs {
                Some((cl, cr)) => {
                    debug_assert!(cl < c && c < cr && cr < self.void.len());
                    for (k, f) in out_q.iter_mut().enumerate() {
                        let q = self.q[m][k];
                        // SAFETY: cl < c < cr are cells of the grid (checked above in
                        // debug builds), and every q array holds one entry per cell.
                        let (ql, qc, qr) = unsafe {
                            (
                                *q.get_unchecked(cl),
                                *q.get_unchecked(c),
                                *q.get_unchecked(cr),
                            )
                        };
                        let sl = van_leer_slope((qc - ql) * inv_l, (qr - qc) * inv_r);
                        *f = smu * (qc + sl * off);
                    }
                }
                None => {
                    for (k, f) in out_q.iter_mut().enumerate() {
                        let qc = self.q[m][k][c];
                        *f = smu * (qc + 0.0 * off);
                    }
                }
            }
        }
    }
}

/// The lines of a sweep along `d` grouped into sheets, one per task: `(width, count)`.
/// Along x each x-row is a sheet of one line; along y (z) a sheet is the plane of
/// constant z (y), marched row by row, so the inner loop runs along x in memory order.
pub(crate) fn sheets(n: [usize; 3], d: usize) -> (usize, usize) {
    match d {
        0 => (1, n[1] * n[2]),
        1 => (n[0], n[2]),
        _ => (n[0], n[1]),
    }
}

/// Largest number of lines of a sweep over the three axes (the largest face plane):
/// what the per-line buffers of the sweeps are sized for.
pub(crate) fn max_lines(n: [usize; 3]) -> usize {
    (0..3)
        .map(|d| {
            let (w, t) = sheets(n, d);
            w * t
        })
        .max()
        .unwrap_or(0)
}

/// Face-record buffer length of the sweeps: two rows of faces per sheet, the largest over
/// the three axes.
pub(crate) fn face_buffer_len(n: [usize; 3], nm: usize) -> usize {
    2 * max_lines(n) * packed::len(nm)
}

/// Mass and internal energy of each material through one end face of a sweep.
pub(crate) type EndFlux = [f64; 2 * MAX_MATERIALS];

/// Where a sweep writes the next state of every cell (each cell by one task).
struct SweepOut<'a> {
    nvol: [Option<Shared<'a, f64>>; MAX_MATERIALS],
    nmass: [Option<Shared<'a, f64>>; MAX_MATERIALS],
    nq: [[Option<Shared<'a, f64>>; SPECIFIC]; MAX_MATERIALS],
    nvoid: Shared<'a, f64>,
    flo: Shared<'a, f64>,
    fhi: Shared<'a, f64>,
    cmn: Shared<'a, f64>,
    touched: Shared<'a, bool>,
    /// Whether the cell was copied unchanged in this sweep (read: in the previous one).
    copied: Shared<'a, bool>,
    /// First sweep of the step: the Lagrangian phase has changed the current buffers,
    /// so the copies of the previous step are stale.
    first: bool,
}

impl<'a> SweepOut<'a> {
    /// Where the vector kernels write, for one material.
    fn pure_output(&self) -> PureOutput<'a> {
        PureOutput {
            vol: self.nvol[0].unwrap(),
            mass: self.nmass[0].unwrap(),
            q: std::array::from_fn(|k| self.nq[0][k].unwrap()),
            void: self.nvoid,
            flo: self.flo,
            fhi: self.fhi,
            cmn: self.cmn,
            touched: self.touched,
            copied: self.copied,
        }
    }

    /// New state of cell `ijk` from the records of its lower and upper faces along the
    /// sweep: conserved volumes and masses, specific quantities from the mass-weighted
    /// fluxes, clamped to the range of the cell and its two neighbours along the sweep.
    fn update<const NM: usize>(&self, view: &SweepView, ijk: [usize; 3], lo: &[f64], hi: &[f64]) {
        let (geo, d, nm) = (view.geo, view.d, NM);
        let c = geo.cell(ijk);
        // SAFETY (all writes below): cell c is updated by this task only.
        unsafe {
            if lo[packed::PHI] == 0.0 && hi[packed::PHI] == 0.0 {
                // Nothing crosses: the next state is this one. A cell copied in the
                // previous sweep of the step already holds it in both buffers.
                if self.copied.read(c) && !self.first {
                    return;
                }
                self.copied.write(c, true);
                let mut mt = 0.0;
                for m in 0..nm {
                    self.nvol[m].as_ref().unwrap().write(c, view.vol[m][c]);
                    self.nmass[m].as_ref().unwrap().write(c, view.mass[m][c]);
                    mt += view.mass[m][c];
                    for k in 0..SPECIFIC {
                        self.nq[m][k].as_ref().unwrap().write(c, view.q[m][k][c]);
                    }
                }
                self.nvoid.write(c, view.void[c]);
                self.flo.write(c, 0.0);
                self.fhi.write(c, 0.0);
                self.cmn.write(c, mt);
                return;
            }
            self.touched.write(c, true);
            self.copied.write(c, false);
            let stride = view.cell_s;
            let mut mt = 0.0;
            for m in 0..nm {
                let o = packed::mat(m);
                let v_new = (view.vol[m][c] + lo[o] - hi[o]).max(0.0);
                let mass = view.mass[m];
                let m_old = mass[c];
                let m_new = (m_old + lo[o + 1] - hi[o + 1]).max(0.0);
                self.nvol[m].as_ref().unwrap().write(c, v_new);
                self.nmass[m].as_ref().unwrap().write(c, m_new);
                mt += m_new;
                let moved = lo[o + 1] != 0.0 || hi[o + 1] != 0.0;
                // The cells whose values bound the result: those holding mass.
                let take_c = m_old > 0.0;
                let take_l = ijk[d] > 0 && mass[c - stride] > 0.0;
                let take_r = ijk[d] + 1 < geo.n[d] && mass[c + stride] > 0.0;
                let (lo_q, hi_q) = (&lo[o + 2..o + 2 + SPECIFIC], &hi[o + 2..o + 2 + SPECIFIC]);
                let update = m_new > 0.0 && moved;
                for k in 0..SPECIFIC {
                    let q = view.q[m][k];
                    let qc = q[c];
                    let val = if update {
                        let raw = (m_old * qc + lo_q[k] - hi_q[k]) / m_new;
                        let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
                        if take_c {
                            (a, b) = (a.min(qc), b.max(qc));
                        }
                        // The neighbours are taken only inside the grid.
                        if take_l {
                            let ql = *q.get_unchecked(c - stride);
                            (a, b) = (a.min(ql), b.max(ql));
                        }
                        if take_r {
                            let qr = *q.get_unchecked(c + stride);
                            (a, b) = (a.min(qr), b.max(qr));
                        }
                        if a <= b { raw.clamp(a, b) } else { raw }
                    } else {
                        qc
                    };
                    self.nq[m][k].as_ref().unwrap().write(c, val);
                }
            }
            self.nvoid.write(
                c,
                (view.void[c] + lo[packed::VOID] - hi[packed::VOID]).max(0.0),
            );
            self.flo.write(c, lo[packed::MASS]);
            self.fhi.write(c, hi[packed::MASS]);
            self.cmn.write(c, mt);
        }
    }
}

/// Longest face record (see [`packed`]).
const RECORD_MAX: usize = 3 + MAX_MATERIALS * (2 + SPECIFIC);

/// Pass C of a sweep. A sweep along x gives each task a plane of x-rows, and it computes
/// a row's faces into one row of records, then updates its cells. A sweep along y or z
/// gives each task a sheet of lines (see [`sheets`]), and it marches along the sweep axis
/// holding the records of the current and the next row of faces, so every face is
/// computed once and its donor's neighbours are still in cache. The records are stored by
/// field (field `f` of face `x` of a row at `f · width + x`), so the vector kernels of
/// `pure_rows` read and write them in memory order; they take the faces and cells
/// of one material away from the grid ends, the scalar kernels the rest. The rows of cells
/// the step skips (`skip`, per x-row) are not updated, and a face between two of them is
/// not computed (nothing crosses it); the end faces always are, for the ledger.
fn march<const NM: usize>(
    view: &SweepView,
    out: &SweepOut,
    skip: &[bool],
    lanes: bool,
    faces: &mut [f64],
    ends: &Shared<EndFlux>,
) {
    let (geo, d) = (view.geo, view.d);
    let (d1, d2) = (view.d1, view.d2);
    let plane = geo.n[d1] * geo.n[d2];
    // Keep what leaves through the end faces for the ledger, by face position.
    let keep = |side: usize, face: [usize; 3], rec: &[f64]| {
        let mut e = [0.0; 2 * MAX_MATERIALS];
        for m in 0..NM {
            let o = packed::mat(m);
            e[2 * m] = rec[o + 1];
            e[2 * m + 1] = rec[o + 2];
        }
        // SAFETY: each end face belongs to one line, marched by one task.
        unsafe { ends.write(side * plane + face[d1] + geo.n[d1] * face[d2], e) };
    };
    let plen = packed::len(NM);
    // The scalar kernels on records stored by field.
    let face = |ijk: [usize; 3], rec: &mut [f64], stride: usize, x: usize| {
        let mut r = [0.0; RECORD_MAX];
        view.face_flux::<NM>(ijk, &mut r[..plen]);
        for (f, v) in r[..plen].iter().enumerate() {
            rec[f * stride + x] = *v;
        }
        r
    };
    let update = |ijk: [usize; 3], lo: &Records, hi: &Records, x: usize| {
        let (mut a, mut b) = ([0.0; RECORD_MAX], [0.0; RECORD_MAX]);
        for f in 0..plen {
            a[f] = lo.rec[f * lo.stride + lo.at + x];
            b[f] = hi.rec[f * hi.stride + hi.at + x];
        }
        out.update::<NM>(view, ijk, &a[..plen], &b[..plen]);
    };
    let pure = (NM == 1 && lanes).then(|| view.pure_input());
    let pure_out = pure.as_ref().map(|_| out.pure_output());
    let n = geo.n;
    let (h, inv) = (&geo.h, &geo.inv_dxc);
    let groups = |count: usize| count / LANES;
    if d == 0 {
        let rw = n[0] + 1;
        faces[..n[2] * rw * plen]
            .par_chunks_mut(rw * plen)
            .with_max_len(1)
            .enumerate()
            .for_each(|(k, rec)| {
                dispatch(
                    #[inline(always)]
                    || {
                        for j in 0..n[1] {
                            let ijk = |i: usize| [i, j, k];
                            for (side, l) in [(0, 0), (1, n[0])] {
                                let r = face(ijk(l), rec, rw, l);
                                keep(side, ijk(l), &r[..plen]);
                            }
                            if skip[j + n[1] * k] {
                                continue;
                            }
                            // Faces 2 ..= n − 2 `LANES` at a time, lane x at face 2 + x.
                            let fast = groups(n[0].saturating_sub(3));
                            let mut l = 1;
                            // (A row too short for one group of lanes takes the scalar faces only:
                            // the lanes' row slices below start past its end.)
                            if let Some(inp) = pure.as_ref().filter(|_| fast > 0) {
                                let side = |c: usize| SideGeometry {
                                    hx: Lane::Row(&h[0][c..]),
                                    hd: Lane::Row(&h[0][c..]),
                                    p: h[1][j],
                                    q: h[2][k],
                                    inv_l: Lane::Row(&inv[0][c..]),
                                    inv_r: Lane::Row(&inv[0][c + 1..]),
                                };
                                let row = FaceRow {
                                    c0: geo.cell([1, j, k]),
                                    s: 1,
                                    n0: geo.node([2, j, k]),
                                    area_x: Lane::Same(1.0),
                                    area: h[1][j] * h[2][k],
                                    below: side(1),
                                    above: side(2),
                                };
                                while l < 2 {
                                    face(ijk(l), rec, rw, l);
                                    l += 1;
                                }
                                for g in 0..fast {
                                    let x = LANES * g;
                                    let left = pure_rows::faces_lanes(inp, &row, x, rec, rw, 2);
                                    for b in 0..LANES {
                                        if left & (1 << b) != 0 {
                                            face(ijk(2 + x + b), rec, rw, 2 + x + b);
                                        }
                                    }
                                }
                                l = 2 + LANES * fast;
                            }
                            while l < n[0] {
                                face(ijk(l), rec, rw, l);
                                l += 1;
                            }
                            // Cells 1 ..= n − 2 `LANES` at a time where something crosses.
                            let lo = Records {
                                rec,
                                stride: rw,
                                at: 0,
                            };
                            let hi = Records {
                                rec,
                                stride: rw,
                                at: 1,
                            };
                            let mut i = 0;
                            if let (Some(inp), Some(po)) = (&pure, &pure_out) {
                                let (lo1, hi1) = (Records { at: 1, ..lo }, Records { at: 2, ..lo });
                                update(ijk(0), &lo, &hi, 0);
                                let c0 = geo.cell([1, j, k]);
                                for g in 0..groups(n[0].saturating_sub(2)) {
                                    let x = LANES * g;
                                    if pure_rows::all_cross(&lo1, &hi1, x) {
                                        // SAFETY: this row is this task's, and cell x + LANES ≤ n − 1.
                                        unsafe {
                                            pure_rows::update_lanes(inp, po, c0, 1, x, &lo1, &hi1)
                                        };
                                    } else {
                                        for b in 0..LANES {
                                            update(ijk(1 + x + b), &lo, &hi, 1 + x + b);
                                        }
                                    }
                                }
                                i = 1 + LANES * groups(n[0].saturating_sub(2));
                            }
                            while i < n[0] {
                                update(ijk(i), &lo, &hi, i);
                                i += 1;
                            }
                        }
                    },
                )
            });
        return;
    }
    let (width, tasks) = sheets(n, d);
    let cs = geo.cell_stride(d);
    let other = 3 - d;
    faces[..tasks * 2 * width * plen]
        .par_chunks_mut(2 * width * plen)
        .with_max_len(1)
        .enumerate()
        .for_each(|(t, buf)| {
            dispatch(
                #[inline(always)]
                || {
                    let (mut lo, mut hi) = buf.split_at_mut(width * plen);
                    let ijk = |x: usize, l: usize| -> [usize; 3] {
                        if d == 1 { [x, l, t] } else { [x, t, l] }
                    };
                    // The faces of row `l`: `LANES` at a time away from the grid ends.
                    let face_row = |l: usize, rec: &mut [f64]| {
                        let mut x = 0;
                        if let Some(inp) = pure.as_ref().filter(|_| l >= 2 && l + 2 <= n[d]) {
                            let side = |c: usize| {
                                let (p, q) = if d == 1 {
                                    (h[1][c], h[2][t])
                                } else {
                                    (h[1][t], h[2][c])
                                };
                                SideGeometry {
                                    hx: Lane::Row(&h[0]),
                                    hd: Lane::Same(h[d][c]),
                                    p,
                                    q,
                                    inv_l: Lane::Same(inv[d][c]),
                                    inv_r: Lane::Same(inv[d][c + 1]),
                                }
                            };
                            let row = FaceRow {
                                c0: geo.cell(ijk(0, l - 1)),
                                s: cs,
                                n0: geo.node(ijk(0, l)),
                                area_x: Lane::Row(&h[0]),
                                area: h[other][t],
                                below: side(l - 1),
                                above: side(l),
                            };
                            for g in 0..groups(width) {
                                let x0 = LANES * g;
                                let left = pure_rows::faces_lanes(inp, &row, x0, rec, width, 0);
                                for b in 0..LANES {
                                    if left & (1 << b) != 0 {
                                        face(ijk(x0 + b, l), rec, width, x0 + b);
                                    }
                                }
                            }
                            x = LANES * groups(width);
                        }
                        for x in x..width {
                            let r = face(ijk(x, l), rec, width, x);
                            if l == 0 || l == n[d] {
                                keep(usize::from(l == n[d]), ijk(x, l), &r[..plen]);
                            }
                        }
                    };
                    face_row(0, lo);
                    // Whether the step skips the cells at position `l` along the sweep.
                    let skipped = |l: usize| Quiet::in_sweep(skip, n[1], d, t, l);
                    for l in 0..n[d] {
                        let (this, last) = (!skipped(l), l + 1 == n[d]);
                        if this || last || !skipped(l + 1) {
                            face_row(l + 1, hi);
                        }
                        if this {
                            let a = Records {
                                rec: lo,
                                stride: width,
                                at: 0,
                            };
                            let b = Records {
                                rec: hi,
                                stride: width,
                                at: 0,
                            };
                            let mut x = 0;
                            if let (Some(inp), Some(po)) = (&pure, &pure_out) {
                                if l >= 1 && l + 2 <= n[d] {
                                    let c0 = geo.cell(ijk(0, l));
                                    for g in 0..groups(width) {
                                        let x0 = LANES * g;
                                        if pure_rows::all_cross(&a, &b, x0) {
                                            // SAFETY: this row is this task's, the neighbours
                                            // along the sweep are inside the grid.
                                            unsafe {
                                                pure_rows::update_lanes(inp, po, c0, cs, x0, &a, &b)
                                            };
                                        } else {
                                            for x in x0..x0 + LANES {
                                                update(ijk(x, l), &a, &b, x);
                                            }
                                        }
                                    }
                                    x = LANES * groups(width);
                                }
                            }
                            for x in x..width {
                                update(ijk(x, l), &a, &b, x);
                            }
                        }
                        std::mem::swap(&mut lo, &mut hi);
                    }
                },
            )
        });
}

/// Youngs' 27-cell gradient of `frac` at cell `ijk` (1/m), zero-gradient at the grid edges.
pub(crate) fn youngs_gradient(geo: &Geometry, frac: &[f64], ijk: [usize; 3]) -> [f64; 3] {
    let mut g = [0.0; 3];
    for d in 0..3 {
        let (d1, d2) = ((d + 1) % 3, (d + 2) % 3);
        let il = ijk[d].saturating_sub(1);
        let ir = (ijk[d] + 1).min(geo.n[d] - 1);
        if il == ir {
            continue;
        }
        let dx = geo.xc[d][ir] - geo.xc[d][il];
        let mut acc = 0.0;
        for (o1, w1) in YOUNGS_WEIGHTS.iter().enumerate() {
            let j1 = (ijk[d1] + o1).saturating_sub(1).min(geo.n[d1] - 1);
            for (o2, w2) in YOUNGS_WEIGHTS.iter().enumerate() {
                let j2 = (ijk[d2] + o2).saturating_sub(1).min(geo.n[d2] - 1);
                let mut a = [0usize; 3];
                a[d1] = j1;
                a[d2] = j2;
                a[d] = ir;
                let fr = frac[geo.cell(a)];
                a[d] = il;
                let fl = frac[geo.cell(a)];
                acc += w1 * w2 * (fr - fl);
            }
        }
        g[d] = acc / dx;
    }
    g
}

impl EulerSolver {
    /// The remap of one step (after [`Self::lagrangian_phase`]): three split sweeps of the
    /// cell quantities and of the nodal momentum, then the new volume fractions
    /// `φ_m = V_m / Σ V` and densities `ρ_m = M_m / (φ_m V)`. Returns the stable step.
    pub fn remap(&mut self) -> Result<StableStep, EulerError> {
        let dt = self.pending.take().ok_or(EulerError::PhaseOrder(
            "remap called without a Lagrangian phase",
        ))?;
        let nn = self.geo.node_count();
        // The sweeps' mesh velocities, and the kinetic energy before the remap, in one pass.
        let ke0 = {
            let (m, v) = (&self.nodes.mass, &self.nodes.velocity);
            let mesh = Shared::new(&mut self.scratch.mesh_velocity);
            chunked_sum(nn, &mut self.scratch.partials2, |n| {
                let w = v[n];
                // SAFETY: node n is written by this task only.
                unsafe { mesh.write(n, w) };
                [0.5 * m[n] * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]), 0.0]
            })[0]
        };
        let outflow_ke0 = self.ledger.outflow_kinetic;
        let order = if self.cycle % 2 == 0 {
            [0, 1, 2]
        } else {
            [2, 1, 0]
        };
        for (k, d) in order.into_iter().enumerate() {
            self.sweep_cells(d, dt, k == 0);
            self.sweep_momentum(d, k == 0);
        }
        self.finish_cells();
        std::mem::swap(&mut self.nodes.mass, &mut self.scratch.node_mass_new);
        // Re-apply the kinematic constraints, recording the impulse.
        let constraint = &self.constraint;
        let mass = &self.nodes.mass;
        let vel = Shared::new(&mut self.nodes.velocity);
        let imp = chunked_sum(nn, &mut self.scratch.partials, |n| {
            let mut out = [0.0; DIAG];
            if constraint[n].iter().any(|&b| b) {
                // SAFETY: node n is read and written by this task only.
                let mut v = unsafe { vel.read(n) };
                for i in 0..3 {
                    if constraint[n][i] {
                        out[i] = -mass[n] * v[i];
                        out[3] += 0.5 * mass[n] * v[i] * v[i];
                        v[i] = 0.0;
                    }
                }
                unsafe { vel.write(n, v) };
            }
            // The kinetic energy after the remap, summed as `kinetic_energy` does.
            let w = unsafe { vel.read(n) };
            out[4] = 0.5 * mass[n] * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
            out
        });
        for i in 0..3 {
            self.ledger.boundary_impulse[i] += imp[i];
        }
        self.ledger.constraint_kinetic += imp[3];
        let ke1 = imp[4];
        self.ledger.remap_kinetic_loss +=
            ke0 - ke1 - (self.ledger.outflow_kinetic - outflow_ke0) - imp[3];
        self.time += dt;
        self.previous_dt = dt;
        self.cycle += 1;
        Ok(self.last_stable)
    }

    /// One sweep of all cell quantities along `d` (`first` of the step or not).
    fn sweep_cells(&mut self, d: usize, dt: f64, first: bool) {
        let geo = &self.geo;
        let nm = self.materials.len();
        // Pass A: current fractions, and which rows hold a mixed cell.
        {
            let void = &self.scratch.void_vol;
            let mut fr: [Option<Shared<f64>>; MAX_MATERIALS] = [None; MAX_MATERIALS];
            let mut vols: [&[f64]; MAX_MATERIALS] = [&[]; MAX_MATERIALS];
            for (m, r) in self.scratch.remap.iter_mut().enumerate() {
                fr[m] = Some(Shared::new(&mut r.frac));
                vols[m] = &r.vol;
            }
            let (n, quiet) = (geo.n, &self.quiet);
            self.scratch
                .row_mixed
                .par_iter_mut()
                .with_max_len(n[1])
                .enumerate()
                .for_each(|(r, mixed)| {
                    let mut any = false;
                    if !quiet.cell[r] {
                        for c in r * n[0]..(r + 1) * n[0] {
                            let vtot = void[c] + (0..nm).map(|m| vols[m][c]).sum::<f64>();
                            for m in 0..nm {
                                let f = if vtot > 0.0 { vols[m][c] / vtot } else { 0.0 };
                                any |= is_mixed(f);
                                // SAFETY: index c is written by this task only.
                                unsafe { fr[m].as_ref().unwrap().write(c, f) };
                            }
                        }
                    }
                    *mixed = any;
                });
        }
        // Pass B: Youngs planes in mixed cells, a row to a task over the rows that hold
        // one. The donor reads a plane only where the fraction is mixed, so the other
        // cells' entries are left stale.
        let rows = &mut self.scratch.mixed_rows;
        rows.clear();
        rows.extend(
            (self.scratch.row_mixed.iter().enumerate()).filter_map(|(r, &mx)| mx.then_some(r)),
        );
        let rows = &self.scratch.mixed_rows;
        for r in self.scratch.remap.iter_mut() {
            let frac = &r.frac;
            let plane = Shared::new(&mut r.plane);
            rows.par_iter().with_max_len(1).for_each(|&row| {
                let (j, k) = (row % geo.n[1], row / geo.n[1]);
                let first = geo.cell([0, j, k]);
                for i in 0..geo.n[0] {
                    let f = frac[first + i];
                    if is_mixed(f) {
                        let ijk = [i, j, k];
                        let g = youngs_gradient(geo, frac, ijk);
                        let normal = [-g[0], -g[1], -g[2]];
                        let p = match Plane::for_fraction(normal, f, geo.size(ijk)) {
                            Some(pl) => [pl.normal[0], pl.normal[1], pl.normal[2], pl.alpha],
                            None => [f64::NAN; 4],
                        };
                        // SAFETY: the cells of a row are written by its task only.
                        unsafe { plane.write(first + i, p) };
                    }
                }
            });
        }
        // Pass C: fluxes and the update of every cell.
        let mut vol: [&[f64]; MAX_MATERIALS] = [&[]; MAX_MATERIALS];
        let mut mass: [&[f64]; MAX_MATERIALS] = [&[]; MAX_MATERIALS];
        let mut plane: [&[[f64; 4]]; MAX_MATERIALS] = [&[]; MAX_MATERIALS];
        let mut q: [[&[f64]; SPECIFIC]; MAX_MATERIALS] = [[&[]; SPECIFIC]; MAX_MATERIALS];
        let mut nvol: [Option<Shared<f64>>; MAX_MATERIALS] = [None; MAX_MATERIALS];
        let mut nmass: [Option<Shared<f64>>; MAX_MATERIALS] = [None; MAX_MATERIALS];
        let mut nq: [[Option<Shared<f64>>; SPECIFIC]; MAX_MATERIALS] =
            [[None; SPECIFIC]; MAX_MATERIALS];
        for (m, (r, f)) in self
            .scratch
            .remap
            .iter_mut()
            .zip(self.cells.materials.iter())
            .enumerate()
        {
            vol[m] = &r.vol;
            mass[m] = &r.mass;
            plane[m] = &r.plane;
            q[m] = f.specific();
            nvol[m] = Some(Shared::new(&mut r.next_vol));
            nmass[m] = Some(Shared::new(&mut r.next_mass));
            for (k, v) in r.next_q.iter_mut().enumerate() {
                nq[m][k] = Some(Shared::new(v));
            }
        }
        let (d1, d2) = ((d + 1) % 3, (d + 2) % 3);
        let view = SweepView {
            geo,
            bnd: &self.boundaries,
            d,
            d1,
            d2,
            node_s1: geo.node_stride(d1),
            node_s2: geo.node_stride(d2),
            cell_s: geo.cell_stride(d),
            dt,
            nm,
            eps: self.settings.cutoff_fraction,
            uvel: &self.scratch.mesh_velocity,
            vol,
            mass,
            q,
            plane,
            void: &self.scratch.void_vol,
        };
        let out = SweepOut {
            nvol,
            nmass,
            nq,
            nvoid: Shared::new(&mut self.scratch.next_void),
            flo: Shared::new(&mut self.scratch.flux_lo),
            fhi: Shared::new(&mut self.scratch.flux_hi),
            cmn: Shared::new(&mut self.scratch.cell_mass_new),
            touched: Shared::new(&mut self.scratch.touched),
            copied: Shared::new(&mut self.scratch.copied),
            first,
        };
        let faces = &mut self.scratch.faces;
        let ends = Shared::new(&mut self.scratch.end_flux);
        let (skip, lanes) = (&self.quiet.cell, self.vector_kernels);
        match nm {
            1 => march::<1>(&view, &out, skip, lanes, faces, &ends),
            2 => march::<2>(&view, &out, skip, lanes, faces, &ends),
            3 => march::<3>(&view, &out, skip, lanes, faces, &ends),
            _ => march::<MAX_MATERIALS>(&view, &out, skip, lanes, faces, &ends),
        }
        // Boundary ledger: material leaving through the two end planes of this axis, in
        // face order.
        let plane = geo.n[d1] * geo.n[d2];
        for side in 0..2 {
            if matches!(
                self.boundaries.face(d, side),
                Boundary::Symmetry | Boundary::Fixed
            ) {
                continue;
            }
            let sign = if side == 0 { -1.0 } else { 1.0 };
            for e in &self.scratch.end_flux[side * plane..(side + 1) * plane] {
                for m in 0..nm {
                    self.ledger.outflow_mass[m] += sign * e[2 * m];
                    self.ledger.outflow_internal += sign * e[2 * m + 1];
                }
            }
        }
        // Swap in the new state.
        for (r, f) in self
            .scratch
            .remap
            .iter_mut()
            .zip(self.cells.materials.iter_mut())
        {
            std::mem::swap(&mut r.vol, &mut r.next_vol);
            std::mem::swap(&mut r.mass, &mut r.next_mass);
            for (a, b) in r.next_q.iter_mut().zip(f.specific_vecs_mut()) {
                std::mem::swap(a, b);
            }
        }
        std::mem::swap(&mut self.scratch.void_vol, &mut self.scratch.next_void);
    }

    /// Final fractions and densities from the remapped volumes and masses, then `Σ φ_m`
    /// and `Σ φ_m K_m` per cell for a coupling; resets the touched flags. One pass, row by row.
    fn finish_cells(&mut self) {
        let geo = &self.geo;
        let mats = &self.materials;
        let nm = mats.len();
        let rho0: [f64; MAX_MATERIALS] =
            std::array::from_fn(|m| if m < nm { mats[m].density } else { 1.0 });
        let touched = Shared::new(&mut self.scratch.touched);
        let void_vol = &self.scratch.void_vol;
        let mut phi: [Option<Shared<f64>>; MAX_MATERIALS] = [None; MAX_MATERIALS];
        let mut rho: [Option<Shared<f64>>; MAX_MATERIALS] = [None; MAX_MATERIALS];
        let mut vols: [&[f64]; MAX_MATERIALS] = [&[]; MAX_MATERIALS];
        let mut masses: [&[f64]; MAX_MATERIALS] = [&[]; MAX_MATERIALS];
        for (m, (f, r)) in self
            .cells
            .materials
            .iter_mut()
            .zip(self.scratch.remap.iter())
            .enumerate()
        {
            phi[m] = Some(Shared::new(&mut f.volume_fraction));
            rho[m] = Some(Shared::new(&mut f.density));
            vols[m] = &r.vol;
            masses[m] = &r.mass;
        }
        let mf = Shared::new(&mut self.material_fraction);
        let bk = Shared::new(&mut self.bulk_modulus);
        let n = geo.n;
        let quiet = &self.quiet;
        par_rows(&mut self.cells.void_fraction, n, |j, k, row| {
            if quiet.cell_row(n, j, k) {
                return;
            }
            let first = n[0] * (j + n[1] * k);
            for (i, vf) in row.iter_mut().enumerate() {
                let c = first + i;
                // SAFETY (all accesses below): cell c belongs to this row's task only.
                unsafe {
                    if touched.read(c) {
                        let v = geo.h[0][i] * geo.h[1][j] * geo.h[2][k];
                        let vsum = void_vol[c] + (0..nm).map(|m| vols[m][c]).sum::<f64>();
                        let mut sum_real = 0.0;
                        for m in 0..nm {
                            let (pm, rm) = (phi[m].as_ref().unwrap(), rho[m].as_ref().unwrap());
                            let (vm, mm) = (vols[m][c], masses[m][c]);
                            if vsum > 0.0 && vm > 0.0 && mm > 0.0 {
                                let f = vm / vsum;
                                pm.write(c, f);
                                rm.write(c, mm / (f * v));
                                sum_real += f;
                            } else {
                                pm.write(c, 0.0);
                                rm.write(c, rho0[m]);
                            }
                        }
                        *vf = (1.0 - sum_real).max(0.0);
                        touched.write(c, false);
                    }
                    let (s, kk) = coupling_fields(mats, |m| {
                        (
                            phi[m].as_ref().unwrap().read(c),
                            rho[m].as_ref().unwrap().read(c),
                        )
                    });
                    mf.write(c, s);
                    bk.write(c, kk);
                }
            }
        });
    }
}
