//! The settings of a Task2Morph training run (docs/scenarios.md §9) and of the start protection its
//! co-design runs use.

use serde::{Deserialize, Serialize};

use super::error::TrainError;
use crate::task::Scenario;

/// How the network learns from a task.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UpdateMode {
    /// The paper's rule: co-design from P_pred = net(T); at every L-BFGS-B iteration one SGD step on
    /// `α MSE(net(T), P_iterate) + (1 − α) MSE(net(batch), batch.P)`; the final P enters the
    /// buffer when the task term is under the admission threshold.
    Regress,
    /// Descend the control-optimal loss J(P) = min_C L(C, P; T) directly: a controls-only run
    /// from P = net(T), then one SGD step along `(∂P/∂θ)ᵀ dJ/dP / J` (the envelope theorem gives
    /// dJ/dP = ∂L/∂P at the optimal controls; dividing by J descends log J, so every task counts
    /// alike whatever its loss scale).
    Envelope,
    /// Both per task: the regression co-design, then the envelope step.
    Both,
}

impl UpdateMode {
    /// CLI name.
    pub fn name(self) -> &'static str {
        match self {
            UpdateMode::Regress => "regress",
            UpdateMode::Envelope => "envelope",
            UpdateMode::Both => "both",
        }
    }
}

impl std::str::FromStr for UpdateMode {
    type Err = TrainError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "regress" => Ok(UpdateMode::Regress),
            "envelope" => Ok(UpdateMode::Envelope),
            "both" => Ok(UpdateMode::Both),
            _ => Err(TrainError::Invalid(format!(
                "unknown update mode {s:?} (known: regress, envelope, both)"
            ))),
        }
    }
}

/// The L-BFGS-B iteration cap of a training task's co-design, every scenario (the runs of
/// `design` and `experiment` use [`crate::task::default_max_iter`]: 500 for Finger Reach). A
/// training run only makes regression targets; on 50 Finger Reach validation tasks a mapping
/// trained at 500 iterations beat DiffHand-F on 62–64% against 80% at 100 (docs/decisions.md,
/// "Training").
pub(crate) const TRAIN_MAX_ITER: usize = 100;

/// Which training results enter the experience buffer (docs/scenarios.md §6, §9).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AdmissionRule {
    /// The scenario's own test ([`Scenario::admission`]): its task term under its threshold.
    #[default]
    Scenario,
    /// Every result.
    All,
    /// The scenario's task term under this threshold.
    Threshold(f64),
    /// The final loss at most this fraction of the task's first-episode loss (admits results
    /// in every scenario, whatever its loss scale).
    Relative(f64),
}

impl std::str::FromStr for AdmissionRule {
    type Err = TrainError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "scenario" => Ok(AdmissionRule::Scenario),
            "all" => Ok(AdmissionRule::All),
            _ => {
                let bad = || {
                    TrainError::Invalid(format!(
                        "--admission {s:?}: want `scenario`, `all`, a threshold number or \
                         `relative:F` (final loss <= F x first-episode loss)"
                    ))
                };
                match s.strip_prefix("relative:") {
                    Some(f) => f
                        .trim()
                        .parse::<f64>()
                        .map(AdmissionRule::Relative)
                        .map_err(|_| bad()),
                    None => s
                        .parse::<f64>()
                        .map(AdmissionRule::Threshold)
                        .map_err(|_| bad()),
                }
            }
        }
    }
}

/// The `--schedule` name of two starts both at P_start.
pub const TWO_STARTS: &str = "two-starts";
/// The `--schedule` name of two starts with the joint one from P = 1 (docs/mapping.md, "The cross
/// schedule").
pub const CROSS: &str = "cross";

/// The `--schedule` name of a run of two starts: [`CROSS`] when its joint start begins from
/// P = 1, else [`TWO_STARTS`].
pub fn two_start_schedule(joint_from_one: bool) -> &'static str {
    if joint_from_one { CROSS } else { TWO_STARTS }
}

