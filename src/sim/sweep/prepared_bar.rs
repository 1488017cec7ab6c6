//! [`PreparedBar`]: the adjoint of a design's prepared values (`sim::data::Prepared`), the
//! reverse sweep's accumulator over a rollout's stages, and its contraction with the tangents of
//! `Prepared<Dual<K>>` into `dL/dP` (docs/simulator.md §4, "The reverse design sweep").

use nalgebra::{Matrix3, Vector3};

use super::bar::TransformBar;
use crate::sim::data::Prepared;
use crate::sim::scalar::Dual;
use crate::sim::spatial::Transform;

/// The adjoint of every [`Prepared`] field the residual and the variables read, same shapes.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PreparedBar {
    /// Per link: adjoint of `joint_from_body`.
    pub joint_from_body: Vec<TransformBar>,
    /// Per link: adjoint of `group_from_body`.
    pub group_from_body: Vec<TransformBar>,
    /// Per group: adjoint of `group_parent_from_joint_rest`.
    pub group_parent_from_joint_rest: Vec<TransformBar>,
    /// Per group: adjoint of `group_parent_from_group_rest`.
    pub group_parent_from_group_rest: Vec<TransformBar>,
    /// Per group: adjoint of `group_mass`.
    pub group_mass: Vec<f64>,
    /// Per group: adjoint of `group_first_moment`.
    pub group_first_moment: Vec<Vector3<f64>>,
    /// Per group: adjoint of `group_inertia` (every entry, as the residual reads all nine).
    pub group_inertia: Vec<Matrix3<f64>>,
    /// Per link: adjoint of `group_contact_points`.
    pub group_contact_points: Vec<Vec<Vector3<f64>>>,
    /// Per link: adjoint of `contact_scale`.
    pub contact_scale: Vec<f64>,
    /// Per variable: adjoint of `group_variable_points`.
    pub group_variable_points: Vec<Vector3<f64>>,
}

impl PreparedBar {
    /// The zero adjoint shaped like `prep`.
    pub(crate) fn zeros(prep: &Prepared<f64>) -> Self {
        let nl = prep.link_group.len();
        let ng = prep.ngroups();
        Self {
            joint_from_body: vec![TransformBar::zero(); nl],
            group_from_body: vec![TransformBar::zero(); nl],
            group_parent_from_joint_rest: vec![TransformBar::zero(); ng],
            group_parent_from_group_rest: vec![TransformBar::zero(); ng],
            group_mass: vec![0.0; ng],
            group_first_moment: vec![Vector3::zeros(); ng],
            group_inertia: vec![Matrix3::zeros(); ng],
            group_contact_points: prep
                .group_contact_points
                .iter()
                .map(|p| vec![Vector3::zeros(); p.len()])
                .collect(),
            contact_scale: vec![0.0; nl],
            group_variable_points: vec![Vector3::zeros(); prep.group_variable_points.len()],
        }
    }

    /// Computes `Σ_fields adjoint · tangent_k` for each of the `K` design directions of `pk`
    /// (the chain rule through `Prepared::new`, once per rollout).
    pub(crate) fn contract<const K: usize>(&self, pk: &Prepared<Dual<K>>) -> [f64; K] {
        let mut out = [0.0; K];
        let o = &mut out;
        add_transforms(o, &self.joint_from_body, &pk.joint_from_body);
        add_transforms(o, &self.group_from_body, &pk.group_from_body);
        add_transforms(
            o,
            &self.group_parent_from_joint_rest,
            &pk.group_parent_from_joint_rest,
        );
        add_transforms(
            o,
            &self.group_parent_from_group_rest,
            &pk.group_parent_from_group_rest,
        );
        add_all(o, self.group_mass.iter().zip(&pk.group_mass));
        for (b, x) in self.group_first_moment.iter().zip(&pk.group_first_moment) {
            add_all(o, b.iter().zip(x.iter()));
        }
        for (b, x) in self.group_inertia.iter().zip(&pk.group_inertia) {
            add_all(o, b.iter().zip(x.iter()));
        }
        for (bs, xs) in self
            .group_contact_points
            .iter()
            .zip(&pk.group_contact_points)
        {
            for (b, x) in bs.iter().zip(xs) {
                add_all(o, b.iter().zip(x.iter()));
            }
        }
        add_all(o, self.contact_scale.iter().zip(&pk.contact_scale));
        for (b, x) in self
            .group_variable_points
            .iter()
            .zip(&pk.group_variable_points)
        {
            add_all(o, b.iter().zip(x.iter()));
        }
        out
    }
}

/// Adds `Σ bar · x.eps` over the pairs of `items` to `out`.
fn add_all<'a, const K: usize>(
    out: &mut [f64; K],
    items: impl Iterator<Item = (&'a f64, &'a Dual<K>)>,
) {
    for (&bar, x) in items {
        if bar != 0.0 {
            for (o, e) in out.iter_mut().zip(&x.eps) {
                *o += bar * e;
            }
        }
    }
}

/// Adds the contraction of transform adjoints with the transforms' tangents to `out`.
fn add_transforms<const K: usize>(
    out: &mut [f64; K],
    bars: &[TransformBar],
    xs: &[Transform<Dual<K>>],
) {
    for (b, x) in bars.iter().zip(xs) {
        add_all(out, b.rot.iter().zip(x.rot.iter()));
        add_all(out, b.pos.iter().zip(x.pos.iter()));
    }
}
