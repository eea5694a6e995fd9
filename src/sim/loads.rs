//! (the rock model, the face as cut so far, each drum's pose and velocity before a physics step) ⇒ the picks' force and torque on the cutter heads for that step; (the loads, the drives' efforts after it) ⇒ power, energy, utilisation and overloads.
//!
//! The loop owns a `Loads` beside the plant and the rock stage (`cutting`). Before every
//! physics step it asks [`drum_load`] for each drum: the pose is the drum's at the start
//! of the step moved on by half a step along its velocity (the mid-step pose the pick model
//! asks for), the spin angle ω·t at mid-step, the rock [`RockSurface`]: the face as cut so
//! far, seen by the drum at mid-step (what it covers there is taken as cut to its outline),
//! and the strength of the strata and the random field at each tip. The force and
//! torque go onto the cutter link's body in rapier as an external load (nothing else in
//! the plant changes), so the reaction travels through the multibody into the joint motors.
//! After the step the drives' efforts ([`Plant::efforts`](super::plant::Plant::efforts))
//! are compared with each joint's effort limit. Overloads become events: a drive whose
//! picks demand more than its power, a joint whose drive is at its effort limit. A joint
//! resting on its range stop ([`Plant::resting`](super::plant::Plant::resting)) is not
//! judged against its limit: the stop carries what the drive does not.
//!
//! A drum out of rock gets the zero load and its body is left untouched, so a run whose
//! drums never touch rock moves exactly as without loads. No allocation per physics step.

use rapier3d::na::{Rotation3, Vector3};

use crate::robot::{JointValues, Pose};
use crate::sim::cutter::force::calibration;
use crate::sim::cutter::{Cutter, DrumLoad, FeedWindow, RockAt, drum_load, specific_energy};
use crate::sim::cutting::Cutting;
use crate::sim::model::{Model, RockSetup};
use crate::sim::plant::{Plant, pose_to_f64};
use crate::sim::rock::{Drum, Face, RockModel};

/// A drive counts as at its effort limit from this share of it (rapier clamps the motor's
/// impulse at the limit exactly; rounding in f32 leaves a few parts in 10⁷).
pub const AT_LIMIT: f64 = 0.999;

/// The rock as the picks meet it: the face as cut so far, the strata and the strength field.
pub struct RockSurface<'a> {
    pub model: &'a RockModel,
    pub face: &'a Face,
    /// The drum whose picks ask, at the pose they are asked at (mid-step; drum frame ⇒ W),
    /// and its shape: the columns it covers hold its own cut (default: none).
    pub drum: Option<(Pose, Drum)>,
    /// Whether the drum has moved since the face was last cut: a column it covers now, with
    /// its near end before the column's surface, is then taken as cut to its far end (as
    /// the drum's next cut will leave it).
    pub moved: bool,
}

impl RockSurface<'_> {
    /// The face, and no drum: every column as the height field holds it.
    pub fn new<'a>(model: &'a RockModel, face: &'a Face) -> RockSurface<'a> {
        RockSurface { model, face, drum: None, moved: false }
    }

    /// Whether the drum (at mid-step) meets the centre line of the column holding (y, z)
    /// and the face there is no deeper than the drum's far end on it: the column's surface
    /// may be the drum's own cut.
    fn own_cut(&self, y: f64, z: f64) -> bool {
        let Some((pose, drum)) = &self.drum else { return false };
        let Some((i, j)) = self.model.cell_at(y, z) else { return false };
        let (yc, zc) = self.model.cell_centre(i, j);
        drum.chord_along_x(pose, yc, zc).is_some_and(|(_, far)| self.face.surface_x(i, j) <= far + 1e-9)
    }
}

