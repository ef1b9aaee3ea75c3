"""A parallel-jaw gripper's true geometry: its own MJCF or URDF, posed in the gripper frame.

:func:`~polydactyl.grippers.gripper_poses` checks collisions with a spec's three boxes (a conservative
envelope) by default; with ``geometry="model"`` it uses the collision geoms of the gripper's kinematic
model instead (:func:`polydactyl.hands.load_hand`: the Panda gripper's MJCF from robosuite for ``franka``),
each as its convex hull in FCL, posed by MuJoCo's forward kinematics at the opening checked.

The model fixes the gripper frame itself (the module docstring of :mod:`polydactyl.grippers.spec`): at each
opening, the origin (the TCP) is midway between the centres of the two pads' inner faces, ``x`` runs from
the first pad to the second (the closing axis), ``z`` is the direction from the model's root frame (the
flange) to the TCP, square to ``x``, and ``y = z x x``. The stroke is the model's: the distance between
the pads' inner faces with the fingers closed and open (the joints' limits).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._typing import FloatArray
from ..errors import InvalidInputError

__all__ = ["ModelGeometry", "model_geometry"]


class ModelGeometry:
    """A two-finger model's collision geoms in the gripper frame, as a function of the opening.

    Attributes
    ----------
    hand : Hand
        The kinematic model (:func:`polydactyl.hands.load_hand`).
    min_opening, max_opening : float
        The stroke: the pads' inner faces apart with the fingers closed and open (metres).
    pad_extent : ndarray, shape (2,)
        The pads' inner faces: extent across (y) and along (z) the gripper frame.
    names : list of str
        The collision geoms, in the order :meth:`placed` gives them.
    """

    def __init__(self, hand: Any) -> None:
        from scipy.spatial import ConvexHull

        from ..hands.model import _geom_points, _mujoco

        mujoco = _mujoco()
        if hand.n_fingertips != 2:
            raise InvalidInputError(f"{hand.name} has {hand.n_fingertips} fingertips: a parallel-jaw "
                                    "gripper's model has two (load_hand(..., fingertips=[left, right]))")
        m = hand.model
        self.hand = hand
        self._x_open: FloatArray | None = None  # the closing axis fully open (set below)
        self._cache: dict[float, tuple[FloatArray, FloatArray, FloatArray]] = {}
        closed = hand.project(np.where(hand.closing > 0, hand.upper, np.where(hand.closing < 0, hand.lower,
                                                                               hand.open_q)))
        self._closed = closed
        self._open = np.asarray(hand.open_q, dtype=np.float64)
        # each pad's inner face, in its fingertip body's frame: the geometry's points nearly furthest along
        # the press direction; its centre the middle of their extent
        self._face: list[FloatArray] = []
        for i, b in enumerate(hand._tip_ids):
            gs = [g for g in range(m.ngeom) if m.geom_bodyid[g] == b and (m.geom_contype[g] or
                                                                          m.geom_conaffinity[g])]
            if not gs:
                raise InvalidInputError(f"{hand.name}: the fingertip {hand.fingertips[i]!r} has no collision "
                                        "geometry, so it has no pad")
            P = np.concatenate([_geom_points(m, g) for g in gs])
            s = P @ hand.press[i]
            tol = 1e-3 * max(float(np.ptp(P, axis=0).max()), 1e-12)
            self._face.append(P[s >= s.max() - tol])
        self.geoms = [g for g in range(m.ngeom) if m.geom_contype[g] or m.geom_conaffinity[g]]
        self.names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}" for g in self.geoms]
        self._body = np.array([m.geom_bodyid[g] for g in self.geoms], dtype=np.int64)
        self.hulls: list[tuple[FloatArray, Any]] = []  # (vertices in the body frame, hull simplices)
        for g in self.geoms:
            pts = _geom_points(m, g)
            try:
                h = ConvexHull(pts)
            except Exception as exc:  # flat geometry has no volume to collide with
                raise InvalidInputError(f"{hand.name}: the collision geom {self.names[len(self.hulls)]!r} is "
                                        f"flat ({exc.__class__.__name__}); give it thickness") from None
            self.hulls.append((pts, h.simplices))
        G_open, _, _ = self._frame(1.0)
        self._x_open = G_open[:3, 0].copy()
        self.min_opening = max(self._frame(0.0)[1], 0.0)
        self.max_opening = self._frame(1.0)[1]
        if not self.max_opening > max(self.min_opening, 0.0):
            raise InvalidInputError(f"{hand.name}: the pads do not open apart along their press directions "
                                    f"(closed {self.min_opening:g}, open {self.max_opening:g})")
        G = self._frame(1.0)[0]
        lo = self.hand._forward(self._open)
        ext = []
        for i, b in enumerate(hand._tip_ids):
            R = lo.xmat[b].reshape(3, 3)
            face = (self._face[i] @ R.T + lo.xpos[b] - G[:3, 3]) @ G[:3, :3]
            ext.append(np.ptp(face, axis=0)[1:])
        self.pad_extent = np.min(np.array(ext), axis=0)

    def _q(self, s: float) -> FloatArray:
        return np.asarray(self.hand.project(self._closed + s * (self._open - self._closed)), dtype=np.float64)

    def _frame(self, s: float) -> tuple[FloatArray, float, FloatArray]:
        """The gripper frame in the model's root frame at opening share ``s``, the opening, and the joints.

        The opening is signed along the open jaws' closing axis: a model whose closed pads overlap
        (robosuite's Panda, by 1 mm) has a negative one there.
        """
        q = self._q(s)
        d = self.hand._forward(q)
        c = []
        for i, b in enumerate(self.hand._tip_ids):
            R = d.xmat[b].reshape(3, 3)
            F = self._face[i] @ R.T + d.xpos[b]
            c.append(0.5 * (F.min(axis=0) + F.max(axis=0)))
        x = c[1] - c[0]
        ref = self._x_open
        w = float(np.linalg.norm(x))
        if ref is not None:
            w = float(x @ ref)
            x = x / w if w > 1e-9 else ref
        else:
            x = x / max(w, 1e-300)
        tcp = 0.5 * (c[0] + c[1])
        z = tcp - x * float(tcp @ x)
        if np.linalg.norm(z) < 1e-9:
            z = np.cross(x, [1.0, 0.0, 0.0] if abs(x[0]) < 0.9 else [0.0, 1.0, 0.0])
        z = z / np.linalg.norm(z)
        G = np.eye(4)
        G[:3, :3] = np.c_[x, np.cross(z, x), z]
        G[:3, 3] = tcp
        return G, w, q

    def at(self, opening: float) -> tuple[FloatArray, FloatArray]:
        """Joints and every collision geom's pose (4x4, gripper frame) with the pads ``opening`` apart."""
        q, poses, _ = self._placed(round(float(opening), 9))
        return q, poses

    def _solve(self, opening: float) -> float:
        lo, hi = 0.0, 1.0
        for _ in range(60):  # the opening grows with s (checked at the ends); bisection to 1e-18 of s
            mid = 0.5 * (lo + hi)
            if self._frame(mid)[1] < opening:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)

    def _placed(self, opening: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Joints, geom poses and the root frame in the gripper frame at ``opening`` (cached per opening)."""
        cache = self._cache
        hit = cache.get(opening)
        if hit is not None:
            return hit
        if not self.min_opening - 1e-9 <= opening <= self.max_opening + 1e-9:
            raise InvalidInputError(f"{self.hand.name}: an opening of {opening:g} m is outside the model's "
                                    f"stroke [{self.min_opening:g}, {self.max_opening:g}]")
        s = 1.0 if opening >= self.max_opening else self._solve(max(opening, self.min_opening))
        G, _, q = self._frame(s)
        d = self.hand._forward(q)
        Gi: FloatArray = np.asarray(np.linalg.inv(G), dtype=np.float64)
        poses = np.zeros((len(self.geoms), 4, 4))
        for k, b in enumerate(self._body):
            B = np.eye(4)
            B[:3, :3] = d.xmat[b].reshape(3, 3)
            B[:3, 3] = d.xpos[b]
            poses[k] = Gi @ B
        if len(cache) > 4096:
            cache.clear()
        cache[opening] = (q, poses, Gi)
        return q, poses, Gi

    def root(self, opening: float) -> FloatArray:
        """The model's root frame (the flange) in the gripper frame at ``opening`` (4x4)."""
        return self._placed(round(float(opening), 9))[2].copy()

    def tcp_offset(self) -> float:
        """The TCP's distance from the model's root frame (the flange) along the approach, fully open."""
        G = self._frame(1.0)[0]
        return float(G[:3, 3] @ G[:3, 2])

    def points(self, opening: float) -> list[FloatArray]:
        """Every collision geom's hull vertices in the gripper frame at ``opening``."""
        _, poses = self.at(opening)
        return [pts @ T[:3, :3].T + T[:3, 3] for (pts, _), T in zip(self.hulls, poses, strict=True)]


def model_geometry(model: Any) -> ModelGeometry:
    """The :class:`ModelGeometry` of a built-in hand name (``panda``), an MJCF/URDF path or a ``Hand``."""
    from ..hands.model import Hand, load_hand

    hand = model if isinstance(model, Hand) else load_hand(model)
    return ModelGeometry(hand)
