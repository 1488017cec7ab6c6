//! Export of a designed finger: each link's deformed mesh as OBJ (in its body frame) and a URDF.
//!
//! Layout of the output directory:
//! - `meshes/body<i>_<component>.obj`, i = 0..12, the deformed mesh in body i's frame;
//! - `finger.urdf`: links `body0`..`body12` plus a massless-ish `endeffector` link, joints
//!   `joint1`..`joint12` (fixed or revolute as in docs/scenarios.md §2.1) and `endeffector_joint`.
//!
//! Each URDF link frame is its joint frame (docs/scenarios.md §4.3 p1); the inertial, visual and
//! collision origins are the body translation (cage centre). The URDF is in SI units, as URDF
//! requires: the simulator's lengths (cm), masses (g, density 1) and inertias (g cm²) become
//! metres, kilograms and kg m² ([`M_PER_CM`], [`KG_PER_G`], [`KG_M2_PER_G_CM2`]). The OBJ meshes
//! stay in centimetres, the component library's unit, and every `<mesh>` carries
//! `scale="0.01 0.01 0.01"`. The root joint0 belongs to the scenario and is not exported:
//! `body0` is the URDF root. The reference has no joint limits, so revolute joints get nominal
//! limits of ±π/2 rad, effort 6e5 g cm²/s² = 0.06 N m (the reach actuator range), velocity
//! 100 rad/s, and damping 1e5 g cm²/s = 0.01 N m s (§2.1).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::design::{BODIES, FingerJoint, finger_sim_params};
use super::geometry::finger_geometry;
use super::obj_io::write_obj;
use super::params::DesignBounds;
use super::{ComponentLibrary, MorphError, fs::write_atomic};

/// Name of the URDF file written by [`export_finger`].
pub(crate) const URDF_NAME: &str = "finger.urdf";

/// Metres per centimetre (the simulator's length unit).
pub(crate) const M_PER_CM: f64 = 0.01;
/// Kilograms per gram (the simulator's mass unit).
pub(crate) const KG_PER_G: f64 = 1e-3;
/// kg m² per g cm² (the simulator's inertia unit).
pub(crate) const KG_M2_PER_G_CM2: f64 = KG_PER_G * M_PER_CM * M_PER_CM;
/// N m per g cm²/s² (the simulator's torque unit).
pub(crate) const NM_PER_G_CM2_S2: f64 = KG_M2_PER_G_CM2;

// a length in cm as metres.
fn m(cm: f64) -> f64 {
    cm * M_PER_CM
}

// an `<origin>` at `t` (cm), written in metres.
fn origin_m(t: [f64; 3]) -> String {
    format!(
        r#"<origin xyz="{} {} {}" rpy="0 0 0"/>"#,
        m(t[0]),
        m(t[1]),
        m(t[2])
    )
}

/// Mass of the exported end-effector link in g (a 0.1 cm cube of density 0.1).
pub const END_EFFECTOR_MASS_G: f64 = 1e-4;

/// Relative path of body `i`'s mesh in the export directory.
pub(crate) fn mesh_file(i: usize) -> String {
    format!("meshes/body{i}_{}.obj", BODIES[i].component)
}

