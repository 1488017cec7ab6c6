//! [`Recorder`]: a Rerun recording stream that knows how to log task2morph episodes and rollouts.

use std::collections::{HashMap, HashSet};
use std::path::Path;
use std::sync::{Arc, Mutex};

use rerun::RecordingStream;

use crate::morph::{FingerGeometry, TriMesh};

use super::convert::{
    box_strips, cage_strips, f32x3, mesh3d, points_f32, rotation_columns, vertex_normals,
};
use super::display_mesh::{DISPLAY_VERTEX_FRACTION, DisplayMesh};
use super::paths::{self, EPISODE_TIMELINE, SIM_TIME_TIMELINE};
use super::session_clock::SessionClock;
use super::{APP_ID, EpisodeEntry, RecordError, RolloutRecord, Sink, layout};
use crate::morph::Pose;

/// Colour of the finger meshes.
const FINGER_RGB: [u8; 3] = [200, 160, 110];
/// Colour of object boxes.
const OBJECT_RGB: [u8; 3] = [90, 140, 220];
/// Maximum number of fingertip trail updates per rollout (each resends the trail so far, so the
/// trail's bytes grow with the square of this).
const MAX_TRAIL_UPDATES: usize = 30;
/// A mesh update is sent only when some display vertex moved by more than this (scene units,
/// cm) since the mesh was last sent.
pub(crate) const MESH_TOLERANCE: f32 = 0.02;
/// Smallest half side of the drawn ground square (cm).
const GROUND_MIN_HALF: f64 = 5.0;
/// The ground square's half side as a multiple of the task's half extent: a little more than the
/// task, so that Rerun's 3D view, which frames the bounds of what it shows, frames the finger and
/// the object rather than a ground grid several times their size (issue 35 §5).
const GROUND_MARGIN: f64 = 1.3;

/// Per mesh path: its decimated display mesh (the triangles are sent once; later updates send
/// only vertex positions and normals while the full mesh's triangles stay the same) and the
/// display positions last sent. Shared by the recorders of one studio session, so that a mesh
/// the session sent is not sent again by each run (docs/studio.md, "Recording a session").
pub(crate) type SentMeshes = Arc<Mutex<HashMap<String, (DisplayMesh, Vec<[f32; 3]>)>>>;

/// A Rerun recording of one design run.
pub struct Recorder {
    /// The underlying stream.
    rec: RecordingStream,
    /// Loss terms whose series name has been logged.
    named_terms: HashSet<String>,
    /// Number of morphology parameters whose series names have been logged.
    named_params: usize,
    /// The meshes sent so far (see [`SentMeshes`]).
    meshes: SentMeshes,
    /// Mesh messages logged (full meshes and vertex updates).
    mesh_messages: usize,
    /// Put before every entity path ("" for a design run; `compare/diffhand` for a compare arm
    /// of a studio session).
    prefix: String,
    /// The studio session's clock, stamped on every log call (a run recorded into a session).
    clock: Option<SessionClock>,
}

impl Recorder {
    /// Opens a recorder on `sink` (save, spawn or connect).
    pub fn open(sink: &Sink) -> Result<Self, RecordError> {
        match sink {
            Sink::Save(path) => Self::save(path),
            Sink::Spawn => Self::spawn(),
            Sink::Connect(addr) => Self::connect(addr),
        }
    }

    /// Saves the recording to an `.rrd` file at `path` (with the default layout embedded).
    pub fn save(path: impl AsRef<Path>) -> Result<Self, RecordError> {
        let rec = rerun::RecordingStreamBuilder::new(APP_ID).save(path.as_ref())?;
        Self::with_layout(rec)
    }

    /// Spawns a Rerun viewer (the `rerun` binary on PATH) and streams to it.
    pub fn spawn() -> Result<Self, RecordError> {
        let rec = rerun::RecordingStreamBuilder::new(APP_ID).spawn()?;
        Self::with_layout(rec)
    }

    /// Streams to a running viewer at `addr`: a full `rerun+http://host:port/proxy` URL, or
    /// `host:port` (default viewer port 9876).
    ///
    /// Rerun's stream connects lazily and would buffer a whole run for a viewer that is not
    /// there, so the address is first probed: no TCP listener within two seconds is an error.
    pub fn connect(addr: &str) -> Result<Self, RecordError> {
        probe_viewer(addr)?;
        let rec = rerun::RecordingStreamBuilder::new(APP_ID).connect_grpc_opts(grpc_url(addr))?;
        Self::with_layout(rec)
    }

