//! Design parameters P → cage handles → deformed meshes → simulation parameters S.
//!
//! # The 9 parameters (docs/scenarios.md §4.2)
//!
//! Structures 0..8 are palm, knuckle k, j0, p0, j1, p1, j2, p2, tip. Each P scales a rest size:
//!
//! | P | effect |
//! |---|---|
//! | P0 | "joint 1 width": p0 child width w₁, j1 widths w₀ = w₁, p1 parent width w₀ |
//! | P1 | "joint 2 width": p1 w₁, j2 w₀ = w₁, p2 w₀ |
//! | P2 | "tip base height": p2 h₁ and tip h₀ |
//! | P3 | "tip base width": p2 w₁ and tip w₀ |
//! | P4 | "tip end height": tip h₁ |
//! | P5 | "tip end width": tip w₁ |
//! | P6, P7, P8 | "phalanx 0/1/2 length": L of p0, p1, p2 |
//!
//! The palm, knuckle and j0 never change, nor do joint heights and the tip length.
//!
//! # Simulation parameters (docs/scenarios.md §4.3)
//!
//! Mass and inertia use §4.3's **box formulas** on the deformed cage dimensions (density 1):
//! m = h̄ w̄ L, Ixx = m(w̄² + h̄²)/12, Iyy = m(h̄² + L²)/12, Izz = m(w̄² + L²)/12, with
//! h̄ = (h₀+h₁)/2, w̄ = (w₀+w₁)/2. They are chosen over integrating the deformed mesh so that
//! S matches the reference values of §2.2 and §4.4 (the reference controllers and losses were
//! tuned to them). Both sub-links of a joint cage get the mass and inertia of the whole cage
//! (the reference's double counting, §12.10). The contact scale is S/S₀ with
//! S = w₀h₀ + w₁h₁ + (w₀+h₀+w₁+h₁)L (§4.3 p6).
//!
//! Frames: the joint frame of a whole cage or a parent sub-link sits at the cage's parent
//! interface, that of a child sub-link at the hinge; every body frame sits at its cage centre.
//! Contact points are the deformed contact vertices minus the cage centre (for every cage but
//! the centred palm that is the reference's "−(L/2, 0, 0)").
//!
//! Everything is generic over [`Scalar`], so evaluating with [`DualSVec64<9>`] seeded with the
//! unit directions gives the exact Jacobian dS/dP ([`sim_params_with_jacobian`]).

use num_dual::DualSVec64;

use super::cage::{CageDims, NUM_HANDLES};
use super::components::{JOINT_HINGE, KNUCKLE_HINGE, rest_dims};
use super::params::{DesignBounds, NUM_PARAMS};
use super::scalar::{Scalar, c};
use super::{ComponentLibrary, MorphError};

/// Number of finger bodies.
pub const NUM_BODIES: usize = 13;

/// Which part of its cage a body is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyRole {
    /// The body is the whole cage.
    Whole,
    /// The parent sub-link of a hinged cage (x from 0 to the hinge).
    Parent,
    /// The child sub-link of a hinged cage (x from the hinge to L).
    Child,
}

/// One of the 13 finger bodies: its component, cage (structure index 0..8) and role.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FingerBody {
    /// Component mesh name.
    pub component: &'static str,
    /// Structure (cage) index 0..8: palm, k, j0, p0, j1, p1, j2, p2, tip.
    pub structure: usize,
    /// Role in the cage.
    pub role: BodyRole,
    /// Joint type to the parent body, as in docs/scenarios.md §2.1.
    pub joint: FingerJoint,
}

/// Joint between a body and its parent (docs/scenarios.md §2.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FingerJoint {
    /// The root joint (joint0), defined by the scenario.
    Root,
    /// Rigid.
    Fixed,
    /// Revolute about the given axis of the joint frame.
    Revolute([i8; 3]),
}

// shorthand for the body table.
const fn body(
    component: &'static str,
    structure: usize,
    role: BodyRole,
    joint: FingerJoint,
) -> FingerBody {
    FingerBody {
        component,
        structure,
        role,
        joint,
    }
}

