"""From contacts to hands: gripper and hand specs, collision-free parallel-jaw poses, palm poses for hands."""

from .poses import GripperPose, GripperPoses, HandPose, HandPoses, gripper_poses, hand_poses
from .spec import BUILTIN_GRIPPERS, GripperSpec, HandSpec, load_gripper

__all__ = ["BUILTIN_GRIPPERS", "GripperPose", "GripperPoses", "GripperSpec", "HandPose", "HandPoses",
           "HandSpec", "gripper_poses", "hand_poses", "load_gripper"]
