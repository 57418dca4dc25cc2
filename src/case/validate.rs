//! Checking a case: every field against its allowed range, and the memory the model will
//! need before anything is allocated.

use super::*;

/// Bytes of solver state and scratch per substrate cell and per particle element, for the
/// memory estimate made before anything is allocated (about 60 and 80 doubles).
const BYTES_PER_CELL: f64 = 60.0 * 8.0 + 40.0 * 8.0;
const BYTES_PER_ELEMENT: f64 = 80.0 * 8.0 + 30.0 * 8.0;

fn range(field: &str, value: f64, ok: bool, allowed: &str) -> Result<(), CaseError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(CaseError::OutOfRange {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        })
    }
}

impl Case {
    /// Check every value; the error names the field, the value and the allowed range.
    pub fn validate(&self) -> Result<(), CaseError> {
        let ok_name = !self.name.is_empty()
            && self.name.len() <= 64
            && self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
        if !ok_name {
            return Err(CaseError::OutOfRange {
                field: "name".into(),
                value: format!("{:?}", self.name),
                allowed: "1 to 64 letters, digits, '-' or '_'".into(),
            });
        }
        let p = &self.particle;
        if self.mesh.symmetry == Symmetry::Axisymmetric
            && (self.target != Target::Substrate
                || p.shape != Shape::Sphere
                || p.formulation != Formulation::Lagrangian)
        {
            return Err(CaseError::OutOfRange {
                field: "mesh.symmetry".into(),
                value: "axisymmetric".into(),
                allowed: "axisymmetric only for a Lagrangian sphere on the substrate (target \
                          Substrate); quarter, half or full otherwise"
                    .into(),
            });
        }
        range(
            "particle.diameter_um",
            p.diameter_um,
            p.diameter_um >= 0.1 && p.diameter_um <= 1e5,
            "[0.1, 1e5] µm",
        )?;
        match (p.shape, p.length_um) {
            (Shape::Cylinder, None) => {
                return Err(CaseError::OutOfRange {
                    field: "particle.length_um".into(),
                    value: "none".into(),
                    allowed: "a length in [0.1, 1e6] µm for a cylinder".into(),
                });
            }
            (Shape::Cylinder, Some(l)) => range(
                "particle.length_um",
                l,
                (0.1..=1e6).contains(&l),
                "[0.1, 1e6] µm",
            )?,
            (Shape::Sphere, _) => {}
        }
        if p.material.trim().is_empty() {
            return Err(CaseError::OutOfRange {
                field: "particle.material".into(),
                value: "\"\"".into(),
                allowed: "a library name or a file path".into(),
            });
        }
        range(
            "particle.velocity_m_s",
            p.velocity_m_s,
            p.velocity_m_s > 0.0 && p.velocity_m_s <= MAX_VELOCITY_M_S,
            "0 < v ≤ 2000 m/s (cold spray reaches about 1200 m/s)",
        )?;
        range(
            "particle.temperature_c",
            p.temperature_c,
            p.temperature_c > -273.15 && p.temperature_c <= 3000.0,
            "(-273.15, 3000] °C",
        )?;
        match self.target {
            Target::RigidWall { gap_um } => range(
                "target.gap_um",
                gap_um,
                (0.0..=1e6).contains(&gap_um),
                "[0, 1e6] µm",
            )?,
            Target::Substrate => self.validate_substrate()?,
        }
        if self.thermal.mode == ThermalMode::Coupled && self.target != Target::Substrate {
            return Err(CaseError::OutOfRange {
                field: "thermal.mode".into(),
                value: "coupled".into(),
                allowed: "adiabatic when the target is a rigid wall (coupled mode needs \
                          target Substrate)"
                    .into(),
            });
        }
        if p.formulation == Formulation::Eulerian
            && (self.target == Target::Substrate || p.shape != Shape::Cylinder)
        {
            return Err(CaseError::OutOfRange {
                field: "particle.formulation".into(),
                value: "eulerian".into(),
                allowed: "eulerian only for a Cylinder on a RigidWall; lagrangian otherwise".into(),
            });
        }
        let c = self.mesh.cells_per_diameter;
        range(
            "mesh.cells_per_diameter",
            c as f64,
            (2..=400).contains(&c),
            "[2, 400]",
        )?;
        if let Some(e) = self.mesh.particle_elements_per_diameter {
            range(
                "mesh.particle_elements_per_diameter",
                e as f64,
                (2..=400).contains(&e) && self.target == Target::Substrate,
                "[2, 400] with the substrate as target, or None (then cells_per_diameter); \
                 on the rigid wall mesh.cells_per_diameter sets the body's elements",
            )?;
        }
        self.check_memory()?;
        range(
            "end_time_ns",
            self.end_time_ns,
            self.end_time_ns > 0.0 && self.end_time_ns <= 1e9,
            "(0, 1e9] ns",
        )?;
        let s = &self.solver;
        range("solver.cfl", s.cfl, s.cfl > 0.0 && s.cfl <= 1.0, "(0, 1]")?;
        range(
            "solver.min_dt_fraction",
            s.min_dt_fraction,
            s.min_dt_fraction > 0.0 && s.min_dt_fraction < 1.0,
            "(0, 1)",
        )?;
        range(
            "solver.max_energy_error",
            s.max_energy_error,
            s.max_energy_error > 0.0 && s.max_energy_error <= 10.0,
            "(0, 10]",
        )?;
        let k = s.hourglass.coefficient;
        range(
            "solver.hourglass.coefficient",
            k,
            (0.0..=1.0).contains(&k),
            "[0, 1]",
        )?;
        let b = s.bulk_viscosity;
        range(
            "solver.bulk_viscosity.linear",
            b.linear,
            (0.0..=2.0).contains(&b.linear),
            "[0, 2]",
        )?;
        range(
            "solver.bulk_viscosity.quadratic",
            b.quadratic,
            (0.0..=5.0).contains(&b.quadratic),
            "[0, 5]",
        )?;
        let i = self.output.interval_ns;
        range(
            "output.interval_ns",
            i,
            i > 0.0 && i <= self.end_time_ns && self.end_time_ns / i <= 1e5,
            "(0, end_time_ns], at most 1e5 intervals",
        )?;
        for &t in &self.output.section_times_ns {
            range(
                "output.section_times_ns",
                t,
                (0.0..=self.end_time_ns).contains(&t),
                "times in [0, end_time_ns] ns",
            )?;
        }
        Ok(())
    }

