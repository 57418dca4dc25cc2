//! The Lagrangian phase on the grid (Benson 1992, §3: the Lagrangian step of an
//! operator-split Eulerian code).
//!
//! - Strain rate: the one-point (centroid) gradient of the trilinear velocity field on the
//!   rectilinear cell, `L_ij = Σ_a v_a^i s_a^j / (4 h_j)` with `s_a^j = ±1` the corner signs,
//!   plus the viscous hourglass control of D. P. Flanagan & T. Belytschko, Int. J. Numer.
//!   Meth. Eng. 17 (1981) 679–706, in their (and LS-DYNA's) scaling, the same as the
//!   Lagrangian element's (`coldspray_mesh::hourglass`): on a box the hourglass base
//!   vectors are the four products `Γ = (s_y s_z, s_x s_z, s_x s_y, s_x s_y s_z)`, mode
//!   rates `h_α = Σ_a Γ_α^a v_a`, forces `f_a = −(κ ρc V^{2/3} / 4) Σ_α h_α Γ_α^a`.
//! - Stress: Jaumann rotation, elastic trial deviator, radial return of `crates/material`
//!   (skipped where the trial stress lies at or below the law's flow-stress floor at the
//!   cell's temperature, `FlowFloor`, where the return would hand it back unchanged);
//!   pressure from the material's EOS at its density ratio and energy.
//! - Bulk viscosity `q = ρ ℓ (C_q² ℓ ε̇_v² − C_l c ε̇_v)` in compression (`ε̇_v < 0`; LS-DYNA's
//!   form, the Lagrangian element's), `ℓ` the smallest width of the cell.
//! - Nodal forces `f_a^i = −¼ Σ_j σ_ij A_j s_a^j` (a quarter of each face traction): each
//!   cell forms its forces on its eight corners once, and a node gathers those of the
//!   cells around it (no scatter); velocities
//!   `v^{n+1/2} = v^{n−1/2} + Δt F / m`, with Lysmer–Kuhlemeyer dashpots taken implicitly
//!   (at the mean of the old and new velocities), then the kinematic constraints.
//! - Energy `e' = e + [½(s+s'):Δε_dev − (p̄ + q) Δε_v] / ρ̄` (trapezoidal pressure, one
//!   predictor for an energy-dependent EOS); temperature `T' = T + χ w_p / (ρ c_p)` through
//!   the material's `c_p(T)`.
//!
//! # Mixed-cell closure
//!
//! All materials in a cell share the cell's deviatoric strain rate. The volumetric part
//! is shared equally between real materials, except in a cell that holds void: the void
//! has no pressure, so under pressure equilibrium it closes first in compression, and in
//! expansion a real material only expands down to its reference density (zero pressure),
//! the rest opening void. A material next to a free surface therefore neither
//! resists the closing of void nor goes into tension by the opening of the cell.
//! The cell stress is the volume-fraction average `σ = Σ φ_m (s_m − p_m I) − q I`.
//! A material below `cutoff_fraction` carries no stress and keeps its state.
//!
//! # Loops
//!
//! Each pass runs in parallel over fixed chunks of `CHUNK` cells or nodes and walks its
//! chunk x-row by x-row, so the neighbours of a point are offsets into a few rows and no
//! index is divided per point. A pass sums its ledger terms per chunk in index order and
//! then over the chunks in order, the summation of `par::chunked_sum`, so the
//! totals do not depend on the number of threads. The per-chunk sums go to the first
//! entries of `cell_diag` (cells: plastic, hourglass work) and to `partials` and
//! `impulse_partials` (nodes: the velocity update's terms, the external impulse). The
//! rows a step skips (module `quiet`) are left out of every pass: what they would add
//! to a sum is zero.
//!
//! In a grid of one material the cell forces and the stress update take the cells of a
//! row `LANES` at a time (`lanes`; the stress update where they are filled and stay
//! elastic), with the scalar passes' operations in their order, so the results are the
//! same numbers.

use std::ops::Range;

use coldspray_material::{
    FlowFloor, Material, ReturnMapping, ReturnSettings, SymTensor, radial_return_warm,
};
use coldspray_mesh::hourglass::viscous_coefficient;
use coldspray_simd::F64x8 as f64x8;
use rayon::prelude::*;

use coldspray_simd::dispatch;

use crate::boundary::{Boundaries, Boundary};
use crate::error::EulerError;
use crate::geometry::Geometry;
use crate::par::{CHUNK, Shared, ordered_sum};
use crate::pure_rows::LANES;
use crate::solver::{CellForce, DIAG, EulerSolver, StableStep};
use crate::state::MAX_MATERIALS;

mod lanes;

/// The corner signs by axis, `SIGNS[j][a] = s_a^j = 2 b_j − 1` of corner
/// `a = b_x + 2 b_y + 4 b_z`.
const SIGNS: [[f64; 8]; 3] = {
    let mut out = [[0.0; 8]; 3];
    let mut a = 0;
    while a < 8 {
        let mut j = 0;
        while j < 3 {
            out[j][a] = if (a >> j) & 1 == 1 { 1.0 } else { -1.0 };
            j += 1;
        }
        a += 1;
    }
    out
};

/// The hourglass base vectors of a box by mode, `GAMMA[α][a] = Γ_α^a`:
/// `Γ = (s_y s_z, s_x s_z, s_x s_y, s_x s_y s_z)`.
const GAMMA: [[f64; 8]; 4] = {
    let s = SIGNS;
    let mut out = [[0.0; 8]; 4];
    let mut a = 0;
    while a < 8 {
        out[0][a] = s[1][a] * s[2][a];
        out[1][a] = s[0][a] * s[2][a];
        out[2][a] = s[0][a] * s[1][a];
        out[3][a] = s[0][a] * s[1][a] * s[2][a];
        a += 1;
    }
    out
};

