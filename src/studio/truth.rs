//! Ground truth for the mapping view: the best frozen P (the ceiling's controls-only search, with
//! the predicted P's and P = 1's controls-only losses beside it) at [`TRUTH_POINTS`] evenly
//! spaced values of the swept feature, the other features held at the current task
//! ([`crate::experiment::truth_point`]), computed on a worker thread one point at a time
//! and sent over a channel as each finishes (style rule 11: never inside `ui()`). Points are
//! cached per (scenario, held task, feature), so coming back to a task shows them at once and
//! only the missing ones run; a change of task or feature cancels the run (its finished points
//! stay cached) and the new one starts `TRUTH_DELAY` seconds after the last change.

use std::collections::{HashMap, VecDeque};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, channel};

use super::workers::{Worker, Workers};
use crate::experiment::FrozenSearch;
use crate::experiment::{TruthPoint, truth_point, truth_search, truth_values};
use crate::net::MorphNet;
use crate::task::{CancelFlag, Scenario};

/// Feature values the mapping view computes the ground truth at.
pub const TRUTH_POINTS: usize = 8;
/// Seconds after the last change of task or feature before the ground truth starts.
pub(crate) const TRUTH_DELAY: f64 = 0.4;
/// Cached sweeps at most (the oldest is forgotten first).
pub(crate) const TRUTH_CACHE: usize = 64;

/// What a sweep's ground truth depends on: the scenario, the swept feature and the other
/// features (the swept one's own value does not matter, so dragging it keeps the points).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct TruthKey {
    /// The scenario.
    pub scenario: Scenario,
    /// The swept feature.
    pub feature: usize,
    // the held features' bits, the swept one zeroed.
    held: Vec<u64>,
}

impl TruthKey {
    /// The key of sweeping `feature` of `scenario` with the others held at `features`.
    pub fn new(scenario: Scenario, features: &[f64], feature: usize) -> Self {
        let held = features
            .iter()
            .enumerate()
            .map(|(i, v)| if i == feature { 0 } else { v.to_bits() })
            .collect();
        Self {
            scenario,
            feature,
            held,
        }
    }
}

/// The ground truth of one sweep: its values and the points computed so far.
#[derive(Clone, Debug, PartialEq)]
pub struct TruthEntry {
    /// The feature values ([`TRUTH_POINTS`] evenly spaced over the feature's range).
    pub values: Vec<f64>,
    /// The point at each value, once computed.
    pub points: Vec<Option<TruthPoint>>,
    /// The last failure (a point that could not be computed), if any.
    pub error: Option<String>,
}

impl TruthEntry {
    /// The points computed so far, in value order.
    pub fn done(&self) -> impl Iterator<Item = &TruthPoint> {
        self.points.iter().flatten()
    }

    /// How many points are computed.
    pub fn count(&self) -> usize {
        self.done().count()
    }

    /// Whether every point is computed (or failed: a failure is not retried).
    pub fn is_complete(&self) -> bool {
        self.error.is_some() || self.points.iter().all(Option::is_some)
    }
}

/// One point of ground truth: `(net, task, feature, value, search, cancel)` -> the point. The
/// seam tests use to make the worker fast or failing.
pub type TruthJob = Arc<
    dyn Fn(&MorphNet, &[f64], usize, f64, &FrozenSearch, &CancelFlag) -> Result<TruthPoint, String>
        + Send
        + Sync,
>;

// the real job: the search, stopped by the flag.
fn default_job() -> TruthJob {
    Arc::new(|net, task, feature, value, search, cancel| {
        truth_point(net, task, feature, value, search, cancel).map_err(|e| e.to_string())
    })
}

/// What the truth worker tells the UI.
#[derive(Clone, Debug)]
pub(crate) enum TruthEvent {
    /// The point at value index `index` is computed.
    Point {
        /// Index into [`TruthEntry::values`].
        index: usize,
        /// The point.
        point: TruthPoint,
    },
    /// The point at `index` failed (the run goes on with the next).
    Failed {
        /// Index into [`TruthEntry::values`].
        index: usize,
        /// Why.
        error: String,
    },
    /// The run ended (every point done, or cancelled).
    Done,
}

// a running worker.
struct TruthRun {
    key: TruthKey,
    events: Receiver<TruthEvent>,
    cancel: CancelFlag,
    worker: Option<Worker>,
}

impl Drop for TruthRun {
    // a dropped run is cancelled; its thread ends after its current episode and is joined by
    // the registry (`Worker`'s drop).
    fn drop(&mut self) {
        self.cancel.cancel();
    }
}

