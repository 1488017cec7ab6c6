//! The fine-tune worker: a co-design run on its own thread that reports to the UI over a channel
//! (style rule 11: never inside `ui()`). The UI drains [`FineTune::events`] once a frame; Cancel
//! raises the run's [`CancelFlag`]; a panic in the run arrives as an error message.

use std::ops::ControlFlow;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::{Duration, Instant};

use super::playback::Playback;
use super::workers::{Worker, Workers};
use crate::record::{Recorder, RunRecorder, SessionRun, Sink};
use crate::task::{
    CancelFlag, CodesignOptions, CodesignResult, ControlInit, EpisodeObserver, EpisodeRecord,
    FanOut, Method, Scenario, Task, codesign_run,
};

/// States of a run's best rollout recorded into a studio session at most (every k-th state:
/// Finger Reach's 601 states become 86, 35 ms apart).
const SESSION_ROLLOUT_STATES: usize = 100;
/// Shortest wall time between two playback rollouts sent for new bests (each is a simulation).
const PLAYBACK_INTERVAL: Duration = Duration::from_millis(300);

/// Where a fine-tune starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum StartFrom {
    /// From the design on screen (the network's prediction: task2morph).
    Current([f64; 9]),
    /// From P = 1 (diffhand).
    One,
}

/// What to fine-tune.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct FineTuneRequest {
    /// The scenario.
    pub scenario: Scenario,
    /// Its task features.
    pub features: Vec<f64>,
    /// The OBJ file replacing the scene's movable object (the studio's "Load object..."), if any.
    pub object: Option<std::path::PathBuf>,
    /// The start design.
    pub start: StartFrom,
    /// L-BFGS-B iterations at most.
    pub max_iter: usize,
    /// Also stream the run to Rerun.
    pub sink: Option<Sink>,
    /// Also record the run into the studio session being recorded (`studio --record`).
    pub session: Option<SessionRun>,
    /// The ensemble's spread around the start design when it is the prediction (recorded in the
    /// result as `prediction_spread`).
    pub prediction_spread: Option<[f64; 9]>,
}

/// What the worker tells the UI.
#[derive(Clone, Debug)]
pub(crate) enum WorkerEvent {
    /// An episode finished.
    Episode {
        /// Episode index.
        index: usize,
        /// Its loss.
        loss: f64,
        /// Its unweighted loss terms.
        terms: Vec<(&'static str, f64)>,
        /// Its morphology.
        morph: [f64; 9],
    },
    /// An L-BFGS-B iteration was accepted.
    Iteration {
        /// Iterations so far.
        iteration: usize,
    },
    /// A new best episode.
    Best {
        /// Its loss.
        loss: f64,
        /// Its morphology.
        morph: [f64; 9],
    },
    /// The rollout of a best episode, to play back.
    Playback(Box<Playback>),
    /// The run changed phase or start ("start 1 of 2: joint from P_start …", "joint: controls and
    /// P", which start was kept).
    Note(String),
    /// Something went wrong that did not stop the run (e.g. the Rerun stream).
    Warning(String),
    /// The run ended: its result, or why it failed.
    Finished(Result<Box<CodesignResult>, String>),
}

/// A running (or finished) fine-tune on a worker thread.
pub(crate) struct FineTune {
    /// What is being fine-tuned.
    pub request: FineTuneRequest,
    events: Receiver<WorkerEvent>,
    cancel: CancelFlag,
    worker: Option<Worker>,
}

impl FineTune {
    // spawn the co-design run of `request` on a worker thread.
    /// Starts `request` on a worker thread of `workers`; `repaint` (the UI's context) is woken
    /// on every event.
    pub fn start(
        request: FineTuneRequest,
        repaint: Option<egui::Context>,
        workers: &Workers,
    ) -> Self {
        let req = request.clone();
        Self::spawn(request, repaint, workers, move |tx, cancel| {
            run(&req, tx, cancel)
        })
    }

