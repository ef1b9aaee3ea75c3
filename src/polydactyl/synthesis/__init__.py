"""Grasp synthesis: linear-time Mishra–Schwartz–Sharir grips, minimal closure grips, epsilon planning."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import attach

_WHERE = {
    "Grip": ".mss",
    "boundary_wrenches": ".mss",
    "grip": ".mss",
    "Plan": ".planner",
    "PlannedGrasp": ".planner",
    "plan": ".planner",
}
__getattr__, __dir__ = attach(__name__, _WHERE)

if TYPE_CHECKING:
    from .mss import Grip, boundary_wrenches, grip
    from .planner import Plan, PlannedGrasp, plan

__all__ = [
    "boundary_wrenches",
    "Grip",
    "grip",
    "Plan",
    "plan",
    "PlannedGrasp",
]
