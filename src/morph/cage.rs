//! Box cages with 14 handles.
//!
//! # Handle order
//!
//! A box cage spans `x ∈ [x0, x0 + L]` with a `w₀ × h₀` rectangle (width along y, height along z)
//! at the parent interface `x = x0` and a `w₁ × h₁` rectangle at the child interface `x = x0 + L`
//! (docs/scenarios.md §4.1; `x0 = 0` for every cage except the palm, which is centred,
//! `x0 = −L/2`).
//!
//! | handle | position |
//! |---|---|
//! | 0 | (x0, −w₀/2, −h₀/2) |
//! | 1 | (x0, +w₀/2, −h₀/2) |
//! | 2 | (x0, +w₀/2, +h₀/2) |
//! | 3 | (x0, −w₀/2, +h₀/2) |
//! | 4–7 | the same four at x0 + L with w₁, h₁ |
//! | 8 | centre of the +z face, mean of 2, 3, 6, 7 |
//! | 9 | centre of the x = L face, mean of 4, 5, 6, 7 |
//! | 10 | centre of the +y face, mean of 1, 2, 5, 6 |
//! | 11 | centre of the x = 0 face, mean of 0, 1, 2, 3 |
//! | 12 | centre of the −z face, mean of 0, 1, 4, 5 |
//! | 13 | centre of the −y face, mean of 0, 3, 4, 7 |
//!
//! Corners 0–3 are counter-clockwise seen from +x. The cage surface ([`CAGE_TRIANGLES`]) splits
//! each quad face into a fan of 4 triangles around its centre handle: 24 triangles, closed and
//! outward oriented.

use std::fmt::Write as _;
use std::path::Path;

use super::scalar::{Scalar, c};
use super::{MorphError, TriMesh, fs::write_atomic};

/// Number of handles of a box cage.
pub const NUM_HANDLES: usize = 14;

/// The 6 quad faces `(corners counter-clockwise seen from outside, centre handle)`, in the order
/// of the face-centre handles 8..13 (+z, x = L, +y, x = 0, −z, −y).
pub const CAGE_FACES: [([u32; 4], u32); 6] = [
    ([3, 7, 6, 2], 8),
    ([4, 5, 6, 7], 9),
    ([1, 2, 6, 5], 10),
    ([0, 3, 2, 1], 11),
    ([0, 1, 5, 4], 12),
    ([0, 4, 7, 3], 13),
];

/// The 24 outward-oriented cage triangles: each face of [`CAGE_FACES`] as a fan around its centre.
pub(crate) const CAGE_TRIANGLES: [[u32; 3]; 24] = cage_triangles();

// expand each quad face into 4 fan triangles around its centre handle.
const fn cage_triangles() -> [[u32; 3]; 24] {
    let mut out = [[0u32; 3]; 24];
    let mut f = 0;
    while f < 6 {
        let (q, m) = CAGE_FACES[f];
        let mut k = 0;
        while k < 4 {
            out[f * 4 + k] = [m, q[k], q[(k + 1) % 4]];
            k += 1;
        }
        f += 1;
    }
    out
}

/// Dimensions of a box cage, generic over the scalar (f64 or a dual number).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CageDims<T> {
    /// Width (y) of the parent interface.
    pub w0: T,
    /// Height (z) of the parent interface.
    pub h0: T,
    /// Width (y) of the child interface.
    pub w1: T,
    /// Height (z) of the child interface.
    pub h1: T,
    /// Length along x.
    pub l: T,
    /// x of the parent interface (0, or −L/2 for the centred palm cage).
    pub x0: T,
}

impl<T: Scalar> CageDims<T> {
    /// The 14 handles in the documented order (module docs).
    pub fn handles(&self) -> [[T; 3]; NUM_HANDLES] {
        let half = 0.5;
        let x1 = self.x0 + self.l;
        let (y0, z0, y1, z1) = (
            self.w0 * half,
            self.h0 * half,
            self.w1 * half,
            self.h1 * half,
        );
        let zero = c::<T>(0.0);
        let mut h = [[zero; 3]; NUM_HANDLES];
        h[0] = [self.x0, -y0, -z0];
        h[1] = [self.x0, y0, -z0];
        h[2] = [self.x0, y0, z0];
        h[3] = [self.x0, -y0, z0];
        h[4] = [x1, -y1, -z1];
        h[5] = [x1, y1, -z1];
        h[6] = [x1, y1, z1];
        h[7] = [x1, -y1, z1];
        for (q, m) in CAGE_FACES {
            let mut p = [zero; 3];
            for &i in &q {
                for k in 0..3 {
                    p[k] += h[i as usize][k];
                }
            }
            h[m as usize] = p.map(|v| v * 0.25);
        }
        h
    }

    /// Mean height h̄ = (h₀ + h₁)/2.
    pub fn mean_height(&self) -> T {
        (self.h0 + self.h1) * 0.5
    }

    /// Mean width w̄ = (w₀ + w₁)/2.
    pub fn mean_width(&self) -> T {
        (self.w0 + self.w1) * 0.5
    }
}