    /// Estimated memory of the model (bytes), from the grid plan and the element count,
    /// before anything is allocated.
    pub fn memory_estimate(&self) -> Result<f64, CaseError> {
        let (body, grid) = self.memory_parts()?;
        Ok(body + grid)
    }

    /// The estimate of [`Case::memory_estimate`] in its two parts (bytes): the particle's
    /// mesh (or the Eulerian rod's grid) and the substrate's grid (zero without one).
    pub(super) fn memory_parts(&self) -> Result<(f64, f64), CaseError> {
        let n = self.mesh.particle_elements() as f64;
        let parts = match self.mesh.symmetry {
            Symmetry::Quarter => 4.0,
            Symmetry::Half => 2.0,
            Symmetry::Full | Symmetry::Axisymmetric => 1.0,
        };
        if self.mesh.symmetry == Symmetry::Axisymmetric {
            // The particle's half-disk and the r–z grid (validation allows only this pair).
            let elements = std::f64::consts::PI / 8.0 * n * n;
            let cells = self
                .grid_spec()
                .planned_rz_cells()
                .map_err(|e| CaseError::OutOfRange {
                    field: "substrate".into(),
                    value: format!("{} cells per diameter", self.mesh.cells_per_diameter),
                    allowed: format!("an r–z grid that can be built ({e})"),
                })?;
            return Ok((elements * BYTES_PER_ELEMENT, cells as f64 * BYTES_PER_CELL));
        }
        let body = match self.particle.shape {
            Shape::Sphere => std::f64::consts::PI / 6.0 * n * n * n,
            Shape::Cylinder => {
                let aspect = self.particle.length_um.unwrap_or(0.0) / self.particle.diameter_um;
                std::f64::consts::PI / 4.0 * n * n * (n * aspect).max(1.0)
            }
        } / parts;
        let eulerian_body = self.particle.formulation == Formulation::Eulerian;
        let body_bytes = if eulerian_body {
            // The rod's grid: the body's cells and as much void around it.
            2.0 * body * BYTES_PER_CELL
        } else {
            body * BYTES_PER_ELEMENT
        };
        let mut grid_bytes = 0.0;
        if self.target == Target::Substrate {
            let cells = self
                .grid_spec()
                .planned_cells()
                .map_err(|e| CaseError::OutOfRange {
                    field: "substrate".into(),
                    value: format!("{} cells per diameter", self.mesh.cells_per_diameter),
                    allowed: format!("a grid that can be built ({e})"),
                })?;
            grid_bytes = cells as f64 * BYTES_PER_CELL;
        }
        Ok((body_bytes, grid_bytes))
    }

    fn check_memory(&self) -> Result<(), CaseError> {
        let (body, grid) = self.memory_parts()?;
        let need = body + grid;
        let have = memory_limit_bytes();
        if need > have {
            // Name the field that sets the larger part.
            let (field, value) = match self.mesh.particle_elements_per_diameter {
                Some(m) if body > grid => ("mesh.particle_elements_per_diameter", m),
                _ => ("mesh.cells_per_diameter", self.mesh.cells_per_diameter),
            };
            return Err(CaseError::OutOfRange {
                field: field.into(),
                value: value.to_string(),
                allowed: format!(
                    "a mesh that fits in memory: this one needs about {:.1} GB, the machine has {:.1} GB",
                    need / 1e9,
                    have / 1e9
                ),
            });
        }
        Ok(())
    }

