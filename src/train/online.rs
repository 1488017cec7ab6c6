//! Task2Morph's online training (Algorithm 1 of the paper, docs/scenarios.md §9): tasks are sampled
//! one by one; each is co-designed from the network's prediction while the network takes one SGD
//! step per L-BFGS-B iteration, and the optimised design enters a FIFO experience buffer when it
//! solves the task. The envelope update descends the control-optimal loss instead.

use serde::{Deserialize, Serialize};

use super::buffer::{Experience, ExperienceBuffer};
use super::error::TrainError;
use super::options::{TrainOptions, UpdateMode};
use super::sampling::{TaskStream, control_start, draw_rng, sample_task};
use crate::morph::{DesignBounds, NUM_PARAMS};
use crate::net::{MorphNet, NetError};
use crate::task::{
    CodesignOptions, CodesignResult, EpisodeObserver, GradientMode, Method, Scenario, Task,
    codesign,
};

/// One training task as logged (the training CSV's row).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainRow {
    /// Task index (0-based).
    pub task: usize,
    /// Task features.
    pub features: Vec<f64>,
    /// The start morphology P_start of its run.
    pub p0: [f64; NUM_PARAMS],
    /// The final morphology of its run.
    pub morph: [f64; NUM_PARAMS],
    /// Loss of the first episode.
    pub first_loss: f64,
    /// Loss at the end of the run.
    pub final_loss: f64,
    /// The unweighted task term at the end (the admission quantity).
    pub task_term: f64,
    /// Whether the design entered the buffer.
    pub admitted: bool,
    /// MSE between the network's prediction for the task (before the task) and the final P.
    pub net_mse: f64,
    /// Experiences in the buffer after the task.
    pub buffer_len: usize,
    /// Episodes the task took.
    pub episodes: usize,
}

/// A training run in progress: the network, the buffer, the next task and the log. Every
/// random draw comes from a generator derived from (seed, task index, draw), so the next task
/// index is the whole generator state and a run can stop and resume at any task boundary.
#[derive(Clone, Debug, PartialEq)]
pub struct Trainer {
    /// The settings.
    pub options: TrainOptions,
    /// The network being trained.
    pub net: MorphNet,
    /// The experience buffer.
    pub buffer: ExperienceBuffer,
    /// Index of the next task (counting on through the objective recipe's later passes: task
    /// `next_task % tasks` of pass `next_task / tasks`).
    pub next_task: usize,
    /// The tasks done so far.
    pub log: Vec<TrainRow>,
    /// The scale recipe's refit after each round: one report per ensemble member.
    pub fits: Vec<Vec<crate::net::MemberFit>>,
}

// the regression observer: one SGD step per accepted L-BFGS-B iteration.
struct Regress<'a> {
    net: &'a mut MorphNet,
    buffer: &'a ExperienceBuffer,
    features: &'a [f64],
    options: &'a TrainOptions,
    index: usize,
    error: Option<NetError>,
}

impl Regress<'_> {
    // θ ← θ − lr ∇θ [α MSE(net(T), P_k) + (1 − α) mean_b MSE(net(T_b), P_b)] (+ weight decay).
    fn step(&mut self, iteration: usize, morph: &[f64; NUM_PARAMS]) -> Result<(), NetError> {
        let o = self.options;
        let (_, grad) = self.net.mse_and_grad(self.features, morph)?;
        let mut total = self.net.mlp.zeros_like();
        total.add_scaled(&grad, o.alpha);
        let mut rng = draw_rng(o.seed, self.index, iteration as u64);
        let batch = self.buffer.sample(o.batch, &mut rng);
        if !batch.is_empty() {
            let w = (1.0 - o.alpha) / batch.len() as f64;
            add_mse_grads(self.net, &mut total, batch, w)?;
        }
        self.net.sgd_step(&total, o.lr, o.weight_decay);
        Ok(())
    }
}

impl EpisodeObserver for Regress<'_> {
    fn on_iterate(
        &mut self,
        _task: &Task,
        iteration: usize,
        morph: &[f64; NUM_PARAMS],
        _loss: f64,
    ) -> std::ops::ControlFlow<()> {
        if self.error.is_none()
            && let Err(e) = self.step(iteration, morph)
        {
            self.error = Some(e);
        }
        std::ops::ControlFlow::Continue(())
    }
}

// total += weight · ∇θ MSE(net(T_e), P_e) for every experience e (the regression loss, §9).
fn add_mse_grads<'e>(
    net: &MorphNet,
    total: &mut crate::net::Mlp,
    experiences: impl IntoIterator<Item = &'e Experience>,
    weight: f64,
) -> Result<(), NetError> {
    for e in experiences {
        let (_, g) = net.mse_and_grad(&e.features, &e.morph)?;
        total.add_scaled(&g, weight);
    }
    Ok(())
}