/// The 13 bodies body0..body12 of docs/scenarios.md §2.1.
pub const BODIES: [FingerBody; NUM_BODIES] = {
    use BodyRole::*;
    use FingerJoint::*;
    const Y: FingerJoint = Revolute([0, 1, 0]);
    [
        body("palm", 0, Whole, Root),
        body("knuckle_parent", 1, Parent, Fixed),
        body("knuckle_child", 1, Child, Revolute([0, 0, 1])),
        body("joint_parent", 2, Parent, Fixed),
        body("joint_child", 2, Child, Y),
        body("phalanx", 3, Whole, Fixed),
        body("joint_parent", 4, Parent, Fixed),
        body("joint_child", 4, Child, Y),
        body("phalanx", 5, Whole, Fixed),
        body("joint_parent", 6, Parent, Fixed),
        body("joint_child", 6, Child, Y),
        body("phalanx", 7, Whole, Fixed),
        body("tip", 8, Whole, Fixed),
    ]
};

/// Cage dimensions of the 9 structures (palm, k, j0, p0, j1, p1, j2, p2, tip) for design `p`.
pub(crate) fn structure_dims<T: Scalar>(p: &[T; NUM_PARAMS]) -> [CageDims<T>; 9] {
    let rest = |n: &str| rest_dims(n).unwrap_or(CageDims::new(1.0, 1.0, 1.0, 1.0, 1.0));
    let palm = rest("palm").lift::<T>();
    let knuckle = rest("knuckle_parent").lift::<T>();
    let joint = rest("joint_parent").lift::<T>();
    let ph = rest("phalanx").lift::<T>();
    let tip = rest("tip").lift::<T>();
    let p0 = CageDims {
        w1: ph.w1 * p[0],
        l: ph.l * p[6],
        ..ph
    };
    let j1 = CageDims {
        w0: joint.w0 * p[0],
        w1: joint.w1 * p[0],
        ..joint
    };
    let p1 = CageDims {
        w0: ph.w0 * p[0],
        w1: ph.w1 * p[1],
        l: ph.l * p[7],
        ..ph
    };
    let j2 = CageDims {
        w0: joint.w0 * p[1],
        w1: joint.w1 * p[1],
        ..joint
    };
    let p2 = CageDims {
        w0: ph.w0 * p[1],
        w1: ph.w1 * p[3],
        h1: ph.h1 * p[2],
        l: ph.l * p[8],
        ..ph
    };
    let tip = CageDims {
        w0: tip.w0 * p[3],
        h0: tip.h0 * p[2],
        w1: tip.w1 * p[5],
        h1: tip.h1 * p[4],
        ..tip
    };
    [palm, knuckle, joint, p0, j1, p1, j2, p2, tip]
}

// hinge origin of a structure (knuckle 1.15, joints 1.08, others none).
fn hinge(structure: usize) -> f64 {
    match structure {
        1 => KNUCKLE_HINGE,
        2 | 4 | 6 => JOINT_HINGE,
        _ => 0.0,
    }
}

// x of a body's joint frame in its cage coordinates: the parent interface, or the hinge for a child.
pub(super) fn frame_x<T: Scalar>(b: &FingerBody, d: &CageDims<T>) -> T {
    match b.role {
        BodyRole::Child => d.x0 + hinge(b.structure),
        _ => d.x0,
    }
}

// x offset of body bi's joint frame in the previous joint frame: within a hinged cage the hinge;
// across cages the rest of the previous cage plus the new frame's offset from its cage start.
pub(super) fn joint_offset<T: Scalar>(bi: usize, dims: &[CageDims<T>; 9]) -> T {
    if bi == 0 {
        return c(0.0);
    }
    let (b, pb) = (&BODIES[bi], &BODIES[bi - 1]);
    let (d, pd) = (&dims[b.structure], &dims[pb.structure]);
    if pb.structure == b.structure {
        frame_x(b, d) - frame_x(pb, pd)
    } else {
        pd.x0 + pd.l - frame_x(pb, pd) + (d.x0 - frame_x(b, d))
    }
}

