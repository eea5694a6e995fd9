//! `Model` ⇒ the rapier3d world; `Command` ⇒ joint motors; `step`; physics ⇒ `JointState`.
//!
//! The robot is loaded by rapier3d-urdf as one multibody with a fixed root, then a thin
//! pass adds what that loader ignores: our checked mass properties (rapier3d-urdf drops
//! a rotated inertial frame), the scenario's position limits, a motor on every movable
//! joint with the URDF's effort limit as its force bound, the URDF's `<dynamics>`
//! damping and friction, and the start configuration (the loader starts at zero).
//!
//! Drives: the arm joints are velocity servos (the commanded rate is the motor's target
//! velocity, its force bounded by the effort limit), as a hydraulic valve drives a boom.
//! The rail is a position servo following its feed s0 + V t in mode 2, and locked by
//! its limits where it starts in mode 1. Gravity acts along −z. No contacts are simulated: the rock and the
//! laneway are not bodies, and the monitor checks clearances explicitly (rapier's
//! self-contact switch would in any case cover both arms at once).

use rapier3d::prelude::*;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot, UrdfRobotHandles};

use crate::robot::{JointKind, Pose, Robot};
use crate::scenario::Mode;
use crate::sim::model::Model;

/// Gain of the velocity servos, 1/s: the motor removes dt·G / (1 + dt·G) of the velocity
/// error per physics step (99.5 % at 10 ms), and gravity leaves a creep of g / G (about
/// 0.1 mrad/s on a pitch joint) for the controller to take out.
pub const VELOCITY_SERVO_GAIN: f32 = 20000.0;

/// Solver substeps per physics step (rapier's `num_solver_iterations`).
pub const SOLVER_SUBSTEPS: usize = 1;

/// Gauss–Seidel passes over the joint constraints per substep. All seven motors are
/// coupled through the mass matrix; one pass leaves a velocity residual that lags the
/// joints by a fraction of a step at every command change, an error proportional to the
/// physics step. Four passes make a 10 ms step agree with a 2.5 ms step to about 1 %.
pub const PGS_ITERATIONS: usize = 4;

/// Stiffness (1/s²) and damping (1/s) of the rail's feed servo in mode 2: critically
/// damped at 100 rad/s, per unit of effective mass.
pub const RAIL_SERVO: (f32, f32) = (10_000.0, 200.0);

/// The measured state of the robot, in column order.
#[derive(Clone, Debug, PartialEq)]
pub struct JointState {
    /// Simulated time, s.
    pub t: f64,
    /// Joint coordinates, m or rad.
    pub q: Vec<f64>,
    /// Joint rates, m/s or rad/s.
    pub q_dot: Vec<f64>,
}

/// What the controller asks of the drives until the next control step.
#[derive(Clone, Debug, PartialEq)]
pub struct Command {
    /// Target rates of the arm joints, column order (the rail's entry is its feed rate).
    pub q_dot: Vec<f64>,
    /// Target position of the rail, m.
    pub rail_position: f64,
}

/// Something the physics did that ends a run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlantError {
    /// The URDF could not be turned into a single multibody.
    #[error("the robot cannot be built as one multibody: {0}")]
    Build(String),
    /// rapier quarantined bodies whose state went NaN or infinite.
    #[error("the physics diverged: rapier quarantined {0} bodies whose state was not finite")]
    Quarantined(usize),
    /// A joint coordinate or rate that is not finite.
    #[error("the physics diverged: joint `{joint}` is {value}")]
    NonFinite { joint: String, value: f64 },
    /// A joint further past its limit than the physics' limits allow.
    #[error(
        "joint `{joint}` = {value} is past its range [{lower}, {upper}] by more than {tolerance} (the drives cannot hold the load, or the physics is unstable)"
    )]
    PastLimit { joint: String, value: f64, lower: f64, upper: f64, tolerance: f64 },
}

