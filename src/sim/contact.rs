//! Penalty contact: link point sets against the ground plane and against cuboids.
//!
//! Model (see [`super::model::ContactParams`]): with signed distance `d` (negative inside),
//! penetration `pen = -d`, outward unit normal `n` and relative point velocity `v`,
//! `λ = max(0, kn ψ(pen) (1 - (kd/kn) n·v))` (ψ: onset profile), `a = v - n (n·v)`,
//! `f = λ n - μ λ tanh(kt |a| / (μ λ)) a / |a|` on the point body, the opposite on the obstacle.
//! The cuboid distance is the log-sum-exp of the six face distances (smoothing length 10% of the
//! smallest half extent), so forces stay continuous where the nearest face changes.
//! Activity is decided on values (`d < 0`, `λ > 0`); inside the active set everything is smooth,
//! so dual-number evaluation gives its exact derivatives.

use nalgebra::Vector3;

use super::data::{Prepared, Workspace};
use super::mixed::{
    apply_td, dot_dt, force_at_point_dt, lift, mtv_dt, mv_dt, point_velocity_td, scale3_dt,
};
use super::model::{ContactParams, Ground, Model};
use super::object_pair::{PairFrames, PairValues};
use super::scalar::{Mixed, Real};
use super::spatial::{add3, dot, mtv, mv, scale3, sub3};

/// One active contact force, for display and recording.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForce {
    /// The link holding the contact point.
    pub link: usize,
    /// The obstacle link, `None` for the ground.
    pub other: Option<usize>,
    /// World position of the contact point.
    pub point: [f64; 3],
    /// World force on the point's link.
    pub force: [f64; 3],
}

/// One active contact point of an evaluation, in values: what the analytical partials
/// ([`super::partials`]) need to linearise its force. The point sits at `xa` in the coordinates
/// of group `ga`; the obstacle is group `gb` (`None`: the ground) with the point at `xb` in its
/// coordinates. `rel` is the relative world velocity, `n` the world normal.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ActivePoint {
    /// The point's group.
    pub ga: usize,
    /// The obstacle's group, `None` for the ground.
    pub gb: Option<usize>,
    /// The point in group `ga` coordinates.
    pub xa: Vector3<f64>,
    /// The point in group `gb` coordinates (unused for the ground).
    pub xb: Vector3<f64>,
    /// Penetration depth.
    pub pen: f64,
    /// World unit normal (out of the obstacle).
    pub n: Vector3<f64>,
    /// Relative world velocity of the point.
    pub rel: Vector3<f64>,
    /// Scaled normal stiffness.
    pub kn: f64,
    /// Scaled friction stiffness.
    pub kt: f64,
    /// The contact law's parameters.
    pub params: ContactParams,
}

/// Computes the smooth friction force `-kt a φ(s)`, `φ(s) = tanh(s)/s`, `s = kt |a| / (μ λ)`,
/// using the series `φ = 1 - s²/3 + 2 s⁴/15` for tiny `s` (smooth at `a = 0`).
fn friction<T: Real>(a: &Vector3<T>, lam: T, kt: T, mu: f64) -> Vector3<T> {
    if mu <= 0.0 || kt.re() <= 0.0 {
        return Vector3::zeros();
    }
    let cap = lam * T::cst(mu);
    let s2 = (kt * kt) * dot(a, a) / (cap * cap);
    let phi = if s2.re() < 1e-8 {
        T::one() - s2 / T::cst(3.0) + s2 * s2 * T::cst(2.0 / 15.0)
    } else if s2.re() > 400.0 {
        // tanh(s) = 1 to double precision for s > 20 (and dual tanh overflows for huge s).
        T::one() / s2.sqrt()
    } else {
        let s = s2.sqrt();
        s.tanh() / s
    };
    -scale3(a, kt * phi)
}

/// Computes the contact force on the point body: normal `λ n` plus friction; `None` if `λ ≤ 0`.
pub(super) fn contact_force<P: Real, T: Real + Mixed<P>>(
    pen: P,
    n: &Vector3<P>,
    rel_vel: &Vector3<T>,
    kn: T,
    kt: T,
    p: &ContactParams,
) -> Option<Vector3<T>> {
    let vn = dot_dt(n, rel_vel);
    let elastic = if p.onset > 0.0 && pen.re() < p.onset {
        pen * pen / P::cst(2.0 * p.onset)
    } else {
        pen - P::cst(0.5 * p.onset)
    };
    let lam = lift::<P, T>(elastic) * (kn - vn * T::cst(p.kd));
    if lam.re() <= 0.0 {
        return None;
    }
    let a = sub3(rel_vel, &scale3_dt(n, vn));
    let ft = friction(&a, lam, kt, p.mu);
    Some(add3(&scale3_dt(n, lam), &ft))
}

