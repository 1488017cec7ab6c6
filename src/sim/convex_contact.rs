//! Penalty contact of link point sets against convex hulls (docs/simulator.md §3, "Convex
//! objects"): the same force law as the cuboid path ([`super::contact`]), with the signed
//! distance and normal of the hull feature that [`ConvexHull::feature`] picks for each point.
//!
//! Which points are active and which feature decides each one are chosen on values; the
//! distance of that feature is then evaluated in the state scalar, so dual numbers give exact
//! derivatives inside a feature region.

use super::contact::{ContactForce, contact_force};
use super::convex::ConvexHull;
use super::data::{Prepared, Workspace};
use super::mixed::{
    apply_dt, apply_td, compose_td, force_at_point_dt, mtv_dt, mul_d, mv_dt, point_velocity_td,
};
use super::model::Model;
use super::scalar::{Mixed, Real};
use super::spatial::{mv, sub3};

/// Adds the wrench of every active point-vs-hull contact to `ws.external` (group coordinates:
/// each wrench goes to the group of the link holding the point, resp. the hull); optionally
/// reports them.
pub fn apply_convex_contacts<D: Real, P: Real + Mixed<D>, T: Real + Mixed<D> + Mixed<P>>(
    model: &Model,
    prep: &Prepared<D>,
    ws: &mut Workspace<T, P>,
    mut report: Option<&mut Vec<ContactForce>>,
) {
    let Workspace {
        world_from_group,
        world_from_group_re,
        velocity,
        external,
        ..
    } = ws;
    for cc in &model.convex_contacts {
        let (a, b) = (cc.point_link, cc.hull_link);
        let Some(hull) = model.links[b].convex.as_deref() else {
            continue;
        };
        let hull: &ConvexHull = hull;
        let (ga, gb) = (prep.link_group[a], prep.link_group[b]);
        // The hull lives in b's body frame, `W_gb G_b`; G_b is the identity for group roots.
        let hull_is_root = prep.group_root[gb] == b;
        let wa_re = &world_from_group_re[ga];
        let wb_re_composed;
        let wb_re = if hull_is_root {
            &world_from_group_re[gb]
        } else {
            wb_re_composed = world_from_group_re[gb].compose(&prep.group_from_body[b].re());
            &wb_re_composed
        };
        // Cull the pair by the point link's bounding sphere against the hull's bounding box.
        let (c, r) = prep.bounds[a];
        if hull.aabb_distance(&wb_re.apply_inverse(&wa_re.apply(&c))) > r {
            continue;
        }
        let wa = &world_from_group[ga];
        let wg = &world_from_group[gb];
        let wb_composed;
        let wb = if hull_is_root {
            wg
        } else {
            wb_composed = compose_td(wg, &prep.group_from_body[b]);
            &wb_composed
        };
        let (va, vb) = (&velocity[ga], &velocity[gb]);
        let scale = prep.contact_scale[a];
        let kn = mul_d(T::cst(cc.params.kn), scale);
        let kt = mul_d(T::cst(cc.params.kt), scale);
        let hull_from_a = wb_re.inverse().compose(wa_re);
        for (j, x_re) in prep.group_contact_points_re[a].iter().enumerate() {
            let xb_re = hull_from_a.apply(x_re);
            if hull.aabb_distance(&xb_re) > 0.0 {
                continue;
            }
            let Some((feature, m)) = hull.feature(&xb_re) else {
                continue;
            };
            let x = &prep.group_contact_points[a][j];
            let xw = apply_td(wa, x);
            let xb = wb.apply_inverse(&xw);
            let Some((d, n_hull)) = hull.signed_distance(&xb, feature, m) else {
                continue;
            };
            let pen = -d;
            let n = mv(&wb.rot, &n_hull);
            // The hull point in group gb coordinates (velocity and reaction wrench live there).
            let xg_composed;
            let xg = if hull_is_root {
                &xb
            } else {
                xg_composed = apply_dt(&prep.group_from_body[b], &xb);
                &xg_composed
            };
            let rel = sub3(
                &mv_dt(&wa.rot, &point_velocity_td(va, x)),
                &mv_dt(&wg.rot, &point_velocity_td(vb, xg)),
            );
            if let Some(f) = contact_force(pen, &n, &rel, kn, kt, &cc.params) {
                let fa = mtv_dt(&wa.rot, &f);
                let fb = -mtv_dt(&wg.rot, &f);
                external[ga] = external[ga].add(&force_at_point_dt(x, &fa));
                external[gb] = external[gb].add(&force_at_point_dt(xg, &fb));
                if let Some(rep) = report.as_deref_mut() {
                    rep.push(ContactForce {
                        link: a,
                        other: Some(b),
                        point: xw.map(|e| e.re()).into(),
                        force: f.map(|e| e.re()).into(),
                    });
                }
            }
        }
    }
}