/// How a co-design run from a prediction P_pred protects its head start (measured choice: see
/// docs/decisions.md, "The start protection").
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartProtection {
    /// Controls-only L-BFGS-B iterations at P_start before the joint phase.
    pub control_phase_iters: usize,
    /// The optimiser sees `morph_scale · P`.
    pub morph_scale: f64,
    /// Joint-phase iterations at `morph_scale` before P moves unscaled (`None`: scaled
    /// throughout; absent in files written before the option existed).
    #[serde(default)]
    pub protected_iters: Option<usize>,
    /// Beside the joint run, a controls-only start at P_start with the same budget; the lower final
    /// loss is kept (false in files written before the option existed).
    #[serde(default)]
    pub two_starts: bool,
    /// With `two_starts`, the joint start begins from P = 1 instead of P_start, the controls-only
    /// start staying at P_start: the `cross` schedule (false in files written before it existed).
    #[serde(default)]
    pub joint_from_one: bool,
}

impl StartProtection {
    /// The defaults of a `task2morph` run in `scenario`: `two-starts`, or `cross` where its
    /// registry line says so ([`crate::task::Scenario::cross_schedule`]).
    pub fn for_scenario(scenario: crate::task::Scenario) -> Self {
        Self {
            joint_from_one: scenario.cross_schedule(),
            ..Self::default()
        }
    }

    /// The schedule's name as `--schedule` spells it (`cross`, `two-starts`, `protected`,
    /// `plain`), with the protection's settings where they are not that name's defaults.
    pub fn describe(&self) -> String {
        let name = match self.two_starts {
            true => two_start_schedule(self.joint_from_one),
            false if *self == Self::none() => return "plain".into(),
            false => "protected",
        };
        let d = Self::default();
        let mut out = name.to_string();
        if (
            self.control_phase_iters,
            self.morph_scale,
            self.protected_iters,
        ) != (d.control_phase_iters, d.morph_scale, d.protected_iters)
        {
            let iters = self
                .protected_iters
                .map_or("none".to_string(), |k| k.to_string());
            out += &format!(
                " (control phase {}, morph scale {}, protected iterations {iters})",
                self.control_phase_iters, self.morph_scale
            );
        }
        out
    }

    /// No protection: P moves freely from the first iteration (training runs, which must
    /// explore the morphology to find regression targets).
    pub fn none() -> Self {
        Self {
            control_phase_iters: 0,
            morph_scale: 1.0,
            protected_iters: None,
            two_starts: false,
            joint_from_one: false,
        }
    }

    /// A schedule by name: `plain` (the paper's: the joint run from P_pred, unprotected),
    /// `protected` (one joint start with the default protection), `two-starts` (the protected
    /// joint start and a controls-only start at P_pred, the lower kept) or `cross` (the
    /// controls-only start at P_pred and the protected joint start from P = 1, the lower kept).
    pub fn from_schedule(name: &str) -> Result<Self, TrainError> {
        let two_starts = |joint_from_one| Self {
            two_starts: true,
            joint_from_one,
            ..Self::default()
        };
        match name.trim().to_ascii_lowercase().as_str() {
            "plain" => Ok(Self::none()),
            "protected" => Ok(Self {
                two_starts: false,
                joint_from_one: false,
                ..Self::default()
            }),
            TWO_STARTS => Ok(two_starts(false)),
            CROSS => Ok(two_starts(true)),
            _ => Err(TrainError::Invalid(format!(
                "--schedule {name:?}: want plain, protected, two-starts or cross"
            ))),
        }
    }
}

impl Default for StartProtection {
    // the defaults of a task2morph co-design run.
    fn default() -> Self {
        Self {
            control_phase_iters: crate::task::TASK2MORPH_CONTROL_PHASE,
            morph_scale: crate::task::TASK2MORPH_MORPH_SCALE,
            protected_iters: crate::task::TASK2MORPH_PROTECTED_ITERS,
            two_starts: crate::task::TASK2MORPH_TWO_STARTS,
            joint_from_one: false,
        }
    }
}

/// The scale recipe (docs/mapping.md): tasks co-designed `round` at a time from the current
/// ensemble on both cores, several starts per task (the best final P is the target), every
/// admitted result kept (replay over all), and an offline refit of the ensemble with a held-out
/// split and early stopping after every round.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScaleOptions {
    /// Ensemble members.
    pub members: usize,
    /// Tasks co-designed at once from the same network (a round).
    pub round: usize,
    /// Co-design starts per task: even starts from the prediction, odd ones from P = 1, each with
    /// its own control start; the lowest final loss gives the target.
    pub starts: usize,
    /// Epoch cap of the warm refit after each round but the last.
    pub round_epochs: usize,
    /// The fit settings (the last round's refit starts from fresh weights with these).
    pub fit: crate::net::FitOptions,
}

