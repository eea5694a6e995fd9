//! (Robot, `WorkspaceSpec`) ⇒ `Workspace`: each arm's reachable set and the associated
//! workspace (AW, the union of both), in mode 1 (rail fixed) and mode 2 (rail over
//! its travel T), by Monte Carlo (Algorithm 1) and by an exact grid.
//!
//! - **Monte Carlo** (Sec. 3.2, Algorithm 1): N configurations, every joint uniform in
//!   its range, both heads by the compiled chains' forward kinematics
//!   (`batch_fk`), marked in a voxel grid. The samples are streamed in chunks of
//!   2¹⁶, chunk c drawn from the generator of (seed, mode, c) (`random`), so memory
//!   does not grow with N and any number of threads sets the same voxels (occupancy
//!   is an OR). The volume is the occupied voxels with those on the boundary (an
//!   empty face neighbour) counted half, at a voxel size chosen for about 20 samples
//!   a voxel; the raw occupied and interior volumes are given beside it.
//! - **Exact grid**: voxel centres tested by the arms' closed-form inverse kinematics
//!   (`reach`), a line of centres along the rail at a time; mode 2 sweeps each
//!   line's intervals by T. At three voxel sizes, to show convergence; the finest is
//!   the best estimate. The overlap of the two arms' sets is located by its bounding
//!   box and centroid there.
//! - **Projection** onto the plane across the rail (the y-z plane for a rail along
//!   x): which lines of the finest grid hold any reachable point, per arm, in mode 1.
//!   A prismatic rail moves the sets along the line of sight, so mode 2 projects the
//!   same. `section` takes it from there.
//!
//! Coordinates are the rail frame of `reach::RailFrame` (a along the rail, b across,
//! z up), which is the base frame B at the start of the cycle, rail at 0, for a rail
//! along x.

use crate::io::error::ScenarioError;
use crate::robot::batch_fk::HeadBatch;
use crate::robot::{Arm, Robot};
use crate::scenario::ScenarioFile;
use crate::workspace::exact::exact_grids;
use crate::workspace::monte_carlo::Sampler;
use crate::workspace::reach::{RailFrame, Reach, ReachError};

/// Configurations per chunk of the Monte Carlo stream.
pub const CHUNK: u64 = 1 << 16;

/// Samples a voxel is given on average when the Monte Carlo voxel size is chosen.
pub const SAMPLES_PER_VOXEL: f64 = 20.0;

/// What to compute.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkspaceSpec {
    /// Monte Carlo configurations N per mode (the paper: 10,000).
    pub samples: u64,
    /// Seed of the generator.
    pub seed: u64,
    /// Worker threads for the Monte Carlo stream and the exact grids (≥ 1).
    pub threads: usize,
    /// Rail travel T of mode 2, m (≥ 0).
    pub rail_travel: f64,
    /// Mode 2 by the paper's virtual-link rail: the yaw reference turns by −atan(s/L1)
    /// as the rail advances by s (Monte Carlo only).
    pub paper_virtual_link: bool,
    /// The finest exact voxel size, m; the other two are twice and four times it.
    pub exact_voxel: f64,
    /// The Monte Carlo voxel size, m (`None`: about 20 samples a voxel).
    pub monte_carlo_voxel: Option<f64>,
    /// Head centres kept per arm and mode for the point clouds (the first ones drawn).
    pub cloud_points: usize,
}

impl Default for WorkspaceSpec {
    fn default() -> Self {
        WorkspaceSpec {
            samples: 10_000_000,
            seed: 1,
            threads: 1,
            rail_travel: 0.92,
            paper_virtual_link: false,
            exact_voxel: 0.025,
            monte_carlo_voxel: None,
            cloud_points: 200_000,
        }
    }
}

