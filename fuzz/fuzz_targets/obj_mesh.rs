//! OBJ meshes: object files (`--object FILE.obj`) and the finger component files of
//! `export --assets DIR` (mesh, cage and contact files), each read from the same text.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use task2morph::morph::parse_contacts;
use task2morph::morph::load_obj_str;
use task2morph::morph::{Cage, Component, ComponentLibrary};
use task2morph::task::ObjectMesh;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new("fuzz.obj");
    let _ = ObjectMesh::parse(path, text);
    let _ = Cage::parse(path, text);
    let lib = ComponentLibrary::default_library().expect("the embedded finger library loads");
    let tip = lib.get("tip").expect("the library has a tip");
    let _ = parse_contacts(path, text, &tip.mesh);
    if let Ok(mesh) = load_obj_str("fuzz.obj", text) {
        let contacts = parse_contacts(path, "1\n0\n", &mesh).unwrap_or_default();
        let _ = Component::new("tip", mesh, tip.cage.clone(), contacts, path);
    }
});
