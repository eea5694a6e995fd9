//! (a run with a rock) ⇒ the rock's figures: the face's depth map, the section cut at the
//! station over the design outline, and the volume removed over time.
//!
//! Both maps are drawn as the face would be seen from ahead of it, looking back at the
//! machine: y of the world frame W to the right, z up.

use crate::io::plot::{Panel, PlotError, Raster, Series, panels_svg};
use crate::sim::cutting::CuttingReport;
use crate::sim::model::{Model, RockSetup};
use crate::sim::rock::{CellRect, DesignSection, Face, RockModel};
use rayon::prelude::*;

/// The depth map's display cell, m (whole face cells are averaged into it).
pub const DEPTH_CELL: f64 = 0.1;

/// Colour bands of the depth map, shallow to deep (viridis, eight stops).
const RAMP: [[u8; 3]; 8] = [
    [68, 1, 84],
    [70, 50, 126],
    [54, 92, 141],
    [39, 127, 142],
    [31, 161, 135],
    [74, 193, 109],
    [160, 218, 57],
    [253, 231, 37],
];

/// Points of the design section's outline, closed, m in W (y, z).
pub fn design_outline(design: &DesignSection) -> Vec<(f64, f64)> {
    let ((left, right), _) = design.bounds();
    let (floor, top) = (design.floor, design.springing());
    let mut points = vec![(left, top), (left, floor), (right, floor), (right, top)];
    if let Some((zc, radius)) = design.arch() {
        // from the right wall top over the crown to the left one
        let start = (top - zc).atan2(right - design.center_y);
        let end = std::f64::consts::PI - start;
        let n = 48;
        for k in 1..n {
            let a = start + (end - start) * k as f64 / n as f64;
            points.push((design.center_y + radius * a.cos(), zc + radius * a.sin()));
        }
    }
    points
}

/// The face's removal averaged over display cells of [`DEPTH_CELL`], in bands of equal
/// depth up to the deepest; uncut cells stay empty.
fn depth_raster(face: &Face) -> Raster {
    let grid = face.grid();
    let ratio = ((DEPTH_CELL / grid.cell).round() as usize).max(1);
    let (nx, ny) = (grid.ny.div_ceil(ratio), grid.nz.div_ceil(ratio));
    let mut depths = vec![0.0; nx * ny];
    for (k, depth) in depths.iter_mut().enumerate() {
        let (iy, iz) = (k % nx, k / nx);
        let (i0, j0) = (iy * ratio, iz * ratio);
        let (i1, j1) = ((i0 + ratio).min(grid.ny), (j0 + ratio).min(grid.nz));
        *depth = face.mean_removed(CellRect { i0, i1, j0, j1 });
    }
    let deepest = depths.iter().copied().fold(0.0, f64::max);
    let band = if deepest > 0.0 { deepest / RAMP.len() as f64 } else { 1.0 };
    let cells = depths
        .iter()
        .map(|&d| if d <= 0.0 { 0 } else { ((d / band).ceil() as usize).clamp(1, RAMP.len()) as u8 })
        .collect();
    let classes = RAMP
        .iter()
        .enumerate()
        .map(|(k, &colour)| (format!("{:.2}-{:.2} m", k as f64 * band, (k + 1) as f64 * band), colour))
        .collect();
    Raster { x0: grid.y0, y0: grid.z0, cell: grid.cell * ratio as f64, nx, ny, cells, classes }
}

/// The face cells at the station, each cut inside the design section, overbreak or
/// underbreak (rock inside the design section); rock outside it, uncut, stays empty.
fn section_raster(rock: &RockModel, cutting: &CuttingReport, design: &DesignSection) -> Raster {
    let face = &cutting.face;
    let grid = face.grid();
    let station = cutting.quality.station;
    let rows = crate::sim::rock::quality::inside_rows(rock, design);
    let mut cells = Vec::with_capacity(grid.ny * grid.nz);
    for j in 0..grid.nz {
        for (rows, &removed) in rows.iter().zip(face.removed_row(j)) {
            let inside = rows.contains(&j);
            // the surface x of `Face::surface_x`, read a row at a time
            let open = grid.x0 + removed > station;
            cells.push(match (inside, open) {
                (true, true) => 1,
                (false, true) => 2,
                (true, false) => 3,
                (false, false) => 0,
            });
        }
    }
    let classes = vec![
        ("cut, inside the design section".to_string(), [190, 210, 190]),
        ("overbreak (cut outside it)".to_string(), [214, 39, 40]),
        ("underbreak (rock left inside it)".to_string(), [255, 127, 14]),
    ];
    Raster { x0: grid.y0, y0: grid.z0, cell: grid.cell, nx: grid.ny, ny: grid.nz, cells, classes }
}

