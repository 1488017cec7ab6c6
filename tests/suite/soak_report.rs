//! What a studio soak measured (`soak_driver`): its figures, the bars they are held to, the
//! table the bench prints, and how the process's memory, threads and the UI thread's CPU time
//! are read (/proc/self/status, `CLOCK_THREAD_CPUTIME_ID`). Shared by the test and the bench,
//! as `soak_driver` is.

// shared by the test and the bench (`#[path]`), each of which uses a part of it.
#![allow(dead_code)]

use std::collections::BTreeMap;

use task2morph::studio::workers::WorkerStats;

/// The memory at the end over the memory after the warm-up, at most.
pub const MEMORY_RATIO: f64 = 1.5;
/// Median frame while a fine-tune and a ground-truth sweep run, at most (ms).
pub const FRAME_MEDIAN_MS: f64 = 16.0;
/// 99th percentile frame while a fine-tune and a ground-truth sweep run, at most (ms).
pub const FRAME_P99_MS: f64 = 50.0;

/// Which clock the frame bars hold on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameClock {
    /// Wall time of the frame call.
    Wall,
    /// The UI thread's CPU time during it.
    Cpu,
}

/// What a soak measured.
#[derive(Clone, Debug, Default)]
pub struct SoakReport {
    /// Interactions done, by kind.
    pub actions: BTreeMap<&'static str, usize>,
    /// Frames stepped in all.
    pub frames: usize,
    /// Every frame's time (ms).
    pub frame_ms: Vec<f64>,
    /// The frames' time while a fine-tune and a ground-truth sweep both ran (ms).
    pub busy_ms: Vec<f64>,
    /// Every frame's UI-thread CPU time (ms).
    pub frame_cpu_ms: Vec<f64>,
    /// The UI-thread CPU time of the frames while both ran (ms).
    pub busy_cpu_ms: Vec<f64>,
    /// Resident memory after the warm-up and at the end, idle (kB).
    pub rss_kb: (u64, u64),
    /// The process's threads after the warm-up and at the end, idle.
    pub threads: (usize, usize),
    /// The studio's worker registry at the end.
    pub workers: WorkerStats,
    /// Runs the soak cancelled (fine-tunes, compare arms, ground-truth sweeps hidden or changed).
    pub cancelled: usize,
    /// Worker failures that named a panic.
    pub panics: Vec<String>,
    /// Wall time of the soak (s).
    pub seconds: f64,
    /// Resident memory (kB) along the way, studio busy or not: (wall s, kB), one sample per
    /// tenth of the soak.
    pub rss_trace: Vec<(f64, u64)>,
    /// The slowest frames by UI-thread CPU time: (ms, the interaction before it, whether a
    /// fine-tune and a ground-truth sweep ran), slowest first.
    pub slowest: Vec<(f64, &'static str, bool)>,
}

// the calling thread's CPU time (ms).
pub fn thread_cpu_ms() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec the call writes; the clock id is a constant.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return f64::NAN;
    }
    ts.tv_sec as f64 * 1e3 + ts.tv_nsec as f64 * 1e-6
}

// resident memory (kB) and threads of this process (/proc/self/status).
pub fn process_status() -> (u64, usize) {
    let text = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(name))
            .and_then(|v| v.split_whitespace().next())
            .and_then(|v| v.parse::<u64>().ok())
            .unwrap_or(0)
    };
    (field("VmRSS:"), field("Threads:") as usize)
}

// the `q` quantile of `ms` (nearest rank), NaN when empty.
pub fn quantile(ms: &[f64], q: f64) -> f64 {
    let mut v = ms.to_vec();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    let rank = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len());
    v[rank - 1]
}