/// A workspace request that cannot be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum WorkspaceError {
    #[error("the number of samples N is 0; give N ≥ 1 (the paper uses 10000)")]
    NoSamples,
    #[error("the rail travel is {0} m; give a travel ≥ 0 (the distance the rail covers in mode 2)")]
    NegativeRailTravel(f64),
    #[error("the {what} is {value} m; give a positive size")]
    BadVoxel { what: &'static str, value: f64 },
    #[error("{threads} threads; give at least 1")]
    NoThreads { threads: usize },
    #[error("joint `{joint}`: lower limit {lower} is above upper limit {upper}; swap them in robot.joint_limits")]
    InvertedRange { joint: String, lower: f64, upper: f64 },
    #[error("the Monte Carlo grid would hold {voxels} voxels at {voxel} m; give a larger voxel or fewer samples")]
    GridTooLarge { voxels: u64, voxel: f64 },
    #[error(transparent)]
    Reach(#[from] ReachError),
}

/// Volumes of the four sets, m³.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SetVolumes {
    pub left: f64,
    pub right: f64,
    /// The associated workspace: reachable by either arm.
    pub union: f64,
    /// Reachable by both arms.
    pub overlap: f64,
}

/// Where a set lies: the bounding box of its voxel centres and their centroid (rail frame, m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Location {
    /// `[lower, upper]` per coordinate (a, b, z).
    pub bounds: [[f64; 2]; 3],
    pub centroid: [f64; 3],
}

/// One exact grid.
#[derive(Clone, Debug, PartialEq)]
pub struct ExactGrid {
    /// Voxel size, m.
    pub voxel: f64,
    pub volumes: SetVolumes,
    /// Where the overlap lies (`None`: it is empty at this resolution).
    pub overlap: Option<Location>,
    /// Where the union lies.
    pub union: Option<Location>,
}

/// The Monte Carlo estimate of one mode.
#[derive(Clone, Debug, PartialEq)]
pub struct MonteCarlo {
    pub samples: u64,
    /// Voxel size, m.
    pub voxel: f64,
    /// Occupied voxels with boundary voxels counted half: the estimate.
    pub estimate: SetVolumes,
    /// All occupied voxels (an upper estimate).
    pub occupied: SetVolumes,
    /// Occupied voxels whose six face neighbours are occupied (a lower estimate).
    pub interior: SetVolumes,
    /// Head centres that fell outside the grid (0 unless the grid is wrong).
    pub outside_grid: u64,
}

/// The working modes of Sec. 5.2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WorkspaceMode {
    /// Rail fixed.
    Mode1,
    /// Rail over its travel.
    Mode2,
}

impl WorkspaceMode {
    /// "mode1" or "mode2".
    pub fn name(self) -> &'static str {
        match self {
            WorkspaceMode::Mode1 => "mode1",
            WorkspaceMode::Mode2 => "mode2",
        }
    }
}

/// One mode's results.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeResult {
    pub mode: WorkspaceMode,
    /// Rail travel T, m (0 in mode 1).
    pub rail_travel: f64,
    /// Whether the paper's virtual-link rail was used (mode 2 only).
    pub paper_virtual_link: bool,
    /// Exact grids, coarsest first (empty for the virtual-link rail, which has no exact method here).
    pub exact: Vec<ExactGrid>,
    pub monte_carlo: MonteCarlo,
    /// The first head centres drawn, per arm (root frame, m).
    pub clouds: [Vec<[f32; 3]>; 2],
}

impl ModeResult {
    /// The best estimate of the volumes and how it was obtained.
    pub fn best(&self) -> (SetVolumes, String) {
        match self.exact.last() {
            Some(grid) => (grid.volumes, format!("exact grid, {} m voxels", grid.voxel)),
            None => (
                self.monte_carlo.estimate,
                format!(
                    "Monte Carlo occupancy, {} m voxels, N = {}, boundary voxels counted half",
                    round_sig(self.monte_carlo.voxel, 4),
                    self.monte_carlo.samples
                ),
            ),
        }
    }
}