impl Default for ScaleOptions {
    // the scale recipe's settings (validation numbers in docs/mapping.md).
    fn default() -> Self {
        Self {
            members: 5,
            round: 50,
            starts: 2,
            round_epochs: 60,
            fit: crate::net::FitOptions::default(),
        }
    }
}

/// The objective recipe (docs/mapping.md, "The objective recipe"; issue 31): the network, warm
/// started from the bundled ensemble, is trained on the outcome it is judged by, the final loss
/// of the controls-only run at its prediction (`task2morph-f`). Per task: that run, a step of
/// length `trust` in the pre-sigmoid space against its envelope gradient dL/dP, the run at the
/// stepped P, and (with `with_p1`) the run at P = 1, all from the task's control start; the
/// lowest of the judged candidates is the task's target. After every round the ensemble is
/// refitted warm on every target so far.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveOptions {
    /// Ensemble members (the warm start's members; more are drawn fresh).
    pub members: usize,
    /// Tasks judged at once from the same network (a round).
    pub round: usize,
    /// The step's length in the pre-sigmoid space z of `P = lo + (hi − lo) σ(z)` (a trust
    /// region around the prediction: 0 judges the prediction and P = 1 alone).
    pub trust: f64,
    /// Whether P = 1 is a candidate (the outcome `diffhand-f` reaches on the task).
    pub with_p1: bool,
    /// Epoch cap of the warm refit after each round but the last.
    pub round_epochs: usize,
    /// The fit settings (the last round's refit, warm, runs to these).
    pub fit: crate::net::FitOptions,
    /// Control starts each candidate is judged from: its loss is the mean of its controls-only
    /// runs' final losses, the envelope gradient the mean of theirs (1: the task's control start
    /// alone; docs/mapping.md, "Targets judged over several control starts").
    #[serde(default = "one_start", skip_serializing_if = "is_one_start")]
    pub judge_starts: usize,
    /// Passes over the training tasks: each pass after the first judges every task again from
    /// the refitted network, and a task's target is the best it has had in any pass (a descent
    /// on the objective; docs/mapping.md, "Several passes"). 1: each task judged once.
    #[serde(default = "one_start", skip_serializing_if = "is_one_start")]
    pub passes: usize,
}

// the default of `judge_starts` and `passes` (files written before they were settings judged
// each task once, from one start).
fn one_start() -> usize {
    1
}

// whether `judge_starts` or `passes` is the default (then not written, so older readers read the
// file).
fn is_one_start(k: &usize) -> bool {
    *k == 1
}

impl Default for ObjectiveOptions {
    // first settings, to be chosen on validation (docs/mapping.md, "The objective recipe").
    fn default() -> Self {
        Self {
            members: 5,
            round: 25,
            trust: 0.5,
            with_p1: true,
            round_epochs: 60,
            fit: crate::net::FitOptions::default(),
            judge_starts: 1,
            passes: 1,
        }
    }
}

