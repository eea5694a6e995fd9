//! (link poses, t) ⇒ events: arm–arm and arm–wall clearance, checked with parry3d.
//!
//! Both arms are one rapier multibody and rapier's narrow phase is no clearance sensor,
//! so the monitor makes explicit parry queries over a pair list: every left-arm link
//! against every right-arm link; every arm link against the platform (the links on
//! neither arm: rail and carriage) and against the links of its own arm, except pairs
//! joined by a joint, which touch by design; and every arm link against every laneway
//! surface (the carriage too, except against the floor it stands on). It runs at every physics
//! step. Each pair is culled by a bounding-sphere bound and queried exactly only when
//! that bound could be within the clearance or below the smallest distance seen so far,
//! so the reported minima are exact. A pair whose shapes move further in one step than
//! the smaller shape's size is also swept with a shape cast over the step, so that a
//! pass through another link between two checks is still found; the contact's time and
//! points then come from the cast, and set the minimum.
//!
//! With a rock (a face ahead of the machine), every shape but a drum is also checked
//! against the rock the drums have left (`rock`, the height field's columns), and that
//! distance joins the arm–wall figure. Only a cutting drum (the tip's collision shape
//! `Robot::drums` names) may touch rock: in the rock ahead of the face it is cutting (the
//! rock stage says how deep), and against a laneway surface it cuts the wall (overbreak,
//! which the forming quality reports), not a collision. So with a rock the arm–wall
//! figure is the arms' and not the drums': a drum's distance to a laneway surface or to
//! the rock sets neither the arm–wall minimum nor a step's closest arm–wall pair, nor
//! opens a proximity episode; it is measured only to find its cutting episodes. Any other
//! shape touching rock, the platform or the other arm, the tube behind the drum included,
//! is a collision, and its distance to the walls and the rock is the arm–wall figure.
//! Without a rock the laneway is a boundary: a drum is measured against it like any other
//! shape, and touching it collides.

mod arch;
mod rock;

use rapier3d::math::{Pose, Vector};
use rapier3d::parry::query::{self, ShapeCastOptions};
use rapier3d::parry::shape::{Ball, Capsule, Cuboid, Cylinder, SharedShape};

use crate::robot::{Arm, Geometry, Robot};
use crate::sim::laneway::{self, Surface};
use crate::sim::model::Model;
use crate::sim::rock::Face;

/// What an episode of nearness was.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum EventKind {
    /// Closer than the clearance, not touching.
    Proximity,
    /// Touching or interpenetrating.
    Collision,
    /// A cutting drum in the rock (ahead of the face, or a laneway wall it cuts).
    Cutting,
}

impl EventKind {
    pub fn name(self) -> &'static str {
        match self {
            EventKind::Proximity => "proximity",
            EventKind::Collision => "collision",
            EventKind::Cutting => "cutting",
        }
    }
}

/// Which kind of pair an event concerns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Between {
    /// A left-arm link and a right-arm link.
    ArmArm,
    /// An arm (or carriage) link and a laneway surface.
    ArmWall,
    /// An arm link and the platform (rail, carriage), or a link of its own arm it is not
    /// jointed to; checked at the arm–arm clearance.
    ArmPlatform,
}

impl Between {
    /// Every kind, in the order of the monitor's per-kind arrays.
    pub const ALL: [Between; 3] = [Between::ArmArm, Between::ArmWall, Between::ArmPlatform];

    pub fn name(self) -> &'static str {
        match self {
            Between::ArmArm => "arm_arm",
            Between::ArmWall => "arm_wall",
            Between::ArmPlatform => "arm_platform",
        }
    }
}

/// One episode: a pair continuously in one state, from `start` to `end`.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    pub kind: EventKind,
    pub between: Between,
    /// First and last check in the state, s.
    pub start: f64,
    pub end: f64,
    /// The (left-arm, or arm) link.
    pub link: String,
    /// The other link, or the surface.
    pub other: String,
    /// The smallest signed distance in the episode, m (negative: penetration depth).
    pub distance: f64,
    /// When it was smallest, s.
    pub at: f64,
    /// Closest points then, root frame, m.
    pub point: [f64; 3],
    pub other_point: [f64; 3],
}

/// The closest a pair came.
#[derive(Clone, Debug, PartialEq)]
pub struct Closest {
    pub distance: f64,
    pub t: f64,
    pub link: String,
    pub other: String,
    pub point: [f64; 3],
    pub other_point: [f64; 3],
}

/// A [`Closest`] by its pair's index, as the monitor keeps it during a run.
#[derive(Clone, Copy, Debug)]
struct Nearest {
    pair: usize,
    distance: f64,
    t: f64,
    point: [f64; 3],
    other_point: [f64; 3],
}

/// The smallest distances at one control step.
#[derive(Clone, Debug, PartialEq)]
pub struct ClearanceSample {
    pub t: f64,
    pub arm_arm: f64,
    /// `None` without a laneway.
    pub arm_wall: Option<f64>,
    pub arm_platform: f64,
    /// Per kind of pair (`Between::ALL` order), the closest pair then, when its distance
    /// was computed exactly (not only bounded).
    pub closest: [Option<StepClosest>; 3],
}

