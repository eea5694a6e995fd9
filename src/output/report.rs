//! (`Model`, `Run`, `Summary`) ⇒ `report.html`: one self-contained page per run.
//!
//! The page opens on the answer (each figure beside its limit, [`answer`]), then holds the
//! outcome, the checks the run is judged by (pass or fail), its key figures beside the
//! paper's, the 3-D replay, the monitor's episodes and the run's SVG figures inline. It
//! opens from `file://` with no network: the replay is `viewer/dist/replay.min.js`
//! (three.js, its MIT licence in the bundle's header) compiled into the binary and pasted
//! into the page, with the run's data beside it: the JSON document of `viewer/FORMAT.md`
//! (format 1), gzipped and in base64.
//!
//! The replay data: every link's collision shapes from the URDF (the drums marked),
//! posed at every control step by the forward kinematics of the measured joints; the
//! laneway and the face; the planned head paths of the whole plan and the measured ones;
//! the closest arm–arm and arm–wall pairs at every step; the episodes. Positions and
//! distances are rounded to 0.1 mm, quaternions to 1e-5, as FORMAT.md says; times are
//! the samples' own. A run of more than [`MAX_REPLAY_STEPS`] control steps is shown at
//! every n-th step, so that the page stays a size a browser opens.
//!
//! Nothing here can fail but the writing: a figure that cannot be drawn is named in the
//! page in its place.

use std::fmt::Write as _;

use serde::Serialize;

use crate::io::html::{self, Cell};
use crate::io::plot::PlotError;
use crate::output::summary::Summary;
use crate::robot::kinematics::{head_poses, link_poses};
use crate::robot::{Arm, Geometry, Pose};
use crate::scenario::SectionShape;
use crate::sim::Run;
use crate::sim::laneway;
use crate::sim::model::Model;
use crate::sim::monitor::{Between, EventKind, Other};
use crate::sim::supervisor::SupervisionKind;
use crate::sim::supervisor::guard::side;

/// The replay viewer (three.js 0.187.0 and dacr's replay, minified; MIT), pasted into
/// every report as it is. `viewer/build.sh` refuses a bundle holding `</script`,
/// `<script` or `<!--`, so it needs no escaping.
pub const REPLAY_JS: &str = include_str!("../../viewer/dist/replay.min.js");

/// The file name of the report in an output folder.
pub const FILE_NAME: &str = "report.html";

/// Most control steps the replay holds; a longer run is shown at every n-th step (the
/// smallest n that keeps it within this), about 3 MB of JSON for the DACR (0.8 MB as the
/// page holds it): the planned 5.2 x 4 m cycle (29,657 steps) at every 12th step.
pub const MAX_REPLAY_STEPS: usize = 2_500;

/// Control steps within which |e_p| must have converged (the paper's "within 50 to 100").
pub const CONVERGENCE_WITHIN_STEPS: f64 = 100.0;

/// Most episodes listed in the page's table (all of them are in events.csv and in the replay).
pub const MAX_EPISODE_ROWS: usize = 500;

/// The replay document of `viewer/FORMAT.md`, format 1.
#[derive(Clone, Debug, Serialize)]
pub struct Replay {
    pub format: u32,
    pub title: String,
    /// The shown control steps' times, s.
    pub times: Vec<f64>,
    pub links: Vec<ReplayLink>,
    /// Per shown step, `[x, y, z, qx, qy, qz, qw]` of every link in `links` order.
    pub poses: Vec<Vec<f64>>,
    pub laneway: Option<ReplayLaneway>,
    pub face: Option<ReplayFace>,
    pub paths: Paths,
    pub closest: ClosestPairs,
    /// Link names in `links` order, then the laneway's surfaces as the monitor names them.
    pub names: Vec<String>,
    pub episodes: Vec<Episode>,
}

/// One link and its collision shapes.
#[derive(Clone, Debug, Serialize)]
pub struct ReplayLink {
    pub name: String,
    /// `left`, `right` or `platform`.
    pub group: &'static str,
    pub shapes: Vec<ReplayShape>,
}

/// A box (full edge lengths) or a cylinder along its origin's z, in the link frame.
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ReplayShape {
    Box {
        size: [f64; 3],
        origin: [f64; 7],
        #[serde(skip_serializing_if = "std::ops::Not::not")]
        drum: bool,
    },
    Cylinder {
        radius: f64,
        length: f64,
        origin: [f64; 7],
        #[serde(skip_serializing_if = "std::ops::Not::not")]
        drum: bool,
    },
}

/// The laneway's section (the scenario's `LanewaySpec`) and the stretch of it drawn.
#[derive(Clone, Debug, Serialize)]
pub struct ReplayLaneway {
    /// `rectangular` or `arched`.
    pub shape: &'static str,
    pub center_y: f64,
    pub width: f64,
    pub wall_height: f64,
    pub arch_rise: f64,
    pub floor: f64,
    pub x_range: [f64; 2],
}

/// The rock face: the plane x = `x`, and (once the rock model cuts it) the cut surface
/// as a grid of depths with the frames that deepen it.
#[derive(Clone, Debug, Serialize)]
pub struct ReplayFace {
    pub x: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grid: Option<FaceGrid>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub frames: Vec<FaceFrame>,
}

/// The face's cells: cell (iy, iz) has index iy + ny·iz, its lower corner at
/// (y0 + iy·cell, z0 + iz·cell), m.
#[derive(Clone, Debug, Serialize)]
pub struct FaceGrid {
    pub y0: f64,
    pub z0: f64,
    pub cell: f64,
    pub ny: usize,
    pub nz: usize,
}

/// The cells that changed by time `t` and their new depths beyond the face, mm.
#[derive(Clone, Debug, Serialize)]
pub struct FaceFrame {
    pub t: f64,
    pub cells: Vec<usize>,
    pub depth: Vec<i64>,
}

/// Head centres, flat `x, y, z` per step.
#[derive(Clone, Debug, Serialize)]
pub struct Paths {
    pub planned: ArmPaths,
    pub measured: ArmPaths,
}

