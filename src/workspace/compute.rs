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

use rayon::prelude::*;

use crate::io::error::ScenarioError;
use crate::io::random::Xoshiro256PlusPlus;
use crate::robot::batch_fk::{HeadBatch, Kernel, LANES, Lanes, vectorised};
use crate::robot::{Arm, JointKind, Robot};
use crate::scenario::ScenarioFile;
use crate::workspace::reach::{RailFrame, Reach, ReachError, intersection, swept, union};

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
    /// Per arm, `cells[k * nb + j]` for the cell j across, k up.
    pub cells: [Vec<bool>; 2],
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

/// Centres (i + 0.5)·h in [lo, hi]: (first i, how many).
fn centres_in(lo: f64, hi: f64, h: f64) -> (i64, i64) {
    let first = (lo / h - 0.5).ceil() as i64;
    let last = (hi / h - 0.5).floor() as i64;
    (first, (last - first + 1).max(0))
}

/// Running totals of a set's voxel centres.
#[derive(Clone, Copy, Debug)]
struct Tally {
    count: u64,
    sum: [f64; 3],
    lo: [f64; 3],
    hi: [f64; 3],
}

impl Default for Tally {
    fn default() -> Self {
        Tally { count: 0, sum: [0.0; 3], lo: [f64::INFINITY; 3], hi: [f64::NEG_INFINITY; 3] }
    }
}

impl Tally {
    /// Adds the centres of a line (b, z) that lie in `intervals`.
    fn add_line(&mut self, intervals: &[[f64; 2]], b: f64, z: f64, h: f64) {
        for &[lo, hi] in intervals {
            let (first, n) = centres_in(lo, hi, h);
            if n == 0 {
                continue;
            }
            let nf = n as f64;
            self.count += n as u64;
            // Σ (i + 0.5) h over i = first .. first + n − 1
            self.sum[0] += h * (nf * first as f64 + 0.5 * nf * (nf - 1.0) + 0.5 * nf);
            self.sum[1] += nf * b;
            self.sum[2] += nf * z;
            let ends = [(first as f64 + 0.5) * h, ((first + n - 1) as f64 + 0.5) * h];
            for (i, (lo_i, hi_i)) in [(ends[0], ends[1]), (b, b), (z, z)].into_iter().enumerate() {
                self.lo[i] = self.lo[i].min(lo_i);
                self.hi[i] = self.hi[i].max(hi_i);
            }
        }
    }

    fn merge(&mut self, other: &Tally) {
        self.count += other.count;
        for i in 0..3 {
            self.sum[i] += other.sum[i];
            self.lo[i] = self.lo[i].min(other.lo[i]);
            self.hi[i] = self.hi[i].max(other.hi[i]);
        }
    }

    fn location(&self) -> Option<Location> {
        (self.count > 0).then(|| Location {
            bounds: std::array::from_fn(|i| [self.lo[i], self.hi[i]]),
            centroid: self.sum.map(|s| s / self.count as f64),
        })
    }
}

/// Lattice centres (i + 0.5)·h covering [lo, hi].
fn lattice(lo: f64, hi: f64, h: f64) -> std::ops::Range<i64> {
    (lo / h).floor() as i64..(hi / h).ceil() as i64
}

