//! Forward simulation: integrate a control sequence, record states and variables, and keep the
//! tape (per stage: `LU(H^T)`, `M`, `dr/dqd`, `dr/dP`) the adjoint pass needs.

use super::contact::ContactForce;
use super::data::{Prepared, Workspace};
use super::dynamics::{EvalFlags, residual};
use super::error::{SimError, check_finite, check_finite_named};
use super::integrator::StageTable;
use super::kinematics::{kinematics, variables, world_link_poses};
use super::model::{Integrator, Model, NewtonPolicy};
use super::newton::{NewtonMatrix, StageProblem, StateWorkspaces, solve};
use super::params::SimParams;
use super::partials::Derivatives;
use super::scalar::{Dual, seeded};
use super::spatial::Transform;
use super::tape::{
    RootPartials, StageTape, TapeContext, TapeJob, VariableTape, constants, variable_dq,
    variable_tape, with_tape,
};

/// The state after one step.
#[derive(Clone, Debug, PartialEq)]
pub struct StepState {
    /// Positions.
    pub q: Vec<f64>,
    /// Velocities.
    pub qd: Vec<f64>,
    /// World positions of the model's variables.
    pub variables: Vec<[f64; 3]>,
}

/// Statistics of a rollout.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RolloutStats {
    /// Newton iterations over all stages.
    pub newton_iterations: usize,
    /// Largest iteration count of one stage.
    pub max_newton_iterations: usize,
    /// Stages solved.
    pub stages: usize,
    /// Exact Jacobian evaluations inside the Newton solves (the adjoint tape's are not counted).
    pub newton_jacobians: usize,
    /// Steps redone as backward-Euler substeps after a failed Newton solve.
    pub fallback_substeps: usize,
    /// Exact Jacobians at stage roots for the next stage's chord (`NewtonPolicy::RootJacobian`;
    /// on a taped rollout these are the tape's own `H` passes).
    pub root_jacobians: usize,
}

/// A finished rollout: states `0..=T` and (when recorded) the tape for [`Rollout::backward`].
pub struct Rollout<const K: usize> {
    /// States at steps `0..=T` (index 0 = the initial state).
    pub states: Vec<StepState>,
    /// Newton statistics.
    pub stats: RolloutStats,
    /// Active contact forces at the end of every step (when requested).
    pub contacts: Vec<Vec<ContactForce>>,
    pub(crate) h: f64,
    pub(crate) ndof: usize,
    pub(crate) nu: usize,
    pub(crate) nvar: usize,
    pub(crate) controls: Vec<Vec<f64>>,
    pub(crate) stages: Vec<StageTape<K>>,
    pub(crate) step_point: Vec<usize>,
    pub(crate) var_tape: Vec<VariableTape<K>>,
    pub(crate) motor_b: Vec<f64>,
    pub(crate) npoints: usize,
    pub(crate) has_tape: bool,
    /// The design sweep's data (a taped [`DesignDerivatives::Sweep`] rollout with a design).
    pub(crate) sweep: Option<Box<SweepData<K>>>,
}

/// What a rollout records.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecordOptions {
    /// Keep the tape for gradients.
    pub tape: bool,
    /// Record active contact forces at the end of every step.
    pub contacts: bool,
    /// Compute the tape on a second thread while the forward pass runs (default `true`; the
    /// results are identical, set `false` when the caller already keeps every core busy).
    pub tape_worker: bool,
    /// How the tape's state partials are computed (docs/simulator.md §4; default: the dual passes,
    /// measured cheaper than the analytical `∂r/∂qd` so far, §5).
    pub derivatives: Derivatives,
    /// How the backward pass gets `dL/dP` (default [`DesignDerivatives::Sweep`]).
    pub design_derivatives: DesignDerivatives,
}

impl Default for RecordOptions {
    fn default() -> Self {
        Self {
            tape: false,
            contacts: false,
            tape_worker: true,
            derivatives: Derivatives::default(),
            design_derivatives: DesignDerivatives::Sweep,
        }
    }
}

