//! A run's best rollout as an animated GIF for slides and talks (issue 35 §3): `design --video
//! FILE` and the studio's "Export video" write the same file.
//!
//! The scene is staged exactly as the studio's viewport stages it (`Staging`: the deformed
//! finger, the objects, targets and goal ghost, contact points with force arrows and the
//! fingertip trail), seen by one camera that frames every frame of the rollout (so nothing leaves
//! the picture and the view does not jump), drawn by the viewport's projection and lighting into
//! a software canvas (`super::raster`) at twice the size and averaged down, and encoded by the
//! `gif` crate (each frame quantised to its own 256-colour palette), looping forever. Frames are
//! `VIDEO_FPS` per second of simulated time and play at that rate: real time.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use super::camera::OrbitCamera;
use super::design_state::design_model;
use super::error::StudioError;
use super::playback::Playback;
use super::raster::Canvas;
use super::staging::Staging;
use super::viewport::{BACKGROUND, Viewport, framing_bounds};
use crate::morph::{ComponentLibrary, NUM_PARAMS, finger_geometry};
use crate::task::Task;

/// Frames per second of simulated time (the GIF plays them at this rate).
pub(crate) const VIDEO_FPS: u32 = 25;
/// The size a video is made at unless another is asked for (pixels; 16:10, a slide's width).
pub const DEFAULT_VIDEO_SIZE: VideoSize = VideoSize {
    width: 640,
    height: 400,
};
/// Smallest and largest width or height accepted (pixels; GIF's own limit is 65535).
pub(crate) const VIDEO_SIDE_RANGE: (u32, u32) = (16, 4096);
// samples per output pixel along each axis (2: four samples averaged).
const SUPERSAMPLE: usize = 2;
// the gif crate's quantiser speed (1 best .. 30 fastest; 10 is its own default).
const QUANTISER_SPEED: i32 = 10;

/// The pixel size of a video, written `WIDTHxHEIGHT` (e.g. `640x400`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VideoSize {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl FromStr for VideoSize {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (lo, hi) = VIDEO_SIDE_RANGE;
        let (w, h) = s
            .split_once(['x', 'X'])
            .ok_or_else(|| format!("'{s}' is not WIDTHxHEIGHT (e.g. 640x400)"))?;
        let side = |v: &str, what: &str| -> Result<u32, String> {
            let n: u32 = v
                .trim()
                .parse()
                .map_err(|_| format!("'{s}': the {what} '{v}' is not a whole number"))?;
            if (lo..=hi).contains(&n) {
                Ok(n)
            } else {
                Err(format!(
                    "'{s}': the {what} {n} is outside {lo}..={hi} pixels"
                ))
            }
        };
        Ok(Self {
            width: side(w, "width")?,
            height: side(h, "height")?,
        })
    }
}

impl std::fmt::Display for VideoSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}", self.width, self.height)
    }
}

/// What [`write_rollout_video`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct VideoSummary {
    /// The file.
    pub path: PathBuf,
    /// Frames in it.
    pub frames: usize,
    /// Seconds it plays (the rollout's simulated time).
    pub seconds: f64,
    /// Its size.
    pub size: VideoSize,
}

/// Writes the rollout of controls `a` at morphology `p` on `task` (its own scene and object) as a
/// looping GIF of `size` to `path` (atomically: a failure leaves no partial file). Checking
/// whether `path` may be replaced is the caller's (the CLI's `--force`, the studio's dialog).
pub fn write_rollout_video(
    path: &Path,
    task: &Task,
    a: &[f64],
    p: &[f64; NUM_PARAMS],
    size: VideoSize,
) -> Result<VideoSummary, StudioError> {
    let fail = |reason: String| StudioError::Video {
        path: path.to_path_buf(),
        reason,
    };
    let playback = Playback::simulate(task, a, p, 0, f64::NAN)
        .map_err(|e| fail(format!("the rollout failed: {e}")))?;
    let mut staging = stage(task, p).map_err(|e| fail(e.to_string()))?;
    let times = frame_times(playback.duration());
    let camera = framing_camera(&mut staging, task, &playback, &times);
    let frames = render_frames(&mut staging, task, &playback, &times, camera, size);
    let bytes = encode_gif(&frames, size).map_err(|source| StudioError::WriteVideo {
        path: path.to_path_buf(),
        source,
    })?;
    crate::fs::write_atomic(path, &bytes).map_err(|e| StudioError::WriteVideo {
        path: path.to_path_buf(),
        source: gif::EncodingError::from(e),
    })?;
    Ok(VideoSummary {
        path: path.to_path_buf(),
        frames: frames.len(),
        seconds: playback.duration(),
        size,
    })
}

