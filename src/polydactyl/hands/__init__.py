"""Kinematic hands from MJCF or URDF via MuJoCo, and dexterous grasps for them."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import attach

_WHERE = {
    "BUILTIN_HANDS": ".model",
    "Hand": ".model",
    "IKResult": ".model",
    "load_hand": ".model",
    "HandGrasp": ".grasps",
    "HandGrasps": ".grasps",
    "hand_grasps": ".grasps",
}
__getattr__, __dir__ = attach(__name__, _WHERE)
__all__ = ["BUILTIN_HANDS", "Hand", "HandGrasp", "HandGrasps", "IKResult", "hand_grasps", "load_hand"]

if TYPE_CHECKING:
    from .grasps import HandGrasp, HandGrasps, hand_grasps
    from .model import BUILTIN_HANDS, Hand, IKResult, load_hand