/// The closest pair of one kind at one control step.
#[derive(Clone, Debug, PartialEq)]
pub struct StepClosest {
    /// The (left-arm, or arm) link's index in `Robot::links`.
    pub link: usize,
    /// The other link, or the surface.
    pub other: Other,
    pub distance: f64,
    /// The closest points, root frame, m.
    pub point: [f64; 3],
    pub other_point: [f64; 3],
}

/// The other side of a pair, named without allocating (a control step's record).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Other {
    /// A link: its index in `Robot::links`.
    Link(usize),
    /// A laneway surface (`floor`, `left_wall`, `right_wall`, `roof`, `arch`) or `rock`.
    Surface(&'static str),
}

/// Everything the monitor found in a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MonitorReport {
    /// Episodes, by start time.
    pub events: Vec<Event>,
    pub min_arm_arm: Option<Closest>,
    pub min_arm_wall: Option<Closest>,
    pub min_arm_platform: Option<Closest>,
    /// The smallest distances at each control step.
    pub series: Vec<ClearanceSample>,
    /// Physics steps checked.
    pub checks: usize,
    /// Exact parry queries made (after culling).
    pub queries: usize,
    /// Shape casts made for fast pairs.
    pub sweeps: usize,
}

impl MonitorReport {
    /// Episodes of one kind.
    pub fn count(&self, kind: EventKind) -> usize {
        self.events.iter().filter(|e| e.kind == kind).count()
    }

    /// The closest a kind of pair came.
    pub fn min(&self, between: Between) -> Option<&Closest> {
        match between {
            Between::ArmArm => self.min_arm_arm.as_ref(),
            Between::ArmWall => self.min_arm_wall.as_ref(),
            Between::ArmPlatform => self.min_arm_platform.as_ref(),
        }
    }

    fn min_mut(&mut self, between: Between) -> &mut Option<Closest> {
        match between {
            Between::ArmArm => &mut self.min_arm_arm,
            Between::ArmWall => &mut self.min_arm_wall,
            Between::ArmPlatform => &mut self.min_arm_platform,
        }
    }

    /// The earliest collision.
    pub fn first_collision(&self) -> Option<&Event> {
        self.events.iter().filter(|e| e.kind == EventKind::Collision).min_by(|a, b| a.start.total_cmp(&b.start))
    }
}

/// One collision shape of a link, in the link frame.
struct LinkShape {
    link: usize,
    /// Whether it is the link's cutting drum.
    drum: bool,
    local: Pose,
    shape: SharedShape,
    /// Bounding sphere in the link frame.
    center: Vector,
    radius: f32,
}

/// A pair of links (or a link and a surface) and the shape pairs that make it.
struct PairList {
    between: Between,
    /// Link index, and the other link index or surface index.
    a: usize,
    b: usize,
    shapes: Vec<(usize, usize)>,
    /// A drum against the rock: touching is cutting.
    cutting: bool,
    open: [Option<Event>; 3],
    /// Against the rock: a lower bound of the distance now, from the last exact one less
    /// how far the shapes have moved since (the drums only take rock away, which cannot
    /// bring it nearer).
    known: f32,
}

/// The pseudo-surface index of the rock ahead of the face, in a pair's `b`.
const ROCK: usize = usize::MAX;

/// The rock at one check: the face as the drums have left it, and how deep each drum
/// (left, right) cut in it over the step (`None`: not in the rock).
#[derive(Clone, Copy)]
pub struct RockStep<'a> {
    pub face: &'a Face,
    pub drums: [Option<f64>; 2],
}

/// The monitor: the geometry, and the state of every pair.
pub struct Monitor {
    shapes: Vec<LinkShape>,
    surfaces: Vec<Surface>,
    pairs: Vec<PairList>,
    link_names: Vec<String>,
    /// Per kind of pair (`Between::ALL` order).
    clearance: [f32; 3],
    /// Shape poses and bounding-sphere centres at the previous check.
    previous: Option<(Vec<Pose>, Vec<Vector>)>,
    /// How far each shape's points moved at most since the previous check, m.
    moved: Vec<f32>,
    world: Vec<Pose>,
    centers: Vec<Vector>,
    report: MonitorReport,
    /// Per kind of pair (`Between::ALL` order), the closest pair so far; named in the
    /// report when the run ends, so that a new minimum copies no names.
    nearest: [Option<Nearest>; 3],
    /// The rock search's queue.
    rock_search: rock::Search,
    last_t: f64,
    /// The smallest bounding radius of a link shape, m.
    smallest_radius: f32,
    /// The tip links, left and right.
    tips: [usize; 2],
    /// Per surface: an arch's facets (None for a plane).
    arch_facets: Vec<Option<arch::ArchFacets>>,
    /// The facets' distance bounds of the query under way.
    facet_bounds: arch::Scratch,
    /// Cutting contacts of a drum with one surface less than this apart (s) are one
    /// episode: a drum's contact with a ridge it is cutting flickers between steps.
    cutting_gap: f64,
}

/// How far from the rock the monitor measures a shape's distance exactly, m: the least
/// it reports against the rock is at most this (the rock is the arm–wall figure's only
/// when nearer than the walls).
const ROCK_REACH: f32 = 2.0;