/// Hourglass base vectors of a box at corner `a` (see [`GAMMA`]).
#[inline]
pub(crate) fn hourglass_vector(a: usize) -> [f64; 4] {
    [GAMMA[0][a], GAMMA[1][a], GAMMA[2][a], GAMMA[3][a]]
}

/// Outcome of the stress-update pass of one cell (combined deterministically).
#[derive(Clone, Debug)]
struct CellOutcome {
    stable: StableStep,
    error: Option<(usize, EulerError)>,
}

impl CellOutcome {
    const NONE: CellOutcome = CellOutcome {
        stable: StableStep::NONE,
        error: None,
    };

    fn combine(a: CellOutcome, b: CellOutcome) -> CellOutcome {
        let error = match (a.error, b.error) {
            (Some(x), Some(y)) => Some(if x.0 <= y.0 { x } else { y }),
            (x, None) => x,
            (None, y) => y,
        };
        CellOutcome {
            stable: a.stable.min(b.stable),
            error,
        }
    }

    fn failed(c: usize, e: EulerError) -> CellOutcome {
        CellOutcome {
            stable: StableStep::NONE,
            error: Some((c, e)),
        }
    }
}

/// Moduli that [`Material`] computes with a division on every call, and the flow-stress
/// floor of its hardening law, formed once when the solver is built (by the same
/// operations, so to the same bits).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Moduli {
    /// Shear modulus `G` (Pa).
    shear: f64,
    /// `4G/3`, the shear part of the longitudinal modulus (Pa).
    four_thirds_shear: f64,
    /// The hardening law's flow stress bound by temperature, for the elastic check.
    floor: FlowFloor,
}

impl Moduli {
    fn of(m: &Material) -> Moduli {
        let g = m.shear_modulus();
        Moduli {
            shear: g,
            four_thirds_shear: 4.0 / 3.0 * g,
            floor: FlowFloor::new(&m.hardening),
        }
    }

    /// The moduli of each material, in index order.
    pub(crate) fn all(mats: &[Material]) -> [Moduli; MAX_MATERIALS] {
        std::array::from_fn(|m| mats.get(m).map(Moduli::of).unwrap_or_default())
    }

    /// [`crate::solver::sound_speed`] of material `m` at density `rho` (m/s).
    #[inline]
    fn sound_speed(&self, m: &Material, rho: f64) -> f64 {
        let k = m.eos.tangent_bulk_modulus(rho / m.density);
        ((k + self.four_thirds_shear) / rho).sqrt()
    }
}

/// Walk the indices `range` of an x-fastest lattice of `n` points per axis in index order,
/// one piece of an x-row at a time: `f(j, k, is, first)` with `is` the piece's x-indices
/// and `first` the linear index of its first point.
fn for_row_segments(
    n: [usize; 3],
    range: Range<usize>,
    mut f: impl FnMut(usize, usize, Range<usize>, usize),
) {
    let mut first = range.start;
    let mut i = first % n[0];
    let (mut j, mut k) = ((first / n[0]) % n[1], first / n[0] / n[1]);
    while first < range.end {
        let len = (n[0] - i).min(range.end - first);
        f(j, k, i..i + len, first);
        first += len;
        i = 0;
        j += 1;
        if j == n[1] {
            j = 0;
            k += 1;
        }
    }
}

/// The node velocities of the four x-rows of nodes around the x-row of cells `(·, j, k)`:
/// node row `(j + b_y, k + b_z)` at `b_y + 2 b_z`.
struct NodeRows<'a>([&'a [[f64; 3]]; 4]);

impl<'a> NodeRows<'a> {
    fn new(geo: &Geometry, vel: &'a [[f64; 3]], j: usize, k: usize) -> Self {
        let row = |r: usize| {
            let base = geo.node([0, j + (r & 1), k + (r >> 1)]);
            &vel[base..base + geo.nn[0]]
        };
        NodeRows([row(0), row(1), row(2), row(3)])
    }

    /// Velocities of the corners of cell `i` of the row by component, `v[d][a]` with the
    /// corners `a` in the order of [`SIGNS`]: the loops over the corners vectorise.
    #[inline]
    fn corners(&self, i: usize) -> [[f64; 8]; 3] {
        std::array::from_fn(|d| std::array::from_fn(|a| self.0[a >> 1][i + (a & 1)][d]))
    }
}

/// The cell forces of the four x-rows of cells around the x-row of nodes `(·, j, k)`: cell
/// row `(j − b_y, k − b_z)` at `r = b_y + 2 b_z` (absent outside the grid).
struct CellRows<'a> {
    rows: [Option<&'a [CellForce]>; 4],
}

impl<'a> CellRows<'a> {
    fn new(geo: &'a Geometry, force: &'a [CellForce], j: usize, k: usize) -> Self {
        let mut out = CellRows { rows: [None; 4] };
        for r in 0..4 {
            let (by, bz) = (r & 1, r >> 1);
            if j < by || j - by >= geo.n[1] || k < bz || k - bz >= geo.n[2] {
                continue;
            }
            let (cj, ck) = (j - by, k - bz);
            let base = geo.cell([0, cj, ck]);
            out.rows[r] = Some(&force[base..base + geo.n[0]]);
        }
        out
    }

    /// Add to `f` the forces on node `i` of the row from the cells around it, in the order
    /// of the node's corner index in them (`A` is the corner index).
    #[inline(always)]
    fn add_corner<const A: usize>(&self, i: usize, f: &mut [f64; 3]) {
        let (bx, r) = (A & 1, A >> 1);
        let Some(row) = self.rows[r] else { return };
        let Some(ci) = i.checked_sub(bx).filter(|&ci| ci < row.len()) else {
            return;
        };
        let fa = &row[ci].corner;
        for d in 0..3 {
            f[d] += fa[d][A];
        }
    }

