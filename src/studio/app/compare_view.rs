//! The viewport's two scenes: the studio's own (the task being designed, its handles dragged,
//! its links picked), or while the Compare view is open on a comparison with a best rollout,
//! both arms' best rollouts side by side with their labels ([`CompareScene`]).

use super::super::compare_scene::{CompareScene, arm_label};
use super::super::viewport::{Viewport, ViewportOutput};
use super::{RightView, StudioApp};

impl StudioApp {
    // the compare scene when the Compare view shows one, else the studio's scene.
    pub(super) fn viewport_ui(&mut self, ui: &mut egui::Ui) -> ViewportOutput {
        let dt = f64::from(ui.input(|i| i.stable_dt)).min(0.1);
        let compare = self
            .compare
            .as_ref()
            .filter(|_| self.right_view == RightView::Compare);
        if let Some(c) = compare
            && self.compare_scene.update(c, dt)
        {
            let scene = &mut self.compare_scene;
            let pick = Default::default();
            // no handles: the comparison's task is fixed; clicks and drags only orbit.
            let _ = (scene.viewport).ui(ui, &scene.view, scene.revision, &[], &pick);
            paint_arm_labels(ui, scene);
            ui.ctx().request_repaint();
            return ViewportOutput::default();
        }
        let (view, revision) = (&self.staging.view, self.staging.revision);
        let (handles, pick) = (&self.staging.handles, &self.staging.pick);
        self.viewport.ui(ui, view, revision, handles, pick)
    }

    /// The viewport of the comparison's side-by-side scene and the scene (what the viewport
    /// shows while the Compare view is open on a comparison with a best rollout).
    pub fn compare_scene(&self) -> &CompareScene {
        &self.compare_scene
    }

    /// The compare scene's viewport.
    pub fn compare_viewport(&self) -> &Viewport {
        &self.compare_scene.viewport
    }
}

// each arm's name above its scene, kept inside the viewport.
fn paint_arm_labels(ui: &egui::Ui, scene: &CompareScene) {
    let r = scene.viewport.stats().rect;
    let rect = egui::Rect::from_min_max(egui::pos2(r[0], r[1]), egui::pos2(r[2], r[3]));
    let painter = ui.painter_at(rect);
    let font = egui::FontId::proportional(14.0);
    for (k, at) in scene.label_anchors(rect).into_iter().enumerate() {
        let Some(at) = at else { continue };
        let galley = painter.layout_no_wrap(arm_label(k), font.clone(), egui::Color32::WHITE);
        let size = galley.size();
        let min = egui::pos2(
            at.x.clamp(
                rect.left() + 4.0,
                (rect.right() - size.x - 4.0).max(rect.left()),
            ),
            (at.y - size.y - 6.0).clamp(rect.top() + 36.0, rect.bottom() - size.y - 4.0),
        );
        let bg = egui::Rect::from_min_size(min, size).expand(3.0);
        painter.rect_filled(bg, 3.0, egui::Color32::from_black_alpha(150));
        painter.galley(min, galley, egui::Color32::WHITE);
    }
}
