//! Heat at the contact of a Lagrangian body with Eulerian material: the coupling points
//! of the body's surface are paired with the grid cells holding them, the friction heat of
//! each point is split between the two sides, and the gap conductance exchanges heat
//! across each pair.
//!
//! # One contact step
//!
//! 1. **Pairing** ([`ContactPairs::pair`]): every coupling point in contact, or out of
//!    contact but still bringing friction heat from an earlier substep, is paired with the
//!    grid cell holding it; points outside the grid are left out.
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
    /// cell holding its position; points outside the grid are left out.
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
            let Some(loc) = CellLocation::find(grid, v.position) else {
                continue;
            };
            let [i, j, k] = loc.cell;
            let c = grid.cell_index(i, j, k);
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
        let (mut t_a, mut c_a) = (0.0, 0.0);
        for (n, &a) in body.facets[v.facet].iter().enumerate() {
            t_a += v.weights[n] * body.temperature[a];
            if self.node_share[a] > 0.0 {
                c_a += v.weights[n] / self.node_share[a]
                    * body.mass[a]
                    * body.material.specific_heat.value(body.temperature[a]);
            }
        }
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
        c_b /= f64::from(self.cell_points[c]);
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
            let mut to_body = 0.0;
            let mut to_cell = 0.0;
            if rule.friction_heating && v.friction_heat > 0.0 {
                if s.c_b > 0.0 {
                    let f = rule.body_fraction(
                        body.material,
                        s.t_a,
                        &cells.materials[s.dominant],
                        s.t_b,
                    );
                    let (qa, qb) = split_friction_heat(v.friction_heat, f);
                    to_body += qa;
                    to_cell += qb;
                    totals.friction_to_body += qa;
                    totals.friction_to_cells += qb;
                } else {
                    to_body += v.friction_heat;
                    totals.friction_to_body += v.friction_heat;
                    totals.friction_without_cell += v.friction_heat;
                }
            }
            if let Some(gap) = rule.gap.filter(|_| s.c_a > 0.0 && s.c_b > 0.0) {
                let pair = GapPair {
                    area: v.area,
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
        let n = self.cell_points.len();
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gap_conductance::GapIntegration;
    use crate::test_support::{Rng, copper, peek_constant};

    /// A 2 × 2 × 1 grid of unit cells on `[0, 2] × [0, 2] × [0, 1]` m: cell `(i, j, 0)` has
    /// the linear index `i + 2 j`.
    fn grid() -> RectilinearGrid {
        RectilinearGrid::uniform([2, 2, 1], [0.0; 3], [2.0, 2.0, 1.0])
    }

    fn point(facet: usize, weights: [f64; 4], position: [f64; 3]) -> PointView {
        PointView {
            facet,
            weights,
            position,
            area: 1e-10,
            active: true,
            friction_heat: 0.0,
        }
    }

    /// Bilinear weights of the four corners at `(s, t)` in `[0, 1]²`.
    fn bilinear(s: f64, t: f64) -> [f64; 4] {
        [(1.0 - s) * (1.0 - t), s * (1.0 - t), s * t, (1.0 - s) * t]
    }

    const CENTRE: [f64; 4] = [0.25; 4];

    /// Cell volume (m³): a cell's PEEK holds about as much heat as a facet's copper.
    const VOLUME: f64 = 1e-15;

    /// Two facets of four nodes each (copper, `mass` kg per node at `t_body` K) over cells
    /// of PEEK (volume fraction `phi` per cell, at `t_cell` K).
    struct Case {
        facets: Vec<[usize; 4]>,
        node_t: Vec<f64>,
        node_mass: Vec<f64>,
        body: ThermalMaterial,
        cell_t: Vec<f64>,
        volume: Vec<f64>,
        phi: Vec<Vec<f64>>,
        materials: Vec<ThermalMaterial>,
    }

    impl Case {
        fn new(t_body: f64, t_cell: f64, phi: [f64; 4]) -> Case {
            Case {
                facets: vec![[0, 1, 2, 3], [4, 5, 6, 7]],
                node_t: vec![t_body; 8],
                node_mass: vec![1e-12; 8],
                body: copper(),
                cell_t: vec![t_cell; 4],
                volume: vec![VOLUME; 4],
                phi: vec![phi.to_vec()],
                materials: vec![peek_constant()],
            }
        }

        fn body(&self) -> BodySide<'_> {
            BodySide {
                facets: &self.facets,
                temperature: &self.node_t,
                mass: &self.node_mass,
                material: &self.body,
            }
        }

        fn fields(&self) -> Vec<MaterialField<'_>> {
            self.phi
                .iter()
                .map(|p| MaterialField {
                    volume_fraction: p,
                    density: None,
                })
                .collect()
        }

        fn pairs(&self, points: &[PointView]) -> ContactPairs {
            let mut pairs = ContactPairs::new(&self.facets, points.iter().copied(), 8, 4).unwrap();
            pairs.pair(&grid(), points.iter().copied()).unwrap();
            pairs
        }

        /// Node heat, cell heat and totals of one exchange of `points` under `rule`.
        fn exchange(
            &self,
            points: &[PointView],
            rule: &ContactRule,
            dt: f64,
        ) -> (Vec<f64>, Vec<f64>, ContactTotals) {
            let pairs = self.pairs(points);
            let fields = self.fields();
            let cells = CellSide {
                temperature: &self.cell_t,
                volume: &self.volume,
                fields: &fields,
                materials: &self.materials,
            };
            let (mut qn, mut qc, mut totals) =
                (vec![0.0; 8], vec![0.0; 4], ContactTotals::default());
            let heat = ContactHeat {
                node_heat: &mut qn,
                cell_heat: &mut qc,
                totals: &mut totals,
            };
            pairs
                .exchange(&self.body(), &cells, rule, dt, heat)
                .unwrap();
            (qn, qc, totals)
        }
    }

    fn friction_only(friction_to_body: Option<f64>) -> ContactRule {
        ContactRule {
            friction_heating: true,
            friction_to_body,
            gap: None,
        }
    }

    fn gap_only(conductance: f64, integration: GapIntegration) -> ContactRule {
        ContactRule {
            friction_heating: false,
            friction_to_body: None,
            gap: Some(GapConductance {
                conductance,
                integration,
            }),
        }
    }

    #[test]
    fn each_point_is_paired_with_the_cell_holding_it() {
        let c = Case::new(300.0, 300.0, [1.0; 4]);
        let mut slid_out = point(1, CENTRE, [1.5, 0.25, 0.9]);
        slid_out.active = false;
        slid_out.friction_heat = 1e-9;
        let mut idle = point(1, CENTRE, [1.5, 1.5, 0.5]);
        idle.active = false;
        let points = [
            point(0, CENTRE, [0.5, 0.5, 0.5]), // cell (0, 0)
            point(0, CENTRE, [1.5, 0.5, 0.5]), // cell (1, 0)
            slid_out,                          // out of contact, brings friction heat: (1, 0)
            idle,                              // out of contact, no heat: left out
            point(1, CENTRE, [3.0, 0.5, 0.5]), // outside the grid: left out
            point(1, CENTRE, [0.2, 1.7, 0.1]), // cell (0, 1)
            point(1, CENTRE, [1.0, 1.5, 0.5]), // on the face x = 1: the upper cell, (1, 1)
            point(1, CENTRE, [2.0, 2.0, 1.0]), // on the grid's far corner: cell (1, 1)
        ];
        let pairs = c.pairs(&points);
        let cells: Vec<usize> = pairs.pairs().iter().map(|&(_, c)| c).collect();
        assert_eq!(cells, [0, 1, 1, 2, 3, 3]);
        assert_eq!(pairs.pairs()[2].0, slid_out);
        assert_eq!(pairs.cells(), [0, 1, 2, 3]);
        let counts: Vec<u32> = (0..4).map(|c| pairs.points_in(c)).collect();
        assert_eq!(counts, [1, 2, 1, 2]);
        // A new pairing forgets the last one.
        let mut pairs = pairs;
        pairs
            .pair(&grid(), [point(0, CENTRE, [1.5, 1.5, 0.5])])
            .unwrap();
        assert_eq!(pairs.cells(), [3]);
        let counts: Vec<u32> = (0..4).map(|c| pairs.points_in(c)).collect();
        assert_eq!(counts, [0, 0, 0, 1]);
    }

    #[test]
    fn pair_capacities_share_every_node_and_cell_exactly_once() {
        let mut c = Case::new(300.0, 450.0, [1.0, 0.5, 0.25, 0.0]);
        for (a, t) in c.node_t.iter_mut().enumerate() {
            *t = 300.0 + 10.0 * a as f64;
        }
        let mut rng = Rng(7);
        // Points of both facets at random places of their facets, spread over three cells.
        let points: Vec<PointView> = (0..12)
            .map(|p| {
                let w = bilinear(rng.uniform(), rng.uniform());
                let x = [0.5 + (p % 2) as f64, 0.5 + ((p / 2) % 2) as f64, 0.5];
                point(p % 2, w, if p % 4 == 3 { [0.5; 3] } else { x })
            })
            .collect();
        let pairs = c.pairs(&points);
        assert_eq!(pairs.pairs().len(), 12);
        let fields = c.fields();
        let cells = CellSide {
            temperature: &c.cell_t,
            volume: &c.volume,
            fields: &fields,
            materials: &c.materials,
        };
        let states: Vec<PairState> = (0..12).map(|i| pairs.state(i, &c.body(), &cells)).collect();
        // The body: the pairs' shares add up to the eight nodes' capacity.
        let body_cap: f64 = (0..8).map(|a| c.node_mass[a] * 383.0).sum();
        let shares: f64 = states.iter().map(|s| s.c_a).sum();
        assert!(
            (shares - body_cap).abs() <= 1e-14 * body_cap,
            "{shares} vs {body_cap}"
        );
        // Each cell: its pairs' shares add up to its capacity φ ρ V c_p.
        for cell in 0..4 {
            let cap = c.phi[0][cell] * 1300.0 * VOLUME * 1000.0;
            let got: f64 = (pairs.pairs().iter().zip(&states))
                .filter(|((_, k), _)| *k == cell)
                .map(|(_, s)| s.c_b)
                .sum();
            assert!(
                (got - cap).abs() <= 1e-14 * cap,
                "cell {cell}: {got} vs {cap}"
            );
        }
        // Side a is at the facet's bilinear mean temperature, side b at the cell's.
        let (v, _) = pairs.pairs()[0];
        let mean: f64 = (0..4).map(|n| v.weights[n] * c.node_t[n]).sum();
        assert_eq!(states[0].t_a, mean);
        assert_eq!(states[0].t_b, 450.0);
        // At a facet's centre the mean of 300, 310, 320, 330 K is 315 K.
        let one = c.pairs(&[point(0, CENTRE, [0.5; 3])]);
        assert!((one.state(0, &c.body(), &cells).t_a - 315.0).abs() < 1e-12);
    }

    #[test]
    fn friction_heat_is_split_by_the_effusivity_ratio() {
        let c = Case::new(300.0, 300.0, [1.0, 0.0, 0.0, 0.0]);
        let mut p = point(0, CENTRE, [0.5; 3]);
        p.friction_heat = 2e-6;
        let (qn, qc, totals) = c.exchange(&[p], &friction_only(None), 1e-9);
        // e = √(kρc_p): copper √(386 · 8960 · 383) = 36 395.45, PEEK √(0.25 · 1300 · 1000)
        // = 570.09, so β = 36 395.45 / 36 965.53 = 0.984 578.
        let beta = 0.984_577_857_876_916_7;
        let to_body: f64 = qn.iter().sum();
        assert!((to_body - beta * 2e-6).abs() < 1e-19, "{to_body}");
        assert!((qc[0] - (1.0 - beta) * 2e-6).abs() < 1e-19, "{}", qc[0]);
        assert_eq!(&qc[1..], [0.0; 3]);
        // The facet's four nodes take equal quarters at the centre.
        assert!(qn[..4].iter().all(|&q| q == qn[0]) && qn[4..].iter().all(|&q| q == 0.0));
        assert_eq!(totals.friction_to_body, qn[0] * 4.0);
        assert_eq!(totals.friction_to_cells, qc[0]);
        assert_eq!(totals.friction_without_cell, 0.0);
        assert_eq!(totals.gap_to_body, 0.0);
        // The fixed share, clamped to [0, 1].
        let (qn, qc, _) = c.exchange(&[p], &friction_only(Some(0.3)), 1e-9);
        assert!((qn.iter().sum::<f64>() - 0.6e-6).abs() < 1e-20 && (qc[0] - 1.4e-6).abs() < 1e-20);
        let (qn, qc, _) = c.exchange(&[p], &friction_only(Some(1.7)), 1e-9);
        assert_eq!((qn.iter().sum::<f64>(), qc[0]), (2e-6, 0.0));
        // Off: nothing.
        let off = ContactRule {
            friction_heating: false,
            ..friction_only(None)
        };
        let (qn, qc, totals) = c.exchange(&[p], &off, 1e-9);
        assert!(qn.iter().chain(&qc).all(|&q| q == 0.0));
        assert_eq!(totals, ContactTotals::default());
    }

    #[test]
    fn the_effusivity_split_reads_the_dominant_material_and_an_empty_cell_gives_all_to_the_body() {
        // Cell 0: 30 % PEEK, 60 % copper by volume: copper dominates by mass, and copper
        // against copper shares the heat equally.
        let mut c = Case::new(300.0, 300.0, [0.3, 0.0, 0.0, 0.0]);
        c.phi.push(vec![0.6, 0.0, 0.0, 0.0]);
        c.materials.push(copper());
        let mut p = point(0, CENTRE, [0.5; 3]);
        p.friction_heat = 1e-6;
        let (qn, qc, _) = c.exchange(&[p], &friction_only(None), 1e-9);
        assert!((qc[0] - 0.5e-6).abs() < 1e-21 && (qn.iter().sum::<f64>() - 0.5e-6).abs() < 1e-21);
        // Cell 1 holds no material: the body takes the whole heat, counted apart.
        let mut p = point(0, CENTRE, [1.5, 0.5, 0.5]);
        p.friction_heat = 1e-6;
        let (qn, qc, totals) = c.exchange(&[p], &friction_only(Some(0.5)), 1e-9);
        assert_eq!(qc, [0.0; 4]);
        assert_eq!(qn.iter().sum::<f64>(), 1e-6);
        assert_eq!(totals.friction_to_body, 1e-6);
        assert_eq!(totals.friction_without_cell, 1e-6);
        assert_eq!(totals.friction_to_cells, 0.0);
    }

    #[test]
    fn the_friction_split_deposits_the_friction_work_whole() {
        let mut rng = Rng(11);
        let c = Case::new(320.0, 290.0, [1.0, 0.7, 0.0, 0.2]);
        for rule in [friction_only(None), friction_only(Some(0.37))] {
            let points: Vec<PointView> = (0..40)
                .map(|p| {
                    let mut v = point(
                        p % 2,
                        bilinear(rng.uniform(), rng.uniform()),
                        [2.0 * rng.uniform(), 2.0 * rng.uniform(), rng.uniform()],
                    );
                    v.friction_heat = 1e-7 * rng.uniform();
                    v
                })
                .collect();
            let work: f64 = points.iter().map(|p| p.friction_heat).sum();
            let (qn, qc, totals) = c.exchange(&points, &rule, 1e-9);
            let written: f64 = qn.iter().chain(&qc).sum();
            assert!(
                (written - work).abs() <= 1e-14 * work,
                "{written} vs {work}"
            );
            let counted = totals.friction_to_body + totals.friction_to_cells;
            assert!(
                (counted - work).abs() <= 1e-14 * work,
                "{counted} vs {work}"
            );
            assert!((qc.iter().sum::<f64>() - totals.friction_to_cells).abs() <= 1e-14 * work);
            // Cell 2 is void: its points' heat went to the body.
            assert_eq!(qc[2], 0.0);
            assert!(totals.friction_without_cell > 0.0);
        }
    }

    #[test]
    fn the_gap_exchange_conserves_heat_for_any_conductance_and_step() {
        let mut rng = Rng(3);
        let mut c = Case::new(300.0, 600.0, [1.0, 0.6, 0.3, 1.0]);
        for t in c.node_t.iter_mut() {
            *t = 250.0 + 200.0 * rng.uniform();
        }
        for integration in [GapIntegration::Exponential, GapIntegration::Explicit] {
            for _ in 0..50 {
                let h = 10f64.powf(12.0 * rng.uniform());
                let dt = 10f64.powf(-12.0 + 12.0 * rng.uniform());
                let points: Vec<PointView> = (0..16)
                    .map(|p| {
                        let mut v = point(
                            p % 2,
                            bilinear(rng.uniform(), rng.uniform()),
                            [2.0 * rng.uniform(), 2.0 * rng.uniform(), rng.uniform()],
                        );
                        v.area = 1e-10 * (0.5 + rng.uniform());
                        v
                    })
                    .collect();
                let (qn, qc, totals) = c.exchange(&points, &gap_only(h, integration), dt);
                let gained: f64 = qn.iter().sum();
                let lost: f64 = -qc.iter().sum::<f64>();
                let scale = gained.abs().max(f64::MIN_POSITIVE);
                assert!(gained > 0.0, "the hot cells heat the body: {gained}");
                assert!(
                    (gained - lost).abs() <= 1e-14 * scale,
                    "h {h} dt {dt}: {gained} vs {lost}"
                );
                assert!((totals.gap_to_body - gained).abs() <= 1e-14 * scale);
            }
        }
    }

    #[test]
    fn zero_conductance_moves_nothing() {
        let c = Case::new(300.0, 600.0, [1.0; 4]);
        let points = [
            point(0, CENTRE, [0.5; 3]),
            point(1, bilinear(0.2, 0.9), [1.5, 1.5, 0.5]),
        ];
        for integration in [GapIntegration::Exponential, GapIntegration::Explicit] {
            let (qn, qc, totals) = c.exchange(&points, &gap_only(0.0, integration), 1.0);
            assert!(qn.iter().chain(&qc).all(|&q| q == 0.0));
            assert_eq!(totals, ContactTotals::default());
        }
    }

    #[test]
    fn a_long_step_brings_the_pairs_of_one_cell_to_equal_temperatures_without_overshoot() {
        // Two facets at 300 K, each touching cell 0 (PEEK at 600 K) with one point at its
        // centre: each pair holds its facet's four nodes and half the cell.
        let c = Case::new(300.0, 600.0, [1.0; 4]);
        let points = [point(0, CENTRE, [0.5; 3]), point(1, CENTRE, [0.4; 3])];
        let rule = gap_only(1e7, GapIntegration::Exponential);
        let pairs = c.pairs(&points);
        let fields = c.fields();
        let cells = CellSide {
            temperature: &c.cell_t,
            volume: &c.volume,
            fields: &fields,
            materials: &c.materials,
        };
        let s = pairs.state(0, &c.body(), &cells);
        let lambda = 1e7 * 1e-10 * (1.0 / s.c_a + 1.0 / s.c_b);
        let (qn, qc, _) = c.exchange(&points, &rule, 1e3 / lambda);
        let node: Vec<f64> = (0..8)
            .map(|a| 300.0 + qn[a] / (c.node_mass[a] * 383.0))
            .collect();
        let cell = 600.0 + qc[0] / (1300.0 * VOLUME * 1000.0);
        for t in node {
            assert!(t <= cell, "overshoot: node {t} K above the cell's {cell} K");
            assert!((cell - t).abs() < 1e-9, "node {t} K, cell {cell} K");
        }
        // The common temperature is the capacity-weighted mean.
        let (ca, cb) = (8.0 * 1e-12 * 383.0, 1300.0 * VOLUME * 1000.0);
        let mean = (ca * 300.0 + cb * 600.0) / (ca + cb);
        assert!((cell - mean).abs() < 1e-9, "{cell} vs {mean}");
    }

    #[test]
    fn bad_indices_are_errors() {
        let c = Case::new(300.0, 300.0, [1.0; 4]);
        let stray = point(5, CENTRE, [0.5; 3]);
        assert!(ContactPairs::new(&c.facets, [stray], 8, 4).is_err());
        assert!(ContactPairs::new(&[[0, 1, 2, 9]], [], 8, 4).is_err());
        let mut pairs = ContactPairs::new(&c.facets, [], 8, 5).unwrap();
        assert!(pairs.pair(&grid(), [stray]).is_err());
    }
}
