//! No input makes the program panic: structured random mutations of real inputs (the
//! shipped URDFs, scenarios and sweep files, and `--set` overrides) go through the
//! parsers, the checks, and, where they are accepted, a short run of the physics.
//!
//! Each target runs `DACR_FUZZ_ITERATIONS` mutations (default 400; seeded, so a failure
//! repeats). A panic that escapes is a failure of the test; a panic caught at a run's
//! boundary must be reported as an error naming the input. Inputs that once crashed are
//! kept in tests/fixtures/fuzz/ and replayed by `every_crash_input_found_so_far_is_handled`.

mod common;

use std::path::{Path, PathBuf};

use common::repo_path;
use dacr::io::guard;
use dacr::scenario::Scenario;
use dacr::sim::model::Model;
use dacr::sweep::plan::Draws;

fn iterations() -> usize {
    std::env::var("DACR_FUZZ_ITERATIONS").ok().and_then(|v| v.parse().ok()).unwrap_or(400)
}

/// Tokens that break parsers and physics alike.
const TOKENS: [&str; 24] = [
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-308",
    "0",
    "-0",
    "-1",
    "-5",
    "99999999999",
    "1e30",
    "\"\"",
    "()",
    "[]",
    "{}",
    ",",
    ":",
    "(",
    ")",
    "<",
    ">",
    "\"",
    "None",
];

fn pick<'a, T>(d: &mut Draws, items: &'a [T]) -> &'a T {
    &items[(d.unit() * items.len() as f64) as usize % items.len()]
}

fn index(d: &mut Draws, len: usize) -> usize {
    if len == 0 { 0 } else { (d.unit() * len as f64) as usize % len }
}

/// Byte offsets of the numbers in a text.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts = (bytes[i].is_ascii_digit()
            || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)))
            && (i == 0 || !bytes[i - 1].is_ascii_alphanumeric() && bytes[i - 1] != b'_');
        if starts {
            let start = i;
            i += 1;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || b".eE-+".contains(&bytes[i])) {
                i += 1;
            }
            spans.push((start, i));
        } else {
            i += 1;
        }
    }
    spans
}

/// One to three mutations of a text: a number replaced by a hostile token or scaled,
/// a span deleted or repeated, a token inserted, two lines swapped, or a cut.
fn mutate(text: &str, d: &mut Draws) -> String {
    let mut out = text.to_string();
    for _ in 0..1 + index(d, 3) {
        let len = out.len();
        let at = |d: &mut Draws, s: &str| {
            let mut k = index(d, s.len() + 1);
            while !s.is_char_boundary(k) {
                k -= 1;
            }
            k
        };
        match index(d, 7) {
            0 | 1 => {
                let spans = numbers(&out);
                if let Some(&(a, b)) = spans.get(index(d, spans.len())) {
                    let replacement = if d.unit() < 0.5 {
                        pick(d, &TOKENS).to_string()
                    } else {
                        let v: f64 = out[a..b].parse().unwrap_or(1.0);
                        format!("{}", v * pick(d, &[-1.0, 0.0, 1e-9, 1e9, 10.0, 0.5]))
                    };
                    out.replace_range(a..b, &replacement);
                }
            }
            2 => {
                let a = at(d, &out);
                let b = at(d, &out).max(a).min(a + 40).min(len);
                let mut b = b;
                while !out.is_char_boundary(b) {
                    b -= 1;
                }
                out.replace_range(a..b.max(a), "");
            }
            3 => {
                let a = at(d, &out);
                let mut b = (a + 1 + index(d, 30)).min(out.len());
                while !out.is_char_boundary(b) {
                    b -= 1;
                }
                let piece = out[a..b].to_string();
                out.insert_str(b, &piece);
            }
            4 => {
                let a = at(d, &out);
                let token = pick(d, &TOKENS);
                out.insert_str(a, token);
            }
            5 => {
                let mut lines: Vec<&str> = out.lines().collect();
                if lines.len() > 2 {
                    let (i, j) = (index(d, lines.len()), index(d, lines.len()));
                    lines.swap(i, j);
                }
                out = lines.join("\n");
            }
            _ => {
                let a = at(d, &out);
                out.truncate(a);
            }
        }
    }
    out
}

