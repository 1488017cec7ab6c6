//! Who writes an experiment's output directory: the settings that make two results files the
//! same experiment and shard, and a lock file so that two runs (two shards given one `--out`)
//! never write one directory at once (docs/testing.md, "Reliability").

use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::results::ExperimentResults;
use crate::train::TrainError;

/// The lock file a run holds in its output directory while it writes there.
pub const LOCK_FILE: &str = ".experiment.lock";

/// The names of the settings in which two results files differ as experiments (kind, scenario,
/// seed, tasks, shard, model, iteration cap, schedule where a method follows it, methods, control
/// starts); empty when they are the same experiment and shard.
pub fn differing_identity(a: &ExperimentResults, b: &ExperimentResults) -> Vec<&'static str> {
    let mut out = Vec::new();
    let mut check = |name, same: bool| {
        if !same {
            out.push(name);
        }
    };
    check("kind", a.kind == b.kind);
    check("scenario", a.scenario == b.scenario);
    check("seed", a.seed == b.seed);
    check("tasks", a.tasks == b.tasks);
    check("shard", a.shard == b.shard);
    check("model", a.model == b.model);
    check("iteration cap", a.max_iter == b.max_iter);
    // the schedule only matters to runs that follow it (a scatter's frozen methods do not).
    check(
        "schedule",
        a.start == b.start || !(a.follows_schedule() || b.follows_schedule()),
    );
    check("methods", a.method_names() == b.method_names());
    check(
        "control starts",
        (a.control_starts, a.split_budget) == (b.control_starts, b.split_budget),
    );
    out
}

/// The experiment a results file holds, as words: "shard 0/2 of a flip-box curves experiment".
pub fn describe(r: &ExperimentResults) -> String {
    let whole = format!("a {} {} experiment", r.scenario, r.kind.name());
    match r.shard {
        Some((i, n)) => format!("shard {i}/{n} of {whole}"),
        None => whole,
    }
}

/// The lock of an output directory, held while a run writes there and removed when dropped.
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
}

impl DirLock {
    /// Takes the lock of `dir` (which must exist): refused while another live process holds
    /// it; a lock left by a process that no longer runs (killed) is taken over.
    pub fn acquire(dir: &Path) -> Result<DirLock, TrainError> {
        let path = dir.join(LOCK_FILE);
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    write!(f, "{}", std::process::id()).map_err(|e| TrainError::io(&path, e))?;
                    return Ok(DirLock { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path)
                        .ok()
                        .and_then(|t| t.trim().parse::<u32>().ok());
                    if let Some(pid) = holder.filter(|&p| process_runs(p)) {
                        return Err(TrainError::Invalid(format!(
                            "another run (process {pid}) is writing into {}: give each shard \
                             its own --out (if no run is, delete {})",
                            dir.display(),
                            path.display()
                        )));
                    }
                    // a stale lock of a killed run: take it over.
                    std::fs::remove_file(&path).map_err(|e| TrainError::io(&path, e))?;
                }
                Err(e) => return Err(TrainError::io(&path, e)),
            }
        }
        Err(TrainError::Invalid(format!(
            "could not take the lock {}",
            path.display()
        )))
    }
}

impl Drop for DirLock {
    // release the directory.
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

// whether process `pid` runs (through /proc, else `kill -0`; unknown counts as running).
fn process_runs(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    let proc = Path::new("/proc");
    if proc.is_dir() {
        return proc.join(pid.to_string()).exists();
    }
    std::process::Command::new("kill")
        .args(["-0", &pid.to_string()])
        .stderr(std::process::Stdio::null())
        .status()
        .map_or(true, |s| s.success())
}

#[cfg(test)]
mod tests {
    use super::{DirLock, LOCK_FILE};

    #[test]
    fn a_held_lock_is_refused_and_a_stale_one_taken_over() {
        let dir = std::env::temp_dir().join(format!("t2m_dirlock_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let lock = DirLock::acquire(&dir).unwrap();
        let e = DirLock::acquire(&dir).unwrap_err().to_string();
        assert!(e.contains("another run") && e.contains("--out"), "{e}");
        drop(lock);
        assert!(!dir.join(LOCK_FILE).exists());
        // a process id that cannot run (above Linux's pid_max).
        std::fs::write(dir.join(LOCK_FILE), "4294967290").unwrap();
        let lock = DirLock::acquire(&dir).unwrap();
        drop(lock);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
