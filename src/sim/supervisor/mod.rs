//! (the drives' loads and the monitor's nearest arm–arm pair at each control step's end)
//! ⇒ the plan's clocks over the next control step: the feed governor's rate, the guard's
//! holds, their episodes, and the clocks' lag behind the plan.
//!
//! The loop owns a `Supervisor` in a supervised run (`supervisor.governor` or
//! `supervisor.guard` set). Each control step the controller reads the plan where the
//! clocks stand and where they will stand at the period's end; the rail's servo follows
//! the rail's clock within the period. The governor's one rate drives every clock. With
//! `clocks: PerArm` the guard stops the held arm's clock, and the rail's while either arm
//! is held; with `Shared`, a hold would stop both arms and ends the run instead.

pub mod governor;
pub mod guard;

use rapier3d::na::{DVector, Matrix6xX, Vector3, Vector6};

use crate::robot::kinematics::{Kinematics, head_poses};
use crate::robot::{Arm, Pose};
use crate::sim::loads::lateral_line_period;
use crate::sim::loads::{LoadAhead, LoadSample};
use crate::sim::model::{Model, Supervision};
use crate::sim::monitor::{ClearanceSample, Other};
use crate::sim::plant::{Plant, pose_to_f64};
use crate::sim::trajectory::{JointTarget, PlanTimes};

use governor::{Cause, Governor, Reading};
use guard::{Approach, Decision, Guard};

/// The supervisor's record of one control step, at its start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupervisionSample {
    /// The plan's clocks (rail, left, right), s.
    pub plan_times: [f64; 3],
    /// The governor's rate over the coming period (1 without a governor).
    pub rate: f64,
    /// The governor's load at the control step that ended (load over its set-point).
    pub load: f64,
    /// Each arm's clock held over the coming period (left, right).
    pub held: [bool; 2],
}

/// What a supervision episode was.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SupervisionKind {
    /// The governor held the rate below its fastest, for this cause (its peak's).
    GovernorLimit(Cause),
    /// The guard held this arm (0 left, 1 right).
    GuardHold { arm: usize },
}

/// One episode of the supervisor: consecutive control steps of one kind.
#[derive(Clone, Debug, PartialEq)]
pub struct SupervisionEvent {
    pub kind: SupervisionKind,
    /// First and last control step's time, s.
    pub start: f64,
    pub end: f64,
    /// For the governor: its lowest rate; for the guard: the pair's least distance, m.
    pub extreme: f64,
    /// What set it off, in words.
    pub cause: String,
}

/// Everything the supervisor recorded in a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SupervisionReport {
    /// One a control step.
    pub samples: Vec<SupervisionSample>,
    /// Episodes, by start time.
    pub events: Vec<SupervisionEvent>,
    /// The plan's end, s (what the clocks run to).
    pub plan_end: f64,
    /// When every clock reached the plan's end, s (`None`: not within the run).
    pub cycle_time: Option<f64>,
    /// Each clock's lag behind the run's time at its end (rail, left, right), s.
    pub lag: [f64; 3],
}

/// A supervised run's clocks, governor and guard.
pub struct Supervisor {
    governor: Option<Governor>,
    guard: Option<Guard>,
    period: f64,
    /// Where the clocks stop (`Supervision::plan_end`).
    stop_at: Option<f64>,
    /// The governor's load at the last control step's end.
    load: f64,
    /// The clocks now (rail, left, right), s.
    clocks: [f64; 3],
    held: [bool; 2],
    rated: [Option<f64>; 2],
    /// Each arm's readings over the last control periods that cover its drum's line
    /// period, newest first.
    recent: [Vec<Reading>; 2],
    /// The joints' names, column order.
    joints: Vec<String>,
    /// The columns whose efforts load each arm (its own and the shared, the rail's).
    arm_joints: [Vec<usize>; 2],
    /// Room for the plan at a clock, and for the governor's look ahead.
    target: JointTarget,
    ahead: Vec<LoadAhead>,
    /// The governor's episode under way, and the guard's.
    open: [Option<SupervisionEvent>; 2],
    report: SupervisionReport,
}

