//! (`RockModel`, `Face`, `DesignSection`, a station x) ⇒ `Quality`: under- and overbreak, relief, areas.
//!
//! Pure functions of the end of a run. At the station x_s a cell is open if its surface lies beyond x_s, and inside the
//! design section if its centre is (signed distance ≥ 0). Underbreak is the rock left
//! inside the section (inside, not open), overbreak the rock taken outside it (open,
//! outside), as survey software reports them per section (e.g. Maptek Vulcan's
//! Over/Under Break). Their depths are measured at the cell centres, plus half a cell
//! for the cell's own extent.

use std::ops::Range;

use serde::Serialize;

use super::face::{Face, RockModel};
use crate::io::bisect::partition_point;

/// The design section of the laneway, constant along x: walls at center_y ± width/2 from
/// the floor up to the springing line floor + wall_height, and over them a roof, flat, or
/// a circular arch through both wall tops rising `arch_rise` at the centre line.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DesignSection {
    /// y in W of the centre line, m.
    pub center_y: f64,
    /// Distance between the walls, m.
    pub width: f64,
    /// z in W of the floor, m.
    pub floor: f64,
    /// Height of the walls above the floor, m.
    pub wall_height: f64,
    /// Rise of the arch above the wall tops, m, at most width/2 (0: a rectangle).
    pub arch_rise: f64,
}

impl DesignSection {
    /// Checks the numbers: finite, positive width and wall height, a rise in [0, width/2].
    pub fn validate(&self) -> Result<(), String> {
        let numbers = [self.center_y, self.width, self.floor, self.wall_height, self.arch_rise];
        if !numbers.iter().all(|v| v.is_finite()) {
            return Err(format!("the design section {self:?} has a number that is not finite"));
        }
        if !(self.width > 0.0 && self.wall_height > 0.0) {
            return Err(format!(
                "the design section's width {} m and wall height {} m must be > 0",
                self.width, self.wall_height
            ));
        }
        if !(self.arch_rise >= 0.0 && self.arch_rise <= self.width / 2.0) {
            return Err(format!(
                "the design section's arch rise {} m must lie in [0, width/2 = {} m]",
                self.arch_rise,
                self.width / 2.0
            ));
        }
        Ok(())
    }

    /// z of the springing line (the wall tops), m.
    pub fn springing(&self) -> f64 {
        self.floor + self.wall_height
    }

    /// The arch's circle as (z of its centre, radius), m, its centre on the centre line;
    /// none for a rectangle. Through the wall tops (±w/2, 0) and the crown (0, rise),
    /// relative to the springing line's midpoint: R = (w²/4 + rise²)/(2·rise), centre at
    /// springing + rise − R.
    pub fn arch(&self) -> Option<(f64, f64)> {
        (self.arch_rise > 0.0).then(|| {
            let half = self.width / 2.0;
            let radius = (half * half + self.arch_rise * self.arch_rise) / (2.0 * self.arch_rise);
            (self.springing() + self.arch_rise - radius, radius)
        })
    }

    /// The bounding box ((y_lo, y_hi), (z_lo, z_hi)) in W, m.
    pub fn bounds(&self) -> ((f64, f64), (f64, f64)) {
        let half = self.width / 2.0;
        ((self.center_y - half, self.center_y + half), (self.floor, self.springing() + self.arch_rise))
    }

    /// Area of the section, m²: the rectangle plus the arch's circular segment
    /// R² acos((R − rise)/R) − (R − rise)·w/2.
    pub fn area(&self) -> f64 {
        let rectangle = self.width * self.wall_height;
        match self.arch() {
            Some((_, radius)) => {
                let below = radius - self.arch_rise;
                rectangle + radius * radius * (below / radius).acos() - below * self.width / 2.0
            }
            None => rectangle,
        }
    }

    /// Whether (y, z) in W lies inside the section (its outline included).
    pub fn contains(&self, y: f64, z: f64) -> bool {
        let half = self.width / 2.0;
        let (left, right, top) = (self.center_y - half, self.center_y + half, self.springing());
        let in_walls = y >= left && y <= right && z >= self.floor;
        match self.arch() {
            None => in_walls && z <= top,
            Some((zc, radius)) => {
                let (dy, dz) = (y - self.center_y, z - zc);
                in_walls && (z <= top || dy * dy + dz * dz <= radius * radius)
            }
        }
    }