/// How a rollout's design gradient `dL/dP` is computed (docs/simulator.md §4; both are exact
/// and agree to round-off).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DesignDerivatives {
    /// The reverse design sweep: in the backward pass, `λᵀ ∂r/∂Prep` per stage by hand-written
    /// reverse-mode differentiation of the `f64` residual, contracted once per rollout with the
    /// design tangents of the prepared values (`sim::sweep`).
    #[default]
    Sweep,
    /// The reference: the tape evaluates the residual once more per stage on `Dual<K>` design
    /// tangents and stores `∂r/∂P` (`n × K`).
    Dual,
}

/// What the backward pass of a [`DesignDerivatives::Sweep`] rollout needs: the model, its
/// prepared design in values and with its `K` tangents.
pub(crate) struct SweepData<const K: usize> {
    /// The model simulated.
    pub model: Model,
    /// The prepared design (values).
    pub prep_f: Prepared<f64>,
    /// The prepared design with its `K` tangents.
    pub prep_k: Prepared<Dual<K>>,
}

/// Simulates `controls.len()` steps from `(q0, qd0)` with the model's own design; no design
/// gradient (use [`simulate_with_params`] for that).
pub fn simulate(
    model: &Model,
    q0: &[f64],
    qd0: &[f64],
    controls: &[Vec<f64>],
    record: RecordOptions,
) -> Result<Rollout<1>, SimError> {
    simulate_dispatch::<1>(model, q0, qd0, controls, None, record)
}

/// Simulates with the design `design` (values and `K` tangent directions) and keeps the tape,
/// so that [`Rollout::backward`] returns `dL/dP` along those directions.
pub fn simulate_with_params<const K: usize>(
    model: &Model,
    design: &SimParams<Dual<K>>,
    q0: &[f64],
    qd0: &[f64],
    controls: &[Vec<f64>],
    record: RecordOptions,
) -> Result<Rollout<K>, SimError> {
    simulate_dispatch::<K>(model, q0, qd0, controls, Some(design), record)
}

/// Chooses the dual width `N ≥ n`, for Newton Jacobians and for the tape's position and velocity
/// partials (two passes, the velocity one on `f64` positions; the design pass has its own `K`).
/// Wide duals cost more than proportionally (measured: 28 directions ≈ 2.3 × the time of 16), so
/// the tape uses narrow passes rather than one of `2n + K` directions.
fn simulate_dispatch<const K: usize>(
    model: &Model,
    q0: &[f64],
    qd0: &[f64],
    controls: &[Vec<f64>],
    design: Option<&SimParams<Dual<K>>>,
    record: RecordOptions,
) -> Result<Rollout<K>, SimError> {
    match model.ndof {
        0..=4 => simulate_impl::<4, K>(model, q0, qd0, controls, design, record),
        5..=8 => simulate_impl::<8, K>(model, q0, qd0, controls, design, record),
        9..=16 => simulate_impl::<16, K>(model, q0, qd0, controls, design, record),
        _ => Err(SimError::TooManyDofs(model.ndof)),
    }
}

/// Validates the inputs of a rollout.
fn validate_inputs(
    model: &Model,
    q0: &[f64],
    qd0: &[f64],
    controls: &[Vec<f64>],
) -> Result<(), SimError> {
    let n = model.ndof;
    for (what, v) in [("q0", q0), ("qd0", qd0)] {
        if v.len() != n {
            return Err(SimError::WrongLength {
                what: what.into(),
                got: v.len(),
                expected: n,
            });
        }
        check_finite(what, v)?;
    }
    for (t, u) in controls.iter().enumerate() {
        if u.len() != model.nu {
            return Err(SimError::WrongLength {
                what: format!("controls of step {}", t + 1),
                got: u.len(),
                expected: model.nu,
            });
        }
        check_finite_named(|| format!("controls of step {}", t + 1), u)?;
    }
    Ok(())
}

/// Computes the variables at `q` in `f64` (no derivatives).
fn variable_values(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &mut Workspace<f64>,
    q: &[f64],
) -> Vec<[f64; 3]> {
    let zero = vec![0.0; q.len()];
    kinematics(model, prep, q, &zero, ws);
    variables(model, prep, ws)
        .iter()
        .map(|v| [v.x, v.y, v.z])
        .collect()
}