    /// Wraps an existing stream and sends it the default layout.
    pub fn with_layout(rec: RecordingStream) -> Result<Self, RecordError> {
        layout::default_blueprint().send(&rec, layout::activation())?;
        Ok(Self::from_stream(rec))
    }

    /// Wraps an existing stream as is (no layout sent).
    pub fn from_stream(rec: RecordingStream) -> Self {
        Self {
            rec,
            named_terms: HashSet::new(),
            named_params: 0,
            meshes: SentMeshes::default(),
            mesh_messages: 0,
            prefix: String::new(),
            clock: None,
        }
    }

    /// A recorder into a studio session's stream: its entities under `prefix` ("" for the
    /// paths of `design --save`), every log stamped on the session's `studio` timeline, the
    /// meshes the session sent already known.
    pub(crate) fn in_session(clock: SessionClock, prefix: &str, meshes: SentMeshes) -> Self {
        let mut r = Self::from_stream(clock.stream().clone());
        r.prefix = prefix.to_string();
        r.clock = Some(clock);
        r.meshes = meshes;
        r
    }

    // `path` under this recorder's prefix.
    fn at(&self, path: &str) -> String {
        if self.prefix.is_empty() {
            path.to_string()
        } else {
            format!("{}/{path}", self.prefix)
        }
    }

    // the session's `studio` time on this thread, now.
    fn stamp(&self) {
        if let Some(clock) = &self.clock {
            clock.stamp();
        }
    }

    /// Mesh messages logged so far (a full display mesh or a vertex update each).
    pub fn mesh_messages(&self) -> usize {
        self.mesh_messages
    }

    /// Logs `mesh` at `path` as its decimated display mesh: with its triangles the first time (or
    /// when its topology changed), then only the moved vertex positions and normals, and nothing
    /// when no display vertex moved by more than 0.02 cm (`MESH_TOLERANCE`).
    pub fn log_mesh(&mut self, path: &str, mesh: &TriMesh) -> Result<(), RecordError> {
        let path = self.at(path);
        let mut sent = self
            .meshes
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let known = sent
            .get_mut(&path)
            .filter(|(d, _)| d.source_triangles == mesh.triangles.len());
        match known {
            Some((display, last)) => {
                let small = display.apply(mesh);
                let positions = points_f32(&small.positions);
                let moved = positions
                    .iter()
                    .zip(last.iter())
                    .any(|(p, q)| (0..3).any(|k| (p[k] - q[k]).abs() > MESH_TOLERANCE));
                if !moved {
                    return Ok(());
                }
                self.rec.log(
                    path.as_str(),
                    &rerun::Mesh3D::update_fields()
                        .with_vertex_positions(positions.clone())
                        .with_vertex_normals(vertex_normals(&small)),
                )?;
                *last = positions;
            }
            None => {
                let display = DisplayMesh::new(mesh, DISPLAY_VERTEX_FRACTION);
                let small = display.apply(mesh);
                self.rec.log(path.as_str(), &mesh3d(&small, FINGER_RGB))?;
                sent.insert(path, (display, points_f32(&small.positions)));
            }
        }
        self.mesh_messages += 1;
        Ok(())
    }

    /// The underlying Rerun stream.
    pub fn stream(&self) -> &RecordingStream {
        &self.rec
    }

    /// Blocks until everything logged so far has reached the sink.
    pub fn flush(&self) -> Result<(), RecordError> {
        self.rec
            .flush_blocking()
            .map_err(|e| RecordError::Flush(e.to_string()))
    }

    /// Logs one episode at `episode`: loss, loss terms and morphology as time series, and the
    /// deformed finger meshes and cages (finger frame).
    pub fn log_episode(&mut self, episode: u64, ep: &EpisodeEntry<'_>) -> Result<(), RecordError> {
        self.stamp();
        let rec = &self.rec;
        rec.disable_timeline(SIM_TIME_TIMELINE);
        rec.set_time_sequence(EPISODE_TIMELINE, episode as i64);
        let loss = self.at(paths::LOSS);
        if self.named_terms.insert(loss.clone()) {
            rec.log_static(
                loss.as_str(),
                &rerun::SeriesLines::new().with_names(["loss"]),
            )?;
        }
        rec.log(loss, &rerun::Scalars::new([ep.loss]))?;
        for (name, value) in ep.terms {
            let path = self.at(&paths::loss_term(name));
            if self.named_terms.insert(path.clone()) {
                rec.log_static(
                    path.as_str(),
                    &rerun::SeriesLines::new().with_names([name.as_str()]),
                )?;
            }
            rec.log(path.as_str(), &rerun::Scalars::new([*value]))?;
        }
        for (k, value) in ep.morph.iter().enumerate() {
            let path = self.at(&paths::morph_param(k));
            if k >= self.named_params {
                rec.log_static(
                    path.as_str(),
                    &rerun::SeriesLines::new().with_names([crate::morph::param_label(k)]),
                )?;
                self.named_params = k + 1;
            }
            rec.log(path.as_str(), &rerun::Scalars::new([*value]))?;
        }
        if let Some(geometry) = ep.geometry {
            self.log_finger_meshes(episode, geometry)?;
            self.log_cages(episode, geometry)?;
        }
        Ok(())
    }

