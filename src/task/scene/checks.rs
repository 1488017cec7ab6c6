//! Structure checks of a scene file after reading: the horizon is a multiple of the sub-steps,
//! the morphology bounds are ordered, object names are unique with earlier parents, contact pairs
//! and variables name known objects, and expressions use only task features.

use super::expr::{Expr, Expr3};
use super::locate::Locator;
use super::types::{PointSide, Scene, Surface};
use crate::task::error::TaskError;

/// Checks the structure of `scene`, whose expressions may use only `features`.
pub(super) fn check_structure(
    scene: &Scene,
    at: &Locator<'_>,
    features: &[&str],
) -> Result<(), TaskError> {
    // a zero horizon or zero sub-steps are refused by the value checks, which run first.
    if !scene.horizon.is_multiple_of(scene.sub_steps) {
        return Err(at.at_field(
            "horizon",
            0,
            format!(
                "{} must be a positive multiple of sub_steps {}",
                scene.horizon, scene.sub_steps
            ),
        ));
    }
    let (lo, hi) = scene.morph_bounds;
    if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo < hi) {
        return Err(at.at_field(
            "morph_bounds",
            0,
            format!("({lo}, {hi}) must satisfy 0 < lo < hi"),
        ));
    }
    let check3 = |e: &Expr3| -> Result<(), TaskError> {
        for x in [&e.0, &e.1, &e.2] {
            if let Expr::Linear(l) = x {
                l.check_names(features)
                    .map_err(|r| at.at_text(&format!("{:?}", l.source), r))?;
            }
        }
        Ok(())
    };
    let quoted = |n: &str| format!("{n:?}");
    let mut names: Vec<&str> = Vec::new();
    let known = |n: Option<&str>, names: &[&str]| n.is_none_or(|n| names.contains(&n));
    for o in &scene.objects {
        if names.contains(&o.name.as_str()) {
            return Err(at.at_text(
                &quoted(&o.name),
                format!("object {:?} is defined twice", o.name),
            ));
        }
        if !known(o.parent.as_deref(), &names) {
            return Err(at.at_text(
                &quoted(&o.name),
                format!(
                    "object {:?} has parent {:?}, which is not an earlier object",
                    o.name, o.parent
                ),
            ));
        }
        check3(&o.translation)?;
        check3(&o.cuboid.size)?;
        check3(&o.cuboid.at)?;
        names.push(&o.name);
    }
    for c in &scene.contacts {
        let points = match &c.points {
            PointSide::Finger => None,
            PointSide::Object(n) => Some(n.as_str()),
        };
        let surface = match &c.with {
            Surface::Ground => None,
            Surface::Object(n) => Some(n.as_str()),
        };
        for n in [points, surface] {
            if !known(n, &names) {
                let n = n.unwrap_or_default();
                return Err(at.at_text(
                    &quoted(n),
                    format!("contact pair names unknown object {n:?}"),
                ));
            }
        }
        if surface.is_none() && scene.ground.is_none() {
            return Err(at.at_text("Ground", "a ground contact needs a ground plane".into()));
        }
    }
    for v in &scene.variables {
        if !names.contains(&v.object.as_str()) {
            return Err(at.at_text(
                &quoted(&v.object),
                format!("variable {:?} names unknown object {:?}", v.name, v.object),
            ));
        }
        check3(&v.point)?;
    }
    Ok(())
}
