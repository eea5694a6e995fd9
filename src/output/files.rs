//! `Run` + `Summary` ⇒ files: timeseries.csv, events.csv, summary.json, the paper's
//! Figures 12–16, the clearances and the rock's and loads' figures as SVG, and
//! report.html (see `report`), made side by side and written into a staging folder
//! (see `output`).

use std::fmt::Write as _;

use rayon::prelude::*;

use crate::io::output::{ReportError, Staging};
use crate::io::plot::{Panel, PlotError, Series, panels_svg, paths_3d_svg};
use crate::output::summary::{CONVERGENCE_THRESHOLD_M, Summary, on_step, step_time};
use crate::sim::Run;
use crate::sim::model::Model;

/// Bytes a run's outputs take, roughly, for the disk check before it starts (its
/// report.html included).
pub fn expected_size(model: &Model) -> usize {
    let columns = 3 * model.robot.ndofs() + 24;
    model.control_steps * columns * 24 + 600_000 + crate::output::report::expected_size(model)
}

/// The time series, one row a control step.
pub fn timeseries_csv(model: &Model, run: &Run) -> String {
    let names: Vec<&str> = model.robot.dofs.iter().map(|d| d.name.as_str()).collect();
    let mut out = String::with_capacity(run.samples.len() * 64 * names.len());
    out.push_str("step,t");
    for prefix in ["q_desired", "q", "q_dot_command"] {
        for name in &names {
            let _ = write!(out, ",{prefix}.{name}");
        }
    }
    out.push_str(",x_rd.x,x_rd.y,x_rd.z,x_r.x,x_r.y,x_r.z,error_norm_m,rotation_error_rad");
    out.push_str(",min_singular_value,rate_scale");
    out.push_str(",head_left.x,head_left.y,head_left.z,head_right.x,head_right.y,head_right.z");
    let cutting = run.cutting.as_ref();
    if cutting.is_some() {
        for arm in ["left", "right"] {
            let _ = write!(out, ",{arm}.removed_m3,{arm}.cut_depth_m,{arm}.contact_area_m2");
        }
    }
    crate::output::loads::timeseries_header(model, run, &mut out);
    crate::output::supervision::timeseries_header(run, &mut out);
    out.push('\n');
    for s in &run.samples {
        // the time from the step index, without the float noise of k × period
        let _ = write!(out, "{},{}", s.step, step_time(s.step, model.control_period));
        for values in [&s.q_desired, &s.q, &s.q_dot_command] {
            for v in values.iter() {
                let _ = write!(out, ",{v}");
            }
        }
        let rotation = (s.error[3].powi(2) + s.error[4].powi(2) + s.error[5].powi(2)).sqrt();
        for v in s.relative_desired.iter().chain(&s.relative_measured) {
            let _ = write!(out, ",{v}");
        }
        let _ = write!(out, ",{},{},{},{}", s.position_error, rotation, s.min_singular_value, s.rate_scale);
        for v in s.heads.iter().flatten() {
            let _ = write!(out, ",{v}");
        }
        // what each head removed over the control period that ended at this row's time
        if let Some(c) = cutting {
            let heads = s.step.checked_sub(1).and_then(|k| c.samples.get(k)).copied().unwrap_or_default();
            for h in heads {
                let _ = write!(out, ",{},{},{}", h.volume, h.depth, h.contact_area);
            }
        }
        crate::output::loads::timeseries_row(model, run, s.step, &mut out);
        crate::output::supervision::timeseries_row(run, s.step, &mut out);
        out.push('\n');
    }
    out
}

/// The monitor's episodes, one row each, by start time; times on the physics steps.
pub fn events_csv(model: &Model, run: &Run) -> String {
    let time = |t: f64| on_step(t, model.physics_step);
    let mut out = String::from(
        "start_s,end_s,kind,between,link_a,link_b_or_surface,signed_distance_m,at_s,point_a_x,point_a_y,point_a_z,point_b_x,point_b_y,point_b_z\n",
    );
    for e in &run.monitor.events {
        let between = e.between.name();
        let _ = write!(
            out,
            "{},{},{},{between},{},{},{},{}",
            time(e.start),
            time(e.end),
            e.kind.name(),
            e.link,
            e.other,
            e.distance,
            time(e.at)
        );
        for v in e.point.iter().chain(&e.other_point) {
            let _ = write!(out, ",{v}");
        }
        out.push('\n');
    }
    crate::output::loads::events_rows(model, run, &mut out);
    crate::output::supervision::events_rows(model, run, &mut out);
    out
}

/// Figures drawn by one drawer: (file name, SVG) each.
type Drawn = Result<Vec<(String, String)>, PlotError>;

