//! The associated workspace: volumes against closed forms derived here, determinism,
//! the sections, and the command's files and errors.

mod common;

use std::f64::consts::{FRAC_PI_2, FRAC_PI_3};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::repo_path;
use dacr::scenario::Scenario;
use dacr::workspace::report::Sections;
use dacr::workspace::section::HeadSize;
use dacr::workspace::{Workspace, WorkspaceSpec, scenario_robot};

/// One arm's joint ranges and dimensions, typed in here (the URDF's a2 = 1 m, head on
/// the boom axis at the boom's length from the pitch axis, pitch axis at z = 0).
struct Arm {
    a2: f64,
    yaw: (f64, f64),
    pitch: (f64, f64),
    boom: (f64, f64),
}

impl Arm {
    /// The workspace with the rail fixed is the annular sector of the (ρ, z) plane
    /// (centre (a2, 0), radii boom, angles pitch) swept about the yaw axis through the
    /// yaw range: by Pappus, V = Δyaw · A · ρ̄, with A the sector's area and ρ̄ the
    /// distance of its centroid from the yaw axis.
    fn pappus_volume(&self) -> f64 {
        let (l0, l1) = self.boom;
        let (p0, p1) = self.pitch;
        let area = 0.5 * (p1 - p0) * (l1 * l1 - l0 * l0);
        // centroid of an annular sector: (2/3)(R³ − r³)/(R² − r²) · (sin p1 − sin p0)/(p1 − p0) along ρ
        let along = 2.0 / 3.0 * (l1.powi(3) - l0.powi(3)) / (l1 * l1 - l0 * l0) * (p1.sin() - p0.sin()) / (p1 - p0);
        (self.yaw.1 - self.yaw.0) * area * (self.a2 + along)
    }

    /// For pitch ranges in [0, π/2], each line along the rail meets the set in one
    /// interval, so sweeping it by T adds T × its projection across the rail:
    /// ∫ ρ_max(z) dz over z ∈ [0, L sin p1] with ρ_max = a2 + √(L² − z²), for a yaw
    /// range of a quarter turn from straight ahead to straight out.
    fn swept_volume(&self, travel: f64) -> f64 {
        let l = self.boom.1;
        let top = l * self.pitch.1.sin();
        let integral = 0.5 * (top * (l * l - top * top).sqrt() + l * l * (top / l).asin());
        self.pappus_volume() + travel * (self.a2 * top + integral)
    }
}

fn scenario(text: &str) -> dacr::scenario::ScenarioFile {
    Scenario::from_ron_str(text, &repo_path("scenarios/test.ron"), &[]).unwrap()
}

fn spec(samples: u64, threads: usize, travel: f64) -> WorkspaceSpec {
    WorkspaceSpec { samples, seed: 7, threads, rail_travel: travel, cloud_points: 1000, ..WorkspaceSpec::default() }
}

#[test]
fn mode_1_volume_of_one_arm_is_the_pappus_solid_of_revolution_by_both_methods() {
    // the URDF's ranges, and ranges the URDF does not have
    let cases = [
        ("()", Arm { a2: 1.0, yaw: (-FRAC_PI_2, 0.0), pitch: (0.0, FRAC_PI_3), boom: (4.08, 4.88) }),
        (
            r#"(robot: (joint_limits: {"left_yaw": (lower: -1.2, upper: 0.3), "left_pitch": (lower: -0.2, upper: 0.9), "left_boom": (lower: 3.5, upper: 5.0)}))"#,
            Arm { a2: 1.0, yaw: (-1.2, 0.3), pitch: (-0.2, 0.9), boom: (3.5, 5.0) },
        ),
    ];
    for (text, arm) in cases {
        let robot = scenario_robot(&scenario(text)).unwrap();
        let workspace = Workspace::compute(&robot, &spec(1_000_000, 2, 0.5)).unwrap();
        let expected = arm.pappus_volume();
        let mode1 = &workspace.modes[0];
        let exact = mode1.exact.last().unwrap().volumes.left;
        let monte_carlo = mode1.monte_carlo.estimate.left;
        assert!((exact / expected - 1.0).abs() < 0.005, "{text}: exact grid {exact:.4} m³ vs Pappus {expected:.4} m³");
        assert!(
            (monte_carlo / expected - 1.0).abs() < 0.02,
            "{text}: Monte Carlo {monte_carlo:.4} m³ vs Pappus {expected:.4} m³"
        );
        assert_eq!(mode1.monte_carlo.outside_grid, 0, "{text}: every sample falls in the grid");
    }
}