    /// Add to `f` the forces on node `i` of the row from all the cells around it.
    #[inline]
    fn add_forces(&self, i: usize, f: &mut [f64; 3]) {
        self.add_corner::<0>(i, f);
        self.add_corner::<1>(i, f);
        self.add_corner::<2>(i, f);
        self.add_corner::<3>(i, f);
        self.add_corner::<4>(i, f);
        self.add_corner::<5>(i, f);
        self.add_corner::<6>(i, f);
        self.add_corner::<7>(i, f);
    }
}

/// Stress times face area, `σ_ij A_j` (N), with `A` the areas of the faces normal to x, y, z:
/// what a cell's stress pulls on its corners, formed once per cell.
#[inline(always)]
fn traction(sg: [f64; 6], area: [f64; 3]) -> [[f64; 3]; 3] {
    let rows = [
        [sg[0], sg[3], sg[5]],
        [sg[3], sg[1], sg[4]],
        [sg[5], sg[4], sg[2]],
    ];
    std::array::from_fn(|i| std::array::from_fn(|j| rows[i][j] * area[j]))
}

/// Forces of one cell on its eight corners, `f[i][a]` (N), from its tractions `t`
/// ([`traction`]) and hourglass resistances `hg[α][i]`: a quarter of the traction on each
/// face through the corner, less the hourglass resistance. The corners side by side, so
/// the loop over them vectorises.
#[inline(always)]
fn corner_forces(t: &[[f64; 3]; 3], hg: &[[f64; 3]; 4], f: &mut [[f64; 8]; 3]) {
    let signs = SIGNS.map(f64x8::from_array);
    let gamma = GAMMA.map(f64x8::from_array);
    for (i, fi) in f.iter_mut().enumerate() {
        let r = t[i];
        let sum = (f64x8::splat(r[0]) * signs[0] + f64x8::splat(r[1]) * signs[1])
            + f64x8::splat(r[2]) * signs[2];
        let mut x = sum * -0.25;
        for al in 0..4 {
            x -= f64x8::splat(hg[al][i]) * gamma[al];
        }
        *fi = x.to_array();
    }
}

/// Dashpot coefficients (N·s/m) per component of the node at `nijk` from the
/// non-reflecting faces it lies on: a quarter of each adjacent cell's face area times its
/// impedance (normal: `ρ c_p`, tangential: `ρ c_s`).
fn dashpots(geo: &Geometry, bnd: &Boundaries, force: &[CellForce], nijk: [usize; 3]) -> [f64; 3] {
    let around = geo.node_cells(nijk);
    let mut damp = [0.0; 3];
    for d in 0..3 {
        for side in 0..2 {
            let on = if side == 0 {
                nijk[d] == 0
            } else {
                nijk[d] == geo.nn[d] - 1
            };
            if !on || bnd.face(d, side) != Boundary::NonReflecting {
                continue;
            }
            for &(c, _) in around.iter().flatten() {
                let h = geo.size(geo.cell_ijk(c));
                let a = h[0] * h[1] * h[2] / h[d] * 0.25;
                let z = force[c].impedance;
                for (i, dmp) in damp.iter_mut().enumerate() {
                    *dmp += a * if i == d { z[0] } else { z[1] };
                }
            }
        }
    }
    damp
}

/// What the velocity update of one node reads.
struct NodeInput {
    mass: f64,
    cutoff: f64,
    velocity: [f64; 3],
    /// Total force, external force (N).
    force: [f64; 3],
    external: [f64; 3],
    damp: [f64; 3],
    constraint: [bool; 3],
}

/// Velocity update of one node with implicit dashpots and the constraints. Returns the new
/// velocity and the ledger terms: external work, boundary work, boundary impulse (3),
/// momentum of an empty node (3), work of the constraint reactions.
#[inline]
fn velocity_update(n: &NodeInput, dt_v: f64) -> ([f64; 3], [f64; DIAG]) {
    let (m, v, f) = (n.mass, n.velocity, n.force);
    let mut out = [0.0; DIAG];
    let mut nv = [0.0; 3];
    if m < n.cutoff {
        for i in 0..3 {
            out[5 + i] = m * v[i] + dt_v * f[i];
        }
    } else {
        for i in 0..3 {
            let k = 0.5 * n.damp[i] * dt_v;
            nv[i] = (v[i] * (m - k) + dt_v * f[i]) / (m + k);
            let mean = 0.5 * (v[i] + nv[i]);
            let imp = -n.damp[i] * mean * dt_v;
            out[2 + i] += imp;
            out[1] += imp * mean;
            if n.constraint[i] {
                out[2 + i] -= m * nv[i];
                // Work of the reaction: impulse times the mean of the old and new velocity.
                out[8] += 0.5 * m * nv[i] * v[i];
                nv[i] = 0.0;
            }
        }
        for i in 0..3 {
            out[0] += n.external[i] * 0.5 * (v[i] + nv[i]) * dt_v;
        }
    }
    (nv, out)
}

/// Raw views of one material's fields for the stress update: each task touches only its
/// own cells.
#[derive(Clone, Copy)]
struct Fields<'a> {
    phi: Shared<'a, f64>,
    rho: Shared<'a, f64>,
    e: Shared<'a, f64>,
    ep: Shared<'a, f64>,
    t: Shared<'a, f64>,
    s: [Shared<'a, f64>; 6],
    vol: Shared<'a, f64>,
    mass: Shared<'a, f64>,
    p: &'a [f64],
}

/// Everything the stress update of a cell reads and writes besides the node velocities.
struct StressKernel<'a> {
    mats: &'a [Material],
    moduli: &'a [Moduli; MAX_MATERIALS],
    fields: [Fields<'a>; MAX_MATERIALS],
    nm: usize,
    st: crate::settings::EulerSettings,
    dt: f64,
    void_frac: &'a [f64],
    void_vol: Shared<'a, f64>,
    qv: Shared<'a, f64>,
    touched: Shared<'a, bool>,
}

