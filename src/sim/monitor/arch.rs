//! (a convex link shape at its pose, the arch mesh) ⇒ parry's contact or closest points
//! against the mesh, from only the facets that can be the nearest.
//!
//! The arch is a strip of facets along the laneway, two triangles each (`laneway`).
//! Against a composite shape parry visits every triangle whose box comes within the
//! query's prediction or margin, and the monitor's queries reach far (1e4 m): all 512
//! triangles for a contact. Here each facet's plane bounds the shape's distance to the
//! facet from below, o − h_S(u) (u the facet's unit normal into the rock, o its offset,
//! h_S the shape's support function). The section is the same along x, so the answer
//! is planar: a facet whose support point has its foot on the facet is that far from the
//! shape, and one whose foot falls beyond an end is nearest the shape at that end's edge,
//! whose distance a planar GJK on the support map finds ([`ArchFacets::nearest`]; boxes
//! and drums in closed form). The least of these is the distance, to within
//! [`CERTAINTY`], once no facet's bound is below it. Where the bounds cannot certify it,
//! they are sharpened by the gap along each facet's tangent and the facets are visited
//! from the smallest bound up, each with parry's query on its two triangles, until no
//! bound is below the best distance found.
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
    /// The facet's edges along x at its two ends (`span.0`, `span.1`), as (y, z).
    ends: [[f32; 2]; 2],
    triangles: [Triangle; 2],
}

/// Room for one query's facet bounds and support points, kept between queries.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    bounds: Vec<f32>,
    points: Vec<Vector>,
}