#[derive(Clone, Debug, Serialize)]
pub struct ArmPaths {
    pub left: Vec<f64>,
    pub right: Vec<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct ClosestPairs {
    pub arm_arm: Closest,
    /// Without a laneway: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arm_wall: Option<Closest>,
}

/// Per shown step: the closest points (6 numbers), the signed distance and the pair
/// (indices into `names`); `null` where the monitor computed no exact distance.
#[derive(Clone, Debug, Serialize)]
pub struct Closest {
    pub points: Vec<f64>,
    pub distance: Vec<Option<f64>>,
    pub pair: Vec<Option<[usize; 2]>>,
}

/// One of the monitor's episodes, or of the supervisor's (`governor`: the rate held below
/// its fastest, `a` "both", `b` the cause, no distance; `hold`: the guard held arm `a`,
/// `b` the cause, the pair's least distance).
#[derive(Clone, Debug, Serialize)]
pub struct Episode {
    pub kind: &'static str,
    pub between: &'static str,
    pub a: String,
    pub b: String,
    pub start: f64,
    pub end: f64,
    pub min_distance: Option<f64>,
}

/// A length rounded to 0.1 mm (and −0 written as 0).
fn mm10(v: f64) -> f64 {
    ((v * 1e4).round() / 1e4) + 0.0
}

/// A quaternion component rounded to 1e-5.
fn q5(v: f64) -> f64 {
    ((v * 1e5).round() / 1e5) + 0.0
}

/// `[x, y, z, qx, qy, qz, qw]` of a pose, rounded, with qw ≥ 0.
fn pose7(pose: &Pose) -> [f64; 7] {
    let t = pose.translation.vector;
    let q = rapier3d::na::UnitQuaternion::from_rotation_matrix(&pose.rotation);
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    [mm10(t.x), mm10(t.y), mm10(t.z), q5(s * q.i), q5(s * q.j), q5(s * q.k), q5(s * q.w)]
}

/// Every n-th control step shown, for `steps` control steps.
pub fn stride(steps: usize) -> usize {
    steps.div_ceil(MAX_REPLAY_STEPS).max(1)
}

/// A shape as the viewer draws it: boxes and cylinders as they are; a capsule as the
/// cylinder that holds it and a sphere as a cylinder as long as it is wide (the format
/// has no round ends).
fn shape(geometry: &Geometry, origin: [f64; 7], drum: bool) -> ReplayShape {
    match *geometry {
        Geometry::Box { size } => ReplayShape::Box { size: [size.x, size.y, size.z].map(mm10), origin, drum },
        Geometry::Cylinder { radius, length } => {
            ReplayShape::Cylinder { radius: mm10(radius), length: mm10(length), origin, drum }
        }
        Geometry::Capsule { radius, length } => {
            ReplayShape::Cylinder { radius: mm10(radius), length: mm10(length + 2.0 * radius), origin, drum }
        }
        Geometry::Sphere { radius } => {
            ReplayShape::Cylinder { radius: mm10(radius), length: mm10(2.0 * radius), origin, drum }
        }
    }
}

/// The radius of a sphere about the shape's centre that holds it, m.
fn reach(geometry: &Geometry) -> f64 {
    match *geometry {
        Geometry::Box { size } => 0.5 * size.norm(),
        Geometry::Cylinder { radius, length } => radius.hypot(0.5 * length),
        Geometry::Capsule { radius, length } => radius + 0.5 * length,
        Geometry::Sphere { radius } => radius,
    }
}

/// The rock face of the replay. Today the plane of the scenario's `laneway.face`; the
/// rock model adds the cut surface here, as `grid` and `frames`.
fn face(model: &Model, run: &Run, shown: &[f64]) -> Option<ReplayFace> {
    let rock = model.rock.as_ref()?;
    let x = rock.model.grid().x0;
    let Some(cut) = &run.cutting else { return Some(ReplayFace { x, grid: None, frames: Vec::new() }) };
    let f = &cut.frames;
    let grid = FaceGrid { y0: f.y0, z0: f.z0, cell: f.cell, ny: f.ny, nz: f.nz };
    Some(ReplayFace { x, grid: Some(grid), frames: face_at_shown_times(&f.frames, shown, f.ny * f.nz) })
}

/// The face's frames as the replay shows them: every frame up to a shown time merged into
/// one at that time, each cell at its last depth (the face at each shown step is the one
/// cut by then, as before; a long run shown at every n-th step carries one frame a shown
/// step instead of one a cut). Frames after the last shown time keep their own times.
fn face_at_shown_times(frames: &[(f64, Vec<u32>, Vec<u32>)], shown: &[f64], cells: usize) -> Vec<FaceFrame> {
    let mut merged = Vec::new();
    let mut depth: Vec<Option<i64>> = vec![None; cells];
    let mut touched: Vec<usize> = Vec::new();
    let mut bucket: Option<(usize, f64)> = None;
    let flush = |merged: &mut Vec<FaceFrame>, touched: &mut Vec<usize>, depth: &mut Vec<Option<i64>>, at: f64| {
        let mut cells = std::mem::take(touched);
        cells.sort_unstable();
        let depths: Vec<i64> = cells.iter().map(|&c| depth[c].take().unwrap_or(0)).collect();
        if !cells.is_empty() {
            merged.push(FaceFrame { t: at, cells, depth: depths });
        }
    };
    for (t, frame_cells, frame_depth) in frames {
        // the first shown time at or after the frame (to the step's rounding)
        let k = shown.partition_point(|&s| s < *t - 1e-9);
        let at = shown.get(k).copied().unwrap_or(*t);
        match bucket {
            Some((b, bt)) if b == k && (k < shown.len() || bt == *t) => {}
            Some((_, bt)) => flush(&mut merged, &mut touched, &mut depth, bt),
            None => {}
        }
        bucket = Some((k, at));
        for (&c, &d) in frame_cells.iter().zip(frame_depth) {
            let c = c as usize;
            if c < cells {
                if depth[c].is_none() {
                    touched.push(c);
                }
                depth[c] = Some(d as i64);
            }
        }
    }
    if let Some((_, at)) = bucket {
        flush(&mut merged, &mut touched, &mut depth, at);
    }
    merged
}

/// The replay document of a run.
pub fn replay(model: &Model, run: &Run) -> Replay {
    let robot = &model.robot;
    let every = stride(model.control_steps.max(run.samples.len()));
    let shown: Vec<&crate::sim::Sample> = run.samples.iter().step_by(every).collect();

    // the links and their shapes, the drums marked
    let links: Vec<ReplayLink> = robot
        .links
        .iter()
        .enumerate()
        .map(|(l, link)| {
            let drum = Arm::BOTH.into_iter().find(|a| robot.tips[a.index()] == l).and_then(|a| robot.drums[a.index()]);
            ReplayLink {
                name: link.name.clone(),
                group: link.arm.map_or("platform", Arm::name),
                shapes: link
                    .collisions
                    .iter()
                    .enumerate()
                    .map(|(k, c)| shape(&c.geometry, pose7(&c.origin), drum == Some(k)))
                    .collect(),
            }
        })
        .collect();

    // every link posed by the forward kinematics of the measured joints
    let world: Vec<Vec<Pose>> = shown.iter().map(|s| link_poses(robot, &s.q)).collect();
    let poses: Vec<Vec<f64>> = world.iter().map(|p| p.iter().flat_map(pose7).collect()).collect();

    // the laneway, drawn over the stretch the machine occupies, and its surfaces' names
    let mut names: Vec<String> = robot.links.iter().map(|l| l.name.clone()).collect();
    let surfaces = model.laneway.as_ref().map(laneway::surfaces).unwrap_or_default();
    names.extend(surfaces.iter().map(|s| s.name.to_string()));
    if model.rock.is_some() {
        names.push("rock".to_string());
    }
    let laneway = model.laneway.as_ref().map(|spec| {
        let at_start = [link_poses(robot, &model.initial)];
        let all = if world.is_empty() { &at_start[..] } else { &world[..] };
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for poses in all {
            for (link, pose) in robot.links.iter().zip(poses) {
                for c in &link.collisions {
                    let x = (pose * c.origin).translation.vector.x;
                    let r = reach(&c.geometry);
                    (lo, hi) = (lo.min(x - r), hi.max(x + r));
                }
            }
        }
        if !lo.is_finite() {
            (lo, hi) = (-1.0, 1.0);
        }
        if let Some(face) = spec.face {
            hi = hi.max(face);
        }
        ReplayLaneway {
            shape: match spec.shape {
                SectionShape::Rectangular => "rectangular",
                SectionShape::Arched => "arched",
            },
            center_y: spec.center_y,
            width: spec.width,
            wall_height: spec.wall_height,
            arch_rise: spec.arch_rise,
            floor: spec.floor,
            x_range: [mm10(lo - 1.0), mm10(hi + 1.0)],
        }
    });

    // the head paths: the whole plan, and what was measured
    let flat = |points: &mut Vec<f64>, p: &[f64; 3]| points.extend(p.iter().map(|&v| mm10(v)));
    let mut planned = ArmPaths { left: Vec::new(), right: Vec::new() };
    for k in (0..model.control_steps.max(run.samples.len())).step_by(every) {
        let heads = match run.samples.get(k) {
            Some(s) => s.heads_desired,
            None => head_poses(robot, &model.reference.at(k as f64 * model.control_period).q).map(|p| {
                let v = p.translation.vector;
                [v.x, v.y, v.z]
            }),
        };
        flat(&mut planned.left, &heads[0]);
        flat(&mut planned.right, &heads[1]);
    }
    let mut measured = ArmPaths { left: Vec::new(), right: Vec::new() };
    for s in &shown {
        flat(&mut measured.left, &s.heads[0]);
        flat(&mut measured.right, &s.heads[1]);
    }

    // the closest pair of each kind at each shown step
    let closest = |between: Between| {
        let mut out = Closest { points: Vec::new(), distance: Vec::new(), pair: Vec::new() };
        for s in &shown {
            let at = run.monitor.series.get(s.step).and_then(|c| c.closest[between as usize].as_ref());
            let other = at.and_then(|c| match c.other {
                Other::Surface("rock") => Some(robot.links.len() + surfaces.len()),
                Other::Surface(name) => surfaces.iter().position(|s| s.name == name).map(|i| robot.links.len() + i),
                Other::Link(link) => Some(link),
            });
            match (at, other) {
                (Some(c), Some(other)) => {
                    out.points.extend(c.point.iter().chain(&c.other_point).map(|&v| mm10(v)));
                    out.distance.push(Some(mm10(c.distance)));
                    out.pair.push(Some([c.link, other]));
                }
                _ => {
                    out.points.extend([f64::NAN; 6]);
                    out.distance.push(None);
                    out.pair.push(None);
                }
            }
        }
        out
    };
    let closest = ClosestPairs {
        arm_arm: closest(Between::ArmArm),
        arm_wall: model.laneway.is_some().then(|| closest(Between::ArmWall)),
    };

    let episodes = run
        .monitor
        .events
        .iter()
        .map(|e| Episode {
            kind: e.kind.name(),
            between: e.between.name(),
            a: e.link.clone(),
            b: e.other.clone(),
            start: e.start,
            end: e.end,
            min_distance: Some(mm10(e.distance)),
        })
        .chain(run.supervision.iter().flat_map(|r| &r.events).map(|e| {
            let (kind, a, min_distance) = match e.kind {
                SupervisionKind::GovernorLimit(_) => ("governor", "both", None),
                SupervisionKind::GuardHold { arm } => ("hold", side(arm), Some(mm10(e.extreme))),
            };
            // an episode's last control step lasts a period
            let end = e.end + model.control_period;
            Episode { kind, between: "arm_arm", a: a.into(), b: e.cause.clone(), start: e.start, end, min_distance }
        }))
        .collect();

    Replay {
        format: 1,
        title: model.name.clone(),
        times: shown.iter().map(|s| s.t).collect(),
        links,
        poses,
        laneway,
        face: face(model, run, &shown.iter().map(|s| s.t).collect::<Vec<_>>()),
        paths: Paths { planned, measured },
        closest,
        names,
        episodes,
    }
}

/// How a check judges the figure it reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rule {
    /// The figure must be at least this.
    AtLeast(f64),
    /// The figure must be at most this.
    AtMost(f64),
    /// A count that must be zero.
    Zero,
    /// A text that must be this.
    Is(&'static str),
}

/// The figure a check reads off a summary.
#[derive(Clone, Debug, PartialEq)]
pub enum Figure {
    /// A number; `None`: not measured (neither pass nor fail).
    Number(Option<f64>),
    /// A count (of episodes).
    Count(usize),
    /// A text.
    Text(String),
    /// What never happened (|e_p| never converged): fails, saying "never".
    Never,
}

/// A check's reading of one summary: the figure, the rule it is held to, its unit.
#[derive(Clone, Debug, PartialEq)]
pub struct Reading {
    pub figure: Figure,
    pub rule: Rule,
    pub unit: &'static str,
}

impl Reading {
    /// A distance or error, m, against a rule.
    fn metres(figure: Option<f64>, rule: Rule) -> Reading {
        Reading { figure: Figure::Number(figure), rule, unit: "m" }
    }

