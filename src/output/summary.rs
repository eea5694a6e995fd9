//! `Run` ⇒ `Summary`: the figures a run is judged by, beside the paper's.
//!
//! Only what the simulation determines goes in (no wall-clock time, no date), so two
//! runs of the same scenario give the same bytes. summary.json reads back into a
//! `Summary` (the sweep's merge judges its runs by the report's checks that way); the
//! `paper` block, the same for every run, is not read but set.

use std::collections::BTreeMap;

use serde::{Deserialize, Deserializer, Serialize};

use crate::robot::JointKind;
use crate::scenario::{JacobianAt, Mode, NullSpace};
use crate::sim::model::Model;
use crate::sim::monitor::EventKind;
use crate::sim::{Outcome, Run};

/// |e_p| below which the relative position counts as converged, m.
pub const CONVERGENCE_THRESHOLD_M: f64 = 0.02;

/// Control steps after which the joint RMSEs are taken (the paper's "after the
/// tracking stabilises"; its figures show convergence within 100 steps).
pub const RMSE_FROM_STEP: usize = 100;

/// The paper's own figures for its mode-2 run (Sec. 5.3, Table 3).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PaperFigures {
    pub convergence_steps: &'static str,
    pub relative_error_after_convergence_m: f64,
    pub joint_rmse: BTreeMap<&'static str, f64>,
    pub tracking_time_s: f64,
    pub note: &'static str,
}

impl PaperFigures {
    /// Table 3 and the figures of Sec. 5.3 and 6.
    pub fn table_3() -> PaperFigures {
        PaperFigures {
            convergence_steps: "within 50 to 100",
            relative_error_after_convergence_m: 0.01837,
            joint_rmse: [
                ("q2", 0.0032),
                ("q3", 0.0149),
                ("a3", 0.0136),
                ("q5", 0.0053),
                ("q6", 0.0127),
                ("a6", 0.0125),
            ]
            .into_iter()
            .collect(),
            tracking_time_s: 47.0,
            note: "the paper's kinematic simulation (no physics), minimum-norm solution, rail as a virtual link",
        }
    }
}

/// Why a run stopped early.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    pub step: usize,
    pub t: f64,
    pub cause: String,
}

pub use crate::sim::clock::{on_step, step_time};