/// The half extents of the pair's cuboid (zero if its object link has none).
pub(super) fn cuboid_half(model: &Model, pair: &PairValues) -> Vector3<f64> {
    let size = model.links[pair.b].cuboid.unwrap_or([0.0; 3]);
    Vector3::new(size[0] * 0.5, size[1] * 0.5, size[2] * 0.5)
}

/// Whether the point link's bounding sphere reaches the cuboid's face slabs (the pair's cull).
pub(super) fn cuboid_pair_near<D: Real>(
    prep: &Prepared<D>,
    pair: &PairValues,
    half: &Vector3<f64>,
) -> bool {
    let cb = pair.bound_centre_in_object(prep);
    let r = prep.bounds[pair.a].1;
    let slab = (0..3)
        .map(|k| cb[k].abs() - half[k])
        .fold(f64::NEG_INFINITY, f64::max);
    slab <= r
}

/// The largest of the six face distances of the box-frame point `xb_re` (values) to a cuboid of
/// half extents `half`, if the point is inside every face slab (else it is not in contact).
pub(super) fn cuboid_face_max(xb_re: &Vector3<f64>, half: &Vector3<f64>) -> Option<f64> {
    if (0..3).any(|k| xb_re[k].abs() >= half[k]) {
        return None;
    }
    let mut faces_re = [0.0; 6];
    for k in 0..3 {
        faces_re[2 * k] = xb_re[k] - half[k];
        faces_re[2 * k + 1] = -xb_re[k] - half[k];
    }
    let m = faces_re.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (m < 0.0).then_some(m)
}

/// Computes the smooth penetration `-d` of the box-frame point `xb` into a cuboid of half extents
/// `half`, `d = τ log Σ_faces exp(d_face / τ)` (log-sum-exp of the six face distances, shifted by
/// their largest value `m`), and the outward unit normal in the box frame: the gradient of `d`,
/// `Σ_faces softmax weight × face normal`, normalised.
pub(super) fn cuboid_penetration<P: Real>(
    xb: &Vector3<P>,
    half: &Vector3<f64>,
    m: f64,
    tau: f64,
) -> (P, Vector3<P>) {
    let itau = P::cst(1.0 / tau);
    let mut weights = [P::zero(); 6];
    let mut total = P::zero();
    for k in 0..3 {
        let hk = P::cst(half[k]);
        for (slot, face) in [(2 * k, xb[k] - hk), (2 * k + 1, -xb[k] - hk)] {
            let w = ((face - P::cst(m)) * itau).exp();
            weights[slot] = w;
            total += w;
        }
    }
    let pen = -(P::cst(m) + P::cst(tau) * total.ln());
    let gn = Vector3::new(
        (weights[0] - weights[1]) / total,
        (weights[2] - weights[3]) / total,
        (weights[4] - weights[5]) / total,
    );
    let gnorm = dot(&gn, &gn).sqrt();
    (pen, scale3(&gn, P::one() / gnorm))
}

/// Adds every active contact wrench to `ws.external` (group coordinates: each wrench goes to the
/// group of the link holding the point, resp. the cuboid); optionally reports them. The stages:
/// the ground, the cuboids, the convex hulls.
pub(super) fn apply_contacts<D: Real, P: Real + Mixed<D>, T: Real + Mixed<D> + Mixed<P>>(
    model: &Model,
    prep: &Prepared<D>,
    ws: &mut Workspace<T, P>,
    mut report: Option<&mut Vec<ContactForce>>,
) {
    if let Some(a) = ws.active.as_mut() {
        a.clear();
    }
    if let Some(ground) = &model.ground {
        apply_ground_contacts(model, ground, prep, ws, &mut report);
    }
    apply_cuboid_contacts(model, prep, ws, &mut report);
    super::convex_contact::apply_convex_contacts(model, prep, ws, report);
}

