"""Contacts and friction: contact sets, contact models, friction cones and pyramids.

A contact is a point ``p`` on the object's boundary with the *inward* unit normal ``n`` there (the direction
in which a finger can push). Three contact models (docs/theory.md, section 1):

``frictionless``
    the finger can only push along ``n``: one primitive force ``n``.
``hard``
    Coulomb point contact: ``f = f_n n + f_t``, ``f_n >= 0``, ``|f_t| <= mu f_n``.
``soft``
    (3D only) a hard contact that also transmits a torsional moment about ``n`` with ``|m_n| <= gamma f_n``;
    ``gamma`` (``torsion``) is a length.

Cones are used exactly (a second-order cone; in 2D the cone *is* two edges, no approximation) or as an
``m``-sided pyramid with edges ``n + mu' (cos a_j t1 + sin a_j t2)``, ``a_j = 2 pi j / m``: every edge has
unit normal component. The inscribed pyramid (``mu' = mu``) lies inside the exact cone (conservative); the
circumscribed one (``mu' = mu / cos(pi / m)``) contains it. The two bracket the exact answer.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from ._tol import DEFAULT_TOLERANCES, Tolerances
from ._typing import ArrayLike, FloatArray
from ._validate import real_array
from .errors import InvalidInputError

__all__ = [
    "ConeModel",
    "ContactSet",
    "ContactModel",
    "as_contact_arrays",
    "friction_edges",
    "parse_cone",
    "tangent_basis",
]

MAX_PYRAMID_EDGES = 1024
"""Most edges of a friction pyramid (its error is already below 5e-6 of the cone at 1,024)."""
MAX_COORDINATE = 1e100
"""Largest contact coordinate magnitude accepted (squares must stay finite)."""
MIN_COORDINATE = 1e-100
"""Smallest non-zero largest coordinate magnitude accepted (squares must not underflow)."""
MAX_MU = 1e6
"""Largest friction coefficient accepted: the cone's half-angle is then within 1e-6 rad of 90 degrees."""

ContactModel = Literal["frictionless", "hard", "soft"]
_MODELS = ("frictionless", "hard", "soft")


@dataclass(frozen=True)
class ConeModel:
    """How friction cones are represented.

    Parameters
    ----------
    kind : {"exact", "pyramid"}
        ``exact``: the circular cone (a second-order cone in 3D; exactly two edges in 2D).
        ``pyramid``: an ``edges``-sided polyhedral cone.
    edges : int
        Number of pyramid edges ``m >= 3`` (ignored for ``exact``).
    side : {"inscribed", "circumscribed"}
        Which pyramid: inside the exact cone (conservative) or containing it.
    """

    kind: Literal["exact", "pyramid"] = "exact"
    edges: int = 8
    side: Literal["inscribed", "circumscribed"] = "inscribed"

    def __post_init__(self) -> None:
        if self.kind not in ("exact", "pyramid"):
            raise InvalidInputError(f"cone kind must be 'exact' or 'pyramid', got {self.kind!r}")
        if self.side not in ("inscribed", "circumscribed"):
            raise InvalidInputError(
                f"pyramid side must be 'inscribed' or 'circumscribed', got {self.side!r}"
            )
        if isinstance(self.edges, bool) or not isinstance(self.edges, (int, np.integer)):
            raise InvalidInputError(f"pyramid edge count must be an integer, got {self.edges!r}")
        if self.kind == "pyramid" and self.edges < 3:
            raise InvalidInputError(
                f"a friction pyramid needs at least 3 edges, got {self.edges}; use e.g. 'pyramid:8'"
            )
        if self.kind == "pyramid" and self.edges > MAX_PYRAMID_EDGES:
            # pyramid:100000 made every decision build 100,000 wrenches per contact and run for minutes
            raise InvalidInputError(
                f"a friction pyramid has at most {MAX_PYRAMID_EDGES} edges, got {self.edges}; for the "
                "circular cone itself use cone='exact'"
            )

    def describe(self) -> str:
        """Return the spec string of this cone model (``exact``, ``pyramid:8``, ...)."""
        if self.kind == "exact":
            return "exact"
        if self.side == "inscribed":
            return f"pyramid:{self.edges}"
        return f"pyramid:{self.edges}:circumscribed"


