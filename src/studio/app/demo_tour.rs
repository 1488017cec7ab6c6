//! The studio carrying out the demo tour ([`crate::studio::demo`]): each frame the tour hears
//! whether the presenter touched mouse or keys and what the studio is doing, and its actions
//! become the studio's own (a scenario switch, new task features, a fine-tune from the
//! prediction, a comparison), at the tour's short budget.

use super::super::demo::{DEMO_MAX_ITER, DemoAction, DemoTour, StudioActivity};
use super::StudioApp;

impl StudioApp {
    /// Starts the demo tour ("Demo tour", `studio --demo`) at its first stop.
    pub fn start_demo(&mut self) {
        self.demo = Some(DemoTour::new());
        self.notice =
            Some("demo tour: any input gives you control, a minute idle gives it back".into());
    }

    /// Stops the demo tour (its running fine-tune or comparison finishes as any other).
    pub fn stop_demo(&mut self) {
        self.demo = None;
    }

    /// The demo tour, while it runs.
    pub fn demo(&self) -> Option<&DemoTour> {
        self.demo.as_ref()
    }

    // the "Demo tour" toggle.
    pub(super) fn toggle_demo(&mut self) {
        if self.demo.is_some() {
            self.stop_demo();
        } else {
            self.start_demo();
        }
    }

    // one frame of the tour: hear the presenter, then do what the tour says.
    pub(super) fn tick_demo(&mut self, ui: &egui::Ui) {
        let Some(tour) = &mut self.demo else {
            return;
        };
        let (now, input) = ui.input(|i| (i.time, presenter_input(i)));
        let activity = StudioActivity {
            scenario: self.design.task().scenario,
            fine_tune_running: self.fine_tune.is_active(),
            compare_running: self.compare.as_ref().is_some_and(|c| c.is_running()),
        };
        for action in tour.tick(now, input, activity) {
            self.do_demo_action(action);
        }
        ui.ctx().request_repaint();
    }

    // one of the tour's actions, as the studio's buttons would do it.
    fn do_demo_action(&mut self, action: DemoAction) {
        match action {
            DemoAction::SetScenario(s) => self.report(|app| app.set_scenario(s)),
            DemoAction::SetFeatures(f) => self.report(|app| app.set_features(&f)),
            DemoAction::StartFineTune => {
                self.reset_design();
                self.with_demo_budget(|app| app.start_fine_tune());
            }
            DemoAction::StartCompare => self.with_demo_budget(|app| app.start_compare()),
        }
    }

    // run `start` from the prediction at the tour's budget; the designer's settings come back.
    fn with_demo_budget(&mut self, start: impl FnOnce(&mut Self)) {
        let saved = (
            self.settings.max_iter,
            self.settings.from_current,
            self.settings.stream,
        );
        self.settings.max_iter = DEMO_MAX_ITER;
        self.settings.from_current = true;
        self.settings.stream = false;
        start(self);
        (
            self.settings.max_iter,
            self.settings.from_current,
            self.settings.stream,
        ) = saved;
    }
}

// whether this frame holds the presenter's hand: a pointer moved or pressed, a key, a scroll.
fn presenter_input(i: &egui::InputState) -> bool {
    i.events.iter().any(|e| {
        matches!(
            e,
            egui::Event::PointerMoved(_)
                | egui::Event::PointerButton { .. }
                | egui::Event::Key { .. }
                | egui::Event::Text(_)
                | egui::Event::MouseWheel { .. }
                | egui::Event::Zoom(_)
                | egui::Event::Touch { .. }
        )
    })
}
