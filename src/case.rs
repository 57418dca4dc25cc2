//! The case: everything a run needs, as read from a RON file. Units are those people
//! speak (µm, m/s, °C, ns) and are named in the field; the model converts to SI.
//! The checks of every field are in `validate`, the `--set` overrides in `assign`.

use std::collections::BTreeSet;

use coldspray_euler::EulerSettings;
use coldspray_euler::settings::MAX_HOURGLASS;
use coldspray_lagrange::{BulkViscosity, Hourglass, HourglassForm, SolverSettings, StressRate};
use coldspray_mesh::Symmetry;
use serde::{Deserialize, Deserializer, Serialize};
use thiserror::Error;

mod assign;
mod validate;

#[cfg(test)]
mod tests;

/// Why a case was rejected.
#[derive(Debug, Error)]
pub enum CaseError {
    /// The RON text could not be parsed (syntax, unknown field, wrong type).
    #[error("{origin}: {message}")]
    Parse {
        /// File name or `"case"`.
        origin: String,
        /// What the parser said, with line and column.
        message: String,
    },
    /// A value outside its allowed range.
    #[error("{field} = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        /// Path of the field (`particle.diameter_um`).
        field: String,
        /// The value given.
        value: String,
        /// The allowed range.
        allowed: String,
    },
    /// A `--set` override that names no field.
    #[error("--set {key}: no such field; nearby keys: {suggestions}")]
    UnknownKey {
        /// The path given.
        key: String,
        /// Valid keys close to it.
        suggestions: String,
    },
    /// A `--set` override without `=`, or whose value does not fit the field.
    #[error("--set {assignment}: {message}")]
    BadOverride {
        /// The `KEY=VALUE` text.
        assignment: String,
        /// What is wrong.
        message: String,
    },
    /// No built-in example of that name.
    #[error("no example named '{name}'; available: {available}")]
    UnknownExample {
        /// Name asked for.
        name: String,
        /// Names there are.
        available: String,
    },
}

/// Shape of the Lagrangian body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Shape {
    /// A sphere of diameter `diameter_um`.
    Sphere,
    /// A cylinder (rod) of diameter `diameter_um` and length `length_um`, axis along z.
    Cylinder,
}

/// The Lagrangian body (the particle, or the rod of a Taylor test). It moves along −z
/// towards the target, whose surface is the plane z = 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Particle {
    /// Sphere or cylinder.
    pub shape: Shape,
    /// Diameter (µm).
    pub diameter_um: f64,
    /// Length of a cylinder (µm); unused for a sphere.
    #[serde(default)]
    pub length_um: Option<f64>,
    /// Material: a library name (`copper`) or the path of a RON material file.
    pub material: String,
    /// Impact velocity, towards the target (m/s).
    pub velocity_m_s: f64,
    /// Initial temperature (°C).
    pub temperature_c: f64,
    /// How the body is modelled: a Lagrangian mesh (default) or Eulerian material on a
    /// fixed grid (a rod on a rigid wall only: the check of the Eulerian solver).
    #[serde(default)]
    pub formulation: Formulation,
}

/// How a body is modelled.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Formulation {
    /// A hexahedral mesh moving with the material (`crates/lagrange`).
    #[default]
    Lagrangian,
    /// Material flowing through a fixed grid of cells of the element size (`crates/euler`);
    /// the rigid wall is the grid's frictionless bottom face.
    Eulerian,
}

/// What the body hits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Target {
    /// A rigid, fixed, frictionless wall z = 0 (the Taylor test).
    RigidWall {
        /// Initial distance between the body and the wall (µm).
        gap_um: f64,
    },
    /// The Eulerian substrate described by the case's `substrate` section (the paper's
    /// model): its top is the plane z = 0 and the particle starts just above it.
    Substrate,
}

/// Face condition of the substrate's outer (bottom and side) faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SubstrateBoundary {
    /// Viscous dashpots (Lysmer & Kuhlemeyer 1969): a semi-infinite substrate (the paper's AH runs).
    NonReflecting,
    /// Velocity held at zero (the paper's CTD runs).
    Fixed,
}

