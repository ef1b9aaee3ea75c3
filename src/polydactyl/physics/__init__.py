"""Physics verification of grasps in MuJoCo (the optional ``physics`` extra).

A certified grasp is a statement about ideal contacts; these simulations ask a rigid-body simulator the
question grasp datasets are judged by: does the grasp hold the object against disturbances?

* :func:`verify` and :func:`verify_many`: spherical fingertips on stiff springs at the grasp's contacts,
  pressing with its balanced preloads, then loads along every wrench axis (:mod:`.fingertips`);
* :func:`verify_passive`: compliant grasps, stability by small kicks (:mod:`.passive`);
* :func:`shake_test`: a parallel-jaw gripper closes, lifts and shakes (:mod:`.shake`);
* :func:`verify_hand`: a kinematic hand (:func:`polydactyl.hands.load_hand`) replays pregrasp, grasp and
  squeeze under position control and resists external forces along six directions (:mod:`.hand`).

All of them build their models from the shared pieces in :mod:`._model` (solver options, the object as a
free body of convex pieces).
"""

from __future__ import annotations

from .fingertips import PhysicsSettings, Verification, build_model, verify, verify_many
from .hand import HandSimSettings, HandVerification, verify_hand
from .passive import PassiveVerification, verify_passive
from .shake import ShakeResult, ShakeSettings, shake_test

__all__ = ["HandSimSettings", "HandVerification", "PassiveVerification", "PhysicsSettings", "ShakeResult",
           "ShakeSettings", "Verification", "build_model", "shake_test", "verify", "verify_hand",
           "verify_many", "verify_passive"]
