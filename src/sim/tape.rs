//! The adjoint tape of a rollout, computed stage by stage from the converged roots: the exact
//! Newton matrix `H` (factorised transposed), `M`, `∂r/∂qd`, `∂r/∂S` and the variables'
//! derivatives (docs/simulator.md §4). The forward pass never reads the tape, so its jobs can run
//! on a second thread while the forward pass goes on; results are identical either way.

use std::sync::{Mutex, mpsc};

use nalgebra::{DMatrix, Dyn, LU, Vector3};

use super::crba::mass_matrix;
use super::data::{Prepared, Workspace};
use super::dynamics::{EvalFlags, residual};
use super::integrator::StageTable;
use super::kinematics::variables;
use super::model::Model;
use super::newton::{StageJacobian, StageProblem, StateWorkspaces};
use super::partials::Derivatives;
use super::scalar::Dual;
use super::sweep::StageRoot;

/// One recorded stage of the tape.
pub(crate) struct StageTape<const K: usize> {
    pub table: StageTable,
    /// 0-based index of the control row used.
    pub control: usize,
    /// Point index produced.
    pub point: usize,
    pub lu_t: LU<f64, Dyn, Dyn>,
    pub mass: DMatrix<f64>,
    pub r_qd: DMatrix<f64>,
    /// `dr/dP`, `n` rows of `K` (zeros unless the dual design pass ran).
    pub r_p: Vec<[f64; K]>,
    /// The stage's root, for the reverse design sweep (`sim::sweep`), if kept.
    pub root: Option<StageRoot>,
}

/// Per-step derivatives of the variables, for the adjoint.
pub(crate) struct VariableTape<const K: usize> {
    /// `d var / d q`: `3 nvar × n` (row-major).
    pub dq: Vec<f64>,
    /// `d var / d P`: `3 nvar` rows of `K`.
    pub dp: Vec<[f64; K]>,
}

/// One converged stage whose tape entry is still to be computed.
pub(crate) struct TapeJob {
    /// Stage index in the rollout (tape order).
    pub index: usize,
    /// The stage's integrator table.
    pub table: StageTable,
    /// 1-based step, for messages.
    pub step: usize,
    /// 0-based control row.
    pub control: usize,
    /// Point index produced.
    pub point: usize,
    /// Whether the stage ends a step (its variables go on the tape).
    pub step_end: bool,
    /// History sums of the stage (see [`StageProblem`]).
    pub s1: Vec<f64>,
    /// History sums of the velocity formula.
    pub s2: Vec<f64>,
    /// `β h`.
    pub beta_h: f64,
    /// `c h²`.
    pub ch2: f64,
    /// Generalized motor forces of the step.
    pub tau_motor: Vec<f64>,
    /// The root.
    pub q: Vec<f64>,
    /// The stage's state partials, when the forward pass already evaluated them at the root
    /// (`NewtonPolicy::RootJacobian`); else the tape job computes them.
    pub partials: Option<RootPartials>,
}

/// A stage's state partials evaluated by the forward pass at its root.
pub(crate) struct RootPartials {
    /// `H` and `∂r/∂qd`.
    pub jac: StageJacobian,
    /// `d var / d q` of the `H` pass's kinematics (see [`variable_dq`]).
    pub var_dq: Vec<f64>,
}

/// A finished tape entry.
pub(crate) struct TapeEntry<const K: usize> {
    /// Stage index in the rollout.
    pub index: usize,
    /// The stage's derivatives.
    pub stage: StageTape<K>,
    /// The variables' derivatives, for stages that end a step.
    pub vars: Option<VariableTape<K>>,
}

/// What every tape job reads: the model and its prepared designs.
pub(crate) struct TapeContext<'a, const K: usize> {
    pub model: &'a Model,
    /// The design's values (constant in the state passes of `W` directions).
    pub prep_f: &'a Prepared<f64>,
    /// The design with its `K` tangents, if the dual design pass is to run.
    pub prep_k: Option<&'a Prepared<Dual<K>>>,
    /// How the state partials are computed.
    pub derivatives: Derivatives,
    /// Whether each stage keeps its root for the reverse design sweep.
    pub keep_roots: bool,
}