/// Which cells of the plane across the rail hold a reachable head centre (mode 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Projection {
    /// Cell size, m.
    pub cell: f64,
    /// b of the first cell's lower edge, m.
    pub b0: f64,
    /// z of the first cell's lower edge, m.
    pub z0: f64,
    /// Cells across (b) and up (z).
    pub nb: usize,
    pub nz: usize,
    /// Per arm, `cells[k * nb + j]` for the cell j across, k up: whether the head centre
    /// reaches the line along the rail through the cell's centre at any x.
    pub cells: [Vec<bool>; 2],
    /// Per arm, the x intervals (rail frame, rail at 0) the head centre reaches along each
    /// of those lines, for sections at one face plane.
    pub lines: [LineReach; 2],
}

/// The reachable intervals along each line of a grid, stored flat.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct LineReach {
    /// Line i's intervals are `intervals[start[i]..start[i + 1]]`.
    start: Vec<u32>,
    intervals: Vec<[f64; 2]>,
}

impl LineReach {
    /// The lines' intervals, in line order.
    pub fn from_lines<'a>(lines: impl Iterator<Item = &'a Vec<[f64; 2]>>) -> LineReach {
        let mut reach = LineReach { start: vec![0], intervals: Vec::new() };
        for line in lines {
            reach.intervals.extend_from_slice(line);
            reach.start.push(reach.intervals.len() as u32);
        }
        reach
    }

    /// The sorted, disjoint x intervals along line `i`.
    pub fn line(&self, i: usize) -> &[[f64; 2]] {
        &self.intervals[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// The smallest and largest x reached on any line.
    pub fn x_range(&self) -> Option<[f64; 2]> {
        let lo = self.intervals.iter().map(|i| i[0]).reduce(f64::min)?;
        let hi = self.intervals.iter().map(|i| i[1]).reduce(f64::max)?;
        Some([lo, hi])
    }

    /// Whether the head centre reaches line `i` at the plane x = `face` with the rail
    /// anywhere in [0, `travel`] (it carries the arm forward, so the arm's own x is in
    /// [face − travel, face]).
    pub fn reaches(&self, i: usize, face: f64, travel: f64) -> bool {
        self.line(i).iter().any(|&[lo, hi]| lo <= face && face - travel <= hi)
    }
}

/// Everything the workspace analysis gives.
#[derive(Clone, Debug, PartialEq)]
pub struct Workspace {
    pub spec: WorkspaceSpec,
    pub modes: [ModeResult; 2],
    pub projection: Projection,
    pub frame: RailFrame,
}

impl Workspace {
    /// Computes both modes, their volumes and the projection.
    pub fn compute(robot: &Robot, spec: &WorkspaceSpec) -> Result<Workspace, WorkspaceError> {
        check(robot, spec)?;
        let reaches = [Reach::of(robot, Arm::Left)?, Reach::of(robot, Arm::Right)?];
        let pool = rayon::ThreadPoolBuilder::new().num_threads(spec.threads).build().expect("a thread pool");
        pool.install(|| {
            // exact grids, coarse to fine, both modes on the same lines; the coarsest
            // over a box that surely holds the sets, the finer ones over what it found
            let h = spec.exact_voxel;
            let travels = [0.0, spec.rail_travel];
            let everywhere = conservative_bounds(&reaches, 0.0);
            let (coarse, _) = exact_grids(&reaches, travels, 4.0 * h, [everywhere[1], everywhere[2]], false);
            let found = coarse[1].union.map_or([everywhere[1], everywhere[2]], |u| {
                let [_, b, z] = pad(u.bounds, 8.0 * h);
                [b, z]
            });
            let (middle, _) = exact_grids(&reaches, travels, 2.0 * h, found, false);
            let (fine, projection) = exact_grids(&reaches, travels, h, found, true);
            let [[c1, c2], [m1, m2], [f1, f2]] = [coarse, middle, fine];
            let (exact1, exact2) = (vec![c1, m1, f1], vec![c2, m2, f2]);
            let projection = projection.expect("the finest grids project");
            let batch = HeadBatch::new(robot);
            let mode = |mode: WorkspaceMode, exact: Vec<ExactGrid>| -> Result<ModeResult, WorkspaceError> {
                let travel = if mode == WorkspaceMode::Mode1 { 0.0 } else { spec.rail_travel };
                let virtual_link = mode == WorkspaceMode::Mode2 && spec.paper_virtual_link;
                let finest = exact.last().expect("three grids");
                let bounds = match (&finest.union, virtual_link) {
                    (Some(location), false) => pad(location.bounds, 4.0 * finest.voxel),
                    _ => conservative_bounds(&reaches, travel),
                };
                let mean = 0.5 * (finest.volumes.left + finest.volumes.right);
                let voxel = spec
                    .monte_carlo_voxel
                    .unwrap_or_else(|| (SAMPLES_PER_VOXEL * mean.max(1e-9) / spec.samples as f64).cbrt());
                let sampler = Sampler::new(robot, &batch, &reaches, mode, travel, virtual_link);
                let (monte_carlo, clouds) = sampler.run(spec, bounds, voxel)?;
                Ok(ModeResult {
                    mode,
                    rail_travel: travel,
                    paper_virtual_link: virtual_link,
                    exact: if virtual_link { Vec::new() } else { exact },
                    monte_carlo,
                    clouds,
                })
            };
            Ok(Workspace {
                spec: spec.clone(),
                modes: [mode(WorkspaceMode::Mode1, exact1)?, mode(WorkspaceMode::Mode2, exact2)?],
                projection,
                frame: reaches[0].frame,
            })
        })
    }
}

/// A scenario's robot with its limit overrides (see `scenario::load_robot`).
pub fn scenario_robot(source: &ScenarioFile) -> Result<Robot, ScenarioError> {
    crate::scenario::load_robot(source).map(|(robot, _)| robot)
}

/// Checks the request and the joint ranges it will sample.
fn check(robot: &Robot, spec: &WorkspaceSpec) -> Result<(), WorkspaceError> {
    if spec.samples == 0 {
        return Err(WorkspaceError::NoSamples);
    }
    if !(spec.rail_travel >= 0.0 && spec.rail_travel.is_finite()) {
        return Err(WorkspaceError::NegativeRailTravel(spec.rail_travel));
    }
    if !(spec.exact_voxel > 0.0 && spec.exact_voxel.is_finite()) {
        return Err(WorkspaceError::BadVoxel { what: "exact voxel size", value: spec.exact_voxel });
    }
    if let Some(v) = spec.monte_carlo_voxel
        && !(v > 0.0 && v.is_finite())
    {
        return Err(WorkspaceError::BadVoxel { what: "Monte Carlo voxel size", value: v });
    }
    if spec.threads == 0 {
        return Err(WorkspaceError::NoThreads { threads: 0 });
    }
    for dof in &robot.dofs {
        if dof.limits.lower > dof.limits.upper {
            return Err(WorkspaceError::InvertedRange {
                joint: dof.name.clone(),
                lower: dof.limits.lower,
                upper: dof.limits.upper,
            });
        }
    }
    Ok(())
}

/// A box grown by `margin` on every side.
fn pad(bounds: [[f64; 2]; 3], margin: f64) -> [[f64; 2]; 3] {
    bounds.map(|[lo, hi]| [lo - margin, hi + margin])
}

/// A box that holds both arms' sets for any heading (rail frame), swept by `travel`.
fn conservative_bounds(reaches: &[Reach; 2], travel: f64) -> [[f64; 2]; 3] {
    let [l, r] = [reaches[0].bounds(), reaches[1].bounds()];
    let mut out: [[f64; 2]; 3] = std::array::from_fn(|i| [l[i][0].min(r[i][0]), l[i][1].max(r[i][1])]);
    out[0][1] += travel;
    out
}

/// `v` rounded to `digits` significant digits.
pub fn round_sig(v: f64, digits: i32) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(digits - 1 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}