fn texts(folder: &str, extension: &str) -> Vec<(PathBuf, String)> {
    let mut found: Vec<(PathBuf, String)> = std::fs::read_dir(repo_path(folder))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == extension))
        .map(|p| (p.clone(), std::fs::read_to_string(&p).unwrap()))
        .collect();
    found.sort();
    found
}

/// Builds a model from scenario text and runs its first `steps` control steps; any
/// error is fine, a panic is not (one caught at the run boundary must name the input).
fn load_build_and_run(text: &str, file: &Path, steps: usize) -> Result<(), String> {
    guard::catch(|| {
        let Ok(source) = Scenario::from_ron_str(text, file, &[]) else { return Ok(()) };
        let Ok(mut model) = Model::build(&source) else { return Ok(()) };
        model.control_steps = model.control_steps.min(steps);
        let run = dacr::sim::run(&model, &mut |_| {});
        if let dacr::sim::Outcome::Failed { cause, .. } = &run.outcome
            && cause.contains("internal error")
            && !cause.contains(&file.display().to_string())
        {
            return Err(format!("a caught panic does not name the input: {cause}"));
        }
        let _ = dacr::output::summary::Summary::of(&model, &run);
        let _ = dacr::output::files::timeseries_csv(&model, &run);
        Ok(())
    })
    .and_then(|r| r)
}

/// An input that takes longer than this is reported as a hang.
const SLOW: std::time::Duration = std::time::Duration::from_secs(20);

/// Runs one fuzz case, failing on a panic or on a case slower than `SLOW`.
fn case(kind: &str, text: &str, label: &str, f: impl FnOnce() -> Result<(), String>) {
    let start = std::time::Instant::now();
    if let Err(message) = f() {
        panic!("{}", save_crash(kind, text, &format!("{label}: {message}")));
    }
    if start.elapsed() > SLOW {
        panic!("{}", save_crash(kind, text, &format!("{label}: took {:.1} s", start.elapsed().as_secs_f64())));
    }
}

fn save_crash(kind: &str, text: &str, message: &str) -> String {
    let dir = std::env::temp_dir().join("dacr-fuzz-crashes");
    std::fs::create_dir_all(&dir).unwrap();
    let path =
        dir.join(format!("{kind}-{}.txt", dacr::sweep::content_hash(text.as_bytes()).trim_start_matches("sha256:")));
    std::fs::write(&path, text).unwrap();
    format!("{message}\n(input saved to {})", path.display())
}