/// What the forward pass produces besides the tape.
struct Forward {
    states: Vec<StepState>,
    stats: RolloutStats,
    contacts: Vec<Vec<ContactForce>>,
    step_point: Vec<usize>,
    npoints: usize,
    /// The input map `B` (row-major `n × nu`) the steps' motor forces were computed with.
    motor_b: Vec<f64>,
}

impl Forward {
    /// Assembles the rollout from this forward pass and its tape (empty: no tape).
    fn into_rollout<const K: usize>(
        self,
        model: &Model,
        controls: &[Vec<f64>],
        stages: Vec<StageTape<K>>,
        var_tape: Vec<VariableTape<K>>,
    ) -> Rollout<K> {
        Rollout {
            has_tape: !var_tape.is_empty(),
            states: self.states,
            stats: self.stats,
            contacts: self.contacts,
            h: model.options.h,
            ndof: model.ndof,
            nu: model.nu,
            nvar: model.variables.len(),
            controls: controls.to_vec(),
            stages,
            step_point: self.step_point,
            var_tape,
            motor_b: self.motor_b,
            npoints: self.npoints,
            sweep: None,
        }
    }
}

/// The forward pass: integrates the controls, handing every converged stage to `submit` once
/// its step is complete (a failed step is redone as 2, 4, then 8 backward-Euler substeps, and
/// only the stages finally used are submitted). Independent of the tape, so rollouts with and
/// without gradients follow the same trajectory.
#[allow(clippy::too_many_arguments)]
fn forward_pass<const N: usize>(
    model: &Model,
    prep_f: &Prepared<f64>,
    q0: &[f64],
    qd0: &[f64],
    controls: &[Vec<f64>],
    record: RecordOptions,
    submit: &mut dyn FnMut(TapeJob),
) -> Result<Forward, SimError> {
    let n = model.ndof;
    let h = model.options.h;
    let mut ws_f = Workspace::default();
    let mut ws_n = Workspace::default();
    let mut ws_root = StateWorkspaces::<N>::default();
    let mut chord: Option<NewtonMatrix> = None;
    let mut pq: Vec<Vec<f64>> = vec![q0.to_vec()];
    let mut pqd: Vec<Vec<f64>> = vec![qd0.to_vec()];
    let mut step_point = vec![0usize];
    let mut stats = RolloutStats::default();
    let mut contacts = Vec::new();
    let mut states = vec![StepState {
        q: q0.to_vec(),
        qd: qd0.to_vec(),
        variables: variable_values(model, prep_f, &mut ws_f, q0),
    }];
    if record.contacts {
        contacts.push(Vec::new());
    }
    let mut nstages = 0usize;
    let (motor_bias, motor_b) = model.motor_map();
    for (t, u) in controls.iter().enumerate() {
        let step = t + 1;
        let tau_motor = model.motor_forces_with(&motor_bias, &motor_b, u);
        let mut tables: Vec<StageTable> = match model.options.integrator {
            Integrator::Bdf1 => vec![StageTable::bdf1(pq.len() - 1)],
            Integrator::Bdf2 if t == 0 => vec![StageTable::sdirk_a(0), StageTable::sdirk_1(0, 1)],
            Integrator::Bdf2 => vec![StageTable::bdf2(step_point[t], step_point[t - 1])],
        };
        let base_points = pq.len();
        let mut attempt = 0u32;
        let jobs = loop {
            let mut failure = None;
            let mut jobs = Vec::new();
            let tables_len = tables.len();
            for table in tables.iter().cloned() {
                let (s1, s2) = table.history(h, &pq, &pqd);
                let last = pq.len() - 1;
                // Predictor: quadratic extrapolation through the last three step points once they
                // exist (error O(h³)), else a velocity step.
                let x0: Vec<f64> = if t >= 3 && tables_len == 1 {
                    let (a, b, c) = (
                        &pq[step_point[t]],
                        &pq[step_point[t - 1]],
                        &pq[step_point[t - 2]],
                    );
                    (0..n).map(|i| 3.0 * a[i] - 3.0 * b[i] + c[i]).collect()
                } else {
                    (0..n)
                        .map(|i| pq[last][i] + table.step(h) * pqd[last][i])
                        .collect()
                };
                let prob = StageProblem {
                    s1: &s1,
                    s2: &s2,
                    beta_h: table.beta * h * table.h_scale,
                    ch2: table.c * (h * table.h_scale).powi(2),
                    tau_motor: &tau_motor,
                    step,
                    name: table.name,
                };
                let solved =
                    match solve::<N>(model, &prob, prep_f, &mut ws_f, &mut ws_n, &mut chord, x0) {
                        Ok(s) => s,
                        Err(e) => {
                            failure = Some(e);
                            break;
                        }
                    };
                stats.newton_iterations += solved.iterations;
                stats.max_newton_iterations = stats.max_newton_iterations.max(solved.iterations);
                stats.stages += 1;
                stats.newton_jacobians += solved.jacobians;
                let partials = match model.options.newton.policy {
                    NewtonPolicy::Carried => None,
                    NewtonPolicy::RootJacobian => {
                        stats.root_jacobians += 1;
                        root_jacobian::<N>(
                            model,
                            &prob,
                            prep_f,
                            &solved.q,
                            record,
                            (&mut ws_n, &mut ws_root),
                            &mut chord,
                        )
                    }
                };
                let (beta_h, ch2) = (prob.beta_h, prob.ch2);
                if record.tape {
                    jobs.push(TapeJob {
                        index: 0,
                        table,
                        step,
                        control: t,
                        point: pq.len(),
                        step_end: false,
                        s1,
                        s2,
                        beta_h,
                        ch2,
                        tau_motor: tau_motor.clone(),
                        q: solved.q.clone(),
                        partials,
                    });
                }
                pq.push(solved.q);
                pqd.push(solved.qd);
            }
            match failure {
                None => break jobs,
                Some(e) => {
                    if attempt == 3 {
                        return Err(e);
                    }
                    attempt += 1;
                    pq.truncate(base_points);
                    pqd.truncate(base_points);
                    stats.fallback_substeps += 1;
                    let m = 1usize << attempt;
                    tables = (0..m)
                        .map(|k| StageTable::bdf1_substep(base_points - 1 + k, 1.0 / m as f64))
                        .collect();
                }
            }
        };
        // The step's end point: its state, variables and (optionally) contact forces.
        let point = pq.len() - 1;
        let (q, qd) = (&pq[point], &pqd[point]);
        states.push(StepState {
            q: q.clone(),
            qd: qd.clone(),
            variables: variable_values(model, prep_f, &mut ws_f, q),
        });
        if record.contacts {
            let last = tables.last().expect("a step has stages");
            let (s1, _) = last.history(h, &pq[..point], &pqd[..point]);
            let ch2 = last.c * (h * last.h_scale).powi(2);
            let acc: Vec<f64> = (0..n).map(|i| (q[i] - s1[i]) / ch2).collect();
            let mut rep = Vec::new();
            let mut out = vec![0.0; n];
            residual(
                model,
                prep_f,
                q,
                qd,
                &acc,
                &tau_motor,
                EvalFlags::ALL,
                &mut ws_f,
                &mut out,
                Some(&mut rep),
            );
            contacts.push(rep);
        }
        step_point.push(point);
        let count = jobs.len();
        for (k, mut job) in jobs.into_iter().enumerate() {
            job.index = nstages;
            job.step_end = k + 1 == count;
            nstages += 1;
            submit(job);
        }
    }
    Ok(Forward {
        states,
        stats,
        contacts,
        step_point,
        npoints: pq.len(),
        motor_b,
    })
}

