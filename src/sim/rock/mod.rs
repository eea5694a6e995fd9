//! (`RockSpec`, the initial face, the design section) ⇒ the rock ahead of the face, what a
//! drum sweeping through it removes, and how well the laneway left behind is formed.
//!
//! - [`material`]: material specs ⇒ `Material` in SI; layers ⇒ `Strata` (the rock at a height)
//! - [`field`]: (`FieldSpec`, the rock block) ⇒ `StrengthField`, a correlated lognormal multiplier
//! - [`face`]: `RockModel` (immutable) and `Face` (state) ⇒ what a swept drum removes, as `Cut`
//! - [`quality`]: (`RockModel`, `Face`, `DesignSection`, station) ⇒ `Quality`: under- and overbreak
//! - `lanes`: a kernel ⇒ its result, run with the widest vector instructions the processor has
//!
//! In a run: `RockSpec::validate` when the scenario is read; `RockModel::build` once,
//! shared by every run; a `Face::new` per run; `Face::cut` for each drum at every physics
//! step; `quality::measure` (`assess` at `station`, and the advance) when the run ends. From the rest of the
//! crate the module uses only `crate::io::random` and `crate::robot::Pose`.

pub mod material;
pub mod field;
mod lanes;
pub mod face;
pub mod quality;

pub use face::{CellRect, Cut, Drum, Face, Grid, RockModel};
pub use field::StrengthField;
pub use material::{Material, Strata};
pub use quality::{Break, DesignSection, Quality};