    /// Signed distance from (y, z) in W to the section's outline, m: positive inside,
    /// exact (the nearest of the floor, the walls and the roof or arch).
    pub fn signed_distance(&self, y: f64, z: f64) -> f64 {
        let half = self.width / 2.0;
        let (left, right, floor, top) = (self.center_y - half, self.center_y + half, self.floor, self.springing());
        if self.arch().is_none() && y >= left && y <= right && z >= floor && z <= top {
            // inside a rectangle: each side's nearest point is straight across from (y, z)
            // (what `segment_distance` gives, √(d²) = |d|), no square root needed
            return (y - left).min(right - y).min(z - floor).min(top - z);
        }
        let mut nearest = segment_distance((y, z), (left, floor), (right, floor))
            .min(segment_distance((y, z), (left, floor), (left, top)))
            .min(segment_distance((y, z), (right, floor), (right, top)));
        let in_walls = y >= left && y <= right && z >= floor;
        let inside = match self.arch() {
            None => {
                nearest = nearest.min(segment_distance((y, z), (left, top), (right, top)));
                in_walls && z <= top
            }
            Some((zc, radius)) => {
                // the arc: the circle's points at or above the springing line
                let (dy, dz) = (y - self.center_y, z - zc);
                let from_centre = (dy * dy + dz * dz).sqrt();
                let on_arc = from_centre == 0.0 || zc + radius * dz / from_centre >= top;
                let to_arc = if on_arc {
                    (from_centre - radius).abs()
                } else {
                    let corner = |wall: f64| ((y - wall) * (y - wall) + (z - top) * (z - top)).sqrt();
                    corner(left).min(corner(right))
                };
                nearest = nearest.min(to_arc);
                in_walls && (z <= top || from_centre <= radius)
            }
        };
        if inside { nearest } else { -nearest }
    }
}

/// Distance from p to the segment a–b, m.
fn segment_distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (ex, ey) = (b.0 - a.0, b.1 - a.1);
    let length2 = ex * ex + ey * ey;
    let t = if length2 > 0.0 { (((p.0 - a.0) * ex + (p.1 - a.1) * ey) / length2).clamp(0.0, 1.0) } else { 0.0 };
    let (dx, dy) = (p.0 - a.0 - t * ex, p.1 - a.1 - t * ey);
    (dx * dx + dy * dy).sqrt()
}

/// Under- or overbreak at a station.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Break {
    /// Area of the cells, m².
    pub area: f64,
    /// The largest thickness (underbreak: depth inside the outline; overbreak: beyond
    /// it) of a cell centre plus half a cell, m; 0 where there is none.
    pub largest: f64,
    /// (y, z) in W of that cell's centre, m.
    pub at: Option<(f64, f64)>,
}

/// The forming quality of the section at one station.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Quality {
    /// x in W where the section was taken, m.
    pub station: f64,
    /// Rock left inside the design section.
    pub underbreak: Break,
    /// Rock taken outside the design section.
    pub overbreak: Break,
    /// Face relief: the greatest minus the least removal over the design section's cells
    /// that were cut at all, m (in mode 2 mostly the advance during the cycle).
    pub relief: f64,
    /// Scallop height: the deepest ridge of rock the passes leave on the face, m: along
    /// each column of the design section, the removal short of the lower of the greatest
    /// removals above and below a cell (the depth of the valley it lies in, as water
    /// would fill it).
    pub scallop: f64,
    /// Area of the open cells at the station, m².
    pub cut_area: f64,
    /// Area of the design section, m² (exact).
    pub design_area: f64,
    /// How far the face advanced: the median removal over the design section's cells, m
    /// (`median_removal`).
    pub advance: f64,
}

/// The station for forming quality: the model's (`RockSpec.station`) if it fixes one,
/// else the initial face plus half the removal that all but the shallowest 5 % of the
/// design section's cut cells reach (mid-way into the shallowest passes, so the section
/// there is what every pass cut); the initial face where nothing inside was cut.
pub fn station(model: &RockModel, face: &Face, section: &DesignSection) -> f64 {
    station_of(model, &inside_removals(face, &inside_rows(model, section)))
}

