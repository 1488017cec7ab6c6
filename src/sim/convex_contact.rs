//! Penalty contact of link point sets against convex hulls (docs/simulator.md §3, "Convex
//! objects"): the same force law and pair frames as the cuboid path (`sim/object_pair.rs`),
//! with the signed distance and normal of the hull feature that [`ConvexHull::feature`] picks for
//! each point.
//!
//! Which points are active and which feature decides each one are chosen on values; the
//! distance of that feature is then evaluated in the state scalar, so dual numbers give exact
//! derivatives inside a feature region.

use super::contact::ContactForce;
use super::convex::ConvexHull;
use super::data::{Prepared, Workspace};
use super::mixed::apply_td;
use super::model::Model;
use super::object_pair::{PairFrames, PairValues};
use super::scalar::{Mixed, Real};
use super::spatial::mv;

/// Adds the wrench of every active point-vs-hull contact to `ws.external` (group coordinates:
/// each wrench goes to the group of the link holding the point, resp. the hull); optionally
/// reports them.
pub(super) fn apply_convex_contacts<D: Real, P: Real + Mixed<D>, T: Real + Mixed<D> + Mixed<P>>(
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
        active,
        ..
    } = ws;
    for cc in &model.convex_contacts {
        let Some(hull) = model.links[cc.hull_link].convex.as_deref() else {
            continue;
        };
        let hull: &ConvexHull = hull;
        let pair = PairValues::new(prep, world_from_group_re, cc.point_link, cc.hull_link);
        // Cull the pair by the point link's bounding sphere against the hull's bounding box.
        let r = prep.bounds[pair.a].1;
        if hull.aabb_distance(&pair.bound_centre_in_object(prep)) > r {
            continue;
        }
        let frames = PairFrames::new(prep, &pair, world_from_group, velocity, &cc.params);
        let hull_from_a = pair.object_from_a_re();
        for (j, x_re) in prep.group_contact_points_re[pair.a].iter().enumerate() {
            let xb_re = hull_from_a.apply(x_re);
            if hull.aabb_distance(&xb_re) > 0.0 {
                continue;
            }
            let Some((feature, m)) = hull.feature(&xb_re) else {
                continue;
            };
            let x = &prep.group_contact_points[pair.a][j];
            let xw = apply_td(frames.wa, x);
            let xb = frames.wb.apply_inverse(&xw);
            let Some((d, n_hull)) = hull.signed_distance(&xb, feature, m) else {
                continue;
            };
            let n = mv(&frames.wb.rot, &n_hull);
            frames.apply_point(
                prep,
                &pair,
                &cc.params,
                (x, &xw, &xb),
                -d,
                &n,
                external,
                active,
                &mut report,
            );
        }
    }
}
