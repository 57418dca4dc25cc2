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
        let (mut qn, mut qc, mut totals) = (vec![0.0; 8], vec![0.0; 4], ContactTotals::default());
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
    // Out of the grid with the friction heat of an earlier substep: the nearest cell,
    // (1, 0), takes it, so that none is lost.
    let mut left = point(1, CENTRE, [3.0, 0.5, 0.5]);
    left.active = false;
    left.friction_heat = 1e-9;
    pairs.pair(&grid(), [left]).unwrap();
    assert_eq!(pairs.cells(), [1]);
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
