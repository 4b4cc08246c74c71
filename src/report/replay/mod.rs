//! `replay.html`: a self-contained 3D replay of a run.
//!
//! One HTML file that opens from disk (`file://`) offline: it embeds the
//! vendored three.js (`assets/replay/vendor/`, wrapped so that it needs no
//! `import`), the page's own script and the run's data as JSON. WebGL draws
//! the data; nothing is a pre-rendered picture.
//!
//! The data are a [`ReplayScene`] (what does not move: link and surface
//! geometry, the pad) and [`ReplayFrame`]s (what moves, one per display
//! interval). A [`ReplayRecorder`] takes every physics step and keeps one
//! frame per [`DISPLAY_RATE_HZ`] interval; [`write_html`] writes the page.
//! The replay of a run folder after the fact (the run made again) is
//! [`crate::study::replay`]'s.
//!
//! Frames: every pose is `X_W*` in the world frame W (z up, the arm's base
//! at the origin), as `[x, y, z, qx, qy, qz, qw]`: position (m) and a unit
//! quaternion with `qw >= 0`. Positions of link, tool, reference and
//! surface poses are rounded to [`POSE_RESOLUTION_M`], pad points to
//! [`POINT_RESOLUTION_M`], forces to [`FORCE_RESOLUTION_N`].

mod page;

use std::path::Path;

use nalgebra::{Rotation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

use crate::builtins::ARM_URDF;
use crate::math::{Pose, Vec3, rpy_to_rot};
use crate::params::ParamError;
use crate::physics::pad::{PAD_LENGTH_M, PAD_WIDTH_M};
use crate::physics::{N_PAD_POINTS, Surface, pad_points_tool};
use crate::shape::{NoMesh, Shape};
use crate::sim::{Recorder, StepView};

use crate::scenario::Scenario;

pub use page::{check_page_replaceable, html, read_html_data, write_html};

/// Frames kept per simulated second (Hz). 100 Hz is above a screen's 60 Hz
/// at 1x; at 0.1x the page interpolates between frames. The nominal run
/// (0.8 s) keeps 81 frames.
pub const DISPLAY_RATE_HZ: f64 = 100.0;

/// Most frames a replay keeps, whatever the run's duration: 30 s at
/// [`DISPLAY_RATE_HZ`] (7.4 MB of page for the shipped arm, measured); a longer
/// run is recorded at a lower rate ([`budgeted_rate_hz`]), so a replay's
/// memory and page size stay flat for any duration.
pub const MAX_REPLAY_FRAMES: usize = 3001;

/// Resolution (m) of the link, tool, reference and surface positions: fine
/// enough that the embedded poses equal the forward kinematics of the
/// trace's joint angles to 1e-9 m (the round-trip test).
pub const POSE_RESOLUTION_M: f64 = 1e-10;

/// Resolution of the pose quaternions' components (dimensionless): a
/// rotation error below ~2e-10 rad.
pub const QUATERNION_RESOLUTION: f64 = 1e-10;

/// Resolution (m) of the pad points' world positions (display only).
pub const POINT_RESOLUTION_M: f64 = 1e-6;

/// Resolution (N, N m) of the pad-point forces and the wrench.
pub const FORCE_RESOLUTION_N: f64 = 1e-4;

/// Resolution (s) of the frame times.
pub const TIME_RESOLUTION_S: f64 = 1e-6;

/// Display extent (m) of a plane surface, side by side (along its local x
/// and y): an infinite half-space is drawn as this square around its
/// surface point.
pub const PLANE_DISPLAY_SIZE_M: f64 = 0.6;

/// Name of the data format, written as [`ReplayData::format`].
pub const REPLAY_FORMAT: &str = "dynimp-replay/1";

/// The page's file name in a run folder.
pub const REPLAY_FILE: &str = "replay.html";

/// The id of the `<script type="application/json">` that holds the data.
pub const DATA_ELEMENT_ID: &str = "replay-data";

/// Why a replay could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The URDF's visual geometry could not be read.
    #[error("replay: cannot read the link geometry of {path}: {message}")]
    Urdf {
        /// The URDF file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// A surface could not be built.
    #[error("replay: {0}")]
    Param(#[from] ParamError),
    /// The vendored library is not in the expected form.
    #[error("replay: the vendored three.js cannot be embedded: {0}")]
    Vendor(&'static str),
    /// The page could not be written.
    #[error("replay: {0}")]
    Io(#[from] std::io::Error),
    /// The page holds no replay data, or data that do not parse.
    #[error("replay: no replay data in the page: {0}")]
    Data(String),
    /// The page's path holds something that no replay wrote.
    #[error(
        "replay: --out {0}: exists and is not a replay page dynimp wrote; refusing to replace it"
    )]
    NotOurs(String),
}
/// A mesh as the page draws it: flat arrays (the physics' own triangles).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplayMesh {
    /// Vertices, flat `[x0, y0, z0, x1, ...]` (m, the shape's frame).
    pub vertices_m: Vec<f64>,
    /// Triangles, flat vertex indices `[a0, b0, c0, a1, ...]`, counter-clockwise seen from outside.
    pub triangles: Vec<u32>,
}

/// A shape as the page draws it, in its own frame: [`Shape`]'s sizes (half
/// sizes, cylinders and capsules along local z; a plane, the half-space
/// below local z = 0, is drawn as a [`ReplayScene::plane_display_size_m`]
/// square centred on the origin).
pub type ReplayShape = Shape<ReplayMesh>;

/// One visual of the arm: a URDF `<visual>` attached to a moving body or to the base.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplayLink {
    /// URDF link name.
    pub name: String,
    /// Index of the moving body it rides on (into [`ReplayFrame::links`];
    /// joint i's child body), or `None` for the fixed base (world frame).
    pub body: Option<usize>,
    /// The geometry.
    pub shape: Shape<NoMesh>,
    /// The shape's frame in the body frame (or world for the base),
    /// `[x, y, z, qx, qy, qz, qw]` (m, unit quaternion).
    pub pose_in_body: [f64; 7],
}

