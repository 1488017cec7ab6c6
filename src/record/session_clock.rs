//! [`SessionClock`]: the `studio` timeline of a recorded studio session, shared by the studio's
//! thread and its workers' threads (each stamps its own logs: Rerun keeps the time per thread).

use std::time::Instant;

use rerun::RecordingStream;

use super::paths::STUDIO_TIMELINE;

/// The stream of a studio session and the instant it began.
#[derive(Clone)]
pub(crate) struct SessionClock {
    rec: RecordingStream,
    start: Instant,
}

impl SessionClock {
    /// The clock of `rec`, starting now.
    pub(crate) fn new(rec: RecordingStream) -> Self {
        Self {
            rec,
            start: Instant::now(),
        }
    }

    /// Sets the `studio` time of this thread's logs to the seconds since the session began.
    pub(crate) fn stamp(&self) {
        let secs = self.start.elapsed().as_secs_f64();
        self.rec.set_duration_secs(STUDIO_TIMELINE, secs);
    }

    /// The session's stream.
    pub(crate) fn stream(&self) -> &RecordingStream {
        &self.rec
    }
}

impl std::fmt::Debug for SessionClock {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SessionClock")
            .field("elapsed", &self.start.elapsed())
            .finish_non_exhaustive()
    }
}