impl CageDims<f64> {
    /// A cage at `x0 = 0`.
    pub fn new(w0: f64, h0: f64, w1: f64, h1: f64, l: f64) -> Self {
        Self {
            w0,
            h0,
            w1,
            h1,
            l,
            x0: 0.0,
        }
    }

    /// The same dimensions in scalar type `T`.
    pub fn lift<T: Scalar>(&self) -> CageDims<T> {
        CageDims {
            w0: c(self.w0),
            h0: c(self.h0),
            w1: c(self.w1),
            h1: c(self.h1),
            l: c(self.l),
            x0: c(self.x0),
        }
    }
}

/// A cage: 14 handle positions (documented order) with a fixed triangulation (24 triangles, 4 per
/// face).
#[derive(Clone, Debug, PartialEq)]
pub struct Cage {
    /// Handle positions.
    pub handles: [[f64; 3]; NUM_HANDLES],
}

impl Cage {
    /// The box cage of the given dimensions.
    pub fn from_dims(d: &CageDims<f64>) -> Self {
        Self {
            handles: d.handles(),
        }
    }

    /// The cage surface as a closed, outward-oriented triangle mesh (14 vertices, 24 triangles).
    pub fn mesh(&self) -> TriMesh {
        TriMesh {
            positions: self.handles.to_vec(),
            triangles: CAGE_TRIANGLES.to_vec(),
        }
    }

    /// Parses the cage text format: a line `14`, then 14 lines `x y z`. `path` names the file in errors.
    pub fn parse(path: &Path, text: &str) -> Result<Self, MorphError> {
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
            .map_err(|_| err(ln + 1, format!("expected the handle count, got {first:?}")))?;
        if n != NUM_HANDLES {
            return Err(err(
                ln + 1,
                format!("expected {NUM_HANDLES} handles, got {n}"),
            ));
        }
        let mut handles = [[0.0; 3]; NUM_HANDLES];
        for (i, h) in handles.iter_mut().enumerate() {
            let (ln, l) = lines
                .next()
                .ok_or_else(|| err(0, format!("only {i} of {NUM_HANDLES} handle lines")))?;
            *h = parse_xyz(l)
                .ok_or_else(|| err(ln + 1, format!("expected \"x y z\", got {l:?}")))?;
        }
        if let Some((ln, l)) = lines.next() {
            return Err(err(ln + 1, format!("unexpected extra line {l:?}")));
        }
        Ok(Self { handles })
    }

    /// Reads a cage file (format of [`Cage::parse`]).
    pub fn load(path: &Path) -> Result<Self, MorphError> {
        let text = std::fs::read_to_string(path).map_err(|e| MorphError::io(path, e))?;
        Self::parse(path, &text)
    }

    /// Formats the cage in the text format of [`Cage::parse`].
    pub fn to_text(&self) -> String {
        let mut s = format!("{NUM_HANDLES}\n");
        for h in &self.handles {
            let _ = writeln!(s, "{} {} {}", h[0], h[1], h[2]);
        }
        s
    }

    /// Writes the cage file atomically.
    pub fn save(&self, path: &Path) -> Result<(), MorphError> {
        write_atomic(path, self.to_text().as_bytes())
    }
}

// parse three finite floats separated by whitespace.
pub(crate) fn parse_xyz(line: &str) -> Option<[f64; 3]> {
    let mut it = line.split_whitespace().map(str::parse::<f64>);
    let p = [it.next()?.ok()?, it.next()?.ok()?, it.next()?.ok()?];
    (it.next().is_none() && p.iter().all(|v| v.is_finite())).then_some(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cage_mesh_is_closed_outward_with_box_volume() {
        let d = CageDims::new(1.6, 3.24, 2.6, 2.6, 2.75);
        let cage = Cage::from_dims(&d);
        let m = cage.mesh();
        m.check_closed_oriented("cage").unwrap();
        // Trapezoidal prism: exact volume of a box frustum with linear w and h.
        let (w0, h0, w1, h1, l) = (1.6, 3.24, 2.6, 2.6, 2.75);
        let exact = l * (w0 * h0 + w1 * h1) / 3.0 + l * (w0 * h1 + w1 * h0) / 6.0;
        approx::assert_relative_eq!(m.volume("cage").unwrap(), exact, epsilon = 1e-12);
        assert_eq!(cage.handles[8], [1.375, 0.0, (3.24 + 2.6) / 4.0]);
        assert_eq!(cage.handles[11], [0.0, 0.0, 0.0]);
        assert_eq!(cage.handles[2], [0.0, 0.8, 1.62]);
    }

    #[test]
    fn cage_text_round_trip_and_errors() {
        let cage = Cage::from_dims(&CageDims::new(1.0, 2.0, 3.0, 4.0, 5.0));
        let p = Path::new("c.txt");
        assert_eq!(Cage::parse(p, &cage.to_text()).unwrap(), cage);
        let e = Cage::parse(p, "13\n").unwrap_err().to_string();
        assert!(e.contains("c.txt") && e.contains("14"), "{e}");
        let bad = cage.to_text().replacen("0 ", "x ", 1);
        assert!(Cage::parse(p, &bad).is_err());
        assert!(Cage::parse(p, "14\n0 0 0\n").is_err());
    }
}