    // spawn `job` on a worker thread; its result (or panic) ends the event stream.
    /// Runs `job` on a worker thread of `workers` as the run of `request` (the seam the tests use
    /// to inject failures): its events and its result reach [`FineTune::events`], a panic becomes
    /// a `Finished(Err)` naming it.
    pub fn spawn(
        request: FineTuneRequest,
        repaint: Option<egui::Context>,
        workers: &Workers,
        job: impl FnOnce(&Events, &CancelFlag) -> Result<CodesignResult, String> + Send + 'static,
    ) -> Self {
        let (tx, rx) = channel();
        let cancel = CancelFlag::new();
        let flag = cancel.clone();
        let worker = workers
            .spawn("fine-tune", move || {
                let events = Events { tx, repaint };
                let outcome = catch_unwind(AssertUnwindSafe(|| job(&events, &flag)));
                let result = match outcome {
                    Ok(r) => r.map(Box::new),
                    Err(panic) => Err(format!(
                        "the fine-tune worker panicked: {}",
                        panic_text(panic.as_ref())
                    )),
                };
                events.send(WorkerEvent::Finished(result));
            })
            .ok();
        let mut this = Self {
            request,
            events: rx,
            cancel,
            worker,
        };
        if this.worker.is_none() {
            // no thread: report it through the channel like any other failure.
            let (tx, rx) = channel();
            let _ = tx.send(WorkerEvent::Finished(Err(
                "could not start the fine-tune thread".into(),
            )));
            this.events = rx;
        }
        this
    }

    /// Asks the run to stop after its current episode.
    pub fn cancel(&self) {
        self.cancel.cancel();
    }

    /// Everything the worker sent since the last call (never blocks).
    pub fn events(&self) -> Vec<WorkerEvent> {
        self.events.try_iter().collect()
    }

    /// Waits for the worker thread to end (tests; the UI never blocks on it).
    pub fn join(&mut self) {
        if let Some(w) = &mut self.worker {
            w.join();
        }
    }

