//! Training logs (`refit --log FILE.csv`), for every scenario.
#![no_main]

use libfuzzer_sys::fuzz_target;
use task2morph::task::Scenario;
use task2morph::train::parse_training_log;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for s in Scenario::ALL {
        let _ = parse_training_log(text, "fuzz.csv", s);
    }
});