    /// A count of episodes that must be zero.
    fn none_of(count: usize) -> Reading {
        Reading { figure: Figure::Count(count), rule: Rule::Zero, unit: "" }
    }
}

/// One row of the pass/fail table: its name, and what it reads off the typed summary,
/// `None` where the check does not apply to the run (the underbreak of a run whose drums
/// cut nothing, the overloads of a run without loads). The rows read `Summary`'s fields,
/// so a renamed or moved figure is a compile error, not a row left out.
#[derive(Clone, Copy, Debug)]
pub struct Check {
    pub name: &'static str,
    pub read: fn(&Summary) -> Option<Reading>,
}

/// The checks a run is judged by, in the order shown.
pub const CHECKS: &[Check] = &[
    Check {
        name: "run completed",
        read: |s| Some(Reading { figure: Figure::Text(s.status.clone()), rule: Rule::Is("completed"), unit: "" }),
    },
    Check {
        name: "arm–arm clearance",
        read: |s| Some(Reading::metres(s.min_arm_arm_distance_m, Rule::AtLeast(s.clearance_arm_arm_m))),
    },
    Check {
        name: "arm–platform clearance",
        read: |s| Some(Reading::metres(s.min_arm_platform_distance_m, Rule::AtLeast(s.clearance_arm_arm_m))),
    },
    // without a laneway: not measured
    Check {
        name: "arm–wall clearance",
        read: |s| Some(Reading::metres(s.min_arm_wall_distance_m, Rule::AtLeast(s.clearance_arm_wall_m))),
    },
    Check { name: "collisions", read: |s| Some(Reading::none_of(s.collision_count)) },
    Check {
        name: "tracking: |e_p| converged within 100 control steps",
        read: |s| {
            let figure = s.convergence_step.map_or(Figure::Never, |k| Figure::Number(Some(k as f64)));
            Some(Reading { figure, rule: Rule::AtMost(CONVERGENCE_WITHIN_STEPS), unit: "steps" })
        },
    },
    Check {
        name: "tracking: max |e_p| after step 100",
        read: |s| Some(Reading::metres(s.max_relative_error_after_step_100_m, Rule::AtMost(s.convergence_threshold_m))),
    },
    // the rock left inside the design section, no thicker than the scenario's tolerance
    // (a plan's: the cusp its passes may leave) or else the ridges the passes leave on the
    // face, where the drums cut
    Check {
        name: "underbreak",
        read: |s| {
            let cut = s.cutting.as_ref().filter(|c| c.removed_volume_m3 > 0.0)?;
            let limit = cut.underbreak_tolerance_m.or(cut.scallop_height_m)?;
            Some(Reading::metres(cut.underbreak_max_m, Rule::AtMost(limit)))
        },
    },
    // with the loads on: the picks never demand more than a drum's drive gives, and no
    // joint's drive is at its effort limit (episodes, as in events.csv)
    Check {
        name: "drum drive overloads",
        read: |s| s.loads.as_ref().map(|l| Reading::none_of(l.drive_overload_count)),
    },
    Check {
        name: "joints at their effort limit",
        read: |s| s.loads.as_ref().map(|l| Reading::none_of(l.effort_limit_count)),
    },
];

/// A check applied to a summary.
#[derive(Clone, Debug, PartialEq)]
pub struct Verdict {
    pub name: &'static str,
    /// The value as shown.
    pub value: String,
    /// The rule as shown (`≥ 0.2 m`).
    pub limit: String,
    /// `None`: not measured.
    pub pass: Option<bool>,
}

fn number_text(v: f64, unit: &str) -> String {
    let text = if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{v}")
    } else {
        // four decimals, trailing zeros left out (0.2, 0.167, 0.0047)
        let fixed = format!("{v:.4}");
        fixed.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    if unit.is_empty() { text } else { format!("{text} {unit}") }
}

impl Reading {
    /// The reading judged: its value and rule as shown, and whether it passes.
    fn judge(&self, name: &'static str) -> Verdict {
        let limit = match self.rule {
            Rule::AtLeast(b) => format!("≥ {}", number_text(b, self.unit)),
            Rule::AtMost(b) => format!("≤ {}", number_text(b, self.unit)),
            Rule::Zero => "0".to_string(),
            Rule::Is(want) => want.to_string(),
        };
        let (value, pass) = match (&self.figure, self.rule) {
            (Figure::Number(None), _) => ("—".to_string(), None),
            (Figure::Never, _) => ("never".to_string(), Some(false)),
            (Figure::Text(text), Rule::Is(want)) => (text.clone(), Some(text == want)),
            (Figure::Text(text), _) => (text.clone(), Some(false)),
            (Figure::Count(n), rule) => (n.to_string(), Some(rule == Rule::Zero && *n == 0)),
            (Figure::Number(Some(x)), rule) => {
                let pass = match rule {
                    Rule::AtLeast(b) => *x >= b,
                    Rule::AtMost(b) => *x <= b,
                    Rule::Zero => *x == 0.0,
                    Rule::Is(_) => false,
                };
                (number_text(*x, self.unit), Some(pass))
            }
        };
        Verdict { name, value, limit, pass }
    }
}

/// The checks that apply to a run, judged, in [`CHECKS`] order.
pub fn checks(summary: &Summary) -> Vec<Verdict> {
    CHECKS.iter().filter_map(|check| (check.read)(summary).map(|reading| reading.judge(check.name))).collect()
}

/// The outcome in one line, as `dacr scenario` says it.
pub fn outcome_line(summary: &Summary) -> String {
    let clearances = match &summary.first_collision {
        Some(c) => {
            format!("{} collision(s), first at {:.2} s: {} / {}", summary.collision_count, c.time_s, c.link, c.other)
        }
        None => format!(
            "no collision, {} proximity event(s), min arm–arm {}",
            summary.proximity_count,
            summary.min_arm_arm_distance_m.map_or("—".into(), |d| format!("{d:.3} m"))
        ),
    };
    match &summary.failure {
        None => {
            let converged = match summary.convergence_step {
                Some(k) => format!("converged at step {k}"),
                None => "did not converge".to_string(),
            };
            let tail = summary
                .max_relative_error_after_step_100_m
                .map(|e| format!(", max |e_p| after step 100 {e:.4} m"))
                .unwrap_or_default();
            format!(
                "completed {} control steps ({:.1} s simulated, {} physics steps); {converged}{tail}; {clearances}{}{}",
                summary.control_steps,
                summary.sim_time_s,
                summary.physics_steps,
                cutting_outcome(summary),
                beyond_the_pick_data(summary)
            )
        }
        Some(f) => format!(
            "FAILED at control step {} (t = {:.2} s): {}; the {} control steps before it are shown; {clearances}",
            f.step, f.t, f.cause, summary.control_steps
        ),
    }
}

/// What a run with a rock cut and within which limits, as a tail of the outcome line ("" without
/// a rock): the removed volume and sustained rate (said to be kinematic without the loads,
/// or beyond the drives' limits where they overloaded), the forming quality (or that the
/// drums cut nothing open), and with the loads the drums' peak power beside their drives',
/// the highest joint utilisation and the overload episodes.
pub fn cutting_outcome(summary: &Summary) -> String {
    let Some(cut) = &summary.cutting else { return String::new() };
    let mut text = format!("; cut {:.2} m³", cut.removed_volume_m3);
    if let Some(rate) = cut.excavation_rate_m3_per_h.filter(|_| cut.cut_area_m2 > 0.0) {
        let judged = match cut.rates_within_limits {
            Some(true) => "",
            Some(false) => ", beyond the drives' limits",
            None => ", kinematic: the loads were off",
        };
        text += &format!(", {rate:.0} m³/h sustained{judged}");
    }
    match (cut.underbreak_area_m2, cut.underbreak_max_m, cut.overbreak_area_m2, cut.overbreak_max_m) {
        (Some(under), Some(under_max), Some(over), Some(over_max)) => {
            let ridge = cut.scallop_height_m.map_or(String::new(), |s| format!(" (ridges {s:.3} m)"));
            text += &format!(
                ", underbreak {under:.3} m² at most {under_max:.3} m{ridge}, overbreak {over:.3} m² at most {over_max:.3} m"
            );
        }
        _ => text += ", nothing cut open at the station",
    }
    if let Some(loads) = &summary.loads {
        let share = |h: &&crate::output::loads::HeadLoadSummary| h.peak_power_w / h.drive_power_w;
        if let Some(drum) = loads.heads.iter().max_by(|a, b| share(a).total_cmp(&share(b))) {
            text += &format!("; drums at most {:.0} of {:.0} kW", drum.peak_power_w / 1e3, drum.drive_power_w / 1e3);
        }
        let joint = loads.joints.iter().max_by(|a, b| a.1.peak_utilisation.total_cmp(&b.1.peak_utilisation));
        if let Some((name, j)) = joint {
            text += &format!(", joints at most {:.2} of their limits ({name})", j.peak_utilisation);
        }
        text += &format!(", {} overload(s)", loads.overload_count);
    }
    text
}

/// Where the run asked the pick model beyond the data it rests on, as a tail of the outcome
/// line ("" where it did not): the strengths and chips, summary.json's `loads.pick_model`.
fn beyond_the_pick_data(summary: &Summary) -> String {
    let Some(loads) = &summary.loads else { return String::new() };
    let model = &loads.pick_model;
    if model.extrapolated.is_empty() {
        return String::new();
    }
    if model.model != "calibrated" {
        return format!("; the picks follow {}, a theory not calibrated to measured cutting", model.model);
    }
    let mut parts = Vec::new();
    let [lo, hi] = model.calibrated_ucs_mpa;
    let met = loads.heads.iter().filter(|h| h.share_beyond_strengths > 0.0).filter_map(|h| h.ucs_range_mpa);
    let (weakest, strongest) = met.fold((f64::INFINITY, 0.0f64), |(a, b), [l, h]| (a.min(l), b.max(h)));
    if weakest.is_finite() {
        let range = if (strongest - weakest).abs() < 0.05 {
            format!("{weakest:.0}")
        } else {
            format!("{weakest:.0}–{strongest:.0}")
        };
        parts.push(format!("rock of {range} MPa (calibrated on {lo:.0}–{hi:.0})"));
    }
    let deepest =
        loads.heads.iter().filter(|h| h.share_beyond_depth > 0.0).map(|h| h.deepest_chip_m).fold(0.0, f64::max);
    if deepest > 0.0 {
        parts.push(format!("chips to {:.1} mm (tested to {:.1})", deepest * 1e3, model.tested_depth_m * 1e3));
    }
    let body = loads.heads.iter().map(|h| h.share_beyond_reach).fold(0.0, f64::max);
    if body > 0.0 {
        parts.push(format!("drum bodies on the rock in {:.0} % of the cutting steps", 100.0 * body));
    }
    if model.extrapolated.iter().any(|e| e.contains("cone")) {
        parts
            .push(format!("a cone beyond the {:.0}–{:.0}° tested", model.tested_cone_deg[0], model.tested_cone_deg[1]));
    }
    format!("; pick model beyond its data: {}", parts.join(", "))
}

/// A number to four significant digits, trailing zeros trimmed (0.01837, 0.0005384, 47).
fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let text = format!("{x:.digits$}");
    if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_string() } else { text }
}

