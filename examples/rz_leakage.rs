//! Where the overlap ("leakage") of the r–z impact lies: how much of it the penalty's
//! penetration accounts for, how deep inside the particle it sits, and where around it.
//!
//! The default case in r–z (20 µm copper on PEEK at 400 m/s) is run at the resolutions given
//! (cells per diameter, default 25 50 100), and at 20, 40, 60 and 80 ns this prints:
//! - the leakage of `history.csv`: the least substrate volume inside the particle that the
//!   cells' volume fractions allow, in % of the particle's volume;
//! - the penalty's share: `Σ d_i A_i` over the coupling points (penetration × area), the
//!   volume the penalty lets the substrate overlap so that it can push, in %;
//! - the overlap by the depth of its cell's centre inside the particle's outline, in cells of
//!   the refined zone and in µm (negative: the centre lies outside);
//! - the overlap by the polar angle of the cell's centre about the particle's centroid,
//!   measured from the downward axis (0° the south pole, 90° the equator).
//!
//! Run with `cargo run --release --example rz_leakage -- 25 50 100` (about 1, 4 and 15 s per
//! 10 ns of impact at 25, 50 and 100 cells per diameter on two cores); `mu=`, `shear_limit=`,
//! `activation=` and `stiffness=` among the arguments set `contact.friction`,
//! `contact.shear_limit_factor`, `contact.activation_fraction` and `contact.stiffness_factor`,
//! and `samples=` the sub-cells per element edge of the leakage's quadrature (3, as in
//! `history.csv`).

use std::error::Error;

use coldspray::coupling::rz_cell_overlaps;
use coldspray::mesh::Symmetry;
use coldspray::{Case, RzImpactRun};

/// Report times (ns).
const TIMES_NS: [f64; 4] = [20.0, 40.0, 60.0, 80.0];
/// Upper ends of the depth bands (cells of the refined zone); the last band is open.
const DEPTHS: [f64; 4] = [0.0, 0.5, 1.0, 2.0];
/// Upper ends of the depth bands (µm); the last band is open.
const DEPTHS_UM: [f64; 5] = [0.0, 0.1, 0.2, 0.4, 0.8];
/// Upper ends of the angle bands (degrees); the last band is open.
const ANGLES: [f64; 3] = [30.0, 60.0, 90.0];

fn main() -> Result<(), Box<dyn Error>> {
    let mut case = Case::default();
    let mut resolutions = Vec::new();
    let mut samples = 3;
    for a in std::env::args().skip(1) {
        match a.split_once('=') {
            Some(("mu", v)) => case.contact.friction = v.parse()?,
            Some(("shear_limit", v)) => case.contact.shear_limit_factor = v.parse()?,
            Some(("activation", v)) => case.contact.activation_fraction = v.parse()?,
            Some(("stiffness", v)) => case.contact.stiffness_factor = v.parse()?,
            Some(("samples", v)) => samples = v.parse()?,
            Some((k, _)) => {
                return Err(format!(
                    "unknown setting `{k}`: mu, shear_limit, activation, stiffness or samples"
                )
                .into());
            }
            None => resolutions.push(a.parse::<u32>()?),
        }
    }
    let resolutions = if resolutions.is_empty() {
        vec![25, 50, 100]
    } else {
        resolutions
    };
    println!(
        "friction {}, shear limit factor {}, activation fraction {}, stiffness factor {}, \
         {samples}² samples per element",
        case.contact.friction,
        case.contact.shear_limit_factor,
        case.contact.activation_fraction,
        case.contact.stiffness_factor
    );
    println!(
        "cells/Dp  t ns  leakage %  penalty Σ d A %  by depth (cells) <0 / 0–½ / ½–1 / 1–2 / >2 %   \
         by depth (µm) <0 / 0–0.1 / 0.1–0.2 / 0.2–0.4 / 0.4–0.8 / >0.8 %   \
         by angle <30° / 30–60° / 60–90° / >90° %"
    );
    for n in resolutions {
        study(case.clone(), n, samples)?;
    }
    Ok(())
}

