//! Van Leer's monotone limited slope (B. van Leer, J. Comput. Phys. 23 (1977) 276–299,
//! scheme II: the harmonic mean of the one-sided differences).

/// Limited slope from the left and right divided differences `dl`, `dr`:
/// `2 dl dr / (dl + dr)` when they share a sign, else 0 (van Leer 1977).
///
/// It never exceeds twice the smaller difference, so a linear profile with this slope
/// stays between the neighbouring values at the cell edges (on a uniform grid).
#[inline]
pub fn van_leer_slope(dl: f64, dr: f64) -> f64 {
    let p = dl * dr;
    // Computed before the test, so the choice is a select, not a branch: inside a wave
    // the sign of dl·dr flips from cell to cell and a branch would be mispredicted.
    let s = 2.0 * p / (dl + dr);
    if p > 0.0 { s } else { 0.0 }
}

/// Limited slope at `x` of a quantity `q` from optional neighbours `(x, q)` on each side;
/// a missing neighbour gives a zero slope (first order next to a boundary or an empty cell).
#[inline]
pub fn limited_slope(
    left: Option<(f64, f64)>,
    centre: (f64, f64),
    right: Option<(f64, f64)>,
) -> f64 {
    match (left, right) {
        (Some((xl, ql)), Some((xr, qr))) => {
            let dl = (centre.1 - ql) / (centre.0 - xl);
            let dr = (qr - centre.1) / (xr - centre.0);
            van_leer_slope(dl, dr)
        }
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_is_exact_for_linear_data_and_zero_at_extrema() {
        let s = limited_slope(Some((0.0, 1.0)), (1.0, 3.0), Some((3.0, 7.0)));
        assert!((s - 2.0).abs() < 1e-15);
        assert_eq!(
            limited_slope(Some((0.0, 1.0)), (1.0, 3.0), Some((2.0, 2.0))),
            0.0
        );
        assert_eq!(limited_slope(None, (1.0, 3.0), Some((2.0, 5.0))), 0.0);
    }

    #[test]
    fn reconstruction_stays_within_neighbours_on_a_uniform_grid() {
        let data = [0.0, 0.1, 5.0, 5.2, 9.0, 9.0, 3.0];
        for i in 1..data.len() - 1 {
            let s = van_leer_slope(data[i] - data[i - 1], data[i + 1] - data[i]);
            for edge in [data[i] - 0.5 * s, data[i] + 0.5 * s] {
                let lo = data[i - 1].min(data[i + 1]).min(data[i]);
                let hi = data[i - 1].max(data[i + 1]).max(data[i]);
                assert!(edge >= lo - 1e-12 && edge <= hi + 1e-12, "cell {i}: {edge}");
            }
        }
    }
}
