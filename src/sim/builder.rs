//! Building models in code.

use std::sync::Arc;

use nalgebra::Vector3;

use super::convex::ConvexHull;
use super::error::{SimError, check_finite};
use super::joint::JointKind;
use super::model::{
    ContactParams, ConvexContact, CuboidContact, Ground, GroundContact, Link, Model, Motor,
    SimOptions, Variable,
};
use super::params::SimParams;

/// The body of a link: inertial data, frame and contact geometry.
#[derive(Clone, Debug)]
pub struct BodySpec {
    /// Mass.
    pub mass: f64,
    /// Principal inertia at the centre of mass.
    pub inertia: [f64; 3],
    /// Body frame (centre of mass, principal axes) translation in the joint frame.
    pub translation: [f64; 3],
    /// Body frame rotation vector in the joint frame.
    pub rotation: [f64; 3],
    /// Contact points in body coordinates.
    pub contact_points: Vec<[f64; 3]>,
    /// Stiffness scale for point-vs-cuboid contacts of these points.
    pub contact_scale: f64,
    /// Optional cuboid shape (full side lengths, centred at the body frame).
    pub cuboid: Option<[f64; 3]>,
}

impl BodySpec {
    /// A point-like body of mass `m` with isotropic inertia `i` at the joint origin.
    pub fn point(mass: f64, inertia: f64) -> Self {
        Self {
            mass,
            inertia: [inertia; 3],
            translation: [0.0; 3],
            rotation: [0.0; 3],
            contact_points: vec![],
            contact_scale: 1.0,
            cuboid: None,
        }
    }

    /// A solid cuboid of side lengths `size` and `density`; its 8 corners are contact points.
    pub fn cuboid(size: [f64; 3], density: f64) -> Self {
        let [a, b, c] = size;
        let m = density * a * b * c;
        let mut corners = Vec::with_capacity(8);
        for sx in [-0.5, 0.5] {
            for sy in [-0.5, 0.5] {
                for sz in [-0.5, 0.5] {
                    corners.push([sx * a, sy * b, sz * c]);
                }
            }
        }
        Self {
            mass: m,
            inertia: [
                m * (b * b + c * c) / 12.0,
                m * (a * a + c * c) / 12.0,
                m * (a * a + b * b) / 12.0,
            ],
            translation: [0.0; 3],
            rotation: [0.0; 3],
            contact_points: corners,
            contact_scale: 1.0,
            cuboid: Some(size),
        }
    }

    /// Sets the body frame translation in the joint frame.
    pub fn at(mut self, translation: [f64; 3]) -> Self {
        self.translation = translation;
        self
    }
}

/// A link to add: its joint (to `parent`, or the world) and its body.
#[derive(Clone, Debug)]
pub struct LinkSpec {
    /// Name.
    pub name: String,
    /// Parent link index (`None` = world).
    pub parent: Option<usize>,
    /// Joint kind.
    pub joint: JointKind,
    /// Joint rest translation in the parent joint frame.
    pub joint_translation: [f64; 3],
    /// Joint rest rotation vector in the parent joint frame.
    pub joint_rotation: [f64; 3],
    /// Joint damping.
    pub damping: f64,
    /// Joint stiffness.
    pub stiffness: f64,
    /// The body.
    pub body: BodySpec,
}

impl LinkSpec {
    /// A link with the given joint at `translation` in its parent, no damping or stiffness.
    pub fn new(
        name: &str,
        parent: Option<usize>,
        joint: JointKind,
        translation: [f64; 3],
        body: BodySpec,
    ) -> Self {
        Self {
            name: name.to_string(),
            parent,
            joint,
            joint_translation: translation,
            joint_rotation: [0.0; 3],
            damping: 0.0,
            stiffness: 0.0,
            body,
        }
    }

    /// Sets the joint damping.
    pub fn damping(mut self, d: f64) -> Self {
        self.damping = d;
        self
    }

    /// Sets the joint rest rotation (rotation vector).
    pub fn rotated(mut self, r: [f64; 3]) -> Self {
        self.joint_rotation = r;
        self
    }
}