/// One surface the pad can touch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplaySurface {
    /// A name for the layer list (`wall`, ...).
    pub name: String,
    /// The geometry, in the surface's frame (posed per frame in
    /// [`ReplayFrame::surfaces`]); `None` for a surface without a
    /// [`Shape`] ([`crate::physics::Surface::shape`]), which is not drawn.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<ReplayShape>,
}

/// The eraser pad.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplayPad {
    /// Side along tool x (m).
    pub width_m: f64,
    /// Side along tool z (m).
    pub length_m: f64,
    /// The contact points in the tool frame (m), indexed as
    /// [`crate::physics::pad_points_tool`].
    pub points_tool_m: Vec<[f64; 3]>,
}

/// What does not move during a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplayScene {
    /// The scenario's name.
    pub scenario: String,
    /// The scenario's description.
    pub description: String,
    /// Run duration (s).
    pub duration_s: f64,
    /// Physics step (s).
    pub physics_dt_s: f64,
    /// Frames per simulated second (Hz), [`DISPLAY_RATE_HZ`].
    pub display_rate_hz: f64,
    /// Side (m) of the square a plane is drawn as, [`PLANE_DISPLAY_SIZE_M`].
    pub plane_display_size_m: f64,
    /// Force reference `[Fx, Fy, Fz]` (N, tool axes) once ramped in.
    pub force_ref_n: [f64; 3],
    /// Names of the moving bodies, in the order of [`ReplayFrame::links`].
    pub bodies: Vec<String>,
    /// The arm's visuals.
    pub links: Vec<ReplayLink>,
    /// The surfaces, in the order of [`ReplayFrame::surfaces`].
    pub surfaces: Vec<ReplaySurface>,
    /// The pad.
    pub pad: ReplayPad,
    /// Why the run stopped before its end, for a run that failed (its
    /// frames end at the failure); absent for a run that completed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
}

