//! URDF ⇒ `Robot`: the kinematic tree of a dual-arm cutting robot, checked and indexed once.
//!
//! The user names the rail joint and the two tip links (the cutter heads); any URDF
//! of that shape is accepted: a prismatic rail carrying two serial chains of
//! revolute, continuous, prismatic and fixed joints. Every number is checked to be
//! a number where the XML has it (so an error gives its line and column), finite and
//! within what the single-precision physics holds, every limit ordered, every moving
//! link to have a positive mass and a physical inertia. After `Robot::load` succeeds nothing downstream can fail on the
//! robot's description.
//!
//! Degrees of freedom are numbered once, as the columns of every Jacobian: the
//! joints shared by both chains from the root outwards (for the DACR: the rail),
//! then the left arm's joints from the rail outwards, then the right arm's.

use std::path::{Path, PathBuf};

use rapier3d::na::{Matrix3, SymmetricEigen, Translation3, Unit, UnitQuaternion, Vector3};
use rapier3d_urdf::urdf_rs;
use serde::{Deserialize, Serialize};

use crate::chain::Chains;
use crate::error::{LineRef, RobotError};
use crate::urdf_document::DocumentCheck;

/// A rigid transform in f64; all kinematics is done in f64.
pub type Pose = rapier3d::na::IsometryMatrix3<f64>;

/// The two arms. `Arm::Left` has its yaw joint at +y.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Arm {
    Left,
    Right,
}

impl Arm {
    /// Both arms, left first (the order of every `[_; 2]` in this crate).
    pub const BOTH: [Arm; 2] = [Arm::Left, Arm::Right];

    /// 0 for the left arm, 1 for the right.
    pub fn index(self) -> usize {
        self as usize
    }

    /// "left" or "right".
    pub fn name(self) -> &'static str {
        match self {
            Arm::Left => "left",
            Arm::Right => "right",
        }
    }
}

/// The names that tie a URDF to the DACR shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotNames {
    /// The prismatic joint that carries both arms (default: `rail`).
    pub rail: String,
    /// The left cutter-head link (default: `left_cutter`).
    pub left_tip: String,
    /// The right cutter-head link (default: `right_cutter`).
    pub right_tip: String,
}

impl Default for RobotNames {
    fn default() -> Self {
        RobotNames { rail: "rail".into(), left_tip: "left_cutter".into(), right_tip: "right_cutter".into() }
    }
}

/// How a joint moves its child.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Fixed,
    /// Rotation about the axis; `continuous` joints are revolute with infinite limits.
    Revolute,
    /// Translation along the axis.
    Prismatic,
}

/// Position, effort and velocity limits of a movable joint (SI units; rad for angles).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub lower: f64,
    pub upper: f64,
    /// N or N·m.
    pub effort: f64,
    /// m/s or rad/s.
    pub velocity: f64,
}

impl Limits {
    /// Whether `value` lies in [lower, upper].
    pub fn contains(&self, value: f64) -> bool {
        value >= self.lower && value <= self.upper
    }
}

/// One joint of the tree.
#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Index of the parent link in `Robot::links`.
    pub parent: usize,
    /// Index of the child link in `Robot::links`.
    pub child: usize,
    /// Child joint frame in the parent link's frame, at zero joint coordinate.
    pub origin: Pose,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Limits; `None` for fixed joints.
    pub limits: Option<Limits>,
    /// Viscous damping from `<dynamics damping>` (N·s/m or N·m·s/rad).
    pub damping: f64,
    /// Coulomb friction from `<dynamics friction>` (N or N·m).
    pub friction: f64,
    /// Column of this joint in the joint vector; `None` for fixed joints.
    pub dof: Option<usize>,
}

/// Mass properties of a link, in the link frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// kg.
    pub mass: f64,
    /// Centre of mass in the link frame, m.
    pub center: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in link axes, kg·m².
    pub inertia: Matrix3<f64>,
}

/// A collision primitive, as the URDF gives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Geometry {
    /// Full side lengths, m.
    Box {
        size: Vector3<f64>,
    },
    /// Along the local z axis.
    Cylinder {
        radius: f64,
        length: f64,
    },
    /// Along the local z axis; `length` is that of the cylindrical part.
    Capsule {
        radius: f64,
        length: f64,
    },
    Sphere {
        radius: f64,
    },
}

/// One `<collision>` element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionShape {
    /// Shape frame in the link frame.
    pub origin: Pose,
    pub geometry: Geometry,
}