    /// Waits at most `timeout` for the worker thread to end (the studio closing: a cancelled
    /// run ends after its current episode and closes its recording); whether it ended.
    pub fn wait(&mut self, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        while self.worker.as_ref().is_some_and(|w| !w.is_finished()) {
            if Instant::now() >= deadline {
                return false;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        self.join();
        true
    }
}

impl Drop for FineTune {
    // a dropped run is cancelled; its thread ends after the current episode and is joined by
    // the registry (`Worker`'s drop).
    fn drop(&mut self) {
        self.cancel.cancel();
    }
}

/// The worker's end of the channel: sends an event and wakes the UI.
pub(crate) struct Events {
    tx: Sender<WorkerEvent>,
    repaint: Option<egui::Context>,
}

impl Events {
    /// Sends `event` (dropped silently when the UI has gone) and requests a repaint.
    pub fn send(&self, event: WorkerEvent) {
        let _ = self.tx.send(event);
        if let Some(ctx) = &self.repaint {
            ctx.request_repaint();
        }
    }
}

// the text of a panic payload.
fn panic_text(panic: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = panic.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = panic.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

// the co-design run of a request, reporting every episode, iteration and best.
fn run(
    req: &FineTuneRequest,
    events: &Events,
    cancel: &CancelFlag,
) -> Result<CodesignResult, String> {
    let mut scene = req.scenario.scene().map_err(|e| e.to_string())?;
    if let Some(path) = &req.object {
        scene = scene.with_object_mesh(path).map_err(|e| e.to_string())?;
    }
    let task = Task::with_scene(req.scenario, scene, &req.features).map_err(|e| e.to_string())?;
    // The same runs as `design --method task2morph|diffhand` with its default control start
    // (`--seed 1`): from the design on screen with task2morph's start protection and its two
    // starts (the joint run and a controls-only run at that design, the lower kept: it never ends
    // above optimising the controls of the design on screen), or from P = 1. The studio's
    // task2morph run always moves P from the design on screen, also where the scenario's
    // experiments run the `cross` schedule (its joint start from P = 1, docs/mapping.md): what
    // the designer watches move is the design they started.
    let (method, init_morph) = match req.start {
        StartFrom::Current(p) => (Method::Task2Morph, Some(p)),
        StartFrom::One => (Method::DiffHand, None),
    };
    let mut options = CodesignOptions::new(method);
    options.lbfgsb.max_iter = req.max_iter;
    options.init_morph = init_morph;
    options.controls = ControlInit::Uniform(1);
    let mut recorder = match &req.sink {
        Some(sink) => match Recorder::open(sink) {
            Ok(r) => Some(RunRecorder::new(r)),
            Err(e) => return Err(format!("{sink}: {e}")),
        },
        None => None,
    };
    let mut in_session = req.session.as_ref().map(|s| session_recorder(s, req));
    let mut reporter = Reporter {
        events,
        last_playback: None,
        pending: None,
    };
    let mut flag = cancel.clone();
    let mut fan = FanOut::new().with(&mut reporter).with(&mut flag);
    for r in [&mut recorder, &mut in_session].into_iter().flatten() {
        fan.push(r);
    }
    let result = codesign_run(&task, &options, &mut fan);
    drop(fan);
    if let (Some(s), Some(r)) = (&req.session, in_session) {
        end_session_run(s, r, &task, &result, events);
    }
    if let Some((index, loss, a, p)) = reporter.pending.take() {
        reporter.send_playback(&task, index, loss, &a, &p);
    }
    if let Some(r) = recorder
        && let Err(e) = r.finish(&task)
    {
        events.send(WorkerEvent::Warning(format!("Rerun recording: {e}")));
    }
    result
        .map(|mut r| {
            if matches!(req.start, StartFrom::Current(_)) {
                r.prediction_spread = req.prediction_spread;
            }
            r
        })
        .map_err(|e| e.to_string())
}

// the recorder of a run into the studio session, after a note saying what runs.
fn session_recorder(session: &SessionRun, req: &FineTuneRequest) -> RunRecorder {
    let from = match req.start {
        StartFrom::Current(_) => "task2morph from the design on screen",
        StartFrom::One => "diffhand from P = 1",
    };
    let arm = match session.prefix() {
        "" => "fine-tune".to_string(),
        prefix => prefix.to_string(),
    };
    let _ = session.note(&format!(
        "{arm}: {from} on {} {:?}, {} iterations at most",
        req.scenario, req.features, req.max_iter
    ));
    // one best rollout (at most 100 states) and finger per run, no per-episode cages, no flush
    // per five episodes (the session's batcher writes every 2 s): what bounds a session's size
    // (docs/studio.md, "Recording a session": "Size").
    let mut recorder = RunRecorder::new(session.recorder());
    recorder.shapes_at_end = true;
    recorder.max_rollout_states = SESSION_ROLLOUT_STATES;
    recorder.flush_interval = 0;
    recorder
}

// the run's last best logged into the session, and a note of how it ended.
fn end_session_run(
    session: &SessionRun,
    recorder: RunRecorder,
    task: &Task,
    result: &Result<CodesignResult, crate::task::TaskError>,
    events: &Events,
) {
    if let Err(e) = recorder.finish(task) {
        events.send(WorkerEvent::Warning(format!("session recording: {e}")));
    }
    let arm = match session.prefix() {
        "" => "fine-tune",
        prefix => prefix,
    };
    let end = match result {
        Ok(r) => format!(
            "{arm} ended: best loss {:.6} ({})",
            r.best_loss, r.stop_reason
        ),
        Err(e) => format!("{arm} failed: {e}"),
    };
    let _ = session.note(&end);
}

// the observer that turns a run into worker events.
struct Reporter<'e> {
    events: &'e Events,
    last_playback: Option<Instant>,
    // a best whose rollout was not sent yet (index, loss, a, P).
    pending: Option<(usize, f64, Vec<f64>, [f64; 9])>,
}

impl Reporter<'_> {
    // simulate and send the playback of one best episode.
    fn send_playback(&mut self, task: &Task, index: usize, loss: f64, a: &[f64], p: &[f64; 9]) {
        self.last_playback = Some(Instant::now());
        match Playback::simulate(task, a, p, index, loss) {
            Ok(pb) => self.events.send(WorkerEvent::Playback(Box::new(pb))),
            Err(e) => self.events.send(WorkerEvent::Warning(format!(
                "could not replay episode {index}: {e}"
            ))),
        }
    }
}

impl EpisodeObserver for Reporter<'_> {
    fn on_episode(&mut self, _task: &Task, ep: &EpisodeRecord<'_>) -> ControlFlow<()> {
        self.events.send(WorkerEvent::Episode {
            index: ep.index,
            loss: ep.loss,
            terms: ep.terms.to_vec(),
            morph: *ep.morph,
        });
        ControlFlow::Continue(())
    }

    fn on_best(&mut self, task: &Task, ep: &EpisodeRecord<'_>) -> ControlFlow<()> {
        self.events.send(WorkerEvent::Best {
            loss: ep.loss,
            morph: *ep.morph,
        });
        let due = self
            .last_playback
            .is_none_or(|t| t.elapsed() >= PLAYBACK_INTERVAL);
        if due {
            self.pending = None;
            self.send_playback(task, ep.index, ep.loss, ep.controls, ep.morph);
        } else {
            self.pending = Some((ep.index, ep.loss, ep.controls.to_vec(), *ep.morph));
        }
        ControlFlow::Continue(())
    }

    fn on_iteration(&mut self, iteration: usize, _loss: f64, _episodes: usize) -> ControlFlow<()> {
        self.events.send(WorkerEvent::Iteration { iteration });
        ControlFlow::Continue(())
    }

