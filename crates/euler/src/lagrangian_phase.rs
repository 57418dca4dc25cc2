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
//! row `LANES` at a time (`force_lanes`, `stress_lanes`; the stress update where they are filled and stay
//! elastic), with the scalar passes' operations in their order, so the results are the
//! same numbers.

use coldspray_simd::dispatch;
use rayon::prelude::*;

use crate::error::EulerError;
use crate::model::{Model, Parts};
use crate::par::{CHUNK, PerChunk, ordered_sum, par_chunks};
use crate::state::MAX_MATERIALS;
use crate::step::StableStep;
use crate::vector::LANES;

mod corners;
mod force_lanes;
mod forces;
mod stress;
mod stress_lanes;
mod velocity;

pub use corners::box_hourglass_forces;
use corners::{NodeRows, for_row_segments};
pub use stress::bulk_viscosity_pressure;
use stress::{CellOutcome, CellsChunk, MatChunk, StressKernel};

/// The Lagrangian phase of one step of length `dt` (s), its forces turned into velocity
/// over `dt_v` ([`crate::EulerSolver::velocity_interval`]): cell forces, node velocities,
/// then the stress update. Adds its work to the ledger and returns the stable step of the
/// updated state.
pub(crate) fn run(
    model: Model,
    parts: &mut Parts,
    dt: f64,
    dt_v: f64,
) -> Result<StableStep, EulerError> {
    parts.quiet.plan(
        model.geo,
        &parts.cells.materials,
        &parts.nodes.velocity,
        &parts.nodes.external_force,
    );
    parts.ledger.hourglass_work += forces::cell_forces(model, parts, dt_v);
    velocity::node_update(model, parts, dt_v);
    let (out, plastic_work) = stress_update(model, parts, dt);
    if let Some((_, e)) = out.error {
        return Err(e);
    }
    parts.ledger.plastic_work += plastic_work;
    Ok(out.stable)
}

/// Pass 3: strain rate, closure, stress, density, energy and temperature to `t + dt`;
/// writes the Lagrangian volumes and masses for the remap. Returns the outcome and the
/// plastic work (J).
fn stress_update(model: Model, parts: &mut Parts, dt: f64) -> (CellOutcome, f64) {
    let geo = model.geo;
    let vel = &parts.nodes.velocity;
    let nm = model.materials.len();
    let nc = geo.cell_count();
    let mut phi: [&[f64]; MAX_MATERIALS] = [&[]; MAX_MATERIALS];
    let mut p: [&[f64]; MAX_MATERIALS] = [&[]; MAX_MATERIALS];
    let mut out = CellsChunk {
        void_vol: &mut parts.scratch.void_vol[..nc],
        qv: &mut parts.cells.viscous_pressure[..nc],
        touched: &mut parts.scratch.touched[..nc],
        ..CellsChunk::default()
    };
    for (m, (f, r)) in parts
        .cells
        .materials
        .iter_mut()
        .zip(parts.scratch.remap.iter_mut())
        .enumerate()
    {
        phi[m] = &f.volume_fraction;
        p[m] = &r.pressure;
        out.m[m] = MatChunk {
            rho: &mut f.density[..nc],
            e: &mut f.energy[..nc],
            ep: &mut f.plastic_strain[..nc],
            t: &mut f.temperature[..nc],
            s: f.stress.each_mut().map(|s| &mut s[..nc]),
            vol: &mut r.vol[..nc],
            mass: &mut r.mass[..nc],
        };
    }
    let kernel = StressKernel {
        mats: model.materials,
        moduli: model.moduli,
        phi,
        p,
        nm,
        st: model.settings,
        dt,
        void_frac: &parts.cells.void_fraction,
    };
    let chunks = nc.div_ceil(CHUNK);
    let quiet = &*parts.quiet;
    let lanes = model.vector_kernels && nm == 1;
    // Each task owns one chunk of `CHUNK` cells of every field it writes (`par_chunks`).
    let pieces = (PerChunk(&mut parts.scratch.cell_diag[..chunks], 1), out);
    let outcome = par_chunks(pieces, nc, CHUNK)
        .with_max_len(1)
        .map(|(ch, (PerChunk(partial, _), mut out))| {
            dispatch(
                #[inline(always)]
                || {
                    let start = ch * CHUNK;
                    let mut outcome = CellOutcome::NONE;
                    let mut work = 0.0;
                    for_row_segments(geo.n, start..(start + CHUNK).min(nc), |j, k, is, first| {
                        if quiet.cell_row(geo.n, j, k) {
                            return;
                        }
                        let nodes = NodeRows::new(geo, vel, j, k);
                        let (hy, hz) = (geo.h[1][j], geo.h[2][k]);
                        let scalar = |out: &mut CellsChunk,
                                      i: usize,
                                      c: usize,
                                      outcome: &mut CellOutcome,
                                      work: &mut f64| {
                            let h = [geo.h[0][i], hy, hz];
                            let (o, wp) = kernel.cell(out, c - start, c, h, &nodes.corners(i));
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
                                let done = kernel.cells_lanes(
                                    &mut out,
                                    c - start,
                                    c,
                                    i,
                                    &geo.h[0],
                                    hy,
                                    hz,
                                    &nodes,
                                );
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
                                        scalar(&mut out, i + b, c + b, &mut outcome, &mut work);
                                    }
                                }
                                i += LANES;
                            }
                        }
                        for i in i..is.end {
                            scalar(&mut out, i, first + (i - is.start), &mut outcome, &mut work);
                        }
                    });
                    partial[0][0] = work;
                    outcome
                },
            )
        })
        .reduce(|| CellOutcome::NONE, CellOutcome::combine);
    (outcome, ordered_sum(&parts.scratch.cell_diag[..chunks])[0])
}
