//! URDF text ⇒ checked: the parts of a URDF document that urdf-rs would refuse
//! without a place, or accept although the robot cannot be simulated, each reported
//! with its line and column, the element and attribute, and the link or joint.

use std::path::Path;

use crate::io::error::RobotError;
use crate::na::{Matrix3, SymmetricEigen};

/// Largest link mass accepted, kg. The physics runs in single precision. Far beyond any
/// machine: a link of 1e12 kg still loads, and its run stops with the cause (the drives
/// cannot hold it, `tests/fixtures/urdf/heavy_booms.urdf`), while heavier ones (1e20,
/// 1e38 kg) made the solver return a run that looked nominal, and 1e39 kg is infinite
/// in single precision.
pub const MAX_MASS: f64 = 1e12;
/// Largest principal moment of inertia accepted, kg·m².
pub const MAX_INERTIA: f64 = 1e9;
/// Largest magnitude of a length accepted: origin coordinates, shape sizes, the
/// position limits, m (rad for angular limits).
pub const MAX_LENGTH: f64 = 1e4;
/// Largest effort (N, N·m), velocity limit (m/s, rad/s), damping and friction accepted.
pub const MAX_LOAD: f64 = 1e12;

/// Why there are bounds at all, for the messages.
const SINGLE_PRECISION: &str =
    "the physics runs in single precision (about 7 significant digits, nothing beyond 3.4e38)";

/// The joint types of the URDF specification (urdf-rs also reads `spherical`, which the
/// loader refuses later with the joint's place).
const JOINT_TYPES: [&str; 7] = ["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "spherical"];

/// The shapes a `<geometry>` may hold.
const SHAPES: &str =
    "<box size>, <cylinder radius length>, <capsule radius length>, <sphere radius> or <mesh filename>";

/// A bound on a value, with its unit and what it is, for the messages.
struct Bound<'s> {
    max: f64,
    unit: &'s str,
    what: &'s str,
}

type XmlNode<'a, 'input> = roxmltree::Node<'a, 'input>;

/// Checks the parts of a URDF document that urdf-rs would refuse without a place, or
/// accept although the robot cannot be simulated: every number the URDF defines is a
/// number (the right count of them, within the physics' range), every required
/// attribute and element is there and given once, joint types are known, geometries
/// hold one shape, and there is no `<mimic>`. The first problem is reported with its
/// line and column, the element and attribute, and the link or joint it belongs to.
pub(crate) struct DocumentCheck<'a, 'input> {
    document: &'a roxmltree::Document<'input>,
    file: &'a Path,
    /// URDF 1.1 and later read `<origin quat_xyzw>`.
    quaternions: bool,
}

impl<'a, 'input> DocumentCheck<'a, 'input> {
    pub(crate) fn run(document: &'a roxmltree::Document<'input>, file: &'a Path) -> Result<(), RobotError> {
        let robot = document.root_element();
        let version = robot
            .attribute("version")
            .and_then(|v| {
                let (major, minor) = v.trim().split_once('.')?;
                Some((major.parse::<u32>().ok()?, minor.parse::<u32>().ok()?))
            })
            .unwrap_or((1, 0));
        let check = DocumentCheck { document, file, quaternions: version >= (1, 1) };
        for node in robot.children().filter(|n| n.is_element()) {
            match node.tag_name().name() {
                "link" => check.link(node)?,
                "joint" => check.joint(node)?,
                "material" => check.material(node, "robot")?,
                _ => {}
            }
        }
        Ok(())
    }

    /// An error at byte `pos` of the text.
    fn error_at(&self, pos: usize, owner: &str, element: String, problem: String) -> RobotError {
        let place = self.document.text_pos_at(pos);
        RobotError::Malformed {
            file: self.file.to_path_buf(),
            line: place.row as usize,
            column: place.col as usize,
            owner: owner.to_string(),
            element,
            problem,
        }
    }

    /// An error about a whole element, placed at its start.
    fn element_error(&self, node: XmlNode, owner: &str, problem: String) -> RobotError {
        self.error_at(node.range().start, owner, format!("<{}>", node.tag_name().name()), problem)
    }

