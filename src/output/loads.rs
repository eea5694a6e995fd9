//! (`Model`, `Run`) ⇒ the load figures of summary.json, the load columns of timeseries.csv and events.csv, and loads.svg.

use rapier3d::na::Vector3;

use crate::robot::JointValues;
use crate::sim::cutter::force::calibration;
use crate::sim::loads::{HeadTotals, LoadSample, Overload};
use crate::sim::model::Model;

/// One head's load figures in summary.json.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HeadLoadSummary {
    /// The drive's power limit, W.
    pub drive_power_w: f64,
    /// Mean drive power over the physics steps the head's picks took chips, W.
    pub mean_power_w: f64,
    /// Largest drive power applied at a physics step, W, and when, s.
    pub peak_power_w: f64,
    pub peak_power_time_s: f64,
    /// Largest power the picks demanded, before the drive's limit, W.
    pub peak_demanded_power_w: f64,
    /// ∫ P dt, J, and ∫ Σ FC|u| dt, the picks' force times their path, J.
    pub drive_energy_j: f64,
    pub cutting_work_j: f64,
    /// ∫ −Σ F_i·u_i dt, every pick force (FC and FN) along its tip's path, J: the drive's
    /// energy plus the arms' feed work.
    pub pick_work_j: f64,
    /// −∫ (F·v + M·ω) dt, the arms' work pushing the drum against the rock, J.
    pub feed_work_j: f64,
    /// Rock the head removed, m³ (as `cutting.removed_per_head_m3`).
    pub removed_m3: f64,
    /// Drive energy over removed volume, MJ/m³ (none where it removed nothing).
    pub specific_energy_mj_m3: Option<f64>,
    /// What the pick model implies (the steady crescent chip) for each material of the rock at
    /// the head's mean feed speed, MJ/m³.
    pub model_specific_energy_mj_m3: std::collections::BTreeMap<String, f64>,
    /// The deepest chip a pick took, m.
    pub deepest_chip_m: f64,
    /// The least and greatest uniaxial compressive strength a cutting pick met, MPa.
    pub ucs_range_mpa: Option<[f64; 2]>,
    /// Shares of the cutting steps in which a pick met a rock outside the strengths the pick
    /// model was calibrated on, and took a chip deeper than its data reach (0 to 1).
    pub share_beyond_strengths: f64,
    pub share_beyond_depth: f64,
    /// Share of the cutting steps in which a chip was deeper than the picks' reach, so that
    /// the drum's body met the rock (0 to 1).
    pub share_beyond_reach: f64,
    /// Mean speed of the drum centre over the steps it cut, m/s.
    pub mean_feed_speed_m_s: f64,
    /// Largest |force| of the rock on the head, N.
    pub peak_force_n: f64,
    /// Physics steps its picks demanded more than the drive's power.
    pub overload_steps: usize,
}

/// One drive's effort figures in summary.json.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointLoadSummary {
    /// The URDF effort limit, N or N·m.
    pub effort_limit: f64,
    /// Largest |effort| at a physics step it did not rest on a range stop, N or N·m; it
    /// over the limit; when, s.
    pub peak_effort: f64,
    pub peak_utilisation: f64,
    pub peak_time_s: f64,
    /// Physics steps at the limit (utilisation ≥ 0.999), and resting on a range stop (its
    /// effort, the drive's and the stop's together, not judged: not in the peak either).
    pub steps_at_limit: usize,
    pub steps_resting: usize,
}

/// The pick model of a run and where its data end.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PickModelSummary {
    /// "calibrated", "evans" or "goktan"; "… (left), … (right)" where the drums differ.
    pub model: String,
    /// The calibrated model's data: the strengths of its level, MPa; the deepest cut of its
    /// tests, m; the cone angles of its bits, degrees.
    pub calibrated_ucs_mpa: [f64; 2],
    pub tested_depth_m: f64,
    pub tested_cone_deg: [f64; 2],
    /// Where this run asked the model beyond its data, in words (empty: nowhere).
    pub extrapolated: Vec<String>,
}

