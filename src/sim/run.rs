//! `Model` ⇒ `Run`: the simulation loop.
//!
//! Every control step: read the plant → control (Eq. 10) → set the drives → step the
//! physics `substeps` times, the rail servo following its feed, the picks' loads set on
//! the heads before each step, the face cut and the monitor checking as the motion needs
//! (at least at the control step's end) → record. The command
//! is held over the period (zero-order hold); the controller sees only what the
//! physics measured. A failure (the physics diverging, the controller unable to
//! solve) ends the run but keeps every sample taken so far.

use crate::robot::JointValues;
use crate::robot::kinematics::head_poses;
use crate::sim::controller::{self, ControlStep, ControllerState};
use crate::sim::cutting::{Cutting, CuttingReport};
use crate::sim::loads::{Loads, LoadsReport, load_ahead};
use crate::sim::model::Model;
use crate::sim::monitor::{Monitor, MonitorReport, RockStep};
use crate::sim::plant::{Plant, PlantError};
use crate::sim::supervisor::{SupervisionReport, Supervisor};

/// What the loop recorded at one control step.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Control step index.
    pub step: usize,
    /// Time, s.
    pub t: f64,
    /// Measured joints, column order.
    pub q: JointValues,
    /// Measured joint rates.
    pub q_dot: JointValues,
    /// Planned joints.
    pub q_desired: JointValues,
    /// Commanded joint rates (held over the coming period).
    pub q_dot_command: JointValues,
    /// X_Rd position, m (left head's frame).
    pub relative_desired: [f64; 3],
    /// X_R position, m.
    pub relative_measured: [f64; 3],
    /// e = X_Rd − X_R: position (m), rotation vector (rad).
    pub error: [f64; 6],
    /// |e_p|, m.
    pub position_error: f64,
    /// Smallest singular value of J_R.
    pub min_singular_value: f64,
    /// Factor the arm rates were scaled by for the velocity limits.
    pub rate_scale: f64,
    /// Measured head centres (left, right), root frame, m.
    pub heads: [[f64; 3]; 2],
    /// Planned head centres, root frame, m.
    pub heads_desired: [[f64; 3]; 2],
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    Completed,
    /// The run stopped early; the samples before the failure are kept.
    Failed {
        step: usize,
        t: f64,
        cause: String,
    },
    /// The arm–arm guard stopped the run: a hold that could not end (the arms never met).
    Deadlock {
        step: usize,
        t: f64,
        cause: String,
    },
}

/// The cause of a run stopped by its caller ([`run_while`]).
pub const STOPPED: &str = "stopped before the end: its result was not needed";

/// Everything a run produced.
#[derive(Clone, Debug)]
pub struct Run {
    pub samples: Vec<Sample>,
    pub outcome: Outcome,
    /// Physics steps taken.
    pub physics_steps: usize,
    /// What the proximity monitor found.
    pub monitor: MonitorReport,
    /// What the drums cut, with a rock.
    pub cutting: Option<CuttingReport>,
    /// The picks' loads, the drives' efforts and the overloads, with a rock and `loads` on.
    pub loads: Option<LoadsReport>,
    /// The governed clocks, the holds and their episodes, in a supervised run.
    pub supervision: Option<SupervisionReport>,
}

/// Runs a model to the end (or to its first failure). `progress` is told each control
/// step as it completes.
pub fn run(model: &Model, progress: &mut dyn FnMut(usize)) -> Run {
    run_while(model, &mut |k| {
        progress(k);
        true
    })
}

/// [`run`], stopped after the control step for which `go_on` says false (a run whose
/// verdict is no longer needed): its outcome is then `Failed`, with the cause [`STOPPED`].
pub fn run_while(model: &Model, go_on: &mut dyn FnMut(usize) -> bool) -> Run {
    let mut state = State {
        samples: Vec::with_capacity(model.control_steps.min(100_000)),
        monitor: Some(Monitor::new(model)),
        cutting: model.rock.as_ref().map(Cutting::new),
        loads: (model.scenario.loads && model.rock.is_some()).then(|| Loads::new(model)),
        supervisor: model.supervisor.as_ref().map(|s| Supervisor::new(model, s)),
        physics_steps: 0,
        t: 0.0,
    };
    // a panic in the physics or the geometry ends the run like any failure
    let outcome = match crate::io::guard::catch(|| state.go(model, go_on)) {
        Ok(outcome) => outcome,
        Err(message) => Outcome::Failed {
            step: state.samples.len(),
            t: state.t,
            cause: format!("internal error on the input {}: {message}", model.file.display()),
        },
    };
    let monitor = state.monitor.take().map(Monitor::finish).unwrap_or_default();
    let cutting = match (state.cutting.take(), &model.rock) {
        (Some(c), Some(rock)) => Some(c.finish(rock, state.t)),
        _ => None,
    };
    let loads = state.loads.take().map(Loads::finish);
    let supervision = state.supervisor.take().map(|s| s.finish(state.t));
    Run { samples: state.samples, outcome, physics_steps: state.physics_steps, monitor, cutting, loads, supervision }
}

/// What the loop has gathered so far (kept when a run fails).
struct State {
    samples: Vec<Sample>,
    monitor: Option<Monitor>,
    cutting: Option<Cutting>,
    loads: Option<Loads>,
    supervisor: Option<Supervisor>,
    physics_steps: usize,
    /// Time of the last physics step, s.
    t: f64,
}