impl Supervisor {
    /// The supervisor of `model`'s run, its clocks at 0.
    pub fn new(model: &Model, supervision: &Supervision) -> Supervisor {
        let spec = &supervision.spec;
        let drum = |arm: usize| model.rock.as_ref().and_then(|r| r.drums[arm].as_ref());
        let rated = [0, 1].map(|arm| drum(arm).map(|d| d.cutter.power()));
        let recent = [0, 1].map(|arm| {
            let line = drum(arm).map_or(0.0, |d| lateral_line_period(&d.cutter));
            let none = Reading { load: 0.0, cause: Cause::Power { arm } };
            vec![none; ((line / model.control_period).ceil() as usize).clamp(1, 1 << 12)]
        });
        let chains = &model.robot.chains;
        let arm_joints = [0, 1].map(|arm| {
            (0..model.robot.ndofs())
                .filter(|&d| {
                    let in_branch = |a: usize| chains.branches[a].iter().any(|s| s.dof == d);
                    in_branch(arm) || !in_branch(1 - arm)
                })
                .collect()
        });
        let plan_end = supervision.plan_end.unwrap_or_else(|| model.reference.duration());
        let mut target = JointTarget::zeros(model.robot.ndofs());
        let governor =
            spec.governor.map(|g| Governor::new(g, model.control_period, fastest_speeds(model, plan_end, &mut target)));
        Supervisor {
            governor,
            guard: spec.guard.map(|g| Guard::new(g, spec.clocks)),
            period: model.control_period,
            stop_at: supervision.plan_end,
            load: 0.0,
            clocks: [0.0; 3],
            held: [false; 2],
            rated,
            recent,
            joints: model.robot.dofs.iter().map(|d| d.name.clone()).collect(),
            arm_joints,
            target,
            ahead: Vec::with_capacity(model.substeps),
            open: [None, None],
            report: SupervisionReport { plan_end, ..SupervisionReport::default() },
        }
    }

    /// Each clock's rate over the coming period (rail, left, right).
    fn rates(&self) -> [f64; 3] {
        let rate = self.governor.as_ref().map_or(1.0, Governor::rate);
        let arm = |a: usize| if self.held[a] { 0.0 } else { rate };
        let rail = if self.held.iter().any(|&h| h) { 0.0 } else { rate };
        [rail, arm(0), arm(1)]
    }

    /// Where the plan stands now and at the end of the coming period.
    pub fn period(&self) -> (PlanTimes, PlanTimes) {
        let rates = self.rates();
        let times = |c: [f64; 3]| PlanTimes {
            rail: c[0],
            arms: [c[1], c[2]],
            rail_rate: rates[0],
            arm_rates: [rates[1], rates[2]],
        };
        let next = std::array::from_fn(|i| self.clocks[i] + rates[i] * self.period);
        (times(self.clocks), times(next))
    }

    /// The rail's planned position (m) and speed (m/s) `elapsed` s into the period.
    pub fn rail_at(&self, model: &Model, elapsed: f64) -> (f64, f64) {
        let rate = self.rates()[0];
        let (position, speed) = model.reference.rail_at(self.clocks[0] + rate * elapsed);
        (position, speed * rate)
    }

    /// Records the period that starts now (call before stepping it).
    pub fn record(&mut self) {
        let rate = self.governor.as_ref().map_or(1.0, Governor::rate);
        let sample = SupervisionSample { plan_times: self.clocks, rate, load: self.load, held: self.held };
        self.report.samples.push(sample);
    }

