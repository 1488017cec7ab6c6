//! Seeded task sampling (docs/scenarios.md §8): task features uniform over the scenario's feature
//! ranges (the paper's Table I), rounded to 3 decimals as the reference does, and the seeded
//! control start of each task. Training and test tasks come from separate streams, so a test task
//! is never a training task whatever the two seeds are.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::task::{ControlInit, Scenario};

/// Which stream of tasks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskStream {
    /// Training tasks (`train`).
    Train,
    /// Test tasks (`experiment`).
    Test,
}

impl TaskStream {
    // a distinct stream word per use.
    fn word(self, what: u64) -> u64 {
        match self {
            TaskStream::Train => 0x7472_6169_6e00_0000 | what,
            TaskStream::Test => 0x7465_7374_0000_0000 | what,
        }
    }
}

// SplitMix64's finaliser (a bijective 64-bit mix).
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A seed derived from `(seed, stream, what, index)`: every task, control start and minibatch
/// draws from its own generator, so a run can resume or be sharded at any task.
pub fn derive_seed(seed: u64, stream: TaskStream, what: u64, index: u64) -> u64 {
    mix(mix(mix(seed) ^ stream.word(what)) ^ index)
}

/// The seeds of an ensemble's `members` networks fitted under `seed` (`net::fit_ensemble`): one
/// derived seed per member, so member k is the same whatever the member count.
pub(crate) fn member_seeds(seed: u64, members: usize) -> Vec<u64> {
    (0..members as u64)
        .map(|k| derive_seed(seed, TaskStream::Train, 0xF17, k))
        .collect()
}

// stream words of the uses.
const FEATURES: u64 = 1;
const CONTROLS: u64 = 2;

/// The task features of task `index` of `stream` under `seed`: uniform in each feature's range,
/// rounded to 3 decimals.
pub fn sample_task(scenario: Scenario, seed: u64, stream: TaskStream, index: usize) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, stream, FEATURES, index as u64));
    scenario
        .features()
        .iter()
        .map(|f| {
            let v: f64 = rng.random_range(f.range.0..=f.range.1);
            ((v * 1000.0).round() / 1000.0).clamp(f.range.0, f.range.1)
        })
        .collect()
}

/// The control start of task `index`: uniform in [−0.5, 0.5] (the reference's loss-comparison
/// start; from zero controls Flip Box sits on a plateau), the same for every method.
pub fn control_start(seed: u64, stream: TaskStream, index: usize) -> ControlInit {
    ControlInit::Uniform(derive_seed(seed, stream, CONTROLS, index as u64))
}

/// Control start `k` of task `index`: start 0 is the task's own ([`control_start`]); start
/// `k ≥ 1` is uniform in [−0.5, 0.5] from the seed of draw `purpose + k`, so each use (the scale
/// recipe's extra starts, the objective recipe's judging starts, an experiment's further starts)
/// keeps its own stream by its own `purpose`.
pub fn nth_control_start(
    seed: u64,
    stream: TaskStream,
    purpose: u64,
    index: usize,
    k: usize,
) -> ControlInit {
    if k == 0 {
        return control_start(seed, stream, index);
    }
    ControlInit::Uniform(derive_seed(seed, stream, purpose + k as u64, index as u64))
}

/// A generator for draw `k` (e.g. an L-BFGS-B iteration's minibatch) of task `index`.
pub(crate) fn draw_rng(seed: u64, index: usize, k: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(derive_seed(
        seed,
        TaskStream::Train,
        0x100u64.wrapping_add(k),
        index as u64,
    ))
}
