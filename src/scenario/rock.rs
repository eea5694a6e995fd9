//! RON ⇒ `RockSpec`: the plain description of the rock ahead of the face, and its checks.
//!
//! Every field has a default (in its doc comment, with its unit). [`RockSpec::validate`]
//! checks the values once, at the edge: its message names the field (by its path inside
//! the rock description, e.g. `layers[1].z`) and the fix, and the caller adds the file.

use serde::{Deserialize, Serialize};

/// The most layers a rock may have: a cut reports its volume per material in a fixed
/// array (`material::MAX_MATERIALS`, one more than this for the rock outside the layers).
pub const MAX_LAYERS: usize = 15;

/// Cell sizes accepted, m: coarser cannot resolve a 1 m drum's cut, finer costs memory
/// and time with the square of the inverse.
pub const CELL_RANGE: (f64, f64) = (0.002, 0.2);

/// The rock ahead of the face: where it starts, how finely it is modelled, its strata and
/// the scatter of its strength.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RockSpec {
    /// x of the initial face plane in the world frame W, m (default: none: the caller
    /// takes the laneway's face).
    pub face: Option<f64>,
    /// Edge of the square cells of the face's height field in the (y, z) plane, m, in
    /// [0.002, 0.2] (default: 0.02).
    pub cell: f64,
    /// How far the grid reaches beyond the design section's bounding box on every side,
    /// m (default: 0.5).
    pub margin: f64,
    /// How far beyond the initial face (along +x) the rock block is modelled, m; no cut
    /// reaches further (default: 4).
    pub depth: f64,
    /// The rock outside every layer (default: `Coal`).
    pub material: MaterialSpec,
    /// Horizontal strata, at most 15, none overlapping another (default: none).
    pub layers: Vec<LayerSpec>,
    /// The spatially correlated scatter of strength (default: none: every point has its
    /// material's strength).
    pub strength_field: Option<FieldSpec>,
    /// x in W of the station where forming quality is measured, m (default: none: the
    /// initial face plus half the removal of the shallowest cuts, the 5th percentile of
    /// the design section's cut cells).
    pub station: Option<f64>,
    /// The design section the cut is judged against (default: none: the laneway's).
    pub section: Option<SectionSpec>,
    /// The thickest underbreak the cycle may leave, m: what `--fail-on underbreak` and the
    /// report judge against (default: none: 0 m for `--fail-on`, the face's ridges for the
    /// report). `dacr plan` writes the cusp its passes may leave.
    pub underbreak_tolerance: Option<f64>,
    /// How far a drum in the rock moves between two cuts of the face, in cells: its
    /// farthest point, by the drum's translation and turn; the face is also cut at the end
    /// of every control step (default: 0.1; 0: at every physics step).
    pub cut_spacing: f64,
}

/// A design section: vertical walls and a flat roof, or a circular arch through the wall
/// tops, constant along x.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectionSpec {
    /// y of the centre line in W, m (required).
    pub center_y: f64,
    /// Between the walls, m (required).
    pub width: f64,
    /// z of the floor in W, m (required).
    pub floor: f64,
    /// Height of the walls above the floor, m (required).
    pub wall_height: f64,
    /// Rise of the arch above the wall tops, m; 0: a flat roof (default: 0).
    #[serde(default)]
    pub arch_rise: f64,
}

impl Default for RockSpec {
    fn default() -> Self {
        RockSpec {
            face: None,
            cell: 0.02,
            margin: 0.5,
            depth: 4.0,
            material: MaterialSpec::Coal,
            layers: Vec::new(),
            strength_field: None,
            station: None,
            section: None,
            underbreak_tolerance: None,
            cut_spacing: 0.1,
        }
    }
}

/// One horizontal stratum: the rock between two heights.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerSpec {
    /// Bottom and top of the layer in W, m, bottom < top; a height equal to the top
    /// belongs to the rock above (required).
    pub z: (f64, f64),
    /// The layer's rock (required).
    pub material: MaterialSpec,
}