/// Velocity gradient `L_ij = (Σ_a v_a^i s_a^j) / (4 h_j)` of a cell with corner velocities
/// `v[i][a]` and widths `h`, the sum times the inverse width.
#[inline]
fn velocity_gradient(v: &[[f64; 8]; 3], h: [f64; 3]) -> [[f64; 3]; 3] {
    let inv = h.map(|x| 1.0 / (4.0 * x));
    let mut l = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            l[i][j] = gradient_entry(&v[i], j) * inv[j];
        }
    }
    l
}

/// The sum `Σ_a v_a s_a^j` of one entry of the velocity gradient, over the corners in order.
#[inline(always)]
fn gradient_entry(v: &[f64; 8], j: usize) -> f64 {
    let mut l = 0.0;
    for (a, va) in v.iter().enumerate() {
        l += va * SIGNS[j][a];
    }
    l
}

/// The divergence `L_00 + L_11 + L_22` alone, formed as in [`velocity_gradient`].
#[inline]
fn velocity_divergence(v: &[[f64; 8]; 3], h: [f64; 3]) -> f64 {
    let l: [f64; 3] = std::array::from_fn(|i| gradient_entry(&v[i], i) * (1.0 / (4.0 * h[i])));
    l[0] + l[1] + l[2]
}

/// Largest corner speed `max_a |v_a|` of a cell with corner velocities `v[i][a]`: the root
/// of the largest square, the same number as the largest root.
#[inline]
fn max_speed(v: &[[f64; 8]; 3]) -> f64 {
    let sq: [f64; 8] =
        std::array::from_fn(|a| v[0][a] * v[0][a] + v[1][a] * v[1][a] + v[2][a] * v[2][a]);
    sq.iter().fold(0.0, |x: f64, &s| x.max(s)).sqrt()
}

