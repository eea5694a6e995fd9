//! (`Projection`, head radius) ⇒ `Sections`: the laneway cross-sections each arm alone
//! and both together can cut, looking along the rail.
//!
//! A section is cut at one face: `at_one_face` finds, over the face planes x across the
//! rail, the largest rectangle and arch covered at a single plane, by the head centres
//! that reach that plane (mode 1), or reach it with the rail anywhere in its travel (mode
//! 2, the face fixed while the machine advances), and reports that x. There a cell
//! counts only when it lies wholly inside the disc of the head's radius about a head
//! centre that reaches the plane: a cell centre within r − (√2/2)·cell of a reachable
//! line centre. The rule is conservative: the union of several discs can cover a cell
//! none holds whole, so a section's sides may come out up to about one cell (plus the
//! √2/2 margin) short. The projection over every x (`Coverage::of`) is kept as a
//! figure: it is what no single face can have.
//!
//! The projection of the head centres is dilated by the cutter head's radius: the
//! rotating drum fills the gaps between passes (Sec. 5.2), and whatever the boom's
//! direction the drum contains the ball of that radius about its centre, so it cuts
//! at least that disc of the section around the centre's projection. A section fits
//! when every cell whose centre lies inside it is covered. The largest rectangular
//! section is the largest block of covered cells (the maximal rectangle of a binary
//! grid, by the histogram method); the largest arched section is a pair of vertical
//! walls under a circular arch through their tops, of rise `arch_ratio` × width
//! (0.5: a semicircle, the usual straight-wall semicircular arch), the largest in area
//! over its width, centre, floor and wall height.

use rayon::prelude::*;

use crate::robot::{Geometry, Robot};
use crate::workspace::Projection;

/// The cutter head's size, read off the tip links' collision shapes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadSize {
    /// Radius of the largest ball about the head centre inside a shape centred there
    /// (cylinder: min(radius, length / 2)), smaller arm first; 0 if there is none, m.
    pub inscribed: f64,
    /// Radius of the smallest ball about the head centre holding those shapes, m.
    pub bounding: f64,
}

impl HeadSize {
    /// The heads of both arms; the smaller inscribed and the larger bounding radius.
    pub fn of(robot: &Robot) -> HeadSize {
        let mut size = HeadSize { inscribed: f64::INFINITY, bounding: 0.0 };
        for &tip in &robot.tips {
            let mut inscribed: f64 = 0.0;
            for shape in &robot.links[tip].collisions {
                if shape.origin.translation.vector.norm() > 1e-9 {
                    continue;
                }
                let (inner, outer) = match shape.geometry {
                    Geometry::Cylinder { radius, length } => (radius.min(0.5 * length), radius.hypot(0.5 * length)),
                    Geometry::Capsule { radius, length } => (radius, radius + 0.5 * length),
                    Geometry::Sphere { radius } => (radius, radius),
                    Geometry::Box { size } => (0.5 * size.min(), 0.5 * size.norm()),
                };
                inscribed = inscribed.max(inner);
                size.bounding = size.bounding.max(outer);
            }
            size.inscribed = size.inscribed.min(inscribed);
        }
        size
    }
}

/// A rectangular section, m (rail frame: b across the rail, z up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rectangle {
    pub width: f64,
    pub height: f64,
    pub area: f64,
    /// b of its sides.
    pub b: [f64; 2],
    /// z of its floor and roof.
    pub z: [f64; 2],
}

/// A straight-wall arched section, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arch {
    pub width: f64,
    /// Height of the vertical walls above the floor.
    pub wall_height: f64,
    /// Rise of the arch above the wall tops.
    pub rise: f64,
    /// Floor to crown: wall height + rise.
    pub height: f64,
    pub area: f64,
    /// b of the centre line.
    pub centre: f64,
    /// z of the floor.
    pub floor: f64,
}