/// The state at one instant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplayFrame {
    /// Time (s).
    pub t: f64,
    /// `X_WBi`: each moving body's frame in world, `[x, y, z, qx, qy, qz, qw]` (m).
    pub links: Vec<[f64; 7]>,
    /// `X_WT`: the tool frame (centre of the pad's face) in world.
    pub tool: [f64; 7],
    /// The reference frame (the target tool pose) in world.
    pub reference: [f64; 7],
    /// Each surface's frame in world, in the order of [`ReplayScene::surfaces`].
    pub surfaces: Vec<[f64; 7]>,
    /// The pad points' world positions (m), indexed as [`ReplayPad::points_tool_m`].
    pub pad_points_m: Vec<[f64; 3]>,
    /// Each pad point's normal force magnitude (N); 0 when out of contact.
    pub pad_forces_n: Vec<f64>,
    /// The wrench the pad exerts on the surfaces `[Fx, Fy, Fz, Mx, My, Mz]`
    /// (N, N m; tool axes, moment about the tool origin): the trace's columns.
    pub wrench: [f64; 6],
    /// Pad points in contact (of 35).
    pub n_contact: usize,
}

/// Everything the page embeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplayData {
    /// [`REPLAY_FORMAT`].
    pub format: String,
    /// The scene.
    pub scene: ReplayScene,
    /// The frames, in time order.
    pub frames: Vec<ReplayFrame>,
}

fn round_to(v: f64, resolution: f64) -> f64 {
    let r = (v / resolution).round() * resolution;
    // Avoid "-0" in the JSON.
    if r == 0.0 { 0.0 } else { r }
}

/// A pose as `[x, y, z, qx, qy, qz, qw]`, rounded to [`POSE_RESOLUTION_M`]
/// and [`QUATERNION_RESOLUTION`], `qw >= 0`.
pub fn pose7(x: &Pose) -> [f64; 7] {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(x.rotation));
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    let p = x.translation;
    let (rp, rq) = (POSE_RESOLUTION_M, QUATERNION_RESOLUTION);
    [
        round_to(p.x, rp),
        round_to(p.y, rp),
        round_to(p.z, rp),
        round_to(s * q.i, rq),
        round_to(s * q.j, rq),
        round_to(s * q.k, rq),
        round_to(s * q.w, rq),
    ]
}

/// The pose of a `[x, y, z, qx, qy, qz, qw]` array (the quaternion is normalised).
pub fn pose_from7(a: &[f64; 7]) -> Pose {
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(a[6], a[3], a[4], a[5]));
    Pose::new(
        q.to_rotation_matrix().into_inner(),
        Vec3::new(a[0], a[1], a[2]),
    )
}

fn urdf_pose(p: &urdf_rs::Pose) -> Pose {
    Pose::new(rpy_to_rot(&Vec3::from(p.rpy.0)), Vec3::from(p.xyz.0))
}

/// The arm's visuals from the URDF at `urdf_path`: each link's `<visual>`s,
/// attached to the moving body (`body_links[i]` is body i's URDF link) or the
/// root that the link hangs from through fixed joints. Mesh visuals are
/// skipped (their files are not read).
pub fn links_from_urdf(
    urdf_label: &str,
    urdf_text: &str,
    body_links: &[String],
) -> Result<Vec<ReplayLink>, ReplayError> {
    let err = |message: String| ReplayError::Urdf {
        path: urdf_label.to_string(),
        message,
    };
    let robot = crate::model::parse_urdf(urdf_text).map_err(|e| err(e.to_string()))?;
    // (body, X_body_link) of a link, following fixed joints up to a moving body or the root.
    let attach = |name: &str| -> Result<(Option<usize>, Pose), ReplayError> {
        let mut x = Pose::identity();
        let mut link = name.to_string();
        for _ in 0..=robot.joints.len() {
            if let Some(i) = body_links.iter().position(|b| *b == link) {
                return Ok((Some(i), x));
            }
            match robot.joints.iter().find(|j| j.child.link == link) {
                None => return Ok((None, x)),
                Some(j) if j.joint_type == urdf_rs::JointType::Fixed => {
                    x = urdf_pose(&j.origin).compose(&x);
                    link = j.parent.link.clone();
                }
                Some(j) => {
                    return Err(err(format!(
                        "link '{link}' hangs from moving joint '{}', which is not one of the model's bodies",
                        j.name
                    )));
                }
            }
        }
        Err(err(format!("the joints above link '{name}' form a loop")))
    };
    let mut links = Vec::new();
    for link in &robot.links {
        for visual in &link.visual {
            let Some(shape) = crate::model::urdf_shape(&visual.geometry) else {
                continue;
            };
            let (body, x_body_link) = attach(&link.name)?;
            links.push(ReplayLink {
                name: link.name.clone(),
                body,
                shape,
                pose_in_body: pose7(&x_body_link.compose(&urdf_pose(&visual.origin))),
            });
        }
    }
    Ok(links)
}

