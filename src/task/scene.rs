//! Scene description files (RON, `assets/scenes/*.ron`).
//!
//! A scene holds everything of a scenario that is data rather than code: the simulation options
//! (time step, integrator, gravity, horizon, sub-steps), the finger's root joint and frame, its
//! actuators and their ranges, the object links (joints, cuboid bodies), the contact pairs and
//! their parameters, the variables read by the loss, and the bounds of the morphology
//! parameters. Values that depend on the task features are written as small linear
//! expressions in the feature names, e.g. `"x"`, `"a/2"`, `"2*c/3"`, `"-10"`.
//!
//! Unknown fields are rejected, and so are out-of-range numbers (a time step `h <= 0`, horizon
//! or sub-steps 0, negative damping or masses, non-positive contact stiffness, NaN anywhere:
//! [`super::scene_values`]); every error names the file, line and column.

use std::path::Path;

use serde::Deserialize;

use super::error::TaskError;

/// A number or a linear expression in the task features (`"a/2"`, `"2*c/3 + 1"`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Expr {
    /// A constant.
    Num(f64),
    /// An expression over feature names.
    Text(String),
}

/// A 3-vector of expressions.
pub type Expr3 = (Expr, Expr, Expr);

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

/// A cuboid body.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CuboidSpec {
    /// Side lengths.
    pub size: Expr3,
    /// Density.
    pub density: f64,
    /// Centre in the joint frame.
    pub at: Expr3,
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
    /// Scene name (informative).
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

impl Scene {
    /// Parses a scene from RON text; `file` names the source in errors. Expressions must only
    /// use `features`.
    pub fn parse(text: &str, file: &str, features: &[&str]) -> Result<Scene, TaskError> {
        let scene: Scene = ron::Options::default().from_str(text).map_err(|e| {
            let p = e.span.start;
            TaskError::Scene {
                file: file.to_string(),
                line: p.line,
                column: p.col,
                reason: e.code.to_string(),
            }
        })?;
        scene.validate(text, file, features)?;
        Ok(scene)
    }

    /// Loads a scene file from `path`.
    pub fn load(path: &Path, features: &[&str]) -> Result<Scene, TaskError> {
        let text = std::fs::read_to_string(path).map_err(|source| TaskError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string(), features)
    }

    // semantic checks after parsing: expressions, names, horizon.
    fn validate(&self, text: &str, file: &str, features: &[&str]) -> Result<(), TaskError> {
        super::scene_values::check_scene_values(self, text, file)?;
        let err = |needle: &str, reason: String| {
            let line = text
                .lines()
                .position(|l| !needle.is_empty() && l.contains(needle))
                .map_or(0, |i| i + 1);
            TaskError::Scene {
                file: file.to_string(),
                line,
                column: 0,
                reason,
            }
        };
        if self.sub_steps == 0 || self.horizon == 0 || !self.horizon.is_multiple_of(self.sub_steps)
        {
            return Err(err(
                "horizon",
                format!(
                    "horizon {} must be a positive multiple of sub_steps {}",
                    self.horizon, self.sub_steps
                ),
            ));
        }
        let (lo, hi) = self.morph_bounds;
        if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo < hi) {
            return Err(err(
                "morph_bounds",
                format!("morph_bounds ({lo}, {hi}) must satisfy 0 < lo < hi"),
            ));
        }
        let mut names: Vec<&str> = Vec::new();
        let known = |n: &Option<String>, names: &[&str]| match n {
            None => true,
            Some(n) => names.contains(&n.as_str()),
        };
        let check3 = |e: &Expr3| -> Result<(), TaskError> {
            for x in [&e.0, &e.1, &e.2] {
                if let Expr::Text(s) = x {
                    LinExpr::parse(s, features).map_err(|r| err(s, r))?;
                }
            }
            Ok(())
        };
        for o in &self.objects {
            if names.contains(&o.name.as_str()) {
                return Err(err(
                    &o.name,
                    format!("object {:?} is defined twice", o.name),
                ));
            }
            if !known(&o.parent, &names) {
                return Err(err(
                    &o.name,
                    format!(
                        "object {:?} has parent {:?}, which is not an earlier object",
                        o.name, o.parent
                    ),
                ));
            }
            check3(&o.translation)?;
            check3(&o.cuboid.size)?;
            check3(&o.cuboid.at)?;
            names.push(&o.name);
        }
        for c in &self.contacts {
            let pts = match &c.points {
                PointSide::Finger => None,
                PointSide::Object(n) => Some(n.clone()),
            };
            let surf = match &c.with {
                Surface::Ground => None,
                Surface::Object(n) => Some(n.clone()),
            };
            for n in [&pts, &surf] {
                if !known(n, &names) {
                    return Err(err(
                        n.as_deref().unwrap_or(""),
                        format!("contact pair names unknown object {n:?}"),
                    ));
                }
            }
            if surf.is_none() && self.ground.is_none() {
                return Err(err(
                    "Ground",
                    "a ground contact needs a ground plane".into(),
                ));
            }
        }
        for v in &self.variables {
            if !names.contains(&v.object.as_str()) {
                return Err(err(
                    &v.object,
                    format!("variable {:?} names unknown object {:?}", v.name, v.object),
                ));
            }
            check3(&v.point)?;
        }
        Ok(())
    }
}

