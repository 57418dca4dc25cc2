//! The 8-node hexahedron with one-point integration and the uniform-strain gradient
//! of D. P. Flanagan & T. Belytschko, "A uniform strain hexahedron and quadrilateral
//! with orthogonal hourglass control", IJNME 17 (1981) 679–706.
//!
//! The volume of a trilinear hexahedron is exactly `V = Σ_abc x_a y_b z_c C_abc` with
//! `C_abc = ∫ det[∇_ξ N_a, ∇_ξ N_b, ∇_ξ N_c] dξ` (constants, antisymmetric in a, b, c).
//! The uniform-strain gradient is `b_a = ∂V/∂x_a = ∫ ∂N_a/∂x dV`, so that
//! `B_a = b_a / V` and `V = Σ_a x_a b_ax` hold exactly for any (distorted) element,
//! and `Σ_a x_a ⊗ B_a = I`: every linear field is reproduced.

use std::ops::{Add, Mul, Sub};

use coldspray_mesh::vec3::{cross, dot, sub};
use coldspray_mesh::{HEX_FACES, HEX_NATURAL};

/// `C_abc` evaluated exactly: for each permutation `(j, k, l)` of the directions the
/// integrand factorises into one-dimensional integrals `∫(1 + p t)(1 + q t) dt = 2 + 2pq/3`.
const fn volume_constant(a: usize, b: usize, c: usize) -> f64 {
    const PERMS: [([usize; 3], f64); 6] = [
        ([0, 1, 2], 1.0),
        ([1, 2, 0], 1.0),
        ([2, 0, 1], 1.0),
        ([0, 2, 1], -1.0),
        ([2, 1, 0], -1.0),
        ([1, 0, 2], -1.0),
    ];
    let nodes = [a, b, c];
    let mut sum = 0.0;
    let mut p = 0;
    while p < PERMS.len() {
        let (dirs, sign) = PERMS[p];
        let mut term = sign / 512.0;
        let mut d = 0;
        while d < 3 {
            // The factor whose derivative is along d contributes the constant n[d];
            // the other two contribute (1 + n ξ_d).
            let mut lin = [0.0; 2];
            let mut k = 0;
            let mut f = 0;
            while f < 3 {
                let n = HEX_NATURAL[nodes[f]][d];
                if dirs[f] == d {
                    term *= n;
                } else {
                    lin[k] = n;
                    k += 1;
                }
                f += 1;
            }
            term *= 2.0 + 2.0 / 3.0 * lin[0] * lin[1];
            d += 1;
        }
        sum += term;
        p += 1;
    }
    sum
}

/// The node pairs `b < c` with a nonzero `C_abc` for some node `a`: the twelve edges and
/// the twelve face diagonals.
pub(crate) const PAIRS: usize = 24;

/// One node pair `(b, c)` of the volume terms and the nodes `a` whose `b_a` it enters:
/// `b_ax += ±K (y_b z_c − y_c z_b)` for each of `nodes[..count]`, `−` where `negative`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pair {
    pub b: usize,
    pub c: usize,
    pub count: usize,
    pub nodes: [usize; 4],
    pub negative: [bool; 4],
}

/// The volume terms of the trilinear hexahedron: every nonzero `C_abc` (`b < c`) is
/// `±K`, nine per node `a`.
pub(crate) struct VolumeTable {
    /// `|C_abc|`, the same for every nonzero term.
    pub k: f64,
    /// The pairs in increasing `(b, c)`: each node's terms come in the same order.
    pub pairs: [Pair; PAIRS],
}

