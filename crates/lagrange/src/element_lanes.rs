//! The element kernel of [`crate::element`] over [`LANES`] elements at a time.
//!
//! Each lane does the operations of the scalar kernel ([`element::update`]) in the same
//! order, with its branches turned into selects, so the results are the same numbers: the
//! geometry (gradients on the current and mid-step geometry, velocity gradient), the
//! Jaumann rotation, the elastic trial, the bulk viscosity, the nodal and hourglass forces
//! and the stable step run on the lanes, and so does the return mapping of a Johnson–Cook
//! law ([`coldspray_material::JohnsonCook::return_mapping_lanes`], the scalar return's bits
//! on each lane); the equation of state, the cube root of the hourglass scale, the heating
//! of a flowing lane and the return mapping of the other laws run lane by lane through the
//! scalar functions. A batch in which any lane meets an error (an inverted or
//! non-finite element) writes nothing and is redone by the scalar kernel, which reports it.
//! A batch of fewer than [`LANES`] elements fills its spare lanes with its last element and
//! writes only its own.

use coldspray_material::{HardeningLaw, ReturnSettings, SymTensor, TrialLanes};
use coldspray_simd::{F64x4, Mask, from_fn};

use crate::element::{self, Context, ElementEnergy, Flow, State, YieldCache};
use crate::error::LagrangeError;
use crate::hex8::{gradient_of as gradient, nodes};
use crate::hourglass::BASE;
use crate::settings::{HourglassForm, StressRate};
use crate::stress_rate::Mat3;

/// The lanes of the kernel.
type L = F64x4;

/// Elements per batch.
pub(crate) const LANES: usize = 4;

/// The state of the elements of one batch (lane `b` is element `first + b`).
pub(crate) struct Batch<'a> {
    pub stress: &'a mut [SymTensor],
    pub eqps: &'a mut [f64],
    pub temperature: &'a mut [f64],
    pub energy: &'a mut [ElementEnergy],
    pub volume: &'a mut [f64],
    pub hourglass: &'a mut [[[f64; 3]; 4]],
    pub rotation: &'a mut [Mat3],
    pub yield_cache: &'a mut [YieldCache],
    pub forces: &'a mut [[[f64; 3]; 8]],
    pub dt: &'a mut [f64],
    pub connectivity: &'a [[usize; 8]],
    pub reference_volume: &'a [f64],
}

impl Batch<'_> {
    fn len(&self) -> usize {
        self.connectivity.len()
    }

    fn state(&mut self, b: usize) -> State<'_> {
        State {
            stress: &mut self.stress[b],
            eqps: &mut self.eqps[b],
            temperature: &mut self.temperature[b],
            energy: &mut self.energy[b],
            volume: &mut self.volume[b],
            hourglass: &mut self.hourglass[b],
            rotation: &mut self.rotation[b],
            yield_cache: &mut self.yield_cache[b],
            forces: &mut self.forces[b],
        }
    }
}

/// The smallest stable step of a batch and its element, or the error of its lowest
/// element (as the body's reduction orders them).
pub(crate) type Estimate = Result<(f64, usize), LagrangeError>;

/// Advance the elements `first .. first + batch.len()` (at most [`LANES`]), write their
/// forces and stable steps, and return the batch's estimate, as [`element::update`] does
/// for each.
#[inline(always)]
pub(crate) fn update(ctx: &Context<'_>, first: usize, mut batch: Batch<'_>) -> Estimate {
    debug_assert!(batch.len() <= LANES && batch.len() > 0);
    if ctx.settings.stress_rate == StressRate::Jaumann {
        if let Some(e) = lanes(ctx, first, &mut batch) {
            return Ok(e);
        }
    }
    scalar(ctx, first, &mut batch)
}

/// [`element::update`] on each element of the batch, one at a time.
#[inline(always)]
pub(crate) fn scalar_update(ctx: &Context<'_>, first: usize, mut batch: Batch<'_>) -> Estimate {
    scalar(ctx, first, &mut batch)
}