/// Simulation parameters of the 13 finger bodies, generic over the scalar (f64 or a dual number).
#[derive(Clone, Debug, PartialEq)]
pub struct FingerSimParams<T> {
    /// Translation of joint j's rest frame in its parent joint frame (joint0 = root: zero here; the scenario adds the root frame). 13 entries.
    pub joint_translation: Vec<[T; 3]>,
    /// Translation of body i's frame (cage centre) in its joint frame. 13 entries.
    pub body_translation: Vec<[T; 3]>,
    /// Body masses (density 1, g). 13.
    pub mass: Vec<T>,
    /// Principal inertias (Ixx, Iyy, Izz) at the body frame. 13.
    pub inertia: Vec<[T; 3]>,
    /// Contact points in body frames. 13 lists (counts above).
    pub contact_points: Vec<Vec<[T; 3]>>,
    /// Finger–object contact stiffness scale S/S0 (§4.3 p6). 13.
    pub contact_scale: Vec<T>,
    /// End-effector point in the tip's (joint12) frame, reach/flip convention (L_tip/2, 0, h̄_tip/2).
    pub end_effector: [T; 3],
    /// End-effector point for the rotate convention (L_tip, 0, 0).
    pub end_effector_tip_end: [T; 3],
}

impl<T: Clone> FingerSimParams<T> {
    /// Maps every scalar through `f` (e.g. the real part of a dual number).
    pub fn map<U>(&self, f: impl Fn(&T) -> U) -> FingerSimParams<U> {
        let v3 = |v: &[T; 3]| [f(&v[0]), f(&v[1]), f(&v[2])];
        FingerSimParams {
            joint_translation: self.joint_translation.iter().map(v3).collect(),
            body_translation: self.body_translation.iter().map(v3).collect(),
            mass: self.mass.iter().map(&f).collect(),
            inertia: self.inertia.iter().map(v3).collect(),
            contact_points: self
                .contact_points
                .iter()
                .map(|l| l.iter().map(v3).collect())
                .collect(),
            contact_scale: self.contact_scale.iter().map(&f).collect(),
            end_effector: v3(&self.end_effector),
            end_effector_tip_end: v3(&self.end_effector_tip_end),
        }
    }

    /// All scalars flattened in field-declaration order (vectors row-major).
    pub fn to_flat(&self) -> Vec<T> {
        let mut out = Vec::new();
        let push3 = |out: &mut Vec<T>, v: &[T; 3]| out.extend(v.iter().cloned());
        self.joint_translation
            .iter()
            .for_each(|v| push3(&mut out, v));
        self.body_translation
            .iter()
            .for_each(|v| push3(&mut out, v));
        out.extend(self.mass.iter().cloned());
        self.inertia.iter().for_each(|v| push3(&mut out, v));
        for l in &self.contact_points {
            l.iter().for_each(|v| push3(&mut out, v));
        }
        out.extend(self.contact_scale.iter().cloned());
        push3(&mut out, &self.end_effector);
        push3(&mut out, &self.end_effector_tip_end);
        out
    }
}

impl<T: Scalar> FingerSimParams<T> {
    /// Total mass of the 13 bodies (joint cages counted twice, as in the reference).
    pub fn total_mass(&self) -> T {
        self.mass.iter().fold(c::<T>(0.0), |a, &m| a + m)
    }
}

impl FingerSimParams<DualSVec64<NUM_PARAMS>> {
    /// The values (real parts).
    pub fn value(&self) -> FingerSimParams<f64> {
        self.map(|d| d.re)
    }

    /// dS/dP: one row of 9 partial derivatives per scalar of [`FingerSimParams::to_flat`].
    pub fn jacobian(&self) -> Vec<[f64; NUM_PARAMS]> {
        self.to_flat()
            .iter()
            .map(|d| {
                let mut row = [0.0; NUM_PARAMS];
                if let Some(e) = d.eps.0.as_ref() {
                    row.copy_from_slice(e.as_slice());
                }
                row
            })
            .collect()
    }
}

// approximate surface area S = w0h0 + w1h1 + (w0+h0+w1+h1)L of §4.3 p6.
fn area<T: Scalar>(d: &CageDims<T>) -> T {
    d.w0 * d.h0 + d.w1 * d.h1 + (d.w0 + d.h0 + d.w1 + d.h1) * d.l
}