    /// Closes the period that ended at `t`: the clocks move on, the governor reads the
    /// loads of the period (the drums' peak demanded power, the joints' peak utilisation)
    /// and looks ahead (`ahead(arm, motion)`: what the arm's drum would take on the face as
    /// it stands, moved so), the guard reads the monitor's last closing check; `Err` with
    /// the cause if a hold cannot end.
    pub fn end_control_step(
        &mut self,
        model: &Model,
        t: f64,
        loads: Option<&LoadSample>,
        ahead: &mut LookAheadFn<'_>,
        clearance: Option<&ClearanceSample>,
        plant: &Plant,
    ) -> Result<(), String> {
        let rates = self.rates();
        for (clock, rate) in self.clocks.iter_mut().zip(rates) {
            *clock += rate * self.period;
            if let Some(end) = self.stop_at {
                *clock = clock.min(end);
            }
        }
        let mut load = 0.0;
        let motion = self.governor.is_some().then(|| planned_motion(model, &self.clocks, &mut self.target));
        if let (Some(governor), Some(motion)) = (self.governor.as_mut(), motion) {
            let now = match loads {
                Some(sample) => {
                    let power = sample.heads.map(|h| h.peak_demanded_power);
                    governor.readings(power, self.rated, &sample.utilisation, &self.arm_joints)
                }
                None => governor.readings([0.0; 2], [None; 2], &[], &self.arm_joints),
            };
            // each arm's highest over the last line period: its picks' pattern repeats once
            // a line period, and its power and its joints' efforts with it
            let readings: [Reading; 2] = std::array::from_fn(|arm| {
                let recent = &mut self.recent[arm];
                recent.rotate_right(1);
                if let Some(newest) = recent.first_mut() {
                    *newest = now[arm];
                }
                recent.iter().copied().fold(now[arm], |a, b| if b.load > a.load { b } else { a })
            });
            let reading = if readings[1].load > readings[0].load { readings[1] } else { readings[0] };
            load = reading.load;
            let look = loads.map(|sample| LookAhead::new(model, plant, sample, governor));
            let samples = &mut self.ahead;
            let mut ahead = |arm: usize, rate: f64| {
                let look = look.as_ref()?;
                let (v, w) = motion[arm];
                let moved = (v.map(|x| x * rate), w.map(|x| x * rate));
                ahead((arm, moved), samples).then(|| look.load(arm, samples, self.rated[arm], &self.arm_joints[arm]))
            };
            governor.step(readings.map(|r| r.load), motion.map(|m| speed(&m)), &mut ahead);
            let limiting = governor.limiting();
            let rate = governor.rate();
            let cause = match reading.cause {
                Cause::Power { arm } => {
                    format!("{} drum's demanded power at {:.2} of its set-point", guard::side(arm), reading.load)
                }
                Cause::Effort { dof } => format!("{} effort at {:.2} of its set-point", self.joints[dof], reading.load),
            };
            self.episode(0, limiting, t, SupervisionKind::GovernorLimit(reading.cause), rate, cause);
        }
        if let Some(guard) = self.guard.as_mut() {
            // no arm-arm pair measured exactly at this check: a hold stands, none starts
            let Some(pair) = clearance.and_then(|c| approach(c, plant)) else {
                self.closed(t, load);
                return Ok(());
            };
            let clearance = guard.clearance();
            self.held = [false; 2];
            match guard.step(t, &pair) {
                Decision::Clear => self.episode(1, false, t, SupervisionKind::GuardHold { arm: 0 }, 0.0, String::new()),
                Decision::Hold { arm, .. } => {
                    self.held[arm] = true;
                    let cause = pair.describe(clearance);
                    self.episode(1, true, t, SupervisionKind::GuardHold { arm }, pair.distance, cause);
                }
                Decision::Deadlock(cause) => return Err(cause),
            }
        }
        self.closed(t, load);
        Ok(())
    }

    /// Keeps the governor's load of the step that ended at `t` and notes when every clock
    /// reached the plan's end.
    fn closed(&mut self, t: f64, load: f64) {
        self.load = load;
        let done = self.clocks.iter().all(|&c| c >= self.report.plan_end);
        if done && self.report.cycle_time.is_none() {
            self.report.cycle_time = Some(t);
        }
    }

    /// Whether the run is over: every clock has stopped at the plan's end (a run without
    /// a set duration).
    pub fn plan_done(&self) -> bool {
        self.stop_at.is_some() && self.report.cycle_time.is_some()
    }

