//! Scene description files (RON, `assets/scenes/*.ron`).
//!
//! A scene holds everything of a scenario that is data rather than code: the simulation options
//! (time step, integrator, gravity, horizon, sub-steps), the finger's root joint and frame, its
//! actuators and their ranges, the object links (joints, cuboid bodies), the contact pairs and
//! their parameters, the variables read by the loss, and the bounds of the morphology
//! parameters. Values that depend on the task features are small linear expressions in the
//! feature names ([`expr`]: `"x"`, `"a/2"`, `"2*c/3"`, `"-10"`), parsed once when the file is read.
//!
//! Reading a file: RON syntax and types ([`types`]), then structure (`checks`: names, parents,
//! horizon) and numbers (`values`: a time step `h <= 0`, horizon or sub-steps 0, negative damping
//! or masses, non-positive contact stiffness, NaN anywhere). Unknown fields are rejected; every
//! error names the file, line and column (one locator, `locate`).

mod checks;
mod expr;
mod locate;
mod types;
mod values;

use std::path::Path;

pub(crate) use expr::eval3;
pub use expr::{Expr, Expr3, LinExpr};
pub use types::*;

use super::error::TaskError;
use super::object::ShapeSpec;
use locate::Locator;

impl Scene {
    /// Parses a scene from RON text; `file` names the source in errors. Expressions must only
    /// use `features`.
    pub fn parse(text: &str, file: &str, features: &[&str]) -> Result<Scene, TaskError> {
        let scene = Self::deserialize(text, file)?;
        Self::checked(scene, text, file, features)
    }

    // the scene of RON text, unchecked.
    fn deserialize(text: &str, file: &str) -> Result<Scene, TaskError> {
        ron::Options::default().from_str(text).map_err(|e| {
            let p = e.span.start;
            TaskError::Scene {
                file: file.to_string(),
                line: p.line,
                column: p.col,
                reason: crate::one_line::one_line(&e.code.to_string()),
            }
        })
    }

    // `scene` after its value and structure checks (expressions only of `features`).
    fn checked(
        scene: Scene,
        text: &str,
        file: &str,
        features: &[&str],
    ) -> Result<Scene, TaskError> {
        let at = Locator { text, file };
        values::check_values(&scene, &at)?;
        checks::check_structure(&scene, &at, features)?;
        Ok(scene)
    }

    /// Loads the scene file `path` for the scenario whose scene is named `name`: a scene written
    /// for another scenario (its `name` differs) is refused, naming both.
    pub fn load_for(path: &Path, name: &str, features: &[&str]) -> Result<Scene, TaskError> {
        let text = read(path)?;
        Self::parse_for(&text, &path.display().to_string(), name, features)
    }

    /// Parses scene text as [`Scene::load_for`] checks a file (`file` names it): a scene
    /// written for another scenario (its `name` differs from `name`) is refused before its
    /// expressions are checked against the scenario's features.
    pub fn parse_for(
        text: &str,
        file: &str,
        name: &str,
        features: &[&str],
    ) -> Result<Scene, TaskError> {
        let scene = Self::deserialize(text, file)?;
        if scene.name != name {
            let at = Locator { text, file };
            return Err(at.at_field(
                "name",
                0,
                format!(
                    "this is a {:?} scene; the scenario needs a scene named {name:?}",
                    scene.name
                ),
            ));
        }
        Self::checked(scene, text, file, features)
    }

    /// This scene with the shape of its first movable object (an object whose joint has dofs:
    /// Flip Box's box) replaced by the convex OBJ mesh `path`, fitted into that object's box on
    /// the same joint (`--object`). The mesh is read and checked now, so a bad file is refused
    /// before any simulation, naming it.
    pub fn with_object_mesh(mut self, path: &Path) -> Result<Scene, TaskError> {
        super::object::ObjectMesh::load(path)?;
        let Some(o) = self
            .objects
            .iter_mut()
            .find(|o| !matches!(o.joint, JointSpec::Fixed))
        else {
            return Err(TaskError::Invalid(format!(
                "--object {}: scene {:?} has no movable object to replace",
                path.display(),
                self.name
            )));
        };
        o.cuboid.shape = ShapeSpec::Obj(path.to_owned());
        Ok(self)
    }
}

// the text of a scene file.
fn read(path: &Path) -> Result<String, TaskError> {
    std::fs::read_to_string(path).map_err(|source| TaskError::Io {
        path: path.to_path_buf(),
        source,
    })
}
