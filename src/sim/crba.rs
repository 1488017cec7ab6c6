//! The joint-space mass matrix by the composite-rigid-body algorithm over groups (Featherstone,
//! RBDA §6.2, Table 6.2), in the first-moment form of spatial inertia `(m, h, I_O)` that
//! [`Prepared`] keeps per group.

use nalgebra::{Matrix3, Vector3};

use super::data::{Prepared, Workspace};
use super::kinematics::kinematics;
use super::model::Model;
use super::spatial::{Force, Motion, Transform, add3, cross, mm, mv, scale3, skew, sub3};

/// A spatial inertia about a frame origin: mass, first moment `h = m c` and rotational inertia
/// `I_O` about the origin (RBDA eq. 2.62).
#[derive(Clone, Copy, Debug)]
struct SpatialInertia {
    m: f64,
    h: Vector3<f64>,
    i_o: Matrix3<f64>,
}

impl SpatialInertia {
    /// Computes the inertia expressed in the parent frame of `x = parent_from_child`:
    /// `h' = R h + m p`, `I' = R I Rᵀ - [c]×[p]× - [p]×[c]× - m [p]×²` with `c = R h`
    /// (from `I_O = -Σ m_k [x_k]×²` and `x' = R x + p`).
    fn in_parent(&self, x: &Transform<f64>) -> Self {
        let c = mv(&x.rot, &self.h);
        let (pc, cc) = (skew(&x.pos), skew(&c));
        let rir = mm(&mm(&x.rot, &self.i_o), &x.rot.transpose());
        Self {
            m: self.m,
            h: add3(&c, &scale3(&x.pos, self.m)),
            i_o: rir - cc * pc - pc * cc - pc * pc * self.m,
        }
    }

    /// Computes `I S = (I_O w + h × v, m v - h × w)` for the motion `S = (w, v)`.
    fn times(&self, s: &Motion<f64>) -> Force<f64> {
        Force {
            n: add3(&mv(&self.i_o, &s.w), &cross(&self.h, &s.v)),
            f: sub3(&scale3(&s.v, self.m), &cross(&self.h, &s.w)),
        }
    }

    /// Computes `self + other` (both in the same frame).
    fn add(&self, other: &Self) -> Self {
        Self {
            m: self.m + other.m,
            h: self.h + other.h,
            i_o: self.i_o + other.i_o,
        }
    }
}

/// Computes the mass matrix `M(q)` (row-major `n × n`) by CRBA over groups: composite inertias
/// `I^c_g = I_g + Σ_children X^* I^c_child X` leaf to root, then for each dof column
/// `F = I^c_g S_g`, `M_ij = S_iᵀ F` along the path from `g` to the root, with `F` carried to
/// each parent group (RBDA Table 6.2).
pub(super) fn mass_matrix(
    model: &Model,
    prep: &Prepared<f64>,
    q: &[f64],
    ws: &mut Workspace<f64>,
) -> Vec<f64> {
    let n = model.ndof;
    kinematics(model, prep, q, &vec![0.0; n], ws);
    let ng = prep.ngroups();
    let mut composite: Vec<SpatialInertia> = (0..ng)
        .map(|g| SpatialInertia {
            m: prep.group_mass[g],
            h: prep.group_first_moment[g],
            i_o: prep.group_inertia[g],
        })
        .collect();
    // Children come after their parents, so a reverse sweep completes each child first.
    for g in (0..ng).rev() {
        if let Some(p) = prep.group_parent[g] {
            let moved = composite[g].in_parent(&ws.parent_from_group[g]);
            composite[p] = composite[p].add(&moved);
        }
    }
    let mut m = vec![0.0; n * n];
    for g in 0..ng {
        let link = &model.links[prep.group_root[g]];
        let o = link.dof_offset;
        for k in 0..link.ndof() {
            let col = o + k;
            let mut f = composite[g].times(&ws.subspace[g][k]);
            // The group's own block, filled symmetrically from its lower triangle.
            for k2 in 0..=k {
                let v = ws.subspace[g][k2].dot_force(&f);
                m[(o + k2) * n + col] = v;
                m[col * n + o + k2] = v;
            }
            let mut j = g;
            while let Some(p) = prep.group_parent[j] {
                f = f.to_parent(&ws.parent_from_group[j]);
                j = p;
                let lj = &model.links[prep.group_root[j]];
                for k2 in 0..lj.ndof() {
                    let row = lj.dof_offset + k2;
                    let v = ws.subspace[j][k2].dot_force(&f);
                    m[row * n + col] = v;
                    m[col * n + row] = v;
                }
            }
        }
    }
    m
}
