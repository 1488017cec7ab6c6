//! Where a recording goes: an `.rrd` file, a newly spawned viewer, or a running viewer (the
//! choice shared by `design --save/--spawn/--connect` and the studio's "Stream to Rerun").

use std::fmt;
use std::path::PathBuf;

/// The destination of a [`Recorder`](super::Recorder).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Sink {
    /// Save to this `.rrd` file (the default layout embedded).
    Save(PathBuf),
    /// Spawn a Rerun viewer (`rerun` on PATH) and stream to it.
    Spawn,
    /// Stream to a running viewer at this address (`host:port` or a `rerun+http://` URL).
    Connect(String),
}

impl Sink {
    /// The sink chosen by the three command-line options, if any (at most one is set; `save`
    /// wins over `spawn`, which wins over `connect`).
    pub fn from_options(
        save: Option<PathBuf>,
        spawn: bool,
        connect: Option<String>,
    ) -> Option<Self> {
        match (save, spawn, connect) {
            (Some(path), _, _) => Some(Sink::Save(path)),
            (None, true, _) => Some(Sink::Spawn),
            (None, false, Some(addr)) => Some(Sink::Connect(addr)),
            (None, false, None) => None,
        }
    }
}

impl fmt::Display for Sink {
    // What opening the sink does, for error messages ("saving to run.rrd").
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Sink::Save(path) => write!(f, "saving a Rerun recording to {}", path.display()),
            Sink::Spawn => f.write_str("spawning a Rerun viewer (is `rerun` on PATH?)"),
            Sink::Connect(addr) => write!(f, "connecting to a Rerun viewer at {addr}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_choose_one_sink() {
        assert_eq!(Sink::from_options(None, false, None), None);
        assert_eq!(
            Sink::from_options(Some("a.rrd".into()), false, None),
            Some(Sink::Save("a.rrd".into()))
        );
        assert_eq!(Sink::from_options(None, true, None), Some(Sink::Spawn));
        assert_eq!(
            Sink::from_options(None, false, Some("127.0.0.1:9876".into())),
            Some(Sink::Connect("127.0.0.1:9876".into()))
        );
        assert!(Sink::Save("x/y.rrd".into()).to_string().contains("x/y.rrd"));
        assert!(Sink::Spawn.to_string().contains("PATH"));
    }
}
