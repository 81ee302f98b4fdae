//! The 14-joint model (SPEC §1): finds shoulder, elbow, wrist, hip, knee and ankle on each side
//! of a rig by name aliases and structure; root and chest are the midpoints of the hips and of
//! the shoulders.
//!
//! Names are read case-insensitively, split on separators and camelCase, with namespace
//! (`mixamorig:`) and rig prefixes (`Bip01`, `CC_Base_`, HumanIK's `Character1_`) dropped and
//! the side marker (`Left`, `L`, `_l`, a leading `l` as in ASF `lfemur`) taken out. Twist, roll,
//! share, helper and end bones are never chosen. The elbow and the knee are found by name; the wrist (ankle) is the
//! nearest wrist-named (ankle-named) descendant of the elbow (knee), and the shoulder (hip) is
//! the nearest main ancestor of the elbow (knee). That settles `LeftShoulder`, which is a
//! clavicle in one convention and an upper arm in another: the shoulder joint is the parent of
//! the elbow joint.

use super::error::LoadErrorKind;
use super::skeleton::Skeleton;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, VecDeque};
use std::fmt;

/// The 14 joints of the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CanonicalJoint {
    Root,
    Chest,
    LShoulder,
    LElbow,
    LWrist,
    LHip,
    LKnee,
    LAnkle,
    RShoulder,
    RElbow,
    RWrist,
    RHip,
    RKnee,
    RAnkle,
}

impl CanonicalJoint {
    pub const ALL: [CanonicalJoint; 14] = [
        CanonicalJoint::Root,
        CanonicalJoint::Chest,
        CanonicalJoint::LShoulder,
        CanonicalJoint::LElbow,
        CanonicalJoint::LWrist,
        CanonicalJoint::LHip,
        CanonicalJoint::LKnee,
        CanonicalJoint::LAnkle,
        CanonicalJoint::RShoulder,
        CanonicalJoint::RElbow,
        CanonicalJoint::RWrist,
        CanonicalJoint::RHip,
        CanonicalJoint::RKnee,
        CanonicalJoint::RAnkle,
    ];

    /// The twelve limb joints that come from the rig (root and chest are derived).
    pub const LIMBS: [CanonicalJoint; 12] = [
        CanonicalJoint::LShoulder,
        CanonicalJoint::LElbow,
        CanonicalJoint::LWrist,
        CanonicalJoint::LHip,
        CanonicalJoint::LKnee,
        CanonicalJoint::LAnkle,
        CanonicalJoint::RShoulder,
        CanonicalJoint::RElbow,
        CanonicalJoint::RWrist,
        CanonicalJoint::RHip,
        CanonicalJoint::RKnee,
        CanonicalJoint::RAnkle,
    ];

    pub fn name(self) -> &'static str {
        match self {
            CanonicalJoint::Root => "root",
            CanonicalJoint::Chest => "chest",
            CanonicalJoint::LShoulder => "l_shoulder",
            CanonicalJoint::LElbow => "l_elbow",
            CanonicalJoint::LWrist => "l_wrist",
            CanonicalJoint::LHip => "l_hip",
            CanonicalJoint::LKnee => "l_knee",
            CanonicalJoint::LAnkle => "l_ankle",
            CanonicalJoint::RShoulder => "r_shoulder",
            CanonicalJoint::RElbow => "r_elbow",
            CanonicalJoint::RWrist => "r_wrist",
            CanonicalJoint::RHip => "r_hip",
            CanonicalJoint::RKnee => "r_knee",
            CanonicalJoint::RAnkle => "r_ankle",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|j| j.name() == name)
    }

    fn limb_index(self) -> Option<usize> {
        Self::LIMBS.iter().position(|&j| j == self)
    }
}

impl fmt::Display for CanonicalJoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Where a canonical joint comes from in the rig.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointSource {
    /// A joint of the rig.
    Joint(usize),
    /// The midpoint of two joints of the rig.
    Midpoint(usize, usize),
}

