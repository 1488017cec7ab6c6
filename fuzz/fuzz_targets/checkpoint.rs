//! Training checkpoints (`train --resume DIR` reads `DIR/checkpoint.json`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use task2morph::train::parse_checkpoint;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = parse_checkpoint(text, "fuzz/checkpoint.json", None);
});