impl Arch {
    /// The outline, counter-clockwise from the lower left corner (b, z), with `n` + 1
    /// points on the arch from the right wall's top to the left's.
    pub fn outline(&self, n: usize) -> Vec<(f64, f64)> {
        let half = 0.5 * self.width;
        let top = self.floor + self.wall_height;
        let radius = arch_radius(self.width, self.rise);
        // the arch's centre lies `below` under the wall tops; a is the angle from the vertical
        let below = radius - self.rise;
        let reach = half.atan2(below);
        let mut points = vec![(self.centre - half, self.floor), (self.centre + half, self.floor)];
        for i in 0..=n {
            let a = reach - 2.0 * reach * i as f64 / n as f64;
            points.push((self.centre + radius * a.sin(), top - below + radius * a.cos()));
        }
        points
    }
}

impl Rectangle {
    /// The four corners (b, z), counter-clockwise from the lower left.
    pub fn outline(&self) -> Vec<(f64, f64)> {
        vec![(self.b[0], self.z[0]), (self.b[1], self.z[0]), (self.b[1], self.z[1]), (self.b[0], self.z[1])]
    }
}

/// The largest sections one covered region holds.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionFit {
    pub rectangle: Option<Rectangle>,
    pub arch: Option<Arch>,
    /// Covered area, m².
    pub covered_area: f64,
}

/// Covered cells: the projection of some set dilated by the head radius.
#[derive(Clone, Debug, PartialEq)]
pub struct Coverage {
    pub cell: f64,
    pub b0: f64,
    pub z0: f64,
    pub nb: usize,
    pub nz: usize,
    pub cells: Vec<bool>,
}

impl Coverage {
    /// The projection of `set` (0 left, 1 right, 2 both) dilated by `radius`, on a grid
    /// grown by the radius on every side.
    pub fn of(projection: &Projection, set: usize, radius: f64) -> Coverage {
        let h = projection.cell;
        let grow = (radius / h).ceil() as usize + 1;
        let (nb, nz) = (projection.nb + 2 * grow, projection.nz + 2 * grow);
        let mut seeds = vec![false; nb * nz];
        for k in 0..projection.nz {
            for j in 0..projection.nb {
                let i = k * projection.nb + j;
                let hit = match set {
                    0 | 1 => projection.cells[set][i],
                    _ => projection.cells[0][i] || projection.cells[1][i],
                };
                seeds[(k + grow) * nb + j + grow] = hit;
            }
        }
        Coverage {
            cell: h,
            b0: projection.b0 - grow as f64 * h,
            z0: projection.z0 - grow as f64 * h,
            nb,
            nz,
            cells: dilate(&seeds, nb, nz, radius / h),
        }
    }

    /// The largest sections in the covered cells; the arches rise `arch_ratio` × width.
    pub fn fit(&self, arch_ratio: f64) -> SectionFit {
        let h = self.cell;
        let covered_area = self.cells.iter().filter(|&&c| c).count() as f64 * h * h;
        let rectangle = largest_rectangle(&self.cells, self.nb, self.nz).map(|r| self.rectangle(r));
        let arch = self.largest_arch(arch_ratio);
        SectionFit { rectangle, arch, covered_area }
    }

    /// The section of a block of cells (column, row, width, height).
    fn rectangle(&self, (j, k, w, hgt): (usize, usize, usize, usize)) -> Rectangle {
        let h = self.cell;
        Rectangle {
            width: w as f64 * h,
            height: hgt as f64 * h,
            area: (w * hgt) as f64 * h * h,
            b: [self.b0 + j as f64 * h, self.b0 + (j + w) as f64 * h],
            z: [self.z0 + k as f64 * h, self.z0 + (k + hgt) as f64 * h],
        }
    }

