//! Simulation parameters `S` ([`SimParams`]): everything a morphology changes.
//!
//! `S` holds, per link: the joint rest transform in the parent joint frame (translation and a
//! rotation vector, `E_pj0 = (exp(r^), t)`), the body frame in the joint frame (same
//! parameterisation, `E_ji`), the mass, the principal inertia at the centre of mass, the contact
//! points in body coordinates and the finger–object contact stiffness scale; and per variable,
//! the point in its link's joint frame. Rotation vectors keep every rotation orthonormal, unlike
//! nine raw matrix entries.
//!
//! Gradients: a rollout takes `S` as [`SimParams`] over a dual number with `K` directions (the
//! tangents `dS/dP` of `K` morphology parameters, or random directions in `S` for checks) and
//! returns `dL/dP` for those directions; the per-step design Jacobian is only `n × K`.

use super::error::SimError;
use super::scalar::{Dual, Real, with_tangent};
use nalgebra::Vector3;

/// The simulation parameters of a model, generic over the scalar.
#[derive(Clone, Debug, PartialEq)]
pub struct SimParams<T: Real> {
    /// Per link: translation of the joint rest frame in the parent joint frame (or world).
    pub joint_translation: Vec<Vector3<T>>,
    /// Per link: rotation vector of the joint rest frame in the parent joint frame.
    pub joint_rotation: Vec<Vector3<T>>,
    /// Per link: translation of the body frame (centre of mass) in the joint frame.
    pub body_translation: Vec<Vector3<T>>,
    /// Per link: rotation vector of the body frame (principal axes) in the joint frame.
    pub body_rotation: Vec<Vector3<T>>,
    /// Per link: mass.
    pub mass: Vec<T>,
    /// Per link: principal moments of inertia at the centre of mass.
    pub inertia: Vec<Vector3<T>>,
    /// Per link: contact points in body coordinates.
    pub contact_points: Vec<Vec<Vector3<T>>>,
    /// Per link: scale of kn and kt in point-vs-cuboid contacts where this link holds the points.
    pub contact_scale: Vec<T>,
    /// Per variable: the point in its link's joint frame.
    pub variable_points: Vec<Vector3<T>>,
}

/// The kinds of entries in `S`, in the order of the flat layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SimParamKind {
    /// Joint rest translations.
    JointTranslation,
    /// Joint rest rotation vectors.
    JointRotation,
    /// Body frame translations.
    BodyTranslation,
    /// Body frame rotation vectors.
    BodyRotation,
    /// Masses.
    Mass,
    /// Principal inertias.
    Inertia,
    /// Contact points.
    ContactPoint,
    /// Contact stiffness scales.
    ContactScale,
    /// Variable points.
    VariablePoint,
}

impl SimParamKind {
    /// Every kind, in flat-layout order.
    pub const ALL: [SimParamKind; 9] = [
        SimParamKind::JointTranslation,
        SimParamKind::JointRotation,
        SimParamKind::BodyTranslation,
        SimParamKind::BodyRotation,
        SimParamKind::Mass,
        SimParamKind::Inertia,
        SimParamKind::ContactPoint,
        SimParamKind::ContactScale,
        SimParamKind::VariablePoint,
    ];
}

impl<T: Real> SimParams<T> {
    /// Applies `f` to every entry, keeping the structure.
    pub fn map<U: Real>(&self, f: impl Fn(&T) -> U) -> SimParams<U> {
        let v3 = |v: &Vec<Vector3<T>>| v.iter().map(|x| x.map(|e| f(&e))).collect();
        SimParams {
            joint_translation: v3(&self.joint_translation),
            joint_rotation: v3(&self.joint_rotation),
            body_translation: v3(&self.body_translation),
            body_rotation: v3(&self.body_rotation),
            mass: self.mass.iter().map(&f).collect(),
            inertia: v3(&self.inertia),
            contact_points: self.contact_points.iter().map(v3).collect(),
            contact_scale: self.contact_scale.iter().map(&f).collect(),
            variable_points: v3(&self.variable_points),
        }
    }

    /// The `f64` values (derivatives dropped).
    pub fn values(&self) -> SimParams<f64> {
        self.map(|x| x.re())
    }