impl PickModelSummary {
    /// The pick model of `model`'s drums and where the run's cutting left its data.
    fn of(model: &Model, heads: &[HeadTotals; 2]) -> PickModelSummary {
        use crate::scenario::cutter::PickModel;
        let rock = model.rock.as_ref();
        let named = |m: PickModel| match m {
            PickModel::Calibrated => "calibrated",
            PickModel::Evans => "evans",
            PickModel::Goktan => "goktan",
        };
        let models: Vec<&'static str> =
            rock.map_or(Vec::new(), |r| r.drums.iter().flatten().map(|d| named(d.cutter.law().model())).collect());
        let name = match models.as_slice() {
            [left, right] if left != right => format!("{left} (left), {right} (right)"),
            [first, ..] => first.to_string(),
            [] => named(model.scenario.cutter.model).to_string(),
        };
        let mut extrapolated = Vec::new();
        let (lo, hi) = calibration::UCS_RANGE;
        let (cone_lo, cone_hi) = calibration::CONE_RANGE_DEG;
        for (arm, (h, side)) in heads.iter().zip(["left", "right"]).enumerate() {
            let Some(drum) = rock.and_then(|r| r.drums[arm].as_ref()) else { continue };
            if drum.cutter.law().model() != PickModel::Calibrated {
                if h.cutting_steps > 0 {
                    extrapolated.push(format!(
                        "the {side} head's picks follow a tensile-breakage theory, not calibrated to measured cutting"
                    ));
                }
                continue;
            }
            let share = |n: usize| 100.0 * n as f64 / h.cutting_steps.max(1) as f64;
            if let (Some((weakest, strongest)), true) = (h.strength_range, h.steps_beyond_strengths > 0) {
                let met = if strongest - weakest < 0.05e6 {
                    format!("{:.1}", weakest / 1e6)
                } else {
                    format!("{:.1}–{:.1}", weakest / 1e6, strongest / 1e6)
                };
                extrapolated.push(format!(
                    "the {side} head met rock of UCS {met} MPa, outside the {:.0}–{:.0} MPa the pick model was \
                     calibrated on, in {:.0} % of its cutting steps",
                    lo / 1e6,
                    hi / 1e6,
                    share(h.steps_beyond_strengths)
                ));
            }
            if h.steps_beyond_depth > 0 {
                extrapolated.push(format!(
                    "the {side} head's picks took chips up to {:.1} mm, beyond the {:.1} mm of the tests the model \
                     rests on, in {:.0} % of its cutting steps",
                    h.deepest_chip * 1e3,
                    calibration::MAX_DEPTH * 1e3,
                    share(h.steps_beyond_depth)
                ));
            }
            if h.steps_beyond_reach > 0 {
                extrapolated.push(format!(
                    "the {side} head's chips were deeper than its picks' {:.0} mm reach, so that its body met the \
                     rock, in {:.0} % of its cutting steps",
                    drum.cutter.reach() * 1e3,
                    share(h.steps_beyond_reach)
                ));
            }
            let cone = drum.cutter.cone_angle().to_degrees();
            if h.cutting_steps > 0 && !(cone_lo - 1e-9..=cone_hi + 1e-9).contains(&cone) {
                extrapolated.push(format!(
                    "the {side} head's picks have a {cone:.0}° cone, outside the {cone_lo:.0}–{cone_hi:.0}° of the bits \
                     tested"
                ));
            }
        }
        PickModelSummary {
            model: name,
            calibrated_ucs_mpa: [lo / 1e6, hi / 1e6],
            tested_depth_m: calibration::MAX_DEPTH,
            tested_cone_deg: [cone_lo, cone_hi],
            extrapolated,
        }
    }
}

/// The `loads` block of summary.json.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LoadsSummary {
    /// "relative" (Eq. 10) or "joint_space".
    pub controller: String,
    /// Largest distance of each head's centre from its planned place over the run, m (left, right).
    pub max_head_deviation_m: [f64; 2],
    /// Largest |e_p| over the run, m.
    pub max_relative_error_m: f64,
    /// The pick model and where the run asked it beyond its data.
    pub pick_model: PickModelSummary,
    /// Left, right.
    pub heads: [HeadLoadSummary; 2],
    /// By joint name.
    pub joints: std::collections::BTreeMap<String, JointLoadSummary>,
    /// Overload episodes (events.csv has one row each): drives over their power, and joints at their effort limit.
    pub overload_count: usize,
    pub drive_overload_count: usize,
    pub effort_limit_count: usize,
}