fn shape_of(geometry: &Geometry) -> (SharedShape, Pose) {
    match *geometry {
        Geometry::Box { size } => (
            SharedShape::new(Cuboid::new(Vector::new(size.x as f32, size.y as f32, size.z as f32) / 2.0)),
            Pose::IDENTITY,
        ),
        // parry's cylinders lie along y, URDF's along z
        Geometry::Cylinder { radius, length } => (
            SharedShape::new(Cylinder::new(length as f32 / 2.0, radius as f32)),
            Pose::rotation(Vector::X * std::f32::consts::FRAC_PI_2),
        ),
        Geometry::Capsule { radius, length } => {
            (SharedShape::new(Capsule::new_z(length as f32 / 2.0, radius as f32)), Pose::IDENTITY)
        }
        Geometry::Sphere { radius } => (SharedShape::new(Ball::new(radius as f32)), Pose::IDENTITY),
    }
}

/// An f64 pose as rapier's f32 pose.
pub fn pose_to_f32(pose: &crate::robot::Pose) -> Pose {
    let q = rapier3d::na::UnitQuaternion::from_rotation_matrix(&pose.rotation);
    let t = pose.translation.vector;
    Pose::from_parts(
        Vector::new(t.x as f32, t.y as f32, t.z as f32),
        rapier3d::math::Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32),
    )
}

fn to_f64(v: Vector) -> [f64; 3] {
    [v.x as f64, v.y as f64, v.z as f64]
}

impl Monitor {
    /// The monitor of a model's robot, laneway and clearances.
    pub fn new(model: &Model) -> Monitor {
        let surfaces = model.laneway.as_ref().map(laneway::surfaces).unwrap_or_default();
        let clearance = [model.clearance.arm_arm, model.clearance.arm_wall];
        Monitor::build(&model.robot, surfaces, clearance, model.rock.is_some()).with_cutting_gap(model.control_period)
    }

    /// A monitor for a robot, laneway surfaces and clearances (arm–arm, arm–wall), m,
    /// with no rock ahead of a face.
    pub fn with_geometry(robot: &Robot, surfaces: Vec<Surface>, clearance: [f64; 2]) -> Monitor {
        Monitor::build(robot, surfaces, clearance, false)
    }

    /// The monitor's pairs; with `rock`, every shape but the drums against the rock too, and
    /// the drums cutting (the rock ahead of the face and the walls).
    pub fn build(robot: &Robot, surfaces: Vec<Surface>, clearance: [f64; 2], rock: bool) -> Monitor {
        let mut shapes = Vec::new();
        for (l, link) in robot.links.iter().enumerate() {
            let drum = robot.tips.iter().position(|&t| t == l).and_then(|arm| robot.drums[arm]);
            for (k, c) in link.collisions.iter().enumerate() {
                let (shape, fix) = shape_of(&c.geometry);
                let local = pose_to_f32(&c.origin) * fix;
                let sphere = shape.compute_local_bounding_sphere();
                shapes.push(LinkShape {
                    link: l,
                    drum: drum == Some(k),
                    center: local * sphere.center,
                    radius: sphere.radius,
                    local,
                    shape,
                });
            }
        }
        let shapes_of = |link: usize| -> Vec<usize> { (0..shapes.len()).filter(|&s| shapes[s].link == link).collect() };
        let on = |arm: Arm| (0..robot.links.len()).filter(move |&l| robot.links[l].arm == Some(arm));
        let mut pairs = Vec::new();
        for a in on(Arm::Left) {
            for b in on(Arm::Right) {
                let list: Vec<(usize, usize)> =
                    shapes_of(a).iter().flat_map(|&i| shapes_of(b).into_iter().map(move |j| (i, j))).collect();
                if !list.is_empty() {
                    pairs.push(PairList {
                        between: Between::ArmArm,
                        a,
                        b,
                        shapes: list,
                        cutting: false,
                        open: Default::default(),
                        known: 0.0,
                    });
                }
            }
        }
        // an arm link against the platform and its own arm's links, except jointed pairs
        let parent = |l: usize| robot.links[l].parent_joint.map(|j| robot.joints[j].parent);
        let jointed = |a: usize, b: usize| parent(a) == Some(b) || parent(b) == Some(a);
        for a in (0..robot.links.len()).filter(|&l| robot.links[l].arm.is_some()) {
            for b in 0..robot.links.len() {
                let platform = robot.links[b].arm.is_none();
                let own_arm = robot.links[b].arm == robot.links[a].arm && b > a;
                if !(platform || own_arm) || jointed(a, b) {
                    continue;
                }
                let list: Vec<(usize, usize)> =
                    shapes_of(a).iter().flat_map(|&i| shapes_of(b).into_iter().map(move |j| (i, j))).collect();
                if !list.is_empty() {
                    pairs.push(PairList {
                        between: Between::ArmPlatform,
                        a,
                        b,
                        shapes: list,
                        cutting: false,
                        open: Default::default(),
                        known: 0.0,
                    });
                }
            }
        }
        // every arm (and moving platform) shape against every surface and the rock; with a
        // rock, a drum's shapes are pairs of their own, cutting
        let moving_body = |l: usize| robot.links[l].arm.is_none() && robot.links[l].parent_joint.is_some();
        let targets = (0..surfaces.len()).chain(rock.then_some(ROCK));
        for s in targets {
            let floor = s != ROCK && surfaces[s].name == "floor";
            for l in 0..robot.links.len() {
                let checked = robot.links[l].arm.is_some() || (moving_body(l) && !floor);
                if !checked {
                    continue;
                }
                for cutting in [false, true] {
                    let list: Vec<(usize, usize)> = shapes_of(l)
                        .into_iter()
                        .filter(|&i| (shapes[i].drum && rock) == cutting)
                        .map(|i| (i, s))
                        .collect();
                    if !list.is_empty() {
                        pairs.push(PairList {
                            between: Between::ArmWall,
                            a: l,
                            b: s,
                            shapes: list,
                            cutting,
                            open: Default::default(),
                            known: 0.0,
                        });
                    }
                }
            }
        }
        let n = shapes.len();
        let smallest_radius = shapes.iter().map(|s| s.radius).fold(f32::INFINITY, f32::min);
        let arch_facets = surfaces
            .iter()
            .map(|s| match s.bound {
                laneway::Bound::Arch { y, z, .. } => {
                    s.shape.as_trimesh().and_then(|m| arch::ArchFacets::new(m, (y, z)))
                }
                laneway::Bound::Plane { .. } => None,
            })
            .collect();
        Monitor {
            arch_facets,
            facet_bounds: arch::Scratch::default(),
            smallest_radius,
            shapes,
            surfaces,
            pairs,
            link_names: robot.links.iter().map(|l| l.name.clone()).collect(),
            clearance: [clearance[0] as f32, clearance[1] as f32, clearance[0] as f32],
            previous: None,
            world: vec![Pose::IDENTITY; n],
            moved: vec![0.0; n],
            centers: vec![Vector::ZERO; n],
            report: MonitorReport::default(),
            nearest: [None; 3],
            rock_search: rock::Search::default(),
            last_t: 0.0,
            tips: robot.tips,
            cutting_gap: 0.0,
        }
    }