/// A parsed linear expression: `constant + Σ coef · feature`.
#[derive(Clone, Debug, PartialEq)]
pub struct LinExpr {
    /// The constant.
    pub constant: f64,
    /// `(feature index, coefficient)`.
    pub terms: Vec<(usize, f64)>,
}

impl LinExpr {
    /// Parses `s` (sums and differences of products/quotients of numbers and feature names;
    /// each term may hold at most one feature name, which must not be a divisor).
    pub fn parse(s: &str, features: &[&str]) -> Result<LinExpr, String> {
        let mut out = LinExpr {
            constant: 0.0,
            terms: Vec::new(),
        };
        let cleaned: String = s.chars().filter(|c| !c.is_whitespace()).collect();
        if cleaned.is_empty() {
            return Err(format!("empty expression {s:?}"));
        }
        // split into signed terms.
        let mut terms: Vec<(f64, String)> = Vec::new();
        let mut cur = String::new();
        let mut sign = 1.0;
        let mut leading_sign = false;
        for ch in cleaned.chars() {
            // a sign right after the `e` of a number's exponent belongs to the number.
            let last_tok = cur.rsplit(['*', '/']).next().unwrap_or("");
            let exponent = last_tok.len() > 1
                && last_tok.ends_with(['e', 'E'])
                && last_tok[..last_tok.len() - 1].parse::<f64>().is_ok();
            if (ch == '+' || ch == '-') && !exponent {
                if cur.is_empty() {
                    if !terms.is_empty() || leading_sign {
                        return Err(format!("malformed expression {s:?}"));
                    }
                    leading_sign = true;
                } else {
                    terms.push((sign, std::mem::take(&mut cur)));
                }
                sign = if ch == '-' { -1.0 } else { 1.0 };
                continue;
            }
            cur.push(ch);
        }
        if cur.is_empty() {
            return Err(format!("expression {s:?} ends with an operator"));
        }
        terms.push((sign, cur));
        for (sign, term) in terms {
            let mut coef = sign;
            let mut feat: Option<usize> = None;
            let mut op = '*';
            let mut tok = String::new();
            let mut flush = |tok: &str, op: char| -> Result<(), String> {
                if tok.is_empty() {
                    return Err(format!("malformed expression {s:?}"));
                }
                if let Ok(v) = tok.parse::<f64>() {
                    if op == '*' {
                        coef *= v;
                    } else {
                        if v == 0.0 {
                            return Err(format!("division by zero in {s:?}"));
                        }
                        coef /= v;
                    }
                    return Ok(());
                }
                let idx = features.iter().position(|f| *f == tok).ok_or_else(|| {
                    format!(
                        "unknown name {tok:?} in expression {s:?} (task features: {})",
                        features.join(", ")
                    )
                })?;
                if op == '/' || feat.is_some() {
                    return Err(format!("expression {s:?} is not linear in the features"));
                }
                feat = Some(idx);
                Ok(())
            };
            for ch in term.chars() {
                if ch == '*' || ch == '/' {
                    flush(&tok, op)?;
                    tok.clear();
                    op = ch;
                } else {
                    tok.push(ch);
                }
            }
            flush(&tok, op)?;
            match feat {
                Some(i) => out.terms.push((i, coef)),
                None => out.constant += coef,
            }
        }
        Ok(out)
    }

    /// The value for `features`.
    pub fn eval(&self, features: &[f64]) -> f64 {
        self.constant
            + self
                .terms
                .iter()
                .map(|&(i, c)| c * features[i])
                .sum::<f64>()
    }
}

impl Expr {
    /// The value for the feature values `values` (names `names`).
    pub fn eval(&self, names: &[&str], values: &[f64]) -> Result<f64, TaskError> {
        match self {
            Expr::Num(v) => Ok(*v),
            Expr::Text(s) => LinExpr::parse(s, names)
                .map(|e| e.eval(values))
                .map_err(TaskError::Invalid),
        }
    }
}

/// Evaluates a 3-vector of expressions.
pub fn eval3(e: &Expr3, names: &[&str], values: &[f64]) -> Result<[f64; 3], TaskError> {
    Ok([
        e.0.eval(names, values)?,
        e.1.eval(names, values)?,
        e.2.eval(names, values)?,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_expressions() {
        let f = ["a", "b", "c"];
        let v = [6.0, 1.0, 3.0];
        let ev = |s: &str| LinExpr::parse(s, &f).unwrap().eval(&v);
        assert_eq!(ev("a/2"), 3.0);
        assert_eq!(ev("2*c/3"), 2.0);
        assert_eq!(ev("-10"), -10.0);
        assert_eq!(ev("a - 2*b + 1"), 5.0);
        assert_eq!(ev("-a"), -6.0);
        assert_eq!(ev("1e-1*a"), 0.6000000000000001);
        assert!(LinExpr::parse("a*b", &f).is_err());
        assert!(LinExpr::parse("1/a", &f).is_err());
        assert!(
            LinExpr::parse("d", &f)
                .unwrap_err()
                .contains("unknown name")
        );
        assert!(LinExpr::parse("a+", &f).is_err());
    }
}
