"""Grasp synthesis: linear-time Mishra–Schwartz–Sharir grips, minimal closure grips, epsilon planning."""

from __future__ import annotations

from .mss import Grip, boundary_wrenches, grip
from .planner import Plan, PlannedGrasp, plan

__all__ = ["Grip", "Plan", "PlannedGrasp", "boundary_wrenches", "grip", "plan"]