    /// An error about one attribute, placed at it and quoting it.
    fn attribute_error(&self, node: XmlNode, name: &str, owner: &str, problem: String) -> RobotError {
        let attribute = node.attributes().find(|a| a.name() == name);
        let pos = attribute.as_ref().map_or(node.range().start, |a| a.range().start);
        let text = attribute.map_or("", |a| a.value());
        self.error_at(pos, owner, format!("<{} {name}=\"{text}\">", node.tag_name().name()), problem)
    }

    fn children(&self, node: XmlNode<'a, 'input>, tag: &str) -> Vec<XmlNode<'a, 'input>> {
        node.children().filter(|c| c.is_element() && c.tag_name().name() == tag).collect()
    }

    /// The `<tag>` child of `node`, refusing a second one.
    fn at_most_one(
        &self,
        node: XmlNode<'a, 'input>,
        tag: &str,
        owner: &str,
    ) -> Result<Option<XmlNode<'a, 'input>>, RobotError> {
        let found = self.children(node, tag);
        let first = found.first().copied();
        if let Some(&second) = found.get(1) {
            return Err(self.element_error(
                second,
                owner,
                format!("a second <{tag}> in this <{}>; give it once", node.tag_name().name()),
            ));
        }
        Ok(first)
    }

    /// The one `<tag>` child of `node`; `what` says what it is for.
    fn exactly_one(
        &self,
        node: XmlNode<'a, 'input>,
        tag: &str,
        owner: &str,
        what: &str,
    ) -> Result<XmlNode<'a, 'input>, RobotError> {
        self.at_most_one(node, tag, owner)?
            .ok_or_else(|| self.element_error(node, owner, format!("it has no <{tag}>; give exactly one ({what})")))
    }

    /// A required attribute that is not a number (its text is free).
    fn required_text(&self, node: XmlNode, name: &str, owner: &str, example: &str) -> Result<(), RobotError> {
        match node.attribute(name) {
            Some(v) if !v.trim().is_empty() => Ok(()),
            Some(_) => {
                Err(self.attribute_error(node, name, owner, format!("{name} is empty; give it, e.g. {example}")))
            }
            None => {
                Err(self.element_error(node, owner, format!("it has no {name} attribute; give it, e.g. {example}")))
            }
        }
    }

    /// The numbers of attribute `name`: `count` of them, separated by spaces. `meaning`
    /// says what they are and `example` shows a valid attribute. `None` if it is absent
    /// and not `required`.
    #[allow(clippy::too_many_arguments)] // each is a different part of the message
    fn numbers(
        &self,
        node: XmlNode,
        name: &str,
        count: usize,
        required: bool,
        owner: &str,
        meaning: &str,
        example: &str,
    ) -> Result<Option<Vec<f64>>, RobotError> {
        let Some(text) = node.attribute(name) else {
            if required {
                return Err(self.element_error(
                    node,
                    owner,
                    format!("it has no {name} attribute; give {meaning}, e.g. {example}"),
                ));
            }
            return Ok(None);
        };
        let tokens: Vec<&str> = text.split_whitespace().collect();
        let mut values = Vec::with_capacity(tokens.len());
        for token in &tokens {
            match token.parse::<f64>() {
                Ok(v) => values.push(v),
                Err(_) => {
                    let what = if count == 1 {
                        "is not a number".to_string()
                    } else {
                        format!("holds `{token}`, which is not a number")
                    };
                    return Err(self.attribute_error(
                        node,
                        name,
                        owner,
                        format!("{name} {what}; give {meaning}, e.g. {example}"),
                    ));
                }
            }
        }
        if values.len() != count {
            let found = match values.len() {
                0 => "no number".to_string(),
                1 => "1 number".to_string(),
                n => format!("{n} numbers"),
            };
            let expected = if count == 1 { "one number".to_string() } else { format!("{count} numbers") };
            return Err(self.attribute_error(
                node,
                name,
                owner,
                format!("{name} has {found}; give {expected}, {meaning}, e.g. {example}"),
            ));
        }
        Ok(Some(values))
    }

    /// One number of attribute `name`; see `numbers`.
    fn number(
        &self,
        node: XmlNode,
        name: &str,
        required: bool,
        owner: &str,
        meaning: &str,
        example: &str,
    ) -> Result<Option<f64>, RobotError> {
        Ok(self.numbers(node, name, 1, required, owner, meaning, example)?.map(|v| v[0]))
    }