impl StressKernel<'_> {
    /// Stress update of cell `c` (widths `h`, corner velocities `v`). Returns its outcome
    /// and its plastic work (J).
    fn cell(&self, c: usize, h: [f64; 3], v: &[[f64; 8]; 3]) -> (CellOutcome, f64) {
        let (nm, fields, dt) = (self.nm, &self.fields, self.dt);
        let v_cell = h[0] * h[1] * h[2];
        // SAFETY (all reads/writes below): index c belongs to this task only.
        let phi: [f64; MAX_MATERIALS] = std::array::from_fn(|m| {
            if m < nm {
                unsafe { fields[m].phi.read(c) }
            } else {
                0.0
            }
        });
        if !phi.iter().any(|&p| p > 0.0) {
            // Void: only the volume change matters.
            let jac = 1.0 + dt * velocity_divergence(v, h);
            unsafe {
                self.void_vol.write(c, (v_cell * jac).max(0.0));
                self.qv.write(c, 0.0);
                self.touched.write(c, jac != 1.0);
                for f in fields.iter().take(nm) {
                    f.vol.write(c, 0.0);
                    f.mass.write(c, 0.0);
                }
            }
            return (CellOutcome::NONE, 0.0);
        }
        let l = velocity_gradient(v, h);
        let div = l[0][0] + l[1][1] + l[2][2];
        let jac = 1.0 + dt * div;
        if jac.is_nan() || jac <= 0.0 {
            let e = EulerError::InvertedCell {
                cell: c,
                jacobian: jac,
            };
            return (CellOutcome::failed(c, e), 0.0);
        }
        let vmax = max_speed(v);
        let rho: [f64; MAX_MATERIALS] = std::array::from_fn(|m| {
            if m < nm {
                unsafe { fields[m].rho.read(c) }
            } else {
                0.0
            }
        });
        let eps = self.st.cutoff_fraction;
        let active: [bool; MAX_MATERIALS] = std::array::from_fn(|m| m < nm && phi[m] >= eps);
        let vm: [f64; MAX_MATERIALS] = std::array::from_fn(|m| phi[m] * v_cell);
        let r = self.volume_ratios(c, v_cell, jac, &active, &vm, &rho);
        let d_dev = {
            let m3 = div / 3.0;
            SymTensor([
                l[0][0] - m3,
                l[1][1] - m3,
                l[2][2] - m3,
                0.5 * (l[0][1] + l[1][0]),
                0.5 * (l[1][2] + l[2][1]),
                0.5 * (l[2][0] + l[0][2]),
            ])
        };
        let w = [
            [0.0, 0.5 * (l[0][1] - l[1][0]), 0.5 * (l[0][2] - l[2][0])],
            [0.5 * (l[1][0] - l[0][1]), 0.0, 0.5 * (l[1][2] - l[2][1])],
            [0.5 * (l[2][0] - l[0][2]), 0.5 * (l[2][1] - l[1][2]), 0.0],
        ];
        let ell = h[0].min(h[1]).min(h[2]);
        let mut v_new_sum = 0.0;
        let mut q_sum = 0.0;
        let mut wp_sum = 0.0;
        let mut changed = jac != 1.0;
        let mut outcome = CellOutcome::NONE;
        for m in 0..nm {
            let f = &fields[m];
            let v_new = vm[m] * r[m];
            v_new_sum += v_new;
            unsafe {
                f.vol.write(c, v_new);
                f.mass.write(c, rho[m] * vm[m]);
            }
            if !active[m] {
                continue;
            }
            if r[m] != 1.0 {
                changed = true;
            }
            let st = &self.st;
            let mat = &self.mats[m];
            let rho_new = rho[m] / r[m];
            let dev = d_dev.0;
            let strain_zero = r[m] == 1.0
                && dev.iter().all(|&x| x == 0.0)
                && w.iter().flatten().all(|&x| x == 0.0);
            let cs = self.moduli[m].sound_speed(mat, rho_new);
            let ev = r[m] - 1.0;
            let evr = ev / dt;
            let (q, qq) = viscosity(st, rho_new, ell, cs, evr);
            if !strain_zero {
                match self.material_update(c, m, &d_dev, &w, rho[m], rho_new, q, ev) {
                    Ok(wp) => wp_sum += wp * v_new,
                    Err(e) => return (CellOutcome::failed(c, e), 0.0),
                }
            }
            q_sum += q * v_new;
            // Stable step with the bulk viscosity (LS-DYNA form).
            let dtc = st.cfl * ell / ((qq * qq + cs * cs).sqrt() + qq + vmax);
            outcome.stable = outcome.stable.min(StableStep { dt: dtc, cell: c });
        }
        let v_lag = v_cell * jac;
        unsafe {
            self.void_vol.write(c, (v_lag - v_new_sum).max(0.0));
            self.qv.write(c, q_sum / v_lag);
            self.touched.write(c, changed);
        }
        (outcome, wp_sum)
    }

    /// Volumetric closure of cell `c`: the ratios `r_m = V_m' / V_m` of the materials.
    fn volume_ratios(
        &self,
        c: usize,
        v_cell: f64,
        jac: f64,
        active: &[bool; MAX_MATERIALS],
        vm: &[f64; MAX_MATERIALS],
        rho: &[f64; MAX_MATERIALS],
    ) -> [f64; MAX_MATERIALS] {
        let (nm, eps) = (self.nm, self.st.cutoff_fraction);
        let v_active: f64 = (0..nm).filter(|&m| active[m]).map(|m| vm[m]).sum();
        let v_void = self.void_frac[c] * v_cell;
        let dv = v_cell * (jac - 1.0);
        let mut r = [1.0; MAX_MATERIALS];
        if v_void > eps * v_cell {
            if v_active > 0.0 {
                if dv <= 0.0 {
                    let rem = dv - dv.max(-v_void);
                    for m in 0..nm {
                        if active[m] {
                            r[m] = 1.0 + rem / v_active;
                        }
                    }
                } else {
                    for m in 0..nm {
                        if active[m] {
                            let share = dv * vm[m] / v_active;
                            let cap = (vm[m] * (rho[m] / self.mats[m].density - 1.0)).max(0.0);
                            r[m] = 1.0 + share.min(cap) / vm[m];
                        }
                    }
                }
            }
        } else {
            r = [jac; MAX_MATERIALS];
        }
        r
    }

    /// Jaumann rotation, radial return, energy and temperature of material `m` in cell `c`
    /// (density `rho` to `rho_new`, bulk viscosity `q`, volumetric strain `ev`). Writes its
    /// new state and returns its plastic work per volume (J/m³).
    #[allow(clippy::too_many_arguments)]
    fn material_update(
        &self,
        c: usize,
        m: usize,
        d_dev: &SymTensor,
        w: &[[f64; 3]; 3],
        rho: f64,
        rho_new: f64,
        q: f64,
        ev: f64,
    ) -> Result<f64, EulerError> {
        let (f, mat, dt) = (&self.fields[m], &self.mats[m], self.dt);
        let dev = d_dev.0;
        // SAFETY (all reads/writes below): index c belongs to this task only.
        let s_old = SymTensor(std::array::from_fn(|k| unsafe { f.s[k].read(c) }));
        let e_old = unsafe { f.e.read(c) };
        let ep_old = unsafe { f.ep.read(c) };
        let t_old = unsafe { f.t.read(c) };
        let p_old = f.p[c];
        // Jaumann rotation s + dt (W s − s W).
        let sm = [
            [s_old.0[0], s_old.0[3], s_old.0[5]],
            [s_old.0[3], s_old.0[1], s_old.0[4]],
            [s_old.0[5], s_old.0[4], s_old.0[2]],
        ];
        let mut rot = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let mut x = 0.0;
                for k in 0..3 {
                    x += w[i][k] * sm[k][j] - sm[i][k] * w[k][j];
                }
                rot[i][j] = sm[i][j] + dt * x;
            }
        }
        let g = self.moduli[m].shear;
        let trial = SymTensor([
            rot[0][0] + 2.0 * g * dt * dev[0],
            rot[1][1] + 2.0 * g * dt * dev[1],
            rot[2][2] + 2.0 * g * dt * dev[2],
            0.5 * (rot[0][1] + rot[1][0]) + 2.0 * g * dt * dev[3],
            0.5 * (rot[1][2] + rot[2][1]) + 2.0 * g * dt * dev[4],
            0.5 * (rot[2][0] + rot[0][2]) + 2.0 * g * dt * dev[5],
        ]);
        // A trial stress at or below the law's bound at this temperature is elastic, as the
        // return would find: no evaluation of the law. (A NaN fails the test.)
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
            // Started from the over-stress of the trial over the old stress: in plastic flow
            // the old stress sits at the flow stress of the old rate, close to the new one.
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
        unsafe {
            for k in 0..6 {
                f.s[k].write(c, s_new.0[k]);
            }
            f.e.write(c, e_new);
            f.ep.write(c, ep_old + rr.plastic_increment);
            f.t.write(c, t_new);
            f.rho.write(c, rho_new);
        }
        Ok(rr.plastic_work)
    }
}