/// The figures of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub scenario: String,
    /// The `--set PATH=VALUE` overrides the run was made with, in order (a sweep run:
    /// its parameters); empty for the file as it is.
    pub overrides: Vec<String>,
    /// "completed" or "failed".
    pub status: String,
    pub failure: Option<Failure>,
    /// "mode1" or "mode2".
    pub mode: String,
    /// "track_plan" or "minimum_norm".
    pub null_space: String,
    /// "midpoint" or "start".
    pub jacobian_at: String,
    pub control_period_s: f64,
    pub physics_step_s: f64,
    pub physics_steps: usize,
    pub control_steps: usize,
    pub sim_time_s: f64,
    pub convergence_threshold_m: f64,
    /// First control step after which |e_p| stays below the threshold (`null`: never).
    pub convergence_step: Option<usize>,
    /// Largest |e_p| from the convergence step on, m.
    pub max_relative_error_after_convergence_m: Option<f64>,
    /// Largest |e_p| from control step 100 on, m.
    pub max_relative_error_after_step_100_m: Option<f64>,
    /// Largest rotation error from control step 100 on, rad.
    pub max_rotation_error_after_step_100_rad: Option<f64>,
    /// Control step from which the RMSEs are taken.
    pub rmse_from_step: usize,
    /// RMSE of q_d − q per arm joint over the control steps from `rmse_from_step` on
    /// (rad, m), keyed by the paper's symbols for the DACR's six arm joints, by joint
    /// name otherwise.
    pub joint_rmse: BTreeMap<String, f64>,
    /// Smallest singular value of J_R over the run (infinite, written `null`, for a run
    /// that failed before its first control step).
    #[serde(deserialize_with = "null_as_infinity")]
    pub min_singular_value: f64,
    /// Smallest factor the arm rates were scaled by for the velocity limits (1: never).
    pub min_rate_scale: f64,
    /// The monitor's clearances, m.
    pub clearance_arm_arm_m: f64,
    pub clearance_arm_wall_m: f64,
    /// Smallest distance between a left-arm and a right-arm link, m, when and between which.
    pub min_arm_arm_distance_m: Option<f64>,
    pub min_arm_arm_time_s: Option<f64>,
    pub min_arm_arm_pair: Option<[String; 2]>,
    /// Smallest distance between an arm (or carriage) link and a laneway surface or the
    /// rock ahead of the face, m, when and which. With a rock the cutting drums are left
    /// out: they cut the walls as they cut the face (overbreak, in `cutting`), so the
    /// figure is the rest of the arms', the tube behind each drum included.
    pub min_arm_wall_distance_m: Option<f64>,
    pub min_arm_wall_time_s: Option<f64>,
    pub min_arm_wall_pair: Option<[String; 2]>,
    /// Smallest distance between an arm link and the platform (rail, carriage) or a link
    /// of its own arm it is not jointed to, m, when and which (at the arm–arm clearance).
    pub min_arm_platform_distance_m: Option<f64>,
    pub min_arm_platform_time_s: Option<f64>,
    pub min_arm_platform_pair: Option<[String; 2]>,
    /// Episodes of each kind (events.csv has one row each).
    pub collision_count: usize,
    pub proximity_count: usize,
    pub cutting_count: usize,
    /// The thickest layer a drum removed in one physics step, m (at most the drum's own
    /// extent along x).
    pub max_cutting_depth_m: Option<f64>,
    /// What the drums cut and the section they left, with a rock.
    pub cutting: Option<CuttingSummary>,
    /// The earliest collision.
    pub first_collision: Option<FirstCollision>,
    /// Physics steps checked, exact parry queries and shape casts made by the monitor.
    pub monitor_checks: usize,
    pub monitor_queries: usize,
    pub monitor_sweeps: usize,
    #[serde(skip_deserializing, default = "PaperFigures::table_3")]
    pub paper: PaperFigures,
    /// The picks' loads, the drives' efforts and the overloads, with a rock and `loads` on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loads: Option<crate::output::loads::LoadsSummary>,
    /// The governed clocks and the guard's holds, in a supervised run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub supervision: Option<crate::output::supervision::SupervisionSummary>,
}

/// A number that serde_json wrote as `null` because it was not finite: here only ever +∞.
fn null_as_infinity<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(deserializer)?.unwrap_or(f64::INFINITY))
}

/// The rock's figures of a run: excavation and forming quality.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CuttingSummary {
    /// x of the initial face plane in the world frame, m.
    pub face_x_m: f64,
    /// Edge of the face's height-field cells, m.
    pub cell_m: f64,
    /// Rock removed in all, m³ (the face's whole removal), and by the heads' cuts by
    /// material (the strata's names).
    pub removed_volume_m3: f64,
    pub removed_by_material_m3: BTreeMap<String, f64>,
    /// Of the removal, the rock the drums were set into where they started, cleared without
    /// a step (none where they start clear of the face, as planned cycles do), m³.
    pub set_in_rock_m3: f64,
    /// Of it, coal (materials named coal) and other rock, m³.
    pub coal_volume_m3: f64,
    pub rock_volume_m3: f64,
    /// Mass removed, t.
    pub removed_mass_t: f64,
    /// What each head cut (left, right), m³.
    pub removed_per_head_m3: [f64; 2],
    /// The sustained rates of the cycle repeated: the rail's advance over the run after its
    /// sump, m, and that per hour, m/h, which a repeated cycle takes the face forward at;
    /// the section as cut at the station (`cut_area_m2`) times it, m³/h. None where the
    /// rail does not advance (mode 1).
    pub advance_m: f64,
    pub advance_m_per_h: Option<f64>,
    pub excavation_rate_m3_per_h: Option<f64>,
    /// This run from a flat face, its sump included: what its heads cut over the simulated
    /// time, m³/h, and how far the face advanced (the median removal over the design
    /// section's cells), m.
    pub first_cycle_rate_m3_per_h: f64,
    pub first_cycle_face_advance_m: f64,
    /// Whether these rates were cut within the drives' limits: true where the loads ran
    /// with no overload episode, false where a drive or a joint overloaded (the cut is the
    /// path's geometry, not what the machine could take), None where the loads were off.
    pub rates_within_limits: Option<bool>,
    /// Forming quality at the station x (m, world frame): the rock left inside the design
    /// section (underbreak) and taken outside it (overbreak): area m², the largest
    /// thickness m (depth inside, or beyond, the outline) and where (y, z) m.
    /// All None where nothing is cut open at the station: a face the drums did not cut
    /// has no forming quality (not the whole section as underbreak).
    pub station_x_m: f64,
    /// The thickest underbreak the scenario's rock allows (`rock.underbreak_tolerance`;
    /// `dacr plan` writes its passes' cusp), m, if it states one.
    pub underbreak_tolerance_m: Option<f64>,
    pub underbreak_area_m2: Option<f64>,
    pub underbreak_max_m: Option<f64>,
    pub underbreak_at_m: Option<[f64; 2]>,
    pub overbreak_area_m2: Option<f64>,
    pub overbreak_max_m: Option<f64>,
    pub overbreak_at_m: Option<[f64; 2]>,
    /// The deepest ridge of rock the passes leave on the face (along each column of the
    /// design section), m, and the face's whole relief (greatest minus least removal over
    /// the cut cells), m; None where nothing is cut open at the station.
    pub scallop_height_m: Option<f64>,
    pub face_relief_m: Option<f64>,
    /// Area cut open at the station and the design section's area, m².
    pub cut_area_m2: f64,
    pub design_area_m2: f64,
}