/// The exact grids at voxel size `h` of mode 1 and mode 2 (the rail swept by
/// `travels[0]` and `travels[1]`), over the lines whose (b, z) lie in `lines`; with
/// `project`, which lines hold reachable centres in the first.
fn exact_grids(
    reaches: &[Reach; 2],
    travels: [f64; 2],
    h: f64,
    lines: [[f64; 2]; 2],
    project: bool,
) -> ([ExactGrid; 2], Option<Projection>) {
    let (bs, zs) = (lattice(lines[0][0], lines[0][1], h), lattice(lines[1][0], lines[1][1], h));
    let nb = (bs.end - bs.start) as usize;
    // one layer of lines at a time, in parallel; totals summed in layer order
    type Layer = ([[Tally; 4]; 2], [Vec<bool>; 2]);
    let layers: Vec<Layer> = zs
        .clone()
        .into_par_iter()
        .map(|k| {
            let z = (k as f64 + 0.5) * h;
            let mut tallies = [[Tally::default(); 4]; 2];
            let width = if project { nb } else { 0 };
            let mut hit = [vec![false; width], vec![false; width]];
            for (jj, j) in bs.clone().enumerate() {
                let b = (j as f64 + 0.5) * h;
                let lines = reaches.each_ref().map(|r| r.intervals(b, z));
                if project {
                    for a in 0..2 {
                        hit[a][jj] = !lines[a].is_empty();
                    }
                }
                for (t, &travel) in tallies.iter_mut().zip(&travels) {
                    let sets = lines.each_ref().map(|l| swept(l, travel));
                    t[0].add_line(&sets[0], b, z, h);
                    t[1].add_line(&sets[1], b, z, h);
                    t[2].add_line(&union(&sets[0], &sets[1]), b, z, h);
                    t[3].add_line(&intersection(&sets[0], &sets[1]), b, z, h);
                }
            }
            (tallies, hit)
        })
        .collect();
    let grids = [0, 1].map(|m| {
        let mut totals = [Tally::default(); 4];
        for (tallies, _) in &layers {
            for (total, t) in totals.iter_mut().zip(&tallies[m]) {
                total.merge(t);
            }
        }
        let volume = |t: &Tally| t.count as f64 * h * h * h;
        ExactGrid {
            voxel: h,
            volumes: SetVolumes {
                left: volume(&totals[0]),
                right: volume(&totals[1]),
                union: volume(&totals[2]),
                overlap: volume(&totals[3]),
            },
            overlap: totals[3].location(),
            union: totals[2].location(),
        }
    });
    let projection = project.then(|| Projection {
        cell: h,
        b0: bs.start as f64 * h,
        z0: zs.start as f64 * h,
        nb,
        nz: layers.len(),
        cells: [0, 1].map(|a| layers.iter().flat_map(|(_, hit)| hit[a].iter().copied()).collect()),
    });
    (grids, projection)
}

/// A voxel grid of bits in the rail frame: rows along a, padded to whole words.
#[derive(Clone, Debug)]
struct Grid {
    origin: [f64; 3],
    voxel: f64,
    n: [usize; 3],
    row_words: usize,
}

impl Grid {
    fn new(bounds: [[f64; 2]; 3], voxel: f64) -> Result<Grid, WorkspaceError> {
        // one empty voxel of margin on every side, so no occupied voxel is on the edge
        let origin = bounds.map(|[lo, _]| ((lo / voxel).floor() - 1.0) * voxel);
        let n: [usize; 3] = std::array::from_fn(|i| ((bounds[i][1] - origin[i]) / voxel).ceil() as usize + 2);
        let row_words = n[0].div_ceil(64);
        let voxels = (row_words * 64) as u64 * n[1] as u64 * n[2] as u64;
        if voxels > 1 << 35 {
            return Err(WorkspaceError::GridTooLarge { voxels, voxel });
        }
        Ok(Grid { origin, voxel, n, row_words })
    }

    fn words(&self) -> usize {
        self.row_words * self.n[1] * self.n[2]
    }

    /// The bit of a rail-frame point, if it is inside the grid.
    #[inline(always)]
    fn bit(&self, p: [f64; 3]) -> Option<usize> {
        let mut index = [0usize; 3];
        let per_voxel = 1.0 / self.voxel;
        for i in 0..3 {
            let c = (p[i] - self.origin[i]) * per_voxel;
            if !(c >= 0.0 && c < self.n[i] as f64) {
                return None;
            }
            // truncation is the floor of a non-negative number
            index[i] = c as usize;
        }
        Some(((index[2] * self.n[1] + index[1]) * self.row_words) * 64 + index[0])
    }

    /// (occupied, interior) voxels of the set whose word `w` is `word(w)`.
    fn count(&self, word: impl Fn(usize) -> u64 + Sync) -> (u64, u64) {
        let (rw, ny) = (self.row_words, self.n[1]);
        let layer = rw * ny;
        (0..self.n[2])
            .into_par_iter()
            .map(|k| {
                let mut counts = (0u64, 0u64);
                for j in 0..ny {
                    for m in 0..rw {
                        let w = (k * ny + j) * rw + m;
                        let c = word(w);
                        if c == 0 {
                            continue;
                        }
                        let before = (c << 1) | if m > 0 { word(w - 1) >> 63 } else { 0 };
                        let after = (c >> 1) | if m + 1 < rw { word(w + 1) << 63 } else { 0 };
                        let mut inner = c & before & after;
                        inner &= if j > 0 { word(w - rw) } else { 0 };
                        inner &= if j + 1 < ny { word(w + rw) } else { 0 };
                        inner &= if k > 0 { word(w - layer) } else { 0 };
                        inner &= if k + 1 < self.n[2] { word(w + layer) } else { 0 };
                        counts.0 += c.count_ones() as u64;
                        counts.1 += inner.count_ones() as u64;
                    }
                }
                counts
            })
            .collect::<Vec<_>>()
            .iter()
            .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
    }
}

