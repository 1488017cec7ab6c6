//! The demo tour (issue 35 §2): `task2morph studio --demo` and the "Demo tour" button. For a live
//! demo that runs unattended: scenario after scenario of the registry, the task features walk a
//! smooth closed path through their ranges (the prediction and the finger follow at once), then a
//! fine-tune from the prediction, its best rollout played, a comparison of task2morph and
//! diffhand, and on to the next scenario, forever. Any mouse or key input hands control to the
//! presenter; after `IDLE_RESUME` seconds without input the tour resumes where it was.
//!
//! [`DemoTour`] is only the schedule: given the time, whether the presenter touched anything and
//! what the studio is doing, it says what to do next (`DemoAction`); the studio carries it out
//! (`StudioApp::tick_demo`). So the tour is tested with a clock of its own, not by waiting.

use crate::task::Scenario;

/// Seconds without input after which the tour takes over again.
pub(crate) const IDLE_RESUME: f64 = 60.0;
/// Seconds the task features walk their path at each stop.
pub(crate) const SWEEP_SECONDS: f64 = 12.0;
/// Seconds the best rollout plays after a fine-tune.
pub(crate) const PLAY_SECONDS: f64 = 6.0;
/// Longest wait for a fine-tune or a comparison (then the tour goes on).
pub(crate) const RUN_TIMEOUT: f64 = 90.0;
/// Seconds after the tour starts in which input does not stop it (the click that started it,
/// the hand leaving the mouse).
pub(crate) const START_GRACE: f64 = 3.0;
/// L-BFGS-B iterations of the tour's fine-tunes and comparisons (a short, watchable run).
pub(crate) const DEMO_MAX_ITER: usize = 40;
// the walk's period (s): the path is closed, so a stop ends where the next one's starts.
const PATH_PERIOD: f64 = SWEEP_SECONDS;
// the share of each feature's half range the walk spans.
const PATH_AMPLITUDE: f64 = 0.7;

/// Where the tour is at one stop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DemoPhase {
    /// The task features walk their path.
    Sweep,
    /// A fine-tune from the prediction runs.
    FineTune,
    /// Its best rollout plays.
    Play,
    /// task2morph and diffhand are compared.
    Compare,
}

/// What the studio does next for the tour.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum DemoAction {
    /// Show this scenario.
    SetScenario(Scenario),
    /// Make these the task features (of the scenario shown).
    SetFeatures(Vec<f64>),
    /// Start a fine-tune from the prediction.
    StartFineTune,
    /// Start comparing task2morph and diffhand.
    StartCompare,
}

/// What the studio is doing, as the tour needs to know it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct StudioActivity {
    /// The scenario shown.
    pub scenario: Scenario,
    /// A fine-tune runs.
    pub fine_tune_running: bool,
    /// A comparison runs.
    pub compare_running: bool,
}

/// The tour's schedule and whether the presenter has control.
#[derive(Clone, Debug, PartialEq)]
pub struct DemoTour {
    stop: usize,
    phase: DemoPhase,
    phase_start: Option<f64>,
    // the last input, while the presenter has control.
    presenter_since: Option<f64>,
    // a run this phase started has been seen running.
    run_seen: bool,
    // the time of the first tick.
    started: Option<f64>,
}

impl Default for DemoTour {
    fn default() -> Self {
        Self::new()
    }
}

impl DemoTour {
    /// A tour at its first stop (the registry's first scenario), starting at the next tick.
    pub fn new() -> Self {
        Self {
            stop: 0,
            phase: DemoPhase::Sweep,
            phase_start: None,
            presenter_since: None,
            run_seen: false,
            started: None,
        }
    }

    /// The scenario of the current stop.
    pub fn scenario(&self) -> Scenario {
        Scenario::ALL[self.stop % Scenario::ALL.len()]
    }

    /// The current phase.
    pub fn phase(&self) -> DemoPhase {
        self.phase
    }

    /// Stops made so far (counting the current one from 0).
    pub fn stops(&self) -> usize {
        self.stop
    }

    /// Whether the presenter has control (the tour waits).
    pub fn presenter_has_control(&self) -> bool {
        self.presenter_since.is_some()
    }

    /// One line for the status bar.
    pub fn status(&self) -> String {
        let what = match self.phase {
            DemoPhase::Sweep => "the task walks its range",
            DemoPhase::FineTune => "fine-tuning the prediction",
            DemoPhase::Play => "playing the best rollout",
            DemoPhase::Compare => "comparing task2morph and diffhand",
        };
        if self.presenter_has_control() {
            format!(
                "demo tour: paused while you have control (resumes after {IDLE_RESUME:.0} s idle)"
            )
        } else {
            format!("demo tour: {}, {what}", self.scenario().title())
        }
    }

