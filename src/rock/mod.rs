//! (`RockSpec`, the initial face, the design section) ⇒ the rock ahead of the face, what a
//! drum sweeping through it removes, and how well the laneway left behind is formed.
//!
//! - [`spec`]: RON ⇒ `RockSpec`, `MaterialSpec`, `LayerSpec`, `FieldSpec`, and their checks
//! - [`material`]: material specs ⇒ `Material` in SI; layers ⇒ `Strata` (the rock at a height)
//!
//! From the rest of the crate the module uses only `crate::random` (and, for its drums'
//! poses, `crate::robot::Pose`).

pub mod material;
pub mod spec;

pub use material::{Material, Strata};
pub use spec::{FieldSpec, LayerSpec, MaterialSpec, RockSpec};
