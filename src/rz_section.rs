//! The section of the r–z impact for pictures: the substrate's fields on the r–z plane and
//! the particle's half outline, as the 3D model's mid-plane [`SectionData`] (x = r).

use std::collections::{BTreeMap, BTreeSet};

use coldspray_material::ZERO_CELSIUS_K;

use crate::rz_impact::RzImpactModel;
use crate::rz_impact_run::RzImpactRun;
use crate::section::SectionData;

impl RzImpactRun {
    /// The section of the r–z plane at the present time: node x = r and z of the grid (µm),
    /// per cell (i + nr·k) the substrate volume fraction `Σ φ_m`, the volume-averaged plastic
    /// strain `Σ φ_m ε_p,m / Σ φ_m` and the mass-averaged temperature `Σ M_m T_m / Σ M_m`
    /// (°C), both NaN where the cell is less than half full (the 3D section's rule), and the
    /// particle's outline, closed along the axis.
    pub fn section(&self) -> SectionData {
        let m = &self.model;
        let grid = m.substrate.grid();
        let n = grid.cell_count();
        let mut section = SectionData {
            x_um: grid.r.iter().map(|v| v * 1e6).collect(),
            z_um: grid.z.iter().map(|v| v * 1e6).collect(),
            volume_fraction: Vec::with_capacity(n),
            plastic_strain: Vec::with_capacity(n),
            temperature_c: Vec::with_capacity(n),
            outline: outline(m),
            time_ns: m.time() * 1e9,
        };
        let materials = &m.substrate.cells().materials;
        for c in 0..n {
            let (mut phi, mut eqps, mut mass, mut heat) = (0.0, 0.0, 0.0, 0.0);
            for f in materials {
                let (fm, rho) = (f.volume_fraction[c], f.density[c]);
                phi += fm;
                eqps += fm * f.plastic_strain[c];
                mass += rho * fm;
                heat += rho * fm * f.temperature[c];
            }
            // Cells at least half full of material show its fields.
            let has = phi >= 0.5;
            section.volume_fraction.push(phi);
            section
                .plastic_strain
                .push(if has { eqps / phi } else { f64::NAN });
            section.temperature_c.push(if has && mass > 0.0 {
                heat / mass - ZERO_CELSIUS_K
            } else {
                f64::NAN
            });
        }
        section
    }
}