def parse_cone(cone: str | ConeModel) -> ConeModel:
    """Parse a cone specification.

    Parameters
    ----------
    cone : str or ConeModel
        ``"exact"``, ``"pyramid"`` (8 edges), ``"pyramid:M"`` or ``"pyramid:M:circumscribed"``.

    Returns
    -------
    ConeModel

    Raises
    ------
    InvalidInputError
        If the string is not one of the forms above.
    """
    if isinstance(cone, ConeModel):
        return cone
    if not isinstance(cone, str):
        raise InvalidInputError(f"cone must be a string such as 'exact' or 'pyramid:8', got {cone!r}")
    parts = cone.strip().lower().split(":")
    if parts == ["exact"]:
        return ConeModel("exact")
    if parts[0] == "pyramid" and 1 <= len(parts) <= 3:
        edges = 8
        if len(parts) >= 2:
            try:
                edges = int(parts[1])
            except ValueError:
                raise InvalidInputError(
                    f"cone {cone!r}: the edge count {parts[1]!r} is not an integer; "
                    "write e.g. 'pyramid:8'"
                ) from None
        side = parts[2] if len(parts) == 3 else "inscribed"
        if side not in ("inscribed", "circumscribed"):
            raise InvalidInputError(
                f"cone {cone!r}: the side must be 'inscribed' or 'circumscribed'"
            )
        return ConeModel("pyramid", edges, side)  # type: ignore[arg-type]
    raise InvalidInputError(
        f"unknown cone {cone!r}; use 'exact', 'pyramid:M' or 'pyramid:M:circumscribed'"
    )