    /// The tour's next actions at time `now` (seconds): `input` says whether the presenter
    /// touched mouse or keys this frame, `activity` what the studio is doing.
    pub(crate) fn tick(
        &mut self,
        now: f64,
        input: bool,
        activity: StudioActivity,
    ) -> Vec<DemoAction> {
        let started = *self.started.get_or_insert(now);
        if input && now - started >= START_GRACE {
            self.presenter_since = Some(now);
            return Vec::new();
        }
        if let Some(t) = self.presenter_since {
            if now - t < IDLE_RESUME {
                return Vec::new();
            }
            // back from the presenter: this stop again, from its walk.
            self.presenter_since = None;
            self.enter(DemoPhase::Sweep, now);
        }
        let start = *self.phase_start.get_or_insert(now);
        let elapsed = now - start;
        if activity.scenario != self.scenario() {
            return vec![DemoAction::SetScenario(self.scenario())];
        }
        match self.phase {
            DemoPhase::Sweep if elapsed < SWEEP_SECONDS => {
                vec![DemoAction::SetFeatures(walk(self.scenario(), elapsed))]
            }
            DemoPhase::Sweep => {
                self.enter(DemoPhase::FineTune, now);
                vec![DemoAction::StartFineTune]
            }
            DemoPhase::FineTune => {
                if self.run_finished(activity.fine_tune_running, elapsed) {
                    self.enter(DemoPhase::Play, now);
                }
                Vec::new()
            }
            DemoPhase::Play if elapsed < PLAY_SECONDS => Vec::new(),
            DemoPhase::Play => {
                self.enter(DemoPhase::Compare, now);
                vec![DemoAction::StartCompare]
            }
            DemoPhase::Compare => {
                if self.run_finished(activity.compare_running, elapsed) {
                    self.stop += 1;
                    self.enter(DemoPhase::Sweep, now);
                }
                Vec::new()
            }
        }
    }

    // a run of this phase has ended (seen running, then not), or it never showed, or it is over time.
    fn run_finished(&mut self, running: bool, elapsed: f64) -> bool {
        self.run_seen |= running;
        let ended = !running && (self.run_seen || elapsed > 2.0);
        ended || elapsed > RUN_TIMEOUT
    }

    // begin `phase` at `now`.
    fn enter(&mut self, phase: DemoPhase, now: f64) {
        self.phase = phase;
        self.phase_start = Some(now);
        self.run_seen = false;
    }
}

