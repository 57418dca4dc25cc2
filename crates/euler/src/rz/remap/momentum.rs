//! The momentum sweep of the r–z remap: the nodal momentum moved along one direction with
//! the node mass fluxes that follow from the cell face fluxes (see the parent module).

use super::*;

impl RzEulerSolver {
    /// One sweep of the nodal momentum along `d`, after the cell sweep along `d`.
    pub(super) fn momentum_sweep(&mut self, d: usize, first: bool) {
        let g = &self.grid;
        let [nr, nz] = g.cells();
        let s = nr + 1;
        let rs = &mut self.scratch.remap;
        if first {
            rs.node_mass_old.copy_from_slice(&self.nodes.mass);
        } else {
            std::mem::swap(&mut rs.node_mass_old, &mut rs.node_mass_new);
        }
        let (flo, fhi, m_old) = (&rs.flux_lo, &rs.flux_hi, &rs.node_mass_old);
        let (vel, cutoff, wl) = (&self.nodes.velocity, &self.node_cutoff, &self.wl);
        let nd = if d == 0 { nr } else { nz };
        let lines = if d == 0 { nz + 1 } else { nr + 1 };
        let node = |line: usize, l: usize| if d == 0 { l + s * line } else { line + s * l };
        let xs = g.axis(d);
        let hn = &rs.hn[d];
        // Nodal mass flux through control-volume face e (−1 ..= nd) of a line.
        let edge_flux = |line: usize, e: isize| -> f64 {
            let mut gsum = 0.0;
            if d == 0 {
                for row in [line.wrapping_sub(1), line] {
                    if row >= nz {
                        continue;
                    }
                    let base = nr * row;
                    gsum += if e < 0 {
                        0.5 * flo[base]
                    } else if e as usize == nd {
                        0.5 * fhi[base + nr - 1]
                    } else {
                        let i = e as usize;
                        0.5 * ((1.0 - wl[i]) * flo[base + i] + wl[i] * fhi[base + i])
                    };
                }
            } else {
                for (col, w) in [(line.wrapping_sub(1), false), (line, true)] {
                    if col >= nr {
                        continue;
                    }
                    let wt = if w { wl[col] } else { 1.0 - wl[col] };
                    gsum += wt
                        * if e < 0 {
                            flo[col]
                        } else if e as usize == nd {
                            fhi[col + nr * (nz - 1)]
                        } else {
                            let c = col + nr * e as usize;
                            0.5 * (flo[c] + fhi[c])
                        };
                }
            }
            gsum
        };
        let upwind = |line: usize, e: isize, gf: f64| -> [f64; 2] {
            if e < 0 {
                return vel[node(line, 0)];
            }
            if e as usize == nd {
                return vel[node(line, nd)];
            }
            let dn = if gf > 0.0 { e as usize } else { e as usize + 1 };
            let n = node(line, dn);
            let r = if m_old[n] > 0.0 {
                (gf.abs() / m_old[n]).min(1.0)
            } else {
                1.0
            };
            let dir = if gf > 0.0 { 1.0 } else { -1.0 };
            let off = (1.0 - r) * 0.5 * hn[dn] * dir;
            let v = vel[n];
            if off == 0.0 {
                return v;
            }
            let left = (dn > 0 && m_old[node(line, dn - 1)] >= cutoff[node(line, dn - 1)])
                .then(|| node(line, dn - 1));
            let right = (dn < nd && m_old[node(line, dn + 1)] >= cutoff[node(line, dn + 1)])
                .then(|| node(line, dn + 1));
            std::array::from_fn(|c| {
                let sl = limited_slope(
                    left.map(|k| (xs[dn - 1], vel[k][c])),
                    (xs[dn], v[c]),
                    right.map(|k| (xs[dn + 1], vel[k][c])),
                );
                v[c] + sl * off
            })
        };
        let w = nd + 2;
        rs.cv[..lines * w]
            .par_chunks_mut(w)
            .enumerate()
            .for_each(|(line, cv)| {
                for (j, x) in cv.iter_mut().enumerate() {
                    let e = j as isize - 1;
                    let gf = edge_flux(line, e);
                    *x = (
                        gf,
                        if gf != 0.0 {
                            upwind(line, e, gf)
                        } else {
                            [0.0; 2]
                        },
                    );
                }
            });
        let (cv, cm) = (&rs.cv, &rs.cell_mass_new);
        rs.node_next
            .par_iter_mut()
            .enumerate()
            .for_each(|(n, out)| {
                let (i, k) = (n % s, n / s);
                let (line, l) = if d == 0 { (k, i) } else { (i, k) };
                let mn = gather_node_mass(g, wl, cm, n);
                let (glo, wlo) = cv[line * w + l];
                let (ghi, whi) = cv[line * w + l + 1];
                let v = vel[n];
                let mo = m_old[n];
                *out = NodeNext {
                    v,
                    mass: mn,
                    cutoff_momentum: 0.0,
                };
                if glo == 0.0 && ghi == 0.0 {
                    if mn < cutoff[n] {
                        out.cutoff_momentum = mo * v[1];
                        out.v = [0.0; 2];
                    }
                    return;
                }
                let p: [f64; 2] = std::array::from_fn(|c| mo * v[c] + glo * wlo[c] - ghi * whi[c]);
                if mn < cutoff[n] {
                    out.cutoff_momentum = p[1];
                    out.v = [0.0; 2];
                } else {
                    out.v = [p[0] / mn, p[1] / mn];
                }
            });
        // End fluxes of momentum and kinetic energy, line by line.
        for line in 0..lines {
            let (glo, wlo) = cv[line * w];
            let (ghi, whi) = cv[line * w + nd + 1];
            self.ledger.outflow_momentum += ghi * whi[1] - glo * wlo[1];
            self.ledger.outflow_kinetic += 0.5
                * (ghi * (whi[0] * whi[0] + whi[1] * whi[1])
                    - glo * (wlo[0] * wlo[0] + wlo[1] * wlo[1]));
        }
        self.nodes
            .velocity
            .par_iter_mut()
            .zip(rs.node_mass_new.par_iter_mut())
            .zip(rs.node_next.par_iter())
            .for_each(|((v, m), o)| {
                *v = o.v;
                *m = o.mass;
            });
        for o in &rs.node_next {
            self.ledger.cutoff_momentum += o.cutoff_momentum;
        }
    }
}
