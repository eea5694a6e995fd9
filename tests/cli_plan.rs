//! `dacr plan` as a user meets it: the file it writes by default, and a file already
//! there, which it keeps unless told to replace it.

mod common;

use std::path::Path;
use std::process::Output;

use common::scratch;

fn plan_in(folder: &Path, args: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_dacr"))
        .arg("plan")
        .args(args)
        .current_dir(folder)
        .output()
        .expect("the dacr binary runs")
}

#[test]
fn a_rectangular_plan_is_written_under_its_name_and_an_arched_one_that_fails_its_run_is_not() {
    let folder = scratch("plan-names");
    std::fs::create_dir_all(&folder).unwrap();
    let out = plan_in(&folder, &["--section", "5.2x4"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.trim_end().ends_with("-> plan_5p2x4.ron"), "says where it wrote: {stdout}");
    // the arched plan of that size is run before it is written, and refused (it leaves the
    // rock under the arch between its passes' ends): its own file is not written, nor the
    // rectangular one touched
    let out = plan_in(&folder, &["--section", "5.2x4", "--arch", "1.5"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("does not hold") && stderr.contains("underbreak"), "{stderr}");
    assert!(!folder.join("plan_5p2x4_arch1p5.ron").exists());
    let rectangular = std::fs::read_to_string(folder.join("plan_5p2x4.ron")).unwrap();
    assert!(rectangular.contains("rectangular section"), "the rectangular plan is untouched");
    let _ = std::fs::remove_dir_all(&folder);
}

#[test]
fn an_existing_file_is_kept_unless_force_is_given() {
    let folder = scratch("plan-force");
    std::fs::create_dir_all(&folder).unwrap();
    let mine = folder.join("plan_5p2x4.ron");
    std::fs::write(&mine, "// my edited plan\n").unwrap();
    for args in [&["--section", "5.2x4"][..], &["--section", "5.2x4", "--out", "plan_5p2x4.ron"]] {
        let out = plan_in(&folder, args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains("plan_5p2x4.ron: the file exists") && stderr.contains("--force"), "{args:?}: {stderr}");
        assert_eq!(std::fs::read_to_string(&mine).unwrap(), "// my edited plan\n", "{args:?} kept the file");
    }
    let out = plan_in(&folder, &["--section", "5.2x4", "--force"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(std::fs::read_to_string(&mine).unwrap().contains("joint_limits"), "--force replaced it with the plan");
    let _ = std::fs::remove_dir_all(&folder);
}
