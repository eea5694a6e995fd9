//! (`PickSpec`, drum length) ⇒ `Layout`: every pick's tip, outward normal and cutting line in the drum frame.
//!
//! The drum frame D is the collision cylinder's own frame: origin at the drum centre, z
//! along the drum axis pointing away from the boom (the front end face at z = +L/2), x and
//! y across; positions are at spin angle 0, and the drum turns about +z.
//!
//! - **Lateral picks** lie on `starts` helices. The `lateral / starts` cutting lines are
//!   packed from the front end backwards, line k (k = 0 at the front) at
//!   z_k = L/2 − (k + ½)·s, so each line is centred in a band of width s = `line_spacing`
//!   and the first band touches the front face; drum length left over lies at the rear,
//!   beside the boom, where a sumped drum meets rock last. Each line carries one pick of
//!   each start, at phase φ = j·2π/starts + 2π·z/lead (start j). The lead is
//!   `lateral · line_spacing`, so successive lines are staggered by 2π/lateral and the
//!   lateral picks sit at `lateral` distinct phases evenly spaced round the drum (one
//!   enters the rock every 1/lateral of a turn). Tips are on the radius `tip_radius`; the
//!   outward normal is radial.
//! - **End picks** lie on the front face, z = +L/2, pick j at radius
//!   `tip_radius · (j + ½) / end` (the middles of `end` equal rings, inside the rim) and
//!   phase j·2π/end; the outward normal is +z. Each sits on a circle of its own.

use std::f64::consts::TAU;

use crate::scenario::cutter::PickSpec;

/// Where a pick sits on the drum.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Face {
    /// On the cylindrical surface, on helix `start` (0-based).
    Lateral { start: usize },
    /// On the front end face.
    End,
}

/// One pick in the drum frame at spin angle 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pick {
    /// Tip position, m.
    pub tip: [f64; 3],
    /// Outward unit normal at the tip: radial for lateral picks, +z for end picks.
    pub normal: [f64; 3],
    /// Angle of the tip about the drum axis from +x, rad, in [0, 2π).
    pub phase: f64,
    /// Cutting line (the path the tip follows round the axis), shared by the picks with the
    /// same axial position and radius.
    pub line: usize,
    /// Which surface the pick sits on.
    pub face: Face,
}

/// The picks of one drum, laterals first (front line first, starts in order), then the end picks.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    picks: Vec<Pick>,
    lines: usize,
    lead: f64,
}

impl Layout {
    /// Lays out the picks of `spec` on a drum `drum_length` m long; `spec` should have
    /// passed [`CutterSpec::validate`](super::CutterSpec::validate).
    pub fn new(spec: &PickSpec, drum_length: f64) -> Layout {
        let starts = spec.starts as usize;
        let lateral_lines = (spec.lateral as usize).checked_div(starts).unwrap_or(0);
        let end = spec.end as usize;
        let (radius, spacing, half) = (spec.tip_radius, spec.line_spacing, drum_length / 2.0);
        let lead = spec.lateral as f64 * spacing;
        let mut picks = Vec::with_capacity(lateral_lines * starts + end);

        // lateral picks: one of each start on every line, front line first
        for line in 0..lateral_lines {
            let z = half - (line as f64 + 0.5) * spacing;
            for start in 0..starts {
                let phase = (start as f64 * TAU / starts as f64 + TAU * z / lead).rem_euclid(TAU);
                let (sin, cos) = phase.sin_cos();
                let face = Face::Lateral { start };
                picks.push(Pick { tip: [radius * cos, radius * sin, z], normal: [cos, sin, 0.0], phase, line, face });
            }
        }

        // end picks: one ring each, inside the rim
        for j in 0..end {
            let r = radius * (j as f64 + 0.5) / end as f64;
            let phase = j as f64 * TAU / end as f64;
            let (sin, cos) = phase.sin_cos();
            let line = lateral_lines + j;
            picks.push(Pick { tip: [r * cos, r * sin, half], normal: [0.0, 0.0, 1.0], phase, line, face: Face::End });
        }
        Layout { picks, lines: lateral_lines + end, lead }
    }

    /// Every pick.
    pub fn picks(&self) -> &[Pick] {
        &self.picks
    }

    /// Number of cutting lines, lateral and end.
    pub fn lines(&self) -> usize {
        self.lines
    }

    /// Axial advance of a helix per turn, m: `lateral · line_spacing`.
    pub fn lead(&self) -> f64 {
        self.lead
    }

