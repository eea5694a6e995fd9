//! (`CutterSpec`, drum pose and motion, rock) ⇒ `DrumLoad`: what the rock does to one cutter drum over a physics step.
//!
//! Conical picks on a spinning drum, each cutting the chip the boom's feed leaves it, with
//! the force of Evans (1984) or Goktan (1997) (`shared/design/cutting-notes.md`):
//!
//! - [`spec`]: scenario text ⇒ `CutterSpec`, `PickSpec`, checked by `validate`

pub mod spec;

pub use spec::{CutterSpec, PickModel, PickSpec};
