//! The penalty contacts of [`crate::sim::contact`] and [`crate::sim::convex_contact`] reversed
//! (docs/simulator.md §4, "The reverse design sweep"): from the external-wrench adjoints to those
//! of the contact points, the contact scales, the group poses and twists and the object's
//! `group_from_body`. Activity and the convex feature are decided on values exactly as the
//! forward pass decides them; the force law and the signed distance, short functions of one
//! point's own inputs, are differentiated by a local dual number over those inputs (`Dual<8>`:
//! penetration, normal, relative velocity, scale; `Dual<3>`: the object-frame point), the rest by
//! the reverse lines of [`super::bar`].

use nalgebra::Vector3;

use super::bar::{
    TransformBar, apply_bar, apply_inverse_bar, at_point_bar, compose_bar, point_velocity_bar,
    rotate_bar, rotate_transposed_bar,
};
use super::prepared_bar::PreparedBar;
use super::workspace_bar::WorkspaceBar;
use crate::sim::contact::{
    contact_force, cuboid_face_max, cuboid_half, cuboid_pair_near, cuboid_penetration,
};
use crate::sim::data::{Prepared, Workspace};
use crate::sim::model::{ContactParams, Model};
use crate::sim::object_pair::PairValues;
use crate::sim::scalar::{Dual, seeded};
use crate::sim::spatial::{Force, Motion, Transform, mtv, mv};

/// Adds the adjoints of every active contact (ground, cuboid, convex) given the external-wrench
/// adjoints in `bar.external`.
pub(super) fn contacts_bar(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &Workspace<f64>,
    bar: &mut WorkspaceBar,
    adj: &mut PreparedBar,
) {
    ground_bar(model, prep, ws, bar, adj);
    cuboids_bar(model, prep, ws, bar, adj);
    convex_bar(model, prep, ws, bar, adj);
}

/// The force law's value and its partials in `(pen, n, rel, scale)` (dual directions 0, 1..4,
/// 4..7, 7), or `None` when inactive.
fn force_partials(
    pen: f64,
    n: &Vector3<f64>,
    rel: &Vector3<f64>,
    scale: Option<f64>,
    params: &ContactParams,
) -> Option<Vector3<Dual<8>>> {
    let pd: Dual<8> = seeded(pen, 0);
    let nd = Vector3::new(seeded(n[0], 1), seeded(n[1], 2), seeded(n[2], 3));
    let rd = Vector3::new(seeded(rel[0], 4), seeded(rel[1], 5), seeded(rel[2], 6));
    let (kn, kt) = match scale {
        Some(s) => {
            let sd: Dual<8> = seeded(s, 7);
            (Dual::from(params.kn) * sd, Dual::from(params.kt) * sd)
        }
        None => (Dual::from(params.kn), Dual::from(params.kt)),
    };
    contact_force(pd, &nd, &rd, kn, kt, params)
}

/// `Σ_c f̄_c ∂f_c/∂(direction k)` for each of the 8 directions.
fn pull_back(f: &Vector3<Dual<8>>, fbar: &Vector3<f64>) -> [f64; 8] {
    let mut out = [0.0; 8];
    for c in 0..3 {
        for (o, e) in out.iter_mut().zip(&f[c].eps) {
            *o += fbar[c] * e;
        }
    }
    out
}

/// Reverse of the ground contacts: per active point `x` of group `g`, `x_w = W x`,
/// `pen = −n·(x_w − o)`, `v_w = R (v + w × x)`, `f = law(pen, v_w)`, `f_ext += (x × Rᵀf, Rᵀf)`.
fn ground_bar(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &Workspace<f64>,
    bar: &mut WorkspaceBar,
    adj: &mut PreparedBar,
) {
    let Some(ground) = &model.ground else {
        return;
    };
    let (n, o) = (ground.normal, ground.origin);
    for gc in &model.ground_contacts {
        let i = gc.link;
        let g = prep.link_group[i];
        let w = &ws.world_from_group[g];
        let (c, r) = prep.bounds[i];
        if n.dot(&(w.apply(&c) - o)) > r {
            continue;
        }
        let vel = &ws.velocity[g];
        let e = bar.external[g];
        let n_group = mtv(&w.rot, &n);
        let h0 = n.dot(&(w.pos - o));
        let (mut wbar, mut vbar) = (TransformBar::zero(), Force::zero());
        for (j, x) in prep.group_contact_points[i].iter().enumerate() {
            if n_group.dot(x) + h0 >= 0.0 {
                continue;
            }
            let xw = w.apply(x);
            let pen = -n.dot(&(xw - o));
            let u = vel.point_velocity(x);
            let vw = mv(&w.rot, &u);
            let Some(f) = force_partials(pen, &n, &vw, None, &gc.params) else {
                continue;
            };
            let fv = f.map(|d| d.re);
            let fb = mtv(&w.rot, &fv);
            let (mut xbar, fbbar) = at_point_bar(x, &fb, &e);
            let fbar = rotate_transposed_bar(&w.rot, &fv, &fbbar, &mut wbar.rot);
            let d = pull_back(&f, &fbar);
            let vwbar = Vector3::new(d[4], d[5], d[6]);
            let ubar = rotate_bar(&w.rot, &u, &vwbar, &mut wbar.rot);
            xbar += point_velocity_bar(vel, x, &ubar, &mut vbar);
            xbar += apply_bar(w, x, &(-n * d[0]), &mut wbar);
            adj.group_contact_points[i][j] += xbar;
        }
        bar.world_from_group[g].add(&wbar);
        bar.velocity[g] = bar.velocity[g].add(&vbar);
    }
}

