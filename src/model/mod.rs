//! `RobotModel`: the immutable description of a serial arm, read from URDF.
//!
//! The model is a chain of `N` revolute joints from the root link to the
//! frame named `tool`. Fixed joints are merged into their parent: their
//! transforms fold into the next joint's origin (or the tool pose) and their
//! links' inertias are lumped into the moving body they hang from. Every
//! algorithm (kinematics, dynamics, the Rapier arm) reads this one value, so a
//! misread URDF shows up everywhere at once and is caught by the hand-derived
//! fixture test in `tests/it/urdf_fixture_matches_hand_derivation.rs`.
//!
//! urdf-rs fills silent defaults (a revolute joint without `<limit>` parses as
//! [0, 0], a link without `<inertial>` gets mass 0) and accepts `nan`; the
//! loader rejects all of those with an error naming the joint or link.

mod collision;
pub mod xml_depth;

pub use collision::{LinkCollision, urdf_shape};

use std::collections::HashMap;
use std::path::Path;

use crate::math::{Mat3, Pose, Vec3, rpy_to_rot, skew};

/// Name of the frame (URDF link) where the tool point and the F/T sensor sit.
pub const TOOL_FRAME: &str = "tool";

/// Velocity scale (rad/s) of the smooth sign used for dry joint friction:
/// `sgn(v) ~ tanh(v / FRICTION_SIGN_VELOCITY_RAD_S)`. Small enough that the
/// dry torque is within 1 % of N above 0.03 rad/s, large enough that the
/// friction slope `N / scale` stays explicit-stable at dt = 1e-4 s.
pub const FRICTION_SIGN_VELOCITY_RAD_S: f64 = 1e-2;

/// A vector with one entry per joint (rad, rad/s, rad/s^2 or N m, as named).
pub type JointVec<const N: usize> = nalgebra::SVector<f64, N>;
/// A matrix with one row and column per joint (the mass matrix: kg m^2).
pub type JointMat<const N: usize> = nalgebra::SMatrix<f64, N, N>;

/// Mass properties of one moving body (its link plus the fixed links merged
/// into it), in the body's own frame (the child frame of its joint).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyInertia {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vec3,
    /// Rotational inertia about the centre of mass, body axes (kg m^2).
    pub inertia_com: Mat3,
}

impl BodyInertia {
    /// A body with nothing in it.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            com: Vec3::zeros(),
            inertia_com: Mat3::zeros(),
        }
    }

    /// Lumps `other`, given in a frame placed at `x_self_other`, into `self`.
    fn add(&self, other: &BodyInertia, x_self_other: &Pose) -> BodyInertia {
        if other.mass == 0.0 {
            return *self;
        }
        let c2 = x_self_other.transform_point(&other.com);
        let i2 = x_self_other.rotation * other.inertia_com * x_self_other.rotation.transpose();
        let m = self.mass + other.mass;
        let c = (self.com * self.mass + c2 * other.mass) / m;
        // Parallel-axis theorem: I_c = I_ci + m_i (|d|^2 I - d d^T) = I_ci - m_i [d]x^2.
        let shift = |mass: f64, d: Vec3| -(skew(&d) * skew(&d)) * mass;
        let inertia =
            self.inertia_com + shift(self.mass, self.com - c) + i2 + shift(other.mass, c2 - c);
        BodyInertia {
            mass: m,
            com: c,
            inertia_com: inertia,
        }
    }
}

