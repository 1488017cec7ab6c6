//! The studio soak (issue 35 §4; docs/studio.md, "Budgets"), shared by the test
//! (`studio_soak`, a short soak) and the bench (`benches/soak.rs`, `cargo bench --bench soak`):
//! seeded random interactions driven through the UI as the other studio tests drive it (clicks
//! and slider values by accessibility label, drags on the viewport's task handles): task drags and
//! slider moves, scenario switches, design edits, fine-tunes started and cancelled, the Mapping
//! view with its ground truth, comparisons started and cancelled, undo and redo, object loads and
//! the scene's object back, orbits. Then the checks:
//!
//! - no panic (the UI thread's would fail the run; a worker's arrives as a message, watched);
//! - the process's resident memory (`VmRSS` of /proc/self/status: what the machine pays, egui's
//!   caches, the allocator's arenas and every worker's buffers included, not only live heap) at
//!   the end within `soak_report::MEMORY_RATIO` of its size after the warm-up, both measured with the studio
//!   idle;
//! - the process's threads (`Threads` of /proc/self/status) back to their idle count, and the
//!   studio's own registry ([`task2morph::studio::workers`]): no worker running, every thread it
//!   spawned joined (none detached), and some of them were cancelled runs;
//! - the frame time while a fine-tune and a ground-truth sweep both run: median at most
//!   `FRAME_MEDIAN_MS`, 99th percentile at most `FRAME_P99_MS`. A frame is the harness's
//!   `step()` (the studio's `ui`, egui's layout, AccessKit) and the tessellation of what it
//!   painted: egui's CPU frame, not a GPU upload or present (kittest has none). Each frame is
//!   timed twice: its wall time (what a person waits: the bench's bar) and the UI thread's CPU
//!   time (`CLOCK_THREAD_CPUTIME_ID`: what the frame costs, whatever else shares the cores: the
//!   test's bar, since CI and this machine run other builds beside it; `soak_report::FrameClock`).
//!
//! The process's memory and threads are the soak's only when it has the process to itself:
//! the test runs it in a child process (`studio_soak`), the bench is its own binary.

// shared by the test and the bench (`#[path]`), each of which uses a part of it.
#![allow(dead_code)]

use std::time::{Duration, Instant};

use super::soak_report::{SoakReport, process_status, thread_cpu_ms};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use task2morph::morph::{NUM_PARAMS, param_label};
use task2morph::studio::StudioApp;
use task2morph::studio::StudioQueries;
use task2morph::studio::panels::object_panel::{LOAD_OBJECT, SCENE_OBJECT};
use task2morph::studio::run_progress::RunStatus;
use task2morph::task::Scenario;

/// How long and how hard to soak.
#[derive(Clone, Debug)]
pub struct SoakConfig {
    /// Wall time of the whole soak (warm-up included).
    pub duration: Duration,
    /// Wall time of the warm-up, after which memory and threads are first measured.
    pub warm_up: Duration,
    /// The seed of the interactions.
    pub seed: u64,
    /// L-BFGS-B iterations of a fine-tune or compare arm the soak starts.
    pub max_iter: usize,
    /// L-BFGS-B iterations of each ground-truth search.
    pub truth_max_iter: usize,
    /// Frames to let pass after an interaction (at most; fewer at random).
    pub frames_per_action: usize,
    /// The frame period the soak paces itself to (a window's vsync; the workers get the rest).
    pub frame_period: Duration,
    /// Wall time of the closing phase with a fine-tune and a ground-truth sweep running at once
    /// (the frame bars; such frames met on the way count too).
    pub busy: Duration,
    /// Interactions of the warm-up and of the whole soak, instead of wall times (the test: the
    /// same interactions however fast the machine).
    pub actions: Option<(usize, usize)>,
}

impl SoakConfig {
    /// A soak of `duration` (wall), its first minute (or first third, when shorter) the warm-up.
    pub fn new(duration: Duration, seed: u64) -> Self {
        Self {
            duration,
            warm_up: Duration::from_secs(60).min(duration / 3),
            seed,
            max_iter: 6,
            truth_max_iter: 3,
            frames_per_action: 12,
            frame_period: Duration::from_millis(16),
            busy: Duration::from_secs(5).min(duration / 4),
            actions: None,
        }
    }

