//! The layout of the studio's side panels: the left panel (task, design and fine-tune panels,
//! and what their outputs change) and the right panel (run plots, mapping or compare).

use super::super::panels::{
    compare_panel_ui, design_panel_ui, fine_tune_panel_ui, object_panel_ui, plots_panel_ui,
    task_panel_ui,
};
use super::{PANEL_WIDTH, RightView, StudioApp};

impl StudioApp {
    // the left panel: task, design and fine-tune.
    pub(super) fn side_panel_ui(&mut self, ui: &mut egui::Ui) {
        let mut scenario = self.scenario();
        let mut features = self.design.task().features.clone();
        let mut p = *self.design.design();
        let predicted = *self.design.predicted();
        let mut manual = self.design.manual;
        let has_result = self.fine_tune.result.is_some();
        let panel = egui::Panel::left("side_panel").resizable(false);
        let (task_out, object_out, design_out, tune_out) = (panel.exact_size(PANEL_WIDTH))
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .show(ui, |ui| {
                        let task_out = task_panel_ui(ui, &mut scenario, &mut features);
                        let object_out = (self.design.has_movable_object()).then(|| {
                            let current = self.design.object_file();
                            object_panel_ui(ui, &mut self.object_path, current)
                        });
                        ui.separator();
                        let (spread, bounds) = (self.design.spread(), self.design.bounds());
                        let highlight = self.highlighted_params();
                        let selected = self.selected_link_name();
                        let design_out = design_panel_ui(
                            ui,
                            &mut p,
                            &predicted,
                            &predicted,
                            spread,
                            &mut manual,
                            bounds,
                            (selected.as_deref(), &highlight),
                        );
                        ui.weak(self.design.source().message());
                        for w in &self.staging.warnings {
                            ui.colored_label(ui.visuals().warn_fg_color, format!("warning: {w}"));
                        }
                        if let Some(e) = &self.error {
                            ui.colored_label(ui.visuals().error_fg_color, e);
                        }
                        ui.separator();
                        let progress = &self.fine_tune.progress;
                        let tune_out =
                            fine_tune_panel_ui(ui, &mut self.settings, progress, has_result);
                        if let Some(n) = &self.notice {
                            ui.label(n);
                        }
                        ui.separator();
                        let st = self.viewport.stats();
                        ui.weak(format!(
                            "{} bodies · {} of {} triangles drawn · update {:.1} ms",
                            self.design.geometry().bodies.len(),
                            st.triangles_drawn,
                            st.triangles_total,
                            self.design.timing().total_ms()
                        ));
                        (task_out, object_out, design_out, tune_out)
                    })
                    .inner
            })
            .inner;
        self.design.manual = manual;
        if task_out.scenario_changed {
            self.report(|app| app.set_scenario(scenario));
        } else if task_out.reset {
            self.report(|app| app.set_features(&scenario.default_task()));
        } else if task_out.features_changed && features != self.design.task().features {
            self.report(|app| app.set_features(&features));
        }
        if object_out.is_some_and(|o| o.load) {
            let path = std::path::PathBuf::from(self.object_path.trim());
            self.load_object(&path);
        } else if object_out.is_some_and(|o| o.unload) {
            self.unload_object();
        }
        if design_out.reset {
            self.reset_design();
        } else if design_out.changed && p != *self.design.design() {
            self.report(|app| app.set_design(p));
        } else if design_out.manual_toggled && !manual {
            self.reset_design();
        }
        if tune_out.start {
            self.start_fine_tune();
        }
        if tune_out.cancel {
            self.cancel_fine_tune();
        }
        if tune_out.save_result {
            self.save_result();
        }
        if tune_out.reopen {
            let path = std::path::PathBuf::from(self.settings.result_path.trim());
            self.reopen_result(&path);
        }
        if tune_out.export {
            self.export_design();
        }
        if tune_out.export_video {
            self.export_video();
        }
    }

    // the tabs and the chosen view: run plots, mapping or compare.
    pub(super) fn right_panel_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            for v in RightView::ALL {
                ui.selectable_value(&mut self.right_view, v, v.label());
            }
        });
        ui.separator();
        match self.right_view {
            RightView::Plots => plots_panel_ui(ui, &self.fine_tune.progress),
            RightView::Mapping => self.mapping.ui(ui, &mut self.design),
            RightView::Compare => {
                let out = compare_panel_ui(ui, self.compare.as_ref(), self.settings.max_iter);
                if out.start {
                    self.start_compare();
                }
                if out.cancel {
                    self.cancel_compare();
                }
            }
        }
    }
}