    fn on_note(&mut self, note: &str) {
        self.events.send(WorkerEvent::Note(note.to_string()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request() -> FineTuneRequest {
        let s = Scenario::FingerReach;
        FineTuneRequest {
            scenario: s,
            features: s.default_task(),
            object: None,
            start: StartFrom::One,
            max_iter: 2,
            sink: None,
            session: None,
            prediction_spread: None,
        }
    }

    // all events until Finished.
    fn drain(ft: &mut FineTune) -> Vec<WorkerEvent> {
        ft.join();
        ft.events()
    }

    #[test]
    fn a_short_run_reports_episodes_bests_a_playback_and_its_result() {
        let mut ft = FineTune::start(request(), None, &Workers::default());
        let events = drain(&mut ft);
        let episodes = events
            .iter()
            .filter(|e| matches!(e, WorkerEvent::Episode { .. }))
            .count();
        assert!(episodes >= 2, "{episodes} episodes");
        assert!(events.iter().any(|e| matches!(e, WorkerEvent::Best { .. })));
        assert!(events.iter().any(|e| matches!(e, WorkerEvent::Playback(_))));
        match events.last() {
            Some(WorkerEvent::Finished(Ok(r))) => {
                assert_eq!(r.episodes, episodes);
                assert!(r.iterations <= 2);
            }
            other => panic!("last event {other:?}"),
        }
    }

    #[test]
    fn a_run_from_a_design_runs_two_starts_reports_its_phases_and_never_ends_above_controls_only() {
        let mut req = request();
        let p0 = [1.3, 0.8, 1.1, 1.0, 0.9, 1.2, 1.0, 1.4, 0.7];
        req.start = StartFrom::Current(p0);
        req.max_iter = 3;
        req.prediction_spread = Some([0.1; 9]);
        let mut ft = FineTune::start(req, None, &Workers::default());
        let events = drain(&mut ft);
        let notes: Vec<&str> = events
            .iter()
            .filter_map(|e| match e {
                WorkerEvent::Note(n) => Some(n.as_str()),
                _ => None,
            })
            .collect();
        assert!(
            notes.first().is_some_and(|n| n.starts_with("start 1 of 2")),
            "{notes:?}"
        );
        assert!(
            notes.last().is_some_and(|n| n.contains("kept")),
            "{notes:?}"
        );
        let Some(WorkerEvent::Finished(Ok(r))) = events.last() else {
            panic!("last event {:?}", events.last());
        };
        assert_eq!(r.starts.len(), 2);
        assert_eq!(r.starts.iter().filter(|s| s.kept).count(), 1);
        let controls_only = r.starts.iter().find(|s| s.name == "controls-only").unwrap();
        assert!(
            r.loss <= controls_only.loss,
            "{} vs {}",
            r.loss,
            controls_only.loss
        );
        assert_eq!(r.prediction_spread, Some([0.1; 9]));
    }

    #[test]
    fn a_panic_in_the_run_arrives_as_a_message() {
        let mut ft = FineTune::spawn(request(), None, &Workers::default(), |_, _| {
            panic!("simulated fault")
        });
        match drain(&mut ft).last() {
            Some(WorkerEvent::Finished(Err(m))) => {
                assert!(
                    m.contains("panicked") && m.contains("simulated fault"),
                    "{m}"
                );
            }
            other => panic!("last event {other:?}"),
        }
    }

    #[test]
    fn cancel_stops_a_long_run_early() {
        let mut req = request();
        req.max_iter = 10_000;
        let mut ft = FineTune::start(req, None, &Workers::default());
        // cancel as soon as the first episode is in.
        let t0 = Instant::now();
        while !ft
            .events()
            .iter()
            .any(|e| matches!(e, WorkerEvent::Episode { .. }))
        {
            assert!(t0.elapsed() < Duration::from_secs(60), "no episode");
            std::thread::sleep(Duration::from_millis(2));
        }
        ft.cancel();
        match drain(&mut ft).last() {
            Some(WorkerEvent::Finished(Ok(r))) => {
                assert_eq!(r.stop_reason, crate::task::CANCELLED);
            }
            other => panic!("last event {other:?}"),
        }
    }

    #[test]
    fn an_unwritable_recording_fails_the_run_with_its_path() {
        let mut req = request();
        req.sink = Some(Sink::Save("/nonexistent-dir/run.rrd".into()));
        let mut ft = FineTune::start(req, None, &Workers::default());
        match drain(&mut ft).last() {
            Some(WorkerEvent::Finished(Err(m))) => {
                assert!(m.contains("/nonexistent-dir/run.rrd"), "{m}");
            }
            other => panic!("last event {other:?}"),
        }
    }
}
