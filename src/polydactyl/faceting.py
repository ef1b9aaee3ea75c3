r"""Does a grasp rest on faceting? The same contacts with the normals of the smooth surface a mesh stands for.

A mesh of a curved object (a torus, a cylinder, a scanned mug) is flat between its vertices, so a
frictionless grasp can press against a facet's tilt: a tessellated torus gets a frictionless closure grip
whose torque about the axis comes only from the facets' tilts, and falls as the tessellation gets finer,
while a smooth torus has no frictionless closure grasp about its axis at all (it is a surface of revolution;
Mishra, Schwartz and Sharir 1987).

The check keeps the contact points and replaces each contact's normal by the normal of the smooth surface
the mesh approximates there: the crease-angle (Phong) interpolation of the corner normals of its face, each
corner normal the angle-weighted mean (Thürmer and Wüthrich 1998: independent of how a flat patch is
triangulated) of the normals of the faces around that vertex within ``sharp_angle`` of the face's own (so
a box, whose edges are all sharp, keeps its face normals exactly, and a tessellated cylinder's sides get
radial normals). The grasp is *faceting-sensitive* when, with those normals, it is no longer force closure,
or its Ferrari–Canny epsilon keeps less than ``keep`` (default a quarter) of its value on the mesh. On the
tessellated torus, cylinder and sphere the smooth normals leave 0-3% of epsilon; on a tessellated
ellipsoid 3:2:1 (not exceptional) about half; a box keeps all of it.

A prism whose side edges turn by more than ``sharp_angle`` (a 16-sided cylinder: 22.5 degrees) is taken
at its word: its edges are real edges, and nothing is smoothed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._jit import njit
from ._typing import FloatArray, IntArray
from .errors import InvalidInputError

__all__ = ["FacetingReport", "faceting", "smooth_normals"]


@njit()
def _corner_normals(fids: IntArray, F: IntArray, N: FloatArray, A: FloatArray, ptr: IntArray, inc: IntArray,
                    cos_th: float) -> FloatArray:  # pragma: no cover - numba
    m = fids.shape[0]
    out = np.zeros((m, 3, 3))
    for r in range(m):
        f = fids[r]
        for k in range(3):
            v = F[f, k]
            s0 = 0.0
            s1 = 0.0
            s2 = 0.0
            for t in range(ptr[v], ptr[v + 1]):
                g = inc[t]
                c = N[g, 0] * N[f, 0] + N[g, 1] * N[f, 1] + N[g, 2] * N[f, 2]
                if c >= cos_th:
                    w = 0.0
                    for j in range(3):
                        if F[g, j] == v:
                            w = A[g, j]
                    s0 += w * N[g, 0]
                    s1 += w * N[g, 1]
                    s2 += w * N[g, 2]
            nn = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
            if nn > 0:
                out[r, k, 0] = s0 / nn
                out[r, k, 1] = s1 / nn
                out[r, k, 2] = s2 / nn
            else:
                out[r, k, 0] = N[f, 0]
                out[r, k, 1] = N[f, 1]
                out[r, k, 2] = N[f, 2]
    return out


def smooth_normals(mesh: Any, points: Any, faces: Any, sharp_angle: float = math.radians(20.0)) -> FloatArray:
    """Inward normals of the smooth surface ``mesh`` approximates, at ``points`` on ``faces``.

    Parameters
    ----------
    mesh : Mesh
    points : (k, 3) float
        Points on the mesh.
    faces : (k,) int
        The face of each point.
    sharp_angle : float
        Edges whose faces' normals differ by more are creases: no smoothing across them.

    Returns
    -------
    (k, 3) float
        Unit inward normals (Phong interpolation of the crease-angle corner normals).
    """
    P = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    fi = np.asarray(faces, dtype=np.int64).reshape(-1)
    F = np.ascontiguousarray(mesh.faces, dtype=np.int64)
    if len(fi) != len(P) or (len(fi) and (fi.min() < 0 or fi.max() >= len(F))):
        raise InvalidInputError("faces must give one valid face index per point")
    N = np.ascontiguousarray(-np.asarray(mesh.inward_normals, dtype=np.float64))  # outward
    # corner angles: the angle-weighted vertex normal does not depend on how a flat patch is triangulated
    T = np.asarray(mesh.vertices, dtype=np.float64)[F]
    A = np.empty((len(F), 3))
    for k in range(3):
        u, w = T[:, (k + 1) % 3] - T[:, k], T[:, (k + 2) % 3] - T[:, k]
        cosang = (u * w).sum(1) / np.maximum(np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1), 1e-300)
        A[:, k] = np.arccos(np.clip(cosang, -1.0, 1.0))
    A = np.ascontiguousarray(A)
    nv = len(mesh.vertices)
    flat = F.reshape(-1)
    order = np.argsort(flat, kind="stable")
    inc = np.ascontiguousarray(order // 3, dtype=np.int64)
    ptr = np.zeros(nv + 1, dtype=np.int64)
    np.add.at(ptr, flat + 1, 1)
    ptr = np.cumsum(ptr)
    sub = np.unique(fi)
    # only the faces asked for need their corner normals
    corners = _corner_normals(np.ascontiguousarray(sub), F, N, A, ptr, inc, math.cos(sharp_angle))
    where = np.searchsorted(sub, fi)
    tri = np.asarray(mesh.vertices, dtype=np.float64)[F[fi]]
    # barycentric coordinates of each point in its face
    e0, e1, d = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0], P - tri[:, 0]
    d00, d01, d11 = (e0 * e0).sum(1), (e0 * e1).sum(1), (e1 * e1).sum(1)
    d20, d21 = (d * e0).sum(1), (d * e1).sum(1)
    den = np.where(np.abs(d00 * d11 - d01 * d01) > 0, d00 * d11 - d01 * d01, 1.0)
    b1 = (d11 * d20 - d01 * d21) / den
    b2 = (d00 * d21 - d01 * d20) / den
    bary = np.clip(np.stack([1 - b1 - b2, b1, b2], axis=1), 0.0, 1.0)
    n = np.einsum("ik,ikj->ij", bary, corners[where])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return np.asarray(-n)


@dataclass(frozen=True)
class FacetingReport:
    """What the grasp keeps with the smooth surface's normals.

    Attributes
    ----------
    sensitive : bool
        Not force closure with the smooth normals, or epsilon kept below ``keep``.
    closure_mesh, closure_smooth : bool
    epsilon_mesh, epsilon_smooth : float
        Ferrari–Canny epsilon (L1) with the mesh's and with the smooth normals (same points, torques about
        the object's centroid over its largest radius).
    ratio : float
        ``epsilon_smooth / epsilon_mesh`` (0 when the mesh's epsilon is 0).
    normal_change : float
        The largest angle (radians) between a contact's mesh normal and its smooth normal.
    """

    sensitive: bool
    closure_mesh: bool
    closure_smooth: bool
    epsilon_mesh: float
    epsilon_smooth: float
    ratio: float
    normal_change: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"faceting_sensitive": bool(self.sensitive), "closure_smooth": bool(self.closure_smooth),
                "epsilon_mesh": float(self.epsilon_mesh), "epsilon_smooth": float(self.epsilon_smooth),
                "epsilon_ratio": float(self.ratio), "normal_change": float(self.normal_change)}


def faceting(mesh: Any, points: Any, normals: Any, faces: Any, mu: float = 0.0, *, keep: float = 0.25,
             sharp_angle: float = math.radians(20.0), cone: str = "pyramid:8") -> FacetingReport:
    """Whether a grasp's closure rests on the mesh's faceting (see the module docstring).

    Parameters
    ----------
    mesh : Mesh
    points, normals : (k, 3) float
        The grasp's contacts and their (mesh) inward normals.
    faces : (k,) int
        The face of each contact.
    mu : float
        Friction (0: frictionless).
    keep : float
        The share of epsilon in ``(0, 1]`` the smooth normals must keep.
    sharp_angle : float
    cone : str
        The friction cone model when ``mu > 0``.

    Returns
    -------
    FacetingReport
    """
    from ._validate import real_scalar
    from .closure import force_closure
    from .quality import epsilon

    keep = real_scalar(keep, "keep", lo=0.0, hi=1.0, lo_open=True)
    mu = real_scalar(mu, "mu", lo=0.0, hi=1e6)
    P = np.asarray(points, dtype=np.float64)
    Nm = np.asarray(normals, dtype=np.float64)
    Ns = smooth_normals(mesh, P, faces, sharp_angle)
    c0, rho = np.asarray(mesh.centroid, dtype=np.float64), float(mesh.largest_radius)
    kw: dict[str, Any] = {"torque_reference": c0, "torque_scale": rho}
    ckw: dict[str, Any] = {**kw, "cone": cone} if mu > 0 else kw
    cm = bool(force_closure(P, Nm, mu, **ckw).closure)
    cs = bool(force_closure(P, Ns, mu, **ckw).closure)
    em = float(epsilon(P, Nm, mu, **kw).value) if cm else 0.0
    es = float(epsilon(P, Ns, mu, **kw).value) if cs else 0.0
    ratio = es / em if em > 0 else 0.0
    change = float(np.arccos(np.clip(np.einsum("ij,ij->i", Nm, Ns), -1.0, 1.0)).max()) if len(P) else 0.0
    return FacetingReport(bool(cm and (not cs or ratio < keep)), cm, cs, em, es, ratio, change)