/// The paper's virtual-link rail: per arm, its yaw axis point (x, y) and yaw sign; and L1.
type VirtualLink = ([([f64; 2], f64); 2], f64);

/// The first head centres drawn, per arm (root frame, m).
type Clouds = [Vec<[f32; 3]>; 2];

/// Algorithm 1 for one mode: the sampling ranges and how a sample becomes two heads.
struct Sampler<'a> {
    batch: &'a HeadBatch,
    frame: RailFrame,
    /// Per column: lower bound and width of the uniform draw.
    ranges: Vec<(f64, f64)>,
    rail: usize,
    /// The paper's virtual-link turn, if used.
    virtual_link: Option<VirtualLink>,
    stream: u64,
}

impl<'a> Sampler<'a> {
    fn new(
        robot: &Robot,
        batch: &'a HeadBatch,
        reaches: &[Reach; 2],
        mode: WorkspaceMode,
        travel: f64,
        virtual_link: bool,
    ) -> Sampler<'a> {
        let ranges = robot
            .dofs
            .iter()
            .enumerate()
            .map(|(d, dof)| {
                if d == robot.rail {
                    (0.0, travel)
                } else if dof.kind == JointKind::Revolute
                    && dof.limits.upper - dof.limits.lower >= std::f64::consts::TAU
                {
                    (-std::f64::consts::PI, std::f64::consts::TAU)
                } else {
                    (dof.limits.lower, dof.limits.upper - dof.limits.lower)
                }
            })
            .collect();
        let virtual_link = virtual_link.then(|| {
            let arm = |r: &Reach| ([r.geometry.yaw_point.x, r.geometry.yaw_point.y], r.geometry.yaw_sign);
            let l1 =
                reaches[0].frame.coordinates([reaches[0].geometry.yaw_point.x, reaches[0].geometry.yaw_point.y, 0.0])
                    [1];
            ([arm(&reaches[0]), arm(&reaches[1])], l1.abs())
        });
        let stream = match (mode, virtual_link.is_some()) {
            (WorkspaceMode::Mode1, _) => 1,
            (WorkspaceMode::Mode2, false) => 2,
            (WorkspaceMode::Mode2, true) => 3,
        };
        Sampler { batch, frame: reaches[0].frame, ranges, rail: robot.rail, virtual_link, stream }
    }

    /// Draws chunk `chunk` (configurations `chunk·CHUNK ..`, at most `total`) and hands
    /// each head centre (rail frame) to `marks.mark(arm, index, point)`.
    #[inline(always)]
    fn chunk(&self, seed: u64, chunk: u64, total: u64, marks: &mut Marks) {
        let mut rng = Xoshiro256PlusPlus::for_chunk(seed, self.stream, chunk);
        let start = chunk * CHUNK;
        let count = CHUNK.min(total - start);
        let mut q = vec![Lanes([0.0; LANES]); self.ranges.len()];
        for group in 0..count.div_ceil(LANES as u64) {
            // column by column, all lanes of each
            for (d, &(lo, width)) in self.ranges.iter().enumerate() {
                let mut u = [0.0; LANES];
                for value in &mut u {
                    *value = lo + rng.next_f64() * width;
                }
                q[d] = Lanes(u);
            }
            let heads = self.batch.heads(&q);
            for lane in 0..LANES {
                let index = start + group * LANES as u64 + lane as u64;
                if index >= start + count {
                    break;
                }
                for (arm, head) in heads.iter().enumerate() {
                    let mut p = [head[0].0[lane], head[1].0[lane], head[2].0[lane]];
                    if let Some((arms, l1)) = &self.virtual_link {
                        p = turned(p, arms[arm], q[self.rail].0[lane], *l1, self.frame);
                    }
                    marks.mark(arm, index, self.frame.coordinates(p));
                }
            }
        }
    }

    /// The whole stream into voxel grids: the Monte Carlo volumes and the first head
    /// centres of each arm.
    fn run(
        &self,
        spec: &WorkspaceSpec,
        bounds: [[f64; 2]; 3],
        voxel: f64,
    ) -> Result<(MonteCarlo, Clouds), WorkspaceError> {
        let grid = Grid::new(bounds, voxel)?;
        let chunks = spec.samples.div_ceil(CHUNK);
        let workers = spec.threads.min(chunks as usize).max(1);
        let keep = (spec.cloud_points as u64).min(spec.samples);
        // each worker takes chunks w, w + workers, ... into its own grids
        let results: Vec<WorkerOutput> = (0..workers)
            .into_par_iter()
            .map(|w| {
                vectorised(Worker { sampler: self, grid: &grid, spec, first: w as u64, every: workers as u64, keep })
            })
            .collect();

        // merge in worker order: OR the bits, concatenate the clouds by chunk
        let mut bits = [vec![0u64; grid.words()], vec![0u64; grid.words()]];
        let mut outside = 0;
        let mut pieces = Vec::new();
        for (worker_bits, worker_outside, worker_clouds) in results {
            for (all, mine) in bits.iter_mut().zip(worker_bits) {
                all.iter_mut().zip(mine).for_each(|(a, m)| *a |= m);
            }
            outside += worker_outside;
            pieces.extend(worker_clouds);
        }
        pieces.sort_by_key(|(chunk, _)| *chunk);
        let mut clouds: [Vec<[f32; 3]>; 2] = [Vec::new(), Vec::new()];
        for (_, cloud) in pieces {
            for (all, part) in clouds.iter_mut().zip(cloud) {
                all.extend(part);
            }
        }

        // volumes of the four sets
        let [l, r] = &bits;
        let counts =
            [grid.count(|w| l[w]), grid.count(|w| r[w]), grid.count(|w| l[w] | r[w]), grid.count(|w| l[w] & r[w])];
        let v3 = voxel * voxel * voxel;
        let volumes = |f: &dyn Fn((u64, u64)) -> f64| SetVolumes {
            left: f(counts[0]) * v3,
            right: f(counts[1]) * v3,
            union: f(counts[2]) * v3,
            overlap: f(counts[3]) * v3,
        };
        Ok((
            MonteCarlo {
                samples: spec.samples,
                voxel,
                estimate: volumes(&|(o, i)| 0.5 * (o + i) as f64),
                occupied: volumes(&|(o, _)| o as f64),
                interior: volumes(&|(_, i)| i as f64),
                outside_grid: outside,
            },
            clouds,
        ))
    }
}