    /// A soak of `total` seeded interactions, the first `warm_up` of them the warm-up, then
    /// `busy` of a fine-tune and a ground-truth sweep at once.
    pub fn with_actions(warm_up: usize, total: usize, busy: Duration, seed: u64) -> Self {
        Self {
            actions: Some((warm_up, total)),
            busy,
            ..Self::new(Duration::from_secs(60), seed)
        }
    }
}

// the kinds of interaction and their weights.
const ACTIONS: [(&str, u32); 14] = [
    ("task slider", 14),
    ("handle drag", 12),
    ("design slider", 6),
    ("scenario switch", 6),
    ("fine-tune", 10),
    ("cancel fine-tune", 6),
    ("mapping view", 6),
    ("mapping feature", 4),
    ("plots view", 4),
    ("compare", 5),
    ("cancel compare", 3),
    ("undo", 6),
    ("redo", 4),
    ("object", 4),
];

/// Runs the soak of `config` on a fresh studio and reports what it measured.
pub fn soak(config: &SoakConfig) -> SoakReport {
    let mut s = Soak::new(config);
    // the opening: one of each kind of worker before the warm-up's end, so the threads counted
    // idle include the pools those start (rayon's).
    s.act("fine-tune");
    s.frames_while(200, |a| a.progress().is_running());
    s.act("mapping view");
    s.frames(40);
    s.act("compare");
    s.frames(20);
    let (warm_up, total) = match config.actions {
        Some((w, t)) => (Until::Actions(w), Until::Actions(t)),
        None => (
            Until::Wall(config.warm_up),
            Until::Wall(config.duration.saturating_sub(config.busy)),
        ),
    };
    s.until(warm_up);
    s.quiesce();
    let base = process_status();
    s.until(total);
    s.busy();
    s.quiesce();
    let end = process_status();
    let mut r = s.report;
    r.rss_kb = (base.0, end.0);
    r.threads = (base.1, end.1);
    r.workers = s.h.state().worker_stats();
    r.seconds = s.t0.elapsed().as_secs_f64();
    r
}

// when a stretch of random interactions ends.
#[derive(Clone, Copy)]
enum Until {
    // this wall time since the start.
    Wall(Duration),
    // this many random interactions since the start.
    Actions(usize),
}

// the soak in progress.
struct Soak {
    h: Harness<'static, StudioApp>,
    rng: ChaCha8Rng,
    config: SoakConfig,
    report: SoakReport,
    t0: Instant,
    object: String,
    // the interaction under way or last done.
    last: &'static str,
    // random interactions drawn so far.
    drawn: usize,
}

impl Soak {
    fn new(config: &SoakConfig) -> Self {
        let mut h = Harness::builder()
            .with_size(egui::vec2(1280.0, 800.0))
            .build_eframe(|_cc| StudioApp::new().expect("the studio opens"));
        h.run_steps(4);
        {
            let app = h.state_mut();
            app.settings_mut().max_iter = config.max_iter;
            app.mapping_truth_mut().max_iter = Some(config.truth_max_iter);
        }
        let object = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/objects/hex_prism.obj");
        Self {
            h,
            rng: ChaCha8Rng::seed_from_u64(config.seed),
            config: config.clone(),
            report: SoakReport::default(),
            t0: Instant::now(),
            object: object.into(),
            last: "opening",
            drawn: 0,
        }
    }

    // random interactions until `end`.
    fn until(&mut self, end: Until) {
        let total: u32 = ACTIONS.iter().map(|(_, w)| w).sum();
        loop {
            let more = match end {
                Until::Wall(at) => self.t0.elapsed() < at,
                Until::Actions(n) => self.drawn < n,
            };
            if !more {
                break;
            }
            self.drawn += 1;
            let mut pick = self.rng.random_range(0..total);
            let kind = ACTIONS
                .iter()
                .find(|(_, w)| {
                    let hit = pick < *w;
                    pick = pick.saturating_sub(*w);
                    hit
                })
                .map_or("task slider", |(k, _)| k);
            self.act(kind);
            let n = self.rng.random_range(1..=self.config.frames_per_action);
            self.frames(n);
            let t = self.t0.elapsed().as_secs_f64();
            let every = self.config.duration.as_secs_f64() / 10.0;
            if (self.report.rss_trace.last()).is_none_or(|(at, _)| t >= at + every) {
                self.report.rss_trace.push((t, process_status().0));
            }
        }
    }