/// The Eulerian substrate (used when `target` is `Substrate`). Sizes are in particle radii
/// or diameters, so that one section serves every particle size.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Substrate {
    /// Material: a library name (`peek`) or the path of a RON material file. Default `peek`.
    pub material: String,
    /// Initial temperature (°C). Default 25.
    pub temperature_c: f64,
    /// Half-width of the substrate from the impact axis, in particle radii. Default 10 (the paper).
    pub width_radii: f64,
    /// Depth of the substrate, in particle radii. Default 10 (the paper).
    pub depth_radii: f64,
    /// Height of the void above the substrate, in particle diameters. Default 1.
    pub void_height_diameters: f64,
    /// Half-width of the uniformly refined box, in particle radii. Default 1.5.
    pub refined_half_width_radii: f64,
    /// Depth of the refined box, in particle diameters. Default 1.2.
    pub refined_depth_diameters: f64,
    /// Largest ratio of neighbouring cells outside the refined box. Default 1.15.
    pub grading_ratio: f64,
    /// Condition on the bottom and outer side faces. Default `non_reflecting`.
    pub boundary: SubstrateBoundary,
    /// Hourglass control of the substrate's cells, scaled as the particle's
    /// (`solver.hourglass`). Default `Viscous`, coefficient 0.1; the Eulerian solver has the
    /// viscous form only.
    pub hourglass: Hourglass,
    /// Bulk viscosity of the substrate's cells, in the particle's form
    /// `q = ρ L (linear · c |ε̇_v| + quadratic² L ε̇_v²)` in compression (`solver.bulk_viscosity`).
    /// Default linear 0.06, quadratic 1.5 (LS-DYNA's); a coefficient left out takes its
    /// default here, not the particle's.
    #[serde(deserialize_with = "substrate_bulk_viscosity")]
    pub bulk_viscosity: BulkViscosity,
}

/// The substrate's default bulk viscosity: the Eulerian solver's defaults.
fn default_substrate_bulk_viscosity() -> BulkViscosity {
    let d = EulerSettings::default();
    BulkViscosity {
        linear: d.linear_viscosity,
        quadratic: d.quadratic_viscosity,
    }
}

/// Reads `substrate.bulk_viscosity`, a coefficient left out taking the substrate's default.
fn substrate_bulk_viscosity<'de, D: Deserializer<'de>>(d: D) -> Result<BulkViscosity, D::Error> {
    fn linear() -> f64 {
        default_substrate_bulk_viscosity().linear
    }
    fn quadratic() -> f64 {
        default_substrate_bulk_viscosity().quadratic
    }
    #[derive(Deserialize)]
    #[serde(rename = "BulkViscosity", deny_unknown_fields)]
    struct Fields {
        #[serde(default = "linear")]
        linear: f64,
        #[serde(default = "quadratic")]
        quadratic: f64,
    }
    let f = Fields::deserialize(d)?;
    Ok(BulkViscosity {
        linear: f.linear,
        quadratic: f.quadratic,
    })
}

impl Default for Substrate {
    fn default() -> Self {
        Substrate {
            material: "peek".into(),
            temperature_c: 25.0,
            width_radii: 10.0,
            depth_radii: 10.0,
            void_height_diameters: 1.0,
            refined_half_width_radii: 1.5,
            refined_depth_diameters: 1.2,
            grading_ratio: 1.15,
            boundary: SubstrateBoundary::NonReflecting,
            hourglass: Hourglass {
                form: HourglassForm::Viscous,
                coefficient: EulerSettings::default().hourglass,
            },
            bulk_viscosity: default_substrate_bulk_viscosity(),
        }
    }
}

/// Particle–substrate contact (penalty coupling).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Contact {
    /// Coulomb friction coefficient (–). Default 0.35 (the paper).
    pub friction: f64,
    /// Penalty stiffness factor α of `k = α K A / h` (–). Default 1.
    pub stiffness_factor: f64,
    /// Coupling points per facet edge (–). Default 2.
    pub points_per_edge: u32,
    /// Material volume fraction above which a coupling point is in contact (–). Default 0.1.
    pub activation_fraction: f64,
    /// Factor β of the friction's shear-stress limit (–): the friction traction never
    /// exceeds β σ_y/√3 of the substrate beside the point. Default 1; 0 turns it off.
    pub shear_limit_factor: f64,
}

