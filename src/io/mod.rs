//! The shared plumbing every stage uses: errors that name the file and the place,
//! output folders written atomically, SVG plots, HTML pages, the portable random stream
//! and the panic guard. Nothing here knows the robot or the simulation.
//!
//! - [`error`]: what can be wrong with an input, naming the file, the place and the fix
//! - [`output`]: output folders, staged and swapped into place whole
//! - [`plot`]: series ⇒ SVG figures
//! - [`html`]: text, tables and SVG figures ⇒ one self-contained HTML page
//! - [`random`]: (seed, stream, chunk) ⇒ a portable random stream
//! - [`guard`]: a panic ⇒ an error message, at the run boundary
//! - [`bisect`]: where a predicate that holds on a prefix of a range stops holding

pub mod error;
pub mod output;
pub mod plot;
pub mod html;
pub mod random;
pub mod guard;
pub mod bisect;
