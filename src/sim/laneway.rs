//! `LanewaySpec` ⇒ the rock around the machine as parry3d shapes.
//!
//! Each surface bounds rock on one side: the floor, the two side walls, and the roof of a
//! rectangular section or the circular arch of an arched one. The rock face ahead of the
//! machine is not a surface: it is the rock the drums cut (`rock`). Straight surfaces are half-spaces (the cheapest exact
//! shape); an arch is a triangle mesh of its surface along the laneway. The section is
//! constant along x (the rail).

use rapier3d::math::{Pose, Vector};
use rapier3d::parry::shape::{HalfSpace, SharedShape, TriMesh};

use crate::scenario::{LanewaySpec, SectionShape};

/// Half-length of the arch mesh along the laneway, m (it spans x in ±this).
pub const ARCH_LENGTH: f32 = 200.0;

/// Facets of the arch mesh across the section.
pub const ARCH_FACETS: usize = 256;

/// How a surface bounds the rock, for cheap distance bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// Rock is where `normal · p ≥ offset` (`normal` a unit vector into the rock).
    Plane { normal: Vector, offset: f32 },
    /// Rock is outside the circle of `radius` about (`y`, `z`) in the y–z plane, above `z_min`.
    Arch { y: f32, z: f32, radius: f32, z_min: f32 },
}

impl Bound {
    /// How far the point `p` is from the rock (negative inside it), exactly for planes,
    /// a lower bound for the arch.
    pub fn clearance(&self, p: Vector) -> f32 {
        match *self {
            Bound::Plane { normal, offset } => offset - normal.dot(p),
            Bound::Arch { y, z, radius, .. } => radius - ((p.y - y).powi(2) + (p.z - z).powi(2)).sqrt(),
        }
    }

    /// A lower bound on the distance from the point `p`, inside the laneway, to the surface:
    /// the clearance, and for an arch also the height to its foot (no point of the arch is
    /// below the wall tops).
    pub fn distance_bound(&self, p: Vector) -> f32 {
        match *self {
            Bound::Arch { z_min, .. } => self.clearance(p).max(z_min - p.z),
            _ => self.clearance(p),
        }
    }

    /// Whether the point `p` is in the rock.
    pub fn contains(&self, p: Vector) -> bool {
        match *self {
            Bound::Arch { z_min, .. } if p.z < z_min => false,
            _ => self.clearance(p) < 0.0,
        }
    }
}

/// One rock surface.
#[derive(Clone)]
pub struct Surface {
    /// `floor`, `left_wall`, `right_wall`, `roof` or `arch`.
    pub name: &'static str,
    /// The shape's pose in the root frame.
    pub pose: Pose,
    pub shape: SharedShape,
    pub bound: Bound,
}

/// The laneway's surfaces.
pub fn surfaces(spec: &LanewaySpec) -> Vec<Surface> {
    let (w, c, floor) = (spec.width as f32, spec.center_y as f32, spec.floor as f32);
    let wall_top = floor + spec.wall_height as f32;
    // a half-space whose rock lies along `into_rock` from the point `at`
    let plane = |name: &'static str, into_rock: Vector, at: Vector| Surface {
        name,
        pose: Pose::from_translation(at),
        shape: SharedShape::new(HalfSpace::new(-into_rock)),
        bound: Bound::Plane { normal: into_rock, offset: into_rock.dot(at) },
    };
    let mut out = vec![
        plane("floor", Vector::new(0.0, 0.0, -1.0), Vector::new(0.0, c, floor)),
        plane("left_wall", Vector::new(0.0, 1.0, 0.0), Vector::new(0.0, c + w / 2.0, floor)),
        plane("right_wall", Vector::new(0.0, -1.0, 0.0), Vector::new(0.0, c - w / 2.0, floor)),
    ];
    match spec.shape {
        SectionShape::Rectangular => out.push(plane("roof", Vector::new(0.0, 0.0, 1.0), Vector::new(0.0, c, wall_top))),
        SectionShape::Arched => out.push(arch(c, w, wall_top, spec.arch_rise as f32)),
    }
    out
}

/// The circular arch through both wall tops rising `rise` at the centre, as a mesh.
fn arch(c: f32, w: f32, wall_top: f32, rise: f32) -> Surface {
    let half = w / 2.0;
    let radius = (half * half + rise * rise) / (2.0 * rise);
    let z_center = wall_top + rise - radius;
    let opening = (half / radius).asin();
    let mut vertices = Vec::with_capacity(2 * (ARCH_FACETS + 1));
    for k in 0..=ARCH_FACETS {
        let angle = -opening + 2.0 * opening * k as f32 / ARCH_FACETS as f32;
        let (y, z) = (c + radius * angle.sin(), z_center + radius * angle.cos());
        vertices.push(Vector::new(-ARCH_LENGTH, y, z));
        vertices.push(Vector::new(ARCH_LENGTH, y, z));
    }
    let mut indices = Vec::with_capacity(2 * ARCH_FACETS);
    for k in 0..ARCH_FACETS as u32 {
        let (a, b, c2, d) = (2 * k, 2 * k + 1, 2 * k + 2, 2 * k + 3);
        indices.push([a, c2, b]);
        indices.push([b, c2, d]);
    }
    let mesh = TriMesh::new(vertices, indices).expect("an arch mesh has triangles");
    Surface {
        name: "arch",
        pose: Pose::IDENTITY,
        shape: SharedShape::new(mesh),
        bound: Bound::Arch { y: c, z: z_center, radius, z_min: wall_top },
    }
}

