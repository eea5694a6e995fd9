//! `dacr plan --section WxH`: the cutting cycle for a laneway section, written as a
//! scenario that `dacr scenario` runs.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use dacr::plan::{PlanSpec, checked_reporting};
use dacr::scenario::Scenario;
use dacr::workspace::scenario_robot;

#[derive(clap::Args)]
pub struct PlanArgs {
    /// The section's net width and height (floor to crown), m, as WIDTHxHEIGHT, e.g. 5.2x4.
    #[arg(long, value_name = "WIDTHxHEIGHT", allow_hyphen_values = true)]
    pub section: String,
    /// An arched section: the arch's rise above the walls, m (default: a rectangular section).
    #[arg(long, value_name = "RISE", allow_hyphen_values = true)]
    pub arch: Option<f64>,
    /// Width of the strip in the middle that both arms cut, m.
    #[arg(long, value_name = "METRES", default_value_t = 0.5, allow_hyphen_values = true)]
    pub overlap: f64,
    /// The section's floor, z in the base frame B, m (default: the lowest head-centre reach minus the head radius).
    #[arg(long, allow_hyphen_values = true)]
    pub floor: Option<f64>,
    /// The face plane x in the base frame B, m (default: the one that lifts the joint limits least).
    #[arg(long, allow_hyphen_values = true)]
    pub face: Option<f64>,
    /// Longest piece of the path between two joint points on the face, m.
    #[arg(long, default_value_t = 0.25, allow_hyphen_values = true)]
    pub via_spacing: f64,
    /// Most a prismatic joint's range may be lifted, m.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub max_lift_length: f64,
    /// Most a revolute joint's range may be lifted, degrees.
    #[arg(long, default_value_t = 45.0, allow_hyphen_values = true)]
    pub max_lift_angle: f64,
    /// The scenario whose robot, rates, controller and clearances the plan uses (default: the built-in defaults).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// The scenario file to write (default: plan_<W>x<H>.ron, or plan_<W>x<H>_arch<RISE>.ron for an arched section, in the current folder, each decimal point as p); an existing file is kept unless --force.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write the outputs and report.html of the written scenario's run (every plan is run before it is written; this keeps what the run gives).
    #[arg(long)]
    pub check: bool,
    /// The checked run's output folder (default: the folder named as the scenario file, beside it).
    #[arg(long, value_name = "DIR", requires = "check")]
    pub check_out: Option<PathBuf>,
    /// Write no report.html for the checked run.
    #[arg(long, requires = "check")]
    pub no_report: bool,
    /// Replace the --out file if it exists (default: refuse).
    #[arg(long)]
    pub force: bool,
    /// Plan without the cutting loads: the arms' fastest timing the controller follows, the
    /// written scenario with `loads: false` (default: the loads on, the feed governor setting
    /// the drums' feed in the run).
    #[arg(long)]
    pub no_loads: bool,
    /// Plan at a fixed timing, slowed until the drives' power and the joints' effort limits
    /// carry the loads in the strongest rock (default: the path at the arms' fastest timing,
    /// the feed governor setting the feed in the run; tried first, and this where it fails).
    #[arg(long, conflicts_with = "no_loads")]
    pub fixed_timing: bool,
}

/// The checked run's folder beside the scenario file: `plans/plan_5p2x4.ron` ⇒ `plans/plan_5p2x4`.
fn beside(file: &std::path::Path) -> PathBuf {
    file.with_extension("")
}

/// The default file of a plan: `plan_5p2x4.ron`, `plan_5p2x4_arch1p5.ron` (every input
/// that shapes the section is in the name, so plans of two sections never share one).
fn default_name(width: f64, height: f64, arch_rise: f64) -> PathBuf {
    let part = |v: f64| format!("{v}").replace('.', "p").replace('-', "m");
    let arch = if arch_rise > 0.0 { format!("_arch{}", part(arch_rise)) } else { String::new() };
    PathBuf::from(format!("plan_{}x{}{arch}.ron", part(width), part(height)))
}