/// The scalar kernel on each element of the batch.
fn scalar(ctx: &Context<'_>, first: usize, batch: &mut Batch<'_>) -> Estimate {
    let mut best: Estimate = Ok((f64::INFINITY, usize::MAX));
    for b in 0..batch.len() {
        let (conn, v0) = (batch.connectivity[b], batch.reference_volume[b]);
        let r = element::update(ctx, first + b, &conn, v0, batch.state(b));
        if let Ok(dt) = r {
            batch.dt[b] = dt;
        }
        best = match (best, r) {
            (Err(e), _) => Err(e),
            (Ok(_), Err(e)) => Err(e),
            (Ok(p), Ok(dt)) => Ok(if (dt, first + b) < p {
                (dt, first + b)
            } else {
                p
            }),
        };
    }
    best
}

/// A symmetric tensor on the lanes, in [`SymTensor`]'s order `xx yy zz xy yz zx`.
type Sym = [L; 6];

#[inline(always)]
fn trace(a: &Sym) -> L {
    a[0] + a[1] + a[2]
}

#[inline(always)]
fn deviator(a: &Sym) -> Sym {
    let m = trace(a) / 3.0;
    [a[0] - m, a[1] - m, a[2] - m, a[3], a[4], a[5]]
}

#[inline(always)]
fn dot(a: &Sym, b: &Sym) -> L {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + (a[3] * b[3] + a[4] * b[4] + a[5] * b[5]) * 2.0
}

/// `a + k b`, each entry one fused multiply-add ([`SymTensor::add_scaled`]).
#[inline(always)]
fn add_scaled(a: &Sym, b: &Sym, k: L) -> Sym {
    from_fn(|i| b[i].mul_add(k, a[i]))
}

