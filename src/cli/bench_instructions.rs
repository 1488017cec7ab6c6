//! Instructions per co-design episode, counted from outside with valgrind's callgrind: the
//! difference of two `design` runs that differ only in `--max-iter`, divided by the difference
//! of their episode counts, so start-up (parsing the scene, loading the finger library, the
//! first Jacobian) cancels. Instruction counts do not depend on the machine's load, unlike times.

use std::path::Path;
use std::process::Command;

use anyhow::Context as _;

use crate::task::Scenario;

/// The two iteration budgets whose difference is counted.
pub(crate) const MAX_ITERS: [usize; 2] = [5, 25];

/// The instruction set this executable was compiled for, as `bench` reports it beside the counts
/// (docs/simulator.md §5): `x86-64-v4` (AVX-512), `x86-64-v3` (AVX2 and FMA), or the baseline.
pub(crate) fn build_instruction_set() -> &'static str {
    if cfg!(target_feature = "avx512f") {
        "x86-64-v4 (AVX-512)"
    } else if cfg!(all(target_feature = "avx2", target_feature = "fma")) {
        "x86-64-v3 (AVX2, FMA)"
    } else {
        "baseline x86-64 (SSE2)"
    }
}

/// Why this build cannot be counted, if it cannot: a build for a CPU with AVX-512 (what
/// `.cargo/config.toml`'s `target-cpu=native` makes on such a machine) holds EVEX instructions
/// that valgrind (3.24 included) cannot decode, so the counts are taken on an `x86-64-v3` build.
pub(crate) fn uncountable_build_reason() -> Option<String> {
    cfg!(target_feature = "avx512f").then(|| {
        format!(
            "this build targets a CPU with AVX-512 ({}), whose EVEX instructions valgrind cannot \
             decode; count an x86-64-v3 build instead: \
             `RUSTFLAGS=\"-C target-cpu=x86-64-v3\" cargo build --release --target-dir target/v3` \
             then `target/v3/release/task2morph bench --instructions`",
            build_instruction_set()
        )
    })
}

