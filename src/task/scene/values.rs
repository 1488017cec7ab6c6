//! Range checks of a scene file's numbers, run when the file is loaded (not deep in a rollout):
//! every error names the field (`contacts[1].params.kn`), its value, and the line it is on.

use super::expr::{Expr, Expr3};
use super::locate::Locator;
use super::types::{JointSpec, Scene};
use crate::task::error::TaskError;

/// Longest horizon a scene may ask for (simulation steps).
pub(crate) const MAX_HORIZON: usize = 100_000;

/// What a number must be.
#[derive(Clone, Copy)]
enum Rule {
    /// Finite.
    Finite,
    /// Finite and `>= 0`.
    NonNegative,
    /// Finite and `> 0`.
    Positive,
}

impl Rule {
    // whether v obeys the rule.
    fn holds(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Rule::Finite => true,
                Rule::NonNegative => v >= 0.0,
                Rule::Positive => v > 0.0,
            }
    }

    // the rule as words.
    fn text(self) -> &'static str {
        match self {
            Rule::Finite => "a finite number",
            Rule::NonNegative => "a finite number >= 0",
            Rule::Positive => "a finite number > 0",
        }
    }
}

/// The checker: the located errors of one file.
struct Checker<'a> {
    at: &'a Locator<'a>,
}

impl Checker<'_> {
    // an error about `path` at the `nth` occurrence of its last field name.
    fn error(&self, path: &str, nth: usize, reason: String) -> TaskError {
        self.at.at_field(path, nth, reason)
    }

    // check one number.
    fn number(&self, path: &str, nth: usize, v: f64, rule: Rule) -> Result<(), TaskError> {
        if rule.holds(v) {
            Ok(())
        } else {
            Err(self.error(path, nth, format!("{v} is not {}", rule.text())))
        }
    }

    // check the numbers of a 3-vector.
    fn vec3(
        &self,
        path: &str,
        nth: usize,
        v: (f64, f64, f64),
        rule: Rule,
    ) -> Result<(), TaskError> {
        for (k, x) in [v.0, v.1, v.2].into_iter().enumerate() {
            if !rule.holds(x) {
                return Err(self.error(
                    path,
                    nth,
                    format!("component {k} = {x} is not {}", rule.text()),
                ));
            }
        }
        Ok(())
    }

    // check a non-zero direction.
    fn direction(&self, path: &str, nth: usize, v: (f64, f64, f64)) -> Result<(), TaskError> {
        self.vec3(path, nth, v, Rule::Finite)?;
        if v.0 == 0.0 && v.1 == 0.0 && v.2 == 0.0 {
            return Err(self.error(path, nth, "the zero vector is not a direction".into()));
        }
        Ok(())
    }

    // check the constant entries of an expression 3-vector (feature expressions are checked
    // when the task is built).
    fn expr3(&self, path: &str, nth: usize, e: &Expr3, rule: Rule) -> Result<(), TaskError> {
        for (k, x) in [&e.0, &e.1, &e.2].into_iter().enumerate() {
            if let Expr::Num(v) = x
                && !rule.holds(*v)
            {
                return Err(self.error(
                    path,
                    nth,
                    format!("component {k} = {v} is not {}", rule.text()),
                ));
            }
        }
        Ok(())
    }

    // check a joint's axes; `nth` counts joints of that kind's field.
    fn joint(&self, path: &str, joint: &JointSpec, nth: &mut [usize; 2]) -> Result<(), TaskError> {
        match joint {
            JointSpec::Revolute { axis } => {
                self.direction(&format!("{path}.axis"), nth[0], *axis)?;
                nth[0] += 1;
            }
            JointSpec::Planar { axis0, axis1 } => {
                self.direction(&format!("{path}.axis0"), nth[1], *axis0)?;
                self.direction(&format!("{path}.axis1"), nth[1], *axis1)?;
                nth[1] += 1;
            }
            JointSpec::Fixed | JointSpec::Free2d | JointSpec::SphericalExp => {}
        }
        Ok(())
    }
}