/// Settings of a training run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainOptions {
    /// The scenario.
    pub scenario: String,
    /// Number of training tasks.
    pub tasks: usize,
    /// The seed of task sampling, control starts, weight init and minibatches.
    pub seed: u64,
    /// Hidden layer sizes.
    pub hidden: Vec<usize>,
    /// SGD learning rate of the regression steps.
    pub lr: f64,
    /// SGD weight decay.
    pub weight_decay: f64,
    /// Warm-up: the first `warmup` tasks start their co-design at P = 1.
    pub warmup: usize,
    /// Weight of the current task's iterate in the regression loss (the rest is the replay batch).
    pub alpha: f64,
    /// Replay minibatch size.
    pub batch: usize,
    /// Experience buffer capacity.
    pub capacity: usize,
    /// The update rule.
    pub update: UpdateMode,
    /// SGD learning rate of the envelope steps (on d log J / dθ).
    pub envelope_lr: f64,
    /// L-BFGS-B iteration cap of each task's run.
    pub max_iter: usize,
    /// The start protection of the training's co-design runs from a prediction (none by
    /// default: training explores the morphology; the `task2morph` method protects its start).
    pub start: StartProtection,
    /// Which results enter the experience buffer.
    #[serde(default)]
    pub admission: AdmissionRule,
    /// After the last task, this many epochs of minibatch SGD over the experience buffer
    /// (0, the default: none, the paper's online rule alone; docs/decisions.md, "Training", has the
    /// measurements that kept it off).
    #[serde(default)]
    pub consolidate_epochs: usize,
    /// The scale recipe's settings (`None`: the paper's Algorithm 1, online SGD on a FIFO
    /// buffer; absent in files written before the recipe existed).
    #[serde(default)]
    pub scale: Option<ScaleOptions>,
    /// The objective recipe's settings (`None` for the other recipes; absent in files written
    /// before the recipe existed).
    #[serde(default)]
    pub objective: Option<ObjectiveOptions>,
    /// The objective recipe's warm start, a model file (`None`: the scenario's bundled model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warm_start: Option<std::path::PathBuf>,
}

impl TrainOptions {
    /// The defaults for `scenario`: the paper's recipe ([`TrainOptions::paper`]) (chosen by
    /// measurement; docs/mapping.md).
    pub fn new(scenario: Scenario) -> Self {
        Self::paper(scenario)
    }

    /// The tasks a run judges in all: `tasks` times the objective recipe's passes (`tasks` for
    /// the other recipes).
    pub fn judged_tasks(&self) -> usize {
        self.tasks * self.objective.map_or(1, |ob| ob.passes)
    }

    /// A recipe by name: `paper`, `scale` or `objective`.
    pub fn recipe(scenario: Scenario, name: &str) -> Result<Self, TrainError> {
        match name.trim().to_ascii_lowercase().as_str() {
            "paper" => Ok(Self::paper(scenario)),
            "scale" => Ok(Self::scale(scenario)),
            "objective" => Ok(Self::objective(scenario)),
            _ => Err(TrainError::Invalid(format!(
                "--recipe {name:?}: want paper, scale or objective"
            ))),
        }
    }