/// The shape a viewer draws for a surface, in the surface's frame S (which
/// [`Surface::pose`] places): the physics' own solid ([`Surface::shape`]),
/// its mesh as flat arrays; `None` for a surface without one.
pub fn surface_shape(surface: &dyn Surface) -> Option<ReplayShape> {
    let shape = surface.shape()?;
    let drawn = shape.map_mesh::<_, NoMesh>(|data| {
        Ok(ReplayMesh {
            vertices_m: data.vertices.iter().flat_map(|v| [v.x, v.y, v.z]).collect(),
            triangles: data.triangles.into_iter().flatten().collect(),
        })
    });
    match drawn {
        Ok(s) => Some(s),
        Err(never) => match never {},
    }
}

/// The frame rate (Hz) a run of `duration_s` (s) is recorded at:
/// `display_rate_hz`, lowered for a run longer than [`MAX_REPLAY_FRAMES`]
/// frames at that rate so that it keeps at most [`MAX_REPLAY_FRAMES`]
/// evenly spaced frames (the rule is fixed up front, like the trace's
/// in-memory copy).
pub fn budgeted_rate_hz(display_rate_hz: f64, duration_s: f64) -> f64 {
    let budget = (MAX_REPLAY_FRAMES - 1) as f64 / duration_s;
    if duration_s > 0.0 && budget < display_rate_hz {
        budget
    } else {
        display_rate_hz
    }
}

/// Keeps one [`ReplayFrame`] per display interval of a run: a [`Recorder`]
/// of the simulation loop. It keeps the first step at or after each
/// multiple of `1 / display_rate_hz` ([`budgeted_rate_hz`]).
pub struct ReplayRecorder {
    scene: ReplayScene,
    interval_s: f64,
    next: u64,
    frames: Vec<ReplayFrame>,
}

impl ReplayRecorder {
    /// A recorder for a run of `scenario` at `display_rate_hz` (Hz, > 0).
    pub fn new(scenario: &Scenario, display_rate_hz: f64) -> Result<Self, ReplayError> {
        let (label, text) = match &scenario.urdf().map(str::to_string) {
            Some(path) => (
                path.clone(),
                std::fs::read_to_string(path).map_err(|e| ReplayError::Urdf {
                    path: path.clone(),
                    message: e.to_string(),
                })?,
            ),
            None => ("(built-in arm)".to_string(), ARM_URDF.to_string()),
        };
        let body_links: Vec<String> = scenario
            .arm
            .joints
            .iter()
            .map(|j| j.child_link.clone())
            .collect();
        let links = links_from_urdf(&label, &text, &body_links)?;
        let surfaces = scenario
            .built_surfaces
            .iter()
            .map(|s| ReplaySurface {
                name: s.surface().name().to_string(),
                shape: surface_shape(s.surface()),
            })
            .collect();
        let display_rate_hz = budgeted_rate_hz(display_rate_hz, scenario.task().duration_s);
        let points_tool = pad_points_tool();
        let scene = ReplayScene {
            scenario: scenario.name.clone(),
            description: scenario.description().to_string(),
            duration_s: scenario.task().duration_s,
            physics_dt_s: scenario.dt(),
            display_rate_hz,
            plane_display_size_m: PLANE_DISPLAY_SIZE_M,
            force_ref_n: scenario.task().force_n,
            bodies: body_links,
            links,
            surfaces,
            pad: ReplayPad {
                width_m: PAD_WIDTH_M,
                length_m: PAD_LENGTH_M,
                points_tool_m: points_tool.iter().map(|p| [p.x, p.y, p.z]).collect(),
            },
            failure: None,
        };
        Ok(Self {
            scene,
            interval_s: 1.0 / display_rate_hz,
            next: 0,
            frames: Vec::new(),
        })
    }

