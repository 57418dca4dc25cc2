//! Tensile failure on the r–z grid, cell by cell: the rule of [`crate::tensile_failure`]
//! (a material at its spall strength fails, then carries no deviatoric stress and no
//! tension, its freed volume opening void; it heals when the crack has closed), applied at
//! the end of each cell's stress update.

use super::lagrangian::CellOut;
use super::solver::RzEulerSolver;

impl RzEulerSolver {
    /// The failure rule on the new state `out` of one cell; returns the number of materials
    /// that failed in it in this step.
    pub(super) fn tensile_failure(&self, out: &mut CellOut, nm: usize) -> usize {
        let eps = self.settings.cutoff_fraction;
        let mut count = 0;
        for m in 0..nm {
            let mat = &self.materials[m];
            let Some(strength) = mat.tensile_failure else {
                continue;
            };
            let total_before: f64 = out.void_vol + (0..nm).map(|j| out.m[j].vol).sum::<f64>();
            let o = &mut out.m[m];
            if o.vol < eps * total_before {
                o.failed = false;
                continue;
            }
            let rho0 = mat.density;
            let was = o.failed;
            let below = o.rho < rho0 * strength.density_ratio_bound(&mat.eos);
            if !was && !below {
                continue;
            }
            if !was {
                if !strength.fails(&mat.eos, o.rho / rho0, rho0 * o.e) {
                    continue;
                }
                count += 1;
            }
            o.s = [0.0; 4];
            if o.rho < rho0 {
                let v_new = o.mass / rho0;
                out.void_vol += o.vol - v_new;
                o.vol = v_new;
                o.rho = rho0;
            }
            let (void, rho) = (out.void_vol, out.m[m].rho);
            let total = void + (0..nm).map(|j| out.m[j].vol).sum::<f64>();
            let closed = void <= eps * total && rho >= rho0;
            out.m[m].failed = !closed;
        }
        count
    }
}
