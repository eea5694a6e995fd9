//! (the drums' poses at every physics step, the rock) ⇒ the face as the drums cut it, what
//! each head removed per control step, and at the end the excavation figures and the
//! forming quality of the section left.
//!
//! The loop owns a `Cutting` beside the plant and the monitor: after each physics step it
//! sweeps each drum from its pose at its last cut to its pose now through the rock
//! (`rock::Face::cut`), then hands the monitor the face and how deep each drum cut. The
//! cut depth a head reports is the thickest layer it removed in a cut, at most the
//! drum's own extent along x (so a drum set wholly into the rock reports its length, not
//! the column behind it that the height field also clears).
//!
//! The face is cut at the rate its geometry needs: a drum out of the rock is tried at
//! every physics step (so its first contact is found at once), a drum in the rock once
//! its farthest point has moved `rock.cut_spacing` cells since its last cut, and every
//! drum at the end of each control step. `Face::cut` spaces its sub-poses half a cell
//! apart along the motion, so a cut over several steps leaves the surface the cuts of
//! every step leave. Between two cuts the drum is still in the rock as at its last cut.

use rapier3d::na::Vector3;

use crate::robot::Pose;
use crate::sim::model::RockSetup;
use crate::sim::plant::pose_to_f64;
use crate::sim::rock::{CellRect, Cut, Face, Quality, quality};

/// Edge of the display grid the replay's face frames use, m (whole cells of the face's).
pub const FRAME_CELL: f64 = 0.1;

/// Control steps between two face frames of the replay.
pub const FRAME_EVERY: usize = 10;

/// What one head removed over one control step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeadStep {
    /// Rock removed, m³.
    pub volume: f64,
    /// The thickest layer removed in one cut of the face in the control step (a cut spans
    /// the physics steps since the last, `rock.cut_spacing`), m (at most the drum's extent
    /// along x).
    pub depth: f64,
    /// The largest (y, z) area of the drum in the rock at a cut, m².
    pub contact_area: f64,
    /// Mass removed, kg.
    pub mass: f64,
}

/// The rock's part of a run, as the loop builds it.
pub struct Cutting {
    face: Face,
    /// Each drum's pose at its last cut.
    previous: [Option<Pose>; 2],
    /// Each drum's depth at its last cut, if it was in the rock then.
    engaged: [Option<f64>; 2],
    cuts: usize,
    /// The current control step's totals, per head.
    step: [HeadStep; 2],
    /// One entry per control step, per head (left, right).
    samples: Vec<[HeadStep; 2]>,
    /// Removed per material over the run, m³ (`Strata::materials` order).
    by_material: Vec<f64>,
    frames: FaceFrames,
    /// The (y, z) box the drums have swept since the last frame, m.
    swept: Option<[f64; 4]>,
    /// Rock the drums were set into where they start, removed without a step, m³.
    set_in_rock: f64,
}

/// The face on the replay's coarser grid, every `FRAME_EVERY` control steps: the cells
/// whose mean removal changed since the frame before.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FaceFrames {
    /// Display cell edge, m, and the grid's origin (y0, z0), cells across and up.
    pub cell: f64,
    pub y0: f64,
    pub z0: f64,
    pub ny: usize,
    pub nz: usize,
    /// Face cells per display cell along each edge.
    ratio: usize,
    /// The removal last recorded per display cell, mm.
    last: Vec<u32>,
    /// (time s, changed cells `iy + ny·iz`, their new removal in mm).
    pub frames: Vec<(f64, Vec<u32>, Vec<u32>)>,
}

/// The rock's outcome of a run.
#[derive(Clone, Debug)]
pub struct CuttingReport {
    /// The face as the run left it.
    pub face: Face,
    /// Per control step, per head.
    pub samples: Vec<[HeadStep; 2]>,
    /// Removed per material, m³.
    pub by_material: Vec<f64>,
    /// Forming quality at the station.
    pub quality: Quality,
    pub frames: FaceFrames,
    /// Rock the drums were set into where they start, removed without a step, m³.
    pub set_in_rock: f64,
    /// Cuts of the face made (both drums).
    pub cuts: usize,
}