    /// Opens, extends or closes the episode in slot `slot` (0 governor, 1 guard).
    fn episode(&mut self, slot: usize, on: bool, t: f64, kind: SupervisionKind, value: f64, cause: String) {
        let same = self.open[slot].as_ref().is_some_and(|e| one_episode(e.kind, kind));
        if (!on || !same)
            && let Some(e) = self.open[slot].take()
        {
            self.report.events.push(e);
        }
        if !on {
            return;
        }
        match &mut self.open[slot] {
            Some(e) => {
                e.end = t;
                if value < e.extreme {
                    (e.extreme, e.kind, e.cause) = (value, kind, cause);
                }
            }
            open @ None => *open = Some(SupervisionEvent { kind, start: t, end: t, extreme: value, cause }),
        }
    }

    /// The run's record, open episodes closed, the lags at time `t`.
    pub fn finish(mut self, t: f64) -> SupervisionReport {
        for slot in 0..2 {
            if let Some(e) = self.open[slot].take() {
                self.report.events.push(e);
            }
        }
        self.report.events.sort_by(|a, b| a.start.total_cmp(&b.start));
        self.report.lag = self.clocks.map(|c| t - c);
        self.report
    }
}

/// Whether two control steps' kinds continue one episode: the governor's whatever its
/// cause, the guard's while it holds the same arm.
fn one_episode(a: SupervisionKind, b: SupervisionKind) -> bool {
    match (a, b) {
        (SupervisionKind::GovernorLimit(_), SupervisionKind::GovernorLimit(_)) => true,
        (SupervisionKind::GuardHold { arm: x }, SupervisionKind::GuardHold { arm: y }) => x == y,
        _ => false,
    }
}

/// The nearest arm–arm pair of a closing check, with each point's speed towards the
/// other (`None`: no arm–arm pair measured exactly).
fn approach(sample: &ClearanceSample, plant: &Plant) -> Option<Approach> {
    let closest = sample.closest[0].as_ref()?;
    let Other::Link(other) = closest.other else { return None };
    let (a, b) = (closest.point, closest.other_point);
    let line = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let length = (line[0] * line[0] + line[1] * line[1] + line[2] * line[2]).sqrt();
    let dot = |v: [f64; 3]| (v[0] * line[0] + v[1] * line[1] + v[2] * line[2]) / length;
    let (va, _) = plant.link_velocity(closest.link, a);
    let (vb, _) = plant.link_velocity(other, b);
    let towards = if length > 0.0 { [dot(va), -dot(vb)] } else { [0.0, 0.0] };
    Some(Approach { distance: closest.distance, towards })
}

/// What the look-ahead needs to turn a drum's loads ahead into its arm's load: the arms'
/// Jacobians where they stand, and each joint's effort with the rock's mean wrench of the
/// period taken out (what its drive holds besides the rock).
struct LookAhead {
    jacobians: [Matrix6xX<f64>; 2],
    heads: [Vector3<f64>; 2],
    /// Each joint's effort besides the rock, N or N·m, and its limit.
    besides: Vec<f64>,
    limits: Vec<f64>,
    power_set_point: f64,
    effort_set_point: f64,
}

impl LookAhead {
    fn new(model: &Model, plant: &Plant, sample: &LoadSample, governor: &Governor) -> LookAhead {
        let kinematics = Kinematics::at(&model.robot, &plant.read().q);
        let jacobians = [Arm::Left, Arm::Right].map(|arm| kinematics.arm_jacobian(arm));
        let heads = kinematics.heads.map(|h| h.translation.vector);
        let mut poses = Vec::with_capacity(model.robot.links.len());
        plant.link_poses_f32(&mut poses);
        // the drives hold τ = τ_besides − Jᵀ W: the rock's mean wrench W taken out
        let mut besides: Vec<f64> = sample.efforts.iter().copied().collect();
        for arm in 0..2 {
            let h = &sample.heads[arm];
            let held = Self::held(&jacobians[arm], heads[arm], h.force, h.torque, drum_centre(model, &poses, arm));
            for (b, x) in besides.iter_mut().zip(held.iter()) {
                *b += x;
            }
        }
        let (power_set_point, effort_set_point) = governor.set_points();
        LookAhead {
            jacobians,
            heads,
            besides,
            limits: model.robot.dofs.iter().map(|d| d.limits.effort).collect(),
            power_set_point,
            effort_set_point,
        }
    }

