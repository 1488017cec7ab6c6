//! The finger component library, generated procedurally.
//!
//! Each component is a smooth closed tube along x: superellipse cross-sections whose half-axes
//! follow the rest cage's width and height (inset by [`INSET`]), an axial profile with rounded
//! ends, and Gaussian bulges for the knuckles. Caps close the tube at a pole vertex at each end.
//! The knuckle and joint are generated as two pieces split at their hinge (parent and child),
//! each with a rounded knuckle head at the hinge. Contact points are mesh vertices chosen by
//! farthest-point sampling.

use super::cage::{Cage, CageDims};
use super::mesh::{TriMesh, norm, sub};

/// Fraction by which every mesh is inset from its cage (vertices stay strictly inside).
pub(crate) const INSET: f64 = 0.04;

/// Knuckle hinge origin along x in the knuckle cage (docs/scenarios.md §4.1).
pub(crate) const KNUCKLE_HINGE: f64 = 1.15;

/// Joint hinge origin along x in the joint cage (docs/scenarios.md §4.1).
pub(crate) const JOINT_HINGE: f64 = 1.08;

/// Names of the 7 components, in library order.
pub(crate) const COMPONENT_NAMES: [&str; 7] = [
    "palm",
    "knuckle_parent",
    "knuckle_child",
    "joint_parent",
    "joint_child",
    "phalanx",
    "tip",
];

/// Rest cage dimensions of a component (docs/scenarios.md §4.1). `None` for an unknown name.
pub(crate) fn rest_dims(name: &str) -> Option<CageDims<f64>> {
    Some(match name {
        "palm" => CageDims {
            x0: -0.35,
            ..CageDims::new(1.6, 3.24, 1.6, 3.24, 0.7)
        },
        "knuckle_parent" | "knuckle_child" => CageDims::new(1.6, 3.24, 2.6, 2.6, 2.75),
        "joint_parent" | "joint_child" => CageDims::new(2.6, 2.6, 2.6, 2.6, 2.06),
        "phalanx" => CageDims::new(2.6, 2.6, 2.6, 2.6, 2.34),
        "tip" => CageDims::new(2.6, 2.6, 2.6, 2.6, 2.21),
        _ => return None,
    })
}

/// Number of contact points of a component (docs/scenarios.md §2.3). `None` for an unknown name.
pub(crate) fn contact_count(name: &str) -> Option<usize> {
    Some(match name {
        "palm" => 4,
        "knuckle_parent" => 6,
        "knuckle_child" => 8,
        "joint_parent" => 8,
        "joint_child" => 32,
        "phalanx" => 57,
        "tip" => 54,
        _ => return None,
    })
}

/// A Gaussian bump of the radial profile: `amp · exp(−((x − centre)/sigma)²)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bulge {
    /// Centre along x.
    pub centre: f64,
    /// Amplitude (fraction of the cage half-size).
    pub amp: f64,
    /// Width.
    pub sigma: f64,
}

/// Shape of one tube-like component inside its cage.
#[derive(Clone, Debug)]
pub(crate) struct TubeSpec {
    /// Axial extent `[x_start, x_end]`.
    pub x_range: [f64; 2],
    /// Superellipse exponent of the axial profile at the start and end (2: elliptic dome, larger:
    /// blunter end with a rounded rim).
    pub end_exponent: [f64; 2],
    /// Radial scale of the shaft (fraction of the inset cage half-size).
    pub base: f64,
    /// Waist: extra scale `waist · (2t − 1)²` towards the ends (t the axial fraction).
    pub waist: f64,
    /// Knuckle bulges.
    pub bulges: Vec<Bulge>,
    /// Superellipse exponent of the cross-section (2: ellipse, larger: rounded rectangle).
    pub section_exponent: f64,
    /// Number of interior rings.
    pub rings: usize,
    /// Vertices per ring.
    pub segments: usize,
}

// signed power sgn(v)|v|^e.
fn spow(v: f64, e: f64) -> f64 {
    v.signum() * v.abs().powf(e)
}