/// How far past a limit a joint may go (m or rad) before the run is stopped: the
/// physics' limits are reactive and may overshoot by about a step's motion.
pub const LIMIT_TOLERANCE: f64 = 0.02;

/// How near its range stop from inside the range (m or rad) a joint counts as on it, for
/// [`Plant::resting`]: rapier's drives bring a joint onto a stop to the last bits of its
/// f32 coordinate (a few 1e-7 at 4.88 m). Past the stop it is on it however far: the
/// limit is soft, and a load pressing the joint against it sinks it past by a little
/// (0.54 mrad for 440 kN·m on a 400 kN·m pitch drive) before pushing it back.
pub const RESTING_TOLERANCE: f64 = 1e-4;

/// Where one of our columns lives in rapier's multibody.
#[derive(Clone, Copy, Debug)]
struct DofSlot {
    link: usize,
    axis: JointAxis,
    /// Index into the generalized coordinates (after the root is fixed).
    assembly: usize,
}

/// The physics world holding the robot.
pub struct Plant {
    world: PhysicsWorld,
    handle: MultibodyJointHandle,
    slots: Vec<DofSlot>,
    /// Rigid body of each of our links (`Robot::links` order).
    bodies: Vec<RigidBodyHandle>,
    rail: usize,
    dof_names: Vec<String>,
    /// Position ranges the physics enforces, by column (the rail's may be locked).
    ranges: Vec<(f64, f64)>,
    t: f64,
    dt: f64,
    /// How far ahead a drive's velocity command is read for [`Plant::resting`]: the
    /// control period, over which the command holds.
    command_horizon: f64,
    /// Whether the drives' efforts are worked out after each step (with `loads` on).
    track_efforts: bool,
    /// The generalized velocities as the last step began.
    v_before: Vec<f32>,
    /// The drives' efforts over the last step, column order, N or N·m.
    efforts: Vec<f64>,
    /// Whether each column rested on its range stop in the last step.
    resting: Vec<bool>,
    /// Room for Δv − dt·a over the last step.
    column: rapier3d::na::DVector<f32>,
    /// U times `column`, then the impulse P⁻¹ L U `column` (buffers of the read-back).
    upper: Vec<f32>,
    impulse: rapier3d::na::DVector<f32>,
}

impl Plant {
    /// Builds the world for a model, with the robot at the model's start configuration.
    pub fn new(model: &Model) -> Result<Plant, PlantError> {
        let robot = &model.robot;
        let (loaded, body_of_link) = load_robot(robot)?;
        let joint_names: Vec<String> =
            loaded.joints.iter().map(|j| robot.urdf.joints[j.urdf_joint_index].name.clone()).collect();

        // one multibody with a fixed root
        let mut world = new_world(model.physics_step);
        let handles = loaded.insert_using_multibody_joints(
            &mut world.bodies,
            &mut world.colliders,
            &mut world.multibody_joints,
            UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
        );
        let bodies: Vec<RigidBodyHandle> = body_of_link.iter().map(|&b| handles.links[b].body).collect();
        let handle = handles
            .joints
            .iter()
            .find_map(|j| j.joint)
            .ok_or_else(|| PlantError::Build("no joint could be inserted".into()))?;
        let (multibody, _) = world.multibody_joints.get_mut(handle).expect("just inserted");
        multibody.forward_kinematics(&world.bodies, true);
        if multibody.ndofs() != robot.ndofs() {
            return Err(PlantError::Build(format!(
                "rapier counts {} degrees of freedom, the model {}",
                multibody.ndofs(),
                robot.ndofs()
            )));
        }

        let slots = set_drives(model, &mut world, &handles, &joint_names)?;
        set_start(&mut world, handle, &slots, &model.initial);

        let ranges = robot
            .dofs
            .iter()
            .enumerate()
            .map(|(d, dof)| {
                if d == robot.rail && model.mode == Mode::Mode1 {
                    (model.initial[d], model.initial[d])
                } else {
                    (dof.limits.lower, dof.limits.upper)
                }
            })
            .collect();
        Ok(Plant {
            world,
            handle,
            slots,
            bodies,
            rail: robot.rail,
            dof_names: robot.dofs.iter().map(|d| d.name.clone()).collect(),
            ranges,
            t: 0.0,
            dt: model.physics_step,
            command_horizon: model.control_period,
            track_efforts: model.scenario.loads,
            v_before: vec![0.0; robot.ndofs()],
            efforts: vec![0.0; robot.ndofs()],
            resting: vec![false; robot.ndofs()],
            column: rapier3d::na::DVector::zeros(robot.ndofs()),
            upper: vec![0.0; robot.ndofs()],
            impulse: rapier3d::na::DVector::zeros(robot.ndofs()),
        })
    }

