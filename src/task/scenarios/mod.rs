//! The scenario registry: Finger Reach, Flip Box, Rotate Plank and Turn Wheel
//! (docs/scenarios.md §3, §6, §8, §9).
//!
//! Each scenario is one file holding everything that makes it that scenario: its task features
//! (names, units, ranges: the paper's Table I), its loss terms and weights, its embedded scene
//! file, its default (test-script) task, its loss and the admission test of Task2Morph training.
//! That file exports one constant, a [`ScenarioDef`]; the `scenarios!` table below is the one
//! registry: it declares the [`Scenario`] enum, [`Scenario::ALL`] (what the CLI, the studio and the
//! tests list) and the lookup of each scenario's definition.
//!
//! # Adding a scenario
//!
//! One new file, its `mod` line and one registry line. The file `src/task/scenarios/push_block.rs`:
//!
//! ```ignore
//! //! Push Block: push a block along the ground to a target.
//! use super::{Admission, Feature, LossEval, LossTerm, ScenarioDef, StudioHandle, effort, feat};
//! use super::term_index;
//! use crate::sim::StepState;
//! use crate::task::Task;
//!
//! pub(super) const DEF: ScenarioDef = ScenarioDef {
//!     name: "push-block",
//!     title: "Push Block",
//!     aliases: &["push"],
//!     features: &[feat("x", "block x", 0.0, 20.0), feat("y", "block y", -5.0, 5.0)],
//!     loss_terms: &[effort(1.0), LossTerm { name: "f_push", weight: 10.0, description: "…" }],
//!     scene_file: "push_block.ron",
//!     scene_text: include_str!("../../../assets/scenes/push_block.ron"),
//!     default_task: &[10.0, 0.0],
//!     admission: Admission { term: "f_push", threshold: 1.0 },
//!     max_iter: 100,
//!     cross_schedule: false,
//!     model: None,
//!     targets: &[],
//!     goal_angle: None,
//!     handles: &[StudioHandle::MoveBoxes { movable_only: true, x: "x", y: "y" }],
//!     task_loss,
//! };
//!
//! // the loss terms by name (a wrong name fails the build).
//! const F_PUSH: usize = term_index(DEF.loss_terms, "f_push");
//! // the task terms of a rollout (`out.terms[F_PUSH]`, with their partials).
//! fn task_loss(task: &Task, states: &[StepState], out: &mut LossEval) { /* … */ }
//! ```
//!
//! the line `mod push_block;` beside the other scenario modules, and in the table below the line
//! `PushBlock => push_block,` (with its `///` doc line). The CLI (`--scenario push-block`, the
//! names and iteration budgets every `--help` lists, `task2morph scenarios`, `bench`,
//! `experiment paper`), Python's `scenarios()`, the recorder (targets), the studio (picker
//! title, targets, goal ghost, drag handles) and the tests that iterate [`Scenario::ALL`] pick it
//! up. The test-only scenario `probe.rs` is such a file. It is compiled into the library's unit
//! tests only (`cfg(test)`, not a cargo feature: no user's build has it, `--all-features`
//! included); its own tests and those of the CLI's `registry_help` and `bench_report` check the
//! promise (the integration tests and the Python module link the library without it).

use std::path::Path;

use super::Task;
use super::error::TaskError;
use super::scene::Scene;
use crate::sim::StepState;

/// A named task feature with its unit and admissible range (the paper's Table I).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Feature {
    /// Name (as used in scene expressions).
    pub name: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// What it is.
    pub description: &'static str,
    /// Inclusive range `[lo, hi]`.
    pub range: (f64, f64),
}

/// A feature in centimetres with its range `[lo, hi]`.
pub(crate) const fn feat(
    name: &'static str,
    description: &'static str,
    lo: f64,
    hi: f64,
) -> Feature {
    Feature {
        name,
        unit: "cm",
        description,
        range: (lo, hi),
    }
}

/// A named loss term: its weight in the total loss.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LossTerm {
    /// Name (`f_u`, `f_task`, `f_touch`, `f_flip`, `f_rotate`, `f_turn`).
    pub name: &'static str,
    /// Weight in the loss (the reported term is unweighted).
    pub weight: f64,
    /// What it measures.
    pub description: &'static str,
}

/// The effort term `f_u` every scenario has first, with its weight.
pub(crate) const fn effort(weight: f64) -> LossTerm {
    LossTerm {
        name: "f_u",
        weight,
        description: "Σ_i |u_i|², u = tanh(a)",
    }
}