/// A rock: a preset (laboratory values from Chinese coal-mine case studies, as the
/// project's cutting notes collect them, §3, and suggest them, §7), or given in full.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum MaterialSpec {
    /// Coal: UCS 15 MPa, tensile 1.3 MPa, density 1400 kg/m³: the middle of four coal
    /// cases (Yineng mine, Shock Vib. 2021, Table 1; a stress-relief study, Geofluids
    /// 2019, Table 1; Shangwan seam 1-2, Shock Vib. 2021, Table 4; panel 8939, Adv. Civ.
    /// Eng. 2019, Table 2), the notes' §7 default.
    #[default]
    Coal,
    /// Roof or floor mudstone: UCS 25 MPa, tensile 1.6 MPa, density 2500 kg/m³ (§7,
    /// after Geofluids 2019, Table 1, and the Yangcheng mine roadway, Shock Vib. 2015,
    /// Table 2).
    Mudstone,
    /// Roof sandstone: UCS 35 MPa, tensile 3.8 MPa, density 2620 kg/m³ (§7, after the
    /// same two sources).
    Sandstone,
    /// Siltstone: UCS 39 MPa, tensile 4.8 MPa, density 2665 kg/m³. §7 suggests none, so
    /// these are the middles of the §3 ranges 30.6–47.5 MPa, 3.76–5.82 MPa and
    /// 2620–2710 kg/m³ (Yineng mine, Shock Vib. 2021, Table 1; Yangcheng mine, Shock
    /// Vib. 2015, Table 2), rounded (our arithmetic).
    Siltstone,
    /// A hard band, the test case of §7: UCS 60 MPa (the EBZ160H roadheader's listed
    /// cutting limit, vendor data), tensile 5.8 MPa (the Yangcheng siltstone), density
    /// 2620 kg/m³ (judgement).
    HardBand,
    /// Any other rock.
    Custom {
        /// Name used in reports (required, not empty).
        name: String,
        /// Uniaxial compressive strength, MPa (required, > 0).
        ucs: f64,
        /// Tensile strength, MPa (required, > 0).
        tensile: f64,
        /// Density, kg/m³ (required, > 0).
        density: f64,
    },
}

/// The scatter of strength: a lognormal multiplier of UCS and tensile strength, mean 1,
/// correlated in space with a Gaussian covariance (see `field`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FieldSpec {
    /// Seed of the field's random stream (default: 1).
    pub seed: u64,
    /// Coefficient of variation of UCS and tensile strength, in [0, 2) (default: 0.2,
    /// the typical scatter of rock properties: Roxborough, "The role of some basic rock
    /// properties in assessing cuttability").
    pub cov: f64,
    /// Correlation length along the bedding (x and y), m: the distance at which the
    /// correlation of the underlying Gaussian field falls to 1/e (default: 0.5,
    /// judgement: the variability studies found, e.g. ARMA NARMS 2000-1301, give the CoV
    /// of intact rock but no scale of fluctuation).
    pub correlation_along: f64,
    /// Correlation length across the bedding (z), m, in the same sense (default: 0.1,
    /// judgement).
    pub correlation_across: f64,
}

impl Default for FieldSpec {
    fn default() -> Self {
        FieldSpec { seed: 1, cov: 0.2, correlation_along: 0.5, correlation_across: 0.1 }
    }
}

