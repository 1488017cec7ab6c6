//! The studio soak as a bench (issue 35 §4; docs/studio.md, "Budgets"): seeded random
//! interactions through the UI of a headless studio (egui_kittest), then the soak's figures as a
//! table: memory after the warm-up and at the end, threads, the studio's workers, the frame times
//! while a fine-tune and a ground-truth sweep run. It ends with a non-zero exit and the bars
//! missed when one is (the test `studio_soak` runs a short soak with the same checks).
//!
//! `cargo bench --bench soak`; `TASK2MORPH_SOAK_SECONDS` sets the soak's wall time (60 s by
//! default, `1200` for the 20 minutes), `TASK2MORPH_SOAK_SEED` its seed (35), and
//! `TASK2MORPH_SOAK_CLOCK=cpu` holds the frame bars on the UI thread's CPU time instead of the
//! wall time (a machine shared with other builds).

#[path = "../tests/suite/soak_driver.rs"]
mod soak_driver;
#[path = "../tests/suite/soak_report.rs"]
mod soak_report;

use std::time::Duration;

use soak_driver::{SoakConfig, soak};
use soak_report::FrameClock;

// an environment variable's number, or `default` (a bad value is one line and exit 2).
fn env_number(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Err(_) => default,
        Ok(v) => v.trim().parse().unwrap_or_else(|_| {
            eprintln!("{name}={v:?} is not a whole number");
            std::process::exit(2)
        }),
    }
}

fn main() {
    let seconds = env_number("TASK2MORPH_SOAK_SECONDS", 60);
    let seed = env_number("TASK2MORPH_SOAK_SEED", 35);
    let clock = match std::env::var("TASK2MORPH_SOAK_CLOCK").as_deref() {
        Ok("cpu") => FrameClock::Cpu,
        Ok("wall") | Err(_) => FrameClock::Wall,
        Ok(other) => {
            eprintln!("TASK2MORPH_SOAK_CLOCK={other:?}: say wall or cpu");
            std::process::exit(2)
        }
    };
    let mut config = SoakConfig::new(Duration::from_secs(seconds.max(10)), seed);
    // the busy phase: a tenth of the soak, between 5 s and a minute.
    config.busy = Duration::from_secs((seconds / 10).clamp(5, 60));
    println!(
        "studio soak: {} s, seed {seed}, frame bars on {clock:?} time",
        config.duration.as_secs()
    );
    let report = soak(&config);
    println!("{}", report.table());
    let missed = report.missed(clock);
    if missed.is_empty() {
        println!("studio soak: every bar held");
    } else {
        eprintln!("studio soak: bars missed:");
        for m in &missed {
            eprintln!("  {m}");
        }
        std::process::exit(1);
    }
}