impl SoakReport {
    /// The bars missed, one line each (empty: every bar held), the frame bars on `clock`.
    pub fn missed(&self, clock: FrameClock) -> Vec<String> {
        let mut out = Vec::new();
        let (base, end) = self.rss_kb;
        if base == 0 {
            out.push("no resident memory read from /proc/self/status".into());
        } else if end as f64 > MEMORY_RATIO * base as f64 {
            out.push(format!("memory grew from {base} kB to {end} kB"));
        }
        if self.threads.1 > self.threads.0 {
            out.push(format!("threads {} -> {}", self.threads.0, self.threads.1));
        }
        if !self.workers.is_idle() {
            out.push(format!("workers not all ended: {:?}", self.workers));
        }
        if self.cancelled == 0 {
            out.push("no run was cancelled".into());
        }
        if !self.panics.is_empty() {
            out.push(format!("worker panics: {:?}", self.panics));
        }
        let busy = match clock {
            FrameClock::Wall => &self.busy_ms,
            FrameClock::Cpu => &self.busy_cpu_ms,
        };
        let (median, p99) = (quantile(busy, 0.5), quantile(busy, 0.99));
        if busy.iter().any(|t| t.is_nan()) {
            out.push("the frame clock could not be read".into());
        } else if self.busy_ms.len() < 20 {
            out.push(format!(
                "{} frames with a fine-tune and a ground-truth sweep running",
                self.busy_ms.len()
            ));
        } else if median > FRAME_MEDIAN_MS || p99 > FRAME_P99_MS {
            out.push(format!(
                "frames while busy ({clock:?} time): median {median:.1} ms, p99 {p99:.1} ms"
            ));
        }
        out
    }

    /// The figures as a small table (Markdown).
    pub fn table(&self) -> String {
        let ms = |v: &[f64], q| quantile(v, q);
        let (b, e) = self.rss_kb;
        let mut t = format!(
            "| figure | value | bar |\n|---|---|---|\n\
             | soak wall time | {:.0} s, {} frames | |\n\
             | resident memory after warm-up -> end (idle) | {:.1} -> {:.1} MB ({:.2}x) | <= {MEMORY_RATIO}x |\n\
             | process threads after warm-up -> end (idle) | {} -> {} | not above |\n\
             | studio workers spawned / joined / running | {} / {} / {} | all joined, none running |\n\
             | runs cancelled by the soak | {} | > 0 |\n\
             | frames while fine-tune + ground truth run | {} | |\n\
             | their wall time: median / p99 / slowest | {:.1} / {:.1} / {:.1} ms | <= {FRAME_MEDIAN_MS} / {FRAME_P99_MS} ms |\n\
             | their UI-thread CPU time: median / p99 / slowest | {:.1} / {:.1} / {:.1} ms | <= {FRAME_MEDIAN_MS} / {FRAME_P99_MS} ms |\n\
             | every frame, wall: median / p99 / slowest | {:.1} / {:.1} / {:.1} ms | |\n\
             | every frame, CPU: median / p99 / slowest | {:.1} / {:.1} / {:.1} ms | |\n\
             | worker panics | {} | none |\n",
            self.seconds,
            self.frames,
            b as f64 / 1024.0,
            e as f64 / 1024.0,
            e as f64 / b.max(1) as f64,
            self.threads.0,
            self.threads.1,
            self.workers.spawned,
            self.workers.joined,
            self.workers.running,
            self.cancelled,
            self.busy_ms.len(),
            ms(&self.busy_ms, 0.5),
            ms(&self.busy_ms, 0.99),
            ms(&self.busy_ms, 1.0),
            ms(&self.busy_cpu_ms, 0.5),
            ms(&self.busy_cpu_ms, 0.99),
            ms(&self.busy_cpu_ms, 1.0),
            ms(&self.frame_ms, 0.5),
            ms(&self.frame_ms, 0.99),
            ms(&self.frame_ms, 1.0),
            ms(&self.frame_cpu_ms, 0.5),
            ms(&self.frame_cpu_ms, 0.99),
            ms(&self.frame_cpu_ms, 1.0),
            self.panics.len(),
        );
        let actions: Vec<String> = (self.actions.iter())
            .map(|(k, n)| format!("{k} {n}"))
            .collect();
        t.push_str(&format!("| interactions | {} | |\n", actions.join(", ")));
        let slow: Vec<String> = (self.slowest.iter())
            .map(|(ms, after, busy)| {
                let busy = if *busy { ", busy" } else { "" };
                format!("{ms:.0} ms ({after}{busy})")
            })
            .collect();
        t.push_str(&format!(
            "| slowest frames, CPU (after) | {} | |\n",
            slow.join(", ")
        ));
        let trace: Vec<String> = (self.rss_trace.iter())
            .map(|(at, kb)| format!("{at:.0} s {:.0} MB", *kb as f64 / 1024.0))
            .collect();
        t.push_str(&format!(
            "| resident memory along the way | {} | |\n",
            trace.join(", ")
        ));
        t
    }
}