/// The mapping view's ground truth: the cache, the worker and its schedule.
pub struct MappingTruth {
    cache: HashMap<TruthKey, TruthEntry>,
    order: VecDeque<TruthKey>,
    run: Option<TruthRun>,
    // the key waiting to start and when (NaN: at the next frame's time + delay).
    pending: Option<(TruthKey, f64)>,
    job: TruthJob,
    workers: Workers,
    /// P starts of each point's search (P = 1 and the prediction by default: [`truth_search`]).
    pub starts: usize,
    /// Trial steps of each start's descent ([`truth_search`]'s by default).
    pub steps: usize,
    /// L-BFGS-B iteration cap of every run (`None`, the default: the scenario's design budget).
    pub max_iter: Option<usize>,
    /// Feature values per sweep ([`TRUTH_POINTS`] by default).
    pub points: usize,
    /// Seconds after the last change before a run starts (`TRUTH_DELAY` by default).
    pub delay: f64,
    /// Runs started so far (tests and benches).
    pub runs_started: usize,
}

impl Default for MappingTruth {
    fn default() -> Self {
        Self::new()
    }
}

impl std::fmt::Debug for MappingTruth {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MappingTruth")
            .field("cached", &self.cache.len())
            .field("running", &self.running_key())
            .field("starts", &self.starts)
            .field("steps", &self.steps)
            .field("max_iter", &self.max_iter)
            .finish()
    }
}

impl MappingTruth {
    /// Nothing computed yet; the real search of [`truth_search`]'s size.
    pub fn new() -> Self {
        let studio = truth_search(Scenario::FlipBox);
        Self {
            cache: HashMap::new(),
            order: VecDeque::new(),
            run: None,
            pending: None,
            job: default_job(),
            workers: Workers::default(),
            starts: studio.starts,
            steps: studio.steps,
            max_iter: None,
            points: TRUTH_POINTS,
            delay: TRUTH_DELAY,
            runs_started: 0,
        }
    }

    /// The search of every point of `scenario`.
    pub fn search(&self, scenario: Scenario) -> FrozenSearch {
        FrozenSearch {
            starts: self.starts,
            steps: self.steps,
            max_iter: self.max_iter.unwrap_or(scenario.max_iter()),
        }
    }

    /// Runs its worker on a thread of `workers` (the studio's registry) instead of its own.
    pub(crate) fn with_workers(mut self, workers: &Workers) -> Self {
        self.workers = workers.clone();
        self
    }

    /// Computes each point with `job` instead of the search (tests).
    pub fn with_job(mut self, job: TruthJob) -> Self {
        self.job = job;
        self
    }

    /// The ground truth of `key` computed so far.
    pub fn entry(&self, key: &TruthKey) -> Option<&TruthEntry> {
        self.cache.get(key)
    }

    /// The sweep the worker is computing, if it runs.
    pub fn running_key(&self) -> Option<&TruthKey> {
        self.run.as_ref().map(|r| &r.key)
    }

    /// Whether the worker runs.
    pub fn is_running(&self) -> bool {
        self.run.is_some()
    }

    /// Whether a run waits for its start (the task changed less than [`Self::delay`] ago).
    pub fn is_pending(&self) -> bool {
        self.pending.is_some()
    }

    /// Cancels the run and any pending start (the points computed so far stay cached).
    pub fn cancel(&mut self) {
        self.poll();
        self.run = None;
        self.pending = None;
    }

    /// Cancels the run and forgets every cached point (a new model).
    pub fn clear(&mut self) {
        self.run = None;
        self.pending = None;
        self.cache.clear();
        self.order.clear();
    }

    // fold the worker's events into the cache; forget a finished run.
    /// Applies what the worker sent since the last call (never blocks).
    pub fn poll(&mut self) {
        let Some(run) = &self.run else { return };
        let mut done = false;
        let events: Vec<TruthEvent> = run.events.try_iter().collect();
        let key = run.key.clone();
        for e in events {
            match e {
                TruthEvent::Point { index, point } => {
                    if let Some(slot) = self
                        .cache
                        .get_mut(&key)
                        .and_then(|c| c.points.get_mut(index))
                    {
                        *slot = Some(point);
                    }
                }
                TruthEvent::Failed { index, error } => {
                    if let Some(c) = self.cache.get_mut(&key) {
                        let v = c.values.get(index).copied().unwrap_or(f64::NAN);
                        c.error = Some(format!("at {v:.2}: {error}"));
                    }
                }
                TruthEvent::Done => done = true,
            }
        }
        if done
            && let Some(mut run) = self.run.take()
            && let Some(w) = &mut run.worker
        {
            w.join();
        }
    }