impl Cutting {
    /// The uncut face of a run.
    pub fn new(rock: &RockSetup) -> Cutting {
        let face = Face::new(&rock.model);
        let frames = FaceFrames::new(&face);
        Cutting {
            face,
            previous: [None, None],
            engaged: [None, None],
            cuts: 0,
            step: [HeadStep::default(); 2],
            samples: Vec::new(),
            by_material: vec![0.0; rock.model.strata().materials().len()],
            frames,
            swept: None,
            set_in_rock: 0.0,
        }
    }

    /// Places the drums where they start (`link_poses`, as for [`Cutting::cut`]): the rock
    /// they are set into is cleared without a step, its volume counted apart from what the
    /// heads cut (a drum inside rock has no way to have got there).
    pub fn place(&mut self, rock: &RockSetup, link_poses: &[rapier3d::math::Pose]) {
        for (arm, setup) in rock.drums.iter().enumerate() {
            let Some(d) = setup else { continue };
            let pose = pose_to_f64(&link_poses[d.link]) * d.local;
            let cut = self.face.cut(&rock.model, &d.drum, &pose, &pose);
            if cut.volume > 0.0 {
                self.sweep(&pose, d.drum.radius, d.drum.half_length);
            }
            self.set_in_rock += cut.volume;
            self.previous[arm] = Some(pose);
        }
    }

    /// The face as cut so far.
    pub fn face(&self) -> &Face {
        &self.face
    }

    /// The pose each drum's last cut swept it to (the face is cut to it).
    pub fn cut_pose(&self, arm: usize) -> Option<Pose> {
        self.previous[arm]
    }

    /// Sweeps each drum from its last cut to its pose in `link_poses` (`Robot::links`
    /// order, the physics' poses) where it is due (see the module's notes; `closing`: the
    /// last physics step of a control step), and says how deep each is in the rock
    /// (`None`: not in it).
    pub fn cut(&mut self, rock: &RockSetup, link_poses: &[rapier3d::math::Pose], closing: bool) -> [Option<f64>; 2] {
        let mut depths = [None, None];
        for (arm, setup) in rock.drums.iter().enumerate() {
            let Some(d) = setup else { continue };
            let pose = pose_to_f64(&link_poses[d.link]) * d.local;
            let from = self.previous[arm].unwrap_or(pose);
            if let Some(depth) = self.engaged[arm]
                && !closing
                && farthest_move(&from, &pose, d.drum.radius, d.drum.half_length) < rock.cut_spacing
            {
                depths[arm] = Some(depth);
                continue;
            }
            self.cuts += 1;
            let cut = self.face.cut(&rock.model, &d.drum, &from, &pose);
            if cut.volume > 0.0 {
                self.sweep(&from, d.drum.radius, d.drum.half_length);
                self.sweep(&pose, d.drum.radius, d.drum.half_length);
            }
            self.previous[arm] = Some(pose);
            depths[arm] = self.add(arm, &cut, &pose, d.drum.radius, d.drum.half_length);
            self.engaged[arm] = depths[arm];
        }
        depths
    }

    /// Grows the swept box by a drum's (y, z) bounding box at `pose`.
    fn sweep(&mut self, pose: &Pose, radius: f64, half_length: f64) {
        let axis = pose.rotation * Vector3::z();
        let reach = |a: f64| half_length * a.abs() + radius * (1.0 - a * a).max(0.0).sqrt();
        let c = pose.translation.vector;
        let b = [c.y - reach(axis.y), c.y + reach(axis.y), c.z - reach(axis.z), c.z + reach(axis.z)];
        self.swept = Some(match self.swept {
            Some(s) => [s[0].min(b[0]), s[1].max(b[1]), s[2].min(b[2]), s[3].max(b[3])],
            None => b,
        });
    }