impl RockSpec {
    /// Checks every value; the error names the field and says how to fix it.
    pub fn validate(&self) -> Result<(), String> {
        optional_finite("face", self.face)?;
        if let Some(t) = self.underbreak_tolerance.filter(|t| !(t.is_finite() && *t >= 0.0)) {
            return Err(format!("`underbreak_tolerance` = {t} m: give a thickness of 0 m or more"));
        }
        if !(self.cut_spacing >= 0.0 && self.cut_spacing <= 1.0) {
            return Err(format!(
                "`cut_spacing` = {} cells: give a spacing in [0, 1] cells (0: a cut every physics step)",
                self.cut_spacing
            ));
        }
        let (lo, hi) = CELL_RANGE;
        if !(self.cell >= lo && self.cell <= hi) {
            return Err(format!(
                "`cell` = {} m: the cell size must lie in [{lo}, {hi}] m (0.02 m resolves a 1 m drum)",
                self.cell
            ));
        }
        positive("margin", self.margin, "m")?;
        positive("depth", self.depth, "m")?;
        self.material.validate("material")?;
        if self.layers.len() > MAX_LAYERS {
            return Err(format!(
                "`layers` has {} layers: at most {MAX_LAYERS} are allowed; merge neighbours of the same rock",
                self.layers.len()
            ));
        }
        for (k, layer) in self.layers.iter().enumerate() {
            let (bottom, top) = layer.z;
            if !(bottom.is_finite() && top.is_finite()) {
                return Err(format!("`layers[{k}].z` = ({bottom}, {top}): both heights must be finite numbers, m"));
            }
            if bottom >= top {
                return Err(format!(
                    "`layers[{k}].z` = ({bottom}, {top}): the bottom must lie below the top; write (bottom, top)"
                ));
            }
            layer.material.validate(&format!("layers[{k}].material"))?;
        }
        let mut order: Vec<usize> = (0..self.layers.len()).collect();
        order.sort_by(|&a, &b| self.layers[a].z.0.total_cmp(&self.layers[b].z.0));
        for pair in order.windows(2) {
            let (a, b) = (&self.layers[pair[0]], &self.layers[pair[1]]);
            if a.z.1 > b.z.0 {
                return Err(format!(
                    "`layers[{}].z` = ({}, {}) overlaps `layers[{}].z` = ({}, {}): strata may touch but not overlap",
                    pair[0], a.z.0, a.z.1, pair[1], b.z.0, b.z.1
                ));
            }
        }
        if let Some(field) = &self.strength_field {
            field.validate()?;
        }
        optional_finite("station", self.station)?;
        Ok(())
    }
}

impl MaterialSpec {
    fn validate(&self, path: &str) -> Result<(), String> {
        if let MaterialSpec::Custom { name, ucs, tensile, density } = self {
            if name.trim().is_empty() {
                return Err(format!("`{path}.name` is empty: give the rock a name for the reports"));
            }
            positive(&format!("{path}.ucs"), *ucs, "MPa")?;
            positive(&format!("{path}.tensile"), *tensile, "MPa")?;
            positive(&format!("{path}.density"), *density, "kg/m³")?;
        }
        Ok(())
    }
}

impl FieldSpec {
    fn validate(&self) -> Result<(), String> {
        if !(self.cov >= 0.0 && self.cov < 2.0) {
            return Err(format!(
                "`strength_field.cov` = {}: the coefficient of variation must lie in [0, 2) (0.2 is typical of rock)",
                self.cov
            ));
        }
        positive("strength_field.correlation_along", self.correlation_along, "m")?;
        positive("strength_field.correlation_across", self.correlation_across, "m")?;
        Ok(())
    }
}

fn positive(path: &str, value: f64, unit: &str) -> Result<(), String> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(format!("`{path}` = {value} {unit}: it must be a finite number greater than zero"))
    }
}

