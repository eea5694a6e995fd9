//! (a convex link shape at its pose, the arch mesh) ⇒ parry's contact or closest points
//! against the mesh, from only the facets that can be the nearest.
//!
//! The arch is a strip of facets along the laneway, two triangles each (`laneway`).
//! Against a composite shape parry visits every triangle whose box comes within the
//! query's prediction or margin, and the monitor's queries reach far (1e4 m): all 512
//! triangles for a contact. Here each facet's plane bounds the shape's distance to the
//! facet from below, o − h_S(u) (u the facet's unit normal into the rock, o its offset,
//! h_S the shape's support function), sharpened by the gap along the facet's tangent;
//! the facets are visited from the smallest bound up, each with parry's query on its two
//! triangles, until no bound is below the best distance found.
//!
//! The section is the same all along x, so a facet is queried as a strip [`STRIP`] long
//! centred on the shape: parry's GJK in single precision on the mesh's 400 m triangles
//! errs by up to decimetres (a contact 0.16 m off the true distance among the 400 poses
//! of this module's test), on 20 m ones within its own tolerance (√ε relative). A shape that reaches within [`SLACK`] of
//! any facet's plane (crossing or touching the arch, or beyond it), or is longer along x
//! than the strip allows, gets no answer here: the caller asks parry about the mesh.

use rapier3d::math::{Pose, Vector};
use rapier3d::parry::query::{self, ClosestPoints, Contact};
use rapier3d::parry::shape::{Shape, SupportMap, TriMesh, Triangle};

/// Rounding allowance on a facet's bound, m: a bound is lowered by this before it prunes,
/// and a shape this near a facet's plane is left to the whole-mesh query.
pub const SLACK: f32 = 1e-4;

/// Length along x of the strip a facet is queried as, centred on the shape, m.
pub const STRIP: f32 = 20.0;

/// One facet: two triangles in one plane.
#[derive(Clone, Debug)]
struct Facet {
    /// Unit normal into the rock (away from the arch's axis).
    normal: Vector,
    /// normal · q for the facet's points q (the largest over its vertices).
    offset: f32,
    /// Unit tangent across the laneway (normal × x), and the facet's extent along it.
    tangent: Vector,
    span: (f32, f32),
    triangles: [Triangle; 2],
}

/// The arch mesh as facets, in the mesh's frame.
#[derive(Clone, Debug, Default)]
pub struct ArchFacets {
    facets: Vec<Facet>,
    /// The mesh's extent along x: a shape reaching beyond it is left to parry.
    length: (f32, f32),
}