/// One link of the tree.
#[derive(Clone, Debug)]
pub struct Link {
    pub name: String,
    /// Index of the joint whose child this link is; `None` for the root.
    pub parent_joint: Option<usize>,
    /// `None` for a link without mass (allowed only where nothing moves it).
    pub inertial: Option<Inertial>,
    pub collisions: Vec<CollisionShape>,
    /// The arm this link belongs to (below that arm's first own joint), if any.
    pub arm: Option<Arm>,
}

/// A degree of freedom: one movable joint on one of the two chains.
#[derive(Clone, Debug)]
pub struct Dof {
    pub name: String,
    /// Index in `Robot::joints`.
    pub joint: usize,
    pub kind: JointKind,
    pub limits: Limits,
    /// The arm whose own joint this is; `None` for joints shared by both (the rail).
    pub arm: Option<Arm>,
}

/// A dual-arm cutting robot: the immutable kinematic description.
#[derive(Clone, Debug)]
pub struct Robot {
    /// `<robot name>`.
    pub name: String,
    /// The URDF it was read from.
    pub file: PathBuf,
    /// Links in tree order: every parent before its children; `links[0]` is the root.
    pub links: Vec<Link>,
    /// Joints in the order of their child links: `joints[i].child == i + 1`.
    pub joints: Vec<Joint>,
    /// Degrees of freedom in column order.
    pub dofs: Vec<Dof>,
    /// The rail's column in `dofs`.
    pub rail: usize,
    /// The two tip links (cutter heads), indices in `links`, left first.
    pub tips: [usize; 2],
    /// Each arm's columns from the root to its tip (shared ones included).
    pub chain_dofs: [Vec<usize>; 2],
    /// Both chains compiled for forward kinematics.
    pub(crate) chains: Chains,
    /// The parsed URDF, for building the physics from it.
    pub(crate) urdf: urdf_rs::Robot,
}

impl Robot {
    /// Reads and checks a URDF file.
    pub fn load(file: &Path, names: &RobotNames) -> Result<Robot, RobotError> {
        let text =
            std::fs::read_to_string(file).map_err(|source| RobotError::Io { file: file.to_path_buf(), source })?;
        Robot::from_urdf_str(&text, file, names)
    }

    /// Parses and checks URDF text; `file` is used in messages only.
    pub fn from_urdf_str(text: &str, file: &Path, names: &RobotNames) -> Result<Robot, RobotError> {
        let urdf = parse_urdf(text, file)?;
        Robot::from_urdf(&urdf, text, file, names)
    }

    /// Builds the robot from an already parsed URDF; `text` (its source) gives line numbers.
    pub fn from_urdf(urdf: &urdf_rs::Robot, text: &str, file: &Path, names: &RobotNames) -> Result<Robot, RobotError> {
        Builder { urdf, text, file, names }.build()
    }

    /// Number of degrees of freedom (columns of the Jacobians).
    pub fn ndofs(&self) -> usize {
        self.dofs.len()
    }

    /// The arm's own columns (without the shared ones), from the rail outwards.
    pub fn arm_dofs(&self, arm: Arm) -> impl Iterator<Item = usize> + '_ {
        self.dofs.iter().enumerate().filter(move |(_, d)| d.arm == Some(arm)).map(|(i, _)| i)
    }

    /// Index of the link named `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Column of the movable joint named `name`.
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dofs.iter().position(|d| d.name == name)
    }

    /// The first joint value outside its limits, if any.
    pub fn check_limits(&self, q: &[f64]) -> Result<(), crate::error::OutOfLimits> {
        for (dof, &value) in self.dofs.iter().zip(q) {
            if !dof.limits.contains(value) {
                return Err(crate::error::OutOfLimits {
                    joint: dof.name.clone(),
                    value,
                    lower: dof.limits.lower,
                    upper: dof.limits.upper,
                });
            }
        }
        Ok(())
    }

    /// This robot with the position limits of some joints replaced; a bound that is
    /// `None` is lifted (±∞). An error names the joint that does not exist or the range
    /// that is inverted.
    pub fn with_position_limits(
        &self,
        overrides: &[(String, Option<f64>, Option<f64>)],
    ) -> Result<Robot, crate::error::LimitOverrideError> {
        let mut robot = self.clone();
        for (name, lower, upper) in overrides {
            let d = robot.dof_index(name).ok_or_else(|| crate::error::LimitOverrideError::UnknownJoint {
                name: name.clone(),
                known: self.dof_names(),
            })?;
            let lower = lower.unwrap_or(f64::NEG_INFINITY);
            let upper = upper.unwrap_or(f64::INFINITY);
            if lower > upper {
                return Err(crate::error::LimitOverrideError::Inverted { name: name.clone(), lower, upper });
            }
            let dof = &mut robot.dofs[d];
            dof.limits.lower = lower;
            dof.limits.upper = upper;
            let limits = dof.limits;
            robot.joints[dof.joint].limits = Some(limits);
        }
        Ok(robot)
    }

    /// The names of the degrees of freedom, comma-separated, in column order.
    pub fn dof_names(&self) -> String {
        self.dofs.iter().map(|d| d.name.as_str()).collect::<Vec<_>>().join(",")
    }
}