/// One revolute joint and the body it moves.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// URDF name of the child link (the moving body's main link).
    pub child_link: String,
    /// `X_PJ`: the joint frame at q = 0 in the previous body's frame (or the
    /// root link's frame for the first joint), fixed joints folded in.
    pub origin: Pose,
    /// Unit rotation axis in the joint frame.
    pub axis: Vec3,
    /// Lower position limit (rad).
    pub lower: f64,
    /// Upper position limit (rad).
    pub upper: f64,
    /// Velocity limit (rad/s).
    pub velocity_limit: f64,
    /// Effort limit (N m): commanded torques are clipped to +-this.
    pub effort_limit: f64,
    /// Viscous friction D (N m s/rad), URDF `<dynamics damping>`.
    pub damping: f64,
    /// Dry (Coulomb) friction N (N m), URDF `<dynamics friction>`.
    pub friction: f64,
    /// The moving body's mass properties in the joint's child frame.
    pub body: BodyInertia,
}

/// A serial arm of `N` revolute joints ending in the `tool` frame.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotModel<const N: usize> {
    /// URDF robot name.
    pub name: String,
    /// URDF name of the fixed root link (the base, fixed to the world at the origin).
    pub root_link: String,
    /// The joints from root to tip.
    pub joints: [Joint; N],
    /// `X_BT`: the `tool` frame in the last body's frame.
    pub tool: Pose,
    /// Every link's `<collision>` shapes, in root-to-tip order.
    pub collisions: Vec<LinkCollision>,
}

/// The paper's 6-DOF arm.
pub type Arm = RobotModel<6>;

/// Why a URDF could not become a [`RobotModel`].
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("cannot read URDF file '{path}': {message}")]
    Io {
        /// The path as given.
        path: String,
        /// The OS error.
        message: String,
    },
    /// The XML is not a URDF urdf-rs understands.
    #[error("cannot parse URDF: {0}")]
    Parse(String),
    /// Elements nested deeper than [`xml_depth::MAX_URDF_DEPTH`], refused
    /// before parsing (the parser recurses per level).
    #[error(
        "cannot parse URDF: elements nested deeper than {max} at line {line} (a URDF nests about 5 deep)",
        max = xml_depth::MAX_URDF_DEPTH
    )]
    TooDeep {
        /// The line (from 1) of the first element too deep.
        line: usize,
    },
    /// A moving link has mass 0 (urdf-rs' default for a missing `<inertial>`).
    #[error("link '{link}' moves but has no inertia (missing <inertial> or mass 0)")]
    NoInertia {
        /// The link.
        link: String,
    },
    /// A mass that is NaN, infinite or negative.
    #[error("link '{link}' has an invalid mass {mass} kg (must be finite and positive)")]
    BadMass {
        /// The link.
        link: String,
        /// The value read.
        mass: f64,
    },
    /// An inertia tensor that is not positive-definite (or not finite).
    #[error(
        "link '{link}' has an inertia tensor that is not positive-definite: {inertia:?} kg m^2"
    )]
    InertiaNotPositiveDefinite {
        /// The link.
        link: String,
        /// (ixx, iyy, izz, ixy, ixz, iyz) as read.
        inertia: [f64; 6],
    },
    /// Principal moments that violate the triangle inequality (no rigid body has them).
    #[error(
        "link '{link}' has an inertia tensor whose principal moments {principal:?} kg m^2 violate the triangle inequality (each at most the sum of the other two)"
    )]
    InertiaTriangle {
        /// The link.
        link: String,
        /// The principal moments, ascending.
        principal: [f64; 3],
    },
    /// A revolute joint without a usable `<limit>`.
    #[error(
        "revolute joint '{joint}' has no usable <limit>: lower {lower}, upper {upper}, \
         effort {effort}, velocity {velocity} (need lower < upper, effort > 0, velocity > 0, all finite)"
    )]
    MissingLimits {
        /// The joint.
        joint: String,
        /// Lower limit read (rad).
        lower: f64,
        /// Upper limit read (rad).
        upper: f64,
        /// Effort limit read (N m).
        effort: f64,
        /// Velocity limit read (rad/s).
        velocity: f64,
    },
    /// A link with more than one child joint.
    #[error("link '{link}' has {count} child joints ({joints}): only a serial chain is supported")]
    Branching {
        /// The link.
        link: String,
        /// How many children.
        count: usize,
        /// Their names, comma-separated.
        joints: String,
    },
    /// A joint type other than revolute or fixed.
    #[error("joint '{joint}' has type {kind}: only revolute and fixed joints are supported")]
    UnsupportedJointType {
        /// The joint.
        joint: String,
        /// The type read.
        kind: String,
    },
    /// No link named `tool` on the chain, or moving joints after it.
    #[error("{0}")]
    Tool(String),
    /// The chain has a different number of revolute joints than asked for.
    #[error("the chain has {found} revolute joints, expected {expected}")]
    WrongDof {
        /// Expected count.
        expected: usize,
        /// Count found.
        found: usize,
    },
    /// A joint axis or origin that is zero or not finite.
    #[error("joint '{joint}': {message}")]
    BadJoint {
        /// The joint.
        joint: String,
        /// What is wrong.
        message: String,
    },
    /// No unique root link, or a joint naming an unknown link.
    #[error("{0}")]
    Structure(String),
    /// A `<collision>` block that cannot be checked (a mesh, a bad size or origin).
    #[error("link '{link}': {message}")]
    Collision {
        /// The link.
        link: String,
        /// What is wrong.
        message: String,
    },
}