    // one frame: the worker's events, then cancel, schedule or start for `key`.
    /// Keeps the ground truth of `key` (sweeping with `net`, the other features held at
    /// `features`) coming, at time `now` (seconds): a run for another key is cancelled, a
    /// missing or incomplete entry starts [`Self::delay`] seconds after the key last changed;
    /// `repaint` is woken on every event. `None` (the view is hidden, or no model) cancels.
    pub fn update(
        &mut self,
        want: Option<(TruthKey, &MorphNet, &[f64])>,
        now: f64,
        repaint: Option<&egui::Context>,
    ) {
        self.poll();
        let Some((key, net, features)) = want else {
            self.cancel();
            return;
        };
        if self.running_key().is_some_and(|k| *k != key) {
            self.run = None;
        }
        let complete = self.cache.get(&key).is_some_and(TruthEntry::is_complete);
        if complete || self.run.is_some() {
            self.pending = None;
            return;
        }
        let at = match &self.pending {
            Some((k, at)) if *k == key => *at,
            _ => now + self.delay,
        };
        if now >= at {
            self.pending = None;
            self.start(key, net, features, repaint.cloned());
        } else {
            self.pending = Some((key, at));
            if let Some(ctx) = repaint {
                ctx.request_repaint_after(std::time::Duration::from_secs_f64((at - now).max(0.0)));
            }
        }
    }

    // the entry of `key`, created (and the oldest forgotten) when missing.
    fn entry_mut(&mut self, key: &TruthKey, range: (f64, f64)) -> &mut TruthEntry {
        if !self.cache.contains_key(key) {
            while self.cache.len() >= TRUTH_CACHE {
                let Some(old) = self.order.pop_front() else {
                    break;
                };
                self.cache.remove(&old);
            }
            let values = truth_values(range, self.points);
            let points = vec![None; values.len()];
            self.cache.insert(
                key.clone(),
                TruthEntry {
                    values,
                    points,
                    error: None,
                },
            );
            self.order.push_back(key.clone());
        }
        self.cache.get_mut(key).expect("inserted above")
    }

    // spawn the worker for the missing points of `key`.
    fn start(
        &mut self,
        key: TruthKey,
        net: &MorphNet,
        features: &[f64],
        repaint: Option<egui::Context>,
    ) {
        let Some(&range) = net.feature_ranges.get(key.feature) else {
            return;
        };
        let entry = self.entry_mut(&key, range);
        let todo: Vec<(usize, f64)> = entry
            .values
            .iter()
            .zip(&entry.points)
            .enumerate()
            .filter(|(_, (_, p))| p.is_none())
            .map(|(i, (v, _))| (i, *v))
            .collect();
        let (tx, rx) = channel();
        let cancel = CancelFlag::new();
        let flag = cancel.clone();
        let (net, features, feature) = (net.clone(), features.to_vec(), key.feature);
        let (job, search) = (self.job.clone(), self.search(key.scenario));
        let send = move |e: TruthEvent| {
            let _ = tx.send(e);
            if let Some(ctx) = &repaint {
                ctx.request_repaint();
            }
        };
        let handle = self.workers.spawn("mapping-truth", move || {
            for (index, value) in todo {
                if flag.is_cancelled() {
                    break;
                }
                let r = catch_unwind(AssertUnwindSafe(|| {
                    job(&net, &features, feature, value, &search, &flag)
                }));
                // a cancelled point stopped early: it is no optimum.
                if flag.is_cancelled() {
                    break;
                }
                send(match r {
                    Ok(Ok(point)) => TruthEvent::Point { index, point },
                    Ok(Err(error)) => TruthEvent::Failed { index, error },
                    Err(_) => TruthEvent::Failed {
                        index,
                        error: "the ground-truth worker panicked".into(),
                    },
                });
            }
            send(TruthEvent::Done);
        });
        match handle {
            Ok(h) => {
                self.runs_started += 1;
                self.run = Some(TruthRun {
                    key,
                    events: rx,
                    cancel,
                    worker: Some(h),
                });
            }
            Err(e) => {
                self.entry_mut(&key, range).error =
                    Some(format!("could not start the ground-truth thread: {e}"));
            }
        }
    }