/// Parses URDF text: first as XML (roxmltree, whose errors carry a line and column),
/// then checks the elements and attributes urdf-rs reads (`DocumentCheck`, errors
/// `RobotError::Malformed` with line and column), then parses it as a URDF (urdf-rs);
/// an XML or urdf-rs failure becomes `RobotError::Parse`.
pub(crate) fn parse_urdf(text: &str, file: &Path) -> Result<urdf_rs::Robot, RobotError> {
    let parse_error = |message: String| RobotError::Parse { file: file.to_path_buf(), message };
    let document = roxmltree::Document::parse(text).map_err(|e| {
        let place = match e {
            // these carry no position of their own: the problem is at the end of the text
            roxmltree::Error::UnexpectedEndOfStream | roxmltree::Error::UnclosedRootNode => {
                format!("line {} (end of file)", text.lines().count().max(1))
            }
            roxmltree::Error::NoRootNode => "line 1".to_string(),
            _ => format!("line {}, column {}", e.pos().row, e.pos().col),
        };
        parse_error(format!("{place}: XML error: {e}"))
    })?;
    if document.root_element().tag_name().name() != "robot" {
        return Err(parse_error(format!(
            "the root element is <{}>, not <robot>",
            document.root_element().tag_name().name()
        )));
    }
    DocumentCheck::run(&document, file)?;
    urdf_rs::read_from_string(text).map_err(|e| parse_error(e.to_string()))
}

/// The line of the `<tag ... name="name"` element in `text`, 1-based.
pub(crate) fn element_line(text: &str, tag: &str, name: &str) -> LineRef {
    let open = format!("<{tag}");
    let mut from = 0;
    while let Some(found) = text[from..].find(&open) {
        let start = from + found;
        let rest = &text[start + open.len()..];
        let end = rest.find('>').unwrap_or(rest.len());
        let head = &rest[..end];
        let starts_attrs = rest.starts_with(|c: char| c.is_whitespace());
        if starts_attrs && (head.contains(&format!("name=\"{name}\"")) || head.contains(&format!("name='{name}'"))) {
            return LineRef(Some(text[..start].matches('\n').count() + 1));
        }
        from = start + open.len();
    }
    LineRef(None)
}

struct Builder<'a> {
    urdf: &'a urdf_rs::Robot,
    text: &'a str,
    file: &'a Path,
    names: &'a RobotNames,
}

