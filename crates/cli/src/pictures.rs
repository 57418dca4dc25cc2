//! The pictures of an impact run: crater depth and penetration against time, and the
//! mid-plane sections (volume fraction, plastic strain, temperature) at the end, at the
//! asked times and after the cooling. Drawn after a run, by `run` and by every study; the
//! r–z model's are the same files, its r–z plane mirrored about the axis.

use std::path::Path;

use anyhow::Result;
use coldspray::case::Case;
use coldspray::impact_run::{ImpactResult, ImpactRow, ImpactSummary, SectionData};
use coldspray::rz_impact_run::RzImpactResult;

use crate::plots::{self, Section, Series};

/// The pictures of an impact run: crater depth and penetration against time, and the
/// mid-plane sections (volume fraction, plastic strain, temperature) at the end, at the
/// asked times and after the cooling.
pub fn draw(result: &ImpactResult, case: &Case, out: &Path) -> Result<()> {
    // A model cut at x = 0 is drawn with its mirror image, as the paper's pictures.
    let mirror = case.mesh.symmetry.has_x0();
    draw_parts(
        &Parts {
            summary: &result.summary,
            history: &result.history,
            section: &result.section,
            cooled_section: result.cooled_section.as_ref(),
            sections: &result.sections,
            mirror,
        },
        case,
        out,
    )
}

/// The pictures of an r–z impact run, the same files as [`draw`]'s: the sections show the
/// r–z plane and its mirror image at −r, a whole cross-section through the axis.
pub fn draw_rz(result: &RzImpactResult, case: &Case, out: &Path) -> Result<()> {
    // The outline, closed along the axis, is drawn open: mirrored, it continues through its
    // image instead (a line down the axis would cut the particle in two).
    let half = |s: &SectionData| SectionData {
        outline: open_on_axis(&s.outline),
        ..s.clone()
    };
    let sections: Vec<SectionData> = result.sections.iter().map(half).collect();
    let cooled = result.cooled_section.as_ref().map(half);
    draw_parts(
        &Parts {
            summary: &result.summary.impact,
            history: &result.history,
            section: &half(&result.section),
            cooled_section: cooled.as_ref(),
            sections: &sections,
            mirror: true,
        },
        case,
        out,
    )
}

/// `outline` without its closing point when it starts and ends at the same point on the
/// axis x = 0.
fn open_on_axis(outline: &[(f64, f64)]) -> Vec<(f64, f64)> {
    match (outline.first(), outline.last()) {
        (Some(a), Some(b)) if outline.len() > 2 && a == b && a.0 == 0.0 => {
            outline[..outline.len() - 1].to_vec()
        }
        _ => outline.to_vec(),
    }
}

/// What the pictures of an impact are drawn from.
struct Parts<'a> {
    summary: &'a ImpactSummary,
    history: &'a [ImpactRow],
    section: &'a SectionData,
    cooled_section: Option<&'a SectionData>,
    sections: &'a [SectionData],
    /// Draw the sections with their mirror image about x = 0.
    mirror: bool,
}

/// The pictures of [`draw`] from their parts.
fn draw_parts(result: &Parts<'_>, case: &Case, out: &Path) -> Result<()> {
    let crater: Vec<(f64, f64)> = result
        .history
        .iter()
        .map(|r| (r.time_ns, r.crater_depth_um))
        .collect();
    let penetration: Vec<(f64, f64)> = result
        .history
        .iter()
        .map(|r| (r.time_ns, r.penetration_um))
        .collect();
    plots::line_plot(
        &out.join("crater_depth.png"),
        &format!(
            "Crater depth, {:.0} µm particle at {:.0} m/s",
            result.summary.diameter_um, result.summary.velocity_m_s
        ),
        "time (ns)",
        "depth below the original surface (µm)",
        &[
            Series {
                name: "crater depth (axis)",
                points: &crater,
            },
            Series {
                name: "particle lowest point",
                points: &penetration,
            },
        ],
        plots::DEFAULT_SIZE,
    )?;
    let velocity = result.summary.velocity_m_s;
    let mirror = result.mirror;
    let tm = Some(result.summary.substrate_melting_temperature_c);
    section_plots(result.section, out, velocity, mirror, tm, None)?;
    if let Some(cooled) = result.cooled_section {
        section_plots(cooled, out, velocity, mirror, tm, Some("cooled"))?;
    }
    // Named by the time asked for; the title gives the time of the step taken.
    for (s, asked) in result
        .sections
        .iter()
        .zip(case.output.sorted_section_times())
    {
        section_plots(
            s,
            out,
            velocity,
            mirror,
            tm,
            Some(&format!("{}ns", time_tag(asked))),
        )?;
    }
    Ok(())
}

/// A section's time for a file name: ns with at most two decimals, trailing zeros dropped
/// (`20`, `12.5`).
fn time_tag(time_ns: f64) -> String {
    let s = format!("{time_ns:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The three section pictures; `tag` (a time such as `20ns`, or `cooled`) makes
/// `section_<field>_<tag>.png` with the time in the title, else `section_<field>.png` (the
/// end). The temperature picture greys what lies above `tm_c` (melted, as the paper's Figs
/// 4 and 8).
fn section_plots(
    section: &SectionData,
    out: &Path,
    velocity: f64,
    mirror: bool,
    tm_c: Option<f64>,
    tag: Option<&str>,
) -> Result<()> {
    let time = format!("t = {:.1} ns, Vp = {velocity:.0} m/s", section.time_ns);
    let outlines = [section.outline.clone()];
    for (field, title, values, unit, range, grey) in [
        (
            "volume_fraction",
            "Substrate volume fraction, mid-plane",
            &section.volume_fraction,
            "volume fraction (–)",
            Some((0.0, 1.0)),
            None,
        ),
        (
            "plastic_strain",
            "Volume-averaged equivalent plastic strain, mid-plane",
            &section.plastic_strain,
            "PEEQVAVG (–)",
            None,
            None,
        ),
        (
            "temperature",
            "Mass-averaged temperature, mid-plane (grey: melted)",
            &section.temperature_c,
            "temperature (°C)",
            None,
            tm_c,
        ),
    ] {
        let (file, title) = match tag {
            Some(t) => (
                format!("section_{field}_{t}.png"),
                format!("{title}, t = {:.1} ns", section.time_ns),
            ),
            None => (format!("section_{field}.png"), title.to_string()),
        };
        plots::section_plot(
            &out.join(file),
            &Section {
                x_nodes: &section.x_um,
                z_nodes: &section.z_um,
                values,
                range,
                unit_label: unit,
                title: &title,
                time_label: &time,
                outlines: &outlines,
                mirror,
                overflow_grey_above: grey,
            },
            plots::DEFAULT_SIZE,
        )?;
    }
    Ok(())
}