/// The rock's three figures, named as they are written, drawn side by side; none
/// without a rock.
pub fn figures(model: &Model, cutting: &CuttingReport) -> Result<Vec<(String, String)>, PlotError> {
    let Some(rock) = &model.rock else { return Ok(Vec::new()) };
    let drawers: [&(dyn Fn() -> Result<(String, String), PlotError> + Sync); 3] =
        [&|| depth_figure(rock, cutting), &|| section_figure(rock, cutting), &|| volume_figure(model, cutting)];
    drawers.par_iter().map(|draw| draw()).collect()
}

/// The face's depth map over the design outline.
fn depth_figure(rock: &RockSetup, cutting: &CuttingReport) -> Result<(String, String), PlotError> {
    let raster = depth_raster(&cutting.face);
    let depth = Panel {
        title: format!(
            "depth removed beyond the initial face x = {:.3} m, averaged over {} m cells",
            rock.model.grid().x0,
            raster.cell
        ),
        x_label: "y (m), seen from ahead of the face".into(),
        y_label: "z (m)".into(),
        equal_axes: true,
        outlines: vec![("design section".into(), design_outline(&rock.design))],
        raster: Some(raster),
        ..Panel::default()
    };
    Ok(("fig_face_depth.svg".into(), panels_svg("The face as the drums left it", &[depth], 1)?))
}

/// The section cut at the station, over the design outline.
fn section_figure(rock: &RockSetup, cutting: &CuttingReport) -> Result<(String, String), PlotError> {
    let design = &rock.design;
    let quality = &cutting.quality;
    let section = Panel {
        title: format!(
            "x = {:.3} m: under {:.3} m² (≤ {:.3} m), over {:.3} m² (≤ {:.3} m)",
            quality.station,
            quality.underbreak.area,
            quality.underbreak.largest,
            quality.overbreak.area,
            quality.overbreak.largest
        ),
        x_label: "y (m), seen from ahead of the face".into(),
        y_label: "z (m)".into(),
        equal_axes: true,
        outlines: vec![("design section".into(), design_outline(design))],
        raster: Some(section_raster(&rock.model, cutting, design)),
        ..Panel::default()
    };
    Ok(("fig_cut_section.svg".into(), panels_svg("The section cut, over the design section", &[section], 1)?))
}

/// The volume removed over time, by both heads and by each.
fn volume_figure(model: &Model, cutting: &CuttingReport) -> Result<(String, String), PlotError> {
    let period = model.control_period;
    let cumulative = |head: Option<usize>| -> Vec<(f64, f64)> {
        let mut total = 0.0;
        std::iter::once((0.0, 0.0))
            .chain(cutting.samples.iter().enumerate().map(|(k, heads)| {
                total += match head {
                    Some(h) => heads[h].volume,
                    None => heads[0].volume + heads[1].volume,
                };
                ((k + 1) as f64 * period, total)
            }))
            .collect()
    };
    let volume = Panel {
        title: format!("{:.2} m³ in all", cutting.face.removed_volume()),
        x_label: "t (s)".into(),
        y_label: "removed (m³)".into(),
        series: vec![
            Series::new("both heads", cumulative(None)),
            Series::new("left head", cumulative(Some(0))),
            Series::new("right head", cumulative(Some(1))),
        ],
        ..Panel::default()
    };
    Ok(("fig_removed_volume.svg".into(), panels_svg("Rock removed over time", &[volume], 1)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_outline_of_an_arched_section_passes_its_wall_tops_and_its_crown() {
        let design = DesignSection { center_y: 0.0, width: 4.0, floor: 0.0, wall_height: 2.0, arch_rise: 1.0 };
        let outline = design_outline(&design);
        assert_eq!(&outline[..4], &[(-2.0, 2.0), (-2.0, 0.0), (2.0, 0.0), (2.0, 2.0)]);
        let crown = outline.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        assert!((crown - 3.0).abs() < 1e-3, "crown {crown}");
        // every arch point on the circle through (±2, 2) and (0, 3): R = 2.5, centre z = 0.5
        for &(y, z) in &outline[4..] {
            assert!(((y * y + (z - 0.5) * (z - 0.5)).sqrt() - 2.5).abs() < 1e-12);
        }
    }

    #[test]
    fn a_rectangle_is_its_four_corners() {
        let design = DesignSection { center_y: 1.0, width: 2.0, floor: -1.0, wall_height: 3.0, arch_rise: 0.0 };
        assert_eq!(design_outline(&design), [(0.0, 2.0), (0.0, -1.0), (2.0, -1.0), (2.0, 2.0)]);
    }
}
