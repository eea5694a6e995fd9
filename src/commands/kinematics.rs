//! `dacr kinematics --q ...`: the kinematic model at one configuration.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use dacr::scenario::{BUILT_IN_URDF, BUILT_IN_URDF_NAME};
use dacr::{Kinematics, Robot, RobotNames, damped_pseudo_inverse};

#[derive(clap::Args)]
pub struct KinematicsArgs {
    /// Joint values in column order, comma-separated: s,q2,q3,a3,q5,q6,a6 for urdf/dacr.urdf (m, rad).
    #[arg(long, value_name = "VALUES", allow_hyphen_values = true)]
    q: String,
    /// The robot's URDF [default: the built-in copy of urdf/dacr.urdf, as for scenarios].
    #[arg(long)]
    urdf: Option<PathBuf>,
    /// The rail joint.
    #[arg(long, default_value = "rail")]
    rail: String,
    /// The left cutter-head link.
    #[arg(long, default_value = "left_cutter")]
    left_tip: String,
    /// The right cutter-head link.
    #[arg(long, default_value = "right_cutter")]
    right_tip: String,
    /// Accept joint values outside the URDF limits (the paper lifts them for some tests).
    #[arg(long)]
    ignore_limits: bool,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// The JSON printed by `dacr kinematics --json`, fields in this order.
#[derive(serde::Serialize)]
struct KinematicsReport {
    head_left: [f64; 3],
    head_right: [f64; 3],
    relative_position: [f64; 3],
    relative_rotation_vector: [f64; 3],
    relative_jacobian: Vec<Vec<f64>>,
    singular_values: Vec<f64>,
}

/// The robot and the joint values the arguments name, within the limits unless
/// `--ignore-limits`: everything `run` checks before it evaluates.
pub fn robot_and_q(args: &KinematicsArgs) -> Result<(Robot, Vec<f64>)> {
    let names =
        RobotNames { rail: args.rail.clone(), left_tip: args.left_tip.clone(), right_tip: args.right_tip.clone() };
    let robot = match &args.urdf {
        Some(path) => Robot::load(path, &names)?,
        None => Robot::from_urdf_str(BUILT_IN_URDF, Path::new(BUILT_IN_URDF_NAME), &names)?,
    };
    let q = parse_joint_values(&args.q, &robot)?;
    if !args.ignore_limits
        && let Err(e) = robot.check_limits(&q)
    {
        bail!("--q: {e}; pass --ignore-limits to evaluate it anyway");
    }
    Ok((robot, q))
}

pub fn run(args: &KinematicsArgs) -> Result<ExitCode> {
    let (robot, q) = robot_and_q(args)?;
    let kin = Kinematics::at(&robot, &q);
    let relative = kin.relative_pose();
    let j_r = kin.relative_jacobian();
    let svd = damped_pseudo_inverse(&j_r, 0.0).context("relative Jacobian")?;
    let v3 = |v: &dacr::na::Vector3<f64>| [v.x, v.y, v.z];
    let report = KinematicsReport {
        head_left: v3(&kin.heads[0].translation.vector),
        head_right: v3(&kin.heads[1].translation.vector),
        relative_position: v3(&relative.position),
        relative_rotation_vector: v3(&relative.rotation_vector()),
        relative_jacobian: j_r.row_iter().map(|r| r.iter().copied().collect()).collect(),
        singular_values: svd.singular_values.clone(),
    };
    if args.json {
        say!("{}", serde_json::to_string(&report)?);
        return Ok(ExitCode::SUCCESS);
    }
    let f3 = |v: [f64; 3]| format!("[{:9.4} {:9.4} {:9.4}]", v[0], v[1], v[2]);
    say!("robot {} from {}", robot.name, robot.file.display());
    say!("q ({})", robot.dof_names());
    say!("  = {}", q.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(", "));
    say!("left head centre         {} m", f3(report.head_left));
    say!("right head centre        {} m", f3(report.head_right));
    say!("relative position 3p6    {} m (right head in the left head's frame)", f3(report.relative_position));
    say!("relative rotation vector {} rad", f3(report.relative_rotation_vector));
    say!("relative Jacobian J_R (rows: rate of 3p6, relative angular velocity; columns: {})", robot.dof_names());
    for row in &report.relative_jacobian {
        say!("  {}", row.iter().map(|v| format!("{v:9.4}")).collect::<Vec<_>>().join(" "));
    }
    say!(
        "singular values          {}",
        report.singular_values.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(" ")
    );
    Ok(ExitCode::SUCCESS)
}

/// Parses `--q`: exactly one finite number per degree of freedom.
fn parse_joint_values(text: &str, robot: &Robot) -> Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != robot.ndofs() {
        bail!(
            "--q has {} values but {} has {} degrees of freedom: give {}",
            parts.len(),
            robot.file.display(),
            robot.ndofs(),
            robot.dof_names()
        );
    }
    parts
        .iter()
        .zip(&robot.dofs)
        .map(|(part, dof)| {
            let value: f64 =
                part.parse().with_context(|| format!("--q: `{part}` for joint `{}` is not a number", dof.name))?;
            if !value.is_finite() {
                bail!("--q: joint `{}` = {value} is not a finite number", dof.name);
            }
            Ok(value)
        })
        .collect()
}
