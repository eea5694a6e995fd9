//! URDF text ⇒ `Robot`: parsed by urdf-rs after the document checks, then every link,
//! joint, limit, inertial and collision shape checked and indexed, the two chains found
//! from the rail to the named tips and compiled for forward kinematics.

use std::path::{Path, PathBuf};

use rapier3d::na::{Matrix3, SymmetricEigen, Unit, Vector3};
use rapier3d_urdf::urdf_rs;

use crate::io::error::{LineRef, RobotError};
use crate::robot::chain::Chains;
use crate::robot::description::Robot;
use crate::robot::tree::*;
use crate::robot::urdf_document::DocumentCheck;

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

/// The URDF's tree, by URDF link indices.
struct Tree {
    /// Each link's parent joint (URDF indices); `None` for the root.
    parent_joint: Vec<Option<usize>>,
    /// URDF link indices in tree order, breadth first from the root.
    order: Vec<usize>,
    /// Each URDF link's index in tree order.
    new_index: Vec<usize>,
}

/// The rail, the tips and the chains between them, by URDF indices.
struct Arms {
    rail_old: usize,
    tips_old: [usize; 2],
    /// Joints from the root to each tip.
    chains_old: [Vec<usize>; 2],
    /// How many joints the two chains share from the root.
    shared_len: usize,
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
        self.check_names()?;
        let tree = self.tree()?;
        let arms = self.arms(&tree)?;
        let (mut joints, joint_new_index) = self.joints(&tree, &arms)?;
        let (dofs, rail) = self.dofs(&arms, &joint_new_index, &mut joints)?;
        let links = self.links(&tree, &joint_new_index, &joints, &dofs)?;

        // chains compiled for fast forward kinematics
        let Arms { tips_old, chains_old, shared_len, .. } = arms;
        let tips = [tree.new_index[tips_old[0]], tree.new_index[tips_old[1]]];
        let chain_joints: [Vec<&Joint>; 2] =
            chains_old.map(|c| c.iter().map(|&j| &joints[joint_new_index[j]]).collect());
        let chain_dofs = chain_joints.clone().map(|c| c.iter().filter_map(|j| j.dof).collect());
        let chains = Chains::compile([&chain_joints[0], &chain_joints[1]], shared_len);
        let drums = [self.drum(&urdf.links[tips_old[0]])?, self.drum(&urdf.links[tips_old[1]])?];

