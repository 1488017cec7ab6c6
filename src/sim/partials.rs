//! Analytical state partials of the residual in `f64` (docs/simulator.md §4, "Analytical
//! partials"): `∂r/∂qd` by one directional-derivative sweep per dof through the same RNEA
//! recursion as [`super::dynamics`], on the `f64` kinematics of the root.
//!
//! For dof `k` (group `g_k`), the twists' derivatives `δV_g` are non-zero on the subtree of
//! `g_k` only: `δV_g = Ad(X_g⁻¹) δV_p + S_g e_k`. The accelerations follow
//! `δa_g = Ad(X_g⁻¹) δa_p + δc_g + δV_g × S_g qd_g + V_g × δ(S_g qd_g)` (`δc_g`: the joint bias's
//! derivative, from a local `Dual<3>` over the joint's own velocities), the wrenches
//! `δf_g = I δa_g + δV_g ×* I V_g + V_g ×* I δV_g - δf_ext,g`, and the backward pass maps them to
//! `∂r/∂qd_k` exactly as the residual maps `f_g` to `r`. Each active contact point's force is
//! linearised in its relative velocity by a local `Dual<3>` over the same contact law (the same
//! branch: activity and friction series are decided on values), then mapped with the point's
//! velocity derivative. Joint damping adds its diagonal.

use nalgebra::{DMatrix, Matrix3, Vector3};

use super::contact::{ActivePoint, contact_force};
use super::data::{Prepared, Workspace, fit};
use super::joint::JointKind;
use super::model::Model;
use super::scalar::{Dual, Real, seeded};
use super::spatial::{Force, Motion, Transform, mtv, mv};

/// How the tape and the Newton solver compute the residual's state partials.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Derivatives {
    /// Analytical recursions in `f64` (`velocity_partials` for `∂r/∂qd`); the `Dual<8>` pass
    /// for `H`. Exact (1e-10 relative), but measured no cheaper yet (docs/simulator.md §5).
    Analytic,
    /// Forward-mode dual numbers throughout (the reference, and the default while it is the
    /// cheaper: docs/simulator.md §5).
    #[default]
    Dual,
}

/// Scratch of the analytical sweeps, reused between stages.
#[derive(Clone, Debug, Default)]
pub(crate) struct PartialsWorkspace {
    /// Per group: `I V_g`.
    iv: Vec<Force<f64>>,
    /// Per group and local dof: the joint bias's derivative in that dof's velocity.
    dbias: Vec<[Motion<f64>; 3]>,
    /// Per group: whether the direction moves it (its twist derivative is non-zero).
    moved: Vec<bool>,
    /// Per group: the twist's derivative.
    dv: Vec<Motion<f64>>,
    /// Per group: the acceleration's derivative.
    da: Vec<Motion<f64>>,
    /// Per group: the wrench's derivative.
    df: Vec<Force<f64>>,
    /// Per active contact point: `∂f/∂rel` (world force on the point body).
    contact_jac: Vec<Matrix3<f64>>,
}

/// Computes `∂f/∂rel` of one active contact point by a local `Dual<3>` over its relative
/// velocity, on the same branch of the law as its value.
fn force_velocity_jacobian(p: &ActivePoint) -> Matrix3<f64> {
    let rel = Vector3::new(seeded(p.rel.x, 0), seeded(p.rel.y, 1), seeded(p.rel.z, 2));
    let kn = Dual::<3>::constant(p.kn);
    let kt = Dual::<3>::constant(p.kt);
    match contact_force(p.pen, &p.n, &rel, kn, kt, &p.params) {
        Some(f) => Matrix3::from_fn(|i, j| f[i].eps[j]),
        None => Matrix3::zeros(),
    }
}

