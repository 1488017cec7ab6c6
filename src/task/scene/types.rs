//! The types of a scene file (RON, `assets/scenes/*.ron`): simulation options, the finger's root
//! joint and actuators, object links, contact pairs, loss variables and morphology bounds. Only
//! data: reading is in [`super::Scene::parse`], checks in `checks` and `values`.

use serde::Deserialize;

use super::expr::Expr3;
use crate::task::object::ShapeSpec;

/// Integrator of a scene.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
pub enum IntegratorSpec {
    /// Implicit Euler.
    Bdf1,
    /// BDF2 with an SDIRK2 start.
    Bdf2,
}

/// A joint to the parent link (or the world).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum JointSpec {
    /// No degrees of freedom.
    Fixed,
    /// Rotation about `axis` (unit, joint frame).
    Revolute {
        /// Unit axis.
        axis: (f64, f64, f64),
    },
    /// Two translations along `axis0`, `axis1`.
    Planar {
        /// First axis.
        axis0: (f64, f64, f64),
        /// Second axis.
        axis1: (f64, f64, f64),
    },
    /// Translation in the joint frame's x–y plane and rotation about its z.
    Free2d,
    /// Three rotational dofs, exponential coordinates.
    SphericalExp,
}

/// Where the fingertip variable sits on the tip.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
pub enum EndEffector {
    /// `(L_tip/2, 0, h̄_tip/2)` (reach, flip).
    TipCentreTop,
    /// `(L_tip, 0, 0)` (rotate).
    TipEnd,
}

/// The finger: root joint and frame, damping, actuators.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FingerScene {
    /// joint0.
    pub root_joint: JointSpec,
    /// joint0 rest translation in the world.
    pub root_translation: (f64, f64, f64),
    /// joint0 rest rotation (rotation vector) in the world.
    pub root_rotation: (f64, f64, f64),
    /// Damping of joint0 (when it has dofs).
    pub root_damping: f64,
    /// Symmetric motor range ±r on joint0, or none.
    pub root_motor: Option<f64>,
    /// Damping of the revolute finger joints.
    pub joint_damping: f64,
    /// Motor range ±r of the knuckle abduction joint2 (about z); `None` makes joint2 fixed.
    pub abduction_motor: Option<f64>,
    /// Motor range ±r of the flexion joints 4, 7, 10.
    pub flexion_motor: f64,
    /// The fingertip variable (always variable 0).
    pub end_effector: EndEffector,
    /// Whether the finger bodies carry their contact points.
    pub contact_points: bool,
}

/// An object's body: its box and what fills it.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CuboidSpec {
    /// Side lengths.
    pub size: Expr3,
    /// Density.
    pub density: f64,
    /// Centre in the joint frame.
    pub at: Expr3,
    /// The shape fitted into the box (default: the box itself).
    #[serde(default)]
    pub shape: ShapeSpec,
}

/// An object link.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObjectScene {
    /// Unique name.
    pub name: String,
    /// Parent object (`None` = world).
    pub parent: Option<String>,
    /// Joint to the parent.
    pub joint: JointSpec,
    /// Joint rest translation in the parent frame.
    pub translation: Expr3,
    /// Joint damping.
    pub damping: f64,
    /// The body.
    pub cuboid: CuboidSpec,
}

/// Which body holds the contact points of a pair.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub enum PointSide {
    /// All 13 finger bodies.
    Finger,
    /// The named object's cuboid corners.
    Object(String),
}

/// What the points touch.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub enum Surface {
    /// The ground plane.
    Ground,
    /// The named object's cuboid.
    Object(String),
}

/// Penalty contact parameters.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Normal stiffness.
    pub kn: f64,
    /// Tangential stiffness.
    pub kt: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Normal damping.
    pub kd: f64,
    /// Touch-down smoothing depth (0 = the reference's kink).
    pub onset: f64,
}

/// A contact pair.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContactPair {
    /// The points.
    pub points: PointSide,
    /// The surface.
    pub with: Surface,
    /// Parameters (finger–object pairs are scaled by each finger body's contact scale).
    pub params: ContactSpec,
}

/// A variable on an object: a point in its joint frame.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VariableScene {
    /// Name.
    pub name: String,
    /// Object link.
    pub object: String,
    /// Point in the object's joint frame.
    pub point: Expr3,
}

/// The ground plane.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GroundScene {
    /// A point on the plane.
    pub origin: (f64, f64, f64),
    /// Unit normal.
    pub normal: (f64, f64, f64),
}

/// A whole scene file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The scenario this scene is for, by its scene name (`flip_box`); loading it for another
    /// scenario is refused.
    pub name: String,
    /// Time step (s).
    pub h: f64,
    /// Integrator.
    pub integrator: IntegratorSpec,
    /// Gravity (cm/s²).
    pub gravity: (f64, f64, f64),
    /// Number of simulation steps (a multiple of `sub_steps`).
    pub horizon: usize,
    /// Simulation steps per control step.
    pub sub_steps: usize,
    /// Newton iteration cap per implicit solve (default: the simulator's).
    #[serde(default)]
    pub newton_max_iter: Option<usize>,
    /// Bounds `[lo, hi]` of all 9 morphology parameters.
    pub morph_bounds: (f64, f64),
    /// Ground plane, if any.
    pub ground: Option<GroundScene>,
    /// The finger.
    pub finger: FingerScene,
    /// Object links, parents first.
    pub objects: Vec<ObjectScene>,
    /// Contact pairs.
    pub contacts: Vec<ContactPair>,
    /// Object variables (after the fingertip).
    pub variables: Vec<VariableScene>,
}