/// Builds a [`Model`] step by step; `build` validates it.
#[derive(Clone, Debug, Default)]
pub struct ModelBuilder {
    links: Vec<LinkSpec>,
    motors: Vec<(usize, f64, f64)>,
    ground: Option<([f64; 3], [f64; 3])>,
    ground_contacts: Vec<(usize, ContactParams)>,
    cuboid_contacts: Vec<(usize, usize, ContactParams)>,
    convex_shapes: Vec<(usize, Arc<ConvexHull>)>,
    convex_contacts: Vec<(usize, usize, ContactParams)>,
    variables: Vec<(String, usize, [f64; 3])>,
    options: SimOptions,
}

impl ModelBuilder {
    /// An empty builder with default options.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the options.
    pub fn options(&mut self, options: SimOptions) -> &mut Self {
        self.options = options;
        self
    }

    /// Adds a link and returns its index.
    pub fn add_link(&mut self, spec: LinkSpec) -> usize {
        self.links.push(spec);
        self.links.len() - 1
    }

    /// Adds a force motor on `link` (one input per dof) mapping `u ∈ [-1, 1]` to `[lo, hi]`.
    pub fn add_motor(&mut self, link: usize, lo: f64, hi: f64) -> &mut Self {
        self.motors.push((link, lo, hi));
        self
    }

    /// Sets the ground plane.
    pub fn ground(&mut self, origin: [f64; 3], normal: [f64; 3]) -> &mut Self {
        self.ground = Some((origin, normal));
        self
    }

    /// Adds contact of `link`'s points with the ground.
    pub fn add_ground_contact(&mut self, link: usize, params: ContactParams) -> &mut Self {
        self.ground_contacts.push((link, params));
        self
    }

    /// Adds contact of `point_link`'s points with `box_link`'s cuboid.
    pub fn add_cuboid_contact(
        &mut self,
        point_link: usize,
        box_link: usize,
        params: ContactParams,
    ) -> &mut Self {
        self.cuboid_contacts.push((point_link, box_link, params));
        self
    }

    /// Gives `link`'s body a convex hull shape (body coordinates).
    pub fn set_convex(&mut self, link: usize, hull: Arc<ConvexHull>) -> &mut Self {
        self.convex_shapes.push((link, hull));
        self
    }

    /// Adds contact of `point_link`'s points with `hull_link`'s convex hull.
    pub fn add_convex_contact(
        &mut self,
        point_link: usize,
        hull_link: usize,
        params: ContactParams,
    ) -> &mut Self {
        self.convex_contacts.push((point_link, hull_link, params));
        self
    }

    /// Adds a variable: the world position of `point` fixed in `link`'s joint frame.
    pub fn add_variable(&mut self, name: &str, link: usize, point: [f64; 3]) -> &mut Self {
        self.variables.push((name.to_string(), link, point));
        self
    }

    /// Validates everything and builds the model, stage by stage: the links (parent-first order,
    /// unit axes, damping, stiffness, cuboids), the design they carry, the motors, the ground,
    /// the ground, cuboid and convex contacts, the variables, the options, and last the design's
    /// own values. The first failure is the error.
    pub fn build(&self) -> Result<Model, SimError> {
        let (mut links, ndof) = self.validate_links()?;
        let design = self.design();
        let (motors, nu) = self.validate_motors(&links)?;
        let ground = self.validate_ground()?;
        let ground_contacts = self.validate_ground_contacts(ground.is_some())?;
        let cuboid_contacts = self.validate_cuboid_contacts(&links)?;
        self.attach_convex_shapes(&mut links)?;
        let convex_contacts = self.validate_convex_contacts(&links)?;
        let variables = self.validate_variables()?;
        self.validate_options(ndof)?;
        let model = Model {
            links,
            params: design,
            motors,
            ground,
            ground_contacts,
            cuboid_contacts,
            convex_contacts,
            variables,
            options: self.options,
            ndof,
            nu,
        };
        model.validate_params(&model.params)?;
        Ok(model)
    }

    /// The links in parent-first order, each validated, and the model's dof count.
    fn validate_links(&self) -> Result<(Vec<Link>, usize), SimError> {
        if self.links.is_empty() {
            return bad("the model has no links".into());
        }
        let mut links = Vec::with_capacity(self.links.len());
        let mut ndof = 0;
        for (i, s) in self.links.iter().enumerate() {
            validate_link(i, s)?;
            let nd = s.joint.ndof();
            links.push(Link {
                name: s.name.clone(),
                parent: s.parent,
                joint: s.joint.clone(),
                stiffness: s.stiffness,
                damping: s.damping,
                rest: vec![0.0; nd],
                dof_offset: ndof,
                cuboid: s.body.cuboid,
                convex: None,
            });
            ndof += nd;
        }
        Ok((links, ndof))
    }