    /// This monitor with cutting contacts less than `gap` seconds apart merged into one
    /// episode (a model's monitor: one control period).
    pub fn with_cutting_gap(mut self, gap: f64) -> Monitor {
        self.cutting_gap = gap;
        self
    }

    /// The smallest signed distance (and closest points) of a pair against the rock, if
    /// below `below` (else `below`, a lower bound).
    fn exact_rock(&mut self, p: usize, face: &Face, below: f32) -> (f32, Vector, Vector) {
        let mut best = (below, Vector::ZERO, Vector::ZERO);
        for &(i, _) in &self.pairs[p].shapes {
            self.report.queries += 1;
            let (shape, pose) = (&*self.shapes[i].shape, &self.world[i]);
            if let Some(found) = rock::distance(face, shape, pose, best.0, &mut self.rock_search) {
                best = found;
            }
        }
        best
    }

    /// A lower bound of a pair's distance to the rock: its shapes' boxes against the
    /// least surface over their (y, z) footprint grown by `reach`, at most `reach`.
    fn bound_rock(&self, p: usize, face: &Face, reach: f32) -> f32 {
        let grid = face.grid();
        self.pairs[p]
            .shapes
            .iter()
            .map(|&(i, _)| {
                let aabb = self.shapes[i].shape.compute_aabb(&self.world[i]);
                let (r, x) = (reach as f64, aabb.maxs.x as f64);
                let y = (aabb.mins.y as f64 - r, aabb.maxs.y as f64 + r);
                let z = (aabb.mins.z as f64 - r, aabb.maxs.z as f64 + r);
                match grid.cells_overlapping(y, z).and_then(|rect| face.least_bound(rect)) {
                    Some(least) => ((least - x).max(0.0) as f32).min(reach),
                    None => reach,
                }
            })
            .fold(reach, f32::min)
    }

