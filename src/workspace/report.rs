//! (`Workspace`, its sections) ⇒ the report: summary.json (deterministic: no clock in
//! it), the point clouds as PLY, the paper's Figures 6–8 as SVG, and a one-screen text.

use std::fmt::Write as _;

use serde::Serialize;

use crate::io::output::ReportError;
use crate::io::output::Staging;
use crate::io::plot::{Panel, PlotError, Raster, panels_svg};
use crate::workspace::section::{Arch, Coverage, FaceSections, HeadSize, Rectangle, SectionFit, at_one_face};
use crate::workspace::{Location, ModeResult, SetVolumes, Workspace, WorkspaceMode, round_sig};

/// The paper's single-arm mode-2 / mode-1 volume ratio ("174.2 % larger", Sec. 5.2).
pub const PAPER_RATIO: f64 = 2.742;

/// The paper's sections (Sec. 5.2, Fig. 8): (width, height), m.
pub const PAPER_SINGLE_ARM: (f64, f64) = (2.6, 2.5);
pub const PAPER_DUAL_ARM: (f64, f64) = (5.2, 4.0);

/// Cells across the wider side of a view in the figures' occupancy rasters, about.
const RASTER_CELLS: f64 = 140.0;

/// The colours of the figures' classes: both sets, the first only, the second only.
const BOTH: [u8; 3] = [148, 103, 189];
const FIRST: [u8; 3] = [31, 119, 180];
const SECOND: [u8; 3] = [255, 127, 14];
/// The covered projection of Figure 8, under the sections' outlines.
const COVERED: [u8; 3] = [205, 205, 205];

/// The largest sections of each arm and of both: cut at one face plane, per mode; and,
/// for the figure only, over the projection along every x.
#[derive(Clone, Debug, PartialEq)]
pub struct Sections {
    pub head: HeadSize,
    pub arch_ratio: f64,
    /// Per mode (1, 2), left, right, both: the largest sections cut at one face plane.
    pub at_one_face: [[FaceSections; 3]; 2],
    /// Left, right, both: the projection over every x dilated by the head radius (what
    /// no single face has; a figure, not a section claim).
    pub coverage: [Coverage; 3],
    pub fits: [SectionFit; 3],
}

impl Sections {
    /// The sections at one face plane in both modes (mode 2 over the workspace's rail
    /// travel), and the dilated projection over every x with its fits.
    pub fn of(workspace: &Workspace, head: HeadSize, arch_ratio: f64) -> Sections {
        let travels = [0.0, workspace.spec.rail_travel];
        let at_one_face = travels.map(|travel| {
            [0, 1, 2].map(|set| at_one_face(&workspace.projection, set, head.inscribed, travel, arch_ratio))
        });
        let coverage = [0, 1, 2].map(|set| Coverage::of(&workspace.projection, set, head.inscribed));
        let fits = coverage.each_ref().map(|c| c.fit(arch_ratio));
        Sections { head, arch_ratio, at_one_face, coverage, fits }
    }
}

/// The names of the three section sets.
const SETS: [&str; 3] = ["left", "right", "both"];

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VolumesM3 {
    pub left_m3: f64,
    pub right_m3: f64,
    pub union_m3: f64,
    pub overlap_m3: f64,
}