/// Generates the closed, outward-oriented tube mesh of `spec` inside the cage `dims`.
pub(crate) fn tube_mesh(spec: &TubeSpec, dims: &CageDims<f64>) -> TriMesh {
    let [xs, xe] = spec.x_range;
    let (n, m) = (spec.rings.max(2), spec.segments.max(3));
    let mut positions = Vec::with_capacity(n * m + 2);
    let mut triangles = Vec::with_capacity(2 * n * m);
    positions.push([xs, 0.0, 0.0]);
    for i in 1..=n {
        // Chebyshev-like spacing: rings crowd near the rounded ends.
        let t = 0.5 * (1.0 - (std::f64::consts::PI * i as f64 / (n + 1) as f64).cos());
        let x = xs + t * (xe - xs);
        let s = 2.0 * t - 1.0;
        let k = if s < 0.0 {
            spec.end_exponent[0]
        } else {
            spec.end_exponent[1]
        };
        let end = (1.0 - s.abs().powf(k)).max(0.0).powf(1.0 / k);
        let mut g = spec.base + spec.waist * s * s;
        for b in &spec.bulges {
            g += b.amp * (-((x - b.centre) / b.sigma).powi(2)).exp();
        }
        let g = g.min(1.0) * (1.0 - INSET) * end;
        let a = (x - dims.x0) / dims.l;
        let half_w = 0.5 * (dims.w0 + a * (dims.w1 - dims.w0));
        let half_h = 0.5 * (dims.h0 + a * (dims.h1 - dims.h0));
        let e = 2.0 / spec.section_exponent;
        for j in 0..m {
            let phi = 2.0 * std::f64::consts::PI * j as f64 / m as f64;
            positions.push([
                x,
                g * half_w * spow(phi.cos(), e),
                g * half_h * spow(phi.sin(), e),
            ]);
        }
    }
    positions.push([xe, 0.0, 0.0]);
    let ring = |i: usize, j: usize| (1 + i * m + j % m) as u32;
    for j in 0..m {
        triangles.push([0, ring(0, j + 1), ring(0, j)]);
    }
    for i in 0..n - 1 {
        for j in 0..m {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j + 1),
                ring(i + 1, j),
            );
            triangles.push([a, b, d]);
            triangles.push([b, c, d]);
        }
    }
    let last = (n * m + 1) as u32;
    for j in 0..m {
        triangles.push([last, ring(n - 1, j), ring(n - 1, j + 1)]);
    }
    TriMesh {
        positions,
        triangles,
    }
}

/// The procedural shape of a component. `None` for an unknown name.
pub(crate) fn tube_spec(name: &str) -> Option<TubeSpec> {
    let gap = 0.03;
    let knuckle_bulge = |c: f64| Bulge {
        centre: c,
        amp: 0.16,
        sigma: 0.35,
    };
    let joint_bulge = |c: f64| Bulge {
        centre: c,
        amp: 0.12,
        sigma: 0.3,
    };
    let base = TubeSpec {
        x_range: [0.0, 1.0],
        end_exponent: [6.0, 6.0],
        base: 0.84,
        waist: 0.0,
        bulges: vec![],
        section_exponent: 2.6,
        rings: 40,
        segments: 48,
    };
    Some(match name {
        "palm" => TubeSpec {
            x_range: [-0.33, 0.33],
            end_exponent: [8.0, 8.0],
            base: 0.97,
            section_exponent: 4.0,
            rings: 24,
            ..base
        },
        "knuckle_parent" => TubeSpec {
            x_range: [0.05, KNUCKLE_HINGE - gap],
            end_exponent: [8.0, 2.5],
            base: 0.8,
            bulges: vec![knuckle_bulge(KNUCKLE_HINGE - 0.25)],
            rings: 48,
            ..base
        },
        "knuckle_child" => TubeSpec {
            x_range: [KNUCKLE_HINGE + gap, 2.7],
            end_exponent: [2.5, 6.0],
            base: 0.8,
            bulges: vec![knuckle_bulge(KNUCKLE_HINGE + 0.3)],
            rings: 48,
            ..base
        },
        "joint_parent" => TubeSpec {
            x_range: [0.04, JOINT_HINGE - gap],
            end_exponent: [6.0, 2.5],
            base: 0.84,
            bulges: vec![joint_bulge(JOINT_HINGE - 0.25)],
            ..base
        },
        "joint_child" => TubeSpec {
            x_range: [JOINT_HINGE + gap, 2.02],
            end_exponent: [2.5, 6.0],
            base: 0.84,
            bulges: vec![joint_bulge(JOINT_HINGE + 0.25)],
            ..base
        },
        "phalanx" => TubeSpec {
            x_range: [0.05, 2.29],
            base: 0.84,
            waist: 0.1,
            rings: 60,
            ..base
        },
        "tip" => TubeSpec {
            x_range: [0.05, 2.16],
            end_exponent: [6.0, 2.0],
            base: 0.88,
            waist: 0.06,
            rings: 50,
            ..base
        },
        _ => return None,
    })
}