// the mean squared difference of two morphologies, (1/9) Σ_i (a_i − b_i)².
pub(crate) fn morph_mse(a: &[f64; NUM_PARAMS], b: &[f64; NUM_PARAMS]) -> f64 {
    let n = NUM_PARAMS as f64;
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y) / n).sum()
}

// the objective recipe's and the warm refit's start: the model in `file` (else the scenario's
// bundled ensemble), within its scene's bounds, its logs cleared and its name and hash recorded.
pub(super) fn warm_start(
    scenario: Scenario,
    file: Option<&std::path::Path>,
) -> Result<MorphNet, TrainError> {
    let (mut net, name) = crate::net::model_for(scenario, file)?;
    if net.bounds != scenario_bounds(scenario)? {
        return Err(TrainError::Invalid(format!(
            "the warm start {name}: its design bounds differ from the {} scene's",
            scenario.name()
        )));
    }
    let hash = crate::fs::content_hash(net.to_json().as_bytes());
    net.provenance.logs.clear();
    net.provenance.warm_start = Some(format!("{name} ({hash})"));
    Ok(net)
}

/// The morphology bounds of a scenario's embedded scene (the network maps into them).
pub fn scenario_bounds(scenario: Scenario) -> Result<DesignBounds, TrainError> {
    let scene = scenario.scene()?;
    Ok(DesignBounds::uniform(
        scene.morph_bounds.0,
        scene.morph_bounds.1,
    ))
}

/// The co-design settings of a run of `method` from `p0` with the training run's settings.
pub fn run_options(
    method: Method,
    p0: [f64; NUM_PARAMS],
    options: &TrainOptions,
    controls: crate::task::ControlInit,
) -> CodesignOptions {
    let mut c = CodesignOptions::new(method);
    c.init_morph = Some(p0);
    c.controls = controls;
    c.lbfgsb.max_iter = options.max_iter;
    if method.uses_schedule() {
        c.control_phase_iters = options.start.control_phase_iters;
        c.morph_scale = options.start.morph_scale;
        c.protected_iters = options.start.protected_iters;
        c.two_starts = options.start.two_starts;
        c.joint_from_one = options.start.joint_from_one;
    }
    c
}

// the unweighted admission term of a run's final terms.
pub(crate) fn task_term(scenario: Scenario, result: &CodesignResult) -> f64 {
    let (name, _) = scenario.admission();
    result.terms.get(name).copied().unwrap_or(f64::INFINITY)
}

impl Trainer {
    /// A new run and an empty buffer: a fresh network (weights from the seed), or for the
    /// objective recipe its warm start (the `warm_start` model file, else the scenario's bundled
    /// ensemble).
    pub fn new(options: TrainOptions) -> Result<Trainer, TrainError> {
        options.check()?;
        let scenario = options.scenario()?;
        let net = if options.objective.is_some() {
            warm_start(scenario, options.warm_start.as_deref())?
        } else {
            MorphNet::new(
                scenario,
                scenario_bounds(scenario)?,
                &options.hidden,
                options.seed,
            )?
        };
        Ok(Trainer {
            buffer: ExperienceBuffer::new(options.capacity),
            options,
            net,
            next_task: 0,
            log: Vec::new(),
            fits: Vec::new(),
        })
    }

    /// Whether every task is done (in every pass of the objective recipe).
    pub fn is_done(&self) -> bool {
        self.next_task >= self.options.judged_tasks()
    }

    /// Trains on the next task (the scale recipe: the next round of tasks) and returns the last
    /// log row.
    pub fn step(&mut self) -> Result<&TrainRow, TrainError> {
        if self.options.scale.is_some() {
            return self.scale_round();
        }
        if self.options.objective.is_some() {
            return self.objective_round();
        }
        let scenario = self.options.scenario()?;
        let i = self.next_task;
        let seed = self.options.seed;
        let features = sample_task(scenario, seed, TaskStream::Train, i);
        let task = Task::new(scenario, &features)?;
        let controls = control_start(seed, TaskStream::Train, i);
        let pred = self.net.forward(&features)?;
        let row = match self.options.update {
            UpdateMode::Regress => self.regress(&task, i, &pred.morph, controls)?,
            UpdateMode::Envelope => self.envelope(&task, i, controls)?,
            UpdateMode::Both => {
                let row = self.regress(&task, i, &pred.morph, controls.clone())?;
                self.envelope(&task, i, controls)?;
                row
            }
        };
        self.log.push(row);
        self.next_task += 1;
        Ok(self.log.last().expect("a row was pushed"))
    }

