//! Kinematics of the 4-node axisymmetric ring element with one-point integration
//! (Benson 1992, §2.4, the volume-weighted form): the uniform in-plane gradient of
//! Flanagan & Belytschko (1981) and the hoop strain rate `v_r / r` at the element centre.
//!
//! Nodes `[r, z]` go round the element counter-clockwise. Stress and strain rate are
//! [`SymTensor`]s in the frame `(x, y, z) = (r, θ, z)`: `[rr, θθ, zz, rθ, θz, zr]`, the
//! components of the 3D tensor on the meridian plane `y = 0`; `rθ` and `θz` stay 0.

use coldspray_material::SymTensor;

/// Geometry of one element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadGeometry {
    /// Area-weighted gradients `b_a = ∫ ∂N_a/∂x dA = ½ [z_{a+1} − z_{a−1}, r_{a−1} − r_{a+1}]` (m).
    pub b: [[f64; 2]; 4],
    /// r–z area `A = Σ_a b_ar r_a` (m²).
    pub area: f64,
    /// Radius of the element centre `r̄ = ¼ Σ_a r_a` (m), where the one point sits.
    pub radius: f64,
}

impl QuadGeometry {
    /// One-point ring volume `V = 2π r̄ A` (m³), the weight of the element's integrals.
    #[inline]
    pub fn volume(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.radius * self.area
    }
}

/// Gradients, area and centre radius of the quad `x`.
#[inline]
pub fn geometry(x: &[[f64; 2]; 4]) -> QuadGeometry {
    let mut b = [[0.0; 2]; 4];
    for a in 0..4 {
        let (next, prev) = (x[(a + 1) % 4], x[(a + 3) % 4]);
        b[a] = [0.5 * (next[1] - prev[1]), 0.5 * (prev[0] - next[0])];
    }
    let area = 0.5
        * ((x[2][0] - x[0][0]) * (x[3][1] - x[1][1]) - (x[3][0] - x[1][0]) * (x[2][1] - x[0][1]));
    let radius = 0.25 * (x[0][0] + x[1][0] + x[2][0] + x[3][0]);
    QuadGeometry { b, area, radius }
}

/// Velocity gradient of the element: in-plane `L_ij = Σ_a v_ai b_aj / A` (i, j ∈ {r, z}) and
/// the hoop rate `v̄_r / r̄`, `v̄_r = ¼ Σ_a v_ar` (1/s). Exact for every velocity field linear
/// in r and z.
#[inline]
pub fn velocity_gradient(g: &QuadGeometry, v: &[[f64; 2]; 4]) -> ([[f64; 2]; 2], f64) {
    let inv = 1.0 / g.area;
    let mut l = [[0.0; 2]; 2];
    let mut vr = 0.0;
    for a in 0..4 {
        for i in 0..2 {
            for j in 0..2 {
                l[i][j] += v[a][i] * g.b[a][j] * inv;
            }
        }
        vr += v[a][0];
    }
    (l, 0.25 * vr / g.radius)
}

/// Rate of deformation `D` (1/s) in the frame `(r, θ, z)` and the spin `W_zr = ½(∂v_z/∂r −
/// ∂v_r/∂z)` (1/s) from the velocity gradient of [`velocity_gradient`].
#[inline]
pub fn rate_of_deformation(l: &[[f64; 2]; 2], hoop: f64) -> (SymTensor, f64) {
    let d = SymTensor([l[0][0], hoop, l[1][1], 0.0, 0.0, 0.5 * (l[1][0] + l[0][1])]);
    (d, 0.5 * (l[1][0] - l[0][1]))
}

/// The hourglass base vector of the quad, `Γ = ξη` at the nodes.
pub const HOURGLASS_BASE: [f64; 4] = [1.0, -1.0, 1.0, -1.0];

/// Hourglass shape vector `γ_a = Γ_a − (1/A) (Σ_b Γ_b x_bj) b_aj` (–): orthogonal to every
/// linear field (Flanagan & Belytschko 1981).
#[inline]
pub fn hourglass_shape(x: &[[f64; 2]; 4], g: &QuadGeometry) -> [f64; 4] {
    let mut h = [0.0; 2];
    for a in 0..4 {
        h[0] += HOURGLASS_BASE[a] * x[a][0];
        h[1] += HOURGLASS_BASE[a] * x[a][1];
    }
    let inv = 1.0 / g.area;
    std::array::from_fn(|a| HOURGLASS_BASE[a] - (h[0] * g.b[a][0] + h[1] * g.b[a][1]) * inv)
}

/// `A / ℓ_max` (m), `ℓ_max` the longest edge: the element size the bulk viscosity scales
/// with, the 2D counterpart of the hexahedron's `V / A_max`.
#[inline]
pub fn characteristic_length(x: &[[f64; 2]; 4], area: f64) -> f64 {
    let mut l2max: f64 = 0.0;
    for a in 0..4 {
        let (p, q) = (x[a], x[(a + 1) % 4]);
        l2max = l2max.max((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2));
    }
    area / l2max.sqrt()
}

