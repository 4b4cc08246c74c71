//! The arm as a Rapier multibody built from the project's [`RobotModel`](crate::model::RobotModel).
//!
//! Not rapier3d-urdf (it drops joint dynamics and limits): each moving body
//! becomes a dynamic rigid body whose frame is the model's body frame B_i,
//! with the model's mass, CoM and inertia and no collider; each joint is a
//! multibody revolute joint whose parent frame is the model's joint origin,
//! so Rapier's joint coordinate is the model's q_i. The base is fixed at the
//! world origin. Rapier's default joint damping (0.1 N m s/rad per DoF) is
//! zeroed: joint friction is applied here as a joint torque with exactly the
//! model's terms, [`RobotModel::friction_torque`](crate::model::RobotModel::friction_torque).
//!
//! One step: clip the command to the URDF effort limits, subtract friction at
//! the current velocity, inject each joint torque as `+tau a_i` on the child
//! and `-tau a_i` on the parent (world axes), apply the pad's contact wrench
//! computed at the current state and time, step Rapier once (semi-implicit
//! Euler), then check for Rapier's silent quarantine, non-finite state and
//! excessive penetration, and compute the contact, the sensor reading and
//! the links inside a surface ([`super::links`]) of the new state.

use rapier3d_f64::math::{Pose as GPose, Rotation as GRot, Vector as GVec};
use rapier3d_f64::prelude::{
    GenericJointBuilder, JointAxesMask, MassProperties, MultibodyJointHandle, PhysicsWorld,
    RigidBodyBuilder, RigidBodyHandle,
};

use super::contact::{ContactState, QueryHints, pad_contact};
use super::links::{LinkCheck, LinkHit};
use super::pad::Pad;
use super::sensor::ForceTorqueSensor;
use super::surface::Surface;
use super::{
    ContactParams, MAX_JOINT_SPEED_RAD_S, PhysicsError, PhysicsParams, from_glam, to_glam,
    to_glam_mat, to_glam_pose,
};
use crate::kinematics::{ChainPoses, forward_kinematics, tool_jacobian_from};
use crate::math::{Mat3, Pose, Vec3, Wrench};
use crate::model::{Arm, JointVec};
use crate::params::check_all_finite;

/// Number of joints of the arm.
const DOF: usize = 6;

/// What one step did besides advancing the state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Whether any joint's command was clipped to its effort limit.
    pub clipped: bool,
    /// The command after clipping (N m).
    pub tau_clipped: JointVec<6>,
    /// The joint friction torque applied against it (N m; the applied joint
    /// torque was `tau_clipped - friction`).
    pub friction: JointVec<6>,
}

/// The simulated world: the arm, the surfaces, the pad and its F/T sensor.
pub struct World {
    model: Arm,
    params: PhysicsParams,
    world: PhysicsWorld,
    base: RigidBodyHandle,
    links: [RigidBodyHandle; DOF],
    multibody: MultibodyJointHandle,
    /// Each joint's child link id in the multibody.
    link_ids: [usize; DOF],
    /// Each joint's index in Rapier's generalized coordinates.
    dof_index: [usize; DOF],
    surfaces: Vec<Box<dyn Surface>>,
    pad: Pad,
    max_penetration_m: f64,
    sensor: ForceTorqueSensor,
    steps: u64,
    clipped_steps: u64,
    q: JointVec<6>,
    v: JointVec<6>,
    poses: ChainPoses<6>,
    contact: ContactState,
    /// The pad points' last query answers, to start the next step's from.
    hints: QueryHints,
    link_check: LinkCheck,
    link_hits: Vec<LinkHit>,
    halted: Option<String>,
}