fn pose_of(p: &urdf_rs::Pose) -> Pose {
    Pose::new(rpy_to_rot(&Vec3::from(p.rpy.0)), Vec3::from(p.xyz.0))
}

/// Reads and validates a link's inertial block. `moving` says whether the
/// link must carry mass (it is the child of a revolute joint).
/// Relative slack (of the trace) on the inertia triangle inequality
/// `I1 + I2 >= I3`: a flat plate meets it with equality, so rounding of the
/// eigenvalues must not refuse it.
pub const INERTIA_TRIANGLE_REL_TOL: f64 = 1e-9;

fn link_inertia(link: &urdf_rs::Link, moving: bool) -> Result<BodyInertia, ModelError> {
    let inertial = &link.inertial;
    let mass = inertial.mass.value;
    if !mass.is_finite() || mass < 0.0 {
        return Err(ModelError::BadMass {
            link: link.name.clone(),
            mass,
        });
    }
    if mass == 0.0 {
        if moving {
            return Err(ModelError::NoInertia {
                link: link.name.clone(),
            });
        }
        return Ok(BodyInertia::zero());
    }
    let i = &inertial.inertia;
    let raw = [i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz];
    let tensor = Mat3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    let positive_definite = raw.iter().all(|v| v.is_finite()) && tensor.cholesky().is_some();
    if !positive_definite {
        return Err(ModelError::InertiaNotPositiveDefinite {
            link: link.name.clone(),
            inertia: raw,
        });
    }
    let mut principal: Vec<f64> = tensor
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .copied()
        .collect();
    principal.sort_by(f64::total_cmp);
    let slack = INERTIA_TRIANGLE_REL_TOL * (principal[0] + principal[1] + principal[2]);
    if principal[0] + principal[1] + slack < principal[2] {
        return Err(ModelError::InertiaTriangle {
            link: link.name.clone(),
            principal: [principal[0], principal[1], principal[2]],
        });
    }
    let frame = pose_of(&inertial.origin);
    if !collision::finite_pose(&frame) {
        return Err(ModelError::Structure(format!(
            "link '{}': non-finite <inertial><origin>",
            link.name
        )));
    }
    Ok(BodyInertia {
        mass,
        com: frame.translation,
        inertia_com: frame.rotation * tensor * frame.rotation.transpose(),
    })
}

/// URDF text parsed by urdf-rs, its nesting checked first
/// ([`xml_depth::MAX_URDF_DEPTH`]): every URDF dynimp reads goes through here.
pub fn parse_urdf(text: &str) -> Result<urdf_rs::Robot, ModelError> {
    if let Some(line) = xml_depth::first_too_deep(text, xml_depth::MAX_URDF_DEPTH) {
        return Err(ModelError::TooDeep { line });
    }
    urdf_rs::read_from_string(text).map_err(|e| ModelError::Parse(e.to_string()))
}