        Ok(Robot {
            name: urdf.name.clone(),
            file: self.file(),
            links,
            joints,
            dofs,
            rail,
            tips,
            drums,
            chain_dofs,
            chains,
            urdf: urdf.clone(),
        })
    }

    /// The cutting drum of a tip link, as an index into its collision shapes: the one
    /// named `drum`, else its only cylinder centred on the link origin (the head centre),
    /// else none (the head cannot cut). A drum must be a cylinder.
    fn drum(&self, tip: &urdf_rs::Link) -> Result<Option<usize>, RobotError> {
        let line = self.link_line(&tip.name);
        let named: Vec<usize> =
            (0..tip.collision.len()).filter(|&k| tip.collision[k].name.as_deref() == Some(DRUM)).collect();
        let cylinder = |k: usize| matches!(tip.collision[k].geometry, urdf_rs::Geometry::Cylinder { .. });
        match named.as_slice() {
            [] => {
                let centred: Vec<usize> = (0..tip.collision.len())
                    .filter(|&k| cylinder(k) && tip.collision[k].origin.xyz.0.iter().all(|&v| v == 0.0))
                    .collect();
                Ok((centred.len() == 1).then(|| centred[0]))
            }
            [k] if cylinder(*k) => Ok(Some(*k)),
            [k] => Err(self.invalid(
                line,
                format!("link `{}` <collision> {} named `{DRUM}`", tip.name, k + 1),
                "the cutting drum must be a cylinder".into(),
            )),
            _ => Err(self.invalid(
                line,
                format!("link `{}`", tip.name),
                format!("{} collision shapes are named `{DRUM}`; name one, the cutting drum", named.len()),
            )),
        }
    }

    /// Link names and joint names are each unique, and there is a link.
    fn check_names(&self) -> Result<(), RobotError> {
        let urdf = self.urdf;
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
        Ok(())
    }

    /// The tree: one parent joint per link, one root, all links reachable; and the
    /// links' tree order, breadth first from the root.
    fn tree(&self) -> Result<Tree, RobotError> {
        let urdf = self.urdf;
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
        Ok(Tree { parent_joint, order, new_index })
    }

    /// The rail and the tips the user named, and the two chains of joints from the root
    /// to the tips, which must share the prismatic rail and nothing past their branch.
    fn arms(&self, tree: &Tree) -> Result<Arms, RobotError> {
        let urdf = self.urdf;
        let link_of = |name: &str| urdf.links.iter().position(|l| l.name == name);
        let parent_joint = &tree.parent_joint;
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
        Ok(Arms { rail_old, tips_old, chains_old, shared_len })
    }

    /// The joints, in the order of their child links, each checked; and the new index of
    /// every URDF joint.
    fn joints(&self, tree: &Tree, arms: &Arms) -> Result<(Vec<Joint>, Vec<usize>), RobotError> {
        let urdf = self.urdf;
        let link_of = |name: &str| urdf.links.iter().position(|l| l.name == name);
        let Tree { parent_joint, order, new_index } = tree;
        let Arms { tips_old, chains_old, .. } = arms;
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
                return Err(self.off_chain(j, parent_joint, chains_old, tips_old));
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
        Ok((joints, joint_new_index))
    }

    /// The degrees of freedom in column order: shared, then left, then right; and the
    /// rail's column.
    fn dofs(
        &self,
        arms: &Arms,
        joint_new_index: &[usize],
        joints: &mut [Joint],
    ) -> Result<(Vec<Dof>, usize), RobotError> {
        let urdf = self.urdf;
        let Arms { rail_old, tips_old, chains_old, shared_len } = arms;
        let shared_len = *shared_len;
        let mut dofs = Vec::new();
        let mut add_dofs = |chain: &[usize], arm: Option<Arm>, joints: &mut [Joint]| {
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
        add_dofs(&chains_old[0][..shared_len], None, joints);
        add_dofs(&chains_old[0][shared_len..], Some(Arm::Left), joints);
        add_dofs(&chains_old[1][shared_len..], Some(Arm::Right), joints);
        let rail = joints[joint_new_index[*rail_old]].dof.expect("the rail is prismatic");
        for (arm, chain) in Arm::BOTH.iter().zip(chains_old.iter()) {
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
        Ok((dofs, rail))
    }

    /// The links, in tree order, with the arm each belongs to and whether anything moves
    /// them (which decides whether they need mass).
    fn links(
        &self,
        tree: &Tree,
        joint_new_index: &[usize],
        joints: &[Joint],
        dofs: &[Dof],
    ) -> Result<Vec<Link>, RobotError> {
        let urdf = self.urdf;
        let Tree { parent_joint, order, .. } = tree;
        let mut links: Vec<Link> = Vec::with_capacity(order.len());
        let mut moved = Vec::with_capacity(order.len());
        for &old in order {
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
        Ok(links)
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

/// The name that marks a tip link's collision shape as its cutting drum.
pub const DRUM: &str = "drum";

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

    #[test]
    fn element_line_finds_the_named_element_only() {
        let text = "<robot>\n<link name=\"a\"/>\n<joint name=\"a\" type=\"fixed\">\n</joint>\n";
        assert_eq!(element_line(text, "link", "a"), LineRef(Some(2)));
        assert_eq!(element_line(text, "joint", "a"), LineRef(Some(3)));
        assert_eq!(element_line(text, "joint", "b"), LineRef(None));
    }
}
