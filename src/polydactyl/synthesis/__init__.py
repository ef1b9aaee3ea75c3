"""Grasp synthesis: linear-time Mishra–Schwartz–Sharir grips and minimal closure grips."""

from __future__ import annotations

from .mss import Grip, boundary_wrenches, grip

__all__ = ["Grip", "boundary_wrenches", "grip"]