impl RockAt for RockSurface<'_> {
    /// The face cell's surface at (y, z); none outside the grid, or where the modelled
    /// block has been cut through.
    fn surface_x(&self, y: f64, z: f64) -> Option<f64> {
        let (i, j) = self.model.cell_at(y, z)?;
        let grid = self.model.grid();
        if self.face.removed(i, j) >= grid.depth {
            return None;
        }
        let surface = self.face.surface_x(i, j);
        if let Some((pose, drum)) = self.drum.as_ref().filter(|_| self.moved) {
            let (yc, zc) = self.model.cell_centre(i, j);
            if let Some((_, far)) =
                drum.chord_along_x(pose, yc, zc).filter(|&(near, far)| near <= surface && far > surface)
            {
                // the block's far end: x0 + depth
                let end = surface - self.face.removed(i, j) + grid.depth;
                return (far < end).then_some(far);
            }
        }
        Some(surface)
    }

    /// The stratum's (σc, σt) at p's height, both times the strength field's multiplier at p.
    fn strength(&self, p: [f64; 3]) -> (f64, f64) {
        let strata = self.model.strata();
        let m = &strata.materials()[strata.material_at(p[2])];
        let k = self.model.field().map_or(1.0, |f| f.multiplier(p));
        (m.ucs * k, m.tensile * k)
    }

    /// Rock ahead of a tip on the face the drums cut, judged on a column across the face
    /// from the tip, along the normal's (y, z) part: rock where that column's surface lies
    /// before the tip moved a hundredth of a cell along the normal.
    ///
    /// - The column a cell edge out: the face as cut to the drum's pose leaves the tip on its
    ///   surface, which the cells know only at their centres, and a cell's centre lies within
    ///   cell / √2 of any of its points; so across the face a whole cell clears the rounding
    ///   wherever the surface slopes (the drum's wall seen from ahead), while along x, which
    ///   the cells hold exactly, the tip moves only a little (a pick at the initial face or on
    ///   the drum's front end is judged by its own depth).
    /// - Unless the drum covers that column with its own cut: a height field holds one
    ///   surface a column, so where a drum turned across its path reaches rock from the open
    ///   face beside it, its cut clears the rock in front of it too (the rock its near-side
    ///   picks are cutting). The rock there is then judged on the first column beyond the
    ///   drum's outline along the same line, the rock as the drum is meeting it.
    fn rock_ahead(&self, tip: Vector3<f64>, normal: Vector3<f64>) -> bool {
        let cell = self.model.grid().cell;
        let across = normal.yz();
        let length = across.norm();
        let x = tip.x + 0.01 * cell * normal.x;
        if length <= 1e-9 {
            return self.surface_x(tip.y, tip.z).is_some_and(|surface| x > surface);
        }
        let direction = across / length;
        let at = |d: f64| (tip.y + direction.x * d, tip.z + direction.y * d);
        let (mut y, mut z) = at(cell);
        if self.own_cut(y, z) {
            // the drum's outline along the line: the covered stretch is one interval (the
            // outline is convex), found by bisection, then a cell beyond it
            let (mut inside, mut outside) = (cell, cell);
            while {
                let (y, z) = at(outside);
                self.drum.as_ref().is_some_and(|(pose, drum)| drum.chord_along_x(pose, y, z).is_some())
            } {
                inside = outside;
                outside *= 2.0;
                if outside > 1e3 {
                    return false;
                }
            }
            while outside - inside > 0.25 * cell {
                let middle = 0.5 * (inside + outside);
                let (y, z) = at(middle);
                if self.drum.as_ref().is_some_and(|(pose, drum)| drum.chord_along_x(pose, y, z).is_some()) {
                    inside = middle;
                } else {
                    outside = middle;
                }
            }
            (y, z) = at(outside + cell);
        }
        self.surface_x(y, z).is_some_and(|surface| x > surface)
    }
}

/// One head's loads over a control step (means over its physics steps unless said).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeadLoad {
    /// Force of the rock on the drum, W, N.
    pub force: [f64; 3],
    /// Torque of the rock on the drum about its centre, W, N·m.
    pub torque: [f64; 3],
    /// Drive power applied, W.
    pub power: f64,
    /// Drive power the picks demanded (more than `power` where the drive overloads), W.
    pub demanded_power: f64,
    /// The most they demanded at a physics step, W.
    pub peak_demanded_power: f64,
    /// Most picks in rock at a physics step.
    pub picks_in_contact: usize,
    /// Mean chip depth of the cutting picks over the steps they cut, m.
    pub chip_depth: f64,
}

/// The loads of one control step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadSample {
    /// Left, right.
    pub heads: [HeadLoad; 2],
    /// Mean effort of each drive over the step, column order, N or N·m.
    pub efforts: JointValues,
    /// Largest |effort| / effort limit of each drive at a physics step of the control step
    /// (the steps it rested on a range stop left out).
    pub utilisation: JointValues,
}

/// What overloaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Overload {
    /// The picks of head `arm` (0 left, 1 right) demanded more than its drive's power.
    Drive { arm: usize },
    /// The drive of column `dof` was at its effort limit.
    Effort { dof: usize },
}

