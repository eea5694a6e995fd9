//! (`Cutter`, rock strength, feed speed or sump depth) ⇒ the specific energy the pick model implies, and the feed speed a drive's power allows.
//!
//! The steady crescent chip of docs/cutting.md ("Specific energy and feed speed"): a drum
//! of tip radius R swinging at v across a face it is sumped `depth` into, its lateral picks
//! m to a line and lines s apart, each pick taking h·cos β with h = v·T_line,
//! T_line = 60 / (n·m), over the leading half turn. With the mean cutting force
//! FC = C·d² (C from the force law and the rock, [`ForceLaw::mean`](super::ForceLaw::mean)
//! at d = 1 m) a chip costs C h² R π/2 of work for 2 R h s of rock, so
//!
//! - specific energy SE = π C h / (4 s), J/m³;
//! - drive power P = SE · v · depth · 2R, hence the feed speed at the drive's power
//!   v = √(4 s P / (π C T_line · 2R · depth)).
//!
//! Both hold while the chip stays within the picks' reach (h ≤ reach) and the sump is a
//! whole number of line bands; the end picks, which cut only when the drum sumps, are not
//! counted. Pure functions, no allocation.

use super::drum::Cutter;

/// Specific energy SE = π C h / (4 s) the pick model implies for a drum of `cutter`
/// swinging at `feed_speed` m/s through rock of strength (σc, σt) `strength` (Pa), J/m³.
/// None for a feed speed or strength that gives no finite, positive value.
pub fn specific_energy(cutter: &Cutter, strength: (f64, f64), feed_speed: f64) -> Option<f64> {
    let c = unit_force(cutter, strength)?;
    let h = (feed_speed * lateral_period(cutter)?).min(cutter.reach());
    let se = std::f64::consts::PI * c * h / (4.0 * cutter.line_spacing());
    (se.is_finite() && se > 0.0).then_some(se)
}

/// The swing speed, m/s, at which a drum of `cutter` sumped `depth` m into rock of strength
/// (σc, σt) `strength` (Pa) draws its drive's full power: v = √(4 s P / (π C T_line · 2R · depth)).
/// None for a depth or strength that gives no finite, positive speed.
///
/// A planner sets the feed of a pass in a rock with it (and caps it at the arms' speed).
pub fn feed_speed_for_power(cutter: &Cutter, strength: (f64, f64), depth: f64) -> Option<f64> {
    let c = unit_force(cutter, strength)?;
    let t = lateral_period(cutter)?;
    let width = 2.0 * cutter.tip_radius();
    let v = (4.0 * cutter.line_spacing() * cutter.power() / (std::f64::consts::PI * c * t * width * depth)).sqrt();
    (v.is_finite() && v > 0.0).then_some(v)
}

/// C = FC / d² of the mean force in this rock, N/m².
fn unit_force(cutter: &Cutter, (compressive, tensile): (f64, f64)) -> Option<f64> {
    let c = cutter.law().mean(compressive, tensile, 1.0).cutting;
    (c.is_finite() && c > 0.0).then_some(c)
}

/// T_line of the lateral picks, s (the first pick is on the front lateral line).
fn lateral_period(cutter: &Cutter) -> Option<f64> {
    cutter
        .layout()
        .picks()
        .iter()
        .position(|p| matches!(p.face, super::Face::Lateral { .. }))
        .and_then(|k| cutter.line_period(k))
}

#[cfg(test)]
mod tests {
    use std::f64::consts::{PI, TAU};

    use rapier3d::na::{Rotation3, Translation3, Vector3};

    use super::*;
    use crate::robot::Pose;
    use crate::scenario::cutter::CutterSpec;
    use crate::sim::cutter::{RockAt, drum_load};

    const COAL: (f64, f64) = (15e6, 1.3e6);

    struct Flat(f64, (f64, f64));
    impl RockAt for Flat {
        fn surface_x(&self, _y: f64, _z: f64) -> Option<f64> {
            Some(self.0)
        }
        fn strength(&self, _p: [f64; 3]) -> (f64, f64) {
            self.1
        }
    }

    /// Mean power over a turn of a drum whose axis points along +x (into a face at x = 5),
    /// its front `sump` m past it, swinging at `swing` m/s along +y.
    fn mean_power(cutter: &Cutter, swing: f64, sump: f64, strength: (f64, f64)) -> f64 {
        let pose = Pose::from_parts(
            Translation3::new(5.0 + sump - 0.5, 0.0, 0.0),
            Rotation3::from_axis_angle(&Vector3::y_axis(), PI / 2.0),
        );
        let n = 720;
        let face = Flat(5.0, strength);
        (0..n)
            .map(|k| drum_load(cutter, &pose, [0.0, swing, 0.0], [0.0; 3], TAU * k as f64 / n as f64, &face).power)
            .sum::<f64>()
            / n as f64
    }

    #[test]
    fn the_specific_energy_is_the_crescent_chips_by_hand() {
        let cutter = Cutter::new(&CutterSpec::default(), 1.0).unwrap();
        // Evans, θ = 80°, mean/peak 0.5: C = 0.5 · 16π σt² / (σc cos² 40°); h = v · 60 / (46 · 3)
        let c = 0.5 * 16.0 * PI * 1.3e6f64.powi(2) / (15e6 * 40f64.to_radians().cos().powi(2));
        let h = 0.1 * 60.0 / (46.0 * 3.0);
        let by_hand = PI * c * h / (4.0 * 0.07);
        let se = specific_energy(&cutter, COAL, 0.1).unwrap();
        assert!((se - by_hand).abs() < 1e-9 * by_hand, "SE {se} J/m³ ≠ {by_hand} by hand");
        assert_eq!(specific_energy(&cutter, (0.0, 1.3e6), 0.1), None, "no σc, no finite SE");
        assert_eq!(specific_energy(&cutter, COAL, 0.0), None, "no feed, no chip");
    }

    #[test]
    fn at_the_feed_speed_for_power_the_drum_draws_its_rated_power() {
        // a free drive, to see the picks' own demand; the drum sumped 0.49 m (7 line bands)
        let spec = CutterSpec { power: 160.0, ..CutterSpec::default() };
        let cutter = Cutter::new(&spec, 1.0).unwrap();
        let free = Cutter::new(&CutterSpec { power: 1e9, ..spec.clone() }, 1.0).unwrap();
        for (rock, strength) in [("coal", COAL), ("sandstone", (35e6, 3.8e6)), ("hard band", (60e6, 5.8e6))] {
            let v = feed_speed_for_power(&cutter, strength, 0.49).unwrap();
            let power = mean_power(&free, v, 0.49, strength);
            assert!(
                (power - 160e3).abs() < 0.01 * 160e3,
                "{rock}: at {v:.4} m/s the picks demand {power:.0} W, not the drive's 160 kW"
            );
        }
        assert_eq!(feed_speed_for_power(&cutter, COAL, 0.0), None, "no sump, no speed");
        assert_eq!(feed_speed_for_power(&cutter, COAL, -1.0), None, "a negative sump");
    }
}