impl LoadsSummary {
    /// The block of a run with loads.
    pub fn of(model: &Model, run: &crate::sim::Run) -> Option<LoadsSummary> {
        let loads = run.loads.as_ref()?;
        let rock = model.rock.as_ref()?;
        let dt = model.physics_step;
        let time = |t: f64| crate::sim::clock::on_step(t, dt);
        let materials = rock.model.strata().materials();
        let heads = [0, 1].map(|arm| {
            let h = &loads.heads[arm];
            let removed: f64 =
                run.cutting.as_ref().map_or(0.0, |c| c.samples.iter().map(|s| s[arm].volume).sum::<f64>());
            let mut model_se = std::collections::BTreeMap::new();
            for (m, se) in materials.iter().zip(loads.model_specific_energy(model, arm)) {
                if let Some(se) = se {
                    model_se.insert(m.name.clone(), se / 1e6);
                }
            }
            HeadLoadSummary {
                drive_power_w: rock.drums[arm].as_ref().map_or(0.0, |d| d.cutter.power()),
                mean_power_w: loads.mean_power(arm, dt),
                peak_power_w: h.peak_power,
                peak_power_time_s: time(h.peak_power_t),
                peak_demanded_power_w: h.peak_demanded_power,
                drive_energy_j: h.drive_energy,
                cutting_work_j: h.cutting_work,
                pick_work_j: h.pick_work,
                feed_work_j: h.feed_work,
                removed_m3: removed,
                specific_energy_mj_m3: (removed > 0.0).then(|| h.drive_energy / removed / 1e6),
                model_specific_energy_mj_m3: model_se,
                deepest_chip_m: h.deepest_chip,
                ucs_range_mpa: h.strength_range.map(|(lo, hi)| [lo / 1e6, hi / 1e6]),
                share_beyond_strengths: h.steps_beyond_strengths as f64 / h.cutting_steps.max(1) as f64,
                share_beyond_depth: h.steps_beyond_depth as f64 / h.cutting_steps.max(1) as f64,
                share_beyond_reach: h.steps_beyond_reach as f64 / h.cutting_steps.max(1) as f64,
                mean_feed_speed_m_s: loads.mean_feed_speed(arm, dt),
                peak_force_n: h.peak_force,
                overload_steps: h.overload_steps,
            }
        });
        let joints = model
            .robot
            .dofs
            .iter()
            .zip(&loads.joints)
            .map(|(dof, j)| {
                let limit = dof.limits.effort;
                (
                    dof.name.clone(),
                    JointLoadSummary {
                        effort_limit: limit,
                        peak_effort: j.peak_effort,
                        peak_utilisation: if limit > 0.0 { j.peak_effort / limit } else { 0.0 },
                        peak_time_s: time(j.peak_t),
                        steps_at_limit: j.steps_at_limit,
                        steps_resting: j.steps_resting,
                    },
                )
            })
            .collect();
        let deviation = |arm: usize| {
            run.samples
                .iter()
                .map(|s| (Vector3::from(s.heads[arm]) - Vector3::from(s.heads_desired[arm])).norm())
                .fold(0.0, f64::max)
        };
        let drive = loads.events.iter().filter(|e| matches!(e.what, Overload::Drive { .. })).count();
        Some(LoadsSummary {
            controller: match model.controller.law {
                crate::scenario::ControlLaw::Relative => "relative",
                crate::scenario::ControlLaw::JointSpace => "joint_space",
            }
            .to_string(),
            max_head_deviation_m: [deviation(0), deviation(1)],
            max_relative_error_m: run.samples.iter().map(|s| s.position_error).fold(0.0, f64::max),
            pick_model: PickModelSummary::of(model, &loads.heads),
            heads,
            joints,
            overload_count: loads.events.len(),
            drive_overload_count: drive,
            effort_limit_count: loads.events.len() - drive,
        })
    }
}

/// The load columns of timeseries.csv's header (nothing without loads).
pub fn timeseries_header(model: &Model, run: &crate::sim::Run, out: &mut String) {
    use std::fmt::Write as _;
    if run.loads.is_none() {
        return;
    }
    for arm in ["left", "right"] {
        for c in ["force_x_n", "force_y_n", "force_z_n", "torque_x_nm", "torque_y_nm", "torque_z_nm", "power_w"] {
            let _ = write!(out, ",{arm}.{c}");
        }
        let _ = write!(out, ",{arm}.picks_in_contact,{arm}.chip_depth_m");
    }
    for prefix in ["effort", "utilisation"] {
        for d in &model.robot.dofs {
            let _ = write!(out, ",{prefix}.{}", d.name);
        }
    }
}