#[test]
fn exact_grids_converge_as_they_are_refined() {
    let robot = common::shipped_robot();
    let arm = Arm { a2: 1.0, yaw: (-FRAC_PI_2, 0.0), pitch: (0.0, FRAC_PI_3), boom: (4.08, 4.88) };
    let workspace = Workspace::compute(&robot, &spec(10_000, 1, 0.92)).unwrap();
    let expected = [arm.pappus_volume(), arm.swept_volume(0.92)];
    for (mode, expected) in workspace.modes.iter().zip(expected) {
        let errors: Vec<f64> = mode.exact.iter().map(|g| (g.volumes.left / expected - 1.0).abs()).collect();
        assert_eq!(mode.exact.iter().map(|g| g.voxel).collect::<Vec<_>>(), [0.1, 0.05, 0.025]);
        assert!(errors[2] < 0.002, "{}: finest grid off by {:.4} %", mode.mode.name(), 100.0 * errors[2]);
        assert!(errors.iter().all(|&e| e < 0.01), "{}: {errors:?}", mode.mode.name());
        // the right arm is the left's mirror image; the two do not meet with the URDF's yaw ranges
        let v = mode.exact[2].volumes;
        assert!((v.left - v.right).abs() < 1e-9 && (v.union - 2.0 * v.left).abs() < 1e-9 && v.overlap == 0.0);
    }
}

#[test]
fn overlapping_arms_have_an_overlap_that_lies_between_them() {
    // yaw ranges widened so that both arms reach across the centre line
    let text =
        r#"(robot: (joint_limits: {"left_yaw": (lower: -2.2, upper: 0.0), "right_yaw": (lower: 0.0, upper: 2.2)}))"#;
    let robot = scenario_robot(&scenario(text)).unwrap();
    let workspace = Workspace::compute(&robot, &spec(200_000, 2, 0.0)).unwrap();
    let grid = workspace.modes[0].exact.last().unwrap();
    let v = grid.volumes;
    assert!(v.overlap > 0.0, "{v:?}");
    assert!((v.union - (v.left + v.right - v.overlap)).abs() < 1e-6, "inclusion–exclusion: {v:?}");
    let location = grid.overlap.unwrap();
    // mirror symmetry: the overlap is centred on the centre line y = 0, ahead of the machine
    assert!(location.centroid[1].abs() < 0.02, "{location:?}");
    assert!(location.bounds[1][0] < 0.0 && location.bounds[1][1] > 0.0 && location.centroid[0] > 0.0, "{location:?}");
}

