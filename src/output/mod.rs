//! (`Model`, `Run`) ⇒ `Summary` ⇒ the files of the output folder: the output stage.
//!
//! Nothing here changes a run: it reads the loop's `Run` and the `Model` it ran, and writes.
//!
//! In data-flow order:
//! - [`loads`]: the loads a run recorded ⇒ their summary, their columns and events, loads.svg
//! - [`supervision`]: the supervisor's record ⇒ its summary, its columns and events
//! - [`summary`]: `Run` ⇒ `Summary`, the figures a run is judged by (summary.json)
//! - [`cutting_figures`]: a run's rock ⇒ the face's depth map, the section cut, the volume removed
//! - [`report`]: (`Run`, `Summary`) ⇒ report.html: checks, figures, episodes and the 3-D replay
//! - [`files`]: (`Run`, `Summary`) ⇒ timeseries.csv, events.csv, summary.json, the figures and the report, written

pub mod loads;
pub mod supervision;
pub mod summary;
pub mod cutting_figures;
pub mod report;
pub mod files;