    /// The largest straight-wall arch: over every centre line (a cell centre or a cell
    /// edge) and half-width in cells, the longest run of rows wide enough for the walls,
    /// topped by the highest wall top at which the arch still fits.
    fn largest_arch(&self, ratio: f64) -> Option<Arch> {
        let (nb, nz, h) = (self.nb, self.nz, self.cell);
        // runs of covered cells to the left and right of each cell, itself included
        let mut left = vec![0u32; nb * nz];
        let mut right = vec![0u32; nb * nz];
        for k in 0..nz {
            for j in 0..nb {
                let i = k * nb + j;
                if self.cells[i] {
                    left[i] = 1 + if j > 0 { left[i - 1] } else { 0 };
                }
                let jr = nb - 1 - j;
                let ir = k * nb + jr;
                if self.cells[ir] {
                    right[ir] = 1 + if jr + 1 < nb { right[ir + 1] } else { 0 };
                }
            }
        }
        // centre c: a cell centre for even c (cell c/2), the edge after cell c/2 for odd c;
        // the best area so far over all centres prunes the search (an f64 ≥ 0 orders as its bits)
        let global = std::sync::atomic::AtomicU64::new(0);
        let best = (0..2 * nb - 1)
            .into_par_iter()
            .map(|c| {
                let (cell, on_edge) = (c / 2, c % 2 == 1);
                // cells each side of the centre line that are covered, per row
                // (−1: not even the centre cell, for a centre on a cell)
                let side: Vec<i64> = (0..nz)
                    .map(|k| {
                        let i = k * nb + cell;
                        if on_edge { left[i].min(right[i + 1]) as i64 } else { left[i].min(right[i]) as i64 - 1 }
                    })
                    .collect();
                let mut best: Option<(f64, Arch)> = None;
                let widest = side.iter().copied().max().unwrap_or(0);
                for m in (1..=widest).rev() {
                    let m_cells = m as f64;
                    // walls of 2m + 1 cells about a centre, 2m about an edge
                    let width = if on_edge { 2.0 * m_cells } else { 2.0 * m_cells + 1.0 } * h;
                    let rise = ratio * width;
                    let radius = arch_radius(width, rise);
                    let bound = width * (nz as f64 * h) + segment_area(width, rise, radius);
                    if f64::from_bits(global.load(std::sync::atomic::Ordering::Relaxed)) > bound {
                        break;
                    }
                    let mut k = 0;
                    while k < nz {
                        if side[k] < m {
                            k += 1;
                            continue;
                        }
                        let floor = k;
                        while k < nz && side[k] >= m {
                            k += 1;
                        }
                        // walls on rows floor..top; find the highest top whose arch fits
                        // (rows above the grid are not covered)
                        let fits = |top: usize| {
                            (top..)
                                .map_while(|row| {
                                    let y = (row - top) as f64 * h + 0.5 * h;
                                    (y < rise).then_some((row, y))
                                })
                                .all(|(row, y)| {
                                    let half = arch_half_width(y, rise, radius);
                                    let need = if on_edge { (half / h + 0.5).floor() } else { (half / h).floor() };
                                    side.get(row).copied().unwrap_or(-1) as f64 >= need
                                })
                        };
                        let most = width * (k - floor) as f64 * h + segment_area(width, rise, radius);
                        if f64::from_bits(global.load(std::sync::atomic::Ordering::Relaxed)) > most {
                            continue;
                        }
                        // an arch that fits over a top fits over any lower one: bisect
                        let highest = fits(floor + 1).then(|| {
                            let (mut lo, mut hi) = (floor + 1, k);
                            while lo < hi {
                                let mid = (lo + hi).div_ceil(2);
                                if fits(mid) { lo = mid } else { hi = mid - 1 }
                            }
                            lo
                        });
                        if let Some(top) = highest {
                            let wall = (top - floor) as f64 * h;
                            let area = width * wall + segment_area(width, rise, radius);
                            global.fetch_max(area.to_bits(), std::sync::atomic::Ordering::Relaxed);
                            if best.as_ref().is_none_or(|(a, _)| area > *a) {
                                let centre = self.b0 + (cell as f64 + if on_edge { 1.0 } else { 0.5 }) * h;
                                let floor_z = self.z0 + floor as f64 * h;
                                best = Some((
                                    area,
                                    Arch {
                                        width,
                                        wall_height: wall,
                                        rise,
                                        height: wall + rise,
                                        area,
                                        centre,
                                        floor: floor_z,
                                    },
                                ));
                            }
                        }
                    }
                }
                best
            })
            .collect::<Vec<_>>();
        // the largest; ties go to the first centre from the low side
        best.into_iter()
            .flatten()
            .fold(None, |acc: Option<(f64, Arch)>, (a, arch)| match acc {
                Some((b, _)) if b >= a => acc,
                _ => Some((a, arch)),
            })
            .map(|(_, arch)| arch)
    }
}

