r"""Collision-free gripper poses from the exact antipodal face pairs of a mesh, and palm poses for hands.

Parallel jaws (:func:`gripper_poses`):

1. **Contacts.** The mesh's antipodal face pairs within the friction angle (exact,
   :func:`polydactyl.antipodal_face_pairs`), with every contact kept half a pad from sharp edges so the pad
   fits on its face; the pairs whose centroid chord fits the stroke are taken best margin first and given
   their witness chord (the chord deepest inside both cones). A chord wider than ``max_opening`` or narrower
   than ``min_opening`` is dropped.
2. **Poses.** The closing axis x is the chord, the TCP its midpoint; the approach direction z is swept about
   x in ``angles`` equal steps. The gripper is checked open to ``width + 2 margin`` (at most its stroke).
3. **Collision.** The palm and finger boxes against the mesh, by FCL (python-fcl's bounding-volume
   hierarchy over the triangles: non-convex meshes need no decomposition). FCL tests surfaces, not volumes;
   a box wholly inside the solid would be missed, but each finger box holds a point just outside its contact
   (the chord leaves the solid there) and the palm touches the fingers, so a box that reaches into the solid
   crosses the surface. Only the final pose is checked, not the approach path.
4. **Quality** = ``epsilon * robustness``. ``epsilon``: Ferrari–Canny (L1) of the two contacts as soft fingers
   (8-sided pyramids, torsional friction 1% of the object's largest radius, torques about the centroid scaled
   by the largest radius): the grasp's resistance. ``robustness``: the fraction of ``perturbations`` poses
   drawn within the pose error (``pose_error``: 5 mm, 5 degrees by default) whose fingers, closing along
   the perturbed axis from the opened pose, still meet the object with both contacts inside their friction
   cones (rays from the open fingers to the first faces they meet; on a curved mesh these are often other
   faces than the nominal ones, which is what a real pose error does).

Hands (:func:`hand_poses`): for each of ``plan``'s k-finger grasps, palm poses from which every fingertip
reaches its contact (within ``reach`` of the palm origin, on its +z side), with the palm box and the
fingertip spheres (resting on their contacts) free of the object. No joint kinematics is modelled.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit

from .._typing import FloatArray, IntArray
from ..errors import DegenerateGeometryError, InvalidInputError, MissingDependencyError
from .spec import GripperSpec, HandSpec, load_gripper

__all__ = ["GripperPose", "GripperPoses", "HandPose", "HandPoses", "gripper_poses", "hand_poses"]


def _fcl() -> Any:
    try:
        import fcl
    except ImportError as exc:
        raise MissingDependencyError(
            "collision checking of gripper poses needs python-fcl: pip install 'polydactyl[grippers]'"
        ) from exc
    return fcl


@dataclass(frozen=True)
class GripperPose:
    """One collision-free parallel-jaw pose.

    Attributes
    ----------
    pose : (4, 4) float
        The gripper frame in the object frame (see :mod:`polydactyl.grippers.spec`).
    width : float
        Distance between the two contacts (the pads close to it).
    opening : float
        The opening at which the pose was checked free of collision.
    contacts, normals : (2, 3) float
        Contact points (on the ``-x`` finger first) and inward unit normals.
    faces : (2,) int
    epsilon, robustness, quality : float
    angle : float
        The approach direction's angle about the closing axis (radians).
    """

    pose: FloatArray
    width: float
    opening: float
    contacts: FloatArray
    normals: FloatArray
    faces: IntArray
    epsilon: float
    robustness: float
    quality: float
    angle: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {"pose": self.pose.tolist(), "width": self.width, "opening": self.opening,
                "contacts": self.contacts.tolist(), "normals": self.normals.tolist(),
                "faces": [int(x) for x in self.faces], "epsilon": self.epsilon, "robustness": self.robustness,
                "quality": self.quality, "angle": self.angle}


@dataclass(frozen=True)
class GripperPoses:
    """Ranked collision-free poses and what it took to find them.

    Attributes
    ----------
    poses : list of GripperPose
        Best quality first.
    gripper : GripperSpec
    mu : float
    chords : int
        Witness chords that fit the stroke.
    checked : int
        Poses tested for collision.
    collision_free : int
        Poses that passed (all of them are in ``poses`` unless ``top`` cut the list).
    seconds : float
    settings : dict
    """

    poses: list[GripperPose]
    gripper: GripperSpec
    mu: float
    chords: int
    checked: int
    collision_free: int
    seconds: float
    settings: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.poses)

    def __getitem__(self, i: int) -> GripperPose:
        return self.poses[i]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields (the ``poses`` document)."""
        return {"gripper": self.gripper.to_dict(), "mu": self.mu, "chords": self.chords,
                "checked": self.checked, "collision_free": self.collision_free, "seconds": self.seconds,
                "settings": self.settings,
                "frame": "gripper frame in the object frame: origin at the TCP, z approach, x closing, "
                         "y = z x x; flange at z = -tcp_offset",
                "poses": [p.to_dict() for p in self.poses]}