/// [`crate::hex8::characteristic_length`] on the lanes.
#[inline(always)]
fn characteristic_length(x: &[[L; 3]; 8], volume: L) -> L {
    const FACES: [[usize; 4]; 6] = coldspray_mesh::HEX_FACES;
    let sub = |a: [L; 3], b: [L; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let mut a2max = L::ZERO;
    for f in FACES {
        let d1 = sub(x[f[2]], x[f[0]]);
        let d2 = sub(x[f[3]], x[f[1]]);
        let c = [
            d1[1] * d2[2] - d1[2] * d2[1],
            d1[2] * d2[0] - d1[0] * d2[2],
            d1[0] * d2[1] - d1[1] * d2[0],
        ];
        a2max = a2max.max(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    }
    volume / (a2max.sqrt() * 0.5)
}

/// Lane `b` from `f` of the batch's element `b` (its last for a spare lane).
#[inline(always)]
fn per(n: usize, f: impl Fn(usize) -> f64) -> L {
    L::from_fn(|b| f(b.min(n - 1)))
}

/// `f` of each lane.
#[inline(always)]
fn each(x: L, f: impl Fn(usize, f64) -> f64) -> L {
    let a = x.to_array();
    L::from_fn(|b| f(b, a[b]))
}

/// The kernel on the lanes; `None` (nothing written) where a lane met an error.
#[inline(always)]
fn lanes(ctx: &Context<'_>, first: usize, batch: &mut Batch<'_>) -> Option<(f64, usize)> {
    let n = batch.len();
    let lane = |b: usize| b.min(n - 1);
    let conn: [[usize; 8]; LANES] = from_fn(|b| batch.connectivity[lane(b)]);
    let node = |field: &[[f64; 3]], a: usize, d: usize| L::from_fn(|b| field[conn[b][a]][d]);
    let x: [[L; 3]; 8] = nodes!(|a| from_fn(|d| node(ctx.positions, a, d)));
    let v: [[L; 3]; 8] = nodes!(|a| from_fn(|d| node(ctx.velocities, a, d)));
    let dt = ctx.dt;
    let (b, volume) = gradient(&x);
    let mut bad = !volume.simd_gt(0.0) | volume.abs().simd_eq(f64::INFINITY);

    let mut l = [[L::ZERO; 3]; 3];
    let mut mid_volume = volume;
    if dt > 0.0 {
        let xm: [[L; 3]; 8] = from_fn(|a| {
            [
                x[a][0] - v[a][0] * (0.5 * dt),
                x[a][1] - v[a][1] * (0.5 * dt),
                x[a][2] - v[a][2] * (0.5 * dt),
            ]
        });
        let (bm, vm) = gradient(&xm);
        bad |= !vm.simd_gt(0.0) | vm.abs().simd_eq(f64::INFINITY);
        mid_volume = vm;
        let inv = L::ONE / vm;
        // Entry by entry, each the scalar kernel's sum over the nodes in node order.
        for i in 0..3 {
            for j in 0..3 {
                let t: [L; 8] = nodes!(|a| v[a][i] * bm[a][j] * inv);
                l[i][j] = L::ZERO + t[0] + t[1] + t[2] + t[3] + t[4] + t[5] + t[6] + t[7];
            }
        }
    }
    let d: Sym = [
        l[0][0],
        l[1][1],
        l[2][2],
        (l[0][1] + l[1][0]) * 0.5,
        (l[1][2] + l[2][1]) * 0.5,
        (l[2][0] + l[0][2]) * 0.5,
    ];
    let spin = [
        (l[0][1] - l[1][0]) * 0.5,
        (l[1][2] - l[2][1]) * 0.5,
        (l[2][0] - l[0][2]) * 0.5,
    ];

    let old: Sym = from_fn(|k| per(n, |b| batch.stress[b].0[k]));
    let rotated = jaumann(&old, spin, dt);

    let m = ctx.material;
    let g = ctx.shear_modulus;
    let strain: Sym = from_fn(|i| d[i] * dt);
    let trial = add_scaled(&deviator(&rotated), &deviator(&strain), L::splat(2.0 * g));
    let v0 = per(n, |b| batch.reference_volume[b]);
    let ratio = v0 / volume;
    let internal = per(n, |b| batch.energy[b].internal);
    let e_ref = internal / v0;
    let e_ref = e_ref.to_array();
    let pressure = each(ratio, |b, r| m.eos.pressure(r, e_ref[b]));
    let density = ratio * m.density;

    let t = per(n, |b| batch.temperature[b]);
    let q_trial2 = dot(&trial, &trial) * 1.5;
    let cache_t = per(n, |b| batch.yield_cache[b].temperature);
    let cache_y = per(n, |b| batch.yield_cache[b].yield_stress);
    let elastic = t.simd_le(cache_t) & q_trial2.simd_le(cache_y * cache_y);
    let mut deviator = trial;
    let mut flows: [Option<Flow>; LANES] = [None; LANES];
    let (mid_a, density_a) = (mid_volume.to_array(), density.to_array());
    let own = Mask::from_fn(|k| k < n);
    let may_flow = own & !elastic & !bad;
    let flow_of = |k: usize| Flow {
        eqps: batch.eqps[k],
        temperature: t.0[k],
        plastic: batch.energy[k].plastic,
        cache: batch.yield_cache[k],
    };
    if let HardeningLaw::JohnsonCook(law) = &m.hardening {
        // All lanes that may flow at once, each with the scalar return's bits.
        if may_flow.any() {
            let input = TrialLanes {
                trial,
                plastic_strain: per(n, |k| batch.eqps[k]),
                temperature: t,
                guess: per(n, |k| batch.yield_cache[k].plastic_rate) * dt,
            };
            let settings = ReturnSettings::default();
            let r = law.return_mapping_lanes(&input, g, dt, &settings, may_flow);
            deviator = r.deviatoric_stress;
            for (k, flow) in flows.iter_mut().enumerate().take(n) {
                if may_flow.lane(k) {
                    let mut f = flow_of(k);
                    let (e, lane) = (first + k, r.lane(k));
                    element::apply_return(m, e, &lane, dt, mid_a[k], density_a[k], &mut f).ok()?;
                    *flow = Some(f);
                }
            }
        }
    } else {
        for (k, flow) in flows.iter_mut().enumerate().take(n) {
            if !may_flow.lane(k) {
                continue;
            }
            let mut f = flow_of(k);
            let tr = SymTensor(from_fn(|c| trial[c].0[k]));
            let (e, mk, dk) = (first + k, mid_a[k], density_a[k]);
            let s = element::plastic_flow(m, e, tr, g, dt, mk, dk, &mut f).ok()?;
            for c in 0..6 {
                deviator[c].0[k] = s.0[c];
            }
            *flow = Some(f);
        }
    }
    let stress: Sym = [
        deviator[0] - pressure,
        deviator[1] - pressure,
        deviator[2] - pressure,
        deviator[3],
        deviator[4],
        deviator[5],
    ];
    for c in &stress {
        bad |= c.abs().simd_eq(f64::INFINITY) | c.is_nan();
    }
    let sum = add_scaled(&old, &stress, L::ONE);
    let internal = internal + dot(&sum, &strain) * 0.5 * mid_volume;

    let ratio_a = ratio.to_array();
    let bulk = each(ratio, |b, _| m.eos.tangent_bulk_modulus(ratio_a[b]));
    let c = ((bulk + 4.0 / 3.0 * g) / density).sqrt();
    let length = characteristic_length(&x, volume);
    let rate = trace(&d);
    let bv = &ctx.settings.bulk_viscosity;
    let compress = rate.simd_lt(0.0);
    let r = -rate;
    let q = compress.select(
        density * length * r * (c * bv.linear + length * (bv.quadratic * bv.quadratic) * r),
        L::ZERO,
    );
    let bulk_work = q * rate * dt * mid_volume;

    let (sxx, syy, szz) = (stress[0] - q, stress[1] - q, stress[2] - q);
    let s = &stress;
    let hg = &ctx.settings.hourglass;
    let stiffness = hg.form == HourglassForm::Stiffness;
    let mut hg_state = [[L::ZERO; 3]; 4];
    let mut hg_work = L::ZERO;
    let mut qg = [[L::ZERO; 3]; 4];
    let mut gamma = [[L::ZERO; 8]; 4];
    if hg.coefficient > 0.0 {
        gamma = shape_vectors(&x, &b, volume);
        let qdot = [
            rates(&gamma[0], &v),
            rates(&gamma[1], &v),
            rates(&gamma[2], &v),
            rates(&gamma[3], &v),
        ];
        // Generalised forces (`hourglass::add_forces`).
        let kappa = hg.coefficient;
        if stiffness {
            let mut norm2 = L::ZERO;
            for ba in &b {
                norm2 += ba[0] * ba[0] + ba[1] * ba[1] + ba[2] * ba[2];
            }
            hg_state = from_fn(|al| from_fn(|i| per(n, |k| batch.hourglass[k][al][i])));
            let k = L::splat(0.5 * kappa * ctx.dilatational_modulus) * norm2 / volume;
            for alpha in 0..4 {
                for i in 0..3 {
                    let old = hg_state[alpha][i];
                    let new = old + k * qdot[alpha][i] * dt;
                    hg_state[alpha][i] = new;
                    hg_work += (old + new) * 0.5 * qdot[alpha][i] * dt;
                }
            }
            qg = hg_state;
        } else {
            let cb = volume.map(f64::cbrt);
            let ah = density * c * kappa * (cb * cb) / 4.0;
            for alpha in 0..4 {
                for i in 0..3 {
                    qg[alpha][i] = ah * qdot[alpha][i];
                    hg_work += qg[alpha][i] * qdot[alpha][i] * dt;
                }
            }
        }
    }
    // Nodal forces `(σ − q I) b_a` plus `Σ_α Q_αi γ_αa`, one coordinate at a time.
    let with_hourglass = hg.coefficient > 0.0;
    let mut forces = [[L::ZERO; 8]; 3];
    let rows = [[sxx, s[3], s[5]], [s[3], syy, s[4]], [s[5], s[4], szz]];
    for (fi, row) in forces.iter_mut().zip(&rows) {
        *fi = nodes!(|a| row[0] * b[a][0] + row[1] * b[a][1] + row[2] * b[a][2]);
    }
    if with_hourglass {
        for (i, fi) in forces.iter_mut().enumerate() {
            let q = [qg[0][i], qg[1][i], qg[2][i], qg[3][i]];
            let h: [L; 8] = nodes!(|a| {
                L::ZERO
                    + q[0] * gamma[0][a]
                    + q[1] * gamma[1][a]
                    + q[2] * gamma[2][a]
                    + q[3] * gamma[3][a]
            });
            for (f, h) in fi.iter_mut().zip(h) {
                *f += h;
            }
        }
    }
    let qv = compress.select(
        c * bv.linear - length * (bv.quadratic * bv.quadratic) * rate,
        L::ZERO,
    );
    let dt_e = length / (qv + (qv * qv + c * c).sqrt());
    bad |= dt_e.abs().simd_eq(f64::INFINITY) | dt_e.is_nan();
    bad |= q.abs().simd_eq(f64::INFINITY) | q.is_nan();
    if (0..n).any(|k| bad.lane(k)) {
        return None;
    }

    // Write the batch's own lanes.
    let mut best = (f64::INFINITY, usize::MAX);
    for k in 0..n {
        batch.stress[k] = SymTensor(from_fn(|c| stress[c].0[k]));
        batch.volume[k] = volume.0[k];
        let e = &mut batch.energy[k];
        e.internal = internal.0[k];
        e.bulk_viscosity -= bulk_work.0[k];
        if hg.coefficient > 0.0 {
            e.hourglass += hg_work.0[k];
        }
        if let Some(f) = flows[k] {
            batch.eqps[k] = f.eqps;
            batch.temperature[k] = f.temperature;
            e.plastic = f.plastic;
            batch.yield_cache[k] = f.cache;
        }
        if with_hourglass && stiffness {
            batch.hourglass[k] = from_fn(|al| from_fn(|i| hg_state[al][i].0[k]));
        }
        batch.forces[k] = from_fn(|a| from_fn(|i| forces[i][a].0[k]));
        batch.dt[k] = dt_e.0[k];
        if (dt_e.0[k], first + k) < best {
            best = (dt_e.0[k], first + k);
        }
    }
    Some(best)
}

/// `Σ_a Γ_αa x_ai` of hourglass mode `ALPHA`, in node order: `Γ = ±1`, so each term is
/// an addition or a subtraction of `x_ai` (the same numbers as the products by `±1`).
#[inline(always)]
fn base_dot<const ALPHA: usize>(x: &[[L; 3]; 8], i: usize) -> L {
    let mut h = L::ZERO;
    for (a, xa) in x.iter().enumerate() {
        h = if BASE[ALPHA][a] > 0.0 {
            h + xa[i]
        } else {
            h - xa[i]
        };
    }
    h
}

/// Row `ALPHA` of [`crate::hourglass::shape_vectors`] on the lanes.
#[inline(always)]
fn shape_row<const ALPHA: usize>(x: &[[L; 3]; 8], b: &[[L; 3]; 8], inv_v: L) -> [L; 8] {
    let h = [
        base_dot::<ALPHA>(x, 0) * inv_v,
        base_dot::<ALPHA>(x, 1) * inv_v,
        base_dot::<ALPHA>(x, 2) * inv_v,
    ];
    nodes!(|a| L::splat(BASE[ALPHA][a]) - (h[0] * b[a][0] + h[1] * b[a][1] + h[2] * b[a][2]))
}

/// [`crate::hourglass::shape_vectors`] on the lanes.
#[inline(always)]
fn shape_vectors(x: &[[L; 3]; 8], b: &[[L; 3]; 8], volume: L) -> [[L; 8]; 4] {
    let inv_v = L::ONE / volume;
    [
        shape_row::<0>(x, b, inv_v),
        shape_row::<1>(x, b, inv_v),
        shape_row::<2>(x, b, inv_v),
        shape_row::<3>(x, b, inv_v),
    ]
}

/// The hourglass rates `q̇_αi = Σ_a γ_αa v_ai` of one mode, in node order.
#[inline(always)]
fn rates(gamma: &[L; 8], v: &[[L; 3]; 8]) -> [L; 3] {
    [rate(gamma, v, 0), rate(gamma, v, 1), rate(gamma, v, 2)]
}

/// `q̇_αi` of one mode and coordinate `i`.
#[inline(always)]
fn rate(gamma: &[L; 8], v: &[[L; 3]; 8], i: usize) -> L {
    let t: [L; 8] = nodes!(|a| gamma[a] * v[a][i]);
    L::ZERO + t[0] + t[1] + t[2] + t[3] + t[4] + t[5] + t[6] + t[7]
}

/// [`crate::stress_rate::jaumann`] on the lanes.
#[inline(always)]
fn jaumann(s: &Sym, w: [L; 3], dt: f64) -> Sym {
    let h = 0.5 * dt;
    let (axy, ayz, azx) = (w[0] * h, w[1] * h, w[2] * h);
    let still = axy.simd_eq(0.0) & ayz.simd_eq(0.0) & azx.simd_eq(0.0);
    let z = L::ZERO;
    let a = [[z, axy, -azx], [-axy, z, ayz], [azx, -ayz, z]];
    let k = L::splat(2.0) / (L::ONE + axy * axy + ayz * ayz + azx * azx);
    let mut q = [[L::ONE, z, z], [z, L::ONE, z], [z, z, L::ONE]];
    for i in 0..3 {
        for j in 0..3 {
            let a2 = a[i][0] * a[0][j] + a[i][1] * a[1][j] + a[i][2] * a[2][j];
            q[i][j] += k * (a[i][j] + a2);
        }
    }
    let r = q;
    let [xx, yy, zz, xy, yz, zx] = *s;
    let m = [[xx, xy, zx], [xy, yy, yz], [zx, yz, zz]];
    let mut rs = [[z; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            rs[i][j] = r[i][0] * m[0][j] + r[i][1] * m[1][j] + r[i][2] * m[2][j];
        }
    }
    let e = |i: usize, j: usize| rs[i][0] * r[j][0] + rs[i][1] * r[j][1] + rs[i][2] * r[j][2];
    let rotated = [e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(1, 2), e(2, 0)];
    from_fn(|c| still.select(s[c], rotated[c]))
}

#[cfg(test)]
mod tests {
    use coldspray_material::library;
    use coldspray_mesh::HexMesh;

    use crate::settings::{Hourglass, HourglassForm, SolverSettings};
    use crate::solid::Solid;

    /// A 5 × 5 × 3 copper block (75 elements: a batch of 64, then two of four and one of
    /// three) with every node moved at random, compressed, sheared and shaken until nearly
    /// every element flows plastically; the whole state as text after `steps` steps (equal
    /// text, equal bits).
    fn run(lanes: bool, form: HourglassForm, threads: usize) -> (String, usize) {
        let h = 1e-5;
        let mut mesh = HexMesh::block([5, 5, 3], [5.0 * h, 5.0 * h, 3.0 * h]);
        // The same mesh every run.
        let mut random = crate::testing::uniform(0x2545_f491_4f6c_dd1du64);
        for x in &mut mesh.nodes {
            for c in x.iter_mut() {
                *c += 0.25 * h * random();
            }
        }
        let settings = SolverSettings {
            hourglass: Hourglass {
                form,
                ..Hourglass::default()
            },
            ..SolverSettings::default()
        };
        let mut s = Solid::new(&mesh, library::get("copper").unwrap(), settings).unwrap();
        s.vector_kernels = lanes;
        let rate = 2e5;
        let kicks: Vec<[f64; 3]> = (0..mesh.nodes.len())
            .map(|_| [random(), random(), random()])
            .collect();
        for ((v, x), k) in s.velocities_mut().iter_mut().zip(&mesh.nodes).zip(&kicks) {
            *v = [
                0.5 * rate * x[0] + 0.3 * rate * x[2] + 4.0 * k[0],
                0.5 * rate * x[1] + 4.0 * k[1],
                -rate * x[2] + 4.0 * k[2],
            ];
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            for _ in 0..40 {
                let dt = 0.8 * s.compute_forces().unwrap().dt;
                s.advance(dt).unwrap();
            }
        });
        let plastic = s.element_eqps().iter().filter(|&&e| e > 0.0).count();
        (format!("{:?}", s.state()), plastic)
    }

    #[test]
    fn batched_elements_give_the_scalar_bits_on_a_distorted_flowing_block() {
        for form in [HourglassForm::Viscous, HourglassForm::Stiffness] {
            let (scalar, plastic) = run(false, form, 1);
            assert!(plastic >= 60, "{plastic} of 75 elements flow");
            assert_eq!(run(true, form, 2), (scalar.clone(), plastic), "{form:?}");
            assert_eq!(run(true, form, 1).0, scalar, "{form:?}, one thread");
        }
    }
}
