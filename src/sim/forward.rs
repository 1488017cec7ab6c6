//! The forward pass of a rollout: integrate the controls step by step, each step a list of
//! stages solved by Newton (with backward-Euler substeps when a solve fails), its end state and
//! contact forces recorded, and its converged stages handed to the tape.

use super::contact::ContactForce;
use super::data::{Prepared, Workspace};
use super::dynamics::{EvalFlags, residual};
use super::error::SimError;
use super::integrator::StageTable;
use super::kinematics::{kinematics, variables};
use super::model::{Integrator, Model, NewtonPolicy};
use super::newton::{NewtonMatrix, StageProblem, StateWorkspaces, solve};
use super::rollout::{RecordOptions, Rollout, RolloutStats, StepState};
use super::scalar::Dual;
use super::tape::{RootPartials, StageTape, TapeJob, VariableTape, variable_dq};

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
pub(super) struct Forward {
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
    pub(super) fn into_rollout<const K: usize>(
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
/// without gradients follow the same trajectory. Per step: its motor forces, its stages solved,
/// its end recorded, its stages submitted.
pub(super) fn forward_pass<const N: usize>(
    model: &Model,
    prep_f: &Prepared<f64>,
    (q0, qd0): (&[f64], &[f64]),
    controls: &[Vec<f64>],
    record: RecordOptions,
    submit: &mut dyn FnMut(TapeJob),
) -> Result<Forward, SimError> {
    let mut pass = ForwardPass::<N>::new(model, prep_f, q0, qd0, record);
    let (motor_bias, motor_b) = model.motor_map();
    for (t, u) in controls.iter().enumerate() {
        let tau_motor = model.motor_forces_with(&motor_bias, &motor_b, u);
        let (tables, jobs) = pass.solve_step(t, &tau_motor)?;
        pass.end_step(&tables, &tau_motor);
        pass.submit(jobs, submit);
    }
    Ok(Forward {
        states: pass.states,
        stats: pass.stats,
        contacts: pass.contacts,
        step_point: pass.step_point,
        npoints: pass.pq.len(),
        motor_b,
    })
}

/// The forward pass in progress: its workspaces, the Newton matrix carried from stage to stage,
/// every point's positions and velocities so far, and what it records.
struct ForwardPass<'a, const N: usize> {
    model: &'a Model,
    prep_f: &'a Prepared<f64>,
    record: RecordOptions,
    ws_f: Workspace<f64>,
    ws_n: Workspace<Dual<N>>,
    ws_root: StateWorkspaces<N>,
    chord: Option<NewtonMatrix>,
    /// Positions of every point (stage results), index 0 the initial state.
    pq: Vec<Vec<f64>>,
    /// Velocities of every point.
    pqd: Vec<Vec<f64>>,
    /// The point of each step's end.
    step_point: Vec<usize>,
    stats: RolloutStats,
    contacts: Vec<Vec<ContactForce>>,
    states: Vec<StepState>,
    /// Stages submitted so far.
    nstages: usize,
}

impl<'a, const N: usize> ForwardPass<'a, N> {
    /// The pass at the initial state `(q0, qd0)`.
    fn new(
        model: &'a Model,
        prep_f: &'a Prepared<f64>,
        q0: &[f64],
        qd0: &[f64],
        record: RecordOptions,
    ) -> Self {
        let mut ws_f = Workspace::default();
        let states = vec![StepState {
            q: q0.to_vec(),
            qd: qd0.to_vec(),
            variables: variable_values(model, prep_f, &mut ws_f, q0),
        }];
        Self {
            model,
            prep_f,
            record,
            ws_f,
            ws_n: Workspace::default(),
            ws_root: StateWorkspaces::<N>::default(),
            chord: None,
            pq: vec![q0.to_vec()],
            pqd: vec![qd0.to_vec()],
            step_point: vec![0usize],
            stats: RolloutStats::default(),
            contacts: if record.contacts {
                vec![Vec::new()]
            } else {
                Vec::new()
            },
            states,
            nstages: 0,
        }
    }

