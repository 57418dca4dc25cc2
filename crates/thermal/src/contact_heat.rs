//! Heat at the contact of a Lagrangian body with Eulerian material: the coupling points
//! of the body's surface are paired with the grid cells holding them, the friction heat of
//! each point is split between the two sides, and the gap conductance exchanges heat
//! across each pair.
//!
//! # One contact step
//!
//! 1. **Pairing** ([`ContactPairs::pair`]): every coupling point in contact, or out of
//!    contact but still bringing friction heat from an earlier substep, is paired with the
//!    grid cell holding it; a point outside the grid that brings friction heat (it left the
//!    grid in a later substep) goes with the nearest cell, so that no friction heat is lost,
//!    and the other points outside it are left out.
//! 2. **Pair state** ([`ContactPairs::state`]): side `a` is the point's facet, at the
//!    bilinear mean `T_a = Σ w_n T_n` of its four nodes; side `b` is the cell, at its mixture
//!    temperature. Each side's heat capacity is a share: a point takes `w_n / Σ_p w_{p,n}` of
//!    each node's capacity `M_n c_p(T_n)` (the sum over every coupling point of the surface)
//!    and `1 / N_c` of its cell's `Σ_m M_m c_p,m(T_b)` (`N_c` points paired with the cell),
//!    so that the points on one node or in one cell together never hold more than its
//!    capacity and their exchanges can never together overshoot.
//! 3. **Friction split** ([`ContactRule::body_fraction`]): the friction heat `q` of a point
//!    goes `β q` into the body and `(1 − β) q` into the cell, `β` fixed or the effusivity
//!    ratio `e_a / (e_a + e_b)` of the body's material and the cell's dominant material (by
//!    mass), Blok's partition. A cell holding no material takes nothing: the body takes
//!    the whole `q`, counted apart.
//! 4. **Gap exchange**: [`GapConductance::exchange`] of the pair `(A, T_a, T_b, C_a, C_b)`,
//!    `Q` into the body and `−Q` into the cell, where both capacities are positive.
//! 5. The body's part goes to the facet's nodes by the weights `w_n` (which sum to one), the
//!    cell's part to the cell.
//!
//! What the body gains the cell loses, so the heat written is the friction heat to
//! round-off. Heat goes into caller's buffers (J per node, J per cell); turning it into
//! temperatures (enthalpy of each node and of each material of a cell) is the caller's.
//!
//! # Why here
//!
//! The contact heat reads the mechanical contact (the coupling points of
//! `coldspray-coupling`: facet, weights, position, area, friction heat) and the thermal
//! model of the interface (the gap conductance and the effusivities of this crate). The
//! mechanical coupling needs no heat to compute its forces, so it stays free of this crate;
//! this crate depends on the coupling and the data flows the same way: contact, then heat.

use coldspray_coupling::locate::nearest_interval;
use coldspray_coupling::{CellLocation, PointView};
use coldspray_mesh::RectilinearGrid;

use crate::error::{Result, ThermalError, check_dt, check_len};
use crate::gap_conductance::{GapConductance, GapPair, effusivity_fraction, split_friction_heat};
use crate::grid_conduction::MaterialField;
use crate::properties::ThermalMaterial;

mod rz;
pub use rz::{RzBodySide, RzContactPairs};

/// The body's side of the contact: its surface facets and its nodes.
#[derive(Clone, Copy, Debug)]
pub struct BodySide<'a> {
    /// The four nodes of each facet of the coupled surface, as the coupling points name them.
    pub facets: &'a [[usize; 4]],
    /// Nodal temperature (K).
    pub temperature: &'a [f64],
    /// Nodal mass (kg).
    pub mass: &'a [f64],
    /// The body's material.
    pub material: &'a ThermalMaterial,
}

/// The grid's side of the contact: the cells and their materials.
#[derive(Clone, Copy, Debug)]
pub struct CellSide<'a> {
    /// Mixture temperature of each cell (K).
    pub temperature: &'a [f64],
    /// Volume of each cell (m³).
    pub volume: &'a [f64],
    /// Volume fraction and density of each material per cell, in material order.
    pub fields: &'a [MaterialField<'a>],
    /// Thermal data of each material, in the same order.
    pub materials: &'a [ThermalMaterial],
}

