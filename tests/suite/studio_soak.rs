//! A short studio soak (issue 35 §4; the long one is `cargo bench --bench soak`): seeded random
//! interactions through the UI (70 of them, under a minute; `soak_driver`), then no panic, memory
//! within 1.5x of its size after the warm-up, the threads back to their idle count, every worker
//! joined, and the frame time while a fine-tune and a ground-truth sweep run within its budget
//! (the UI thread's CPU time of a frame here: `soak_driver`, `FrameClock`).
//! The soak runs in a child process of this test binary (this one test, alone), so the
//! process's memory and threads it measures are the soak's and not those of the tests running
//! beside it.

use std::process::Command;
use std::time::Duration;

use crate::soak_driver::{SoakConfig, soak};
use crate::soak_report::FrameClock;

/// The child's test, by its path in this binary.
const CHILD: &str = "studio_soak::soak_in_a_process_of_its_own";

#[test]
fn a_short_seeded_soak_keeps_memory_threads_workers_and_frames_within_budget() {
    let exe = std::env::current_exe().expect("the test binary");
    let out = Command::new(exe)
        .args([
            CHILD,
            "--exact",
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .output()
        .expect("the soak's process runs");
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "the soak failed:\n{stdout}\n{stderr}");
    // its figures, for `--nocapture`.
    for line in stderr.lines().filter(|l| l.starts_with('|')) {
        eprintln!("{line}");
    }
    // the child ran the soak (not zero tests) and printed its figures.
    assert!(stdout.contains("1 passed"), "{stdout}");
    assert!(stderr.contains("| soak wall time |"), "{stderr}");
}

#[test]
#[ignore = "run by the soak test in a process of its own (it measures the process)"]
fn soak_in_a_process_of_its_own() {
    // 70 interactions (about 40 s on a loaded machine), the first 20 the warm-up, then 8 s of
    // a fine-tune and a ground-truth sweep at once (enough frames for a 99th percentile).
    let busy = Duration::from_secs(8);
    let report = soak(&SoakConfig::with_actions(20, 70, busy, 35));
    eprintln!("{}", report.table());
    let done: usize = report.actions.values().sum();
    assert!(done >= 55, "{done} interactions done: {:?}", report.actions);
    assert!(report.actions.len() >= 10, "{:?}", report.actions);
    // the frame bars on the UI thread's CPU time: CI runs other tests and builds beside this
    // one, and their share of the cores is no cost of the studio's frame (the bench holds the
    // wall time to the same bars).
    let missed = report.missed(FrameClock::Cpu);
    assert!(missed.is_empty(), "{missed:?}\n{}", report.table());
}