    /// The smallest signed distance (and closest points) of a pair at the current poses.
    fn exact(&mut self, p: usize) -> (f32, Vector, Vector) {
        let pair = &self.pairs[p];
        let mut best = (f32::INFINITY, Vector::ZERO, Vector::ZERO);
        let mut bounds = std::mem::take(&mut self.facet_bounds);
        for &(i, j) in &pair.shapes {
            self.report.queries += 1;
            let (pose_i, shape_i) = (&self.world[i], &*self.shapes[i].shape);
            if pair.cutting
                && pair.between == Between::ArmWall
                && let Some(found) = self.drum_against_arch(i, j, &mut bounds)
            {
                if found.0 < best.0 {
                    best = found;
                }
                continue;
            }
            let found = match pair.between {
                Between::ArmArm | Between::ArmPlatform => {
                    query::contact(pose_i, shape_i, &self.world[j], &*self.shapes[j].shape, 1.0e4)
                }
                // the surface goes first: parry 0.31.1 mis-poses the support-map–half-space
                // order (it passes the relative pose uninverted), so only this order is right
                Between::ArmWall => {
                    let surface = &self.surfaces[j];
                    let facets = self.arch_facets[j].as_ref();
                    let near = facets.and_then(|f| f.contact(&surface.pose, pose_i, shape_i, 1.0e4, &mut bounds));
                    near.map(Ok)
                        .unwrap_or_else(|| query::contact(&surface.pose, &*surface.shape, pose_i, shape_i, 1.0e4))
                        .map(|c| c.map(|c| c.flipped()))
                }
            };
            if let Ok(Some(c)) = found {
                let mut dist = c.dist;
                let arch =
                    pair.between == Between::ArmWall && matches!(self.surfaces[j].bound, laneway::Bound::Arch { .. });
                if arch {
                    // a mesh is a thin surface: a link beyond it is as deep in the rock as
                    // its deepest point
                    let bound = self.surfaces[j].bound;
                    if let Some(support) = self.shapes[i].shape.as_support_map() {
                        let deepest = support.support_point(&self.world[i], into_rock(&bound, self.centers[i]));
                        if bound.contains(deepest) {
                            dist = dist.min(bound.clearance(deepest));
                        }
                    }
                }
                if dist < best.0 {
                    best = (dist, c.point1, c.point2);
                }
            }
        }
        self.facet_bounds = bounds;
        best
    }

    /// A cutting drum (shape `i`) against the arch (surface `j`), which only needs to know
    /// whether the drum cuts and, if it is clear, how far: beyond the arch (its deepest
    /// point in the rock) it is as deep as that point, no contact query needed; else the
    /// distance and closest points of GJK alone (touching: 0), without the penetration
    /// search a contact query makes on every triangle the drum crosses. None (the contact
    /// query then decides) for any other surface or shape, and for a drum that crosses the
    /// mesh with its deepest point still inside the laneway.
    fn drum_against_arch(&self, i: usize, j: usize, bounds: &mut arch::Scratch) -> Option<(f32, Vector, Vector)> {
        let surface = &self.surfaces[j];
        let bound = surface.bound;
        if !matches!(bound, laneway::Bound::Arch { .. }) {
            return None;
        }
        let support = self.shapes[i].shape.as_support_map()?;
        let deepest = support.support_point(&self.world[i], into_rock(&bound, self.centers[i]));
        if bound.contains(deepest) {
            return Some((bound.clearance(deepest), deepest, deepest));
        }
        let (pose, shape) = (&self.world[i], &*self.shapes[i].shape);
        let near =
            self.arch_facets[j].as_ref().and_then(|f| f.closest_points(&surface.pose, pose, shape, 1.0e4, bounds));
        let found =
            near.map(Ok).unwrap_or_else(|| query::closest_points(&surface.pose, &*surface.shape, pose, shape, 1.0e4));
        Some(match found {
            Ok(query::ClosestPoints::WithinMargin(on_surface, on_drum)) => {
                ((on_drum - on_surface).length(), on_drum, on_surface)
            }
            // crossing the mesh with its deepest point inside: the contact query says how deep
            _ => return None,
        })
    }

    /// A lower bound on a pair's distance from the bounding spheres.
    fn bound(&self, p: usize) -> f32 {
        let pair = &self.pairs[p];
        pair.shapes
            .iter()
            .map(|&(i, j)| {
                let (ci, ri) = (self.centers[i], self.shapes[i].radius);
                match pair.between {
                    Between::ArmArm | Between::ArmPlatform => {
                        (ci - self.centers[j]).length() - ri - self.shapes[j].radius
                    }
                    Between::ArmWall => self.surfaces[j].bound.distance_bound(ci) - ri,
                }
            })
            .fold(f32::INFINITY, f32::min)
    }

    /// Whether two link shapes of a pair moved past each other since the last check (at
    /// `t0`) unseen: for a pair whose relative motion in the step exceeds the smaller
    /// shape's bounding radius, a linear shape cast over the step; the first contact's
    /// time and world points.
    fn swept_hit(&mut self, p: usize, t0: f64, t: f64) -> Option<(f64, Vector, Vector)> {
        let Some((poses0, centers0)) = &self.previous else { return None };
        let pair = &self.pairs[p];
        if pair.between == Between::ArmWall {
            return None;
        }
        let mut first: Option<(f32, Vector, Vector)> = None;
        for &(i, j) in &pair.shapes {
            let (di, dj) = (self.centers[i] - centers0[i], self.centers[j] - centers0[j]);
            let smaller = self.shapes[i].radius.min(self.shapes[j].radius);
            if (di - dj).length() <= smaller {
                continue;
            }
            self.report.sweeps += 1;
            let options = ShapeCastOptions {
                max_time_of_impact: 1.0,
                stop_at_penetration: true,
                compute_impact_geometry_on_penetration: true,
                ..Default::default()
            };
            let hit = query::cast_shapes(
                &poses0[i],
                di,
                &*self.shapes[i].shape,
                &poses0[j],
                dj,
                &*self.shapes[j].shape,
                options,
            );
            if let Ok(Some(h)) = hit
                && h.time_of_impact <= 1.0
                && first.is_none_or(|f| h.time_of_impact < f.0)
            {
                // the shapes translate over the cast, keeping their start orientation
                let at = |pose: &Pose, d: Vector, witness: Vector| {
                    Pose::from_parts(pose.translation + d * h.time_of_impact, pose.rotation) * witness
                };
                first = Some((h.time_of_impact, at(&poses0[i], di, h.witness1), at(&poses0[j], dj, h.witness2)));
            }
        }
        first.map(|(toi, pa, pb)| (t0 + toi as f64 * (t - t0), pa, pb))
    }

