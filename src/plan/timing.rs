//! (a drafted plan) ⇒ its heads over the cycle: the right arm's start offset that keeps
//! one head at a time in the overlap strip, and the distances the plan reports.

use std::path::Path;

use crate::io::error::ScenarioError;
use crate::robot::kinematics::head_poses;
use crate::scenario::Scenario;
use crate::sim::model::Model;

/// Loads and builds a scenario text as the file `target`.
pub(super) fn build(text: &str, target: &Path) -> Result<Model, ScenarioError> {
    let file = Scenario::from_ron_str(text, target, &[])?;
    Model::build(&file)
}

/// Both head centres in the base frame B (the rail at 0: both arms ride it alike) at
/// every control step of a model's plan.
pub(super) fn heads_per_step(model: &Model) -> [Vec<[f64; 3]>; 2] {
    let mut out = [Vec::new(), Vec::new()];
    for k in 0..=model.control_steps {
        let mut q = model.reference.at(k as f64 * model.control_period).q;
        q[model.robot.rail] = 0.0;
        let heads = head_poses(&model.robot, &q);
        for a in 0..2 {
            let p = heads[a].translation.vector;
            out[a].push([p.x, p.y, p.z]);
        }
    }
    out
}

/// Whether starting the right arm `delay` steps late keeps at most one head in the
/// strip |b| < `strip` and the head centres `clearance` apart at every step. `heads`
/// were taken with both arms starting at once.
pub(super) fn conflict_free(heads: &[Vec<[f64; 3]>; 2], delay: usize, strip: f64, clearance: f64) -> bool {
    let n = heads[0].len();
    (0..n + delay).all(|k| {
        let l = heads[0][k.min(n - 1)];
        let r = heads[1][k.saturating_sub(delay).min(n - 1)];
        let both_in_strip = l[1] < strip && r[1] > -strip;
        let d = ((l[0] - r[0]).powi(2) + (l[1] - r[1]).powi(2) + (l[2] - r[2]).powi(2)).sqrt();
        !both_in_strip && d >= clearance
    })
}

/// The smallest head-centre distance and the largest distance from the face plane
/// (in B) over a model's cycle, sampled at 100 Hz.
pub(super) fn distances(model: &Model, face: f64) -> (f64, f64) {
    let steps = (model.duration() * 100.0).round() as usize;
    let mut closest = f64::INFINITY;
    let mut deviation: f64 = 0.0;
    for k in 0..=steps {
        let q = model.reference.at(k as f64 * 0.01).q;
        let heads = head_poses(&model.robot, &q);
        let (l, r) = (heads[0].translation.vector, heads[1].translation.vector);
        closest = closest.min((l - r).norm());
        let rail = q[model.robot.rail];
        deviation = deviation.max((l.x - rail - face).abs()).max((r.x - rail - face).abs());
    }
    (closest, deviation)
}