impl<const N: usize> RobotModel<N> {
    /// Loads a URDF file.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self, ModelError> {
        let path = path.as_ref();
        let text = crate::params::read_limited(path).map_err(|e| ModelError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_urdf_str(&text)
    }

    /// Parses URDF text ([`parse_urdf`]).
    pub fn from_urdf_str(text: &str) -> Result<Self, ModelError> {
        Self::from_urdf(&parse_urdf(text)?)
    }

    /// Builds the model from a parsed URDF.
    pub fn from_urdf(robot: &urdf_rs::Robot) -> Result<Self, ModelError> {
        let links: HashMap<&str, &urdf_rs::Link> =
            robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &robot.joints {
            for name in [&j.parent.link, &j.child.link] {
                if !links.contains_key(name.as_str()) {
                    return Err(ModelError::Structure(format!(
                        "joint '{}' names unknown link '{name}'",
                        j.name
                    )));
                }
            }
            children.entry(j.parent.link.as_str()).or_default().push(j);
        }
        let roots: Vec<&str> = robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|name| !robot.joints.iter().any(|j| j.child.link == *name))
            .collect();
        let [root] = roots.as_slice() else {
            return Err(ModelError::Structure(format!(
                "expected exactly one root link, found {}: {}",
                roots.len(),
                roots.join(", ")
            )));
        };

