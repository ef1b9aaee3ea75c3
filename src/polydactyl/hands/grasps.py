"""Dexterous grasps for kinematic hands: palm pose and joint angles onto certified contacts.

:func:`hand_grasps` starts from what polydactyl certifies, the planner's best force-closure contact sets
with as many contacts as the hand uses fingertips (Ferrari and Canny 1992's epsilon ranks them), and asks
the hand to make them:

1. each assignment of contacts to fingertips (the thumb, or the opposing finger, to each contact in turn) is
   scored by a rigid registration (Kabsch) of the hand's pad points and press directions, in a library of
   postures (mid-range and seeded random ones without self-collision), onto the contacts and their inward
   normals; the best give the initial postures and palm poses;
2. inverse kinematics (:meth:`polydactyl.hands.Hand.ik`: damped least squares on MuJoCo's Jacobians, a free
   palm, couplings exact, limits kept) puts every pad point on its contact and turns its press direction
   towards the normal, while the palm and the grasping fingers' other links are pushed out of the object's
   convex pieces;
3. the fingers not in the grasp are set open, half closed or closed, whichever keeps them out of the object;
4. the configuration is accepted only when every pad point is on the surface (within ``tip_tolerance``), no
   hand geometry is inside the object by more than ``penetration_tolerance`` (both ways: the hand's surface
   points against the object's signed distance, the object's vertices against the hand's convex geoms; and
   MuJoCo's own collision of the hand's geoms with the object's convex pieces, what the simulation sees) nor
   inside another link, every finger can press along its contact's normal (``pressing``), and the contacts
   actually made, projected onto the surface with their faces' normals, are force closure with the
   fingertips' friction. Their epsilon is reported.

Pregrasp and squeeze joint targets follow DexGraspBench's convention (joint targets, the palm stays). The
pregrasp opens the grasping joints by ``pregrasp_open`` of their range, or by half, a quarter or a tenth of
that, the widest whose straight joint path to the grasp keeps out of the object (within
``penetration_tolerance``, at eight configurations along it); a grasp with no such approach is rejected
(``approach_blocked``): fingers that open into the object, or sweep through it on the way, throw the free
object before they close. The squeeze makes the position
servos press with the certificate's own balanced forces: with servo stiffness ``servo_kp`` (the simulation's,
:class:`polydactyl.physics.HandSimSettings`), the targets ``q + J^T f / kp`` give joint torques ``J^T f``,
where ``f`` are the contact forces of the force-closure certificate (an internal force: they sum to no
wrench) scaled to a mean of ``squeeze_force`` per fingertip. Everything is deterministic for a given seed.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._typing import FloatArray
from ..errors import InvalidInputError
from .model import Hand, _geom_points, _mujoco, load_hand

__all__ = ["HandGrasp", "HandGrasps", "hand_grasps"]


@dataclass(frozen=True)
class HandGrasp:
    """One hand configuration that makes a certified grasp.

    Attributes
    ----------
    palm_pose : ndarray, shape (4, 4)
        The hand frame's pose in the object's frame.
    q : ndarray, shape (n,)
        Joint values, in :attr:`Hand.joint_names` order (radians, metres for slides).
    pregrasp, squeeze : ndarray, shape (n,)
        Joint targets before closing and for pressing (DexGraspBench's convention).
    fingers : tuple of str
        The fingertips in contact, in the order of ``points``.
    points, normals : ndarray, shape (j, 3)
        The contacts made: each pad point's nearest surface point and that face's inward normal.
    tip_distance : ndarray, shape (j,)
        How far each pad point is from the surface.
    angle : ndarray, shape (j,)
        Angle (radians) between each contact's normal and the directions its finger pushes its pad (see
        :func:`hand_grasps`' ``pressing``).
    penetration : float
        The deepest any hand geometry goes into the object (0 when apart; metres for real sizes).
    self_penetration : float
        The deepest any link goes into another (MuJoCo's collision of the hand with itself).
    force_closure : bool
    epsilon : float
        Ferrari-Canny L1 epsilon of the contacts made (pyramid of 8 edges, torques over the object's largest
        radius about its centroid).
    planned_epsilon : float
        The planner's epsilon for the contacts the hand was asked to make.
    certificate : ClosureResult
    """

    palm_pose: FloatArray
    q: FloatArray
    pregrasp: FloatArray
    squeeze: FloatArray
    fingers: tuple[str, ...]
    points: FloatArray
    normals: FloatArray
    tip_distance: FloatArray
    angle: FloatArray
    penetration: float
    self_penetration: float
    force_closure: bool
    epsilon: float
    planned_epsilon: float
    certificate: Any = field(repr=False, default=None)

    def to_dict(self, hand: Hand) -> dict[str, Any]:
        """The JSON form (joints keyed by name)."""
        return {
            "palm_pose": self.palm_pose.tolist(), "joints": hand.joints(self.q),
            "pregrasp": hand.joints(self.pregrasp), "squeeze": hand.joints(self.squeeze),
            "contacts": [{"point": p.tolist(), "normal": n.tolist(), "link": f, "tip_distance": float(d),
                          "angle": float(a)}
                         for p, n, f, d, a in zip(self.points, self.normals, self.fingers, self.tip_distance,
                                                  self.angle, strict=True)],
            "penetration": self.penetration, "self_penetration": self.self_penetration,
            "force_closure": self.force_closure, "epsilon": self.epsilon,
            "planned_epsilon": self.planned_epsilon,
        }


@dataclass
class HandGrasps:
    """The result of :func:`hand_grasps`: accepted configurations, best epsilon first, and what was tried."""

    grasps: list[HandGrasp]
    hand: Hand
    object: str
    mu: float
    fingers: tuple[str, ...]
    contact_sets: int
    attempts: int
    rejected: dict[str, int]
    seconds: float
    settings: dict[str, Any]

    def __len__(self) -> int:
        return len(self.grasps)

    def __iter__(self) -> Any:
        return iter(self.grasps)

    def __getitem__(self, i: int) -> HandGrasp:
        return self.grasps[i]

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``polydactyl grasp --json``."""
        return {
            "object": self.object, "hand": self.hand.name, "hand_source": self.hand.source,
            "joint_names": list(self.hand.joint_names), "fingers": list(self.fingers), "mu": self.mu,
            "frame": "object; palm_pose is the hand frame (the model's root body) in the object's frame",
            "contact_sets": self.contact_sets, "attempts": self.attempts, "rejected": dict(self.rejected),
            "seconds": self.seconds, "settings": dict(self.settings),
            "grasps": [g.to_dict(self.hand) for g in self.grasps],
        }


# ------------------------------------------------------------------------------------ measuring
class _Geometry:
    """The hand's collision geometry against one object: penetration both ways, self-collision."""

    def __init__(self, hand: Hand, mesh: Any) -> None:
        from scipy.spatial import ConvexHull

        mujoco = _mujoco()
        m = hand.model
        self.hand = hand
        self.tm = mesh.trimesh
        self.geoms = [g for g in range(m.ngeom) if m.geom_contype[g] or m.geom_conaffinity[g]]
        self.local: list[FloatArray] = []
        self.planes: list[FloatArray] = []
        for g in self.geoms:
            pts = _geom_points(m, g)
            if len(pts) > 400:
                pts = pts[np.linspace(0, len(pts) - 1, 400).astype(np.int64)]
            self.local.append(pts)
            try:
                self.planes.append(np.asarray(ConvexHull(pts).equations, dtype=np.float64))
            except Exception:  # flat or degenerate geometry: checked by its points only
                self.planes.append(np.zeros((0, 4)))
        self.body = np.array([m.geom_bodyid[g] for g in self.geoms], dtype=np.int64)
        # each geom's bounding sphere (body frame): object points outside it cannot be inside the geom
        self.centre = [0.5 * (p.min(axis=0) + p.max(axis=0)) for p in self.local]
        self.radius = [float(np.linalg.norm(p - c, axis=1).max()) for p, c in zip(self.local, self.centre,
                                                                                  strict=True)]
        V = np.asarray(mesh.vertices, dtype=np.float64)
        extra, _ = _surface_samples(self.tm, 2000)
        self.object_points = np.concatenate([V, extra])
        self.mujoco = mujoco
        self._mesh = mesh
        self._scene: Any = None

    def _scene_model(self) -> tuple[Any, Any, set[int]]:
        """The hand (free root) with the object's convex pieces as fixed geoms: MuJoCo's own collision."""
        if self._scene is None:
            from ..physics._model import _collision_meshes

            mujoco = self.mujoco
            spec = self.hand._spec.copy()
            spec.body(self.hand._root).add_freejoint(name="polydactyl:hand_frame")
            pieces, _ = _collision_meshes(self._mesh, True)
            for j, (v, f) in enumerate(pieces):
                spec.add_mesh(name=f"polydactyl:piece{j}", uservert=np.asarray(v).ravel().tolist(),
                              userface=np.asarray(f).ravel().tolist())
                spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"polydactyl:piece{j}",
                                        contype=2, conaffinity=1)
            m = spec.compile()
            obj = {g for g in range(m.ngeom) if int(m.geom_bodyid[g]) == 0}
            self._scene = (m, mujoco.MjData(m), obj)
        return self._scene

    def mujoco_penetration(self, q: FloatArray, pose: FloatArray) -> float:
        """The deepest hand-object contact by MuJoCo's collision (the geometry the simulation uses)."""
        mujoco = self.mujoco
        m, d, obj = self._scene_model()
        d.qpos[:] = self.hand.qpos(q, pose)
        mujoco.mj_fwdPosition(m, d)
        worst = 0.0
        for c in d.contact[: d.ncon]:
            if int(c.geom1) in obj or int(c.geom2) in obj:
                worst = max(worst, -float(c.dist))
        return worst

    def penetration(self, q: FloatArray, pose: FloatArray, skip_tips: bool = False) -> float:
        """The deepest overlap of hand and object (>= 0): points both ways, and MuJoCo's collision."""
        d = self.hand._forward(q, pose)
        R = d.xmat[self.body].reshape(-1, 3, 3)
        X = d.xpos[self.body]
        world = [pts @ R[i].T + X[i] for i, pts in enumerate(self.local)]
        allpts = np.concatenate(world)
        lo, hi = self.tm.bounds
        near = np.all((allpts >= lo - 1e-9) & (allpts <= hi + 1e-9), axis=1)
        depth = 0.0
        if near.any():
            sd = self.tm.nearest.signed_distance(allpts[near])  # trimesh: positive inside
            depth = max(depth, float(np.max(sd)))
        for i, planes in enumerate(self.planes):
            if not len(planes):
                continue
            c = R[i] @ self.centre[i] + X[i]
            near = np.flatnonzero(np.sum((self.object_points - c) ** 2, axis=1) <= self.radius[i] ** 2)
            if not len(near):
                continue
            local = (self.object_points[near] - X[i]) @ R[i]  # object points in the geom's body frame
            inside = local @ planes[:, :3].T + planes[:, 3]  # <= 0 inside every facet
            worst = inside.max(axis=1)
            if worst.min() < 0:
                depth = max(depth, float(-worst.min()))
        return max(depth, self.mujoco_penetration(q, pose), 0.0)

    def self_penetration(self, q: FloatArray, pose: FloatArray) -> float:
        mujoco = self.mujoco
        m = self.hand.model
        d = self.hand._data
        d.qpos[:] = self.hand.qpos(q, pose)
        mujoco.mj_fwdPosition(m, d)
        worst = 0.0
        for c in d.contact[: d.ncon]:
            worst = max(worst, float(-c.dist))
        return worst


class _Avoid:
    """Hand points inside the object, for the IK's penetration term (:meth:`Hand.ik`'s ``avoid``).

    The object is its convex pieces (itself when convex, else CoACD's, as the simulation collides it); a
    point's depth is how far inside its deepest piece it is, its normal that piece's nearest facet's.
    """

    def __init__(self, geo: _Geometry, mesh: Any, margin: float, bodies: Any, self_margin: float | None = None
                 ) -> None:
        from ..physics._model import _collision_meshes

        pieces, _ = _collision_meshes(mesh, True)
        from scipy.spatial import ConvexHull

        planes = [np.asarray(ConvexHull(np.asarray(v)).equations, dtype=np.float64) for v, _ in pieces]
        self.E = np.concatenate(planes)  # every piece's facets, piece after piece
        self.starts = np.cumsum([0] + [len(e) for e in planes])[:-1]
        V = np.concatenate([np.asarray(v, dtype=np.float64) for v, _ in pieces])
        self.lo, self.hi = V.min(axis=0), V.max(axis=0)
        self.geo = geo
        # a few points per collision geom (their extreme points and a spread of the rest)
        self.local = [pts[np.linspace(0, len(pts) - 1, min(len(pts), 48)).astype(np.int64)]
                      if int(geo.body[i]) in set(bodies) else pts[:0] for i, pts in enumerate(geo.local)]
        self.idx = np.array([i for i, pts in enumerate(self.local) if len(pts)], dtype=np.int64)
        self.pts = [self.local[i] for i in self.idx]
        self.body = np.concatenate([np.full(len(self.local[i]), geo.body[i]) for i in self.idx]) \
            if len(self.idx) else np.zeros(0, dtype=np.int64)
        self.all_local = np.concatenate(self.pts) if len(self.idx) else np.zeros((0, 3))  # stacked
        self.margin = margin
        # with ``self_margin``, the hand's own contacts deeper than it too (MuJoCo's collision of its geoms):
        # each pushes the second geom's body out along the contact normal relative to the first's
        self.self_margin = self_margin

    def __call__(self, q: FloatArray, pose: FloatArray) -> tuple[Any, FloatArray, FloatArray, FloatArray]:
        return self.from_data(self.geo.hand._forward(q, pose, trusted=True))

    def from_data(self, d: Any) -> tuple[Any, ...]:
        """:meth:`__call__` at the configuration the hand's MuJoCo data ``d`` holds (kinematics done).

        ``(bodies, points, depths, normals)``, and with ``self_margin`` a fifth array: the other body of a
        self-contact (-1 for the object's hits).
        """
        hits = self._object_hits(d)
        if self.self_margin is None:
            return hits
        m = self.geo.hand.model
        self.geo.mujoco.mj_collision(m, d)
        rows = [(int(m.geom_bodyid[c.geom2]), int(m.geom_bodyid[c.geom1]), np.array(c.pos),
                 -float(c.dist) - self.self_margin, np.array(c.frame[:3])) for c in d.contact[: d.ncon]
                if -float(c.dist) > self.self_margin]
        if not rows:
            return (*hits, np.full(len(hits[0]), -1, dtype=np.int64))
        b2, b1, pts, dep, nrm = zip(*rows, strict=True)
        return (np.concatenate([hits[0], np.array(b2, dtype=np.int64)]), np.vstack([hits[1], np.array(pts)]),
                np.concatenate([hits[2], np.array(dep)]), np.vstack([hits[3], np.array(nrm)]),
                np.concatenate([np.full(len(hits[0]), -1, dtype=np.int64), np.array(b1, dtype=np.int64)]))

    def _object_hits(self, d: Any) -> tuple[Any, FloatArray, FloatArray, FloatArray]:
        if not len(self.idx):
            return np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3))
        body = self.body
        world = np.einsum("pij,pj->pi", d.xmat[body].reshape(-1, 3, 3), self.all_local) + d.xpos[body]
        near = np.flatnonzero(np.all((world > self.lo) & (world < self.hi), axis=1))  # inside the bounds
        depth = np.zeros(len(world))
        normal = np.zeros((len(world), 3))
        if len(near):
            f = world[near] @ self.E[:, :3].T + self.E[:, 3]  # <= 0 inside every facet of a piece
            worst = np.maximum.reduceat(f, self.starts, axis=1)  # (points, pieces): inside when < 0
            piece = np.argmin(worst, axis=1)  # the piece each point is deepest in
            dep = -worst[np.arange(len(near)), piece]
            inside = dep > 0
            ends = np.append(self.starts[1:], len(self.E))
            for k in np.flatnonzero(inside):
                a, e = int(self.starts[piece[k]]), int(ends[piece[k]])
                normal[near[k]] = self.E[a + int(np.argmax(f[k, a:e])), :3]
            depth[near[inside]] = dep[inside]
        sel = depth > self.margin
        return body[sel], world[sel], depth[sel] - self.margin, normal[sel]