/// Scratch buffers of one tape worker.
pub(crate) struct TapeWorkspace<const W: usize, const K: usize> {
    f: Workspace<f64>,
    state: StateWorkspaces<W>,
    k: Workspace<Dual<K>>,
}

impl<const W: usize, const K: usize> Default for TapeWorkspace<W, K> {
    fn default() -> Self {
        Self {
            f: Workspace::default(),
            state: StateWorkspaces::default(),
            k: Workspace::default(),
        }
    }
}

/// Lifts `f64` values to dual constants.
pub(crate) fn constants<const K: usize>(v: &[f64]) -> Vec<Dual<K>> {
    v.iter().map(|&x| Dual::<K>::from(x)).collect()
}

/// Computes the variables' derivative tape from the last evaluation in `ws`, whose positions were
/// seeded in dual directions `0..n`; `design_vars` are the variables on the design tangents.
pub(crate) fn variable_tape<const W: usize, const K: usize>(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &Workspace<Dual<W>>,
    design_vars: Option<Vec<Vector3<Dual<K>>>>,
) -> VariableTape<K> {
    variable_tape_from(model.ndof, variable_dq(model, prep, ws), design_vars)
}

/// Computes `d var / d q` (`3 nvar × n`, row-major) from the last evaluation in `ws`, whose
/// positions were seeded in dual directions `0..n`.
pub(crate) fn variable_dq<const W: usize>(
    model: &Model,
    prep: &Prepared<f64>,
    ws: &Workspace<Dual<W>>,
) -> Vec<f64> {
    let n = model.ndof;
    let vars = variables(model, prep, ws);
    let mut dq = vec![0.0; 3 * vars.len() * n];
    for (k, v) in vars.iter().enumerate() {
        for c in 0..3 {
            let row = 3 * k + c;
            dq[row * n..(row + 1) * n].copy_from_slice(&v[c].eps[..n]);
        }
    }
    dq
}

/// The variables' tape from `d var / d q` and the variables on the design tangents.
fn variable_tape_from<const K: usize>(
    n: usize,
    dq: Vec<f64>,
    design_vars: Option<Vec<Vector3<Dual<K>>>>,
) -> VariableTape<K> {
    let dp = match design_vars {
        Some(dv) => dv
            .iter()
            .flat_map(|v| [v.x.eps, v.y.eps, v.z.eps])
            .collect(),
        None => vec![[0.0; K]; dq.len() / n.max(1)],
    };
    VariableTape { dq, dp }
}

/// Computes the design partials `∂r/∂S` (rows of `K`) of a stage at its root `(q, qd, acc)`, and
/// the variables on the design tangents when `with_vars`.
#[allow(clippy::too_many_arguments)]
fn design_partials<const K: usize>(
    model: &Model,
    prep: &Prepared<Dual<K>>,
    ws: &mut Workspace<Dual<K>>,
    q: &[f64],
    qd: &[f64],
    acc: &[f64],
    tau_motor: &[f64],
    with_vars: bool,
) -> (Vec<[f64; K]>, Option<Vec<Vector3<Dual<K>>>>) {
    let mut out = vec![Dual::<K>::from(0.0); q.len()];
    residual(
        model,
        prep,
        &constants(q),
        &constants(qd),
        &constants(acc),
        tau_motor,
        EvalFlags::ALL,
        ws,
        &mut out,
        None,
    );
    let vars = with_vars.then(|| variables(model, prep, ws));
    (out.iter().map(|o| o.eps).collect(), vars)
}

