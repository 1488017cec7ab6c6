//! The simulation model of a scene with its task features: the finger's 13 bodies at P = 1
//! with the scene's root joint and motors, the objects, contacts and variables.

use std::sync::Arc;

use nalgebra::Vector3;

use super::error::TaskError;
use super::object::shape_points;
use super::scenarios::Scenario;
use super::scene::{
    ContactSpec, EndEffector, IntegratorSpec, JointSpec, PointSide, Scene, Surface, eval3,
};
use crate::morph::{BODIES, FingerJoint, NUM_BODIES};
use crate::morph::{
    ComponentLibrary, DesignBounds, FingerSimParams, NUM_PARAMS, finger_sim_params,
};
use crate::sim::{
    BodySpec, ContactParams, Integrator, JointKind, LinkSpec, Model, ModelBuilder, NewtonOptions,
    SimOptions,
};
use crate::sim::{ConvexHull, rotation_vector};

// a scene triple as an array.
fn v3(t: (f64, f64, f64)) -> [f64; 3] {
    [t.0, t.1, t.2]
}

// the simulator joint of a scene joint.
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

// the simulator contact parameters of a scene contact.
fn contact(p: &ContactSpec) -> ContactParams {
    ContactParams {
        kn: p.kn,
        kt: p.kt,
        mu: p.mu,
        kd: p.kd,
        onset: p.onset,
    }
}

// the simulation model of a scene with its task features, finger at P = 1: the options and the
// ground, the finger's bodies, the objects, the contacts and the variables, in that order (the
// link, contact and variable indices follow it).
pub(super) fn build_model(
    scenario: Scenario,
    scene: &Scene,
    features: &[f64],
    lib: &ComponentLibrary,
) -> Result<Model, TaskError> {
    let names = scenario.feature_names();
    let bounds = DesignBounds::uniform(scene.morph_bounds.0, scene.morph_bounds.1);
    let f = finger_sim_params(&[1.0; NUM_PARAMS], lib, &bounds)?;
    let mut b = ModelBuilder::new();
    b.options(sim_options(scene));
    if let Some(g) = &scene.ground {
        b.ground(v3(g.origin), v3(g.normal));
    }
    let finger = add_finger(&mut b, scene, &f);
    let objects = add_objects(&mut b, scene, &names, features)?;
    add_contacts(&mut b, scene, &finger, &objects)?;
    let ee = match scene.finger.end_effector {
        EndEffector::TipCentreTop => f.end_effector,
        EndEffector::TipEnd => f.end_effector_tip_end,
    };
    b.add_variable("fingertip", finger[NUM_BODIES - 1], ee);
    for v in &scene.variables {
        let o = objects.find(&v.object)?;
        b.add_variable(&v.name, o, eval3(&v.point, &names, features)?);
    }
    Ok(b.build()?)
}

// the scene's time step, integrator, gravity and Newton cap.
fn sim_options(scene: &Scene) -> SimOptions {
    let mut newton = NewtonOptions::default();
    if let Some(n) = scene.newton_max_iter {
        newton.max_iter = n;
    }
    SimOptions {
        newton,
        h: scene.h,
        integrator: match scene.integrator {
            IntegratorSpec::Bdf1 => Integrator::Bdf1,
            IntegratorSpec::Bdf2 => Integrator::Bdf2,
        },
        gravity: v3(scene.gravity),
    }
}