impl World {
    /// Builds the arm at joint angles `q0` (rad) and rates `v0` (rad/s), at
    /// t = 0, among `surfaces`.
    pub fn new(
        model: &Arm,
        q0: &JointVec<6>,
        v0: &JointVec<6>,
        params: &PhysicsParams,
        surfaces: Vec<Box<dyn Surface>>,
        contact: &ContactParams,
    ) -> Result<Self, PhysicsError> {
        params.validate()?;
        contact.validate()?;
        check_all_finite("q0", q0.as_slice())?;
        check_all_finite("v0", v0.as_slice())?;
        check_state(q0, v0, 0.0, 0)?;
        let sensor = ForceTorqueSensor::new(&contact.sensor)?;

        let mut world = PhysicsWorld::new();
        world.gravity = GVec::new(0.0, 0.0, -params.gravity);
        world.integration_parameters.dt = params.dt;
        world.integration_parameters.num_solver_iterations = params.solver_iterations;
        // Nothing collides in Rapier (no colliders): no CCD pass.
        world.integration_parameters.max_ccd_substeps = 0;

        let base = world.bodies.insert(RigidBodyBuilder::fixed());
        let mut parent = base;
        let mut links = [base; DOF];
        let mut first_joint = None;
        for (i, joint) in model.joints.iter().enumerate() {
            let b = &joint.body;
            let mprops = MassProperties::with_inertia_matrix(
                to_glam(&b.com),
                b.mass,
                to_glam_mat(&b.inertia_com),
            );
            let body = world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .additional_mass_properties(mprops)
                    .can_sleep(false),
            );
            // Mass properties are only folded in on the first step otherwise.
            world.bodies[body].recompute_mass_properties_from_colliders(&world.colliders);
            // Joint frames with local x along the joint axis (Rapier's revolute
            // DoF is about x): parent side at the joint origin.
            let align = GRot::from_rotation_arc(GVec::X, to_glam(&joint.axis));
            let frame1 = to_glam_pose(&joint.origin) * GPose::from_rotation(align);
            let data = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(frame1)
                .local_frame2(GPose::from_rotation(align))
                .build();
            let handle = world
                .multibody_joints
                .insert(parent, body, data, true)
                .ok_or_else(|| {
                    PhysicsError::Build(format!("Rapier refused joint '{}'", joint.name))
                })?;
            first_joint.get_or_insert(handle);
            links[i] = body;
            parent = body;
        }
        let multibody = first_joint.ok_or_else(|| PhysicsError::Build("no joints".into()))?;

        // Fix the root (the multibody starts with a free root), then set q0, v0.
        let mut dof_index = [0; DOF];
        let mut link_ids = [0; DOF];
        {
            let (mb, _) = world
                .multibody_joints
                .get_mut(multibody)
                .ok_or_else(|| PhysicsError::Build("multibody not found".into()))?;
            mb.forward_kinematics(&world.bodies, true);
            if mb.ndofs() != DOF {
                return Err(PhysicsError::Build(format!(
                    "the multibody has {} DoFs, expected {DOF}",
                    mb.ndofs()
                )));
            }
            for (i, body) in links.iter().enumerate() {
                let link = mb
                    .links()
                    .find(|l| l.rigid_body_handle() == *body)
                    .ok_or_else(|| PhysicsError::Build(format!("link {i} not in the multibody")))?;
                dof_index[i] = link.assembly_id();
                link_ids[i] = link.link_id();
            }
            mb.damping_mut().fill(0.0);
            let mut disp = [0.0; DOF];
            for i in 0..DOF {
                disp[dof_index[i]] = q0[i];
            }
            mb.apply_displacements(&disp);
            let mut vel = mb.generalized_velocity_mut();
            for i in 0..DOF {
                vel[dof_index[i]] = v0[i];
            }
            mb.forward_kinematics(&world.bodies, false);
            mb.update_rigid_bodies(&mut world.bodies, true);
        }