        let mut joints: Vec<Joint> = Vec::with_capacity(N);
        // Transform from the current moving body's frame to the link being visited.
        let mut x_body_link = Pose::identity();
        let mut body = BodyInertia::zero();
        let mut tool: Option<Pose> = None;
        let mut link_name: &str = root;
        let mut visited = 0usize;
        let mut collisions = Vec::new();
        loop {
            visited += 1;
            if visited > robot.links.len() {
                return Err(ModelError::Structure("the joint graph has a cycle".into()));
            }
            if link_name == TOOL_FRAME {
                tool = Some(x_body_link);
            }
            collisions.extend(collision::link_collisions(
                links[link_name],
                joints.len().checked_sub(1),
                &x_body_link,
            )?);
            let kids = children.get(link_name).map(Vec::as_slice).unwrap_or(&[]);
            let joint = match kids {
                [] => break,
                [j] => *j,
                many => {
                    return Err(ModelError::Branching {
                        link: link_name.to_string(),
                        count: many.len(),
                        joints: many
                            .iter()
                            .map(|j| j.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", "),
                    });
                }
            };
            let child = links[joint.child.link.as_str()];
            let origin = pose_of(&joint.origin);
            if !collision::finite_pose(&origin) {
                return Err(ModelError::BadJoint {
                    joint: joint.name.clone(),
                    message: "non-finite <origin>".into(),
                });
            }
            match joint.joint_type {
                urdf_rs::JointType::Fixed => {
                    x_body_link = x_body_link.compose(&origin);
                    let inertia = link_inertia(child, false)?;
                    if !joints.is_empty() {
                        body = body.add(&inertia, &x_body_link);
                    }
                }
                urdf_rs::JointType::Revolute => {
                    if tool.is_some() {
                        return Err(ModelError::Tool(format!(
                            "revolute joint '{}' comes after the '{TOOL_FRAME}' frame: the tool must be the chain's tip",
                            joint.name
                        )));
                    }
                    let axis = Vec3::from(joint.axis.xyz.0);
                    let norm = axis.norm();
                    if !norm.is_finite() || norm < 1e-9 {
                        return Err(ModelError::BadJoint {
                            joint: joint.name.clone(),
                            message: format!("axis {axis:?} is zero or not finite"),
                        });
                    }
                    let lim = &joint.limit;
                    let limits_ok = [lim.lower, lim.upper, lim.effort, lim.velocity]
                        .iter()
                        .all(|v| v.is_finite())
                        && lim.lower < lim.upper
                        && lim.effort > 0.0
                        && lim.velocity > 0.0;
                    if !limits_ok {
                        return Err(ModelError::MissingLimits {
                            joint: joint.name.clone(),
                            lower: lim.lower,
                            upper: lim.upper,
                            effort: lim.effort,
                            velocity: lim.velocity,
                        });
                    }
                    let (damping, friction) = joint
                        .dynamics
                        .as_ref()
                        .map_or((0.0, 0.0), |d| (d.damping, d.friction));
                    if !(damping.is_finite()
                        && damping >= 0.0
                        && friction.is_finite()
                        && friction >= 0.0)
                    {
                        return Err(ModelError::BadJoint {
                            joint: joint.name.clone(),
                            message: format!(
                                "<dynamics damping=\"{damping}\" friction=\"{friction}\"> must be finite and non-negative"
                            ),
                        });
                    }
                    if let Some(last) = joints.last_mut() {
                        last.body = body;
                    }
                    body = link_inertia(child, true)?;
                    joints.push(Joint {
                        name: joint.name.clone(),
                        child_link: child.name.clone(),
                        origin: x_body_link.compose(&origin),
                        axis: axis / norm,
                        lower: lim.lower,
                        upper: lim.upper,
                        velocity_limit: lim.velocity,
                        effort_limit: lim.effort,
                        damping,
                        friction,
                        body,
                    });
                    x_body_link = Pose::identity();
                }
                ref other => {
                    return Err(ModelError::UnsupportedJointType {
                        joint: joint.name.clone(),
                        kind: format!("{other:?}").to_lowercase(),
                    });
                }
            }
            link_name = child.name.as_str();
        }
        if let Some(last) = joints.last_mut() {
            last.body = body;
        }
        let tool = tool.ok_or_else(|| {
            ModelError::Tool(format!("no link named '{TOOL_FRAME}' on the chain"))
        })?;
        let found = joints.len();
        let joints: [Joint; N] = joints
            .try_into()
            .map_err(|_| ModelError::WrongDof { expected: N, found })?;
        Ok(RobotModel {
            name: robot.name.clone(),
            root_link: root.to_string(),
            joints,
            tool,
            collisions,
        })
    }

    /// Joint lower limits (rad).
    pub fn lower_limits(&self) -> JointVec<N> {
        JointVec::from_fn(|i, _| self.joints[i].lower)
    }

    /// Joint upper limits (rad).
    pub fn upper_limits(&self) -> JointVec<N> {
        JointVec::from_fn(|i, _| self.joints[i].upper)
    }

    /// Whether every joint angle (rad) lies within its limits.
    pub fn within_limits(&self, q: &JointVec<N>) -> bool {
        self.joints
            .iter()
            .zip(q.iter())
            .all(|(j, &qi)| qi >= j.lower && qi <= j.upper)
    }

    /// Joint friction torque (N m), the paper's `D v + N sgn(v)` (Section 5.1)
    /// with the sign smoothed as [`smooth_sign`]. It opposes motion: the
    /// equations of motion read `M a + h + friction = tau`.
    pub fn friction_torque(&self, v: &JointVec<N>) -> JointVec<N> {
        JointVec::from_fn(|i, _| {
            let j = &self.joints[i];
            j.damping * v[i] + j.friction * smooth_sign(v[i])
        })
    }

    /// Total mass of the moving bodies (kg).
    pub fn total_mass(&self) -> f64 {
        self.joints.iter().map(|j| j.body.mass).sum()
    }
}

/// Smooth sign used by the dry-friction model: `tanh(v / FRICTION_SIGN_VELOCITY_RAD_S)`.
pub fn smooth_sign(v: f64) -> f64 {
    (v / FRICTION_SIGN_VELOCITY_RAD_S).tanh()
}
