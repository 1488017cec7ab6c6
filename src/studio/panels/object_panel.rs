//! The object panel: a path field and "Load object..." that replaces the scenario's movable
//! object (Flip Box's box) by the convex hull of an OBJ file, as `design --object` does, and the
//! object file in use, with a button that puts the scene's own object back. A typed path, not a
//! file dialog: it works without a display and in tests.

/// Label of the button that loads the OBJ file named in the path field.
pub const LOAD_OBJECT: &str = "Load object...";
/// Label of the button that puts the scene's own object back in place of a loaded hull.
pub const SCENE_OBJECT: &str = "Scene's object";
/// Accessible name of the OBJ path field.
pub const OBJECT_PATH: &str = "object file (OBJ)";

/// What the user did in the object panel this frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct ObjectPanelOutput {
    /// "Load object..." was clicked (or Enter pressed in the path field).
    pub load: bool,
    /// "Scene's object" was clicked: the loaded hull gives way to the scene's own object.
    pub unload: bool,
}

// the path field, the load button and which object is in use.
/// Draws the OBJ path field (editing `path`), the "Load object..." button and the object in use
/// (`current`: the loaded file, `None` for the scene's own object).
pub(crate) fn object_panel_ui(
    ui: &mut egui::Ui,
    path: &mut String,
    current: Option<&std::path::Path>,
) -> ObjectPanelOutput {
    let mut out = ObjectPanelOutput::default();
    let label = ui.label(OBJECT_PATH).id;
    ui.horizontal(|ui| {
        let field = egui::TextEdit::singleline(path)
            .hint_text("assets/objects/hex_prism.obj")
            .desired_width(180.0);
        let response = ui.add(field).labelled_by(label);
        let entered = response.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        let clicked = ui
            .button(LOAD_OBJECT)
            .on_hover_text(
                "replace the movable object by the convex hull of this OBJ file (closed, \
                 outward oriented, convex), on the same hinge, fitted to the task's box",
            )
            .clicked();
        out.load = (clicked || entered) && !path.trim().is_empty();
    });
    match current {
        Some(p) => {
            ui.weak(format!("object: convex hull of {}", p.display()));
            out.unload = ui
                .button(SCENE_OBJECT)
                .on_hover_text("put the scene's own object back")
                .clicked();
        }
        None => {
            ui.weak("object: the scene's own");
        }
    }
    out
}
