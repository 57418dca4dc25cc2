//! Tensile failure of the Eulerian materials: a material with a pressure cut-off
//! ([`coldspray_material::TensileFailure`], its spall strength `σ_s`) that reaches it in a
//! cell tears there and opens void, in the manner of CTH's and ALEGRA's void insertion.
//!
//! The pass runs once per step, after the stress update of the Lagrangian phase and before
//! the remap, on the cell states at `t + dt` on the moved grid. In cell `c`, a material
//! present at or above the cut-off fraction
//! - **fails** when its mean stress reaches the strength, `−p(ρ/ρ0, ρ0 e) ≥ σ_s`, and is
//!   then flagged ([`crate::MaterialFields::failed`]);
//! - while **failed**, carries no deviatoric stress (set to zero after each stress update)
//!   and no tension: if its density lies below `ρ0` it returns to `ρ0` at its own mass, its
//!   Lagrangian volume shrinks from `V` to `M/ρ0 = V ρ/ρ0` and the cell's void grows by
//!   the difference. The cell's volume, the material's mass and specific internal energy
//!   and every node velocity are left alone, so mass and momentum are conserved exactly
//!   and the released elastic energy stays in the internal energy. From then on the
//!   mixed-cell closure of the Lagrangian phase lets the cell open freely: in a cell
//!   holding void a material expands no further than `ρ0` and the rest opens void, and in
//!   compression the void closes first. In compression a failed material keeps its
//!   density and pressure;
//! - **heals** (the flag is cleared) when its crack has closed, the cell holding no void
//!   (below the cut-off fraction) with the material at or above `ρ0`, or when the
//!   material has left the cell (below the cut-off fraction).
//!
//! The flag belongs to the cell and is not advected: material flowing out of a failed
//! cell arrives unfailed (with no deviatoric stress) in its neighbour, and fails there in
//! turn if its tension reaches the strength.
//!
//! Cost: nothing when no material has a cut-off (the pass is skipped, so such runs keep
//! their bits); otherwise, per material and cell, the flag and one comparison of the
//! density with the bound below which failure is possible
//! ([`coldspray_material::TensileFailure::density_ratio_bound`]); the equation of state is
//! evaluated only below it.

use rayon::prelude::*;

use crate::model::{Model, Parts};
use crate::par::{SplitMut, par_chunks};
use crate::state::MAX_MATERIALS;

/// What the pass reads of one material with a cut-off.
#[derive(Clone, Copy)]
struct Cut<'a> {
    /// Spall strength σ_s (Pa), the density bound below which failure is possible
    /// (kg/m³) and the reference density ρ0 (kg/m³).
    strength: coldspray_material::TensileFailure,
    rho_bound: f64,
    rho0: f64,
    eos: coldspray_material::Eos,
    phi: &'a [f64],
    energy: &'a [f64],
    mass: &'a [f64],
}

/// What the pass writes of one material over one task's plane of cells (entry `x` is
/// cell `x` of the plane): the Lagrangian volume of every material (read only where it has no
/// cut-off), the rest only for a material with a cut-off (empty otherwise).
#[derive(Default)]
struct CutRow<'a> {
    rho: &'a mut [f64],
    stress: [&'a mut [f64]; 6],
    failed: &'a mut [bool],
    vol: &'a mut [f64],
}

impl SplitMut for CutRow<'_> {
    fn split(self, at: usize, len: usize) -> (Self, Self) {
        let (rho, rho_b) = self.rho.split(at, len);
        let (stress, stress_b) = self.stress.split(at, len);
        let (failed, failed_b) = self.failed.split(at, len);
        let (vol, vol_b) = self.vol.split(at, len);
        (
            CutRow {
                rho,
                stress,
                failed,
                vol,
            },
            CutRow {
                rho: rho_b,
                stress: stress_b,
                failed: failed_b,
                vol: vol_b,
            },
        )
    }
}

/// The tensile failure pass (see the module docs): after the stress update, before the
/// remap. Returns the number of cells in which a material failed in this step.
pub(crate) fn run(model: Model, parts: &mut Parts) -> usize {
    let nm = model.materials.len();
    if model.materials.iter().all(|m| m.tensile_failure.is_none()) {
        return 0;
    }
    let eps = model.settings.cutoff_fraction;
    let (n, quiet) = (model.geo.n, &*parts.quiet);
    let nc = n[0] * n[1] * n[2];
    let mut cuts: [Option<Cut>; MAX_MATERIALS] = [None; MAX_MATERIALS];
    let mut rows: [CutRow; MAX_MATERIALS] = Default::default();
    for (m, (f, r)) in parts
        .cells
        .materials
        .iter_mut()
        .zip(parts.scratch.remap.iter_mut())
        .enumerate()
    {
        rows[m].vol = &mut r.vol[..nc];
        let mat = &model.materials[m];
        let Some(strength) = mat.tensile_failure else {
            // Read-only: its Lagrangian volume counts towards the cell's.
            continue;
        };
        cuts[m] = Some(Cut {
            strength,
            rho_bound: mat.density * strength.density_ratio_bound(&mat.eos),
            rho0: mat.density,
            eos: mat.eos,
            phi: &f.volume_fraction,
            energy: &f.energy,
            mass: &r.mass,
        });
        rows[m].rho = &mut f.density[..nc];
        rows[m].stress = f.stress.each_mut().map(|s| &mut s[..nc]);
        rows[m].failed = &mut f.failed[..nc];
    }
    // Each task owns one plane of x-rows of every field it writes (`par_chunks`).
    let pieces = (
        rows,
        (
            &mut parts.scratch.void_vol[..nc],
            &mut parts.scratch.touched[..nc],
        ),
    );
    par_chunks(pieces, nc, n[0] * n[1])
        .with_max_len(1)
        .map(|(k, (mut rows, (void, touched)))| {
            let mut count = 0;
            for j in 0..n[1] {
                let row = j + n[1] * k;
                if quiet.cell[row] {
                    continue;
                }
                for (x, c) in (j * n[0]..(j + 1) * n[0]).zip(row * n[0]..) {
                    for m in 0..nm {
                        let Some(cut) = &cuts[m] else { continue };
                        let w = &mut rows[m];
                        let was = w.failed[x];
                        if cut.phi[c] < eps {
                            if was {
                                w.failed[x] = false;
                            }
                            continue;
                        }
                        let rho = w.rho[x];
                        // The fast path: neither failed before nor below the density bound.
                        let below = rho < cut.rho_bound;
                        if !was && !below {
                            continue;
                        }
                        if !was {
                            let e = cut.rho0 * cut.energy[c];
                            if !cut.strength.fails(&cut.eos, rho / cut.rho0, e) {
                                continue;
                            }
                            count += 1;
                        }
                        for s in w.stress.iter_mut() {
                            s[x] = 0.0;
                        }
                        if rho < cut.rho0 {
                            // Back to ρ0 at its own mass; the freed volume opens as void.
                            let v = w.vol[x];
                            let v_new = cut.mass[c] / cut.rho0;
                            w.vol[x] = v_new;
                            void[x] += v - v_new;
                            w.rho[x] = cut.rho0;
                        }
                        touched[x] = true;
                        // Healed when the crack has closed: no void left, not in tension.
                        let (void_c, rho_c) = (void[x], w.rho[x]);
                        let total = void_c + rows.iter().take(nm).map(|r| r.vol[x]).sum::<f64>();
                        let closed = void_c <= eps * total && rho_c >= cut.rho0;
                        rows[m].failed[x] = !closed;
                    }
                }
            }
            count
        })
        .sum()
}