/// When the sump ended (s, the run's time) and where the rail's plan clock stood at the
/// run's end `time`: the run's own time without a supervisor.
fn rail_clock(model: &Model, run: &Run, time: f64) -> (f64, f64) {
    let sump = model.reference.sump_time();
    let Some(supervision) = &run.supervision else { return (sump.min(time), time) };
    let clock = time - supervision.lag[0];
    let period = model.control_period;
    let sump_end = supervision.samples.iter().position(|s| s.plan_times[0] >= sump).map_or(time, |k| k as f64 * period);
    (sump_end.min(time), clock)
}

impl CuttingSummary {
    fn of(model: &Model, run: &Run, loads: Option<&crate::output::loads::LoadsSummary>) -> Option<CuttingSummary> {
        let (rock, c) = (model.rock.as_ref()?, run.cutting.as_ref()?);
        let materials = rock.model.strata().materials();
        let mut by_material = BTreeMap::new();
        for (m, &v) in materials.iter().zip(&c.by_material) {
            *by_material.entry(m.name.clone()).or_insert(0.0) += v;
        }
        let is_coal = |name: &str| name.eq_ignore_ascii_case("coal");
        let coal: f64 = materials.iter().zip(&c.by_material).filter(|(m, _)| is_coal(&m.name)).map(|(_, v)| v).sum();
        let removed = c.face.removed_volume();
        let time = run.samples.len() as f64 * model.control_period;
        let per_hour = |v: f64, seconds: f64| if seconds > 0.0 { v / seconds * 3600.0 } else { 0.0 };
        let q = &c.quality;
        let grid = rock.model.grid();
        // the rail's advance after the sump: the cycle repeated takes the face as far; a
        // supervised rail follows its own clock, so its plan is read there
        let (sump_end, rail_clock) = rail_clock(model, run, time);
        let (end, _) = model.reference.rail_at(rail_clock);
        let (after_sump, _) = model.reference.rail_at(model.reference.sump_time().min(rail_clock));
        let advance = (end - after_sump).max(0.0);
        let advancing = model.mode == crate::scenario::Mode::Mode2 && model.reference.rail_speed > 0.0;
        let advance_per_hour = advancing.then(|| per_hour(advance, time - sump_end));
        // a section is formed only where the drums cut it open at the station
        let formed = q.cut_area > 0.0;
        Some(CuttingSummary {
            face_x_m: grid.x0,
            cell_m: grid.cell,
            removed_volume_m3: removed,
            removed_by_material_m3: by_material,
            set_in_rock_m3: c.set_in_rock,
            coal_volume_m3: coal,
            rock_volume_m3: c.by_material.iter().sum::<f64>() - coal,
            removed_mass_t: c.samples.iter().flatten().map(|h| h.mass).sum::<f64>() / 1000.0,
            removed_per_head_m3: [0, 1].map(|a| c.samples.iter().map(|h| h[a].volume).sum()),
            advance_m: advance,
            advance_m_per_h: advance_per_hour,
            excavation_rate_m3_per_h: advance_per_hour.map(|a| a * q.cut_area),
            first_cycle_rate_m3_per_h: per_hour(removed - c.set_in_rock, time),
            first_cycle_face_advance_m: q.advance,
            rates_within_limits: loads.map(|l| l.overload_count == 0),
            station_x_m: q.station,
            underbreak_tolerance_m: model.scenario.rock.as_ref().and_then(|r| r.underbreak_tolerance),
            underbreak_area_m2: formed.then_some(q.underbreak.area),
            underbreak_max_m: formed.then_some(q.underbreak.largest),
            underbreak_at_m: q.underbreak.at.filter(|_| formed).map(|(y, z)| [y, z]),
            overbreak_area_m2: formed.then_some(q.overbreak.area),
            overbreak_max_m: formed.then_some(q.overbreak.largest),
            overbreak_at_m: q.overbreak.at.filter(|_| formed).map(|(y, z)| [y, z]),
            scallop_height_m: formed.then_some(q.scallop),
            face_relief_m: formed.then_some(q.relief),
            cut_area_m2: q.cut_area,
            design_area_m2: q.design_area,
        })
    }
}