/// One worker's grids (left, right), head centres outside them, and its share of the
/// clouds by chunk.
type WorkerOutput = ([Vec<u64>; 2], u64, Vec<(u64, [Vec<[f32; 3]>; 2])>);

/// The chunks `first`, `first + every`, ... of a sampler's stream.
struct Worker<'a> {
    sampler: &'a Sampler<'a>,
    grid: &'a Grid,
    spec: &'a WorkspaceSpec,
    first: u64,
    every: u64,
    /// Configurations kept for the clouds (the first ones).
    keep: u64,
}

impl Kernel for Worker<'_> {
    type Output = WorkerOutput;

    #[inline(always)]
    fn run(self) -> WorkerOutput {
        let (grid, spec) = (self.grid, self.spec);
        let chunks = spec.samples.div_ceil(CHUNK);
        let mut marks = Marks {
            grid,
            frame: self.sampler.frame,
            keep: self.keep,
            bits: [vec![0u64; grid.words()], vec![0u64; grid.words()]],
            outside: 0,
            cloud: [Vec::new(), Vec::new()],
        };
        let mut clouds = Vec::new();
        let mut chunk = self.first;
        while chunk < chunks {
            self.sampler.chunk(spec.seed, chunk, spec.samples, &mut marks);
            if !marks.cloud[0].is_empty() {
                clouds.push((chunk, std::mem::take(&mut marks.cloud)));
            }
            chunk += self.every;
        }
        (marks.bits, marks.outside, clouds)
    }
}