/// The run's figures beside the paper's (summary.json's `paper` block), the joints in
/// `order` first.
fn paper_rows(summary: &Summary, order: &[String]) -> Vec<Vec<Cell>> {
    let number = |x: Option<f64>| x.map_or("—".to_string(), significant);
    let paper = &summary.paper;
    let convergence = summary.convergence_step.map_or("never".to_string(), |k| k.to_string());
    let mut rows = vec![
        (
            "convergence, control step (|e_p| < 0.02 m from then on)".to_string(),
            convergence,
            paper.convergence_steps.to_string(),
        ),
        (
            "max |e_p| after convergence, m".to_string(),
            number(summary.max_relative_error_after_convergence_m),
            significant(paper.relative_error_after_convergence_m),
        ),
    ];
    let mut joints: Vec<(&str, f64)> = paper.joint_rmse.iter().map(|(j, v)| (*j, *v)).collect();
    joints.sort_by_key(|(joint, _)| order.iter().position(|o| o == joint).unwrap_or(usize::MAX));
    for (joint, value) in joints {
        let mine = number(summary.joint_rmse.get(joint).copied());
        rows.push((format!("joint RMSE {joint} after step 100, rad or m"), mine, significant(value)));
    }
    rows.push(("tracking time, s".to_string(), significant(summary.sim_time_s), significant(paper.tracking_time_s)));
    rows.into_iter().map(|(n, a, b)| vec![Cell::text(n), Cell::number(a), Cell::number(b)]).collect()
}

/// The replay's part of the page: its container, data, viewer and start
/// (viewer/FORMAT.md, "Embedding").
pub fn replay_block(model: &Model, run: &Run) -> String {
    let data = replay(model, run);
    let every = stride(model.control_steps.max(run.samples.len()));
    let text = serde_json::to_string(&data).unwrap_or_else(|_| "{\"format\":1}".to_string());
    let mut block = String::with_capacity(text.len() + REPLAY_JS.len() + 512);
    if every > 1 {
        let _ = writeln!(block, "<p class=\"note\">The replay shows every {every}th control step.</p>");
    }
    block.push_str("<div id=\"dacr-replay-view\"></div>\n");
    let _ = writeln!(
        block,
        "<script type=\"application/gzip\" data-encoding=\"base64\" id=\"dacr-replay\">{}</script>",
        gzip_base64(text.as_bytes())
    );
    let _ = writeln!(block, "<script>{REPLAY_JS}</script>");
    block.push_str("<script>DacrReplay.boot();</script>\n");
    block
}

/// One figure of the report's first screen: what it is, this run's value, the limit it is
/// held to (or what it is beside), and the verdict of the check that judges it.
#[derive(Clone, Debug, PartialEq)]
pub struct AnswerTile {
    pub label: &'static str,
    pub value: String,
    pub limit: String,
    /// `None`: no check judges it.
    pub pass: Option<bool>,
}

