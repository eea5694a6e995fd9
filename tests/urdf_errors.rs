//! Every malformed robot description gets an error that names the file and the
//! problem, and never a panic.

mod common;

use common::repo_path;
use dacr::{Robot, RobotError, RobotNames};

fn load_fixture(name: &str, names: &RobotNames) -> (String, Result<Robot, RobotError>) {
    let path = repo_path(&format!("tests/fixtures/urdf/{name}"));
    (path.display().to_string(), Robot::load(&path, names))
}

fn error_of(name: &str) -> (String, RobotError) {
    let (path, result) = load_fixture(name, &RobotNames::default());
    match result {
        Ok(_) => panic!("{name} loaded, but it is broken on purpose"),
        Err(e) => (path, e),
    }
}

fn assert_message(error: &RobotError, path: &str, needles: &[&str]) {
    let message = error.to_string();
    assert!(message.starts_with(path), "message does not start with the file: {message}");
    for needle in needles {
        assert!(message.contains(needle), "message lacks `{needle}`: {message}");
    }
}

#[test]
fn the_minimal_fixture_is_valid() {
    let (_, robot) = load_fixture("minimal.urdf", &RobotNames::default());
    assert_eq!(robot.unwrap().dof_names(), "rail,left_yaw,right_yaw");
}

#[test]
fn a_urdf_that_does_not_parse_names_the_line() {
    let (path, error) = error_of("truncated.urdf");
    assert!(matches!(error, RobotError::Parse { .. }), "{error:?}");
    assert_message(&error, &path, &["not a valid URDF", "line 24"]);
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let path = repo_path("tests/fixtures/urdf/does_not_exist.urdf");
    let error = Robot::load(&path, &RobotNames::default()).unwrap_err();
    assert!(matches!(error, RobotError::Io { .. }));
    assert_message(&error, &path.display().to_string(), &["cannot read"]);
}

#[test]
fn a_tip_link_that_does_not_exist_lists_the_links() {
    let names = RobotNames { left_tip: "left_drum".into(), ..RobotNames::default() };
    let (path, result) = load_fixture("minimal.urdf", &names);
    let error = result.unwrap_err();
    assert!(matches!(error, RobotError::UnknownLink { .. }));
    assert_message(&error, &path, &["no link `left_drum`", "left_cutter"]);
}

#[test]
fn a_rail_joint_that_does_not_exist_lists_the_joints() {
    let names = RobotNames { rail: "track".into(), ..RobotNames::default() };
    let (path, result) = load_fixture("minimal.urdf", &names);
    let error = result.unwrap_err();
    assert!(matches!(error, RobotError::UnknownJoint { .. }));
    assert_message(&error, &path, &["no joint `track`", "rail, left_yaw, right_yaw"]);
}

#[test]
fn a_tip_not_reachable_from_the_rail_is_refused_with_its_chain() {
    let (path, error) = error_of("tip_off_rail.urdf");
    assert!(matches!(error, RobotError::TipNotOnRail { .. }), "{error:?}");
    assert_message(&error, &path, &["`left_cutter`", "not carried by the rail joint `rail`", "left_yaw"]);
    // the root itself is not below the rail either
    let names = RobotNames { right_tip: "base".into(), ..RobotNames::default() };
    let (_, result) = load_fixture("minimal.urdf", &names);
    assert!(matches!(result.unwrap_err(), RobotError::TipNotOnRail { .. }));
}

#[test]
fn an_unsupported_joint_type_on_the_chain_is_named() {
    let (path, error) = error_of("floating_on_chain.urdf");
    assert!(matches!(error, RobotError::UnsupportedJoint { .. }), "{error:?}");
    assert_message(&error, &path, &[":14:", "`left_yaw`", "floating", "on an arm's chain"]);
}

#[test]
fn a_lower_limit_above_the_upper_is_named_with_both_values() {
    let (path, error) = error_of("inverted_limit.urdf");
    assert!(matches!(error, RobotError::InvertedLimit { .. }), "{error:?}");
    assert_message(&error, &path, &[":24:", "`right_yaw`", "lower limit 1.5707963267948966", "upper limit 0"]);
}

#[test]
fn a_non_finite_number_is_named_with_its_field() {
    let (path, error) = error_of("nan_origin.urdf");
    assert!(matches!(error, RobotError::NonFinite { .. }), "{error:?}");
    assert_message(&error, &path, &[":14:", "`left_yaw`", "origin xyz y", "NaN"]);
}

#[test]
fn a_moving_link_without_mass_or_with_an_impossible_inertia_is_refused() {
    let (path, error) = error_of("massless_arm.urdf");
    assert_message(&error, &path, &["`left_cutter`", "mass is 0 kg"]);
    let (path, error) = error_of("bad_inertia.urdf");
    assert_message(&error, &path, &["`right_cutter`", "triangle inequality"]);
}

#[test]
fn garbage_text_never_panics() {
    // truncations of a valid URDF at every 97th byte: each is an error or a robot, never a panic
    let text = std::fs::read_to_string(repo_path("urdf/dacr.urdf")).unwrap();
    let names = RobotNames::default();
    for cut in (0..text.len()).step_by(97) {
        if !text.is_char_boundary(cut) {
            continue;
        }
        let result = Robot::from_urdf_str(&text[..cut], std::path::Path::new("cut.urdf"), &names);
        assert!(result.is_err(), "a URDF cut at byte {cut} loaded");
    }
}
