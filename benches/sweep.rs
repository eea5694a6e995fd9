//! Throughput of a 64-run sweep of mode-2 variants (`scenarios/sweep_mode2_64.ron`),
//! with one and with two jobs: runs per second, and the scaling between them.
//!
//! `cargo bench --bench sweep`

use std::path::Path;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use dacr::sweep::run::{Shard, run_shard};

fn sweep(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("dacr-bench-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let planned = dacr::sweep::plan::plan(Path::new("scenarios/sweep_mode2_64.ron"), &dir).expect("the sweep plans");
    let runs = dir.join("runs");
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.throughput(Throughput::Elements(planned.info.runs as u64));
    for jobs in [1, 2] {
        group.bench_function(format!("{} mode-2 runs, {jobs} jobs", planned.info.runs), |b| {
            b.iter_batched(
                || {
                    let _ = std::fs::remove_dir_all(&runs);
                    std::fs::create_dir_all(&runs).unwrap();
                },
                |_| run_shard(&dir, Shard::ALL, jobs, &|_, _, _, _| {}).unwrap(),
                BatchSize::PerIteration,
            )
        });
    }
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, sweep);
criterion_main!(benches);