/// A pair's frames in values and the adjoints gathered over its points.
struct PairBar<'w> {
    pair: PairValues,
    wa: &'w Transform<f64>,
    wg: &'w Transform<f64>,
    wb: Transform<f64>,
    va: &'w Motion<f64>,
    vb: &'w Motion<f64>,
    /// Adjoints of `wa`, `wg`, `wb`, `G_b` and the twists `va`, `vb`.
    wa_bar: TransformBar,
    wg_bar: TransformBar,
    wb_bar: TransformBar,
    gb_bar: TransformBar,
    va_bar: Force<f64>,
    vb_bar: Force<f64>,
}

impl<'w> PairBar<'w> {
    /// The frames of `pair` (as `PairFrames::new` makes them) with zero adjoints.
    fn new(prep: &Prepared<f64>, ws: &'w Workspace<f64>, pair: PairValues) -> Self {
        let wa = &ws.world_from_group[pair.ga];
        let wg = &ws.world_from_group[pair.gb];
        let wb = if pair.object_is_root {
            *wg
        } else {
            wg.compose(&prep.group_from_body[pair.b])
        };
        Self {
            wa,
            wg,
            wb,
            va: &ws.velocity[pair.ga],
            vb: &ws.velocity[pair.gb],
            pair,
            wa_bar: TransformBar::zero(),
            wg_bar: TransformBar::zero(),
            wb_bar: TransformBar::zero(),
            gb_bar: TransformBar::zero(),
            va_bar: Force::zero(),
            vb_bar: Force::zero(),
        }
    }

    /// Reverse of `PairFrames::apply_point` and of the point's frames for point `j` of link `a`
    /// at `x` (group coordinates) with penetration and object-frame normal `dist` as dual
    /// functions of the object-frame point (directions 0..3).
    #[allow(clippy::too_many_arguments)]
    fn point(
        &mut self,
        prep: &Prepared<f64>,
        params: &ContactParams,
        j: usize,
        xw: &Vector3<f64>,
        xb: &Vector3<f64>,
        dist: (Dual<3>, Vector3<Dual<3>>),
        bar: &WorkspaceBar,
        adj: &mut PreparedBar,
    ) {
        let (a, b) = (self.pair.a, self.pair.b);
        let x = &prep.group_contact_points[a][j];
        let (pen, n_obj) = (dist.0.re, dist.1.map(|d| d.re));
        let n = mv(&self.wb.rot, &n_obj);
        let gb = &prep.group_from_body[b];
        let xg = if self.pair.object_is_root {
            *xb
        } else {
            gb.apply(xb)
        };
        let ua = self.va.point_velocity(x);
        let ub = self.vb.point_velocity(&xg);
        let rel = mv(&self.wa.rot, &ua) - mv(&self.wg.rot, &ub);
        let scale = prep.contact_scale[a];
        let Some(f) = force_partials(pen, &n, &rel, Some(scale), params) else {
            return;
        };
        let fv = f.map(|d| d.re);
        let fa = mtv(&self.wa.rot, &fv);
        let fb = -mtv(&self.wg.rot, &fv);
        let (mut xbar, fabar) = at_point_bar(x, &fa, &bar.external[self.pair.ga]);
        let (mut xgbar, fbbar) = at_point_bar(&xg, &fb, &bar.external[self.pair.gb]);
        // fa = R_aᵀ f, fb = R_gᵀ (−f).
        let mut fbar = rotate_transposed_bar(&self.wa.rot, &fv, &fabar, &mut self.wa_bar.rot);
        fbar -= rotate_transposed_bar(&self.wg.rot, &(-fv), &fbbar, &mut self.wg_bar.rot);
        let d = pull_back(&f, &fbar);
        let relbar = Vector3::new(d[4], d[5], d[6]);
        let uabar = rotate_bar(&self.wa.rot, &ua, &relbar, &mut self.wa_bar.rot);
        let ubbar = rotate_bar(&self.wg.rot, &ub, &(-relbar), &mut self.wg_bar.rot);
        xbar += point_velocity_bar(self.va, x, &uabar, &mut self.va_bar);
        xgbar += point_velocity_bar(self.vb, &xg, &ubbar, &mut self.vb_bar);
        let mut xbbar = if self.pair.object_is_root {
            xgbar
        } else {
            apply_bar(gb, xb, &xgbar, &mut self.gb_bar)
        };
        let nbar = Vector3::new(d[1], d[2], d[3]);
        let nobar = rotate_bar(&self.wb.rot, &n_obj, &nbar, &mut self.wb_bar.rot);
        // The penetration is −d of the distance functions' first output.
        for k in 0..3 {
            xbbar[k] +=
                d[0] * dist.0.eps[k] + (0..3).map(|c| nobar[c] * dist.1[c].eps[k]).sum::<f64>();
        }
        let xwbar = apply_inverse_bar(&self.wb, xw, &xbbar, &mut self.wb_bar);
        xbar += apply_bar(self.wa, x, &xwbar, &mut self.wa_bar);
        adj.group_contact_points[a][j] += xbar;
        adj.contact_scale[a] += d[7];
    }