/// The index of the loss term named `name` in `terms`, for a scenario's task loss to name its
/// terms instead of counting them (`const F_FLIP: usize = term_index(&LOSS_TERMS, "f_flip");`,
/// then `out.terms[F_FLIP]`, `LOSS_TERMS[F_FLIP].weight`). Evaluated at compile time: a name that
/// is not in `terms` fails the build.
const fn term_index(terms: &[LossTerm], name: &str) -> usize {
    let want = name.as_bytes();
    let mut i = 0;
    while i < terms.len() {
        let have = terms[i].name.as_bytes();
        if have.len() == want.len() {
            let mut k = 0;
            while k < want.len() && have[k] == want[k] {
                k += 1;
            }
            if k == want.len() {
                return i;
            }
        }
        i += 1;
    }
    panic!("no loss term of that name")
}

/// The admission test of Task2Morph training (docs/scenarios.md §6): a design run's result enters
/// the training buffer when its unweighted term `term` is at most `threshold`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Admission {
    /// The unweighted loss term compared (one of the scenario's [`LossTerm`] names).
    pub term: &'static str,
    /// The largest admitted value.
    pub threshold: f64,
}

/// The loss of one rollout: value, unweighted terms, and its partials.
#[derive(Clone, Debug, PartialEq)]
pub struct LossEval {
    /// Total (weighted) loss.
    pub loss: f64,
    /// Unweighted terms, in [`Scenario::loss_terms`] order.
    pub terms: Vec<f64>,
    /// ∂L/∂q per state (states 0..=T).
    pub dq: Vec<Vec<f64>>,
    /// ∂L/∂variables per state.
    pub dvar: Vec<Vec<[f64; 3]>>,
    /// Explicit ∂L/∂u per control step (the effort term).
    pub du_explicit: Vec<Vec<f64>>,
}

/// The task terms of a scenario's loss: adds `terms[1..]` (unweighted) and their weighted
/// partials `dq`, `dvar` to `out`, for the states of a rollout of `task`.
pub type TaskLossFn = fn(task: &Task, states: &[StepState], out: &mut LossEval);

/// A trained model shipped with the program for a scenario (`assets/models/`, made by
/// `task2morph train`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BundledModel {
    /// The file name under `assets/models/`.
    pub file: &'static str,
    /// The embedded file text.
    pub text: &'static str,
    /// How it was trained on top of the regression ensemble (`None`: it is the regression
    /// ensemble, the paper recipe's online training and the refit on its log).
    pub objective: Option<ObjectiveRefinement>,
}

/// A bundled model trained by the objective recipe (docs/mapping.md, "The objective recipe")
/// from the scenario's regression ensemble: what `bench --task2morph` reruns to check it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ObjectiveRefinement {
    /// The regression ensemble it started from, a file under `assets/models/` (not embedded).
    pub warm_start: &'static str,
    /// `train --tasks`.
    pub tasks: usize,
    /// `train --judge-starts`.
    pub judge_starts: usize,
    /// `train --passes`.
    pub passes: usize,
}

/// A thing of the task the studio lets the user drag in the viewport, with the features it
/// changes named (the studio resolves the names to indices).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StudioHandle {
    /// Each of the scene's boxes (only the movable ones when `movable_only`) moves in the
    /// horizontal plane: its world x and y displacements add to features `x` and `y`.
    MoveBoxes {
        /// Only the boxes of non-fixed objects.
        movable_only: bool,
        /// The feature of world x.
        x: &'static str,
        /// The feature of world y.
        y: &'static str,
    },
    /// A point handle on one face of each movable box (box-frame axis `axis`, side `sign`);
    /// moving it along the face's outward normal adds `gain` times the displacement to `feature`.
    BoxFace {
        /// The box-frame axis of the face normal (0, 1, 2).
        axis: usize,
        /// The side of the face (+1 or −1).
        sign: f64,
        /// The feature changed.
        feature: &'static str,
        /// Feature change per unit face displacement.
        gain: f64,
    },
    /// Each target point of [`ScenarioDef::targets`] moves in the horizontal plane (its x and y
    /// features; its height is held).
    MoveTargets,
}

