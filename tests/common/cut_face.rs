//! A drum swinging across a block of rock that it cuts step by step: the load of each step
//! at mid-step, from the face as cut to the step's start with what the drum covers at
//! mid-step taken as cut (as the simulation loop asks it), then the cut of the step.

use std::f64::consts::FRAC_PI_2;

use dacr::Pose;
use dacr::na::{Rotation3, Translation3};
use dacr::scenario::rock::{MaterialSpec, RockSpec};
use dacr::sim::cutter::{Cutter, drum_load};
use dacr::sim::loads::RockSurface;
use dacr::sim::rock::{Drum, Face, RockModel};

/// The initial face x0, m.
pub const FACE: f64 = 5.0;
/// The drum of `urdf/dacr.urdf`: radius, half length, m.
pub const DRUM: Drum = Drum { radius: 0.5, half_length: 0.5 };
/// The physics step, s.
pub const DT: f64 = 0.01;
/// Where the swing starts, clear of the block (y, m), and from where the drum has met the
/// block with its whole crescent for 0.7 m.
pub const START: f64 = -0.6;
pub const STEADY_FROM: f64 = 1.2;

/// A block of `material` ahead of x = 5 over y in [0, 3], z in [−1, 1] (a 0.1 m margin
/// round a smaller section), at `cell` m cells.
pub fn block(material: MaterialSpec, cell: f64) -> RockModel {
    let spec = RockSpec { face: Some(FACE), cell, margin: 0.1, material, ..RockSpec::default() };
    RockModel::build(&spec, FACE, (0.1, 2.9), (-0.9, 0.9)).expect("the block builds")
}

/// The drum centred on (x0 + `sump` − L/2, y, 0), its axis along +x turned by `tilt`:
/// Rz(yaw)·Ry(π/2 − pitch) with `tilt` = (yaw, pitch), so (0, 0) points it straight into
/// the face, its front `sump` m past it.
pub fn drum_at(y: f64, sump: f64, (yaw, pitch): (f64, f64)) -> Pose {
    Pose::from_parts(
        Translation3::new(FACE + sump - DRUM.half_length, y, 0.0),
        Rotation3::from_euler_angles(0.0, FRAC_PI_2 - pitch, yaw),
    )
}

/// What a swing across the block shows.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Swing {
    /// Drive energy over the steps from the centre at y = [`STEADY_FROM`], J, and their count.
    pub steady_energy: f64,
    pub steady_steps: usize,
    /// Drive energy of the whole swing, J, and the rock removed, m³.
    pub energy: f64,
    pub removed: f64,
    /// Rock removed over the steady steps, m³.
    pub steady_removed: f64,
}

impl Swing {
    /// Mean drive power over the steady steps, W.
    pub fn steady_power(&self) -> f64 {
        self.steady_energy / (self.steady_steps as f64 * DT)
    }
}

/// A swing of `cutter` from y = [`START`] to y = `to` at `speed` m/s through `rock`, sumped
/// `sump` m, turned by `tilt`.
pub fn swing(cutter: &Cutter, rock: &RockModel, sump: f64, tilt: (f64, f64), speed: f64, to: f64) -> Swing {
    let mut face = Face::new(rock);
    let mut out = Swing::default();
    let steps = ((to - START) / (speed * DT)).round() as usize;
    for k in 0..steps {
        let (y0, y1) = (START + speed * DT * k as f64, START + speed * DT * (k + 1) as f64);
        // the load over the step, at mid-step, from the face as cut to the step's start with
        // what the drum covers at mid-step taken as cut (as the loop asks it)
        let mid = drum_at(0.5 * (y0 + y1), sump, tilt);
        let spin = cutter.spin_rate() * (k as f64 + 0.5) * DT;
        let surface = RockSurface { model: rock, face: &face, drum: Some((mid, DRUM)), moved: true };
        let load = drum_load(cutter, &mid, [0.0, speed, 0.0], [0.0; 3], spin, &surface);
        out.energy += load.power * DT;
        // then the cut of the step
        let removed = face.cut(rock, &DRUM, &drum_at(y0, sump, tilt), &drum_at(y1, sump, tilt)).volume;
        out.removed += removed;
        if y0 >= STEADY_FROM {
            out.steady_energy += load.power * DT;
            out.steady_steps += 1;
            out.steady_removed += removed;
        }
    }
    out
}