// the finger's bodies as a chain (the scene's root joint, motors and damping), their link
// indices in body order.
fn add_finger(b: &mut ModelBuilder, scene: &Scene, f: &FingerSimParams<f64>) -> Vec<usize> {
    let fs = &scene.finger;
    let rev = |axis: [f64; 3]| JointKind::Revolute { axis };
    let mut finger = Vec::with_capacity(NUM_BODIES);
    let mut parent = None;
    for (i, spec) in BODIES.iter().enumerate() {
        let (joint, motor, damping) = match spec.joint {
            FingerJoint::Root => {
                let j = joint_kind(&fs.root_joint);
                let m = if j.ndof() > 0 { fs.root_motor } else { None };
                (j, m, fs.root_damping)
            }
            FingerJoint::Fixed => (JointKind::Fixed, None, 0.0),
            FingerJoint::Revolute([0, 0, 1]) => match fs.abduction_motor {
                Some(r) => (rev([0.0, 0.0, 1.0]), Some(r), fs.joint_damping),
                None => (JointKind::Fixed, None, 0.0),
            },
            FingerJoint::Revolute(ax) => (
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
    finger
}

// the scene's objects by name with their link indices, and which of them are convex hulls.
struct Objects {
    named: Vec<(String, usize)>,
    hulls: Vec<usize>,
}

impl Objects {
    // the link of the object named `n`.
    fn find(&self, n: &str) -> Result<usize, TaskError> {
        self.named
            .iter()
            .find(|(m, _)| m == n)
            .map(|o| o.1)
            .ok_or_else(|| TaskError::Invalid(format!("unknown object {n:?}")))
    }
}

// the scene's objects (cuboids or convex hulls) at the task's features, in scene order.
fn add_objects(
    b: &mut ModelBuilder,
    scene: &Scene,
    names: &[&str],
    features: &[f64],
) -> Result<Objects, TaskError> {
    let mut objects = Objects {
        named: Vec::new(),
        hulls: Vec::new(),
    };
    for o in &scene.objects {
        let parent = match &o.parent {
            Some(p) => Some(objects.find(p)?),
            None => None,
        };
        let size = eval3(&o.cuboid.size, names, features)?;
        if size.iter().any(|&s| s <= 0.0 || !s.is_finite()) {
            return Err(TaskError::Invalid(format!(
                "object {:?} has a cuboid size {size:?}",
                o.name
            )));
        }
        let at = eval3(&o.cuboid.at, names, features)?;
        let (body, hull) = match shape_points(&o.cuboid.shape, size, at, &o.name)? {
            None => (BodySpec::cuboid(size, o.cuboid.density).at(at), None),
            Some(points) => {
                let (body, hull) =
                    convex_body(&points, size, o.cuboid.density).map_err(|source| {
                        TaskError::ObjectHull {
                            object: o.name.clone(),
                            source,
                        }
                    })?;
                (body, Some(hull))
            }
        };
        let t = eval3(&o.translation, names, features)?;
        let joint = joint_kind(&o.joint);
        let has_dof = joint.ndof() > 0;
        let mut link = LinkSpec::new(&o.name, parent, joint, t, body);
        if has_dof {
            link = link.damping(o.damping);
        }
        let idx = b.add_link(link);
        if let Some(hull) = hull {
            b.set_convex(idx, Arc::new(hull));
            objects.hulls.push(idx);
        }
        objects.named.push((o.name.clone(), idx));
    }
    Ok(objects)
}

// the scene's contacts: each point link (the finger's, or an object's) against the ground or an
// object (its hull or its cuboid).
fn add_contacts(
    b: &mut ModelBuilder,
    scene: &Scene,
    finger: &[usize],
    objects: &Objects,
) -> Result<(), TaskError> {
    for c in &scene.contacts {
        let params = contact(&c.params);
        let points: Vec<usize> = match &c.points {
            PointSide::Finger => finger.to_vec(),
            PointSide::Object(n) => vec![objects.find(n)?],
        };
        for &l in &points {
            match &c.with {
                Surface::Ground => {
                    b.add_ground_contact(l, params);
                }
                Surface::Object(n) => {
                    let o = objects.find(n)?;
                    if objects.hulls.contains(&o) {
                        b.add_convex_contact(l, o, params);
                    } else {
                        b.add_cuboid_contact(l, o, params);
                    }
                }
            }
        }
    }
    Ok(())
}

// the body of a solid convex hull of `points` (joint-frame coordinates) and `density`: its frame
// at the centre of mass along the principal axes, the hull's vertices as its contact points, and
// the hull in body coordinates, smoothed like the cuboid path (τ = 0.1 × the smallest half side
// of its box, docs/simulator.md §3).
fn convex_body(
    points: &[[f64; 3]],
    size: [f64; 3],
    density: f64,
) -> Result<(BodySpec, ConvexHull), crate::sim::SimError> {
    let hull = ConvexHull::from_points(points)?;
    let (mass, com, rot, inertia) = hull.principal_frame(density);
    let tau = 0.1 * 0.5 * size.iter().copied().fold(f64::INFINITY, f64::min);
    let body_hull = hull
        .transformed(&com, &rot.transpose())?
        .with_smoothing(tau);
    let body = BodySpec {
        mass,
        inertia,
        translation: com.into(),
        rotation: rotation_vector(&rot),
        contact_points: body_hull
            .vertices()
            .iter()
            .map(|v: &Vector3<f64>| (*v).into())
            .collect(),
        contact_scale: 1.0,
        // The object's box, for what draws and drags boxes (the studio), when the body frame is
        // the box's (a prism, a symmetric mesh); the contact is the hull's.
        cuboid: (rot == nalgebra::Matrix3::identity()).then_some(size),
    };
    Ok((body, body_hull))
}