/// How near the distance of [`ArchFacets::nearest`] is to the exact one, m: the bounds that
/// certify it may fall short of it by this.
pub const CERTAINTY: f32 = 1e-5;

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
            let (low, high) = (0..6).fold((0, 0), |(lo, hi), k| {
                (if along[k] < along[lo] { k } else { lo }, if along[k] > along[hi] { k } else { hi })
            });
            let span = (along[low], along[high]);
            let ends = [[corners[low].y, corners[low].z], [corners[high].y, corners[high].z]];
            facets.push(Facet { normal, offset, tangent, span, ends, triangles: [a, b] });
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

    /// Each facet's lower bound on the distance of the shape and the support point along
    /// its normal, in `scratch`; false if the shape comes within [`SLACK`] of a facet's
    /// plane.
    fn bounds(&self, posed: &Posed, scratch: &mut Scratch) -> bool {
        scratch.bounds.clear();
        scratch.points.clear();
        for facet in &self.facets {
            let point = posed.support(facet.normal);
            let bound = facet.offset - facet.normal.dot(point) - SLACK;
            if bound <= 0.0 {
                return false;
            }
            scratch.bounds.push(bound);
            scratch.points.push(point);
        }
        !self.facets.is_empty()
    }

    /// The nearest points of the shape and the arch in the y–z plane (the section is the
    /// same along x), from the support points of [`Self::bounds`]: (distance, on the mesh,
    /// on the shape) in the mesh's frame, within [`CERTAINTY`] of the exact distance; `None`
    /// where the bounds cannot certify it.
    ///
    /// Every facet lies in its plane, so a facet's plane distance bounds its distance from
    /// below, and where the support point's foot on the plane lies on the facet the two are
    /// equal. A facet whose foot falls beyond one of its ends is nearest the shape at that
    /// end, unless the shape has a side parallel to the facet: its distance there is found
    /// by [`point_distance`], and the direction found bounds the whole facet's distance
    /// from below, side or not. The least of the distances is the answer when no facet's
    /// bound is below it.
    fn nearest(&self, posed: &Posed, scratch: &Scratch) -> Option<(f32, Vector, Vector)> {
        let mut best = (f32::INFINITY, Vector::ZERO, Vector::ZERO);
        let mut beyond = false;
        for (facet, &point) in self.facets.iter().zip(&scratch.points) {
            let across = facet.tangent.dot(point);
            if across < facet.span.0 || across > facet.span.1 {
                beyond = true;
                continue;
            }
            let distance = facet.offset - facet.normal.dot(point);
            if distance < best.0 {
                best = (distance, point + facet.normal * distance, point);
            }
        }
        if !beyond {
            return Some(best);
        }
        let mut least_bound = f32::INFINITY;
        for ((facet, &point), &bound) in self.facets.iter().zip(&scratch.points).zip(&scratch.bounds) {
            let across = facet.tangent.dot(point);
            if (facet.span.0..=facet.span.1).contains(&across) || bound + SLACK >= best.0 {
                continue;
            }
            let end = facet.ends[usize::from(across > facet.span.1)];
            let (distance, on_shape, u, reach) = point_distance(posed, end, point)?;
            if distance < best.0 {
                best = (distance, Vector::new(on_shape.x, end[0], end[1]), on_shape);
            }
            let facet_bound = (u[0] * facet.ends[0][0] + u[1] * facet.ends[0][1])
                .min(u[0] * facet.ends[1][0] + u[1] * facet.ends[1][1])
                - reach;
            least_bound = least_bound.min(facet_bound);
        }
        (least_bound >= best.0 - CERTAINTY).then_some(best)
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
        scratch: &mut Scratch,
    ) -> Option<Option<Contact>> {
        let (support, strip) = self.strip_about(mesh_pose, pose, shape)?;
        let local = mesh_pose.inv_mul(pose);
        let posed = Posed::new(shape, support, local);
        if !self.bounds(&posed, scratch) {
            return None;
        }
        if let Some((distance, on_mesh, on_shape)) = self.nearest(&posed, scratch) {
            let normal = mesh_pose.rotation * (on_mesh - on_shape).normalize_or_zero();
            let contact = Contact::new(*mesh_pose * on_mesh, *mesh_pose * on_shape, -normal, normal, distance);
            return Some((distance <= prediction).then_some(contact));
        }
        let mut best: Option<Contact> = None;
        self.visit(&mut scratch.bounds, (support, &local), |triangle| {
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
        scratch: &mut Scratch,
    ) -> Option<ClosestPoints> {
        let (support, strip) = self.strip_about(mesh_pose, pose, shape)?;
        let local = mesh_pose.inv_mul(pose);
        let posed = Posed::new(shape, support, local);
        if !self.bounds(&posed, scratch) {
            return None;
        }
        if let Some((distance, on_mesh, on_shape)) = self.nearest(&posed, scratch) {
            return Some(if distance <= margin {
                ClosestPoints::WithinMargin(*mesh_pose * on_mesh, *mesh_pose * on_shape)
            } else {
                ClosestPoints::Disjoint
            });
        }
        let mut best = (f32::INFINITY, ClosestPoints::Disjoint);
        self.visit(&mut scratch.bounds, (support, &local), |triangle| {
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

/// A shape's support map at its pose in the mesh's frame, in closed form for the link
/// shapes (boxes and drums) and through parry for any other.
enum Posed<'s> {
    /// Centre, and the half extents along the box's axes as vectors.
    Cuboid {
        centre: Vector,
        half: [Vector; 3],
    },
    /// Centre, unit axis, half height and radius.
    Cylinder {
        centre: Vector,
        axis: Vector,
        half_height: f32,
        radius: f32,
    },
    Other(&'s dyn SupportMap, Pose),
}

impl<'s> Posed<'s> {
    fn new(shape: &'s dyn Shape, support: &'s dyn SupportMap, local: Pose) -> Posed<'s> {
        let (centre, rotation) = (local.translation, local.rotation);
        if let Some(cuboid) = shape.as_cuboid() {
            let h = cuboid.half_extents;
            Posed::Cuboid {
                centre,
                half: [rotation * Vector::X * h.x, rotation * Vector::Y * h.y, rotation * Vector::Z * h.z],
            }
        } else if let Some(cylinder) = shape.as_cylinder() {
            let axis = rotation * Vector::Y;
            Posed::Cylinder { centre, axis, half_height: cylinder.half_height, radius: cylinder.radius }
        } else {
            Posed::Other(support, local)
        }
    }

    /// The shape's point furthest along the unit vector `n`.
    fn support(&self, n: Vector) -> Vector {
        match self {
            Posed::Cuboid { centre, half } => half.iter().fold(*centre, |p, &h| p + h * 1.0f32.copysign(n.dot(h))),
            Posed::Cylinder { centre, axis, half_height, radius } => {
                let along = n.dot(*axis);
                let side = (n - *axis * along).normalize_or_zero();
                *centre + *axis * half_height.copysign(along) + side * *radius
            }
            Posed::Other(support, local) => support.support_point(local, n),
        }
    }
}

/// The distance in the y–z plane from the shape (its support map posed) to the edge
/// along x through `end` (y, z), by a planar GJK from the shape's point `start`:
/// (distance, the shape's nearest point, the unit direction u from it to the edge in the
/// y–z plane, the shape's reach h(u) along u). u·end − h(u) bounds the distance from below
/// and is within [`CERTAINTY`] / 2 of it; `None` if that is not reached.
fn point_distance(posed: &Posed, end: [f32; 2], start: Vector) -> Option<(f32, Vector, [f32; 2], f32)> {
    let to_edge = |p: Vector| [end[0] - p.y, end[1] - p.z];
    let squared = |d: [f32; 2]| d[0] * d[0] + d[1] * d[1];
    // the simplex, one or two points of the shape, and its point nearest the edge
    let (mut simplex, mut nearest) = ([start, start], start);
    for _ in 0..32 {
        let d = to_edge(nearest);
        let length = squared(d).sqrt();
        if length <= 0.0 {
            return None;
        }
        let u = [d[0] / length, d[1] / length];
        let point = posed.support(Vector::new(0.0, u[0], u[1]));
        let reach = u[0] * point.y + u[1] * point.z;
        if length - (u[0] * end[0] + u[1] * end[1] - reach) <= CERTAINTY / 2.0 {
            return Some((length, nearest, u, reach));
        }
        // the new point with whichever of the simplex's points gives the nearer segment
        let on = simplex.map(|a| nearest_on_segment(end, point, a));
        let k = usize::from(squared(to_edge(on[1])) < squared(to_edge(on[0])));
        (simplex, nearest) = ([point, simplex[k]], on[k]);
    }
    None
}

/// The point of the segment from `a` to `b` nearest, in the y–z plane, to `w` (y, z).
fn nearest_on_segment(w: [f32; 2], a: Vector, b: Vector) -> Vector {
    let (ab, aw) = ([b.y - a.y, b.z - a.z], [w[0] - a.y, w[1] - a.z]);
    let length = ab[0] * ab[0] + ab[1] * ab[1];
    if length <= 0.0 {
        return a;
    }
    a + (b - a) * ((aw[0] * ab[0] + aw[1] * ab[1]) / length).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use rapier3d::math::Rotation;
    use rapier3d::parry::shape::{Cuboid, Cylinder};

    use super::*;
    use crate::io::random::Xoshiro256PlusPlus;
    use crate::sim::laneway::{self, Bound};

    /// The arch of a 5.2 m wide laneway, 2.5 m to the wall tops, rising 1.5 m, and its facets.
    fn arch() -> (laneway::Surface, ArchFacets) {
        let surface = laneway::arch_of(5.2, 2.5, 1.5);
        let Bound::Arch { y, z, .. } = surface.bound else { panic!("an arch") };
        let facets = ArchFacets::new(surface.shape.as_trimesh().unwrap(), (y, z)).unwrap();
        (surface, facets)
    }

    /// A drum and a boom's box, as the links have them.
    fn link_shapes() -> [Box<dyn Shape>; 2] {
        [Box::new(Cylinder::new(0.5, 0.5)), Box::new(Cuboid::new(Vector::new(0.2, 0.9, 0.35)))]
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

    /// The arch's polyline in the y–z plane (the mesh's vertices at one end), across the section.
    fn arc(surface: &laneway::Surface) -> Vec<[f64; 2]> {
        let mesh = surface.shape.as_trimesh().unwrap();
        let mut arc: Vec<[f64; 2]> =
            mesh.vertices().iter().filter(|v| v.x < 0.0).map(|v| [v.y as f64, v.z as f64]).collect();
        arc.sort_by(|a, b| a[0].total_cmp(&b[0]));
        arc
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
        let hull = hull(outline);
        let mut best = f64::INFINITY;
        for facet in arc(surface).windows(2) {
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
        let mut reach = f64::NEG_INFINITY;
        for facet in arc(surface).windows(2) {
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
        let shapes = link_shapes();
        let mut rng = Xoshiro256PlusPlus::for_chunk(5, 0, 0);
        let mut bounds = Scratch::default();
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
    fn the_planar_answer_is_the_exact_distance_also_where_the_arch_is_nearest_at_a_wall_top() {
        let (surface, facets) = arch();
        let shapes = link_shapes();
        let mut rng = Xoshiro256PlusPlus::for_chunk(7, 0, 0);
        let mut scratch = Scratch::default();
        let (mut answered, mut at_an_end, mut left) = (0, 0, 0);
        for call in 0..600 {
            let mut u = || rng.next_f64() as f32;
            let shape = &*shapes[call % 2];
            // centres from the floor to the crown: many nearest the arch at a wall top
            let at = Vector::new(8.0 * u() - 4.0, 4.0 * u() - 2.0, 3.5 * u());
            let turn = Rotation::from_scaled_axis(Vector::new(u() - 0.5, u() - 0.5, u() - 0.5) * 3.0);
            let pose = Pose::from_parts(at, turn);
            let local = surface.pose.inv_mul(&pose);
            let posed = Posed::new(shape, shape.as_support_map().unwrap(), local);
            if !facets.bounds(&posed, &mut scratch) {
                continue;
            }
            let Some((distance, on_mesh, on_shape)) = facets.nearest(&posed, &scratch) else {
                left += 1;
                continue;
            };
            answered += 1;
            // the exact planar distance in double precision; the cylinder's outline is within
            // 5 µm of it, and the points are single precision
            let reference = reference_distance(&surface, outline(shape, &pose));
            assert!(
                (distance as f64 - reference).abs() < CERTAINTY as f64 + 1e-5,
                "call {call}: {distance} against {reference}"
            );
            let off_arch = arc(&surface)
                .windows(2)
                .map(|f| to_segment([on_mesh.y as f64, on_mesh.z as f64], f[0], f[1]))
                .fold(f64::INFINITY, f64::min);
            assert!(off_arch < 5e-6, "call {call}: {on_mesh:?} is {off_arch} off the arch");
            assert!(shape.distance_to_point(&pose, surface.pose * on_shape, true) < 1e-5, "call {call}: {on_shape:?}");
            assert!(((on_mesh - on_shape).length() - distance).abs() < 1e-5, "call {call}");
            // nearest at the arch's first or last edge, a wall top
            let wall_top = [0, 255].iter().any(|&k| {
                let f = &facets.facets[k];
                let end = |e: [f32; 2]| (e[0] - on_mesh.y).abs() + (e[1] - on_mesh.z).abs() < 1e-5;
                end(f.ends[0]) || end(f.ends[1])
            });
            at_an_end += usize::from(wall_top);
        }
        assert!(answered > 300 && at_an_end > 50, "{answered} answered, {at_an_end} at a wall top");
        assert!(left * 50 < answered, "the bounds certify nearly every answer: {left} of {}", answered + left);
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