/// Computes the joint bias's derivatives `∂c_g/∂qd_{g,k}` (group coordinates) of every group by a
/// local `Dual<3>` over the joint's velocities; zero for joints whose bias does not depend on `qd`.
fn bias_partials(
    model: &Model,
    prep: &Prepared<f64>,
    q: &[f64],
    qd: &[f64],
    ws: &mut PartialsWorkspace,
) {
    let ng = prep.ngroups();
    fit(&mut ws.dbias, ng, || [Motion::zero(); 3]);
    for g in 0..ng {
        let link = &model.links[prep.group_root[g]];
        ws.dbias[g] = [Motion::zero(); 3];
        if !matches!(link.joint, JointKind::Free2d | JointKind::SphericalExp) {
            continue;
        }
        let (o, nd) = (link.dof_offset, link.ndof());
        let qdd: Vec<Dual<3>> = (0..nd).map(|k| seeded(qd[o + k], k)).collect();
        let jm = link.joint.motion::<f64, Dual<3>>(&q[o..o + nd], &qdd);
        let jb = &prep.joint_from_body[prep.group_root[g]];
        for k in 0..nd {
            let m = Motion {
                w: jm.bias.w.map(|e| e.eps[k]),
                v: jm.bias.v.map(|e| e.eps[k]),
            };
            ws.dbias[g][k] = m.to_child(jb);
        }
    }
}

/// Propagates the twist, acceleration and inertial-wrench derivatives of the direction `e_d`
/// (dof `d`, local index `j` of group `gk`) down the subtree of `gk`; other groups get zero.
fn forward_sweep(
    prep: &Prepared<f64>,
    ws: &Workspace<f64>,
    pw: &mut PartialsWorkspace,
    gk: usize,
    j: usize,
) {
    let ng = prep.ngroups();
    for g in 0..ng {
        pw.moved[g] = false;
        pw.df[g] = Force::zero();
    }
    for g in gk..ng {
        let x = &ws.parent_from_group[g];
        let (mut dv, mut da) = match prep.group_parent[g] {
            Some(p) if pw.moved[p] => (pw.dv[p].to_child(x), pw.da[p].to_child(x)),
            _ if g == gk => (Motion::zero(), Motion::zero()),
            _ => continue,
        };
        pw.moved[g] = true;
        let v = &ws.velocity[g];
        if g == gk {
            let s = &ws.subspace[g][j];
            dv = dv.add(s);
            da = da.add(&pw.dbias[g][j]).add(&v.cross_motion(s));
        }
        da = da.add(&dv.cross_motion(&ws.joint_velocity[g]));
        let idv = prep.inertia_times(g, &dv);
        let ida = prep.inertia_times(g, &da);
        let a = dv.cross_force(&pw.iv[g]);
        let b = v.cross_force(&idv);
        pw.df[g] = ida.add(&a).add(&b);
        pw.dv[g] = dv;
        pw.da[g] = da;
    }
}

/// Subtracts the contact wrenches' derivatives of the current direction from `pw.df`.
fn contact_sweep(ws: &Workspace<f64>, active: &[ActivePoint], pw: &mut PartialsWorkspace) {
    for (p, jac) in active.iter().zip(&pw.contact_jac) {
        let ma = pw.moved[p.ga];
        let mb = p.gb.is_some_and(|b| pw.moved[b]);
        if !ma && !mb {
            continue;
        }
        let ra = &ws.world_from_group[p.ga].rot;
        let mut drel = if ma {
            mv(ra, &pw.dv[p.ga].point_velocity(&p.xa))
        } else {
            Vector3::zeros()
        };
        if let Some(b) = p.gb.filter(|_| mb) {
            drel -= mv(&ws.world_from_group[b].rot, &pw.dv[b].point_velocity(&p.xb));
        }
        let dfw = jac * drel;
        let fa = Force::at_point(&p.xa, &mtv(ra, &dfw));
        pw.df[p.ga] = sub_force(&pw.df[p.ga], &fa);
        if let Some(b) = p.gb {
            let fb = Force::at_point(&p.xb, &mtv(&ws.world_from_group[b].rot, &dfw));
            pw.df[b] = pw.df[b].add(&fb);
        }
    }
}

/// Computes `a - b`.
fn sub_force(a: &Force<f64>, b: &Force<f64>) -> Force<f64> {
    Force {
        n: a.n - b.n,
        f: a.f - b.f,
    }
}