    /// Check the substrate and contact sections.
    fn validate_substrate(&self) -> Result<(), CaseError> {
        if self.particle.shape != Shape::Sphere {
            return Err(CaseError::OutOfRange {
                field: "particle.shape".into(),
                value: format!("{:?}", self.particle.shape),
                allowed: "Sphere when the target is the substrate".into(),
            });
        }
        let s = &self.substrate;
        if s.material.trim().is_empty() {
            return Err(CaseError::OutOfRange {
                field: "substrate.material".into(),
                value: "\"\"".into(),
                allowed: "a library name or a file path".into(),
            });
        }
        range(
            "substrate.temperature_c",
            s.temperature_c,
            s.temperature_c > -273.15 && s.temperature_c <= 3000.0,
            "(-273.15, 3000] °C",
        )?;
        range(
            "substrate.width_radii",
            s.width_radii,
            (2.0..=100.0).contains(&s.width_radii),
            "[2, 100]",
        )?;
        range(
            "substrate.depth_radii",
            s.depth_radii,
            (2.0..=100.0).contains(&s.depth_radii),
            "[2, 100]",
        )?;
        range(
            "substrate.void_height_diameters",
            s.void_height_diameters,
            (0.25..=20.0).contains(&s.void_height_diameters),
            "[0.25, 20]",
        )?;
        range(
            "substrate.refined_half_width_radii",
            s.refined_half_width_radii,
            s.refined_half_width_radii >= 1.0 && s.refined_half_width_radii < s.width_radii,
            "[1, substrate.width_radii)",
        )?;
        range(
            "substrate.refined_depth_diameters",
            s.refined_depth_diameters,
            s.refined_depth_diameters >= 0.5 && 2.0 * s.refined_depth_diameters < s.depth_radii,
            "[0.5, substrate.depth_radii / 2)",
        )?;
        range(
            "substrate.grading_ratio",
            s.grading_ratio,
            s.grading_ratio > 1.0 && s.grading_ratio <= 1.5,
            "(1, 1.5]",
        )?;
        if s.hourglass.form != HourglassForm::Viscous {
            return Err(CaseError::OutOfRange {
                field: "substrate.hourglass.form".into(),
                value: format!("{:?}", s.hourglass.form),
                allowed: "Viscous (the Eulerian substrate has the viscous hourglass control \
                          only)"
                    .into(),
            });
        }
        let k = s.hourglass.coefficient;
        range(
            "substrate.hourglass.coefficient",
            k,
            (0.0..=MAX_HOURGLASS).contains(&k),
            "[0, 0.15] (viscous hourglass control above 0.15 may go unstable)",
        )?;
        let b = s.bulk_viscosity;
        range(
            "substrate.bulk_viscosity.linear",
            b.linear,
            (0.0..=2.0).contains(&b.linear),
            "[0, 2]",
        )?;
        range(
            "substrate.bulk_viscosity.quadratic",
            b.quadratic,
            (0.0..=5.0).contains(&b.quadratic),
            "[0, 5]",
        )?;
        let c = &self.contact;
        range(
            "contact.friction",
            c.friction,
            (0.0..=2.0).contains(&c.friction),
            "[0, 2]",
        )?;
        range(
            "contact.stiffness_factor",
            c.stiffness_factor,
            c.stiffness_factor > 0.0 && c.stiffness_factor <= 10.0,
            "(0, 10]",
        )?;
        range(
            "contact.points_per_edge",
            c.points_per_edge as f64,
            (1..=8).contains(&c.points_per_edge),
            "[1, 8]",
        )?;
        range(
            "contact.activation_fraction",
            c.activation_fraction,
            c.activation_fraction > 0.0 && c.activation_fraction < 1.0,
            "(0, 1)",
        )?;
        range(
            "contact.shear_limit_factor",
            c.shear_limit_factor,
            (0.0..=10.0).contains(&c.shear_limit_factor),
            "[0, 10] (0: no limit)",
        )?;
        let t = &self.thermal;
        range(
            "thermal.gap_conductance_w_m2k",
            t.gap_conductance_w_m2k,
            (0.0..=1e12).contains(&t.gap_conductance_w_m2k),
            "[0, 1e12] W/(m² K)",
        )?;
        if let Some(f) = t.friction_heat_to_particle {
            range(
                "thermal.friction_heat_to_particle",
                f,
                (0.0..=1.0).contains(&f),
                "[0, 1], or none for the effusivity ratio",
            )?;
        }
        range(
            "thermal.cooling_time_us",
            t.cooling_time_us,
            (0.0..=1e6).contains(&t.cooling_time_us),
            "[0, 1e6] µs",
        )
    }
}