/// The answer a run gives, for the report's first screen: with a rock what was cut, how
/// fast, how well and within which limits; then collisions, clearances and tracking.
pub fn answer(summary: &Summary, verdicts: &[Verdict]) -> Vec<AnswerTile> {
    let judged = |name: &str| verdicts.iter().find(|v| v.name == name);
    let pass = |name: &str| judged(name).and_then(|v| v.pass);
    let limit = |name: &str| judged(name).map_or(String::new(), |v| v.limit.clone());
    let metres = |d: Option<f64>| d.map_or("—".to_string(), |d| format!("{d:.3} m"));
    let mut tiles = Vec::new();
    let (collisions, first) = match &summary.first_collision {
        Some(c) => {
            (format!("{}", summary.collision_count), format!("first at {:.2} s: {} / {}", c.time_s, c.link, c.other))
        }
        None => ("none".to_string(), format!("{} proximity event(s)", summary.proximity_count)),
    };
    tiles.push(AnswerTile { label: "collisions", value: collisions, limit: first, pass: pass("collisions") });
    tiles.push(AnswerTile {
        label: "arm–arm clearance",
        value: metres(summary.min_arm_arm_distance_m),
        limit: limit("arm–arm clearance"),
        pass: pass("arm–arm clearance"),
    });
    if summary.min_arm_wall_distance_m.is_some() {
        tiles.push(AnswerTile {
            label: "arm–wall clearance",
            value: metres(summary.min_arm_wall_distance_m),
            limit: limit("arm–wall clearance"),
            pass: pass("arm–wall clearance"),
        });
    }
    tiles.push(AnswerTile {
        label: "tracking |e_p| after step 100",
        value: metres(summary.max_relative_error_after_step_100_m),
        limit: limit("tracking: max |e_p| after step 100"),
        pass: pass("tracking: max |e_p| after step 100"),
    });
    let Some(cut) = &summary.cutting else { return tiles };
    let safety = std::mem::take(&mut tiles);
    let rate = cut.excavation_rate_m3_per_h.filter(|_| cut.cut_area_m2 > 0.0);
    let (rate_text, rate_note) = match (rate, cut.rates_within_limits) {
        (Some(r), Some(true)) => (format!("{r:.0} m³/h"), "sustained, within the drives' limits".to_string()),
        (Some(r), Some(false)) => (format!("{r:.0} m³/h"), "beyond the drives' limits".to_string()),
        (Some(r), None) => (format!("{r:.0} m³/h"), "kinematic: the loads were off".to_string()),
        (None, _) => ("—".to_string(), "nothing cut open at the station".to_string()),
    };
    tiles.push(AnswerTile {
        label: "cut",
        value: format!("{:.2} m³", cut.removed_volume_m3),
        limit: format!("in {:.0} s", summary.sim_time_s),
        pass: None,
    });
    tiles.push(AnswerTile { label: "excavation rate", value: rate_text, limit: rate_note, pass: None });
    if let (Some(area), Some(max)) = (cut.underbreak_area_m2, cut.underbreak_max_m) {
        tiles.push(AnswerTile {
            label: "underbreak",
            value: format!("{area:.3} m², ≤ {max:.3} m"),
            limit: judged("underbreak").map_or(String::new(), |v| format!("thickness {}", v.limit)),
            pass: pass("underbreak"),
        });
    }
    if let (Some(area), Some(max)) = (cut.overbreak_area_m2, cut.overbreak_max_m) {
        tiles.push(AnswerTile {
            label: "overbreak",
            value: format!("{area:.3} m², ≤ {max:.3} m"),
            limit: "rock cut beyond the section".to_string(),
            pass: None,
        });
    }
    if let Some(loads) = &summary.loads {
        let share = |h: &&crate::output::loads::HeadLoadSummary| h.peak_power_w / h.drive_power_w;
        if let Some(drum) = loads.heads.iter().max_by(|a, b| share(a).total_cmp(&share(b))) {
            tiles.push(AnswerTile {
                label: "drum power, peak",
                value: format!("{:.0} kW", drum.peak_power_w / 1e3),
                limit: format!(
                    "of {:.0} kW; {} drive overload(s)",
                    drum.drive_power_w / 1e3,
                    loads.drive_overload_count
                ),
                pass: pass("drum drive overloads"),
            });
        }
        let joint = loads.joints.iter().max_by(|a, b| a.1.peak_utilisation.total_cmp(&b.1.peak_utilisation));
        if let Some((name, j)) = joint {
            tiles.push(AnswerTile {
                label: "joint effort, peak",
                value: format!("{:.2} of its limit", j.peak_utilisation),
                limit: format!("{name}; {} at the limit", loads.effort_limit_count),
                pass: pass("joints at their effort limit"),
            });
        }
    }
    tiles.extend(safety);
    tiles
}

/// The answer as the report's first screen shows it: one tile a figure.
fn answer_html(tiles: &[AnswerTile]) -> String {
    let mut out = String::from("<div class=\"answer\">");
    for t in tiles {
        let class = match t.pass {
            Some(true) => "tile pass",
            Some(false) => "tile fail",
            None => "tile",
        };
        let _ = write!(
            out,
            "<div class=\"{class}\"><b>{}</b><span class=\"v\">{}</span><span class=\"l\">{}</span></div>",
            html::escape(t.label),
            html::escape(&t.value),
            html::escape(&t.limit)
        );
    }
    out.push_str("</div>\n");
    out
}

/// The opening tag of the replay's data element, as [`replay_block`] writes it.
pub const REPLAY_DATA_OPEN: &str = "<script type=\"application/gzip\" data-encoding=\"base64\" id=\"dacr-replay\">";

/// Bytes ⇒ gzip ⇒ base64: the replay's document as the page holds it (base64 has no `<`,
/// so the text can never end its script element).
fn gzip_base64(bytes: &[u8]) -> String {
    use base64::Engine as _;
    use std::io::Write as _;
    let mut gz = flate2::write::GzEncoder::new(Vec::with_capacity(bytes.len() / 4), flate2::Compression::new(6));
    // writing to memory cannot fail
    let _ = gz.write_all(bytes);
    let packed = gz.finish().unwrap_or_default();
    base64::engine::general_purpose::STANDARD.encode(packed)
}

/// A report page ⇒ the replay's JSON document it embeds (the inverse of [`replay_block`]'s
/// encoding), or why it holds none.
pub fn replay_document(page: &str) -> Result<String, String> {
    use base64::Engine as _;
    use std::io::Read as _;
    let start = page.find(REPLAY_DATA_OPEN).ok_or("no replay data element")? + REPLAY_DATA_OPEN.len();
    let end = start + page[start..].find("</script>").ok_or("the replay data element does not end")?;
    let packed = base64::engine::general_purpose::STANDARD
        .decode(page[start..end].trim())
        .map_err(|e| format!("the replay data is not base64: {e}"))?;
    let mut text = String::new();
    flate2::read::GzDecoder::new(&packed[..])
        .read_to_string(&mut text)
        .map_err(|e| format!("the replay data is not gzipped text: {e}"))?;
    Ok(text)
}

/// The report page from its parts: the run's figures (or why they could not be drawn)
/// and its replay block.
pub fn page(
    model: &Model,
    run: &Run,
    summary: &Summary,
    figures: Result<&[(String, String)], &PlotError>,
    replay: &str,
) -> String {
    let verdicts = checks(summary);
    let failing: Vec<&str> = verdicts.iter().filter(|v| v.pass == Some(false)).map(|v| v.name).collect();
    let judged = verdicts.iter().filter(|v| v.pass.is_some()).count();
    let figure_bytes = figures.map_or(0, |f| f.iter().map(|(_, svg)| svg.len() + 256).sum());
    let mut body = String::with_capacity(replay.len() + figure_bytes + 64 * 1024);

    // the outcome and the verdict
    let _ = writeln!(body, "<h1>dacr report: {}</h1>", html::escape(&model.name));
    body.push_str(&answer_html(&answer(summary, &verdicts)));
    let verdict = if failing.is_empty() {
        format!("<p class=\"pass\">All {judged} checks pass.</p>")
    } else {
        format!(
            "<p class=\"fail\">{} of {judged} checks fail: {}.</p>",
            failing.len(),
            html::escape(&failing.join(", "))
        )
    };
    body.push_str(&verdict);
    body.push('\n');
    let _ = writeln!(body, "<p class=\"outcome\">{}</p>", html::escape(&outcome_line(summary)));

    // the replay: container, data, viewer, start
    body.push_str(replay);

    // checks, and the paper's figures
    body.push_str("<h2>Checks</h2>\n");
    let rows: Vec<Vec<Cell>> = verdicts
        .iter()
        .map(|v| {
            let result = match v.pass {
                Some(true) => Cell::class("pass", "pass"),
                Some(false) => Cell::class("FAIL", "fail"),
                None => Cell::class("not measured", "na"),
            };
            vec![Cell::text(v.name), Cell::number(&v.value), Cell::number(&v.limit), result]
        })
        .collect();
    body.push_str(&html::table(&["check", "this run", "required", "result"], &rows));
    body.push_str("<h2>Against the paper</h2>\n");
    let labels: Vec<String> = crate::output::summary::joint_labels(model).into_iter().map(|(_, l)| l).collect();
    body.push_str(&html::table(&["figure", "this run", "paper"], &paper_rows(summary, &labels)));
    let _ = writeln!(body, "<p class=\"note\">The paper: {}.</p>", html::escape(summary.paper.note));

    // the episodes
    let events = &run.monitor.events;
    let _ = writeln!(body, "<h2>Episodes ({})</h2>", events.len());
    if events.is_empty() {
        body.push_str("<p>The monitor found no episode.</p>\n");
    } else {
        let rows: Vec<Vec<Cell>> = events
            .iter()
            .take(MAX_EPISODE_ROWS)
            .map(|e| {
                vec![
                    Cell::number(format!("{:.2}", e.start)),
                    Cell::number(format!("{:.2}", e.end)),
                    match e.kind {
                        EventKind::Collision => Cell::class(e.kind.name(), "fail"),
                        _ => Cell::text(e.kind.name()),
                    },
                    Cell::text(e.between.name()),
                    Cell::text(&e.link),
                    Cell::text(&e.other),
                    Cell::number(format!("{:.4}", e.distance)),
                    Cell::number(format!("{:.2}", e.at)),
                ]
            })
            .collect();
        body.push_str(&html::table(
            &["start, s", "end, s", "kind", "between", "link", "other", "min distance, m", "at, s"],
            &rows,
        ));
        if events.len() > MAX_EPISODE_ROWS {
            let _ = writeln!(
                body,
                "<p class=\"note\">The first {MAX_EPISODE_ROWS} of {}; events.csv has them all.</p>",
                events.len()
            );
        }
    }

    // the figures
    body.push_str("<h2>Figures</h2>\n");
    match figures {
        Ok(figures) => {
            for (name, svg) in figures {
                body.push_str(&html::figure(name, svg));
            }
        }
        Err(e) => {
            let _ = writeln!(
                body,
                "<p class=\"fail\">The figures could not be drawn: {}</p>",
                html::escape(&e.to_string())
            );
        }
    }
    let _ = writeln!(
        body,
        "<p class=\"note\">dacr {}, scenario {}, robot {} ({}).</p>",
        env!("CARGO_PKG_VERSION"),
        html::escape(&model.file.display().to_string()),
        html::escape(&model.robot.name),
        html::escape(&model.robot.file.display().to_string())
    );
    html::page(&format!("dacr report: {}", model.name), &body)
}

