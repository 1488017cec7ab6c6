//! Export of a designed finger: each link's deformed mesh as OBJ (in its body frame) and a URDF.
//!
//! Layout of the output directory:
//! - `meshes/body<i>_<component>.obj`, i = 0..12, the deformed mesh in body i's frame;
//! - `finger.urdf`: links `body0`..`body12` plus a massless-ish `endeffector` link, joints
//!   `joint1`..`joint12` (fixed or revolute as in docs/scenarios.md §2.1) and `endeffector_joint`.
//!
//! Each URDF link frame is its joint frame (docs/scenarios.md §4.3 p1); the inertial, visual and
//! collision origins are the body translation (cage centre). Units are the reference's
//! (lengths in cm, masses in g, density 1), not SI. The root joint0 belongs to the scenario
//! and is not exported: `body0` is the URDF root. The reference has no joint limits, so revolute
//! joints get nominal limits of ±π/2 rad, effort 6e5 (the reach actuator range), velocity 100,
//! and damping 1e5 (§2.1).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::design::{BODIES, FingerJoint, finger_sim_params};
use super::geometry::finger_geometry;
use super::obj_io::write_obj;
use super::params::DesignBounds;
use super::{ComponentLibrary, MorphError, fs::write_atomic};

/// Name of the URDF file written by [`export_finger`].
pub const URDF_NAME: &str = "finger.urdf";

/// Relative path of body `i`'s mesh in the export directory.
pub fn mesh_file(i: usize) -> String {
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
        "<!-- task2morph finger, design P = {p:?}; units cm, g -->"
    );
    let _ = writeln!(u, r#"<robot name="task2morph_finger">"#);
    for i in 0..BODIES.len() {
        let bx = s.body_translation[i];
        let origin = format!(
            r#"<origin xyz="{} {} {}" rpy="0 0 0"/>"#,
            bx[0], bx[1], bx[2]
        );
        let [ixx, iyy, izz] = s.inertia[i];
        let mesh = format!(
            r#"<geometry><mesh filename="{}"/></geometry>"#,
            mesh_file(i)
        );
        let _ = writeln!(u, r#"  <link name="body{i}">"#);
        let _ = writeln!(
            u,
            r#"    <inertial>{origin}<mass value="{}"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>"#,
            s.mass[i]
        );
        let _ = writeln!(u, "    <visual>{origin}{mesh}</visual>");
        let _ = writeln!(u, "    <collision>{origin}{mesh}</collision>");
        let _ = writeln!(u, "  </link>");
    }
    // The end effector: a 0.1³ cuboid of density 0.1 (docs/scenarios.md §2.1).
    let (m, side) = (1e-4, 0.1);
    let ie = m * 2.0 * side * side / 12.0;
    let _ = writeln!(
        u,
        r#"  <link name="endeffector"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{m}"/><inertia ixx="{ie}" ixy="0" ixz="0" iyy="{ie}" iyz="0" izz="{ie}"/></inertial></link>"#
    );
    for (i, b) in BODIES.iter().enumerate().skip(1) {
        let t = s.joint_translation[i];
        let origin = format!(r#"<origin xyz="{} {} {}" rpy="0 0 0"/>"#, t[0], t[1], t[2]);
        let links = format!(r#"<parent link="body{}"/><child link="body{i}"/>"#, i - 1);
        match b.joint {
            FingerJoint::Revolute(a) => {
                let _ = writeln!(
                    u,
                    r#"  <joint name="joint{i}" type="revolute">{origin}{links}<axis xyz="{} {} {}"/><limit lower="{}" upper="{}" effort="6e5" velocity="100"/><dynamics damping="1e5"/></joint>"#,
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
    let e = s.end_effector;
    let _ = writeln!(
        u,
        r#"  <joint name="endeffector_joint" type="fixed"><origin xyz="{} {} {}" rpy="0 0 0"/><parent link="body12"/><child link="endeffector"/></joint>"#,
        e[0], e[1], e[2]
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
            approx::assert_relative_eq!(link.inertial.mass.value, s.mass[i], max_relative = 1e-12);
            approx::assert_relative_eq!(
                link.inertial.inertia.ixx,
                s.inertia[i][0],
                max_relative = 1e-12
            );
            approx::assert_relative_eq!(
                link.inertial.origin.xyz[0],
                s.body_translation[i][0],
                max_relative = 1e-12
            );
            assert_eq!(link.visual.len(), 1);
            assert_eq!(link.collision.len(), 1);
            let urdf_rs::Geometry::Mesh { filename, .. } = &link.visual[0].geometry else {
                panic!("body{i}: visual is not a mesh");
            };
            let mesh = load_obj(&dir.join(filename)).unwrap();
            assert_eq!(
                mesh.num_vertices(),
                lib.get(body.component).unwrap().mesh.num_vertices()
            );
        }
        let total: f64 = robot.links.iter().map(|l| l.inertial.mass.value).sum();
        approx::assert_relative_eq!(total, s.total_mass() + 1e-4, max_relative = 1e-12);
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
                s.joint_translation[i][0],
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