impl ArchFacets {
    /// The facets of an arch mesh whose consecutive triangles pair into planar facets
    /// running along x (as `laneway` builds it), about the axis through `axis` (a point on
    /// it: y, z) along x, each as a strip [`STRIP`] long about x = 0. `None` for a mesh of
    /// another layout.
    pub fn new(mesh: &TriMesh, axis: (f32, f32)) -> Option<ArchFacets> {
        let vertices = mesh.vertices();
        // the strip: every vertex at x = ±STRIP / 2, on the side of x = 0 it lies
        let short = |v: Vector| Vector::new(STRIP / 2.0 * v.x.signum(), v.y, v.z);
        if vertices.iter().any(|v| v.x.abs() < STRIP / 2.0) {
            return None;
        }
        let length = vertices.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| (lo.min(v.x), hi.max(v.x)));
        let corner = |k: u32| short(vertices[k as usize]);
        let triangles: Vec<Triangle> =
            mesh.indices().iter().map(|t| Triangle::new(corner(t[0]), corner(t[1]), corner(t[2]))).collect();
        if triangles.is_empty() || !triangles.len().is_multiple_of(2) {
            return None;
        }
        let mut facets = Vec::with_capacity(triangles.len() / 2);
        for pair in triangles.chunks_exact(2) {
            let [a, b] = [pair[0], pair[1]];
            let mut normal = a.normal()?;
            // a facet along the laneway: the section is the same along x
            if normal.x.abs() > 1e-4 {
                return None;
            }
            let centre = (a.a + a.b + a.c) / 3.0;
            if normal.dot(centre - Vector::new(centre.x, axis.0, axis.1)) < 0.0 {
                normal = -normal;
            }
            // both triangles in the facet's plane
            let corners = [a.a, a.b, a.c, b.a, b.b, b.c];
            let offsets = corners.map(|p| normal.dot(p));
            let offset = offsets.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            let spread = offset - offsets.iter().copied().fold(f32::INFINITY, f32::min);
            if spread > SLACK || b.normal().is_none_or(|n| n.dot(normal).abs() < 1.0 - 1e-4) {
                return None;
            }
            let tangent = normal.cross(Vector::X).normalize();
            let along = corners.map(|p| tangent.dot(p));
            let span = (
                along.iter().copied().fold(f32::INFINITY, f32::min),
                along.iter().copied().fold(f32::NEG_INFINITY, f32::max),
            );
            facets.push(Facet { normal, offset, tangent, span, triangles: [a, b] });
        }
        Some(ArchFacets { facets, length })
    }

    /// The shape's support map and the pose of the strips centred on it along x; `None`
    /// for a shape with no support map or one too long for the strip.
    fn strip_about<'s>(
        &self,
        mesh_pose: &Pose,
        pose: &Pose,
        shape: &'s dyn Shape,
    ) -> Option<(&'s dyn SupportMap, Pose)> {
        let support = shape.as_support_map()?;
        let aabb = shape.compute_aabb(&mesh_pose.inv_mul(pose));
        if aabb.maxs.x - aabb.mins.x > STRIP / 2.0 || aabb.mins.x < self.length.0 || aabb.maxs.x > self.length.1 {
            return None;
        }
        let centre = 0.5 * (aabb.mins.x + aabb.maxs.x);
        Some((support, *mesh_pose * Pose::from_translation(Vector::new(centre, 0.0, 0.0))))
    }

    /// Each facet's lower bound on the distance of `support` at `pose` (world frame = the
    /// mesh's frame moved by `mesh_pose`), in `bounds`; false if the shape comes within
    /// [`SLACK`] of a facet's plane.
    fn bounds(&self, mesh_pose: &Pose, support: &dyn SupportMap, pose: &Pose, bounds: &mut Vec<f32>) -> bool {
        bounds.clear();
        // the shape in the mesh's frame
        let local = mesh_pose.inv_mul(pose);
        for facet in &self.facets {
            let reach = facet.normal.dot(support.support_point(&local, facet.normal));
            let bound = facet.offset - reach - SLACK;
            if bound <= 0.0 {
                return false;
            }
            bounds.push(bound);
        }
        true
    }

    /// Visits the facets from the smallest bound up while `best` (the distance found so
    /// far) exceeds the next bound. Before its triangles are queried, a facet's bound is
    /// sharpened by the gap g_t between the shape and the facet along the facet's tangent:
    /// every pair of points is at least √(g_n² + g_t²) apart, g_n the plane's bound.
    fn visit(
        &self,
        bounds: &mut [f32],
        (support, local): (&dyn SupportMap, &Pose),
        mut query: impl FnMut(&Triangle) -> f32,
    ) {
        let mut best = f32::INFINITY;
        loop {
            let Some((k, &bound)) = bounds.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)) else { return };
            if bound >= best || bound == f32::INFINITY {
                return;
            }
            bounds[k] = f32::INFINITY;
            let facet = &self.facets[k];
            let t = facet.tangent;
            let (low, high) = (t.dot(support.support_point(local, -t)), t.dot(support.support_point(local, t)));
            let gap = (facet.span.0 - high).max(low - facet.span.1) - SLACK;
            if gap > 0.0 && (bound * bound + gap * gap).sqrt() >= best {
                continue;
            }
            for triangle in &facet.triangles {
                best = best.min(query(triangle));
            }
        }
    }

    /// `query::contact(mesh_pose, mesh, pose, shape, prediction)`, from the facets that can
    /// hold the nearest point; `None` if the shape comes near a facet's plane (ask parry).
    pub fn contact(
        &self,
        mesh_pose: &Pose,
        pose: &Pose,
        shape: &dyn Shape,
        prediction: f32,
        bounds: &mut Vec<f32>,
    ) -> Option<Option<Contact>> {
        let (support, strip) = self.strip_about(mesh_pose, pose, shape)?;
        if !self.bounds(mesh_pose, support, pose, bounds) {
            return None;
        }
        let mut best: Option<Contact> = None;
        let local = mesh_pose.inv_mul(pose);
        self.visit(bounds, (support, &local), |triangle| {
            match query::contact(&strip, triangle, pose, shape, prediction) {
                Ok(Some(c)) => {
                    if best.is_none_or(|b| c.dist < b.dist) {
                        best = Some(c);
                    }
                    c.dist
                }
                _ => f32::INFINITY,
            }
        });
        Some(best)
    }

    /// `query::closest_points(mesh_pose, mesh, pose, shape, margin)` for a shape clear of the
    /// arch: the closest points (on the mesh, on the shape) in the world frame; `None` if the
    /// shape comes near a facet's plane (ask parry).
    pub fn closest_points(
        &self,
        mesh_pose: &Pose,
        pose: &Pose,
        shape: &dyn Shape,
        margin: f32,
        bounds: &mut Vec<f32>,
    ) -> Option<ClosestPoints> {
        let (support, strip) = self.strip_about(mesh_pose, pose, shape)?;
        if !self.bounds(mesh_pose, support, pose, bounds) {
            return None;
        }
        let mut best = (f32::INFINITY, ClosestPoints::Disjoint);
        let local = mesh_pose.inv_mul(pose);
        self.visit(bounds, (support, &local), |triangle| {
            match query::closest_points(&strip, triangle, pose, shape, margin) {
                Ok(ClosestPoints::WithinMargin(on_mesh, on_shape)) => {
                    let d = (on_shape - on_mesh).length();
                    if d < best.0 {
                        best = (d, ClosestPoints::WithinMargin(on_mesh, on_shape));
                    }
                    d
                }
                _ => f32::INFINITY,
            }
        });
        Some(best.1)
    }
}

