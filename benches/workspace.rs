//! Sampling speed of the associated workspace: both heads' forward kinematics per
//! configuration (one thread and every core), and the whole N = 10⁷ report.
//!
//! `cargo bench --bench workspace`

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dacr::io::random::Xoshiro256PlusPlus;
use dacr::robot::batch_fk::{HeadBatch, Kernel, LANES, Lanes, vectorised};
use dacr::workspace::report::{Sections, WorkspaceSummary, figures};
use dacr::workspace::section::HeadSize;
use dacr::workspace::{Workspace, WorkspaceSpec};
use dacr::{Robot, RobotNames};
use rayon::prelude::*;

/// Configurations a block; a block's joints and heads stay in the cache.
const BLOCK: usize = 4096;

fn robot() -> Robot {
    Robot::load(Path::new("urdf/dacr.urdf"), &RobotNames::default()).expect("urdf/dacr.urdf loads")
}

/// Lane groups of random configurations within the URDF's limits.
fn configurations(robot: &Robot, seed: u64) -> Vec<Vec<Lanes>> {
    let mut rng = Xoshiro256PlusPlus::from_seed(seed);
    (0..BLOCK / LANES)
        .map(|_| {
            robot
                .dofs
                .iter()
                .map(|d| {
                    let (lo, hi) = (d.limits.lower, d.limits.upper);
                    Lanes([0; LANES].map(|_| lo + rng.next_f64() * (hi - lo)))
                })
                .collect()
        })
        .collect()
}

/// Passes over a block a thread makes per measured iteration (so that waking the
/// threads is a small part of it).
const PASSES: usize = 32;

/// Both heads of every configuration of a block, `passes` times, summed so that none
/// is optimised away.
struct Block<'a> {
    batch: &'a HeadBatch,
    groups: &'a [Vec<Lanes>],
    passes: usize,
}

impl Kernel for Block<'_> {
    type Output = f64;
    #[inline(always)]
    fn run(self) -> f64 {
        let mut sum = Lanes([0.0; LANES]);
        for _ in 0..self.passes {
            for q in self.groups {
                let [l, r] = self.batch.heads(q);
                sum = sum + l[0] + l[1] + l[2] + r[0] + r[1] + r[2];
            }
        }
        sum.0.iter().sum()
    }
}

fn forward_kinematics(c: &mut Criterion) {
    let robot = robot();
    let batch = HeadBatch::new(&robot);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let blocks: Vec<Vec<Vec<Lanes>>> = (0..cores as u64).map(|s| configurations(&robot, s)).collect();
    let mut group = c.benchmark_group("forward kinematics of both heads");
    group.throughput(Throughput::Elements((BLOCK * PASSES) as u64));
    group.bench_function("1 thread, per configuration", |b| {
        b.iter(|| vectorised(Block { batch: &batch, groups: black_box(&blocks[0]), passes: PASSES }))
    });
    group.throughput(Throughput::Elements((BLOCK * PASSES * blocks.len()) as u64));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(cores).build().unwrap();
    group.bench_function(format!("{cores} threads, per configuration"), |b| {
        b.iter(|| {
            pool.install(|| {
                blocks
                    .par_iter()
                    .with_max_len(1)
                    .map(|blk| vectorised(Block { batch: &batch, groups: black_box(blk), passes: PASSES }))
                    .sum::<f64>()
            })
        })
    });
    group.finish();
}

fn report(c: &mut Criterion) {
    let robot = robot();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let spec = WorkspaceSpec { samples: 10_000_000, threads, ..WorkspaceSpec::default() };
    let mut group = c.benchmark_group("workspace report");
    group.sample_size(10);
    group.bench_function(format!("N = 1e7, {threads} threads, volumes + sections + summary + figures"), |b| {
        b.iter(|| {
            let workspace = Workspace::compute(&robot, &spec).unwrap();
            let sections = Sections::of(&workspace, HeadSize::of(&robot), 0.5);
            let summary = WorkspaceSummary::of("mode2", &robot.name, &workspace, &sections);
            let svgs = figures(&workspace, &sections).unwrap();
            black_box((summary, svgs))
        })
    });
    group.finish();
}

criterion_group!(benches, forward_kinematics, report);
criterion_main!(benches);
