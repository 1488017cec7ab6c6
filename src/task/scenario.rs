//! The scenario table: Finger Reach, Flip Box and Rotate Plank, their task features, scenes and
//! losses (scenarios.md §3, §6, §8).

use std::f64::consts::FRAC_PI_2;
use std::path::Path;

use super::error::TaskError;
use super::scene::{EndEffector, JointSpec, PointSide, Scene, Surface, eval3};
use crate::morph::design::{BODIES, JointKind as MorphJoint, NUM_BODIES};
use crate::morph::{ComponentLibrary, DesignBounds, FingerSimParams, finger_sim_params};
use crate::sim::scalar::Real;
use crate::sim::{
    BodySpec, ContactParams, DesignParams, Integrator, JointKind, LinkSpec, Model, ModelBuilder,
    SimOptions, StepState,
};
use nalgebra::Vector3;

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

const fn feat(name: &'static str, description: &'static str, lo: f64, hi: f64) -> Feature {
    Feature {
        name,
        unit: "cm",
        description,
        range: (lo, hi),
    }
}

const REACH_FEATURES: [Feature; 12] = [
    feat("t0x", "target 0 x", -5.0, 25.0),
    feat("t0y", "target 0 y", -25.0, 25.0),
    feat("t0z", "target 0 z", -25.0, 25.0),
    feat("t1x", "target 1 x", -5.0, 25.0),
    feat("t1y", "target 1 y", -25.0, 25.0),
    feat("t1z", "target 1 z", -25.0, 25.0),
    feat("t2x", "target 2 x", -5.0, 25.0),
    feat("t2y", "target 2 y", -25.0, 25.0),
    feat("t2z", "target 2 z", -25.0, 25.0),
    feat("t3x", "target 3 x", -5.0, 25.0),
    feat("t3y", "target 3 y", -25.0, 25.0),
    feat("t3z", "target 3 z", -25.0, 25.0),
];

const FLIP_FEATURES: [Feature; 5] = [
    feat("x", "box hinge x", -25.0, 25.0),
    feat("y", "box hinge y", -5.0, 5.0),
    feat("a", "box size along x", 2.0, 9.0),
    feat("b", "box size along y", 2.0, 9.0),
    feat("c", "box height", 2.0, 9.0),
];

const ROTATE_FEATURES: [Feature; 2] = [
    feat("x", "stake x", -5.0, 25.0),
    feat("y", "stake y", -10.0, 10.0),
];

/// A named loss term: its weight in the total loss.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LossTerm {
    /// Name (`f_u`, `f_task`, `f_touch`, `f_flip`, `f_rotate`).
    pub name: &'static str,
    /// Weight in the loss (the reported term is unweighted).
    pub weight: f64,
    /// What it measures.
    pub description: &'static str,
}

/// The three scenarios.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Scenario {
    /// Finger Reach: the fingertip visits 4 targets in turn.
    FingerReach,
    /// Flip Box: flip a box hinged about an edge by 90°.
    FlipBox,
    /// Rotate Plank: rotate a plank on a stake by −90°.
    RotatePlank,
}

impl Scenario {
    /// Every scenario.
    pub const ALL: [Scenario; 3] = [
        Scenario::FingerReach,
        Scenario::FlipBox,
        Scenario::RotatePlank,
    ];

