//! The component library: rest meshes, rest cages, contact vertices and cached cage weights.
//!
//! # File layout (`assets/finger/`)
//!
//! - `meshes/<name>.obj`: the rest mesh in cage coordinates, loaded through tobj (all objects
//!   merged). Replace it with any mesh that lies strictly inside the rest cage.
//! - `cages/<name>.txt`: a line `14`, then 14 lines `x y z`, the rest handles in the order of
//!   [`super::cage`]. It must equal the rest cage of docs/scenarios.md §4.1 (checked on load).
//! - `contacts/<name>.txt`: a line `n`, then `n` lines `i x y z`: a 0-based vertex index into
//!   the mesh as loaded by tobj and that vertex's rest position in cage coordinates. A line may
//!   also hold only `i`. When the coordinates are given but the vertex at `i` is elsewhere (e.g.
//!   the OBJ was replaced), the contact snaps to the mesh vertex nearest to `x y z`.
//!
//! `<name>` is one of [`COMPONENT_NAMES`].

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use super::cage::{CAGE_TRIANGLES, Cage, CageDims, parse_xyz};
use super::components::{COMPONENT_NAMES, contact_count, generate_all, rest_dims};
use super::mesh::{norm, sub};
use super::obj_io::{load_obj, load_obj_str, obj_string};
use super::{CageWeights, MorphError, TriMesh, fs::write_atomic};

/// One component: its rest geometry plus the mean-value coordinates of its vertices, computed
/// once at load time so that a new design never recomputes them.
#[derive(Clone, Debug)]
pub struct Component {
    /// Component name: palm, knuckle_parent, knuckle_child, joint_parent, joint_child, phalanx
    /// or tip.
    pub name: String,
    /// Rest mesh in cage coordinates.
    pub mesh: TriMesh,
    /// Rest cage.
    pub cage: Cage,
    /// Rest cage dimensions (docs/scenarios.md §4.1).
    pub dims: CageDims<f64>,
    /// Contact points as vertex indices into `mesh`.
    pub contacts: Vec<u32>,
    /// Mean-value coordinates of every mesh vertex (n_verts × 14).
    pub weights: CageWeights,
    /// Mean-value coordinates of the contact vertices only (n_contacts × 14).
    pub contact_weights: CageWeights,
}

impl Component {
    /// Builds a component: checks that the name is known, that the cage is the rest cage of
    /// §4.1, that the mesh is closed and consistently outward oriented (every edge shared by two
    /// triangles traversing it in opposite directions, positive volume), that every vertex lies
    /// strictly inside the cage and that contact indices are in range; then computes and caches
    /// the mean-value coordinates.
    pub fn new(
        name: &str,
        mesh: TriMesh,
        cage: Cage,
        contacts: Vec<u32>,
        cage_file: &Path,
    ) -> Result<Self, MorphError> {
        let dims = rest_dims(name).ok_or_else(|| MorphError::MissingComponent(name.into()))?;
        let rest = Cage::from_dims(&dims);
        let worst = cage
            .handles
            .iter()
            .zip(&rest.handles)
            .map(|(a, b)| norm(sub(*a, *b)))
            .fold(0.0, f64::max);
        if worst > 1e-9 {
            return Err(MorphError::Parse {
                path: cage_file.to_owned(),
                line: 0,
                reason: format!(
                    "cage of {name} differs from its rest cage (docs/scenarios.md §4.1) by {worst}"
                ),
            });
        }
        // A closed, consistently and outward oriented surface: the volume (and so the mass)
        // of a component is only defined for one.
        mesh.volume(name)?;
        let cage_mesh = cage.mesh();
        for (i, p) in mesh.positions.iter().enumerate() {
            if cage_mesh.winding_number(*p) < 1.0 - 1e-6 {
                return Err(MorphError::OutsideCage {
                    component: name.into(),
                    vertex: i,
                    position: *p,
                });
            }
        }
        if let Some(&bad) = contacts
            .iter()
            .find(|&&i| i as usize >= mesh.num_vertices())
        {
            return Err(MorphError::InvalidMesh {
                name: name.into(),
                reason: format!(
                    "contact vertex {bad} out of range ({} vertices)",
                    mesh.num_vertices()
                ),
            });
        }
        let weights = CageWeights::compute(&cage.handles, &CAGE_TRIANGLES, &mesh.positions)?;
        let cpos: Vec<_> = contacts
            .iter()
            .map(|&i| mesh.positions[i as usize])
            .collect();
        let contact_weights = CageWeights::compute(&cage.handles, &CAGE_TRIANGLES, &cpos)?;
        Ok(Self {
            name: name.into(),
            mesh,
            cage,
            dims,
            contacts,
            weights,
            contact_weights,
        })
    }