impl EulerSolver {
    /// The Lagrangian phase of one step of length `dt` (s); see the module docs and the
    /// time-step contract of [`crate::solver`]. Must be followed by [`Self::remap`].
    /// Returns the stable step estimate of the updated state.
    pub fn lagrangian_phase(&mut self, dt: f64) -> Result<StableStep, EulerError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(EulerError::InvalidTimeStep { dt });
        }
        if self.pending.is_some() {
            return Err(EulerError::PhaseOrder(
                "lagrangian_phase called twice without remap",
            ));
        }
        self.quiet.plan(
            &self.geo,
            &self.cells.materials,
            &self.nodes.velocity,
            &self.nodes.external_force,
        );
        let dt_v = self.velocity_interval(dt);
        self.ledger.hourglass_work += self.cell_forces(dt_v);
        self.node_update(dt_v);
        let (out, plastic_work) = self.stress_update(dt);
        if let Some((_, e)) = out.error {
            return Err(e);
        }
        self.ledger.plastic_work += plastic_work;
        self.torn_last_phase = self.tensile_failure();
        self.pending = Some(dt);
        self.last_stable = out.stable;
        Ok(out.stable)
    }

    /// Pass 1: EOS pressures, cell stresses and hourglass resistances at `t`. Returns the
    /// hourglass work over the step `dt_v` (J).
    fn cell_forces(&mut self, dt_v: f64) -> f64 {
        let geo = &self.geo;
        let cells = &self.cells;
        let mats = &self.materials;
        let moduli = &self.moduli;
        let vel = &self.nodes.velocity;
        let eps = self.settings.cutoff_fraction;
        let kappa = self.settings.hourglass;
        let nm = mats.len();
        let mut press: [Option<Shared<f64>>; MAX_MATERIALS] = [None; MAX_MATERIALS];
        for (m, r) in self.scratch.remap.iter_mut().enumerate() {
            press[m] = Some(Shared::new(&mut r.pressure));
        }
        // Volume-fraction weighted stress and impedances of cell c; stores the pressures.
        let mixture = |c: usize| {
            let mut sig = [0.0; 6];
            let mut zp = 0.0;
            let mut zs = 0.0;
            for m in 0..nm {
                let f = &cells.materials[m];
                let phi = f.volume_fraction[c];
                let mut p = 0.0;
                if phi >= eps {
                    let mat = &mats[m];
                    let rho = f.density[c];
                    p = mat
                        .eos
                        .pressure(rho / mat.density, mat.density * f.energy[c]);
                    for (k, s) in sig.iter_mut().enumerate() {
                        *s += phi * f.stress[k][c];
                    }
                    for s in sig.iter_mut().take(3) {
                        *s -= phi * p;
                    }
                    zp += phi * rho * moduli[m].sound_speed(mat, rho);
                    zs += phi * (rho * moduli[m].shear).sqrt();
                }
                // SAFETY: index c is written by this task only.
                unsafe { press[m].as_ref().unwrap().write(c, p) };
            }
            let q = cells.viscous_pressure[c];
            for s in sig.iter_mut().take(3) {
                *s -= q;
            }
            (sig, [zp, zs])
        };
        let nc = geo.cell_count();
        let quiet = &self.quiet;
        let p0 = press[0].unwrap();
        let lanes = (self.vector_kernels && nm == 1).then(|| lanes::ForceInput {
            fields: &cells.materials[0],
            mat: &mats[0],
            moduli: &moduli[0],
            viscous_pressure: &cells.viscous_pressure,
            volume_two_thirds: &geo.volume_two_thirds,
            eps,
            kappa,
        });
        self.scratch
            .force
            .par_chunks_mut(CHUNK)
            .zip(self.scratch.cell_diag.par_iter_mut())
            .with_max_len(1)
            .enumerate()
            .for_each(|(ch, (forces, partial))| {
                dispatch(
                    #[inline(always)]
                    || {
                        let start = ch * CHUNK;
                        let mut work = 0.0;
                        for_row_segments(geo.n, start..start + forces.len(), |j, k, is, first| {
                            if quiet.cell_row(geo.n, j, k) {
                                return;
                            }
                            let nodes = NodeRows::new(geo, vel, j, k);
                            let mut i0 = is.start;
                            if let Some(inp) = &lanes {
                                while i0 + LANES <= is.end {
                                    let c = first + (i0 - is.start);
                                    let out = &mut forces[c - start..c - start + LANES];
                                    let (hy, hz) = (geo.h[1][j], geo.h[2][k]);
                                    // SAFETY: the chunk's cells belong to this task.
                                    let power = unsafe {
                                        lanes::forces_lanes(
                                            inp, c, i0, &geo.h[0], hy, hz, &nodes, p0, out,
                                        )
                                    };
                                    for pw in power {
                                        work += pw * dt_v;
                                    }
                                    i0 += LANES;
                                }
                            }
                            for (i, c) in (i0..is.end).zip(first + (i0 - is.start)..) {
                                let (stress, impedance) = mixture(c);
                                let mut hourglass = [[0.0; 3]; 4];
                                let mut power = 0.0;
                                if impedance[0] > 0.0 && kappa > 0.0 {
                                    let coef = viscous_coefficient(
                                        kappa,
                                        impedance[0],
                                        geo.volume_two_thirds[c],
                                    );
                                    (hourglass, power) =
                                        hourglass_resistance(&nodes.corners(i), coef);
                                }
                                let (hx, hy, hz) = (geo.h[0][i], geo.h[1][j], geo.h[2][k]);
                                let t = traction(stress, [hy * hz, hx * hz, hx * hy]);
                                let out = &mut forces[c - start];
                                corner_forces(&t, &hourglass, &mut out.corner);
                                out.impedance = impedance;
                                work += power * dt_v;
                            }
                        });
                        partial[1] = work;
                    },
                )
            });
        ordered_sum(&self.scratch.cell_diag[..nc.div_ceil(CHUNK)])[1]
    }

    /// Pass 2: nodal forces gathered from the cells, velocity update, dashpots,
    /// constraints; records the ledger terms and zeroes the external forces.
    fn node_update(&mut self, dt_v: f64) {
        let geo = &self.geo;
        let force = &self.scratch.force;
        let bnd = &self.boundaries;
        let cutoff = &self.node_cutoff;
        let constraint = &self.constraint;
        let mass = &self.nodes.mass;
        let vel = &self.nodes.velocity;
        let nn = geo.nn;
        let quiet = &self.quiet;
        let absorbing = |d: usize, side: usize| bnd.face(d, side) == Boundary::NonReflecting;
        self.scratch
            .next_velocity
            .par_chunks_mut(CHUNK)
            .zip(self.nodes.external_force.par_chunks_mut(CHUNK))
            .zip(self.scratch.partials.par_iter_mut())
            .zip(self.scratch.impulse_partials.par_iter_mut())
            .with_max_len(1)
            .enumerate()
            .for_each(|(ch, (((next, ext), sums), impulse))| {
                dispatch(
                    #[inline(always)]
                    || {
                        let start = ch * CHUNK;
                        let mut s = [0.0; DIAG];
                        let mut e = [0.0; 3];
                        for_row_segments(nn, start..start + next.len(), |j, k, is, first| {
                            if quiet.node_row(nn, j, k) {
                                return;
                            }
                            let around = CellRows::new(geo, force, j, k);
                            // Only nodes on a non-reflecting face have dashpots.
                            let row_damped = (j == 0 && absorbing(1, 0))
                                || (j == nn[1] - 1 && absorbing(1, 1))
                                || (k == 0 && absorbing(2, 0))
                                || (k == nn[2] - 1 && absorbing(2, 1));
                            for (i, n) in is.zip(first..) {
                                let external = ext[n - start];
                                let mut f = external;
                                around.add_forces(i, &mut f);
                                let damped = row_damped
                                    || (i == 0 && absorbing(0, 0))
                                    || (i == nn[0] - 1 && absorbing(0, 1));
                                let node = NodeInput {
                                    mass: mass[n],
                                    cutoff: cutoff[n],
                                    velocity: vel[n],
                                    force: f,
                                    external,
                                    damp: if damped {
                                        dashpots(geo, bnd, force, [i, j, k])
                                    } else {
                                        [0.0; 3]
                                    },
                                    constraint: constraint[n],
                                };
                                let (nv, out) = velocity_update(&node, dt_v);
                                next[n - start] = nv;
                                for q in 0..DIAG {
                                    s[q] += out[q];
                                }
                                for q in 0..3 {
                                    e[q] += external[q] * dt_v;
                                }
                                ext[n - start] = [0.0; 3];
                            }
                        });
                        *sums = s;
                        *impulse = e;
                    },
                )
            });
        let chunks = geo.node_count().div_ceil(CHUNK);
        let s = ordered_sum(&self.scratch.partials[..chunks]);
        let e = ordered_sum(&self.scratch.impulse_partials[..chunks]);
        let l = &mut self.ledger;
        l.external_work += s[0];
        l.boundary_work += s[1];
        l.constraint_kinetic += s[8];
        for i in 0..3 {
            l.boundary_impulse[i] += s[2 + i];
            l.cutoff_momentum[i] += s[5 + i];
            l.external_impulse[i] += e[i];
        }
        std::mem::swap(&mut self.nodes.velocity, &mut self.scratch.next_velocity);
    }

    /// Pass 3: strain rate, closure, stress, density, energy and temperature to `t + dt`;
    /// writes the Lagrangian volumes and masses for the remap. Returns the outcome and the
    /// plastic work (J).
    fn stress_update(&mut self, dt: f64) -> (CellOutcome, f64) {
        let geo = &self.geo;
        let vel = &self.nodes.velocity;
        let nm = self.materials.len();
        let mut views: [Option<Fields>; MAX_MATERIALS] = [None; MAX_MATERIALS];
        for (m, (f, r)) in self
            .cells
            .materials
            .iter_mut()
            .zip(self.scratch.remap.iter_mut())
            .enumerate()
        {
            let [s0, s1, s2, s3, s4, s5] = &mut f.stress;
            views[m] = Some(Fields {
                phi: Shared::new(&mut f.volume_fraction),
                rho: Shared::new(&mut f.density),
                e: Shared::new(&mut f.energy),
                ep: Shared::new(&mut f.plastic_strain),
                t: Shared::new(&mut f.temperature),
                s: [
                    Shared::new(s0),
                    Shared::new(s1),
                    Shared::new(s2),
                    Shared::new(s3),
                    Shared::new(s4),
                    Shared::new(s5),
                ],
                vol: Shared::new(&mut r.vol),
                mass: Shared::new(&mut r.mass),
                p: &r.pressure,
            });
        }
        let kernel = StressKernel {
            mats: &self.materials,
            moduli: &self.moduli,
            fields: std::array::from_fn(|m| views[m.min(nm - 1)].unwrap()),
            nm,
            st: self.settings,
            dt,
            void_frac: &self.cells.void_fraction,
            void_vol: Shared::new(&mut self.scratch.void_vol),
            qv: Shared::new(&mut self.cells.viscous_pressure),
            touched: Shared::new(&mut self.scratch.touched),
        };
        let nc = geo.cell_count();
        let chunks = nc.div_ceil(CHUNK);
        let quiet = &self.quiet;
        let lanes = self.vector_kernels && nm == 1;
        let outcome = self.scratch.cell_diag[..chunks]
            .par_iter_mut()
            .with_max_len(1)
            .enumerate()
            .map(|(ch, partial)| {
                dispatch(
                    #[inline(always)]
                    || {
                        let start = ch * CHUNK;
                        let mut outcome = CellOutcome::NONE;
                        let mut work = 0.0;
                        for_row_segments(
                            geo.n,
                            start..(start + CHUNK).min(nc),
                            |j, k, is, first| {
                                if quiet.cell_row(geo.n, j, k) {
                                    return;
                                }
                                let nodes = NodeRows::new(geo, vel, j, k);
                                let (hy, hz) = (geo.h[1][j], geo.h[2][k]);
                                let scalar =
                                    |i: usize,
                                     c: usize,
                                     outcome: &mut CellOutcome,
                                     work: &mut f64| {
                                        let h = [geo.h[0][i], hy, hz];
                                        let (o, wp) = kernel.cell(c, h, &nodes.corners(i));
                                        *outcome = CellOutcome::combine(
                                            std::mem::replace(outcome, CellOutcome::NONE),
                                            o,
                                        );
                                        *work += wp;
                                    };
                                let mut i = is.start;
                                if lanes {
                                    while i + LANES <= is.end {
                                        let c = first + (i - is.start);
                                        // SAFETY: the chunk's cells belong to this task.
                                        let done = unsafe {
                                            kernel.cells_lanes(c, i, &geo.h[0], hy, hz, &nodes)
                                        };
                                        for b in 0..LANES {
                                            if (done.mask >> b) & 1 == 1 {
                                                // An elastic or unmoved cell adds no plastic work.
                                                let cell = c + b;
                                                let s = StableStep {
                                                    dt: done.dt[b],
                                                    cell,
                                                };
                                                outcome.stable = outcome.stable.min(s);
                                            } else {
                                                scalar(i + b, c + b, &mut outcome, &mut work);
                                            }
                                        }
                                        i += LANES;
                                    }
                                }
                                for i in i..is.end {
                                    scalar(i, first + (i - is.start), &mut outcome, &mut work);
                                }
                            },
                        );
                        partial[0] = work;
                        outcome
                    },
                )
            })
            .reduce(|| CellOutcome::NONE, CellOutcome::combine);
        (outcome, ordered_sum(&self.scratch.cell_diag[..chunks])[0])
    }
}