    // a co-design run from the prediction (P = 1 during warm-up) with SGD steps on its iterates.
    fn regress(
        &mut self,
        task: &Task,
        i: usize,
        predicted: &[f64; NUM_PARAMS],
        controls: crate::task::ControlInit,
    ) -> Result<TrainRow, TrainError> {
        let warm = i < self.options.warmup;
        let (method, p0) = if warm {
            (Method::DiffHand, [1.0; NUM_PARAMS])
        } else {
            (Method::Task2Morph, *predicted)
        };
        let copts = run_options(method, p0, &self.options, controls);
        let mut obs = Regress {
            net: &mut self.net,
            buffer: &self.buffer,
            features: &task.features,
            options: &self.options,
            index: i,
            error: None,
        };
        let result = codesign(task, &copts, &mut obs)?;
        if let Some(e) = obs.error {
            return Err(e.into());
        }
        let term = task_term(task.scenario, &result);
        let admitted = self
            .options
            .admits(term, result.loss, result.initial_loss)?;
        let net_mse = morph_mse(predicted, &result.morph);
        if admitted {
            self.buffer.push(Experience {
                features: task.features.clone(),
                morph: result.morph,
            });
        }
        Ok(TrainRow {
            task: i,
            features: task.features.clone(),
            p0: result.init_morph,
            morph: result.morph,
            first_loss: result.initial_loss,
            final_loss: result.loss,
            task_term: term,
            admitted,
            net_mse,
            buffer_len: self.buffer.len(),
            episodes: result.episodes,
        })
    }

    // a controls-only run at P = net(T), then one SGD step on d log J / dθ (envelope theorem).
    fn envelope(
        &mut self,
        task: &Task,
        i: usize,
        controls: crate::task::ControlInit,
    ) -> Result<TrainRow, TrainError> {
        let pred = self.net.forward(&task.features)?;
        let copts = run_options(Method::Task2MorphF, pred.morph, &self.options, controls);
        let result = codesign(task, &copts, &mut crate::task::NoObserver)?;
        let ep = task.episode(&result.controls, &pred.morph, GradientMode::Full)?;
        let j = ep.loss.max(1e-12);
        let mut g = [0.0; NUM_PARAMS];
        for (gi, d) in g.iter_mut().zip(&ep.dl_dp) {
            *gi = d / j;
        }
        if g.iter().all(|v| v.is_finite()) {
            let grad = self.net.vjp(&pred, &g);
            self.net
                .sgd_step(&grad, self.options.envelope_lr, self.options.weight_decay);
        }
        let term = task_term(task.scenario, &result);
        Ok(TrainRow {
            task: i,
            features: task.features.clone(),
            p0: pred.morph,
            morph: pred.morph,
            first_loss: result.initial_loss,
            final_loss: result.loss,
            task_term: term,
            admitted: false,
            net_mse: 0.0,
            buffer_len: self.buffer.len(),
            episodes: result.episodes + 1,
        })
    }

    /// After the last task: `consolidate_epochs` passes over the experience buffer, each in a
    /// seeded order in minibatches of `batch`, one SGD step on the minibatch's mean MSE each.
    /// The online steps fit the last tasks' iterates best; these passes weigh every admitted
    /// design alike. Returns the buffer's MSE after the passes (`None` for an empty buffer).
    pub fn consolidate(&mut self) -> Result<Option<f64>, TrainError> {
        let o = &self.options;
        let rows: Vec<&Experience> = self.buffer.rows().collect();
        if rows.is_empty() {
            return Ok(None);
        }
        for epoch in 0..o.consolidate_epochs {
            let mut rng = draw_rng(o.seed, o.tasks, u64::MAX - epoch as u64);
            let order = rand::seq::index::sample(&mut rng, rows.len(), rows.len()).into_vec();
            for chunk in order.chunks(o.batch) {
                let mut total = self.net.mlp.zeros_like();
                let w = 1.0 / chunk.len() as f64;
                add_mse_grads(&self.net, &mut total, chunk.iter().map(|&k| rows[k]), w)?;
                self.net.sgd_step(&total, o.lr, o.weight_decay);
            }
        }
        let mut mse = 0.0;
        for e in &rows {
            mse += morph_mse(&self.net.forward(&e.features)?.morph, &e.morph) / rows.len() as f64;
        }
        Ok(Some(mse))
    }

    /// The trained network with its provenance filled in (`command` is the command line).
    pub fn finished_net(&self, command: &str) -> MorphNet {
        let mut net = self.net.clone();
        net.provenance.command = command.to_string();
        net.provenance.seed = self.options.seed;
        net.provenance.tasks = self.next_task.min(self.options.tasks);
        net.provenance.update = match self.options.recipe_name() {
            "paper" => self.options.update.name().to_string(),
            recipe => recipe.to_string(),
        };
        net.provenance.project_version = env!("CARGO_PKG_VERSION").to_string();
        net
    }
}
