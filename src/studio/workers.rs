//! The studio's worker threads (the fine-tune, each compare arm, the mapping view's ground truth,
//! the video export), counted and never detached: `Workers::spawn` counts a thread while it
//! runs, and a `Worker` the studio lets go of (a cancelled run, a run replaced by the next, a
//! run that finished) hands its thread to the registry, which joins it once it has ended
//! (`Workers::reap`, every frame; `Workers::wait_idle` when the studio closes). What the soak
//! counts: every thread spawned is joined, none runs once the studio is idle (issue 35 §4,
//! docs/studio.md "Budgets").

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The registry of one studio's worker threads (cheap to clone: the clones share it).
#[derive(Clone, Debug, Default)]
pub(crate) struct Workers {
    inner: Arc<Inner>,
}

#[derive(Debug, Default)]
struct Inner {
    spawned: AtomicUsize,
    running: AtomicUsize,
    joined: AtomicUsize,
    // threads let go of and not joined yet.
    retired: Mutex<Vec<JoinHandle<()>>>,
}

/// How many worker threads a studio spawned, runs and joined.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WorkerStats {
    /// Threads spawned so far.
    pub spawned: usize,
    /// Threads whose work has not returned yet.
    pub running: usize,
    /// Threads let go of (cancelled, replaced or finished) and not joined yet.
    pub retired: usize,
    /// Threads joined so far.
    pub joined: usize,
}

impl WorkerStats {
    /// Whether no worker runs and every spawned thread was joined.
    pub fn is_idle(&self) -> bool {
        self.running == 0 && self.retired == 0 && self.joined == self.spawned
    }
}

// decrements the running count when the thread's work returns (or unwinds).
struct Running(Arc<Inner>);

impl Drop for Running {
    fn drop(&mut self) {
        self.0.running.fetch_sub(1, Ordering::SeqCst);
    }
}

impl Workers {
    /// Runs `work` on a new thread named `name`, counted while it runs.
    pub fn spawn(
        &self,
        name: &str,
        work: impl FnOnce() + Send + 'static,
    ) -> std::io::Result<Worker> {
        let inner = self.inner.clone();
        inner.running.fetch_add(1, Ordering::SeqCst);
        let guard = Running(inner.clone());
        let handle = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || {
                let _running = guard;
                work();
            })?;
        inner.spawned.fetch_add(1, Ordering::SeqCst);
        Ok(Worker {
            handle: Some(handle),
            workers: self.clone(),
        })
    }

    /// Joins the threads let go of whose work has ended (never blocks on one still running);
    /// how many it joined.
    pub fn reap(&self) -> usize {
        let ended: Vec<JoinHandle<()>> = {
            let mut retired = self.retired();
            let (ended, running) = retired.drain(..).partition(JoinHandle::is_finished);
            *retired = running;
            ended
        };
        let n = ended.len();
        ended.into_iter().for_each(|h| self.join_handle(h));
        n
    }

    /// Waits at most `timeout` for every thread let go of to end, joining each; whether none is
    /// left (threads still held by a [`Worker`] are not waited for).
    pub fn wait_idle(&self, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        loop {
            self.reap();
            if self.retired().is_empty() {
                return true;
            }
            if Instant::now() >= deadline {
                return false;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// The counts now.
    pub fn stats(&self) -> WorkerStats {
        let retired = self.retired().len();
        let i = &self.inner;
        WorkerStats {
            spawned: i.spawned.load(Ordering::SeqCst),
            running: i.running.load(Ordering::SeqCst),
            retired,
            joined: i.joined.load(Ordering::SeqCst),
        }
    }

    // the list of threads let go of (a poisoned lock still holds valid handles).
    fn retired(&self) -> std::sync::MutexGuard<'_, Vec<JoinHandle<()>>> {
        self.inner
            .retired
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    // join one thread (its work catches its own panics; a panic here is counted as joined).
    fn join_handle(&self, handle: JoinHandle<()>) {
        let _ = handle.join();
        self.inner.joined.fetch_add(1, Ordering::SeqCst);
    }
}

/// One worker thread: joined by [`Worker::join`], or, once dropped, by its registry when it has
/// ended (never detached).
#[derive(Debug)]
pub(crate) struct Worker {
    handle: Option<JoinHandle<()>>,
    workers: Workers,
}

impl Worker {
    /// Whether the thread has ended (or was joined).
    pub fn is_finished(&self) -> bool {
        self.handle.as_ref().is_none_or(JoinHandle::is_finished)
    }

    /// Waits for the thread to end.
    pub fn join(&mut self) {
        if let Some(h) = self.handle.take() {
            self.workers.join_handle(h);
        }
    }
}

impl Drop for Worker {
    // an ended thread is joined now, a running one handed to the registry.
    fn drop(&mut self) {
        if let Some(h) = self.handle.take() {
            if h.is_finished() {
                self.workers.join_handle(h);
            } else {
                self.workers.retired().push(h);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicBool;

    #[test]
    fn a_dropped_running_worker_is_joined_by_the_registry_once_it_ends() {
        let workers = Workers::default();
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let w = workers
            .spawn("test-worker", move || {
                while !flag.load(Ordering::SeqCst) {
                    std::thread::sleep(Duration::from_millis(1));
                }
            })
            .unwrap();
        assert_eq!(workers.stats().running, 1);
        drop(w);
        let s = workers.stats();
        assert_eq!((s.spawned, s.running, s.retired, s.joined), (1, 1, 1, 0));
        assert_eq!(workers.reap(), 0, "still running: not joined");
        assert!(!workers.wait_idle(Duration::from_millis(20)));
        stop.store(true, Ordering::SeqCst);
        assert!(workers.wait_idle(Duration::from_secs(10)));
        let s = workers.stats();
        assert!(s.is_idle(), "{s:?}");
        assert_eq!(s.joined, 1);
    }

    #[test]
    fn a_joined_and_a_panicking_worker_both_count_as_joined() {
        let workers = Workers::default();
        let mut a = workers.spawn("a", || {}).unwrap();
        a.join();
        assert!(a.is_finished());
        let b = workers.spawn("b", || panic!("a fault")).unwrap();
        while !b.is_finished() {
            std::thread::sleep(Duration::from_millis(1));
        }
        drop(b);
        let s = workers.stats();
        assert_eq!((s.spawned, s.running, s.joined), (2, 0, 2), "{s:?}");
        assert!(s.is_idle());
    }
}
