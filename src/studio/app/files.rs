//! What the studio writes and reads: "Save result JSON" (asking before it replaces a file),
//! "Reopen result" and `studio --from` (scenario, task, object and best design restored, the
//! loss curve in Plots, the best rollout playing), "Export OBJ + URDF", and "Export video (GIF)"
//! (the last result's best rollout, written on its own thread as `design --video` writes it).

use std::path::{Path, PathBuf};

use super::super::error::StudioError;
use super::super::playback::{Playback, Player};
use super::super::result_file::{SavedResult, result_json};
use super::super::run_progress::RunProgress;
use super::undo::DesignSnapshot;
use super::{RightView, StudioApp};

impl StudioApp {
    /// Saves the last result as JSON to the chosen file (atomically); an existing file is only
    /// replaced once the designer says so ([`Self::answer_replace`]).
    pub fn save_result(&mut self) {
        if self.fine_tune.result.is_none() {
            return;
        }
        let path = PathBuf::from(self.settings.result_path.trim());
        if path.exists() {
            self.pending_replace = Some(path);
        } else {
            self.write_result(&path);
        }
    }

    /// The existing file "Save result JSON" asks about replacing, while it asks.
    pub fn pending_replace(&self) -> Option<&Path> {
        self.pending_replace.as_deref()
    }

    /// The answer to "replace it?": `true` writes the result over the file, `false` keeps it.
    pub fn answer_replace(&mut self, replace: bool) {
        let Some(path) = self.pending_replace.take() else {
            return;
        };
        if replace {
            self.write_result(&path);
        } else {
            self.notice = Some(format!("kept {}: the result was not saved", path.display()));
        }
    }

    // the last result and where it came from, written atomically to `path`.
    fn write_result(&mut self, path: &Path) {
        let Some(r) = &self.fine_tune.result else {
            return;
        };
        let outcome = result_json(r, self.fine_tune.result_object.as_deref())
            .map_err(|e| e.to_string())
            .and_then(|text| {
                crate::fs::write_atomic(path, text.as_bytes()).map_err(|e| e.to_string())
            });
        self.notice = Some(match outcome {
            Ok(()) => format!("wrote {}", path.display()),
            Err(e) => format!("could not write {}: {e}", path.display()),
        });
    }

    /// Reopens the result file `path` (what "Reopen result" does with the result file field, and
    /// `studio --from`): its scenario, task, object and best design, its loss curve in Plots and
    /// its best rollout playing. A missing, bad or unfitting file is one line in the status and
    /// changes nothing.
    pub fn reopen_result(&mut self, path: &Path) {
        self.notice = Some(match self.reopen(path) {
            Ok(line) => line,
            Err(e) => format!("could not reopen: {e}"),
        });
    }

    // read, check against its task, restore, then the plots and the playback.
    fn reopen(&mut self, path: &Path) -> Result<String, StudioError> {
        let r = SavedResult::read(path)?;
        let scenario = r.scenario_of(path)?;
        r.checked_task(path)?;
        let before = self.snapshot();
        let target = DesignSnapshot {
            scenario,
            features: r.task.clone(),
            object: r.object_file().map(Path::to_path_buf),
            p: r.best_morph,
            manual: false,
        };
        if let Err(e) = self.restore(&target) {
            let _ = self.restore(&before);
            return Err(StudioError::ResultMismatch {
                path: path.to_owned(),
                reason: e.to_string(),
            });
        }
        self.cancel_compare();
        self.fine_tune.clear(scenario);
        let file = path.display().to_string();
        self.fine_tune.progress = RunProgress::reopened(scenario, &r, &file);
        self.right_view = RightView::Plots;
        let mut line = format!(
            "reopened {file}: {scenario} ({}), best loss {:.4} at episode {}",
            r.method, r.best_loss, r.best_episode
        );
        let (controls, p) = (&r.best_controls, &r.best_morph);
        match Playback::simulate(self.design.task(), controls, p, r.best_episode, r.best_loss) {
            Ok(pb) => {
                self.playback.best = Some(pb);
                self.playback.show = true;
                self.playback.player = Player::default();
            }
            Err(e) => line.push_str(&format!("; its rollout could not be replayed: {e}")),
        }
        self.assemble();
        if let Some(note) = r.version_note() {
            line.push_str(&format!(" ({note})"));
        }
        Ok(line)
    }

    /// Exports the current design (OBJ meshes + URDF) to the chosen folder.
    pub fn export_design(&mut self) {
        let dir = PathBuf::from(&self.settings.export_dir);
        let (p, lib, bounds) = (
            self.design.design(),
            self.design.lib(),
            self.design.bounds(),
        );
        self.notice = Some(match crate::morph::export_finger(p, lib, bounds, &dir) {
            Ok(_) => format!("exported the design to {}", dir.display()),
            Err(e) => format!("could not export to {}: {e}", dir.display()),
        });
    }

    /// Writes the last result's best rollout as a looping GIF to the video file (on its own
    /// thread, as `design --video` does; [`crate::studio::video`]). Never replaces a file: an
    /// existing one is kept and the status says so. A result of another task than the one on
    /// screen, a bad size or a video already being written is one line in the status.
    pub fn export_video(&mut self) {
        self.notice = Some(match self.start_video_export() {
            Ok(path) => format!("writing the video {} ...", path.display()),
            Err(why) => format!("no video written: {why}"),
        });
    }

    /// Whether "Export video (GIF)" is still writing.
    pub fn video_export_running(&self) -> bool {
        self.video_export.is_some()
    }

    // check, then start the video's thread; the path it writes.
    fn start_video_export(&mut self) -> Result<PathBuf, String> {
        use crate::studio::video::{VideoSize, write_rollout_video};
        if self.video_export.is_some() {
            return Err("a video is still being written".into());
        }
        let r = self
            .fine_tune
            .result
            .as_ref()
            .ok_or("there is no result yet")?;
        let task = self.design.task().clone();
        if r.scenario != task.scenario.name() || r.task != task.features {
            return Err("the last result is of another task: fine-tune this one first".into());
        }
        let size: VideoSize = self.settings.video_size.trim().parse()?;
        let path = PathBuf::from(self.settings.video_path.trim());
        if path.exists() {
            return Err(format!(
                "{} exists and was kept: choose another video file",
                path.display()
            ));
        }
        let (controls, morph) = (r.best_controls.clone(), r.best_morph);
        let (tx, rx) = std::sync::mpsc::channel();
        let repaint = self.repaint.clone();
        let target = path.clone();
        // the worker is let go of at once: the registry joins it once the file is written.
        let video = move || {
            let said = match write_rollout_video(&target, &task, &controls, &morph, size) {
                Ok(v) => format!(
                    "wrote the video {} ({} frames, {:.2} s, {})",
                    v.path.display(),
                    v.frames,
                    v.seconds,
                    v.size
                ),
                Err(e) => format!("no video written: {e}"),
            };
            let _ = tx.send(said);
            if let Some(ctx) = repaint {
                ctx.request_repaint();
            }
        };
        (self.workers.spawn("video-export", video))
            .map_err(|e| format!("could not start the video thread: {e}"))?;
        self.video_export = Some(rx);
        Ok(path)
    }

    // the video thread's last word, once it has one.
    pub(super) fn poll_video_export(&mut self) {
        let Some(rx) = &self.video_export else {
            return;
        };
        match rx.try_recv() {
            Ok(said) => {
                self.notice = Some(said);
                self.video_export = None;
            }
            Err(std::sync::mpsc::TryRecvError::Empty) => {}
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                self.notice = Some("no video written: its thread stopped".into());
                self.video_export = None;
            }
        }
    }
}
