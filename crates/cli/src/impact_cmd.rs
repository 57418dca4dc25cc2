//! `coldspray run` and `coldspray check` for a case whose target is the substrate: the
//! coupled impact, its summary on the terminal and its pictures.

use std::path::Path;

use anyhow::{Context, Result};
use coldspray::case::Case;
use coldspray::checkpoint;
use coldspray::impact_run::{ImpactResult, ImpactRun, RunOptions, SectionData, run_impact_with};
use coldspray::output::write_atomic;
use tracing::info;

use crate::plots::{self, Section, Series};
use crate::run_cmd::{Bar, progress_span};

/// Run an impact case into `out`, then draw its plots there.
pub fn run(case: &Case, out: &Path, checkpoint_every: Option<f64>) -> Result<()> {
    let mut model = ImpactRun::build(case)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    write_atomic(&out.join("case.ron"), case.to_ron().as_bytes())?;
    let facts = model.info()?;
    info!(
        cells = facts.cells,
        elements = facts.elements,
        dt_ns = facts.time_step_ns,
        steps = facts.estimated_steps,
        "model built"
    );
    let options = RunOptions {
        checkpoint_every,
        resume: None,
    };
    drive(model, out, options)
}

/// Continue the run of the output folder `dir` from its newest valid checkpoint.
pub fn restart(dir: &Path, checkpoint_every: Option<f64>) -> Result<()> {
    let (path, header, ck) = checkpoint::read_latest(dir)?;
    info!(
        file = %path.display(),
        cycle = header.cycle,
        t_ns = header.time * 1e9,
        "restarting"
    );
    let (run, state, every) = match checkpoint::resume(ck)? {
        (checkpoint::Resumed::Impact(run, state), every) => (*run, state, every),
        (checkpoint::Resumed::Rod(model, state), every) => {
            return crate::run_cmd::continue_rod(
                *model,
                dir,
                checkpoint_every.or(every),
                Some(state),
            );
        }
    };
    let options = RunOptions {
        checkpoint_every: checkpoint_every.or(every),
        resume: Some(state),
    };
    drive(run, dir, options)
}

fn drive(run: ImpactRun, out: &Path, options: RunOptions) -> Result<()> {
    crate::run_cmd::catch_ctrl_c();
    let span = progress_span();
    let entered = span.enter();
    let mut bar = Bar::new(&span);
    let result = run_impact_with(run, Some(out), &mut bar, options);
    drop(entered);
    drop(span);
    let (result, run) = result.map_err(|e| crate::run_cmd::stopped(e, out))?;
    draw(&result, &run.case, out)?;
    let s = &result.summary;
    println!(
        "{}: {} cells + {} elements, {} steps ({} of the particle) in {:.1} s \
         ({:.2e} cell-cycles/s, {:.2e} element-cycles/s on {} threads)",
        s.case,
        s.cells,
        s.elements,
        s.cycles,
        s.particle_cycles,
        s.wall_s,
        s.cell_cycles_per_s,
        s.element_cycles_per_s,
        s.threads
    );
    println!(
        "{:.0} m/s: crater depth {:.2} µm, max penetration {:.2} µm at {:.0} ns, {:?} at {:.1} m/s, \
         max substrate temperature {:.0} °C, energy error {:.2e}",
        s.velocity_m_s,
        s.crater_depth_um,
        s.max_penetration_um,
        s.time_of_max_penetration_ns,
        s.outcome,
        s.rebound_velocity_m_s,
        s.max_substrate_temperature_c,
        s.energy_error
    );
    println!(
        "heat ({:?}): melted volume {:.3} µm³, melt depth {:.2} µm, longest above Tm {:.1} ns, \
         above Tg {}",
        s.thermal_mode,
        s.melted_volume_um3,
        s.melt_depth_um,
        s.time_above_tm_ns,
        s.time_above_tg_ns
            .map_or("(no Tg)".to_string(), |t| format!("{t:.1} ns"))
    );
    if let Some(c) = &s.cooling {
        println!(
            "cooling: {:.2} µs in {} implicit steps, {:.1} s; max substrate temperature at the end {:.1} °C",
            c.duration_s * 1e6,
            c.steps,
            c.wall_s,
            c.final_max_temperature_k - coldspray::material::ZERO_CELSIUS_K
        );
    }
    println!("results in {}", out.display());
    Ok(())
}

/// The pictures of an impact run: crater depth and penetration against time, and the
/// mid-plane sections (volume fraction, plastic strain, temperature) at the end, at the
/// asked times and after the cooling.
pub fn draw(result: &ImpactResult, case: &Case, out: &Path) -> Result<()> {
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
    // A model cut at x = 0 is drawn with its mirror image, as the paper's pictures.
    let mirror = case.mesh.symmetry.has_x0();
    let tm = Some(result.summary.substrate_melting_temperature_c);
    section_plots(&result.section, out, velocity, mirror, tm, None)?;
    if let Some(cooled) = &result.cooled_section {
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

/// `coldspray check` of an impact case.
pub fn check(case: &Case) -> Result<()> {
    let mut model = ImpactRun::build(case)?;
    let i = model.info()?;
    println!("case {} is valid", case.name);
    println!(
        "  particle        {} µm {} sphere at {} m/s, {:?} model",
        case.particle.diameter_um,
        model.particle_material.name,
        case.particle.velocity_m_s,
        case.mesh.symmetry
    );
    println!("  substrate       {}", model.substrate_material.name);
    println!(
        "  grid            {} × {} × {} = {} cells, refined size {:.3} µm",
        i.grid[0], i.grid[1], i.grid[2], i.cells, i.cell_size_um
    );
    println!(
        "  particle        {} elements, {} nodes",
        i.elements, i.nodes
    );
    println!("  coupling points {}", i.coupling_points);
    match case.solver.subcycling {
        coldspray::case::Subcycling::Auto => println!(
            "  time step       {:.4} ns substrate, {:.4} ns particle × {} substeps (cfl {}, subcycling auto)",
            i.time_step_ns, i.particle_step_ns, i.substeps, case.solver.cfl
        ),
        coldspray::case::Subcycling::Off => println!(
            "  time step       {:.4} ns, one for both (cfl {}, subcycling off)",
            i.time_step_ns, case.solver.cfl
        ),
    }
    println!("  steps to end    about {}", i.estimated_steps);
    println!("  memory          {:.1} MB", i.memory_mb);
    Ok(())
}