/// The largest sections cut at one face plane, each with its plane.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceSections {
    /// The largest rectangle and the face plane x (rail frame, rail at 0) it is cut at.
    pub rectangle: Option<(f64, Rectangle)>,
    /// The largest arch and its face plane x.
    pub arch: Option<(f64, Arch)>,
}

impl Coverage {
    /// The cells of a grid every `step` lines of the projection's that lie wholly inside
    /// the discs of `radius` about the head centres of `set` (0 left, 1 right, 2 both)
    /// reaching the plane x = `face` with the rail anywhere in [0, `travel`].
    pub fn at_face(projection: &Projection, set: usize, radius: f64, face: f64, travel: f64, step: usize) -> Coverage {
        let (h, cell) = (projection.cell, projection.cell * step as f64);
        let (nb_lines, nz_lines) = (projection.nb.div_ceil(step), projection.nz.div_ceil(step));
        let inner = (radius - cell * std::f64::consts::FRAC_1_SQRT_2).max(0.0);
        let grow = (inner / cell).ceil() as usize + 1;
        let (nb, nz) = (nb_lines + 2 * grow, nz_lines + 2 * grow);
        let mut seeds = vec![false; nb * nz];
        let arms: &[usize] = match set {
            0 => &[0],
            1 => &[1],
            _ => &[0, 1],
        };
        for k in 0..nz_lines {
            for j in 0..nb_lines {
                let line = k * step * projection.nb + j * step;
                seeds[(k + grow) * nb + j + grow] =
                    arms.iter().any(|&a| projection.lines[a].reaches(line, face, travel));
            }
        }
        // the coarse cells are centred on the lines they keep
        let offset = 0.5 * h - 0.5 * cell - grow as f64 * cell;
        Coverage {
            cell,
            b0: projection.b0 + offset,
            z0: projection.z0 + offset,
            nb,
            nz,
            cells: dilate(&seeds, nb, nz, inner / cell),
        }
    }
}

/// Lines of the projection a cell of the coarse search holds (4: 0.1 m at 0.025 m).
const COARSE: usize = 4;