/// Where a worker marks its head centres.
struct Marks<'a> {
    grid: &'a Grid,
    frame: RailFrame,
    keep: u64,
    bits: [Vec<u64>; 2],
    outside: u64,
    /// Head centres of configurations below `keep` in the current chunk (root frame).
    cloud: [Vec<[f32; 3]>; 2],
}

impl Marks<'_> {
    #[inline(always)]
    fn mark(&mut self, arm: usize, index: u64, p: [f64; 3]) {
        match self.grid.bit(p) {
            Some(bit) => self.bits[arm][bit / 64] |= 1 << (bit % 64),
            None => self.outside += 1,
        }
        if index < self.keep {
            let root = self.frame.point(p[0], p[1], p[2]);
            self.cloud[arm].push([root[0] as f32, root[1] as f32, root[2] as f32]);
        }
    }
}

/// The head centre `p` of the paper's virtual-link rail: turned about its arm's yaw
/// axis (at rail position s) by −yaw_sign·atan(s / L1), the turn its yaw reference
/// takes (dacr-geometry.md, item 3). Cosine and sine come from a square root, not
/// from `atan`, so the result is the same on any platform.
#[inline(always)]
fn turned(p: [f64; 3], (axis, yaw_sign): ([f64; 2], f64), s: f64, l1: f64, frame: RailFrame) -> [f64; 3] {
    let norm = (s * s + l1 * l1).sqrt();
    let (cos, sin) = (l1 / norm, -yaw_sign * s / norm);
    let centre = [axis[0] + s * frame.u[0], axis[1] + s * frame.u[1]];
    let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
    [centre[0] + cos * dx - sin * dy, centre[1] + sin * dx + cos * dy, p[2]]
}

/// `v` rounded to `digits` significant digits.
pub fn round_sig(v: f64, digits: i32) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(digits - 1 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centres_are_counted_inside_closed_intervals() {
        // centres 0.05, 0.15, 0.25, ... at h = 0.1
        assert_eq!(centres_in(0.0, 0.3, 0.1), (0, 3));
        assert_eq!(centres_in(0.05, 0.05, 0.1), (0, 1));
        assert_eq!(centres_in(0.06, 0.14, 0.1), (1, 0));
        assert_eq!(centres_in(-0.2, 0.0, 0.1), (-2, 2));
    }

    #[test]
    fn a_tally_sums_and_bounds_the_centres() {
        let mut t = Tally::default();
        t.add_line(&[[0.0, 0.3]], 1.0, 2.0, 0.1);
        assert_eq!(t.count, 3);
        let loc = t.location().unwrap();
        assert!((loc.centroid[0] - 0.15).abs() < 1e-12);
        assert!((loc.bounds[0][0] - 0.05).abs() < 1e-12 && (loc.bounds[0][1] - 0.25).abs() < 1e-12);
        assert_eq!(loc.centroid[1..], [1.0, 2.0]);
    }

    #[test]
    fn a_grids_count_finds_the_interior_of_a_block() {
        let grid = Grid::new([[0.0, 1.0], [0.0, 1.0], [0.0, 1.0]], 0.25).unwrap();
        let mut bits = vec![0u64; grid.words()];
        // a 3 × 3 × 3 block of voxels: one interior
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    let p = [0.125 + 0.25 * i as f64, 0.125 + 0.25 * j as f64, 0.125 + 0.25 * k as f64];
                    let bit = grid.bit(p).unwrap();
                    bits[bit / 64] |= 1 << (bit % 64);
                }
            }
        }
        assert_eq!(grid.count(|w| bits[w]), (27, 1));
    }

    #[test]
    fn the_virtual_link_turn_is_minus_atan_of_the_advance_over_l1() {
        let frame = RailFrame { u: [1.0, 0.0], w: [0.0, 1.0] };
        // a head 5 m straight ahead of the left yaw axis at (0, 1), rail at 1 m, L1 = 1 m: turned by −45°
        let p = turned([6.0, 1.0, 0.5], ([0.0, 1.0], 1.0), 1.0, 1.0, frame);
        let half = 5.0 / 2f64.sqrt();
        assert!((p[0] - (1.0 + half)).abs() < 1e-12 && (p[1] - (1.0 - half)).abs() < 1e-12 && p[2] == 0.5, "{p:?}");
    }
}