    /// Whether a step at time `t` (s) would be kept.
    pub fn wants(&self, t: f64) -> bool {
        // 1e-9 s: steps at k * dt land on the display grid up to rounding.
        t + 1e-9 >= self.next as f64 * self.interval_s
    }

    /// The scene.
    pub fn scene(&self) -> &ReplayScene {
        &self.scene
    }

    /// The frames kept so far.
    pub fn frames(&self) -> &[ReplayFrame] {
        &self.frames
    }

    /// The scene and the frames.
    pub fn finish(self) -> (ReplayScene, Vec<ReplayFrame>) {
        (self.scene, self.frames)
    }
}

impl Recorder for ReplayRecorder {
    fn write_output(&mut self, dir: &Path) -> std::io::Result<()> {
        write_html(&dir.join(REPLAY_FILE), &self.scene, &self.frames)
    }

    fn write_failed_output(&mut self, dir: &Path, failure: &str) -> std::io::Result<()> {
        self.scene.failure = Some(failure.to_string());
        self.write_output(dir)
    }

    fn record(&mut self, view: &StepView) {
        let t = view.t;
        if !self.wants(t) {
            return;
        }
        while self.wants(t) {
            self.next += 1;
        }
        let world = view.world;
        let (poses, contact) = (world.poses(), world.contact());
        let tool = poses.tool;
        let surface_poses: Vec<[f64; 7]> =
            world.surfaces().iter().map(|s| pose7(&s.pose(t))).collect();
        let mut pad_points_m = Vec::with_capacity(N_PAD_POINTS);
        let mut pad_forces_n = Vec::with_capacity(N_PAD_POINTS);
        for (k, p_tool) in world.pad().points_tool.iter().enumerate() {
            let p = tool.transform_point(p_tool);
            pad_points_m.push([
                round_to(p.x, POINT_RESOLUTION_M),
                round_to(p.y, POINT_RESOLUTION_M),
                round_to(p.z, POINT_RESOLUTION_M),
            ]);
            // The normal part of the point's force: along each surface's
            // normal there (friction is tangential to it).
            let f = contact.point_forces_w[k];
            let normal: f64 = world
                .surfaces()
                .iter()
                .filter_map(|s| s.query(&p, t))
                .map(|c| f.dot(&c.normal_w).max(0.0))
                .sum();
            pad_forces_n.push(round_to(normal, FORCE_RESOLUTION_N));
        }
        let w = contact.wrench_tool;
        let r = FORCE_RESOLUTION_N;
        self.frames.push(ReplayFrame {
            t: round_to(t, TIME_RESOLUTION_S),
            links: poses.bodies.iter().map(pose7).collect(),
            tool: pose7(&tool),
            reference: pose7(&view.target.pose),
            surfaces: surface_poses,
            pad_points_m,
            pad_forces_n,
            wrench: [
                round_to(w.force.x, r),
                round_to(w.force.y, r),
                round_to(w.force.z, r),
                round_to(w.moment.x, r),
                round_to(w.moment.y, r),
                round_to(w.moment.z, r),
            ],
            n_contact: contact.n_contact,
        });
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    /// The replay's shape of surface `k` of the built-in `name`.
    fn shape_of(name: &str, k: usize) -> Option<ReplayShape> {
        let s = crate::scenario::load_builtin(name).unwrap();
        surface_shape(s.built_surfaces[k].surface())
    }

    #[test]
    fn every_surface_is_drawn_as_the_solid_its_file_gives() {
        // The numbers are the scenario files' own (scenarios/surfaces/): the
        // page draws a cylinder 2 half_height_m long, a box 2 half_extents_m.
        assert_eq!(
            shape_of("surfaces/sphere", 0),
            Some(Shape::Sphere { radius_m: 0.3 })
        );
        assert_eq!(
            shape_of("surfaces/cylinder_concave", 0),
            Some(Shape::Cylinder {
                radius_m: 0.5,
                half_height_m: 0.7
            })
        );
        let obstacle = crate::scenario::load_builtin("surfaces/obstacle_in_the_way").unwrap();
        let boxes: Vec<ReplayShape> = obstacle
            .built_surfaces
            .iter()
            .filter_map(|s| surface_shape(s.surface()))
            .filter(|s| matches!(s, Shape::Box { .. }))
            .collect();
        assert_eq!(
            boxes,
            [Shape::Box {
                half_extents_m: [0.03, 0.05, 0.05]
            }]
        );
        let mesh = crate::scenario::load_builtin("surfaces/mesh_panel").unwrap();
        let Some(Shape::Mesh(drawn)) = shape_of("surfaces/mesh_panel", 0) else {
            panic!("the mesh panel is not drawn as a mesh");
        };
        let Some(Shape::Mesh(queried)) = mesh.built_surfaces[0].surface().shape() else {
            panic!("the mesh panel is not a mesh surface");
        };
        assert_eq!(drawn.triangles.len(), 3 * queried.triangles.len());
        assert_eq!(drawn.vertices_m.len(), 3 * queried.vertices.len());
        assert!(
            drawn
                .triangles
                .iter()
                .all(|&i| (i as usize) < drawn.vertices_m.len() / 3)
        );
        assert_eq!(shape_of("wipe_dynamic", 0), Some(Shape::Plane {}));
    }

    #[test]
    fn a_link_is_drawn_with_half_its_urdf_lengths() {
        // A URDF cylinder of length 0.3 and a box of size 0.1 0.2 0.4 (m).
        let urdf = r#"<robot name="r"><link name="base">
            <visual><geometry><cylinder radius="0.05" length="0.3"/></geometry></visual>
            <visual><geometry><box size="0.1 0.2 0.4"/></geometry></visual>
            </link></robot>"#;
        let links = links_from_urdf("test", urdf, &[]).unwrap();
        let shapes: Vec<Shape<NoMesh>> = links.iter().map(|l| l.shape).collect();
        assert_eq!(
            shapes,
            [
                Shape::Cylinder {
                    radius_m: 0.05,
                    half_height_m: 0.15
                },
                Shape::Box {
                    half_extents_m: [0.05, 0.1, 0.2]
                }
            ]
        );
    }

    /// Frames a recorder keeps over a run of `duration_s` at `dt` (s).
    fn kept_frames(duration_s: f64, dt: f64) -> usize {
        let rate = budgeted_rate_hz(DISPLAY_RATE_HZ, duration_s);
        let interval = 1.0 / rate;
        let (mut next, mut kept) = (0u64, 0);
        let steps = (duration_s / dt).round() as u64;
        for k in 0..=steps {
            let t = k as f64 * dt;
            // The recorder's own rule ([`ReplayRecorder::wants`]).
            if t + 1e-9 >= next as f64 * interval {
                kept += 1;
                while t + 1e-9 >= next as f64 * interval {
                    next += 1;
                }
            }
        }
        kept
    }

    #[test]
    fn a_replay_keeps_at_most_its_frame_budget_for_any_duration() {
        // The nominal run keeps every 10 ms frame.
        assert_eq!(kept_frames(0.8, 1e-4), 81);
        assert_eq!(budgeted_rate_hz(DISPLAY_RATE_HZ, 30.0), DISPLAY_RATE_HZ);
        for duration in [30.0, 31.0, 90.0, 600.0, 3600.0] {
            let n = kept_frames(duration, 1e-3);
            assert!(n <= MAX_REPLAY_FRAMES, "{duration} s: {n} frames");
            assert!(n + 2 >= MAX_REPLAY_FRAMES, "{duration} s: only {n} frames");
        }
    }

    #[test]
    fn poses_round_trip_through_seven_numbers() {
        let x = Pose::new(
            crate::math::exp_so3(&Vec3::new(0.3, -1.2, 2.9)),
            Vec3::new(0.1, -0.2, 0.3),
        );
        let y = pose_from7(&pose7(&x));
        assert!((x.translation - y.translation).norm() < 1e-9);
        assert!((x.rotation - y.rotation).norm() < 1e-9);
    }
}
