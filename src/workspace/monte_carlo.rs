//! (robot, mode, seed) ⇒ Monte Carlo volumes (Algorithm 1): configurations streamed in
//! chunks, both heads by batched forward kinematics, marked in a voxel grid of bits.

use rayon::prelude::*;

use crate::io::random::Xoshiro256PlusPlus;
use crate::robot::batch_fk::{HeadBatch, Kernel, LANES, Lanes, vectorised};
use crate::robot::{JointKind, Robot};
use crate::workspace::reach::{RailFrame, Reach};
use crate::workspace::{CHUNK, MonteCarlo, SetVolumes, WorkspaceError, WorkspaceMode, WorkspaceSpec};

/// A voxel grid of bits in the rail frame: rows along a, padded to whole words.
#[derive(Clone, Debug)]
pub(super) struct Grid {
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
pub(super) type VirtualLink = ([([f64; 2], f64); 2], f64);

/// The first head centres drawn, per arm (root frame, m).
pub(super) type Clouds = [Vec<[f32; 3]>; 2];

/// Algorithm 1 for one mode: the sampling ranges and how a sample becomes two heads.
pub(super) struct Sampler<'a> {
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
    pub(super) fn new(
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
    pub(super) fn run(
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
pub(super) type WorkerOutput = ([Vec<u64>; 2], u64, Vec<(u64, [Vec<[f32; 3]>; 2])>);

/// The chunks `first`, `first + every`, ... of a sampler's stream.
pub(super) struct Worker<'a> {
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
pub(super) struct Marks<'a> {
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
pub(super) fn turned(p: [f64; 3], (axis, yaw_sign): ([f64; 2], f64), s: f64, l1: f64, frame: RailFrame) -> [f64; 3] {
    let norm = (s * s + l1 * l1).sqrt();
    let (cos, sin) = (l1 / norm, -yaw_sign * s / norm);
    let centre = [axis[0] + s * frame.u[0], axis[1] + s * frame.u[1]];
    let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
    [centre[0] + cos * dx - sin * dy, centre[1] + sin * dx + cos * dy, p[2]]
}

#[cfg(test)]
mod tests {
    use super::*;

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
