//! Wall time of whole scenarios and of the proximity monitor.
//!
//! `cargo bench --bench scenario`
//!
//! - the mode-2 scenario end to end: load, check, simulate (physics, controller and
//!   monitor), summarise and write every output and the report into a fresh folder; and
//!   the same as a whole `dacr scenario mode2.ron` process;
//! - the monitor alone over the mode-2 cycle: 4601 checks of link poses along the plan
//!   at the 10 ms physics step, and per control step (ten checks);
//! - a run with rock, with and without the cutting loads: `mode2_cutting.ron` (the
//!   mode-2 cycle into coal; the loads change the motion, hence what is cut) and `mode2.ron`
//!   (the same motion either way: the load stage's own cost) simulated, `loads` on and off,
//!   and the first 300 s of the planned `plan_5p2x4.ron`, timed so that its drives carry
//!   the loads (its heads keep to the plan within millimetres either way)
//!   (`cargo bench --bench scenario -- rock`).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use dacr::io::output::Staging;
use dacr::output::summary::Summary;
use dacr::scenario::Scenario;
use dacr::sim::model::Model;
use dacr::sim::monitor::{Monitor, pose_to_f32};

/// `mode2.ron` at a 10 ms physics step (the monitor's figures are per check at it).
fn mode2_at_10_ms() -> Model {
    let file = Scenario::load(Path::new("scenarios/mode2.ron"), &["physics_step=0.01".to_string()])
        .expect("scenarios/mode2.ron loads");
    Model::build(&file).expect("scenarios/mode2.ron builds")
}

fn scenario(c: &mut Criterion) {
    let out = std::env::temp_dir().join(format!("dacr-bench-{}", std::process::id()));
    let mut group = c.benchmark_group("scenario");
    group.sample_size(20);
    group.bench_function("mode2 end to end (load, simulate, monitor, write)", |b| {
        b.iter(|| {
            let file = Scenario::load(Path::new("scenarios/mode2.ron"), &[]).unwrap();
            let model = Model::build(&file).unwrap();
            let staging = Staging::prepare(&out, dacr::output::files::expected_size(&model)).unwrap();
            let run = dacr::sim::run(&model, &mut |_| {});
            let summary = Summary::of(&model, &run);
            dacr::output::files::write(&model, &run, &summary, &staging, true).unwrap();
            black_box(staging.commit().unwrap());
        })
    });
    // the whole process as a user starts it, report included
    let folder = out.to_string_lossy().into_owned();
    group.bench_function("mode2 whole process (dacr scenario mode2.ron)", |b| {
        b.iter(|| {
            let status = std::process::Command::new(env!("CARGO_BIN_EXE_dacr"))
                .args(["scenario", "scenarios/mode2.ron", "--quiet", "--out", &folder])
                .status()
                .expect("dacr starts");
            assert!(status.success(), "dacr scenario mode2.ron failed");
        })
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&out);

    // link poses along the plan at every physics step, as the monitor sees them
    let model = mode2_at_10_ms();
    let poses: Vec<(f64, Vec<rapier3d::math::Pose>)> = (0..=model.control_steps * model.substeps)
        .map(|i| {
            let t = i as f64 * model.physics_step;
            let q = model.reference.at(t).q;
            (t, dacr::link_poses(&model.robot, &q).iter().map(pose_to_f32).collect())
        })
        .collect();
    let mut group = c.benchmark_group("monitor");
    group.bench_function("mode2 cycle, 4601 checks", |b| {
        b.iter(|| {
            let mut monitor = Monitor::new(&model);
            for (i, (t, p)) in poses.iter().enumerate() {
                monitor.check(*t, p, i % model.substeps == 0);
            }
            black_box(monitor.finish())
        })
    });
    group.bench_function("one control step, 10 checks", |b| {
        let mut monitor = Monitor::new(&model);
        let mut k = 0;
        b.iter(|| {
            for i in 0..model.substeps {
                let (t, p) = &poses[(k * model.substeps + i) % poses.len()];
                monitor.check(*t, p, i + 1 == model.substeps);
            }
            k += 1;
        })
    });
    group.finish();

    // a run with rock, the picks' loads on and off
    let mut group = c.benchmark_group("rock");
    group.sample_size(10);
    let (on, off) = (|| vec!["loads=true".to_string()], || vec!["loads=false".to_string()]);
    for (name, file, sets) in [
        ("mode2_cutting, loads", "mode2_cutting", vec![]),
        ("mode2_cutting, no loads", "mode2_cutting", off()),
        ("mode2 out of reach, loads", "mode2", on()),
        ("mode2 out of reach, no loads", "mode2", off()),
        ("plan_5p2x4 first 300 s, loads", "plan_5p2x4", vec!["duration=300".to_string()]),
        ("plan_5p2x4 first 300 s, no loads", "plan_5p2x4", [vec!["duration=300".to_string()], off()].concat()),
    ] {
        let file = Scenario::load(Path::new(&format!("scenarios/{file}.ron")), &sets).unwrap();
        let model = Model::build(&file).unwrap();
        group.bench_function(name, |b| b.iter(|| black_box(dacr::sim::run(&model, &mut |_| {}))));
    }
    group.finish();
}

criterion_group!(benches, scenario);
criterion_main!(benches);