#[test]
fn mutated_urdfs_never_panic() {
    guard::quiet_panics();
    let mut bases = texts("tests/fixtures/urdf", "urdf");
    bases.push((repo_path("urdf/dacr.urdf"), std::fs::read_to_string(repo_path("urdf/dacr.urdf")).unwrap()));
    let mut d = Draws::new(1);
    let dir = std::env::temp_dir().join(format!("dacr-fuzz-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for k in 0..iterations() {
        let (_, base) = pick(&mut d, &bases);
        let text = mutate(base, &mut d);
        let urdf = dir.join(format!("robot{}.urdf", k % 4));
        std::fs::write(&urdf, &text).unwrap();
        // the loader alone, then a scenario running it for a few steps
        case("urdf", &text, &format!("mutation {k}, the loader"), || {
            guard::catch(|| dacr::Robot::from_urdf_str(&text, &urdf, &dacr::RobotNames::default()).map(|_| ()))
                .map(|_| ())
        });
        let scenario =
            format!("(robot: (urdf: {:?}), initial: (joints: None), duration: 1.0)", urdf.display().to_string());
        case("urdf", &text, &format!("mutation {k}, a run"), || {
            load_build_and_run(&scenario, &dir.join("fuzz.ron"), 3)
        });
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn mutated_scenarios_never_panic() {
    guard::quiet_panics();
    let mut bases = texts("scenarios", "ron");
    bases.retain(|(p, _)| !p.file_name().unwrap().to_string_lossy().starts_with("sweep"));
    bases.extend(texts("tests/fixtures/scenarios", "ron"));
    let mut d = Draws::new(2);
    for k in 0..iterations() {
        let (path, base) = pick(&mut d, &bases);
        let text = mutate(base, &mut d);
        case("scenario", &text, &format!("mutation {k} of {}", path.display()), || load_build_and_run(&text, path, 3));
    }
}

#[test]
fn mutated_sweep_files_never_panic() {
    guard::quiet_panics();
    let mut bases = texts("scenarios", "ron");
    bases.retain(|(p, _)| p.file_name().unwrap().to_string_lossy().starts_with("sweep"));
    bases.extend(texts("tests/fixtures/sweeps", "ron"));
    let mut d = Draws::new(3);
    for k in 0..iterations() {
        let (path, base) = pick(&mut d, &bases);
        let text = mutate(base, &mut d);
        case("sweep", &text, &format!("mutation {k} of {}", path.display()), || {
            guard::catch(|| {
                if let Ok(sweep) = dacr::sweep::plan::parse(&text, path) {
                    let _ = dacr::sweep::plan::expand(&sweep, path);
                }
            })
        });
    }
}

#[test]
fn random_set_overrides_never_panic() {
    guard::quiet_panics();
    let paths = [
        "mode",
        "rail_speed",
        "duration",
        "physics_step",
        "control_rate",
        "controller.gains",
        "controller.gains.0",
        "controller.gains.9",
        "controller.damping",
        "controller.null_space",
        "trajectory.points.1.3",
        "trajectory.points",
        "trajectory.segment_steps.0",
        "laneway",
        "laneway.width",
        "laneway.face",
        "robot.joint_limits.left_yaw",
        "robot.joint_limits",
        "initial.joints",
        "initial.joints.0",
        "start_offsets.right",
        "clearance.arm_arm",
        "x.y.z",
        "",
        ".",
        "robot.urdf",
        "name",
    ];
    let values = [
        "0",
        "-1",
        "1e308",
        "NaN",
        "inf",
        "Mode1",
        "Mode9",
        "[1, 2]",
        "[]",
        "(width: 5)",
        "(lower: 1.0, upper: -1.0)",
        "()",
        "\"text\"",
        "None",
        "Some(3)",
        "[[0.0, 0.5, 4.5, 0.0, 0.5, 4.5]]",
        "{\"left_yaw\": ()}",
        "{",
        "0.001",
    ];
    let file = repo_path("scenarios/mode2.ron");
    let text = std::fs::read_to_string(&file).unwrap();
    let mut d = Draws::new(4);
    for k in 0..iterations() {
        let sets: Vec<String> =
            (0..1 + index(&mut d, 3)).map(|_| format!("{}={}", pick(&mut d, &paths), pick(&mut d, &values))).collect();
        let result = guard::catch(|| {
            if let Ok(source) = Scenario::from_ron_str(&text, &file, &sets)
                && let Ok(mut model) = Model::build(&source)
            {
                model.control_steps = model.control_steps.min(2);
                let _ = dacr::sim::run(&model, &mut |_| {});
            }
        });
        if let Err(message) = result {
            panic!("override set {k} {sets:?}: {message}");
        }
    }
}

#[test]
fn every_crash_input_found_so_far_is_handled() {
    guard::quiet_panics();
    let dir = repo_path("tests/fixtures/fuzz");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(&path).unwrap();
        let result = if name.ends_with(".urdf") {
            guard::catch(|| dacr::Robot::from_urdf_str(&text, &path, &dacr::RobotNames::default()).map(|_| ()))
                .map(|_| ())
        } else if name.starts_with("sweep") {
            guard::catch(|| {
                if let Ok(sweep) = dacr::sweep::plan::parse(&text, &repo_path("scenarios/sweep.ron")) {
                    let _ = dacr::sweep::plan::expand(&sweep, &repo_path("scenarios/sweep.ron"));
                }
            })
        } else {
            load_build_and_run(&text, &repo_path("scenarios/fuzz.ron"), 20)
        };
        assert!(result.is_ok(), "{name}: {}", result.unwrap_err());
        count += 1;
    }
    assert!(count > 0, "no crash inputs kept in {}", dir.display());
}