        let mut sim = Self {
            model: model.clone(),
            params: *params,
            world,
            base,
            links,
            multibody,
            link_ids,
            dof_index,
            surfaces,
            pad: Pad::default(),
            max_penetration_m: contact.max_penetration_m,
            sensor,
            steps: 0,
            clipped_steps: 0,
            q: *q0,
            v: *v0,
            poses: forward_kinematics(model, q0),
            contact: ContactState::none(),
            hints: QueryHints::default(),
            link_check: LinkCheck::new(&model.collisions),
            link_hits: Vec::new(),
            halted: None,
        };
        sim.read_state()?;
        sim.update_contact()?;
        Ok(sim)
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.params.dt
    }

    /// Number of steps taken.
    pub fn step_count(&self) -> u64 {
        self.steps
    }

    /// Number of steps whose command was clipped to the effort limits.
    pub fn clipped_steps(&self) -> u64 {
        self.clipped_steps
    }

    /// Joint angles (rad).
    pub fn q(&self) -> JointVec<6> {
        self.q
    }

    /// Joint rates (rad/s).
    pub fn v(&self) -> JointVec<6> {
        self.v
    }

    /// The robot model the arm was built from.
    pub fn model(&self) -> &Arm {
        &self.model
    }

    /// The physics settings.
    pub fn params(&self) -> &PhysicsParams {
        &self.params
    }

    /// The surfaces the pad can touch.
    pub fn surfaces(&self) -> &[Box<dyn Surface>] {
        &self.surfaces
    }

    /// The pad and its contact points.
    pub fn pad(&self) -> &Pad {
        &self.pad
    }

    /// `tau_cmd` (N m) clipped to the URDF effort limits, as a step applies it.
    pub fn clip_torque(&self, tau_cmd: &JointVec<6>) -> JointVec<6> {
        JointVec::<6>::from_fn(|i, _| {
            let limit = self.model.joints[i].effort_limit;
            tau_cmd[i].clamp(-limit, limit)
        })
    }

    /// The joint friction torque (N m) at the current rates, opposing motion.
    pub fn friction_torque(&self) -> JointVec<6> {
        self.model.friction_torque(&self.v)
    }

    /// Every frame of the chain at the current state (world).
    pub fn poses(&self) -> &ChainPoses<6> {
        &self.poses
    }

    /// `X_WT`, the tool frame at the current state.
    pub fn tool_pose(&self) -> Pose {
        self.poses.tool
    }

    /// The contact at the current state and time (true wrench, per-point
    /// forces, penetration); computed once per step.
    pub fn contact(&self) -> &ContactState {
        &self.contact
    }

    /// The arm's links inside a surface at the current state and time
    /// (computed once per step; links feel no force from them).
    pub fn link_hits(&self) -> &[LinkHit] {
        &self.link_hits
    }

    /// The arm's collision shapes (names of the links in [`Self::link_hits`]).
    pub fn link_check(&self) -> &LinkCheck {
        &self.link_check
    }

    /// The F/T sensor's reading at the current state (tool axes, about the
    /// tool origin; through the sensor model, sampled once per step).
    pub fn sensor_reading(&self) -> Wrench {
        self.sensor.reading()
    }

    /// Advances one step `dt` under the commanded joint torques `tau_cmd` (N m).
    ///
    /// A non-finite command is rejected before anything moves (the run may
    /// go on); a failure detected after Rapier's step (quarantine, state out
    /// of bounds, penetration) halts the simulation: every later call
    /// returns [`PhysicsError::Halted`].
    pub fn step(&mut self, tau_cmd: &JointVec<6>) -> Result<StepReport, PhysicsError> {
        if let Some(reason) = &self.halted {
            return Err(PhysicsError::Halted {
                step: self.steps,
                reason: reason.clone(),
            });
        }
        check_all_finite("tau_cmd", tau_cmd.as_slice())?;
        let tau_clipped = self.clip_torque(tau_cmd);
        let clipped = tau_clipped != *tau_cmd;
        let friction = self.friction_torque();
        self.apply_loads(&(tau_clipped - friction));
        self.world.step();
        self.steps += 1;
        if clipped {
            self.clipped_steps += 1;
        }
        let checked = self
            .check_quarantine()
            .and_then(|()| self.read_state())
            .and_then(|()| self.update_contact());
        if let Err(e) = &checked {
            self.halted = Some(e.to_string());
        }
        checked.map(|()| StepReport {
            clipped,
            tau_clipped,
            friction,
        })
    }

    /// Sets this step's user forces: joint torques `tau` (N m) and the
    /// contact wrench of the current state.
    fn apply_loads(&mut self, tau: &JointVec<6>) {
        let torques: [GVec; DOF] =
            std::array::from_fn(|i| to_glam(&(self.poses.axes_w[i] * tau[i])));
        let bodies = &mut self.world.bodies;
        for i in 0..DOF {
            // Link i carries joint i's torque and the reaction of joint i + 1.
            let link = &mut bodies[self.links[i]];
            link.reset_forces(false);
            link.reset_torques(false);
            link.add_torque(torques[i], true);
            if i + 1 < DOF {
                link.add_torque(-torques[i + 1], true);
            }
        }
        // The surfaces' wrench on the pad is minus the sensor's, about the tool origin.
        let w = &self.contact.wrench_world;
        let pad = &mut bodies[self.links[DOF - 1]];
        pad.add_force_at_point(
            to_glam(&(-w.force)),
            to_glam(&self.poses.tool.translation),
            true,
        );
        pad.add_torque(to_glam(&(-w.moment)), true);
    }

    /// Fails if Rapier quarantined any body during the last step.
    fn check_quarantine(&self) -> Result<(), PhysicsError> {
        let quarantined = self.world.quarantine().bodies();
        if quarantined.is_empty() {
            return Ok(());
        }
        let names: Vec<String> = quarantined
            .iter()
            .map(|handle| {
                if *handle == self.base {
                    self.model.root_link.clone()
                } else {
                    self.links.iter().position(|h| h == handle).map_or_else(
                        || format!("{handle:?}"),
                        |i| self.model.joints[i].child_link.clone(),
                    )
                }
            })
            .collect();
        Err(PhysicsError::Quarantined {
            time_s: self.time(),
            step: self.steps,
            body: names.join(", "),
        })
    }

    /// Reads q, v and the link frames from the multibody and checks q and v.
    fn read_state(&mut self) -> Result<(), PhysicsError> {
        let (mb, _) = self
            .world
            .multibody_joints
            .get(self.multibody)
            .ok_or_else(|| PhysicsError::Build("multibody lost".into()))?;
        let vel = mb.generalized_velocity();
        for i in 0..DOF {
            let link = mb
                .link(self.link_ids[i])
                .ok_or_else(|| PhysicsError::Build(format!("link {i} lost")))?;
            self.q[i] = link.joint().coords()[3];
            self.v[i] = vel[self.dof_index[i]];
            // Rapier's link frames are the model's body frames (see the module
            // doc): reuse them instead of recomputing forward kinematics.
            let x = link.local_to_world();
            let r = rapier3d_f64::math::Matrix::from_quat(x.rotation);
            let rotation = Mat3::from_fn(|row, col| r.col(col)[row]);
            self.poses.bodies[i] = Pose::new(rotation, from_glam(x.translation));
            self.poses.axes_w[i] = rotation * self.model.joints[i].axis;
        }
        self.poses.tool = self.poses.bodies[DOF - 1].compose(&self.model.tool);
        check_state(&self.q, &self.v, self.time(), self.steps)
    }

    /// The contact and sensor sample of the current state; checks the penetration.
    fn update_contact(&mut self) -> Result<(), PhysicsError> {
        let twist = tool_jacobian_from(&self.poses) * self.v;
        let v_tool = Vec3::new(twist[0], twist[1], twist[2]);
        let w_tool = Vec3::new(twist[3], twist[4], twist[5]);
        self.contact = pad_contact(
            &self.surfaces,
            &self.pad,
            &self.poses.tool,
            &v_tool,
            &w_tool,
            self.time(),
            &mut self.hints,
        );
        self.sensor
            .sample(&self.contact.wrench_tool, self.params.dt);
        self.link_check.check(
            &self.poses,
            &self.surfaces,
            self.time(),
            &mut self.link_hits,
        );
        if self.contact.max_penetration_m > self.max_penetration_m {
            return Err(PhysicsError::Penetration {
                time_s: self.time(),
                step: self.steps,
                depth_m: self.contact.max_penetration_m,
                limit_m: self.max_penetration_m,
            });
        }
        Ok(())
    }
}

/// Checks q is finite and v is finite and within [`MAX_JOINT_SPEED_RAD_S`].
fn check_state(
    q: &JointVec<6>,
    v: &JointVec<6>,
    time_s: f64,
    step: u64,
) -> Result<(), PhysicsError> {
    let bad_q = q
        .iter()
        .position(|c| !c.is_finite())
        .map(|i| ("q", i, q[i]));
    let bad_v = v
        .iter()
        .position(|c| !c.is_finite() || c.abs() > MAX_JOINT_SPEED_RAD_S)
        .map(|i| ("v", i, v[i]));
    match bad_q.or(bad_v) {
        Some((name, i, value)) => Err(PhysicsError::StateOutOfBounds {
            time_s,
            step,
            quantity: format!("{name}[{i}]"),
            value,
        }),
        None => Ok(()),
    }
}
