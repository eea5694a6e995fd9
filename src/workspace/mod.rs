//! (Robot, `WorkspaceSpec`) ⇒ `Workspace` ⇒ sections ⇒ report: the associated workspace.
//!
//! Each arm's reachable set of head centres, in mode 1 (rail fixed) and mode 2 (rail over
//! its travel), by Monte Carlo (the paper's Algorithm 1) and by an exact grid from the
//! closed-form reach; their union (the associated workspace) and overlap; the laneway
//! sections the heads cover looking along the rail; and the report with Figures 6–8.
//!
//! In data-flow order:
//! - [`reach`]: one arm's dimensions and ranges ⇒ the exact set its head centre reaches
//! - [`exact`]: both arms' reach ⇒ exact volumes on voxel grids, and the projection
//! - [`monte_carlo`]: (robot, mode, seed) ⇒ Monte Carlo volumes (Algorithm 1)
//! - [`compute`]: (Robot, spec) ⇒ `Workspace`: both modes, both methods
//! - [`section`]: projection ⇒ the rectangles and arches covered
//! - [`report`]: everything above ⇒ summary.json, PLY clouds, SVG figures

pub mod reach;
mod exact;
mod monte_carlo;
pub mod compute;
pub mod section;
pub mod report;

pub use compute::*;