    /// CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::FingerReach => "finger-reach",
            Scenario::FlipBox => "flip-box",
            Scenario::RotatePlank => "rotate-plank",
        }
    }

    /// Looks a scenario up by its CLI name (also accepts `reach`, `flip`, `rotate` and `_`).
    pub fn from_name(name: &str) -> Result<Scenario, TaskError> {
        let n = name.to_ascii_lowercase().replace('_', "-");
        match n.as_str() {
            "finger-reach" | "reach" => Ok(Scenario::FingerReach),
            "flip-box" | "flip" => Ok(Scenario::FlipBox),
            "rotate-plank" | "rotate" => Ok(Scenario::RotatePlank),
            _ => Err(TaskError::UnknownScenario(name.to_string())),
        }
    }

    /// The task features.
    pub fn features(self) -> &'static [Feature] {
        match self {
            Scenario::FingerReach => &REACH_FEATURES,
            Scenario::FlipBox => &FLIP_FEATURES,
            Scenario::RotatePlank => &ROTATE_FEATURES,
        }
    }

    /// Feature names.
    pub fn feature_names(self) -> Vec<&'static str> {
        self.features().iter().map(|f| f.name).collect()
    }

    /// The loss terms, in reporting order.
    pub fn loss_terms(self) -> &'static [LossTerm] {
        const U: &str = "Σ_i |u_i|², u = tanh(a)";
        match self {
            Scenario::FingerReach => &[
                LossTerm {
                    name: "f_u",
                    weight: 0.1,
                    description: U,
                },
                LossTerm {
                    name: "f_task",
                    weight: 10.0,
                    description: "Σ_i |x_ee(i) − T_k(i)| (unsquared)",
                },
            ],
            Scenario::FlipBox => &[
                LossTerm {
                    name: "f_u",
                    weight: 5.0,
                    description: U,
                },
                LossTerm {
                    name: "f_touch",
                    weight: 1.0,
                    description: "Σ_{i<15} |x_ee(i) − x_box(i)|²",
                },
                LossTerm {
                    name: "f_flip",
                    weight: 50.0,
                    description: "Σ_i (θ(i) − π/2)²",
                },
            ],
            Scenario::RotatePlank => &[
                LossTerm {
                    name: "f_u",
                    weight: 5.0,
                    description: U,
                },
                LossTerm {
                    name: "f_touch",
                    weight: 0.1,
                    description: "Σ_i |x_ee(i) − x_stake|²",
                },
                LossTerm {
                    name: "f_rotate",
                    weight: 1000.0,
                    description: "(θ_T + π/2)²",
                },
            ],
        }
    }

    /// The embedded scene file text.
    pub fn scene_text(self) -> &'static str {
        match self {
            Scenario::FingerReach => include_str!("../../assets/scenes/finger_reach.ron"),
            Scenario::FlipBox => include_str!("../../assets/scenes/flip_box.ron"),
            Scenario::RotatePlank => include_str!("../../assets/scenes/rotate_plank.ron"),
        }
    }

    /// The scene file name under `assets/scenes/`.
    pub fn scene_file(self) -> &'static str {
        match self {
            Scenario::FingerReach => "finger_reach.ron",
            Scenario::FlipBox => "flip_box.ron",
            Scenario::RotatePlank => "rotate_plank.ron",
        }
    }

    /// The embedded scene.
    pub fn scene(self) -> Result<Scene, TaskError> {
        Scene::parse(
            self.scene_text(),
            &format!("<embedded>/assets/scenes/{}", self.scene_file()),
            &self.feature_names(),
        )
    }

    /// A scene from a file.
    pub fn load_scene(self, path: &Path) -> Result<Scene, TaskError> {
        Scene::load(path, &self.feature_names())
    }

    /// The fixed task of the reference's test scripts: reach DH's 4 targets, flip (15, 0, 5, 5, 5),
    /// rotate the seed-9 stake (8.52, −4.4).
    pub fn default_task(self) -> Vec<f64> {
        match self {
            Scenario::FingerReach => vec![
                10.0, -5.0, -5.0, 10.0, -5.0, 5.0, 20.0, 10.0, 10.0, 20.0, 10.0, -10.0,
            ],
            Scenario::FlipBox => vec![15.0, 0.0, 5.0, 5.0, 5.0],
            Scenario::RotatePlank => vec![8.52, -4.4],
        }
    }

    /// Checks a feature vector: length, finiteness and ranges; the error names the feature.
    pub fn check_features(self, values: &[f64]) -> Result<(), TaskError> {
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
}

impl std::fmt::Display for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

fn v3(t: (f64, f64, f64)) -> [f64; 3] {
    [t.0, t.1, t.2]
}

fn joint_kind(j: &JointSpec) -> JointKind {
    match j {
        JointSpec::Fixed => JointKind::Fixed,
        JointSpec::Revolute { axis } => JointKind::Revolute { axis: v3(*axis) },
        JointSpec::Planar { axis0, axis1 } => JointKind::Planar {
            axis0: v3(*axis0),
            axis1: v3(*axis1),
        },
        JointSpec::Free2d => JointKind::Free2d,
        JointSpec::SphericalExp => JointKind::SphericalExp,
    }
}