/// The largest rectangle and arch of `set` cut at one face plane, for a rail travel of
/// `travel` (0: mode 1): every plane 4 cells apart on a grid 4 times coarser first, then
/// the best of each within 4 cells of it on the full grid. Ties go to the plane of lower x.
pub fn at_one_face(projection: &Projection, set: usize, radius: f64, travel: f64, arch_ratio: f64) -> FaceSections {
    let h = projection.cell;
    let arms: &[usize] = match set {
        0 => &[0],
        1 => &[1],
        _ => &[0, 1],
    };
    let Some([lo, hi]) =
        arms.iter().filter_map(|&a| projection.lines[a].x_range()).reduce(|a, b| [a[0].min(b[0]), a[1].max(b[1])])
    else {
        return FaceSections { rectangle: None, arch: None };
    };
    let hi = hi + travel;
    let coarse = COARSE as f64 * h;
    let planes: Vec<f64> = (0..=((hi - lo) / coarse).ceil() as usize).map(|i| lo + i as f64 * coarse).collect();
    // the larger area, the first plane on a tie
    fn best<T>(found: Vec<Option<(f64, f64, T)>>) -> Option<(f64, T)> {
        found
            .into_iter()
            .flatten()
            .fold(None, |acc: Option<(f64, f64, T)>, x| match &acc {
                Some(a) if a.0 >= x.0 => acc,
                _ => Some(x),
            })
            .map(|(_, face, t)| (face, t))
    }
    let rectangle_at = |face: f64, step: usize| {
        let coverage = Coverage::at_face(projection, set, radius, face, travel, step);
        largest_rectangle(&coverage.cells, coverage.nb, coverage.nz).map(|r| (face, coverage.rectangle(r)))
    };
    let arch_at = |face: f64, step: usize| {
        let coverage = Coverage::at_face(projection, set, radius, face, travel, step);
        coverage.largest_arch(arch_ratio).map(|a| (a.area, face, a))
    };
    // the coarse search
    let coarse_rect = best(planes.par_iter().map(|&f| rectangle_at(f, COARSE).map(|(f, r)| (r.area, f, r))).collect());
    let coarse_arch = best(planes.par_iter().map(|&f| arch_at(f, COARSE)).collect());
    // refined near the best plane of each
    let near = |centre: f64, every: usize| -> Vec<f64> {
        let n = COARSE / every;
        (0..=2 * n).map(|i| centre + (i as f64 - n as f64) * every as f64 * h).collect()
    };
    let rectangle = coarse_rect.and_then(|(face, _)| {
        best(near(face, 1).par_iter().map(|&f| rectangle_at(f, 1).map(|(f, r)| (r.area, f, r))).collect())
    });
    let arch = coarse_arch.and_then(|(face, _)| best(near(face, 2).par_iter().map(|&f| arch_at(f, 1)).collect()));
    FaceSections { rectangle, arch }
}

/// Radius of a circular arch of span `width` and rise `rise`.
fn arch_radius(width: f64, rise: f64) -> f64 {
    (0.25 * width * width + rise * rise) / (2.0 * rise)
}

/// Half-width of the arch at height `y` above its springing line.
fn arch_half_width(y: f64, rise: f64, radius: f64) -> f64 {
    let d = y + radius - rise;
    (radius * radius - d * d).max(0.0).sqrt()
}

/// Area under the arch above its springing line.
fn segment_area(width: f64, rise: f64, radius: f64) -> f64 {
    let below = radius - rise;
    let half_angle = (0.5 * width).atan2(below);
    radius * radius * half_angle - below * 0.5 * width
}

/// Cells within `r` cells (centre to centre) of a seed cell.
fn dilate(seeds: &[bool], nb: usize, nz: usize, r: f64) -> Vec<bool> {
    // distance along each row to the nearest seed, then the rows within r
    let far = f64::INFINITY;
    let mut along = vec![far; nb * nz];
    for k in 0..nz {
        let row = &seeds[k * nb..(k + 1) * nb];
        let out = &mut along[k * nb..(k + 1) * nb];
        let mut last = None;
        for j in 0..nb {
            if row[j] {
                last = Some(j);
            }
            if let Some(l) = last {
                out[j] = (j - l) as f64;
            }
        }
        let mut next = None;
        for j in (0..nb).rev() {
            if row[j] {
                next = Some(j);
            }
            if let Some(n) = next {
                out[j] = out[j].min((n - j) as f64);
            }
        }
    }
    let reach = r.floor() as isize;
    (0..nz * nb)
        .into_par_iter()
        .map(|i| {
            let (k, j) = ((i / nb) as isize, i % nb);
            (-reach..=reach).any(|dk| {
                let kk = k + dk;
                kk >= 0 && (kk as usize) < nz && {
                    let d = along[kk as usize * nb + j];
                    d * d + (dk * dk) as f64 <= r * r
                }
            })
        })
        .collect()
}

