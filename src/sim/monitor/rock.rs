//! (a link shape at its pose, the face) ⇒ its signed distance to the remaining rock, when
//! below a threshold: the exact distance to the height field's columns.
//!
//! The rock ahead of the face is, cell by cell, the column x ≥ surface(i, j) over the
//! cell's square (`rock::Face`). A shape's distance to it is the least over the columns.
//! A best-first search down the face's pyramid bounds each block by the box of its least
//! surface (which holds all its rock) and each cell by its own column's box, against the
//! shape's bounding box or, for a box, its oriented faces; parry's exact query runs only
//! on the columns those bounds cannot rule out, nearest first, until none can be nearer.

use rapier3d::math::{Pose, Vector};
use rapier3d::parry::query;
use rapier3d::parry::shape::{Cuboid, Shape};

use crate::sim::rock::{CellRect, Face};

/// How far beyond the modelled block a column's box reaches, m (no link goes there).
const BEYOND: f64 = 1.0;

/// A node of the search: a block of a pyramid level (or a column: a cell, or a block of
/// one surface) and the lower bound of the shape's distance to its rock.
struct Node {
    bound: f64,
    /// 1: a block of 64 × 64 cells, 0: of 8 × 8, -1: a column, its rock exactly its box.
    level: i8,
    cells: CellRect,
    least: f64,
}

/// A block whose least and greatest surface differ by less than this is one column, m.
const FLAT: f64 = 1e-9;

