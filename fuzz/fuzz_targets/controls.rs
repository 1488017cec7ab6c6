//! Controls files (`--controls FILE`): a JSON array of numbers or a result file's
//! `best_controls`, for a few control counts.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use task2morph::task::parse_controls;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for n in [0, 1, 3, 4, 150] {
        let _ = parse_controls(Path::new("fuzz.json"), text, n);
    }
});