/// Bulk viscosity of a material in a cell: the pressure `q = ρ ℓ (C_q² ℓ ε̇_v² − C_l c ε̇_v)`
/// (Pa) and the velocity `Q = C_l c + C_q² ℓ |ε̇_v|` (m/s) of the stable step
/// `ℓ / (Q + sqrt(Q² + c²))`, from its density, the cell's length `ℓ`, the wave speed `c`
/// and the volumetric strain rate `ε̇_v`; both 0 unless `ε̇_v < 0`.
#[inline(always)]
fn viscosity(
    st: &crate::settings::EulerSettings,
    rho: f64,
    ell: f64,
    cs: f64,
    evr: f64,
) -> (f64, f64) {
    if evr < 0.0 {
        let cq2 = st.quadratic_viscosity * st.quadratic_viscosity;
        (
            rho * ell * (cq2 * ell * evr * evr - st.linear_viscosity * cs * evr),
            st.linear_viscosity * cs + cq2 * ell * (-evr),
        )
    } else {
        (0.0, 0.0)
    }
}

/// Bulk viscosity pressure `q` (Pa) of the stress update (see
/// [`crate::EulerSettings::quadratic_viscosity`]) for a material of density `density`
/// (kg/m³) and wave speed `wave_speed` (m/s) in a cell of smallest width `length` (m) at the
/// volumetric strain rate `volumetric_rate` (1/s).
pub fn bulk_viscosity_pressure(
    settings: &crate::settings::EulerSettings,
    density: f64,
    length: f64,
    wave_speed: f64,
    volumetric_rate: f64,
) -> f64 {
    viscosity(settings, density, length, wave_speed, volumetric_rate).0
}

