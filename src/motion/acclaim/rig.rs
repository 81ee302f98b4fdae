//! The generic skeleton of an ASF: a joint at the start of each bone, an end point for each
//! leaf, and where each AMC line's values go.

use super::asf::{AsfSkeleton, Bone};
use super::{AngleUnit, Dof};
use crate::motion::error::{LoadErrorKind, ParseError, excerpt};
use crate::motion::skeleton::{Joint, Skeleton};
use glam::{DQuat, DVec3};
use std::collections::{HashMap, VecDeque};

/// Where one bone's AMC values go in a frame.
pub(super) struct BoneSlots {
    pub(super) dof_count: usize,
    /// For each dof, the index in the frame's values and whether it is a rotation, or None
    /// when it is ignored.
    pub(super) targets: Vec<Option<(usize, bool)>>,
}

/// The generic skeleton of an ASF, plus how to place each AMC line's values.
pub(crate) struct AcclaimRig {
    pub skeleton: Skeleton,
    pub(super) slots: HashMap<String, BoneSlots>,
    pub(super) angle_unit: AngleUnit,
}

fn joint_with_dofs(
    name: &str,
    parent: Option<usize>,
    offset: DVec3,
    axis: DQuat,
    dofs: &[Dof],
    first_value: usize,
    keep_translation: bool,
) -> (Joint, Vec<Option<(usize, bool)>>) {
    let mut channels = Vec::new();
    let mut targets = Vec::new();
    for dof in dofs {
        match *dof {
            Dof::Rotation(c) => {
                targets.push(Some((first_value + channels.len(), true)));
                channels.push(c);
            }
            Dof::Translation(c) if keep_translation => {
                targets.push(Some((first_value + channels.len(), false)));
                channels.push(c);
            }
            _ => targets.push(None),
        }
    }
    // Acclaim order: the first rotation listed is applied first, so it is the innermost factor.
    let rotation_order: Vec<usize> = (0..channels.len())
        .rev()
        .filter(|&i| channels.get(i).is_some_and(|c| c.is_rotation()))
        .collect();
    let joint = Joint {
        name: name.to_string(),
        parent,
        offset,
        channels,
        rotation_order,
        first_value,
        pre: axis,
        post: axis.inverse(),
        end_site: false,
    };
    (joint, targets)
}

/// A bone waiting in the breadth-first walk: its name, its parent's joint index, the parent
/// bone (None under the root) and the :hierarchy line that named it.
type Pending<'a> = (&'a str, usize, Option<&'a Bone>, usize);

impl AsfSkeleton {
    /// Builds the generic skeleton: a joint at the start of each bone, parents first.
    pub(crate) fn rig(&self) -> Result<AcclaimRig, ParseError> {
        let children = self.children();
        let bones: HashMap<&str, &Bone> = self.bones.iter().map(|b| (b.name.as_str(), b)).collect();
        self.check_parents(&bones)?;
        let mut rig = RigBuilder::default();
        rig.add_root(self);
        // Breadth-first from the root.
        let root_kids = children
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case("root"))
            .map(|(_, v)| v.clone())
            .unwrap_or_default();
        let mut queue: VecDeque<Pending<'_>> = root_kids
            .into_iter()
            .map(|(kid, line)| (kid, 0usize, None, line))
            .collect();
        while let Some((name, parent_joint, parent_bone, line)) = queue.pop_front() {
            let Some(&bone) = bones.get(name) else {
                return Err(ParseError::at(
                    line,
                    LoadErrorKind::UnknownBone {
                        name: excerpt(name),
                    },
                ));
            };
            let index = rig.add_bone(name, bone, parent_joint, parent_bone, line)?;
            let kids = children.get(name).cloned().unwrap_or_default();
            if kids.is_empty() {
                rig.add_end(name, bone, index);
            }
            for (kid, kid_line) in kids {
                queue.push_back((kid, index, Some(bone), kid_line));
            }
        }
        Ok(AcclaimRig {
            skeleton: Skeleton {
                joints: rig.joints,
                values_per_frame: rig.values,
            },
            slots: rig.slots,
            angle_unit: self.angle_unit,
        })
    }

    /// Each parent's children with the lines naming them, in :hierarchy order.
    fn children(&self) -> HashMap<&str, Vec<(&str, usize)>> {
        let mut children: HashMap<&str, Vec<(&str, usize)>> = HashMap::new();
        for (parent, kids, line) in &self.hierarchy {
            for kid in kids {
                children
                    .entry(parent.as_str())
                    .or_default()
                    .push((kid.as_str(), *line));
            }
        }
        children
    }

    /// Every parent :hierarchy names is the root or a declared bone.
    fn check_parents(&self, bones: &HashMap<&str, &Bone>) -> Result<(), ParseError> {
        for (parent, _, line) in &self.hierarchy {
            if !parent.eq_ignore_ascii_case("root") && !bones.contains_key(parent.as_str()) {
                return Err(ParseError::at(
                    *line,
                    LoadErrorKind::UnknownBone {
                        name: excerpt(parent),
                    },
                ));
            }
        }
        Ok(())
    }
}

/// The joints and slots built so far, and the values per frame they take.
#[derive(Default)]
struct RigBuilder {
    joints: Vec<Joint>,
    slots: HashMap<String, BoneSlots>,
    values: usize,
}

impl RigBuilder {
    /// The root joint: the only one with translations.
    fn add_root(&mut self, asf: &AsfSkeleton) {
        let (root, root_targets) = joint_with_dofs(
            "root",
            None,
            asf.root_position,
            asf.root_axis,
            &asf.root_order,
            0,
            true,
        );
        self.values = root.channels.len();
        self.joints.push(root);
        self.slots.insert(
            "root".to_string(),
            BoneSlots {
                dof_count: asf.root_order.len(),
                targets: root_targets,
            },
        );
    }

    /// The joint at the start of `bone`, placed at its parent bone's end; returns its index.
    /// A bone may appear only once in the hierarchy.
    fn add_bone(
        &mut self,
        name: &str,
        bone: &Bone,
        parent_joint: usize,
        parent_bone: Option<&Bone>,
        line: usize,
    ) -> Result<usize, ParseError> {
        if self.slots.contains_key(name) {
            return Err(ParseError::at(
                line,
                LoadErrorKind::DuplicateBone {
                    name: excerpt(name),
                },
            ));
        }
        let offset = parent_bone
            .map(|p| p.direction * p.length)
            .unwrap_or(DVec3::ZERO);
        let (joint, targets) = joint_with_dofs(
            name,
            Some(parent_joint),
            offset,
            bone.axis,
            &bone.dofs,
            self.values,
            false,
        );
        self.values += joint.channels.len();
        self.joints.push(joint);
        self.slots.insert(
            name.to_string(),
            BoneSlots {
                dof_count: bone.dofs.len(),
                targets,
            },
        );
        Ok(self.joints.len() - 1)
    }

    /// The end point of a leaf bone, a joint without channels.
    fn add_end(&mut self, name: &str, bone: &Bone, index: usize) {
        self.joints.push(Joint {
            name: format!("{name} end"),
            parent: Some(index),
            offset: bone.direction * bone.length,
            channels: Vec::new(),
            rotation_order: Vec::new(),
            first_value: self.values,
            pre: DQuat::IDENTITY,
            post: DQuat::IDENTITY,
            end_site: true,
        });
    }
}
