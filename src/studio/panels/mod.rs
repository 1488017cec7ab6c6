//! The studio's panels (side, right and the playback bar), one per file.

pub(crate) mod compare_panel;
pub mod design_panel;
pub mod fine_tune_panel;
pub(crate) mod history_bar;
pub mod mapping_panel;
pub mod object_panel;
pub(crate) mod playback_bar;
pub(crate) mod plot_style;
pub(crate) mod plots_panel;
pub(crate) mod replace_dialog;
pub(crate) mod task_panel;

pub(crate) use compare_panel::compare_panel_ui;
pub(crate) use design_panel::design_panel_ui;
pub(crate) use fine_tune_panel::{FineTuneSettings, fine_tune_panel_ui};
pub(crate) use history_bar::history_bar_ui;
pub(crate) use mapping_panel::{TruthState, TruthView, mapping_panel_ui};
pub(crate) use object_panel::object_panel_ui;
pub(crate) use playback_bar::playback_bar_ui;
pub(crate) use plots_panel::plots_panel_ui;
pub(crate) use replace_dialog::replace_dialog_ui;
pub(crate) use task_panel::task_panel_ui;