/// The load columns of the row of control step `step` (the period that ended at its time, as the removal columns).
pub fn timeseries_row(model: &Model, run: &crate::sim::Run, step: usize, out: &mut String) {
    use std::fmt::Write as _;
    let Some(loads) = &run.loads else { return };
    let empty = LoadSample {
        efforts: JointValues::from_elem(0.0, model.robot.ndofs()),
        utilisation: JointValues::from_elem(0.0, model.robot.ndofs()),
        ..LoadSample::default()
    };
    let s = step.checked_sub(1).and_then(|k| loads.samples.get(k)).unwrap_or(&empty);
    for h in &s.heads {
        for v in h.force.iter().chain(&h.torque) {
            let _ = write!(out, ",{v}");
        }
        let _ = write!(out, ",{},{},{}", h.power, h.picks_in_contact, h.chip_depth);
    }
    for v in s.efforts.iter().chain(&s.utilisation) {
        let _ = write!(out, ",{v}");
    }
}

/// The overload rows of events.csv (its columns: see docs/outputs.md).
pub fn events_rows(model: &Model, run: &crate::sim::Run, out: &mut String) {
    use std::fmt::Write as _;
    let (Some(loads), Some(rock)) = (&run.loads, &model.rock) else { return };
    let time = |t: f64| crate::sim::clock::on_step(t, model.physics_step);
    for e in &loads.events {
        let (kind, what, limit) = match e.what {
            Overload::Drive { arm } => {
                let link = rock.drums[arm].as_ref().map_or(String::new(), |d| model.robot.links[d.link].name.clone());
                ("drive_overload", link, "power")
            }
            Overload::Effort { dof } => ("effort_limit", model.robot.dofs[dof].name.clone(), "effort"),
        };
        let _ =
            write!(out, "{},{},{kind},load,{what},{limit},{},{}", time(e.start), time(e.end), e.peak_ratio, time(e.at));
        let [x, y, z] = e.place;
        let _ = writeln!(out, ",{x},{y},{z},,,");
    }
}

/// loads.svg: each head's power against its drive's, and each drive's effort against its limit.
pub fn figure(model: &Model, run: &crate::sim::Run) -> Result<Option<(String, String)>, crate::io::plot::PlotError> {
    use crate::io::plot::{Panel, Series, panels_svg};
    let (Some(loads), Some(rock)) = (&run.loads, &model.rock) else { return Ok(None) };
    let t = |k: usize| crate::sim::clock::step_time(k + 1, model.control_period);
    let mut panels = Vec::new();
    for (arm, name) in ["left", "right"].iter().enumerate() {
        let limit = rock.drums[arm].as_ref().map_or(0.0, |d| d.cutter.power()) / 1e3;
        panels.push(Panel {
            title: format!("{name} head: drive power and |force|"),
            x_label: "t (s)".into(),
            y_label: "power (kW), force (kN)".into(),
            series: vec![
                Series::new(
                    "power (kW)",
                    loads.samples.iter().enumerate().map(|(k, s)| (t(k), s.heads[arm].power / 1e3)).collect(),
                ),
                Series::new(
                    "|force| (kN)",
                    loads
                        .samples
                        .iter()
                        .enumerate()
                        .map(|(k, s)| (t(k), Vector3::from(s.heads[arm].force).norm() / 1e3))
                        .collect(),
                ),
            ],
            levels: vec![(format!("drive {limit:.0} kW"), limit)],
            ..Panel::default()
        });
    }
    for (d, dof) in model.robot.dofs.iter().enumerate() {
        panels.push(Panel {
            title: format!("{}: effort over its limit ({:.0} {})", dof.name, dof.limits.effort, effort_unit(dof.kind)),
            x_label: "t (s)".into(),
            y_label: "utilisation".into(),
            series: vec![
                Series::new(
                    "mean |effort| / limit",
                    loads
                        .samples
                        .iter()
                        .enumerate()
                        .map(|(k, s)| (t(k), s.efforts[d].abs() / dof.limits.effort))
                        .collect(),
                ),
                Series::new("peak", loads.samples.iter().enumerate().map(|(k, s)| (t(k), s.utilisation[d])).collect()),
            ],
            levels: vec![("limit".into(), 1.0)],
            ..Panel::default()
        });
    }
    Ok(Some((
        "loads.svg".into(),
        panels_svg("Cutting loads: head power and joint efforts against their limits", &panels, 2)?,
    )))
}

fn effort_unit(kind: crate::robot::JointKind) -> &'static str {
    match kind {
        crate::robot::JointKind::Prismatic => "N",
        _ => "N·m",
    }
}