/// Whether `valgrind` can be run (it is on `PATH` and answers `--version`).
pub(crate) fn valgrind_available() -> bool {
    Command::new("valgrind")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The version line of the `valgrind` on `PATH` (e.g. `valgrind-3.24.0`).
fn valgrind_version() -> Option<String> {
    let o = Command::new("valgrind").arg("--version").output().ok()?;
    Some(String::from_utf8_lossy(&o.stdout).trim().to_string())
}

/// Whether valgrind stopped on an instruction it cannot decode (its `unhandled instruction
/// bytes` report), as an older valgrind does on a build for a newer vector unit.
pub(crate) fn cannot_decode(stderr: &str) -> bool {
    stderr.contains("unhandled instruction bytes") || stderr.contains("Unrecognised instruction")
}

/// Reads the total instruction count from callgrind's summary line (`==pid== Collected : N`).
pub(crate) fn parse_collected(stderr: &str) -> Option<u64> {
    stderr.lines().find_map(|line| {
        let (_, rest) = line.split_once("Collected :")?;
        rest.trim().parse().ok()
    })
}

/// Counts the instructions of one `design` run of this executable under callgrind; returns
/// `(instructions, episodes)`.
fn count_design(scenario: Scenario, max_iter: usize, dir: &Path) -> anyhow::Result<(u64, u64)> {
    let exe = std::env::current_exe().context("locating this executable")?;
    let out = dir.join(format!("{}_{max_iter}.json", scenario.name()));
    let o = Command::new("valgrind")
        .arg("--tool=callgrind")
        .arg(format!(
            "--callgrind-out-file={}",
            dir.join("callgrind.out").display()
        ))
        .arg(&exe)
        .args([
            "design",
            "--scenario",
            scenario.name(),
            "--method",
            "diffhand",
        ])
        .args([
            "--max-iter",
            &max_iter.to_string(),
            "--quiet",
            "--no-report",
            "--out",
        ])
        .arg(&out)
        .output()
        .context("running valgrind")?;
    let stderr = String::from_utf8_lossy(&o.stderr);
    anyhow::ensure!(
        !cannot_decode(&stderr),
        "valgrind ({}) cannot decode an instruction of this build, which targets this machine's \
         CPU (.cargo/config.toml): valgrind 3.19 lacks some AVX2 forms that 3.24 decodes; use a \
         newer valgrind, or count a build for a fixed instruction set \
         (`RUSTFLAGS=\"-C target-cpu=x86-64-v3\" cargo build --release`, or `RUSTFLAGS=\"\"` for \
         baseline x86-64)",
        valgrind_version().unwrap_or_else(|| "version unknown".into())
    );
    anyhow::ensure!(
        o.status.success(),
        "the counted design run failed: {}",
        stderr.lines().last().unwrap_or("")
    );
    let instructions = parse_collected(&stderr)
        .with_context(|| "callgrind printed no `Collected :` line".to_string())?;
    let text =
        std::fs::read_to_string(&out).with_context(|| format!("reading {}", out.display()))?;
    let r: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", out.display()))?;
    let episodes = r["episodes"]
        .as_u64()
        .with_context(|| format!("{} has no episode count", out.display()))?;
    Ok((instructions, episodes))
}

/// Instructions per `diffhand` co-design episode of `scenario` (loss, dL/da and dL/dP), from the
/// runs at [`MAX_ITERS`]; an error if a run fails or both runs have the same episode count.
pub(crate) fn instructions_per_episode(scenario: Scenario) -> anyhow::Result<f64> {
    let dir = std::env::temp_dir().join(format!(
        "task2morph_bench_callgrind_{}_{}",
        scenario.name(),
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let short = count_design(scenario, MAX_ITERS[0], &dir);
    let long = count_design(scenario, MAX_ITERS[1], &dir);
    let _ = std::fs::remove_dir_all(&dir);
    let ((i0, e0), (i1, e1)) = (short?, long?);
    anyhow::ensure!(
        e1 > e0,
        "{scenario}: --max-iter {} and {} ran the same number of episodes ({e0})",
        MAX_ITERS[0],
        MAX_ITERS[1]
    );
    Ok((i1 as f64 - i0 as f64) / (e1 - e0) as f64)
}

#[cfg(test)]
mod tests {
    use super::{build_instruction_set, cannot_decode, parse_collected, uncountable_build_reason};

    #[test]
    fn the_collected_line_is_read_and_other_output_is_not() {
        let stderr = "==750== Callgrind, a call-graph generating cache profiler\n\
                      ==750== Events    : Ir\n==750== Collected : 1298796764\n\
                      ==750==\n==750== I   refs:      1,298,796,764\n";
        assert_eq!(parse_collected(stderr), Some(1_298_796_764));
        assert_eq!(parse_collected("==1== Events : Ir\n"), None);
        assert_eq!(parse_collected("==1== Collected : many\n"), None);
    }

    #[test]
    fn an_undecodable_instruction_is_told_apart_from_a_failed_run() {
        let stderr = "==2109== For interactive control, run 'callgrind_control -h'.\n\
                      vex amd64->IR: unhandled instruction bytes: 0xC5 0x79 0xD6 0xD9 0xC5\n\
                      ==2109== valgrind: Unrecognised instruction at address 0x5ec974.\n";
        assert!(cannot_decode(stderr));
        assert!(!cannot_decode(
            "==1== Collected : 12\nerror: the task file is missing\n"
        ));
    }

    #[test]
    fn an_avx512_build_is_refused_with_the_way_to_a_countable_one() {
        let set = build_instruction_set();
        match uncountable_build_reason() {
            Some(why) => {
                assert!(set.contains("AVX-512"), "{set}");
                assert!(
                    why.contains("x86-64-v3") && why.contains("cargo build"),
                    "{why}"
                );
            }
            None => assert!(!set.contains("AVX-512"), "{set}"),
        }
        // The set named follows the compiler's target features.
        assert_eq!(
            set.contains("AVX2"),
            cfg!(all(target_feature = "avx2", target_feature = "fma"))
                && !cfg!(target_feature = "avx512f")
        );
    }
}