/// Writes the finger for design `p` into `dir` (layout in the module docs), all files atomically.
/// Returns the path of the URDF.
pub fn export_finger(
    p: &[f64; 9],
    lib: &ComponentLibrary,
    bounds: &DesignBounds,
    dir: &Path,
) -> Result<PathBuf, MorphError> {
    let geom = finger_geometry(p, lib, bounds)?;
    let s = finger_sim_params(p, lib, bounds)?;
    for (i, b) in geom.bodies.iter().enumerate() {
        let comment = format!(
            "task2morph body{i} ({}) in its body frame, design P = {p:?}",
            b.spec.component
        );
        write_obj(&dir.join(mesh_file(i)), &b.mesh_in_body_frame(), &comment)?;
    }
    let mut u = String::new();
    let _ = writeln!(u, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(
        u,
        "<!-- task2morph finger, design P = {p:?}; SI units (m, kg, kg m^2), meshes in cm scaled by 0.01 -->"
    );
    let _ = writeln!(u, r#"<robot name="task2morph_finger">"#);
    let scale = format!("{M_PER_CM} {M_PER_CM} {M_PER_CM}");
    for i in 0..BODIES.len() {
        let origin = origin_m(s.body_translation[i]);
        let [ixx, iyy, izz] = s.inertia[i].map(|x| x * KG_M2_PER_G_CM2);
        let mesh = format!(
            r#"<geometry><mesh filename="{}" scale="{scale}"/></geometry>"#,
            mesh_file(i)
        );
        let _ = writeln!(u, r#"  <link name="body{i}">"#);
        let _ = writeln!(
            u,
            r#"    <inertial>{origin}<mass value="{}"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>"#,
            s.mass[i] * KG_PER_G
        );
        let _ = writeln!(u, "    <visual>{origin}{mesh}</visual>");
        let _ = writeln!(u, "    <collision>{origin}{mesh}</collision>");
        let _ = writeln!(u, "  </link>");
    }
    // The end effector: a 0.1³ cm cuboid of density 0.1 (docs/scenarios.md §2.1).
    let (mass, side) = (END_EFFECTOR_MASS_G * KG_PER_G, m(0.1));
    let ie = mass * 2.0 * side * side / 12.0;
    let _ = writeln!(
        u,
        r#"  <link name="endeffector"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{mass}"/><inertia ixx="{ie}" ixy="0" ixz="0" iyy="{ie}" iyz="0" izz="{ie}"/></inertial></link>"#
    );
    let effort = 6e5 * NM_PER_G_CM2_S2;
    let damping = 1e5 * NM_PER_G_CM2_S2;
    for (i, b) in BODIES.iter().enumerate().skip(1) {
        let origin = origin_m(s.joint_translation[i]);
        let links = format!(r#"<parent link="body{}"/><child link="body{i}"/>"#, i - 1);
        match b.joint {
            FingerJoint::Revolute(a) => {
                let _ = writeln!(
                    u,
                    r#"  <joint name="joint{i}" type="revolute">{origin}{links}<axis xyz="{} {} {}"/><limit lower="{}" upper="{}" effort="{effort}" velocity="100"/><dynamics damping="{damping}"/></joint>"#,
                    a[0],
                    a[1],
                    a[2],
                    -std::f64::consts::FRAC_PI_2,
                    std::f64::consts::FRAC_PI_2
                );
            }
            _ => {
                let _ = writeln!(
                    u,
                    r#"  <joint name="joint{i}" type="fixed">{origin}{links}</joint>"#
                );
            }
        }
    }
    let _ = writeln!(
        u,
        r#"  <joint name="endeffector_joint" type="fixed">{}<parent link="body12"/><child link="endeffector"/></joint>"#,
        origin_m(s.end_effector)
    );
    let _ = writeln!(u, "</robot>");
    let path = dir.join(URDF_NAME);
    write_atomic(&path, u.as_bytes())?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::morph::obj_io::load_obj;

    #[test]
    fn urdf_round_trip_with_urdf_rs() {
        let lib = ComponentLibrary::generated().unwrap();
        let p = [1.2, 0.8, 1.1, 0.9, 0.7, 1.3, 1.5, 0.9, 2.0];
        let bounds = DesignBounds::default();
        let dir = std::env::temp_dir().join(format!("morph_export_{}", std::process::id()));
        let path = export_finger(&p, &lib, &bounds, &dir).unwrap();
        let robot = urdf_rs::read_file(&path).unwrap();
        let s = finger_sim_params(&p, &lib, &bounds).unwrap();
        assert_eq!(robot.links.len(), 14);
        assert_eq!(robot.joints.len(), 13);
        for (i, body) in BODIES.iter().enumerate() {
            let link = robot
                .links
                .iter()
                .find(|l| l.name == format!("body{i}"))
                .unwrap();
            approx::assert_relative_eq!(
                link.inertial.mass.value,
                s.mass[i] * KG_PER_G,
                max_relative = 1e-12
            );
            approx::assert_relative_eq!(
                link.inertial.inertia.ixx,
                s.inertia[i][0] * KG_M2_PER_G_CM2,
                max_relative = 1e-12
            );
            approx::assert_relative_eq!(
                link.inertial.origin.xyz[0],
                s.body_translation[i][0] * M_PER_CM,
                max_relative = 1e-12
            );
            assert_eq!(link.visual.len(), 1);
            assert_eq!(link.collision.len(), 1);
            let urdf_rs::Geometry::Mesh { filename, scale } = &link.visual[0].geometry else {
                panic!("body{i}: visual is not a mesh");
            };
            assert_eq!(scale.map(|v| v.0), Some([M_PER_CM; 3]), "body{i}");
            let mesh = load_obj(&dir.join(filename)).unwrap();
            assert_eq!(
                mesh.num_vertices(),
                lib.get(body.component).unwrap().mesh.num_vertices()
            );
        }
        let total: f64 = robot.links.iter().map(|l| l.inertial.mass.value).sum();
        approx::assert_relative_eq!(
            total,
            (s.total_mass() + END_EFFECTOR_MASS_G) * KG_PER_G,
            max_relative = 1e-12
        );
        // Joint tree: a chain body0 -> body1 -> ... -> body12 -> endeffector.
        for i in 1..13 {
            let j = robot
                .joints
                .iter()
                .find(|j| j.name == format!("joint{i}"))
                .unwrap();
            assert_eq!(j.parent.link, format!("body{}", i - 1));
            assert_eq!(j.child.link, format!("body{i}"));
            approx::assert_relative_eq!(
                j.origin.xyz[0],
                s.joint_translation[i][0] * M_PER_CM,
                max_relative = 1e-12
            );
            let revolute = matches!(j.joint_type, urdf_rs::JointType::Revolute);
            assert_eq!(revolute, [2, 4, 7, 10].contains(&i), "joint{i}");
            if i == 2 {
                assert_eq!(j.axis.xyz.0, [0.0, 0.0, 1.0]);
            }
            if revolute && i != 2 {
                assert_eq!(j.axis.xyz.0, [0.0, 1.0, 0.0]);
                assert!(j.limit.upper > 1.5);
            }
        }
        let ee = robot
            .joints
            .iter()
            .find(|j| j.name == "endeffector_joint")
            .unwrap();
        assert_eq!(ee.parent.link, "body12");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