    /// Visits every entry in flat-layout order with its kind.
    pub fn for_each(&self, mut f: impl FnMut(SimParamKind, &T)) {
        let v3 = |k, v: &Vec<Vector3<T>>, f: &mut dyn FnMut(SimParamKind, &T)| {
            for x in v {
                for e in x.iter() {
                    f(k, e);
                }
            }
        };
        v3(
            SimParamKind::JointTranslation,
            &self.joint_translation,
            &mut f,
        );
        v3(SimParamKind::JointRotation, &self.joint_rotation, &mut f);
        v3(
            SimParamKind::BodyTranslation,
            &self.body_translation,
            &mut f,
        );
        v3(SimParamKind::BodyRotation, &self.body_rotation, &mut f);
        for m in &self.mass {
            f(SimParamKind::Mass, m);
        }
        v3(SimParamKind::Inertia, &self.inertia, &mut f);
        for pts in &self.contact_points {
            v3(SimParamKind::ContactPoint, pts, &mut f);
        }
        for s in &self.contact_scale {
            f(SimParamKind::ContactScale, s);
        }
        v3(SimParamKind::VariablePoint, &self.variable_points, &mut f);
    }

    /// The number of scalar entries of `S`.
    pub fn len(&self) -> usize {
        let mut n = 0;
        self.for_each(|_, _| n += 1);
        n
    }

    /// Whether `S` has no entries.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The kind of every flat entry.
    pub fn kinds(&self) -> Vec<SimParamKind> {
        let mut out = Vec::new();
        self.for_each(|k, _| out.push(k));
        out
    }

    /// Rebuilds the parameters from a flat vector (the layout of [`SimParams::for_each`]) of
    /// exactly [`SimParams::len`] entries.
    pub fn from_flat_like<U: Real>(&self, flat: &[U]) -> Result<SimParams<U>, SimError> {
        if flat.len() != self.len() {
            return Err(SimError::WrongLength {
                what: "flat design parameters".into(),
                got: flat.len(),
                expected: self.len(),
            });
        }
        Ok(self.rebuild(flat))
    }

    /// Rebuilds the parameters from a flat vector of exactly [`SimParams::len`] entries.
    fn rebuild<U: Real>(&self, flat: &[U]) -> SimParams<U> {
        let mut entries = flat.iter().copied();
        let mut next = || {
            entries
                .next()
                .expect("callers pass exactly `len()` entries")
        };
        let v3 = |count: usize, next: &mut dyn FnMut() -> U| -> Vec<Vector3<U>> {
            (0..count)
                .map(|_| {
                    let (a, b, c) = (next(), next(), next());
                    Vector3::new(a, b, c)
                })
                .collect()
        };
        let joint_translation = v3(self.joint_translation.len(), &mut next);
        let joint_rotation = v3(self.joint_rotation.len(), &mut next);
        let body_translation = v3(self.body_translation.len(), &mut next);
        let body_rotation = v3(self.body_rotation.len(), &mut next);
        let mass = (0..self.mass.len()).map(|_| next()).collect();
        let inertia = v3(self.inertia.len(), &mut next);
        let contact_points = self
            .contact_points
            .iter()
            .map(|p| v3(p.len(), &mut next))
            .collect();
        let contact_scale = (0..self.contact_scale.len()).map(|_| next()).collect();
        let variable_points = v3(self.variable_points.len(), &mut next);
        SimParams {
            joint_translation,
            joint_rotation,
            body_translation,
            body_rotation,
            mass,
            inertia,
            contact_points,
            contact_scale,
            variable_points,
        }
    }
}

impl SimParams<f64> {
    /// The flat vector of all entries.
    pub fn to_flat(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.len());
        self.for_each(|_, x| out.push(*x));
        out
    }

    /// Seeds every entry with `K` tangent directions: entry `i` gets derivative `tangents[i]`.
    pub fn with_tangents<const K: usize>(&self, tangents: &[[f64; K]]) -> SimParams<Dual<K>> {
        let flat = self.to_flat();
        let duals: Vec<Dual<K>> = flat
            .iter()
            .enumerate()
            .map(|(i, &x)| match tangents.get(i) {
                Some(t) => with_tangent(x, t),
                None => Dual::<K>::from(x),
            })
            .collect();
        self.rebuild(&duals)
    }
}
