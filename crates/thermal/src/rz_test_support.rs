//! Reference solutions of the r–z tests: Bessel functions and the cooling of an infinite
//! cylinder whose surface is held at a fixed temperature.

/// `J_0(x)` and `J_1(x)` by their power series (Abramowitz & Stegun 9.1.10); accurate to about
/// 1e-12 for `x ≤ 20`, the range the tests use.
pub fn bessel_j01(x: f64) -> (f64, f64) {
    let q = -0.25 * x * x;
    let (mut t0, mut t1) = (1.0, 0.5 * x);
    let (mut j0, mut j1) = (t0, t1);
    for k in 1..200 {
        let k = k as f64;
        t0 *= q / (k * k);
        t1 *= q / (k * (k + 1.0));
        j0 += t0;
        j1 += t1;
        if t0.abs() < 1e-18 && t1.abs() < 1e-18 {
            break;
        }
    }
    (j0, j1)
}

/// The first `n` positive zeros of `J_0`, by Newton's method from McMahon's estimate
/// `(m − ¼) π`.
pub fn bessel_j0_zeros(n: usize) -> Vec<f64> {
    (1..=n)
        .map(|m| {
            let mut x = (m as f64 - 0.25) * std::f64::consts::PI;
            for _ in 0..50 {
                let (j0, j1) = bessel_j01(x);
                let dx = j0 / j1;
                x += dx;
                if dx.abs() < 1e-14 * x {
                    break;
                }
            }
            x
        })
        .collect()
}

/// Temperature of an infinite cylinder of radius `radius`, initially at `t0`, whose surface is
/// held at `ts` from `t = 0` (Carslaw & Jaeger, "Conduction of heat in solids", 1959, §7.4):
/// `T = ts + (t0 − ts) Σ_n 2 J_0(λ_n r/R) / (λ_n J_1(λ_n)) exp(−λ_n² α t / R²)`.
pub fn cylinder_cooling(r: f64, time: f64, radius: f64, alpha: f64, t0: f64, ts: f64) -> f64 {
    let fo = alpha * time / (radius * radius);
    let mut sum = 0.0;
    for l in bessel_j0_zeros(12) {
        let e = (-l * l * fo).exp();
        if e < 1e-17 {
            break;
        }
        let (j0r, _) = bessel_j01(l * r / radius);
        let (_, j1) = bessel_j01(l);
        sum += 2.0 * j0r / (l * j1) * e;
    }
    ts + (t0 - ts) * sum
}

#[test]
fn bessel_values_and_zeros_match_tables() {
    // A&S tables 9.1 and 9.5.
    let (j0, j1) = bessel_j01(1.0);
    assert!((j0 - 0.765_197_686_557_966_6).abs() < 1e-14);
    assert!((j1 - 0.440_050_585_744_933_5).abs() < 1e-14);
    let z = bessel_j0_zeros(3);
    for (a, b) in z.iter().zip([
        2.404_825_557_695_773,
        5.520_078_110_286_311,
        8.653_727_912_911_013,
    ]) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
    // The series vanishes at the surface and satisfies T_t = α (T_rr + T_r / r) inside.
    let f = |r: f64, t: f64| cylinder_cooling(r, t, 1.0, 2.0, 400.0, 300.0);
    assert!((f(1.0, 0.05) - 300.0).abs() < 1e-9);
    let (r, t, h, k) = (0.4, 0.05, 1e-3, 1e-5);
    let t_t = (f(r, t + k) - f(r, t - k)) / (2.0 * k);
    let t_rr = (f(r + h, t) - 2.0 * f(r, t) + f(r - h, t)) / (h * h);
    let t_r = (f(r + h, t) - f(r - h, t)) / (2.0 * h);
    let rhs = 2.0 * (t_rr + t_r / r);
    assert!((t_t - rhs).abs() < 1e-4 * t_t.abs(), "{t_t} vs {rhs}");
}
