//! Model files (`--model FILE.json`): parsed and checked, and a loaded model asked for a
//! prediction at its scenario's default task.
#![no_main]

use libfuzzer_sys::fuzz_target;
use task2morph::net::MorphNet;
use task2morph::task::Scenario;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for s in Scenario::ALL {
        if let Ok(net) = MorphNet::from_json(text, "fuzz.json", Some(s)) {
            let _ = net.predict(&s.default_task());
        }
    }
    let _ = MorphNet::from_json(text, "fuzz.json", None);
});
