r"""Independent contact regions (ICR) around any force-closure grasp, certified.

Given a force-closure grasp of a polygon or a polyhedral mesh, :func:`icr` returns one region of the surface
per contact such that *every* choice of one contact in each region is force closure. The certificate works on
the grasp wrench space ``H = conv W`` (Ferrari and Canny 1992's L1 space: the primitive wrenches of unit
normal force, torques about the object's centroid ``c`` over its largest radius ``rho``):

* every direction ``u`` lies in the normal cone of some vertex ``w_j`` of ``H``, and that cone is generated
  by the normals ``a_f`` of the facets through ``w_j`` (offsets ``b_f > 0``);
* if, with every contact moved within its region, each vertex wrench's counterpart ``w_j'`` (the moved
  contact's cone edge paired with it) keeps ``a_f . w_j' >= (1 - g) b_f`` on each of its facets, then
  ``u . w_j' >= (1 - g) u . w_j = (1 - g) h_H(u)``: the moved grasp's support function is at least ``1 - g``
  times the original one in every direction, so it is force closure with L1 epsilon at least
  ``(1 - g) epsilon``;
* a vertex wrench belongs to one contact, so the conditions split by contact and the regions are
  independent; on a face the moved wrench is affine in the contact point, so each condition is a half-plane
  of the face, and a convex piece satisfies it iff its vertices do.

Regions are grown over the surface's adjacency (mesh triangles sharing an edge; polygon edges sharing a
vertex), face by face, each face clipped exactly to the half-planes, while ``g <= 1 - keep``: every grasp of
the regions keeps at least the share ``keep`` of the grasp's epsilon (the region set's **worst-case
epsilon**). Regions span many faces and cross edges; a new face's cone edges are paired with the old ones,
and the conditions account for the change of normal. This follows Nguyen (1988) for polygons and Roa and
Suárez (2009) for 3D objects (regions grown over the mesh from a grasp, by a wrench-space criterion), with a
criterion that certifies every grasp of the regions rather than the ones sampled.

Frictionless contacts and hard contacts with friction (3D: the inscribed ``m``-sided pyramid, so the
certificate holds a fortiori for the exact cone) are supported, with any number of contacts.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._typing import FloatArray, IntArray
from ._validate import real_scalar
from .errors import InfeasibleError, InvalidInputError

__all__ = ["ContactRegion", "ICRResult", "icr"]

_MAX_FACES_PER_REGION = 200_000


@dataclass(frozen=True)
class ContactRegion:
    """One contact's region.

    Attributes
    ----------
    contact : int
        Index of the contact in the grasp.
    point, normal : (d,) float
        The contact of the grasp the region grew from, and its inward normal.
    faces : (f,) int
        Mesh triangles (3D) or polygon edges (2D) the region covers, the contact's own first.
    pieces : list of (n, d) float
        The region as convex pieces: 3D polygons (whole triangles, and the clipped piece of the contact's
        triangle when it is not whole); 2D segments ``(2, 2)`` along edges.
    measure : float
        Area (3D) or length (2D).
    g : float
        The certificate's ``g`` over the region (``< 1``; see the module): every grasp with this contact in
        the region keeps at least ``1 - g`` of the support function's value in every direction.
    """

    contact: int
    point: FloatArray
    normal: FloatArray
    faces: IntArray
    pieces: list[FloatArray]
    measure: float
    g: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"contact": self.contact, "point": self.point.tolist(), "normal": self.normal.tolist(),
                "faces": self.faces.tolist(), "pieces": [p.tolist() for p in self.pieces],
                "measure": self.measure, "g": self.g}


@dataclass(frozen=True)
class ICRResult:
    """Independent contact regions of a grasp, with their certificate.

    Attributes
    ----------
    regions : list of ContactRegion
    epsilon : float
        L1 epsilon of the grasp the regions grew from.
    g : float
        The largest share of the wrench space's depth a region uses (``< 1``).
    worst_case_epsilon : float
        ``(1 - g) epsilon``: every grasp with one contact per region has at least this L1 epsilon (> 0:
        force closure).
    keep : float
        The share of ``epsilon`` the regions were asked to keep.
    dimension : int
    mu : float
    cone : str
    torque_reference : (d,) float
    torque_scale : float
    surface_measure : float
        The object's total area (3D) or perimeter (2D).
    seconds : float
    """

    regions: list[ContactRegion]
    epsilon: float
    g: float
    worst_case_epsilon: float
    keep: float
    dimension: int
    mu: float
    cone: str
    torque_reference: FloatArray
    torque_scale: float
    surface_measure: float
    seconds: float
    object: str = ""
    stats: dict[str, Any] = field(default_factory=dict)
    finger_radius: float = 0.0
    clearance: float = 0.0

    @property
    def statement(self) -> str:
        """What the regions guarantee, in one sentence."""
        unit = "area" if self.dimension == 3 else "length"
        if self.mu == 0:
            cone = "frictionless"
        else:
            kind = "exact 2D cones" if self.dimension == 2 else f"{self.cone} pyramids"
            cone = f"mu {self.mu:g}, {kind}"
        return (f"Every grasp with one contact in each of the {len(self.regions)} regions is force closure "
                f"({cone}): its L1 epsilon (torques about {np.round(self.torque_reference, 6).tolist()} over "
                f"{self.torque_scale:.6g}) is at least {self.worst_case_epsilon:.4g}, "
                f"{100 * (1 - self.g):.3g}% of the grasp's {self.epsilon:.4g}, because every moved vertex "
                "wrench of the wrench space stays beyond (1 - g) of each of its facets (checked at the "
                f"regions' vertices; g = {self.g:.3g}). Regions cover {100 * self.fraction:.3g}% of the "
                f"surface {unit}" + (f", every point at least {self.clearance:.4g} from the sharp edges."
                                     if self.clearance > 0 else "."))

    @property
    def fraction(self) -> float:
        """The regions' total measure as a fraction of the surface's (regions may overlap)."""
        return float(sum(r.measure for r in self.regions) / self.surface_measure)

    def sample(self, n: int, seed: int = 0) -> tuple[FloatArray, FloatArray]:
        """``n`` grasps with one contact drawn uniformly (by measure) in each region.

        Returns
        -------
        points, normals : (n, k, d) float
        """
        rng = np.random.default_rng(seed)
        k, d = len(self.regions), self.dimension
        P = np.empty((n, k, d))
        N = np.empty((n, k, d))
        for i, r in enumerate(self.regions):
            sizes = np.array([_piece_measure(p) for p in r.pieces])
            which = rng.choice(len(r.pieces), size=n, p=sizes / sizes.sum())
            for j, piece in enumerate(r.pieces):
                sel = np.flatnonzero(which == j)
                if not len(sel):
                    continue
                P[sel, i] = _sample_piece(piece, len(sel), rng)
                N[sel, i] = self.stats["piece_normals"][i][j]
        return P, N

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (the regions, the certificate and the statement)."""
        return {"method": "icr", "object": self.object, "dimension": self.dimension, "mu": self.mu,
                "cone": self.cone, "epsilon": self.epsilon, "g": self.g,
                "worst_case_epsilon": self.worst_case_epsilon, "keep": self.keep,
                "torque_reference": self.torque_reference.tolist(), "torque_scale": self.torque_scale,
                "fraction": self.fraction, "seconds": self.seconds, "statement": self.statement,
                "finger_radius": self.finger_radius, "clearance": self.clearance,
                "regions": [r.to_dict() for r in self.regions],
                "grasp": {"contacts": [{"point": r.point.tolist(), "normal": r.normal.tolist()}
                                       for r in self.regions], "mu": self.mu}}