/// Checks every number of `scene`: the time step, horizon and
/// sub-steps, Newton cap, gravity, ground, damping, motor ranges, joint axes, cuboid sizes and
/// densities, contact parameters and constant expression entries.
pub(super) fn check_values(scene: &Scene, at: &Locator<'_>) -> Result<(), TaskError> {
    let c = Checker { at };
    c.number("h", 0, scene.h, Rule::Positive)?;
    if scene.horizon == 0 || scene.horizon > MAX_HORIZON {
        return Err(c.error(
            "horizon",
            0,
            format!("{} is not a step count in 1..={MAX_HORIZON}", scene.horizon),
        ));
    }
    if scene.sub_steps == 0 {
        return Err(c.error("sub_steps", 0, "0 is not a positive step count".into()));
    }
    if scene.newton_max_iter == Some(0) {
        return Err(c.error(
            "newton_max_iter",
            0,
            "0 iterations cannot solve a step".into(),
        ));
    }
    c.vec3("gravity", 0, scene.gravity, Rule::Finite)?;
    if let Some(g) = &scene.ground {
        c.vec3("ground.origin", 0, g.origin, Rule::Finite)?;
        c.direction("ground.normal", 0, g.normal)?;
    }
    let f = &scene.finger;
    let mut axes = [0, 0];
    c.joint("finger.root_joint", &f.root_joint, &mut axes)?;
    c.vec3(
        "finger.root_translation",
        0,
        f.root_translation,
        Rule::Finite,
    )?;
    c.vec3("finger.root_rotation", 0, f.root_rotation, Rule::Finite)?;
    c.number("finger.root_damping", 0, f.root_damping, Rule::NonNegative)?;
    c.number(
        "finger.joint_damping",
        0,
        f.joint_damping,
        Rule::NonNegative,
    )?;
    if let Some(r) = f.root_motor {
        c.number("finger.root_motor", 0, r, Rule::Positive)?;
    }
    if let Some(r) = f.abduction_motor {
        c.number("finger.abduction_motor", 0, r, Rule::Positive)?;
    }
    c.number("finger.flexion_motor", 0, f.flexion_motor, Rule::Positive)?;
    for (i, o) in scene.objects.iter().enumerate() {
        let p = format!("objects[{i}]");
        c.joint(&format!("{p}.joint"), &o.joint, &mut axes)?;
        c.expr3(&format!("{p}.translation"), i, &o.translation, Rule::Finite)?;
        c.number(&format!("{p}.damping"), i, o.damping, Rule::NonNegative)?;
        c.expr3(
            &format!("{p}.cuboid.size"),
            i,
            &o.cuboid.size,
            Rule::Positive,
        )?;
        c.number(
            &format!("{p}.cuboid.density"),
            i,
            o.cuboid.density,
            Rule::Positive,
        )?;
        c.expr3(&format!("{p}.cuboid.at"), i, &o.cuboid.at, Rule::Finite)?;
    }
    for (i, pair) in scene.contacts.iter().enumerate() {
        let p = format!("contacts[{i}].params");
        let q = &pair.params;
        c.number(&format!("{p}.kn"), i, q.kn, Rule::Positive)?;
        c.number(&format!("{p}.kt"), i, q.kt, Rule::NonNegative)?;
        c.number(&format!("{p}.mu"), i, q.mu, Rule::NonNegative)?;
        c.number(&format!("{p}.kd"), i, q.kd, Rule::NonNegative)?;
        c.number(&format!("{p}.onset"), i, q.onset, Rule::NonNegative)?;
    }
    for (i, v) in scene.variables.iter().enumerate() {
        c.expr3(&format!("variables[{i}].point"), i, &v.point, Rule::Finite)?;
    }
    Ok(())
}
