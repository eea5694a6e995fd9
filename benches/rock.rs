//! What the rock costs: the simulation of the mode-2 and planned runs with the rock (the
//! face cut as the drums move and the rock in the monitor) and without it.
//!
//! `cargo bench --bench rock`
//!
//! - `mode2`: scenarios/mode2.ron as shipped (its face at 7.5 m, out of the drums' reach:
//!   the rock only in the monitor), without a rock (`laneway.face=None`), and with the
//!   face at 6.0 m, where the drums cut (a tenth of a cell apart, the default
//!   `rock.cut_spacing`, and at every physics step, `rock.cut_spacing=0`);
//! - `plan_5p2x4`: the planned 5.2 x 4 m cycle without the cutting loads
//!   (tests/fixtures/plans/plan_5p2x4_no_loads.ron: the arms' fastest timing, 38.6 s; the
//!   shipped plan is that cycle slowed for the loads), at 2 cm cells, without its rock
//!   (`rock=None`), and at 1 cm cells, each cut spaced and at every physics step (and
//!   at 2 cm, the monitor too at every physics step, `clearance.check_spacing=0`);
//! - `plan_5p2x4 loaded`: the shipped plan (scenarios/plan_5p2x4.ron, timed for its
//!   loads) over its first 300 s, with the loads: the face cut a tenth of a cell apart (the
//!   default `rock.cut_spacing`), at every physics step (`rock.cut_spacing=0`, and with
//!   the monitor at every physics step too), at 1 cm
//!   cells, and without its rock (`rock=None`, so without loads).
//!
//! Each is `dacr::sim::run` alone: no loading, summary or outputs.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use dacr::scenario::Scenario;
use dacr::sim::model::Model;

fn model(file: &str, set: &[&str]) -> Model {
    let sets: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let file = Scenario::load(Path::new(file), &sets).unwrap_or_else(|e| panic!("{file}: {e}"));
    Model::build(&file).unwrap_or_else(|e| panic!("{e}"))
}

fn rock(c: &mut Criterion) {
    let cases: [(&str, &str, &[&str]); 15] = [
        ("mode2", "rock out of reach (shipped)", &[]),
        ("mode2", "no rock", &["laneway.face=None"]),
        ("mode2", "face at 6.0 m, cutting", &["laneway.face=6.0"]),
        ("mode2", "face at 6.0 m, cut every step", &["laneway.face=6.0", "rock=Some((cut_spacing: 0.0))"]),
        ("plan_5p2x4", "rock, 2 cm cells", &[]),
        ("plan_5p2x4", "no rock", &["rock=None"]),
        ("plan_5p2x4", "rock, 2 cm cells, cut every step", &["rock.cut_spacing=0.0"]),
        (
            "plan_5p2x4",
            "rock, 2 cm cells, cut and checked every step",
            &["rock.cut_spacing=0.0", "clearance.check_spacing=0.0"],
        ),
        ("plan_5p2x4", "rock, 1 cm cells", &["rock.cell=0.01"]),
        ("plan_5p2x4", "rock, 1 cm cells, cut every step", &["rock.cell=0.01", "rock.cut_spacing=0.0"]),
        ("plan_5p2x4 loaded", "rock and loads, 2 cm cells", &["duration=300.0"]),
        ("plan_5p2x4 loaded", "rock and loads, cut every step", &["duration=300.0", "rock.cut_spacing=0.0"]),
        (
            "plan_5p2x4 loaded",
            "rock and loads, cut and checked every step",
            &["duration=300.0", "rock.cut_spacing=0.0", "clearance.check_spacing=0.0"],
        ),
        ("plan_5p2x4 loaded", "rock and loads, 1 cm cells", &["duration=300.0", "rock.cell=0.01"]),
        ("plan_5p2x4 loaded", "no rock", &["duration=300.0", "rock=None", "loads=false"]),
    ];
    for (scenario, case, set) in cases {
        let file = match scenario {
            "plan_5p2x4" => "tests/fixtures/plans/plan_5p2x4_no_loads.ron".to_string(),
            "plan_5p2x4 loaded" => "scenarios/plan_5p2x4.ron".to_string(),
            name => format!("scenarios/{name}.ron"),
        };
        let model = model(&file, set);
        let mut group = c.benchmark_group(scenario);
        group.sample_size(10);
        group.bench_function(case, |b| b.iter(|| black_box(dacr::sim::run(&model, &mut |_| {}))));
        group.finish();
    }
}

criterion_group!(benches, rock);
criterion_main!(benches);