#[cfg(test)]
mod tests {
    use rapier3d::math::Rotation;
    use rapier3d::parry::shape::{Cuboid, Cylinder};

    use super::*;
    use crate::io::random::Xoshiro256PlusPlus;
    use crate::scenario::{LanewaySpec, SectionShape};
    use crate::sim::laneway::{self, Bound};

    /// The arch of a 5.2 m wide laneway, 2.5 m to the wall tops, rising 1.5 m, and its facets.
    fn arch() -> (laneway::Surface, ArchFacets) {
        let spec = LanewaySpec {
            shape: SectionShape::Arched,
            width: 5.2,
            wall_height: 2.5,
            arch_rise: 1.5,
            floor: 0.0,
            ..LanewaySpec::default()
        };
        let surface = laneway::surfaces(&spec).into_iter().find(|s| s.name == "arch").unwrap();
        let Bound::Arch { y, z, .. } = surface.bound else { panic!("an arch") };
        let facets = ArchFacets::new(surface.shape.as_trimesh().unwrap(), (y, z)).unwrap();
        (surface, facets)
    }

    /// The points of a shape (a cuboid's corners; a cylinder's rims, 720 points each, within
    /// 5 µm of them for a 0.5 m radius) in the y–z plane.
    fn outline(shape: &dyn Shape, pose: &Pose) -> Vec<[f64; 2]> {
        let local: Vec<Vector> = if let Some(cuboid) = shape.as_cuboid() {
            let h = cuboid.half_extents;
            (0..8)
                .map(|k| {
                    Vector::new(
                        if k & 1 == 0 { -h.x } else { h.x },
                        if k & 2 == 0 { -h.y } else { h.y },
                        if k & 4 == 0 { -h.z } else { h.z },
                    )
                })
                .collect()
        } else {
            let c = shape.as_cylinder().expect("a cuboid or a cylinder");
            (0..1440)
                .map(|k| {
                    let angle = (k % 720) as f32 / 720.0 * std::f32::consts::TAU;
                    let y = if k < 720 { -c.half_height } else { c.half_height };
                    Vector::new(c.radius * angle.cos(), y, c.radius * angle.sin())
                })
                .collect()
        };
        local.iter().map(|&p| pose * p).map(|p| [p.y as f64, p.z as f64]).collect()
    }