/// `station` from the removals of the design section's cells.
fn station_of(model: &RockModel, inside: &[f64]) -> f64 {
    if let Some(x) = model.station() {
        return x;
    }
    let mut cut: Vec<f64> = inside.iter().copied().filter(|&r| r > 0.0).collect();
    if cut.is_empty() {
        return model.grid().x0;
    }
    let k = (cut.len() - 1) * STATION_PERCENTILE / 100;
    let (_, &mut shallow, _) = cut.select_nth_unstable_by(k, f64::total_cmp);
    model.grid().x0 + 0.5 * shallow
}

/// The percentile of the cut cells' removal whose half sets the default station: the
/// shallowest passes, with the odd stray cell ignored.
pub const STATION_PERCENTILE: usize = 5;

/// The removal of every cell of the design section (`inside_rows`), m, row by row.
fn inside_removals(face: &Face, rows: &[Range<usize>]) -> Vec<f64> {
    let mut removals = Vec::with_capacity(rows.iter().map(|r| r.len()).sum());
    for j in 0..face.grid().nz {
        let row = face.removed_row(j);
        removals.extend(rows.iter().zip(row).filter(|(rows, _)| rows.contains(&j)).map(|(_, &r)| r));
    }
    removals
}

/// The removal every cell of the face shares, m, if they all share one (a face the drums
/// never reached, or one cut flat), read from the pyramid without scanning a cell.
fn uniform_removal(face: &Face) -> Option<f64> {
    let (least, greatest) = face.removal_range();
    (least == greatest).then_some(least)
}

/// The rows j of each column i of the grid (fixed y) whose cell centres the design
/// section contains: one run a column, since for a fixed y `contains` holds from the floor
/// up to the roof or the arch and nowhere else (z grows with j, and every test it makes
/// of z is monotone), found by bisection on `contains` itself.
pub fn inside_rows(model: &RockModel, section: &DesignSection) -> Vec<Range<usize>> {
    let grid = model.grid();
    (0..grid.ny)
        .map(|i| {
            let z = |j: usize| model.cell_centre(i, j).1;
            let y = model.cell_centre(i, 0).0;
            let j0 = partition_point(0..grid.nz, |j| z(j) < section.floor);
            let j1 = partition_point(j0..grid.nz, |j| section.contains(y, z(j)));
            j0..j1
        })
        .collect()
}

/// The median removal over the design section's cells, m (0 where no cell is inside):
/// how far the face advanced.
pub fn median_removal(model: &RockModel, face: &Face, section: &DesignSection) -> f64 {
    median_of(inside_removals(face, &inside_rows(model, section)))
}

fn median_of(mut inside: Vec<f64>) -> f64 {
    let n = inside.len();
    if n == 0 {
        return 0.0;
    }
    let (below, &mut middle, _) = inside.select_nth_unstable_by(n / 2, f64::total_cmp);
    if n % 2 == 1 { middle } else { 0.5 * (below.iter().copied().fold(f64::NEG_INFINITY, f64::max) + middle) }
}

/// The forming quality of `face` at its `station`, and the advance: the design section's
/// cells found once for both.
pub fn measure(model: &RockModel, face: &Face, section: &DesignSection) -> Quality {
    let rows = inside_rows(model, section);
    let any_inside = rows.iter().any(|r| !r.is_empty());
    let (station, advance) = match uniform_removal(face) {
        // every inside cell at the one removal r: the 5th percentile and the median are r
        Some(r) if any_inside => (station_of(model, &[r]), r),
        _ => {
            let inside = inside_removals(face, &rows);
            (station_of(model, &inside), median_of(inside))
        }
    };
    Quality { advance, ..assess_rows(model, face, section, station, &rows) }
}

/// The forming quality of `face` at the station x = `station` (m, in W).
pub fn assess(model: &RockModel, face: &Face, section: &DesignSection, station: f64) -> Quality {
    let rows = inside_rows(model, section);
    let advance = median_of(inside_removals(face, &rows));
    Quality { advance, ..assess_rows(model, face, section, station, &rows) }
}