// validate the real parts of p against the bounds.
fn check_real<T: Scalar>(p: &[T; NUM_PARAMS], bounds: &DesignBounds) -> Result<(), MorphError> {
    bounds.check(&p.map(|v| v.re()))
}

// S = F(P) of docs/scenarios.md §4.3 (generic scalar): joint and body translations, box masses and
// inertias, contact points in body frames, contact scales and end-effector points.
/// Computes the simulation parameters S for design `p` (checked against `bounds`).
///
/// Generic over the scalar: with `f64` it gives S, with a dual number seeded on P it also
/// gives dS/dP exactly (see [`sim_params_with_jacobian`]).
pub fn finger_sim_params<T: Scalar>(
    p: &[T; NUM_PARAMS],
    lib: &ComponentLibrary,
    bounds: &DesignBounds,
) -> Result<FingerSimParams<T>, MorphError> {
    check_real(p, bounds)?;
    let dims = structure_dims(p);
    let rest = structure_dims(&[c::<T>(1.0); NUM_PARAMS]);
    let zero = c::<T>(0.0);
    let mut s = FingerSimParams {
        joint_translation: Vec::with_capacity(NUM_BODIES),
        body_translation: Vec::with_capacity(NUM_BODIES),
        mass: Vec::with_capacity(NUM_BODIES),
        inertia: Vec::with_capacity(NUM_BODIES),
        contact_points: Vec::with_capacity(NUM_BODIES),
        contact_scale: Vec::with_capacity(NUM_BODIES),
        end_effector: [zero; 3],
        end_effector_tip_end: [zero; 3],
    };
    let mut handles: [[T; 3]; NUM_HANDLES] = [[zero; 3]; NUM_HANDLES];
    let mut handles_of = usize::MAX;
    for (bi, b) in BODIES.iter().enumerate() {
        let d = &dims[b.structure];
        let fx = frame_x(b, d);
        s.joint_translation
            .push([joint_offset(bi, &dims), zero, zero]);
        let centre = d.x0 + d.l * 0.5;
        s.body_translation.push([centre - fx, zero, zero]);
        let (hb, wb, l) = (d.mean_height(), d.mean_width(), d.l);
        let m = hb * wb * l;
        s.mass.push(m);
        let k = m * (1.0 / 12.0);
        s.inertia.push([
            k * (wb * wb + hb * hb),
            k * (hb * hb + l * l),
            k * (wb * wb + l * l),
        ]);
        s.contact_scale.push(area(d) / area(&rest[b.structure]));
        if handles_of != b.structure {
            handles = d.handles();
            handles_of = b.structure;
        }
        let comp = lib.get(b.component)?;
        let cw = &comp.contact_weights;
        let pts = (0..cw.n_points())
            .map(|i| {
                let q = cw.deform_point(i, &handles);
                [q[0] - centre, q[1], q[2]]
            })
            .collect();
        s.contact_points.push(pts);
    }
    let tip = &dims[8];
    s.end_effector = [tip.l * 0.5, zero, tip.mean_height() * 0.5];
    s.end_effector_tip_end = [tip.l, zero, zero];
    Ok(s)
}

