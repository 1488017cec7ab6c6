//! The studio's side panels, one per file.

pub mod design_panel;

pub use design_panel::{DesignPanelOutput, design_panel_ui};