def tangent_basis(normals: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Orthonormal tangent vectors ``(t1, t2)`` completing each 3D normal to a right-handed frame.

    ``t1`` is ``n x e`` normalised, where ``e`` is the world axis least aligned with ``n``, so the frame is a
    deterministic function of ``n`` alone; ``t2 = n x t1``.

    Parameters
    ----------
    normals : (..., 3) float
        Unit normals.

    Returns
    -------
    t1, t2 : (..., 3) float
    """
    n = real_array(normals, "normals", last=3, what="3D normals (..., 3)")
    if n.size == 0:
        return n.copy(), n.copy()
    if np.any(np.max(np.abs(n), axis=-1) == 0):
        raise InvalidInputError("normals: a zero vector has no tangent plane; pass non-zero normals")
    axis = np.argmin(np.abs(n), axis=-1)
    e = np.zeros_like(n)
    np.put_along_axis(e, axis[..., None], 1.0, axis=-1)
    t1 = np.cross(n, e)
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    t2 = np.cross(n, t1)
    return t1, t2


def friction_edges(
    normals: ArrayLike,
    mu: ArrayLike,
    cone: str | ConeModel = "pyramid:8",
) -> FloatArray:
    """Edge forces of the friction cones, each with unit normal component.

    Parameters
    ----------
    normals : (..., k, d) float
        Inward unit normals, ``d`` = 2 or 3.
    mu : (..., k) float or float
        Friction coefficients (broadcast against the contacts).
    cone : str or ConeModel
        In 2D the cone always has exactly the two edges ``n +- mu t`` (``t`` the normal turned by +90 degrees)
        and the pyramid settings are ignored (``circumscribed`` is identical to it). In 3D ``exact`` is not
        a finite set of edges and raises; use a pyramid.

    Returns
    -------
    (..., k, m, d) float
        ``m = 2`` in 2D, ``m = cone.edges`` in 3D. Edges of frictionless contacts (``mu = 0``) coincide with
        ``n``.

    Raises
    ------
    InvalidInputError
        For an exact cone in 3D.
    """
    n = real_array(normals, "normals", last=(2, 3), what="normals (..., k, d), d = 2 or 3")
    d = n.shape[-1]
    mu_in = real_array(mu, "mu")
    if np.any(mu_in < 0):
        raise InvalidInputError(f"friction coefficient mu must be >= 0, got {mu_in.min():.6g}")
    try:
        mu_arr = np.broadcast_to(mu_in, n.shape[:-1])
    except ValueError:
        raise InvalidInputError(f"mu must be a number or broadcast to the contacts {n.shape[:-1]}, got shape "
                                f"{mu_in.shape}") from None
    model = parse_cone(cone)
    if d == 2:
        t = np.stack([-n[..., 1], n[..., 0]], axis=-1)
        signs = np.array([1.0, -1.0])
        return n[..., None, :] + (mu_arr[..., None, None] * signs[:, None]) * t[..., None, :]
    if model.kind == "exact":
        raise InvalidInputError(
            "an exact 3D friction cone has no finite set of edges; use cone='pyramid:M' here"
        )
    m = model.edges
    scale = 1.0 if model.side == "inscribed" else 1.0 / np.cos(np.pi / m)
    t1, t2 = tangent_basis(n)
    a = 2.0 * np.pi * np.arange(m) / m
    dirs = np.cos(a)[:, None] * t1[..., None, :] + np.sin(a)[:, None] * t2[..., None, :]
    return n[..., None, :] + (scale * mu_arr)[..., None, None] * dirs


@dataclass(frozen=True)
class ContactArrays:
    """Validated contact arrays, always with a leading batch axis (internal)."""

    points: FloatArray  # (B, k, d)
    normals: FloatArray  # (B, k, d)
    mu: FloatArray  # (B, k)
    torsion: FloatArray  # (B, k)
    model: ContactModel
    batched: bool

    @property
    def dimension(self) -> int:
        """Spatial dimension d."""
        return int(self.points.shape[-1])

    @property
    def count(self) -> int:
        """Contacts per grasp k."""
        return int(self.points.shape[-2])


def _finite(name: str, a: FloatArray) -> None:
    if not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0]
        raise InvalidInputError(
            f"{name} contains NaN or inf (first at index {tuple(int(i) for i in bad)}); "
            "remove or fix those contacts"
        )


def as_contact_arrays(
    points: ArrayLike,
    normals: ArrayLike,
    mu: ArrayLike = 0.0,
    *,
    model: ContactModel | None = None,
    torsion: ArrayLike = 0.0,
    normalize: bool = False,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
) -> ContactArrays:
    """Validate contact input once, at the boundary, and convert it to float64 arrays.

    Parameters
    ----------
    points : (k, d) or (B, k, d) float
        Contact points, ``d`` = 2 or 3.
    normals : same shape as ``points``
        Inward unit normals.
    mu : float, (k,) or (B, k) float
        Coulomb friction coefficients, ``>= 0``.
    model : {"frictionless", "hard", "soft"}, optional
        Default: ``frictionless`` when every ``mu`` is 0, else ``hard``.
    torsion : float, (k,) or (B, k) float
        Torsional friction length ``gamma >= 0`` of soft contacts (3D only).
    normalize : bool
        Rescale non-unit normals to unit length instead of raising.
    tolerances : Tolerances

    Returns
    -------
    ContactArrays

    Raises
    ------
    InvalidInputError
        NaN or inf, wrong shapes, mismatched counts, a 2D/3D mix, zero or non-unit normals (unless
        ``normalize``), negative ``mu`` or ``torsion``, duplicate contacts, or an inconsistent model.
    """
    form = "an array of shape (k, d) or (B, k, d), d = 2 or 3"
    p = real_array(points, "points", finite=False, what=form).copy()
    n = real_array(normals, "normals", finite=False, what=form).copy()
    if p.ndim not in (2, 3) or p.shape[-1] not in (2, 3):
        raise InvalidInputError(
            f"points must have shape (k, d) or (B, k, d) with d = 2 or 3, got shape {p.shape}"
        )
    if n.shape != p.shape:
        raise InvalidInputError(
            f"normals must have the same shape as points {p.shape}, got {n.shape}"
            + (" (a 2D/3D mix?)" if n.ndim == p.ndim and n.shape[-1] != p.shape[-1] else "")
        )
    batched = p.ndim == 3
    if not batched:
        p = p[None]
        n = n[None]
    b, k, d = p.shape
    if b == 0:
        return ContactArrays(p, n, np.zeros((0, k)), np.zeros((0, k)), model or "hard", batched)
    if k == 0:
        raise InvalidInputError("a grasp needs at least one contact; got an empty contact list")
    _finite("points", p)
    _finite("normals", n)
    amax = float(np.max(np.abs(p)))
    if amax > MAX_COORDINATE or 0 < amax < MIN_COORDINATE:
        # squared distances over- or underflow beyond these: torque scales became inf or 0 and closure
        # grasps were decided "not closure"
        raise InvalidInputError(
            f"contact coordinates reach {amax:.3g}, outside the supported magnitudes [{MIN_COORDINATE:g}, "
            f"{MAX_COORDINATE:g}]: express the points in other units (every decision is scale-invariant)")
    # normal lengths without overflow: scale each row by its largest component first
    big = np.max(np.abs(n), axis=-1)
    unit = n / np.where(big > 0, big, 1.0)[..., None]
    lengths = big * np.linalg.norm(unit, axis=-1)
    if np.any(lengths <= 1e-12):
        bad = np.argwhere(lengths <= 1e-12)[0]
        raise InvalidInputError(
            f"normal at index {tuple(int(i) for i in bad)} is zero; every contact needs a direction"
        )
    off = np.abs(lengths - 1.0) > tolerances.unit_normal
    if np.any(off):
        if not normalize:
            bad = np.argwhere(off)[0]
            raise InvalidInputError(
                f"normal at index {tuple(int(i) for i in bad)} has length "
                f"{lengths[tuple(bad)]:.6g}, not 1; pass unit normals or normalize=True"
            )
        n = unit / np.linalg.norm(unit, axis=-1)[..., None]

    mu_a = _per_contact("mu", mu, b, k, batched)
    tor_a = _per_contact("torsion", torsion, b, k, batched)
    if np.any(mu_a < 0):
        raise InvalidInputError(f"friction coefficient mu must be >= 0, got {mu_a.min():.6g}")
    if np.any(mu_a > MAX_MU):
        raise InvalidInputError(f"friction coefficient mu must be <= {MAX_MU:g} (a cone within 1e-6 rad of a "
                                f"half-space), got {mu_a.max():.6g}")
    if np.any(tor_a < 0):
        raise InvalidInputError(f"torsion coefficient must be >= 0, got {tor_a.min():.6g}")

    if model is None:
        model = "frictionless" if not np.any(mu_a > 0) else "hard"
    if model not in _MODELS:
        raise InvalidInputError(f"contact model must be one of {_MODELS}, got {model!r}")
    if model == "frictionless" and np.any(mu_a > 0):
        raise InvalidInputError(
            "model='frictionless' but mu > 0 was given; pass mu=0 or model='hard'"
        )
    if model == "soft" and d != 3:
        raise InvalidInputError("soft-finger contacts exist only in 3D; use model='hard' in 2D")
    if model != "soft" and np.any(tor_a > 0):
        raise InvalidInputError("torsion > 0 is only meaningful with model='soft'")

    if k > 1:
        _check_duplicates(p, n, tolerances)
    return ContactArrays(p, n, mu_a, tor_a, model, batched)


def _per_contact(name: str, value: ArrayLike, b: int, k: int, batched: bool) -> FloatArray:
    a = real_array(value, name, finite=False, what="a number or an array of numbers, one per contact")
    _finite(name, a)
    if a.ndim == 0:
        return np.full((b, k), float(a))
    if a.ndim == 1 and a.shape[0] == k:
        return np.broadcast_to(a, (b, k)).copy()
    if batched and a.shape == (b, k):
        return a.copy()
    raise InvalidInputError(
        f"{name} must be a scalar or have one value per contact, shape ({k},)"
        + (f" or ({b}, {k})" if batched else "")
        + f"; got shape {a.shape}"
    )


def _check_duplicates(p: FloatArray, n: FloatArray, tol: Tolerances) -> None:
    if p.shape[1] > 64:  # linear in the contacts (a k x k table of 50,000 contacts is 37 GiB)
        _check_duplicates_tree(p, n, tol)
        return
    from ._pairs import first_duplicate  # numba: loaded on the first decision, not at import

    g, i, j = first_duplicate(np.ascontiguousarray(p), np.ascontiguousarray(n), tol.duplicate)
    if g >= 0:
        where = f"grasp {g}: " if p.shape[0] > 1 else ""
        raise InvalidInputError(
            f"{where}contacts {i} and {j} are duplicates (same point and normal); remove one"
        )


def _check_duplicates_tree(p: FloatArray, n: FloatArray, tol: Tolerances) -> None:
    """Many contacts: a k-d tree over (point / scale, normal), scale the bounding-box diagonal."""
    from scipy.spatial import cKDTree

    for g in range(p.shape[0]):
        scale = max(float(np.linalg.norm(p[g].max(axis=0) - p[g].min(axis=0))), 1e-300)
        pairs = cKDTree(p[g] / scale).query_pairs(tol.duplicate, output_type="ndarray")
        if len(pairs):
            dn = np.linalg.norm(n[g, pairs[:, 0]] - n[g, pairs[:, 1]], axis=-1)
            hit = np.flatnonzero(dn <= tol.duplicate)
            if len(hit):
                i, j = sorted(int(x) for x in pairs[hit[0]])
                where = f"grasp {g}: " if p.shape[0] > 1 else ""
                raise InvalidInputError(
                    f"{where}contacts {i} and {j} are duplicates (same point and normal); remove one")


@dataclass(frozen=True)
class ContactSet:
    """A validated set of contacts of one grasp.

    Parameters
    ----------
    points : (k, d) float
        Contact points.
    normals : (k, d) float
        Inward unit normals.
    mu : (k,) float
        Friction coefficients.
    model : {"frictionless", "hard", "soft"}
    torsion : (k,) float
        Torsional friction lengths (soft contacts).
    """

    points: FloatArray
    normals: FloatArray
    mu: FloatArray
    model: ContactModel
    torsion: FloatArray

    @classmethod
    def create(
        cls,
        points: ArrayLike,
        normals: ArrayLike,
        mu: ArrayLike = 0.0,
        *,
        model: ContactModel | None = None,
        torsion: ArrayLike = 0.0,
        normalize: bool = False,
        tolerances: Tolerances = DEFAULT_TOLERANCES,
    ) -> ContactSet:
        """Validate and build a contact set (see :func:`as_contact_arrays` for the checks)."""
        arr = as_contact_arrays(
            points, normals, mu, model=model, torsion=torsion, normalize=normalize,
            tolerances=tolerances,
        )
        if arr.batched:
            raise InvalidInputError(
                "ContactSet holds one grasp; got a batch of shape "
                f"{arr.points.shape}; build one ContactSet per grasp"
            )
        return cls(arr.points[0], arr.normals[0], arr.mu[0], arr.model, arr.torsion[0])

    @property
    def dimension(self) -> int:
        """Spatial dimension (2 or 3)."""
        return int(self.points.shape[1])

    def __len__(self) -> int:
        return int(self.points.shape[0])