impl CellSide<'_> {
    /// Mass of material `m` in cell `c` (kg): `φ_m ρ_m V`.
    #[inline]
    fn mass(&self, m: usize, c: usize) -> f64 {
        let f = &self.fields[m];
        let rho = f.density.map_or(self.materials[m].density, |d| d[c]);
        f.volume_fraction[c] * rho * self.volume[c]
    }
}

/// Which contact heat paths are on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactRule {
    /// Deposit the points' friction heat.
    pub friction_heating: bool,
    /// Share of friction heat entering the body (–, clamped to `[0, 1]`); `None`: the
    /// effusivity ratio of the body's material and the cell's dominant material.
    pub friction_to_body: Option<f64>,
    /// Gap conductance across the pairs; `None`: no exchange.
    pub gap: Option<GapConductance>,
}

impl ContactRule {
    /// Share of a pair's friction heat entering the body (–, before clamping): the fixed
    /// share, or `e_a / (e_a + e_b)` with `e = √(k ρ c_p)` at the two sides' temperatures.
    pub fn body_fraction(
        &self,
        body: &ThermalMaterial,
        t_a: f64,
        cell: &ThermalMaterial,
        t_b: f64,
    ) -> f64 {
        self.friction_to_body
            .unwrap_or_else(|| effusivity_fraction(body, t_a, cell, t_b))
    }
}

/// Contact heat exchanged so far (J), added to pair by pair.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactTotals {
    /// Friction heat into the body.
    pub friction_to_body: f64,
    /// Friction heat into the cells.
    pub friction_to_cells: f64,
    /// Friction heat of points whose cell holds no material, given to the body whole (part
    /// of `friction_to_body`).
    pub friction_without_cell: f64,
    /// Net heat from the cells into the body across the gap.
    pub gap_to_body: f64,
}

/// Both sides of one pair as the exchange sees them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairState {
    /// Temperature of the body's side, `Σ w_n T_n` (K).
    pub t_a: f64,
    /// The pair's share of the facet nodes' heat capacity (J/K).
    pub c_a: f64,
    /// Mixture temperature of the cell (K).
    pub t_b: f64,
    /// The pair's share of the cell's heat capacity (J/K).
    pub c_b: f64,
    /// The material with the most mass in the cell (the first when the cell is empty).
    pub dominant: usize,
}

/// The coupling points of one step paired with the grid cells holding them, and the
/// weights that share each node among the points (module documentation).
#[derive(Clone, Debug)]
pub struct ContactPairs {
    /// `Σ_p w_{p,n}` over every coupling point: a point's share of node `n` is its weight
    /// over this sum.
    node_share: Vec<f64>,
    /// Points paired with each cell (zero outside `cells`).
    cell_points: Vec<u32>,
    /// The cells holding a paired point, each once, in the order first paired.
    cells: Vec<usize>,
    pairs: Vec<(PointView, usize)>,
}

impl ContactPairs {
    /// The pairing of a surface with `node_count` nodes, whose coupling points are
    /// `points` on `facets`, with a grid of `cell_count` cells.
    pub fn new(
        facets: &[[usize; 4]],
        points: impl IntoIterator<Item = PointView>,
        node_count: usize,
        cell_count: usize,
    ) -> Result<ContactPairs> {
        if let Some(&a) = facets.iter().flatten().find(|&&a| a >= node_count) {
            return Err(ThermalError::InvalidParameter {
                field: "contact facet node",
                value: a as f64,
                allowed: "a node index of the body",
            });
        }
        let mut node_share = vec![0.0; node_count];
        for p in points {
            let Some(q) = facets.get(p.facet) else {
                return Err(ThermalError::InvalidParameter {
                    field: "contact point facet",
                    value: p.facet as f64,
                    allowed: "an index of the coupled surface's facets",
                });
            };
            for (c, &a) in q.iter().enumerate() {
                node_share[a] += p.weights[c];
            }
        }
        Ok(ContactPairs {
            node_share,
            cell_points: vec![0; cell_count],
            cells: Vec::new(),
            pairs: Vec::new(),
        })
    }