/// One overload episode: consecutive physics steps overloaded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OverloadEvent {
    pub what: Overload,
    /// Time of its first and last physics step, s.
    pub start: f64,
    pub end: f64,
    /// Largest demand over the limit: demanded power / drive power, or |effort| / limit (1 at the clamp).
    pub peak_ratio: f64,
    /// Time of the peak, s.
    pub at: f64,
    /// The head's centre at the peak (for a joint: the centre of the head its arm carries;
    /// the rail's, the left head), W, m.
    pub place: [f64; 3],
}

/// One head's totals over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeadTotals {
    /// ∫ P dt, J.
    pub drive_energy: f64,
    /// ∫ Σ FC|u| dt, the picks' cutting force along their paths, J.
    pub cutting_work: f64,
    /// ∫ −Σ F_i·u_i dt, every pick force along its tip's path, J.
    pub pick_work: f64,
    /// Physics steps in which its picks took chips.
    pub cutting_steps: usize,
    pub peak_power: f64,
    pub peak_power_t: f64,
    pub peak_demanded_power: f64,
    /// ∫ |v| dt over the cutting steps, m: with `cutting_steps`, the mean feed speed.
    pub feed_path: f64,
    /// Largest |force|, N.
    pub peak_force: f64,
    /// −∫ (F·v + M·ω) dt, the work the arms do pushing the drum against the rock, J: with
    /// `drive_energy`, the work of every pick force along its tip's path.
    pub feed_work: f64,
    /// Physics steps its picks demanded more than the drive's power.
    pub overload_steps: usize,
    /// The deepest chip a pick took, m, and the least and greatest σc a cutting pick met, Pa.
    pub deepest_chip: f64,
    pub strength_range: Option<(f64, f64)>,
    /// Cutting steps in which a pick met a rock outside the strengths the pick model was
    /// calibrated on, and in which a pick took a chip deeper than its data reach.
    pub steps_beyond_strengths: usize,
    pub steps_beyond_depth: usize,
    /// Cutting steps in which a pick's chip was deeper than its reach: the drum's body met the rock.
    pub steps_beyond_reach: usize,
}

/// One drive's totals over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointTotals {
    /// Largest |effort|, N or N·m, and its time, over the steps it did not rest on a
    /// range stop.
    pub peak_effort: f64,
    pub peak_t: f64,
    /// Physics steps at its effort limit (not resting on a stop).
    pub steps_at_limit: usize,
    /// Physics steps it rested on a range stop, its effort not judged.
    pub steps_resting: usize,
}

/// The loads' part of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadsReport {
    /// One per control step.
    pub samples: Vec<LoadSample>,
    pub heads: [HeadTotals; 2],
    /// Column order.
    pub joints: Vec<JointTotals>,
    /// By start time.
    pub events: Vec<OverloadEvent>,
    /// Physics steps covered.
    pub physics_steps: usize,
}

impl LoadsReport {
    /// Mean drive power over the steps the head cut, W.
    pub fn mean_power(&self, arm: usize, dt: f64) -> f64 {
        let h = &self.heads[arm];
        if h.cutting_steps == 0 { 0.0 } else { h.drive_energy / (h.cutting_steps as f64 * dt) }
    }

    /// Mean speed of the drum centre over the steps it cut, m/s.
    pub fn mean_feed_speed(&self, arm: usize, dt: f64) -> f64 {
        let h = &self.heads[arm];
        if h.cutting_steps == 0 { 0.0 } else { h.feed_path / (h.cutting_steps as f64 * dt) }
    }

    /// The specific energy SE the pick model implies for each material of the rock at the
    /// head's mean feed speed, J/m³ (`Strata::materials` order; None where it has none).
    pub fn model_specific_energy(&self, model: &Model, arm: usize) -> Vec<Option<f64>> {
        let (Some(rock), dt) = (&model.rock, model.physics_step) else { return Vec::new() };
        let Some(drum) = &rock.drums[arm] else { return Vec::new() };
        let v = self.mean_feed_speed(arm, dt);
        rock.model.strata().materials().iter().map(|m| specific_energy(&drum.cutter, (m.ucs, m.tensile), v)).collect()
    }
}