/// [`VolumeTable`] from [`volume_constant`], at compile time; it fails to compile unless
/// every nonzero term has one magnitude, there are [`PAIRS`] pairs and nine terms per node.
const fn volume_table() -> VolumeTable {
    let empty = Pair {
        b: 0,
        c: 0,
        count: 0,
        nodes: [0; 4],
        negative: [false; 4],
    };
    let mut pairs = [empty; PAIRS];
    let mut per_node = [0; 8];
    let mut k = 0.0;
    let mut n = 0;
    let mut b = 0;
    while b < 8 {
        let mut c = b + 1;
        while c < 8 {
            let mut pair = Pair { b, c, ..empty };
            let mut a = 0;
            while a < 8 {
                let coef = volume_constant(a, b, c);
                if coef.abs() > 1e-12 {
                    if k == 0.0 {
                        k = coef.abs();
                    }
                    assert!(coef.abs() == k, "every volume term has one magnitude");
                    assert!(pair.count < 4, "a pair enters at most four nodes");
                    pair.nodes[pair.count] = a;
                    pair.negative[pair.count] = coef < 0.0;
                    pair.count += 1;
                    per_node[a] += 1;
                }
                a += 1;
            }
            if pair.count > 0 {
                assert!(n < PAIRS, "a trilinear hexahedron has 24 volume pairs");
                pairs[n] = pair;
                n += 1;
            }
            c += 1;
        }
        b += 1;
    }
    assert!(n == PAIRS, "a trilinear hexahedron has 24 volume pairs");
    let mut a = 0;
    while a < 8 {
        assert!(
            per_node[a] == 9,
            "a trilinear hexahedron has nine volume terms per node"
        );
        a += 1;
    }
    VolumeTable { k, pairs }
}

/// The volume terms, a compile-time constant (so the gradient's indices fold away).
pub(crate) const TABLE: VolumeTable = volume_table();

/// `[f(0), f(1), …, f(7)]` for the eight nodes, written out: the lane kernels leave no
/// loop over the nodes, which the compiler would vectorise across the nodes (with strided
/// loads) instead of across the lanes.
macro_rules! nodes {
    (|$a:ident| $e:expr) => {
        [
            {
                let $a = 0usize;
                $e
            },
            {
                let $a = 1usize;
                $e
            },
            {
                let $a = 2usize;
                $e
            },
            {
                let $a = 3usize;
                $e
            },
            {
                let $a = 4usize;
                $e
            },
            {
                let $a = 5usize;
                $e
            },
            {
                let $a = 6usize;
                $e
            },
            {
                let $a = 7usize;
                $e
            },
        ]
    };
}
pub(crate) use nodes;

/// The arithmetic [`gradient_of`] needs: `f64` and the lanes of `coldspray_simd`.
pub(crate) trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Mul<f64, Output = Self>
{
    /// Zero.
    const ZERO: Self;
}

impl Real for f64 {
    const ZERO: Self = 0.0;
}

impl<const N: usize> Real for coldspray_simd::F64x<N> {
    const ZERO: Self = Self::ZERO;
}

/// Pair `P` of [`TABLE`] into the sums `s` of direction `(i, j)`: `K (p_i q_j − q_i p_j)`
/// added to or subtracted from the sum of each of its nodes (constant indices and signs).
#[inline(always)]
fn pair_into<T: Real, const P: usize>(x: &[[T; 3]; 8], i: usize, j: usize, s: &mut [T; 8]) {
    let pair = TABLE.pairs[P];
    let (p, q) = (&x[pair.b], &x[pair.c]);
    let w = (p[i] * q[j] - q[i] * p[j]) * TABLE.k;
    for n in 0..4 {
        if n < pair.count {
            let a = pair.nodes[n];
            s[a] = if pair.negative[n] { s[a] - w } else { s[a] + w };
        }
    }
}

/// `b_ad` of the eight nodes for direction `D`, the pairs in [`TABLE`]'s order.
#[inline(always)]
fn direction<T: Real, const D: usize>(x: &[[T; 3]; 8]) -> [T; 8] {
    let (i, j) = ((D + 1) % 3, (D + 2) % 3);
    let mut s = [T::ZERO; 8];
    macro_rules! pairs {
        ($($p:literal)*) => { $(pair_into::<T, $p>(x, i, j, &mut s);)* };
    }
    pairs!(0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23);
    s
}