    /// Logs the deformed finger meshes of `geometry` (finger frame) at `episode`, decimated for
    /// display (see [`Recorder::log_mesh`]: the triangles once, then moved vertices only).
    pub fn log_finger_meshes(
        &mut self,
        episode: u64,
        geometry: &FingerGeometry,
    ) -> Result<(), RecordError> {
        self.stamp();
        self.rec.disable_timeline(SIM_TIME_TIMELINE);
        self.rec.set_time_sequence(EPISODE_TIMELINE, episode as i64);
        self.log_finger_meshes_now(geometry)
    }

    /// Logs the deformed finger meshes of `geometry` at the current time (as
    /// [`Recorder::log_finger_meshes`], no timeline set).
    pub(crate) fn log_finger_meshes_now(
        &mut self,
        geometry: &FingerGeometry,
    ) -> Result<(), RecordError> {
        for (i, body) in geometry.bodies.iter().enumerate() {
            let mesh = body.mesh_in_finger_frame();
            let path = paths::finger_mesh(i, body.spec.component);
            self.log_mesh(&path, &mesh)?;
        }
        Ok(())
    }

    /// Logs the deformed cages of `geometry` (wireframes and handles, finger frame) at `episode`.
    pub fn log_cages(
        &mut self,
        episode: u64,
        geometry: &FingerGeometry,
    ) -> Result<(), RecordError> {
        self.stamp();
        self.rec.disable_timeline(SIM_TIME_TIMELINE);
        self.rec.set_time_sequence(EPISODE_TIMELINE, episode as i64);
        self.log_cages_now(geometry)
    }

    /// Logs the deformed cages of `geometry` at the current time (as [`Recorder::log_cages`],
    /// no timeline set).
    pub(crate) fn log_cages_now(&self, geometry: &FingerGeometry) -> Result<(), RecordError> {
        let rec = &self.rec;
        let mut handles = Vec::new();
        for (i, body) in geometry.bodies.iter().enumerate() {
            let cage = body.cage_in_finger_frame();
            rec.log(
                self.at(&paths::cage(i, body.spec.component)),
                &rerun::LineStrips3D::new(cage_strips(&cage))
                    .with_radii([0.03])
                    .with_colors([rerun::Color::from_rgb(120, 120, 120)]),
            )?;
            handles.extend(cage.iter().map(|h| f32x3(*h)));
        }
        rec.log(
            self.at(paths::CAGE_HANDLES),
            &rerun::Points3D::new(handles)
                .with_radii([0.12])
                .with_colors([rerun::Color::from_rgb(230, 80, 60)]),
        )?;
        Ok(())
    }

