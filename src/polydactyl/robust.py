r"""Robustness labels of a grasp: robust epsilon under perturbations, and certified tolerances.

Two kinds of label, for datasets and for ``polydactyl quality --robust``:

**Robust epsilon** (:func:`robust_epsilon`), the label of Dex-Net (Mahler et al. 2016, 2017): the mean and
quantiles of Ferrari–Canny's L1 epsilon over random perturbations of the grasp. Each finger is a line: it
travels along the contact's inward normal ``n_i`` towards its contact ``p_i``. One perturbation (see
:class:`Perturbation` for the distributions):

* moves the **object** by a small rigid motion about its centroid ``c`` (rotation vector and translation,
  Gaussian), the fingers staying where they are;
* misplaces each **finger** sideways (a Gaussian offset perpendicular to ``n_i``);
* changes the **friction** coefficient (Gaussian, absolute, clipped at 0) of every contact alike;
* shifts the **centre of mass** (the torque reference, Gaussian).

Each finger's contact is then where its line first enters the surface (within the largest displacement of the
draw, twice over, of the target), with that face's inward normal; a finger whose line misses the surface
there loses its contact and the draw's epsilon is 0, as is a draw whose two contacts coincide. The epsilons
are exact (:func:`polydactyl.epsilon`, batched over the draws), in the object's frame of the unperturbed
grasp: torques about the (shifted) centre of mass over the largest radius.

**Certified tolerances** (:func:`certified_tolerances`), proofs rather than statistics, each with the others
held fixed:

* ``contact_radius[i]``: every grasp with contact ``i`` moved to any surface point within this distance of it
  along the surface, and every other contact moved within its own radius, keeps at least the share ``keep``
  of the grasp's epsilon (so stays force closure). It is the distance from the contact to the boundary of
  its independent contact region (:func:`polydactyl.icr`): a path along the surface that leaves the region
  crosses its boundary, and is at least as long as the straight segment to that crossing. Hard contacts and
  frictionless ones only (ICR certifies no soft contacts).
* ``mu_min``: the smallest friction coefficient at which the grasp is force closure (closure is monotone in
  ``mu``): bisection between 0 and the grasp's own ``mu`` on the decisions of
  :func:`polydactyl.force_closure`, to ``mu_precision``; closure is decided at the reported value.
* ``com_radius``: the largest shift of the centre of mass, in any direction, under which the L1 epsilon
  keeps at least the share ``keep`` of its value. Force closure does not depend on the torque reference,
  but epsilon does: moving the reference by ``delta`` maps the wrench space linearly,
  ``tau' = tau - delta x f / rho``, so each facet ``a . f + b . tau <= beta`` of the hull (``|(a, b)| = 1``)
  becomes ``(a + b x delta / rho) . f + b . tau' <= beta``, at distance
  ``beta / |(a + b x delta / rho, b)|`` from the origin. Over ``|delta| <= r`` the worst is
  ``beta / sqrt(|a_par|^2 + (|a_perp| + |b| r / rho)^2 + |b|^2)`` (``a_par``, ``a_perp``: the parts of ``a``
  along and across ``b``; in 2D ``a_par = 0``), and the radius follows in closed form per facet (the
  smallest over the facets of the hull, computed with Qhull).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ._typing import FloatArray
from ._validate import real_scalar
from .errors import InvalidInputError

__all__ = ["CertifiedTolerances", "Perturbation", "PerturbedGrasps", "RobustEpsilon", "certified_tolerances",
           "perturb", "robust_epsilon"]

#: Quantiles reported by :func:`robust_epsilon`.
QUANTILES = (0.05, 0.25, 0.5)


@dataclass(frozen=True)
class Perturbation:
    """The distributions of one perturbation (every one Gaussian with mean zero, independent).

    Parameters
    ----------
    translation : float
        Standard deviation of each component of the object's translation.
    rotation : float
        Standard deviation, in radians, of each component of the object's rotation vector (about its
        centroid).
    placement : float
        Standard deviation of each component of a finger's sideways placement error (perpendicular to its
        approach).
    friction : float
        Standard deviation of the friction coefficient (absolute; a draw below 0 is frictionless).
    com : float
        Standard deviation of each component of the centre of mass's shift.
    relative : bool
        Lengths (``translation``, ``placement``, ``com``) as fractions of the object's largest radius
        (default), or in the object's units.
    """

    translation: float = 0.02
    rotation: float = 0.02
    placement: float = 0.02
    friction: float = 0.1
    com: float = 0.01
    relative: bool = True

    def __post_init__(self) -> None:
        for name in ("translation", "rotation", "placement", "friction", "com"):
            real_scalar(getattr(self, name), name, lo=0.0, hi=1e6)
        if not isinstance(self.relative, bool):
            raise InvalidInputError(f"relative must be True or False, got {self.relative!r}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return asdict(self)

    def lengths(self, rho: float) -> tuple[float, float, float]:
        """``(translation, placement, com)`` in the object's units."""
        s = rho if self.relative else 1.0
        return self.translation * s, self.placement * s, self.com * s


