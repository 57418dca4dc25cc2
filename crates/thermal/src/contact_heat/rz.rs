//! Heat at the contact of the axisymmetric model: the coupling points of a body's outline
//! ([`coldspray_coupling::RzPointView`], each standing for its surface of revolution
//! `A = 2π r L / n_p`) paired with the r–z grid cells holding them, the friction heat split and
//! the gap exchange, by the same rules as the 3D contact (the parent module's steps 1 to 5):
//! a point's side `a` is its segment at `T_a = (1 − s) T_a0 + s T_a1`, with the share
//! `w_n / Σ_p w_{p,n}` of each node's capacity; side `b` is the ring cell, at its mixture
//! temperature, with `1 / N_c` of its capacity. What the body gains the cells lose, to the bit.

use coldspray_coupling::locate::nearest_interval;
use coldspray_coupling::{RzCellLocation, RzPointView};
use coldspray_mesh::RzGrid;

use super::{
    CellSide, ContactHeat, ContactRule, PairState, body_state, cell_state, check_cells, pair_heat,
};
use crate::error::{Result, ThermalError, check_dt, check_len};
use crate::properties::ThermalMaterial;

/// The body's side of an r–z contact: its outline segments and its nodes.
#[derive(Clone, Copy, Debug)]
pub struct RzBodySide<'a> {
    /// The two nodes of each outline segment, as the coupling points name them.
    pub segments: &'a [[usize; 2]],
    /// Nodal temperature (K).
    pub temperature: &'a [f64],
    /// Nodal (ring) mass (kg).
    pub mass: &'a [f64],
    /// The body's material.
    pub material: &'a ThermalMaterial,
}

/// The coupling points of one step of an r–z contact paired with the ring cells holding
/// them, and the weights that share each node among the points.
#[derive(Clone, Debug)]
pub struct RzContactPairs {
    node_share: Vec<f64>,
    cell_points: Vec<u32>,
    cells: Vec<usize>,
    pairs: Vec<(RzPointView, usize)>,
}

impl RzContactPairs {
    /// The pairing of an outline with `node_count` nodes, whose coupling points are `points`
    /// on `segments`, with an r–z grid of `cell_count` cells.
    pub fn new(
        segments: &[[usize; 2]],
        points: impl IntoIterator<Item = RzPointView>,
        node_count: usize,
        cell_count: usize,
    ) -> Result<RzContactPairs> {
        if let Some(&a) = segments.iter().flatten().find(|&&a| a >= node_count) {
            return Err(ThermalError::InvalidParameter {
                field: "contact segment node",
                value: a as f64,
                allowed: "a node index of the body",
            });
        }
        let mut node_share = vec![0.0; node_count];
        for p in points {
            let Some(q) = segments.get(p.segment) else {
                return Err(ThermalError::InvalidParameter {
                    field: "contact point segment",
                    value: p.segment as f64,
                    allowed: "an index of the coupled outline's segments",
                });
            };
            for (c, &a) in q.iter().enumerate() {
                node_share[a] += p.weights[c];
            }
        }
        Ok(RzContactPairs {
            node_share,
            cell_points: vec![0; cell_count],
            cells: Vec::new(),
            pairs: Vec::new(),
        })
    }

    /// Pairs the points of this step with their cells of `grid`, forgetting the last pairing:
    /// every point in contact or bringing friction heat, in the cell holding its position;
    /// a point outside the grid that brings friction heat goes with the nearest cell, the
    /// other points outside it are left out.
    pub fn pair(
        &mut self,
        grid: &RzGrid,
        points: impl IntoIterator<Item = RzPointView>,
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
            let c = match RzCellLocation::find(grid, v.position) {
                Some(loc) => loc.cell_index(grid),
                None if v.friction_heat > 0.0 => grid.cell_index(
                    nearest_interval(grid.axis(0), v.position[0]),
                    nearest_interval(grid.axis(1), v.position[1]),
                ),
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
    pub fn pairs(&self) -> &[(RzPointView, usize)] {
        &self.pairs
    }

    /// The cells holding a paired point, each once.
    pub fn cells(&self) -> &[usize] {
        &self.cells
    }

    /// Number of points paired with cell `c`.
    pub fn points_in(&self, c: usize) -> u32 {
        self.cell_points[c]
    }

    /// Both sides of pair `i` of the last pairing.
    pub fn state(&self, i: usize, body: &RzBodySide<'_>, cells: &CellSide<'_>) -> PairState {
        let (v, c) = self.pairs[i];
        let (t_a, c_a) = body_state(
            &body.segments[v.segment],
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

    /// Friction heat (when `rule.friction_heating`) and gap heat (when `rule.gap`) of every
    /// pair over `dt`: adds the body's part to `heat.node_heat` (J per node) and the cell's
    /// part to `heat.cell_heat` (J per ring cell), and counts both in `heat.totals`.
    pub fn exchange(
        &self,
        body: &RzBodySide<'_>,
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
            for (n, &a) in body.segments[v.segment].iter().enumerate() {
                node_heat[a] += v.weights[n] * to_body;
            }
            cell_heat[c] += to_cell;
        }
        Ok(())
    }

    fn check(
        &self,
        body: &RzBodySide<'_>,
        cells: &CellSide<'_>,
        heat: &ContactHeat<'_>,
    ) -> Result<()> {
        let nodes = self.node_share.len();
        check_len("contact node temperature", nodes, body.temperature.len())?;
        check_len("contact node mass", nodes, body.mass.len())?;
        check_len("contact node heat", nodes, heat.node_heat.len())?;
        check_cells(cells, self.cell_points.len(), heat)?;
        if let Some(&a) = body.segments.iter().flatten().find(|&&a| a >= nodes) {
            return Err(ThermalError::InvalidParameter {
                field: "contact segment node",
                value: a as f64,
                allowed: "a node index of the body",
            });
        }
        if let Some(&(v, _)) = self
            .pairs
            .iter()
            .find(|(v, _)| v.segment >= body.segments.len())
        {
            return Err(ThermalError::InvalidParameter {
                field: "contact point segment",
                value: v.segment as f64,
                allowed: "an index of the coupled outline's segments",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