    /// How far any collision shape's farthest point has moved since the last check, at the
    /// links' `poses` (its centre's move plus its turn times its bounding radius; infinite
    /// before the first check).
    pub fn moved_since_check(&self, poses: &[Pose]) -> f32 {
        let Some((before, centers)) = &self.previous else { return f32::INFINITY };
        let mut most = 0.0f32;
        for (s, shape) in self.shapes.iter().enumerate() {
            let rotation = poses[shape.link].rotation * shape.local.rotation;
            // the turn from the quaternion's vector part, exact for small turns in f32
            let q = before[s].rotation.inverse() * rotation;
            let turn = 2.0 * q.xyz().length().atan2(q.w.abs());
            let centre = poses[shape.link] * shape.center;
            most = most.max((centre - centers[s]).length() + turn * shape.radius);
        }
        most
    }

    /// Checks every pair at time `t` with the links at `poses` (`Robot::links` order);
    /// `sample` also records the smallest distances for the time series.
    pub fn check(&mut self, t: f64, poses: &[Pose], sample: bool) {
        self.check_with_rock(t, poses, sample, None);
    }

    /// `check`, with the rock as the drums have left it.
    pub fn check_with_rock(&mut self, t: f64, poses: &[Pose], sample: bool, rock: Option<RockStep>) {
        self.report.checks += 1;
        let t0 = self.last_t;
        self.last_t = t;
        for (s, shape) in self.shapes.iter().enumerate() {
            let pose = poses[shape.link] * shape.local;
            self.world[s] = pose;
            self.centers[s] = poses[shape.link] * shape.center;
        }
        // how far each shape's points moved since the last check: its centre's move plus
        // the turn times its bounding radius
        if let Some((before, centers)) = &self.previous {
            for s in 0..self.shapes.len() {
                // the turn from the quaternion's vector part, as in `moved_since_check`
                let q = before[s].rotation.inverse() * self.world[s].rotation;
                let turn = 2.0 * q.xyz().length().atan2(q.w.abs());
                self.moved[s] = (self.centers[s] - centers[s]).length() + turn * self.shapes[s].radius;
            }
        }
        // could any pair have passed through another since the last check? Not unless a
        // shape moved further than the smallest shape's bounding radius
        let fast = self.previous.as_ref().is_some_and(|(_, before)| {
            let moved = self.centers.iter().zip(before).map(|(a, b)| (*a - *b).length()).fold(0.0, f32::max);
            2.0 * moved > self.smallest_radius
        });
        let mut step_min = [f32::INFINITY; 3];
        let mut step_closest: [Option<(usize, Vector, Vector)>; 3] = [None, None, None];
        for p in 0..self.pairs.len() {
            let between = self.pairs[p].between;
            let k = between as usize;
            let clearance = self.clearance[k];
            let best_so_far = self.nearest[k].map_or(f32::INFINITY, |c| c.distance as f32);
            let cutting = self.pairs[p].cutting;
            let against_rock = self.pairs[p].b == ROCK;
            // how far it must be looked at: the clearance, and the minima it could lower
            let threshold =
                clearance.max(best_so_far.min(ROCK_REACH)).max(if sample { step_min[k].min(ROCK_REACH) } else { 0.0 });
            let lower = match (against_rock, rock) {
                (true, Some(rock)) if cutting => {
                    // a drum in the rock: the rock stage measured how deep
                    let arm = self.tip_arm(self.pairs[p].a);
                    arm.and_then(|a| rock.drums[a]).map_or(f32::INFINITY, |depth| -(depth as f32))
                }
                (true, Some(rock)) => {
                    let moved = self.pairs[p].shapes.iter().map(|&(i, _)| self.moved[i]).fold(0.0, f32::max);
                    let known = self.pairs[p].known - moved;
                    self.pairs[p].known = known;
                    self.bound_rock(p, rock.face, threshold.min(ROCK_REACH)).max(known)
                }
                (true, None) => f32::INFINITY,
                _ => self.bound(p),
            };
            // a cutting drum's distance is no clearance: a wall is measured only where the
            // drum may touch it (cutting), the rock never (the rock stage says how deep)
            let needed = if cutting {
                !against_rock && lower <= 0.0
            } else {
                lower < clearance || lower < best_so_far || (sample && lower < step_min[k])
            };
            // the distance now (exact where it matters), or the first contact of a pass
            // through between two checks, with its time and points
            let (mut dist, mut pa, mut pb, mut at) = (lower, Vector::ZERO, Vector::ZERO, t);
            if needed {
                (dist, pa, pb) = match (against_rock, rock) {
                    (true, Some(rock)) => {
                        let found = self.exact_rock(p, rock.face, threshold);
                        self.pairs[p].known = found.0;
                        found
                    }
                    _ => self.exact(p),
                };
            }
            let swept = if fast && dist > 0.0 && !against_rock { self.swept_hit(p, t0, t) } else { None };
            if let Some((toi, a, b)) = swept {
                (dist, pa, pb, at) = (0.0, a, b, toi);
            }
            // against the rock, `exact_rock` gives the threshold when the pair is beyond it
            let exact = needed && !(against_rock && dist >= threshold);
            // a cutting drum sets neither the arm–wall minimum nor the step's closest pair
            let counts = !cutting;
            if (exact || swept.is_some()) && dist < best_so_far && counts {
                self.nearest[k] =
                    Some(Nearest { pair: p, distance: dist as f64, t: at, point: to_f64(pa), other_point: to_f64(pb) });
            }
            if counts && dist < step_min[k] {
                step_min[k] = dist;
                step_closest[k] = (exact || swept.is_some()).then_some((p, pa, pb));
            }
            self.update_episodes(p, t, at, dist, pa, pb);
        }
        if sample {
            let closest = std::array::from_fn(|k| {
                step_closest[k].map(|(p, pa, pb)| StepClosest {
                    link: self.pairs[p].a,
                    other: self.other(p),
                    distance: step_min[k] as f64,
                    point: to_f64(pa),
                    other_point: to_f64(pb),
                })
            });
            self.report.series.push(ClearanceSample {
                t,
                arm_arm: step_min[0] as f64,
                arm_wall: (!self.surfaces.is_empty()).then_some(step_min[1] as f64),
                arm_platform: step_min[2] as f64,
                closest,
            });
        }
        match &mut self.previous {
            Some((world, centers)) => {
                world.copy_from_slice(&self.world);
                centers.copy_from_slice(&self.centers);
            }
            None => self.previous = Some((self.world.clone(), self.centers.clone())),
        }
    }

