//! Scene files (`--scene FILE.ron`): parsed and checked for every scenario as `design --scene`
//! reads them, and a parsed scene built into a task at the scenario's default features.
#![no_main]

use libfuzzer_sys::fuzz_target;
use task2morph::task::{Scenario, Task};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for s in Scenario::ALL {
        if let Ok(scene) = s.parse_scene(text, "fuzz.ron") {
            let _ = Task::with_scene_extrapolating(s, scene, &s.default_task());
        }
    }
});