    /// The convex hull of points in the plane, counter-clockwise (Andrew's monotone chain).
    fn hull(mut points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
        points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        let cross =
            |o: [f64; 2], a: [f64; 2], b: [f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
        let mut out: Vec<[f64; 2]> = Vec::new();
        for pass in 0..2 {
            let start = out.len();
            let ordered: Vec<[f64; 2]> =
                if pass == 0 { points.clone() } else { points.iter().rev().copied().collect() };
            for p in ordered {
                while out.len() >= start + 2 && cross(out[out.len() - 2], out[out.len() - 1], p) <= 0.0 {
                    out.pop();
                }
                out.push(p);
            }
            out.pop();
        }
        out
    }

    /// The distance from a point to a segment in the plane.
    fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
        let (d, e) = ([b[0] - a[0], b[1] - a[1]], [p[0] - a[0], p[1] - a[1]]);
        let t = ((e[0] * d[0] + e[1] * d[1]) / (d[0] * d[0] + d[1] * d[1])).clamp(0.0, 1.0);
        ((e[0] - t * d[0]).powi(2) + (e[1] - t * d[1]).powi(2)).sqrt()
    }

    /// The distance in the y–z plane, in double precision, from a shape's outline to the
    /// arch's polyline (the mesh's vertices), for an outline clear of it: the least over
    /// the hull's corners to each facet and each facet's ends to the hull's edges.
    fn reference_distance(surface: &laneway::Surface, outline: Vec<[f64; 2]>) -> f64 {
        let mesh = surface.shape.as_trimesh().unwrap();
        let mut arc: Vec<[f64; 2]> =
            mesh.vertices().iter().filter(|v| v.x < 0.0).map(|v| [v.y as f64, v.z as f64]).collect();
        arc.sort_by(|a, b| a[0].total_cmp(&b[0]));
        let hull = hull(outline);
        let mut best = f64::INFINITY;
        for facet in arc.windows(2) {
            for (k, &corner) in hull.iter().enumerate() {
                let next = hull[(k + 1) % hull.len()];
                best = best.min(to_segment(corner, facet[0], facet[1]));
                best = best.min(to_segment(facet[0], corner, next)).min(to_segment(facet[1], corner, next));
            }
        }
        best
    }

    /// How far an outline reaches beyond the line of the arch's facets it reaches furthest
    /// (negative: inside all of them).
    fn reach_beyond_facet_lines(surface: &laneway::Surface, outline: &[[f64; 2]]) -> f64 {
        let Bound::Arch { y, z, .. } = surface.bound else { panic!("an arch") };
        let mesh = surface.shape.as_trimesh().unwrap();
        let mut arc: Vec<[f64; 2]> =
            mesh.vertices().iter().filter(|v| v.x < 0.0).map(|v| [v.y as f64, v.z as f64]).collect();
        arc.sort_by(|a, b| a[0].total_cmp(&b[0]));
        let mut reach = f64::NEG_INFINITY;
        for facet in arc.windows(2) {
            let (a, b) = (facet[0], facet[1]);
            let length = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            let mut n = [(b[1] - a[1]) / length, -(b[0] - a[0]) / length];
            if n[0] * (a[0] - y as f64) + n[1] * (a[1] - z as f64) < 0.0 {
                n = [-n[0], -n[1]];
            }
            let offset = n[0] * a[0] + n[1] * a[1];
            for p in outline {
                reach = reach.max(n[0] * p[0] + n[1] * p[1] - offset);
            }
        }
        reach
    }

