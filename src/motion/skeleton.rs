//! A rig as a tree of joints with animation channels, shared by every file format.

use glam::{DQuat, DVec3};

/// One animation channel of a joint: a translation or a rotation about one axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    Xposition,
    Yposition,
    Zposition,
    Xrotation,
    Yrotation,
    Zrotation,
}

impl Channel {
    /// The BVH spelling of the channel.
    pub fn bvh_name(self) -> &'static str {
        match self {
            Channel::Xposition => "Xposition",
            Channel::Yposition => "Yposition",
            Channel::Zposition => "Zposition",
            Channel::Xrotation => "Xrotation",
            Channel::Yrotation => "Yrotation",
            Channel::Zrotation => "Zrotation",
        }
    }

    /// Reads a BVH channel name, case-insensitively.
    pub fn from_bvh_name(name: &str) -> Option<Self> {
        const ALL: [Channel; 6] = [
            Channel::Xposition,
            Channel::Yposition,
            Channel::Zposition,
            Channel::Xrotation,
            Channel::Yrotation,
            Channel::Zrotation,
        ];
        ALL.into_iter()
            .find(|c| c.bvh_name().eq_ignore_ascii_case(name))
    }

    pub fn is_rotation(self) -> bool {
        matches!(
            self,
            Channel::Xrotation | Channel::Yrotation | Channel::Zrotation
        )
    }

    /// The rotation by `angle_rad` about this channel's axis (identity for positions).
    pub fn rotation(self, angle_rad: f64) -> DQuat {
        match self {
            Channel::Xrotation => DQuat::from_rotation_x(angle_rad),
            Channel::Yrotation => DQuat::from_rotation_y(angle_rad),
            Channel::Zrotation => DQuat::from_rotation_z(angle_rad),
            _ => DQuat::IDENTITY,
        }
    }
}

/// A joint of the rig.
///
/// Its local transform in a frame is `T(translation) * pre * R * post`, with R the product of
/// its rotation channels taken in `rotation_order` (outermost first) and the translation its
/// position channels where it has them, which replace the OFFSET (SPEC §1), else `offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub parent: Option<usize>,
    /// Rest offset from the parent joint, in the parent's frame.
    pub offset: DVec3,
    /// Channels in the order their values appear in a frame.
    pub channels: Vec<Channel>,
    /// Indices into `channels` of the rotations, in product order (outermost first).
    pub rotation_order: Vec<usize>,
    /// Index of this joint's first value in a frame.
    pub first_value: usize,
    /// Fixed rotation before the channels (the Acclaim axis C; identity for BVH).
    pub pre: DQuat,
    /// Fixed rotation after the channels (C^-1 for Acclaim; identity for BVH).
    pub post: DQuat,
    /// An End Site (BVH) or a leaf bone's end (Acclaim): a point with no channels.
    pub end_site: bool,
}

/// The joints of a rig, parents always before their children.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Skeleton {
    pub joints: Vec<Joint>,
    /// Values per frame: the sum of every joint's channels.
    pub values_per_frame: usize,
}

impl Skeleton {
    /// The index of the joint with this exact name.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The names of the joints that are not end sites, in file order.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints
            .iter()
            .filter(|j| !j.end_site)
            .map(|j| j.name.clone())
            .collect()
    }

    /// The children of each joint.
    pub fn children(&self) -> Vec<Vec<usize>> {
        let mut children = vec![Vec::new(); self.joints.len()];
        for (index, joint) in self.joints.iter().enumerate() {
            if let Some(parent) = joint.parent
                && let Some(list) = children.get_mut(parent)
            {
                list.push(index);
            }
        }
        children
    }

    /// Depth of each joint below its root (roots are 0).
    pub fn depths(&self) -> Vec<usize> {
        let mut depths = vec![0; self.joints.len()];
        for index in 0..self.joints.len() {
            if let Some(parent) = self.joints[index].parent {
                depths[index] = depths.get(parent).copied().unwrap_or(0) + 1;
            }
        }
        depths
    }

    /// Whether `ancestor` lies on the chain from `joint` up to its root (a joint is not its own ancestor).
    pub fn is_ancestor(&self, ancestor: usize, joint: usize) -> bool {
        let mut current = self.joints.get(joint).and_then(|j| j.parent);
        while let Some(index) = current {
            if index == ancestor {
                return true;
            }
            current = self.joints.get(index).and_then(|j| j.parent);
        }
        false
    }
}
