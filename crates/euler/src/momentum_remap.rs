//! Remap of the nodal momentum on the staggered grid (Benson 1992, §4.4: the
//! half-index shift). Node masses are an eighth of each adjacent cell's mass; in a sweep
//! along `d` a row of cells changes mass only through its `d` faces, so the mass moving
//! between nodes `i` and `i + 1` of a row is the mean of the two face fluxes of cell `i`,
//! `g = Σ_rows (F_lo + F_hi) / 8` over the four cell rows around the node row (and the
//! face flux itself, `Σ_rows F / 4`, at the ends). Momentum moves with these nodal mass
//! fluxes and a van Leer limited upwind velocity at the centroid of the moved mass, so
//! `Σ m v` is conserved to round-off apart from the end fluxes, the new node masses agree
//! with the remapped cell masses, and a uniform velocity stays uniform.

use rayon::prelude::*;

use crate::par::{Shared, chunked_sum};
use crate::quiet::Quiet;
use crate::solver::{DIAG, EulerSolver, gather_node_mass_at};
use crate::van_leer::limited_slope;

/// Running state of one node line in a momentum sweep.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct NodeLine {
    /// First node of the line (its index along the sweep is 0).
    start: [usize; 3],
    /// The first cells of the (up to four) cell rows around the line.
    rows: [usize; 4],
    nrows: usize,
    /// Nodal mass fluxes through the faces below and above the current node.
    g_lo: f64,
    g_hi: f64,
    /// Upwind velocity of the face below the current node, if the previous node made it.
    w_prev: Option<[f64; 3]>,
}