/// [`gradient`] on any [`Real`]: for each direction `d`, each pair's cross-product
/// component `K (p × q)_d` once, added to (or subtracted from) the `b_ad` of its nodes in
/// the pair order, which is each node's order of its nine terms. Every `b_ad` is the same
/// sum `0 + Σ_t C_t (p × q)_d` in the same order, and `C x = −(K x)` for `C = −K`.
#[inline(always)]
pub(crate) fn gradient_of<T: Real>(x: &[[T; 3]; 8]) -> ([[T; 3]; 8], T) {
    let s = [
        direction::<T, 0>(x),
        direction::<T, 1>(x),
        direction::<T, 2>(x),
    ];
    let b: [[T; 3]; 8] = nodes!(|a| [s[0][a], s[1][a], s[2][a]]);
    let mut v = T::ZERO;
    for a in 0..8 {
        v = v + x[a][0] * b[a][0];
    }
    (b, v)
}

/// Uniform-strain gradient `b_a = ∂V/∂x_a` (m²) of the eight nodes and the exact volume (m³).
#[inline]
pub fn gradient(x: &[[f64; 3]; 8]) -> ([[f64; 3]; 8], f64) {
    gradient_of(x)
}

/// Characteristic length `L = V / A_max` (m), `A_max` the largest face area
/// (half the cross product of its diagonals), as LS-DYNA uses for solids.
#[inline]
pub fn characteristic_length(x: &[[f64; 3]; 8], volume: f64) -> f64 {
    let mut a2max: f64 = 0.0;
    for f in HEX_FACES {
        let d1 = sub(x[f[2]], x[f[0]]);
        let d2 = sub(x[f[3]], x[f[1]]);
        let c = cross(d1, d2);
        a2max = a2max.max(dot(c, c));
    }
    volume / (0.5 * a2max.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A distorted hexahedron with positive Jacobian everywhere.
    pub(crate) fn distorted() -> [[f64; 3]; 8] {
        let mut x =
            HEX_NATURAL.map(|n| [0.5 * (n[0] + 1.0), 0.7 * (n[1] + 1.0), 0.6 * (n[2] + 1.0)]);
        let shifts = [
            [0.05, -0.03, 0.02],
            [-0.04, 0.06, -0.01],
            [0.03, 0.02, 0.05],
            [-0.02, -0.05, 0.03],
            [0.06, 0.01, -0.04],
            [-0.03, 0.04, 0.02],
            [0.02, -0.06, -0.03],
            [0.04, 0.03, 0.06],
        ];
        for (p, s) in x.iter_mut().zip(shifts) {
            for d in 0..3 {
                p[d] += s[d];
            }
        }
        x
    }

    /// Volume by 2×2×2 Gauss quadrature of det J (exact for a trilinear map).
    fn gauss_volume(x: &[[f64; 3]; 8]) -> f64 {
        let g = 1.0 / 3f64.sqrt();
        let mut v = 0.0;
        for s in [
            [-g, -g, -g],
            [g, -g, -g],
            [g, g, -g],
            [-g, g, -g],
            [-g, -g, g],
            [g, -g, g],
            [g, g, g],
            [-g, g, g],
        ] {
            let mut j = [[0.0; 3]; 3];
            for (a, xa) in x.iter().enumerate() {
                let n = HEX_NATURAL[a];
                let f = [1.0 + n[0] * s[0], 1.0 + n[1] * s[1], 1.0 + n[2] * s[2]];
                let dn = [
                    0.125 * n[0] * f[1] * f[2],
                    0.125 * n[1] * f[0] * f[2],
                    0.125 * n[2] * f[0] * f[1],
                ];
                for (col, dnc) in j.iter_mut().zip(dn) {
                    for d in 0..3 {
                        col[d] += dnc * xa[d];
                    }
                }
            }
            v += dot(j[0], cross(j[1], j[2]));
        }
        v
    }

    #[test]
    fn the_pair_table_holds_every_volume_constant() {
        for a in 0..8 {
            for b in 0..8 {
                for c in b + 1..8 {
                    let mut coef = 0.0;
                    for p in TABLE.pairs.iter().filter(|p| (p.b, p.c) == (b, c)) {
                        for n in 0..p.count {
                            if p.nodes[n] == a {
                                coef = if p.negative[n] { -TABLE.k } else { TABLE.k };
                            }
                        }
                    }
                    let exact = volume_constant(a, b, c);
                    let exact = if exact.abs() > 1e-12 { exact } else { 0.0 };
                    assert_eq!(coef.to_bits(), exact.to_bits(), "C_{a}{b}{c}");
                }
            }
        }
        assert!(
            (TABLE.k - 1.0 / 12.0).abs() < 1e-17,
            "K = 1/12: {}",
            TABLE.k
        );
    }

    /// `b_a = Σ_bc C_abc (x_b × x_c)` node by node, each node's terms in increasing `(b, c)`
    /// with the constants evaluated at run time: the sums [`gradient`] must reproduce.
    fn gradient_node_by_node(x: &[[f64; 3]; 8]) -> [[f64; 3]; 8] {
        let mut g = [[0.0; 3]; 8];
        for (a, ga) in g.iter_mut().enumerate() {
            for b in 0..8 {
                for c in b + 1..8 {
                    let coef = volume_constant(a, b, c);
                    if coef.abs() > 1e-12 {
                        let (p, q) = (&x[b], &x[c]);
                        ga[0] += coef * (p[1] * q[2] - q[1] * p[2]);
                        ga[1] += coef * (p[2] * q[0] - q[2] * p[0]);
                        ga[2] += coef * (p[0] * q[1] - q[0] * p[1]);
                    }
                }
            }
        }
        g
    }

    #[test]
    fn gradient_gives_the_bits_of_the_node_by_node_sums() {
        let mut random = crate::testing::uniform(0x9e37_79b9_7f4a_7c15u64);
        for _ in 0..200 {
            let mut x = distorted();
            for p in &mut x {
                for c in p.iter_mut() {
                    *c = (*c + 0.2 * random()) * 1e-4;
                }
            }
            let (b, _) = gradient(&x);
            assert_eq!(
                b.map(|r| r.map(f64::to_bits)),
                gradient_node_by_node(&x).map(|r| r.map(f64::to_bits))
            );
        }
    }

    #[test]
    fn volume_is_exact_for_a_distorted_element() {
        let x = distorted();
        let (_, v) = gradient(&x);
        assert_relative_eq!(v, gauss_volume(&x), max_relative = 1e-13);
        let unit = HEX_NATURAL.map(|n| n.map(|c| 0.5 * (c + 1.0)));
        assert_relative_eq!(gradient(&unit).1, 1.0, max_relative = 1e-14);
    }

    #[test]
    fn gradient_is_the_derivative_of_the_volume() {
        let x = distorted();
        let (b, _) = gradient(&x);
        let h = 1e-6;
        for a in 0..8 {
            for d in 0..3 {
                let mut xp = x;
                let mut xm = x;
                xp[a][d] += h;
                xm[a][d] -= h;
                let fd = (gauss_volume(&xp) - gauss_volume(&xm)) / (2.0 * h);
                assert_relative_eq!(b[a][d], fd, epsilon = 1e-9);
            }
        }
    }

    #[test]
    fn gradient_reproduces_linear_fields() {
        let x = distorted();
        let (b, v) = gradient(&x);
        for i in 0..3 {
            for j in 0..3 {
                let s: f64 = (0..8).map(|a| x[a][i] * b[a][j]).sum::<f64>() / v;
                assert_relative_eq!(s, if i == j { 1.0 } else { 0.0 }, epsilon = 1e-13);
            }
            let sum: f64 = (0..8).map(|a| b[a][i]).sum();
            assert!(sum.abs() < 1e-14);
        }
    }

    #[test]
    fn characteristic_length_of_a_cube_is_its_edge() {
        let cube = HEX_NATURAL.map(|n| n.map(|c| 1e-3 * 0.5 * (c + 1.0)));
        let (_, v) = gradient(&cube);
        assert_relative_eq!(characteristic_length(&cube, v), 1e-3, max_relative = 1e-12);
    }
}
