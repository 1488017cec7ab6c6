//! The playback bar under the viewport: whether the best rollout is shown (else the rest pose),
//! play/pause, the sim time slider, and which episode and loss the rollout is.

use super::super::playback::PlaybackState;

/// Label of the toggle that shows the best rollout instead of the rest pose.
pub(crate) const SHOW_PLAYBACK: &str = "Show best rollout";
/// Label of the play/pause button while paused.
pub(crate) const PLAY: &str = "Play";
/// Label of the play/pause button while playing.
pub(crate) const PAUSE: &str = "Pause";
/// Accessible label of the sim time slider.
pub(crate) const SIM_TIME: &str = "sim time";

// the toggle, play/pause, the slider and the rollout's line; the clock advances while shown.
/// Draws the playback bar of `state` and advances its clock by the frame time while shown (not
/// while the slider is dragged); returns whether [`SHOW_PLAYBACK`] was toggled.
pub(crate) fn playback_bar_ui(ui: &mut egui::Ui, state: &mut PlaybackState) -> bool {
    let dt = f64::from(ui.input(|i| i.stable_dt)).min(0.1);
    let Some(pb) = &state.best else {
        ui.weak("Playback: fine-tune to see the best rollout with its contacts.");
        return false;
    };
    let duration = pb.duration();
    let label = format!(
        "best rollout: episode {} · loss {:.1}",
        pb.episode + 1,
        pb.loss
    );
    let mut show = state.show;
    let mut time = state.player.time;
    let player = &mut state.player;
    ui.horizontal(|ui| {
        ui.checkbox(&mut show, SHOW_PLAYBACK);
        let text = if player.playing { PAUSE } else { PLAY };
        if ui.button(text).clicked() {
            player.playing = !player.playing;
        }
        ui.add(
            egui::Slider::new(&mut time, 0.0..=duration)
                .text(SIM_TIME)
                .suffix(" s")
                .fixed_decimals(3),
        );
        ui.label(label);
    });
    let scrubbed = time != player.time;
    player.time = time;
    if show && !scrubbed {
        player.advance(dt, duration);
    }
    if show && player.playing {
        ui.ctx().request_repaint();
    }
    let toggled = show != state.show;
    state.show = show;
    toggled
}