    /// The contact file text (format in the module docs).
    pub fn contacts_text(&self) -> String {
        let mut s = format!("{}\n", self.contacts.len());
        for &i in &self.contacts {
            let p = self.mesh.positions[i as usize];
            s.push_str(&format!("{i} {} {} {}\n", p[0], p[1], p[2]));
        }
        s
    }
}

/// Parses a contact file (format in the module docs) against the mesh it refers to.
pub fn parse_contacts(path: &Path, text: &str, mesh: &TriMesh) -> Result<Vec<u32>, MorphError> {
    let err = |line: usize, reason: String| MorphError::Parse {
        path: path.to_owned(),
        line,
        reason,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (ln, first) = lines.next().ok_or_else(|| err(0, "empty file".into()))?;
    let n: usize = first
        .trim()
        .parse()
        .map_err(|_| err(ln + 1, format!("expected the contact count, got {first:?}")))?;
    // the count comes from the file: do not trust it for the allocation.
    let mut out = Vec::with_capacity(n.min(mesh.num_vertices()));
    for k in 0..n {
        let (ln, l) = lines
            .next()
            .ok_or_else(|| err(0, format!("only {k} of {n} contact lines")))?;
        let (idx, rest) = l
            .trim()
            .split_once(char::is_whitespace)
            .unwrap_or((l.trim(), ""));
        let i: u32 = idx
            .parse()
            .map_err(|_| err(ln + 1, format!("expected a vertex index, got {idx:?}")))?;
        let at_index = mesh.positions.get(i as usize).copied();
        if rest.trim().is_empty() {
            if at_index.is_none() {
                return Err(err(
                    ln + 1,
                    format!("vertex {i} out of range ({} vertices)", mesh.num_vertices()),
                ));
            }
            out.push(i);
            continue;
        }
        let p = parse_xyz(rest)
            .ok_or_else(|| err(ln + 1, format!("expected \"i x y z\", got {l:?}")))?;
        match at_index {
            Some(q) if norm(sub(p, q)) <= 1e-7 * (1.0 + norm(p)) => out.push(i),
            _ => out.push(nearest_vertex(mesh, p)),
        }
    }
    if let Some((ln, l)) = lines.next() {
        return Err(err(ln + 1, format!("unexpected extra line {l:?}")));
    }
    Ok(out)
}

// index of the mesh vertex nearest to p.
fn nearest_vertex(mesh: &TriMesh, p: [f64; 3]) -> u32 {
    let mut best = (0, f64::INFINITY);
    for (i, q) in mesh.positions.iter().enumerate() {
        let d = norm(sub(p, *q));
        if d < best.1 {
            best = (i, d);
        }
    }
    best.0 as u32
}

// include the three committed files of one component.
macro_rules! embedded {
    ($name:literal) => {
        (
            $name,
            include_str!(concat!("../../assets/finger/meshes/", $name, ".obj")),
            include_str!(concat!("../../assets/finger/cages/", $name, ".txt")),
            include_str!(concat!("../../assets/finger/contacts/", $name, ".txt")),
        )
    };
}

/// The 7 finger components (palm, knuckle parent/child, joint parent/child, phalanx, tip).
#[derive(Clone, Debug)]
pub struct ComponentLibrary {
    components: Vec<Component>,
}

/// The committed `assets/finger` files, embedded so the program works without a path:
/// `(name, obj, cage, contacts)`.
const EMBEDDED: [(&str, &str, &str, &str); 7] = [
    embedded!("palm"),
    embedded!("knuckle_parent"),
    embedded!("knuckle_child"),
    embedded!("joint_parent"),
    embedded!("joint_child"),
    embedded!("phalanx"),
    embedded!("tip"),
];

/// Builds one component from its embedded `(name, obj, cage, contacts)` texts.
fn embedded_component(
    (name, obj, cage, contacts): (&str, &str, &str, &str),
) -> Result<Component, MorphError> {
    let base = PathBuf::from("<embedded>/assets/finger");
    let cage_path = base.join("cages").join(format!("{name}.txt"));
    let mesh = load_obj_str(&format!("<embedded>/assets/finger/meshes/{name}.obj"), obj)?;
    let cage = Cage::parse(&cage_path, cage)?;
    let contacts = parse_contacts(
        &base.join("contacts").join(format!("{name}.txt")),
        contacts,
        &mesh,
    )?;
    Component::new(name, mesh, cage, contacts, &cage_path)
}

impl ComponentLibrary {
    /// Loads the library from `dir` (layout in the module docs), meshes through tobj.
    pub fn load(dir: &Path) -> Result<Self, MorphError> {
        let mut components = Vec::with_capacity(COMPONENT_NAMES.len());
        for name in COMPONENT_NAMES {
            let obj = dir.join("meshes").join(format!("{name}.obj"));
            let cage_path = dir.join("cages").join(format!("{name}.txt"));
            let contact_path = dir.join("contacts").join(format!("{name}.txt"));
            let mesh = load_obj(&obj)?;
            let cage = Cage::load(&cage_path)?;
            let text = std::fs::read_to_string(&contact_path)
                .map_err(|e| MorphError::io(&contact_path, e))?;
            let contacts = parse_contacts(&contact_path, &text, &mesh)?;
            let component =
                Component::new(name, mesh, cage, contacts, &cage_path).map_err(|e| {
                    MorphError::Component {
                        component: name.into(),
                        path: obj.clone(),
                        source: Box::new(e),
                    }
                })?;
            components.push(component);
        }
        Ok(Self { components })
    }

    /// Builds the library from the embedded copy of the committed `assets/finger` files.
    ///
    /// The components are independent (each its mesh, cage weights and contact points), so each
    /// is built on its own scoped thread, in their fixed order; the result is the same as one by
    /// one. Plain threads, not rayon's pool: this runs inside [`Self::default_library`]'s
    /// `OnceLock`, and a pool thread waiting here could pick up a job that asks for the library
    /// again (a re-entrant initialisation).
    pub fn from_embedded() -> Result<Self, MorphError> {
        let built: Vec<Result<Component, MorphError>> = std::thread::scope(|scope| {
            let workers: Vec<_> = EMBEDDED
                .iter()
                .map(|&files| scope.spawn(move || embedded_component(files)))
                .collect();
            workers
                .into_iter()
                .map(|w| w.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
                .collect()
        });
        let components = built.into_iter().collect::<Result<Vec<_>, _>>()?;
        Ok(Self { components })
    }

    /// The default library (embedded assets), parsed once and cached for the process.
    pub fn default_library() -> Result<&'static Self, MorphError> {
        static LIB: OnceLock<Result<ComponentLibrary, String>> = OnceLock::new();
        LIB.get_or_init(|| Self::from_embedded().map_err(|e| e.to_string()))
            .as_ref()
            .map_err(|e| MorphError::InvalidMesh {
                name: "<embedded library>".into(),
                reason: e.clone(),
            })
    }

    /// Builds the library straight from the procedural generator, without files.
    pub fn generated() -> Result<Self, MorphError> {
        let components = generate_all()
            .into_iter()
            .map(|g| {
                Component::new(
                    g.name,
                    g.mesh,
                    g.cage,
                    g.contacts,
                    Path::new(&format!("<generated>/cages/{}.txt", g.name)),
                )
            })
            .collect::<Result<_, _>>()?;
        Ok(Self { components })
    }

    /// Writes the library into `dir` (layout in the module docs), each file atomically.
    pub fn write(&self, dir: &Path) -> Result<(), MorphError> {
        for c in &self.components {
            let comment = format!(
                "task2morph finger component {}: rest mesh in cage coordinates ({} vertices, {} triangles)",
                c.name,
                c.mesh.num_vertices(),
                c.mesh.triangles.len()
            );
            write_atomic(
                &dir.join("meshes").join(format!("{}.obj", c.name)),
                obj_string(&c.mesh, &comment).as_bytes(),
            )?;
            c.cage
                .save(&dir.join("cages").join(format!("{}.txt", c.name)))?;
            write_atomic(
                &dir.join("contacts").join(format!("{}.txt", c.name)),
                c.contacts_text().as_bytes(),
            )?;
        }
        Ok(())
    }

    /// The component called `name`.
    pub fn get(&self, name: &str) -> Result<&Component, MorphError> {
        self.components
            .iter()
            .find(|c| c.name == name)
            .ok_or_else(|| MorphError::MissingComponent(name.into()))
    }

    /// All components, in library order: palm, knuckle_parent, knuckle_child, joint_parent,
    /// joint_child, phalanx, tip.
    pub fn components(&self) -> &[Component] {
        &self.components
    }

    /// Whether every component has the reference number of contact points (docs/scenarios.md §2.3).
    pub fn has_reference_contact_counts(&self) -> bool {
        self.components
            .iter()
            .all(|c| contact_count(&c.name) == Some(c.contacts.len()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn committed_assets_match_the_generator_and_load_from_disk() {
        let generated = ComponentLibrary::generated().unwrap();
        let embedded = ComponentLibrary::from_embedded().unwrap();
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/finger");
        let loaded = ComponentLibrary::load(&dir).unwrap();
        assert!(embedded.has_reference_contact_counts());
        for ((g, e), l) in generated
            .components()
            .iter()
            .zip(embedded.components())
            .zip(loaded.components())
        {
            assert_eq!(
                g.mesh, e.mesh,
                "{}: regenerate with `task2morph gen-assets`",
                g.name
            );
            assert_eq!(g.contacts, e.contacts);
            assert_eq!(g.cage, e.cage);
            assert_eq!(e.mesh, l.mesh);
            assert_eq!(e.contacts, l.contacts);
            assert_eq!(e.weights, l.weights);
        }
    }

    #[test]
    fn weights_reproduce_the_rest_mesh() {
        let lib = ComponentLibrary::default_library().unwrap();
        for c in lib.components() {
            let rest = c.weights.deform(&c.cage.handles);
            for (a, b) in rest.iter().zip(&c.mesh.positions) {
                for k in 0..3 {
                    assert!((a[k] - b[k]).abs() < 1e-10, "{}", c.name);
                }
            }
            for i in 0..c.weights.n_points() {
                assert!((c.weights.row(i).iter().sum::<f64>() - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn bad_files_are_reported_by_name() {
        let lib = ComponentLibrary::generated().unwrap();
        let dir = std::env::temp_dir().join(format!("morph_lib_{}", std::process::id()));
        lib.write(&dir).unwrap();
        // A replacement OBJ whose vertices are in another order: contacts snap by coordinates.
        let tip = lib.get("tip").unwrap();
        let mut m = tip.mesh.clone();
        m.positions.reverse();
        let n = m.positions.len() as u32;
        for t in &mut m.triangles {
            *t = t.map(|i| n - 1 - i);
        }
        let obj = dir.join("meshes/tip.obj");
        std::fs::write(&obj, super::super::obj_io::obj_string(&m, "reversed")).unwrap();
        let re = ComponentLibrary::load(&dir).unwrap();
        let c = re.get("tip").unwrap();
        for (a, b) in c.contacts.iter().zip(&tip.contacts) {
            assert_eq!(
                c.mesh.positions[*a as usize],
                tip.mesh.positions[*b as usize]
            );
        }
        // A mesh outside its cage.
        let mut big = tip.mesh.clone();
        big.positions[5][1] += 10.0;
        std::fs::write(&obj, super::super::obj_io::obj_string(&big, "big")).unwrap();
        let e = ComponentLibrary::load(&dir).unwrap_err().to_string();
        assert!(e.contains("tip") && e.contains("outside"), "{e}");
        // A missing OBJ, a malformed cage and a malformed contact file.
        std::fs::remove_file(&obj).unwrap();
        let e = ComponentLibrary::load(&dir).unwrap_err().to_string();
        assert!(e.contains("tip.obj"), "{e}");
        lib.write(&dir).unwrap();
        let cage = dir.join("cages/phalanx.txt");
        std::fs::write(&cage, "14\n1 2\n").unwrap();
        let e = ComponentLibrary::load(&dir).unwrap_err().to_string();
        assert!(e.contains("phalanx.txt") && e.contains("line 2"), "{e}");
        lib.write(&dir).unwrap();
        let wrong = Cage::from_dims(&CageDims::new(2.0, 2.0, 2.0, 2.0, 2.0));
        wrong.save(&cage).unwrap();
        assert!(
            ComponentLibrary::load(&dir)
                .unwrap_err()
                .to_string()
                .contains("rest cage")
        );
        lib.write(&dir).unwrap();
        std::fs::write(dir.join("contacts/palm.txt"), "4\n1\n2\n").unwrap();
        let e = ComponentLibrary::load(&dir).unwrap_err().to_string();
        assert!(e.contains("palm.txt"), "{e}");
        std::fs::write(dir.join("contacts/palm.txt"), "1\n999999\n").unwrap();
        assert!(ComponentLibrary::load(&dir).is_err());
        std::fs::remove_dir_all(dir).unwrap();
    }
}
