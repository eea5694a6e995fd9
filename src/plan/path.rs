//! (section outline, pass levels) ⇒ each arm's way points on the face: the turning
//! points of the S path of the paper's Figure 10, and the pieces between them.

/// The section's boundary as the head centre must follow it (r inside).
pub(super) struct Outline {
    pub(super) half: f64,
    pub(super) r: f64,
    /// The arch's circle (centre z, radius), if arched.
    pub(super) circle: Option<(f64, f64)>,
}

impl Outline {
    /// The outermost |b| of a head centre at height z.
    pub(super) fn outer(&self, z: f64) -> f64 {
        let walls = self.half - self.r;
        match self.circle {
            Some((zc, radius)) if z > zc => {
                let inner = radius - self.r;
                walls.min((inner * inner - (z - zc) * (z - zc)).max(0.0).sqrt())
            }
            _ => walls,
        }
    }
}

/// One joint point of one arm: where on the face, and a name for messages.
#[derive(Clone, Debug)]
pub(super) struct Waypoint {
    pub(super) b: f64,
    pub(super) z: f64,
    /// At the outer end of a pass.
    pub(super) outer: bool,
    /// A turning point of the S path (the arms rest there), not a point between two.
    pub(super) turn: bool,
    pub(super) label: String,
}

/// Pieces of a segment from `a` to `b` (b, z) no longer than `spacing`.
pub(super) fn pieces(a: [f64; 2], b: [f64; 2], spacing: f64) -> usize {
    ((a[0] - b[0]).hypot(a[1] - b[1]) / spacing).ceil().max(1.0) as usize
}

/// The sign of the path's side (+1 left, −1 right), from its first point.
pub(super) fn sign_of(path: &[Waypoint]) -> f64 {
    if path[0].b >= 0.0 { 1.0 } else { -1.0 }
}

/// The turning points of one arm's S path on its side (`sign`), through the levels in
/// order; with `trim`, the half-width of the strip, back up the outer side after.
pub(super) fn s_path(levels: &[f64], inner: f64, trim: Option<f64>, outline: &Outline, sign: f64) -> Vec<Waypoint> {
    let side = if sign > 0.0 { "left" } else { "right" };
    let mut out = Vec::new();
    for (k, &z) in levels.iter().enumerate() {
        let outer = outline.outer(z).max(inner);
        let (from, to) = if k % 2 == 0 { (outer, inner) } else { (inner, outer) };
        for (b, outer) in [(from, k % 2 == 0), (to, k % 2 == 1)] {
            let end = if outer { "outer" } else { "inner" };
            out.push(Waypoint {
                b: sign * b,
                z,
                outer,
                turn: true,
                label: format!("the {side} arm's pass {} at its {end} end", k + 1),
            });
        }
    }
    // back along the outer boundary towards the start, as far as the highest pass whose
    // outer end is clear of the strip: this trims the scallops the passes leave between
    // their outer ends, and for a rectangle the next cycle starts where this one did
    let clear = |z: f64| trim.is_some_and(|strip| outline.outer(z) - outline.r >= strip);
    let top_first = levels.len() > 1 && levels[0] > levels[levels.len() - 1];
    if outline.circle.is_some() && trim.is_some() && top_first {
        // under an arch the way back goes over the whole arch to the top pass, so no rock
        // is left under it between the passes' ends, then back down it to wait at the wall,
        // clear of the other arm
        let (top, walls) = (levels[0], outline.half - outline.r);
        out.push(Waypoint {
            b: sign * outline.outer(top),
            z: top,
            outer: true,
            turn: true,
            label: format!("the {side} arm's way back up its outer side and over the arch"),
        });
        if let Some(&z) = levels.iter().find(|&&z| outline.outer(z) >= walls - 1e-9) {
            out.push(Waypoint {
                b: sign * walls,
                z,
                outer: true,
                turn: true,
                label: format!("the {side} arm's wait at its wall"),
            });
        }
    } else if let Some(&z) = levels.iter().find(|&&z| clear(z)) {
        let b = sign * outline.outer(z);
        let label = format!("the {side} arm's way back up its outer side");
        out.push(Waypoint { b, z, outer: true, turn: true, label });
    }
    out
}

/// The path with each segment cut into `counts[i]` pieces; a segment between two
/// passes on the outer side follows the outline, the others are straight.
pub(super) fn subdivide(
    path: &[Waypoint],
    counts: &[usize],
    outline: &Outline,
    inner: f64,
    sign: f64,
) -> Vec<Waypoint> {
    let mut out = vec![path[0].clone()];
    for (i, w) in path.windows(2).enumerate() {
        let (a, b) = (&w[0], &w[1]);
        let along_outer = a.outer && b.outer && a.z != b.z;
        for j in 1..counts[i] {
            let u = j as f64 / counts[i] as f64;
            let z = a.z + (b.z - a.z) * u;
            let bb = if along_outer { sign * outline.outer(z).max(inner) } else { a.b + (b.b - a.b) * u };
            let label =
                format!("the way from {} to {}", a.label.replacen("the ", "", 1), b.label.replacen("the ", "", 1));
            out.push(Waypoint { b: bb, z, outer: false, turn: false, label });
        }
        out.push(b.clone());
    }
    out
}