/// `assess` over the design section's cells `rows` (`inside_rows`), its advance left 0.
fn assess_rows(
    model: &RockModel,
    face: &Face,
    section: &DesignSection,
    station: f64,
    rows: &[Range<usize>],
) -> Quality {
    let grid = model.grid();
    let (area, half) = (grid.cell * grid.cell, grid.cell / 2.0);
    let mut quality = Quality {
        station,
        underbreak: Break::default(),
        overbreak: Break::default(),
        relief: 0.0,
        scallop: 0.0,
        cut_area: 0.0,
        design_area: section.area(),
        advance: 0.0,
    };
    let (mut least, mut greatest) = (f64::INFINITY, f64::NEG_INFINITY);
    for j in 0..grid.nz {
        for ((i, inside_rows), &raw) in rows.iter().enumerate().zip(face.removed_row(j)) {
            let surface = grid.x0 + raw;
            let (inside, open) = (inside_rows.contains(&j), surface > station);
            if open {
                quality.cut_area += area;
            }
            // the distance to the outline only for the cells it measures
            let record = |b: &mut Break, thickness: &dyn Fn(f64) -> f64| {
                let (y, z) = model.cell_centre(i, j);
                let thickness = thickness(section.signed_distance(y, z));
                b.area += area;
                if b.at.is_none() || thickness > b.largest {
                    (b.largest, b.at) = (thickness, Some((y, z)));
                }
            };
            match (inside, open) {
                (true, false) => record(&mut quality.underbreak, &|d| d + half),
                (false, true) => record(&mut quality.overbreak, &|d| -d + half),
                _ => {}
            }
            let removed = surface - grid.x0;
            if inside && removed > 0.0 {
                least = least.min(removed);
                greatest = greatest.max(removed);
            }
        }
    }
    if least <= greatest {
        quality.relief = greatest - least;
    }
    quality.scallop = scallop(face, rows);
    quality
}