/// The loop's load stage.
pub struct Loads {
    /// The load applied over the coming (then the last) physics step, per head.
    current: [DrumLoad; 2],
    /// Each drum's centre, velocity and body angular velocity at the start of the step.
    centres: [[f64; 3]; 2],
    velocities: [[f64; 3]; 2],
    rates: [[f64; 3]; 2],
    /// Each drum's poses over its last line period, and the feed its chips were taken from.
    windows: [FeedWindow; 2],
    feeds: [[f64; 3]; 2],
    /// An episode closes once clear for longer than this, s (a control period).
    gap: f64,
    limits: Vec<f64>,
    /// The head each column's arm carries (0 left, 1 right).
    head_of: Vec<usize>,
    // the control step so far
    sums: [HeadLoad; 2],
    depth_steps: [usize; 2],
    effort_sums: Vec<f64>,
    utilisation: Vec<f64>,
    steps: usize,
    /// The open episode of each overload: drives first (left, right), then the columns.
    open: Vec<Option<OverloadEvent>>,
    report: LoadsReport,
}

impl Loads {
    /// The load stage of a run of `model` (which has a rock).
    pub fn new(model: &Model) -> Loads {
        let robot = &model.robot;
        let n = robot.ndofs();
        let head_of = (0..n)
            .map(|d| {
                let right = robot.chains.branches[1].iter().any(|s| s.dof == d);
                let left = robot.chains.branches[0].iter().any(|s| s.dof == d);
                usize::from(right && !left)
            })
            .collect();
        Loads {
            current: [DrumLoad::default(); 2],
            centres: [[0.0; 3]; 2],
            velocities: [[0.0; 3]; 2],
            rates: [[0.0; 3]; 2],
            windows: [0, 1].map(|arm| {
                let drum = model.rock.as_ref().and_then(|r| r.drums[arm].as_ref());
                FeedWindow::new(drum.map_or(0.0, |d| lateral_line_period(&d.cutter)), model.physics_step)
            }),
            feeds: [[0.0; 3]; 2],
            gap: model.control_period,
            limits: robot.dofs.iter().map(|d| d.limits.effort).collect(),
            head_of,
            sums: [HeadLoad::default(); 2],
            depth_steps: [0; 2],
            effort_sums: vec![0.0; n],
            utilisation: vec![0.0; n],
            steps: 0,
            open: vec![None; 2 + n],
            report: LoadsReport { joints: vec![JointTotals::default(); n], ..LoadsReport::default() },
        }
    }

    /// Works out each drum's load for the physics step from `t` to `t + dt` and sets it on
    /// its body: `link_poses` are the physics' poses at `t`, `face` the face as cut so far.
    pub fn apply(
        &mut self,
        rock: &RockSetup,
        cutting: &Cutting,
        plant: &mut Plant,
        link_poses: &[rapier3d::math::Pose],
        t: f64,
        dt: f64,
    ) {
        for (arm, setup) in rock.drums.iter().enumerate() {
            let Some(d) = setup else { continue };
            let pose: Pose = pose_to_f64(&link_poses[d.link]) * d.local;
            let centre = pose.translation.vector;
            let (v, w) = plant.link_velocity(d.link, centre.into());
            let velocity = Vector3::from(v);
            // the feed the chips are taken from: the drum's mean motion over its last line period
            self.windows[arm].push(t, &pose);
            let (feed, turn) = self.windows[arm].feed().unwrap_or((v, w));

            // the pose at mid-step, the spin angle there
            let mut mid = pose;
            mid.translation.vector += velocity * (0.5 * dt);
            let spin = d.cutter.spin_rate() * (t + 0.5 * dt);
            // the face as cut so far, seen by the drum at mid-step: what it covers there
            // that its last cut did not reach is taken as cut to its outline
            let moved = cutting.cut_pose(arm).is_some_and(|p| p != mid);
            let surface = RockSurface { model: &rock.model, face: cutting.face(), drum: Some((mid, d.drum)), moved };
            let load = drum_load(&d.cutter, &mid, feed, turn, spin, &surface);

            plant.set_link_load(d.link, load.force, load.torque, mid.translation.vector.into());
            self.current[arm] = load;
            self.centres[arm] = centre.into();
            self.velocities[arm] = v;
            self.rates[arm] = w;
            self.feeds[arm] = feed;
        }
    }