    fn multibody(&self) -> &Multibody {
        self.world.multibody_joints.get(self.handle).expect("the robot's multibody").0
    }

    /// The measured joint state.
    pub fn read(&self) -> JointState {
        let n = self.slots.len();
        let mut state = JointState { t: 0.0, q: Vec::with_capacity(n), q_dot: Vec::with_capacity(n) };
        self.read_into(&mut state);
        state
    }

    /// The measured joint state into `state`, reusing its vectors: no allocation once
    /// they have room for every column.
    pub fn read_into(&self, state: &mut JointState) {
        let mb = self.multibody();
        let velocity = mb.generalized_velocity();
        state.t = self.t;
        state.q.clear();
        state.q_dot.clear();
        for slot in &self.slots {
            let link = mb.link(slot.link).expect("a link of this multibody");
            state.q.push(link.joint().coords()[slot.axis as usize] as f64);
            state.q_dot.push(velocity[slot.assembly] as f64);
        }
    }

    /// Sets the drives' targets, held until the next call.
    pub fn apply(&mut self, command: &Command) {
        let (mb, _) = self.world.multibody_joints.get_mut(self.handle).expect("the robot's multibody");
        for (d, slot) in self.slots.iter().enumerate() {
            let data = &mut mb.link_mut(slot.link).expect("a link").joint.data;
            if d == self.rail {
                let (stiffness, damping) = RAIL_SERVO;
                data.set_motor(slot.axis, command.rail_position as f32, command.q_dot[d] as f32, stiffness, damping);
            } else {
                data.set_motor_velocity(slot.axis, command.q_dot[d] as f32, VELOCITY_SERVO_GAIN);
            }
        }
    }

    /// Sets the rail servo's setpoint (its feed, between control steps).
    pub fn drive_rail(&mut self, position: f64, velocity: f64) {
        let slot = self.slots[self.rail];
        let (mb, _) = self.world.multibody_joints.get_mut(self.handle).expect("the robot's multibody");
        let (stiffness, damping) = RAIL_SERVO;
        mb.link_mut(slot.link).expect("a link").joint.data.set_motor(
            slot.axis,
            position as f32,
            velocity as f32,
            stiffness,
            damping,
        );
    }

    /// Advances the physics by one step, and (with the scenario's `loads` on) works out the
    /// efforts the drives applied in it.
    pub fn step(&mut self) -> Result<(), PlantError> {
        if self.track_efforts {
            let mb = self.world.multibody_joints.get(self.handle).expect("the robot's multibody").0;
            for (v, &now) in self.v_before.iter_mut().zip(mb.generalized_velocity().iter()) {
                *v = now;
            }
        }
        self.world.step();
        self.t += self.dt;
        self.health()?;
        if self.track_efforts {
            self.update_efforts();
        }
        Ok(())
    }