    /// Adds one cut to the head's control step; its capped depth if it touched rock.
    fn add(&mut self, arm: usize, cut: &Cut, pose: &Pose, radius: f64, half_length: f64) -> Option<f64> {
        let axis = pose.rotation * Vector3::z();
        let along_x = 2.0 * (half_length * axis.x.abs() + radius * (1.0 - axis.x * axis.x).max(0.0).sqrt());
        let depth = cut.depth.max(cut.buried).min(along_x);
        let step = &mut self.step[arm];
        step.volume += cut.volume;
        step.mass += cut.mass;
        step.depth = step.depth.max(depth);
        step.contact_area = step.contact_area.max(cut.contact_area);
        for (total, v) in self.by_material.iter_mut().zip(&cut.volume_by_material) {
            *total += v;
        }
        (cut.contact_area > 0.0 || cut.volume > 0.0 || cut.buried > 0.0).then_some(depth)
    }

    /// Closes a control step at time `t` (its totals go into the samples).
    pub fn end_control_step(&mut self, step: usize, t: f64) {
        self.samples.push(std::mem::take(&mut self.step));
        if step.is_multiple_of(FRAME_EVERY) {
            self.frames.record(&self.face, t, self.swept.take());
        }
    }

    /// The run's outcome for the rock, with the forming quality at the station.
    pub fn finish(mut self, rock: &RockSetup, t: f64) -> CuttingReport {
        let swept = self.swept.take();
        self.frames.record(&self.face, t, swept);
        let quality = quality::measure(&rock.model, &self.face, &rock.design);
        CuttingReport {
            face: self.face,
            samples: self.samples,
            by_material: self.by_material,
            quality,
            frames: self.frames,
            set_in_rock: self.set_in_rock,
            cuts: self.cuts,
        }
    }
}

/// How far a drum's farthest point moves from `from` to `to`, at most, m: its centre's
/// travel and its turn times the distance of its rim's corner from the centre.
fn farthest_move(from: &Pose, to: &Pose, radius: f64, half_length: f64) -> f64 {
    let travel = (to.translation.vector - from.translation.vector).norm();
    let turn = (from.rotation.inverse() * to.rotation).angle();
    travel + turn * radius.hypot(half_length)
}

impl FaceFrames {
    fn new(face: &Face) -> FaceFrames {
        let grid = face.grid();
        let ratio = ((FRAME_CELL / grid.cell).round() as usize).max(1);
        let (ny, nz) = (grid.ny.div_ceil(ratio), grid.nz.div_ceil(ratio));
        FaceFrames {
            cell: grid.cell * ratio as f64,
            y0: grid.y0,
            z0: grid.z0,
            ny,
            nz,
            ratio,
            last: vec![0; ny * nz],
            frames: Vec::new(),
        }
    }

    /// Records the display cells in the box the drums swept (y0, y1, z0, z1) whose mean
    /// removal changed by a millimetre or more.
    fn record(&mut self, face: &Face, t: f64, swept: Option<[f64; 4]>) {
        let grid = face.grid();
        let (mut cells, mut depths) = (Vec::new(), Vec::new());
        let display = |lo: f64, origin: f64, n: usize| (((lo - origin) / self.cell).floor().max(0.0) as usize).min(n);
        let (iy0, iy1, iz0, iz1) = match swept {
            Some([y0, y1, z0, z1]) => (
                display(y0, self.y0, self.ny),
                display(y1, self.y0, self.ny) + 1,
                display(z0, self.z0, self.nz),
                display(z1, self.z0, self.nz) + 1,
            ),
            None => (0, 0, 0, 0),
        };
        for iz in iz0..iz1.min(self.nz) {
            for iy in iy0..iy1.min(self.ny) {
                let (i0, j0) = (iy * self.ratio, iz * self.ratio);
                let (i1, j1) = ((i0 + self.ratio).min(grid.ny), (j0 + self.ratio).min(grid.nz));
                let mm = (1000.0 * face.mean_removed(CellRect { i0, i1, j0, j1 })).round() as u32;
                let k = iy + self.ny * iz;
                if mm != self.last[k] {
                    self.last[k] = mm;
                    cells.push(k as u32);
                    depths.push(mm);
                }
            }
        }
        if !cells.is_empty() || self.frames.is_empty() {
            self.frames.push((t, cells, depths));
        }
    }
}
