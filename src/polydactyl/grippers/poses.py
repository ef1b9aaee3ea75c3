r"""Collision-free gripper poses from the exact antipodal face pairs of a mesh, and palm poses for hands.

Parallel jaws (:func:`gripper_poses`):

1. **Contacts.** The mesh's antipodal face pairs within the friction angle (exact,
   :func:`polydactyl.synthesis.antipodal.antipodal_face_pairs`), with every contact kept a quarter of the
   pad's smaller side from sharp edges so the pad's central half rests on its face; the pairs whose centroid
   chord fits the stroke are taken best margin first and given their witness chord (the chord deepest inside
   both cones) and more chords parallel to it (the same direction, so inside both cones too; about 2,000
   chords in all). Half the pairs are the best margins, half drawn at random from the rest, so poses
   spread over the object; the pairs stream through in chunks, so memory stays linear in the faces however
   many pairs there are. A chord wider than ``max_opening`` or narrower than ``min_opening`` is dropped.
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

from .._jit import njit
from .._raycast import ray_triangle
from .._typing import FloatArray, IntArray
from .._validate import make_rng
from ..errors import DegenerateGeometryError, InvalidInputError, MissingDependencyError
from ..units import size_warnings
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
    joints, model_pose : ndarray or None
        With ``geometry="model"``: the model's joint values at ``opening`` (in its ``joint_names`` order) and
        its root frame's pose (4x4, object frame), where the model is checked free of collision.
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
    joints: FloatArray | None = None
    model_pose: FloatArray | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        d = {"pose": self.pose.tolist(), "width": self.width, "opening": self.opening,
             "contacts": self.contacts.tolist(), "normals": self.normals.tolist(),
             "faces": [int(x) for x in self.faces], "epsilon": self.epsilon, "robustness": self.robustness,
             "quality": self.quality, "angle": self.angle}
        if self.joints is not None and self.model_pose is not None:
            d["joints"] = self.joints.tolist()
            d["model_pose"] = self.model_pose.tolist()
        return d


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
    rejected: list[tuple[GripperPose, str]] = field(default_factory=list, repr=False)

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
        self._convex: dict[int, Any] = {}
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

    def convex_hits(self, key: int, hull: tuple[FloatArray, Any], R: FloatArray, t: FloatArray) -> bool:
        """Whether a convex hull (vertices, simplices; cached as ``key``) at ``R, t`` meets the mesh."""
        o = self._convex.get(key)
        if o is None:
            pts, simplices = hull
            faces = np.c_[np.full(len(simplices), 3), simplices].ravel().astype(np.int32)
            o = self.fcl.CollisionObject(self.fcl.Convex(np.asarray(pts, dtype=np.float64), len(simplices),
                                                         faces), self.fcl.Transform())
            self._convex[key] = o
        o.setTransform(self.fcl.Transform(np.ascontiguousarray(R), np.ascontiguousarray(t)))
        self.queries += 1
        return bool(self.fcl.collide(self.obj, o, self.request, self.fcl.CollisionResult()))

    def sphere_hits(self, c: FloatArray, r: float) -> bool:
        o = self.fcl.CollisionObject(self.fcl.Sphere(r), self.fcl.Transform(c))
        self.queries += 1
        return bool(self.fcl.collide(self.obj, o, self.request, self.fcl.CollisionResult()))


@njit()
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
            t = ray_triangle(ox, oy, oz, dx, dy, dz, T[f, 0, 0], T[f, 0, 1], T[f, 0, 2], T[f, 1, 0],
                             T[f, 1, 1], T[f, 1, 2], T[f, 2, 0], T[f, 2, 1], T[f, 2, 2])
            if 0.0 <= t < best:
                best = t
                face[r] = f
        if face[r] >= 0:
            dist[r] = best
    return face, dist


def _parallel_chords(T: FloatArray, chords: FloatArray, faces: IntArray, n: int, lo: float, hi: float,
                     seed: int) -> tuple[FloatArray, IntArray]:
    """More chords of each face pair, parallel to its witness chord (so inside both cones, exactly).

    From ``n`` random points of the (shrunk) first face along the witness direction to the second face's
    plane; kept where they land inside the (shrunk) second face, at a width within ``[lo, hi]``.
    """
    rng = np.random.default_rng(seed)
    k = len(chords)
    d = chords[:, 1] - chords[:, 0]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    A, B = T[faces[:, 0]], T[faces[:, 1]]
    r1, r2 = rng.uniform(size=(2, k, n))
    s1 = np.sqrt(r1)
    w0, w1, w2 = 1 - s1, s1 * (1 - r2), s1 * r2
    a = w0[..., None] * A[:, None, 0] + w1[..., None] * A[:, None, 1] + w2[..., None] * A[:, None, 2]
    nb = np.cross(B[:, 1] - B[:, 0], B[:, 2] - B[:, 0])
    den = np.einsum("ki,ki->k", d, nb)
    t = np.einsum("kni,ki->kn", B[:, None, 0] - a, nb) / np.where(den == 0, np.inf, den)[:, None]
    b = a + t[..., None] * d[:, None]
    # barycentric coordinates of b in B
    e0, e1 = B[:, 1] - B[:, 0], B[:, 2] - B[:, 0]
    q = b - B[:, None, 0]
    d00, d01, d11 = (np.einsum("ki,ki->k", x, y) for x, y in ((e0, e0), (e0, e1), (e1, e1)))
    d20, d21 = np.einsum("kni,ki->kn", q, e0), np.einsum("kni,ki->kn", q, e1)
    det = (d00 * d11 - d01 * d01)[:, None]
    v = (d11[:, None] * d20 - d01[:, None] * d21) / det
    u = (d00[:, None] * d21 - d01[:, None] * d20) / det
    ok = (v >= 0) & (u >= 0) & (u + v <= 1) & (t >= lo) & (t <= hi) & (t > 0)
    kk, nn = np.nonzero(ok)
    return np.stack([a[kk, nn], b[kk, nn]], axis=1), faces[kk]


def _perturbations(seed: int, n: int, pose_error: tuple[float, float]) -> tuple[FloatArray, FloatArray]:
    """``n`` pose errors: rotations (n, 3, 3) within ``pose_error[1]``, translations (n, 3) in a ball.

    The translations are uniform in the ball of radius ``pose_error[0]``.
    """
    rng = np.random.default_rng(seed)
    dR = _random_rotations(rng, n, float(pose_error[1]))
    dirs = rng.normal(size=(n, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    return dR, dirs * (float(pose_error[0]) * rng.uniform(size=(n, 1)) ** (1 / 3))


def _two_finger_epsilon(m: Any, P: FloatArray, N: FloatArray, mu: float, torsion: float) -> FloatArray:
    """Epsilon (L1) of two-contact grasps as soft fingers (8-sided pyramids).

    Torques about the centroid, over the largest radius.
    """
    from .. import quality

    q = quality.epsilon(P, N, mu, model="soft", torsion=torsion, cone="pyramid:8",
                        torque_reference=np.broadcast_to(m.centroid, (len(P), 3)),
                        torque_scale=np.full(len(P), float(m.largest_radius)))
    return np.asarray(q.value, dtype=np.float64).reshape(-1)


def _spec_and_mesh(obj: Any, spec: Any, want: type, what: str) -> tuple[Any, Any]:
    """The gripper or hand spec (of type ``want``) and the mesh, or a clear error."""
    from ..objects import Mesh, load

    g = load_gripper(spec)
    if not isinstance(g, want):
        other = "a hand spec; use hand_poses" if isinstance(g, HandSpec) else \
            "a parallel-jaw gripper; use gripper_poses"
        raise InvalidInputError(f"{g.name} is {other} (CLI: polydactyl poses --gripper {g.name})")
    m = load(obj)
    if not isinstance(m, Mesh):
        raise InvalidInputError(f"{what} need a 3D mesh, got {type(m).__name__}")
    return g, m


def _random_rotations(rng: np.random.Generator, n: int, max_angle: float) -> FloatArray:
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    ang = rng.uniform(0.0, max_angle, size=n)
    K = np.zeros((n, 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -axis[:, 2], axis[:, 1], -axis[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = axis[:, 2], -axis[:, 1], axis[:, 0]
    s, c = np.sin(ang)[:, None, None], np.cos(ang)[:, None, None]
    return np.eye(3)[None] + s * K + (1 - c) * (K @ K)


def _on_face(h: FloatArray, T: FloatArray, tol: float) -> bool:
    """Whether point ``h`` lies on triangle ``T`` within ``tol``."""
    e0, e1 = T[1] - T[0], T[2] - T[0]
    n = np.cross(e0, e1)
    ln = float(np.linalg.norm(n))
    if ln == 0 or abs(float((h - T[0]) @ n)) / ln > tol:
        return False
    q = h - T[0]
    d00, d01, d11, d20, d21 = e0 @ e0, e0 @ e1, e1 @ e1, q @ e0, q @ e1
    det = d00 * d11 - d01 * d01
    v = (d11 * d20 - d01 * d21) / det
    w = (d00 * d21 - d01 * d20) / det
    slack = tol / max(float(np.sqrt(min(d00, d11))), 1e-300)
    return bool(v >= -slack and w >= -slack and v + w <= 1 + slack)


def _robustness(tri: FloatArray, inward: FloatArray, R: FloatArray, c: FloatArray, opening: float,
                theta: float, dR: FloatArray, dt: FloatArray, faces: IntArray | None = None,
                vf: tuple[IntArray, IntArray] | None = None) -> float:
    """Fraction of perturbed poses whose closing fingers meet the object inside both friction cones.

    A finger that meets the surface on an edge or a vertex (as the witness chords of a tessellated curved
    surface often do) may take the contact normal of any face there: it passes if one of those faces has its
    normal inside the cone (``faces`` and the vertex-face incidence ``vf`` give the faces at a point).
    """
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
    hit = f >= 0
    ok = hit[:n] & hit[n:] & (d[:n] + d[n:] < 2.0 * half)
    ca = np.cos(theta)
    face = np.where(hit, near[np.maximum(f, 0)], -1)
    cone = np.einsum("ij,ij->i", inward[np.maximum(face, 0)], dirs) >= ca
    if faces is not None and vf is not None:
        ptr, idx = vf
        tol = 1e-7 * opening
        for r in np.flatnonzero(hit & ~cone):
            h = orig[r] + d[r] * dirs[r]
            ring = np.unique(np.concatenate([idx[ptr[v]:ptr[v + 1]] for v in faces[face[r]]]))
            for gface in ring:
                if inward[gface] @ dirs[r] >= ca and _on_face(h, tri[gface], tol):
                    cone[r] = True
                    break
    ok &= cone[:n] & cone[n:]
    return float(ok.mean())


def _pose_error(pose_error: Any) -> tuple[float, float]:
    """``(translation, rotation)`` bounds of the pose perturbations: two finite numbers >= 0."""
    from .._validate import real_array, real_scalar

    e = real_array(pose_error, "pose_error", ndim=1, last=2,
                   what="a pair (translation in object units, rotation in radians)")
    return (real_scalar(e[0], "pose_error translation", lo=0.0),
            real_scalar(e[1], "pose_error rotation (radians)", lo=0.0, hi=math.pi))


def _segment_gap(P0: FloatArray, P1: FloatArray, Q0: FloatArray, Q1: FloatArray) -> FloatArray:
    """Distance between segments ``P0 P1`` and ``Q0 Q1``, row by row (Ericson's clamped closest points)."""
    d1, d2, r = P1 - P0, Q1 - Q0, P0 - Q0
    a = np.einsum("ij,ij->i", d1, d1)
    e = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = np.einsum("ij,ij->i", d1, r)
    b = np.einsum("ij,ij->i", d1, d2)
    den = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(den > 1e-300 * np.maximum(a * e, 1e-300), np.clip((b * f - c * e) / den, 0, 1), 0.0)
        t = np.where(e > 0, (b * s + f) / e, 0.0)
        s = np.where(t < 0, np.where(a > 0, np.clip(-c / a, 0, 1), 0.0), s)
        s = np.where(t > 1, np.where(a > 0, np.clip((b - c) / a, 0, 1), 0.0), s)
    t = np.clip(t, 0, 1)
    return np.asarray(np.linalg.norm(P0 + s[:, None] * d1 - (Q0 + t[:, None] * d2), axis=1))


_GAP_CHUNK = 65_536


def _triangle_gap(T1: FloatArray, T2: FloatArray) -> FloatArray:
    """Distance between triangles ``T1[i]`` and ``T2[i]`` (``(n, 3, 3)``) that do not cross.

    The least of the six vertex-triangle and the nine edge-edge distances.
    """
    from ..fingers import point_triangle_distance

    best = np.full(len(T1), np.inf)
    for A, B in ((T1, T2), (T2, T1)):
        for v in range(3):
            best = np.minimum(best, point_triangle_distance(A[:, v], B[:, 0], B[:, 1], B[:, 2]))
    for u in range(3):
        for v in range(3):
            best = np.minimum(best, _segment_gap(T1[:, u], T1[:, (u + 1) % 3], T2[:, v], T2[:, (v + 1) % 3]))
    return best


def _stroke_pairs(m: Any, mu: float, T: FloatArray, live: IntArray, g: Any, pairs: int, rejected: int,
                  seed: int) -> tuple[IntArray, IntArray, int, float]:
    """The antipodal face pairs that get witness chords: ``(selected, missing, found, narrowest)``.

    Of the pairs whose narrowest chord (between the shrunk triangles ``T``) fits the stroke, all when they
    are at most ``pairs``; else the best ``pairs // 2`` by margin and the rest drawn uniformly from the
    others (each in ranking order). ``missing``: up to ``rejected`` of the pairs that do not fit, drawn
    uniformly. ``found`` counts every pair; ``narrowest`` is the narrowest chord of all the pairs when none
    fits (else of those met before the first that fits, an upper bound). The pairs stream
    through in chunks (:func:`polydactyl.synthesis.antipodal.face_pair_chunks`): the best half is merged
    chunk by chunk and the draws are reservoirs (Vitter's algorithm R), so memory is one chunk, linear in
    the faces, however many pairs there are.
    """
    from ..synthesis.antipodal import face_pair_chunks

    rng = np.random.default_rng(seed)
    half = pairs // 2
    best = np.zeros((0, 4))  # i, j, margin, seq (float64 holds the int32 indices and float32 margins)
    fit_res = _Reservoir(pairs, rng)
    miss_res = _Reservoir(rejected, rng)
    found, narrowest = 0, np.inf
    # the gap between two triangles lies between their centroids' distance less both circumradii and that
    # distance (the centroids are points of the triangles): most pairs are settled without the exact gap
    cen = T.mean(axis=1)
    rad = np.linalg.norm(T - cen[:, None], axis=2).max(axis=1)
    lo_, hi_ = g.min_opening, g.max_opening
    for oi, oj, om, oseq in face_pair_chunks(m, mu, T, live):
        found += len(oi)
        far = np.linalg.norm(cen[oi] - cen[oj], axis=1)
        near = np.maximum(far - rad[oi] - rad[oj], 0.0)
        fit = (far <= hi_) & (near >= lo_)
        open_ = np.flatnonzero(~fit & (near <= hi_) & (far >= lo_))
        cw = np.concatenate([np.zeros(0)] + [
            _triangle_gap(T[oi[open_[s:s + _GAP_CHUNK]]], T[oj[open_[s:s + _GAP_CHUNK]]])
            for s in range(0, len(open_), _GAP_CHUNK)])
        fit[open_] = (cw <= hi_) & (cw >= lo_)
        if not fit_res.seen and not fit.any():
            # nothing fits yet: the narrowest chord (for the refusal), exactly where it can be the narrowest
            if len(cw):
                narrowest = min(narrowest, float(cw.min()))
            low = np.setdiff1d(np.flatnonzero(near < narrowest), open_)
            for s in range(0, len(low), _GAP_CHUNK):
                narrowest = min(narrowest, float(_triangle_gap(T[oi[low[s:s + _GAP_CHUNK]]],
                                                               T[oj[low[s:s + _GAP_CHUNK]]]).min()))
        rows = np.c_[oi, oj, om.astype(np.float64), oseq]
        fit_res.add(rows[fit])
        miss_res.add(rows[~fit])
        if half:
            new = rows[fit]
            if len(best) == half:  # only a margin at least the worst kept can enter (ties: found earlier)
                new = new[new[:, 2] >= best[-1, 2]]
            if len(new):
                best = np.concatenate([best, new])
                best = best[np.lexsort((best[:, 3], -best[:, 2]))[:half]]
    fits = fit_res.rows
    if fit_res.seen > pairs:
        rest = fits[~np.isin(fits[:, 3], best[:, 3])]
        rest = rest[rng.permutation(len(rest))[:pairs - half]]
        fits = np.concatenate([best, rest[np.lexsort((rest[:, 3], -rest[:, 2]))]])
    else:
        fits = fits[np.lexsort((fits[:, 3], -fits[:, 2]))]
    miss = miss_res.rows[np.lexsort((miss_res.rows[:, 3], -miss_res.rows[:, 2]))]
    return (fits[:, :2].astype(np.int64), miss[:, :2].astype(np.int64), found, narrowest)


class _Reservoir:
    """A uniform sample of ``size`` of the rows added, in one pass (Vitter's algorithm R, by chunks)."""

    def __init__(self, size: int, rng: np.random.Generator) -> None:
        self.size, self.rng, self.seen = int(size), rng, 0
        self.rows = np.zeros((0, 4))

    def add(self, rows: FloatArray) -> None:
        n, k = len(rows), self.size
        if not n or not k:
            self.seen += n
            return
        fill = min(max(k - len(self.rows), 0), n)
        self.rows = np.concatenate([self.rows, rows[:fill]])
        if fill < n:
            # row t (counted from 0 over all rows) replaces slot j, uniform in 0..t, when j < k
            t = self.seen + np.arange(fill, n)
            j = self.rng.integers(0, t + 1)
            hit = np.flatnonzero(j < k)
            # a slot drawn twice keeps the later row, as one row at a time would
            slots, last = np.unique(j[hit][::-1], return_index=True)
            self.rows[slots] = rows[fill + hit[::-1][last]]
        self.seen += n


def _vertex_faces(faces: IntArray, nv: int) -> tuple[IntArray, IntArray]:
    """CSR incidence: the faces at vertex v are ``idx[ptr[v]:ptr[v + 1]]``."""
    v = faces.reshape(-1)
    order = np.argsort(v, kind="stable")
    ptr = np.zeros(nv + 1, dtype=np.int64)
    np.add.at(ptr, v + 1, 1)
    return np.cumsum(ptr), (order // 3).astype(np.int64)


def gripper_poses(obj: Any, gripper: Any = "franka", mu: float = 0.5, *, top: int | None = None,
                  pairs: int = 400, angles: int = 24, margin: float = 0.01, perturbations: int = 32,
                  pose_error: tuple[float, float] = (0.005, math.radians(5.0)), robust_top: int = 300,
                  chords_per_pair: int | None = None, target_chords: int = 2000,
                  pad_clearance: float | None = None, rejected: int = 0, table: Any = None,
                  geometry: str = "boxes", seed: int = 0) -> GripperPoses:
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
    chords_per_pair : int, optional
        Chords tried per face pair: the witness and ``chords_per_pair - 1`` parallel to it (same direction,
        so inside both cones too) from random points of the first face, kept where they land on the second.
        Default: enough for about ``target_chords`` in all (1 to 200 per pair).
    target_chords : int
    pad_clearance : float, optional
        How far contacts keep from sharp edges (default: a quarter of the pad's smaller side, so the
        central half of the pad rests on the face).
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
    rejected : int
        Keep up to this many refused poses in ``GripperPoses.rejected``, each with its reason: ``collides``
        (a pose whose palm or a finger meets the object, spread evenly over the refused ones) or
        ``unreachable`` (the witness chord of an antipodal pair too wide or too narrow for the stroke, at the
        first approach angle; the pairs drawn at random from all that miss it). Their ``epsilon`` is the
        contacts' own; ``robustness`` is 0.
    table : Table, str or sequence, optional
        A support plane under the object (:func:`polydactyl.table.table_for`): a pose with a palm or finger
        box below it collides (with the table).
    geometry : {"boxes", "model"}
        What collides: ``boxes`` (default), the spec's palm and finger boxes (datasheet dimensions);
        ``model``, the collision geoms of the gripper's own kinematic model (the spec's ``model``: the Panda
        gripper's MJCF for ``franka``; :mod:`polydactyl.grippers.geometry`), each as its convex hull, posed by
        MuJoCo's kinematics at the opening checked. The model then also sets the stroke and the gripper
        frame (its pads' inner faces), and every pose gives the model's joint values and its root frame's
        pose (``model_pose``) to replay it with that model.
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
    from ..fingers import FingerSize, shrink_triangles
    from ..synthesis.antipodal import face_pair_witness

    t0 = time.perf_counter()
    g, m = _spec_and_mesh(obj, gripper, GripperSpec, "gripper poses")
    model = None
    if geometry == "model":
        if not g.model:
            raise InvalidInputError(f"the {g.name} spec names no kinematic model: add \"model\": a hand name "
                                    "or an MJCF/URDF path to it, or use geometry='boxes'")
        import dataclasses

        from .geometry import model_geometry

        model = model_geometry(g.model)
        # the model's stroke (within the spec's)
        lo_, hi_ = max(g.min_opening, model.min_opening), min(g.max_opening, model.max_opening)
        if lo_ >= hi_:
            raise InvalidInputError(f"the {g.name} spec's stroke [{g.min_opening:g}, {g.max_opening:g}] and "
                                    f"its model's [{model.min_opening:g}, {model.max_opening:g}] are apart")
        g = dataclasses.replace(g, min_opening=lo_, max_opening=hi_)
    elif geometry != "boxes":
        raise InvalidInputError(f"geometry must be 'boxes' or 'model', got {geometry!r}")
    if not (isinstance(mu, (int, float)) and math.isfinite(mu) and mu > 0):
        raise InvalidInputError(f"mu must be > 0, got {mu!r}")
    for name, val, lo_, hi_ in (("pairs", pairs, 1, 100_000), ("angles", angles, 1, 360),
                                ("perturbations", perturbations, 1, 10_000),
                                ("robust_top", robust_top, 0, 100_000)):
        if isinstance(val, bool) or not isinstance(val, int) or not lo_ <= val <= hi_:
            raise InvalidInputError(f"{name} must be an integer in [{lo_}, {hi_}], got {val!r}")
    if top is not None and (isinstance(top, bool) or not isinstance(top, int) or top < 1):
        raise InvalidInputError(f"top must be a positive integer, got {top!r}")
    from .._validate import real_scalar

    margin = real_scalar(margin, "margin", lo=0.0)
    pose_error = _pose_error(pose_error)
    make_rng(seed)
    if pad_clearance is None:
        pad_clearance = 0.5 * g.pad_clearance
    if not (isinstance(pad_clearance, (int, float)) and math.isfinite(pad_clearance) and pad_clearance >= 0):
        raise InvalidInputError(f"pad_clearance must be >= 0, got {pad_clearance!r}")
    for name, val in (("chords_per_pair", 1 if chords_per_pair is None else chords_per_pair),
                      ("target_chords", target_chords)):
        if isinstance(val, bool) or not isinstance(val, int) or not 1 <= val <= 100_000:
            raise InvalidInputError(f"{name} must be an integer in [1, 100000], got {val!r}")
    size = FingerSize(0.0, float(pad_clearance))
    T, fac = shrink_triangles(m, size.clearance, size.sharp_angle)
    live = np.flatnonzero(fac > 1e-9)
    sel, miss, found, narrowest = _stroke_pairs(m, mu, T, live, g, pairs, rejected, seed)
    if found == 0:
        raise InvalidInputError(f"{m.name}: no antipodal face pair within the friction angle atan({mu:g}) "
                                f"with contacts {size.clearance:g} from the sharp edges (the {g.name} pads' "
                                "half size)")
    if not len(sel):
        raise InvalidInputError(
            f"{m.name}: no antipodal pair narrower than {g.max_opening * 1000:g} mm (the {g.name} stroke); "
            f"the narrowest is {narrowest * 1000:.4g} mm: is the mesh in metres?")
    chords, faces = [], []
    wide: list[tuple[FloatArray, tuple[int, int]]] = []
    for i, j in sel:
        ok, ch, _ = face_pair_witness(m, int(i), int(j), mu, T)
        w = float(np.linalg.norm(ch[1] - ch[0]))
        if ok and g.min_opening <= w <= g.max_opening and w > 0:
            chords.append(ch)
            faces.append((int(i), int(j)))
    for i, j in miss:
        # pairs no pose can take: every chord of the pair misses the stroke (their witness chords)
        ok, ch, _ = face_pair_witness(m, int(i), int(j), mu, T)
        if ok and float(np.linalg.norm(ch[1] - ch[0])) > 0:
            wide.append((ch, (int(i), int(j))))
    per_pair = chords_per_pair if chords_per_pair is not None else int(
        np.clip(np.ceil(target_chords / max(len(chords), 1)), 1, 200))
    if chords and per_pair > 1:
        extra_c, extra_f = _parallel_chords(T, np.asarray(chords), np.asarray(faces, dtype=np.int64),
                                            per_pair - 1, g.min_opening, g.max_opening, seed)
        chords += list(extra_c)
        faces += [tuple(x) for x in extra_f]
    torsion = 0.01 * float(m.largest_radius)
    settings: dict[str, Any] = {
                "pairs": pairs, "angles": angles, "margin": margin, "perturbations": perturbations,
                "pose_error": [float(pose_error[0]), float(pose_error[1])], "seed": seed,
                "chords_per_pair": chords_per_pair, "target_chords": target_chords,
                "pad_clearance": size.clearance, "torsion": torsion,
                "cone": "pyramid:8", "quality": "epsilon (L1, soft fingers) x robustness",
                "geometry": geometry, "warnings": size_warnings(m, g)}
    if model is not None:
        settings["model"] = {"hand": model.hand.name, "source": model.hand.source,
                             "joint_names": list(model.hand.joint_names), "geoms": list(model.names),
                             "stroke": [model.min_opening, model.max_opening],
                             "tcp_offset": model.tcp_offset()}
    if not chords:
        raise InvalidInputError(f"{m.name}: no witness chord fits the {g.name} stroke "
                                f"[{g.min_opening:g}, {g.max_opening:g}]")
    P = np.asarray(chords)
    F = np.asarray(faces, dtype=np.int64)
    # one chord once: coplanar triangles of one face pair can give the same witness, and the pair (j, i)
    # the reverse of (i, j)'s; a pose is a chord and an approach angle about it, and the jaws are symmetric
    # (a half-turn about the approach swaps the fingers), so a repeated chord in either direction would
    # repeat every one of its poses
    ends = np.round(P / (1e-9 * float(m.largest_radius)))
    flip = np.array([tuple(a) > tuple(b) for a, b in zip(ends[:, 0], ends[:, 1], strict=True)], dtype=bool)
    key = np.where(flip[:, None, None], ends[:, ::-1], ends).reshape(len(P), 6)
    _, first = np.unique(key, axis=0, return_index=True)
    first = np.sort(first)
    P, F = P[first], F[first]
    N = np.stack([m.inward_normals[F[:, 0]], m.inward_normals[F[:, 1]]], axis=1)
    W = np.linalg.norm(P[:, 1] - P[:, 0], axis=1)
    X = (P[:, 1] - P[:, 0]) / W[:, None]
    C = 0.5 * (P[:, 0] + P[:, 1])
    ang = np.arange(angles, dtype=np.float64) * (2 * np.pi / angles)
    Rs = _frames(X, ang)
    t_pairs = time.perf_counter() - t0
    col = _Collider(m.vertices, m.faces)
    from ..table import table_for

    tab = table_for(m, table)
    if tab is not None:
        settings["table"] = tab.to_dict()
    free: list[tuple[int, int, float]] = []
    hits: list[tuple[int, int, float]] = []
    for k in range(len(P)):
        opening = min(g.max_opening, float(W[k]) + 2 * margin)
        if model is not None:
            _, placed = model.at(opening)
            hull_pts = model.points(opening) if tab is not None else []
            # the geoms nearest the TCP first: the fingers and pads collide most often
            near_first = np.argsort([float(np.linalg.norm(T_[:3, 3])) for T_ in placed])
        else:
            boxes = g.boxes(opening)
        order = [1, 2, 0]  # fingers first: they collide most often
        for a in range(angles):
            R = Rs[k, a]
            if model is not None:
                clear = tab is None or all(
                    float(tab.above(C[k] + pts @ R.T).min()) >= 0.0 for pts in hull_pts)
                hit = clear and any(
                    col.convex_hits(j, model.hulls[j], R @ placed[j][:3, :3], C[k] + R @ placed[j][:3, 3])
                    for j in near_first)
            else:
                clear = tab is None or tab.boxes_clear([C[k] + R @ b[1] for b in boxes], [R] * len(boxes),
                                                       [b[2] for b in boxes])
                hit = clear and any(col.box_hits(R, C[k] + R @ boxes[b][1], boxes[b][2]) for b in order)
            if clear and not hit:
                free.append((k, a, opening))
            elif rejected:
                hits.append((k, a, opening))
    checked = len(P) * angles
    t_collision = time.perf_counter() - t0 - t_pairs
    eps = np.zeros(len(P))
    if free:
        used = sorted({k for k, _, _ in free})
        eps[used] = _two_finger_epsilon(m, P[used], N[used], mu, torsion)
    dR, dt = _perturbations(seed, perturbations, pose_error)
    theta = float(np.arctan(mu))
    order_free = sorted(range(len(free)), key=lambda t: -eps[free[t][0]])
    rob = np.zeros(len(free))
    tri = m._tri
    inward = m.inward_normals
    vf = _vertex_faces(np.asarray(m.faces, dtype=np.int64), len(m.vertices))
    for t in order_free[:robust_top]:
        k, a, opening = free[t]
        rob[t] = _robustness(tri, inward, Rs[k, a], C[k], opening, theta, dR, dt, m.faces, vf)
    out = []
    for t, (k, a, opening) in enumerate(free):
        pose = np.eye(4)
        pose[:3, :3] = Rs[k, a]
        pose[:3, 3] = C[k]
        extra: dict[str, Any] = {}
        if model is not None:
            q, _ = model.at(opening)
            extra = {"joints": q.copy(), "model_pose": pose @ model.root(opening)}
        out.append(GripperPose(pose, float(W[k]), opening, P[k].copy(), N[k].copy(), F[k].copy(),
                               float(eps[k]), float(rob[t]), float(eps[k] * rob[t]), float(ang[a]), **extra))
    out.sort(key=lambda p: (-p.quality, -p.epsilon))
    n_free = len(out)
    settings["timings"] = {"pairs": t_pairs, "collision": t_collision,
                           "quality": time.perf_counter() - t0 - t_pairs - t_collision}
    if top is not None:
        out = out[:top]
    refused = _refused(m, hits, wide, rejected, P, N, F, W, Rs, C, ang, mu, torsion, g, margin) if rejected \
        else []
    return GripperPoses(out, g, float(mu), len(P), checked, n_free, time.perf_counter() - t0, settings,
                        refused)


def _refused(m: Any, hits: list[tuple[int, int, float]], wide: list[tuple[FloatArray, tuple[int, int]]],
             n: int, P: FloatArray, N: FloatArray, F: IntArray, W: FloatArray, Rs: FloatArray,
             C: FloatArray, ang: FloatArray, mu: float, torsion: float, g: Any, margin: float
             ) -> list[tuple[GripperPose, str]]:
    """Up to ``n`` refused poses: colliding ones spread evenly, then chords outside the stroke."""
    out: list[tuple[GripperPose, str]] = []
    n_hit = min(len(hits), n - min(len(wide), n // 2)) if wide else min(len(hits), n)
    pick = [hits[int(i)] for i in np.linspace(0, len(hits) - 1, n_hit).astype(int)] if n_hit else []
    if pick:
        ks = np.array([k for k, _, _ in pick])
        eps = _two_finger_epsilon(m, P[ks], N[ks], mu, torsion)
        for (k, a, opening), e in zip(pick, eps, strict=True):
            pose = np.eye(4)
            pose[:3, :3] = Rs[k, a]
            pose[:3, 3] = C[k]
            out.append((GripperPose(pose, float(W[k]), opening, P[k].copy(), N[k].copy(), F[k].copy(),
                                    float(e), 0.0, 0.0, float(ang[a])), "collides"))
    rest = wide[: n - len(out)]
    if rest:
        Pw = np.array([ch for ch, _ in rest])
        Fw = np.array([f for _, f in rest], dtype=np.int64)
        Nw = np.stack([m.inward_normals[Fw[:, 0]], m.inward_normals[Fw[:, 1]]], axis=1)
        Ww = np.linalg.norm(Pw[:, 1] - Pw[:, 0], axis=1)
        Rw = _frames((Pw[:, 1] - Pw[:, 0]) / Ww[:, None], np.zeros(1))
        eps = _two_finger_epsilon(m, Pw, Nw, mu, torsion)
        for r in range(len(rest)):
            pose = np.eye(4)
            pose[:3, :3] = Rw[r, 0]
            pose[:3, 3] = 0.5 * (Pw[r, 0] + Pw[r, 1])
            out.append((GripperPose(pose, float(Ww[r]), float(Ww[r]) + 2 * margin, Pw[r].copy(), Nw[r].copy(),
                                    Fw[r].copy(), float(eps[r]), 0.0, 0.0, 0.0), "unreachable"))
    return out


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
               rolls: int = 8, budget: float = 3.0, table: Any = None, seed: int = 0) -> HandPoses:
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
    table : Table, str or sequence, optional
        A support plane under the object (:func:`polydactyl.table.table_for`): the planner keeps contacts
        reachable above it, and a palm box below it is refused.
    seed : int

    Returns
    -------
    HandPoses
    """
    from ..synthesis.planner import plan

    t0 = time.perf_counter()
    h, m = _spec_and_mesh(obj, hand, HandSpec, "hand poses")
    for name, val in (("grasps", grasps), ("directions", directions), ("rolls", rolls)):
        if isinstance(val, bool) or not isinstance(val, int) or not 1 <= val <= 10_000:
            raise InvalidInputError(f"{name} must be an integer in [1, 10000], got {val!r}")
    r = h.fingertip_radius
    from ..table import table_for

    tab = table_for(m, table)
    pl = plan(m, fingers=h.fingers, mu=mu, top=grasps, budget=budget, seed=seed, finger_radius=r, clearance=r,
              table=tab)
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
                below = tab is not None and not tab.boxes_clear(o + R @ pc, R, pe)
                if below or col.box_hits(R, o + R @ pc, pe):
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