    /// Refuses a finite value of attribute `name` whose magnitude is above `max`
    /// (non-finite values are left to the loader, which names them as such).
    fn bounded(&self, node: XmlNode, name: &str, owner: &str, values: &[f64], bound: Bound) -> Result<(), RobotError> {
        let Bound { max, unit, what } = bound;
        if let Some(v) = values.iter().find(|v| v.is_finite() && v.abs() > max) {
            let unit = if unit.is_empty() { String::new() } else { format!(" {unit}") };
            return Err(self.attribute_error(
                node,
                name,
                owner,
                format!(
                    "{v:e}{unit} is too large for {what}: {SINGLE_PRECISION}, so at most {max:e}{unit}; check the units and the exponent"
                ),
            ));
        }
        Ok(())
    }

    fn origin(&self, parent: XmlNode<'a, 'input>, owner: &str) -> Result<(), RobotError> {
        let Some(node) = self.at_most_one(parent, "origin", owner)? else { return Ok(()) };
        if let Some(xyz) = self.numbers(node, "xyz", 3, false, owner, "x y z in m", "xyz=\"0 0 0\"")? {
            self.bounded(node, "xyz", owner, &xyz, Bound { max: MAX_LENGTH, unit: "m", what: "an origin coordinate" })?;
        }
        let rpy = self.numbers(node, "rpy", 3, false, owner, "roll pitch yaw in rad", "rpy=\"0 0 0\"")?;
        if self.quaternions && node.attribute("quat_xyzw").is_some() {
            self.numbers(node, "quat_xyzw", 4, false, owner, "a quaternion x y z w", "quat_xyzw=\"0 0 0 1\"")?;
            if rpy.is_some() {
                return Err(self.attribute_error(
                    node,
                    "quat_xyzw",
                    owner,
                    "both rpy and quat_xyzw give the orientation; keep one".into(),
                ));
            }
        }
        Ok(())
    }