    fn other_name(&self, p: usize) -> String {
        match self.other(p) {
            Other::Link(link) => self.link_names[link].clone(),
            Other::Surface(name) => name.to_string(),
        }
    }

    fn other(&self, p: usize) -> Other {
        let pair = &self.pairs[p];
        match pair.between {
            Between::ArmArm | Between::ArmPlatform => Other::Link(pair.b),
            Between::ArmWall if pair.b == ROCK => Other::Surface("rock"),
            Between::ArmWall => Other::Surface(self.surfaces[pair.b].name),
        }
    }

    /// The arm whose tip link `link` is.
    fn tip_arm(&self, link: usize) -> Option<usize> {
        self.tips.iter().position(|&t| t == link)
    }

    /// Opens, extends or closes the pair's episodes at the check at `t`; `dist` is the
    /// pair's distance at `at` (the check, or the contact of a swept pass before it).
    fn update_episodes(&mut self, p: usize, t: f64, at: f64, dist: f32, pa: Vector, pb: Vector) {
        let pair = &self.pairs[p];
        let clearance = self.clearance[pair.between as usize];
        let states = [
            (EventKind::Proximity, !pair.cutting && dist < clearance && dist > 0.0),
            (EventKind::Collision, !pair.cutting && dist <= 0.0),
            (EventKind::Cutting, pair.cutting && dist <= 0.0),
        ];
        let between = pair.between;
        for (k, (kind, active)) in states.into_iter().enumerate() {
            if !active && self.pairs[p].open[k].is_none() {
                continue;
            }
            let names = || (self.link_names[self.pairs[p].a].clone(), self.other_name(p));
            let opening = active && self.pairs[p].open[k].is_none();
            let (link, other) = if opening { names() } else { (String::new(), String::new()) };
            let slot = &mut self.pairs[p].open[k];
            match (active, slot.as_mut()) {
                (true, Some(open)) => {
                    open.end = t;
                    if (dist as f64) < open.distance {
                        open.distance = dist as f64;
                        open.at = at;
                        open.point = to_f64(pa);
                        open.other_point = to_f64(pb);
                    }
                }
                (true, None) => {
                    *slot = Some(Event {
                        kind,
                        between,
                        start: at,
                        end: t,
                        link,
                        other,
                        distance: dist as f64,
                        at,
                        point: to_f64(pa),
                        other_point: to_f64(pb),
                    });
                }
                // a cutting contact that may resume within the gap stays open
                (false, Some(open)) if kind == EventKind::Cutting && t - open.end < self.cutting_gap => {}
                (false, Some(_)) => {
                    let done = slot.take().expect("open");
                    self.report.events.push(done);
                }
                (false, None) => {}
            }
        }
    }

    /// Ends every open episode and returns what was found.
    /// The smallest distances at the last check that recorded them (a control step's end).
    pub fn last_sample(&self) -> Option<&ClearanceSample> {
        self.report.series.last()
    }

    pub fn finish(mut self) -> MonitorReport {
        for pair in &mut self.pairs {
            for slot in &mut pair.open {
                if let Some(open) = slot.take() {
                    self.report.events.push(open);
                }
            }
        }
        for (between, nearest) in Between::ALL.into_iter().zip(self.nearest) {
            *self.report.min_mut(between) = nearest.map(|n| Closest {
                distance: n.distance,
                t: n.t,
                link: self.link_names[self.pairs[n.pair].a].clone(),
                other: self.other_name(n.pair),
                point: n.point,
                other_point: n.other_point,
            });
        }
        self.report.events.sort_by(|a, b| {
            a.start.total_cmp(&b.start).then(a.kind.cmp(&b.kind)).then(a.link.cmp(&b.link)).then(a.other.cmp(&b.other))
        });
        self.report
    }