/// Length `L` (m) of the stable step `Δt = L / c` of the undamped element,
/// `L = 2 √(ρc² / (λ⁺ S₁ + 2G S₂))`, from the bound `ω² ≤ (λ⁺ S₁ + 2G S₂) / ρ` of the highest
/// frequency of the element with its lumped masses `m_a` (an upper bound of the body's,
/// Irons 1970): with `μ_a = M / m_a` (`M` the element's mass), `b̂ = b / A`, `h = 1 / 4r̄`
/// (the hoop row), `S₁ = Σ_a μ_a ((b̂_ar + h)² + b̂_az²)` and
/// `S₂ = Σ_a μ_a |b̂_a|² + h² Σ_a μ_a`, from `(tr ε)² ≤ Σ m v² · S₁ / M` and
/// `|ε|² ≤ Σ m v² · S₂ / M` (Cauchy–Schwarz weighted by the masses), as Flanagan &
/// Belytschko's bound for the hexahedron. `λ⁺ = max(λ, 0)`; `ρc² = K + 4G/3`. A square far
/// from the axis gets `h_e / √2`; one on the axis, whose axis nodes carry a sixth of its
/// mass each, `2 √((λ + 2G)/(10.5 λ + 27 G)) h_e` (0.58 h_e for ν = 0.34).
#[inline]
pub fn stable_length(
    g: &QuadGeometry,
    inverse_shares: &[f64; 4],
    lambda: f64,
    shear: f64,
    dilatational: f64,
) -> f64 {
    let inv = 1.0 / g.area;
    let h = 0.25 / g.radius;
    let (mut s1, mut s2) = (0.0, 0.0);
    for a in 0..4 {
        let (br, bz) = (g.b[a][0] * inv, g.b[a][1] * inv);
        let w = inverse_shares[a];
        s1 += w * ((br + h) * (br + h) + bz * bz);
        s2 += w * (br * br + bz * bz + h * h);
    }
    2.0 * (dilatational / (lambda.max(0.0) * s1 + 2.0 * shear * s2)).sqrt()
}

/// Two-point Gauss abscissae on [−1, 1] (weights 1).
const GAUSS2: [f64; 2] = [-0.577_350_269_189_625_8, 0.577_350_269_189_625_8];

/// Natural coordinates of the nodes.
const NATURAL: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];

/// Row-sum lumped ring volumes `2π ∫ N_a r dA` of the four nodes (m³), by 2 × 2 Gauss
/// quadrature (exact: the integrand is cubic in each natural coordinate). They sum to the
/// exact ring volume `2π ∫ r dA`; a node on the axis gets a share too (a sixth of a square
/// element's volume, against the third of its off-axis neighbour).
pub fn lumped_volumes(x: &[[f64; 2]; 4]) -> [f64; 4] {
    let mut m = [0.0; 4];
    for &s in &GAUSS2 {
        for &t in &GAUSS2 {
            let n: [f64; 4] = std::array::from_fn(|a| {
                0.25 * (1.0 + NATURAL[a][0] * s) * (1.0 + NATURAL[a][1] * t)
            });
            let (mut r, mut j) = (0.0, [[0.0; 2]; 2]);
            for a in 0..4 {
                r += n[a] * x[a][0];
                let dn = [
                    0.25 * NATURAL[a][0] * (1.0 + NATURAL[a][1] * t),
                    0.25 * NATURAL[a][1] * (1.0 + NATURAL[a][0] * s),
                ];
                for i in 0..2 {
                    for k in 0..2 {
                        j[i][k] += x[a][i] * dn[k];
                    }
                }
            }
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            for a in 0..4 {
                m[a] += 2.0 * std::f64::consts::PI * n[a] * r * det;
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn distorted() -> [[f64; 2]; 4] {
        [[0.3, 0.1], [1.4, -0.05], [1.2, 0.9], [0.1, 1.3]]
    }

    #[test]
    fn gradients_sum_to_zero_and_give_the_area() {
        let x = distorted();
        let g = geometry(&x);
        let s: [f64; 2] = [0, 1].map(|d| g.b.iter().map(|b| b[d]).sum());
        assert!(s[0].abs() < 1e-15 && s[1].abs() < 1e-15);
        let a: f64 = (0..4).map(|a| g.b[a][0] * x[a][0]).sum();
        assert!((a - g.area).abs() < 1e-14);
        assert!((g.area - coldspray_mesh::quad_mesh::quad_area(&x)).abs() < 1e-15);
    }

    #[test]
    fn lumped_volumes_sum_to_the_exact_ring_volume() {
        let x = distorted();
        let m = lumped_volumes(&x);
        let exact = 2.0 * std::f64::consts::PI * coldspray_mesh::quad_mesh::quad_radial_moment(&x);
        assert!((m.iter().sum::<f64>() - exact).abs() < 1e-14 * exact);
        let sq = lumped_volumes(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        let total: f64 = sq.iter().sum();
        assert!((sq[0] / total - 1.0 / 6.0).abs() < 1e-14);
        assert!((sq[1] / total - 1.0 / 3.0).abs() < 1e-14);
    }

    #[test]
    fn stable_length_of_squares_off_and_on_the_axis() {
        let (lambda, g) = (2.125, 1.0);
        let m = lambda + 2.0 * g;
        let square = |r0: f64| [[r0, 0.0], [r0 + 1.0, 0.0], [r0 + 1.0, 1.0], [r0, 1.0]];
        let shares = |x: &[[f64; 2]; 4]| {
            let v = lumped_volumes(x);
            let t: f64 = v.iter().sum();
            v.map(|m| t / m)
        };
        let far = square(1e6);
        let l = stable_length(&geometry(&far), &shares(&far), lambda, g, m);
        assert!((l - 0.5f64.sqrt()).abs() < 1e-5, "{l}");
        let axis = square(0.0);
        let l = stable_length(&geometry(&axis), &shares(&axis), lambda, g, m);
        let expect = 2.0 * (m / (10.5 * lambda + 27.0 * g)).sqrt();
        assert!((l - expect).abs() < 1e-12, "{l} vs {expect}");
    }

    #[test]
    fn hourglass_shape_is_blind_to_linear_fields() {
        let x = distorted();
        let g = geometry(&x);
        let gamma = hourglass_shape(&x, &g);
        for d in 0..2 {
            let s: f64 = (0..4).map(|a| gamma[a] * (0.7 - 1.3 * x[a][d])).sum();
            assert!(s.abs() < 1e-14, "{s}");
        }
    }
}
