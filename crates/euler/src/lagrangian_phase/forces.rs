//! Pass 1 of the Lagrangian phase: the EOS pressures, the cell stresses and the hourglass
//! resistances at `t`, formed once per cell as the forces on its eight corners.

use coldspray_mesh::hourglass::viscous_coefficient;
use coldspray_simd::dispatch;
use rayon::prelude::*;

use super::corners::{NodeRows, corner_forces, for_row_segments, hourglass_resistance, traction};
use super::force_lanes;
use crate::model::{Model, Parts};
use crate::par::{CHUNK, PerChunk, ordered_sum, par_chunks};
use crate::state::MAX_MATERIALS;
use crate::vector::LANES;

/// Pass 1: EOS pressures, cell stresses and hourglass resistances at `t`. Returns the
/// hourglass work over the step `dt_v` (J).
pub(super) fn cell_forces(model: Model, parts: &mut Parts, dt_v: f64) -> f64 {
    let geo = model.geo;
    let cells = &*parts.cells;
    let mats = model.materials;
    let moduli = model.moduli;
    let vel = &parts.nodes.velocity;
    let eps = model.settings.cutoff_fraction;
    let kappa = model.settings.hourglass;
    let nm = mats.len();
    let nc = geo.cell_count();
    // Each task writes the pressures of its chunk of cells (`par_chunks` splits every
    // material's pressures with the forces).
    let mut press: [&mut [f64]; MAX_MATERIALS] = Default::default();
    for (p, r) in press.iter_mut().zip(parts.scratch.remap.iter_mut()) {
        *p = &mut r.pressure[..nc];
    }
    // Volume-fraction weighted stress and impedances of cell c, whose pressures go to
    // `press[m][x]`.
    let mixture = |c: usize, x: usize, press: &mut [&mut [f64]; MAX_MATERIALS]| {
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
            press[m][x] = p;
        }
        let q = cells.viscous_pressure[c];
        for s in sig.iter_mut().take(3) {
            *s -= q;
        }
        (sig, [zp, zs])
    };
    let quiet = &*parts.quiet;
    let lanes = (model.vector_kernels && nm == 1).then(|| force_lanes::ForceInput {
        fields: &cells.materials[0],
        mat: &mats[0],
        moduli: &moduli[0],
        viscous_pressure: &cells.viscous_pressure,
        volume_two_thirds: &geo.volume_two_thirds,
        eps,
        kappa,
    });
    let chunks = (
        (
            &mut parts.scratch.force[..nc],
            PerChunk(&mut parts.scratch.cell_diag, 1),
        ),
        press,
    );
    par_chunks(chunks, nc, CHUNK).with_max_len(1).for_each(
        |(ch, ((forces, PerChunk(partial, _)), mut press))| {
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
                                let x = c - start;
                                let out = &mut forces[x..x + LANES];
                                let p = &mut press[0][x..x + LANES];
                                let (hy, hz) = (geo.h[1][j], geo.h[2][k]);
                                let power = force_lanes::forces_lanes(
                                    inp, c, i0, &geo.h[0], hy, hz, &nodes, p, out,
                                );
                                for pw in power {
                                    work += pw * dt_v;
                                }
                                i0 += LANES;
                            }
                        }
                        for (i, c) in (i0..is.end).zip(first + (i0 - is.start)..) {
                            let (stress, impedance) = mixture(c, c - start, &mut press);
                            let mut hourglass = [[0.0; 3]; 4];
                            let mut power = 0.0;
                            if impedance[0] > 0.0 && kappa > 0.0 {
                                let coef = viscous_coefficient(
                                    kappa,
                                    impedance[0],
                                    geo.volume_two_thirds[c],
                                );
                                (hourglass, power) = hourglass_resistance(&nodes.corners(i), coef);
                            }
                            let (hx, hy, hz) = (geo.h[0][i], geo.h[1][j], geo.h[2][k]);
                            let t = traction(stress, [hy * hz, hx * hz, hx * hy]);
                            let out = &mut forces[c - start];
                            corner_forces(&t, &hourglass, &mut out.corner);
                            out.impedance = impedance;
                            work += power * dt_v;
                        }
                    });
                    partial[0][1] = work;
                },
            )
        },
    );
    ordered_sum(&parts.scratch.cell_diag[..nc.div_ceil(CHUNK)])[1]
}