    /// Records the step that ended at `t` with the drives' `efforts` and which joints
    /// rested on a range stop (`resting`), column order.
    pub fn record(&mut self, t: f64, dt: f64, efforts: &[f64], resting: &[bool]) {
        // the heads: control-step sums and run totals
        for arm in 0..2 {
            let load = self.current[arm];
            let (sum, totals) = (&mut self.sums[arm], &mut self.report.heads[arm]);
            for k in 0..3 {
                sum.force[k] += load.force[k];
                sum.torque[k] += load.torque[k];
            }
            sum.power += load.power;
            sum.demanded_power += load.demanded_power;
            sum.peak_demanded_power = sum.peak_demanded_power.max(load.demanded_power);
            sum.picks_in_contact = sum.picks_in_contact.max(load.picks_in_contact);
            if load.picks_cutting > 0 {
                sum.chip_depth += load.mean_depth;
                self.depth_steps[arm] += 1;
                totals.cutting_steps += 1;
                totals.feed_path += Vector3::from(self.feeds[arm]).norm() * dt;
                // where the pick model was asked for: its chips and rocks against its data
                let (weakest, strongest) = load.strength_range;
                totals.deepest_chip = totals.deepest_chip.max(load.deepest_chip);
                totals.strength_range = Some(match totals.strength_range {
                    Some((lo, hi)) => (lo.min(weakest), hi.max(strongest)),
                    None => (weakest, strongest),
                });
                let (lo, hi) = calibration::UCS_RANGE;
                totals.steps_beyond_strengths += usize::from(weakest < lo || strongest > hi);
                totals.steps_beyond_depth += usize::from(load.deepest_chip > calibration::MAX_DEPTH);
                totals.steps_beyond_reach += usize::from(load.picks_beyond_reach > 0);
            }
            let (f, m) = (Vector3::from(load.force), Vector3::from(load.torque));
            totals.feed_work -=
                (f.dot(&Vector3::from(self.velocities[arm])) + m.dot(&Vector3::from(self.rates[arm]))) * dt;
            totals.drive_energy += load.power * dt;
            totals.cutting_work += load.cutting_work_rate * dt;
            totals.pick_work += load.pick_work_rate * dt;
            if load.power > totals.peak_power {
                totals.peak_power = load.power;
                totals.peak_power_t = t;
            }
            totals.peak_demanded_power = totals.peak_demanded_power.max(load.demanded_power);
            totals.overload_steps += usize::from(load.overloaded);
            totals.peak_force = totals.peak_force.max(Vector3::from(load.force).norm());
        }

        // the drives' overloads, then the joints'
        for arm in 0..2 {
            let load = self.current[arm];
            let ratio = if load.power > 0.0 { load.demanded_power / load.power } else { 0.0 };
            let place = self.centres[arm];
            self.episode(arm, Overload::Drive { arm }, load.overloaded, ratio, t, place);
        }
        for (d, &effort) in efforts.iter().enumerate() {
            let limit = self.limits[d];
            self.effort_sums[d] += effort;
            let totals = &mut self.report.joints[d];
            // on its range stop the drive and the stop share the load: not judged
            let resting = resting[d];
            totals.steps_resting += usize::from(resting);
            let utilisation = if limit > 0.0 && !resting { effort.abs() / limit } else { 0.0 };
            self.utilisation[d] = self.utilisation[d].max(utilisation);
            if !resting && effort.abs() > totals.peak_effort {
                totals.peak_effort = effort.abs();
                totals.peak_t = t;
            }
            let at_limit = utilisation >= AT_LIMIT;
            if at_limit {
                totals.steps_at_limit += 1;
            }
            let place = self.centres[self.head_of[d]];
            // the physics' efforts are f32: a clamped one reads a few parts in 10⁷ off
            self.episode(2 + d, Overload::Effort { dof: d }, at_limit, utilisation, t, place);
        }
        self.steps += 1;
        self.report.physics_steps += 1;
    }

    /// Opens or extends the episode in slot `slot`, or closes it once it has been clear for
    /// longer than the gap (a drive that touches its limit step after step is one episode).
    fn episode(&mut self, slot: usize, what: Overload, on: bool, ratio: f64, t: f64, place: [f64; 3]) {
        let gap = self.gap + 1e-9;
        if self.open[slot].is_some_and(|e| t - e.end > gap)
            && let Some(e) = self.open[slot].take()
        {
            self.report.events.push(e);
        }
        if !on {
            return;
        }
        match &mut self.open[slot] {
            Some(e) => {
                e.end = t;
                if ratio > e.peak_ratio {
                    (e.peak_ratio, e.at, e.place) = (ratio, t, place);
                }
            }
            open @ None => *open = Some(OverloadEvent { what, start: t, end: t, peak_ratio: ratio, at: t, place }),
        }
    }