    /// Logs the best rollout so far at `episode` over the `sim_time` timeline: link and object
    /// poses, contact points with force arrows, the fingertip trail, targets and the ground.
    pub fn log_best_rollout(
        &mut self,
        episode: u64,
        rollout: &RolloutRecord,
    ) -> Result<(), RecordError> {
        rollout.validate()?;
        self.stamp();
        self.rec.set_time_sequence(EPISODE_TIMELINE, episode as i64);
        self.rec.set_duration_secs(SIM_TIME_TIMELINE, 0.0);
        self.log_scene_shapes(rollout)?;
        let rec = &self.rec;
        let n = rollout.num_states();
        let stride = n.div_ceil(MAX_TRAIL_UPDATES).max(1);
        for t in 0..n {
            rec.set_duration_secs(SIM_TIME_TIMELINE, t as f64 * rollout.h);
            for (i, (link, pose)) in rollout.links.iter().zip(&rollout.link_poses[t]).enumerate() {
                rec.log(self.at(&paths::link(i, &link.name)), &transform(pose))?;
            }
            for (i, obj) in rollout.objects.iter().enumerate() {
                rec.log(
                    self.at(&paths::object(i, &obj.name)),
                    &transform(&obj.poses[t]),
                )?;
            }
            if !rollout.contacts.is_empty() {
                let step = rollout.contacts.get(t).map(Vec::as_slice).unwrap_or(&[]);
                let points: Vec<[f32; 3]> = step.iter().map(|c| f32x3(c.point)).collect();
                let vectors: Vec<[f32; 3]> = step
                    .iter()
                    .map(|c| f32x3(c.force.map(|f| f * rollout.force_scale)))
                    .collect();
                rec.log(
                    self.at(paths::CONTACTS),
                    &rerun::Points3D::new(points.clone())
                        .with_radii([0.15])
                        .with_colors([rerun::Color::from_rgb(255, 200, 0)]),
                )?;
                rec.log(
                    self.at(paths::CONTACT_FORCES),
                    &rerun::Arrows3D::from_vectors(vectors)
                        .with_origins(points)
                        .with_colors([rerun::Color::from_rgb(255, 90, 0)]),
                )?;
            }
            if let Some(tip) = rollout.fingertip.get(t) {
                rec.log(
                    self.at(paths::TIP),
                    &rerun::Points3D::new([f32x3(*tip)])
                        .with_radii([0.3])
                        .with_colors([rerun::Color::from_rgb(40, 200, 80)]),
                )?;
                if t % stride == 0 || t + 1 == rollout.fingertip.len() {
                    rec.log(
                        self.at(paths::TIP_TRAIL),
                        &rerun::LineStrips3D::new([points_f32(&rollout.fingertip[..=t])])
                            .with_radii([0.08])
                            .with_colors([rerun::Color::from_rgb(40, 200, 80)]),
                    )?;
                }
            }
        }
        rec.disable_timeline(SIM_TIME_TIMELINE);
        Ok(())
    }

    /// Logs the per-rollout shapes at the current time: link and object visuals, targets, ground.
    fn log_scene_shapes(&mut self, rollout: &RolloutRecord) -> Result<(), RecordError> {
        for (i, link) in rollout.links.iter().enumerate() {
            let base = paths::link(i, &link.name);
            if let Some(mesh) = &link.mesh {
                // as for the finger design: decimated, the triangles with the first rollout
                // only, vertices when the design moved them.
                self.log_mesh(&format!("{base}/mesh"), mesh)?;
            }
            let rec = &self.rec;
            if let (None, Some(size)) = (&link.mesh, link.box_size) {
                rec.log(
                    self.at(&format!("{base}/box")),
                    &rerun::LineStrips3D::new(box_strips(size)).with_radii([0.04]),
                )?;
            }
            if !link.points.is_empty() {
                rec.log(
                    self.at(&format!("{base}/points")),
                    &rerun::Points3D::new(points_f32(&link.points)).with_radii([0.06]),
                )?;
            }
        }
        let rec = &self.rec;
        for (i, obj) in rollout.objects.iter().enumerate() {
            let s = obj.size.map(|x| x as f32);
            rec.log(
                self.at(&format!("{}/box", paths::object(i, &obj.name))),
                &rerun::Boxes3D::from_sizes([s])
                    .with_colors([rerun::Color::from_rgb(
                        OBJECT_RGB[0],
                        OBJECT_RGB[1],
                        OBJECT_RGB[2],
                    )])
                    .with_fill_mode(rerun::FillMode::Solid),
            )?;
        }
        rec.log(
            self.at(paths::TARGETS),
            &rerun::Points3D::new(points_f32(&rollout.targets))
                .with_radii([0.5])
                .with_colors([rerun::Color::from_rgb(220, 30, 200)]),
        )?;
        if let Some((origin, normal)) = rollout.ground {
            rec.log(
                self.at(paths::GROUND),
                &rerun::LineStrips3D::new([ground_square(origin, normal, &task_points(rollout))])
                    .with_colors([rerun::Color::from_rgb(150, 150, 150)]),
            )?;
        }
        Ok(())
    }
}

/// Checks that something listens at the viewer address `addr` (either form of
/// [`Recorder::connect`]): resolves its `host:port` and opens a TCP connection with a two-second
/// timeout.
pub(crate) fn probe_viewer(addr: &str) -> Result<(), RecordError> {
    use std::net::{TcpStream, ToSocketAddrs};
    let url = grpc_url(addr);
    let after_scheme = url.split_once("://").map_or(url.as_str(), |(_, rest)| rest);
    let authority = after_scheme.split('/').next().unwrap_or_default();
    let host_port = if authority
        .rsplit_once(':')
        .is_some_and(|(_, p)| p.parse::<u16>().is_ok())
    {
        authority.to_string()
    } else {
        format!("{authority}:9876")
    };
    let unreachable = |reason: String| RecordError::NoViewer {
        addr: addr.to_string(),
        reason,
    };
    let targets = host_port
        .to_socket_addrs()
        .map_err(|e| unreachable(format!("cannot resolve {host_port}: {e}")))?;
    let mut last = None;
    for target in targets {
        match TcpStream::connect_timeout(&target, std::time::Duration::from_secs(2)) {
            Ok(_) => return Ok(()),
            Err(e) => last = Some(e),
        }
    }
    Err(unreachable(match last {
        Some(e) => e.to_string(),
        None => format!("{host_port} resolves to no address"),
    }))
}

