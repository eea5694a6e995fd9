//! (`MaterialSpec`, `LayerSpec`s) ⇒ `Material`s in SI and `Strata`: the rock at a height.
//!
//! Strata are horizontal, so a height decides the rock, and how a height interval splits
//! between rocks is exact. Layer k (in order of height) has material index k + 1, the
//! rock outside every layer index 0; a layer holds the heights [bottom, top).

use crate::scenario::rock::{LayerSpec, MAX_LAYERS, MaterialSpec};

/// The most materials of a rock: the one outside the layers, plus one per layer.
pub const MAX_MATERIALS: usize = MAX_LAYERS + 1;

/// A rock's strength and density, SI.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// Uniaxial compressive strength σc, Pa.
    pub ucs: f64,
    /// Tensile strength σt, Pa.
    pub tensile: f64,
    /// Density ρ, kg/m³.
    pub density: f64,
}

impl Material {
    /// The preset's values (see `MaterialSpec`) or the custom ones, MPa read as Pa.
    pub fn from_spec(spec: &MaterialSpec) -> Material {
        let (name, ucs, tensile, density) = match spec {
            MaterialSpec::Coal => ("coal", 15.0, 1.3, 1400.0),
            MaterialSpec::Mudstone => ("mudstone", 25.0, 1.6, 2500.0),
            MaterialSpec::Sandstone => ("sandstone", 35.0, 3.8, 2620.0),
            MaterialSpec::Siltstone => ("siltstone", 39.0, 4.8, 2665.0),
            MaterialSpec::HardBand => ("hard band", 60.0, 5.8, 2620.0),
            MaterialSpec::Custom { name, ucs, tensile, density } => (name.as_str(), *ucs, *tensile, *density),
        };
        Material { name: name.to_string(), ucs: ucs * 1e6, tensile: tensile * 1e6, density }
    }
}

/// The rock's horizontal strata.
#[derive(Clone, Debug, PartialEq)]
pub struct Strata {
    /// Index 0: the rock outside every layer; k + 1: layer k.
    materials: Vec<Material>,
    /// (bottom, top) of each layer, by increasing height.
    layers: Vec<(f64, f64)>,
}

/// How an interval of height splits between materials: (material index, fraction), each
/// material at most once, by increasing index; the fractions add up to 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fractions {
    len: usize,
    items: [(usize, f64); MAX_MATERIALS],
}

impl std::ops::Deref for Fractions {
    type Target = [(usize, f64)];
    fn deref(&self) -> &[(usize, f64)] {
        &self.items[..self.len]
    }
}

impl Strata {
    /// The strata of `layers` (in any order; checked by `RockSpec::validate` not to
    /// overlap) in the rock `outside`. More than `MAX_LAYERS` layers: the first ones
    /// are kept.
    pub fn new(outside: &MaterialSpec, layers: &[LayerSpec]) -> Strata {
        let mut sorted: Vec<&LayerSpec> = layers.iter().take(MAX_LAYERS).collect();
        sorted.sort_by(|a, b| a.z.0.total_cmp(&b.z.0));
        let mut materials = vec![Material::from_spec(outside)];
        materials.extend(sorted.iter().map(|l| Material::from_spec(&l.material)));
        Strata { materials, layers: sorted.iter().map(|l| l.z).collect() }
    }

    /// The materials, indexed as [`Strata::material_at`] and [`Strata::fractions`] give.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// (bottom, top) of each layer by increasing height; layer k is material k + 1.
    pub fn layers(&self) -> &[(f64, f64)] {
        &self.layers
    }

    /// The index of the material at height `z` (m, in W).
    pub fn material_at(&self, z: f64) -> usize {
        let k = self.layers.partition_point(|&(bottom, _)| bottom <= z);
        if k > 0 && z < self.layers[k - 1].1 { k } else { 0 }
    }