    /// The recipe's name: `paper`, `scale` or `objective`.
    pub fn recipe_name(&self) -> &'static str {
        if self.scale.is_some() {
            "scale"
        } else if self.objective.is_some() {
            "objective"
        } else {
            "paper"
        }
    }

    /// The objective recipe (docs/mapping.md, "The objective recipe"): 150 tasks in rounds of
    /// 25 on both cores, each judged by controls-only runs of the scenario's design budget (the
    /// protocol of Fig. 5), the bundled ensemble as the warm start.
    pub fn objective(scenario: Scenario) -> Self {
        Self {
            capacity: 150,
            max_iter: scenario.max_iter(),
            admission: AdmissionRule::All,
            objective: Some(ObjectiveOptions::default()),
            ..Self::paper(scenario)
        }
    }

    /// The scale recipe (docs/mapping.md): 1000 tasks in rounds of 50 on both cores, two starts
    /// per task, every result under half its first-episode loss admitted, a 5-network ensemble
    /// refitted offline after every round.
    pub fn scale(scenario: Scenario) -> Self {
        Self {
            tasks: 1000,
            capacity: 1000,
            admission: AdmissionRule::Relative(0.5),
            scale: Some(ScaleOptions::default()),
            ..Self::paper(scenario)
        }
    }

    /// The paper's Algorithm 1 with the project's measured settings (docs/decisions.md): 150
    /// tasks, online SGD per L-BFGS-B iteration, a FIFO buffer of 100.
    pub fn paper(scenario: Scenario) -> Self {
        Self {
            scenario: scenario.name().into(),
            tasks: 150,
            seed: 1,
            hidden: crate::net::DEFAULT_HIDDEN.to_vec(),
            lr: 0.05,
            weight_decay: 5e-4,
            warmup: 0,
            alpha: 0.3,
            batch: 10,
            capacity: 100,
            update: UpdateMode::Regress,
            envelope_lr: 0.05,
            max_iter: TRAIN_MAX_ITER,
            start: StartProtection::none(),
            admission: AdmissionRule::Scenario,
            consolidate_epochs: 0,
            scale: None,
            objective: None,
            warm_start: None,
        }
    }

    /// The scenario.
    pub fn scenario(&self) -> Result<Scenario, TrainError> {
        Ok(Scenario::from_name(&self.scenario)?)
    }

    /// The admission threshold in force on the scenario's task term.
    pub fn admission_threshold(&self) -> Result<f64, TrainError> {
        Ok(match self.admission {
            AdmissionRule::Scenario => self.scenario()?.admission().1,
            AdmissionRule::All => f64::INFINITY,
            AdmissionRule::Threshold(t) => t,
            AdmissionRule::Relative(_) => f64::INFINITY,
        })
    }

    /// Whether a result enters the buffer: its unweighted task term `term` under the threshold
    /// in force, or (relative rule) its final loss at most the rule's fraction of its first.
    pub fn admits(&self, term: f64, final_loss: f64, first_loss: f64) -> Result<bool, TrainError> {
        Ok(match self.admission {
            AdmissionRule::Relative(f) => final_loss <= f * first_loss,
            _ => term <= self.admission_threshold()?,
        })
    }

    /// Checks every setting; the message names the setting.
    pub fn check(&self) -> Result<(), TrainError> {
        self.scenario()?;
        let bad = |m: String| Err(TrainError::Invalid(m));
        if self.tasks == 0 {
            return bad("--tasks must be at least 1".into());
        }
        for (name, v) in [
            ("--lr", self.lr),
            ("--weight-decay", self.weight_decay),
            ("--envelope-lr", self.envelope_lr),
            ("morph scale", self.start.morph_scale),
        ] {
            if !v.is_finite() || v < 0.0 {
                return bad(format!("{name} = {v} must be a finite number >= 0"));
            }
        }
        if !(0.0..=1.0).contains(&self.alpha) {
            return bad(format!("--alpha = {} must lie in [0, 1]", self.alpha));
        }
        if self.batch == 0 || self.capacity == 0 {
            return bad("--batch and --capacity must be at least 1".into());
        }
        if self.hidden.contains(&0) {
            return bad(format!("--hidden {:?}: a layer of size 0", self.hidden));
        }
        if self.max_iter == 0 {
            return bad("--max-iter must be at least 1".into());
        }
        if let AdmissionRule::Threshold(t) = self.admission
            && !(t.is_finite() && t >= 0.0)
        {
            return bad(format!(
                "--admission = {t} must be a finite number >= 0 (or `all`, or `scenario`)"
            ));
        }
        if let AdmissionRule::Relative(f) = self.admission
            && !(f.is_finite() && f > 0.0)
        {
            return bad(format!(
                "--admission relative:{f}: F must be a positive number"
            ));
        }
        if let Some(sc) = &self.scale {
            if sc.members == 0 || sc.round == 0 || sc.starts == 0 {
                return bad("--members, --round and --starts must be at least 1".into());
            }
            sc.fit.check()?;
        }
        if let Some(ob) = &self.objective {
            if ob.members == 0 || ob.round == 0 || ob.judge_starts == 0 || ob.passes == 0 {
                return bad(
                    "--members, --round, --judge-starts and --passes must be at least 1".into(),
                );
            }
            if ob.passes > 1 && self.capacity < self.tasks {
                return bad(format!(
                    "--passes {} keeps every task's best target: the buffer's capacity {} must \
                     hold all {} tasks",
                    ob.passes, self.capacity, self.tasks
                ));
            }
            if !(ob.trust.is_finite() && ob.trust >= 0.0) {
                return bad(format!(
                    "--trust = {} must be a finite number >= 0",
                    ob.trust
                ));
            }
            if self.scale.is_some() {
                return bad("the scale and objective recipes exclude each other".into());
            }
            ob.fit.check()?;
        }
        if self.warm_start.is_some() && self.objective.is_none() {
            return bad("--warm-start belongs to --recipe objective".into());
        }
        if self.start.morph_scale <= 0.0 {
            return bad("morph scale must be positive".into());
        }
        Ok(())
    }
}