/// Normalises a viewer address to a gRPC proxy URL.
pub(crate) fn grpc_url(addr: &str) -> String {
    if addr.contains("://") {
        addr.to_string()
    } else {
        format!("rerun+http://{addr}/proxy")
    }
}

/// A Rerun transform from a [`Pose`].
fn transform(p: &Pose) -> rerun::Transform3D {
    rerun::Transform3D::from_translation_mat3x3(f32x3(p.translation), rotation_columns(&p.rotation))
}

/// Every link origin and object centre at every state, and the targets: the points the ground
/// square is sized to.
fn task_points(rollout: &RolloutRecord) -> Vec<[f64; 3]> {
    let poses = rollout.link_poses.iter().flatten().map(|p| p.translation);
    let objects = (rollout.objects.iter()).flat_map(|o| o.poses.iter().map(|p| p.translation));
    poses
        .chain(objects)
        .chain(rollout.targets.iter().copied())
        .collect()
}

/// A closed square in the plane through `origin` with `normal`, centred under `points` (their
/// bounding box's centre projected onto the plane) with a half side of [`GROUND_MARGIN`] times
/// their largest half extent in the plane (at least [`GROUND_MIN_HALF`]).
fn ground_square(origin: [f64; 3], normal: [f64; 3], points: &[[f64; 3]]) -> Vec<[f32; 3]> {
    let n = normal;
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(1e-12);
    let n = n.map(|x| x / len);
    let a = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let cross = |u: [f64; 3], v: [f64; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let u = cross(n, a);
    let ul = dot(u, u).sqrt();
    let u = u.map(|x| x / ul);
    let v = cross(n, u);
    // the points' extent along u and v, relative to the origin.
    let rel = |p: &[f64; 3]| [0, 1, 2].map(|k| p[k] - origin[k]);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points
        .iter()
        .map(rel)
        .filter(|d| d.iter().all(|x| x.is_finite()))
    {
        let c = [dot(p, u), dot(p, v)];
        for k in 0..2 {
            lo[k] = lo[k].min(c[k]);
            hi[k] = hi[k].max(c[k]);
        }
    }
    let (mid, half) = if lo[0] <= hi[0] {
        let half = 0.5 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
        ([0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])], half)
    } else {
        ([0.0, 0.0], 0.0)
    };
    let half = (GROUND_MARGIN * half).max(GROUND_MIN_HALF);
    [(-1., -1.), (1., -1.), (1., 1.), (-1., 1.), (-1., -1.)]
        .iter()
        .map(|(s, r)| {
            let (s, r) = (mid[0] + half * s, mid[1] + half * r);
            f32x3([0, 1, 2].map(|k| origin[k] + s * u[k] + r * v[k]))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::ground_square;

    #[test]
    fn the_ground_square_is_sized_to_the_task_not_a_fixed_grid() {
        // a task 20 cm long in x around x = 10, on the plane z = -3.
        let points = [[0.0, -2.0, 1.0], [20.0, 2.0, 4.0], [10.0, 0.0, 0.0]];
        let square = ground_square([0.0, 0.0, -3.0], [0.0, 0.0, 1.0], &points);
        assert_eq!(square.len(), 5);
        assert_eq!(square[0], square[4], "a closed square");
        let xs: Vec<f32> = square.iter().map(|p| p[0]).collect();
        let (lo, hi) = xs
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        assert!(
            (lo - (10.0 - 13.0)).abs() < 1e-4 && (hi - (10.0 + 13.0)).abs() < 1e-4,
            "{xs:?}"
        );
        assert!(
            square.iter().all(|p| (p[2] + 3.0).abs() < 1e-5),
            "on the plane: {square:?}"
        );
        // no points: the smallest square around the origin.
        let empty = ground_square([0.0; 3], [0.0, 0.0, 1.0], &[]);
        assert!(
            empty
                .iter()
                .all(|p| p[0].abs() <= 5.0 + 1e-5 && p[1].abs() <= 5.0 + 1e-5)
        );
    }
}