/// A function that draws some of a run's figures.
type Drawer<'a> = dyn Fn(&Model, &Run) -> Drawn + Sync + 'a;

/// The page of a run: outcome, checks, the 3-D replay, the paper's figures beside the
/// run's, the episodes and the SVG figures (report.html).
pub fn report_html(model: &Model, run: &Run, summary: &Summary) -> String {
    let figures = figures(model, run, summary);
    crate::output::report::page(
        model,
        run,
        summary,
        figures.as_deref(),
        &crate::output::report::replay_block(model, run),
    )
}

/// The paper's Figures 12–16 for this run (`summary` its summary), the clearances, the
/// rock's and the loads' figures: (file name, SVG), in that order, each drawn on whichever
/// core is free.
pub fn figures(model: &Model, run: &Run, summary: &Summary) -> Result<Vec<(String, String)>, PlotError> {
    let drawers: [&Drawer<'_>; 8] = [
        &joint_rates_figure,
        &joints_figure,
        &relative_position_figure,
        &|model, run| relative_error_figure(model, run, summary),
        &head_paths_figure,
        &clearance_figure,
        &|model, run| match &run.cutting {
            Some(cutting) => crate::output::cutting_figures::figures(model, cutting),
            None => Ok(Vec::new()),
        },
        &|model, run| Ok(crate::output::loads::figure(model, run)?.into_iter().collect()),
    ];
    let drawn = drawers.par_iter().map(|draw| draw(model, run)).collect::<Result<Vec<_>, _>>()?;
    Ok(drawn.into_iter().flatten().collect())
}

/// (step, value) of every control step's sample.
fn steps(run: &Run, value: impl Fn(&crate::sim::Sample) -> f64) -> Vec<(f64, f64)> {
    run.samples.iter().map(|s| (s.step as f64, value(s))).collect()
}

/// The units of a joint's value and rate.
fn units(model: &Model, dof: usize) -> (&'static str, &'static str) {
    match model.robot.dofs[dof].kind {
        crate::robot::JointKind::Prismatic => ("length (m)", "rate (m/s)"),
        _ => ("angle (rad)", "rate (rad/s)"),
    }
}

/// The x axis of the figures over control steps.
fn step_axis(model: &Model) -> String {
    format!("control step ({} s each)", model.control_period)
}

/// Figure 12: the controlled joint rates.
fn joint_rates_figure(model: &Model, run: &Run) -> Drawn {
    let rates: Vec<Panel> = (0..model.robot.ndofs())
        .map(|d| Panel {
            title: model.robot.dofs[d].name.clone(),
            x_label: step_axis(model),
            y_label: units(model, d).1.into(),
            series: vec![Series::new("commanded", steps(run, |s| s.q_dot_command[d]))],
            ..Panel::default()
        })
        .collect();
    Ok(vec![(
        "fig12_joint_rates.svg".into(),
        panels_svg("Joint rates commanded by the controller (Fig. 12)", &rates, 2)?,
    )])
}

/// Figure 13: joints desired and measured.
fn joints_figure(model: &Model, run: &Run) -> Drawn {
    let joints: Vec<Panel> = (0..model.robot.ndofs())
        .map(|d| Panel {
            title: model.robot.dofs[d].name.clone(),
            x_label: step_axis(model),
            y_label: units(model, d).0.into(),
            series: vec![
                Series::new("desired", steps(run, |s| s.q_desired[d])),
                Series::new("measured", steps(run, |s| s.q[d])),
            ],
            ..Panel::default()
        })
        .collect();
    Ok(vec![("fig13_joints.svg".into(), panels_svg("Joint angles and lengths (Fig. 13)", &joints, 2)?)])
}

/// Figure 14: relative position, desired and measured.
fn relative_position_figure(model: &Model, run: &Run) -> Drawn {
    let axes = ["x", "y", "z"];
    let relative: Vec<Panel> = (0..3)
        .map(|i| Panel {
            title: format!("relative position {}", axes[i]),
            x_label: step_axis(model),
            y_label: format!("{} (m)", axes[i]),
            series: vec![
                Series::new("desired X_Rd", steps(run, |s| s.relative_desired[i])),
                Series::new("measured X_R", steps(run, |s| s.relative_measured[i])),
            ],
            ..Panel::default()
        })
        .collect();
    Ok(vec![(
        "fig14_relative_position.svg".into(),
        panels_svg(
            "Convergence of the relative position, right head in the left head's frame (Fig. 14)",
            &relative,
            3,
        )?,
    )])
}

