//! Issue 19 item 3: the exported URDF is in SI units (m, kg, kg m²). Read back with urdf-rs, the
//! finger of P = 1 has the design's mass in kg and the design's extent in metres (its meshes,
//! in cm, scaled by the `<mesh scale>`), inside the bars (0.05..1 kg, 0.05..0.5 m).

use std::collections::HashMap;

use task2morph::morph::{
    ComponentLibrary, DesignBounds, finger_geometry, finger_sim_params, load_obj,
};

#[test]
fn urdf_of_p1_has_the_design_mass_in_kg_and_extent_in_metres() {
    let dir = crate::common::scratch_dir("urdf_si");
    let o = crate::common::bin()
        .args(["export", "--morph", "1,1,1,1,1,1,1,1,1", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let robot = urdf_rs::read_file(dir.join("finger.urdf")).unwrap();
    let lib = ComponentLibrary::default_library().unwrap();
    let p = [1.0; 9];
    let s = finger_sim_params(&p, lib, &DesignBounds::default()).unwrap();

    // Mass: grams in the simulator, kilograms in the URDF.
    let total: f64 = robot.links.iter().map(|l| l.inertial.mass.value).sum();
    let design_kg = (s.total_mass() + task2morph::morph::END_EFFECTOR_MASS_G) / 1000.0;
    eprintln!("URDF total mass {total} kg, design {design_kg} kg");
    approx::assert_relative_eq!(total, design_kg, max_relative = 1e-12);
    assert!((0.05..1.0).contains(&total), "total mass {total} kg");

    // Extent: every link placed along the chain (all rpy are 0), its mesh scaled and offset.
    let mut link_pos: HashMap<String, [f64; 3]> = HashMap::from([("body0".into(), [0.0; 3])]);
    for _ in 0..robot.joints.len() {
        for j in &robot.joints {
            assert_eq!(j.origin.rpy.0, [0.0; 3]);
            if let Some(&pp) = link_pos.get(&j.parent.link) {
                let x = j.origin.xyz.0;
                link_pos.insert(j.child.link.clone(), std::array::from_fn(|k| pp[k] + x[k]));
            }
        }
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for link in &robot.links {
        for v in &link.visual {
            let urdf_rs::Geometry::Mesh { filename, scale } = &v.geometry else {
                panic!("{}: visual is not a mesh", link.name);
            };
            let scale = scale.expect("mesh scale").0;
            let at = link_pos[&link.name];
            let off = v.origin.xyz.0;
            for q in load_obj(&dir.join(filename)).unwrap().positions {
                for k in 0..3 {
                    let x = at[k] + off[k] + scale[k] * q[k];
                    lo[k] = lo[k].min(x);
                    hi[k] = hi[k].max(x);
                }
            }
        }
    }
    let geom = finger_geometry(&p, lib, &DesignBounds::default()).unwrap();
    let (mut dlo, mut dhi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for b in &geom.bodies {
        let (l, h) = b.mesh_in_finger_frame().bounds();
        for k in 0..3 {
            dlo[k] = dlo[k].min(l[k]);
            dhi[k] = dhi[k].max(h[k]);
        }
    }
    for k in 0..3 {
        let (urdf_m, design_m) = (hi[k] - lo[k], (dhi[k] - dlo[k]) / 100.0);
        eprintln!("axis {k}: URDF extent {urdf_m} m, design {design_m} m");
        approx::assert_relative_eq!(urdf_m, design_m, max_relative = 1e-6);
    }
    let length = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    assert!((0.05..0.5).contains(&length), "finger length {length} m");
}

/// The README's optional MuJoCo check, run when an interpreter with `mujoco` is at hand
/// (`T2M_PYTHON`, default `python3`); skipped otherwise, so CI does not depend on MuJoCo.
#[test]
fn readme_mujoco_check_when_mujoco_is_installed() {
    let python = std::env::var("T2M_PYTHON").unwrap_or_else(|_| "python3".into());
    let has_mujoco = std::process::Command::new(&python)
        .args(["-c", "import mujoco"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_mujoco {
        eprintln!("skipped: {python} cannot import mujoco (set T2M_PYTHON)");
        return;
    }
    let root = crate::common::scratch_dir("urdf_mujoco");
    let o = crate::common::bin()
        .args(["export", "--morph", "1,1,1,1,1,1,1,1,1", "--out", "DIR"])
        .current_dir(&root)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let readme = "import mujoco; m = mujoco.MjModel.from_xml_path('DIR/finger.urdf'); print(m.body_mass.sum())";
    let o = std::process::Command::new(&python)
        .args(["-c", readme])
        .current_dir(&root)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mass: f64 = String::from_utf8_lossy(&o.stdout).trim().parse().unwrap();
    eprintln!("MuJoCo: total mass {mass} kg");
    assert!((0.05..1.0).contains(&mass), "MuJoCo total mass {mass} kg");
}