    /// Waits for the running worker to end (tests; the UI never blocks on it).
    pub fn join(&mut self) {
        if let Some(w) = self.run.as_mut().and_then(|r| r.worker.as_mut()) {
            w.join();
        }
        self.poll();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::morph::DesignBounds;
    use std::time::{Duration, Instant};

    // a point job that takes `ms` milliseconds (stopping early when cancelled).
    fn slow(ms: u64) -> TruthJob {
        Arc::new(move |_, _, _, value, _, cancel| {
            let t0 = Instant::now();
            while t0.elapsed() < Duration::from_millis(ms) {
                if cancel.is_cancelled() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(1));
            }
            Ok(TruthPoint {
                value,
                morph: [value; 9],
                loss: 1.0,
                loss_predicted: 2.0,
                loss_p1: 3.0,
                from: "p1".into(),
                episodes: 1,
            })
        })
    }

    fn net() -> MorphNet {
        MorphNet::new(Scenario::FlipBox, DesignBounds::uniform(0.5, 3.0), &[4], 1).unwrap()
    }

    #[test]
    fn points_arrive_one_by_one_are_cached_and_a_key_change_cancels() {
        let net = net();
        let f = Scenario::FlipBox.default_task();
        let mut truth = MappingTruth::new().with_job(slow(20));
        truth.delay = 0.0;
        let key = TruthKey::new(Scenario::FlipBox, &f, 4);
        // the swept feature's own value does not change the key.
        let mut g = f.clone();
        g[4] = 8.0;
        assert_eq!(TruthKey::new(Scenario::FlipBox, &g, 4), key);
        truth.update(Some((key.clone(), &net, &f)), 0.0, None);
        assert!(truth.is_running());
        truth.join();
        let e = truth.entry(&key).unwrap();
        assert_eq!(e.count(), TRUTH_POINTS);
        assert!(e.is_complete());
        assert_eq!(e.values[0], 2.0);
        // another held task: a new run; the first one's points stay.
        let mut h = f.clone();
        h[0] = 3.0;
        let other = TruthKey::new(Scenario::FlipBox, &h, 4);
        truth.max_iter = Some(1);
        truth.job = slow(2000);
        truth.update(Some((other.clone(), &net, &h)), 1.0, None);
        assert_eq!(truth.running_key(), Some(&other));
        truth.update(Some((key.clone(), &net, &f)), 1.1, None);
        assert!(!truth.is_running(), "the other run is cancelled");
        assert_eq!(truth.entry(&key).unwrap().count(), TRUTH_POINTS);
        assert_eq!(truth.entry(&other).unwrap().count(), 0);
        assert_eq!(truth.runs_started, 2);
    }

    #[test]
    fn a_cancelled_sweep_leaves_no_point() {
        // the job returns a point even when stopped early: the worker must drop it.
        let net = net();
        let f = Scenario::FlipBox.default_task();
        let mut truth = MappingTruth::new().with_job(slow(2000));
        truth.delay = 0.0;
        let key = TruthKey::new(Scenario::FlipBox, &f, 2);
        truth.update(Some((key.clone(), &net, &f)), 0.0, None);
        assert!(truth.is_running());
        std::thread::sleep(Duration::from_millis(30));
        truth.cancel();
        assert!(!truth.is_running());
        std::thread::sleep(Duration::from_millis(60));
        truth.poll();
        let e = truth.entry(&key).unwrap();
        assert_eq!(e.count(), 0, "{:?}", e.points);
        assert!(e.error.is_none() && !e.is_complete());
        // the default search: P = 1 and the prediction, at the scenario's budget unless set.
        let s = truth.search(Scenario::TurnWheel);
        let budget = Scenario::TurnWheel.max_iter();
        assert_eq!((s.starts, s.steps, s.max_iter), (2, 1, budget));
        truth.max_iter = Some(3);
        assert_eq!(truth.search(Scenario::TurnWheel).max_iter, 3);
    }

    #[test]
    fn a_run_waits_for_the_delay_after_the_last_change() {
        let net = net();
        let f = Scenario::FlipBox.default_task();
        let mut truth = MappingTruth::new().with_job(slow(1));
        let key = TruthKey::new(Scenario::FlipBox, &f, 0);
        truth.update(Some((key.clone(), &net, &f)), 10.0, None);
        assert!(truth.is_pending() && !truth.is_running());
        truth.update(
            Some((key.clone(), &net, &f)),
            10.0 + 0.5 * TRUTH_DELAY,
            None,
        );
        assert!(!truth.is_running());
        truth.update(Some((key.clone(), &net, &f)), 10.0 + TRUTH_DELAY, None);
        assert!(truth.is_running());
        truth.update(None, 11.0, None);
        assert!(!truth.is_running() && !truth.is_pending());
    }
}