fn optional_finite(path: &str, value: Option<f64>) -> Result<(), String> {
    match value {
        Some(v) if !v.is_finite() => Err(format!("`{path}` = {v} m: give a finite x in W, or leave it out")),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<RockSpec, String> {
        ron::from_str::<RockSpec>(text).map_err(|e| e.to_string())
    }

    #[test]
    fn an_empty_description_is_the_documented_defaults() {
        let spec = read("()").unwrap();
        assert_eq!(spec, RockSpec::default(), "`()` reads as the defaults");
        assert_eq!((spec.cell, spec.margin, spec.depth), (0.02, 0.5, 4.0), "cell, margin, depth");
        assert_eq!(spec.material, MaterialSpec::Coal, "default rock");
        assert!(spec.validate().is_ok(), "the defaults are valid");
        let field = read("(strength_field: Some(()))").unwrap().strength_field.unwrap();
        assert_eq!(
            (field.seed, field.cov, field.correlation_along, field.correlation_across),
            (1, 0.2, 0.5, 0.1),
            "field defaults"
        );
    }

    #[test]
    fn every_kind_of_material_reads_and_unknown_fields_are_refused() {
        let spec = read(
            "(face: Some(3.5), layers: [(z: (-2, 0.4), material: Mudstone), \
             (z: (2.5, 4), material: Custom(name: \"weak coal\", ucs: 8, tensile: 0.8, density: 1350))])",
        )
        .unwrap();
        assert_eq!(spec.face, Some(3.5), "face");
        assert_eq!(spec.layers[0].material, MaterialSpec::Mudstone, "a preset");
        let custom = &spec.layers[1].material;
        let weak = matches!(custom, MaterialSpec::Custom { name, ucs, .. } if name == "weak coal" && *ucs == 8.0);
        assert!(weak, "a custom rock: {custom:?}");
        assert!(spec.validate().is_ok(), "{:?}", spec.validate());
        assert!(read("(cells: 0.01)").is_err(), "a misspelt field is refused");
        assert!(read("(strength_field: Some((covariance: 0.1)))").is_err(), "unknown field in the strength field");
        assert!(read("(layers: [(z: (0, 1))])").is_err(), "a layer needs its material");
        assert!(
            read("(material: Custom(name: \"x\", ucs: 1, tensile: 1, density: 1, colour: 2))").is_err(),
            "unknown field of a custom rock"
        );
    }

    #[test]
    fn each_bad_value_is_named_with_its_fix() {
        let cases: Vec<(&str, RockSpec, &str)> = vec![
            ("cell too small", RockSpec { cell: 0.001, ..RockSpec::default() }, "`cell`"),
            ("cell too large", RockSpec { cell: 0.5, ..RockSpec::default() }, "`cell`"),
            ("cell NaN", RockSpec { cell: f64::NAN, ..RockSpec::default() }, "`cell`"),
            ("margin zero", RockSpec { margin: 0.0, ..RockSpec::default() }, "`margin`"),
            ("depth infinite", RockSpec { depth: f64::INFINITY, ..RockSpec::default() }, "`depth`"),
            ("face NaN", RockSpec { face: Some(f64::NAN), ..RockSpec::default() }, "`face`"),
            ("station infinite", RockSpec { station: Some(f64::INFINITY), ..RockSpec::default() }, "`station`"),
            (
                "layer upside down",
                RockSpec {
                    layers: vec![LayerSpec { z: (1.0, 0.5), material: MaterialSpec::Coal }],
                    ..RockSpec::default()
                },
                "`layers[0].z`",
            ),
            (
                "layers overlap",
                RockSpec {
                    layers: vec![
                        LayerSpec { z: (1.0, 2.0), material: MaterialSpec::Coal },
                        LayerSpec { z: (0.0, 1.5), material: MaterialSpec::Sandstone },
                    ],
                    ..RockSpec::default()
                },
                "`layers[1].z` = (0, 1.5) overlaps `layers[0].z`",
            ),
            (
                "custom density negative",
                RockSpec {
                    material: MaterialSpec::Custom { name: "x".into(), ucs: 10.0, tensile: 1.0, density: -1.0 },
                    ..RockSpec::default()
                },
                "`material.density`",
            ),
            (
                "custom name empty",
                RockSpec {
                    layers: vec![LayerSpec {
                        z: (0.0, 1.0),
                        material: MaterialSpec::Custom { name: " ".into(), ucs: 10.0, tensile: 1.0, density: 1.0 },
                    }],
                    ..RockSpec::default()
                },
                "`layers[0].material.name`",
            ),
            (
                "cov two",
                RockSpec {
                    strength_field: Some(FieldSpec { cov: 2.0, ..FieldSpec::default() }),
                    ..RockSpec::default()
                },
                "`strength_field.cov`",
            ),
            (
                "correlation zero",
                RockSpec {
                    strength_field: Some(FieldSpec { correlation_across: 0.0, ..FieldSpec::default() }),
                    ..RockSpec::default()
                },
                "`strength_field.correlation_across`",
            ),
            (
                "too many layers",
                RockSpec {
                    layers: (0..16)
                        .map(|k| LayerSpec { z: (k as f64, k as f64 + 1.0), material: MaterialSpec::Coal })
                        .collect(),
                    ..RockSpec::default()
                },
                "`layers` has 16",
            ),
        ];
        for (case, spec, expected) in cases {
            let err = spec.validate().expect_err(case);
            assert!(err.contains(expected), "{case}: `{err}` should name {expected}");
        }
        let touching = RockSpec {
            layers: vec![
                LayerSpec { z: (1.0, 2.0), material: MaterialSpec::Coal },
                LayerSpec { z: (0.0, 1.0), material: MaterialSpec::Sandstone },
            ],
            ..RockSpec::default()
        };
        assert!(touching.validate().is_ok(), "layers that touch are fine: {:?}", touching.validate());
    }
}