/// Maps the wrench derivatives to the column `∂r/∂qd_d` by the residual's backward pass
/// (joint damping on the diagonal); consumes `pw.df`.
fn backward_sweep(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &Workspace<f64>,
    pw: &mut PartialsWorkspace,
    d: usize,
    col: &mut [f64],
) {
    for g in (0..prep.ngroups()).rev() {
        let link = &model.links[prep.group_root[g]];
        let o = link.dof_offset;
        let f = pw.df[g];
        for k in 0..link.ndof() {
            col[o + k] = ws.subspace[g][k].dot_force(&f);
            if o + k == d {
                col[o + k] += link.damping;
            }
        }
        if let Some(p) = prep.group_parent[g] {
            pw.df[p] = pw.df[p].add(&f.to_parent(&ws.parent_from_group[g]));
        }
    }
}

/// Copies the values of the kinematics and the recorded active points of the last evaluation
/// in `src` (any scalars) into `dst`, which the sweeps then read as an `f64` evaluation's.
pub(crate) fn values_into<T: Real, P: Real>(src: &mut Workspace<T, P>, dst: &mut Workspace<f64>) {
    let motion = |m: &Motion<T>| Motion {
        w: m.w.map(|e| e.re()),
        v: m.v.map(|e| e.re()),
    };
    let column = |m: &Motion<P>| Motion {
        w: m.w.map(|e| e.re()),
        v: m.v.map(|e| e.re()),
    };
    dst.world_from_group.clear();
    dst.world_from_group
        .extend(src.world_from_group.iter().map(Transform::re));
    dst.parent_from_group.clear();
    dst.parent_from_group
        .extend(src.parent_from_group.iter().map(Transform::re));
    dst.velocity.clear();
    dst.velocity.extend(src.velocity.iter().map(motion));
    dst.joint_velocity.clear();
    dst.joint_velocity
        .extend(src.joint_velocity.iter().map(motion));
    dst.subspace.clear();
    dst.subspace.extend(
        src.subspace
            .iter()
            .map(|s| [column(&s[0]), column(&s[1]), column(&s[2])]),
    );
    std::mem::swap(&mut dst.active, &mut src.active);
}