/// The studio's staged scene of design `p` on `task` (also what Compare shows of each arm).
pub(crate) fn stage(task: &Task, p: &[f64; NUM_PARAMS]) -> Result<Staging, StudioError> {
    let lib = ComponentLibrary::default_library()?;
    let geometry = finger_geometry(p, lib, &task.bounds)?;
    let design = design_model(task, p)?;
    let mut staging = Staging::default();
    staging.restage_from(task, &design, &geometry);
    Ok(staging)
}

// simulated times of the frames: every 1/VIDEO_FPS s from 0, and the last state.
fn frame_times(duration: f64) -> Vec<f64> {
    let dt = 1.0 / f64::from(VIDEO_FPS);
    let n = (duration / dt).floor() as usize;
    let mut times: Vec<f64> = (0..=n).map(|k| k as f64 * dt).collect();
    if duration - n as f64 * dt > 1e-9 {
        times.push(duration);
    }
    times
}

// one camera, as the studio's home camera frames a scene, around the union of every frame's bounds.
fn framing_camera(
    staging: &mut Staging,
    task: &Task,
    playback: &Playback,
    times: &[f64],
) -> OrbitCamera {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for &t in times {
        staging.assemble(task.scenario, Some((playback, t)));
        let (a, b) = staging.view.bounds;
        for k in 0..3 {
            lo[k] = lo[k].min(a[k]);
            hi[k] = hi[k].max(b[k]);
        }
    }
    framing_bounds(lo, hi)
}

// every frame's RGB bytes.
fn render_frames(
    staging: &mut Staging,
    task: &Task,
    playback: &Playback,
    times: &[f64],
    camera: OrbitCamera,
    size: VideoSize,
) -> Vec<Vec<u8>> {
    let (w, h) = (size.width as usize, size.height as usize);
    let mut viewport = Viewport::new(&staging.view);
    *viewport.camera_mut() = camera;
    times
        .iter()
        .map(|&t| {
            staging.assemble(task.scenario, Some((playback, t)));
            let mut canvas = Canvas::new(w, h, SUPERSAMPLE, BACKGROUND);
            viewport.draw_into(&staging.view, [w, h], &mut canvas);
            canvas.to_rgb()
        })
        .collect()
}

// the frames as a looping GIF, each shown 1/VIDEO_FPS s.
fn encode_gif(frames: &[Vec<u8>], size: VideoSize) -> Result<Vec<u8>, gif::EncodingError> {
    // sides are at most VIDEO_SIDE_RANGE.1, well inside u16.
    let (w, h) = (size.width as u16, size.height as u16);
    let mut bytes = Vec::new();
    {
        let mut encoder = gif::Encoder::new(&mut bytes, w, h, &[])?;
        encoder.set_repeat(gif::Repeat::Infinite)?;
        for rgb in frames {
            let mut frame = gif::Frame::from_rgb_speed(w, h, rgb, QUANTISER_SPEED);
            frame.delay = (100 / VIDEO_FPS) as u16;
            encoder.write_frame(&frame)?;
        }
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_bad_ones_say_why() {
        assert_eq!(
            "800x450".parse::<VideoSize>(),
            Ok(VideoSize {
                width: 800,
                height: 450
            })
        );
        assert_eq!(DEFAULT_VIDEO_SIZE.to_string(), "640x400");
        for (bad, says) in [
            ("800", "WIDTHxHEIGHT"),
            ("0x100", "outside"),
            ("100x99999", "outside"),
            ("abcx100", "not a whole number"),
        ] {
            let e = bad.parse::<VideoSize>().unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn frames_cover_the_rollout_at_the_frame_rate() {
        assert_eq!(frame_times(0.0), vec![0.0]);
        let t = frame_times(0.5);
        assert_eq!(t.len(), 14, "{t:?}");
        assert_eq!(*t.last().unwrap(), 0.5);
        let t = frame_times(0.51);
        assert_eq!(*t.last().unwrap(), 0.51);
        assert!(t.windows(2).all(|w| w[1] > w[0]));
    }
}