#[test]
fn the_largest_rectangle_of_one_arm_is_covered_and_cannot_grow() {
    let robot = common::shipped_robot();
    let workspace = Workspace::compute(&robot, &spec(10_000, 2, 0.0)).unwrap();
    let sections = Sections::of(&workspace, HeadSize::of(&robot), 0.5);
    let rect = sections.fits[0].rectangle.unwrap();
    // the left arm's heads cover R = {1 ≤ y ≤ 1 + ρmax(z), 0 ≤ z ≤ 4.88 sin 60°}, ρmax = 1 + √(4.88² − z²);
    // a point is cut when it is within the head radius 0.5 m of R
    let top = 4.88 * FRAC_PI_3.sin();
    let distance_to_region = |y: f64, z: f64| {
        let zc = z.clamp(0.0, top);
        let ymax = 2.0 + (4.88f64 * 4.88 - zc * zc).sqrt();
        let yc = y.clamp(1.0, ymax);
        // nearest point of R on the line z = zc, or of its curved side
        let mut d = (y - yc).hypot(z - zc);
        for k in 0..=400 {
            let zz = top * k as f64 / 400.0;
            let yy = 2.0 + (4.88f64 * 4.88 - zz * zz).sqrt();
            if y > yy {
                d = d.min((y - yy).hypot(z - zz));
            }
        }
        d
    };
    let cell = workspace.projection.cell;
    let inside = |y: f64, z: f64| distance_to_region(y, z) <= 0.5 + 0.75 * cell;
    for i in 0..=20 {
        for j in 0..=20 {
            let y = rect.b[0] + (rect.b[1] - rect.b[0]) * i as f64 / 20.0;
            let z = rect.z[0] + (rect.z[1] - rect.z[0]) * j as f64 / 20.0;
            assert!(inside(y, z), "({y:.3}, {z:.3}) of {rect:?} is not cut");
        }
    }
    // grown by 0.1 m on any side, it would reach uncut rock
    let grown = [
        (rect.b[0] - 0.1, rect.z[0], rect.b[1], rect.z[1]),
        (rect.b[0], rect.z[0] - 0.1, rect.b[1], rect.z[1]),
        (rect.b[0], rect.z[0], rect.b[1] + 0.1, rect.z[1]),
        (rect.b[0], rect.z[0], rect.b[1], rect.z[1] + 0.1),
    ];
    for (y0, z0, y1, z1) in grown {
        let all = (0..=40)
            .all(|i| (0..=40).all(|j| inside(y0 + (y1 - y0) * i as f64 / 40.0, z0 + (z1 - z0) * j as f64 / 40.0)));
        assert!(!all, "{rect:?} could grow to y {y0:.2}..{y1:.2}, z {z0:.2}..{z1:.2}");
    }
    // the right arm's is the mirror image, and the arms do not join across the centre line
    let right = sections.fits[1].rectangle.unwrap();
    assert!((right.area - rect.area).abs() < 1e-6 && (right.b[0] + rect.b[1]).abs() <= cell + 1e-9, "{right:?}");
    assert!((sections.fits[2].rectangle.unwrap().area - rect.area).abs() < 1e-6);
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dacr-workspace-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn dacr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dacr")).args(args).current_dir(repo_path("")).output().unwrap()
}

fn workspace_run(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["workspace", "mode2.ron", "--samples", "200000", "--exact-voxel", "0.05", "--out"];
    args.push(out.to_str().unwrap());
    args.extend_from_slice(extra);
    dacr(&args)
}

#[test]
fn the_same_seed_gives_the_same_report_with_one_and_two_threads() {
    let (one, two) = (scratch("one"), scratch("two"));
    for (out, threads) in [(&one, "1"), (&two, "2")] {
        let result = workspace_run(out, &["--threads", threads]);
        assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
    }
    for file in ["summary.json", "workspace_left_mode1.ply", "workspace_right_mode2.ply"] {
        assert_eq!(std::fs::read(one.join(file)).unwrap(), std::fs::read(two.join(file)).unwrap(), "{file} differs");
    }
    let _ = (std::fs::remove_dir_all(&one), std::fs::remove_dir_all(&two));
}