/// The task features of `scenario` `t` seconds into a stop's walk: each feature on its own
/// sine about the middle of its range (frequencies 1, 2, 3, … turns per period, phases apart), so
/// the path is smooth, closed and inside the ranges.
pub fn walk(scenario: Scenario, t: f64) -> Vec<f64> {
    scenario
        .features()
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let (lo, hi) = f.range;
            let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
            let turns = 1.0 + (i % 3) as f64;
            let angle = std::f64::consts::TAU * (turns * t / PATH_PERIOD) + 0.9 * i as f64;
            // start at the middle-ish and stay inside: the sine never reaches the ends.
            mid + PATH_AMPLITUDE * half * angle.sin()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn idle(scenario: Scenario) -> StudioActivity {
        StudioActivity {
            scenario,
            fine_tune_running: false,
            compare_running: false,
        }
    }

    #[test]
    fn the_walk_is_smooth_closed_and_inside_every_range() {
        for s in Scenario::ALL {
            let ranges: Vec<(f64, f64)> = s.features().iter().map(|f| f.range).collect();
            let a = walk(s, 0.0);
            assert_eq!(a.len(), ranges.len());
            assert!(s.check_features(&a).is_ok(), "{s}");
            for k in 0..=240 {
                let t = SWEEP_SECONDS * k as f64 / 240.0;
                let f = walk(s, t);
                assert!(s.check_features(&f).is_ok(), "{s} at {t}");
                let g = walk(s, t + 1e-3);
                for i in 0..f.len() {
                    let span = ranges[i].1 - ranges[i].0;
                    assert!(
                        (g[i] - f[i]).abs() < 0.02 * span,
                        "{s}: a jump in feature {i}"
                    );
                }
            }
            let end = walk(s, SWEEP_SECONDS);
            for (x, y) in a.iter().zip(&end) {
                assert!((x - y).abs() < 1e-9, "{s}: the path is closed");
            }
        }
    }

    #[test]
    fn a_stop_walks_fine_tunes_plays_compares_and_moves_on() {
        let mut tour = DemoTour::new();
        let s0 = tour.scenario();
        assert_eq!(
            tour.tick(0.0, false, idle(Scenario::ALL[1])),
            vec![DemoAction::SetScenario(s0)]
        );
        let a = tour.tick(0.1, false, idle(s0));
        let b = tour.tick(3.0, false, idle(s0));
        assert!(matches!(&a[..], [DemoAction::SetFeatures(_)]));
        assert_ne!(a, b, "the features move");
        assert_eq!(
            tour.tick(SWEEP_SECONDS + 0.1, false, idle(s0)),
            vec![DemoAction::StartFineTune]
        );
        let running = StudioActivity {
            fine_tune_running: true,
            ..idle(s0)
        };
        assert!(tour.tick(13.0, false, running).is_empty());
        assert_eq!(tour.phase(), DemoPhase::FineTune, "waits for the run");
        assert!(tour.tick(20.0, false, idle(s0)).is_empty());
        assert_eq!(tour.phase(), DemoPhase::Play);
        assert!(
            tour.tick(20.0 + PLAY_SECONDS - 0.1, false, idle(s0))
                .is_empty()
        );
        assert_eq!(
            tour.tick(20.0 + PLAY_SECONDS + 0.1, false, idle(s0)),
            vec![DemoAction::StartCompare]
        );
        let comparing = StudioActivity {
            compare_running: true,
            ..idle(s0)
        };
        assert!(tour.tick(30.0, false, comparing).is_empty());
        assert!(tour.tick(40.0, false, idle(s0)).is_empty());
        assert_eq!((tour.stops(), tour.phase()), (1, DemoPhase::Sweep));
        assert_eq!(
            tour.tick(40.1, false, idle(s0)),
            vec![DemoAction::SetScenario(Scenario::ALL[1])]
        );
    }

    #[test]
    fn input_hands_control_to_the_presenter_until_a_minute_idle() {
        let mut tour = DemoTour::new();
        let s0 = tour.scenario();
        let _ = tour.tick(0.0, false, idle(s0));
        let _ = tour.tick(1.0, true, idle(s0));
        assert!(!tour.presenter_has_control(), "the click that started it");
        assert!(tour.tick(5.0, true, idle(s0)).is_empty());
        assert!(tour.presenter_has_control());
        assert!(tour.status().contains("paused"), "{}", tour.status());
        assert!(
            tour.tick(5.0 + IDLE_RESUME - 1.0, false, idle(s0))
                .is_empty()
        );
        assert!(
            tour.tick(30.0, true, idle(s0)).is_empty(),
            "new input: the minute starts again"
        );
        assert!(
            tour.tick(30.0 + IDLE_RESUME - 1.0, false, idle(s0))
                .is_empty()
        );
        let back = tour.tick(30.0 + IDLE_RESUME + 0.1, false, idle(s0));
        assert!(
            matches!(&back[..], [DemoAction::SetFeatures(_)]),
            "{back:?}"
        );
        assert!(!tour.presenter_has_control());
        assert_eq!(tour.phase(), DemoPhase::Sweep);
    }

    #[test]
    fn a_run_that_never_starts_or_never_ends_does_not_stop_the_tour() {
        let mut tour = DemoTour::new();
        let s0 = tour.scenario();
        let _ = tour.tick(0.0, false, idle(s0));
        let _ = tour.tick(SWEEP_SECONDS + 0.1, false, idle(s0));
        assert_eq!(tour.phase(), DemoPhase::FineTune);
        let _ = tour.tick(SWEEP_SECONDS + 3.0, false, idle(s0));
        assert_eq!(tour.phase(), DemoPhase::Play, "a run that never showed");
        let _ = tour.tick(SWEEP_SECONDS + 3.0 + PLAY_SECONDS + 0.1, false, idle(s0));
        assert_eq!(tour.phase(), DemoPhase::Compare);
        let t = SWEEP_SECONDS + 3.0 + PLAY_SECONDS + 0.1;
        let busy = StudioActivity {
            compare_running: true,
            ..idle(s0)
        };
        let _ = tour.tick(t + RUN_TIMEOUT + 1.0, false, busy);
        assert_eq!(
            (tour.stops(), tour.phase()),
            (1, DemoPhase::Sweep),
            "over time"
        );
    }
}
