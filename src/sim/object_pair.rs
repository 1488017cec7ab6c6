//! One point link against one object link, a cuboid or a convex hull (docs/simulator.md §3):
//! both live in the object link's body frame `W_gb G_b` (`G_b` the identity for a group root),
//! so the pair's frames and the force of one contact point are the same code for the cuboid loop
//! ([`super::contact`]) and the hull loop ([`super::convex_contact`]); only the signed distance
//! differs.

use nalgebra::Vector3;

use super::contact::{ActivePoint, ContactForce, contact_force};
use super::data::Prepared;
use super::mixed::{
    apply_dt, compose_td, force_at_point_dt, mtv_dt, mul_d, mv_dt, point_velocity_td,
};
use super::model::ContactParams;
use super::scalar::{Mixed, Real};
use super::spatial::{Force, Motion, Transform, sub3};

/// The links and groups of a pair and the object's world frame in values (what the culls use).
pub(super) struct PairValues {
    /// The link holding the points.
    pub a: usize,
    /// The object link.
    pub b: usize,
    /// The point link's group.
    pub ga: usize,
    /// The object link's group.
    pub gb: usize,
    /// Whether the object link is its group's root (its body frame is the group frame).
    pub object_is_root: bool,
    /// World from the point link's group, values.
    pub world_from_a_re: Transform<f64>,
    /// World from the object's body frame `W_gb G_b`, values.
    pub world_from_object_re: Transform<f64>,
}

impl PairValues {
    /// The pair of point link `a` and object link `b` at the group poses `world_from_group_re`.
    pub(super) fn new<D: Real>(
        prep: &Prepared<D>,
        world_from_group_re: &[Transform<f64>],
        a: usize,
        b: usize,
    ) -> Self {
        let (ga, gb) = (prep.link_group[a], prep.link_group[b]);
        let object_is_root = prep.group_root[gb] == b;
        let world_from_object_re = if object_is_root {
            world_from_group_re[gb]
        } else {
            world_from_group_re[gb].compose(&prep.group_from_body[b].re())
        };
        Self {
            a,
            b,
            ga,
            gb,
            object_is_root,
            world_from_a_re: world_from_group_re[ga],
            world_from_object_re,
        }
    }

    /// The centre of the point link's bounding sphere in the object's body frame (values).
    pub(super) fn bound_centre_in_object<D: Real>(&self, prep: &Prepared<D>) -> Vector3<f64> {
        let (c, _) = prep.bounds[self.a];
        (self.world_from_object_re).apply_inverse(&self.world_from_a_re.apply(&c))
    }

    /// Object-from-point-group transform in values: a point's position in the object frame, for
    /// the per-point culls.
    pub(super) fn object_from_a_re(&self) -> Transform<f64> {
        self.world_from_object_re
            .inverse()
            .compose(&self.world_from_a_re)
    }
}

/// The pair's frames, velocities and stiffnesses in the simulation scalars, made once the pair
/// has passed its cull: positions in `P`, velocities and forces in `T`.
pub(super) struct PairFrames<'w, P: Real, T: Real> {
    /// World from the point link's group.
    pub wa: &'w Transform<P>,
    /// World from the object link's group.
    wg: &'w Transform<P>,
    /// World from the object's body frame.
    pub wb: Transform<P>,
    /// Twist of the point link's group.
    va: &'w Motion<T>,
    /// Twist of the object link's group.
    vb: &'w Motion<T>,
    /// Normal stiffness scaled for the point link.
    kn: T,
    /// Friction stiffness scaled for the point link.
    kt: T,
}

impl<'w, P: Real, T: Real> PairFrames<'w, P, T> {
    /// The frames of `pair` from the group poses and twists, and its contact stiffnesses.
    pub(super) fn new<D: Real>(
        prep: &Prepared<D>,
        pair: &PairValues,
        world_from_group: &'w [Transform<P>],
        velocity: &'w [Motion<T>],
        params: &ContactParams,
    ) -> Self
    where
        P: Mixed<D>,
        T: Mixed<D>,
    {
        let wa = &world_from_group[pair.ga];
        let wg = &world_from_group[pair.gb];
        let wb = if pair.object_is_root {
            *wg
        } else {
            compose_td(wg, &prep.group_from_body[pair.b])
        };
        let scale = prep.contact_scale[pair.a];
        Self {
            wa,
            wg,
            wb,
            va: &velocity[pair.ga],
            vb: &velocity[pair.gb],
            kn: mul_d(T::cst(params.kn), scale),
            kt: mul_d(T::cst(params.kt), scale),
        }
    }

    /// Applies the contact law at one point: `x` on the point link (its group's coordinates) at
    /// world position `xw`, `xb` in the object's body frame, penetration `pen` and world normal
    /// `n`. An active force adds its wrench to both groups in `external` (equal and opposite) and
    /// is reported.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn apply_point<D: Real>(
        &self,
        prep: &Prepared<D>,
        pair: &PairValues,
        params: &ContactParams,
        point: (&Vector3<D>, &Vector3<P>, &Vector3<P>),
        pen: P,
        n: &Vector3<P>,
        external: &mut [Force<T>],
        active: &mut Option<Vec<ActivePoint>>,
        report: &mut Option<&mut Vec<ContactForce>>,
    ) where
        P: Mixed<D>,
        T: Mixed<D> + Mixed<P>,
    {
        let (x, xw, xb) = point;
        // The object point in group gb coordinates (velocity and reaction wrench live there).
        let xg_composed;
        let xg = if pair.object_is_root {
            xb
        } else {
            xg_composed = apply_dt(&prep.group_from_body[pair.b], xb);
            &xg_composed
        };
        let rel = sub3(
            &mv_dt(&self.wa.rot, &point_velocity_td(self.va, x)),
            &mv_dt(&self.wg.rot, &point_velocity_td(self.vb, xg)),
        );
        if let Some(f) = contact_force(pen, n, &rel, self.kn, self.kt, params) {
            let fa = mtv_dt(&self.wa.rot, &f);
            let fb = -mtv_dt(&self.wg.rot, &f);
            external[pair.ga] = external[pair.ga].add(&force_at_point_dt(x, &fa));
            external[pair.gb] = external[pair.gb].add(&force_at_point_dt(xg, &fb));
            if let Some(a) = active.as_mut() {
                a.push(ActivePoint {
                    ga: pair.ga,
                    gb: Some(pair.gb),
                    xa: x.map(|e| e.re()),
                    xb: xg.map(|e| e.re()),
                    pen: pen.re(),
                    n: n.map(|e| e.re()),
                    rel: rel.map(|e| e.re()),
                    kn: self.kn.re(),
                    kt: self.kt.re(),
                    params: *params,
                });
            }
            if let Some(rep) = report.as_deref_mut() {
                rep.push(ContactForce {
                    link: pair.a,
                    other: Some(pair.b),
                    point: xw.map(|e| e.re()).into(),
                    force: f.map(|e| e.re()).into(),
                });
            }
        }
    }
}