    /// Closes a control step: its means go into the samples.
    pub fn end_control_step(&mut self) {
        let n = self.steps.max(1) as f64;
        let mut sample = LoadSample {
            heads: self.sums,
            efforts: self.effort_sums.iter().map(|e| e / n).collect(),
            utilisation: JointValues::from_slice(&self.utilisation),
        };
        for (arm, head) in sample.heads.iter_mut().enumerate() {
            for k in 0..3 {
                head.force[k] /= n;
                head.torque[k] /= n;
            }
            head.power /= n;
            head.demanded_power /= n;
            head.chip_depth =
                if self.depth_steps[arm] > 0 { head.chip_depth / self.depth_steps[arm] as f64 } else { 0.0 };
        }
        self.report.samples.push(sample);
        self.sums = [HeadLoad::default(); 2];
        self.depth_steps = [0; 2];
        self.effort_sums.fill(0.0);
        self.utilisation.fill(0.0);
        self.steps = 0;
    }

    /// The last control step closed.
    pub fn last_sample(&self) -> Option<&LoadSample> {
        self.report.samples.last()
    }

    /// The run's loads, open episodes closed at the last step.
    pub fn finish(mut self) -> LoadsReport {
        for slot in 0..self.open.len() {
            if let Some(e) = self.open[slot].take() {
                self.report.events.push(e);
            }
        }
        self.report.events.sort_by(|a, b| a.start.total_cmp(&b.start));
        self.report
    }
}

/// The line period of a drum's lateral picks (the feed window's length, and the period over
/// which their pattern on the face repeats), s; 0 without lateral picks.
pub fn lateral_line_period(cutter: &Cutter) -> f64 {
    let first = cutter.layout().picks().iter().position(|p| matches!(p.face, crate::sim::cutter::Face::Lateral { .. }));
    first.and_then(|k| cutter.line_period(k)).unwrap_or(0.0)
}

/// What a drum's picks would take at one spin angle: the power they demand (W), and the
/// force (N) and torque about the drum's centre (N·m) of the rock on the drum, W.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadAhead {
    /// The drum's centre, W, m.
    pub centre: [f64; 3],
    pub demanded_power: f64,
    pub force: [f64; 3],
    pub torque: [f64; 3],
}

/// The feed governor's look ahead: what head `arm`'s picks would take at each physics
/// step of the control period from `t` (the spin angles at their mid-steps), with the drum
/// where it is now (`link_poses`, the physics' poses) and fed at `velocity` (m/s) and
/// `turn` (rad/s) on the face as cut so far, into `into` (emptied first); false without a
/// drum. The chips are those of that feed held over a line period: what the drum would
/// take once it has run at that feed that long.
pub fn load_ahead(
    model: &Model,
    cutting: &Cutting,
    link_poses: &[rapier3d::math::Pose],
    (arm, (velocity, turn)): (usize, ([f64; 3], [f64; 3])),
    t: f64,
    into: &mut Vec<LoadAhead>,
) -> bool {
    into.clear();
    let Some(rock) = &model.rock else { return false };
    let Some(d) = rock.drums[arm].as_ref() else { return false };
    let Some(link) = link_poses.get(d.link) else { return false };
    let now: Pose = pose_to_f64(link) * d.local;
    let (spin, dt) = (d.cutter.spin_rate(), model.physics_step);
    // the drum now, and where the feed takes it in a line period, when its chips have caught up
    let line = lateral_line_period(&d.cutter);
    let mut ahead = now;
    ahead.translation.vector += Vector3::from(velocity) * line;
    ahead.rotation = Rotation3::from_scaled_axis(Vector3::from(turn) * line) * ahead.rotation;
    for pose in [now, ahead] {
        let moved = cutting.cut_pose(arm).is_some_and(|p| p != pose);
        let surface = RockSurface { model: &rock.model, face: cutting.face(), drum: Some((pose, d.drum)), moved };
        let centre = pose.translation.vector.into();
        into.extend((0..model.substeps).map(|i| {
            let angle = spin * (t + (i as f64 + 0.5) * dt);
            let load = drum_load(&d.cutter, &pose, velocity, turn, angle, &surface);
            LoadAhead { centre, demanded_power: load.demanded_power, force: load.force, torque: load.torque }
        }));
    }
    true
}