    /// Solves step `t` (0-based) with its integrator's stages; a failed solve redoes the step as
    /// 2, 4, then 8 backward-Euler substeps. Returns the stages used and their tape jobs.
    fn solve_step(
        &mut self,
        t: usize,
        tau_motor: &[f64],
    ) -> Result<(Vec<StageTable>, Vec<TapeJob>), SimError> {
        let mut tables: Vec<StageTable> = match self.model.options.integrator {
            Integrator::Bdf1 => vec![StageTable::bdf1(self.pq.len() - 1)],
            Integrator::Bdf2 if t == 0 => vec![StageTable::sdirk_a(0), StageTable::sdirk_1(0, 1)],
            Integrator::Bdf2 => vec![StageTable::bdf2(self.step_point[t], self.step_point[t - 1])],
        };
        let base_points = self.pq.len();
        let mut attempt = 0u32;
        loop {
            match self.solve_stages(t, &tables, tau_motor) {
                Ok(jobs) => return Ok((tables, jobs)),
                Err(e) => {
                    if attempt == 3 {
                        return Err(e);
                    }
                    attempt += 1;
                    self.pq.truncate(base_points);
                    self.pqd.truncate(base_points);
                    self.stats.fallback_substeps += 1;
                    let m = 1usize << attempt;
                    tables = (0..m)
                        .map(|k| StageTable::bdf1_substep(base_points - 1 + k, 1.0 / m as f64))
                        .collect();
                }
            }
        }
    }

    /// The predictor of a stage of step `t`: quadratic extrapolation through the last three step
    /// points once they exist (error O(h³)), else a velocity step.
    fn predictor(&self, t: usize, table: &StageTable, single_stage: bool) -> Vec<f64> {
        let (n, h) = (self.model.ndof, self.model.options.h);
        let (pq, pqd, step_point) = (&self.pq, &self.pqd, &self.step_point);
        let last = pq.len() - 1;
        if t >= 3 && single_stage {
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
        }
    }

    /// Solves the stages `tables` of step `t` in order, appending each root to the points;
    /// returns their tape jobs (none without a tape) or the first failure.
    fn solve_stages(
        &mut self,
        t: usize,
        tables: &[StageTable],
        tau_motor: &[f64],
    ) -> Result<Vec<TapeJob>, SimError> {
        let (model, h, step) = (self.model, self.model.options.h, t + 1);
        let mut jobs = Vec::new();
        for table in tables.iter().cloned() {
            let (s1, s2) = table.history(h, &self.pq, &self.pqd);
            let x0 = self.predictor(t, &table, tables.len() == 1);
            let prob = StageProblem {
                s1: &s1,
                s2: &s2,
                beta_h: table.beta * h * table.h_scale,
                ch2: table.c * (h * table.h_scale).powi(2),
                tau_motor,
                step,
                name: table.name,
            };
            let (ws_f, ws_n) = (&mut self.ws_f, &mut self.ws_n);
            let solved = solve::<N>(model, &prob, self.prep_f, ws_f, ws_n, &mut self.chord, x0)?;
            let stats = &mut self.stats;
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
                        self.prep_f,
                        &solved.q,
                        self.record,
                        (&mut self.ws_n, &mut self.ws_root),
                        &mut self.chord,
                    )
                }
            };
            let (beta_h, ch2) = (prob.beta_h, prob.ch2);
            if self.record.tape {
                jobs.push(TapeJob {
                    index: 0,
                    table,
                    step,
                    control: t,
                    point: self.pq.len(),
                    step_end: false,
                    s1,
                    s2,
                    beta_h,
                    ch2,
                    tau_motor: tau_motor.to_vec(),
                    q: solved.q.clone(),
                    partials,
                });
            }
            self.pq.push(solved.q);
            self.pqd.push(solved.qd);
        }
        Ok(jobs)
    }

    /// The step's end point: its state, variables and (optionally) contact forces.
    fn end_step(&mut self, tables: &[StageTable], tau_motor: &[f64]) {
        let (model, prep_f, n, h) = (
            self.model,
            self.prep_f,
            self.model.ndof,
            self.model.options.h,
        );
        let point = self.pq.len() - 1;
        let (q, qd) = (&self.pq[point], &self.pqd[point]);
        self.states.push(StepState {
            q: q.clone(),
            qd: qd.clone(),
            variables: variable_values(model, prep_f, &mut self.ws_f, q),
        });
        if self.record.contacts {
            let last = tables.last().expect("a step has stages");
            let (s1, _) = last.history(h, &self.pq[..point], &self.pqd[..point]);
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
                tau_motor,
                EvalFlags::ALL,
                &mut self.ws_f,
                &mut out,
                Some(&mut rep),
            );
            self.contacts.push(rep);
        }
        self.step_point.push(point);
    }

    /// Hands the step's stages to the tape, numbered in rollout order, the last marked as the
    /// step's end.
    fn submit(&mut self, jobs: Vec<TapeJob>, submit: &mut dyn FnMut(TapeJob)) {
        let count = jobs.len();
        for (k, mut job) in jobs.into_iter().enumerate() {
            job.index = self.nstages;
            job.step_end = k + 1 == count;
            self.nstages += 1;
            submit(job);
        }
    }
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
