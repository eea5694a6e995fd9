//! (rock strength, chip depth, pick angles) ⇒ the cutting force FC and normal force FN of one conical pick.
//!
//! Pure functions in SI units (Pa, m, rad, N). Both models give the *peak* force of a chip
//! cycle; a physics step applies the mean, `mean_to_peak · scale · FC_peak`, and
//! FN = `normal_ratio · FC` (docs/cutting.md, the pick-force models and defaults). Both
//! over- and under-predict measured peaks (Yasar & Yilmaz 2018), hence the calibration
//! factor `scale`. The sideways force FS (zero-mean) is not modelled.

use std::f64::consts::PI;

use crate::scenario::cutter::{CutterSpec, PickModel};

/// Evans (1984) peak cutting force FC = 16 π σt² d² / (σc cos²(θ/2)), N.
///
/// Tensile breakage by a symmetric cone: σt tensile and σc compressive strength (Pa), d
/// depth of cut (m), θ full cone angle (rad). The form is the one secondary sources
/// reproduce consistently; the page of Evans (1984) stating it was not seen.
pub fn evans_peak(tensile: f64, compressive: f64, depth: f64, cone_angle: f64) -> f64 {
    let cos = (cone_angle / 2.0).cos();
    16.0 * PI * tensile * tensile * depth * depth / (compressive * cos * cos)
}

/// Goktan (1997) peak cutting force FC = 4 π σt d² sin²(θ/2 + ψ) / cos(θ/2 + ψ), N.
///
/// Evans's cone with pick–rock friction ψ (rad) added and σc dropped. Formula as usually
/// reproduced; the paper was not read (the notes mark it "verify").
pub fn goktan_peak(tensile: f64, depth: f64, cone_angle: f64, friction_angle: f64) -> f64 {
    let (sin, cos) = (cone_angle / 2.0 + friction_angle).sin_cos();
    4.0 * PI * tensile * depth * depth * sin * sin / cos
}

/// The mean forces of one pick over a physics step, N.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PickForce {
    /// FC, along the cut, against the tip's motion.
    pub cutting: f64,
    /// FN, along the pick's outward normal, pushing it back towards the drum.
    pub normal: f64,
}

/// A drum's pick-force law with its angle terms worked out once:
/// FC = `mean_to_peak · scale` × (Evans or Goktan peak), FN = `normal_ratio` · FC.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceLaw {
    model: PickModel,
    /// FC / d² for unit rock: 16π / cos²(θ/2) (Evans) or 4π sin²(θ/2 + ψ) / cos(θ/2 + ψ)
    /// (Goktan), times mean_to_peak and scale.
    coefficient: f64,
    normal_ratio: f64,
}

impl ForceLaw {
    /// The law of a spec that passed [`CutterSpec::validate`] (angles there in degrees).
    pub fn new(spec: &CutterSpec) -> ForceLaw {
        let cone = spec.picks.cone_angle.to_radians();
        let unit = match spec.model {
            PickModel::Evans => evans_peak(1.0, 1.0, 1.0, cone),
            PickModel::Goktan => goktan_peak(1.0, 1.0, cone, spec.friction_angle.to_radians()),
        };
        ForceLaw {
            model: spec.model,
            coefficient: unit * spec.mean_to_peak * spec.scale,
            normal_ratio: spec.normal_ratio,
        }
    }

    /// Mean FC and FN of a pick taking a chip `depth` m deep in rock of uniaxial compressive
    /// strength `compressive` and tensile strength `tensile` (Pa).
    pub fn mean(&self, compressive: f64, tensile: f64, depth: f64) -> PickForce {
        let d2 = depth * depth;
        let cutting = match self.model {
            PickModel::Evans => self.coefficient * tensile * tensile * d2 / compressive,
            PickModel::Goktan => self.coefficient * tensile * d2,
        };
        PickForce { cutting, normal: self.normal_ratio * cutting }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MPA: f64 = 1e6;
    /// The notes' worked case: d = 20 mm, θ = 80°, ψ = 10°.
    const D: f64 = 0.020;

    fn theta() -> f64 {
        80f64.to_radians()
    }
    fn psi() -> f64 {
        10f64.to_radians()
    }

    #[test]
    fn evans_is_the_formula_and_the_notes_worked_numbers() {
        for (rock, st, sc, notes_kn) in
            [("coal", 1.3 * MPA, 15.0 * MPA, 3.9), ("sandstone", 3.8 * MPA, 35.0 * MPA, 14.1)]
        {
            // by hand: cos 40° = 0.766044, so cos² = 0.586824
            let by_hand = 16.0 * PI * st * st * D * D / (sc * 0.766_044_443_118_978_f64.powi(2));
            let fc = evans_peak(st, sc, D, theta());
            assert!((fc - by_hand).abs() < 1e-9 * by_hand, "Evans, {rock}: {fc} N ≠ {by_hand} N by hand");
            assert!((fc / 1e3 - notes_kn).abs() < 0.05, "Evans, {rock}: {:.2} kN, the notes give {notes_kn}", fc / 1e3);
        }
    }

    #[test]
    fn goktan_is_the_formula_and_the_notes_worked_numbers() {
        for (rock, st, notes_kn) in [("coal", 1.3 * MPA, 6.0), ("sandstone", 3.8 * MPA, 17.4)] {
            // by hand: θ/2 + ψ = 50°, sin 50° = 0.766044, cos 50° = 0.642788
            let by_hand = 4.0 * PI * st * D * D * 0.766_044_443_118_978_f64.powi(2) / 0.642_787_609_686_539;
            let fc = goktan_peak(st, D, theta(), psi());
            assert!((fc - by_hand).abs() < 1e-9 * by_hand, "Goktan, {rock}: {fc} N ≠ {by_hand} N by hand");
            assert!(
                (fc / 1e3 - notes_kn).abs() < 0.05,
                "Goktan, {rock}: {:.2} kN, the notes give {notes_kn}",
                fc / 1e3
            );
        }
    }

    #[test]
    fn the_law_applies_the_mean_scale_and_normal_ratio() {
        let (st, sc) = (1.3 * MPA, 15.0 * MPA);
        for model in [PickModel::Evans, PickModel::Goktan] {
            let spec = CutterSpec { model, mean_to_peak: 0.4, scale: 1.5, normal_ratio: 2.0, ..CutterSpec::default() };
            let law = ForceLaw::new(&spec);
            let peak = match model {
                PickModel::Evans => evans_peak(st, sc, D, theta()),
                PickModel::Goktan => goktan_peak(st, D, theta(), psi()),
            };
            let f = law.mean(sc, st, D);
            assert!(
                (f.cutting - 0.6 * peak).abs() < 1e-9 * peak,
                "{model:?}: mean FC {} ≠ 0.4 × 1.5 × peak",
                f.cutting
            );
            assert!((f.normal - 2.0 * f.cutting).abs() < 1e-9 * peak, "{model:?}: FN {} ≠ 2 FC", f.normal);
            let deeper = law.mean(sc, st, 2.0 * D);
            assert!((deeper.cutting - 4.0 * f.cutting).abs() < 1e-9 * peak, "{model:?}: FC ∝ d²");
        }
    }
}