/// Computes `∂r/∂qd` (`n × n`) at the state whose `f64` residual (all force groups, active
/// contact points recorded: `ws.active` set) was the last evaluation in `ws`.
pub(crate) fn velocity_partials(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &Workspace<f64>,
    q: &[f64],
    qd: &[f64],
    pw: &mut PartialsWorkspace,
) -> DMatrix<f64> {
    let n = model.ndof;
    let ng = prep.ngroups();
    fit(&mut pw.iv, ng, Force::zero);
    fit(&mut pw.moved, ng, || false);
    fit(&mut pw.dv, ng, Motion::zero);
    fit(&mut pw.da, ng, Motion::zero);
    fit(&mut pw.df, ng, Force::zero);
    for g in 0..ng {
        pw.iv[g] = prep.inertia_times(g, &ws.velocity[g]);
    }
    bias_partials(model, prep, q, qd, pw);
    let active: &[ActivePoint] = ws.active.as_deref().unwrap_or(&[]);
    pw.contact_jac.clear();
    pw.contact_jac
        .extend(active.iter().map(force_velocity_jacobian));
    let mut out = DMatrix::zeros(n, n);
    let mut col = vec![0.0; n];
    for gk in 0..ng {
        let link = &model.links[prep.group_root[gk]];
        if link.ndof() == 0 {
            continue;
        }
        for j in 0..link.ndof() {
            let d = link.dof_offset + j;
            forward_sweep(prep, ws, pw, gk, j);
            contact_sweep(ws, active, pw);
            backward_sweep(model, prep, ws, pw, d, &mut col);
            out.column_mut(d).copy_from_slice(&col);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::sim::convex::ConvexHull;
    use crate::sim::model::ConvexContact;
    use crate::sim::newton::{StageJacobian, StageProblem, StateWorkspaces};
    use crate::sim::testbeds::{finger_chain, flip_box};
    use crate::sim::tests::models::every_joint_chain;
    use crate::sim::{Integrator, RecordOptions, simulate};

    /// The largest entry difference of `a` and `b` relative to `b`'s largest entry.
    fn rel_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
        let scale = b.amax();
        assert!(scale > 0.0, "a zero reference matrix");
        (a - b).amax() / scale
    }

    /// The stage partials at the state `(x, qd, acc)` (a stage whose history sums give them),
    /// analytical and dual.
    fn partials_both(model: &Model, x: &[f64], qd: &[f64], acc: &[f64]) -> [StageJacobian; 2] {
        let (beta_h, ch2) = (2e-3, 1.2e-5);
        let s2: Vec<f64> = (0..x.len()).map(|i| x[i] - beta_h * qd[i]).collect();
        let s1: Vec<f64> = (0..x.len()).map(|i| x[i] - ch2 * acc[i]).collect();
        let tau = vec![0.3; x.len()];
        let prob = StageProblem {
            s1: &s1,
            s2: &s2,
            beta_h,
            ch2,
            tau_motor: &tau,
            step: 1,
            name: "test",
        };
        let prep = Prepared::new(model, &model.params);
        let mut ws = StateWorkspaces::<16>::default();
        [Derivatives::Analytic, Derivatives::Dual]
            .map(|d| prob.eval_partials(model, &prep, &mut ws, x, d))
    }

    /// A deterministic pseudo-random state of `n` dofs.
    fn state(n: usize, seed: f64, amp: f64) -> Vec<f64> {
        (0..n)
            .map(|i| amp * ((i as f64 + 1.0) * 1.7 * seed + 0.3).sin())
            .collect()
    }

    /// Counts the active contact points of `model` at `(q, qd)` and those on the onset's
    /// quadratic branch.
    fn active_counts(model: &Model, q: &[f64], qd: &[f64]) -> (usize, usize) {
        let prep = Prepared::new(model, &model.params);
        let mut ws = Workspace::<f64> {
            active: Some(Vec::new()),
            ..Default::default()
        };
        let mut out = vec![0.0; q.len()];
        let zero = vec![0.0; q.len()];
        crate::sim::dynamics::residual(
            model,
            &prep,
            q,
            qd,
            &zero,
            &zero,
            crate::sim::dynamics::EvalFlags::ALL,
            &mut ws,
            &mut out,
            None,
        );
        let act = ws.active.unwrap_or_default();
        let quad = act.iter().filter(|p| p.pen < p.params.onset).count();
        (act.len(), quad)
    }

    #[test]
    fn velocity_partials_equal_the_dual_pass_on_the_every_joint_chain() {
        let model = every_joint_chain().unwrap();
        let n = model.ndof;
        let (mut quad, mut deep) = (0, 0);
        for (k, vamp) in [(1.0, 0.8), (2.3, 3.0), (3.7, 0.0), (4.7, 1e-6)] {
            let q = state(n, k, 0.3);
            let qd = state(n, k + 0.5, vamp);
            let acc = state(n, k + 0.9, 2.0);
            let (a, qa) = active_counts(&model, &q, &qd);
            eprintln!("state {k}: {a} active, {qa} on the onset's quadratic branch");
            assert!(a > 0, "no active contact at state {k}");
            quad += qa;
            deep += a - qa;
            let [an, du] = partials_both(&model, &q, &qd, &acc);
            let e = rel_diff(&an.r_qd, &du.r_qd);
            eprintln!("state {k}: ∂r/∂qd differs by {e:.1e} relative");
            assert!(e < 1e-10, "state {k}: ∂r/∂qd differs by {e:e} relative");
            assert_eq!(an.h_mat, du.h_mat);
        }
        assert!(quad > 0 && deep > 0, "both onset branches: {quad} {deep}");
    }

    #[test]
    fn velocity_partials_equal_the_dual_pass_on_the_finger_chain() {
        let model = finger_chain(12, 0.5, 1e5, 1.0, Integrator::Bdf2).unwrap();
        let n = model.ndof;
        for k in [0.4, 1.3] {
            let q = state(n, k, 1.2);
            let qd = state(n, k + 0.2, 2.0);
            let acc = state(n, k + 0.7, 5.0);
            let (a, _) = active_counts(&model, &q, &qd);
            eprintln!("finger state {k}: {a} active");
            assert!(a > 0);
            let [an, du] = partials_both(&model, &q, &qd, &acc);
            let e = rel_diff(&an.r_qd, &du.r_qd);
            eprintln!("finger state {k}: ∂r/∂qd differs by {e:.1e} relative");
            assert!(e < 1e-10, "∂r/∂qd differs by {e:e} relative");
        }
    }

    /// The Flip Box testbed with its box's contacts on the convex path, on a 12-sided prism
    /// rounded by 0.2 (points meet its faces, side edges and vertices).
    fn flip_box_rounded_prism() -> Model {
        let mut pts = Vec::new();
        for k in 0..12 {
            let t = std::f64::consts::TAU * (k as f64 + 0.5) / 12.0;
            for y in [-2.0, 2.0] {
                pts.push([1.8 * t.cos(), y, 1.8 * t.sin()]);
            }
        }
        let hull = ConvexHull::from_points(&pts).unwrap().with_radius(0.2);
        let mut m = flip_box(18.5, 0.0, [4.0; 3], 0.25).unwrap();
        let boxl = m.link_index("box").unwrap();
        m.links[boxl].convex = Some(Arc::new(hull));
        m.convex_contacts = m
            .cuboid_contacts
            .drain(..)
            .map(|c| ConvexContact {
                point_link: c.point_link,
                hull_link: c.box_link,
                params: c.params,
            })
            .collect();
        m.set_contact_onset(0.02);
        m
    }

    /// Controls that bend the finger down and sweep it towards the box.
    fn sweep(steps: usize) -> Vec<Vec<f64>> {
        (0..steps)
            .map(|t| {
                let mut u = state(7, 0.37 * t as f64 + 1.0, 0.1);
                u[0] += 0.3;
                u
            })
            .collect()
    }

    /// Runs `model` with the tape both ways and checks every stage's `∂r/∂qd` (1e-10 relative
    /// to its largest entry) and the gradients of a loss on the final state (1e-9 relative).
    fn check_rollout(model: &Model, steps: usize) -> usize {
        let n = model.ndof;
        let controls = sweep(steps);
        let run = |derivatives| {
            let opts = RecordOptions {
                tape: true,
                contacts: true,
                tape_worker: false,
                derivatives,
                ..RecordOptions::default()
            };
            simulate(model, &vec![0.0; n], &vec![0.0; n], &controls, opts).unwrap()
        };
        let (a, d) = (run(Derivatives::Analytic), run(Derivatives::Dual));
        let mut worst: f64 = 0.0;
        for (k, (sa, sd)) in a.stages.iter().zip(&d.stages).enumerate() {
            let e = rel_diff(&sa.r_qd, &sd.r_qd);
            assert!(e < 1e-10, "stage {k}: ∂r/∂qd differs by {e:e} relative");
            worst = worst.max(e);
        }
        eprintln!(
            "{} stages: ∂r/∂qd differs by at most {worst:.1e} relative",
            a.stages.len()
        );
        let touches: usize = a
            .contacts
            .iter()
            .map(|c| c.iter().filter(|f| f.other.is_some()).count())
            .sum();
        let mut partials = crate::sim::LossPartials {
            dq: vec![vec![0.0; n]; steps + 1],
            dqd: vec![vec![0.0; n]; steps + 1],
            ..Default::default()
        };
        partials.dq[steps] = state(n, 0.9, 1.0);
        partials.dqd[steps] = state(n, 1.9, 1.0);
        let (ga, gd) = (
            a.backward(&partials).unwrap(),
            d.backward(&partials).unwrap(),
        );
        let flat = |g: &crate::sim::Gradients<1>| -> Vec<f64> {
            g.du.iter()
                .flatten()
                .chain(&g.dq0)
                .chain(&g.dqd0)
                .copied()
                .collect()
        };
        let (fa, fd) = (flat(&ga), flat(&gd));
        let scale = fd.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let err = fa
            .iter()
            .zip(&fd)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        eprintln!("gradients differ by {:.1e} relative", err / scale);
        assert!(
            err <= 1e-9 * scale,
            "gradients differ by {err:e} of {scale:e}"
        );
        touches
    }

    #[test]
    fn tape_partials_and_gradients_agree_on_flip_box_rollouts() {
        let touches = check_rollout(&flip_box(19.5, 0.0, [4.0, 4.0, 9.0], 0.25).unwrap(), 60);
        assert!(touches > 20, "the finger must push the box ({touches})");
        let touches = check_rollout(&flip_box_rounded_prism(), 50);
        assert!(touches > 20, "the finger must push the hull ({touches})");
    }
}