/// Viscous hourglass forces of one box cell on its corners, `f[i][a]` (N), and the power
/// they absorb (W), as the cell-force pass forms them: corner velocities `v[i][a]` (m/s) with
/// the corners `a = b_x + 2 b_y + 4 b_z`, coefficient `kappa` (–), dilatational impedance
/// `ρc` (kg/(m² s)) and cell volume (m³).
pub fn box_hourglass_forces(
    v: &[[f64; 8]; 3],
    kappa: f64,
    impedance: f64,
    volume: f64,
) -> ([[f64; 8]; 3], f64) {
    let coef = viscous_coefficient(kappa, impedance, volume.powf(2.0 / 3.0));
    let (hg, power) = hourglass_resistance(v, coef);
    let mut f = [[0.0; 8]; 3];
    corner_forces(&[[0.0; 3]; 3], &hg, &mut f);
    (f, power)
}

/// Hourglass resistances `C h_α^i` of a cell with corner velocities `v` and coefficient
/// `coef` (kg/s, [`viscous_coefficient`]), and the power they absorb `Σ C h_α^i²` (W).
#[inline]
fn hourglass_resistance(v: &[[f64; 8]; 3], coef: f64) -> ([[f64; 3]; 4], f64) {
    // Mode rates h_α = Σ_a Γ_α^a v_a, by component with the four modes side by side, so
    // the loop over the modes vectorises.
    let mut h = [[0.0; 4]; 3];
    for a in 0..8 {
        let g = hourglass_vector(a);
        for i in 0..3 {
            for al in 0..4 {
                h[i][al] += g[al] * v[i][a];
            }
        }
    }
    let mut hg = [[0.0; 3]; 4];
    let mut power = 0.0;
    for al in 0..4 {
        for i in 0..3 {
            hg[al][i] = coef * h[i][al];
            power += coef * h[i][al] * h[i][al];
        }
    }
    (hg, power)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::sound_speed;
    use crate::testing;

    #[test]
    fn hoisted_sound_speed_has_the_same_bits() {
        for mat in [testing::peek(), testing::copper()] {
            let md = Moduli::of(&mat);
            for f in [0.5, 0.9, 1.0, 1.1, 1.7] {
                let rho = f * mat.density;
                assert_eq!(
                    md.sound_speed(&mat, rho).to_bits(),
                    sound_speed(&mat, rho).to_bits()
                );
            }
        }
    }

    #[test]
    fn row_segments_cover_a_range_in_order() {
        let n = [3, 2, 4];
        for range in [0..24, 0..5, 4..17, 7..8, 23..24] {
            let mut seen = Vec::new();
            for_row_segments(n, range.clone(), |j, k, is, first| {
                for (i, idx) in is.zip(first..) {
                    assert_eq!(idx, i + n[0] * (j + n[1] * k));
                    seen.push(idx);
                }
            });
            assert_eq!(seen, range.collect::<Vec<_>>());
        }
    }
}