/// Everything that defines a scenario (one constant per scenario file).
#[derive(Clone, Copy, Debug)]
pub struct ScenarioDef {
    /// CLI name (`finger-reach`).
    pub name: &'static str,
    /// Display name (`Finger Reach`: the studio's picker).
    pub title: &'static str,
    /// Other accepted names (`reach`).
    pub aliases: &'static [&'static str],
    /// The task features.
    pub features: &'static [Feature],
    /// The loss terms in reporting order; the first is the effort term `f_u`.
    pub loss_terms: &'static [LossTerm],
    /// The scene file name under `assets/scenes/`.
    pub scene_file: &'static str,
    /// The embedded scene file text.
    pub scene_text: &'static str,
    /// The fixed task of the reference's test scripts.
    pub default_task: &'static [f64],
    /// The admission test of Task2Morph training.
    pub admission: Admission,
    /// The L-BFGS-B iteration cap of its co-design runs (docs/scenarios.md §7).
    pub max_iter: usize,
    /// Whether its `task2morph` runs follow the `cross` schedule (the joint start from P = 1
    /// beside the controls-only start at the prediction) instead of `two-starts` (both at the
    /// prediction): chosen per scenario on validation (docs/mapping.md, "The cross schedule").
    pub cross_schedule: bool,
    /// The trained model shipped for it, if any.
    pub model: Option<BundledModel>,
    /// Target points the task places, each as the names of its x, y and z features (drawn by
    /// the studio and the recorder).
    pub targets: &'static [[&'static str; 3]],
    /// The goal pose the studio draws as a ghost: the angle (rad) of the scene's last joint
    /// (the object's hinge) that the task asks for; `None` for no ghost.
    pub goal_angle: Option<f64>,
    /// What the studio lets the user drag, in picking order.
    pub handles: &'static [StudioHandle],
    /// The task terms of the loss.
    pub task_loss: TaskLossFn,
}

// The scenario files: ordinary modules, so that `cargo fmt` and every tool read them.
mod finger_reach;
mod flip_box;
#[cfg(test)]
mod probe;
mod rotate_plank;
mod turn_wheel;