    /// Jᵀ [F; M at the head centre] for the rock's force and torque about the drum centre.
    fn held(
        jacobian: &Matrix6xX<f64>,
        head: Vector3<f64>,
        force: [f64; 3],
        torque: [f64; 3],
        centre: Vector3<f64>,
    ) -> DVector<f64> {
        let f = Vector3::from(force);
        let m = Vector3::from(torque) + (centre - head).cross(&f);
        jacobian.transpose() * Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
    }

    /// The arm's load (over its set-point) at its drum's loads ahead: the highest over the
    /// physics steps of its power over the drive's and its joints' efforts over their limits.
    fn load(&self, arm: usize, samples: &[LoadAhead], rated: Option<f64>, joints: &[usize]) -> f64 {
        samples.iter().fold(0.0f64, |most, s| {
            let mut load = rated.filter(|p| *p > 0.0).map_or(0.0, |p| s.demanded_power / p / self.power_set_point);
            let held = Self::held(&self.jacobians[arm], self.heads[arm], s.force, s.torque, s.centre.into());
            for &d in joints {
                let limit = self.limits.get(d).copied().unwrap_or(0.0);
                if limit > 0.0 {
                    load = load.max((self.besides[d] - held[d]).abs() / limit / self.effort_set_point);
                }
            }
            most.max(load)
        })
    }
}

/// Where arm `arm`'s drum centre is, at the physics' link poses `poses` (W, m; its tip
/// without a drum).
fn drum_centre(model: &Model, poses: &[rapier3d::math::Pose], arm: usize) -> Vector3<f64> {
    let local = model.rock.as_ref().and_then(|r| r.drums[arm].as_ref()).map_or(Pose::identity(), |d| d.local);
    poses.get(model.robot.tips[arm]).map_or(Vector3::zeros(), |p| (pose_to_f64(p) * local).translation.vector)
}

/// A drum's planned motion over a control period at the plan's timing: its centre's mean
/// velocity (m/s) and its mean angular velocity (rad/s), W.
pub type Motion = ([f64; 3], [f64; 3]);

/// The loop's look ahead for the governor: what arm `arm`'s drum would take moved so, one
/// entry a physics step of the coming period, into the room given; false without a drum.
pub type LookAheadFn<'a> = dyn FnMut((usize, Motion), &mut Vec<LoadAhead>) -> bool + 'a;

/// Each drum's planned motion with the rail and the arms at the plan times `clocks` (rail,
/// left, right): its travel over the next control period of the plan (a head without a
/// drum: its tip's).
fn planned_motion(model: &Model, clocks: &[f64; 3], target: &mut JointTarget) -> [Motion; 2] {
    let period = model.control_period;
    let at = |c: [f64; 3]| PlanTimes { rail: c[0], arms: [c[1], c[2]], rail_rate: 1.0, arm_rates: [1.0, 1.0] };
    let drums = |target: &JointTarget| {
        let heads = head_poses(&model.robot, &target.q);
        [0, 1].map(|arm| match model.rock.as_ref().and_then(|r| r.drums[arm].as_ref()) {
            Some(d) => heads[arm] * d.local,
            None => heads[arm],
        })
    };
    model.reference.at_times_into(&at(*clocks), target);
    let now = drums(target);
    model.reference.at_times_into(&at(clocks.map(|c| c + period)), target);
    let next = drums(target);
    [0, 1].map(|arm| {
        let v = (next[arm].translation.vector - now[arm].translation.vector) / period;
        let w = (next[arm].rotation * now[arm].rotation.inverse()).scaled_axis() / period;
        (v.into(), w.into())
    })
}

/// A motion's speed, m/s.
fn speed(motion: &Motion) -> f64 {
    motion.0.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Each drum's fastest planned speed over the plan up to `plan_end` (s), m/s.
fn fastest_speeds(model: &Model, plan_end: f64, target: &mut JointTarget) -> [f64; 2] {
    let steps = (plan_end / model.control_period).ceil() as usize;
    (0..=steps).fold([0.0f64; 2], |most, k| {
        let t = k as f64 * model.control_period;
        let v = planned_motion(model, &[t; 3], target).map(|m| speed(&m));
        [most[0].max(v[0]), most[1].max(v[1])]
    })
}
