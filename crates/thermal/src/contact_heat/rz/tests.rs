use super::*;
use crate::contact_heat::ContactTotals;
use crate::gap_conductance::{GapConductance, GapIntegration};
use crate::grid_conduction::MaterialField;
use crate::test_support::{copper, peek_constant};
use coldspray_coupling::{
    CellValues, CouplingSettings, RzEulerSide, RzLagrangeSide, RzPenaltyCoupling,
};
use std::f64::consts::PI;

/// A 4 × 4 r–z grid of 1 µm cells on `[0, 4] × [−4, 0]` µm.
fn grid() -> RzGrid {
    RzGrid::uniform([4, 4], 4e-6, [-4e-6, 0.0])
}

/// A flat copper punch of radius 1.5 µm at `z = −2` µm in 3 segments, pressed into PEEK filling
/// the grid (fractions `phi`), cells at `t_cell`, nodes at `t_body`; the coupling points come
/// from the r–z penalty coupling after a few steps.
struct Case {
    segments: Vec<[usize; 2]>,
    points: Vec<RzPointView>,
    node_t: Vec<f64>,
    node_mass: Vec<f64>,
    body: ThermalMaterial,
    cell_t: Vec<f64>,
    volume: Vec<f64>,
    phi: Vec<f64>,
    materials: Vec<ThermalMaterial>,
}

impl Case {
    fn new(t_body: f64, t_cell: f64, phi: Vec<f64>, friction: f64) -> Case {
        let g = grid();
        let pos: Vec<[f64; 2]> = (0..4).map(|j| [0.5e-6 * j as f64, -2e-6]).collect();
        let segments = vec![[0, 1], [1, 2], [2, 3]];
        let settings = CouplingSettings {
            friction,
            shear_limit_factor: 0.0,
            ..Default::default()
        };
        let mut c = RzPenaltyCoupling::new(&segments, 4, settings).unwrap();
        let gn = g.node_count();
        let (ev, em) = (vec![[0.0; 2]; gn], vec![1e-12; gn]);
        let kphi: Vec<f64> = phi.iter().map(|p| p * 5e9).collect();
        let full = vec![1.0; g.cell_count()];
        let unlimited = |_: usize| 1e30;
        let lm = vec![1e-12; 4];
        let eul = RzEulerSide {
            grid: &g,
            velocities: &ev,
            masses: &em,
            inertia: &em,
            material_fraction: &full,
            weighted_bulk_modulus: &kphi,
            shear_strength: CellValues(&unlimited),
        };
        for v in [[0.0, -10.0], [0.0, -10.0], [50.0, 0.0]] {
            let vel = vec![v; 4];
            let lag = RzLagrangeSide {
                positions: &pos,
                velocities: &vel,
                masses: &lm,
                segments: &segments,
            };
            c.compute(&lag, &eul, 1e-9).unwrap();
        }
        let points: Vec<RzPointView> = c.points().collect();
        let volume = (0..g.cell_count())
            .map(|c| g.cell_volume(c % 4, c / 4))
            .collect();
        Case {
            segments,
            points,
            node_t: vec![t_body; 4],
            node_mass: vec![1e-14; 4],
            body: copper(),
            cell_t: vec![t_cell; g.cell_count()],
            volume,
            phi,
            materials: vec![peek_constant()],
        }
    }

    fn exchange(&self, rule: &ContactRule, dt: f64) -> (Vec<f64>, Vec<f64>, ContactTotals) {
        let g = grid();
        let mut pairs = RzContactPairs::new(
            &self.segments,
            self.points.iter().copied(),
            4,
            g.cell_count(),
        )
        .unwrap();
        pairs.pair(&g, self.points.iter().copied()).unwrap();
        let fields = [MaterialField {
            volume_fraction: &self.phi,
            density: None,
        }];
        let cells = CellSide {
            temperature: &self.cell_t,
            volume: &self.volume,
            fields: &fields,
            materials: &self.materials,
        };
        let body = RzBodySide {
            segments: &self.segments,
            temperature: &self.node_t,
            mass: &self.node_mass,
            material: &self.body,
        };
        let (mut qn, mut qc, mut totals) = (
            vec![0.0; 4],
            vec![0.0; g.cell_count()],
            ContactTotals::default(),
        );
        let heat = ContactHeat {
            node_heat: &mut qn,
            cell_heat: &mut qc,
            totals: &mut totals,
        };
        pairs.exchange(&body, &cells, rule, dt, heat).unwrap();
        (qn, qc, totals)
    }
}