/// The particle's outline in the r–z plane (µm, `(r, z)`): its coupled segments followed
/// head to tail from the axis node where they leave the axis round to the axis again, then
/// the first point once more, which closes the half-disk along the axis.
fn outline(m: &RzImpactModel) -> Vec<(f64, f64)> {
    let x = m.solid.positions();
    let segments = m.segments();
    let next: BTreeMap<usize, usize> = segments.iter().map(|&[a, b]| (a, b)).collect();
    let heads: BTreeSet<usize> = segments.iter().map(|s| s[1]).collect();
    // An open chain starts at the node no segment ends at; a closed one anywhere.
    let Some(start) = segments
        .iter()
        .map(|s| s[0])
        .find(|a| !heads.contains(a))
        .or_else(|| segments.first().map(|s| s[0]))
    else {
        return Vec::new();
    };
    let point = |n: usize| (x[n][0] * 1e6, x[n][1] * 1e6);
    let mut out = Vec::with_capacity(segments.len() + 2);
    out.push(point(start));
    let mut at = start;
    for _ in 0..segments.len() {
        match next.get(&at) {
            Some(&to) if to != start => {
                out.push(point(to));
                at = to;
            }
            _ => break,
        }
    }
    out.push(point(start));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;
    use crate::progress::Silent;
    use crate::rz_impact_run::run_rz_impact;

    /// The default case in r–z with the overrides `kv`.
    fn rz_case(kv: &[&str]) -> Case {
        let mut c = Case::default();
        c.set("mesh.symmetry=axisymmetric").unwrap();
        for s in kv {
            c.set(s).unwrap();
        }
        c
    }

    /// The section of a short r–z impact (6 cells per diameter, 3 ns): the grid's node and
    /// cell counts, the substrate full below the crater and empty above the particle, its
    /// fields where full (no plastic strain and the substrate's temperature far from the
    /// impact) and NaN where empty, and the particle's outline closed along the axis, as
    /// wide as its radius and as high as its diameter within one cell.
    #[test]
    fn the_rz_section_holds_the_grid_fields_and_the_closed_outline() {
        let case = rz_case(&[
            "mesh.cells_per_diameter=6",
            "end_time_ns=3",
            "output.interval_ns=1",
        ]);
        let run = RzImpactRun::build(&case).unwrap();
        let (result, run) = run_rz_impact(run, None, &mut Silent).unwrap();
        let s = run.section();
        let grid = run.model.substrate.grid();
        let [nr, nz] = grid.cells();
        assert_eq!((s.x_um.len(), s.z_um.len()), (nr + 1, nz + 1));
        for v in [&s.volume_fraction, &s.plastic_strain, &s.temperature_c] {
            assert_eq!(v.len(), nr * nz);
        }
        assert_eq!(s.x_um[0], 0.0);
        assert!((s.time_ns - run.model.time() * 1e9).abs() < 1e-12);
        // The end section is the state at the end (NaN compared as NaN).
        assert_eq!(format!("{:?}", result.section), format!("{s:?}"));
        let dp = case.particle.diameter_um;
        let h = dp / 6.0;
        let t0 = case.substrate.temperature_c;
        let (mut deep, mut above) = (0, 0);
        for k in 0..nz {
            for i in 0..nr {
                let c = grid.cell_index(i, k);
                let [r, z] = grid.cell_center(i, k).map(|v| v * 1e6);
                let (phi, ep, t) = (
                    s.volume_fraction[c],
                    s.plastic_strain[c],
                    s.temperature_c[c],
                );
                if z < -0.5 * dp {
                    deep += 1;
                    assert!((phi - 1.0).abs() < 1e-12, "cell ({i}, {k}) φ = {phi}");
                    assert!(ep.is_finite() && t.is_finite());
                    if r > 2.0 * dp || z < -2.0 * dp {
                        assert!(ep.abs() < 1e-12, "cell ({i}, {k}) ε_p = {ep}");
                        assert!((t - t0).abs() < 1e-9, "cell ({i}, {k}) T = {t} °C");
                    }
                } else if z > h {
                    above += 1;
                    assert_eq!(phi, 0.0, "cell ({i}, {k}) above the surface");
                    assert!(ep.is_nan() && t.is_nan());
                }
            }
        }
        assert!(deep > nr && above > nr, "deep {deep}, above {above}");
        // The outline: closed, starting and ending on the axis, the particle's extent.
        let o = &s.outline;
        assert_eq!(o.len(), run.model.segments().len() + 2);
        assert_eq!(o.first(), o.last());
        assert_eq!(o[0].0, 0.0);
        assert_eq!(o[o.len() - 2].0, 0.0);
        let (r0, r1, z0, z1) = o.iter().fold(
            (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            |a, &(r, z)| (a.0.min(r), a.1.max(r), a.2.min(z), a.3.max(z)),
        );
        println!(
            "outline r {r0:.3}..{r1:.3} µm, z {z0:.3}..{z1:.3} µm (radius {}, cell {h:.3} µm)",
            0.5 * dp
        );
        assert_eq!(r0, 0.0);
        assert!((r1 - 0.5 * dp).abs() < h, "r extent {r1}");
        assert!((z1 - z0 - dp).abs() < h, "z extent {}", z1 - z0);
        // The lowest point is the model's penetration, to the mid-points of its segments.
        let pen = run.model.particle_penetration() * 1e6;
        assert!((-z0 - pen).abs() < h, "lowest {z0}, penetration {pen}");
    }

    /// The r–z run takes a section at the first step at or after each of
    /// `output.section_times_ns` (sorted, each once) and one at the end.
    #[test]
    fn the_rz_run_takes_its_sections_at_the_asked_times() {
        let case = rz_case(&[
            "mesh.cells_per_diameter=6",
            "end_time_ns=4",
            "output.interval_ns=2",
            "output.section_times_ns=[3, 0, 1.5, 3]",
        ]);
        let run = RzImpactRun::build(&case).unwrap();
        let (dt, _) = RzImpactRun::build(&case)
            .unwrap()
            .model
            .planned_step()
            .unwrap();
        let (result, run) = run_rz_impact(run, None, &mut Silent).unwrap();
        let times: Vec<f64> = result.sections.iter().map(|s| s.time_ns).collect();
        println!(
            "sections at {times:?} ns (asked 0, 1.5, 3), step {:.4} ns",
            dt * 1e9
        );
        assert_eq!(times.len(), 3);
        assert_eq!(times[0], 0.0);
        for (t, asked) in times.iter().zip([0.0, 1.5, 3.0]) {
            // The first step at or after: no later than the step that crosses it (the step may grow a little).
            assert!(
                *t >= asked * (1.0 - 1e-12) && *t < asked + 1.5 * dt * 1e9,
                "{t}"
            );
        }
        assert!(times.windows(2).all(|w| w[0] < w[1]));
        // The first section is the initial state: the particle's undeformed outline above
        // the surface, the substrate undisturbed.
        let s0 = &result.sections[0];
        assert!(s0.outline.iter().all(|&(_, z)| z > 0.0));
        assert!(s0.plastic_strain.iter().all(|&e| e.is_nan() || e == 0.0));
        assert!((result.section.time_ns - run.model.time() * 1e9).abs() < 1e-12);
        assert!(result.cooled_section.is_none());
    }
}