/// Computes the tape entry of one converged stage: `H` and `∂r/∂qd` in two passes of `W ≥ n`
/// directions, `M` in `f64`, `∂r/∂S` in a pass of `K` directions.
pub(crate) fn run_job<const W: usize, const K: usize>(
    ctx: &TapeContext<K>,
    mut job: TapeJob,
    ws: &mut TapeWorkspace<W, K>,
) -> TapeEntry<K> {
    let model = ctx.model;
    let n = model.ndof;
    let prob = StageProblem {
        s1: &job.s1,
        s2: &job.s2,
        beta_h: job.beta_h,
        ch2: job.ch2,
        tau_motor: &job.tau_motor,
        step: job.step,
        name: job.table.name,
    };
    // The state partials: from the forward pass if it evaluated them at the root, else here.
    let (jac, var_dq) = match job.partials.take() {
        Some(p) => (p.jac, p.var_dq),
        None => {
            let jac =
                prob.eval_partials::<W>(model, ctx.prep_f, &mut ws.state, &job.q, ctx.derivatives);
            let var_dq = if job.step_end {
                variable_dq(model, ctx.prep_f, &ws.state.w)
            } else {
                Vec::new()
            };
            (jac, var_dq)
        }
    };
    let lu_t = jac.h_mat.transpose().lu();
    let mass = mass_matrix(model, ctx.prep_f, &job.q, &mut ws.f);
    let root = (ctx.prep_k.is_some() || ctx.keep_roots).then(|| {
        let (qd, _) = prob.velocity_and_acceleration(&job.q);
        let acc: Vec<f64> = (0..n).map(|i| (job.q[i] - job.s1[i]) / job.ch2).collect();
        StageRoot {
            q: job.q.clone(),
            qd,
            acc,
            tau_motor: job.tau_motor.clone(),
        }
    });
    let (r_p, dvars) = match (ctx.prep_k, &root) {
        (Some(pk), Some(StageRoot { qd, acc, .. })) => design_partials(
            model,
            pk,
            &mut ws.k,
            &job.q,
            qd,
            acc,
            &job.tau_motor,
            job.step_end,
        ),
        _ => (vec![[0.0; K]; n], None),
    };
    let vars = job.step_end.then(|| variable_tape_from(n, var_dq, dvars));
    TapeEntry {
        index: job.index,
        stage: StageTape {
            table: job.table,
            control: job.control,
            point: job.point,
            lu_t,
            mass: DMatrix::from_row_slice(n, n, &mass),
            r_qd: jac.r_qd,
            r_p,
            root: root.filter(|_| ctx.keep_roots),
        },
        vars,
    }
}

/// Runs `forward`, which hands its converged stages to `submit`, and computes their tape entries:
/// when `parallel`, on a second thread of rayon's pool while `forward` runs on the first (which
/// joins in when `forward` is done), else inline. Returns `forward`'s result and the entries in
/// stage order.
///
/// The pool's threads persist between rollouts, so a rollout pays neither a thread spawn nor a
/// fresh stack; the calling thread waits while the pool works.
pub(crate) fn with_tape<const W: usize, const K: usize, R: Send>(
    ctx: &TapeContext<K>,
    parallel: bool,
    forward: impl FnOnce(&mut dyn FnMut(TapeJob)) -> R + Send,
) -> (R, Vec<TapeEntry<K>>) {
    let (out, mut entries) = if parallel {
        let (job_tx, job_rx) = mpsc::channel::<TapeJob>();
        let job_rx = Mutex::new(job_rx);
        let next = &|| {
            job_rx
                .lock()
                .map_err(|_| ())
                .and_then(|rx| rx.recv().map_err(|_| ()))
        };
        let done = Mutex::new(Vec::new());
        let out = rayon::scope(|scope| {
            scope.spawn(|_| {
                let mut ws = TapeWorkspace::default();
                let mut mine = Vec::new();
                while let Ok(job) = next() {
                    mine.push(run_job::<W, K>(ctx, job, &mut ws));
                }
                if let Ok(mut d) = done.lock() {
                    d.append(&mut mine);
                }
            });
            let out = forward(&mut |job| {
                // The receiver lives until both consumers are done: sending cannot fail.
                let _ = job_tx.send(job);
            });
            drop(job_tx);
            let mut ws = TapeWorkspace::default();
            let mut mine = Vec::new();
            while let Ok(job) = next() {
                mine.push(run_job::<W, K>(ctx, job, &mut ws));
            }
            if let Ok(mut d) = done.lock() {
                d.append(&mut mine);
            }
            out
        });
        // A panic in either consumer has propagated out of the scope above; the lock is sound.
        let entries = done.into_inner().unwrap_or_else(|e| e.into_inner());
        (out, entries)
    } else {
        let mut ws = TapeWorkspace::default();
        let mut entries = Vec::new();
        let out = forward(&mut |job| entries.push(run_job::<W, K>(ctx, job, &mut ws)));
        (out, entries)
    };
    entries.sort_by_key(|e| e.index);
    (out, entries)
}