/// The ground stage of [`apply_contacts`]: every ground contact's points below the plane.
fn apply_ground_contacts<D: Real, P: Real + Mixed<D>, T: Real + Mixed<D> + Mixed<P>>(
    model: &Model,
    ground: &Ground,
    prep: &Prepared<D>,
    ws: &mut Workspace<T, P>,
    report: &mut Option<&mut Vec<ContactForce>>,
) {
    let Workspace {
        world_from_group,
        world_from_group_re,
        velocity,
        external,
        active,
        ..
    } = ws;
    let n_re = ground.normal;
    let o_re = ground.origin;
    let n = n_re.map(P::cst);
    let o = o_re.map(P::cst);
    for gc in &model.ground_contacts {
        let i = gc.link;
        let g = prep.link_group[i];
        let w_re = &world_from_group_re[g];
        let (c, r) = prep.bounds[i];
        if n_re.dot(&(w_re.apply(&c) - o_re)) > r {
            continue;
        }
        let w = &world_from_group[g];
        let vel = &velocity[g];
        let kn = T::cst(gc.params.kn);
        let kt = T::cst(gc.params.kt);
        // Height above the ground of a group point x: (R^T n)·x + n·(p - o).
        let n_group = mtv(&w_re.rot, &n_re);
        let h0 = dot(&n_re, &sub3(&w_re.pos, &o_re));
        for (j, x_re) in prep.group_contact_points_re[i].iter().enumerate() {
            if dot(&n_group, x_re) + h0 >= 0.0 {
                continue;
            }
            let x = &prep.group_contact_points[i][j];
            let xw = apply_td(w, x);
            let pen = -dot(&n, &sub3(&xw, &o));
            let vw = mv_dt(&w.rot, &point_velocity_td(vel, x));
            if let Some(f) = contact_force(pen, &n, &vw, kn, kt, &gc.params) {
                let fb = mtv_dt(&w.rot, &f);
                external[g] = external[g].add(&force_at_point_dt(x, &fb));
                if let Some(a) = active.as_mut() {
                    a.push(ActivePoint {
                        ga: g,
                        gb: None,
                        xa: x.map(|e| e.re()),
                        xb: Vector3::zeros(),
                        pen: pen.re(),
                        n: n_re,
                        rel: vw.map(|e| e.re()),
                        kn: gc.params.kn,
                        kt: gc.params.kt,
                        params: gc.params,
                    });
                }
                if let Some(rep) = report.as_deref_mut() {
                    rep.push(ContactForce {
                        link: i,
                        other: None,
                        point: xw.map(|e| e.re()).into(),
                        force: f.map(|e| e.re()).into(),
                    });
                }
            }
        }
    }
}

/// The cuboid stage of [`apply_contacts`]: every cuboid contact's points inside the rounded box.
fn apply_cuboid_contacts<D: Real, P: Real + Mixed<D>, T: Real + Mixed<D> + Mixed<P>>(
    model: &Model,
    prep: &Prepared<D>,
    ws: &mut Workspace<T, P>,
    report: &mut Option<&mut Vec<ContactForce>>,
) {
    let Workspace {
        world_from_group,
        world_from_group_re,
        velocity,
        external,
        active,
        ..
    } = ws;
    for cc in &model.cuboid_contacts {
        let pair = PairValues::new(prep, world_from_group_re, cc.point_link, cc.box_link);
        let half = cuboid_half(model, &pair);
        if !cuboid_pair_near(prep, &pair, &half) {
            continue;
        }
        let frames = PairFrames::new(prep, &pair, world_from_group, velocity, &cc.params);
        // Smooth box distance: d = τ log Σ_faces exp(d_face / τ) (log-sum-exp of the six face
        // distances), so the normal blends continuously across edges instead of jumping.
        let tau = 0.1 * half.min();
        // Box-from-point-group transform, once per pair; points outside a face slab are skipped
        // before any further work.
        let box_from_a = pair.object_from_a_re();
        for (j, x_re) in prep.group_contact_points_re[pair.a].iter().enumerate() {
            let Some(m) = cuboid_face_max(&box_from_a.apply(x_re), &half) else {
                continue;
            };
            let x = &prep.group_contact_points[pair.a][j];
            let xw = apply_td(frames.wa, x);
            let xb = frames.wb.apply_inverse(&xw);
            let (pen, n_box) = cuboid_penetration(&xb, &half, m, tau);
            if pen.re() <= 0.0 {
                // Inside every face slab but outside the rounded (log-sum-exp) box.
                continue;
            }
            let n = mv(&frames.wb.rot, &n_box);
            frames.apply_point(
                prep,
                &pair,
                &cc.params,
                (x, &xw, &xb),
                pen,
                &n,
                external,
                active,
                report,
            );
        }
    }
}