/// Run one resolution and print its rows.
fn study(mut case: Case, n: u32, samples: usize) -> Result<(), Box<dyn Error>> {
    case.mesh.symmetry = Symmetry::Axisymmetric;
    case.mesh.cells_per_diameter = n;
    case.end_time_ns = TIMES_NS[TIMES_NS.len() - 1];
    case.output.paraview = false;
    let mut run = RzImpactRun::build(&case)?;
    let h = run.cell_size;
    for t_ns in TIMES_NS {
        while run.model.time() < t_ns * 1e-9 {
            run.model.step()?;
        }
        let m = &run.model;
        let x = m.solid.positions();
        let (body, cells) = rz_cell_overlaps(
            m.substrate.grid(),
            m.material_fraction(),
            x,
            m.connectivity(),
            samples,
        );
        let leak: f64 = cells.iter().map(|&(_, v)| v).sum();
        let slack: f64 = m
            .coupling()
            .points()
            .zip(m.coupling().penetrations())
            .map(|(p, d)| p.area * d)
            .sum();
        let centroid = volume_centroid(x, m.connectivity());
        let outline: Vec<[[f64; 2]; 2]> = m
            .solid
            .outline()
            .iter()
            .map(|s| [x[s[0]], x[s[1]]])
            .collect();
        let grid = m.substrate.grid();
        let nr = grid.cells()[0];
        let mut by_depth = [0.0; DEPTHS.len() + 1];
        let mut by_um = [0.0; DEPTHS_UM.len() + 1];
        let mut by_angle = [0.0; ANGLES.len() + 1];
        for &(c, v) in cells.iter().filter(|&&(_, v)| v > 0.0) {
            let (i, k) = (c % nr, c / nr);
            let p = [
                0.5 * (grid.r[i] + grid.r[i + 1]),
                0.5 * (grid.z[k] + grid.z[k + 1]),
            ];
            let depth = signed_depth(p, &outline);
            let band =
                |ends: &[f64], d: f64| ends.iter().position(|&e| d < e).unwrap_or(ends.len());
            by_depth[band(&DEPTHS, depth / h)] += v;
            by_um[band(&DEPTHS_UM, depth * 1e6)] += v;
            let angle = p[0].atan2(centroid - p[1]).to_degrees();
            by_angle[ANGLES
                .iter()
                .position(|&a| angle < a)
                .unwrap_or(ANGLES.len())] += v;
        }
        let pc = |v: f64| 100.0 * v / body;
        let list = |b: &[f64]| {
            b.iter()
                .map(|&v| format!("{:.2}", pc(v)))
                .collect::<Vec<_>>()
                .join(" / ")
        };
        println!(
            "{n:>8}  {t_ns:>4.0}  {:>9.2}  {:>15.2}  {:>34}   {:>38}   {}",
            pc(leak),
            pc(slack),
            list(&by_depth),
            list(&by_um),
            list(&by_angle)
        );
    }
    Ok(())
}

/// Axial coordinate (m) of the particle's volume centroid, from its elements' ring volumes.
fn volume_centroid(x: &[[f64; 2]], elements: &[[usize; 4]]) -> f64 {
    let (mut v, mut vz) = (0.0, 0.0);
    for e in elements {
        // Two triangles; the ring volume of each is 2π r̄ A.
        for t in [[e[0], e[1], e[2]], [e[0], e[2], e[3]]] {
            let [a, b, c] = t.map(|n| x[n]);
            let area = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
            let r = (a[0] + b[0] + c[0]) / 3.0;
            let z = (a[1] + b[1] + c[1]) / 3.0;
            v += r * area;
            vz += r * area * z;
        }
    }
    vz / v
}

/// Distance (m) of `p` from the outline, positive inside the particle's section (the outline
/// closed along the axis, which a ray towards +r from `r > 0` never crosses).
fn signed_depth(p: [f64; 2], outline: &[[[f64; 2]; 2]]) -> f64 {
    let mut inside = false;
    let mut dist = f64::INFINITY;
    for &[a, b] in outline {
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let r = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if r > p[0] {
                inside = !inside;
            }
        }
        let ab = [b[0] - a[0], b[1] - a[1]];
        let ap = [p[0] - a[0], p[1] - a[1]];
        let len2 = ab[0] * ab[0] + ab[1] * ab[1];
        let s = if len2 > 0.0 {
            ((ap[0] * ab[0] + ap[1] * ab[1]) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = [ap[0] - s * ab[0], ap[1] - s * ab[1]];
        dist = dist.min((d[0] * d[0] + d[1] * d[1]).sqrt());
    }
    if inside { dist } else { -dist }
}