    /// The generalized force each drive applied over the last step, column order, N or N·m
    /// (positive along the joint's axis); a load F on a head held still is held by −Jᵀ F.
    /// Zero unless the scenario has `loads` on.
    ///
    /// rapier does not report a multibody motor's impulse, so it is recovered from the
    /// step's momentum balance in reduced coordinates. rapier integrates the free motion
    /// v_free = v⁻ + dt·a (a: the generalized acceleration of gravity, the external loads,
    /// the Coriolis terms and damping, which it keeps), then its joint constraints add the
    /// generalized impulse P, v⁺ = v_free + M⁻¹ P, with M the augmented mass matrix it
    /// factorised for the step. So P = M (v⁺ − v⁻ − dt·a), and the drive's effort is
    /// P / dt on its column, clamped to ±max_force (rapier bounds a motor's impulse at
    /// max_force·dt; what lies beyond is a limit stop's reaction). The joints have no
    /// friction constraints in this robot (the URDF's `<dynamics friction="0">`); with
    /// friction its impulse would be counted in too (docs/cutting.md, "Joint efforts").
    ///
    /// On a joint [resting](Plant::resting) on its range stop the effort is the drive's
    /// and the stop's together: rapier's solver shares the impulse between the motor and
    /// the limit and reports neither, so the drive's own share cannot be told apart.
    pub fn efforts(&self) -> &[f64] {
        &self.efforts
    }

    /// Which joints rested on a range stop over the last step, column order: the joint at
    /// the stop (within [`RESTING_TOLERANCE`]) or past it, its drive not asking to leave
    /// the stop (a velocity target that, held for the control period, takes it more
    /// than the tolerance into the range, or a position target inside it), and
    /// its effort one the stop can give (pushing away from it, into the range). The stop
    /// can then carry the load, so the effort says nothing of the drive's limit (the
    /// rail locked in mode 1 rests on its lock throughout). All false unless the
    /// scenario has `loads` on.
    pub fn resting(&self) -> &[bool] {
        &self.resting
    }

    fn update_efforts(&mut self) {
        let dt = self.dt;
        let mb = self.world.multibody_joints.get(self.handle).expect("the robot's multibody").0;
        let (velocity, acceleration) = (mb.generalized_velocity(), mb.generalized_acceleration());
        // Δv − dt·a, then M times it through the factors P M = L U
        for (i, x) in self.column.iter_mut().enumerate() {
            *x = velocity[i] - self.v_before[i] - dt as f32 * acceleration[i];
        }
        // U x, then L (U x), from the packed factors (L unit lower, U upper), each sum in
        // ascending column order as a dense product would take it; no allocation
        let lu = mb.inv_augmented_mass();
        let packed = lu.lu_internal();
        let n = self.column.len();
        for i in 0..n {
            let mut sum = 0.0f32;
            for j in 0..n {
                sum += if j >= i { packed[(i, j)] } else { 0.0 } * self.column[j];
            }
            self.upper[i] = sum;
        }
        for i in 0..n {
            let mut sum = 0.0f32;
            for j in 0..n {
                let l = if j < i {
                    packed[(i, j)]
                } else if j == i {
                    1.0
                } else {
                    0.0
                };
                sum += l * self.upper[j];
            }
            self.impulse[i] = sum;
        }
        lu.p().inv_permute_rows(&mut self.impulse);
        for (d, slot) in self.slots.iter().enumerate() {
            let joint = mb.link(slot.link).expect("a link").joint();
            let motor = &joint.data.motors[slot.axis as usize];
            let max = motor.max_force as f64;
            let effort = self.impulse[slot.assembly] as f64 / dt;
            let effort = if effort.is_finite() { effort.clamp(-max, max) } else { 0.0 };
            self.efforts[d] = effort;

            // on a stop, held there, pushed against it: the stop carries the load
            let (lower, upper) = self.ranges[d];
            let q = joint.coords()[slot.axis as usize] as f64;
            let (target, servo) = (motor.target_pos as f64, motor.stiffness > 0.0);
            // a velocity command leaves the stop if it aims the joint, over the control
            // period it holds for, off the stop by more than the tolerance; a command of
            // a few µrad/s (the solver's noise around a planned hold) does not
            // (aimed from the stop: a joint a load sank past it leaves as it rises off it)
            let travel = motor.target_vel as f64 * self.command_horizon;
            let leaves_lower =
                q.max(lower) + travel > lower + RESTING_TOLERANCE || (servo && target > lower + RESTING_TOLERANCE);
            let leaves_upper =
                q.min(upper) + travel < upper - RESTING_TOLERANCE || (servo && target < upper - RESTING_TOLERANCE);
            let on_lower = q <= lower + RESTING_TOLERANCE && !leaves_lower && effort >= 0.0;
            let on_upper = q >= upper - RESTING_TOLERANCE && !leaves_upper && effort <= 0.0;
            // a locked joint (the rail in mode 1) rests on its lock whatever holds it
            self.resting[d] = lower == upper || on_lower || on_upper;
        }
    }