    /// The smallest arm–arm distance at the given poses, with the pair (for tests and
    /// reports that need a single instant).
    pub fn arm_arm_distance(&mut self, poses: &[Pose]) -> (f64, String, String) {
        for (s, shape) in self.shapes.iter().enumerate() {
            self.world[s] = poses[shape.link] * shape.local;
            self.centers[s] = poses[shape.link] * shape.center;
        }
        let mut best = (f64::INFINITY, String::new(), String::new());
        for p in 0..self.pairs.len() {
            if self.pairs[p].between == Between::ArmArm {
                let d = self.exact(p).0 as f64;
                if d < best.0 {
                    best = (d, self.link_names[self.pairs[p].a].clone(), self.other_name(p));
                }
            }
        }
        best
    }
}

/// The direction from a point towards the rock of a surface.
fn into_rock(bound: &laneway::Bound, from: Vector) -> Vector {
    match *bound {
        laneway::Bound::Plane { normal, .. } => normal,
        laneway::Bound::Arch { y, z, .. } => Vector::new(0.0, from.y - y, from.z - z).normalize_or(Vector::Z),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::RobotNames;
    use crate::scenario::LanewaySpec;
    use std::path::Path;

    fn robot() -> Robot {
        Robot::from_urdf_str(
            include_str!("../../../urdf/dacr.urdf"),
            Path::new("urdf/dacr.urdf"),
            &RobotNames::default(),
        )
        .unwrap()
    }

    fn poses(robot: &Robot, q: &[f64]) -> Vec<Pose> {
        crate::robot::kinematics::link_poses(robot, q).iter().map(pose_to_f32).collect()
    }

    #[test]
    fn distances_to_half_spaces_are_right_whichever_order_parry_prefers() {
        // parry 0.31.1's contact(support map, half-space) is mis-posed; the monitor must
        // still give the plain geometric clearance: the turret box (0.6 m tall, centred on
        // the pitch axes' height) stands 1.9 − 0.3 = 1.6 m above the floor
        let robot = robot();
        let spec = LanewaySpec { width: 30.0, wall_height: 20.0, ..LanewaySpec::default() };
        let mut monitor = Monitor::with_geometry(&robot, laneway::surfaces(&spec), [0.2, 0.1]);
        let q = [0.0, -0.5, 0.0, 4.5, 0.5, 0.0, 4.5];
        monitor.check(0.0, &poses(&robot, &q), true);
        let wanted: Vec<usize> = (0..monitor.pairs.len())
            .filter(|&p| {
                monitor.pairs[p].between == Between::ArmWall && monitor.surfaces[monitor.pairs[p].b].name == "floor"
            })
            .filter(|&p| monitor.link_names[monitor.pairs[p].a] == "left_turret")
            .collect();
        let floor: Vec<f32> = wanted.into_iter().map(|p| monitor.exact(p).0).collect();
        assert_eq!(floor.len(), 1);
        assert!((floor[0] - 1.6).abs() < 1e-5, "turret to floor {}", floor[0]);
    }

    #[test]
    fn a_link_deep_in_the_rock_beyond_an_arch_mesh_is_a_collision() {
        // an arch barely above the pitch axes: the raised booms go through its surface
        let robot = robot();
        let spec = LanewaySpec {
            shape: crate::scenario::SectionShape::Arched,
            width: 30.0,
            wall_height: 2.0,
            arch_rise: 1.0,
            floor: -1.9,
            ..LanewaySpec::default()
        };
        let mut monitor = Monitor::with_geometry(&robot, laneway::surfaces(&spec), [0.2, 0.1]);
        let q = [0.0, -0.5, 1.0, 4.8, 0.5, 1.0, 4.8];
        monitor.check(0.0, &poses(&robot, &q), true);
        let report = monitor.finish();
        let arch_hits = report.events.iter().filter(|e| e.kind == EventKind::Collision && e.other == "arch").count();
        assert!(arch_hits >= 2, "{:?}", report.events);
        let deepest = report.events.iter().filter(|e| e.other == "arch").map(|e| e.distance).fold(0.0, f64::min);
        // the head centre is 4.8 sin(1) = 4.04 m up; the arch tops out at 1.1 m
        assert!(deepest < -2.0, "deepest {deepest}");
    }

    #[test]
    fn the_carriage_is_not_checked_against_the_floor_it_stands_on() {
        let robot = robot();
        let monitor = Monitor::with_geometry(&robot, laneway::surfaces(&LanewaySpec::default()), [0.2, 0.1]);
        for pair in &monitor.pairs {
            let link = &monitor.link_names[pair.a];
            if pair.between == Between::ArmWall && monitor.surfaces[pair.b].name == "floor" {
                assert!(link != "carriage" && link != "base", "{link} against the floor");
            }
        }
    }
}