impl Builder<'_> {
    fn file(&self) -> PathBuf {
        self.file.to_path_buf()
    }

    fn joint_line(&self, name: &str) -> LineRef {
        element_line(self.text, "joint", name)
    }

    fn link_line(&self, name: &str) -> LineRef {
        element_line(self.text, "link", name)
    }

    fn invalid(&self, line: LineRef, place: String, problem: String) -> RobotError {
        RobotError::Invalid { file: self.file(), line, place, problem }
    }

    fn finite(&self, line: LineRef, place: &str, field: &str, value: f64) -> Result<f64, RobotError> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(RobotError::NonFinite {
                file: self.file(),
                line,
                place: place.to_string(),
                field: field.to_string(),
                value,
            })
        }
    }

    fn pose(&self, line: LineRef, place: &str, pose: &urdf_rs::Pose) -> Result<Pose, RobotError> {
        let xyz = pose.xyz.0;
        let rpy = pose.rpy.0;
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            self.finite(line, place, &format!("origin xyz {axis}"), xyz[i])?;
        }
        for (i, axis) in ["roll", "pitch", "yaw"].iter().enumerate() {
            self.finite(line, place, &format!("origin rpy {axis}"), rpy[i])?;
        }
        Ok(pose_from_xyz_rpy(xyz, rpy))
    }

    fn build(self) -> Result<Robot, RobotError> {
        let urdf = self.urdf;

        // names are unique
        for (i, link) in urdf.links.iter().enumerate() {
            if urdf.links[..i].iter().any(|l| l.name == link.name) {
                return Err(self.invalid(
                    self.link_line(&link.name),
                    format!("link `{}`", link.name),
                    "the name is used by more than one link".into(),
                ));
            }
        }
        for (i, joint) in urdf.joints.iter().enumerate() {
            if urdf.joints[..i].iter().any(|j| j.name == joint.name) {
                return Err(self.invalid(
                    self.joint_line(&joint.name),
                    format!("joint `{}`", joint.name),
                    "the name is used by more than one joint".into(),
                ));
            }
        }
        if urdf.links.is_empty() {
            return Err(self.invalid(LineRef(None), "robot".into(), "the URDF has no links".into()));
        }

        // the tree: one parent joint per link, one root, all links reachable
        let link_of = |name: &str| urdf.links.iter().position(|l| l.name == name);
        let mut parent_joint: Vec<Option<usize>> = vec![None; urdf.links.len()];
        for (j, joint) in urdf.joints.iter().enumerate() {
            let line = self.joint_line(&joint.name);
            let place = format!("joint `{}`", joint.name);
            let parent = link_of(&joint.parent.link).ok_or_else(|| {
                self.invalid(line, place.clone(), format!("its parent link `{}` does not exist", joint.parent.link))
            })?;
            let child = link_of(&joint.child.link).ok_or_else(|| {
                self.invalid(line, place.clone(), format!("its child link `{}` does not exist", joint.child.link))
            })?;
            if parent == child {
                return Err(self.invalid(line, place, "its parent and child are the same link".into()));
            }
            if let Some(other) = parent_joint[child] {
                return Err(self.invalid(
                    line,
                    place,
                    format!(
                        "link `{}` is already the child of joint `{}`; a URDF must be a tree",
                        joint.child.link, urdf.joints[other].name
                    ),
                ));
            }
            parent_joint[child] = Some(j);
        }
        let roots: Vec<usize> = (0..urdf.links.len()).filter(|&l| parent_joint[l].is_none()).collect();
        if roots.len() != 1 {
            let names: Vec<&str> = roots.iter().map(|&l| urdf.links[l].name.as_str()).collect();
            return Err(self.invalid(
                LineRef(None),
                "robot".into(),
                if roots.is_empty() {
                    "every link has a parent, so the joints form a loop; a URDF must be a tree".into()
                } else {
                    format!("it has {} root links ({}); connect them into one tree", roots.len(), names.join(", "))
                },
            ));
        }

        // tree order, breadth first from the root
        let mut order = vec![roots[0]];
        let mut head = 0;
        while head < order.len() {
            let l = order[head];
            head += 1;
            for (j, joint) in urdf.joints.iter().enumerate() {
                if joint.parent.link == urdf.links[l].name {
                    let child = link_of(&joint.child.link).expect("checked above");
                    debug_assert_eq!(parent_joint[child], Some(j));
                    order.push(child);
                }
            }
        }
        if order.len() != urdf.links.len() {
            return Err(self.invalid(
                LineRef(None),
                "robot".into(),
                "some links are not connected to the root (the joints form a loop)".into(),
            ));
        }
        let mut new_index = vec![0; urdf.links.len()];
        for (new, &old) in order.iter().enumerate() {
            new_index[old] = new;
        }

        // the user's names
        let rail_old =
            urdf.joints.iter().position(|j| j.name == self.names.rail).ok_or_else(|| RobotError::UnknownJoint {
                file: self.file(),
                name: self.names.rail.clone(),
                known: urdf.joints.iter().map(|j| j.name.as_str()).collect::<Vec<_>>().join(", "),
            })?;
        let tip_old = |name: &str| {
            link_of(name).ok_or_else(|| RobotError::UnknownLink {
                file: self.file(),
                name: name.to_string(),
                known: urdf.links.iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(", "),
            })
        };
        let tips_old = [tip_old(&self.names.left_tip)?, tip_old(&self.names.right_tip)?];
        if tips_old[0] == tips_old[1] {
            return Err(self.invalid(
                self.link_line(&self.names.left_tip),
                format!("link `{}`", self.names.left_tip),
                "it is named as both the left and the right tip".into(),
            ));
        }

        // chains: joints from the root to each tip (old joint indices)
        let chain_of = |tip: usize| {
            let mut chain = Vec::new();
            let mut l = tip;
            while let Some(j) = parent_joint[l] {
                chain.push(j);
                l = link_of(&urdf.joints[j].parent.link).expect("checked above");
            }
            chain.reverse();
            chain
        };
        let chains_old = [chain_of(tips_old[0]), chain_of(tips_old[1])];
        for (arm, chain) in Arm::BOTH.iter().zip(&chains_old) {
            if !chain.contains(&rail_old) {
                let tip = &urdf.links[tips_old[arm.index()]].name;
                let path: Vec<&str> = chain.iter().map(|&j| urdf.joints[j].name.as_str()).collect();
                return Err(RobotError::TipNotOnRail {
                    file: self.file(),
                    tip: tip.clone(),
                    rail: self.names.rail.clone(),
                    chain: if path.is_empty() { "none: it is the root".into() } else { path.join(" -> ") },
                });
            }
        }
        if chains_old[0].contains(&parent_joint[tips_old[1]].unwrap_or(usize::MAX))
            || chains_old[1].contains(&parent_joint[tips_old[0]].unwrap_or(usize::MAX))
        {
            return Err(self.invalid(
                LineRef(None),
                "tips".into(),
                format!(
                    "tip `{}` lies on the chain of tip `{}`; the two tips must be on separate arms",
                    self.names.left_tip, self.names.right_tip
                ),
            ));
        }
        let rail_urdf = &urdf.joints[rail_old];
        if rail_urdf.joint_type != urdf_rs::JointType::Prismatic {
            return Err(self.invalid(
                self.joint_line(&rail_urdf.name),
                format!("joint `{}`", rail_urdf.name),
                format!("the rail must be a prismatic joint, not {}", joint_type_name(&rail_urdf.joint_type)),
            ));
        }
        let shared_len = chains_old[0].iter().zip(&chains_old[1]).take_while(|(a, b)| a == b).count();
        if !chains_old[0][..shared_len].contains(&rail_old) {
            return Err(self.invalid(
                self.joint_line(&rail_urdf.name),
                format!("joint `{}`", rail_urdf.name),
                "the rail carries only one of the two arms; it must carry both".into(),
            ));
        }

        // joints, in the order of their child links
        let on_chain = |j: usize| chains_old[0].contains(&j) || chains_old[1].contains(&j);
        let mut joints = Vec::with_capacity(urdf.joints.len());
        let mut joint_new_index = vec![usize::MAX; urdf.joints.len()];
        for &old_child in order.iter().skip(1) {
            let j = parent_joint[old_child].expect("every non-root link has a parent");
            let uj = &urdf.joints[j];
            let line = self.joint_line(&uj.name);
            let place = format!("joint `{}`", uj.name);
            let kind = match uj.joint_type {
                urdf_rs::JointType::Fixed => JointKind::Fixed,
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointKind::Revolute,
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                ref other => {
                    return Err(RobotError::UnsupportedJoint {
                        file: self.file(),
                        line,
                        joint: uj.name.clone(),
                        kind: joint_type_name(other).into(),
                        place: if on_chain(j) { "on an arm's chain".into() } else { "anywhere in the robot".into() },
                    });
                }
            };
            if kind != JointKind::Fixed && !on_chain(j) {
                return Err(self.off_chain(j, &parent_joint, &chains_old, &tips_old));
            }
            let origin = self.pose(line, &place, &uj.origin)?;
            let axis_raw = uj.axis.xyz.0;
            for (i, c) in ["x", "y", "z"].iter().enumerate() {
                self.finite(line, &place, &format!("axis {c}"), axis_raw[i])?;
            }
            let axis_vec = Vector3::new(axis_raw[0], axis_raw[1], axis_raw[2]);
            let axis = if kind == JointKind::Fixed {
                Unit::try_new(axis_vec, 1e-12).unwrap_or_else(Vector3::x_axis)
            } else {
                Unit::try_new(axis_vec, 1e-9)
                    .ok_or_else(|| self.invalid(line, place.clone(), "its axis is zero; give a direction".into()))?
            };
            let limits = match uj.joint_type {
                urdf_rs::JointType::Fixed => None,
                _ => Some(self.limits(line, &place, uj)?),
            };
            let (damping, friction) = match &uj.dynamics {
                Some(d) => {
                    let damping = self.finite(line, &place, "dynamics damping", d.damping)?;
                    let friction = self.finite(line, &place, "dynamics friction", d.friction)?;
                    if damping < 0.0 || friction < 0.0 {
                        return Err(self.invalid(
                            line,
                            place,
                            "dynamics damping and friction must not be negative".into(),
                        ));
                    }
                    (damping, friction)
                }
                None => (0.0, 0.0),
            };
            joint_new_index[j] = joints.len();
            joints.push(Joint {
                name: uj.name.clone(),
                kind,
                parent: new_index[link_of(&uj.parent.link).expect("checked")],
                child: new_index[old_child],
                origin,
                axis,
                limits,
                damping,
                friction,
                dof: None,
            });
        }

        // degrees of freedom: shared, then left, then right
        let mut dofs = Vec::new();
        let mut add_dofs = |chain: &[usize], arm: Option<Arm>, joints: &mut Vec<Joint>| {
            for &j in chain {
                let nj = joint_new_index[j];
                let joint = &mut joints[nj];
                if joint.kind != JointKind::Fixed {
                    joint.dof = Some(dofs.len());
                    dofs.push(Dof {
                        name: joint.name.clone(),
                        joint: nj,
                        kind: joint.kind,
                        limits: joint.limits.expect("movable joints have limits"),
                        arm,
                    });
                }
            }
        };
        add_dofs(&chains_old[0][..shared_len], None, &mut joints);
        add_dofs(&chains_old[0][shared_len..], Some(Arm::Left), &mut joints);
        add_dofs(&chains_old[1][shared_len..], Some(Arm::Right), &mut joints);
        let rail = joints[joint_new_index[rail_old]].dof.expect("the rail is prismatic");
        for (arm, chain) in Arm::BOTH.iter().zip(&chains_old) {
            if !chain[shared_len..].iter().any(|&j| joints[joint_new_index[j]].dof.is_some()) {
                return Err(self.invalid(
                    LineRef(None),
                    format!("the {} arm", arm.name()),
                    format!(
                        "the chain to `{}` has no movable joint of its own after the branch point",
                        urdf.links[tips_old[arm.index()]].name
                    ),
                ));
            }
        }

        // links, in tree order, with the arm each belongs to and whether anything moves them
        let mut links: Vec<Link> = Vec::with_capacity(order.len());
        let mut moved = Vec::with_capacity(order.len());
        for &old in &order {
            let ul = &urdf.links[old];
            let parent = parent_joint[old].map(|j| joint_new_index[j]);
            let (arm, is_moved) = match parent {
                None => (None, false),
                Some(pj) => {
                    let joint = &joints[pj];
                    let own_arm = joint.dof.and_then(|d| dofs[d].arm);
                    (own_arm.or(links[joint.parent].arm), joint.dof.is_some() || moved[joint.parent])
                }
            };
            let inertial = self.inertial(ul, is_moved)?;
            let collisions = self.collisions(ul)?;
            moved.push(is_moved);
            links.push(Link { name: ul.name.clone(), parent_joint: parent, inertial, collisions, arm });
        }

        // chains compiled for fast forward kinematics
        let tips = [new_index[tips_old[0]], new_index[tips_old[1]]];
        let chain_joints: [Vec<&Joint>; 2] =
            chains_old.clone().map(|c| c.iter().map(|&j| &joints[joint_new_index[j]]).collect());
        let chain_dofs = chain_joints.clone().map(|c| c.iter().filter_map(|j| j.dof).collect());
        let chains = Chains::compile([&chain_joints[0], &chain_joints[1]], shared_len);

        Ok(Robot {
            name: urdf.name.clone(),
            file: self.file(),
            links,
            joints,
            dofs,
            rail,
            tips,
            chain_dofs,
            chains,
            urdf: urdf.clone(),
        })
    }

    /// The error for the movable joint `j` (a URDF index) that neither chain contains:
    /// the two chains, the arm it hangs off and a tip that would put it on that arm.
    fn off_chain(
        &self,
        j: usize,
        parent_joint: &[Option<usize>],
        chains: &[Vec<usize>; 2],
        tips: &[usize; 2],
    ) -> RobotError {
        let urdf = self.urdf;
        let link_of = |name: &str| urdf.links.iter().position(|l| l.name == name).expect("checked above");
        let uj = &urdf.joints[j];
        // the arm it hangs off: the first joint above it that is on a chain
        let mut arm = None;
        let mut link = link_of(&uj.parent.link);
        while let Some(above) = parent_joint[link] {
            match (chains[0].contains(&above), chains[1].contains(&above)) {
                (true, false) => arm = Some(Arm::Left),
                (false, true) => arm = Some(Arm::Right),
                (true, true) => {}
                (false, false) => {
                    link = link_of(&urdf.joints[above].parent.link);
                    continue;
                }
            }
            break;
        }
        // the last link below it, following first children
        let mut leaf = link_of(&uj.child.link);
        while let Some(next) = urdf.joints.iter().find(|n| n.parent.link == urdf.links[leaf].name) {
            leaf = link_of(&next.child.link);
        }
        let chain_text = |a: Arm| {
            let path: Vec<&str> = chains[a.index()].iter().map(|&k| urdf.joints[k].name.as_str()).collect();
            format!("the {} tip `{}` is reached by {}", a.name(), urdf.links[tips[a.index()]].name, path.join(" -> "))
        };
        let fix = match arm {
            Some(a) => format!(
                "to drive it with the {0} arm, name a link at or below it, e.g. `{1}`, as the {0} tip (robot.{0}_tip in a scenario, --{0}-tip on the command line); otherwise make it fixed",
                a.name(),
                urdf.links[leaf].name
            ),
            None => "it branches off before the two arms divide, so neither arm carries it; make it fixed".into(),
        };
        RobotError::MovableOffChain {
            file: self.file(),
            line: self.joint_line(&uj.name),
            joint: uj.name.clone(),
            kind: joint_type_name(&uj.joint_type).into(),
            detail: format!("{}; {}; {fix}", chain_text(Arm::Left), chain_text(Arm::Right)),
        }
    }

    fn limits(&self, line: LineRef, place: &str, uj: &urdf_rs::Joint) -> Result<Limits, RobotError> {
        let l = &uj.limit;
        let effort = self.finite(line, place, "limit effort", l.effort)?;
        let velocity = self.finite(line, place, "limit velocity", l.velocity)?;
        if effort <= 0.0 {
            return Err(self.invalid(
                line,
                place.into(),
                format!("limit effort is {effort}; give the actuator's force or torque (> 0)"),
            ));
        }
        if velocity <= 0.0 {
            return Err(self.invalid(
                line,
                place.into(),
                format!("limit velocity is {velocity}; give the joint's top speed (> 0)"),
            ));
        }
        let (lower, upper) = if uj.joint_type == urdf_rs::JointType::Continuous {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            let lower = self.finite(line, place, "limit lower", l.lower)?;
            let upper = self.finite(line, place, "limit upper", l.upper)?;
            if lower > upper {
                return Err(RobotError::InvertedLimit {
                    file: self.file(),
                    line,
                    joint: uj.name.clone(),
                    lower,
                    upper,
                });
            }
            (lower, upper)
        };
        Ok(Limits { lower, upper, effort, velocity })
    }

    fn inertial(&self, ul: &urdf_rs::Link, moved: bool) -> Result<Option<Inertial>, RobotError> {
        let line = self.link_line(&ul.name);
        let place = format!("link `{}` <inertial>", ul.name);
        let i = &ul.inertial;
        let mass = self.finite(line, &place, "mass", i.mass.value)?;
        let c = &i.inertia;
        for (field, v) in
            [("ixx", c.ixx), ("ixy", c.ixy), ("ixz", c.ixz), ("iyy", c.iyy), ("iyz", c.iyz), ("izz", c.izz)]
        {
            self.finite(line, &place, field, v)?;
        }
        let frame = self.pose(line, &place, &i.origin)?;
        let empty = mass == 0.0 && [c.ixx, c.ixy, c.ixz, c.iyy, c.iyz, c.izz].iter().all(|&v| v == 0.0);
        if empty && !moved {
            return Ok(None);
        }
        if mass <= 0.0 {
            return Err(self.invalid(
                line,
                place,
                format!("mass is {mass} kg; a link that moves needs a positive mass"),
            ));
        }
        let local = Matrix3::new(c.ixx, c.ixy, c.ixz, c.ixy, c.iyy, c.iyz, c.ixz, c.iyz, c.izz);
        let eigen = SymmetricEigen::new(local).eigenvalues;
        let (smallest, largest) = (eigen.min(), eigen.max());
        let sum = eigen.sum();
        if smallest <= 0.0 {
            return Err(self.invalid(
                line,
                place,
                format!(
                    "the inertia tensor is not positive definite (principal moments {:.6}, {:.6}, {:.6} kg·m²)",
                    eigen[0], eigen[1], eigen[2]
                ),
            ));
        }
        if largest > (sum - largest) * (1.0 + 1e-9) {
            return Err(self.invalid(
                line,
                place,
                format!(
                    "the principal moments {:.6}, {:.6}, {:.6} kg·m² break the triangle inequality, so no rigid body has them",
                    eigen[0], eigen[1], eigen[2]
                ),
            ));
        }
        let r = frame.rotation.matrix();
        Ok(Some(Inertial { mass, center: frame.translation.vector, inertia: r * local * r.transpose() }))
    }

    fn collisions(&self, ul: &urdf_rs::Link) -> Result<Vec<CollisionShape>, RobotError> {
        let line = self.link_line(&ul.name);
        let mut shapes = Vec::with_capacity(ul.collision.len());
        for (k, c) in ul.collision.iter().enumerate() {
            let place = format!("link `{}` <collision> {}", ul.name, k + 1);
            let origin = self.pose(line, &place, &c.origin)?;
            let positive = |field: &str, v: f64| -> Result<f64, RobotError> {
                let v = self.finite(line, &place, field, v)?;
                if v <= 0.0 {
                    Err(self.invalid(line, place.clone(), format!("{field} is {v}; it must be positive")))
                } else {
                    Ok(v)
                }
            };
            let geometry = match &c.geometry {
                urdf_rs::Geometry::Box { size } => Geometry::Box {
                    size: Vector3::new(
                        positive("box size x", size.0[0])?,
                        positive("box size y", size.0[1])?,
                        positive("box size z", size.0[2])?,
                    ),
                },
                urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder {
                    radius: positive("cylinder radius", *radius)?,
                    length: positive("cylinder length", *length)?,
                },
                urdf_rs::Geometry::Capsule { radius, length } => Geometry::Capsule {
                    radius: positive("capsule radius", *radius)?,
                    length: positive("capsule length", *length)?,
                },
                urdf_rs::Geometry::Sphere { radius } => {
                    Geometry::Sphere { radius: positive("sphere radius", *radius)? }
                }
                urdf_rs::Geometry::Mesh { filename, .. } => {
                    return Err(self.invalid(
                        line,
                        place,
                        format!(
                            "mesh `{filename}` as collision geometry is not supported; use box, cylinder, capsule or sphere"
                        ),
                    ));
                }
            };
            shapes.push(CollisionShape { origin, geometry });
        }
        Ok(shapes)
    }
}