/// "5.2x4" ⇒ (5.2, 4.0).
fn parse_section(text: &str) -> Result<(f64, f64)> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .with_context(|| format!("--section `{text}`: give WIDTHxHEIGHT in metres, e.g. 5.2x4"))?;
    let number = |s: &str, what: &str| -> Result<f64> {
        s.trim().parse::<f64>().with_context(|| format!("--section `{text}`: the {what} `{s}` is not a number"))
    };
    Ok((number(w, "width")?, number(h, "height")?))
}

/// The plan the arguments ask for, checked: the inputs first, before any file is looked at.
pub fn spec(args: &PlanArgs) -> Result<PlanSpec> {
    let (width, height) = parse_section(&args.section)?;
    let mut spec = PlanSpec::section(width, height);
    spec.arch_rise = args.arch.unwrap_or(0.0);
    spec.overlap = args.overlap;
    spec.floor = args.floor;
    spec.face = args.face;
    spec.via_spacing = args.via_spacing;
    spec.max_lift_length = args.max_lift_length;
    spec.max_lift_angle = args.max_lift_angle.to_radians();
    spec.loads = !args.no_loads;
    spec.governed = !args.fixed_timing;
    dacr::plan::check(&spec)?;
    Ok(spec)
}

pub fn run(args: &PlanArgs) -> Result<ExitCode> {
    let spec = spec(args)?;
    let (width, height) = (spec.width, spec.height);
    let base = match &args.scenario {
        Some(file) => super::scenario::load(file, &[], "plan --scenario")?,
        None => Scenario::from_ron_str("()", std::path::Path::new("plan.ron"), &[])?,
    };
    let robot = scenario_robot(&base)?;
    let target = args.out.clone().unwrap_or_else(|| default_name(width, height, spec.arch_rise));
    // refused before the planning, so nothing is lost and no time spent
    if std::fs::symlink_metadata(&target).is_ok() && !args.force {
        bail!(
            "{}: the file exists; give --force to replace it, or --out another file{}",
            target.display(),
            if args.out.is_none() { " (the default name holds the section's width, height and arch rise)" } else { "" }
        );
    }
    let checked = checked_reporting(&base, &robot, &spec, &target, &mut |what| eprintln!("{what} ..."))?;
    let plan = &checked.plan;
    dacr::io::output::write_file(&target, plan.scenario_text.as_bytes()).context("cannot write the scenario")?;

    // what the plan is, on one screen
    println!(
        "{} x {} m {} section, centred on the machine, floor z = {:.3} m, face x = {:.3} m (base frame B)",
        width,
        height,
        if spec.arch_rise > 0.0 { format!("arched (rise {} m)", spec.arch_rise) } else { "rectangular".into() },
        plan.floor,
        plan.face
    );
    println!(
        "{} passes an arm, {:.3} m apart (head diameter {:.3} m, at most {:.3} m), overlap strip {} m; {} joint points",
        plan.levels.len(),
        plan.spacing,
        2.0 * plan.head.inscribed,
        2.0 * plan.head.inscribed * (1.0 - plan.spec.pass_margin),
        spec.overlap,
        plan.points.len()
    );
    if !plan.trimmed {
        println!("no trim back up the outer sides: with it no start offset would keep the heads apart");
    }
    if plan.lifts.is_empty() {
        println!("within the URDF's joint limits");
    }
    for lift in &plan.lifts {
        println!("lifted {} {} limit {} -> {} (by {:.4})", lift.joint, lift.bound, lift.from, lift.to, lift.by());
    }
    println!(
        "one arm's path {:.1} s; the right arm starts {:.1} s late; cycle {:.1} s, the rail advancing {:.3} m",
        plan.path_duration,
        plan.start_offset,
        plan.cycle_duration,
        plan.cycle_duration * base.scenario.rail_speed / plan.spec.slowdown
    );
    println!(
        "head centres at least {:.3} m apart; at most {:.3} m off the face plane between joint points",
        plan.min_head_distance, plan.max_face_deviation,
    );
    if let Some(feed) = &checked.feed {
        println!(
            "feed: the heads' peak {:.3} / {:.3} m/s (left / right) unslowed; at their drives' power they take {:.3} / {:.3} m/s in {} at a {:.2} m sump, so the first run was slowed {}x",
            feed.peak_feed[0],
            feed.peak_feed[1],
            feed.drive_feed[0],
            feed.drive_feed[1],
            feed.material,
            feed.sump,
            feed.slowdown
        );
    }
    for attempt in &checked.attempts {
        println!("run and mended: {attempt}");
    }
    let summary = &checked.verdict.summary;
    if let Some(supervision) = &summary.supervision {
        println!(
            "governed: the feed governor sets the feed; the run took {} s for the plan's {:.1} s (its rate {:.4} at the least, {:.4} on average)",
            supervision.cycle_time_s.map_or("-".into(), |t| format!("{t:.1}")),
            supervision.plan_duration_s,
            supervision.min_rate,
            supervision.mean_rate
        );
    }
    println!(
        "run before it was written{} at a {} s physics step: converged at step {}, max |e_p| after step 100 {:.4} m, {} collision(s), min arm-arm {:.3} m",
        if plan.spec.slowdown > 1.0 { format!(" (slowed {}x)", plan.spec.slowdown) } else { String::new() },
        summary.physics_step_s,
        summary.convergence_step.map_or("-".into(), |k| k.to_string()),
        summary.max_relative_error_after_step_100_m.unwrap_or(0.0),
        summary.collision_count,
        summary.min_arm_arm_distance_m.unwrap_or(f64::INFINITY),
    );
    if let Some(c) = &summary.cutting {
        let m = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
        // without the loads the rate is the path's, not what the drives could cut
        let kinematic = if c.rates_within_limits.is_none() { " (kinematic: the loads were off)" } else { "" };
        println!(
            "sustained {:.0} m3/h{kinematic} ({:.2} m of advance a {:.1} s cycle over {:.2} m2); this first cycle, its sump included, cut {:.2} m3 in {:.1} s; underbreak {} m2, at most {} m (the passes may leave {:.3} m); overbreak {} m2, at most {} m; scallop {} m",
            c.excavation_rate_m3_per_h.unwrap_or(0.0),
            c.advance_m,
            summary.sim_time_s - plan.sump.map_or(0.0, |s| s.duration()),
            c.cut_area_m2,
            c.removed_volume_m3 - c.set_in_rock_m3,
            summary.sim_time_s,
            m(c.underbreak_area_m2),
            m(c.underbreak_max_m),
            checked.verdict.underbreak_limit,
            m(c.overbreak_area_m2),
            m(c.overbreak_max_m),
            m(c.scallop_height_m)
        );
    }

    println!("written -> {}", target.display());

    // the checked run: the scenario as written, through the co-simulation and the monitor
    if args.check {
        let run = super::scenario::ScenarioArgs {
            out: Some(args.check_out.clone().unwrap_or_else(|| beside(&target))),
            file: target,
            set: Vec::new(),
            quiet: true,
            fail_on: vec![super::scenario::FailOn::Collision],
            underbreak_tolerance: None,
            no_report: args.no_report,
        };
        return super::scenario::run(&run);
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    #[test]
    fn the_default_name_holds_the_width_the_height_and_an_arch_rise() {
        for (width, height, arch, name) in [
            (5.2, 4.0, 0.0, "plan_5p2x4.ron"),
            (5.2, 4.0, 1.5, "plan_5p2x4_arch1p5.ron"),
            (6.0, 4.25, 2.0, "plan_6x4p25_arch2.ron"),
        ] {
            assert_eq!(default_name(width, height, arch), Path::new(name), "{width} x {height}, arch {arch}");
        }
    }

    #[test]
    fn a_section_is_read_as_width_x_height() {
        assert_eq!(parse_section("5.2x4").unwrap(), (5.2, 4.0));
        assert_eq!(parse_section("6X4.5").unwrap(), (6.0, 4.5));
        let message = parse_section("5.2 by 4").unwrap_err().to_string();
        assert!(message.contains("WIDTHxHEIGHT"), "{message}");
    }
}