/// The first collision shape of a link that starts in the rock of a laneway surface:
/// (link, surface, depth in m), judged by each shape's centre at the link poses `poses`
/// (`Robot::links` order). The machine body stands on the floor, which does not count.
/// The rock ahead of the face is not a surface: a shape in it at the start is a
/// collision the monitor reports (a drum there is cutting).
pub fn start_intrusion(
    surfaces: &[Surface],
    robot: &crate::robot::Robot,
    poses: &[crate::robot::Pose],
) -> Option<(String, &'static str, f64)> {
    for (l, link) in robot.links.iter().enumerate().filter(|(_, l)| l.parent_joint.is_some()) {
        for shape in &link.collisions {
            let c = poses[l].transform_point(&rapier3d::na::Point3::from(shape.origin.translation.vector));
            let centre = Vector::new(c.x as f32, c.y as f32, c.z as f32);
            for surface in surfaces {
                let exempt = surface.name == "floor" && link.arm.is_none();
                if !exempt && surface.bound.contains(centre) {
                    return Some((link.name.clone(), surface.name, -surface.bound.clearance(centre) as f64));
                }
            }
        }
    }
    None
}

/// The arch of an arched laneway `width` wide with its floor at 0, its wall tops at
/// `wall_height` and its crown `rise` above them (for tests).
#[cfg(test)]
pub(crate) fn arch_of(width: f64, wall_height: f64, rise: f64) -> Surface {
    let spec = LanewaySpec {
        shape: SectionShape::Arched,
        width,
        wall_height,
        arch_rise: rise,
        floor: 0.0,
        ..LanewaySpec::default()
    };
    surfaces(&spec).into_iter().find(|s| s.name == "arch").expect("an arched section has an arch")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rectangular_laneway_has_four_planes_and_the_face_is_no_surface() {
        let spec = LanewaySpec { face: Some(6.0), ..LanewaySpec::default() };
        let names: Vec<&str> = surfaces(&spec).iter().map(|s| s.name).collect();
        assert_eq!(names, ["floor", "left_wall", "right_wall", "roof"]);
        let inside = Vector::new(0.0, 0.0, 0.0);
        for s in surfaces(&spec) {
            assert!(!s.bound.contains(inside), "{} claims the machine's origin", s.name);
        }
        let right = surfaces(&spec).into_iter().find(|s| s.name == "right_wall").unwrap();
        assert_eq!(right.bound.clearance(Vector::new(3.0, -7.5, 1.0)), 0.5);
        assert!(right.bound.contains(Vector::new(0.0, -8.5, 0.0)));
    }

    #[test]
    fn an_arch_passes_through_both_wall_tops_and_rises_in_the_middle() {
        let arch = arch_of(6.0, 3.0, 1.5);
        for p in [Vector::new(0.0, 3.0, 3.0), Vector::new(0.0, -3.0, 3.0), Vector::new(5.0, 0.0, 4.5)] {
            assert!(arch.bound.clearance(p).abs() < 1e-5, "{p:?} is {} from the arch", arch.bound.clearance(p));
        }
        assert!(arch.bound.contains(Vector::new(0.0, 0.0, 4.6)));
        assert!(!arch.bound.contains(Vector::new(0.0, 2.9, 3.1)));
    }

    #[test]
    fn the_distance_bound_of_an_arch_is_below_the_distance_to_its_mesh_and_near_it_low_down() {
        let arch = arch_of(5.2, 2.5, 1.5);
        // the circle passes through the mesh's vertices: its facets lie inside it by up to
        // the sagitta of one facet's angle
        let Bound::Arch { radius, .. } = arch.bound else { panic!("an arch") };
        let facet_angle = 2.0 * (2.6 / radius).asin() / ARCH_FACETS as f32;
        let sagitta = radius * (1.0 - (facet_angle / 2.0).cos());
        let mut rng = crate::io::random::Xoshiro256PlusPlus::for_chunk(11, 0, 0);
        let mut u = || rng.next_f64() as f32;
        for k in 0..2000 {
            // points across the section, from the floor to the arch's crown
            let p = Vector::new(10.0 * u() - 5.0, 5.0 * u() - 2.5, 4.0 * u());
            if arch.bound.contains(p) {
                continue;
            }
            let distance = arch.shape.distance_to_point(&arch.pose, p, false);
            let bound = arch.bound.distance_bound(p);
            assert!(bound <= distance + sagitta + 1e-6, "point {k} at {p:?}: bound {bound} beyond {distance}");
            // low down beside a wall the height is the better bound: the circle's clearance
            // there is at most 3.0 − 2.0 (radius 3.0, centre 1.0 m up)
            if p.z < 1.0 && p.y.abs() > 2.0 {
                assert!(bound > arch.bound.clearance(p) + 0.4, "point {k} at {p:?}");
            }
        }
    }
}
