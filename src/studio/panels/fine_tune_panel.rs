//! The fine-tune panel: where the run starts (the design on screen or P = 1), its iteration
//! limit, Fine-tune and Cancel, the progress line and the current start and phase (which start
//! was kept, at the end), streaming to Rerun and the result buttons (save, reopen, export).

use super::super::run_progress::{RunProgress, RunStatus};
use crate::record::Sink;

/// Label of the button that starts a fine-tune.
pub(crate) const FINE_TUNE: &str = "Fine-tune";
/// Label of the choice to start from the design on screen.
pub const FROM_DESIGN: &str = "from this design (task2morph)";
/// Label of the choice to start from P = 1.
pub const FROM_ONE: &str = "from P = 1 (diffhand)";
/// Label of the button that stops it.
pub(crate) const CANCEL: &str = "Cancel";
/// Label of the toggle that streams runs to Rerun.
pub(crate) const STREAM: &str = "Stream to Rerun";
/// Label of the button that saves the last result as JSON.
pub(crate) const SAVE_RESULT: &str = "Save result JSON";
/// Label of the button that reopens the result file named in the result file field.
pub(crate) const REOPEN_RESULT: &str = "Reopen result";
/// Label of the button that exports the design as OBJ + URDF.
pub(crate) const EXPORT: &str = "Export OBJ + URDF";
/// Label of the button that writes the last result's best rollout as an animated GIF.
pub(crate) const EXPORT_VIDEO: &str = "Export video (GIF)";

/// How a Rerun stream is opened.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub(crate) enum SinkKind {
    /// Save an `.rrd` file.
    #[default]
    Save,
    /// Spawn a viewer.
    Spawn,
    /// Connect to a running viewer.
    Connect,
}

/// The fine-tune settings the designer chooses (persisted between launches).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct FineTuneSettings {
    /// Start from the design on screen (task2morph) instead of P = 1 (diffhand).
    pub from_current: bool,
    /// L-BFGS-B iterations at most.
    pub max_iter: usize,
    /// Stream runs to Rerun.
    pub stream: bool,
    /// How.
    pub(crate) sink_kind: SinkKind,
    /// The `.rrd` file for `SinkKind::Save`.
    pub rrd_path: String,
    /// The viewer address for `SinkKind::Connect`.
    pub address: String,
    /// Where "Save result JSON" writes.
    pub result_path: String,
    /// Where "Export OBJ + URDF" writes.
    pub export_dir: String,
    /// Where "Export video (GIF)" writes.
    pub video_path: String,
    /// Its size, `WIDTHxHEIGHT` pixels.
    pub video_size: String,
}

impl Default for FineTuneSettings {
    fn default() -> Self {
        Self {
            from_current: true,
            max_iter: 100,
            stream: false,
            sink_kind: SinkKind::Save,
            rrd_path: "studio_run.rrd".into(),
            address: "127.0.0.1:9876".into(),
            result_path: "studio_result.json".into(),
            export_dir: "studio_design".into(),
            video_path: "studio_rollout.gif".into(),
            video_size: crate::studio::video::DEFAULT_VIDEO_SIZE.to_string(),
        }
    }
}

impl FineTuneSettings {
    /// The Rerun sink the settings choose (`None` when streaming is off).
    pub fn sink(&self) -> Option<Sink> {
        if !self.stream {
            return None;
        }
        Some(match self.sink_kind {
            SinkKind::Save => Sink::Save(self.rrd_path.clone().into()),
            SinkKind::Spawn => Sink::Spawn,
            SinkKind::Connect => Sink::Connect(self.address.clone()),
        })
    }
}

/// What the user did in the fine-tune panel this frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct FineTunePanelOutput {
    /// "Fine-tune" was clicked.
    pub start: bool,
    /// "Cancel" was clicked.
    pub cancel: bool,
    /// "Save result JSON" was clicked.
    pub save_result: bool,
    /// "Reopen result" was clicked.
    pub reopen: bool,
    /// "Export OBJ + URDF" was clicked.
    pub export: bool,
    /// "Export video (GIF)" was clicked.
    pub export_video: bool,
}