    /// The design `S` the links and variables carry (the model's own parameters).
    fn design(&self) -> SimParams<f64> {
        let v3 = |a: &[f64; 3]| Vector3::new(a[0], a[1], a[2]);
        SimParams {
            joint_translation: self
                .links
                .iter()
                .map(|s| v3(&s.joint_translation))
                .collect(),
            joint_rotation: self.links.iter().map(|s| v3(&s.joint_rotation)).collect(),
            body_translation: self.links.iter().map(|s| v3(&s.body.translation)).collect(),
            body_rotation: self.links.iter().map(|s| v3(&s.body.rotation)).collect(),
            mass: self.links.iter().map(|s| s.body.mass).collect(),
            inertia: self.links.iter().map(|s| v3(&s.body.inertia)).collect(),
            contact_points: self
                .links
                .iter()
                .map(|s| s.body.contact_points.iter().map(v3).collect())
                .collect(),
            contact_scale: self.links.iter().map(|s| s.body.contact_scale).collect(),
            variable_points: self.variables.iter().map(|(_, _, p)| v3(p)).collect(),
        }
    }

    /// Refuses a reference to link `l` of a model with fewer links.
    fn check_link(&self, what: &str, l: usize) -> Result<(), SimError> {
        let nl = self.links.len();
        if l < nl {
            Ok(())
        } else {
            Err(SimError::MalformedModel(format!(
                "{what} refers to link {l}, but the model has {nl} links"
            )))
        }
    }

    /// The motors with their input offsets, and the input count `nu`.
    fn validate_motors(&self, links: &[Link]) -> Result<(Vec<Motor>, usize), SimError> {
        let mut motors = Vec::new();
        let mut nu = 0;
        for &(l, lo, hi) in &self.motors {
            self.check_link("a motor", l)?;
            check_finite(&format!("range of the motor on link {l}"), &[lo, hi])?;
            if links[l].ndof() == 0 {
                return bad(format!("a motor is attached to fixed joint {l}"));
            }
            motors.push(Motor {
                link: l,
                lo,
                hi,
                u_offset: nu,
            });
            nu += links[l].ndof();
        }
        Ok((motors, nu))
    }

    /// The ground plane, if set (finite, with a unit normal).
    fn validate_ground(&self) -> Result<Option<Ground>, SimError> {
        let Some((o, n)) = self.ground else {
            return Ok(None);
        };
        check_finite("ground plane", &[o[0], o[1], o[2], n[0], n[1], n[2]])?;
        let n = Vector3::new(n[0], n[1], n[2]);
        if (n.norm() - 1.0).abs() > 1e-9 {
            return bad(format!(
                "the ground normal {:?} is not a unit vector",
                n.as_slice()
            ));
        }
        Ok(Some(Ground {
            origin: Vector3::new(o[0], o[1], o[2]),
            normal: n,
        }))
    }

    /// The ground contacts (a ground plane must be set).
    fn validate_ground_contacts(&self, has_ground: bool) -> Result<Vec<GroundContact>, SimError> {
        let mut ground_contacts = Vec::new();
        for &(l, p) in &self.ground_contacts {
            self.check_link("a ground contact", l)?;
            if !has_ground {
                return bad(format!(
                    "link {l} has a ground contact but no ground plane is set"
                ));
            }
            check_contact(&p, &format!("ground contact of link {l}"))?;
            ground_contacts.push(GroundContact { link: l, params: p });
        }
        Ok(ground_contacts)
    }

    /// The point-against-cuboid contacts (the second link must have a cuboid).
    fn validate_cuboid_contacts(&self, links: &[Link]) -> Result<Vec<CuboidContact>, SimError> {
        let mut cuboid_contacts = Vec::new();
        for &(a, b, p) in &self.cuboid_contacts {
            self.check_link("a cuboid contact", a)?;
            self.check_link("a cuboid contact", b)?;
            if links[b].cuboid.is_none() {
                return bad(format!(
                    "cuboid contact {a} -> {b}: link {b} ({}) has no cuboid shape",
                    links[b].name
                ));
            }
            if a == b {
                return bad(format!("cuboid contact of link {a} with itself"));
            }
            check_contact(&p, &format!("cuboid contact {a} -> {b}"))?;
            cuboid_contacts.push(CuboidContact {
                point_link: a,
                box_link: b,
                params: p,
            });
        }
        Ok(cuboid_contacts)
    }

