//! Result files: `design --out` files (read by `design --from`, `export --from`,
//! `eval --controls`) and experiment results (read by `experiment merge`, `--resume`, reports).
#![no_main]

use libfuzzer_sys::fuzz_target;
use task2morph::cli::ResultFile;
use task2morph::experiment::ExperimentResults;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = ResultFile::parse(text, "fuzz.json");
    let _ = ExperimentResults::parse(text, "fuzz.json");
});