/// The largest all-true block: (column, row, width, height) in cells.
fn largest_rectangle(cells: &[bool], nb: usize, nz: usize) -> Option<(usize, usize, usize, usize)> {
    let mut heights = vec![0usize; nb];
    let mut best: Option<(usize, (usize, usize, usize, usize))> = None;
    // rows from the top down: heights of covered columns reaching down from row k
    for k in (0..nz).rev() {
        for j in 0..nb {
            heights[j] = if cells[k * nb + j] { heights[j] + 1 } else { 0 };
        }
        let mut stack: Vec<usize> = Vec::new();
        for j in 0..=nb {
            let here = if j < nb { heights[j] } else { 0 };
            while let Some(&top) = stack.last() {
                if heights[top] < here {
                    break;
                }
                stack.pop();
                let height = heights[top];
                let start = stack.last().map_or(0, |&s| s + 1);
                let width = j - start;
                let area = width * height;
                if area > 0 && best.is_none_or(|(a, _)| area > a) {
                    best = Some((area, (start, k, width, height)));
                }
            }
            stack.push(j);
        }
    }
    best.map(|(_, r)| r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_largest_rectangle_of_an_l_shape_is_its_long_arm() {
        // 6 wide, 4 high; the top two rows only 2 wide
        let (nb, nz) = (6, 4);
        let mut cells = vec![false; nb * nz];
        for k in 0..nz {
            for j in 0..nb {
                cells[k * nb + j] = k < 2 || j < 2;
            }
        }
        assert_eq!(largest_rectangle(&cells, nb, nz), Some((0, 0, 6, 2)));
    }

    #[test]
    fn dilation_by_a_radius_makes_a_disc_of_cells() {
        let n = 11;
        let mut seeds = vec![false; n * n];
        seeds[5 * n + 5] = true;
        let disc = dilate(&seeds, n, n, 3.0);
        let count = disc.iter().filter(|&&c| c).count();
        // lattice points with i² + j² ≤ 9: 29
        assert_eq!(count, 29);
        assert!(disc[5 * n + 8] && !disc[8 * n + 8]);
    }

    #[test]
    fn a_semicircular_arch_has_the_area_of_half_a_disc() {
        let r = arch_radius(2.0, 1.0);
        assert!((r - 1.0).abs() < 1e-15);
        assert!((segment_area(2.0, 1.0, r) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((arch_half_width(0.0, 1.0, r) - 1.0).abs() < 1e-15);
        // a flatter arch: span 4, rise 1 → radius 2.5
        assert!((arch_radius(4.0, 1.0) - 2.5).abs() < 1e-15);
    }

    #[test]
    fn the_largest_arch_in_a_covered_box_fills_it() {
        // a covered box 4 m wide and 5 m high at 0.05 m cells: the best semicircular
        // arch spans the width, with walls up to 5 − 2 = 3 m
        let h = 0.05;
        let (nb, nz) = (80, 100);
        let coverage = Coverage { cell: h, b0: 0.0, z0: 0.0, nb, nz, cells: vec![true; nb * nz] };
        let fit = coverage.fit(0.5);
        let arch = fit.arch.unwrap();
        assert!((arch.width - 4.0).abs() < 1e-9, "{arch:?}");
        assert!((arch.height - 5.0).abs() <= h + 1e-9, "{arch:?}");
        let rect = fit.rectangle.unwrap();
        assert!((rect.area - 20.0).abs() < 1e-9);
        let outline = arch.outline(8);
        assert_eq!(outline.len(), 11);
        // the arch starts on the right wall's top and ends on the left's, through the crown
        let (right, left, crown) = (outline[2], outline[10], outline[6]);
        let top = arch.floor + arch.wall_height;
        assert!((right.0 - (arch.centre + 2.0)).abs() < 1e-9 && (right.1 - top).abs() < 1e-9, "{right:?}");
        assert!((left.0 - (arch.centre - 2.0)).abs() < 1e-9 && (left.1 - top).abs() < 1e-9, "{left:?}");
        assert!((crown.1 - (arch.floor + arch.height)).abs() < 1e-9, "{crown:?}");
    }
}
