//! What the 3D and the r–z impact runners print alike: the `check` report of a built model
//! and the log line of a model built for a run.

use coldspray::case::{Case, Subcycling};
use tracing::info;

/// The model facts `check` prints of an impact case, each line's model-specific part
/// already written out.
pub(super) struct CheckReport<'a> {
    /// The model's name after the particle, e.g. `Quarter` or `axisymmetric (r–z)`.
    pub model: &'a str,
    /// Particle material.
    pub particle_material: &'a str,
    /// Substrate material.
    pub substrate_material: &'a str,
    /// The grid's cells, e.g. `16 × 24 = 384 r–z cells`.
    pub grid: String,
    /// Refined cell size (µm).
    pub cell_size_um: f64,
    /// The particle's elements, e.g. `42 ring elements`.
    pub elements: String,
    /// Particle nodes.
    pub nodes: usize,
    /// Coupling points.
    pub coupling_points: usize,
    /// First coupled step (ns).
    pub time_step_ns: f64,
    /// First particle step (ns).
    pub particle_step_ns: f64,
    /// Particle substeps in the first step.
    pub substeps: u64,
    /// Steps to the end time.
    pub estimated_steps: u64,
    /// Approximate memory (MB).
    pub memory_mb: f64,
}

/// Print the `check` report of an impact case.
pub(super) fn print_check(case: &Case, r: &CheckReport) {
    println!("case {} is valid", case.name);
    println!(
        "  particle        {} µm {} sphere at {} m/s, {} model",
        case.particle.diameter_um, r.particle_material, case.particle.velocity_m_s, r.model,
    );
    println!("  substrate       {}", r.substrate_material);
    println!(
        "  grid            {}, refined size {:.3} µm",
        r.grid, r.cell_size_um
    );
    println!(
        "  particle        {} ({} per diameter), {} nodes",
        r.elements,
        case.mesh.particle_elements(),
        r.nodes
    );
    println!("  coupling points {}", r.coupling_points);
    match case.solver.subcycling {
        Subcycling::Auto => println!(
            "  time step       {:.4} ns substrate, {:.4} ns particle × {} substeps (cfl {}, subcycling auto)",
            r.time_step_ns, r.particle_step_ns, r.substeps, case.solver.cfl
        ),
        Subcycling::Off => println!(
            "  time step       {:.4} ns, one for both (cfl {}, subcycling off)",
            r.time_step_ns, case.solver.cfl
        ),
    }
    println!("  steps to end    about {}", r.estimated_steps);
    println!("  memory          {:.1} MB", r.memory_mb);
}

/// Log that the model `what` is built, with its size and first step.
pub(super) fn log_built(cells: usize, elements: usize, dt_ns: f64, steps: u64, what: &str) {
    info!(cells, elements, dt_ns, steps, "{what}");
}