fn gap(conductance: f64, integration: GapIntegration) -> ContactRule {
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
fn points_pair_with_the_ring_cells_holding_them() {
    let c = Case::new(300.0, 300.0, vec![1.0; 16], 0.0);
    let g = grid();
    let mut pairs = RzContactPairs::new(&c.segments, c.points.iter().copied(), 4, 16).unwrap();
    pairs.pair(&g, c.points.iter().copied()).unwrap();
    // Six points at r = 0.125 … 1.375 µm, z = −2 µm: the upper row of cells 0 and 1 (k = 2).
    let cells: Vec<usize> = pairs.pairs().iter().map(|&(_, c)| c).collect();
    assert_eq!(cells, [8, 8, 8, 8, 9, 9]);
    assert_eq!(pairs.cells(), [8, 9]);
    assert_eq!((pairs.points_in(8), pairs.points_in(9)), (4, 2));
    // Outside the grid, or idle: left out.
    let mut outside = c.points[0];
    outside.position = [5e-6, -2e-6];
    let mut idle = c.points[1];
    idle.active = false;
    idle.friction_heat = 0.0;
    pairs.pair(&g, [outside, idle]).unwrap();
    assert!(pairs.pairs().is_empty() && pairs.cells().is_empty());
    // Out of the grid with the friction heat of an earlier substep: the nearest cell
    // (i = 3, k = 2) takes it, so that none is lost.
    let mut left = outside;
    left.active = false;
    left.friction_heat = 1e-12;
    pairs.pair(&g, [left]).unwrap();
    assert_eq!(pairs.cells(), [11]);
}

#[test]
fn gap_heat_crosses_the_ring_area_pi_r2_and_is_conserved_to_the_bit() {
    let (t_body, t_cell) = (400.0, 300.0);
    let c = Case::new(t_body, t_cell, vec![1.0; 16], 0.0);
    let area: f64 = c.points.iter().map(|p| p.area).sum();
    assert!(
        (area - PI * 1.5e-6 * 1.5e-6).abs() < 1e-12 * area,
        "area {area}"
    );
    let (h, dt) = (1e7, 1e-12);
    let (qn, qc, totals) = c.exchange(&gap(h, GapIntegration::Explicit), dt);
    let to_body: f64 = qn.iter().sum();
    let to_cells: f64 = qc.iter().sum();
    let expected = h * area * (t_cell - t_body) * dt;
    assert!(
        (to_body - expected).abs() < 1e-12 * expected.abs(),
        "{to_body} vs {expected}"
    );
    assert!(
        (to_body + to_cells).abs() <= 1e-15 * to_body.abs(),
        "{to_body} {to_cells}"
    );
    assert!((totals.gap_to_body - to_body).abs() <= 1e-15 * to_body.abs());
    // Exponential form: the same to first order for a small λΔt, never past equilibrium for
    // a huge conductance.
    let (qe, _, _) = c.exchange(&gap(h, GapIntegration::Exponential), dt);
    let qe: f64 = qe.iter().sum();
    assert!((qe - expected).abs() < 1e-3 * expected.abs());
    let (qn, qc, _) = c.exchange(&gap(1e15, GapIntegration::Exponential), 1e-6);
    let cp_cu = c.body.specific_heat.value(t_body);
    for (a, q) in qn.iter().enumerate() {
        let t = t_body + q / (c.node_mass[a] * cp_cu);
        assert!(t >= t_cell - 1e-9, "node {a} overshoots to {t}");
    }
    for (cell, q) in qc.iter().enumerate() {
        let m = c.volume[cell] * c.materials[0].density;
        let t = t_cell + q / (m * c.materials[0].specific_heat.value(t_cell));
        assert!(t <= t_body + 1e-9, "cell {cell} overshoots to {t}");
    }
}

#[test]
fn friction_heat_splits_between_body_and_cells_and_is_conserved() {
    let c = Case::new(300.0, 300.0, vec![1.0; 16], 0.35);
    let q: f64 = c.points.iter().map(|p| p.friction_heat).sum();
    assert!(q > 0.0, "the slide must have made friction heat");
    let rule = ContactRule {
        friction_heating: true,
        friction_to_body: Some(0.25),
        gap: None,
    };
    let (qn, qc, totals) = c.exchange(&rule, 1e-9);
    let (to_body, to_cells) = (qn.iter().sum::<f64>(), qc.iter().sum::<f64>());
    assert!((to_body - 0.25 * q).abs() < 1e-14 * q);
    assert!((to_cells - 0.75 * q).abs() < 1e-14 * q);
    assert!((to_body + to_cells - q).abs() <= 1e-15 * q);
    assert_eq!(totals.friction_without_cell, 0.0);
    // Cells holding no material: the body takes all of it, counted apart.
    let mut empty = c;
    empty.phi = vec![0.0; 16];
    let (qn, qc, totals) = empty.exchange(&rule, 1e-9);
    assert!((qn.iter().sum::<f64>() - q).abs() <= 1e-15 * q);
    assert!(qc.iter().all(|&v| v == 0.0));
    assert!((totals.friction_without_cell - q).abs() <= 1e-15 * q);
}

#[test]
fn bad_pairing_input_is_reported() {
    let c = Case::new(300.0, 300.0, vec![1.0; 16], 0.0);
    assert!(matches!(
        RzContactPairs::new(&[[0, 7]], c.points.iter().copied(), 4, 16),
        Err(ThermalError::InvalidParameter {
            field: "contact segment node",
            ..
        })
    ));
    assert!(matches!(
        RzContactPairs::new(&c.segments[..1], c.points.iter().copied(), 4, 16),
        Err(ThermalError::InvalidParameter {
            field: "contact point segment",
            ..
        })
    ));
    let mut pairs = RzContactPairs::new(&c.segments, c.points.iter().copied(), 4, 15).unwrap();
    assert!(pairs.pair(&grid(), c.points.iter().copied()).is_err());
}