/// Bytes a report takes, roughly, for the disk check before a run.
pub fn expected_size(model: &Model) -> usize {
    let steps = model.control_steps.min(MAX_REPLAY_STEPS);
    REPLAY_JS.len() + steps * (model.robot.links.len() * 70 + 200) + 700_000
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::output::files::report_html as html;
    use crate::scenario::Scenario;
    use crate::sim::Outcome;
    use serde_json::{Value, json};

    fn model(scenario: &str, set: &[&str]) -> Model {
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        let file = Scenario::load(&Path::new("scenarios").join(scenario), &set).unwrap();
        Model::build(&file).unwrap()
    }

    fn simulate(model: &Model) -> (Run, Summary) {
        let run = crate::sim::run(model, &mut |_| {});
        let summary = Summary::of(model, &run);
        (run, summary)
    }

    /// The replay document as the page holds it, parsed back out of the HTML.
    fn embedded(page: &str) -> Value {
        serde_json::from_str(&replay_document(page).expect("the data element")).expect("the data is JSON")
    }

    fn numbers(v: &Value) -> Vec<f64> {
        v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()
    }

    #[test]
    fn the_replay_poses_every_link_by_the_forward_kinematics_of_the_measured_joints() {
        let model = model("collision_synchronous_swing.ron", &[]);
        let (run, summary) = simulate(&model);
        let data = embedded(&html(&model, &run, &summary));
        let robot = &model.robot;
        let n = run.samples.len();
        assert_eq!(n, 2400, "240 s at 10 Hz");

        // one time and one row of 7 numbers a link per control step, the samples' own times
        let times = numbers(&data["times"]);
        assert_eq!(times, run.samples.iter().map(|s| s.t).collect::<Vec<_>>());
        assert_eq!(data["poses"].as_array().unwrap().len(), n);

        // at a spread of steps, each link's pose is the FK of that step's measured q to the
        // rounding (0.1 mm, 1e-5), and the tip links sit at the measured head centres, which
        // the run took from the compiled chains, not from link_poses
        for k in [0, 1, 23, 24, 57, 100, 159] {
            let row = numbers(&data["poses"][k]);
            assert_eq!(row.len(), 7 * robot.links.len(), "step {k}");
            let fk = link_poses(robot, &run.samples[k].q);
            for (l, pose) in fk.iter().enumerate() {
                let got = &row[7 * l..7 * l + 7];
                let name = &robot.links[l].name;
                let t = pose.translation.vector;
                for (i, want) in [t.x, t.y, t.z].into_iter().enumerate() {
                    assert!(
                        (got[i] - want).abs() <= 0.5e-4 + 1e-12,
                        "step {k}, {name}: coordinate {i} {} != {want}",
                        got[i]
                    );
                    assert_eq!(got[i], (want * 1e4).round() / 1e4 + 0.0, "step {k}, {name}: rounded to 0.1 mm");
                }
                let q = rapier3d::na::UnitQuaternion::from_rotation_matrix(&pose.rotation);
                let sign = if got[6] * q.w + got[3] * q.i + got[4] * q.j + got[5] * q.k < 0.0 { -1.0 } else { 1.0 };
                for (i, want) in [q.i, q.j, q.k, q.w].into_iter().enumerate() {
                    let want = sign * want;
                    assert!((got[3 + i] - want).abs() <= 0.5e-5 + 1e-12, "step {k}, {name}: quaternion {i}");
                }
            }
            for arm in 0..2 {
                let tip = robot.tips[arm];
                let head = run.samples[k].heads[arm];
                for i in 0..3 {
                    assert!((row[7 * tip + i] - head[i]).abs() <= 0.5e-4 + 1e-9, "step {k}: head {arm} at {head:?}");
                }
            }
        }
    }

    #[test]
    fn the_replay_holds_the_urdfs_shapes_the_paths_the_closest_pairs_and_the_episodes() {
        // the swing without its laneway and rock
        let model = model("collision_synchronous_swing.ron", &["rock=None", "laneway=None", "loads=false"]);
        let (run, summary) = simulate(&model);
        let data = embedded(&html(&model, &run, &summary));
        let robot = &model.robot;
        assert_eq!(data["format"], 1);
        assert_eq!(data["title"], "collision_synchronous_swing");

        // the links: URDF names, arm groups, shapes; the two drums marked and nothing else
        let links = data["links"].as_array().unwrap();
        assert_eq!(links.len(), robot.links.len());
        for (link, urdf) in links.iter().zip(&robot.links) {
            assert_eq!(link["name"], urdf.name.as_str());
            assert_eq!(link["shapes"].as_array().unwrap().len(), urdf.collisions.len(), "{}", urdf.name);
        }
        let group = |name: &str| links.iter().find(|l| l["name"] == name).unwrap()["group"].clone();
        assert_eq!(
            (group("carriage"), group("left_arm"), group("right_cutter")),
            (json!("platform"), json!("left"), json!("right"))
        );
        let drums: Vec<(String, Value)> = links
            .iter()
            .flat_map(|l| {
                l["shapes"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(move |s| (l["name"].as_str().unwrap().to_string(), s.clone()))
            })
            .filter(|(_, s)| s["drum"] == true)
            .collect();
        assert_eq!(drums.len(), 2, "{drums:?}");
        for (link, drum) in &drums {
            assert!(link.ends_with("_cutter"), "{link}");
            // urdf/dacr.urdf: a cylinder of radius 0.5 m and length 1 m, rpy (0, π/2, 0):
            // the quaternion (0, sin π/4, 0, cos π/4)
            assert_eq!(drum["kind"], "cylinder");
            assert_eq!((drum["radius"].as_f64(), drum["length"].as_f64()), (Some(0.5), Some(1.0)));
            let h = (0.5f64.sqrt() * 1e5).round() / 1e5;
            assert_eq!(numbers(&drum["origin"]), vec![0.0, 0.0, 0.0, 0.0, h, 0.0, h]);
        }
        assert_eq!(data["laneway"], Value::Null, "the scenario has no laneway");
        assert_eq!(data["face"], Value::Null);

        // the paths: planned and measured head centres, one point a step
        for (kind, field) in [("planned", "heads_desired"), ("measured", "heads")] {
            for (arm, side) in ["left", "right"].into_iter().enumerate() {
                let path = numbers(&data["paths"][kind][side]);
                assert_eq!(path.len(), 3 * run.samples.len(), "{kind} {side}");
                for (k, s) in run.samples.iter().enumerate() {
                    let want = if field == "heads" { s.heads[arm] } else { s.heads_desired[arm] };
                    for i in 0..3 {
                        assert!((path[3 * k + i] - want[i]).abs() <= 0.5e-4 + 1e-12, "{kind} {side} at step {k}");
                    }
                }
            }
        }

        // the closest arm–arm pair at every step, as the monitor found it
        let names: Vec<&str> = data["names"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
        assert_eq!(names, robot.links.iter().map(|l| l.name.as_str()).collect::<Vec<_>>(), "links only, no laneway");
        assert!(data["closest"].get("arm_wall").is_none());
        let arm_arm = &data["closest"]["arm_arm"];
        for (k, s) in run.samples.iter().enumerate() {
            let found = run.monitor.series[k].closest[0].as_ref();
            assert!((run.monitor.series[k].t - s.t).abs() < 1e-9, "series step {k} at the sample's time");
            match found {
                Some(c) => {
                    assert!((arm_arm["distance"][k].as_f64().unwrap() - c.distance).abs() <= 0.5e-4 + 1e-12);
                    let pair = &arm_arm["pair"][k];
                    assert_eq!(names[pair[0].as_u64().unwrap() as usize], robot.links[c.link].name, "step {k}");
                    assert_eq!(Other::Link(pair[1].as_u64().unwrap() as usize), c.other, "step {k}");
                    let points = numbers(&arm_arm["points"]);
                    let want: Vec<f64> = c.point.iter().chain(&c.other_point).copied().collect();
                    for i in 0..6 {
                        assert!((points[6 * k + i] - want[i]).abs() <= 0.5e-4 + 1e-12, "step {k}");
                    }
                }
                None => assert_eq!(arm_arm["distance"][k], Value::Null, "step {k}"),
            }
        }
        assert!(
            arm_arm["distance"].as_array().unwrap().iter().any(|d| d.as_f64().is_some_and(|d| d < 0.0)),
            "the heads interpenetrate at some step"
        );

        // the episodes are the monitor's events, in order
        let episodes = data["episodes"].as_array().unwrap();
        assert_eq!(episodes.len(), run.monitor.events.len());
        assert_eq!(run.monitor.count(EventKind::Collision), summary.collision_count);
        for (e, event) in episodes.iter().zip(&run.monitor.events) {
            assert_eq!(e["kind"], event.kind.name());
            assert_eq!(e["between"], event.between.name());
            assert_eq!(
                (e["a"].as_str().unwrap(), e["b"].as_str().unwrap()),
                (event.link.as_str(), event.other.as_str())
            );
            assert_eq!((e["start"].as_f64().unwrap(), e["end"].as_f64().unwrap()), (event.start, event.end));
            assert!((e["min_distance"].as_f64().unwrap() - event.distance).abs() <= 0.5e-4 + 1e-12);
        }
        let first = episodes.iter().find(|e| e["kind"] == "collision").unwrap();
        assert_eq!(first["start"].as_f64(), summary.first_collision.as_ref().map(|c| c.time_s));
    }

    #[test]
    fn a_laneway_gives_its_section_its_face_and_the_closest_wall_by_name() {
        let model = model("mode2.ron", &["duration=5.0"]);
        let (run, summary) = simulate(&model);
        let data = embedded(&html(&model, &run, &summary));
        let spec = model.laneway.as_ref().unwrap();
        let laneway = &data["laneway"];
        assert_eq!(laneway["shape"], "rectangular");
        for (key, want) in [
            ("width", spec.width),
            ("wall_height", spec.wall_height),
            ("floor", spec.floor),
            ("center_y", spec.center_y),
        ] {
            assert_eq!(laneway[key].as_f64(), Some(want), "{key}");
        }
        // the face: the rock's first plane at laneway.face, and its cut surface on the
        // replay's 0.1 m grid over the design section and the rock's 0.5 m margin
        let face = &data["face"];
        assert_eq!(face["x"], 7.5, "the face starts at laneway.face");
        let grid = &face["grid"];
        assert_eq!(
            (grid["cell"].as_f64(), grid["y0"].as_f64(), grid["z0"].as_f64()),
            (Some(0.1), Some(-8.5), Some(-2.4))
        );
        assert_eq!((grid["ny"].as_u64(), grid["nz"].as_u64()), (Some(170), Some(90)), "17 m x 9 m in 0.1 m cells");
        let x = numbers(&laneway["x_range"]);
        // the base box reaches 3 m behind its origin (its bounding sphere 3.13 m), and the
        // section is drawn a metre beyond the machine
        assert!(x[0] <= -4.0 && x[1] >= 6.0, "x_range {x:?}");

        // names: the links, then floor, left_wall, right_wall, roof, and the rock
        let names: Vec<&str> = data["names"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
        let links = model.robot.links.len();
        assert_eq!(&names[links..], ["floor", "left_wall", "right_wall", "roof", "rock"]);
        let arm_wall = &data["closest"]["arm_wall"];
        let mut seen = 0;
        for (k, c) in run.monitor.series.iter().take(run.samples.len()).enumerate() {
            if let Some(c) = &c.closest[Between::ArmWall as usize] {
                let pair = &arm_wall["pair"][k];
                let j = pair[1].as_u64().unwrap() as usize;
                assert!(j >= links, "step {k}: a surface, after the links");
                assert!(matches!(c.other, Other::Surface(name) if name == names[j]), "step {k}: {:?}", c.other);
                seen += 1;
            }
        }
        assert!(seen > 0, "the monitor measured the walls at some step");
    }

    #[test]
    fn a_run_that_stopped_early_shows_its_steps_and_the_whole_plan() {
        let model = model("collision_synchronous_swing.ron", &[]);
        let (mut run, _) = simulate(&model);
        let kept = 37;
        run.samples.truncate(kept);
        run.outcome = Outcome::Failed { step: kept, t: kept as f64 * 0.1, cause: "diverged".into() };
        let summary = Summary::of(&model, &run);
        let page = html(&model, &run, &summary);
        assert!(page.contains("FAILED at control step 37"), "the outcome says so");
        assert!(page.contains("<td class=\"fail\">FAIL</td>"), "run completed: FAIL");
        let data = embedded(&page);
        assert_eq!(data["times"].as_array().unwrap().len(), kept);
        assert_eq!(data["poses"].as_array().unwrap().len(), kept);
        assert_eq!(numbers(&data["paths"]["measured"]["left"]).len(), 3 * kept);
        let planned = numbers(&data["paths"]["planned"]["right"]);
        assert_eq!(planned.len(), 3 * model.control_steps, "the plan drawn whole");
        // a planned point after the stop: the reference's joints at its time, through the FK
        let k = 120;
        let q = model.reference.at(k as f64 * model.control_period).q;
        let want = link_poses(&model.robot, &q)[model.robot.tips[1]].translation.vector;
        for (i, w) in [want.x, want.y, want.z].into_iter().enumerate() {
            assert!((planned[3 * k + i] - w).abs() <= 0.5e-4 + 1e-9, "planned step {k}");
        }
    }

    #[test]
    fn the_page_embeds_data_and_viewer_as_the_format_says_and_loads_nothing() {
        let mut model = model("collision_synchronous_swing.ron", &["duration=1.0"]);
        model.name = "swing </script><!-- & \"more\"".into();
        let (run, summary) = simulate(&model);
        let page = html(&model, &run, &summary);

        // the four pieces, in order, and the policy that lets nothing load
        let at = |piece: &str| page.find(piece).unwrap_or_else(|| panic!("no {piece}"));
        let pieces = [
            "<div id=\"dacr-replay-view\"></div>",
            REPLAY_DATA_OPEN,
            "<script>/*! dacr replay viewer",
            "<script>DacrReplay.boot();</script>",
        ];
        assert!(pieces.windows(2).all(|w| at(w[0]) < at(w[1])), "container, data, viewer, start");
        assert!(page.contains(&format!(
            "<meta http-equiv=\"Content-Security-Policy\" content=\"{}\">",
            html::CONTENT_SECURITY_POLICY
        )));
        assert!(page.contains(REPLAY_JS), "the bundle verbatim");

        // the name is text in the HTML and a string in the JSON, never markup
        assert!(page.contains("<title>dacr report: swing &lt;/script&gt;&lt;!-- &amp; &quot;more&quot;</title>"));
        let start = at(pieces[1]) + pieces[1].len();
        let json = &page[start..start + page[start..].find("</script>").unwrap()];
        assert!(!json.contains('<'), "every < in the data is \\u003c");
        assert_eq!(embedded(&page)["title"], "swing </script><!-- & \"more\"");
        // three scripts: the data, the bundle, the start
        assert_eq!(page.matches("<script").count(), 3);
    }

    #[test]
    fn the_viewer_bundle_carries_threes_licence_and_can_be_pasted_into_a_script() {
        assert!(REPLAY_JS.starts_with("/*! dacr replay viewer"));
        for line in ["The MIT License", "Copyright © 2010-2026 three.js authors", "THE SOFTWARE IS PROVIDED \"AS IS\""]
        {
            assert!(REPLAY_JS[..2000].contains(line), "the header holds `{line}`");
        }
        let lower = REPLAY_JS.to_ascii_lowercase();
        for bad in ["</script", "<script", "<!--"] {
            assert!(!lower.contains(bad), "the bundle holds {bad}");
        }
    }

    /// A summary with every block: the slow synchronous swing's first second, with its
    /// laneway, its coal face and its loads on.
    fn full_summary() -> Summary {
        let (_, summary) = simulate(&model("collision_synchronous_swing.ron", &["duration=1.0"]));
        assert!(summary.cutting.is_some() && summary.loads.is_some(), "a rock and the loads");
        summary
    }

    /// The row of a check: its value and limit as shown, and its verdict.
    fn shown<'a>(verdicts: &'a [Verdict], name: &str) -> (&'a str, &'a str, Option<bool>) {
        let v = verdicts.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no row `{name}`: {verdicts:?}"));
        (v.value.as_str(), v.limit.as_str(), v.pass)
    }

    #[test]
    fn each_check_holds_its_figure_of_the_summary_to_its_limit() {
        let mut s = full_summary();
        (s.min_arm_arm_distance_m, s.clearance_arm_arm_m) = (Some(0.15), 0.2);
        s.min_arm_platform_distance_m = Some(0.35);
        s.min_arm_wall_distance_m = None;
        s.collision_count = 2;
        s.convergence_step = None;
        (s.max_relative_error_after_step_100_m, s.convergence_threshold_m) = (Some(0.0103), 0.02);
        let verdicts = checks(&s);
        assert_eq!(shown(&verdicts, "run completed"), ("completed", "completed", Some(true)));
        assert_eq!(shown(&verdicts, "arm–arm clearance"), ("0.15 m", "≥ 0.2 m", Some(false)), "0.15 m < 0.2 m");
        assert_eq!(shown(&verdicts, "arm–platform clearance"), ("0.35 m", "≥ 0.2 m", Some(true)), "0.35 m");
        assert_eq!(shown(&verdicts, "arm–wall clearance"), ("—", "≥ 0.1 m", None), "no minimum: not measured");
        assert_eq!(shown(&verdicts, "collisions"), ("2", "0", Some(false)), "two collisions");
        let converged = "tracking: |e_p| converged within 100 control steps";
        assert_eq!(shown(&verdicts, converged), ("never", "≤ 100 steps", Some(false)), "never converged");
        let after = "tracking: max |e_p| after step 100";
        assert_eq!(shown(&verdicts, after), ("0.0103 m", "≤ 0.02 m", Some(true)), "0.0103 m ≤ 0.02 m");

        // a run that failed, after converging late
        s.status = "failed".to_string();
        s.convergence_step = Some(140);
        let verdicts = checks(&s);
        assert_eq!(shown(&verdicts, "run completed"), ("failed", "completed", Some(false)), "a failed run");
        assert_eq!(shown(&verdicts, converged), ("140 steps", "≤ 100 steps", Some(false)), "converged at 140");
    }

    #[test]
    fn the_underbreak_shows_where_the_drums_cut_and_the_overloads_wherever_the_loads_ran() {
        let full = full_summary();
        let names = |s: &Summary| checks(s).into_iter().map(|v| v.name).collect::<Vec<_>>();
        let (overloads, at_limit) = ("drum drive overloads", "joints at their effort limit");

        // the drums cut 1.5 m³ and left 6 cm of rock where the passes leave 5 cm ridges; 7
        // drive overload episodes, no joint at its effort limit
        let mut s = full.clone();
        let cut = s.cutting.as_mut().unwrap();
        (cut.removed_volume_m3, cut.underbreak_max_m, cut.scallop_height_m) = (1.5, Some(0.06), Some(0.05));
        let loads = s.loads.as_mut().unwrap();
        (loads.drive_overload_count, loads.effort_limit_count) = (7, 0);
        let verdicts = checks(&s);
        assert_eq!(verdicts.len(), CHECKS.len(), "every check applies: {:?}", names(&s));
        assert_eq!(shown(&verdicts, "underbreak"), ("0.06 m", "≤ 0.05 m", Some(false)), "6 cm > 5 cm");
        assert_eq!(shown(&verdicts, overloads), ("7", "0", Some(false)), "seven drive overloads");
        assert_eq!(shown(&verdicts, at_limit), ("0", "0", Some(true)), "no joint at its limit");

        // drums that cut nothing say nothing of the underbreak; no loads, no overload rows
        let mut uncut = s.clone();
        uncut.cutting.as_mut().unwrap().removed_volume_m3 = 0.0;
        assert!(!names(&uncut).contains(&"underbreak"), "nothing cut: {:?}", names(&uncut));
        uncut.cutting = None;
        assert!(!names(&uncut).contains(&"underbreak"), "no rock: {:?}", names(&uncut));
        let mut unloaded = s.clone();
        unloaded.loads = None;
        let without = names(&unloaded);
        assert!(!without.contains(&overloads) && !without.contains(&at_limit), "no loads: {without:?}");
        assert_eq!(without.len(), CHECKS.len() - 2);

        // the rows are told apart by name
        let mut all: Vec<&str> = CHECKS.iter().map(|c| c.name).collect();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), CHECKS.len(), "every check has a name of its own");
    }

    #[test]
    fn a_summary_read_back_from_summary_json_is_the_summary_and_is_judged_the_same() {
        // the sweep's merge judges its runs from the summary.json files they wrote
        let summary = full_summary();
        let text = serde_json::to_string_pretty(&summary).unwrap();
        let back: Summary = serde_json::from_str(&text).expect("summary.json reads back");
        assert_eq!(back, summary, "every figure, to the bit");
        assert_eq!(checks(&back), checks(&summary));
        // a run that failed before its first control step has no singular value: +∞, written null
        let mut failed = summary.clone();
        failed.min_singular_value = f64::INFINITY;
        let text = serde_json::to_string(&failed).unwrap();
        assert!(text.contains("\"min_singular_value\":null"), "serde_json writes ∞ as null");
        assert_eq!(serde_json::from_str::<Summary>(&text).unwrap().min_singular_value, f64::INFINITY);
    }

    #[test]
    fn a_long_run_is_shown_at_every_nth_step_within_the_bound() {
        assert_eq!(stride(460), 1);
        assert_eq!(stride(MAX_REPLAY_STEPS), 1);
        assert_eq!(stride(MAX_REPLAY_STEPS + 1), 2);
        // the longest run a scenario may ask for: a million steps at every 400th
        assert_eq!(stride(1_000_000), 400);
        // the planned 5.2 x 4 m cycle: 29,657 steps at every 12th, 2,472 frames
        assert_eq!((stride(29_657), 29_657usize.div_ceil(12)), (12, 2_472));
        assert!(1_000_000usize.div_ceil(stride(1_000_000)) <= MAX_REPLAY_STEPS);
    }

    #[test]
    fn the_face_shown_at_each_shown_step_is_the_face_cut_by_then() {
        // cuts at 10 ms steps deepening cells 0..4, shown every 30 ms, one cut after the last
        let frames: Vec<(f64, Vec<u32>, Vec<u32>)> = (1..=8)
            .map(|k| (k as f64 * 0.01, vec![k % 4, (k + 1) % 4], vec![k * 10, k * 10 + 5]))
            .chain([(0.2, vec![3], vec![999])])
            .collect();
        let shown = [0.0, 0.03, 0.06, 0.09];
        let merged = face_at_shown_times(&frames, &shown, 4);
        // the FORMAT.md rule: every frame with t ≤ the time, in order
        let face_at = |t: f64, frames: &mut dyn Iterator<Item = (f64, Vec<usize>, Vec<i64>)>| {
            let mut depth = [0i64; 4];
            for (ft, cells, d) in frames {
                if ft <= t + 1e-12 {
                    for (c, v) in cells.into_iter().zip(d) {
                        depth[c] = v;
                    }
                }
            }
            depth
        };
        for t in shown.into_iter().chain([0.2]) {
            let original = face_at(
                t,
                &mut frames.iter().map(|(ft, c, d)| {
                    (*ft, c.iter().map(|&c| c as usize).collect(), d.iter().map(|&d| d as i64).collect())
                }),
            );
            let replayed = face_at(t, &mut merged.iter().map(|f| (f.t, f.cells.clone(), f.depth.clone())));
            assert_eq!(original, replayed, "the face at {t} s");
        }
        // one frame a shown step that has cuts, and the late cut at its own time
        let times: Vec<f64> = merged.iter().map(|f| f.t).collect();
        assert_eq!(times, [0.03, 0.06, 0.09, 0.2]);
    }

    #[test]
    fn the_paper_block_is_shown_beside_the_runs_figures_in_the_papers_joint_order() {
        let model = model("collision_synchronous_swing.ron", &["duration=1.0"]);
        let (run, summary) = simulate(&model);
        let page = html(&model, &run, &summary);
        // Table 3: q2 0.0032 before q3 0.0149 before a3 0.0136; 0.01837 m and 47 s
        let cell = |text: &str| page.find(&format!("<td class=\"n\">{text}</td>")).unwrap_or_else(|| panic!("{text}"));
        assert!(cell("0.0032") < cell("0.0149") && cell("0.0149") < cell("0.0136"));
        cell("0.01837");
        cell("47");
        cell("within 50 to 100");
        assert_eq!(significant(0.000538449), "0.0005384");
        assert_eq!(significant(16.0), "16");
    }
}