impl Default for Contact {
    fn default() -> Self {
        let d = coldspray_coupling::CouplingSettings::default();
        Contact {
            friction: d.friction,
            stiffness_factor: d.stiffness_factor,
            points_per_edge: d.points_per_edge as u32,
            activation_fraction: d.activation_fraction,
            shear_limit_factor: d.shear_limit_factor,
        }
    }
}

impl Contact {
    /// The coupling's settings.
    pub fn settings(&self) -> coldspray_coupling::CouplingSettings {
        coldspray_coupling::CouplingSettings {
            friction: self.friction,
            stiffness_factor: self.stiffness_factor,
            points_per_edge: self.points_per_edge as usize,
            activation_fraction: self.activation_fraction,
            shear_limit_factor: self.shear_limit_factor,
        }
    }
}

/// How heat is treated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThermalMode {
    /// Adiabatic heating (the paper's AH): plastic work × inelastic heat fraction heats
    /// each element and cell where it is done; friction heat is counted as dissipated
    /// energy only, so the Johnson–Cook law caps every temperature at the melting point, as
    /// the paper observes for its AH runs. Any substrate boundary is allowed.
    #[default]
    Adiabatic,
    /// Coupled temperature–displacement (the paper's CTD): adiabatic heating plus friction
    /// heat at the contact, heat conduction in the particle and the substrate, and heat
    /// across the contact through the gap conductance. The substrate's bottom and outer sides are fixed, mechanically and at
    /// the substrate's initial temperature, as in the paper (no non-reflecting boundary).
    Coupled,
}

/// Thermal treatment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Thermal {
    /// Thermal mode. Default `adiabatic`.
    pub mode: ThermalMode,
    /// In coupled mode, whether heat is conducted and friction heats the contact (–).
    /// Default true; `false` leaves the coupled model with the adiabatic mode's physics (a
    /// check: it then equals an adiabatic run with fixed outer faces).
    pub conduction: bool,
    /// Gap conductance across the particle–substrate contact (W/(m²·K)). Default 1e7.
    pub gap_conductance_w_m2k: f64,
    /// Share of friction heat entering the particle (–, in [0, 1]). Default 0.5: equal
    /// halves, the default of the commercial code the paper used (`*GAP HEAT GENERATION`);
    /// none: the ratio of the two materials' thermal effusivities `√(kρc_p)` (Blok's
    /// partition for sliding bodies, which sends 98 % of it into copper against PEEK).
    pub friction_heat_to_particle: Option<f64>,
    /// Cooling after the impact: heat conduction alone on the final geometry for this long
    /// (µs; implicit). Default 0 (none).
    pub cooling_time_us: f64,
}

impl Default for Thermal {
    fn default() -> Self {
        Thermal {
            mode: ThermalMode::Adiabatic,
            conduction: true,
            gap_conductance_w_m2k: coldspray_thermal::GapConductance::default().conductance,
            friction_heat_to_particle: Some(0.5),
            cooling_time_us: 0.0,
        }
    }
}

/// Mesh resolution and symmetry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// Elements across the body's diameter (–): the element size is `diameter / cells`.
    pub cells_per_diameter: u32,
    /// Elements across the particle's diameter when it hits the substrate (–), apart from
    /// the substrate's cells; `None` (the default) for `cells_per_diameter`.
    #[serde(default)]
    pub particle_elements_per_diameter: Option<u32>,
    /// Which part is modelled (default quarter: symmetry planes x = 0 and y = 0).
    #[serde(default)]
    pub symmetry: Symmetry,
}

impl MeshSpec {
    /// Elements across the particle's diameter (–): `particle_elements_per_diameter`, or
    /// `cells_per_diameter` when that is not set.
    pub fn particle_elements(&self) -> u32 {
        self.particle_elements_per_diameter
            .unwrap_or(self.cells_per_diameter)
    }
}