    fn link(&self, node: XmlNode<'a, 'input>) -> Result<(), RobotError> {
        self.required_text(node, "name", "robot", "name=\"base\"")?;
        let owner = format!("link `{}`", node.attribute("name").unwrap_or_default());
        let owner = owner.as_str();
        if let Some(inertial) = self.at_most_one(node, "inertial", owner)? {
            self.origin(inertial, owner)?;
            let mass = self.exactly_one(inertial, "mass", owner, "the link's mass, e.g. <mass value=\"800\"/>")?;
            let value = self.number(mass, "value", true, owner, "the link's mass in kg", "value=\"800\"")?;
            self.bounded(
                mass,
                "value",
                owner,
                value.as_slice(),
                Bound { max: MAX_MASS, unit: "kg", what: "a link's mass" },
            )?;
            let inertia = self.exactly_one(
                inertial,
                "inertia",
                owner,
                "the inertia tensor, e.g. <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/>",
            )?;
            let mut tensor = [0.0; 6];
            for (k, name) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].iter().enumerate() {
                let example =
                    format!("{name}=\"{}\"", if name.chars().nth(1) == name.chars().nth(2) { "1" } else { "0" });
                let v = self.number(inertia, name, true, owner, "an inertia tensor entry in kg·m²", &example)?;
                tensor[k] = v.expect("required");
            }
            self.principal_moments(inertia, owner, tensor)?;
        }
        for visual in self.children(node, "visual") {
            let owner = format!("{owner}, <visual>");
            self.origin(visual, &owner)?;
            self.geometry(self.exactly_one(visual, "geometry", &owner, SHAPES)?, &owner)?;
            if let Some(material) = self.at_most_one(visual, "material", &owner)? {
                self.material(material, &owner)?;
            }
        }
        for (k, collision) in self.children(node, "collision").into_iter().enumerate() {
            let owner = format!("{owner}, <collision> {}", k + 1);
            self.origin(collision, &owner)?;
            self.geometry(self.exactly_one(collision, "geometry", &owner, SHAPES)?, &owner)?;
        }
        Ok(())
    }

    /// Refuses an inertia whose largest principal moment is above `MAX_INERTIA`.
    fn principal_moments(&self, node: XmlNode, owner: &str, t: [f64; 6]) -> Result<(), RobotError> {
        if t.iter().any(|v| !v.is_finite()) {
            return Ok(()); // named by the loader
        }
        // no principal moment is smaller than an entry's magnitude, so an entry above
        // the bound is named itself (and keeps the eigenvalues from overflowing)
        for (name, v) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].iter().zip(t) {
            self.bounded(node, name, owner, &[v], Bound { max: MAX_INERTIA, unit: "kg·m²", what: "an inertia" })?;
        }
        let [ixx, ixy, ixz, iyy, iyz, izz] = t;
        let largest = SymmetricEigen::new(Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz)).eigenvalues.max();
        if largest > MAX_INERTIA {
            return Err(self.element_error(
                node,
                owner,
                format!(
                    "its largest principal moment is {largest:e} kg·m²: {SINGLE_PRECISION}, so at most {MAX_INERTIA:e} kg·m²; check the units and the exponent"
                ),
            ));
        }
        Ok(())
    }

    fn geometry(&self, node: XmlNode, owner: &str) -> Result<(), RobotError> {
        let shapes: Vec<XmlNode> = node.children().filter(|c| c.is_element()).collect();
        let shape = match shapes.as_slice() {
            [] => {
                return Err(self.element_error(
                    node,
                    owner,
                    format!("it holds no shape; give exactly one of {SHAPES}"),
                ));
            }
            [one] => *one,
            [_, second, ..] => {
                let names: Vec<String> = shapes.iter().map(|s| format!("<{}>", s.tag_name().name())).collect();
                return Err(self.element_error(
                    *second,
                    owner,
                    format!("the <geometry> holds {} shapes ({}); give exactly one", shapes.len(), names.join(", ")),
                ));
            }
        };
        let length = |name: &str, example: &str| -> Result<(), RobotError> {
            let v = self.number(shape, name, true, owner, &format!("the {name} in m"), example)?;
            self.bounded(shape, name, owner, v.as_slice(), Bound { max: MAX_LENGTH, unit: "m", what: "a shape's size" })
        };
        match shape.tag_name().name() {
            "box" => {
                let size =
                    self.numbers(shape, "size", 3, true, owner, "the side lengths x y z in m", "size=\"1 0.5 0.5\"")?;
                self.bounded(
                    shape,
                    "size",
                    owner,
                    &size.expect("required"),
                    Bound { max: MAX_LENGTH, unit: "m", what: "a shape's size" },
                )?;
            }
            "cylinder" | "capsule" => {
                length("radius", "radius=\"0.5\"")?;
                length("length", "length=\"1\"")?;
            }
            "sphere" => length("radius", "radius=\"0.5\"")?,
            "mesh" => {
                self.required_text(shape, "filename", owner, "filename=\"package://robot/meshes/boom.stl\"")?;
                self.numbers(shape, "scale", 3, false, owner, "the scale factors x y z", "scale=\"1 1 1\"")?;
            }
            other => {
                return Err(self.element_error(
                    shape,
                    owner,
                    format!("<{other}> is not a URDF shape; give one of {SHAPES}"),
                ));
            }
        }
        Ok(())
    }

    fn material(&self, node: XmlNode<'a, 'input>, owner: &str) -> Result<(), RobotError> {
        self.required_text(node, "name", owner, "name=\"steel\"")?;
        let owner = format!("{owner}, material `{}`", node.attribute("name").unwrap_or_default());
        if let Some(color) = self.at_most_one(node, "color", &owner)? {
            self.numbers(color, "rgba", 4, true, &owner, "red green blue alpha in [0, 1]", "rgba=\"0.5 0.5 0.5 1\"")?;
        }
        if let Some(texture) = self.at_most_one(node, "texture", &owner)? {
            self.required_text(texture, "filename", &owner, "filename=\"steel.png\"")?;
        }
        Ok(())
    }

    fn joint(&self, node: XmlNode<'a, 'input>) -> Result<(), RobotError> {
        self.required_text(node, "name", "robot", "name=\"left_yaw\"")?;
        let owner = format!("joint `{}`", node.attribute("name").unwrap_or_default());
        let owner = owner.as_str();
        let kind = node.attribute("type");
        match kind {
            None => {
                return Err(self.element_error(
                    node,
                    owner,
                    "it has no type attribute; give one of revolute, continuous, prismatic, fixed, floating or planar"
                        .into(),
                ));
            }
            Some(t) if !JOINT_TYPES.contains(&t) => {
                let hint = match t.trim().to_ascii_lowercase().as_str() {
                    "hinge" | "rotational" | "rotary" | "pin" => " (a hinge is type=\"revolute\")",
                    "slider" | "sliding" | "linear" | "translational" | "telescopic" => {
                        " (a slider is type=\"prismatic\")"
                    }
                    "rigid" | "weld" | "welded" => " (a rigid connection is type=\"fixed\")",
                    _ => "",
                };
                return Err(self.attribute_error(
                    node,
                    "type",
                    owner,
                    format!(
                        "`{t}` is not a URDF joint type; give one of revolute, continuous, prismatic, fixed, floating or planar{hint}"
                    ),
                ));
            }
            Some(_) => {}
        }
        self.origin(node, owner)?;
        for (tag, example) in [("parent", "<parent link=\"carriage\"/>"), ("child", "<child link=\"left_turret\"/>")] {
            let link = self.exactly_one(
                node,
                tag,
                owner,
                &format!("every joint needs one parent and one child link, e.g. {example}"),
            )?;
            self.required_text(
                link,
                "link",
                owner,
                &format!("link=\"{}\"", if tag == "parent" { "carriage" } else { "left_turret" }),
            )?;
        }
        if let Some(axis) = self.at_most_one(node, "axis", owner)? {
            self.numbers(axis, "xyz", 3, true, owner, "the axis direction x y z", "xyz=\"0 0 1\"")?;
        }
        if let Some(limit) = self.at_most_one(node, "limit", owner)? {
            let unit = if kind == Some("prismatic") { "m" } else { "rad" };
            for (name, example) in [("lower", "lower=\"-1.57\""), ("upper", "upper=\"1.57\"")] {
                let v =
                    self.number(limit, name, false, owner, &format!("the {name} position limit in {unit}"), example)?;
                if kind != Some("continuous") {
                    self.bounded(
                        limit,
                        name,
                        owner,
                        v.as_slice(),
                        Bound { max: MAX_LENGTH, unit, what: "a position limit" },
                    )?;
                }
            }
            let effort = self.number(
                limit,
                "effort",
                false,
                owner,
                "the actuator's force (N) or torque (N·m)",
                "effort=\"100000\"",
            )?;
            self.bounded(
                limit,
                "effort",
                owner,
                effort.as_slice(),
                Bound { max: MAX_LOAD, unit: "N or N·m", what: "an effort limit" },
            )?;
            let velocity = self.number(
                limit,
                "velocity",
                true,
                owner,
                "the joint's top speed (m/s or rad/s)",
                "velocity=\"0.5\"",
            )?;
            self.bounded(
                limit,
                "velocity",
                owner,
                velocity.as_slice(),
                Bound { max: MAX_LOAD, unit: "m/s or rad/s", what: "a velocity limit" },
            )?;
        }
        if let Some(dynamics) = self.at_most_one(node, "dynamics", owner)? {
            for (name, example) in [("damping", "damping=\"0\""), ("friction", "friction=\"0\"")] {
                let v = self.number(dynamics, name, false, owner, &format!("the joint's {name}"), example)?;
                self.bounded(
                    dynamics,
                    name,
                    owner,
                    v.as_slice(),
                    Bound { max: MAX_LOAD, unit: "", what: &format!("a joint's {name}") },
                )?;
            }
        }
        if let Some(calibration) = self.at_most_one(node, "calibration", owner)? {
            for name in ["rising", "falling"] {
                self.number(calibration, name, false, owner, "a joint position", &format!("{name}=\"0\""))?;
            }
        }
        if let Some(safety) = self.at_most_one(node, "safety_controller", owner)? {
            for (name, required) in
                [("soft_lower_limit", false), ("soft_upper_limit", false), ("k_position", false), ("k_velocity", true)]
            {
                self.number(safety, name, required, owner, "one number", &format!("{name}=\"0\""))?;
            }
        }
        if let Some(&mimic) = self.children(node, "mimic").first() {
            return Err(self.element_error(
                mimic,
                owner,
                "mimic joints are not supported; drive the joint itself (remove the <mimic> and give it its own trajectory)"
                    .into(),
            ));
        }
        Ok(())
    }
}
