//! `dacr kinematics`: the JSON a script reads, and the errors a user sees.

mod common;

use std::process::Output;

use common::{A2, L1, closed_form_heads, dacr};
use dacr::na::Vector3;

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn json_has_exactly_the_documented_keys_and_shapes() {
    let out = dacr(&["kinematics", "--q", "0.5,-0.4,0.3,4.5,0.6,0.2,4.2", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let value: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let object = value.as_object().unwrap();
    let keys: Vec<&str> = object.keys().map(String::as_str).collect();
    let mut expected = vec![
        "head_left",
        "head_right",
        "relative_position",
        "relative_rotation_vector",
        "relative_jacobian",
        "singular_values",
    ];
    expected.sort();
    let mut sorted = keys.clone();
    sorted.sort();
    assert_eq!(sorted, expected);
    for key in ["head_left", "head_right", "relative_position", "relative_rotation_vector"] {
        assert_eq!(object[key].as_array().unwrap().len(), 3, "{key}");
    }
    let rows = object["relative_jacobian"].as_array().unwrap();
    assert_eq!(rows.len(), 6);
    assert!(rows.iter().all(|r| r.as_array().unwrap().len() == 7));
    assert_eq!(object["singular_values"].as_array().unwrap().len(), 6);
}

#[test]
fn json_heads_and_relative_position_equal_the_closed_form() {
    let q = [0.25, -1.1, 0.9, 4.7, 0.35, 0.15, 4.1];
    let arg = q.map(|v| v.to_string()).join(",");
    let out = dacr(&["kinematics", "--q", &arg, "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let value: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let vec3 = |key: &str| {
        let a: Vec<f64> = serde_json::from_value(value[key].clone()).unwrap();
        Vector3::new(a[0], a[1], a[2])
    };
    let [left, right] = closed_form_heads(&q, L1, A2);
    assert!((vec3("head_left") - left).norm() < 1e-9);
    assert!((vec3("head_right") - right).norm() < 1e-9);
    // the left head's frame: x along the boom, y horizontal to the boom's left, z = x × y
    let heading = q[1] + std::f64::consts::FRAC_PI_2;
    let pitch = q[2];
    let x = Vector3::new(pitch.cos() * heading.cos(), pitch.cos() * heading.sin(), pitch.sin());
    let y = Vector3::new(-heading.sin(), heading.cos(), 0.0);
    let z = x.cross(&y);
    let d = right - left;
    let expected = Vector3::new(x.dot(&d), y.dot(&d), z.dot(&d));
    assert!((vec3("relative_position") - expected).norm() < 1e-9);
    // the rail column is zero in every row
    for row in value["relative_jacobian"].as_array().unwrap() {
        assert_eq!(row[0].as_f64().unwrap(), 0.0);
    }
}

#[test]
fn the_wrong_count_of_values_is_an_error_listing_the_joints() {
    let out = dacr(&["kinematics", "--q", "0,0,1,4.5,0,1"]);
    assert!(!out.status.success());
    let message = stderr(&out);
    assert!(message.contains("--q has 6 values"), "{message}");
    assert!(message.contains("rail,left_yaw,left_pitch,left_boom,right_yaw,right_pitch,right_boom"), "{message}");
    assert!(!message.contains("panicked"), "{message}");
}

#[test]
fn a_value_that_is_not_a_number_is_named() {
    let out = dacr(&["kinematics", "--q", "0,0,1,four,0,1,4.5"]);
    assert!(!out.status.success());
    let message = stderr(&out);
    assert!(message.contains("`four`") && message.contains("left_boom"), "{message}");
    let out = dacr(&["kinematics", "--q", "0,0,1,nan,0,1,4.5"]);
    assert!(stderr(&out).contains("not a finite number"), "{}", stderr(&out));
}

#[test]
fn values_outside_the_limits_are_refused_unless_ignored() {
    let q = "0,0,1,5.2,0,1,4.5";
    let out = dacr(&["kinematics", "--q", q]);
    assert!(!out.status.success());
    let message = stderr(&out);
    assert!(message.contains("`left_boom` = 5.2"), "{message}");
    assert!(message.contains("[4.08, 4.88]"), "{message}");
    assert!(message.contains("--ignore-limits"), "{message}");
    let out = dacr(&["kinematics", "--q", q, "--ignore-limits", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn a_broken_urdf_is_reported_with_its_file_and_no_panic() {
    let out = dacr(&["kinematics", "--q", "0,0,0", "--urdf", "tests/fixtures/urdf/inverted_limit.urdf"]);
    assert!(!out.status.success());
    let message = stderr(&out);
    assert!(message.contains("tests/fixtures/urdf/inverted_limit.urdf:24"), "{message}");
    assert!(!message.contains("panicked"), "{message}");
}

#[test]
fn without_urdf_the_built_in_robot_is_used_from_any_folder() {
    let q = "0.5,-0.4,0.3,4.5,0.6,0.2,4.2";
    let named = dacr(&["kinematics", "--q", q, "--json", "--urdf", "urdf/dacr.urdf"]);
    let elsewhere = std::process::Command::new(env!("CARGO_BIN_EXE_dacr"))
        .args(["kinematics", "--q", q, "--json"])
        .current_dir(std::env::temp_dir())
        .output()
        .unwrap();
    assert!(elsewhere.status.success(), "{}", stderr(&elsewhere));
    assert_eq!(elsewhere.stdout, named.stdout);
}