impl PartialEq for Node {
    fn eq(&self, other: &Self) -> bool {
        self.bound == other.bound
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Node {
    /// The smallest bound first (a max-heap of reversed order).
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other.bound.total_cmp(&self.bound)
    }
}

/// The queue of a search, kept from one query to the next so that a query allocates
/// nothing once it has grown.
#[derive(Default)]
pub struct Search {
    heap: std::collections::BinaryHeap<Node>,
}

/// The signed distance from `shape` at `pose` to the face's rock, with the closest points
/// (on the shape, on the rock), if it is below `below`; `None`: at least `below` away.
/// A best-first search: blocks of 64 × 64 cells, then their blocks of 8 × 8, then cells,
/// each bounded by the box of its least surface; parry's exact query on a cell's column.
pub fn distance(
    face: &Face,
    shape: &dyn Shape,
    pose: &Pose,
    below: f32,
    search: &mut Search,
) -> Option<(f32, Vector, Vector)> {
    let grid = *face.grid();
    let aabb = shape.compute_aabb(pose);
    let margin = below.max(0.0) as f64;
    let lo = [aabb.mins.x, aabb.mins.y, aabb.mins.z].map(f64::from);
    let hi = [aabb.maxs.x, aabb.maxs.y, aabb.maxs.z].map(f64::from);
    if hi[0] + margin <= grid.x0 {
        return None;
    }
    let rect = grid.cells_overlapping((lo[1] - margin, hi[1] + margin), (lo[2] - margin, hi[2] + margin))?;
    let far = grid.x0 + grid.depth + BEYOND;
    let obb = shape.as_cuboid().map(|c| Obb::of(c, pose));
    // a lower bound of the distance to the rock in the box x ≥ x_lo over the cells of `r`
    let bound = |r: CellRect, x_lo: f64| {
        let (y0, z0) = (grid.y0 + r.i0 as f64 * grid.cell, grid.z0 + r.j0 as f64 * grid.cell);
        let (y1, z1) = (grid.y0 + r.i1 as f64 * grid.cell, grid.z0 + r.j1 as f64 * grid.cell);
        let column = Aabb3 { lo: [x_lo, y0, z0], hi: [far, y1, z1] };
        let gap = column.gap(lo, hi);
        match &obb {
            Some(o) => gap.max(o.separation(&column)),
            None => gap,
        }
    };
    let clip = |r: CellRect| CellRect {
        i0: r.i0.max(rect.i0),
        i1: r.i1.min(rect.i1),
        j0: r.j0.max(rect.j0),
        j1: r.j1.min(rect.j1),
    };
    let heap = &mut search.heap;
    heap.clear();
    // a block of one surface is a single column: no need to look into it
    let level_of = |level: i8, least: f64, greatest: f64| if greatest - least < FLAT { -1 } else { level };
    for (cells, least, greatest) in face.blocks(1, rect) {
        let cells = clip(cells);
        let b = bound(cells, least);
        if b < margin {
            heap.push(Node { bound: b, level: level_of(1, least, greatest), cells, least });
        }
    }
    let mut best: Option<(f32, Vector, Vector)> = None;
    while let Some(node) = heap.pop() {
        let limit = best.map_or(below, |b| b.0.max(0.0));
        if node.bound >= limit as f64 || best.is_some_and(|b| b.0 < 0.0) {
            break;
        }
        match node.level {
            1 => {
                for (cells, least, greatest) in face.blocks(0, node.cells) {
                    let cells = clip(cells);
                    let b = bound(cells, least);
                    if b < limit as f64 {
                        heap.push(Node { bound: b, level: level_of(0, least, greatest), cells, least });
                    }
                }
            }
            0 => {
                for (i, j, surface) in face.cells(node.cells) {
                    let cells = CellRect { i0: i, i1: i + 1, j0: j, j1: j + 1 };
                    let b = bound(cells, surface);
                    if b < limit as f64 {
                        heap.push(Node { bound: b, level: -1, cells, least: surface });
                    }
                }
            }
            _ => {
                // the column's box: x from its surface, over its cells
                let (r, surface) = (node.cells, node.least);
                let (y0, z0) = (grid.y0 + r.i0 as f64 * grid.cell, grid.z0 + r.j0 as f64 * grid.cell);
                let (y1, z1) = (grid.y0 + r.i1 as f64 * grid.cell, grid.z0 + r.j1 as f64 * grid.cell);
                let half =
                    Vector::new(((far - surface) / 2.0) as f32, ((y1 - y0) / 2.0) as f32, ((z1 - z0) / 2.0) as f32);
                let centre =
                    Vector::new(((far + surface) / 2.0) as f32, ((y0 + y1) / 2.0) as f32, ((z0 + z1) / 2.0) as f32);
                let at = Pose::from_translation(centre);
                if let Ok(Some(c)) = query::contact(pose, shape, &at, &Cuboid::new(half), limit)
                    && c.dist < limit
                {
                    best = Some((c.dist, c.point1, c.point2));
                }
            }
        }
    }
    best
}

/// An axis-aligned box, m.
struct Aabb3 {
    lo: [f64; 3],
    hi: [f64; 3],
}

impl Aabb3 {
    /// The distance between this box and the box [lo, hi].
    fn gap(&self, lo: [f64; 3], hi: [f64; 3]) -> f64 {
        (0..3).map(|k| (self.lo[k] - hi[k]).max(lo[k] - self.hi[k]).max(0.0).powi(2)).sum::<f64>().sqrt()
    }
}

/// An oriented box: centre, unit axes and half extents, m.
struct Obb {
    centre: [f64; 3],
    axes: [[f64; 3]; 3],
    half: [f64; 3],
}

impl Obb {
    fn of(cuboid: &Cuboid, pose: &Pose) -> Obb {
        let v = |v: Vector| [v.x as f64, v.y as f64, v.z as f64];
        Obb {
            centre: v(pose.translation),
            axes: [v(pose.rotation * Vector::X), v(pose.rotation * Vector::Y), v(pose.rotation * Vector::Z)],
            half: v(cuboid.half_extents),
        }
    }

    /// The largest gap between the projections of this box and `column` on the box's
    /// three axes and the world's: a lower bound of their distance (0 where none separates).
    fn separation(&self, column: &Aabb3) -> f64 {
        let m: [f64; 3] = std::array::from_fn(|k| 0.5 * (column.lo[k] + column.hi[k]));
        let f: [f64; 3] = std::array::from_fn(|k| 0.5 * (column.hi[k] - column.lo[k]));
        let d: [f64; 3] = std::array::from_fn(|k| m[k] - self.centre[k]);
        let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let along = |n: &[f64; 3]| {
            let box_reach: f64 = (0..3).map(|k| self.half[k] * dot(n, &self.axes[k]).abs()).sum();
            let column_reach: f64 = (0..3).map(|k| f[k] * n[k].abs()).sum();
            dot(n, &d).abs() - box_reach - column_reach
        };
        let world = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        self.axes.iter().chain(&world).map(along).fold(0.0, f64::max)
    }
}