    /// Gives the links their convex hulls, each checked.
    fn attach_convex_shapes(&self, links: &mut [Link]) -> Result<(), SimError> {
        for (l, hull) in &self.convex_shapes {
            self.check_link("a convex shape", *l)?;
            hull.check()?;
            links[*l].convex = Some(hull.clone());
        }
        Ok(())
    }

    /// The point-against-hull contacts (the second link must have a convex shape).
    fn validate_convex_contacts(&self, links: &[Link]) -> Result<Vec<ConvexContact>, SimError> {
        let mut convex_contacts = Vec::new();
        for &(a, b, p) in &self.convex_contacts {
            self.check_link("a convex contact", a)?;
            self.check_link("a convex contact", b)?;
            if links[b].convex.is_none() {
                return bad(format!(
                    "convex contact {a} -> {b}: link {b} ({}) has no convex shape",
                    links[b].name
                ));
            }
            if a == b {
                return bad(format!("convex contact of link {a} with itself"));
            }
            check_contact(&p, &format!("convex contact {a} -> {b}"))?;
            convex_contacts.push(ConvexContact {
                point_link: a,
                hull_link: b,
                params: p,
            });
        }
        Ok(convex_contacts)
    }

    /// The variables, each on an existing link.
    fn validate_variables(&self) -> Result<Vec<Variable>, SimError> {
        let mut variables = Vec::new();
        for (name, l, _) in &self.variables {
            self.check_link(&format!("variable {name}"), *l)?;
            variables.push(Variable {
                name: name.clone(),
                link: *l,
            });
        }
        Ok(variables)
    }

    /// The options (a positive finite time step, finite gravity) and the dof limit.
    fn validate_options(&self, ndof: usize) -> Result<(), SimError> {
        let o = &self.options;
        check_finite("time step", &[o.h])?;
        if o.h <= 0.0 {
            return bad(format!("the time step {} is not positive", o.h));
        }
        check_finite("gravity", &o.gravity)?;
        if ndof > 16 {
            return Err(SimError::TooManyDofs(ndof));
        }
        Ok(())
    }
}

/// A malformed model.
fn bad<T>(s: String) -> Result<T, SimError> {
    Err(SimError::MalformedModel(s))
}

/// Validates link `i`: its parent is an earlier link, its axes unit vectors, its damping and
/// stiffness non-negative, its cuboid (if any) of positive sizes.
fn validate_link(i: usize, s: &LinkSpec) -> Result<(), SimError> {
    if let Some(p) = s.parent
        && p >= i
    {
        return bad(format!(
            "link {i} ({}) has parent {p}, which is not an earlier link (links must be in parent-first order)",
            s.name
        ));
    }
    for a in s.joint.axes() {
        check_finite(&format!("axis of joint {i} ({})", s.name), &a)?;
        let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        if (n - 1.0).abs() > 1e-9 {
            return bad(format!(
                "joint {i} ({}) has a non-unit axis {a:?} (norm {n})",
                s.name
            ));
        }
    }
    for (what, v) in [("damping", s.damping), ("stiffness", s.stiffness)] {
        check_finite(&format!("{what} of joint {i} ({})", s.name), &[v])?;
        if v < 0.0 {
            return bad(format!("joint {i} ({}) has negative {what} {v}", s.name));
        }
    }
    if let Some(c) = s.body.cuboid {
        check_finite(&format!("cuboid of link {i} ({})", s.name), &c)?;
        if c.iter().any(|&x| x <= 0.0) {
            return bad(format!("link {i} ({}) has a cuboid size {c:?}", s.name));
        }
    }
    Ok(())
}

/// Validates contact parameters: finite and non-negative.
fn check_contact(p: &ContactParams, what: &str) -> Result<(), SimError> {
    check_finite(what, &[p.kn, p.kt, p.mu, p.kd])?;
    if p.kn < 0.0 || p.kt < 0.0 || p.mu < 0.0 || p.kd < 0.0 {
        return Err(SimError::MalformedModel(format!(
            "{what} has a negative parameter: {p:?}"
        )));
    }
    Ok(())
}