/// Time integration and the solver's numerical settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solver {
    /// Courant factor on the stable step (–), default 0.8.
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// Hourglass control (default viscous, coefficient 0.1).
    #[serde(default)]
    pub hourglass: Hourglass,
    /// Objective stress rate (default Jaumann).
    #[serde(default)]
    pub stress_rate: StressRate,
    /// Bulk viscosity (default linear 0.06, quadratic 1.2).
    #[serde(default)]
    pub bulk_viscosity: BulkViscosity,
    /// The run stops when the time step falls below this fraction of the first step (–),
    /// default 1e-3: a collapsing step means a crushed element or cell.
    #[serde(default = "default_min_dt_fraction")]
    pub min_dt_fraction: f64,
    /// The run stops when the relative energy balance error exceeds this at an output
    /// time (–), default 0.05.
    #[serde(default = "default_max_energy_error")]
    pub max_energy_error: f64,
    /// Multi-rate time stepping of an impact (default `auto`): the particle takes substeps
    /// inside the substrate's step; `off` steps both at the smaller stable step.
    #[serde(default)]
    pub subcycling: Subcycling,
}

/// Multi-rate time stepping ([`Solver::subcycling`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Subcycling {
    /// The substrate takes its own stable step and the particle as many substeps inside it
    /// as its stable step needs.
    #[default]
    #[serde(alias = "Auto")]
    Auto,
    /// One common step, the smaller of the two stable steps.
    #[serde(alias = "Off")]
    Off,
}

fn default_cfl() -> f64 {
    0.8
}

fn default_min_dt_fraction() -> f64 {
    1e-3
}

fn default_max_energy_error() -> f64 {
    0.05
}

impl Default for Solver {
    fn default() -> Self {
        Solver {
            cfl: default_cfl(),
            hourglass: Hourglass::default(),
            stress_rate: StressRate::default(),
            bulk_viscosity: BulkViscosity::default(),
            min_dt_fraction: default_min_dt_fraction(),
            max_energy_error: default_max_energy_error(),
            subcycling: Subcycling::default(),
        }
    }
}

impl Solver {
    /// The Lagrangian solver's settings.
    pub fn lagrange(&self) -> SolverSettings {
        SolverSettings {
            hourglass: self.hourglass,
            stress_rate: self.stress_rate,
            bulk_viscosity: self.bulk_viscosity,
        }
    }
}

/// What is written to the output folder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Interval between history rows and ParaView frames (ns).
    pub interval_ns: f64,
    /// Write ParaView files (`.vtu` per output time and a `.pvd`).
    #[serde(default = "yes")]
    pub paraview: bool,
    /// Times at which a mid-plane section is recorded (ns): the first step at or after each
    /// (default none; each in [0, end_time_ns]).
    #[serde(default)]
    pub section_times_ns: Vec<f64>,
}

fn yes() -> bool {
    true
}

impl Output {
    /// `section_times_ns` in increasing order, each once: the order of the recorded sections.
    pub fn sorted_section_times(&self) -> Vec<f64> {
        let mut t = self.section_times_ns.clone();
        t.sort_by(f64::total_cmp);
        t.dedup();
        t
    }
}

/// A whole case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Name of the case (letters, digits, `-`, `_`), used for the default output folder.
    pub name: String,
    /// The Lagrangian body.
    pub particle: Particle,
    /// What it hits.
    pub target: Target,
    /// Mesh resolution and symmetry.
    pub mesh: MeshSpec,
    /// Simulated time (ns).
    pub end_time_ns: f64,
    /// Solver settings.
    #[serde(default)]
    pub solver: Solver,
    /// Outputs.
    pub output: Output,
    /// The substrate, when `target` is `Substrate`.
    #[serde(default)]
    pub substrate: Substrate,
    /// Particle–substrate contact.
    #[serde(default)]
    pub contact: Contact,
    /// Thermal treatment.
    #[serde(default)]
    pub thermal: Thermal,
}

impl Default for Case {
    /// The paper's baseline: a 20 µm copper particle at 400 m/s and 150 °C onto PEEK at
    /// 25 °C, quarter model, adiabatic, friction 0.35 (the text of `coldspray example baseline`).
    fn default() -> Self {
        Case::from_ron(include_str!("examples/baseline.ron"), "baseline")
            .expect("the built-in baseline case parses")
    }
}

