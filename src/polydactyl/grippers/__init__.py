"""From contacts to hands: gripper and hand specs, collision-free parallel-jaw poses, palm poses for hands."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import attach

_WHERE = {
    "GripperPose": ".poses",
    "GripperPoses": ".poses",
    "HandPose": ".poses",
    "HandPoses": ".poses",
    "gripper_poses": ".poses",
    "hand_poses": ".poses",
    "BUILTIN_GRIPPERS": ".spec",
    "GripperSpec": ".spec",
    "HandSpec": ".spec",
    "load_gripper": ".spec",
}
__getattr__, __dir__ = attach(__name__, _WHERE)

if TYPE_CHECKING:
    from .poses import GripperPose, GripperPoses, HandPose, HandPoses, gripper_poses, hand_poses
    from .spec import BUILTIN_GRIPPERS, GripperSpec, HandSpec, load_gripper

__all__ = [
    "BUILTIN_GRIPPERS",
    "gripper_poses",
    "GripperPose",
    "GripperPoses",
    "GripperSpec",
    "hand_poses",
    "HandPose",
    "HandPoses",
    "HandSpec",
    "load_gripper",
]