impl From<SetVolumes> for VolumesM3 {
    fn from(v: SetVolumes) -> Self {
        VolumesM3 { left_m3: v.left, right_m3: v.right, union_m3: v.union, overlap_m3: v.overlap }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExactSummary {
    pub voxel_m: f64,
    #[serde(flatten)]
    pub volumes: VolumesM3,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MonteCarloSummary {
    pub samples: u64,
    pub voxel_m: f64,
    pub estimator: &'static str,
    #[serde(flatten)]
    pub estimate: VolumesM3,
    pub occupied: VolumesM3,
    pub interior: VolumesM3,
    pub samples_outside_grid: u64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LocationSummary {
    /// [[a_min, a_max], [b_min, b_max], [z_min, z_max]] of the voxel centres, m.
    pub bounds_m: [[f64; 2]; 3],
    pub centroid_m: [f64; 3],
}

impl From<Location> for LocationSummary {
    fn from(l: Location) -> Self {
        LocationSummary { bounds_m: l.bounds, centroid_m: l.centroid }
    }
}

/// One mode in summary.json.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModeSummary {
    /// "mode1" or "mode2".
    pub mode: &'static str,
    /// "fixed", "prismatic" or "paper_virtual_link".
    pub rail_model: &'static str,
    pub rail_travel_m: f64,
    pub left_volume_m3: f64,
    pub left_volume_method: String,
    pub right_volume_m3: f64,
    pub right_volume_method: String,
    pub union_volume_m3: f64,
    pub union_volume_method: String,
    pub overlap_volume_m3: f64,
    pub overlap_volume_method: String,
    /// Bounding box and centroid of the overlap (`null`: empty), finest exact grid.
    pub overlap_location: Option<LocationSummary>,
    /// Left arm's mode-2 volume over its mode-1 volume (mode 2 only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mode2_over_mode1_ratio: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub right_mode2_over_mode1_ratio: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub union_mode2_over_mode1_ratio: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paper_mode2_over_mode1_ratio: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ratio_note: Option<String>,
    /// The exact grids, coarsest first.
    pub exact_grid: Vec<ExactSummary>,
    pub monte_carlo: MonteCarloSummary,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RectangleSummary {
    pub width_m: f64,
    pub height_m: f64,
    pub area_m2: f64,
    /// Sides, across the rail.
    pub y_m: [f64; 2],
    /// Floor and roof.
    pub z_m: [f64; 2],
}

impl From<Rectangle> for RectangleSummary {
    fn from(r: Rectangle) -> Self {
        RectangleSummary { width_m: r.width, height_m: r.height, area_m2: r.area, y_m: r.b, z_m: r.z }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ArchSummary {
    pub width_m: f64,
    pub wall_height_m: f64,
    pub rise_m: f64,
    pub height_m: f64,
    pub area_m2: f64,
    pub centre_y_m: f64,
    pub floor_z_m: f64,
}

impl From<Arch> for ArchSummary {
    fn from(a: Arch) -> Self {
        ArchSummary {
            width_m: a.width,
            wall_height_m: a.wall_height,
            rise_m: a.rise,
            height_m: a.height,
            area_m2: a.area,
            centre_y_m: a.centre,
            floor_z_m: a.floor,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitSummary {
    pub covered_area_m2: f64,
    pub rectangle: Option<RectangleSummary>,
    pub arch: Option<ArchSummary>,
}

/// The largest sections of one set cut at one face plane, each with its plane.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FaceSummary {
    pub rectangle: Option<RectangleSummary>,
    /// The face plane x of the rectangle, base frame B at the start (rail at 0), m.
    pub rectangle_face_x_m: Option<f64>,
    pub arch: Option<ArchSummary>,
    pub arch_face_x_m: Option<f64>,
}

impl From<&FaceSections> for FaceSummary {
    fn from(f: &FaceSections) -> Self {
        FaceSummary {
            rectangle: f.rectangle.map(|(_, r)| r.into()),
            rectangle_face_x_m: f.rectangle.map(|(x, _)| x),
            arch: f.arch.map(|(_, a)| a.into()),
            arch_face_x_m: f.arch.map(|(x, _)| x),
        }
    }
}

/// Left, right and both at one face plane, in one mode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModeSections {
    pub mode: &'static str,
    pub rail_travel_m: f64,
    pub left: FaceSummary,
    pub right: FaceSummary,
    pub both: FaceSummary,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PaperSection {
    pub width_m: f64,
    pub height_m: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SectionsSummary {
    pub plane: &'static str,
    pub cell_m: f64,
    pub head_radius_m: f64,
    pub arch_rule: String,
    /// The sections: the largest cut at one face plane, in mode 1 and mode 2.
    pub at_one_face: Vec<ModeSections>,
    pub cell_rule: &'static str,
    /// The projection over every x dilated by the head radius and its largest sections:
    /// a figure of where the heads reach, not a section one face can have.
    pub over_every_x: ProjectionSummary,
    pub paper_single_arm: PaperSection,
    pub paper_dual_arm: PaperSection,
    pub note: String,
}

/// The projection over every x and the blocks it holds (not sections of one face).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProjectionSummary {
    pub left: FitSummary,
    pub right: FitSummary,
    pub both: FitSummary,
    pub note: &'static str,
}

/// summary.json.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WorkspaceSummary {
    pub scenario: String,
    pub robot: String,
    pub frame: &'static str,
    pub samples: u64,
    pub seed: u64,
    pub modes: Vec<ModeSummary>,
    pub sections: SectionsSummary,
}

/// Where our mode-2 / mode-1 ratio differs from the paper's, in one line.
fn ratio_note(mode2: &ModeResult, ratio: f64) -> String {
    if mode2.paper_virtual_link {
        format!(
            "{ratio:.3} by Monte Carlo in both modes with the paper's virtual-link rail (the yaw reference turned by -atan(s/L1) over T = {} m) against its 2.742; the rest of the difference is the travel T, N and voxel size, which the paper does not state",
            mode2.rail_travel
        )
    } else {
        format!(
            "{ratio:.3} against the paper's 2.742: our rail is a prismatic joint that carries the arms T = {} m forward without turning them, while the paper's virtual-link rail also turns their yaw reference by up to atan(T/L1) (geometry reading, item 3); run with --paper-virtual-link for that model",
            mode2.rail_travel
        )
    }
}

impl WorkspaceSummary {
    /// The summary of a computed workspace and its sections.
    pub fn of(scenario: &str, robot: &str, workspace: &Workspace, sections: &Sections) -> WorkspaceSummary {
        let [m1, m2] = &workspace.modes;
        // a ratio compares volumes by one method: Monte Carlo both where mode 2 has no exact grid
        let v1 = if m2.exact.is_empty() { m1.monte_carlo.estimate } else { m1.best().0 };
        let modes = workspace
            .modes
            .iter()
            .map(|m| {
                let (v, method) = m.best();
                let is2 = m.mode == WorkspaceMode::Mode2;
                let ratio = |a: f64, b: f64| (is2 && b > 0.0).then(|| a / b);
                let v2 = if is2 && m.exact.is_empty() { m.monte_carlo.estimate } else { v };
                let overlap_method = method.clone();
                ModeSummary {
                    mode: m.mode.name(),
                    rail_model: match (m.mode, m.paper_virtual_link) {
                        (WorkspaceMode::Mode1, _) => "fixed",
                        (_, false) => "prismatic",
                        (_, true) => "paper_virtual_link",
                    },
                    rail_travel_m: m.rail_travel,
                    left_volume_m3: v.left,
                    left_volume_method: method.clone(),
                    right_volume_m3: v.right,
                    right_volume_method: method.clone(),
                    union_volume_m3: v.union,
                    union_volume_method: method,
                    overlap_volume_m3: v.overlap,
                    overlap_volume_method: overlap_method,
                    overlap_location: m.exact.last().and_then(|g| g.overlap).map(Into::into),
                    mode2_over_mode1_ratio: ratio(v2.left, v1.left),
                    right_mode2_over_mode1_ratio: ratio(v2.right, v1.right),
                    union_mode2_over_mode1_ratio: ratio(v2.union, v1.union),
                    paper_mode2_over_mode1_ratio: is2.then_some(PAPER_RATIO),
                    ratio_note: ratio(v2.left, v1.left).map(|r| ratio_note(m2, r)),
                    exact_grid: m
                        .exact
                        .iter()
                        .map(|g| ExactSummary { voxel_m: g.voxel, volumes: g.volumes.into() })
                        .collect(),
                    monte_carlo: MonteCarloSummary {
                        samples: m.monte_carlo.samples,
                        voxel_m: m.monte_carlo.voxel,
                        estimator: "occupied voxels, those with an empty face neighbour counted half",
                        estimate: m.monte_carlo.estimate.into(),
                        occupied: m.monte_carlo.occupied.into(),
                        interior: m.monte_carlo.interior.into(),
                        samples_outside_grid: m.monte_carlo.outside_grid,
                    },
                }
            })
            .collect();
        let fit = |i: usize| {
            let f = &sections.fits[i];
            FitSummary {
                covered_area_m2: f.covered_area,
                rectangle: f.rectangle.map(Into::into),
                arch: f.arch.map(Into::into),
            }
        };
        WorkspaceSummary {
            scenario: scenario.to_string(),
            robot: robot.to_string(),
            frame: "base frame B at the start of the cycle (rail at 0): x along the rail towards the face, y to the left, z up; m",
            samples: workspace.spec.samples,
            seed: workspace.spec.seed,
            modes,
            sections: SectionsSummary {
                plane: "y-z, looking along the rail, at one face plane x: in mode 1 the heads that reach that plane, in mode 2 those that reach it with the rail anywhere in its travel (the face fixed, the machine advancing)",
                cell_m: workspace.projection.cell,
                head_radius_m: sections.head.inscribed,
                arch_rule: format!(
                    "vertical walls under a circular arch through their tops, rise = {} x width",
                    sections.arch_ratio
                ),
                at_one_face: workspace
                    .modes
                    .iter()
                    .zip(&sections.at_one_face)
                    .map(|(m, sets)| ModeSections {
                        mode: m.mode.name(),
                        rail_travel_m: if m.mode == WorkspaceMode::Mode1 { 0.0 } else { workspace.spec.rail_travel },
                        left: (&sets[0]).into(),
                        right: (&sets[1]).into(),
                        both: (&sets[2]).into(),
                    })
                    .collect(),
                cell_rule: "a cell counts when it lies wholly inside the disc of the head radius about a head centre reaching the plane (its centre within r - 0.707 x cell of a reachable line's centre); conservative by up to about a cell at each side",
                over_every_x: ProjectionSummary {
                    left: fit(0),
                    right: fit(1),
                    both: fit(2),
                    note: "every cell that a head centre reaches at some x, dilated by the head radius: a reach figure; no single face can have these sections",
                },
                paper_single_arm: PaperSection { width_m: PAPER_SINGLE_ARM.0, height_m: PAPER_SINGLE_ARM.1 },
                paper_dual_arm: PaperSection { width_m: PAPER_DUAL_ARM.0, height_m: PAPER_DUAL_ARM.1 },
                note: "the paper gives its sections without a rule or a face position".into(),
            },
        }
    }
}

/// A point cloud as binary little-endian PLY (x, y, z as float).
pub fn ply(points: &[[f32; 3]], comment: &str) -> Vec<u8> {
    let header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment {comment}\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
        points.len()
    );
    let mut out = Vec::with_capacity(header.len() + 12 * points.len());
    out.extend_from_slice(header.as_bytes());
    for p in points {
        for v in p {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

/// A round cell size near `size`: 1, 2, 2.5 or 5 times a power of ten, m.
fn round_cell(size: f64) -> f64 {
    let decade = 10f64.powf(size.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0].iter().map(|m| m * decade).find(|&c| c >= size).unwrap_or(10.0 * decade)
}

/// Two clouds seen along one axis as an occupancy raster: the cells the head centres of
/// both, of the first only and of the second only fall in, each class in its colour.
fn overlay(clouds: [&[[f32; 3]]; 2], (x, y): (usize, usize), classes: [(&str, [u8; 3]); 3]) -> Raster {
    let mut lo = (f32::INFINITY, f32::INFINITY);
    let mut hi = (f32::NEG_INFINITY, f32::NEG_INFINITY);
    for p in clouds.iter().flat_map(|c| c.iter()) {
        lo = (lo.0.min(p[x]), lo.1.min(p[y]));
        hi = (hi.0.max(p[x]), hi.1.max(p[y]));
    }
    let (lo, hi) =
        if lo.0 > hi.0 { ((0.0, 0.0), (1.0, 1.0)) } else { ((lo.0 as f64, lo.1 as f64), (hi.0 as f64, hi.1 as f64)) };
    let cell = round_cell(((hi.0 - lo.0).max(hi.1 - lo.1) / RASTER_CELLS).max(1e-3));
    // the grid on whole cells, so a cell's edges are round numbers
    let (x0, y0) = ((lo.0 / cell).floor() * cell, (lo.1 / cell).floor() * cell);
    let nx = ((hi.0 + cell - x0) / cell).ceil() as usize;
    let ny = ((hi.1 + cell - y0) / cell).ceil() as usize;
    // bit 0: the first cloud reaches the cell, bit 1: the second
    let mut reached = vec![0u8; nx * ny];
    for (bit, cloud) in clouds.iter().enumerate() {
        for p in cloud.iter() {
            let (i, j) = (((p[x] as f64 - x0) / cell).floor(), ((p[y] as f64 - y0) / cell).floor());
            if i >= 0.0 && j >= 0.0 && (i as usize) < nx && (j as usize) < ny {
                reached[j as usize * nx + i as usize] |= 1 << bit;
            }
        }
    }
    // classes: 1 both, 2 the first only, 3 the second only
    let cells = reached.iter().map(|&r| [0, 2, 3, 1][r as usize]).collect();
    let classes = classes.iter().map(|(name, colour)| (name.to_string(), *colour)).collect();
    Raster { x0, y0, cell, nx, ny, cells, classes }
}

/// Three views (top x-y, side x-z, front y-z) of two clouds, as occupancy rasters of
/// the cells of both, of the first only and of the second only (name and colour).
fn three_views(row: &str, clouds: [&[[f32; 3]]; 2], classes: [(&str, [u8; 3]); 3]) -> Vec<Panel> {
    [
        ("top view", 0, 1, "x (m)", "y (m)"),
        ("side view", 0, 2, "x (m)", "z (m)"),
        ("front view", 1, 2, "y (m)", "z (m)"),
    ]
    .iter()
    .map(|&(title, x, y, xl, yl)| {
        let raster = overlay(clouds, (x, y), classes);
        Panel {
            title: format!("{row}: {title} ({} m cells)", raster.cell),
            x_label: xl.into(),
            y_label: yl.into(),
            raster: Some(raster),
            equal_axes: true,
            ..Panel::default()
        }
    })
    .collect()
}

/// The covered cells of a projection, cropped to them, as a raster of cells at most 160
/// to a side (a coarse cell covered where at least half its fine cells are).
fn coverage_raster(c: &Coverage, name: String) -> Raster {
    let covered_at = |k: usize, j: usize| c.cells[k * c.nb + j];
    let rows: Vec<usize> = (0..c.nz).filter(|&k| (0..c.nb).any(|j| covered_at(k, j))).collect();
    let columns: Vec<usize> = (0..c.nb).filter(|&j| (0..c.nz).any(|k| covered_at(k, j))).collect();
    let (Some(&k0), Some(&k1), Some(&j0), Some(&j1)) = (rows.first(), rows.last(), columns.first(), columns.last())
    else {
        return Raster { x0: c.b0, y0: c.z0, cell: c.cell, nx: 0, ny: 0, cells: vec![], classes: vec![] };
    };
    let (nb, nz) = (j1 + 1 - j0, k1 + 1 - k0);
    let factor = (nb.max(nz) as f64 / 160.0).ceil().max(1.0) as usize;
    let (nx, ny) = (nb.div_ceil(factor), nz.div_ceil(factor));
    let mut cells = vec![0u8; nx * ny];
    for row in 0..ny {
        for col in 0..nx {
            let (mut covered, mut all) = (0, 0);
            for k in k0 + row * factor..(k0 + (row + 1) * factor).min(k1 + 1) {
                for j in j0 + col * factor..(j0 + (col + 1) * factor).min(j1 + 1) {
                    all += 1;
                    covered += covered_at(k, j) as usize;
                }
            }
            cells[row * nx + col] = (2 * covered >= all && covered > 0) as u8;
        }
    }
    let (x0, y0) = (c.b0 + j0 as f64 * c.cell, c.z0 + k0 as f64 * c.cell);
    Raster { x0, y0, cell: c.cell * factor as f64, nx, ny, cells, classes: vec![(name, COVERED)] }
}

/// The paper's Figures 6–8: (file name, SVG).
pub fn figures(workspace: &Workspace, sections: &Sections) -> Result<Vec<(String, String)>, PlotError> {
    let [m1, m2] = &workspace.modes;
    let mut out = Vec::new();

    // Figure 6: each arm's workspace, mode 1 against mode 2
    let mut panels = Vec::new();
    for (arm, name) in [(0, "left arm"), (1, "right arm")] {
        // a cell only mode 1's samples reached is mode 1's too (the rail starts at 0)
        panels.extend(three_views(
            name,
            [&m1.clouds[arm][..], &m2.clouds[arm][..]],
            [("mode 1", FIRST), ("mode 1", FIRST), ("mode 2 only: the rail's travel", SECOND)],
        ));
    }
    out.push((
        "fig6_single_arm_workspace.svg".to_string(),
        panels_svg("Workspace of each arm in modes 1 and 2, base frame B (Fig. 6)", &panels, 3)?,
    ));

    // Figure 7: the associated workspace in both modes
    let mut panels = Vec::new();
    for (m, name) in [(m1, "mode 1"), (m2, "mode 2")] {
        panels.extend(three_views(
            name,
            [&m.clouds[0][..], &m.clouds[1][..]],
            [("both arms, seen in this view", BOTH), ("left arm", FIRST), ("right arm", SECOND)],
        ));
    }
    out.push((
        "fig7_associated_workspace.svg".to_string(),
        panels_svg("Associated workspace (AW) of both arms in modes 1 and 2, base frame B (Fig. 7)", &panels, 3)?,
    ));

    // Figure 8: the projection along the rail with the largest sections
    let panels: Vec<Panel> = (0..3)
        .map(|i| {
            let c = &sections.coverage[i];
            let covered = coverage_raster(c, format!("covered by the head ({} m radius)", sections.head.inscribed));
            let fit = &sections.fits[i];
            let mut outlines = Vec::new();
            if let Some(r) = fit.rectangle {
                outlines.push((format!("largest rectangle {:.2} x {:.2} m", r.width, r.height), r.outline()));
            }
            if let Some(a) = fit.arch {
                outlines.push((format!("largest arch {:.2} x {:.2} m", a.width, a.height), a.outline(48)));
            }
            Panel {
                title: format!("{}: the projection and its largest sections", SETS[i]),
                x_label: "y (m)".into(),
                y_label: "z (m)".into(),
                raster: Some(covered),
                equal_axes: true,
                outlines,
                ..Panel::default()
            }
        })
        .collect();
    out.push((
        "fig8_projection_sections.svg".to_string(),
        panels_svg(
            "Projection looking along the rail and the largest sections (Fig. 8; paper: 2.6 x 2.5 m one arm, 5.2 x 4 m both)",
            &panels,
            3,
        )?,
    ));
    Ok(out)
}

/// Bytes the report takes, roughly, for the disk check before the work starts.
pub fn expected_size(cloud_points: usize) -> usize {
    4 * (12 * cloud_points + 300) + 3_000_000
}

/// Writes summary.json, the PLY clouds and the figures into `staging`.
pub fn write(
    summary: &WorkspaceSummary,
    workspace: &Workspace,
    sections: &Sections,
    staging: &Staging,
) -> Result<(), ReportError> {
    let mut json = serde_json::to_string_pretty(summary)?;
    json.push('\n');
    staging.write("summary.json", json.as_bytes())?;
    for m in &workspace.modes {
        for (arm, name) in ["left", "right"].iter().enumerate() {
            let comment = format!("dacr {name} head centres, {}, base frame B, m", m.mode.name());
            staging.write(&format!("workspace_{name}_{}.ply", m.mode.name()), &ply(&m.clouds[arm], &comment))?;
        }
    }
    for (name, svg) in figures(workspace, sections)? {
        staging.write(&name, svg.as_bytes())?;
    }
    Ok(())
}

/// The one-screen text printed by `dacr workspace`.
pub fn text(summary: &WorkspaceSummary) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "workspace of {} (scenario {}), N = {} per mode, seed {}; {}",
        summary.robot, summary.scenario, summary.samples, summary.seed, summary.frame
    );
    for m in &summary.modes {
        let rail = match m.rail_model {
            "fixed" => "rail fixed".to_string(),
            model => format!("rail over {} m, {}", m.rail_travel_m, model.replace('_', " ")),
        };
        let _ = writeln!(out, "{} ({rail}): volumes by {}", m.mode, m.left_volume_method);
        let exact = |pick: fn(&VolumesM3) -> f64| {
            m.exact_grid
                .iter()
                .map(|g| format!("{} m: {:.3}", g.voxel_m, pick(&g.volumes)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        type Pick = fn(&VolumesM3) -> f64;
        let rows: [(&str, f64, Pick); 4] = [
            ("left", m.left_volume_m3, |v| v.left_m3),
            ("right", m.right_volume_m3, |v| v.right_m3),
            ("union (AW)", m.union_volume_m3, |v| v.union_m3),
            ("overlap", m.overlap_volume_m3, |v| v.overlap_m3),
        ];
        for (name, best, pick) in rows {
            let _ = writeln!(
                out,
                "  {name:<11}{best:>9.3} m³   exact grids {}   Monte Carlo {:.3} ({} m voxels)",
                if m.exact_grid.is_empty() { "-".to_string() } else { exact(pick) },
                pick(&m.monte_carlo.estimate),
                round_sig(m.monte_carlo.voxel_m, 3),
            );
        }
        match &m.overlap_location {
            Some(l) => {
                let _ = writeln!(
                    out,
                    "  overlap lies in x {:.2}..{:.2}, y {:.2}..{:.2}, z {:.2}..{:.2} m, centroid ({:.2}, {:.2}, {:.2}) m",
                    l.bounds_m[0][0],
                    l.bounds_m[0][1],
                    l.bounds_m[1][0],
                    l.bounds_m[1][1],
                    l.bounds_m[2][0],
                    l.bounds_m[2][1],
                    l.centroid_m[0],
                    l.centroid_m[1],
                    l.centroid_m[2]
                );
            }
            None => {
                let _ = writeln!(out, "  the two arms' sets do not overlap");
            }
        }
        if let (Some(r), Some(note)) = (m.mode2_over_mode1_ratio, &m.ratio_note) {
            let _ = writeln!(out, "  mode 2 / mode 1, one arm: {r:.3} (paper: 2.742, \"174.2 % larger\"): {note}");
        }
    }
    let s = &summary.sections;
    let _ = writeln!(
        out,
        "sections cut at one face plane x, looking along the rail (head radius {} m, cells {} m; arches: {}):",
        s.head_radius_m, s.cell_m, s.arch_rule
    );
    let at = |x: Option<f64>| x.map_or(String::new(), |x| format!(" at the face x = {x:.3}"));
    for m in &s.at_one_face {
        let _ = writeln!(out, "  {} (rail travel {} m):", m.mode, m.rail_travel_m);
        for (name, fit, paper) in [
            ("left", &m.left, &s.paper_single_arm),
            ("right", &m.right, &s.paper_single_arm),
            ("both", &m.both, &s.paper_dual_arm),
        ] {
            let rect = fit.rectangle.as_ref().map_or("none".to_string(), |r| {
                format!(
                    "{:.2} x {:.2} m ({:.1} m²) at y {:.2}..{:.2}, z {:.2}..{:.2}",
                    r.width_m, r.height_m, r.area_m2, r.y_m[0], r.y_m[1], r.z_m[0], r.z_m[1]
                )
            });
            let arch = fit.arch.as_ref().map_or("none".to_string(), |a| {
                format!(
                    "{:.2} x {:.2} m (walls {:.2} + rise {:.2}, {:.1} m²) centred at y {:.2}, floor z {:.2}",
                    a.width_m, a.height_m, a.wall_height_m, a.rise_m, a.area_m2, a.centre_y_m, a.floor_z_m
                )
            });
            let _ = writeln!(
                out,
                "    {name:<6}rectangle {rect}{}\n          arch      {arch}{}\n          paper     {} x {} m",
                at(fit.rectangle_face_x_m),
                at(fit.arch_face_x_m),
                paper.width_m,
                paper.height_m
            );
        }
    }
    let rect = |f: &FitSummary| {
        f.rectangle.as_ref().map_or("none".into(), |r| format!("{:.2} x {:.2} m", r.width_m, r.height_m))
    };
    let p = &s.over_every_x;
    let _ = writeln!(
        out,
        "  over every x (a reach figure, not a section of one face): left {}, right {}, both {}",
        rect(&p.left),
        rect(&p.right),
        rect(&p.both)
    );
    out
}