def _piece_measure(piece: FloatArray) -> float:
    if len(piece) == 2:
        return float(np.linalg.norm(piece[1] - piece[0]))
    a = piece[0]
    s = np.zeros(3)
    for b, c in zip(piece[1:-1], piece[2:], strict=True):
        s += np.cross(b - a, c - a)
    return float(0.5 * np.linalg.norm(s))


def _sample_piece(piece: FloatArray, n: int, rng: np.random.Generator) -> FloatArray:
    if len(piece) == 2:
        t = rng.random((n, 1))
        return np.asarray(piece[0] + t * (piece[1] - piece[0]))
    a = piece[0]
    tris = [(a, b, c) for b, c in zip(piece[1:-1], piece[2:], strict=True)]
    areas = np.array([0.5 * np.linalg.norm(np.cross(b - a, c - a)) for a, b, c in tris])
    which = rng.choice(len(tris), size=n, p=areas / areas.sum())
    u, v = rng.random((2, n))
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    A = np.array([t[0] for t in tris])[which]
    B = np.array([t[1] for t in tris])[which]
    C = np.array([t[2] for t in tris])[which]
    return np.asarray(A + u[:, None] * (B - A) + v[:, None] * (C - A))


# ------------------------------------------------------------------------------------------- wrench pieces