    /// Pairs the points of this step with their cells of `grid`, forgetting the last
    /// pairing: every point in contact or bringing friction heat (a point that slid out of
    /// contact in an earlier substep of the step still brings its friction heat), in the
    /// cell holding its position; a point outside the grid that brings friction heat goes with
    /// the nearest cell, the other points outside it are left out.
    pub fn pair(
        &mut self,
        grid: &RectilinearGrid,
        points: impl IntoIterator<Item = PointView>,
    ) -> Result<()> {
        check_len("contact cells", self.cell_points.len(), grid.cell_count())?;
        for &c in &self.cells {
            self.cell_points[c] = 0;
        }
        self.cells.clear();
        self.pairs.clear();
        for v in points
            .into_iter()
            .filter(|v| v.active || v.friction_heat > 0.0)
        {
            let c = match CellLocation::find(grid, v.position) {
                Some(loc) => {
                    let [i, j, k] = loc.cell;
                    grid.cell_index(i, j, k)
                }
                None if v.friction_heat > 0.0 => {
                    let [i, j, k] =
                        std::array::from_fn(|d| nearest_interval(grid.axis(d), v.position[d]));
                    grid.cell_index(i, j, k)
                }
                None => continue,
            };
            if self.cell_points[c] == 0 {
                self.cells.push(c);
            }
            self.cell_points[c] += 1;
            self.pairs.push((v, c));
        }
        Ok(())
    }

    /// The pairs of the last pairing: the point and the linear index of its cell.
    pub fn pairs(&self) -> &[(PointView, usize)] {
        &self.pairs
    }

    /// The cells holding a paired point, each once: the only cells the exchange writes.
    pub fn cells(&self) -> &[usize] {
        &self.cells
    }

    /// Number of points paired with cell `c`.
    pub fn points_in(&self, c: usize) -> u32 {
        self.cell_points[c]
    }

    /// Both sides of pair `i` of the last pairing (module documentation, step 2).
    pub fn state(&self, i: usize, body: &BodySide<'_>, cells: &CellSide<'_>) -> PairState {
        let (v, c) = self.pairs[i];
        let (t_a, c_a) = body_state(
            &body.facets[v.facet],
            &v.weights,
            &self.node_share,
            body.temperature,
            body.mass,
            body.material,
        );
        let (t_b, c_b, dominant) = cell_state(cells, c, self.cell_points[c]);
        PairState {
            t_a,
            c_a,
            t_b,
            c_b,
            dominant,
        }
    }

    /// Friction heat (when `rule.friction_heating`) and gap heat (when `rule.gap`) of
    /// every pair over `dt`: adds the body's part to `node_heat` (J per node) and the
    /// cell's part to `cell_heat` (J per cell) and counts both in `totals` (module
    /// documentation, steps 2 to 5).
    pub fn exchange(
        &self,
        body: &BodySide<'_>,
        cells: &CellSide<'_>,
        rule: &ContactRule,
        dt: f64,
        heat: ContactHeat<'_>,
    ) -> Result<()> {
        check_dt(dt)?;
        self.check(body, cells, &heat)?;
        let ContactHeat {
            node_heat,
            cell_heat,
            totals,
        } = heat;
        for (i, &(v, c)) in self.pairs.iter().enumerate() {
            let s = self.state(i, body, cells);
            let (to_body, to_cell) = pair_heat(
                rule,
                body.material,
                cells,
                &s,
                (v.friction_heat, v.area),
                dt,
                totals,
            );
            for (n, &a) in body.facets[v.facet].iter().enumerate() {
                node_heat[a] += v.weights[n] * to_body;
            }
            cell_heat[c] += to_cell;
        }
        Ok(())
    }

    /// Lengths of both sides against the pairing.
    fn check(
        &self,
        body: &BodySide<'_>,
        cells: &CellSide<'_>,
        heat: &ContactHeat<'_>,
    ) -> Result<()> {
        let nodes = self.node_share.len();
        check_len("contact node temperature", nodes, body.temperature.len())?;
        check_len("contact node mass", nodes, body.mass.len())?;
        check_len("contact node heat", nodes, heat.node_heat.len())?;
        check_cells(cells, self.cell_points.len(), heat)?;
        if let Some(&a) = body.facets.iter().flatten().find(|&&a| a >= nodes) {
            return Err(ThermalError::InvalidParameter {
                field: "contact facet node",
                value: a as f64,
                allowed: "a node index of the body",
            });
        }
        if let Some(&(v, _)) = self
            .pairs
            .iter()
            .find(|(v, _)| v.facet >= body.facets.len())
        {
            return Err(ThermalError::InvalidParameter {
                field: "contact point facet",
                value: v.facet as f64,
                allowed: "an index of the coupled surface's facets",
            });
        }
        Ok(())
    }
}