    // one interaction through the UI; counted when it found what it acts on.
    fn act(&mut self, kind: &'static str) {
        self.last = kind;
        let done = match kind {
            "task slider" => self.task_slider(),
            "handle drag" => self.handle_drag(),
            "design slider" => self.design_slider(),
            "scenario switch" => {
                let s = Scenario::ALL[self.rng.random_range(0..Scenario::ALL.len())];
                self.click_label(s.title())
            }
            "fine-tune" => self.click(Role::Button, "Fine-tune"),
            "cancel fine-tune" => self.cancel_fine_tune(),
            "mapping view" => self.click_label("Mapping"),
            "mapping feature" => self.mapping_feature(),
            "plots view" => {
                self.count_truth_cancel();
                self.click_label("Plots")
            }
            "compare" => self.click_label("Compare") && self.click(Role::Button, "Start compare"),
            "cancel compare" => self.cancel_compare(),
            "undo" => self.click(Role::Button, "Undo"),
            "redo" => self.click(Role::Button, "Redo"),
            _ => self.object(),
        };
        if done {
            *self.report.actions.entry(kind).or_default() += 1;
        }
    }

    fn task_slider(&mut self) -> bool {
        let features = self.h.state().scenario().features();
        let f = &features[self.rng.random_range(0..features.len())];
        let v = self.rng.random_range(f.range.0..=f.range.1);
        self.set_slider(f.description, v)
    }

    fn design_slider(&mut self) -> bool {
        let k = self.rng.random_range(0..NUM_PARAMS);
        let b = self.h.state().bounds();
        let v = self.rng.random_range(b.lower[k]..=b.upper[k]);
        self.set_slider(&param_label(k), v)
    }

    fn set_slider(&mut self, label: &str, value: f64) -> bool {
        let Some(n) = self.h.query_by_role_and_label(Role::Slider, label) else {
            return false;
        };
        n.set_value_accesskit(value);
        self.frame();
        true
    }

    // press on a task handle, move it in six frames by up to 80 points, let go.
    fn handle_drag(&mut self) -> bool {
        let handles = &self.h.state().last_frame_stats().task_handles;
        if handles.is_empty() {
            return false;
        }
        let p = handles[self.rng.random_range(0..handles.len())];
        let from = egui::pos2(p[0], p[1]);
        let by = egui::vec2(
            self.rng.random_range(-80.0..80.0),
            self.rng.random_range(-80.0..80.0),
        );
        self.h.hover_at(from);
        self.frame();
        self.h.drag_at(from);
        self.frame();
        for k in 1..=6 {
            self.h.hover_at(from + by * (k as f32 / 6.0));
            self.frame();
        }
        self.h.drop_at(from + by);
        self.frame();
        true
    }

    fn mapping_feature(&mut self) -> bool {
        if !self.click_label("Mapping") {
            return false;
        }
        let Some(combo) = self
            .h
            .query_by_role_and_label(Role::ComboBox, "mapping feature")
        else {
            return false;
        };
        combo.click();
        self.frame();
        let features = self.h.state().scenario().features();
        let f = features[self.rng.random_range(0..features.len())].description;
        self.count_truth_cancel();
        // the picker's option, not the task slider of the same name.
        let slider = (self.h.query_by_role_and_label(Role::Slider, f)).map(|n| n.rect());
        let option = (self.h.query_all_by_label(f)).find(|n| Some(n.rect()) != slider);
        let Some(option) = option else { return false };
        option.click();
        self.frame();
        true
    }

    // Flip Box's box becomes the hexagonal prism's hull, or the scene's own box comes back.
    fn object(&mut self) -> bool {
        if self.h.state().object_file().is_some() {
            return self.click(Role::Button, SCENE_OBJECT);
        }
        let path = self.object.clone();
        self.h.state_mut().set_object_path(&path);
        self.frame();
        self.click(Role::Button, LOAD_OBJECT)
    }

    fn cancel_fine_tune(&mut self) -> bool {
        let running = self.h.state().progress().is_running();
        if running && self.click(Role::Button, "Cancel") {
            self.report.cancelled += 1;
            return true;
        }
        false
    }

    fn cancel_compare(&mut self) -> bool {
        let running = self.h.state().compare().is_some_and(|c| c.is_running());
        if running && self.click_label("Compare") && self.click(Role::Button, "Cancel compare") {
            self.report.cancelled += 2;
            return true;
        }
        false
    }

    // a ground-truth sweep running is cancelled by what comes next (a hidden view, a feature).
    fn count_truth_cancel(&mut self) {
        if self.h.state().mapping_truth().is_running() {
            self.report.cancelled += 1;
        }
    }