@dataclass(frozen=True)
class RobustEpsilon:
    """Robust epsilon of one grasp or of a batch (arrays over the batch).

    Attributes
    ----------
    mean, std : float or (B,) float
        Of epsilon over the draws (lost contacts and non-closure count as 0).
    quantiles : dict
        ``{q: value}`` for ``q`` in :data:`QUANTILES`.
    closure_probability : float or (B,) float
        The share of draws that stay force closure.
    lost_contact : float or (B,) float
        The share of draws in which a finger misses the surface.
    nominal : float or (B,) float
        Epsilon of the unperturbed grasp (same cone and frame).
    samples : int
        Draws per grasp.
    perturbation : Perturbation
    seconds : float
    evaluations_per_second : float
        Perturbed epsilons per second (the whole call: sampling, contacts, epsilons).
    """

    mean: Any
    std: Any
    quantiles: dict[float, Any]
    closure_probability: Any
    lost_contact: Any
    nominal: Any
    samples: int
    perturbation: Perturbation
    seconds: float
    evaluations_per_second: float
    batched: bool = False
    values: FloatArray | None = field(default=None, repr=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (``values``, the per-draw epsilons, left out)."""
        def plain(x: Any) -> Any:
            return np.asarray(x).tolist() if self.batched else float(x)

        return {"mean": plain(self.mean), "std": plain(self.std),
                "quantiles": {f"q{round(100 * q):02d}": plain(v) for q, v in self.quantiles.items()},
                "closure_probability": plain(self.closure_probability),
                "lost_contact": plain(self.lost_contact), "nominal": plain(self.nominal),
                "samples": self.samples, "perturbation": self.perturbation.to_dict(),
                "seconds": self.seconds, "evaluations_per_second": self.evaluations_per_second}


@dataclass(frozen=True)
class CertifiedTolerances:
    """Certified tolerances of one grasp (see the module).

    Attributes
    ----------
    contact_radius : (k,) float or None
        Per contact; ``None`` for soft contacts (no ICR), ``inf`` when the region is the whole surface.
    mu_min : float
        Smallest friction coefficient with force closure (0 for frictionless closure), within
        ``mu_precision`` above the true one.
    mu_precision : float
    com_radius : float
        Centre-of-mass shift (any direction) that keeps ``keep`` of the epsilon.
    keep : float
    epsilon : float
        The grasp's L1 epsilon (torques about the centroid over the largest radius).
    seconds : float
    """

    contact_radius: FloatArray | None
    mu_min: float
    mu_precision: float
    com_radius: float
    keep: float
    epsilon: float
    seconds: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (``inf`` as ``None``)."""
        def fin(x: float) -> float | None:
            return float(x) if math.isfinite(x) else None

        return {"contact_radius": None if self.contact_radius is None
                else [fin(float(r)) for r in self.contact_radius],
                "mu_min": self.mu_min, "mu_precision": self.mu_precision, "com_radius": fin(self.com_radius),
                "keep": self.keep, "epsilon": self.epsilon, "seconds": self.seconds}


# ------------------------------------------------------------------------------------------ arguments


def _surface(obj: Any) -> Any:
    from .objects import Mesh, Polygon, load

    o = load(obj)
    if not isinstance(o, (Polygon, Mesh)):
        raise InvalidInputError(f"robustness labels need a polygon or a mesh (the fingers' lines are cast on "
                                f"its faces); give {type(o).__name__}.to_polygon() or .to_mesh()")
    return o


def _grasp_batch(o: Any, points: Any, normals: Any) -> tuple[FloatArray, FloatArray, bool]:
    from ._validate import real_array

    P = real_array(points, "points")
    N = real_array(normals, "normals")
    d = int(o.dimension)
    batched = P.ndim == 3
    if P.ndim == 2:
        P, N = P[None], N[None]
    if P.ndim != 3 or P.shape != N.shape or P.shape[2] != d or P.shape[1] < 1:
        raise InvalidInputError(f"points and normals must both be (k, {d}) or (B, k, {d}), got "
                                f"{np.shape(points)} and {np.shape(normals)}")
    nn = np.linalg.norm(N, axis=2, keepdims=True)
    if np.any(nn < 1e-12):
        raise InvalidInputError("a contact normal is zero; give unit inward normals")
    return P, N / nn, batched


# ------------------------------------------------------------------------------------------ robust epsilon


def _rotations(w: FloatArray) -> FloatArray:
    """Rotation matrices ``(S, 3, 3)`` of rotation vectors ``(S, 3)`` (Rodrigues)."""
    th = np.linalg.norm(w, axis=1)
    safe = np.where(th > 0, th, 1.0)
    k = w / safe[:, None]
    K = np.zeros((len(w), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
    s, c = np.sin(th)[:, None, None], (1 - np.cos(th))[:, None, None]
    return np.eye(3)[None] + s * K + c * (K @ K)


@dataclass(frozen=True)
class PerturbedGrasps:
    """The draws of :func:`perturb`, in the object's frame (``B`` grasps, ``S`` draws each).

    Attributes
    ----------
    points, normals : (B, S, k, d) float
        Where each finger's line enters the surface, and that face's inward normal (zeros where it misses).
    mu : (B, S) float
        Each draw's friction coefficient.
    com_shift : (B, S, d) float
        Each draw's centre-of-mass shift: torques are about ``centroid + com_shift``.
    hit : (B, S, k) bool
        The finger's line meets the surface.
    valid : (B, S) bool
        Every finger hits, at distinct points: a grasp of ``k`` contacts.
    torque_reference : (d,) float
        The object's centroid.
    torque_scale : float
        Its largest radius.
    """

    points: FloatArray
    normals: FloatArray
    mu: FloatArray
    com_shift: FloatArray
    hit: Any
    valid: Any
    torque_reference: FloatArray
    torque_scale: float


def perturb(
    obj: Any,
    points: Any,
    normals: Any,
    mu: float = 0.5,
    *,
    perturbation: Perturbation | None = None,
    samples: int = 100,
    seed: int = 0,
) -> PerturbedGrasps:
    """Random perturbations of grasps (see the module): the contacts the fingers make after each draw.

    Parameters
    ----------
    obj : Polygon, Mesh, spec string or path
    points, normals : (k, d) or (B, k, d) float
        Contacts on the surface and their inward normals (the fingers' approach directions).
    mu : float
        Friction coefficient of the unperturbed grasp.
    perturbation : Perturbation, optional
        Default ``Perturbation()``.
    samples : int
        Draws per grasp.
    seed : int
        The same seed gives the same draws.

    Returns
    -------
    PerturbedGrasps
    """
    from . import _raycast
    from ._validate import integer
    from .objects import Mesh

    o = _surface(obj)
    P, N, _ = _grasp_batch(o, points, normals)
    pert = perturbation if perturbation is not None else Perturbation()
    if not isinstance(pert, Perturbation):
        raise InvalidInputError("perturbation must be a polydactyl.Perturbation")
    S = integer(samples, "samples", lo=1, hi=10**6)
    mu = real_scalar(mu, "mu", lo=0.0, hi=1e6)
    rng = np.random.default_rng(seed)
    B, k, d = P.shape
    c = np.asarray(o.centroid, dtype=np.float64)
    rho = float(o.largest_radius)
    st, sp, sc = pert.lengths(rho)
    is_mesh = isinstance(o, Mesh)
    V = np.ascontiguousarray(o.vertices, dtype=np.float64)
    Nf = np.ascontiguousarray(o.inward_normals, dtype=np.float64)
    F = np.ascontiguousarray(o.faces, dtype=np.int64) if is_mesh else None
    if is_mesh:
        cen = V[F].mean(axis=1)
        rad = np.linalg.norm(V[F] - cen[:, None], axis=2).max(axis=1)
    QQ = np.zeros((B, S, k, d))
    MM = np.zeros((B, S, k, d))
    HH = np.zeros((B, S, k), dtype=bool)
    mus = np.zeros((B, S))
    delta = np.zeros((B, S, d))
    for g in range(B):
        # the draws: the object's motion, then each finger's line in the object's frame
        if d == 3:
            R = _rotations(rng.normal(0.0, pert.rotation, (S, 3)))
        else:
            a = rng.normal(0.0, pert.rotation, S)
            R = np.stack([np.stack([np.cos(a), -np.sin(a)], 1), np.stack([np.sin(a), np.cos(a)], 1)], 1)
        t = rng.normal(0.0, st, (S, d))
        side = rng.normal(0.0, sp, (S, k, d))
        side -= np.einsum("ski,ki->sk", side, N[g])[..., None] * N[g][None]
        mus[g] = np.maximum(mu + rng.normal(0.0, pert.friction, S), 0.0) if mu > 0 else 0.0
        delta[g] = rng.normal(0.0, sc, (S, d))
        # object x -> R (x - c) + c + t; a point y of the world is R^T (y - c - t) + c in the object's frame
        Org = np.ascontiguousarray(np.einsum("sji,skj->ski", R, P[g][None] + side - c - t[:, None]) + c)
        D = np.ascontiguousarray(np.einsum("sji,kj->ski", R, N[g]))
        shift = float(np.linalg.norm(Org - P[g][None], axis=2).max())
        h = 2.0 * shift + 1e-9 * rho
        if is_mesh:
            # every face the line can reach: within shift + h of the contact (bounding spheres)
            cand = [np.flatnonzero(np.linalg.norm(cen - P[g, i], axis=1) <= shift + h + rad)
                    for i in range(k)]
            ptr = np.concatenate([[0], np.cumsum([len(x) for x in cand])]).astype(np.int64)
            idx = np.concatenate(cand).astype(np.int64)
            QQ[g], MM[g], HH[g] = _raycast.cast_mesh(V, F, Nf, ptr, idx, Org, D, h)
        else:
            QQ[g], MM[g], HH[g] = _raycast.cast_polygon(V, Nf, Org, D, h)
    valid = HH.all(axis=2)
    if k > 1:  # two contacts at one point: not a grasp of k fingers
        gap = np.linalg.norm(QQ[:, :, :, None] - QQ[:, :, None, :], axis=-1)
        gap[:, :, np.arange(k), np.arange(k)] = np.inf
        valid &= gap.min(axis=(2, 3)) > 1e-9 * rho
    return PerturbedGrasps(QQ, MM, mus, delta, HH, valid, c, rho)


def robust_epsilon(
    obj: Any,
    points: Any,
    normals: Any,
    mu: float = 0.5,
    *,
    model: str = "hard",
    torsion: float = 0.0,
    cone: str = "pyramid:8",
    perturbation: Perturbation | None = None,
    samples: int = 100,
    seed: int = 0,
) -> RobustEpsilon:
    """Robust epsilon: epsilon's mean and quantiles over random perturbations (see the module).

    Parameters
    ----------
    obj : Polygon, Mesh, spec string or path
    points, normals : (k, d) or (B, k, d) float
        The grasp (or a batch of grasps of the same finger count): contacts on the surface and inward
        normals.
    mu : float
        Friction coefficient of the unperturbed grasp (0: frictionless).
    model, torsion, cone
        As in :func:`polydactyl.epsilon` (``model="soft"`` with ``torsion`` for soft fingers).
    perturbation : Perturbation, optional
        Default ``Perturbation()``.
    samples : int
        Draws per grasp.
    seed : int
        The same seed gives the same draws and values.

    Returns
    -------
    RobustEpsilon
    """
    from .quality import epsilon

    t0 = time.perf_counter()
    o = _surface(obj)
    P, N, batched = _grasp_batch(o, points, normals)
    if model not in ("hard", "soft"):
        raise InvalidInputError(f"model must be 'hard' or 'soft', got {model!r}")
    pert = perturbation if perturbation is not None else Perturbation()
    dr = perturb(o, P, N, mu, perturbation=pert, samples=samples, seed=seed)
    B, S, k, _ = dr.points.shape
    kw: dict[str, Any] = {"cone": cone, "torque_reference": dr.torque_reference,
                          "torque_scale": dr.torque_scale}
    if model == "soft":
        kw.update(model="soft", torsion=torsion)
    nominal = np.asarray(epsilon(P, N, float(mu), **kw).value, dtype=np.float64)
    values = np.zeros((B, S))
    b, s = np.nonzero(dr.valid)
    if len(b):
        q = epsilon(dr.points[b, s] - dr.com_shift[b, s, None], dr.normals[b, s],
                    np.repeat(dr.mu[b, s, None], k, axis=1), **kw)
        values[b, s] = np.asarray(q.value, dtype=np.float64)
    dt = time.perf_counter() - t0
    lost = 1.0 - dr.hit.all(axis=2).mean(axis=1)
    closed = (values > 0).mean(axis=1)

    def out(x: FloatArray) -> Any:
        return x if batched else float(x[0])

    return RobustEpsilon(
        mean=out(values.mean(axis=1)), std=out(values.std(axis=1)),
        quantiles={q: out(np.quantile(values, q, axis=1)) for q in QUANTILES},
        closure_probability=out(closed), lost_contact=out(lost), nominal=out(nominal), samples=S,
        perturbation=pert, seconds=dt, evaluations_per_second=B * S / dt if dt > 0 else float("inf"),
        batched=batched, values=values if batched else values[0])


# ------------------------------------------------------------------------------------------ tolerances


def _cross_norm(u: FloatArray, e: FloatArray) -> Any:
    """``|u x e|`` for 3-vectors ``u`` (one, or rows), without ``np.cross``'s overhead."""
    x = u[..., 1] * e[2] - u[..., 2] * e[1]
    y = u[..., 2] * e[0] - u[..., 0] * e[2]
    z = u[..., 0] * e[1] - u[..., 1] * e[0]
    return np.sqrt(x * x + y * y + z * z)


def _region_radius(region: Any, o: Any) -> float:
    """Distance from a region's contact to its boundary (pieces' edges not shared with a neighbour piece)."""
    p = np.asarray(region.point, dtype=np.float64)
    pieces = [np.asarray(x, dtype=np.float64) for x in region.pieces]
    scale = float(o.largest_radius)
    tol = 1e-9 * scale
    if int(o.dimension) == 2:
        ends = np.concatenate([x for x in pieces])
        best = math.inf
        for e in ends:
            shared = np.sum(np.linalg.norm(ends - e, axis=1) <= tol)
            if shared < 2:
                best = min(best, float(np.linalg.norm(e - p)))
        return best
    V = np.asarray(o.vertices, dtype=np.float64)
    F = np.asarray(o.faces, dtype=np.int64)
    faces = [int(f) for f in region.faces]
    piece_of = dict(zip(faces, pieces, strict=True))
    edge_faces: dict[tuple[int, int], list[int]] = {}
    for f in faces:
        a, b, cc = (int(x) for x in F[f])
        for u, v in ((a, b), (b, cc), (cc, a)):
            edge_faces.setdefault((min(u, v), max(u, v)), []).append(f)
    best = math.inf

    def seg_dist(a: FloatArray, b: FloatArray) -> float:
        e = b - a
        ee = float(e @ e)
        s = 0.0 if ee == 0 else min(1.0, max(0.0, float((p - a) @ e) / ee))
        return float(np.linalg.norm(p - (a + s * e)))

    for f in faces:
        poly = piece_of[f]
        tri = F[f]
        for j in range(len(poly)):
            a, b = poly[j], poly[(j + 1) % len(poly)]
            open_parts = [(0.0, 1.0)]
            for u, v in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
                A, Bv = V[u], V[v]
                e = Bv - A
                L = float(np.linalg.norm(e))
                if L == 0:
                    continue
                off = max(_cross_norm(a - A, e), _cross_norm(b - A, e)) / L
                if off > tol:
                    continue  # this side of the piece is not on the triangle's edge (u, v)
                others = [h for h in edge_faces.get((min(u, v), max(u, v)), []) if h != f]
                covered = []
                for h in others:
                    q = piece_of[h]
                    dist = _cross_norm(q - A, e) / L
                    on = q[dist <= tol]
                    if len(on) >= 2:
                        s = (on - A) @ e / L**2
                        covered.append((float(s.min()), float(s.max())))
                sa, sb = float((a - A) @ e / L**2), float((b - A) @ e / L**2)
                lo, hi = min(sa, sb), max(sa, sb)
                if hi - lo <= 0:
                    open_parts = []
                    break
                parts = [(lo, hi)]
                for c0, c1 in covered:
                    nxt = []
                    for x0, x1 in parts:
                        if c1 <= x0 or c0 >= x1:
                            nxt.append((x0, x1))
                            continue
                        if c0 > x0:
                            nxt.append((x0, c0))
                        if c1 < x1:
                            nxt.append((c1, x1))
                    parts = nxt
                open_parts = [((x0 - lo) / (hi - lo), (x1 - lo) / (hi - lo)) for x0, x1 in parts
                              if (x1 - x0) * L > tol]
                if sa > sb:
                    open_parts = [(1 - x1, 1 - x0) for x0, x1 in open_parts]
                break
            for x0, x1 in open_parts:
                best = min(best, seg_dist(a + x0 * (b - a), a + x1 * (b - a)))
    return best


def _com_radius(W: FloatArray, d: int, keep: float) -> tuple[float, float]:
    """``(epsilon, radius / rho)`` of the L1 wrench space ``conv W`` (see the module)."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(np.vstack([W, np.zeros((1, W.shape[1]))]), qhull_options="Qt")
    except QhullError:  # the wrenches span less than the wrench space: no closure
        return 0.0, 0.0
    n = hull.equations[:, :-1]
    beta = -hull.equations[:, -1]
    eps = float(beta.min())
    if not eps > 0:
        return 0.0, 0.0
    nf = 2 if d == 2 else 3
    a, b = n[:, :nf], n[:, nf:]
    bn = np.linalg.norm(b, axis=1)
    if d == 2:
        a_par2 = np.zeros(len(n))
        a_perp = np.linalg.norm(a, axis=1)
    else:
        bh = b / np.where(bn > 0, bn, 1.0)[:, None]
        a_par = np.einsum("ij,ij->i", a, bh)
        a_par2 = a_par**2
        a_perp = np.sqrt(np.maximum(np.einsum("ij,ij->i", a, a) - a_par2, 0.0))
    rhs = (beta / (keep * eps)) ** 2 - a_par2 - bn**2
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(bn > 1e-15, (np.sqrt(np.maximum(rhs, 0.0)) - a_perp) / bn, np.inf)
    return eps, float(max(0.0, r.min()))


def certified_tolerances(
    obj: Any,
    points: Any,
    normals: Any,
    mu: float = 0.5,
    *,
    model: str = "hard",
    torsion: float = 0.0,
    cone: str = "pyramid:8",
    keep: float = 0.25,
    mu_precision: float = 1e-3,
    finger_radius: float | None = 0.0,
    clearance: float | None = None,
) -> CertifiedTolerances:
    """Certified tolerances of one force-closure grasp (see the module).

    Parameters
    ----------
    obj : Polygon, Mesh, spec string or path
    points, normals : (k, d) float
    mu, model, torsion, cone
        As in :func:`polydactyl.force_closure`.
    keep : float
        The share of epsilon the contact radii and the centre-of-mass radius keep, in (0, 1).
    mu_precision : float
        Absolute precision of ``mu_min``.
    finger_radius, clearance : float, optional
        The finger size the contact regions keep from sharp edges (:func:`polydactyl.icr`; default point
        fingers).

    Returns
    -------
    CertifiedTolerances
        ``mu_min = mu``, the radii 0, when the grasp is not force closure.
    """
    from ._tol import DEFAULT_TOLERANCES
    from .closure import force_closure
    from .icr import icr
    from .quality import _contacts, _linear_cone, _wrench_sets

    t0 = time.perf_counter()
    o = _surface(obj)
    P, N, batched = _grasp_batch(o, points, normals)
    if batched:
        raise InvalidInputError("tolerances take one grasp, (k, d) points and normals")
    P, N = P[0], N[0]
    keep = real_scalar(keep, "keep", lo=0.0, hi=1.0, lo_open=True)
    if keep >= 1:
        raise InvalidInputError("keep must be in (0, 1)")
    mu = real_scalar(mu, "mu", lo=0.0, hi=1e6)
    prec = real_scalar(mu_precision, "mu_precision", lo=0.0, hi=1e6, lo_open=True)
    soft = model == "soft"
    if model not in ("hard", "soft", "frictionless"):
        raise InvalidInputError(f"model must be 'hard' or 'soft', got {model!r}")
    c = np.asarray(o.centroid, dtype=np.float64)
    rho = float(o.largest_radius)
    kw: dict[str, Any] = {"cone": cone, "torque_reference": c, "torque_scale": rho}
    if soft:
        kw.update(model="soft", torsion=torsion)
    k, d = P.shape
    if not bool(force_closure(P, N, mu, **kw).closure):
        return CertifiedTolerances(None if soft else np.zeros(k), mu, prec, 0.0, keep, 0.0,
                                   time.perf_counter() - t0)
    arr = _contacts(P, N, mu, "soft" if soft else None, torsion if soft else 0.0, False, DEFAULT_TOLERANCES)
    sets = _wrench_sets(arr, _linear_cone(arr, cone), "l1", True, c, rho, False)[0]
    eps, com_r = _com_radius(sets[0], d, keep)
    # mu_min: closure at 0, else bisection on (lo: open, hi: closure)
    if bool(force_closure(P, N, 0.0, **kw).closure):
        mu_min = 0.0
    else:
        lo, hi = 0.0, mu
        while hi - lo > prec:
            mid = 0.5 * (lo + hi)
            if bool(force_closure(P, N, mid, **kw).closure):
                hi = mid
            else:
                lo = mid
        mu_min = hi
    radius = None
    if not soft:
        reg = icr(o, (P, N), mu, keep=keep, cone=cone, finger_radius=finger_radius, clearance=clearance)
        radius = np.array([_region_radius(r, o) for r in reg.regions])
    return CertifiedTolerances(radius, float(mu_min), prec, com_r * rho, keep, eps, time.perf_counter() - t0)