/// Where [`ContactPairs::exchange`] writes.
#[derive(Debug)]
pub struct ContactHeat<'a> {
    /// Heat into each node of the body (J), added to.
    pub node_heat: &'a mut [f64],
    /// Heat into each cell (J), added to.
    pub cell_heat: &'a mut [f64],
    /// The running totals, added to pair by pair.
    pub totals: &'a mut ContactTotals,
}

/// The body's side `(T_a, C_a)` of a point on the face `nodes` with `weights`
/// (module documentation, step 2): `T_a = Σ w_n T_n`, `C_a = Σ w_n / Σ_p w_{p,n} M_n c_p(T_n)`.
fn body_state(
    nodes: &[usize],
    weights: &[f64],
    node_share: &[f64],
    temperature: &[f64],
    mass: &[f64],
    material: &ThermalMaterial,
) -> (f64, f64) {
    let (mut t_a, mut c_a) = (0.0, 0.0);
    for (n, &a) in nodes.iter().enumerate() {
        t_a += weights[n] * temperature[a];
        if node_share[a] > 0.0 {
            c_a +=
                weights[n] / node_share[a] * mass[a] * material.specific_heat.value(temperature[a]);
        }
    }
    (t_a, c_a)
}

/// The cell's side `(T_b, C_b, dominant material)` of a pair with cell `c` shared by `points`
/// pairs (module documentation, step 2).
fn cell_state(cells: &CellSide<'_>, c: usize, points: u32) -> (f64, f64, usize) {
    let t_b = cells.temperature[c];
    let (mut c_b, mut dominant, mut dominant_mass) = (0.0, 0, 0.0);
    for (m, mat) in cells.materials.iter().enumerate() {
        let mass = cells.mass(m, c);
        c_b += mass * mat.specific_heat.value(t_b);
        if mass > dominant_mass {
            dominant = m;
            dominant_mass = mass;
        }
    }
    c_b /= f64::from(points);
    (t_b, c_b, dominant)
}

/// Heat `(to body, to cell)` (J) of one pair in state `s` over `dt`, for a point with
/// `(friction heat (J), area (m²))`, counted in `totals` (module documentation, steps 3 and 4).
fn pair_heat(
    rule: &ContactRule,
    body_material: &ThermalMaterial,
    cells: &CellSide<'_>,
    s: &PairState,
    (friction_heat, area): (f64, f64),
    dt: f64,
    totals: &mut ContactTotals,
) -> (f64, f64) {
    let mut to_body = 0.0;
    let mut to_cell = 0.0;
    if rule.friction_heating && friction_heat > 0.0 {
        if s.c_b > 0.0 {
            let f = rule.body_fraction(body_material, s.t_a, &cells.materials[s.dominant], s.t_b);
            let (qa, qb) = split_friction_heat(friction_heat, f);
            to_body += qa;
            to_cell += qb;
            totals.friction_to_body += qa;
            totals.friction_to_cells += qb;
        } else {
            to_body += friction_heat;
            totals.friction_to_body += friction_heat;
            totals.friction_without_cell += friction_heat;
        }
    }
    if let Some(gap) = rule.gap.filter(|_| s.c_a > 0.0 && s.c_b > 0.0) {
        let pair = GapPair {
            area,
            t_a: s.t_a,
            t_b: s.t_b,
            c_a: s.c_a,
            c_b: s.c_b,
        };
        let qg = gap.exchange(&pair, dt);
        to_body += qg;
        to_cell -= qg;
        totals.gap_to_body += qg;
    }
    (to_body, to_cell)
}

/// Lengths of the cell side and of the cell heat against a pairing with `n` cells.
fn check_cells(cells: &CellSide<'_>, n: usize, heat: &ContactHeat<'_>) -> Result<()> {
    check_len("contact cell temperature", n, cells.temperature.len())?;
    check_len("contact cell volume", n, cells.volume.len())?;
    check_len("contact cell heat", n, heat.cell_heat.len())?;
    check_len(
        "contact materials",
        cells.materials.len(),
        cells.fields.len(),
    )?;
    if cells.materials.is_empty() {
        return Err(ThermalError::InvalidParameter {
            field: "contact materials",
            value: 0.0,
            allowed: "at least one material of the grid",
        });
    }
    for f in cells.fields {
        check_len("contact volume fraction", n, f.volume_fraction.len())?;
        if let Some(d) = f.density {
            check_len("contact density", n, d.len())?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