    /// Holds a force (N, at `point`, m) and a torque (N·m) on the body of link `link`
    /// (`Robot::links` index), all in the world frame, until replaced; the zero load
    /// leaves the body's forces untouched when it has none.
    pub fn set_link_load(&mut self, link: usize, force: [f64; 3], torque: [f64; 3], point: [f64; 3]) {
        let v = |a: [f64; 3]| Vector::new(a[0] as f32, a[1] as f32, a[2] as f32);
        let body = &mut self.world.bodies[self.bodies[link]];
        body.reset_forces(false);
        body.reset_torques(false);
        body.add_force_at_point(v(force), v(point), false);
        body.add_torque(v(torque), false);
    }

    /// The velocity (m/s) of the point `point` (m) carried by link `link`'s body, and the
    /// body's angular velocity (rad/s), world frame.
    pub fn link_velocity(&self, link: usize, point: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        let body = &self.world.bodies[self.bodies[link]];
        let p = Vector::new(point[0] as f32, point[1] as f32, point[2] as f32);
        let v = body.velocity_at_point(p);
        let w = body.angvel();
        ([v.x as f64, v.y as f64, v.z as f64], [w.x as f64, w.y as f64, w.z as f64])
    }

    /// Whether the physics is still sound: nothing quarantined, every joint finite and
    /// within its range (to `LIMIT_TOLERANCE`).
    pub fn health(&self) -> Result<(), PlantError> {
        let quarantined = self.world.quarantine().bodies().len();
        if quarantined > 0 {
            return Err(PlantError::Quarantined(quarantined));
        }
        let mb = self.multibody();
        let velocity = mb.generalized_velocity();
        for ((slot, name), &(lower, upper)) in self.slots.iter().zip(&self.dof_names).zip(&self.ranges) {
            let q = mb.link(slot.link).expect("a link").joint().coords()[slot.axis as usize];
            for value in [q, velocity[slot.assembly]] {
                if !value.is_finite() {
                    return Err(PlantError::NonFinite { joint: name.clone(), value: value as f64 });
                }
            }
            let q = q as f64;
            if q < lower - LIMIT_TOLERANCE || q > upper + LIMIT_TOLERANCE {
                return Err(PlantError::PastLimit {
                    joint: name.clone(),
                    value: q,
                    lower,
                    upper,
                    tolerance: LIMIT_TOLERANCE,
                });
            }
        }
        Ok(())
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The pose of every link in the root frame (`Robot::links` order), in f64.
    pub fn link_poses(&self) -> Vec<Pose> {
        self.bodies.iter().map(|&b| pose_to_f64(self.world.bodies[b].position())).collect()
    }

    /// The pose of every link as rapier keeps it (f32), into `out` (`Robot::links` order).
    pub fn link_poses_f32(&self, out: &mut Vec<rapier3d::math::Pose>) {
        out.clear();
        out.extend(self.bodies.iter().map(|&b| *self.world.bodies[b].position()));
    }

    /// The pose of one link (`Robot::links` index).
    pub fn link_pose(&self, link: usize) -> Pose {
        pose_to_f64(self.world.bodies[self.bodies[link]].position())
    }
}

/// The robot's URDF loaded by rapier3d-urdf, with our mass properties (the loader
/// ignores the inertial frame's rotation); and the loaded body of each of our links.
fn load_robot(robot: &Robot) -> Result<(UrdfRobot, Vec<usize>), PlantError> {
    let options = UrdfLoaderOptions {
        make_roots_fixed: true,
        create_colliders_from_collision_shapes: false,
        rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false),
        squeeze_empty_fixed_links: false,
        ..Default::default()
    };
    let mut loaded = UrdfRobot::from_robot(&robot.urdf, options, std::path::Path::new("."));

