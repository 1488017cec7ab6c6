//! A rigid pose in plain arrays, the convention of [`TriMesh`](super::TriMesh): where a body's
//! mesh, cage or box is in the world. The recorder (`record`) and the studio draw a rollout's
//! link and object poses with it; it lives here, below both, so that the studio does not take it
//! from the Rerun recorder (issue 34 §4).

/// A rigid pose: `world_point = rotation * body_point + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Translation (the body origin in world coordinates).
    pub translation: [f64; 3],
    /// Rotation matrix, row-major (`rotation[i][j] = R_ij`).
    pub rotation: [[f64; 3]; 3],
}

impl Pose {
    /// The identity pose.
    pub const IDENTITY: Pose = Pose {
        translation: [0.0; 3],
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    };

    /// Builds a pose from a translation and a row-major rotation.
    pub fn new(translation: [f64; 3], rotation: [[f64; 3]; 3]) -> Self {
        Self {
            translation,
            rotation,
        }
    }

    /// Applies the pose to a body-frame point.
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        let t = &self.translation;
        [0, 1, 2].map(|i| r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2] + t[i])
    }
}