    /// How the heights [`z_lo`, `z_hi`] split between materials, exactly (the strata are
    /// horizontal): each layer's share is its overlap over the length, the rest is the
    /// outside rock's. An empty interval is all the material at `z_lo`.
    pub fn fractions(&self, z_lo: f64, z_hi: f64) -> Fractions {
        let mut out = Fractions { len: 0, items: [(0, 0.0); MAX_MATERIALS] };
        let length = z_hi - z_lo;
        if length.is_nan() || length <= 0.0 {
            out.items[0] = (self.material_at(z_lo), 1.0);
            out.len = 1;
            return out;
        }
        let mut covered = 0.0;
        let mut shares = [0.0; MAX_MATERIALS];
        for (k, &(bottom, top)) in self.layers.iter().enumerate() {
            let overlap = top.min(z_hi) - bottom.max(z_lo);
            if overlap > 0.0 {
                shares[k + 1] = overlap;
                covered += overlap;
            }
        }
        shares[0] = (length - covered).max(0.0);
        for (index, &share) in shares.iter().enumerate().take(self.materials.len()) {
            if share > 0.0 {
                out.items[out.len] = (index, share / length);
                out.len += 1;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strata() -> Strata {
        // floor mudstone [-1, 0.5), coal outside, a sandstone roof [3, 6), listed out of order
        Strata::new(
            &MaterialSpec::Coal,
            &[
                LayerSpec { z: (3.0, 6.0), material: MaterialSpec::Sandstone },
                LayerSpec { z: (-1.0, 0.5), material: MaterialSpec::Mudstone },
            ],
        )
    }

    #[test]
    fn presets_are_the_notes_values_in_si() {
        let coal = Material::from_spec(&MaterialSpec::Coal);
        assert_eq!((coal.ucs, coal.tensile, coal.density), (15e6, 1.3e6, 1400.0), "coal, the cutting notes §7");
        let band = Material::from_spec(&MaterialSpec::HardBand);
        assert_eq!((band.ucs, band.tensile, band.density), (60e6, 5.8e6, 2620.0), "hard band, §7");
        let custom =
            Material::from_spec(&MaterialSpec::Custom { name: "weak".into(), ucs: 8.0, tensile: 0.5, density: 1300.0 });
        assert_eq!((custom.name.as_str(), custom.ucs, custom.density), ("weak", 8e6, 1300.0), "custom rock");
    }

    #[test]
    fn a_height_finds_its_layer_and_boundaries_belong_to_the_rock_above() {
        let s = strata();
        let names: Vec<&str> = s.materials().iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["coal", "mudstone", "sandstone"], "index 0 outside, then layers by height");
        for (z, expected) in [(-2.0, 0), (-1.0, 1), (0.0, 1), (0.5, 0), (2.0, 0), (3.0, 2), (5.99, 2), (6.0, 0)] {
            assert_eq!(s.material_at(z), expected, "material at z = {z}");
        }
    }

    #[test]
    fn an_interval_splits_by_its_overlaps() {
        let s = strata();
        let f = s.fractions(0.0, 1.0);
        assert_eq!(f.len(), 2, "0..1 straddles the floor's top: {:?}", &f[..]);
        assert_eq!(f[0], (0, 0.5), "half coal");
        assert_eq!(f[1], (1, 0.5), "half mudstone");
        let all = s.fractions(-2.0, 7.0);
        let expected = [(0, 4.5 / 9.0), (1, 1.5 / 9.0), (2, 3.0 / 9.0)];
        for ((m, f), (em, ef)) in all.iter().zip(expected) {
            assert_eq!(*m, em, "material order");
            assert!((f - ef).abs() < 1e-15, "material {m}: {f} vs {ef}");
        }
        assert!((all.iter().map(|p| p.1).sum::<f64>() - 1.0).abs() < 1e-15, "fractions add up to 1");
        assert_eq!(&s.fractions(3.5, 3.6)[..], [(2, 1.0)], "inside one layer");
        assert_eq!(&s.fractions(4.0, 4.0)[..], [(2, 1.0)], "an empty interval");
    }
}
