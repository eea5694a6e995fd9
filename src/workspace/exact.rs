//! (both arms' reach, rail travels, voxel size) ⇒ exact volumes: voxel centres tested by
//! the closed-form reach a line along the rail at a time, mode 2 sweeping each line's
//! intervals by the travel; and the projection of the finest grid across the rail.

use rayon::prelude::*;

use crate::workspace::reach::{Reach, intersection, swept, union};
use crate::workspace::{ExactGrid, LineReach, Location, Projection, SetVolumes};

/// Centres (i + 0.5)·h in [lo, hi]: (first i, how many).
pub(super) fn centres_in(lo: f64, hi: f64, h: f64) -> (i64, i64) {
    let first = (lo / h - 0.5).ceil() as i64;
    let last = (hi / h - 0.5).floor() as i64;
    (first, (last - first + 1).max(0))
}

/// Running totals of a set's voxel centres.
#[derive(Clone, Copy, Debug)]
pub(super) struct Tally {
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
pub(super) fn lattice(lo: f64, hi: f64, h: f64) -> std::ops::Range<i64> {
    (lo / h).floor() as i64..(hi / h).ceil() as i64
}

/// The exact grids at voxel size `h` of mode 1 and mode 2 (the rail swept by
/// `travels[0]` and `travels[1]`), over the lines whose (b, z) lie in `lines`; with
/// `project`, which lines hold reachable centres in the first.
pub(super) fn exact_grids(
    reaches: &[Reach; 2],
    travels: [f64; 2],
    h: f64,
    lines: [[f64; 2]; 2],
    project: bool,
) -> ([ExactGrid; 2], Option<Projection>) {
    let (bs, zs) = (lattice(lines[0][0], lines[0][1], h), lattice(lines[1][0], lines[1][1], h));
    let nb = (bs.end - bs.start) as usize;
    // one layer of lines at a time, in parallel; totals summed in layer order
    type Layer = ([[Tally; 4]; 2], [Vec<Vec<[f64; 2]>>; 2]);
    let layers: Vec<Layer> = zs
        .clone()
        .into_par_iter()
        .map(|k| {
            let z = (k as f64 + 0.5) * h;
            let mut tallies = [[Tally::default(); 4]; 2];
            let width = if project { nb } else { 0 };
            let mut hit: [Vec<Vec<[f64; 2]>>; 2] = [Vec::with_capacity(width), Vec::with_capacity(width)];
            for j in bs.clone() {
                let b = (j as f64 + 0.5) * h;
                let lines = reaches.each_ref().map(|r| r.intervals(b, z));
                if project {
                    for a in 0..2 {
                        hit[a].push(lines[a].clone());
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
        cells: [0, 1].map(|a| layers.iter().flat_map(|(_, hit)| hit[a].iter().map(|l| !l.is_empty())).collect()),
        lines: [0, 1].map(|a| LineReach::from_lines(layers.iter().flat_map(|(_, hit)| hit[a].iter()))),
    });
    (grids, projection)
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
}
