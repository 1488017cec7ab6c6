//! Conversions from the simulator's and morphology's f64 data to Rerun's f32 types.

use crate::morph::TriMesh;

/// Converts an f64 point to f32.
pub(crate) fn f32x3(p: [f64; 3]) -> [f32; 3] {
    [p[0] as f32, p[1] as f32, p[2] as f32]
}

/// Converts a slice of f64 points to f32.
pub(crate) fn points_f32(points: &[[f64; 3]]) -> Vec<[f32; 3]> {
    points.iter().map(|p| f32x3(*p)).collect()
}

/// Converts a row-major rotation `r[i][j] = R_ij` to Rerun's column-major 3x3 matrix columns.
pub(crate) fn rotation_columns(r: &[[f64; 3]; 3]) -> [[f32; 3]; 3] {
    let mut cols = [[0.0f32; 3]; 3];
    for (j, col) in cols.iter_mut().enumerate() {
        for (i, c) in col.iter_mut().enumerate() {
            *c = r[i][j] as f32;
        }
    }
    cols
}

/// Area-weighted vertex normals of a triangle mesh (zero for isolated vertices).
pub(crate) fn vertex_normals(mesh: &TriMesh) -> Vec<[f32; 3]> {
    let mut n = vec![[0.0f64; 3]; mesh.positions.len()];
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|k| mesh.positions[k as usize]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let f = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        for k in t {
            let nk = &mut n[*k as usize];
            for d in 0..3 {
                nk[d] += f[d];
            }
        }
    }
    n.iter()
        .map(|v| {
            let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if len > 0.0 {
                f32x3([v[0] / len, v[1] / len, v[2] / len])
            } else {
                [0.0; 3]
            }
        })
        .collect()
}

/// Builds a Rerun mesh with vertex normals and a flat albedo colour.
pub(crate) fn mesh3d(mesh: &TriMesh, rgb: [u8; 3]) -> rerun::Mesh3D {
    rerun::Mesh3D::new(points_f32(&mesh.positions))
        .with_triangle_indices(mesh.triangles.iter().copied())
        .with_vertex_normals(vertex_normals(mesh))
        .with_albedo_factor(rerun::Rgba32::from_rgb(rgb[0], rgb[1], rgb[2]))
}

/// Wireframe strips of a 14-handle box cage: the 6 face loops and the spokes to the face centres.
pub(crate) fn cage_strips(handles: &[[f64; 3]; crate::morph::NUM_HANDLES]) -> Vec<Vec<[f32; 3]>> {
    let mut strips = Vec::new();
    for (corners, centre) in crate::morph::CAGE_FACES {
        let mut loop_ = corners.map(|k| f32x3(handles[k as usize])).to_vec();
        loop_.push(loop_[0]);
        strips.push(loop_);
        for k in corners {
            strips.push(vec![
                f32x3(handles[centre as usize]),
                f32x3(handles[k as usize]),
            ]);
        }
    }
    strips
}

/// The 12 edges of a box of side lengths `size` centred at the origin, as strips.
pub(crate) fn box_strips(size: [f64; 3]) -> Vec<Vec<[f32; 3]>> {
    let h = size.map(|s| 0.5 * s);
    let c = |x: f64, y: f64, z: f64| f32x3([x * h[0], y * h[1], z * h[2]]);
    vec![
        vec![
            c(-1., -1., -1.),
            c(1., -1., -1.),
            c(1., 1., -1.),
            c(-1., 1., -1.),
            c(-1., -1., -1.),
        ],
        vec![
            c(-1., -1., 1.),
            c(1., -1., 1.),
            c(1., 1., 1.),
            c(-1., 1., 1.),
            c(-1., -1., 1.),
        ],
        vec![c(-1., -1., -1.), c(-1., -1., 1.)],
        vec![c(1., -1., -1.), c(1., -1., 1.)],
        vec![c(1., 1., -1.), c(1., 1., 1.)],
        vec![c(-1., 1., -1.), c(-1., 1., 1.)],
    ]
}