def _surface_samples(tm: Any, n: int) -> tuple[FloatArray, Any]:
    import trimesh

    pts, face = trimesh.sample.sample_surface_even(tm, n, seed=0)
    return np.asarray(pts, dtype=np.float64), face


def _kabsch(A: FloatArray, B: FloatArray, w: FloatArray) -> tuple[FloatArray, FloatArray, float]:
    """R, t minimising sum w |R a + t - b|^2 over rows; points have weight, directions (w < 0) no offset."""
    pts = w > 0
    ca = (w[pts, None] * A[pts]).sum(0) / w[pts].sum()
    cb = (w[pts, None] * B[pts]).sum(0) / w[pts].sum()
    A0 = np.where(pts[:, None], A - ca, A)
    B0 = np.where(pts[:, None], B - cb, B)
    H = (np.abs(w)[:, None] * A0).T @ B0
    U, _, Vt = np.linalg.svd(H)
    D = np.diag([1.0, 1.0, float(np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0)])
    R = Vt.T @ D @ U.T
    t = cb - R @ ca
    res = float((np.abs(w) * np.sum((A0 @ R.T - B0) ** 2, axis=1)).sum())
    return R, t, res


def _kabsch_batch(A: FloatArray, B: FloatArray, w: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """:func:`_kabsch` for a batch of sources ``A`` (s, r, 3) onto one target ``B`` (r, 3)."""
    pts = w > 0
    ca = np.einsum("r,srk->sk", w[pts], A[:, pts]) / w[pts].sum()
    cb = (w[pts, None] * B[pts]).sum(0) / w[pts].sum()
    A0 = np.where(pts[None, :, None], A - ca[:, None], A)
    B0 = np.where(pts[:, None], B - cb, B)
    H = np.einsum("r,sri,rj->sij", np.abs(w), A0, B0)
    U, _, Vt = np.linalg.svd(H)
    det = np.sign(np.linalg.det(np.einsum("sji,skj->sik", Vt, U)))
    det[det == 0] = 1.0
    D = np.zeros((len(A), 3, 3))
    D[:, 0, 0] = D[:, 1, 1] = 1.0
    D[:, 2, 2] = det
    R = np.einsum("sji,sjk,slk->sil", Vt, D, U)
    t = cb - np.einsum("sij,sj->si", R, ca)
    res = np.einsum("r,sr->s", np.abs(w), np.sum((np.einsum("sij,srj->sri", R, A0) - B0) ** 2, axis=2))
    return R, t, res


POSTURES = 256
"""How many seeded random postures (besides mid-range) the palm registration chooses from."""


def _postures(h: Hand, mid: FloatArray, grasping: Any, seed: int) -> FloatArray:
    """Mid-range and random postures of the grasping joints within limits and couplings (others open)."""
    from .._validate import make_rng

    rng = make_rng(seed)
    u = rng.uniform(0.05, 0.95, size=(POSTURES, h.n_joints))
    out = [mid]
    for row in u:
        q = h.project(np.where(grasping, h.lower + row * (h.upper - h.lower), h.open_q))
        out.append(q)
    return np.array(out)


# ------------------------------------------------------------------------------------ synthesis
def hand_grasps(obj: Any, hand: Any = "shadow", *, mu: float = 0.5, fingers: int | None = None, top: int = 10,
                contact_sets: int = 24, assignments: int = 2, seed: int = 0, tip_tolerance: float = 1e-3,
                penetration_tolerance: float = 1e-3, angle_tolerance: float = math.radians(40.0),
                pressing: str = "span",
                pregrasp_open: float = 0.25, squeeze_force: float = 3.0, servo_kp: float = 5.0,
                contacts: str = "hand",
                evaluations: int | None = None) -> HandGrasps:
    """Hand configurations (palm pose and joints) that make certified force-closure grasps.

    See the module's documentation for the method and what every accepted grasp satisfies.

    Parameters
    ----------
    obj : Mesh, str or trimesh.Trimesh
        The object at its real size (metres for the built-in hands).
    hand : str, path or Hand
        A built-in hand name or an MJCF/URDF file (:func:`polydactyl.hands.load_hand`).
    mu : float
        Friction coefficient of the fingertips on the object.
    fingers : int, optional
        How many fingertips make contact (the first ones of :attr:`Hand.fingertips`, the thumb first):
        3 by default; at most 5 (the planner's limit).
    top : int
        How many configurations to return at most.
    contact_sets : int
        How many of the planner's best contact sets to try.
    assignments : int
        How many contact-to-fingertip assignments (the best by registration) to try per set.
    seed : int
    tip_tolerance, penetration_tolerance : float
        Largest pad-point distance from the surface and largest penetration accepted (object units).
    angle_tolerance : float
        Largest angle (radians) between a contact's inward normal and the directions its finger can push
        its pad (see ``pressing``).
    pressing : {"span", "pad"}
        ``span`` (default): the directions a finger's own joints move its pad point (the span of its
        Jacobian in the couplings' coordinates, either sign: a one-joint finger pushes along one line, a
        finger with abduction in a plane or everywhere), at the configuration found. ``pad``: the pad's
        press direction (where it moves when the finger closes), which the IK must turn to the normal.
    pregrasp_open : float
        Share of each grasping joint's range that the pregrasp opens (less when that path to the grasp
        meets the object; see the module's documentation).
    squeeze_force, servo_kp : float
        Mean pad force of the squeeze (N) and the position servos' stiffness it assumes (N m/rad; N/m for
        slides): the squeeze targets are ``q + J^T f / servo_kp``.
    contacts : {"hand", "planner"}
        Where the contact sets come from. ``hand`` (default): sets shaped like the hand's own grasp, the
        thumb on a surface point and the other fingertips across the object from it (along the thumb's
        inward normal), spaced as the hand's fingertips are and kept when force closure (exact cones), best
        epsilon first. ``planner``: :func:`polydactyl.plan`'s best sets by epsilon (often spread where no
        hand reaches, since the planner does not know the hand).
    evaluations : int, optional
        The planner's evaluation budget with ``contacts="planner"`` (its default when None).
    """
    from ..closure import force_closure
    from ..objects import Mesh, load
    from ..quality import epsilon as eps_of
    from ..synthesis.planner import DEFAULT_EVALUATIONS, plan

    t0 = time.perf_counter()
    h = load_hand(hand)
    m = load(obj)
    if not isinstance(m, Mesh):
        if hasattr(m, "to_mesh") and int(getattr(m, "dimension", 3)) == 3:
            m = m.to_mesh(3)
        else:
            raise InvalidInputError(f"hand grasps need a 3D object; {getattr(m, 'name', m)} is planar")
    for name, val, lo in (("top", top, 1), ("contact_sets", contact_sets, 1),
                          ("assignments", assignments, 1)):
        if isinstance(val, bool) or not isinstance(val, int) or not lo <= val <= 100_000:
            raise InvalidInputError(f"{name} must be an integer in [{lo}, 100000], got {val!r}")
    if not (isinstance(mu, int | float) and math.isfinite(mu) and mu > 0):
        raise InvalidInputError(f"mu must be a positive number (the fingertips' friction), got {mu!r}")
    if h.n_fingertips < 3:
        raise InvalidInputError(
            f"{h.name} has {h.n_fingertips} fingertips; hand grasps certify 3 to 5 point contacts in 3D. "
            "For a parallel-jaw gripper use gripper_poses (polydactyl poses --gripper SPEC; with "
            "--geometry model a spec naming this model collides its true geometry: franka names panda)")
    k = 3 if fingers is None else fingers
    if isinstance(k, bool) or not isinstance(k, int) or not 3 <= k <= min(5, h.n_fingertips):
        raise InvalidInputError(f"fingers must be an integer from 3 to {min(5, h.n_fingertips)} ({h.name}'s "
                                f"fingertips, at most the planner's 5), got {fingers!r}")
    rho = float(m.largest_radius)
    c0 = np.asarray(m.centroid, dtype=np.float64)
    tip_r = _tip_radius(h, k)
    mid = h.project(0.5 * (h.lower + h.upper))
    used = np.arange(k)
    if contacts == "planner":  # the planner's best sets by epsilon, as many contacts as fingertips
        pl = plan(m, fingers=k, mu=mu, top=contact_sets, seed=seed,
                  evaluations=evaluations if evaluations is not None else DEFAULT_EVALUATIONS,
                  finger_radius=tip_r, clearance=tip_r)
        sets = [(np.asarray(g.points, dtype=np.float64), np.asarray(g.normals, dtype=np.float64),
                 float(g.epsilon)) for g in pl.grasps]
    elif contacts == "hand":
        sets = _hand_shaped_sets(m, h, mid, used, mu, contact_sets, seed, tip_r)
    else:
        raise InvalidInputError(f"contacts must be 'hand' or 'planner', got {contacts!r}")
    geo = _Geometry(h, m)
    # the palm and the grasping fingers' links below their tips: the tips' pads are re-chosen to touch
    # without cutting in, and the other fingers are placed afterwards
    from .model import _ancestors

    chain = {b for i in used for b in _ancestors(h.model, int(h._tip_ids[i]))[1:]}
    avoid = _Avoid(geo, m, 0.25 * penetration_tolerance, chain)
    avoid_self: _Avoid | None = None  # the same with the hand's own contacts, built on first need
    rejected = {"unreachable": 0, "tip_off_surface": 0, "penetrates": 0, "self_collides": 0,
                "cannot_press": 0, "not_closure": 0, "duplicate": 0, "approach_blocked": 0}
    if pressing not in ("span", "pad"):
        raise InvalidInputError(f"pressing must be 'span' or 'pad', got {pressing!r}")
    # with "span" the IK reaches positions (the press directions a soft preference) and the pushing angle
    # is checked at the configuration found; with "pad" the IK itself demands the pads face the normals
    ik_angle = math.pi if pressing == "span" else angle_tolerance
    out: list[HandGrasp] = []
    attempts = 0
    free_joint = np.isin(h._joint_tip, used, invert=True) & (h._joint_tip >= 0)
    grasping = ~free_joint
    postures = _postures(h, mid, grasping, seed)
    postures = postures[[geo.self_penetration(qp, np.eye(4)) <= penetration_tolerance for qp in postures]]
    frames = [h.fingertip_frames(qp) for qp in postures]
    Ps = np.array([f[0][used] for f in frames])
    Ds = np.array([f[1][used] for f in frames])
    A_all = np.concatenate([Ps, Ds], axis=1)  # (postures, 2k, 3)
    w = np.concatenate([np.ones(k), -np.full(k, (0.3 * rho) ** 2)])
    for P, N, planned in sets:
        if len(out) >= top:
            break
        # assignments of contacts to fingertips and a posture each, scored by registration: the palm pose
        # that best lays the posture's pads and press directions onto the contacts and inward normals
        scored = []
        for perm in itertools.permutations(range(k)):
            B = np.concatenate([P[list(perm)], N[list(perm)]])
            Rb, tb, res = _kabsch_batch(A_all, B, w)
            j = int(np.argmin(res))
            scored.append((float(res[j]), perm, Rb[j], tb[j], postures[j]))
        scored.sort(key=lambda s: s[0])
        for _res, perm, R, t, posture in scored[:assignments]:
            attempts += 1
            pose0 = np.eye(4)
            pose0[:3, :3] = R
            pose0[:3, 3] = t
            q0 = posture
            targets = P[list(perm)]
            normals = N[list(perm)]
            # first the pads' directions with their positions, then the positions polished (the directions
            # and the posture a faint preference): a fingertip cannot always face its normal exactly
            r = h.ik(targets, fingers=used, normals=normals, q0=q0, pose0=pose0, tol=0.5 * tip_tolerance,
                     angle_tol=ik_angle, max_iter=60)
            if not r or avoid(r.q, r.pose)[2].max(initial=0.0) > 0:
                # the positions polished with the hand pushed out of the object (the directions and the
                # posture a faint preference)
                r = h.ik(targets, fingers=used, normals=normals, q0=r.q, pose0=r.pose,
                         tol=0.5 * tip_tolerance, angle_tol=ik_angle, normal_weight=1e-3,
                         posture_weight=1e-5, max_iter=100, avoid=avoid)
            # each pad is then re-chosen as its fingertip's deepest point along the contact's normal (a
            # convex tip touching the contact's tangent plane there does not cut into the object) and the
            # positions polished again
            hk = h
            for _ in range(2):
                if r.position_error.max() > 5 * tip_tolerance:
                    break
                hk = _pads_along(hk, r.q, r.pose, used, normals, geo)
                r = hk.ik(targets, fingers=used, normals=normals, q0=r.q, pose0=r.pose,
                          tol=0.5 * tip_tolerance, angle_tol=ik_angle, normal_weight=1e-3,
                          posture_weight=1e-5, max_iter=60, avoid=avoid)
            if not r:
                rejected["unreachable"] += 1
                continue
            q = r.q.copy()
            pose = r.pose
            # the other fingers: open, half closed or closed, whichever keeps them out of the object
            best_q, best_pen = q, math.inf
            for target in (h.open_q, mid, h.project(np.where(h.closing > 0, h.upper, h.lower))):
                trial = h.project(np.where(free_joint, target, q))
                if np.abs(trial[~free_joint] - q[~free_joint]).max(initial=0.0) > 1e-9:
                    continue  # the projection moved a grasping joint (a coupling across fingers)
                pen = geo.penetration(trial, pose)
                if pen < best_pen:
                    best_q, best_pen = trial, pen
                if pen <= penetration_tolerance:
                    break
            q = best_q
            if best_pen > penetration_tolerance:
                rejected["penetrates"] += 1
                continue
            selfpen = geo.self_penetration(q, pose)
            if selfpen > penetration_tolerance:
                # the hand closed into itself (two fingers drawn onto nearby contacts): polish once more with
                # its own contacts in the avoid term, from here (the other fingers as placed)
                if avoid_self is None:
                    avoid_self = _Avoid(geo, m, 0.25 * penetration_tolerance, chain,
                                        self_margin=0.25 * penetration_tolerance)
                r2 = hk.ik(targets, fingers=used, normals=normals, q0=q, pose0=pose, tol=0.5 * tip_tolerance,
                           angle_tol=ik_angle, normal_weight=1e-3, posture_weight=1e-5, max_iter=100,
                           avoid=avoid_self)
                if r2:
                    pen2 = geo.penetration(r2.q, r2.pose)
                    self2 = geo.self_penetration(r2.q, r2.pose)
                    if pen2 <= penetration_tolerance and self2 <= penetration_tolerance:
                        q, pose, best_pen, selfpen = r2.q.copy(), r2.pose, pen2, self2
            if selfpen > penetration_tolerance:
                rejected["self_collides"] += 1
                continue
            pads, press = hk.fingertip_frames(q, pose)
            pads, press = pads[used], press[used]
            closest, dist, tri = geo.tm.nearest.on_surface(pads)
            dist = np.asarray(dist, dtype=np.float64)
            if dist.max() > tip_tolerance:
                rejected["tip_off_surface"] += 1
                continue
            Pm = np.asarray(closest, dtype=np.float64)
            Nm = -np.asarray(geo.tm.face_normals[np.asarray(tri)], dtype=np.float64)
            if pressing == "span":
                angle = _push_angles(hk, q, pose, used, Nm)
            else:
                angle = np.arccos(np.clip(np.einsum("ij,ij->i", press, Nm), -1.0, 1.0))
            if angle.max() > angle_tolerance:
                rejected["cannot_press"] += 1
                continue
            cert = force_closure(Pm, Nm, mu, torque_reference=c0, torque_scale=rho)
            if not bool(cert):
                rejected["not_closure"] += 1
                continue
            e = float(eps_of(Pm, Nm, mu, torque_reference=c0, torque_scale=rho).value)
            if any(np.abs(g.palm_pose - pose).max() < 1e-6 and np.abs(g.q - q).max() < 1e-6 for g in out):
                rejected["duplicate"] += 1
                continue
            grasping = ~free_joint
            pre = _pregrasp(h, geo, q, pose, grasping, pregrasp_open, penetration_tolerance)
            if pre is None:
                rejected["approach_blocked"] += 1
                continue
            sq = _squeeze(hk, q, pose, used, Pm, Nm, mu, c0, rho, squeeze_force, servo_kp, grasping)
            out.append(HandGrasp(pose, q, pre, sq, tuple(h.fingertips[i] for i in used), Pm, Nm, dist, angle,
                                 best_pen, selfpen, True, e, planned, cert))
            break  # one configuration per contact set
    out.sort(key=lambda g: -g.epsilon)
    settings = {"contacts": contacts, "contact_sets": contact_sets, "assignments": assignments, "seed": seed,
                "tip_tolerance": tip_tolerance, "penetration_tolerance": penetration_tolerance,
                "angle_tolerance": angle_tolerance, "pressing": pressing, "pregrasp_open": pregrasp_open,
                "squeeze_force": squeeze_force, "servo_kp": servo_kp,
                "fingertip_radius": tip_r, "cone": "exact (certificate); pyramid:8 (epsilon)",
                "torque_reference": c0.tolist(), "torque_scale": rho}
    return HandGrasps(out[:top], h, str(m.name), float(mu), tuple(h.fingertips[i] for i in used), len(sets),
                      attempts, rejected, time.perf_counter() - t0, settings)


# the shares of ``pregrasp_open`` tried, widest first, and the configurations checked along each path
_OPENINGS = (1.0, 0.5, 0.25, 0.1)
_APPROACH_STEPS = 8


def _pregrasp(h: Hand, geo: _Geometry, q: FloatArray, pose: FloatArray, grasping: Any, open_share: float,
              tolerance: float) -> FloatArray | None:
    """The widest pregrasp whose straight joint path to ``q`` stays out of the object, or None.

    The replay (:func:`polydactyl.physics.verify_hand`) moves the servo targets linearly from the pregrasp
    to the grasp, so the joints follow that segment: a pregrasp that opens a finger into the object, or a
    path that sweeps through it, throws the free object before the fingers close. The grasping joints
    open by ``open_share`` of their range, then half, a quarter and a tenth of it; ``_APPROACH_STEPS``
    configurations of the segment (the pregrasp included, the grasp itself checked already) must each
    penetrate by at most ``tolerance``.
    """
    span = h.upper - h.lower
    for share in _OPENINGS:
        pre = h.project(np.where(grasping, q - h.closing * (share * open_share) * span, q))
        if all(geo.penetration(h.project(pre + s * (q - pre)), pose) <= tolerance
               for s in np.arange(_APPROACH_STEPS) / _APPROACH_STEPS):
            return pre
    return None


def _push_angles(h: Hand, q: FloatArray, pose: FloatArray, used: Any, N: FloatArray) -> FloatArray:
    """Per used fingertip: the angle between its contact normal and the span of its own joints' motions."""
    jp, _ = h.jacobians(q, pose)
    B = h._basis
    out = np.zeros(len(used))
    for j, i in enumerate(used):
        own = h._joint_tip == i
        J = jp[i][:, 6:][:, own] @ B[own]  # pad velocity per reduced coordinate moving this finger
        U, sv, _ = np.linalg.svd(J, full_matrices=False)
        span = U[:, sv > 1e-6 * max(float(sv.max(initial=0.0)), 1e-300)]
        c = float(np.linalg.norm(span.T @ N[j])) if span.size else 0.0
        out[j] = math.acos(min(1.0, c))
    return out


def _squeeze(h: Hand, q: FloatArray, pose: FloatArray, used: Any, P: FloatArray, N: FloatArray, mu: float,
             ref: FloatArray, scale: float, force: float, kp: float, grasping: Any) -> FloatArray:
    """Squeeze targets: the servos' torques ``kp (target - q) = J^T f`` press with balanced forces ``f``."""
    from ..closure import force_closure

    r = force_closure(P, N, mu, cone="pyramid:8", torque_reference=ref, torque_scale=scale)
    f = np.asarray(r.forces, dtype=np.float64).reshape(len(P), -1)[:, :3]
    norms = np.linalg.norm(f, axis=1)
    if not r.equilibrium or norms.max() <= 0:
        f = N.copy()  # no balance to follow: press along the normals
        norms = np.ones(len(P))
    # fingers the balance leaves idle still press a little, along their normals
    floor = 0.05 * norms.max()
    f = np.where((norms < floor)[:, None], floor * N, f)
    f *= force / np.linalg.norm(f, axis=1).mean()
    jp, _ = h.jacobians(q, pose)
    tau = np.einsum("kcj,kc->j", jp[used][:, :, 6:], f)
    return h.project(np.where(grasping, q + tau / kp, q))


def _pads_along(h: Hand, q: FloatArray, pose: FloatArray, used: Any, normals: FloatArray, geo: _Geometry
                ) -> Hand:
    """The hand with each used fingertip's pad at its geometry's deepest point along its contact's normal.

    At configuration ``q`` and ``pose``; the normals are the contacts' inward normals.
    """
    import dataclasses

    d = h._forward(q, pose)
    pad = h.pad.copy()
    for j, i in enumerate(used):
        b = int(h._tip_ids[i])
        sel = [g for g, body in enumerate(geo.body) if body == b]
        if not sel:
            continue
        local = np.concatenate([geo.local[g] for g in sel])
        R = d.xmat[b].reshape(3, 3)
        depth = local @ (R.T @ normals[j])
        pad[i] = local[int(np.argmax(depth))]
    return dataclasses.replace(h, pad=pad)


def _hand_shaped_sets(m: Any, h: Hand, mid: FloatArray, used: Any, mu: float, n_sets: int, seed: int,
                      tip_r: float) -> list[tuple[FloatArray, FloatArray, float]]:
    """Certified contact sets in the hand's own shape: a thumb contact, the others across from it."""
    from .._validate import make_rng
    from ..closure import force_closure
    from ..quality import epsilon as eps_of

    tm = m.trimesh
    rho = float(m.largest_radius)
    c0 = np.asarray(m.centroid, dtype=np.float64)
    P_open, _ = h.fingertip_frames(h.open_q)
    P_mid, _ = h.fingertip_frames(mid)
    k = len(used)
    aperture = float(np.max(np.linalg.norm(P_open[used[1:]] - P_open[used[0]], axis=1)))
    others = P_mid[used[1:]]
    spread = others - others.mean(axis=0)
    lateral = float(np.linalg.norm(spread, axis=1).max()) if k > 2 else 0.0
    # the fingers' offsets along one lateral direction, as at mid-range (the line of the fingertips)
    axis = spread[np.argmax(np.linalg.norm(spread, axis=1))] if k > 2 else np.zeros(3)
    offsets = spread @ (axis / max(float(np.linalg.norm(axis)), 1e-300)) if k > 2 else np.zeros(0)
    rng = make_rng(seed)
    n_try = max(8 * n_sets, 200)
    pts, face = tm.sample(n_try, return_index=True, seed=int(rng.integers(2**31)))
    pts = np.asarray(pts, dtype=np.float64)
    nin = -np.asarray(tm.face_normals[face], dtype=np.float64)
    hits, ray, _ = tm.ray.intersects_location(pts + 1e-6 * rho * nin, nin, multiple_hits=False)
    far = np.full((n_try, 3), np.nan)
    far[np.asarray(ray, dtype=np.int64)] = hits
    out: list[tuple[FloatArray, FloatArray, float]] = []
    candidates_P, candidates_N = [], []
    for i in range(n_try):
        if not np.all(np.isfinite(far[i])):
            continue
        width = float(np.linalg.norm(far[i] - pts[i]))
        if width > 0.95 * aperture or width < 2 * tip_r:
            continue
        n = nin[i]
        helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        u = np.cross(n, helper)
        u /= np.linalg.norm(u)
        v = np.cross(n, u)
        roll = float(rng.uniform(0, 2 * math.pi))
        t = math.cos(roll) * u + math.sin(roll) * v
        guess = far[i] + offsets[:, None] * t if k > 2 else far[i][None]
        near, _, tri = tm.nearest.on_surface(guess)
        P = np.concatenate([pts[i][None], np.asarray(near, dtype=np.float64)])
        N = np.concatenate([n[None], -np.asarray(tm.face_normals[np.asarray(tri)], dtype=np.float64)])
        if k > 2 and np.min(np.linalg.norm(P[1:, None] - P[None, 1:], axis=2) + 1e9 * np.eye(k - 1)) < \
                min(2 * tip_r, 0.5 * lateral):
            continue  # fingertips on one spot (the surface turned them together)
        candidates_P.append(P)
        candidates_N.append(N)
    if not candidates_P:
        return out
    Pb = np.array(candidates_P)
    Nb = np.array(candidates_N)
    cert = force_closure(Pb, Nb, mu, torque_reference=c0, torque_scale=rho)
    ok = np.flatnonzero(np.atleast_1d(cert.closure))
    if not len(ok):
        return out
    e = np.atleast_1d(eps_of(Pb[ok], Nb[ok], mu, torque_reference=c0, torque_scale=rho).value)
    order = np.argsort(-e, kind="stable")[:n_sets]
    return [(Pb[ok[j]], Nb[ok[j]], float(e[j])) for j in order]


def _tip_radius(h: Hand, k: int) -> float:
    """A fingertip's radius of curvature, roughly: half the smallest extent of its collision geometry."""
    m = h.model
    radii = []
    for i in range(k):
        b = int(h._tip_ids[i])
        pts = [_geom_points(m, g) for g in range(m.ngeom)
               if m.geom_bodyid[g] == b and (m.geom_contype[g] or m.geom_conaffinity[g])]
        if pts:
            P = np.concatenate(pts)
            radii.append(0.5 * float(np.min(np.ptp(P, axis=0))))
    return float(np.median(radii)) if radii else 0.0