/// Figure 15: the relative position error, then its size on a log scale, where the
/// centimetre left after convergence and the threshold show.
fn relative_error_figure(model: &Model, run: &Run, summary: &Summary) -> Drawn {
    let components = Panel {
        title: "e = X_Rd - X_R".into(),
        x_label: step_axis(model),
        y_label: "error (m)".into(),
        series: vec![
            Series::new("e_x", steps(run, |s| s.error[0])),
            Series::new("e_y", steps(run, |s| s.error[1])),
            Series::new("e_z", steps(run, |s| s.error[2])),
        ],
        ..Panel::default()
    };
    let converged = match (summary.convergence_step, summary.max_relative_error_after_convergence_m) {
        (Some(k), Some(e)) => format!("below {CONVERGENCE_THRESHOLD_M} m from step {k} on, at most {e:.4} m"),
        _ => format!("not below {CONVERGENCE_THRESHOLD_M} m for good"),
    };
    let size = Panel {
        title: format!("|e_p|, log scale: {converged}"),
        x_label: step_axis(model),
        y_label: "|e_p| (m)".into(),
        series: vec![Series::new("|e_p|", steps(run, |s| s.position_error))],
        levels: vec![(format!("convergence threshold {CONVERGENCE_THRESHOLD_M} m"), CONVERGENCE_THRESHOLD_M)],
        log_y: true,
        ..Panel::default()
    };
    Ok(vec![(
        "fig15_relative_error.svg".into(),
        panels_svg("Relative position error (Fig. 15)", &[components, size], 1)?,
    )])
}

/// Figure 16: both heads' paths.
fn head_paths_figure(_model: &Model, run: &Run) -> Drawn {
    let path = |arm: usize, desired: bool| -> Vec<[f64; 3]> {
        run.samples.iter().map(|s| if desired { s.heads_desired[arm] } else { s.heads[arm] }).collect()
    };
    let paths = vec![
        ("left head, desired".to_string(), path(0, true)),
        ("left head, measured".to_string(), path(0, false)),
        ("right head, desired".to_string(), path(1, true)),
        ("right head, measured".to_string(), path(1, false)),
    ];
    Ok(vec![(
        "fig16_head_paths.svg".into(),
        paths_3d_svg(
            "Cutter-head paths in the root frame, one scale on every axis (Fig. 16)",
            ["x along the rail (m)", "y to the left (m)", "z up (m)"],
            &paths,
        )?,
    )])
}

/// The smallest distances over time, with the clearances.
fn clearance_figure(model: &Model, run: &Run) -> Drawn {
    let series = &run.monitor.series;
    let mut panels = vec![Panel {
        title: "closest left-arm link to a right-arm link".into(),
        x_label: "t (s)".into(),
        y_label: "distance (m)".into(),
        series: vec![
            Series::new("min arm-arm distance", series.iter().map(|s| (s.t, s.arm_arm)).collect()),
            Series::new("min arm-platform distance", series.iter().map(|s| (s.t, s.arm_platform)).collect()),
        ],
        levels: vec![(format!("clearance {} m", model.clearance.arm_arm), model.clearance.arm_arm)],
        ..Panel::default()
    }];
    if model.laneway.is_some() {
        panels.push(Panel {
            title: "closest arm link to the laneway".into(),
            x_label: "t (s)".into(),
            y_label: "distance (m)".into(),
            series: vec![Series::new(
                "min arm-wall distance",
                series.iter().filter_map(|s| s.arm_wall.map(|w| (s.t, w))).collect(),
            )],
            levels: vec![(format!("clearance {} m", model.clearance.arm_wall), model.clearance.arm_wall)],
            ..Panel::default()
        });
    }
    Ok(vec![("clearance.svg".into(), panels_svg("Smallest distances during the run", &panels, 1)?)])
}

/// Writes the run's files into `staging`, and its report.html when `report` is set: the
/// tables, each figure and the report's replay are made side by side on the cores free.
pub fn write(model: &Model, run: &Run, summary: &Summary, staging: &Staging, report: bool) -> Result<(), ReportError> {
    let ((drawn, replay), tables) = rayon::join(
        || {
            rayon::join(
                || figures(model, run, summary),
                || report.then(|| crate::output::report::replay_block(model, run)),
            )
        },
        || (timeseries_csv(model, run), events_csv(model, run)),
    );
    staging.write("timeseries.csv", tables.0.as_bytes())?;
    staging.write("events.csv", tables.1.as_bytes())?;
    let drawn = drawn?;
    for (name, svg) in &drawn {
        staging.write(name, svg.as_bytes())?;
    }
    let mut json = serde_json::to_string_pretty(summary)?;
    json.push('\n');
    staging.write("summary.json", json.as_bytes())?;
    if let Some(replay) = replay {
        let page = crate::output::report::page(model, run, summary, Ok(&drawn), &replay);
        staging.write(crate::output::report::FILE_NAME, page.as_bytes())?;
    }
    Ok(())
}