class _Wrenches:
    """Primitive wrenches of one contact at a point with a normal: cone edges of unit normal force."""

    def __init__(self, dim: int, mu: float, cone: Any, ref: FloatArray, rho: float) -> None:
        self.dim, self.mu, self.cone, self.ref, self.rho = dim, mu, cone, ref, rho

    def forces(self, n: FloatArray) -> FloatArray:
        """(m, d) cone edges at inward normal ``n``.

        From :func:`polydactyl.contact.friction_edges`: the edges every decision and quality measure uses.
        """
        if self.mu == 0:
            return n[None, :]
        from .contact import friction_edges

        return np.asarray(friction_edges(n[None, :], self.mu, self.cone)[0])

    def at(self, p: FloatArray, F: FloatArray) -> FloatArray:
        """(m, D) wrenches of forces ``F`` at point(s) ``p`` ((d,) or (q, d) -> (q, m, D))."""
        r = np.atleast_2d(p) - self.ref
        if self.dim == 2:
            tau = r[:, None, 0] * F[None, :, 1] - r[:, None, 1] * F[None, :, 0]
            out = np.concatenate([np.broadcast_to(F, (len(r), *F.shape)), tau[..., None] / self.rho], axis=-1)
        else:
            tau = np.cross(r[:, None, :], F[None, :, :])
            out = np.concatenate([np.broadcast_to(F, (len(r), *F.shape)), tau / self.rho], axis=-1)
        return np.asarray(out)


class _Certificate:
    """The per-contact linear conditions that keep a moved grasp's wrench space around the origin.

    ``H = conv W`` is the grasp's wrench space. Every direction ``u`` lies in the normal cone of some vertex
    ``w_j`` of ``H``, generated by the normals ``a_f`` of the facets through ``w_j``; so if each moved vertex
    wrench keeps ``a_f . w_j' >= (1 - g) b_f`` on each of its facets, then ``u . w_j' >= (1 - g) u . w_j =
    (1 - g) h_H(u)`` and the moved grasp's support function is at least ``(1 - g)`` times the original: force
    closure with L1 epsilon at least ``(1 - g) epsilon``. A vertex wrench belongs to one contact, so the
    conditions split by contact and the regions grow independently. ``w_j'`` is the moved contact's cone edge
    paired with ``w_j``; on a face it is affine in the contact point, so each condition is a half-plane of the
    face, and a piece satisfies it iff its vertices do.
    """

    def __init__(self, W: FloatArray, contact: IntArray, edge: IntArray, d: int, limit: float) -> None:
        from scipy.spatial import ConvexHull, QhullError

        try:
            hull = ConvexHull(W)
        except QhullError as exc:  # pragma: no cover - force closure implies a full-dimensional hull
            raise InfeasibleError(f"the grasp's wrench space has no interior ({exc})") from None
        A, b = hull.equations[:, :-1], -hull.equations[:, -1]
        if not np.all(b > 0):
            raise InfeasibleError("the origin is not inside the grasp's wrench space (not force closure)")
        self.epsilon = float(b.min())
        self.limit, self.d = limit, d
        self.rows: dict[int, tuple[IntArray, FloatArray, FloatArray]] = {}
        for i in np.unique(contact):
            js, fs = [], []
            for f, simplex in enumerate(hull.simplices):
                for v in simplex:
                    if contact[v] == i:
                        js.append(v)
                        fs.append(f)
            e, a, off = edge[np.array(js, dtype=int)], A[np.array(fs, dtype=int)], b[np.array(fs, dtype=int)]
            # Qhull splits a facet into simplices with one equation: keep each (edge, facet plane) once
            key = np.c_[e, np.round(a / off[:, None], 9)]
            _, keep = np.unique(key, axis=0, return_index=True)
            self.rows[int(i)] = (e[keep], a[keep], off[keep])

    def terms(self, i: int, wr: _Wrenches, F: FloatArray, pair: IntArray, pts: FloatArray) -> FloatArray:
        """Each condition's ``1 - a . w' / b`` at each of ``pts`` for contact ``i``: (q, r) float.

        The contact's edges are ``F``, paired by ``pair``; each term is affine in the point, ``g`` their
        maximum.
        """
        edges, A, b = self.rows[i]
        Wp = wr.at(pts, F)[:, pair[edges], :]  # (q, r, D): each condition's moved wrench
        return np.asarray(1.0 - np.einsum("qrk,rk->qr", Wp, A) / b[None, :])


def _pairing(W0: FloatArray, wr: _Wrenches, F: FloatArray, at: FloatArray) -> IntArray:
    """Pair each original cone edge with the new edge whose wrench is nearest at ``at``.

    Any fixed pairing gives a valid certificate; the nearest makes it tight.
    """
    Wc = wr.at(at, F)[0]
    return np.asarray(np.argmin(np.linalg.norm(W0[:, None, :] - Wc[None, :, :], axis=2), axis=1))