/// A URDF `<origin xyz rpy>`: rotation Rz(yaw)·Ry(pitch)·Rx(roll), then translation.
pub fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    let rotation = UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]).to_rotation_matrix();
    Pose::from_parts(Translation3::new(xyz[0], xyz[1], xyz[2]), rotation)
}

fn joint_type_name(kind: &urdf_rs::JointType) -> &'static str {
    match kind {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Fixed => "fixed",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Planar => "planar",
        urdf_rs::JointType::Spherical => "spherical",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHIPPED: &str = include_str!("../urdf/dacr.urdf");

    fn shipped() -> Robot {
        Robot::from_urdf_str(SHIPPED, Path::new("urdf/dacr.urdf"), &RobotNames::default()).unwrap()
    }

    #[test]
    fn shipped_robot_has_the_papers_seven_columns_in_order() {
        let robot = shipped();
        assert_eq!(robot.dof_names(), "rail,left_yaw,left_pitch,left_boom,right_yaw,right_pitch,right_boom");
        assert_eq!(robot.rail, 0);
        assert_eq!(robot.chain_dofs[0], vec![0, 1, 2, 3]);
        assert_eq!(robot.chain_dofs[1], vec![0, 4, 5, 6]);
    }

    #[test]
    fn links_are_in_tree_order_and_know_their_arm() {
        let robot = shipped();
        assert_eq!(robot.links[0].name, "base");
        for (i, joint) in robot.joints.iter().enumerate() {
            assert_eq!(joint.child, i + 1, "joint `{}`", joint.name);
            assert!(joint.parent < joint.child, "joint `{}`: parent after child", joint.name);
        }
        let arm_of = |name: &str| robot.links[robot.link_index(name).unwrap()].arm;
        assert_eq!(arm_of("carriage"), None);
        assert_eq!(arm_of("left_turret"), Some(Arm::Left));
        assert_eq!(arm_of("left_cutter"), Some(Arm::Left));
        assert_eq!(arm_of("right_arm"), Some(Arm::Right));
    }

    #[test]
    fn boom_limits_are_the_papers_boom_lengths() {
        let robot = shipped();
        let boom = &robot.dofs[robot.dof_index("left_boom").unwrap()];
        assert_eq!((boom.limits.lower, boom.limits.upper), (4.08, 4.88));
        let yaw = &robot.dofs[robot.dof_index("right_yaw").unwrap()];
        assert_eq!((yaw.limits.lower, yaw.limits.upper), (0.0, std::f64::consts::FRAC_PI_2));
    }

    #[test]
    fn element_line_finds_the_named_element_only() {
        let text = "<robot>\n<link name=\"a\"/>\n<joint name=\"a\" type=\"fixed\">\n</joint>\n";
        assert_eq!(element_line(text, "link", "a"), LineRef(Some(2)));
        assert_eq!(element_line(text, "joint", "a"), LineRef(Some(3)));
        assert_eq!(element_line(text, "joint", "b"), LineRef(None));
    }

    #[test]
    fn rpy_is_fixed_axis_roll_pitch_yaw() {
        // yaw of 90 degrees turns x into y
        let p = pose_from_xyz_rpy([0.0; 3], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let x = p.rotation * Vector3::x();
        assert!((x - Vector3::y()).norm() < 1e-15);
        // pitch of 90 degrees turns z into x
        let p = pose_from_xyz_rpy([0.0; 3], [0.0, std::f64::consts::FRAC_PI_2, 0.0]);
        assert!((p.rotation * Vector3::z() - Vector3::x()).norm() < 1e-15);
    }
}
