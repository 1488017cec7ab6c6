//! The deformed finger for one design P, for rendering and export: every body's mesh and cage
//! handles moved by cage deformation (mean-value coordinates), placed along the finger at q = 0.

use super::cage::NUM_HANDLES;
use super::design::{BODIES, FingerBody, NUM_BODIES, frame_x, joint_offset, structure_dims};
use super::params::{DesignBounds, NUM_PARAMS};
use super::{ComponentLibrary, MorphError, TriMesh};

/// The deformed geometry of one body for design P (for rendering and export).
#[derive(Clone, Debug, PartialEq)]
pub struct BodyGeometry {
    /// The body's place in the finger.
    pub spec: FingerBody,
    /// Deformed mesh in cage coordinates (shares the rest mesh's triangles).
    pub mesh: TriMesh,
    /// Deformed cage handles in cage coordinates (documented order).
    pub cage: [[f64; 3]; NUM_HANDLES],
    /// Position of the body's cage-coordinate origin in the finger (joint0) frame at q = 0.
    pub origin: [f64; 3],
    /// Position of the body frame (cage centre) in cage coordinates.
    pub centre: [f64; 3],
}

impl BodyGeometry {
    /// The deformed mesh in the finger (joint0) frame, all joints at q = 0.
    pub fn mesh_in_finger_frame(&self) -> TriMesh {
        self.mesh.translated(self.origin)
    }

    /// The deformed mesh in the body frame (cage centre at the origin).
    pub fn mesh_in_body_frame(&self) -> TriMesh {
        self.mesh.translated(self.centre.map(|v| -v))
    }

    /// Volume enclosed by the deformed mesh; an error naming the component when the mesh is not
    /// closed and consistently oriented. (S uses §4.3's box formulas, not this volume.)
    pub fn volume(&self) -> Result<f64, MorphError> {
        self.mesh.volume(self.spec.component)
    }

    /// The deformed cage handles in the finger (joint0) frame, all joints at q = 0.
    pub fn cage_in_finger_frame(&self) -> [[f64; 3]; NUM_HANDLES] {
        self.cage.map(|h| {
            [
                h[0] + self.origin[0],
                h[1] + self.origin[1],
                h[2] + self.origin[2],
            ]
        })
    }
}

/// All deformed meshes and cages of the finger for one design, plus S and dS/dP.
#[derive(Clone, Debug, PartialEq)]
pub struct FingerGeometry {
    /// The 9 design parameters.
    pub p: [f64; NUM_PARAMS],
    /// The 13 bodies.
    pub bodies: Vec<BodyGeometry>,
}

/// Deforms every body's mesh and cage for design `p` (checked against `bounds`).
pub fn finger_geometry(
    p: &[f64; NUM_PARAMS],
    lib: &ComponentLibrary,
    bounds: &DesignBounds,
) -> Result<FingerGeometry, MorphError> {
    let mut g = FingerGeometry {
        p: *p,
        bodies: Vec::with_capacity(NUM_BODIES),
    };
    g.update(p, lib, bounds)?;
    Ok(g)
}

impl FingerGeometry {
    /// Re-deforms every body for a new design `p`, reusing the existing vertex buffers (no
    /// allocation after the first call). On error `self` is left unchanged.
    pub fn update(
        &mut self,
        p: &[f64; NUM_PARAMS],
        lib: &ComponentLibrary,
        bounds: &DesignBounds,
    ) -> Result<(), MorphError> {
        bounds.check(p)?;
        let comps = BODIES
            .iter()
            .map(|b| lib.get(b.component))
            .collect::<Result<Vec<_>, _>>()?;
        if self.bodies.len() != NUM_BODIES {
            self.bodies = BODIES
                .iter()
                .zip(&comps)
                .map(|(b, comp)| BodyGeometry {
                    spec: *b,
                    mesh: comp.mesh.clone(),
                    cage: comp.cage.handles,
                    origin: [0.0; 3],
                    centre: [0.0; 3],
                })
                .collect();
        }
        let dims = structure_dims(p);
        let mut joint_world = 0.0;
        for (bi, (b, comp)) in BODIES.iter().zip(&comps).enumerate() {
            let d = &dims[b.structure];
            joint_world += joint_offset(bi, &dims);
            let body = &mut self.bodies[bi];
            if body.mesh.triangles.len() != comp.mesh.triangles.len() {
                body.mesh.triangles.clone_from(&comp.mesh.triangles);
            }
            body.spec = *b;
            body.cage = d.handles();
            comp.weights
                .deform_into(&body.cage, &mut body.mesh.positions);
            body.origin = [joint_world - frame_x(b, d), 0.0, 0.0];
            body.centre = [d.x0 + 0.5 * d.l, 0.0, 0.0];
        }
        self.p = *p;
        Ok(())
    }
}