/// S together with the exact Jacobian dS/dP: evaluates [`finger_sim_params`] with
/// `DualSVec64<9>` numbers seeded with the 9 unit directions. Read the values with
/// [`FingerSimParams::value`] and the Jacobian with [`FingerSimParams::jacobian`], or each
/// scalar's `eps` directly.
pub fn sim_params_with_jacobian(
    p: &[f64; NUM_PARAMS],
    lib: &ComponentLibrary,
    bounds: &DesignBounds,
) -> Result<FingerSimParams<DualSVec64<NUM_PARAMS>>, MorphError> {
    let mut pd = [DualSVec64::<NUM_PARAMS>::from_re(0.0); NUM_PARAMS];
    for (i, v) in pd.iter_mut().enumerate() {
        *v = DualSVec64::from_re(p[i]).derivative(i);
    }
    finger_sim_params(&pd, lib, bounds)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::morph::geometry::finger_geometry;

    fn lib() -> ComponentLibrary {
        ComponentLibrary::generated().unwrap()
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + b.abs())
    }

    #[test]
    fn reference_values_at_p_one() {
        let lib = lib();
        let s = finger_sim_params(&[1.0; 9], &lib, &DesignBounds::default()).unwrap();
        let joints = [
            0.0, 0.7, 1.15, 1.6, 1.08, 0.98, 2.34, 1.08, 0.98, 2.34, 1.08, 0.98, 2.34,
        ];
        for (j, r) in s.joint_translation.iter().zip(joints) {
            assert!(
                close(j[0], r, 1e-12) && j[1] == 0.0 && j[2] == 0.0,
                "{j:?} vs {r}"
            );
        }
        let body_x = [
            0.35, 1.375, 0.225, 1.03, -0.05, 1.17, 1.03, -0.05, 1.17, 1.03, -0.05, 1.17, 1.105,
        ];
        for (b, r) in s.body_translation.iter().zip(body_x) {
            assert!(close(b[0], r, 1e-12), "{b:?} vs {r}");
        }
        let masses = [
            3.6288, 16.863, 16.863, 13.9256, 13.9256, 15.8184, 13.9256, 13.9256, 15.8184, 13.9256,
            13.9256, 15.8184, 14.9396,
        ];
        for (m, r) in s.mass.iter().zip(masses) {
            assert!(close(*m, r, 1e-4), "{m} vs {r}");
        }
        assert!(close(s.total_mass(), 183.30, 1e-4), "{}", s.total_mass());
        let inertia = [
            [3.949, 3.323, 0.922],
            [18.179, 22.609, 16.824],
            [18.179, 22.609, 16.824],
            [15.690, 12.769, 12.769],
            [15.690, 12.769, 12.769],
            [17.822, 16.129, 16.129],
        ];
        for (i, r) in s.inertia.iter().zip(inertia) {
            for k in 0..3 {
                assert!(close(i[k], r[k], 1e-3), "{i:?} vs {r:?}");
            }
        }
        assert!(close(s.inertia[12][0], 16.832, 1e-3) && close(s.inertia[12][1], 14.497, 1e-3));
        assert!(s.contact_scale.iter().all(|v| close(*v, 1.0, 1e-14)));
        assert_eq!(s.end_effector, [1.105, 0.0, 1.3]);
        assert_eq!(s.end_effector_tip_end, [2.21, 0.0, 0.0]);
        let counts: Vec<usize> = s.contact_points.iter().map(Vec::len).collect();
        assert_eq!(counts, [4, 6, 8, 8, 32, 57, 8, 32, 57, 8, 32, 57, 54]);
        assert_eq!(counts.iter().sum::<usize>(), 363);
    }

    #[test]
    fn reference_values_at_second_design() {
        let lib = lib();
        let p = [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 2.51, 4.0, 3.246];
        assert!(finger_sim_params(&p, &lib, &DesignBounds::default()).is_err());
        let s = finger_sim_params(&p, &lib, &DesignBounds::uniform(0.5, 4.0)).unwrap();
        let j = |i: usize| s.joint_translation[i][0];
        assert!(
            close(j(6), 5.8734, 1e-12) && close(j(9), 9.36, 1e-12) && close(j(12), 7.59564, 1e-12)
        );
        assert!(close(s.end_effector[2], 0.65, 1e-12));
        for (b, m, sc) in [(5, 29.778, 1.680), (8, 31.637, 2.107), (11, 19.255, 1.438)] {
            assert!(close(s.mass[b], m, 2e-5), "body {b}: {}", s.mass[b]);
            assert!(
                close(s.contact_scale[b], sc, 3e-4),
                "body {b}: {}",
                s.contact_scale[b]
            );
        }
        for b in [6, 7, 9, 10] {
            assert!(close(s.mass[b], 6.9628, 1e-6) && close(s.contact_scale[b], 0.6533, 1e-4));
        }
        assert!(close(s.mass[12], 3.7349, 1e-5) && close(s.contact_scale[12], 0.4074, 1e-4));
        assert!(close(s.total_mass(), 177.46, 1e-4), "{}", s.total_mass());
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let lib = lib();
        let bounds = DesignBounds::uniform(0.1, 5.0);
        let p = [1.1, 0.8, 1.3, 0.7, 1.6, 0.9, 1.2, 2.1, 0.6];
        let dual = sim_params_with_jacobian(&p, &lib, &bounds).unwrap();
        let value = dual.value().to_flat();
        let f = finger_sim_params(&p, &lib, &bounds).unwrap().to_flat();
        for (a, b) in value.iter().zip(&f) {
            assert!((a - b).abs() <= 1e-14 * (1.0 + b.abs()), "{a} vs {b}");
        }
        let jac = dual.jacobian();
        let h = 1e-5;
        for k in 0..NUM_PARAMS {
            let (mut pp, mut pm) = (p, p);
            pp[k] += h;
            pm[k] -= h;
            let fp = finger_sim_params(&pp, &lib, &bounds).unwrap().to_flat();
            let fm = finger_sim_params(&pm, &lib, &bounds).unwrap().to_flat();
            for i in 0..f.len() {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                // Relative error where the derivative is not ~0, absolute 1e-9 otherwise.
                let scale = jac[i][k].abs().max(fd.abs());
                let err = (fd - jac[i][k]).abs();
                assert!(
                    err <= 1e-6 * scale || err <= 1e-9,
                    "scalar {i}, P{k}: dual {} vs fd {fd}",
                    jac[i][k]
                );
            }
        }
    }

    #[test]
    fn bad_parameters_name_the_index() {
        let lib = lib();
        let b = DesignBounds::default();
        let mut p = [1.0; 9];
        p[4] = f64::NAN;
        let e = finger_sim_params(&p, &lib, &b).unwrap_err().to_string();
        assert!(e.contains("P4") && e.contains("not finite"), "{e}");
        p[4] = 1.0;
        p[7] = 3.5;
        let e = finger_geometry(&p, &lib, &b).unwrap_err().to_string();
        assert!(e.contains("P7") && e.contains("3.5"), "{e}");
    }

    #[test]
    fn geometry_follows_the_cages() {
        let lib = lib();
        let b = DesignBounds::default();
        let g1 = finger_geometry(&[1.0; 9], &lib, &b).unwrap();
        for (body, comp) in g1.bodies.iter().zip(BODIES) {
            let rest = &lib.get(comp.component).unwrap().mesh;
            for (a, r) in body.mesh.positions.iter().zip(&rest.positions) {
                for k in 0..3 {
                    assert!((a[k] - r[k]).abs() < 1e-10);
                }
            }
        }
        // Chain at q = 0: each body's frame sits at its joint + body translation.
        let p = [1.5, 0.7, 1.2, 2.0, 0.9, 1.1, 2.5, 0.6, 1.4];
        let g = finger_geometry(&p, &lib, &b).unwrap();
        let s = finger_sim_params(&p, &lib, &b).unwrap();
        let mut joint = 0.0;
        for (i, body) in g.bodies.iter().enumerate() {
            joint += s.joint_translation[i][0];
            let frame = body.origin[0] + body.centre[0];
            assert!(close(frame, joint + s.body_translation[i][0], 1e-12));
            // Contacts are deformed mesh vertices, shifted into the body frame.
            let comp = lib.get(body.spec.component).unwrap();
            for (c, &v) in s.contact_points[i].iter().zip(&comp.contacts) {
                let q = body.mesh_in_body_frame().positions[v as usize];
                for k in 0..3 {
                    assert!((c[k] - q[k]).abs() < 1e-12);
                }
            }
        }
        for body in &g.bodies {
            assert!(body.volume().unwrap() > 0.0);
        }
        // In-place update equals a fresh evaluation.
        let mut g2 = finger_geometry(&[1.0; 9], &lib, &b).unwrap();
        g2.update(&p, &lib, &b).unwrap();
        assert_eq!(g2, g);
        assert!(g2.update(&[f64::INFINITY; 9], &lib, &b).is_err());
        assert_eq!(g2, g);
        // The tip's end handle sits at the end-effector (rotate convention).
        let tip = &g.bodies[12];
        assert!(close(tip.cage[9][0], s.end_effector_tip_end[0], 1e-12));
    }
}