/// The earliest collision of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FirstCollision {
    pub time_s: f64,
    pub link: String,
    pub other: String,
    /// Deepest penetration in that episode (negative), m.
    pub distance_m: f64,
}

impl Summary {
    /// The summary of a run of `model`.
    pub fn of(model: &Model, run: &Run) -> Summary {
        let samples = &run.samples;
        let errors: Vec<f64> = samples.iter().map(|s| s.position_error).collect();
        let completed = run.outcome == Outcome::Completed;
        let convergence_step = if completed && !errors.is_empty() {
            let last_bad = errors.iter().rposition(|&e| e >= CONVERGENCE_THRESHOLD_M);
            match last_bad {
                None => Some(0),
                Some(k) if k + 1 < errors.len() => Some(k + 1),
                Some(_) => None,
            }
        } else {
            None
        };
        let max_from = |from: usize, f: &dyn Fn(&crate::sim::Sample) -> f64| {
            samples.get(from..).filter(|s| !s.is_empty()).map(|s| s.iter().map(f).fold(0.0, f64::max))
        };
        let rotation = |s: &crate::sim::Sample| (s.error[3].powi(2) + s.error[4].powi(2) + s.error[5].powi(2)).sqrt();
        let m = &run.monitor;
        let labels = joint_labels(model);
        let mut joint_rmse = BTreeMap::new();
        if let Some(tail) = samples.get(RMSE_FROM_STEP..).filter(|s| !s.is_empty()) {
            for (d, label) in labels {
                let sum: f64 = tail.iter().map(|s| (s.q_desired[d] - s.q[d]).powi(2)).sum();
                joint_rmse.insert(label, (sum / tail.len() as f64).sqrt());
            }
        }
        let (status, failure) = match &run.outcome {
            Outcome::Completed => ("completed".to_string(), None),
            Outcome::Failed { step, t, cause } => {
                let failure = Failure { step: *step, t: on_step(*t, model.physics_step), cause: cause.clone() };
                ("failed".to_string(), Some(failure))
            }
            Outcome::Deadlock { step, t, cause } => {
                let failure = Failure { step: *step, t: on_step(*t, model.physics_step), cause: cause.clone() };
                ("deadlock".to_string(), Some(failure))
            }
        };
        // times of the physics, on its steps
        let time = |t: f64| on_step(t, model.physics_step);
        let loads = crate::output::loads::LoadsSummary::of(model, run);
        Summary {
            scenario: model.name.clone(),
            overrides: Vec::new(),
            status,
            failure,
            mode: match model.mode {
                Mode::Mode1 => "mode1",
                Mode::Mode2 => "mode2",
            }
            .to_string(),
            null_space: match model.controller.null_space {
                NullSpace::TrackPlan => "track_plan",
                NullSpace::MinimumNorm => "minimum_norm",
            }
            .to_string(),
            jacobian_at: match model.controller.jacobian_at {
                JacobianAt::Midpoint => "midpoint",
                JacobianAt::Start => "start",
            }
            .to_string(),
            control_period_s: model.control_period,
            physics_step_s: model.physics_step,
            physics_steps: run.physics_steps,
            control_steps: samples.len(),
            sim_time_s: step_time(run.physics_steps, model.physics_step),
            convergence_threshold_m: CONVERGENCE_THRESHOLD_M,
            convergence_step,
            max_relative_error_after_convergence_m: convergence_step.and_then(|k| max_from(k, &|s| s.position_error)),
            max_relative_error_after_step_100_m: max_from(RMSE_FROM_STEP, &|s| s.position_error),
            max_rotation_error_after_step_100_rad: max_from(RMSE_FROM_STEP, &rotation),
            rmse_from_step: RMSE_FROM_STEP,
            joint_rmse,
            min_singular_value: samples.iter().map(|s| s.min_singular_value).fold(f64::INFINITY, f64::min),
            min_rate_scale: samples.iter().map(|s| s.rate_scale).fold(1.0, f64::min),
            clearance_arm_arm_m: model.clearance.arm_arm,
            clearance_arm_wall_m: model.clearance.arm_wall,
            min_arm_arm_distance_m: m.min_arm_arm.as_ref().map(|c| c.distance),
            min_arm_arm_time_s: m.min_arm_arm.as_ref().map(|c| time(c.t)),
            min_arm_arm_pair: m.min_arm_arm.as_ref().map(|c| [c.link.clone(), c.other.clone()]),
            min_arm_wall_distance_m: m.min_arm_wall.as_ref().map(|c| c.distance),
            min_arm_wall_time_s: m.min_arm_wall.as_ref().map(|c| time(c.t)),
            min_arm_wall_pair: m.min_arm_wall.as_ref().map(|c| [c.link.clone(), c.other.clone()]),
            min_arm_platform_distance_m: m.min_arm_platform.as_ref().map(|c| c.distance),
            min_arm_platform_time_s: m.min_arm_platform.as_ref().map(|c| c.t),
            min_arm_platform_pair: m.min_arm_platform.as_ref().map(|c| [c.link.clone(), c.other.clone()]),
            collision_count: m.count(EventKind::Collision),
            proximity_count: m.count(EventKind::Proximity),
            cutting_count: m.count(EventKind::Cutting),
            max_cutting_depth_m: run
                .cutting
                .as_ref()
                .and_then(|c| c.samples.iter().flatten().map(|h| h.depth).filter(|&d| d > 0.0).reduce(f64::max)),
            cutting: CuttingSummary::of(model, run, loads.as_ref()),
            first_collision: m.first_collision().map(|e| FirstCollision {
                time_s: time(e.start),
                link: e.link.clone(),
                other: e.other.clone(),
                distance_m: e.distance,
            }),
            monitor_checks: m.checks,
            monitor_queries: m.queries,
            monitor_sweeps: m.sweeps,
            paper: PaperFigures::table_3(),
            loads,
            supervision: crate::output::supervision::SupervisionSummary::of(model, run),
        }
    }
}

impl Summary {
    /// This summary with the overrides its run was made with.
    pub fn with_overrides(mut self, overrides: &[String]) -> Summary {
        self.overrides = overrides.to_vec();
        self
    }
}

/// (column, label) of each arm joint: the paper's symbols (q2, q3, a3, q5, q6, a6) when
/// each arm is revolute, revolute, prismatic; the joint names otherwise.
pub fn joint_labels(model: &Model) -> Vec<(usize, String)> {
    let robot = &model.robot;
    let arm_dofs: Vec<usize> = (0..robot.ndofs()).filter(|&d| robot.dofs[d].arm.is_some()).collect();
    let kinds: Vec<JointKind> = arm_dofs.iter().map(|&d| robot.dofs[d].kind).collect();
    use JointKind::{Prismatic as P, Revolute as R};
    if kinds == [R, R, P, R, R, P] {
        arm_dofs.into_iter().zip(["q2", "q3", "a3", "q5", "q6", "a6"]).map(|(d, l)| (d, l.to_string())).collect()
    } else {
        arm_dofs.into_iter().map(|d| (d, robot.dofs[d].name.clone())).collect()
    }
}
