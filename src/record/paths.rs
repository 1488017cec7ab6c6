//! Entity paths and timeline names of task2morph recordings.
//!
//! Everything 3D lives under `world`: the design view of the finger (in the finger frame) under
//! `world/finger` and the simulated scene under [`SCENE`]. Time series live under [`LOSS`],
//! [`LOSS_TERMS`] and [`MORPH_PARAMS`].

/// Timeline counting co-design episodes (one forward + backward simulation each).
pub const EPISODE_TIMELINE: &str = "episode";
/// Timeline of simulated time in seconds within a rollout.
pub const SIM_TIME_TIMELINE: &str = "sim_time";
/// Timeline of a recorded studio session: seconds of wall time since the recording began.
pub const STUDIO_TIMELINE: &str = "studio";

/// The finger design view (finger frame), updated every episode.
pub(crate) const FINGER: &str = "world/finger";
/// Deformed component meshes, one child entity per body.
pub const FINGER_MESHES: &str = "world/finger/mesh";
/// Deformed cage wireframes, one child entity per body.
pub const CAGES: &str = "world/finger/cage";
/// All cage handles of all bodies as points.
pub const CAGE_HANDLES: &str = "world/finger/cage_handles";

/// The simulated scene of the best rollout so far (world frame).
pub const SCENE: &str = "world/scene";
/// Posed finger links, one child entity per link (a `Transform3D` per step).
pub(crate) const LINKS: &str = "world/scene/links";
/// Objects (box, plank), one child entity per object (a `Transform3D` per step).
pub const OBJECTS: &str = "world/scene/objects";
/// Active contact points of a step.
pub const CONTACTS: &str = "world/scene/contacts";
/// Contact force vectors of a step, drawn at the contact points.
pub const CONTACT_FORCES: &str = "world/scene/contact_forces";
/// The fingertip trail up to the current step.
pub const TIP_TRAIL: &str = "world/scene/tip_trail";
/// The fingertip at the current step.
pub const TIP: &str = "world/scene/tip";
/// Task targets.
pub const TARGETS: &str = "world/scene/targets";
/// The ground plane outline.
pub const GROUND: &str = "world/scene/ground";

/// Total loss per episode.
pub const LOSS: &str = "loss/total";
/// Parent of the per-term loss series, one child entity per named term.
pub const LOSS_TERMS: &str = "loss/terms";
/// Parent of the morphology parameter series, one child per parameter named by its key
/// (`morph/p/joint_1_width`, [`crate::morph::PARAM_KEYS`]).
pub const MORPH_PARAMS: &str = "morph/p";

/// Parent of a studio session's task features, one child per scenario (`task/flip-box`, the
/// registry's name) holding one series per feature, in the scenario's feature order.
pub(crate) const TASK: &str = "task";
/// The predicted P of a studio session's task: one series per parameter, in P's order.
pub const PREDICTION_P: &str = "prediction/p";
/// The ensemble's spread (standard deviation) of the predicted P, one series per parameter.
pub const PREDICTION_SPREAD: &str = "prediction/spread";
/// Parent of the Mapping view's sweeps: per parameter key, the predicted P (y) along the swept
/// feature normalised to its range (x, 0..1) as a 2D line.
pub(crate) const MAPPING_SWEEP: &str = "mapping/sweep";
/// Parent of the sweeps' ensemble bands: per parameter key, the lines of mean ± spread.
pub(crate) const MAPPING_BAND: &str = "mapping/band";
/// Parent of the Mapping view's ground truth: per parameter key, the best frozen P as 2D points.
pub(crate) const MAPPING_TRUTH: &str = "mapping/truth";
/// The studio session's events (task changes, runs started and ended) as text.
pub const STUDIO_EVENTS: &str = "studio/events";
/// Parent of a compare's arms in a studio session: each arm's run under
/// `compare/<method>/` with the paths of a design run (`compare/diffhand/loss/total`).
pub(crate) const COMPARE: &str = "compare";

/// Build a child entity path `parent/child`.
pub fn child(parent: &str, child: &str) -> String {
    format!("{parent}/{}", sanitize(child))
}

/// Make a name safe as one entity path part (letters, digits, `_`, `-`).
pub(crate) fn sanitize(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() { "_".to_string() } else { s }
}

/// Entity path of the `i`-th finger body mesh, e.g. `world/finger/mesh/03_joint_parent0`.
pub fn finger_mesh(i: usize, name: &str) -> String {
    child(FINGER_MESHES, &format!("{i:02}_{name}"))
}

/// Entity path of the `i`-th finger body cage.
pub fn cage(i: usize, name: &str) -> String {
    child(CAGES, &format!("{i:02}_{name}"))
}

/// Entity path of the `i`-th simulated link.
pub fn link(i: usize, name: &str) -> String {
    child(LINKS, &format!("{i:02}_{name}"))
}

/// Entity path of the `i`-th object.
pub fn object(i: usize, name: &str) -> String {
    child(OBJECTS, &format!("{i:02}_{name}"))
}

/// Entity path of one loss term series.
pub fn loss_term(name: &str) -> String {
    child(LOSS_TERMS, name)
}

/// Entity path of morphology parameter `k` (0-based), named by its key: `morph/p/joint_1_width`.
pub fn morph_param(k: usize) -> String {
    param_child(MORPH_PARAMS, k)
}

/// Entity path `parent/<key of parameter k>` (`prediction/p/joint_1_width`).
pub(crate) fn param_child(parent: &str, k: usize) -> String {
    let key = crate::morph::PARAM_KEYS
        .get(k)
        .copied()
        .unwrap_or("unknown");
    child(parent, key)
}

/// Entity path of a scenario's task features: `task/flip-box`.
pub(crate) fn task_of(scenario: &str) -> String {
    child(TASK, scenario)
}

/// Root of one compare arm's entities in a studio session: `compare/task2morph`.
pub fn compare_arm(method: &str) -> String {
    child(COMPARE, method)
}
