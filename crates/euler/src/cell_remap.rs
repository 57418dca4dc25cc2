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

use crate::boundary::Boundary;
use crate::geometry::Geometry;
use crate::mixture::coupling_fields;
use crate::model::{Model, Parts};
use crate::par::{MixedRows, PerChunk, Shared, par_chunks};
use crate::state::{MAX_MATERIALS, SPECIFIC};
use crate::sweep::is_mixed;
use crate::youngs_plic::{Plane, YOUNGS_WEIGHTS};

mod face_flux;
mod march;
mod update;

use face_flux::SweepView;
use march::march;
use update::SweepOut;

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

/// One sweep of all cell quantities along `d` (`first` of the step or not).
pub(crate) fn sweep_cells(model: Model, parts: &mut Parts, d: usize, dt: f64, first: bool) {
    let geo = model.geo;
    let nm = model.materials.len();
    // Pass A: current fractions, and which rows hold a mixed cell.
    {
        let void = &parts.scratch.void_vol;
        let nc = geo.cell_count();
        let mut fr: [&mut [f64]; MAX_MATERIALS] = Default::default();
        let mut vols: [&[f64]; MAX_MATERIALS] = [&[]; MAX_MATERIALS];
        for (m, r) in parts.scratch.remap.iter_mut().enumerate() {
            fr[m] = &mut r.frac[..nc];
            vols[m] = &r.vol;
        }
        let (n, quiet) = (geo.n, &*parts.quiet);
        // Each task owns one plane of x-rows of the fractions and the rows' flags
        // (`par_chunks`).
        let pieces = (PerChunk(&mut parts.scratch.row_mixed, n[1]), fr);
        par_chunks(pieces, nc, n[0] * n[1])
            .with_max_len(1)
            .for_each(|(k, (PerChunk(mixed, _), fr))| {
                for (j, mixed) in mixed.iter_mut().enumerate() {
                    let r = j + n[1] * k;
                    let mut any = false;
                    if !quiet.cell[r] {
                        for (x, c) in (j * n[0]..(j + 1) * n[0]).zip(r * n[0]..) {
                            let vtot = void[c] + (0..nm).map(|m| vols[m][c]).sum::<f64>();
                            for m in 0..nm {
                                let f = if vtot > 0.0 { vols[m][c] / vtot } else { 0.0 };
                                any |= is_mixed(f);
                                fr[m][x] = f;
                            }
                        }
                    }
                    *mixed = any;
                }
            });
    }
    // Pass B: Youngs planes in mixed cells, a row to a task over the rows that hold
    // one. The donor reads a plane only where the fraction is mixed, so the other
    // cells' entries are left stale.
    let rows = &mut parts.scratch.mixed_rows;
    rows.clear();
    rows.extend(
        (parts.scratch.row_mixed.iter().enumerate()).filter_map(|(r, &mx)| mx.then_some(r)),
    );
    let rows = &parts.scratch.mixed_rows;
    for r in parts.scratch.remap.iter_mut() {
        let frac = &r.frac;
        // Each task owns the planes of one mixed row (`MixedRows` splits them).
        let planes = MixedRows::new(rows, geo.n[0], &mut r.plane);
        par_chunks(planes, rows.len(), 1)
            .with_max_len(1)
            .for_each(|(_, piece)| {
                let (row, plane) = piece.first();
                let (j, k) = (row % geo.n[1], row / geo.n[1]);
                let first = geo.cell([0, j, k]);
                for (i, pl) in plane.iter_mut().enumerate() {
                    let f = frac[first + i];
                    if is_mixed(f) {
                        let ijk = [i, j, k];
                        let g = youngs_gradient(geo, frac, ijk);
                        let normal = [-g[0], -g[1], -g[2]];
                        *pl = match Plane::for_fraction(normal, f, geo.size(ijk)) {
                            Some(pl) => [pl.normal[0], pl.normal[1], pl.normal[2], pl.alpha],
                            None => [f64::NAN; 4],
                        };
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
    for (m, (r, f)) in parts
        .scratch
        .remap
        .iter_mut()
        .zip(parts.cells.materials.iter())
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
        bnd: model.boundaries,
        d,
        d1,
        d2,
        node_s1: geo.node_stride(d1),
        node_s2: geo.node_stride(d2),
        cell_s: geo.cell_stride(d),
        dt,
        nm,
        eps: model.settings.cutoff_fraction,
        uvel: &parts.scratch.mesh_velocity,
        vol,
        mass,
        q,
        plane,
        void: &parts.scratch.void_vol,
    };
    let out = SweepOut {
        nvol,
        nmass,
        nq,
        nvoid: Shared::new(&mut parts.scratch.next_void),
        flo: Shared::new(&mut parts.scratch.flux_lo),
        fhi: Shared::new(&mut parts.scratch.flux_hi),
        cmn: Shared::new(&mut parts.scratch.cell_mass_new),
        touched: Shared::new(&mut parts.scratch.touched),
        copied: Shared::new(&mut parts.scratch.copied),
        first,
    };
    let faces = &mut parts.scratch.faces;
    let ends = Shared::new(&mut parts.scratch.end_flux);
    let (skip, lanes) = (&parts.quiet.cell, model.vector_kernels);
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
            model.boundaries.face(d, side),
            Boundary::Symmetry | Boundary::Fixed
        ) {
            continue;
        }
        let sign = if side == 0 { -1.0 } else { 1.0 };
        for e in &parts.scratch.end_flux[side * plane..(side + 1) * plane] {
            for m in 0..nm {
                parts.ledger.outflow_mass[m] += sign * e[2 * m];
                parts.ledger.outflow_internal += sign * e[2 * m + 1];
            }
        }
    }
    // Swap in the new state.
    for (r, f) in parts
        .scratch
        .remap
        .iter_mut()
        .zip(parts.cells.materials.iter_mut())
    {
        std::mem::swap(&mut r.vol, &mut r.next_vol);
        std::mem::swap(&mut r.mass, &mut r.next_mass);
        for (a, b) in r.next_q.iter_mut().zip(f.specific_vecs_mut()) {
            std::mem::swap(a, b);
        }
    }
    std::mem::swap(&mut parts.scratch.void_vol, &mut parts.scratch.next_void);
}

/// Final fractions and densities from the remapped volumes and masses, then `Σ φ_m`
/// and `Σ φ_m K_m` per cell for a coupling; resets the touched flags. One pass, row by row.
pub(crate) fn finish_cells(model: Model, parts: &mut Parts) {
    let geo = model.geo;
    let mats = model.materials;
    let nm = mats.len();
    let rho0: [f64; MAX_MATERIALS] =
        std::array::from_fn(|m| if m < nm { mats[m].density } else { 1.0 });
    let n = geo.n;
    let nc = geo.cell_count();
    let void_vol = &parts.scratch.void_vol;
    let mut phi: [&mut [f64]; MAX_MATERIALS] = Default::default();
    let mut rho: [&mut [f64]; MAX_MATERIALS] = Default::default();
    let mut vols: [&[f64]; MAX_MATERIALS] = [&[]; MAX_MATERIALS];
    let mut masses: [&[f64]; MAX_MATERIALS] = [&[]; MAX_MATERIALS];
    for (m, (f, r)) in parts
        .cells
        .materials
        .iter_mut()
        .zip(parts.scratch.remap.iter())
        .enumerate()
    {
        phi[m] = &mut f.volume_fraction[..nc];
        rho[m] = &mut f.density[..nc];
        vols[m] = &r.vol;
        masses[m] = &r.mass;
    }
    let quiet = &*parts.quiet;
    // Each task owns one plane of x-rows of every field it writes (`par_chunks`).
    let pieces = (
        (
            (
                &mut parts.cells.void_fraction[..nc],
                &mut parts.scratch.touched[..nc],
            ),
            (
                &mut parts.material_fraction[..nc],
                &mut parts.bulk_modulus[..nc],
            ),
        ),
        (phi, rho),
    );
    par_chunks(pieces, nc, n[0] * n[1])
        .with_max_len(1)
        .for_each(|(k, (((void, touched), (mf, bk)), (phi, rho)))| {
            for j in 0..n[1] {
                if quiet.cell_row(n, j, k) {
                    continue;
                }
                let first = n[0] * (j + n[1] * k);
                for i in 0..n[0] {
                    let (c, x) = (first + i, i + n[0] * j);
                    if touched[x] {
                        let v = geo.h[0][i] * geo.h[1][j] * geo.h[2][k];
                        let vsum = void_vol[c] + (0..nm).map(|m| vols[m][c]).sum::<f64>();
                        let mut sum_real = 0.0;
                        for m in 0..nm {
                            let (vm, mm) = (vols[m][c], masses[m][c]);
                            if vsum > 0.0 && vm > 0.0 && mm > 0.0 {
                                let f = vm / vsum;
                                phi[m][x] = f;
                                rho[m][x] = mm / (f * v);
                                sum_real += f;
                            } else {
                                phi[m][x] = 0.0;
                                rho[m][x] = rho0[m];
                            }
                        }
                        void[x] = (1.0 - sum_real).max(0.0);
                        touched[x] = false;
                    }
                    let (s, kk) = coupling_fields(mats, |m| (phi[m][x], rho[m][x]));
                    mf[x] = s;
                    bk[x] = kk;
                }
            }
        });
}