    /// Folds the pair's adjoints into the groups' and `G_b`'s (`W_b = W_gb G_b`).
    fn finish(self, prep: &Prepared<f64>, bar: &mut WorkspaceBar, adj: &mut PreparedBar) {
        let (ga, gb) = (self.pair.ga, self.pair.gb);
        let mut wg_bar = self.wg_bar;
        let mut gb_bar = self.gb_bar;
        if self.pair.object_is_root {
            wg_bar.add(&self.wb_bar);
        } else {
            let g = &prep.group_from_body[self.pair.b];
            compose_bar(
                self.wg,
                g,
                &self.wb_bar,
                Some(&mut wg_bar),
                Some(&mut gb_bar),
            );
        }
        adj.group_from_body[self.pair.b].add(&gb_bar);
        bar.world_from_group[ga].add(&self.wa_bar);
        bar.world_from_group[gb].add(&wg_bar);
        bar.velocity[ga] = bar.velocity[ga].add(&self.va_bar);
        bar.velocity[gb] = bar.velocity[gb].add(&self.vb_bar);
    }
}

/// The object-frame point `xb` seeded in dual directions 0..3.
fn seeded_point(xb: &Vector3<f64>) -> Vector3<Dual<3>> {
    Vector3::new(seeded(xb[0], 0), seeded(xb[1], 1), seeded(xb[2], 2))
}

/// Reverse of the cuboid contacts (culls, log-sum-exp distance, force law) of `apply_contacts`.
fn cuboids_bar(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &Workspace<f64>,
    bar: &mut WorkspaceBar,
    adj: &mut PreparedBar,
) {
    for cc in &model.cuboid_contacts {
        let pair = PairValues::new(prep, &ws.world_from_group_re, cc.point_link, cc.box_link);
        let half = cuboid_half(model, &pair);
        if !cuboid_pair_near(prep, &pair, &half) {
            continue;
        }
        let tau = 0.1 * half.min();
        let box_from_a = pair.object_from_a_re();
        let mut pb = PairBar::new(prep, ws, pair);
        for (j, x_re) in prep.group_contact_points_re[pb.pair.a].iter().enumerate() {
            let Some(m) = cuboid_face_max(&box_from_a.apply(x_re), &half) else {
                continue;
            };
            let xw = pb.wa.apply(&prep.group_contact_points[pb.pair.a][j]);
            let xb = pb.wb.apply_inverse(&xw);
            let (pen, n_box) = cuboid_penetration(&seeded_point(&xb), &half, m, tau);
            if pen.re <= 0.0 {
                continue;
            }
            pb.point(prep, &cc.params, j, &xw, &xb, (pen, n_box), bar, adj);
        }
        pb.finish(prep, bar, adj);
    }
}

/// Reverse of the convex-hull contacts of `apply_convex_contacts`.
fn convex_bar(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &Workspace<f64>,
    bar: &mut WorkspaceBar,
    adj: &mut PreparedBar,
) {
    for cc in &model.convex_contacts {
        let Some(hull) = model.links[cc.hull_link].convex.as_deref() else {
            continue;
        };
        let pair = PairValues::new(prep, &ws.world_from_group_re, cc.point_link, cc.hull_link);
        let r = prep.bounds[pair.a].1;
        if hull.aabb_distance(&pair.bound_centre_in_object(prep)) > r {
            continue;
        }
        let hull_from_a = pair.object_from_a_re();
        let mut pb = PairBar::new(prep, ws, pair);
        for (j, x_re) in prep.group_contact_points_re[pb.pair.a].iter().enumerate() {
            let xb_re = hull_from_a.apply(x_re);
            if hull.aabb_distance(&xb_re) > 0.0 {
                continue;
            }
            let Some((feature, m)) = hull.feature(&xb_re) else {
                continue;
            };
            let xw = pb.wa.apply(&prep.group_contact_points[pb.pair.a][j]);
            let xb = pb.wb.apply_inverse(&xw);
            let Some((d, n_hull)) = hull.signed_distance(&seeded_point(&xb), feature, m) else {
                continue;
            };
            pb.point(prep, &cc.params, j, &xw, &xb, (-d, n_hull), bar, adj);
        }
        pb.finish(prep, bar, adj);
    }
}
