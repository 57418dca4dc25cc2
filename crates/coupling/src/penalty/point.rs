//! The penalty law at one coupling point: where the point is, whether it is in contact,
//! its penetration, and its normal and friction forces.

use super::*;
/// The coupling at one point: geometry, contact test, normal and friction forces.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn point_step(
    st: &mut PointState,
    lag: &LagrangeSide<'_>,
    eul: &EulerSide<'_>,
    q: &[usize; 4],
    s: f64,
    t: f64,
    n: f64,
    dt: f64,
    settings: &CouplingSettings,
) -> PointOutput {
    let x = |c: usize| lag.positions[q[c]];
    let v = |c: usize| lag.velocities[q[c]];
    let w = facet_weights(s, t);
    let mut pos = [0.0; 3];
    let mut vs = [0.0; 3];
    for c in 0..4 {
        pos = axpy(w[c], x(c), pos);
        vs = axpy(w[c], v(c), vs);
    }
    let mut out = PointOutput {
        position: pos,
        ..PointOutput::default()
    };
    let release = |st: &mut PointState| {
        *st = PointState::default();
    };
    let Some(loc) = CellLocation::find(eul.grid, pos) else {
        release(st);
        return out;
    };
    let (phi, grad) = interpolate_cells(eul.grid, pos, |c| eul.material_fraction[c]);
    if phi < settings.activation_fraction {
        release(st);
        return out;
    }
    // Facet tangents at (s, t) and the outward normal; the Jacobian gives the area share.
    let ds = axpy(1.0 - t, sub(x(1), x(0)), [0.0; 3]);
    let ds = axpy(t, sub(x(2), x(3)), ds);
    let dtv = axpy(1.0 - s, sub(x(3), x(0)), [0.0; 3]);
    let dtv = axpy(s, sub(x(2), x(1)), dtv);
    let nrm = cross(ds, dtv);
    let jac = dot(nrm, nrm).sqrt();
    if jac <= 0.0 || !jac.is_finite() {
        release(st);
        return out;
    }
    let normal = [nrm[0] / jac, nrm[1] / jac, nrm[2] / jac];
    let area = jac / (n * n);
    out.area = area;
    // Mass-weighted trilinear weights: the material point's velocity is the momentum
    // average of the cell's nodes, and its force goes to them in the same proportion, so
    // nodes with little or no mass (beside void) never receive a force they cannot carry.
    let (nodes, mut weights) = loc.node_weights(eul.grid);
    let mut total = 0.0;
    for c in 0..8 {
        weights[c] *= eul.masses[nodes[c]];
        total += weights[c];
    }
    if total.is_nan() || total <= 0.0 {
        release(st);
        return out;
    }
    let mut vf = [0.0; 3];
    for c in 0..8 {
        weights[c] /= total;
        vf = axpy(weights[c], eul.velocities[nodes[c]], vf);
    }
    let rel = sub(vs, vf);
    let vn = dot(rel, normal);
    let d_old = st.penetration;
    // The accumulated penetration, never deeper than the point lies below the material's
    // surface (the `φ = ½` level of the interpolated fraction), so that a point beside a
    // receding or sliding surface sheds its stale penetration instead of pushing on.
    let d_free = (d_old + vn * dt).max(0.0);
    st.penetration = d_free.min(surface_depth(phi, grad));
    let bulk = interpolate_cell_field(eul.grid, eul.weighted_bulk_modulus, pos) / phi;
    let [i, j, k] = loc.cell;
    let h = eul.grid.cell_volume(i, j, k).cbrt();
    let stiffness = settings.stiffness_factor * bulk.max(0.0) * area / h;
    let fn_mag = stiffness * st.penetration;
    // Friction: elastic predictor on the tangent plane, Coulomb return, bounded by the
    // shear the material beside the point can carry.
    let vt = axpy(-vn, normal, rel);
    let old = axpy(-dot(st.tangential, normal), normal, st.tangential);
    let trial = axpy(-stiffness * dt, vt, old);
    let trial_mag = dot(trial, trial).sqrt();
    let coulomb = settings.friction * fn_mag;
    let limit = if settings.shear_limit_factor > 0.0 && coulomb > 0.0 {
        let tau = interpolate_cells(eul.grid, pos, eul.shear_strength.0).0 / phi;
        coulomb.min(settings.shear_limit_factor * tau.max(0.0) * area)
    } else {
        coulomb
    };
    let (ft, slip) = if trial_mag > limit && trial_mag > 0.0 {
        let k = limit / trial_mag;
        (
            [trial[0] * k, trial[1] * k, trial[2] * k],
            (trial_mag - limit) / stiffness.max(f64::MIN_POSITIVE),
        )
    } else {
        (trial, 0.0)
    };
    st.tangential = ft;
    let force = axpy(-fn_mag, normal, ft);
    out.force = force;
    out.nodes = nodes;
    out.weights = weights;
    out.active = fn_mag > 0.0 || dot(ft, ft) > 0.0;
    out.normal = fn_mag;
    out.stiffness = stiffness;
    // Trapezoidal work: the normal part is exactly the change of k d²/2 over the free
    // update; the spring energy the surface bound takes away (d_free > d) is dissipated,
    // counted in the work and not in the stored energy.
    let normal_work = 0.5 * stiffness * (d_free * d_free - d_old * d_old);
    let tangential_work = -0.5 * dot([old[0] + ft[0], old[1] + ft[1], old[2] + ft[2]], vt) * dt;
    out.work = normal_work + tangential_work;
    out.friction = limit * slip;
    out.stored = if stiffness > 0.0 {
        0.5 * (fn_mag * st.penetration + dot(ft, ft) / stiffness)
    } else {
        0.0
    };
    out
}

/// How far a point lies below the material's surface (m), from the material fraction `φ`
/// and its gradient at the point: the distance `(φ − ½)/|∇φ|` to the `φ = ½` level of the
/// interpolated field, zero above it, unbounded where the field is flat and full (deep in
/// material).
#[inline]
pub(crate) fn surface_depth(phi: f64, grad: [f64; 3]) -> f64 {
    let g = dot(grad, grad).sqrt();
    if phi <= 0.5 {
        0.0
    } else if g > 0.0 {
        (phi - 0.5) / g
    } else {
        f64::INFINITY
    }
}