/// The deepest valley in the removal along any column (fixed y) of the design section
/// (`inside_rows`). Along a column whose greatest removal m first occurs at row p, a cell
/// below p lies in a valley up to the greatest removal at or below it, a cell above p up
/// to the greatest at or above it (the other side reaches m); so three passes row by row
/// (m and p, then upwards to p, then downwards to p) hold only a row of running values.
fn scallop(face: &Face, rows: &[Range<usize>]) -> f64 {
    if uniform_removal(face).is_some() {
        return 0.0;
    }
    let ny = rows.len();
    let (mut peak, mut at) = (vec![f64::NEG_INFINITY; ny], vec![usize::MAX; ny]);
    for j in 0..face.grid().nz {
        for (i, &r) in face.removed_row(j).iter().enumerate() {
            if rows[i].contains(&j) && (at[i] == usize::MAX || r > peak[i]) {
                (peak[i], at[i]) = (r, j);
            }
        }
    }
    let mut deepest = 0.0f64;
    let mut running = vec![0.0f64; ny];
    let columns = || (0..ny).filter(|&i| rows[i].len() >= 3);
    for j in 0..face.grid().nz {
        let row = face.removed_row(j);
        for i in columns().filter(|&i| rows[i].contains(&j) && j <= at[i]) {
            running[i] = running[i].max(row[i]);
            deepest = deepest.max(running[i] - row[i]);
        }
    }
    running.fill(0.0);
    for j in (0..face.grid().nz).rev() {
        let row = face.removed_row(j);
        for i in columns().filter(|&i| rows[i].contains(&j) && j > at[i]) {
            running[i] = running[i].max(row[i]);
            deepest = deepest.max(running[i] - row[i]);
        }
    }
    deepest
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::rock::RockSpec;
    use crate::sim::rock::face::CellRect;

    #[test]
    fn the_arch_passes_through_the_wall_tops_and_the_crown() {
        // width 5, rise 1.5: R = (6.25 + 2.25) / 3 = 17/6, centre 17/6 − 1.5 = 4/3 below the crown's base
        let s = DesignSection { center_y: 1.0, width: 5.0, floor: -2.0, wall_height: 3.0, arch_rise: 1.5 };
        let (zc, radius) = s.arch().unwrap();
        assert!((radius - 17.0 / 6.0).abs() < 1e-15, "radius {radius}");
        assert!((zc - (1.0 - 4.0 / 3.0)).abs() < 1e-15, "centre z {zc}");
        for (case, (y, z)) in [("crown", (1.0, 2.5)), ("left springing", (-1.5, 1.0)), ("right springing", (3.5, 1.0))]
        {
            assert!(s.signed_distance(y, z).abs() < 1e-12, "{case}: {}", s.signed_distance(y, z));
        }
        // at the circle's centre the arc is R away, the walls 2.5, the floor 5/3
        let d = s.signed_distance(1.0, zc);
        assert!((d - (zc + 2.0)).abs() < 1e-12, "circle centre: nearest is the floor, {d}");
        let d = s.signed_distance(1.0, 2.0);
        assert!((d - 0.5).abs() < 1e-12, "half a metre under the crown: {d}");
        let d = s.signed_distance(1.0, 3.0);
        assert!((d + 0.5).abs() < 1e-12, "half a metre over the crown: {d}");
        let d = s.signed_distance(-2.5, 1.5);
        assert!((d + 1.0f64.hypot(0.5)).abs() < 1e-12, "beside a wall top, outside the arc: {d}");
        // 1 m left of the centre line on the springing line: 5/3 from the circle's centre
        // (a 3-4-5 triangle scaled by 1/3), so R − 5/3 = 7/6 inside the arc, nearer than the wall (1.5)
        let d = s.signed_distance(0.0, 1.0);
        assert!((d - 7.0 / 6.0).abs() < 1e-12, "on the springing line 1 m from the centre: {d}");
        // the segment as ∫ sqrt(R² − y²) − (R − rise) dy over the chord
        let segment = radius * radius * (2.5 / radius).asin() - (radius - 1.5) * 2.5;
        assert!((s.area() - (15.0 + segment)).abs() < 1e-12, "area");
        assert!(s.validate().is_ok() && DesignSection { arch_rise: 2.6, ..s }.validate().is_err(), "rise ≤ w/2");
    }

    #[test]
    fn a_rectangle_measures_to_its_nearest_side() {
        let s = DesignSection { center_y: 0.0, width: 4.0, floor: 0.0, wall_height: 3.0, arch_rise: 0.0 };
        for (case, (y, z), expected) in [
            ("centre", (0.0, 1.5), 1.5),
            ("near the floor", (0.5, 0.2), 0.2),
            ("near a wall", (1.9, 1.0), 0.1),
            ("below the floor", (0.0, -0.3), -0.3),
            ("beyond a wall", (2.5, 1.0), -0.5),
            ("off a corner", (2.3, 3.4), -0.5),
        ] {
            assert!((s.signed_distance(y, z) - expected).abs() < 1e-12, "{case}: {}", s.signed_distance(y, z));
        }
    }

    /// A rectangle 2 m × 1 m at cells of 0.1 m; the face opened over y ∈ [−0.8, 1.2],
    /// z ∈ [0.3, 1.3]: underbreak the strips y ∈ [−1, −0.8] and z ∈ [0, 0.3], overbreak
    /// y ∈ [1, 1.2] and z ∈ [1, 1.3].
    #[test]
    fn a_known_pattern_gives_its_areas_and_depths() {
        let section = DesignSection { center_y: 0.0, width: 2.0, floor: 0.0, wall_height: 1.0, arch_rise: 0.0 };
        let spec = RockSpec { cell: 0.1, margin: 0.5, ..RockSpec::default() };
        let (y, z) = section.bounds();
        let model = RockModel::build(&spec, 5.0, y, z).unwrap();
        let grid = *model.grid();
        let mut face = Face::new(&model);
        let open = grid.cells_overlapping((-0.79, 1.19), (0.31, 1.29)).unwrap();
        face.set_removed(open, 1.0);
        // a deeper pocket inside the section, for the relief
        face.set_removed(grid.cells_overlapping((0.01, 0.29), (0.51, 0.69)).unwrap(), 1.25);

        let q = assess(&model, &face, &section, 5.5);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        let under = 2.0 - 1.8 * 0.7;
        assert!(close(q.underbreak.area, under), "underbreak area {} vs {under}", q.underbreak.area);
        // the deepest rock left: a cell of the bottom strip 0.25 above the floor, + 0.05
        assert!(close(q.underbreak.largest, 0.3), "underbreak thickness {}", q.underbreak.largest);
        let (uy, uz) = q.underbreak.at.unwrap();
        assert!(close(uz, 0.25) && (-0.76..=0.76).contains(&uy), "underbreak at ({uy}, {uz})");
        let over = 2.0 * 1.0 - 1.8 * 0.7;
        assert!(close(q.overbreak.area, over), "overbreak area {} vs {over}", q.overbreak.area);
        // the farthest cell taken: the corner (1.15, 1.25), 0.15 and 0.25 beyond the corner (1, 1)
        let corner = 0.15f64.hypot(0.25) + 0.05;
        assert!(close(q.overbreak.largest, corner), "overbreak depth {} vs {corner}", q.overbreak.largest);
        assert_eq!(
            q.overbreak.at.map(|(y, z)| ((y * 100.0).round(), (z * 100.0).round())),
            Some((115.0, 125.0)),
            "where"
        );
        assert!(close(q.cut_area, 2.0), "cut area {}", q.cut_area);
        assert!(close(q.relief, 0.25), "relief {}", q.relief);
        assert!(close(q.design_area, 2.0), "design area {}", q.design_area);

        // a station beyond every surface: nothing open, the whole section underbreak
        let q = assess(&model, &face, &section, 6.5);
        assert!(
            close(q.underbreak.area, 2.0) && q.overbreak.area == 0.0 && q.overbreak.at.is_none(),
            "far station {q:?}"
        );
    }

    #[test]
    fn the_default_station_is_half_way_into_the_shallowest_cuts() {
        let section = DesignSection { center_y: 0.0, width: 2.0, floor: 0.0, wall_height: 1.0, arch_rise: 0.0 };
        let (y, z) = section.bounds();
        let spec = RockSpec { cell: 0.1, ..RockSpec::default() };
        let model = RockModel::build(&spec, 5.0, y, z).unwrap();
        let mut face = Face::new(&model);
        assert_eq!(station(&model, &face, &section), 5.0, "uncut: the face itself");
        // 120 of the 200 inside cells removed 0.8 m, the other 80 0.2 m: the 5th percentile is 0.2
        let grid = *model.grid();
        face.set_removed(grid.cells_overlapping((-0.99, 0.99), (0.01, 0.99)).unwrap(), 0.2);
        face.set_removed(grid.cells_overlapping((-0.99, 0.19), (0.01, 0.99)).unwrap(), 0.8);
        assert!((station(&model, &face, &section) - 5.1).abs() < 1e-12, "half of 0.2 beyond 5");
        // and the median, how far the face advanced
        assert!((median_removal(&model, &face, &section) - 0.8).abs() < 1e-12);
        let fixed = RockModel::build(&RockSpec { station: Some(5.1), ..spec }, 5.0, y, z).unwrap();
        assert_eq!(station(&fixed, &Face::new(&fixed), &section), 5.1, "the spec's station wins");
    }

    #[test]
    fn a_ridge_between_two_passes_is_the_scallop_and_a_slope_is_none() {
        let section = DesignSection { center_y: 0.0, width: 2.0, floor: 0.0, wall_height: 1.0, arch_rise: 0.0 };
        let (y, z) = section.bounds();
        let model = RockModel::build(&RockSpec { cell: 0.1, ..RockSpec::default() }, 5.0, y, z).unwrap();
        let grid = *model.grid();
        let mut face = Face::new(&model);
        // a face removed more the lower it is: relief, but no ridge
        for j in 0..grid.nz {
            let (_, zc) = grid.cell_centre(0, j);
            face.set_removed(CellRect { i0: 0, i1: grid.ny, j0: j, j1: j + 1 }, (1.5 - zc).max(0.0));
        }
        let q = assess(&model, &face, &section, 5.05);
        assert!(q.scallop < 1e-12 && q.relief > 0.8, "{q:?}");
        // two passes 0.6 m deep, the band between them (z 0.4..0.6) only 0.45 m: a 0.15 m ridge
        face.set_removed(grid.cells_overlapping((-0.99, 0.99), (0.01, 0.99)).unwrap(), 0.6);
        face.set_removed(grid.cells_overlapping((-0.99, 0.99), (0.41, 0.59)).unwrap(), 0.45);
        let q = assess(&model, &face, &section, 5.05);
        assert!((q.scallop - 0.15).abs() < 1e-12, "{q:?}");
    }

    /// An arch 5 m wide rising 1.5 m over 3 m walls, on a grid of 0.1 m cells that reaches
    /// beyond it on every side.
    fn arched() -> (DesignSection, RockModel) {
        let section = DesignSection { center_y: 0.3, width: 5.0, floor: -1.0, wall_height: 3.0, arch_rise: 1.5 };
        let (y, z) = section.bounds();
        let model = RockModel::build(&RockSpec { cell: 0.1, margin: 0.5, ..RockSpec::default() }, 5.0, y, z).unwrap();
        (section, model)
    }

    #[test]
    fn each_columns_inside_rows_are_the_cells_whose_centres_the_section_contains() {
        let (arch, model) = arched();
        let rectangle = DesignSection { arch_rise: 0.0, ..arch };
        for section in [arch, rectangle] {
            let grid = *model.grid();
            let rows = inside_rows(&model, &section);
            assert_eq!(rows.len(), grid.ny);
            let mut inside = 0;
            for (i, rows) in rows.iter().enumerate() {
                for j in 0..grid.nz {
                    let (y, z) = grid.cell_centre(i, j);
                    assert_eq!(rows.contains(&j), section.contains(y, z), "{section:?}: cell ({i}, {j})");
                    inside += usize::from(section.contains(y, z));
                }
            }
            // the cells inside cover the section's area to within its outline's band of cells
            let area = inside as f64 * 0.01;
            assert!((area - section.area()).abs() < 0.1 * 2.0 * (section.width + section.wall_height + 2.0), "{area}");
        }
    }

    /// A face with a removal that changes from cell to cell, no two columns alike.
    fn rough_face(model: &RockModel) -> Face {
        let grid = *model.grid();
        let mut face = Face::new(model);
        for j in 0..grid.nz {
            for i in 0..grid.ny {
                let r = ((i * 7919 + j * 104_729 + i * j * 31) % 97) as f64 / 100.0;
                face.set_removed(CellRect { i0: i, i1: i + 1, j0: j, j1: j + 1 }, r);
            }
        }
        face
    }

    #[test]
    fn the_scallop_is_the_deepest_valley_along_any_column_of_the_section() {
        let (section, model) = arched();
        let face = rough_face(&model);
        let grid = *model.grid();
        // by the definition: along each column's inside cells, the lower of the greatest
        // removals at or below and at or above a cell, less its own
        let mut expected = 0.0f64;
        for i in 0..grid.ny {
            let column: Vec<f64> = (0..grid.nz)
                .filter(|&j| {
                    let (y, z) = grid.cell_centre(i, j);
                    section.contains(y, z)
                })
                .map(|j| face.removed(i, j))
                .collect();
            if column.len() < 3 {
                continue;
            }
            for k in 0..column.len() {
                let below = column[..=k].iter().copied().fold(0.0, f64::max);
                let above = column[k..].iter().copied().fold(0.0, f64::max);
                expected = expected.max(below.min(above) - column[k]);
            }
        }
        assert!(expected > 0.5, "the pattern has deep valleys: {expected}");
        let q = measure(&model, &face, &section);
        assert_eq!(q.scallop, expected);
        // measure's station and advance are those of station and median_removal
        assert_eq!(q.station, station(&model, &face, &section));
        assert_eq!(q.advance, median_removal(&model, &face, &section));
        assert_eq!(q, Quality { advance: q.advance, ..assess(&model, &face, &section, q.station) });
    }

    #[test]
    fn a_face_cut_flat_has_no_scallop_and_advances_by_its_cut() {
        let (section, model) = arched();
        let grid = *model.grid();
        let mut face = Face::new(&model);
        face.set_removed(CellRect { i0: 0, i1: grid.ny, j0: 0, j1: grid.nz }, 0.3);
        let q = measure(&model, &face, &section);
        assert_eq!((q.scallop, q.advance), (0.0, 0.3));
        assert!((q.station - 5.15).abs() < 1e-12, "half the cut beyond the face: {}", q.station);
        assert!(q.underbreak.area == 0.0 && (q.cut_area - grid.ny as f64 * grid.nz as f64 * 0.01).abs() < 1e-9);
        // the same as the general path finds, a cell apart from flat
        face.set_removed(CellRect { i0: 0, i1: 1, j0: 0, j1: 1 }, 0.31);
        let rough = measure(&model, &face, &section);
        assert_eq!((rough.advance, rough.station), (0.3, q.station));
    }
}