/// `NewtonPolicy::RootJacobian`: evaluates the exact Jacobian `H` at a stage's root `q` and makes
/// it the next stage's chord matrix (`None` if singular: the next stage then starts from an
/// exact Jacobian at its predictor). On a taped rollout this is the tape's own `H` pass, with
/// `∂r/∂qd` and the variables' derivatives, returned for the stage's tape job; without a tape
/// only `H` is evaluated, by the same arithmetic, so both follow the same trajectory.
fn root_jacobian<const N: usize>(
    model: &Model,
    prob: &StageProblem,
    prep_f: &Prepared<f64>,
    q: &[f64],
    record: RecordOptions,
    (ws_n, ws_root): (&mut Workspace<Dual<N>>, &mut StateWorkspaces<N>),
    chord: &mut Option<NewtonMatrix>,
) -> Option<RootPartials> {
    let (h_mat, partials) = if record.tape {
        let jac = prob.eval_partials::<N>(model, prep_f, ws_root, q, record.derivatives);
        let var_dq = variable_dq(model, prep_f, &ws_root.w);
        (jac.h_mat.clone(), Some(RootPartials { jac, var_dq }))
    } else {
        let (_, h_mat, _) = prob.eval_dual::<N>(model, prep_f, ws_n, q);
        (h_mat, None)
    };
    *chord = NewtonMatrix::new(h_mat, prob.beta_h, prob.ch2);
    partials
}