    let body_of_link: Vec<usize> = robot
        .links
        .iter()
        .map(|l| {
            loaded
                .links
                .iter()
                .position(|u| robot.urdf.links[u.urdf_link_index].name == l.name)
                .ok_or_else(|| PlantError::Build(format!("link `{}` has no rigid body", l.name)))
        })
        .collect::<Result<_, _>>()?;
    for (link, &b) in robot.links.iter().zip(&body_of_link) {
        if let Some(i) = &link.inertial {
            let c = i.center.cast::<f32>();
            let m = i.inertia.cast::<f32>();
            let inertia = Matrix::from_cols_array(&[
                m[(0, 0)],
                m[(1, 0)],
                m[(2, 0)],
                m[(0, 1)],
                m[(1, 1)],
                m[(2, 1)],
                m[(0, 2)],
                m[(1, 2)],
                m[(2, 2)],
            ]);
            let props = MassProperties::with_inertia_matrix(Vector::new(c.x, c.y, c.z), i.mass as f32, inertia);
            loaded.links[b].body.set_additional_mass_properties(props, false);
        }
    }
    Ok((loaded, body_of_link))
}

/// An empty world with gravity along −z and the integration parameters of the plant.
fn new_world(physics_step: f64) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -9.81);
    world.integration_parameters.dt = physics_step as f32;
    world.integration_parameters.num_solver_iterations = SOLVER_SUBSTEPS;
    world.integration_parameters.num_internal_pgs_iterations = PGS_ITERATIONS;
    // reduced coordinates do not drift, so no position-stabilisation pass; no colliders,
    // so no continuous collision detection
    world.integration_parameters.num_internal_stabilization_iterations = 0;
    world.integration_parameters.max_ccd_substeps = 0;
    world
}

/// Motors, limits and damping on every column; the rail locked in mode 1.
fn set_drives(
    model: &Model,
    world: &mut PhysicsWorld,
    handles: &UrdfRobotHandles<Option<MultibodyJointHandle>>,
    joint_names: &[String],
) -> Result<Vec<DofSlot>, PlantError> {
    let robot = &model.robot;
    let mut slots = Vec::with_capacity(robot.ndofs());
    for (d, dof) in robot.dofs.iter().enumerate() {
        let k = joint_names
            .iter()
            .position(|n| *n == dof.name)
            .ok_or_else(|| PlantError::Build(format!("joint `{}` has no multibody joint", dof.name)))?;
        let joint_handle = handles.joints[k]
            .joint
            .ok_or_else(|| PlantError::Build(format!("joint `{}` would close a loop", dof.name)))?;
        let (multibody, link_id) = world.multibody_joints.get_mut(joint_handle).expect("inserted");
        let axis = match dof.kind {
            JointKind::Prismatic => JointAxis::LinX,
            _ => JointAxis::AngX,
        };
        let link = multibody.link_mut(link_id).expect("a link of this multibody");
        let assembly = link.assembly_id();
        let data = &mut link.joint.data;
        if d == robot.rail && model.mode == Mode::Mode1 {
            // mode 1: the rail is locked where it starts
            let at = model.initial[d] as f32;
            data.set_limits(axis, [at, at]);
        } else {
            data.set_limits(axis, [bound(dof.limits.lower), bound(dof.limits.upper)]);
        }
        data.set_motor_model(axis, MotorModel::AccelerationBased);
        data.set_motor_max_force(axis, dof.limits.effort as f32);
        if d == robot.rail {
            let (stiffness, damping) = RAIL_SERVO;
            data.set_motor(axis, model.initial[d] as f32, 0.0, stiffness, damping);
        } else {
            data.set_motor_velocity(axis, 0.0, VELOCITY_SERVO_GAIN);
        }
        let joint = &robot.joints[dof.joint];
        multibody.damping_mut()[assembly] = joint.damping as f32;
        multibody.frictions_mut()[assembly] = joint.friction as f32;
        slots.push(DofSlot { link: link_id, axis, assembly });
    }
    Ok(slots)
}