    /// Picks sharing cutting line `line`, m in the notes' T_line = 60 / (n·m): each takes
    /// what the drum advanced since the one before it on the line.
    pub fn picks_per_line(&self, line: usize) -> usize {
        self.picks.iter().filter(|p| p.line == line).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_layout() -> (PickSpec, Layout) {
        let spec = PickSpec::default();
        let layout = Layout::new(&spec, 1.0);
        (spec, layout)
    }

    #[test]
    fn the_default_drum_has_30_lateral_and_6_end_picks() {
        let (_, layout) = default_layout();
        let lateral = layout.picks().iter().filter(|p| matches!(p.face, Face::Lateral { .. })).count();
        let end = layout.picks().iter().filter(|p| p.face == Face::End).count();
        assert_eq!((lateral, end), (30, 6), "pick count (lateral, end)");
        assert_eq!(layout.lines(), 10 + 6, "lines: 30 / 3 lateral, one per end pick");
        assert!((layout.lead() - 30.0 * 0.07).abs() < 1e-12, "lead: 30 × 0.07 m, got {}", layout.lead());
    }

    #[test]
    fn lateral_tips_lie_on_the_tip_radius_with_radial_normals() {
        let (spec, layout) = default_layout();
        for (i, p) in layout.picks().iter().enumerate().filter(|(_, p)| p.face != Face::End) {
            let radius = p.tip[0].hypot(p.tip[1]);
            assert!((radius - spec.tip_radius).abs() < 1e-12, "pick {i}: tip radius {radius}");
            let along = [p.tip[0] / radius, p.tip[1] / radius, 0.0];
            let off = p.normal.iter().zip(along).map(|(n, a)| (n - a).abs()).fold(0.0, f64::max);
            assert!(off < 1e-12, "pick {i}: normal {:?} not radial", p.normal);
            assert!(p.tip[2].abs() < 0.5, "pick {i}: z = {} off the 1 m drum", p.tip[2]);
        }
    }

    #[test]
    fn lines_are_spaced_by_line_spacing_from_the_front() {
        let (spec, layout) = default_layout();
        let mut z: Vec<f64> = layout.picks().iter().filter(|p| p.face != Face::End).map(|p| p.tip[2]).collect();
        z.sort_by(|a, b| b.total_cmp(a));
        z.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        assert_eq!(z.len(), 10, "distinct axial positions of 30 picks on 3 starts");
        assert!((z[0] - (0.5 - 0.035)).abs() < 1e-12, "front line half a spacing behind the front face: {}", z[0]);
        for w in z.windows(2) {
            assert!((w[0] - w[1] - spec.line_spacing).abs() < 1e-12, "line gap {} ≠ 0.07 m", w[0] - w[1]);
        }
    }

    #[test]
    fn each_lateral_line_has_one_pick_of_each_start() {
        let (_, layout) = default_layout();
        for p in layout.picks() {
            // the cutting line is the geometric one: same axial position and radius
            let same_path = |q: &Pick| {
                (q.tip[2] - p.tip[2]).abs() < 1e-9
                    && (q.tip[0].hypot(q.tip[1]) - p.tip[0].hypot(p.tip[1])).abs() < 1e-9
                    && (q.face == Face::End) == (p.face == Face::End)
            };
            let sharing = layout.picks().iter().filter(|q| same_path(q)).count();
            let expected = if p.face == Face::End { 1 } else { 3 };
            assert_eq!(layout.picks_per_line(p.line), sharing, "line {}: picks_per_line against geometry", p.line);
            assert_eq!(sharing, expected, "line {}: 3 starts share a lateral line, end picks ride alone", p.line);
        }
    }

    #[test]
    fn phases_follow_the_helix_and_spread_evenly() {
        let (_, layout) = default_layout();
        let lead = 30.0 * 0.07;
        for (i, p) in layout.picks().iter().enumerate() {
            let Face::Lateral { start } = p.face else { continue };
            let expected = (start as f64 * TAU / 3.0 + TAU * p.tip[2] / lead).rem_euclid(TAU);
            assert!((p.phase - expected).abs() < 1e-12, "pick {i}: phase {} ≠ {expected}", p.phase);
            let at = p.tip[1].atan2(p.tip[0]).rem_euclid(TAU);
            let off = (at - p.phase).abs();
            assert!(off < 1e-12 || (off - TAU).abs() < 1e-12, "pick {i}: tip at {at} rad, phase {}", p.phase);
        }
        // 30 distinct phases 12° apart
        let mut phases: Vec<f64> = layout.picks()[..30].iter().map(|p| p.phase).collect();
        phases.sort_by(f64::total_cmp);
        for (k, w) in phases.windows(2).enumerate() {
            assert!((w[1] - w[0] - TAU / 30.0).abs() < 1e-9, "phase gap {k}: {} rad ≠ 2π/30", w[1] - w[0]);
        }
    }

    #[test]
    fn end_picks_sit_inside_the_rim_on_the_front_face() {
        let (spec, layout) = default_layout();
        let radii: Vec<f64> =
            layout.picks().iter().filter(|p| p.face == Face::End).map(|p| p.tip[0].hypot(p.tip[1])).collect();
        for (j, (r, p)) in radii.iter().zip(layout.picks().iter().filter(|p| p.face == Face::End)).enumerate() {
            let expected = spec.tip_radius * (j as f64 + 0.5) / 6.0;
            assert!((r - expected).abs() < 1e-12, "end pick {j}: radius {r} ≠ {expected}");
            assert!(*r < spec.tip_radius, "end pick {j}: radius {r} not inside the rim");
            assert_eq!((p.tip[2], p.normal), (0.5, [0.0, 0.0, 1.0]), "end pick {j}: on the front face, facing +z");
        }
    }
}