/// The rollout proper, with `N` dual directions for Newton Jacobians and the tape's state passes.
fn simulate_impl<const N: usize, const K: usize>(
    model: &Model,
    q0: &[f64],
    qd0: &[f64],
    controls: &[Vec<f64>],
    design: Option<&SimParams<Dual<K>>>,
    record: RecordOptions,
) -> Result<Rollout<K>, SimError> {
    validate_inputs(model, q0, qd0, controls)?;
    let n = model.ndof;
    let design_f = match design {
        Some(d) => {
            let v = d.values();
            model.validate_params(&v)?;
            v
        }
        None => model.params.clone(),
    };
    let prep_f = Prepared::new(model, &design_f);
    let forward = |submit: &mut dyn FnMut(TapeJob)| {
        forward_pass::<N>(model, &prep_f, q0, qd0, controls, record, submit)
    };
    if !record.tape {
        let fwd = forward(&mut |_| {})?;
        return Ok(fwd.into_rollout(model, controls, Vec::new(), Vec::new()));
    }
    // The tape's scalars: positions (or velocities) seeded in directions 0..n of `N`; the
    // design tangents in `K`.
    let prep_k: Option<Prepared<Dual<K>>> = design.map(|d| Prepared::new(model, d));
    let dual_design = record.design_derivatives == DesignDerivatives::Dual;
    let ctx = TapeContext {
        model,
        prep_f: &prep_f,
        prep_k: prep_k.as_ref().filter(|_| dual_design),
        keep_roots: prep_k.is_some() && !dual_design,
        derivatives: record.derivatives,
    };
    // Variables' derivatives at the initial state.
    let mut ws_n = Workspace::default();
    let q0d: Vec<Dual<N>> = (0..n).map(|i| seeded(q0[i], i)).collect();
    kinematics(model, &prep_f, &q0d, &constants(qd0), &mut ws_n);
    let dvars0 = ctx.prep_k.map(|pk| {
        let mut ws_k = Workspace::default();
        kinematics(model, pk, &constants(q0), &constants(qd0), &mut ws_k);
        variables(model, pk, &ws_k)
    });
    let mut var_tape = vec![variable_tape::<N, K>(model, &prep_f, &ws_n, dvars0)];
    let parallel = record.tape_worker
        && controls.len() >= 8
        && std::thread::available_parallelism().is_ok_and(|c| c.get() > 1);
    let (fwd, entries) = with_tape::<N, K, _>(&ctx, parallel, forward);
    let fwd = fwd?;
    let mut stages = Vec::with_capacity(entries.len());
    for e in entries {
        if let Some(v) = e.vars {
            var_tape.push(v);
        }
        stages.push(e.stage);
    }
    let mut rollout = fwd.into_rollout(model, controls, stages, var_tape);
    if !dual_design {
        rollout.sweep = prep_k.map(|prep_k| {
            Box::new(SweepData {
                model: model.clone(),
                prep_f,
                prep_k,
            })
        });
    }
    Ok(rollout)
}

impl<const K: usize> Rollout<K> {
    /// The number of steps simulated.
    pub fn steps(&self) -> usize {
        self.states.len() - 1
    }

    /// The world pose of every link's body frame at each state (states `0..=T`), for drawing:
    /// [`world_link_poses`] of the states' positions.
    pub fn link_poses(&self, model: &Model) -> Vec<Vec<Transform<f64>>> {
        world_link_poses(model, self.states.iter().map(|s| s.q.as_slice()))
    }
}