impl EulerSolver {
    /// One sweep of the nodal momentum along `d`, after the cell sweep along `d`.
    pub(crate) fn sweep_momentum(&mut self, d: usize, first: bool) {
        let geo = &self.geo;
        // Node masses before the sweep: the remap's starting masses on the first sweep,
        // the previous sweep's new masses after it; after the sweep: from the new cell masses.
        if first {
            self.scratch.node_mass_old.copy_from_slice(&self.nodes.mass);
        } else {
            std::mem::swap(
                &mut self.scratch.node_mass_old,
                &mut self.scratch.node_mass_new,
            );
        }
        let (d1, d2) = ((d + 1) % 3, (d + 2) % 3);
        let nd = geo.n[d];
        let flo = &self.scratch.flux_lo;
        let fhi = &self.scratch.flux_hi;
        let cell_mass = &self.scratch.cell_mass_new;
        let m_old = &self.scratch.node_mass_old;
        let vel = &self.nodes.velocity;
        let cutoff = &self.node_cutoff;
        let sn = geo.node_stride(d);
        let cs = geo.cell_stride(d);
        let xs = &geo.x[d];
        let hn = &geo.hn[d];
        // Upwind velocity at the centroid of the mass `g` crossing control-volume face `e`
        // (between node planes e and e+1; −1 and n_d are the end faces) of the node line
        // starting at node `nb`.
        let upwind = |nb: usize, e: isize, g: f64| -> [f64; 3] {
            if e < 0 {
                return vel[nb];
            }
            if e as usize == nd {
                return vel[nb + nd * sn];
            }
            let dn = if g > 0.0 { e as usize } else { e as usize + 1 };
            let n = nb + dn * sn;
            let r = if m_old[n] > 0.0 {
                (g.abs() / m_old[n]).min(1.0)
            } else {
                1.0
            };
            let dir = if g > 0.0 { 1.0 } else { -1.0 };
            let off = (1.0 - r) * 0.5 * hn[dn] * dir;
            let left = if dn > 0 && m_old[n - sn] >= cutoff[n - sn] {
                Some(n - sn)
            } else {
                None
            };
            let right = if dn < nd && m_old[n + sn] >= cutoff[n + sn] {
                Some(n + sn)
            } else {
                None
            };
            let v = vel[n];
            let mut out = v;
            if off != 0.0 {
                for i in 0..3 {
                    let s = limited_slope(
                        left.map(|k| (xs[dn - 1], vel[k][i])),
                        (xs[dn], v[i]),
                        right.map(|k| (xs[dn + 1], vel[k][i])),
                    );
                    out[i] = v[i] + s * off;
                }
            }
            out
        };
        let next_v = Shared::new(&mut self.scratch.next_velocity);
        let diag = Shared::new(&mut self.scratch.node_diag);
        let diag_set = Shared::new(&mut self.scratch.node_diag_set);
        let mass_new = Shared::new(&mut self.scratch.node_mass_new);
        let nn = geo.nn;
        let quiet = &self.quiet;
        let (width, tasks) = crate::cell_remap::sheets(nn, d);
        // Nodal mass flux through control-volume face `e` of a line with cell rows `rows`.
        let edge_flux = |rows: &[usize], e: isize| -> f64 {
            let mut g = 0.0;
            for &r in rows {
                if e < 0 {
                    g += 0.25 * flo[r];
                } else if e as usize == nd {
                    g += 0.25 * fhi[r + (nd - 1) * cs];
                } else {
                    let k = r + e as usize * cs;
                    g += 0.125 * (flo[k] + fhi[k]);
                }
            }
            g
        };
        // Each task marches along d over one sheet of node lines, the lines side by side
        // in memory order, each with its own running state.
        self.scratch.node_lines[..width * tasks]
            .par_chunks_mut(width)
            .enumerate()
            .for_each(|(t, lines)| {
                let (ta, tb) = (t % nn[1], t / nn[1]);
                for (x, line) in lines.iter_mut().enumerate() {
                    let start: [usize; 3] = match d {
                        0 => [0, ta, tb],
                        1 => [x, 0, t],
                        _ => [x, t, 0],
                    };
                    // The (up to) four rows of cells around the line, as their first cells.
                    let mut nrows = 0;
                    for r1 in start[d1].saturating_sub(1)..(start[d1] + 1).min(geo.n[d1]) {
                        for r2 in start[d2].saturating_sub(1)..(start[d2] + 1).min(geo.n[d2]) {
                            let mut c = [0usize; 3];
                            c[d1] = r1;
                            c[d2] = r2;
                            line.rows[nrows] = geo.cell(c);
                            nrows += 1;
                        }
                    }
                    line.nrows = nrows;
                    line.start = start;
                    line.g_lo = edge_flux(&line.rows[..nrows], -1);
                    line.g_hi = edge_flux(&line.rows[..nrows], 0);
                    line.w_prev = None;
                }
                // Whether the step skips the nodes at position `l` along the sweep.
                let skipped = |l: usize| Quiet::in_sweep(&quiet.node, nn[1], d, t, l);
                for l in 0..=nd {
                    if skipped(l) {
                        // Nothing crosses the faces of a skipped node; the face above
                        // it is needed only by a node that is not skipped.
                        let next = l < nd && !skipped(l + 1);
                        for line in lines.iter_mut() {
                            line.g_lo = line.g_hi;
                            line.g_hi = if next {
                                edge_flux(&line.rows[..line.nrows], l as isize + 1)
                            } else {
                                0.0
                            };
                            line.w_prev = None;
                        }
                        continue;
                    }
                    for line in lines.iter_mut() {
                        let rows = &line.rows[..line.nrows];
                        let nb = geo.node(line.start);
                        let n = nb + l * sn;
                        let mut nijk = line.start;
                        nijk[d] = l;
                        let mn = gather_node_mass_at(geo, cell_mass, nijk);
                        let g_next = if l < nd {
                            edge_flux(rows, l as isize + 1)
                        } else {
                            0.0
                        };
                        let (g_lo, g_hi) = (line.g_lo, line.g_hi);
                        let mut out = [0.0; DIAG];
                        let mut w_next = None;
                        let v = vel[n];
                        let below = mn < cutoff[n];
                        let vn = if g_lo == 0.0 && g_hi == 0.0 {
                            if below {
                                for i in 0..3 {
                                    out[4 + i] = m_old[n] * v[i];
                                }
                                [0.0; 3]
                            } else {
                                v
                            }
                        } else {
                            // The upwind velocity of the face shared with the previous node
                            // is the one that node computed.
                            let w_lo = line
                                .w_prev
                                .unwrap_or_else(|| upwind(nb, l as isize - 1, g_lo));
                            let w_hi = upwind(nb, l as isize, g_hi);
                            w_next = Some(w_hi);
                            let mut p = [0.0; 3];
                            for i in 0..3 {
                                p[i] = m_old[n] * v[i] + g_lo * w_lo[i] - g_hi * w_hi[i];
                            }
                            if l == 0 {
                                for i in 0..3 {
                                    out[i] -= g_lo * w_lo[i];
                                }
                                out[3] -= 0.5
                                    * g_lo
                                    * (w_lo[0] * w_lo[0] + w_lo[1] * w_lo[1] + w_lo[2] * w_lo[2]);
                            }
                            if l == nd {
                                for i in 0..3 {
                                    out[i] += g_hi * w_hi[i];
                                }
                                out[3] += 0.5
                                    * g_hi
                                    * (w_hi[0] * w_hi[0] + w_hi[1] * w_hi[1] + w_hi[2] * w_hi[2]);
                            }
                            if below {
                                out[4..7].copy_from_slice(&p);
                                [0.0; 3]
                            } else {
                                [p[0] / mn, p[1] / mn, p[2] / mn]
                            }
                        };
                        // Only end nodes and emptied nodes with momentum carry
                        // diagnostics (a zero of either sign leaves the sums' bits alone).
                        let emptied = below && out[4..7].iter().any(|&x| x != 0.0);
                        let set = emptied || l == 0 || l == nd;
                        // SAFETY: node n lies on this line of this task's sheet only.
                        unsafe {
                            next_v.write(n, vn);
                            mass_new.write(n, mn);
                            diag_set.write(n, set);
                            if set {
                                diag.write(n, out);
                            }
                        }
                        line.g_lo = g_hi;
                        line.g_hi = g_next;
                        line.w_prev = w_next;
                    }
                }
            });
        let (diag, set) = (&self.scratch.node_diag, &self.scratch.node_diag_set);
        // A record not set holds zeros, which leave the sums' bits unchanged.
        let s = chunked_sum(geo.node_count(), &mut self.scratch.partials, |n| {
            if set[n] { diag[n] } else { [0.0; DIAG] }
        });
        let l = &mut self.ledger;
        for i in 0..3 {
            l.outflow_momentum[i] += s[i];
            l.cutoff_momentum[i] += s[4 + i];
        }
        l.outflow_kinetic += s[3];
        std::mem::swap(&mut self.nodes.velocity, &mut self.scratch.next_velocity);
    }
}