impl JointSource {
    /// Its position among a frame's joint positions (the origin for an index out of range).
    pub fn position(self, positions: &[glam::DVec3]) -> glam::DVec3 {
        let at = |i: usize| positions.get(i).copied().unwrap_or(glam::DVec3::ZERO);
        match self {
            JointSource::Joint(i) => at(i),
            JointSource::Midpoint(a, b) => (at(a) + at(b)) * 0.5,
        }
    }
}

/// The 14-joint model on one rig.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JointMapping {
    /// The rig joint of each of `CanonicalJoint::LIMBS`, in that order.
    limbs: [usize; 12],
    root: JointSource,
    chest: JointSource,
}

impl JointMapping {
    /// Where canonical `joint` is among a frame's joint positions.
    pub fn position(&self, joint: CanonicalJoint, positions: &[glam::DVec3]) -> glam::DVec3 {
        self.source(joint).position(positions)
    }

    pub fn source(&self, joint: CanonicalJoint) -> JointSource {
        match joint {
            CanonicalJoint::Root => self.root,
            CanonicalJoint::Chest => self.chest,
            other => JointSource::Joint(
                other
                    .limb_index()
                    .and_then(|i| self.limbs.get(i).copied())
                    .unwrap_or(0),
            ),
        }
    }

    /// Each canonical joint with the rig's name for it ("midpoint(A, B)" for root and chest).
    pub fn describe(&self, skeleton: &Skeleton) -> Vec<(CanonicalJoint, String)> {
        let name = |i: usize| {
            skeleton
                .joints
                .get(i)
                .map(|j| j.name.clone())
                .unwrap_or_default()
        };
        CanonicalJoint::ALL
            .iter()
            .map(|&joint| {
                let text = match self.source(joint) {
                    JointSource::Joint(i) => name(i),
                    JointSource::Midpoint(a, b) => format!("midpoint({}, {})", name(a), name(b)),
                };
                (joint, text)
            })
            .collect()
    }
}

/// A user's mapping: canonical joint name -> the rig's joint name (SPEC §1).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct UserMapping(pub BTreeMap<String, String>);

