//! The studio's panels (side, right and the playback bar), one per file.

pub mod compare_panel;
pub mod design_panel;
pub mod fine_tune_panel;
pub mod history_bar;
pub mod mapping_panel;
pub mod object_panel;
pub mod playback_bar;
pub mod plot_style;
pub mod plots_panel;
pub mod replace_dialog;
pub mod task_panel;

pub use compare_panel::{ComparePanelOutput, compare_panel_ui};
pub use design_panel::{DesignPanelOutput, design_panel_ui};
pub use fine_tune_panel::{FineTunePanelOutput, FineTuneSettings, SinkKind, fine_tune_panel_ui};
pub use history_bar::{HistoryBarOutput, history_bar_ui};
pub use mapping_panel::{TruthState, TruthView, mapping_panel_ui};
pub use object_panel::{ObjectPanelOutput, object_panel_ui};
pub use playback_bar::playback_bar_ui;
pub use plots_panel::plots_panel_ui;
pub use replace_dialog::replace_dialog_ui;
pub use task_panel::{TaskPanelOutput, task_panel_ui};