// draw the fine-tune controls and the progress line.
/// Draws the fine-tune panel: settings, buttons and the progress of `progress`; `has_result`
/// enables "Save result JSON".
pub(crate) fn fine_tune_panel_ui(
    ui: &mut egui::Ui,
    settings: &mut FineTuneSettings,
    progress: &RunProgress,
    has_result: bool,
) -> FineTunePanelOutput {
    let mut out = FineTunePanelOutput::default();
    ui.heading("Fine-tune");
    // one above the other: side by side they are wider than the panel, which cut the second
    // and widened every wrapped line under it past the panel's edge (issue 35 §5).
    ui.radio_value(&mut settings.from_current, true, FROM_DESIGN);
    ui.radio_value(&mut settings.from_current, false, FROM_ONE);
    let running = progress.is_running();
    // the buttons and the iteration limit on one row, so that the row the start choices took
    // does not push Fine-tune further down (below the window on Finger Reach's many sliders);
    // the status line under it says whether a run is running.
    ui.horizontal(|ui| {
        out.start = ui
            .add_enabled(!running, egui::Button::new(FINE_TUNE))
            .clicked();
        out.cancel = ui.add_enabled(running, egui::Button::new(CANCEL)).clicked();
        let label = ui.label("max iterations");
        ui.add(egui::DragValue::new(&mut settings.max_iter).range(1..=1000))
            .labelled_by(label.id);
    });
    ui.label(progress.summary());
    if let Some(line) = progress.phase_line() {
        ui.weak(line);
    }
    if let RunStatus::Failed(e) = &progress.status {
        ui.colored_label(ui.visuals().error_fg_color, e);
    }
    for w in &progress.warnings {
        ui.colored_label(ui.visuals().warn_fg_color, w);
    }
    ui.add_enabled_ui(!running, |ui| {
        ui.checkbox(&mut settings.stream, STREAM);
        if settings.stream {
            ui.horizontal_wrapped(|ui| {
                ui.radio_value(&mut settings.sink_kind, SinkKind::Save, "save .rrd");
                ui.radio_value(&mut settings.sink_kind, SinkKind::Spawn, "spawn viewer");
                ui.radio_value(&mut settings.sink_kind, SinkKind::Connect, "connect");
            });
            match settings.sink_kind {
                SinkKind::Save => {
                    labelled_text(ui, "recording file", &mut settings.rrd_path);
                }
                SinkKind::Connect => {
                    labelled_text(ui, "viewer address", &mut settings.address);
                }
                SinkKind::Spawn => {}
            }
        }
    });
    labelled_text(ui, "result file", &mut settings.result_path);
    ui.horizontal(|ui| {
        out.save_result = ui
            .add_enabled(has_result, egui::Button::new(SAVE_RESULT))
            .clicked();
        out.reopen = ui
            .button(REOPEN_RESULT)
            .on_hover_text(
                "restore the scenario, task, object and best design of this result file \
                 (the studio's or design --out's), its loss curve and its best rollout",
            )
            .clicked();
    });
    labelled_text(ui, "export folder", &mut settings.export_dir);
    out.export = ui.button(EXPORT).clicked();
    labelled_text(ui, "video file", &mut settings.video_path);
    labelled_text(ui, "video size", &mut settings.video_size);
    out.export_video = ui
        .add_enabled(has_result, egui::Button::new(EXPORT_VIDEO))
        .on_hover_text(
            "the last result's best rollout as a looping GIF, as design --video writes it",
        )
        .clicked();
    out
}

// a one-line text field with a label that is also its accessible name.
fn labelled_text(ui: &mut egui::Ui, label: &str, text: &mut String) {
    ui.horizontal(|ui| {
        let l = ui.label(label);
        ui.add(egui::TextEdit::singleline(text).desired_width(170.0))
            .labelled_by(l.id);
    });
}