impl State {
    fn go(&mut self, model: &Model, go_on: &mut dyn FnMut(usize) -> bool) -> Outcome {
        let mut plant = match Plant::new(model) {
            Ok(plant) => plant,
            Err(e) => return Outcome::Failed { step: 0, t: 0.0, cause: e.to_string() },
        };
        let monitor = self.monitor.as_mut().expect("a monitor until the end");
        let dt = model.physics_step;
        let mut poses = Vec::with_capacity(model.robot.links.len());
        plant.link_poses_f32(&mut poses);
        // the start as placed (a shape set into the rock is in it), then the drums placed
        monitor.check_with_rock(0.0, &poses, true, rock_step(&self.cutting, [None, None]));
        if let (Some(cutting), Some(rock)) = (self.cutting.as_mut(), &model.rock) {
            cutting.place(rock, &poses);
        }
        // the controller's and the measurement's room, reused every control step
        let mut controller = ControllerState::new(model);
        let mut state = plant.read();
        for k in 0..model.control_steps {
            let t = k as f64 * model.control_period;

            // sample the plant; solve Eq. (10)
            plant.read_into(&mut state);
            let command = match self.supervisor.as_mut() {
                None => controller::command_into(model, &state, t, &mut controller),
                Some(supervisor) => {
                    supervisor.record();
                    let (now, next) = supervisor.period();
                    controller::command_at(model, &state, t, (&now, &next), &mut controller)
                }
            };
            let control = match command {
                Ok(control) => control,
                Err(e) => return Outcome::Failed { step: k, t, cause: e.to_string() },
            };
            self.samples.push(sample(model, k, t, &state.q, &state.q_dot, control));

            // hold the command for the physics steps; the rail follows its feed; check clearances
            plant.apply(&control.command);
            for i in 1..=model.substeps {
                let now = t + i as f64 * dt;
                // the feed's position at the step's start and its speed: on its feed the
                // servo's velocity is then V, and the step ends at the feed's position at
                // `now` (aimed at `now`, the position term would add a step's feed, V dt)
                let (rail, rail_speed) = match &self.supervisor {
                    None => model.reference.rail_at(now - dt),
                    Some(supervisor) => supervisor.rail_at(model, (i - 1) as f64 * dt),
                };
                plant.drive_rail(rail, rail_speed);
                // the picks' loads on the heads for this step, from the face as cut so far
                if let (Some(loads), Some(cutting), Some(rock)) = (self.loads.as_mut(), &self.cutting, &model.rock) {
                    loads.apply(rock, cutting, &mut plant, &poses, now - dt, dt);
                }
                self.t = now;
                if let Err(e) = plant.step() {
                    return Outcome::Failed { step: k, t: now, cause: describe(&e) };
                }
                self.physics_steps += 1;
                if let Some(loads) = self.loads.as_mut() {
                    loads.record(now, dt, plant.efforts(), plant.resting());
                }
                plant.link_poses_f32(&mut poses);
                let closing = i == model.substeps;
                let drums = match (self.cutting.as_mut(), &model.rock) {
                    (Some(cutting), Some(rock)) => cutting.cut(rock, &poses, closing),
                    _ => [None, None],
                };
                // the monitor at the control step's end, and between once a shape has moved
                // `clearance.check_spacing` since its last check
                let spacing = model.clearance.check_spacing as f32;
                if closing || spacing <= 0.0 || monitor.moved_since_check(&poses) >= spacing {
                    monitor.check_with_rock(now, &poses, closing, rock_step(&self.cutting, drums));
                }
            }
            if let Some(cutting) = self.cutting.as_mut() {
                cutting.end_control_step(k + 1, t + model.control_period);
            }
            if let Some(loads) = self.loads.as_mut() {
                loads.end_control_step();
            }
            if let Some(supervisor) = self.supervisor.as_mut() {
                let sample = self.loads.as_ref().and_then(Loads::last_sample);
                let end = t + model.control_period;
                let mut ahead = |arm_motion, into: &mut Vec<_>| match &self.cutting {
                    Some(cutting) => load_ahead(model, cutting, &poses, arm_motion, end, into),
                    None => false,
                };
                let clearance = monitor.last_sample();
                if let Err(cause) = supervisor.end_control_step(model, end, sample, &mut ahead, clearance, &plant) {
                    go_on(k + 1);
                    return Outcome::Deadlock { step: k + 1, t: self.t, cause };
                }
                if supervisor.plan_done() {
                    go_on(k + 1);
                    return Outcome::Completed;
                }
            }
            // (every control step is told, the last too; the last is never stopped)
            if !go_on(k + 1) && k + 1 < model.control_steps {
                return Outcome::Failed { step: k + 1, t: self.t, cause: STOPPED.into() };
            }
        }
        Outcome::Completed
    }
}

/// The rock as the monitor sees it at a check.
fn rock_step(cutting: &Option<Cutting>, drums: [Option<f64>; 2]) -> Option<RockStep<'_>> {
    cutting.as_ref().map(|c| RockStep { face: c.face(), drums })
}

fn describe(e: &PlantError) -> String {
    e.to_string()
}

fn sample(model: &Model, step: usize, t: f64, q: &[f64], q_dot: &[f64], c: &ControlStep) -> Sample {
    let v3 = |v: &rapier3d::na::Vector3<f64>| [v.x, v.y, v.z];
    let heads = head_poses(&model.robot, q).map(|p| v3(&p.translation.vector));
    let heads_desired = head_poses(&model.robot, &c.target.q).map(|p| v3(&p.translation.vector));
    Sample {
        step,
        t,
        q: JointValues::from_slice(q),
        q_dot: JointValues::from_slice(q_dot),
        q_desired: JointValues::from_slice(&c.target.q),
        q_dot_command: JointValues::from_slice(&c.command.q_dot),
        relative_desired: v3(&c.desired.position),
        relative_measured: v3(&c.measured.position),
        error: std::array::from_fn(|i| c.error[i]),
        position_error: c.position_error(),
        min_singular_value: c.min_singular_value,
        rate_scale: c.rate_scale,
        heads,
        heads_desired,
    }
}