/// The start configuration (the loader starts every joint at 0).
fn set_start(world: &mut PhysicsWorld, handle: MultibodyJointHandle, slots: &[DofSlot], initial: &[f64]) {
    let (multibody, _) = world.multibody_joints.get_mut(handle).expect("inserted");
    let mut displacement = vec![0.0f32; multibody.ndofs()];
    for (slot, &q) in slots.iter().zip(initial) {
        displacement[slot.assembly] = q as f32;
    }
    multibody.apply_displacements(&displacement);
    multibody.forward_kinematics(&world.bodies, false);
    multibody.update_rigid_bodies(&mut world.bodies, true);
}

/// A rapier (f32, glam) pose as an f64 nalgebra pose.
pub fn pose_to_f64(pose: &rapier3d::math::Pose) -> Pose {
    let t = pose.translation;
    let r = pose.rotation;
    let q = rapier3d::na::UnitQuaternion::from_quaternion(rapier3d::na::Quaternion::new(
        r.w as f64, r.x as f64, r.y as f64, r.z as f64,
    ));
    Pose::from_parts(rapier3d::na::Translation3::new(t.x as f64, t.y as f64, t.z as f64), q.to_rotation_matrix())
}

/// A limit as rapier takes it: a lifted (infinite) bound becomes a far one.
fn bound(v: f64) -> f32 {
    (v as f32).clamp(-1e6, 1e6)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    fn model() -> Model {
        let file = Scenario::from_ron_str("(duration: 1.0)", std::path::Path::new("test.ron"), &[]).unwrap();
        Model::build(&file).unwrap()
    }

    #[test]
    fn a_non_finite_joint_rate_stops_the_physics_with_the_joint_named() {
        let model = model();
        let mut plant = Plant::new(&model).unwrap();
        plant.step().unwrap();
        // fault injection: a NaN rate on the left pitch joint
        let slot = plant.slots[2];
        let (mb, _) = plant.world.multibody_joints.get_mut(plant.handle).unwrap();
        mb.generalized_velocity_mut()[slot.assembly] = f32::NAN;
        let error = plant.step().unwrap_err();
        let message = error.to_string();
        assert!(matches!(error, PlantError::NonFinite { .. } | PlantError::Quarantined(_)), "{message}");
        assert!(message.contains("diverged"), "{message}");
    }

    #[test]
    fn a_joint_pushed_past_its_limit_stops_the_physics() {
        let model = model();
        let mut plant = Plant::new(&model).unwrap();
        // fault injection: move the left boom 10 cm past its upper limit
        let slot = plant.slots[3];
        let (mb, _) = plant.world.multibody_joints.get_mut(plant.handle).unwrap();
        let mut displacement = vec![0.0f32; mb.ndofs()];
        displacement[slot.assembly] = (4.88 - model.initial[3] + 0.1) as f32;
        mb.apply_displacements(&displacement);
        mb.forward_kinematics(&plant.world.bodies, false);
        let error = plant.health().unwrap_err();
        assert!(matches!(error, PlantError::PastLimit { ref joint, .. } if joint == "left_boom"), "{error}");
    }
}