def _affine(value: Any, x0: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Gradients ``(r, d)`` and values at 0 ``(r,)`` of ``r`` affine functions, from ``d + 1`` evaluations."""
    d = len(x0)
    pts = np.vstack([x0, x0 + np.eye(d)])
    v = value(pts)  # (d + 1, r)
    grad = (v[1:] - v[0]).T
    return grad, v[0] - grad @ x0


def _clip_halfspaces(poly: FloatArray, grad: FloatArray, off: FloatArray, limit: float) -> FloatArray:
    """The part of convex ``poly`` (a polygon, or a segment ``(2, d)``) where ``grad . x + off <= limit``.

    Clipped by the most violated condition until none is (each clip exact, Sutherland-Hodgman).
    """
    out = poly
    segment = len(poly) == 2
    for _ in range(len(off) + 1):
        if len(out) < (2 if segment else 3):
            return out[:0]
        val = out @ grad.T + off  # (q, r)
        worst = int(np.argmax(val.max(axis=0)))
        if val[:, worst].max() <= limit + 1e-12:  # a clipped vertex sits on its plane up to rounding
            return out
        gv = val[:, worst]
        new: list[FloatArray] = []
        n = len(out)
        for k in range(n - 1 if segment else n):
            a, c = out[k], out[(k + 1) % n]
            ga, gc = gv[k], gv[(k + 1) % n]
            if ga <= limit:
                new.append(a)
            if (ga <= limit) != (gc <= limit):
                new.append(a + (c - a) * ((limit - ga) / (gc - ga)))
        if segment and gv[-1] <= limit:
            new.append(out[-1])
        out = np.array(new) if new else out[:0]
    return out  # pragma: no cover - each pass removes a violated condition


# ------------------------------------------------------------------------------------------- geometry


class _Clearance:
    """Clips a face (or a polygon edge) to the points at least ``clearance`` from every sharp edge (corner).

    For each sharp segment ``S`` near the face, with ``y`` its point nearest the reference point ``r`` and
    ``u`` the unit vector from ``y`` to ``r``, every point of ``S`` satisfies ``(z - y) . u <= 0`` (``y`` is
    the nearest point of a convex set), so every ``x`` with ``(x - y) . u >= clearance`` is at least
    ``clearance`` from ``S``: one exact half-space per segment, convex pieces kept convex.
    """

    def __init__(self, o: Any, size: Any) -> None:
        from .fingers import sharp_edges

        self.c = float(size.clearance)
        self.S = np.empty((0, 2, o.dimension))
        if self.c > 0:
            S = sharp_edges(o, size.sharp_angle)
            self.S = S if o.dimension == 3 else np.stack([S, S], axis=1)  # 2D corners as points
        if len(self.S):
            from scipy.spatial import cKDTree

            mid = 0.5 * (self.S[:, 0] + self.S[:, 1])
            self.half = float(0.5 * np.linalg.norm(self.S[:, 1] - self.S[:, 0], axis=1).max())
            self.tree = cKDTree(mid)
        self.tiny = 1e-12 * float(o.largest_radius)

    def clip(self, poly: FloatArray, r: FloatArray | None) -> FloatArray:
        """``poly`` clipped; ``r`` the reference point (default the centroid of ``poly``)."""
        if self.c <= 0 or not len(self.S):
            return poly
        centre = poly.mean(axis=0)
        reach = float(np.linalg.norm(poly - centre, axis=1).max()) + self.c + self.half
        near = self.tree.query_ball_point(centre, reach)
        if not near:
            return poly
        A, B = self.S[near, 0], self.S[near, 1]
        ref = centre if r is None else np.asarray(r, dtype=float)
        d = B - A
        ll = np.einsum("ij,ij->i", d, d)
        t = np.clip(np.einsum("ij,ij->i", ref - A, d) / np.where(ll > 0, ll, 1.0), 0.0, 1.0)
        y = A + t[:, None] * d
        u = ref - y
        nu = np.linalg.norm(u, axis=1)
        if np.any(nu <= self.tiny):  # the reference is on a sharp edge: nothing of this face is admissible
            return poly[:0]
        u = u / nu[:, None]
        # (x - y) . u >= c  <=>  -u . x + (u . y + c) <= 0
        return _clip_halfspaces(poly, -u, np.einsum("ij,ij->i", u, y) + self.c, 0.0)


class _Fit:
    """Clips a mesh face to where the fingertip ball fits (:func:`polydactyl.fingers.fingertip_clear`).

    The ball touching ``x`` on face ``f`` (inward normal ``n``) is centred at ``c = x - r n``, in the plane
    ``r`` outside ``f``'s. A face lying on the inner side of that plane (every convex neighbour, everything
    behind ``f``) is at least ``r`` from every such centre. For each other face ``g`` within reach, with
    ``y`` its point nearest the centre of the reference point and ``u`` the unit vector from ``y`` to that
    centre, every point of ``g`` satisfies ``(z - y) . u <= 0`` (``g`` is convex), so every centre with
    ``(c - y) . u >= r`` is at least ``r`` from ``g``: one exact half-plane of the face per such ``g``,
    linear in ``x``, convex pieces kept convex (conservative: it may cut a little more than the ball needs).
    The distance kept is ``r (1 - FINGERTIP_SLACK)``, as in :func:`~polydactyl.fingers.fingertip_clear`.
    """

    def __init__(self, o: Any, size: Any) -> None:
        from .fingers import FINGERTIP_SLACK

        self.r = float(size.radius)
        self.lim = self.r * (1.0 - FINGERTIP_SLACK)  # as fingertip_clear: the distance a centre keeps
        self.T = np.ascontiguousarray(o._tri, dtype=np.float64) if self.r > 0 else np.zeros((0, 3, 3))
        if self.r > 0:
            from scipy.spatial import cKDTree

            self.cen = self.T.mean(axis=1)
            self.circ = float(np.linalg.norm(self.T - self.cen[:, None], axis=-1).max())
            self.tree = cKDTree(self.cen)
            self.n = np.asarray(o.inward_normals, dtype=np.float64)
        self.tiny = 1e-9 * float(o.largest_radius)
        self.cache: dict[int, FloatArray] = {}

    def obstacles(self, f: int) -> FloatArray:
        """The faces that can reach a ball on face ``f`` (``(g, 3, 3)``), found once per face.

        Those with a vertex outside ``f``'s plane (by more than rounding) and nearer than ``lim`` plus
        ``f``'s size to the ball centre of ``f``'s centroid (1-Lipschitz: farther ones reach no ball on it).
        """
        got = self.cache.get(f)
        if got is not None:
            return got
        from .fingers import point_triangle_closest

        tri, n = self.T[f], self.n[f]
        centre = tri.mean(axis=0)
        spread = float(np.linalg.norm(tri - centre, axis=1).max())
        near = np.asarray(self.tree.query_ball_point(centre - self.r * n, spread + self.lim + self.circ),
                          dtype=np.int64)
        Tn = self.T[near[((self.T[near] - tri[0]) @ n < -self.tiny).any(axis=1)]] if len(near) else self.T[:0]
        if len(Tn):
            cc = np.broadcast_to(centre - self.r * n, (len(Tn), 3))
            dc = np.linalg.norm(cc - point_triangle_closest(cc, Tn[:, 0], Tn[:, 1], Tn[:, 2]), axis=1)
            Tn = Tn[dc < self.lim + spread]
        self.cache[f] = Tn
        return Tn

    def clip(self, poly: FloatArray, r: FloatArray | None, f: int) -> FloatArray:
        """``poly`` (on face ``f``) clipped; ``r`` the reference point (default the centroid of ``poly``)."""
        if self.r <= 0 or len(poly) < 3:
            return poly
        from .fingers import point_triangle_closest

        n = self.n[f]
        Tn = self.obstacles(f)
        if not len(Tn):
            return poly
        centre = poly.mean(axis=0)
        c = np.broadcast_to((centre if r is None else np.asarray(r, dtype=float)) - self.r * n, (len(Tn), 3))
        Y = point_triangle_closest(c, Tn[:, 0], Tn[:, 1], Tn[:, 2])
        u = c - Y
        nu = np.linalg.norm(u, axis=1)
        if np.any(nu <= self.tiny):  # the reference ball's centre is on another face: nothing fits here
            return poly[:0]
        u = u / nu[:, None]
        # (x - r n - y) . u >= lim  <=>  -u . x + (u . y + lim + r n . u) <= 0
        return _clip_halfspaces(poly, -u, np.einsum("ij,ij->i", u, Y) + self.lim + self.r * (u @ n), 0.0)


def _mesh_adjacency(faces: IntArray) -> list[list[int]]:
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    owner = np.tile(np.arange(len(faces)), 3)
    order = np.lexsort((e[:, 1], e[:, 0]))
    e, owner = e[order], owner[order]
    same = np.all(e[1:] == e[:-1], axis=1)
    adj: list[list[int]] = [[] for _ in range(len(faces))]
    for i in np.flatnonzero(same):
        a, b = int(owner[i]), int(owner[i + 1])
        adj[a].append(b)
        adj[b].append(a)
    return adj


def _locate_mesh(V: FloatArray, Fc: IntArray, normals: FloatArray, p: FloatArray, n: FloatArray) -> int:
    """The triangle holding contact ``p`` with inward normal ``n`` (nearest, normal within 0.05 rad)."""
    from .fingers import point_triangle_distance

    A, B, C = V[Fc[:, 0]], V[Fc[:, 1]], V[Fc[:, 2]]
    d = point_triangle_distance(p, A, B, C)
    ok = normals @ n >= math.cos(0.05)
    if not np.any(ok):
        raise InvalidInputError(f"no face of the object has the contact's normal {np.round(n, 4).tolist()}")
    d = np.where(ok, d, np.inf)
    f = int(np.argmin(d))
    scale = float(np.max(np.ptp(V, axis=0)))
    if d[f] > 1e-4 * scale:
        raise InvalidInputError(
            f"contact {np.round(p, 6).tolist()} is {d[f]:.3g} off the object's surface (more than 1e-4 of "
            "its size): give contacts on the object"
        )
    return f


# ------------------------------------------------------------------------------------------- the regions

def icr(obj: Any, grasp: Any, mu: float | None = None, *, keep: float = 0.25, cone: str = "pyramid:8",
        max_faces: int = 20_000, finger_radius: float | None = None, clearance: float | None = None
        ) -> ICRResult:
    """Independent contact regions around a force-closure grasp, certified (see the module docstring).

    Parameters
    ----------
    obj : Polygon, Mesh, spec string or path
        The object (smooth shapes: use their polygon or mesh, ``to_polygon()`` / ``to_mesh()``).
    grasp : dict, (points, normals), Grip or PlannedGrasp
        The grasp: contacts on the object's surface with inward normals (a grasp document, a pair of
        arrays, or a synthesis result).
    mu : float, optional
        Friction coefficient (default: the grasp's, else 0).
    keep : float
        The share of the grasp's L1 epsilon every grasp of the regions keeps, in (0, 1): smaller gives larger
        regions.
    cone : str
        3D pyramid model ``pyramid:M`` (inscribed).
    max_faces : int
        At most this many faces per region.
    finger_radius, clearance : float, optional
        The finger size (:mod:`polydactyl.fingers`; default 4% of the largest radius, the clearance equal
        to the radius; ``finger_radius=0`` for the papers' point fingers). Every point of every region keeps
        ``clearance`` from the sharp edges (3D) or corners (2D), as the contacts of every synthesis do: each
        face is clipped, besides the certificate's half-planes, by one half-plane per nearby sharp edge
        ``S`` that separates it from the ball-swept edge, ``(x - y) . u >= clearance`` with ``y`` the point
        of ``S`` nearest a reference point ``r`` of the face and ``u`` the unit vector from ``y`` to ``r``
        (exact: every point of ``S`` lies on the far side of ``y``). The grasp's contacts must keep the
        clearance themselves.

    Returns
    -------
    ICRResult

    Raises
    ------
    InfeasibleError
        The grasp is not force closure (no region can be certified around it).
    InvalidInputError
        Bad arguments, contacts off the surface, smooth or 2D/3D mismatched objects, soft contacts.
    """
    from .contact import parse_cone
    from .objects import Mesh, Polygon, load
    from .quality import epsilon as epsilon_fn

    t0 = time.perf_counter()
    o = load(obj)
    if not isinstance(o, (Polygon, Mesh)):
        raise InvalidInputError(f"icr works on polygons and meshes; give {type(o).__name__}.to_polygon() or "
                                ".to_mesh()")
    keep = real_scalar(keep, "keep", lo=0.0, hi=1.0, lo_open=True)
    if keep >= 1:
        raise InvalidInputError("keep must be in (0, 1): keep = 1 leaves no room to move a contact")
    max_faces = int(real_scalar(max_faces, "max_faces", lo=1, hi=_MAX_FACES_PER_REGION))
    P, N, mu_doc = _grasp_arrays(grasp, o.dimension)
    from .fingers import FingerSize, edge_distance

    size = FingerSize.resolve(o, finger_radius, clearance)
    if size.clearance > 0:
        ed = edge_distance(o, P, size.sharp_angle)
        close = np.flatnonzero(ed < size.clearance * (1 - 1e-9))
        if len(close):
            i0 = int(close[0])
            raise InvalidInputError(
                f"contact {i0} is {ed[i0]:.4g} from a sharp edge, closer than the finger clearance "
                f"{size.clearance:.4g} the regions keep; grow them around a grasp that keeps it (the "
                "planner's or grip's, with the same finger size), or pass finger_radius=0 (--point-fingers)")
    fit = None
    if isinstance(o, Mesh) and size.radius > 0:
        from .fingers import fingertip_clear

        bad = np.flatnonzero(~fingertip_clear(o, P, N, size.radius))
        if len(bad):
            raise InvalidInputError(
                f"contact {int(bad[0])}: a fingertip of radius {size.radius:.4g} does not fit there (its "
                "ball reaches into the object beside the contact), and the regions keep fingertips out; grow "
                "them around a grasp whose fingertips fit (the planner's or grip's, with the same finger "
                "size), or pass finger_radius=0 (--point-fingers)")
        fit = _Fit(o, size)
    clear = _Clearance(o, size)
    mu = real_scalar(mu if mu is not None else (mu_doc if mu_doc is not None else 0.0), "mu", lo=0.0, hi=1e6)
    model = parse_cone(cone)
    if o.dimension == 3 and (model.kind != "pyramid" or model.side != "inscribed"):
        raise InvalidInputError("icr certifies with an inscribed pyramid: use cone='pyramid:M'")
    if isinstance(o, Mesh):  # contacts must lie on the surface (checked before the decision: clearer)
        for p, n in zip(P, N, strict=True):
            _locate_mesh(np.asarray(o.vertices, dtype=float), np.asarray(o.faces),
                         np.asarray(o.inward_normals, dtype=float), p, n)
    ref = np.asarray(o.centroid, dtype=float)
    rho = float(o.largest_radius)
    eps = epsilon_fn(P, N, mu, cone=cone if o.dimension == 3 else "pyramid:8", torque_reference=ref,
                     torque_scale=rho)
    if not float(eps.value) > 0:
        raise InfeasibleError(f"the grasp is not force closure (L1 epsilon {float(eps.value):.3g}: "
                              f"{eps.reason}); regions are certified only around a force-closure grasp")
    wr = _Wrenches(o.dimension, mu, model, ref, rho)
    blocks = [wr.at(p, wr.forces(n))[0] for p, n in zip(P, N, strict=True)]
    W = np.concatenate(blocks)
    contact = np.concatenate([np.full(len(b), i) for i, b in enumerate(blocks)])
    edge = np.concatenate([np.arange(len(b)) for b in blocks])
    cert = _Certificate(W, contact, edge, o.dimension, 1.0 - keep)
    e0 = cert.epsilon
    if o.dimension == 2:
        regions, normals = _grow_polygon(o, P, N, wr, cert, clear)
    else:
        regions, normals = _grow_mesh(o, P, N, wr, cert, max_faces, clear, fit)
    g = max(r.g for r in regions)
    surface = float(o.perimeter if isinstance(o, Polygon) else o.area)
    return ICRResult(regions=regions, epsilon=e0, g=g, worst_case_epsilon=(1.0 - g) * e0, keep=keep,
                     dimension=o.dimension, mu=mu, cone=model.describe() if o.dimension == 3 else "exact",
                     torque_reference=ref, torque_scale=rho, surface_measure=surface,
                     seconds=time.perf_counter() - t0, object=str(getattr(o, "name", "")),
                     stats={"piece_normals": normals,
                            "epsilon_hull_vs_quality": abs(e0 - float(eps.value))},
                     finger_radius=size.radius, clearance=size.clearance)


def _grasp_arrays(grasp: Any, d: int) -> tuple[FloatArray, FloatArray, float | None]:
    if isinstance(grasp, dict):
        from .io import parse_grasp

        doc = parse_grasp(grasp, "the grasp")
        if doc.model == "soft" or np.any(np.asarray(doc.torsion) > 0):
            raise InvalidInputError("icr certifies frictionless contacts and hard contacts with friction; "
                                    "this grasp has soft contacts (torsional friction, e.g. gripper poses or "
                                    "antipodal pairs); regions around two soft fingers are not supported")
        mus = np.unique(np.asarray(doc.mu, dtype=float))
        if len(mus) > 1:
            raise InvalidInputError("icr needs one friction coefficient for every contact; pass mu=")
        return (np.asarray(doc.points, dtype=float), np.asarray(doc.normals, dtype=float),
                float(mus[0]) if len(mus) else None)
    if isinstance(grasp, (tuple, list)) and len(grasp) == 2:
        from ._validate import real_array

        P = real_array(grasp[0], "grasp points")
        N = real_array(grasp[1], "grasp normals")
        if P.ndim != 2 or P.shape != N.shape or P.shape[1] != d:
            raise InvalidInputError(f"grasp points and normals must both be (k, {d}), got {P.shape}, "
                                    f"{N.shape}")
        return P, N / np.linalg.norm(N, axis=1, keepdims=True), None
    if hasattr(grasp, "points") and hasattr(grasp, "normals"):
        mu = getattr(grasp, "mu", None)
        return (np.asarray(grasp.points, dtype=float), np.asarray(grasp.normals, dtype=float),
                float(mu) if mu is not None and np.ndim(mu) == 0 else None)
    raise InvalidInputError(f"a grasp must be a grasp document, (points, normals) or a synthesis result, "
                            f"got {type(grasp).__name__}")


def _region(i: int, p: FloatArray, n: FloatArray, cert: _Certificate, wr: _Wrenches, W0: FloatArray,
            first: int, piece_of: Any, neighbours: Any, normal_of: Any, max_faces: int) -> tuple[Any, ...]:
    """Grow contact ``i``'s region from face ``first``.

    Breadth first over faces, each face clipped to the certificate's half-planes; the search continues
    through the faces kept whole.
    """
    pieces: list[FloatArray] = []
    faces: list[int] = []
    gs: list[float] = []
    seen = {first}
    frontier = [first]
    while frontier and len(faces) < max_faces:
        nxt: list[int] = []
        for f in frontier:
            poly = piece_of(f, p if f == first else None)
            if len(poly) < (2 if poly.shape[-1] == 2 else 3):  # the clearance leaves nothing of it
                for h in neighbours(f):
                    if h not in seen:
                        seen.add(h)
                        nxt.append(h)
                continue
            F = wr.forces(normal_of(f))
            pair = _pairing(W0, wr, F, poly.mean(axis=0) if f != first else p)

            def value(x: FloatArray, F: FloatArray = F, pair: IntArray = pair) -> FloatArray:
                return cert.terms(i, wr, F, pair, x)

            grad, off = _affine(value, poly[0])
            piece = _clip_halfspaces(poly, grad, off, cert.limit)
            if not len(piece):
                continue
            pieces.append(piece)
            faces.append(f)
            gs.append(float(np.max(value(piece))))  # the certificate, evaluated at the piece's vertices
            if True:  # a clipped piece may still reach its neighbours (coplanar triangles of one facet)
                for h in neighbours(f):
                    if h not in seen:
                        seen.add(h)
                        nxt.append(h)
            if len(faces) >= max_faces:
                break
        frontier = nxt
    return pieces, faces, gs


def _grow_mesh(o: Any, P: FloatArray, N: FloatArray, wr: _Wrenches, cert: _Certificate,
               max_faces: int, clear: _Clearance, fit: _Fit | None = None
               ) -> tuple[list[ContactRegion], list[list[FloatArray]]]:
    V = np.asarray(o.vertices, dtype=float)
    Fc = np.asarray(o.faces)
    normals = np.asarray(o.inward_normals, dtype=float)
    adj = _mesh_adjacency(Fc)
    regions, all_normals = [], []
    for i, (p, n) in enumerate(zip(P, N, strict=True)):
        f0 = _locate_mesh(V, Fc, normals, p, n)
        W0 = wr.at(p, wr.forces(n))[0]
        def piece_of(f: int, r: FloatArray | None) -> FloatArray:
            poly = clear.clip(V[Fc[f]], r)
            return poly if fit is None else fit.clip(poly, r, f)

        pieces, faces, gs = _region(i, p, n, cert, wr, W0, f0, piece_of, lambda f: adj[f],
                                    lambda f: normals[f], max_faces)
        if not pieces:
            raise InfeasibleError(f"contact {i}: no region certified around it")  # pragma: no cover
        measure = float(sum(_piece_measure(x) for x in pieces))
        regions.append(ContactRegion(i, p.copy(), n.copy(), np.array(faces), pieces, measure, max(gs)))
        all_normals.append([normals[f] for f in faces])
    return regions, all_normals


def _grow_polygon(o: Any, P: FloatArray, N: FloatArray, wr: _Wrenches, cert: _Certificate,
                  clear: _Clearance) -> tuple[list[ContactRegion], list[list[FloatArray]]]:
    V = np.asarray(o.vertices, dtype=float)
    nE = len(V)
    normals = np.asarray(o.inward_normals, dtype=float)
    A, B = V, np.roll(V, -1, axis=0)
    regions, all_normals = [], []
    for i, (p, n) in enumerate(zip(P, N, strict=True)):
        e = B - A
        t = np.clip(np.einsum("ij,ij->i", p - A, e) / np.einsum("ij,ij->i", e, e), 0, 1)
        dist = np.linalg.norm(p - (A + t[:, None] * e), axis=1)
        dist = np.where(normals @ n >= math.cos(0.05), dist, np.inf)
        k0 = int(np.argmin(dist))
        if not np.isfinite(dist[k0]) or dist[k0] > 1e-4 * float(np.max(np.ptp(V, axis=0))):
            raise InvalidInputError(f"contact {np.round(p, 6).tolist()} is not on an edge of the polygon "
                                    "with its normal")
        W0 = wr.at(p, wr.forces(n))[0]
        pieces, faces, gs = _region(i, p, n, cert, wr, W0, k0,
                                    lambda k, r: clear.clip(np.array([A[k], B[k]]), r),
                                    lambda k: [(k - 1) % nE, (k + 1) % nE], lambda k: normals[k], nE)
        measure = float(sum(_piece_measure(x) for x in pieces))
        regions.append(ContactRegion(i, p.copy(), n.copy(), np.array(faces), pieces, measure, max(gs)))
        all_normals.append([normals[f] for f in faces])
    return regions, all_normals
