//! Forward simulation: integrate a control sequence, record states and variables, and keep the
//! tape (per stage: `LU(H^T)`, `M`, `dr/dqd`, `dr/dP`) the adjoint pass needs.

use super::contact::ContactForce;
use super::data::{Prepared, Workspace};
use super::error::{SimError, check_finite, check_finite_named};
use super::forward::forward_pass;
use super::kinematics::{kinematics, variables, world_link_poses};
use super::model::Model;
use super::params::SimParams;
use super::partials::Derivatives;
use super::scalar::{Dual, seeded};
use super::spatial::Transform;
use super::tape::{
    StageTape, TapeContext, TapeJob, VariableTape, constants, variable_tape, with_tape,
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
        forward_pass::<N>(model, &prep_f, (q0, qd0), controls, record, submit)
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