    // click the widget of `role` labelled `label` through AccessKit (it may be scrolled out of
    // the side panel's view); whether there was one.
    fn click(&mut self, role: Role, label: &str) -> bool {
        let Some(n) = self.h.query_by_role_and_label(role, label) else {
            return false;
        };
        n.click_accesskit();
        self.frame();
        true
    }

    // click the (only) widget labelled `label` with the pointer (a tab, a scenario).
    fn click_label(&mut self, label: &str) -> bool {
        let Some(n) = self.h.query_by_label(label) else {
            return false;
        };
        n.click();
        self.frame();
        true
    }

    // `n` frames.
    fn frames(&mut self, n: usize) {
        for _ in 0..n {
            self.frame();
        }
    }

    // frames while `busy` holds, at most `n`.
    fn frames_while(&mut self, n: usize, busy: impl Fn(&StudioApp) -> bool) {
        for _ in 0..n {
            if !busy(self.h.state()) {
                return;
            }
            self.frame();
        }
    }

    // one timed frame, paced to the frame period; a worker's panic message is noted.
    fn frame(&mut self) {
        let app = self.h.state();
        let busy = app.progress().is_running() && app.mapping_truth().is_running();
        let (t0, c0) = (Instant::now(), thread_cpu_ms());
        self.h.step();
        let shapes = self.h.output().shapes.clone();
        let ppp = self.h.output().pixels_per_point;
        std::hint::black_box(self.h.ctx.tessellate(shapes, ppp));
        let (dt, cpu) = (t0.elapsed(), thread_cpu_ms() - c0);
        let ms = dt.as_secs_f64() * 1e3;
        self.report.frames += 1;
        self.report.frame_ms.push(ms);
        self.report.frame_cpu_ms.push(cpu);
        if busy {
            self.report.busy_ms.push(ms);
            self.report.busy_cpu_ms.push(cpu);
        }
        let slowest = &mut self.report.slowest;
        if slowest.len() < 8 || slowest.last().is_some_and(|s| s.0 < cpu) {
            slowest.push((cpu, self.last, busy));
            slowest.sort_by(|a, b| b.0.total_cmp(&a.0));
            slowest.truncate(8);
        }
        let app = self.h.state();
        let failed = match &app.progress().status {
            RunStatus::Failed(e) => Some(e.as_str()),
            _ => None,
        };
        let said = [app.error(), app.notice(), failed];
        for m in said.into_iter().flatten() {
            if m.contains("panicked") && !self.report.panics.iter().any(|p| p == m) {
                self.report.panics.push(m.to_string());
            }
        }
        if let Some(rest) = self.config.frame_period.checked_sub(dt) {
            std::thread::sleep(rest);
        }
    }

    // a fine-tune and a ground-truth sweep at once, for the config's `busy` (the frame bars).
    fn busy(&mut self) {
        self.h.state_mut().settings_mut().max_iter = 1000;
        self.h.state_mut().mapping_truth_mut().max_iter = Some(50);
        self.act("plots view");
        self.act("cancel fine-tune");
        self.act("cancel compare");
        self.frames_while(1000, |a| {
            a.progress().is_running() || a.compare().is_some_and(|c| c.is_running())
        });
        self.act("mapping view");
        self.act("fine-tune");
        let t0 = Instant::now();
        while t0.elapsed() < self.config.busy {
            let app = self.h.state();
            if !(app.progress().is_running() || app.mapping_truth().is_running()) {
                break;
            }
            self.frame();
        }
        self.h.state_mut().settings_mut().max_iter = self.config.max_iter;
        (self.h.state_mut().mapping_truth_mut()).max_iter = Some(self.config.truth_max_iter);
    }

    // every run cancelled through the UI, the Mapping view hidden, then frames until the
    // studio's registry says no worker runs and each was joined.
    fn quiesce(&mut self) {
        self.cancel_fine_tune();
        self.cancel_compare();
        self.act("plots view");
        let t0 = Instant::now();
        loop {
            // a restart due after a task change is no worker yet: Cancel ends it too.
            if self.h.state().restart_pending() {
                self.click(Role::Button, "Cancel");
            }
            if self.h.state().worker_stats().is_idle() {
                return;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(120),
                "the workers did not end: {:?}",
                self.h.state().worker_stats()
            );
            self.frame();
        }
    }
}