impl Case {
    /// The Taylor test of Johnson & Cook (1983): an OFHC copper rod, 25.4 mm long and
    /// 7.6 mm across, hitting a rigid wall at 190 m/s.
    pub fn taylor() -> Self {
        Case {
            name: "taylor".into(),
            particle: Particle {
                shape: Shape::Cylinder,
                diameter_um: 7600.0,
                length_um: Some(25400.0),
                material: "copper".into(),
                velocity_m_s: 190.0,
                temperature_c: 25.0,
                formulation: Formulation::Lagrangian,
            },
            target: Target::RigidWall { gap_um: 0.0 },
            mesh: MeshSpec {
                cells_per_diameter: 8,
                particle_elements_per_diameter: None,
                symmetry: Symmetry::Quarter,
            },
            end_time_ns: 80_000.0,
            solver: Solver::default(),
            output: Output {
                interval_ns: 2_000.0,
                paraview: true,
                section_times_ns: Vec::new(),
            },
            substrate: Substrate::default(),
            contact: Contact::default(),
            thermal: Thermal::default(),
        }
    }
}

/// The built-in example cases by name, with their commented RON text.
const EXAMPLES: &[(&str, &str)] = &[
    ("baseline", include_str!("examples/baseline.ron")),
    ("taylor", include_str!("examples/taylor.ron")),
    ("taylor-euler", include_str!("examples/taylor-euler.ron")),
];

/// Names of the built-in examples.
pub fn example_names() -> Vec<&'static str> {
    EXAMPLES.iter().map(|(n, _)| *n).collect()
}

/// The commented RON text of the built-in example `name`.
pub fn example(name: &str) -> Result<&'static str, CaseError> {
    EXAMPLES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .ok_or_else(|| CaseError::UnknownExample {
            name: name.into(),
            available: example_names().join(", "),
        })
}

/// Largest impact velocity a case may ask for (m/s).
pub const MAX_VELOCITY_M_S: f64 = 2000.0;

/// Memory a run may use (bytes): the machine's physical memory (`/proc/meminfo`), else 16 GB.
pub fn memory_limit_bytes() -> f64 {
    let total_kb = std::fs::read_to_string("/proc/meminfo").ok().and_then(|t| {
        t.lines()
            .find(|l| l.starts_with("MemTotal:"))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse::<f64>().ok())
    });
    total_kb.map_or(16e9, |kb| kb * 1024.0)
}

impl Case {
    /// Parse a case from RON text; `origin` names it in errors.
    pub fn from_ron(text: &str, origin: &str) -> Result<Case, CaseError> {
        ron::from_str(text).map_err(|e| CaseError::Parse {
            origin: origin.into(),
            message: e.to_string(),
        })
    }

    /// The case as RON text.
    pub fn to_ron(&self) -> String {
        ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default()).unwrap_or_default()
    }

    /// The substrate solver's settings: the case's Courant number (at most 0.9, the Eulerian
    /// solver's limit) and the substrate's hourglass and bulk viscosity coefficients.
    pub fn substrate_settings(&self) -> EulerSettings {
        let s = &self.substrate;
        EulerSettings {
            cfl: self.solver.cfl.min(0.9),
            linear_viscosity: s.bulk_viscosity.linear,
            quadratic_viscosity: s.bulk_viscosity.quadratic,
            hourglass: s.hourglass.coefficient,
            ..EulerSettings::default()
        }
    }

    /// The substrate grid the case asks for (SI units).
    pub fn grid_spec(&self) -> coldspray_mesh::GridSpec {
        let s = &self.substrate;
        let dp = self.particle.diameter_um * 1e-6;
        let rp = 0.5 * dp;
        coldspray_mesh::GridSpec {
            spacing: dp / self.mesh.cells_per_diameter as f64,
            refined_half_width: [s.refined_half_width_radii * rp; 2],
            refined_depth: s.refined_depth_diameters * dp,
            refined_height: s.void_height_diameters * dp,
            half_width: [s.width_radii * rp; 2],
            depth: s.depth_radii * rp,
            void_height: s.void_height_diameters * dp,
            grading_ratio: s.grading_ratio,
            symmetry: self.mesh.symmetry,
        }
    }
}