impl UserMapping {
    /// Reads a mapping from TOML or JSON text (JSON when it starts with '{').
    pub fn parse(text: &str) -> Result<Self, LoadErrorKind> {
        let map: BTreeMap<String, String> = if text.trim_start().starts_with('{') {
            serde_json::from_str(text).map_err(|e| LoadErrorKind::MappingFile(e.to_string()))?
        } else {
            toml::from_str(text).map_err(|e| LoadErrorKind::MappingFile(e.to_string()))?
        };
        for key in map.keys() {
            if CanonicalJoint::from_name(key).is_none() {
                let names: Vec<&str> = CanonicalJoint::ALL.iter().map(|j| j.name()).collect();
                return Err(LoadErrorKind::MappingFile(format!(
                    "unknown canonical joint {key}; expected one of {}",
                    names.join(", ")
                )));
            }
        }
        Ok(Self(map))
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    Left,
    Right,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Shoulder,
    Elbow,
    Wrist,
    Hip,
    Knee,
    Ankle,
    Other,
}

/// A joint name read as (side, base word, auxiliary?).
#[derive(Debug, Clone, PartialEq, Eq)]
struct NameParts {
    side: Option<Side>,
    base: String,
    auxiliary: bool,
}

#[rustfmt::skip]
const PREFIX_TOKENS: [&str; 8] = [
    "bip01", "bip001", "bip", "cc", "base", "def", "org", "mixamorig",
];
#[rustfmt::skip]
const AUXILIARY_WORDS: [&str; 10] = [
    "twist", "roll", "share", "helper", "nub", "end", "corrective", "aux", "pole", "target",
];
const WRIST_WORDS: [&str; 2] = ["hand", "wrist"];
const ELBOW_WORDS: [&str; 5] = ["forearm", "lowerarm", "elbow", "radius", "lowarm"];
const KNEE_WORDS: [&str; 7] = ["knee", "leg", "lowerleg", "calf", "shin", "tibia", "lowleg"];
const ANKLE_WORDS: [&str; 2] = ["foot", "ankle"];
const SHOULDER_WORDS: [&str; 5] = ["upperarm", "arm", "shoulder", "humerus", "uparm"];
const HIP_WORDS: [&str; 5] = ["upleg", "upperleg", "thigh", "hip", "femur"];
/// Words that may follow a glued side letter (`lfemur`, `rhipjoint`).
const GLUED_WORDS: [&str; 24] = [
    "hand", "wrist", "forearm", "lowerarm", "elbow", "radius", "knee", "leg", "lowerleg", "calf",
    "shin", "tibia", "foot", "ankle", "femur", "humerus", "clavicle", "collar", "hipjoint",
    "thigh", "toes", "fingers", "thumb", "shoulder",
];

/// Splits a name into lower-case words on separators and camelCase boundaries, where an
/// upper-case run ends before its last letter if a lower-case one follows (`LHipJoint` ->
/// l, hip, joint).
fn words(name: &str) -> Vec<String> {
    let chars: Vec<char> = name.chars().collect();
    let mut out = Vec::new();
    let mut current = String::new();
    for (i, &c) in chars.iter().enumerate() {
        if !c.is_alphanumeric() {
            if !current.is_empty() {
                out.push(std::mem::take(&mut current));
            }
            continue;
        }
        let previous = i.checked_sub(1).and_then(|p| chars.get(p)).copied();
        let next = chars.get(i + 1).copied();
        let boundary = c.is_uppercase()
            && !current.is_empty()
            && previous.is_some_and(|p| {
                p.is_lowercase()
                    || p.is_ascii_digit()
                    || (p.is_uppercase() && next.is_some_and(char::is_lowercase))
            });
        if boundary {
            out.push(std::mem::take(&mut current));
        }
        current.extend(c.to_lowercase());
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// HumanIK's character prefix (`Character1_LeftUpLeg` in Maya's and MotionBuilder's files).
fn is_character_prefix(token: &str) -> bool {
    token
        .strip_prefix("character")
        .is_some_and(|rest| !rest.is_empty() && rest.bytes().all(|b| b.is_ascii_digit()))
}

fn read_name(name: &str) -> NameParts {
    // Namespace prefixes such as `mixamorig:` end at the last colon.
    let local = name.rsplit(':').next().unwrap_or(name);
    let mut tokens: Vec<String> = words(local)
        .into_iter()
        .filter(|t| !PREFIX_TOKENS.contains(&t.as_str()) && !is_character_prefix(t))
        .collect();
    let mut side = None;
    if let Some(pos) = tokens
        .iter()
        .position(|t| matches!(t.as_str(), "l" | "left" | "r" | "right"))
    {
        side = Some(if tokens[pos].starts_with('l') {
            Side::Left
        } else {
            Side::Right
        });
        tokens.remove(pos);
    } else {
        for token in tokens.iter_mut() {
            for (marker, marker_side) in [
                ("left", Side::Left),
                ("right", Side::Right),
                ("l", Side::Left),
                ("r", Side::Right),
            ] {
                if let Some(rest) = token.strip_prefix(marker) {
                    let glued_ok = marker.len() > 1 && !rest.is_empty()
                        || GLUED_WORDS.iter().any(|w| rest.starts_with(w));
                    if glued_ok {
                        side = Some(marker_side);
                        *token = rest.to_string();
                        break;
                    }
                }
            }
            if side.is_some() {
                break;
            }
        }
    }
    let base: String = tokens.concat();
    let auxiliary = AUXILIARY_WORDS.iter().any(|w| base.contains(w))
        || tokens.iter().any(|t| t == "ik" || t == "fk");
    NameParts {
        side,
        base: base
            .trim_end_matches(|c: char| c.is_ascii_digit())
            .to_string(),
        auxiliary,
    }
}

fn role(base: &str) -> Role {
    let is = |list: &[&str]| list.contains(&base);
    if is(&ELBOW_WORDS) {
        Role::Elbow
    } else if is(&WRIST_WORDS) {
        Role::Wrist
    } else if is(&KNEE_WORDS) {
        Role::Knee
    } else if is(&ANKLE_WORDS) {
        Role::Ankle
    } else if is(&SHOULDER_WORDS) {
        Role::Shoulder
    } else if is(&HIP_WORDS) {
        Role::Hip
    } else {
        Role::Other
    }
}

struct Rig<'a> {
    skeleton: &'a Skeleton,
    parts: Vec<NameParts>,
    children: Vec<Vec<usize>>,
    depths: Vec<usize>,
}

impl Rig<'_> {
    fn is_main(&self, joint: usize) -> bool {
        let end_site = self.skeleton.joints.get(joint).is_none_or(|j| j.end_site);
        !end_site && self.parts.get(joint).is_some_and(|p| !p.auxiliary)
    }

    /// The shallowest main joint with this role on this side.
    fn by_role(&self, side: Side, wanted: Role) -> Option<usize> {
        (0..self.parts.len())
            .filter(|&j| self.is_main(j))
            .filter(|&j| {
                self.parts
                    .get(j)
                    .is_some_and(|p| p.side == Some(side) && role(&p.base) == wanted)
            })
            .min_by_key(|&j| self.depths.get(j).copied().unwrap_or(usize::MAX))
    }

    /// The nearest main ancestor.
    fn main_parent(&self, joint: usize) -> Option<usize> {
        let mut current = self.skeleton.joints.get(joint).and_then(|j| j.parent);
        while let Some(index) = current {
            if self.is_main(index) {
                return Some(index);
            }
            current = self.skeleton.joints.get(index).and_then(|j| j.parent);
        }
        None
    }

    /// The nearest main descendant with the role, else the first main child.
    fn main_descendant(&self, joint: usize, wanted: Role) -> Option<usize> {
        let mut queue: VecDeque<usize> =
            self.children.get(joint).cloned().unwrap_or_default().into();
        let mut first_main = None;
        while let Some(index) = queue.pop_front() {
            if self.is_main(index) {
                if self
                    .parts
                    .get(index)
                    .is_some_and(|p| role(&p.base) == wanted)
                {
                    return Some(index);
                }
                first_main.get_or_insert(index);
            }
            if let Some(kids) = self.children.get(index) {
                queue.extend(kids.iter().copied());
            }
        }
        first_main
    }

    fn side_of(&self, joint: usize) -> Option<Side> {
        self.parts.get(joint).and_then(|p| p.side)
    }

    fn role_of(&self, joint: usize) -> Role {
        self.parts.get(joint).map_or(Role::Other, |p| role(&p.base))
    }

    /// (upper, middle, lower) of one limb: shoulder/elbow/wrist or hip/knee/ankle. The middle
    /// joint is found by name, else as the parent of a lower joint that is not itself named as
    /// an upper joint; the upper joint is its nearest main ancestor and must be on the same side
    /// (so a trunk joint is never taken for a hip); the lower joint its nearest descendant named
    /// as one, not on the other side.
    fn limb(&self, side: Side, upper: Role, middle: Role, lower: Role) -> [Option<usize>; 3] {
        let mid = self.by_role(side, middle).or_else(|| {
            self.by_role(side, lower)
                .and_then(|l| self.main_parent(l))
                .filter(|&m| self.side_of(m) == Some(side) && self.role_of(m) != upper)
        });
        let Some(mid) = mid else {
            return [self.by_role(side, upper), None, self.by_role(side, lower)];
        };
        let up = self
            .main_parent(mid)
            .filter(|&u| self.side_of(u) == Some(side));
        let low = self
            .main_descendant(mid, lower)
            .filter(|&l| self.side_of(l).is_none_or(|s| s == side));
        [up, Some(mid), low]
    }
}

/// Finds the 14-joint model on a rig, or lists what is missing.
pub fn map_joints(
    skeleton: &Skeleton,
    user: Option<&UserMapping>,
) -> Result<JointMapping, LoadErrorKind> {
    let mut found: BTreeMap<CanonicalJoint, usize> = BTreeMap::new();
    let mut root = None;
    let mut chest = None;
    if let Some(user) = user {
        for (canonical, rig_name) in &user.0 {
            let Some(joint) = CanonicalJoint::from_name(canonical) else {
                continue;
            };
            let Some(index) = skeleton.find(rig_name) else {
                return Err(LoadErrorKind::MappedJointMissing {
                    name: rig_name.clone(),
                    joints: skeleton.joint_names(),
                });
            };
            match joint {
                CanonicalJoint::Root => root = Some(JointSource::Joint(index)),
                CanonicalJoint::Chest => chest = Some(JointSource::Joint(index)),
                limb => {
                    found.insert(limb, index);
                }
            }
        }
    } else {
        let rig = Rig {
            skeleton,
            parts: skeleton.joints.iter().map(|j| read_name(&j.name)).collect(),
            children: skeleton.children(),
            depths: skeleton.depths(),
        };
        use CanonicalJoint as C;
        for (side, arm, leg) in [
            (
                Side::Left,
                [C::LShoulder, C::LElbow, C::LWrist],
                [C::LHip, C::LKnee, C::LAnkle],
            ),
            (
                Side::Right,
                [C::RShoulder, C::RElbow, C::RWrist],
                [C::RHip, C::RKnee, C::RAnkle],
            ),
        ] {
            for (canonical, joint) in
                arm.iter()
                    .zip(rig.limb(side, Role::Shoulder, Role::Elbow, Role::Wrist))
            {
                if let Some(j) = joint {
                    found.insert(*canonical, j);
                }
            }
            for (canonical, joint) in
                leg.iter()
                    .zip(rig.limb(side, Role::Hip, Role::Knee, Role::Ankle))
            {
                if let Some(j) = joint {
                    found.insert(*canonical, j);
                }
            }
        }
    }
    let missing: Vec<String> = CanonicalJoint::LIMBS
        .iter()
        .filter(|j| !found.contains_key(j))
        .map(|j| j.name().to_string())
        .collect();
    if !missing.is_empty() {
        return Err(LoadErrorKind::IncompleteMapping {
            missing,
            joints: skeleton.joint_names(),
        });
    }
    let mut limbs = [0usize; 12];
    for (slot, joint) in limbs.iter_mut().zip(CanonicalJoint::LIMBS) {
        *slot = found.get(&joint).copied().unwrap_or(0);
    }
    let get = |j: CanonicalJoint| found.get(&j).copied().unwrap_or(0);
    Ok(JointMapping {
        root: root.unwrap_or(JointSource::Midpoint(
            get(CanonicalJoint::LHip),
            get(CanonicalJoint::RHip),
        )),
        chest: chest.unwrap_or(JointSource::Midpoint(
            get(CanonicalJoint::LShoulder),
            get(CanonicalJoint::RShoulder),
        )),
        limbs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_read_across_conventions() {
        let cases = [
            ("mixamorig:LeftForeArm", Some(Side::Left), "forearm", false),
            ("LowerArm_L", Some(Side::Left), "lowerarm", false),
            ("Bip01 R Calf", Some(Side::Right), "calf", false),
            (
                "CC_Base_L_ForearmTwist01",
                Some(Side::Left),
                "forearmtwist",
                true,
            ),
            ("lfemur", Some(Side::Left), "femur", false),
            ("rtibia", Some(Side::Right), "tibia", false),
            ("LHipJoint", Some(Side::Left), "hipjoint", false),
            ("lowerback", None, "lowerback", false),
            ("LeftHandEnd", Some(Side::Left), "handend", true),
            ("RightUpLeg", Some(Side::Right), "upleg", false),
            ("upperarm.R", Some(Side::Right), "upperarm", false),
            ("Bip01 L Forearm", Some(Side::Left), "forearm", false),
            ("LForeArm", Some(Side::Left), "forearm", false),
            ("RFingers", Some(Side::Right), "fingers", false),
            ("HIPS", None, "hips", false),
            ("Character1_LeftUpLeg", Some(Side::Left), "upleg", false),
            (
                "Character12_RightForeArm",
                Some(Side::Right),
                "forearm",
                false,
            ),
            ("thigh_l", Some(Side::Left), "thigh", false),
            ("lowerarm_r", Some(Side::Right), "lowerarm", false),
        ];
        for (name, side, base, aux) in cases {
            let parts = read_name(name);
            assert_eq!(
                (parts.side, parts.base.as_str(), parts.auxiliary),
                (side, base, aux),
                "{name}"
            );
        }
    }
}