fn contact(p: &super::scene::ContactSpec) -> ContactParams {
    ContactParams {
        kn: p.kn,
        kt: p.kt,
        mu: p.mu,
        kd: p.kd,
        onset: p.onset,
    }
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

/// A scenario with its task features applied: the scene, the simulation model at P = 1 and the
/// loss. Build episodes with [`Task::episode`](super::episode).
#[derive(Clone, Debug)]
pub struct Task {
    /// The scenario.
    pub scenario: Scenario,
    /// Its scene.
    pub scene: Scene,
    /// The task feature values.
    pub features: Vec<f64>,
    /// The simulation model (design at P = 1).
    pub model: Model,
    /// Bounds of the morphology parameters.
    pub bounds: DesignBounds,
    pub(crate) lib: &'static ComponentLibrary,
}

impl Task {
    /// The task with the embedded scene.
    pub fn new(scenario: Scenario, features: &[f64]) -> Result<Task, TaskError> {
        Self::with_scene(scenario, scenario.scene()?, features)
    }

    /// The task with a given scene.
    pub fn with_scene(
        scenario: Scenario,
        scene: Scene,
        features: &[f64],
    ) -> Result<Task, TaskError> {
        scenario.check_features(features)?;
        let lib = ComponentLibrary::default_library()?;
        let bounds = DesignBounds::uniform(scene.morph_bounds.0, scene.morph_bounds.1);
        let model = build_model(scenario, &scene, features, lib)?;
        Ok(Task {
            scenario,
            scene,
            features: features.to_vec(),
            model,
            bounds,
            lib,
        })
    }

    /// Control steps.
    pub fn control_steps(&self) -> usize {
        self.scene.horizon / self.scene.sub_steps
    }

    /// Actuated inputs per control step.
    pub fn nu(&self) -> usize {
        self.model.nu
    }

    /// Length of the control vector a (`control_steps × nu`, step-major).
    pub fn control_dim(&self) -> usize {
        self.control_steps() * self.nu()
    }

    /// The simulation parameters for finger parameters `f` (generic: f64 or duals over P), on top
    /// of `base` (the model's design in the same scalar).
    pub fn design_from_finger<T: Real>(
        &self,
        base: &DesignParams<T>,
        f: &FingerSimParams<T>,
    ) -> DesignParams<T> {
        let mut d = base.clone();
        let root = self.scene.finger.root_translation;
        let rt = [T::cst(root.0), T::cst(root.1), T::cst(root.2)];
        let vec3 = |a: &[T; 3]| Vector3::new(a[0], a[1], a[2]);
        for i in 0..NUM_BODIES {
            let mut jt = vec3(&f.joint_translation[i]);
            if i == 0 {
                jt += vec3(&rt);
            }
            d.joint_translation[i] = jt;
            d.body_translation[i] = vec3(&f.body_translation[i]);
            d.mass[i] = f.mass[i];
            d.inertia[i] = vec3(&f.inertia[i]);
            if self.scene.finger.contact_points {
                d.contact_points[i] = f.contact_points[i].iter().map(vec3).collect();
            }
            d.contact_scale[i] = f.contact_scale[i];
        }
        d.variable_points[0] = match self.scene.finger.end_effector {
            EndEffector::TipCentreTop => vec3(&f.end_effector),
            EndEffector::TipEnd => vec3(&f.end_effector_tip_end),
        };
        d
    }

    /// The f64 simulation parameters for morphology `p` (checked against the bounds).
    pub fn design_f64(&self, p: &[f64; 9]) -> Result<DesignParams<f64>, TaskError> {
        let f = finger_sim_params(p, self.lib, &self.bounds)?;
        Ok(self.design_from_finger(&self.model.design, &f))
    }

    /// The loss of a rollout's states given the per-control-step inputs `u` (post-tanh).
    pub fn loss(&self, states: &[StepState], u: &[Vec<f64>]) -> LossEval {
        let ss = self.scene.sub_steps;
        let n = self.control_steps();
        let nq = self.model.ndof;
        let nvar = self.model.variables.len();
        let mut dq = vec![vec![0.0; nq]; states.len()];
        let mut dvar = vec![vec![[0.0; 3]; nvar]; states.len()];
        let terms_spec = self.scenario.loss_terms();
        let coef_u = terms_spec[0].weight;
        let mut terms = vec![0.0; terms_spec.len()];
        let mut du_explicit = Vec::with_capacity(n);
        for ui in u.iter().take(n) {
            terms[0] += ui.iter().map(|x| x * x).sum::<f64>();
            du_explicit.push(ui.iter().map(|x| 2.0 * coef_u * x).collect());
        }
        let sub = |a: &[f64; 3], b: &[f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        let norm = |d: &[f64; 3]| (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        match self.scenario {
            Scenario::FingerReach => {
                let w = terms_spec[1].weight;
                for i in 0..n {
                    let t = (i + 1) * ss;
                    let k = ((i * ss) / 150).min(3);
                    let target = [
                        self.features[3 * k],
                        self.features[3 * k + 1],
                        self.features[3 * k + 2],
                    ];
                    let d = sub(&states[t].variables[0], &target);
                    let dist = norm(&d);
                    terms[1] += dist;
                    let s = w / dist.max(1e-5);
                    dvar[t][0] = [s * d[0], s * d[1], s * d[2]];
                }
            }
            Scenario::FlipBox => {
                let (wt, wf) = (terms_spec[1].weight, terms_spec[2].weight);
                for i in 0..n {
                    let t = (i + 1) * ss;
                    if i < n / 2 {
                        let d = sub(&states[t].variables[0], &states[t].variables[1]);
                        terms[1] += d.iter().map(|x| x * x).sum::<f64>();
                        dvar[t][0] = [2.0 * wt * d[0], 2.0 * wt * d[1], 2.0 * wt * d[2]];
                        dvar[t][1] = [-2.0 * wt * d[0], -2.0 * wt * d[1], -2.0 * wt * d[2]];
                    }
                    let e = states[t].q[nq - 1] - FRAC_PI_2;
                    terms[2] += e * e;
                    dq[t][nq - 1] = 2.0 * wf * e;
                }
            }
            Scenario::RotatePlank => {
                let (wt, wr) = (terms_spec[1].weight, terms_spec[2].weight);
                for i in 0..n {
                    let t = (i + 1) * ss;
                    let d = sub(&states[t].variables[0], &states[t].variables[1]);
                    terms[1] += d.iter().map(|x| x * x).sum::<f64>();
                    dvar[t][0] = [2.0 * wt * d[0], 2.0 * wt * d[1], 2.0 * wt * d[2]];
                    dvar[t][1] = [-2.0 * wt * d[0], -2.0 * wt * d[1], -2.0 * wt * d[2]];
                }
                let t = n * ss;
                let e = states[t].q[nq - 1] + FRAC_PI_2;
                terms[2] = e * e;
                dq[t][nq - 1] = 2.0 * wr * e;
            }
        }
        let loss = terms
            .iter()
            .zip(terms_spec)
            .map(|(v, s)| v * s.weight)
            .sum();
        LossEval {
            loss,
            terms,
            dq,
            dvar,
            du_explicit,
        }
    }
}

// the simulation model of a scene with its task features, finger at P = 1.
fn build_model(
    scenario: Scenario,
    scene: &Scene,
    features: &[f64],
    lib: &ComponentLibrary,
) -> Result<Model, TaskError> {
    let names = scenario.feature_names();
    let bounds = DesignBounds::uniform(scene.morph_bounds.0, scene.morph_bounds.1);
    let f = finger_sim_params(&[1.0; 9], lib, &bounds)?;
    let mut b = ModelBuilder::new();
    let mut newton = crate::sim::NewtonOptions::default();
    if let Some(n) = scene.newton_max_iter {
        newton.max_iter = n;
    }
    b.options(SimOptions {
        newton,
        h: scene.h,
        integrator: match scene.integrator {
            super::scene::IntegratorSpec::Bdf1 => Integrator::Bdf1,
            super::scene::IntegratorSpec::Bdf2 => Integrator::Bdf2,
        },
        gravity: v3(scene.gravity),
    });
    if let Some(g) = &scene.ground {
        b.ground(v3(g.origin), v3(g.normal));
    }
    let fs = &scene.finger;
    let rev = |axis: [f64; 3]| JointKind::Revolute { axis };
    let mut finger = Vec::with_capacity(NUM_BODIES);
    let mut parent = None;
    for (i, spec) in BODIES.iter().enumerate() {
        let (joint, motor, damping) = match spec.joint {
            MorphJoint::Root => {
                let j = joint_kind(&fs.root_joint);
                let m = if j.ndof() > 0 { fs.root_motor } else { None };
                (j, m, fs.root_damping)
            }
            MorphJoint::Fixed => (JointKind::Fixed, None, 0.0),
            MorphJoint::Revolute([0, 0, 1]) => match fs.abduction_motor {
                Some(r) => (rev([0.0, 0.0, 1.0]), Some(r), fs.joint_damping),
                None => (JointKind::Fixed, None, 0.0),
            },
            MorphJoint::Revolute(ax) => (
                rev([f64::from(ax[0]), f64::from(ax[1]), f64::from(ax[2])]),
                Some(fs.flexion_motor),
                fs.joint_damping,
            ),
        };
        let body = BodySpec {
            mass: f.mass[i],
            inertia: f.inertia[i],
            translation: f.body_translation[i],
            rotation: [0.0; 3],
            contact_points: if fs.contact_points {
                f.contact_points[i].clone()
            } else {
                Vec::new()
            },
            contact_scale: f.contact_scale[i],
            cuboid: None,
        };
        let mut t = f.joint_translation[i];
        let mut r = [0.0; 3];
        if i == 0 {
            let rt = v3(fs.root_translation);
            t = [t[0] + rt[0], t[1] + rt[1], t[2] + rt[2]];
            r = v3(fs.root_rotation);
        }
        let has_dof = joint.ndof() > 0;
        let mut link = LinkSpec::new(spec.component, parent, joint, t, body).rotated(r);
        if has_dof {
            link = link.damping(damping);
        }
        let idx = b.add_link(link);
        if let Some(range) = motor {
            b.add_motor(idx, -range, range);
        }
        finger.push(idx);
        parent = Some(idx);
    }
    let mut objects: Vec<(String, usize)> = Vec::new();
    let find = |objects: &[(String, usize)], n: &str| -> Result<usize, TaskError> {
        objects
            .iter()
            .find(|(m, _)| m == n)
            .map(|o| o.1)
            .ok_or_else(|| TaskError::Invalid(format!("unknown object {n:?}")))
    };
    for o in &scene.objects {
        let parent = match &o.parent {
            Some(p) => Some(find(&objects, p)?),
            None => None,
        };
        let size = eval3(&o.cuboid.size, &names, features)?;
        if size.iter().any(|&s| s <= 0.0 || !s.is_finite()) {
            return Err(TaskError::Invalid(format!(
                "object {:?} has a cuboid size {size:?}",
                o.name
            )));
        }
        let body =
            BodySpec::cuboid(size, o.cuboid.density).at(eval3(&o.cuboid.at, &names, features)?);
        let t = eval3(&o.translation, &names, features)?;
        let joint = joint_kind(&o.joint);
        let has_dof = joint.ndof() > 0;
        let mut link = LinkSpec::new(&o.name, parent, joint, t, body);
        if has_dof {
            link = link.damping(o.damping);
        }
        let idx = b.add_link(link);
        objects.push((o.name.clone(), idx));
    }
    for c in &scene.contacts {
        let params = contact(&c.params);
        let points: Vec<usize> = match &c.points {
            PointSide::Finger => finger.clone(),
            PointSide::Object(n) => vec![find(&objects, n)?],
        };
        for &l in &points {
            match &c.with {
                Surface::Ground => {
                    b.add_ground_contact(l, params);
                }
                Surface::Object(n) => {
                    let o = find(&objects, n)?;
                    b.add_cuboid_contact(l, o, params);
                }
            }
        }
    }
    let ee = match fs.end_effector {
        EndEffector::TipCentreTop => f.end_effector,
        EndEffector::TipEnd => f.end_effector_tip_end,
    };
    b.add_variable("fingertip", finger[NUM_BODIES - 1], ee);
    for v in &scene.variables {
        let o = find(&objects, &v.object)?;
        b.add_variable(&v.name, o, eval3(&v.point, &names, features)?);
    }
    Ok(b.build()?)
}
