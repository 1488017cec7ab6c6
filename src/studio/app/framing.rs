//! The studio's camera on a fine-tune's best rollout (issue 35 §5; docs/studio.md, "What it
//! does": Playback): the finger and the object framed over the rollout's states, as the Compare
//! view frames its arms (`compare_scene`), so a grown finger swinging through its rollout never
//! ends out of view or the camera zoomed onto a part of it.

use super::super::compare_scene::FRAMING_STRIDE;
use super::super::geometry::union_bounds;
use super::StudioApp;

impl StudioApp {
    /// Frames the scene at its rest pose and at every [`FRAMING_STRIDE`]-th state (and the last)
    /// of the best rollout ([`super::super::viewport::Viewport::frame_bounds`]): the camera
    /// follows when at home or when the framing changed, and with `always` (a fine-tune ended)
    /// in any case, keeping the designer's yaw and pitch.
    pub(super) fn frame_rollout(&mut self, always: bool) {
        let scenario = self.scenario();
        self.staging.assemble(scenario, None);
        let mut all = self.staging.view.bounds;
        if let Some(pb) = &self.playback.best {
            let n = pb.num_states();
            for t in (0..n).step_by(FRAMING_STRIDE).chain([n.saturating_sub(1)]) {
                self.staging.assemble(scenario, Some((pb, t as f64 * pb.h)));
                all = union_bounds(Some(all), self.staging.view.bounds);
            }
        }
        // back to the frame shown.
        self.assemble();
        self.viewport.frame_bounds(all.0, all.1, always);
    }
}