#[test]
fn the_command_writes_the_summary_clouds_and_figures() {
    let out = scratch("files");
    let result = workspace_run(&out, &["--cloud-points", "5000"]);
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(result.status.success(), "{stdout}{}", String::from_utf8_lossy(&result.stderr));
    assert!(stdout.contains("2.742") && stdout.contains("paper"), "{stdout}");
    for file in [
        "summary.json",
        "timing.json",
        "workspace_left_mode1.ply",
        "workspace_right_mode1.ply",
        "workspace_left_mode2.ply",
        "workspace_right_mode2.ply",
        "fig6_single_arm_workspace.svg",
        "fig7_associated_workspace.svg",
        "fig8_projection_sections.svg",
    ] {
        assert!(out.join(file).is_file(), "{file} is missing");
    }
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let modes = summary["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 2);
    for mode in modes {
        for key in [
            "mode",
            "rail_travel_m",
            "left_volume_m3",
            "left_volume_method",
            "right_volume_m3",
            "union_volume_m3",
            "overlap_volume_m3",
            "overlap_volume_method",
        ] {
            assert!(mode.get(key).is_some(), "{} lacks `{key}`", mode["mode"]);
        }
    }
    assert_eq!(modes[0]["mode"], "mode1");
    assert!(modes[0].get("mode2_over_mode1_ratio").is_none());
    // mode2.ron: 46 s at 0.02 m/s
    assert!((modes[1]["rail_travel_m"].as_f64().unwrap() - 0.92).abs() < 1e-12);
    let ratio = modes[1]["mode2_over_mode1_ratio"].as_f64().unwrap();
    let expected = modes[1]["left_volume_m3"].as_f64().unwrap() / modes[0]["left_volume_m3"].as_f64().unwrap();
    assert!((ratio - expected).abs() < 1e-12 && modes[1]["paper_mode2_over_mode1_ratio"] == 2.742);
    assert!(modes[0]["left_volume_method"].as_str().unwrap().contains("exact grid, 0.05 m"));
    let ply = std::fs::read(out.join("workspace_left_mode1.ply")).unwrap();
    let header = String::from_utf8_lossy(&ply[..200]);
    assert!(
        header.starts_with("ply\nformat binary_little_endian 1.0") && header.contains("element vertex 5000"),
        "{header}"
    );
    let end = ply.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
    assert_eq!(ply.len() - end, 5000 * 12);
    // the sections are those cut at one face, each with its face plane, in both modes
    let at_one_face = summary["sections"]["at_one_face"].as_array().unwrap();
    assert_eq!(at_one_face.len(), 2);
    for mode in at_one_face {
        assert!(mode["both"]["rectangle"]["width_m"].as_f64().unwrap() > 0.0, "{mode}");
        assert!(mode["both"]["rectangle_face_x_m"].as_f64().is_some(), "{mode}");
    }
    assert!(summary["sections"]["over_every_x"]["both"]["rectangle"]["width_m"].as_f64().unwrap() > 0.0);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn inverted_ranges_no_samples_and_negative_or_too_long_travel_are_refused_clearly() {
    let out = scratch("errors");
    let cases: [(&[&str], &[&str]); 6] = [
        (&["--set", "robot.joint_limits={\"left_boom\": (lower: 5.0, upper: 4.0)}"], &["left_boom", "swap"]),
        (&["--samples", "0"], &["samples", "N ≥ 1"]),
        (&["--rail-travel", "-0.5"], &["rail travel", "-0.5", "≥ 0"]),
        // urdf/dacr.urdf's rail runs 0 … 3 m, and mode2.ron starts it at 0
        (&["--rail-travel", "3.5"], &["--rail-travel 3.5", "`rail`", "at most 3 m"]),
        (&["--threads", "1000"], &["--threads 1000", "at most 256"]),
        (&["--set", "name=\"../escaped\""], &["name", "plain name"]),
    ];
    for (args, words) in cases {
        let mut all = vec!["workspace", "mode2.ron", "--out", out.to_str().unwrap()];
        all.extend_from_slice(args);
        let result = dacr(&all);
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.starts_with("error: "), "{stderr}");
        for word in words {
            assert!(stderr.contains(word), "{args:?}: `{word}` not in {stderr}");
        }
    }
    assert!(!out.exists(), "nothing is written on an error");
}