def _frames(x: FloatArray, angles: FloatArray) -> FloatArray:
    """Rotations (len(x), len(angles), 3, 3) with first column x and the third swept about it."""
    helper = np.where(np.abs(x[:, :1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
    u = np.cross(x, helper)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(x, u)
    z = np.cos(angles)[None, :, None] * u[:, None] + np.sin(angles)[None, :, None] * v[:, None]
    xx = np.broadcast_to(x[:, None], z.shape)
    y = np.cross(z, xx)
    return np.stack([xx, y, z], axis=-1)


class _Collider:
    """The object's triangles in FCL, and boxes tested against them."""

    def __init__(self, vertices: FloatArray, faces: IntArray) -> None:
        fcl = _fcl()
        self.fcl = fcl
        bvh = fcl.BVHModel()
        bvh.beginModel(len(vertices), len(faces))
        bvh.addSubModel(np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int32))
        bvh.endModel()
        self.obj = fcl.CollisionObject(bvh, fcl.Transform())
        self._boxes: dict[tuple[float, float, float], Any] = {}
        self.request = fcl.CollisionRequest()
        self.queries = 0

    def box_hits(self, R: FloatArray, t: FloatArray, extents: FloatArray) -> bool:
        key = (float(extents[0]), float(extents[1]), float(extents[2]))
        o = self._boxes.get(key)
        if o is None:
            o = self.fcl.CollisionObject(self.fcl.Box(*key), self.fcl.Transform())
            self._boxes[key] = o
        o.setTransform(self.fcl.Transform(R, t))
        self.queries += 1
        return bool(self.fcl.collide(self.obj, o, self.request, self.fcl.CollisionResult()))

    def sphere_hits(self, c: FloatArray, r: float) -> bool:
        o = self.fcl.CollisionObject(self.fcl.Sphere(r), self.fcl.Transform(c))
        self.queries += 1
        return bool(self.fcl.collide(self.obj, o, self.request, self.fcl.CollisionResult()))


@njit(cache=True)
def _first_hits(T: FloatArray, orig: FloatArray, dirs: FloatArray, tmax: float
                ) -> tuple[IntArray, FloatArray]:  # pragma: no cover - numba
    """The first face each ray meets within ``tmax`` (Moller–Trumbore; -1 when none)."""
    n = orig.shape[0]
    face = np.full(n, -1, dtype=np.int64)
    dist = np.full(n, np.inf)
    for r in range(n):
        ox, oy, oz = orig[r, 0], orig[r, 1], orig[r, 2]
        dx, dy, dz = dirs[r, 0], dirs[r, 1], dirs[r, 2]
        best = tmax
        for f in range(T.shape[0]):
            e1x, e1y, e1z = T[f, 1, 0] - T[f, 0, 0], T[f, 1, 1] - T[f, 0, 1], T[f, 1, 2] - T[f, 0, 2]
            e2x, e2y, e2z = T[f, 2, 0] - T[f, 0, 0], T[f, 2, 1] - T[f, 0, 1], T[f, 2, 2] - T[f, 0, 2]
            px, py, pz = dy * e2z - dz * e2y, dz * e2x - dx * e2z, dx * e2y - dy * e2x
            det = e1x * px + e1y * py + e1z * pz
            if abs(det) < 1e-300:
                continue
            inv = 1.0 / det
            sx, sy, sz = ox - T[f, 0, 0], oy - T[f, 0, 1], oz - T[f, 0, 2]
            u = (sx * px + sy * py + sz * pz) * inv
            if u < 0.0 or u > 1.0:
                continue
            qx, qy, qz = sy * e1z - sz * e1y, sz * e1x - sx * e1z, sx * e1y - sy * e1x
            v = (dx * qx + dy * qy + dz * qz) * inv
            if v < 0.0 or u + v > 1.0:
                continue
            t = (e2x * qx + e2y * qy + e2z * qz) * inv
            if 0.0 <= t < best:
                best = t
                face[r] = f
        if face[r] >= 0:
            dist[r] = best
    return face, dist


def _random_rotations(rng: np.random.Generator, n: int, max_angle: float) -> FloatArray:
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    ang = rng.uniform(0.0, max_angle, size=n)
    K = np.zeros((n, 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -axis[:, 2], axis[:, 1], -axis[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = axis[:, 2], -axis[:, 1], axis[:, 0]
    s, c = np.sin(ang)[:, None, None], np.cos(ang)[:, None, None]
    return np.eye(3)[None] + s * K + (1 - c) * (K @ K)


def _robustness(tri: FloatArray, inward: FloatArray, R: FloatArray, c: FloatArray, opening: float,
                theta: float, dR: FloatArray, dt: FloatArray) -> float:
    """Fraction of perturbed poses whose closing fingers meet the object inside both friction cones."""
    Rp = dR @ R
    cp = c[None] + dt
    x = Rp[:, :, 0]
    half = 0.5 * opening
    # only faces near the fingers' closing segments can be met
    lo = c - half - np.linalg.norm(dt, axis=1).max() - 1e-9
    hi = c + half + np.linalg.norm(dt, axis=1).max() + 1e-9
    near = np.flatnonzero(np.all(tri.max(axis=1) >= lo, axis=1) & np.all(tri.min(axis=1) <= hi, axis=1))
    if not len(near):
        return 0.0
    T = np.ascontiguousarray(tri[near])
    orig = np.concatenate([cp - half * x, cp + half * x])
    dirs = np.concatenate([x, -x])
    f, d = _first_hits(T, np.ascontiguousarray(orig), np.ascontiguousarray(dirs), 2.0 * half)
    n = len(dt)
    fa, fb = f[:n], f[n:]
    ok = (fa >= 0) & (fb >= 0) & (d[:n] + d[n:] < 2.0 * half)
    ca = np.cos(theta)
    na = inward[near[np.maximum(fa, 0)]]
    nb = inward[near[np.maximum(fb, 0)]]
    ok &= np.einsum("ij,ij->i", na, x) >= ca
    ok &= np.einsum("ij,ij->i", nb, -x) >= ca
    return float(ok.mean())


def gripper_poses(obj: Any, gripper: Any = "franka", mu: float = 0.5, *, top: int | None = None,
                  pairs: int = 400, angles: int = 24, margin: float = 0.01, perturbations: int = 32,
                  pose_error: tuple[float, float] = (0.005, math.radians(5.0)), robust_top: int = 300,
                  seed: int = 0) -> GripperPoses:
    """Collision-free parallel-jaw poses on a mesh, ranked by quality (see the module docstring).

    Parameters
    ----------
    obj : Mesh or str
        At its real size (metres): a URDF's collision mesh, or a mesh file in metres.
    gripper : str, path, dict or GripperSpec
        ``franka``, ``robotiq_2f85``, a spec file, ...
    mu : float
        Friction coefficient (> 0).
    top : int, optional
        Keep the best ``top`` poses (default: all collision-free poses).
    pairs : int
        Antipodal face pairs (best margin first, fitting the stroke) given witness chords.
    angles : int
        Approach directions about each chord.
    margin : float
        Extra opening on each side at which collision is checked (the approach clearance).
    perturbations : int
        Perturbed poses per pose for the robustness score.
    pose_error : (float, float)
        Translation (object units) and rotation (radians) bounds of the perturbations.
    robust_top : int
        Robustness is scored for the ``robust_top`` collision-free poses of highest epsilon; the rest keep 0.
    seed : int

    Returns
    -------
    GripperPoses

    Raises
    ------
    InvalidInputError
        Not a mesh, bad parameters, a hand spec, or no antipodal pair that fits the stroke (the message
        gives the narrowest width found).
    """
    from .. import quality
    from ..fingers import FingerSize, shrink_triangles
    from ..objects import Mesh, load
    from ..synthesis.antipodal import antipodal_face_pairs, face_pair_witness

    t0 = time.perf_counter()
    g = load_gripper(gripper)
    if not isinstance(g, GripperSpec):
        raise InvalidInputError(f"{g.name} is a hand spec; use hand_poses (CLI: polydactyl poses --hand)")
    m = load(obj) if isinstance(obj, str) else obj
    if not isinstance(m, Mesh):
        raise InvalidInputError(f"gripper poses need a 3D mesh, got {type(m).__name__}")
    if not (isinstance(mu, (int, float)) and math.isfinite(mu) and mu > 0):
        raise InvalidInputError(f"mu must be > 0, got {mu!r}")
    for name, val, lo_, hi_ in (("pairs", pairs, 1, 100_000), ("angles", angles, 1, 360),
                                ("perturbations", perturbations, 1, 10_000),
                                ("robust_top", robust_top, 0, 100_000)):
        if isinstance(val, bool) or not isinstance(val, int) or not lo_ <= val <= hi_:
            raise InvalidInputError(f"{name} must be an integer in [{lo_}, {hi_}], got {val!r}")
    if top is not None and (isinstance(top, bool) or not isinstance(top, int) or top < 1):
        raise InvalidInputError(f"top must be a positive integer, got {top!r}")
    if not (math.isfinite(margin) and margin >= 0):
        raise InvalidInputError(f"margin must be >= 0, got {margin!r}")
    size = FingerSize(0.0, g.pad_clearance)
    fp = antipodal_face_pairs(m, mu, clearance=size.clearance)
    if len(fp) == 0:
        raise InvalidInputError(f"{m.name}: no antipodal face pair within the friction angle atan({mu:g}) "
                                f"with contacts {size.clearance:g} from the sharp edges (the {g.name} pads' "
                                "half size)")
    T, _ = shrink_triangles(m, size.clearance, size.sharp_angle)
    cen = T.mean(axis=1)
    cw = np.linalg.norm(cen[fp.faces[:, 1]] - cen[fp.faces[:, 0]], axis=1)
    fits = np.flatnonzero((cw <= g.max_opening) & (cw >= g.min_opening))
    if not len(fits):
        raise InvalidInputError(
            f"{m.name}: no antipodal pair narrower than {g.max_opening * 1000:g} mm (the {g.name} stroke); "
            f"the narrowest is {cw.min() * 1000:.4g} mm: is the mesh in metres?")
    chords, faces = [], []
    for k in fits[:pairs]:
        i, j = (int(x) for x in fp.faces[k])
        ok, ch, _ = face_pair_witness(m, i, j, mu, T)
        w = float(np.linalg.norm(ch[1] - ch[0]))
        if ok and g.min_opening <= w <= g.max_opening and w > 0:
            chords.append(ch)
            faces.append((i, j))
    torsion = 0.01 * float(m.largest_radius)
    settings: dict[str, Any] = {
                "pairs": pairs, "angles": angles, "margin": margin, "perturbations": perturbations,
                "pose_error": [float(pose_error[0]), float(pose_error[1])], "seed": seed,
                "pad_clearance": size.clearance, "torsion": torsion,
                "cone": "pyramid:8", "quality": "epsilon (L1, soft fingers) x robustness"}
    if not chords:
        raise InvalidInputError(f"{m.name}: no witness chord fits the {g.name} stroke "
                                f"[{g.min_opening:g}, {g.max_opening:g}]")
    P = np.asarray(chords)
    F = np.asarray(faces, dtype=np.int64)
    N = np.stack([m.inward_normals[F[:, 0]], m.inward_normals[F[:, 1]]], axis=1)
    W = np.linalg.norm(P[:, 1] - P[:, 0], axis=1)
    X = (P[:, 1] - P[:, 0]) / W[:, None]
    C = 0.5 * (P[:, 0] + P[:, 1])
    ang = np.arange(angles, dtype=np.float64) * (2 * np.pi / angles)
    Rs = _frames(X, ang)
    col = _Collider(m.vertices, m.faces)
    free: list[tuple[int, int, float]] = []
    for k in range(len(P)):
        opening = min(g.max_opening, float(W[k]) + 2 * margin)
        boxes = g.boxes(opening)
        order = [1, 2, 0]  # fingers first: they collide most often
        for a in range(angles):
            R = Rs[k, a]
            if not any(col.box_hits(R, C[k] + R @ boxes[b][1], boxes[b][2]) for b in order):
                free.append((k, a, opening))
    checked = len(P) * angles
    eps = np.zeros(len(P))
    if free:
        used = sorted({k for k, _, _ in free})
        q = quality.epsilon(P[used], N[used], mu, model="soft", torsion=torsion, cone="pyramid:8",
                            torque_reference=np.broadcast_to(m.centroid, (len(used), 3)),
                            torque_scale=np.full(len(used), float(m.largest_radius)))
        eps[used] = np.asarray(q.value, dtype=np.float64).reshape(-1)
    rng = np.random.default_rng(seed)
    dR = _random_rotations(rng, perturbations, float(pose_error[1]))
    dirs = rng.normal(size=(perturbations, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    dt = dirs * (float(pose_error[0]) * rng.uniform(size=(perturbations, 1)) ** (1 / 3))
    theta = float(np.arctan(mu))
    order_free = sorted(range(len(free)), key=lambda t: -eps[free[t][0]])
    rob = np.zeros(len(free))
    tri = m._tri
    inward = m.inward_normals
    for t in order_free[:robust_top]:
        k, a, opening = free[t]
        rob[t] = _robustness(tri, inward, Rs[k, a], C[k], opening, theta, dR, dt)
    out = []
    for t, (k, a, opening) in enumerate(free):
        pose = np.eye(4)
        pose[:3, :3] = Rs[k, a]
        pose[:3, 3] = C[k]
        out.append(GripperPose(pose, float(W[k]), opening, P[k].copy(), N[k].copy(), F[k].copy(),
                               float(eps[k]), float(rob[t]), float(eps[k] * rob[t]), float(ang[a])))
    out.sort(key=lambda p: (-p.quality, -p.epsilon))
    n_free = len(out)
    if top is not None:
        out = out[:top]
    return GripperPoses(out, g, float(mu), len(P), checked, n_free, time.perf_counter() - t0, settings)


@dataclass(frozen=True)
class HandPose:
    """A palm pose from which every fingertip reaches its contact.

    Attributes
    ----------
    pose : (4, 4) float
        The palm frame (origin at the palm's face, z toward the object) in the object frame.
    contacts, normals : (k, 3) float
    fingertips : (k, 3) float
        Fingertip sphere centres (resting on the contacts, outside the object).
    epsilon : float
        The grasp's epsilon from the planner.
    """

    pose: FloatArray
    contacts: FloatArray
    normals: FloatArray
    fingertips: FloatArray
    epsilon: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {"pose": self.pose.tolist(), "contacts": self.contacts.tolist(),
                "normals": self.normals.tolist(), "fingertips": self.fingertips.tolist(),
                "epsilon": self.epsilon}


@dataclass(frozen=True)
class HandPoses:
    """Palm poses for a hand, and how many of the planner's grasps got one.

    Attributes
    ----------
    poses : list of HandPose
    hand : HandSpec
    grasps : int
        The planner's grasps considered.
    grasps_reached : int
        Grasps with at least one palm pose.
    checked : int
        Palm poses tested for collision.
    seconds : float
    """

    poses: list[HandPose]
    hand: HandSpec
    grasps: int
    grasps_reached: int
    checked: int
    seconds: float

    def __len__(self) -> int:
        return len(self.poses)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {"hand": self.hand.to_dict(), "grasps": self.grasps, "grasps_reached": self.grasps_reached,
                "checked": self.checked, "seconds": self.seconds,
                "modelled": "fingertip reach from the palm origin (+z side) and collision of the palm box "
                            "and fingertip spheres; no joint kinematics",
                "poses": [p.to_dict() for p in self.poses]}


def _fibonacci(n: int) -> FloatArray:
    i = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * i / n)
    th = np.pi * (1 + 5 ** 0.5) * i
    return np.c_[np.cos(th) * np.sin(phi), np.sin(th) * np.sin(phi), np.cos(phi)]


def hand_poses(obj: Any, hand: Any = "hand3", mu: float = 0.5, *, grasps: int = 5, directions: int = 64,
               rolls: int = 8, budget: float = 3.0, seed: int = 0) -> HandPoses:
    """Palm poses for a multi-finger hand from the planner's best grasps (see the module docstring).

    Parameters
    ----------
    obj : Mesh or str
    hand : str, path, dict or HandSpec
        ``hand3`` or a spec with ``kind: hand``.
    mu : float
    grasps : int
        How many of ``plan``'s best grasps (with the hand's finger count) to place the palm for.
    directions, rolls : int
        Approach directions (a Fibonacci sphere) and roll angles of the palm about each.
    budget : float
        Seconds for the planner.
    seed : int

    Returns
    -------
    HandPoses
    """
    from ..objects import Mesh, load
    from ..synthesis.planner import plan

    t0 = time.perf_counter()
    h = load_gripper(hand)
    if not isinstance(h, HandSpec):
        raise InvalidInputError(f"{h.name} is a parallel-jaw gripper; use gripper_poses")
    m = load(obj) if isinstance(obj, str) else obj
    if not isinstance(m, Mesh):
        raise InvalidInputError(f"hand poses need a 3D mesh, got {type(m).__name__}")
    for name, val in (("grasps", grasps), ("directions", directions), ("rolls", rolls)):
        if isinstance(val, bool) or not isinstance(val, int) or not 1 <= val <= 10_000:
            raise InvalidInputError(f"{name} must be an integer in [1, 10000], got {val!r}")
    r = h.fingertip_radius
    pl = plan(m, fingers=h.fingers, mu=mu, top=grasps, budget=budget, seed=seed, finger_radius=r, clearance=r)
    col = _Collider(m.vertices, m.faces)
    A = _fibonacci(directions)
    rolls_a = np.arange(rolls) * (2 * np.pi / rolls)
    pc, pe = h.palm_box()
    out: list[HandPose] = []
    checked = 0
    reached = 0
    for gr in pl.grasps:
        p = np.asarray(gr.points, dtype=np.float64)
        n = np.asarray(gr.normals, dtype=np.float64)
        tips = p - (r * 1.001) * n  # the spheres rest on the contacts, outside the object
        if any(col.sphere_hits(tp, r) for tp in tips):
            continue
        q = p.mean(axis=0)
        got = False
        for a in A:
            z = -a  # the palm approaches from direction a, its z toward the object
            # the palm's face behind every fingertip along z, then within reach
            s = float(np.max((tips - q) @ (-z))) + r
            o = q - s * z
            d = np.linalg.norm(tips - o, axis=1)
            if np.any(d > h.reach):
                continue
            helper = np.array([1.0, 0, 0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
            u = np.cross(z, helper)
            u /= np.linalg.norm(u)
            v = np.cross(z, u)
            for ro in rolls_a:
                x = np.cos(ro) * u + np.sin(ro) * v
                R = np.stack([x, np.cross(z, x), z], axis=1)
                checked += 1
                if col.box_hits(R, o + R @ pc, pe):
                    continue
                pose = np.eye(4)
                pose[:3, :3] = R
                pose[:3, 3] = o
                out.append(HandPose(pose, p.copy(), n.copy(), tips.copy(), float(gr.epsilon)))
                got = True
        reached += got
    if not pl.grasps:
        raise DegenerateGeometryError(f"{m.name}: the planner found no {h.fingers}-finger grasp")
    return HandPoses(out, h, len(pl.grasps), reached, checked, time.perf_counter() - t0)