/// Picks `k` well-spread vertices by farthest-point sampling (deterministic: the first is the
/// vertex farthest from the centroid, ties to the lower index).
pub(crate) fn farthest_point_sample(points: &[[f64; 3]], k: usize) -> Vec<u32> {
    if points.is_empty() || k == 0 {
        return vec![];
    }
    let n = points.len() as f64;
    let centroid = [0, 1, 2].map(|a| points.iter().map(|p| p[a]).sum::<f64>() / n);
    let argmax = |d: &[f64]| {
        let mut best = 0;
        for (i, v) in d.iter().enumerate() {
            if *v > d[best] {
                best = i;
            }
        }
        best
    };
    let d0: Vec<f64> = points.iter().map(|p| norm(sub(*p, centroid))).collect();
    let mut chosen = vec![argmax(&d0) as u32];
    let mut dist = vec![f64::INFINITY; points.len()];
    while chosen.len() < k.min(points.len()) {
        let last = points[*chosen.last().unwrap_or(&0) as usize];
        for (d, p) in dist.iter_mut().zip(points) {
            *d = d.min(norm(sub(*p, last)));
        }
        chosen.push(argmax(&dist) as u32);
    }
    chosen
}

/// A generated component: canonical rest mesh, rest cage and contact vertex indices.
#[derive(Clone, Debug)]
pub(crate) struct GeneratedComponent {
    /// Component name (one of [`COMPONENT_NAMES`]).
    pub name: &'static str,
    /// Rest mesh in cage coordinates, vertices in canonical (tobj load) order.
    pub mesh: TriMesh,
    /// Rest cage.
    pub cage: Cage,
    /// Contact vertex indices.
    pub contacts: Vec<u32>,
}

/// Generates all 7 components of the finger library.
pub(crate) fn generate_all() -> Vec<GeneratedComponent> {
    COMPONENT_NAMES
        .iter()
        .filter_map(|&name| {
            let dims = rest_dims(name)?;
            let spec = tube_spec(name)?;
            let mut mesh = tube_mesh(&spec, &dims);
            mesh.canonicalize();
            let contacts = farthest_point_sample(&mesh.positions, contact_count(name)?);
            Some(GeneratedComponent {
                name,
                mesh,
                cage: Cage::from_dims(&dims),
                contacts,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_components_are_closed_inside_their_cages_with_contacts() {
        let all = generate_all();
        assert_eq!(all.len(), 7);
        for c in &all {
            let n = c.mesh.num_vertices();
            assert!((1000..=5000).contains(&n), "{}: {n} vertices", c.name);
            assert!(c.mesh.volume(c.name).unwrap() > 0.0);
            let cage = c.cage.mesh();
            for (i, p) in c.mesh.positions.iter().enumerate() {
                let wn = cage.winding_number(*p);
                assert!(
                    (wn - 1.0).abs() < 1e-9,
                    "{} vertex {i} outside: {wn}",
                    c.name
                );
            }
            assert_eq!(c.contacts.len(), contact_count(c.name).unwrap());
            let mut u = c.contacts.clone();
            u.sort_unstable();
            u.dedup();
            assert_eq!(u.len(), c.contacts.len(), "{}: duplicate contacts", c.name);
        }
    }
}