// the registry: declares `Scenario` with one variant per line (naming its module above),
// `Scenario::ALL` and `Scenario::def`; a line may carry a `#[cfg(...)]` after its docs.
macro_rules! scenarios {
    ($($(#[doc = $doc:literal])* $(#[cfg($cfg:meta)])? $variant:ident => $module:ident,)+) => {
        /// The scenarios (one file each under `task/scenarios/`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Scenario {
            $($(#[doc = $doc])* $(#[cfg($cfg)])? $variant,)+
        }

        impl Scenario {
            /// Every scenario, in registry order.
            pub const ALL: [Scenario; [$($(#[cfg($cfg)])? stringify!($variant)),+].len()] =
                [$($(#[cfg($cfg)])? Scenario::$variant),+];

            /// The definition of this scenario (its file's constant).
            pub fn def(self) -> &'static ScenarioDef {
                match self {
                    $($(#[cfg($cfg)])? Scenario::$variant => &$module::DEF,)+
                }
            }
        }
    };
}

scenarios! {
    /// Finger Reach: the fingertip visits 4 targets in turn.
    FingerReach => finger_reach,
    /// Flip Box: flip a box hinged about an edge by 90°.
    FlipBox => flip_box,
    /// Rotate Plank: rotate a plank on a stake by −90°.
    RotatePlank => rotate_plank,
    /// Turn Wheel: turn a 12-sided wheel on a fixed axle by 90° through friction.
    TurnWheel => turn_wheel,
    /// Probe (tests only): the fingertip reaches a point above a post; it proves that a scenario
    /// is one file and one registry line.
    #[cfg(test)]
    Probe => probe,
}

impl Scenario {
    /// CLI name.
    pub fn name(self) -> &'static str {
        self.def().name
    }

    /// Looks a scenario up by its CLI name or an alias (`reach`, `flip`, `rotate`); case and
    /// `_` for `-` do not matter.
    pub fn from_name(name: &str) -> Result<Scenario, TaskError> {
        let n = name.to_ascii_lowercase().replace('_', "-");
        Scenario::ALL
            .into_iter()
            .find(|s| s.def().name == n || s.def().aliases.contains(&n.as_str()))
            .ok_or_else(|| {
                let known: Vec<&str> = Scenario::ALL.iter().map(|s| s.name()).collect();
                TaskError::UnknownScenario(name.to_string(), known.join(", "))
            })
    }

    /// Display name (the studio's picker).
    pub fn title(self) -> &'static str {
        self.def().title
    }

    /// The L-BFGS-B iteration cap of its co-design runs (docs/scenarios.md §7).
    pub fn max_iter(self) -> usize {
        self.def().max_iter
    }

    /// Whether its `task2morph` runs follow the `cross` schedule ([`ScenarioDef::cross_schedule`]).
    pub fn cross_schedule(self) -> bool {
        self.def().cross_schedule
    }

    /// The trained model shipped for it, if any.
    pub fn bundled_model(self) -> Option<BundledModel> {
        self.def().model
    }

    /// The index of the feature named `name`.
    pub fn feature_index(self, name: &str) -> Option<usize> {
        self.features().iter().position(|f| f.name == name)
    }

    /// The target points the task `features` place (in the order of [`ScenarioDef::targets`]).
    pub fn targets(self, features: &[f64]) -> Vec<[f64; 3]> {
        self.target_indices()
            .iter()
            .filter_map(|&[x, y, z]| {
                Some([*features.get(x)?, *features.get(y)?, *features.get(z)?])
            })
            .collect()
    }

    /// The feature indices of each target's x, y and z.
    pub fn target_indices(self) -> Vec<[usize; 3]> {
        self.def()
            .targets
            .iter()
            .filter_map(|names| {
                let [x, y, z] = names.map(|n| self.feature_index(n));
                Some([x?, y?, z?])
            })
            .collect()
    }

    /// The goal angle (rad) of the scene's last joint that the studio's ghost shows, if any.
    pub fn goal_angle(self) -> Option<f64> {
        self.def().goal_angle
    }

    /// What the studio lets the user drag.
    pub fn studio_handles(self) -> &'static [StudioHandle] {
        self.def().handles
    }

    /// The task features.
    pub fn features(self) -> &'static [Feature] {
        self.def().features
    }

    /// Feature names.
    pub fn feature_names(self) -> Vec<&'static str> {
        self.features().iter().map(|f| f.name).collect()
    }

    /// The loss terms, in reporting order.
    pub fn loss_terms(self) -> &'static [LossTerm] {
        self.def().loss_terms
    }

    /// The admission test of Task2Morph training as `(term name, threshold)`: a result is
    /// admitted when that unweighted term is at most the threshold (docs/scenarios.md §6: flip
    /// `f_flip ≤ 30`, rotate `f_rotate ≤ 2` as in the reference; reach `f_task ≤ 50`, the
    /// reference's 200 over 120 control steps rescaled to our 30; wheel, ours, `f_turn ≤ 10`).
    pub fn admission(self) -> (&'static str, f64) {
        let a = self.def().admission;
        (a.term, a.threshold)
    }

    /// The embedded scene file text.
    pub fn scene_text(self) -> &'static str {
        self.def().scene_text
    }

    /// The scene file name under `assets/scenes/`.
    pub fn scene_file(self) -> &'static str {
        self.def().scene_file
    }

    /// The `name` its scene files carry: the scene file's stem (`flip_box`).
    pub fn scene_name(self) -> &'static str {
        self.scene_file().trim_end_matches(".ron")
    }

    /// The embedded scene.
    pub fn scene(self) -> Result<Scene, TaskError> {
        Scene::parse(
            self.scene_text(),
            &format!("<embedded>/assets/scenes/{}", self.scene_file()),
            &self.feature_names(),
        )
    }

    /// A scene from a file; a scene written for another scenario is refused.
    pub fn load_scene(self, path: &Path) -> Result<Scene, TaskError> {
        Scene::load_for(path, self.scene_name(), &self.feature_names())
    }

    /// A scene from text, checked as [`Scenario::load_scene`] checks a file (`file` names it).
    pub fn parse_scene(self, text: &str, file: &str) -> Result<Scene, TaskError> {
        Scene::parse_for(text, file, self.scene_name(), &self.feature_names())
    }

    /// The fixed task of the reference's test scripts: reach DH's 4 targets, flip (15, 0, 5, 5, 5),
    /// rotate the seed-9 stake (8.52, −4.4).
    pub fn default_task(self) -> Vec<f64> {
        self.def().default_task.to_vec()
    }

    /// Checks a feature vector: length, finiteness and ranges; the error names the feature.
    pub fn check_features(self, values: &[f64]) -> Result<(), TaskError> {
        self.check_features_finite(values)?;
        for (f, &v) in self.features().iter().zip(values) {
            if v < f.range.0 || v > f.range.1 {
                return Err(TaskError::Feature {
                    name: f.name.to_string(),
                    value: v,
                    reason: format!(
                        "outside its range [{}, {}] {} ({})",
                        f.range.0, f.range.1, f.unit, f.description
                    ),
                });
            }
        }
        Ok(())
    }

    /// Checks a feature vector's length and finiteness only (values outside the ranges are
    /// allowed: see [`Scenario::extrapolated_features`]); the error names the feature.
    pub fn check_features_finite(self, values: &[f64]) -> Result<(), TaskError> {
        let feats = self.features();
        if values.len() != feats.len() {
            return Err(TaskError::FeatureCount {
                scenario: self.name(),
                expected: feats.len(),
                names: self.feature_names().join(","),
                found: values.len(),
            });
        }
        for (f, &v) in feats.iter().zip(values) {
            if !v.is_finite() {
                return Err(TaskError::Feature {
                    name: f.name.to_string(),
                    value: v,
                    reason: "not a finite number".into(),
                });
            }
        }
        Ok(())
    }

    /// One phrase per feature of `values` outside its range: `task feature a = -5 lies outside
    /// its range [2, 9] cm (box size along x)`, what an error names when the scene cannot be
    /// built there.
    pub fn features_outside(self, values: &[f64]) -> Vec<String> {
        self.features()
            .iter()
            .zip(values)
            .filter(|(f, v)| **v < f.range.0 || **v > f.range.1)
            .map(|(f, v)| {
                format!(
                    "task feature {} = {v} lies outside its range [{}, {}] {} ({})",
                    f.name, f.range.0, f.range.1, f.unit, f.description
                )
            })
            .collect()
    }

    /// One sentence per feature of `values` outside its range (the network extrapolates there).
    pub fn extrapolated_features(self, values: &[f64]) -> Vec<String> {
        self.features()
            .iter()
            .zip(values)
            .filter(|(f, v)| **v < f.range.0 || **v > f.range.1)
            .map(|(f, v)| {
                format!(
                    "task feature {} = {v} lies outside the training range [{}, {}] {} ({}): extrapolating",
                    f.name, f.range.0, f.range.1, f.unit, f.description
                )
            })
            .collect()
    }
}

impl std::fmt::Display for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// `a − b`.
pub(crate) fn sub3(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `|d|`.
pub(crate) fn norm3(d: &[f64; 3]) -> f64 {
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

#[cfg(test)]
mod tests {
    use super::{Scenario, StudioHandle};

    #[test]
    fn registry_names_aliases_and_admission_terms_are_consistent() {
        for s in Scenario::ALL {
            assert_eq!(Scenario::from_name(s.name()).unwrap(), s);
            for a in s.def().aliases {
                assert_eq!(Scenario::from_name(&a.to_uppercase()).unwrap(), s);
            }
            let (term, threshold) = s.admission();
            assert!(s.loss_terms().iter().any(|t| t.name == term), "{s}: {term}");
            assert!(threshold > 0.0);
            assert_eq!(s.loss_terms()[0].name, "f_u");
            // the names are distinct: a task loss's term by name is that one term.
            for (k, t) in s.loss_terms().iter().enumerate() {
                assert_eq!(
                    super::term_index(s.loss_terms(), t.name),
                    k,
                    "{s}: {}",
                    t.name
                );
            }
            s.check_features(&s.default_task()).unwrap();
            // every feature name the studio and recorder use is one of its features.
            assert_eq!(s.target_indices().len(), s.def().targets.len(), "{s}");
            for h in s.studio_handles() {
                let names = match *h {
                    StudioHandle::MoveBoxes { x, y, .. } => vec![x, y],
                    StudioHandle::BoxFace { feature, .. } => vec![feature],
                    StudioHandle::MoveTargets => vec![],
                };
                for n in names {
                    assert!(s.feature_index(n).is_some(), "{s}: handle feature {n}");
                }
            }
            assert!(s.max_iter() > 0 && !s.title().is_empty());
            // the scene file it names is the one it embeds (the probe's scene is inline).
            if s != Scenario::Probe {
                let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join("assets/scenes")
                    .join(s.scene_file());
                let text = std::fs::read_to_string(&path)
                    .unwrap_or_else(|e| panic!("{s}: {}: {e}", path.display()));
                assert_eq!(
                    text,
                    s.scene_text(),
                    "{s}: {} is not its scene",
                    path.display()
                );
            }
        }
        assert_eq!(Scenario::from_name("flip_box").unwrap(), Scenario::FlipBox);
        assert!(Scenario::from_name("push").is_err());
        assert_eq!(Scenario::FingerReach.admission(), ("f_task", 50.0));
        assert_eq!(Scenario::FlipBox.admission(), ("f_flip", 30.0));
        assert_eq!(Scenario::RotatePlank.admission(), ("f_rotate", 2.0));
        let f = Scenario::FingerReach.default_task();
        assert_eq!(Scenario::FingerReach.targets(&f)[1], [f[3], f[4], f[5]]);
        assert!(
            Scenario::FlipBox
                .targets(&Scenario::FlipBox.default_task())
                .is_empty()
        );
    }
}
