//! The studio's camera on a fine-tune's best rollout (issue 35 §5; docs/studio.md, "What it
//! does": Playback): the finger and the object framed over the rollout's states, as the Compare
//! view frames its arms (`compare_scene`), so a grown finger swinging through its rollout never
//! ends out of view or the camera zoomed onto a part of it.

use super::super::compare_scene::FRAMING_STRIDE;
use super::super::geometry::union_bounds;
use super::StudioApp;

/// States of a rollout the framing looks at, at most (each is an assembled scene, on the UI
/// thread: Finger Reach's 601 states would be 61 at [`FRAMING_STRIDE`]).
const FRAMING_STATES: usize = 12;

impl StudioApp {
    /// Frames the scene at its rest pose and at every [`FRAMING_STRIDE`]-th state (fewer when
    /// there are more than [`FRAMING_STATES`], and the last) of the best rollout
    /// ([`super::super::viewport::Viewport::frame_bounds`]): the camera follows when at home, and
    /// with `always` (a fine-tune ended) in any case, keeping the designer's yaw and pitch.
    pub(super) fn frame_rollout(&mut self, always: bool) {
        let scenario = self.scenario();
        self.staging.assemble(scenario, None);
        let mut all = self.staging.view.bounds;
        if let Some(pb) = &self.playback.best {
            let n = pb.num_states();
            let stride = FRAMING_STRIDE.max(n.div_ceil(FRAMING_STATES));
            for t in (0..n).step_by(stride).chain([n.saturating_sub(1)]) {
                self.staging.assemble(scenario, Some((pb, t as f64 * pb.h)));
                all = union_bounds(Some(all), self.staging.view.bounds);
            }
        }
        // back to the frame shown.
        self.assemble();
        self.viewport.frame_bounds(all.0, all.1, always);
    }
}