    #[test]
    fn near_the_arch_the_facets_nearest_first_give_the_distance_to_the_whole_arch() {
        let (surface, facets) = arch();
        let shapes: [Box<dyn Shape>; 2] =
            [Box::new(Cylinder::new(0.5, 0.5)), Box::new(Cuboid::new(Vector::new(0.2, 0.9, 0.35)))];
        let mut rng = Xoshiro256PlusPlus::for_chunk(5, 0, 0);
        let mut bounds = Vec::new();
        let (mut answered, mut declined) = (0, 0);
        for call in 0..400 {
            let mut u = || rng.next_f64() as f32;
            let shape = &*shapes[call % 2];
            // centres across the upper section, up to the arch and beyond it
            let at = Vector::new(8.0 * u() - 4.0, 4.6 * u() - 2.3, 1.5 + 3.0 * u());
            let turn = Rotation::from_scaled_axis(Vector::new(u() - 0.5, u() - 0.5, u() - 0.5) * 3.0);
            let pose = Pose::from_parts(at, turn);
            match facets.contact(&surface.pose, &pose, shape, 1.0e4, &mut bounds) {
                Some(found) => {
                    answered += 1;
                    let reference = reference_distance(&surface, outline(shape, &pose));
                    // parry's GJK in single precision stops within √ε of the distance, relative
                    // (3.5e-4; its closest points land within about 1e-3), and the cylinder's
                    // outline is within 5 µm of it
                    let tolerance = 4e-4 * reference + 5e-5;
                    let contact = found.expect("within the prediction");
                    assert!(
                        (contact.dist as f64 - reference).abs() < tolerance,
                        "call {call}: contact {} against {reference}",
                        contact.dist
                    );
                    let near = facets.closest_points(&surface.pose, &pose, shape, 1.0e4, &mut bounds);
                    let Some(ClosestPoints::WithinMargin(on_mesh, on_shape)) = near else {
                        panic!("call {call}: {near:?}")
                    };
                    let d = (on_shape - on_mesh).length() as f64;
                    assert!(
                        (d - reference).abs() < 1e-3 * reference + 5e-5,
                        "call {call}: closest points {d} apart against {reference}"
                    );
                    // the points lie on the arch and on the shape
                    assert!(
                        shape.distance_to_point(&pose, on_shape, true) < 1e-4,
                        "call {call}: {on_shape:?} off the shape"
                    );
                }
                None => {
                    declined += 1;
                    assert!(facets.closest_points(&surface.pose, &pose, shape, 1.0e4, &mut bounds).is_none());
                }
            }
            // declined exactly where the shape reaches within the slack of a facet's line
            // (through the arch or a wall below it, or at the arch)
            let reach = reach_beyond_facet_lines(&surface, &outline(shape, &pose));
            if (reach + SLACK as f64).abs() > 1e-4 {
                let answered_here = facets.contact(&surface.pose, &pose, shape, 1.0e4, &mut bounds).is_some();
                assert_eq!(answered_here, reach < -(SLACK as f64), "call {call}: reach {reach}");
            }
        }
        assert!(answered > 150 && declined > 30, "both cases drawn: {answered} answered, {declined} declined");
    }

    #[test]
    fn a_mesh_that_is_not_a_strip_of_planar_facets_has_no_facets() {
        let vertices = vec![Vector::ZERO, Vector::X, Vector::Y, Vector::Z];
        let odd = TriMesh::new(vertices.clone(), vec![[0, 1, 2]]).unwrap();
        assert!(ArchFacets::new(&odd, (0.0, 0.0)).is_none(), "one triangle");
        let bent = TriMesh::new(vertices, vec![[0, 1, 2], [0, 1, 3]]).unwrap();
        assert!(ArchFacets::new(&bent, (0.0, 0.0)).is_none(), "two triangles at right angles");
        // a planar pair leaning along x: the section would change along the laneway
        let leaning = vec![
            Vector::new(-20.0, 0.0, 1.0),
            Vector::new(20.0, 0.0, 3.0),
            Vector::new(-20.0, 1.0, 1.0),
            Vector::new(20.0, 1.0, 3.0),
        ];
        let leaning = TriMesh::new(leaning, vec![[0, 2, 1], [1, 2, 3]]).unwrap();
        assert!(ArchFacets::new(&leaning, (0.5, 0.0)).is_none(), "a facet leaning along x");
    }
}
