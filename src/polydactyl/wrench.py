r"""Wrench space: the wrench map, primitive wrench matrices, torque reference and scale.

Conventions (docs/theory.md, section 1). A force ``f`` applied at ``p`` has the wrench

.. math::

    w = \left(f,\ \frac{(p - c) \times f}{\rho}\right)

force first, then torque: in 2D ``w = (f_x, f_y, \tau_z)`` with ``\tau_z = p_x f_y - p_y f_x``, in 3D
``w \in R^6``. ``c`` is the *torque reference* and ``\rho`` the *torque scale* (a characteristic length).
Closure and equilibrium verdicts do not depend on ``c`` and ``rho`` (they are an invertible linear change of
wrench coordinates); quality values do, so both are recorded in every result.

Defaults when no object is given: ``c`` is the centroid of the contact points, ``rho`` the largest distance
from ``c`` to a contact point (1 when all contacts coincide). Object-aware callers pass the object's centroid
and largest radius.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._typing import ArrayLike, FloatArray, IntArray
from ._validate import real_array, real_scalar
from .contact import ConeModel, ContactArrays, friction_edges, parse_cone, tangent_basis
from .errors import InvalidInputError

__all__ = [
    "PrimitiveWrenches",
    "cross2",
    "default_torque_frame",
    "hat",
    "primitive_wrenches",
    "rotation",
    "rotations",
    "wrench",
    "wrench_map",
]


def cross2(a: ArrayLike, b: ArrayLike) -> FloatArray:
    """Planar cross product ``a_x b_y - a_y b_x``.

    Parameters
    ----------
    a, b : (..., 2) float

    Returns
    -------
    (...) float
    """
    a_ = real_array(a, "a", last=2, what="an array of 2D vectors (..., 2)")
    b_ = real_array(b, "b", last=2, what="an array of 2D vectors (..., 2)")
    try:
        np.broadcast_shapes(a_.shape, b_.shape)
    except ValueError:
        raise InvalidInputError(f"a and b must broadcast together, got shapes {a_.shape} and "
                                f"{b_.shape}") from None
    return np.asarray(a_[..., 0] * b_[..., 1] - a_[..., 1] * b_[..., 0], dtype=np.float64)


def hat(v: ArrayLike) -> FloatArray:
    """Skew-symmetric matrix of a 3-vector: ``hat(v) @ u == cross(v, u)``.

    Parameters
    ----------
    v : (..., 3) float

    Returns
    -------
    (..., 3, 3) float
    """
    v_ = real_array(v, "v", last=3, what="a 3-vector or an array of them (..., 3)")
    z = np.zeros(v_.shape[:-1])
    x, y, w = v_[..., 0], v_[..., 1], v_[..., 2]
    return np.stack(
        [np.stack([z, -w, y], -1), np.stack([w, z, -x], -1), np.stack([-y, x, z], -1)], -2
    )


def rotation(phi: ArrayLike) -> FloatArray:
    """Rotation matrix of an angle (2D, scalar) or a rotation vector (3D, Rodrigues)."""
    p = np.asarray(phi, dtype=np.float64)
    if p.ndim == 0:
        c, s = np.cos(p), np.sin(p)
        return np.array([[c, -s], [s, c]])
    return rotations(p[None])[0]


def rotations(P: ArrayLike) -> FloatArray:
    """(N, d, d) rotations: angles ``(N,)`` in 2D, rotation vectors ``(N, 3)`` in 3D."""
    P = np.asarray(P, dtype=np.float64)
    if P.ndim == 1:
        c, s = np.cos(P), np.sin(P)
        return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)
    th = np.linalg.norm(P, axis=1)
    Kx = hat(P)
    K2 = Kx @ Kx
    small = th < 1e-6
    ths = np.where(small, 1.0, th)
    a = np.where(small, 1 - th**2 / 6, np.sin(ths) / ths)
    b = np.where(small, 0.5 - th**2 / 24, (1 - np.cos(ths)) / ths**2)
    return np.asarray(np.eye(3) + a[:, None, None] * Kx + b[:, None, None] * K2)


def _torque(p: FloatArray, f: FloatArray) -> FloatArray:
    if p.shape[-1] == 2:
        return cross2(p, f)[..., None]
    return np.cross(p, f)


def default_torque_frame(
    points: FloatArray,
    torque_reference: ArrayLike | None = None,
    torque_scale: ArrayLike | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Resolve the torque reference point and scale for a batch of grasps.

    Parameters
    ----------
    points : (B, k, d) float
        Contact points.
    torque_reference : (d,) or (B, d) float, optional
        Default: the centroid of each grasp's contact points.
    torque_scale : float or (B,) float, optional
        Positive length. Default: the largest distance from the reference to a contact point (1 if 0).

    Returns
    -------
    reference : (B, d) float
    scale : (B,) float

    Raises
    ------
    InvalidInputError
        Wrong shapes, non-finite values, or a non-positive scale.
    """
    b, _, d = points.shape
    if torque_reference is None:
        ref = points.mean(axis=1)
    else:
        ref = real_array(torque_reference, "torque_reference", finite=False)
        if ref.shape == (d,):
            ref = np.broadcast_to(ref, (b, d)).copy()
        elif ref.shape != (b, d):
            raise InvalidInputError(
                f"torque_reference must have shape ({d},) or ({b}, {d}), got {ref.shape}"
            )
        if not np.all(np.isfinite(ref)):
            raise InvalidInputError("torque_reference contains NaN or inf")
    if torque_scale is None:
        rho = np.linalg.norm(points - ref[:, None, :], axis=-1).max(axis=1)
        rho = np.where(rho > 0, rho, 1.0)
    else:
        rho = real_array(torque_scale, "torque_scale", finite=False)
        if rho.ndim == 0:
            rho = np.full(b, float(rho))
        elif rho.shape != (b,):
            raise InvalidInputError(
                f"torque_scale must be a positive number or have shape ({b},), got {rho.shape}"
            )
        if not np.all(np.isfinite(rho)) or np.any(rho <= 0):
            raise InvalidInputError(f"torque_scale must be finite and > 0, got {torque_scale!r}")
    return ref, rho


def wrench(
    points: ArrayLike,
    forces: ArrayLike,
    *,
    torque_reference: ArrayLike | None = None,
    torque_scale: float = 1.0,
) -> FloatArray:
    """Wrenches of forces applied at points: ``(f, (p - c) x f / rho)``.

    Parameters
    ----------
    points : (..., d) float
        Application points, ``d`` = 2 or 3.
    forces : (..., d) float
        Forces (broadcast against ``points``).
    torque_reference : (d,) float, optional
        ``c``; default the origin.
    torque_scale : float
        ``rho > 0``; default 1.

    Returns
    -------
    (..., 3) float in 2D or (..., 6) float in 3D
        Force first, then torque.
    """
    p = real_array(points, "points", what="an array of points (..., d), d = 2 or 3")
    f = real_array(forces, "forces", what="an array of vectors (..., d), d = 2 or 3")
    if p.ndim == 0 or f.ndim == 0 or p.shape[-1] not in (2, 3) or f.shape[-1] != p.shape[-1]:
        raise InvalidInputError(
            f"points and forces must both end in d = 2 or 3, got {p.shape} and {f.shape}"
        )
    rho = real_scalar(torque_scale, "torque_scale", lo=0.0, lo_open=True)
    if torque_reference is not None:
        c = real_array(torque_reference, "torque_reference", ndim=1, last=p.shape[-1])
        p = p - c
    try:
        p, f = np.broadcast_arrays(p, f)
    except ValueError:
        raise InvalidInputError(f"points and forces must broadcast together, got shapes {p.shape} and "
                                f"{f.shape}") from None
    return np.concatenate([f, _torque(p, f) / rho], axis=-1)


def wrench_map(
    points: ArrayLike,
    normals: ArrayLike,
    *,
    torque_reference: ArrayLike | None = None,
    torque_scale: float = 1.0,
) -> FloatArray:
    """Evaluate the frictionless wrench map ``Gamma(p) = (n, (p - c) x n / rho)`` (Mishra 1995).

    Parameters
    ----------
    points, normals : (..., d) float
        Contact points and inward unit normals.
    torque_reference : (d,) float, optional
    torque_scale : float

    Returns
    -------
    (..., 3) or (..., 6) float
    """
    return wrench(points, normals, torque_reference=torque_reference, torque_scale=torque_scale)


@dataclass(frozen=True)
class PrimitiveWrenches:
    """The primitive wrenches of a batch of grasps and where they come from.

    Attributes
    ----------
    wrenches : (B, N, D) float
        Primitive wrenches, ``D`` = 3 (planar) or 6 (spatial).
    contact_index : (N,) int
        The contact each primitive wrench belongs to.
    edge_forces : (B, N, d) float
        The force of each primitive wrench (a cone edge with unit normal component).
    edge_torsion : (B, N) float
        Torsional moment about the normal of each primitive wrench (soft contacts; else 0).
    torque_reference : (B, d) float
    torque_scale : (B,) float
    cone : ConeModel
    """

    wrenches: FloatArray
    contact_index: IntArray
    edge_forces: FloatArray
    edge_torsion: FloatArray
    torque_reference: FloatArray
    torque_scale: FloatArray
    cone: ConeModel


def primitive_wrenches(
    contacts: ContactArrays,
    cone: str | ConeModel = "pyramid:8",
    *,
    torque_reference: ArrayLike | None = None,
    torque_scale: ArrayLike | None = None,
) -> PrimitiveWrenches:
    """Primitive wrench matrix of validated contacts.

    One wrench per contact when frictionless (every contact of the batch has ``mu = 0`` and the model is
    ``frictionless``); otherwise one per cone edge (2 in 2D, ``m`` in 3D), and for soft contacts each edge
    twice, with torsional moment ``+gamma`` and ``-gamma`` about the normal (the prism of the soft-finger
    friction set).

    Parameters
    ----------
    contacts : ContactArrays
        From :func:`polydactyl.contact.as_contact_arrays`.
    cone : str or ConeModel
        Pyramid model in 3D (an exact 3D cone has no finite edge set); ignored in 2D.
    torque_reference, torque_scale
        See :func:`default_torque_frame`.

    Returns
    -------
    PrimitiveWrenches
    """
    model = parse_cone(cone)
    p, n = contacts.points, contacts.normals
    b, k, d = p.shape
    ref, rho = default_torque_frame(p, torque_reference, torque_scale)
    rel = p - ref[:, None, :]
    if contacts.model == "frictionless":
        forces = n[:, :, None, :]
        tors = np.zeros((b, k, 1))
    else:
        if d == 3 and model.kind == "exact":
            raise InvalidInputError(
                "exact 3D friction cones are second-order cones; they have no primitive wrench matrix "
                "(use cone='pyramid:M', or the decisions' exact SOCP path)"
            )
        if d == 3:
            return _pyramid_3d(contacts, model, ref, rho)
        forces = friction_edges(n, contacts.mu, model)
        m = forces.shape[2]
        tors = np.zeros((b, k, m))
        if contacts.model == "soft":
            forces = np.concatenate([forces, forces], axis=2)
            g = contacts.torsion[:, :, None]
            tors = np.concatenate([np.broadcast_to(g, (b, k, m)), -np.broadcast_to(g, (b, k, m))], 2)
    m = forces.shape[2]
    w_f = forces
    w_t = _torque(np.broadcast_to(rel[:, :, None, :], forces.shape), forces)
    if contacts.model == "soft":
        w_t = w_t + tors[..., None] * n[:, :, None, :]
    w = np.concatenate([w_f, w_t / rho[:, None, None, None]], axis=-1)
    idx = np.repeat(np.arange(k), m)
    return PrimitiveWrenches(
        wrenches=w.reshape(b, k * m, w.shape[-1]),
        contact_index=idx,
        edge_forces=forces.reshape(b, k * m, d),
        edge_torsion=tors.reshape(b, k * m),
        torque_reference=ref,
        torque_scale=rho,
        cone=model,
    )


def _pyramid_3d(
    contacts: ContactArrays, model: ConeModel, ref: FloatArray, rho: FloatArray
) -> PrimitiveWrenches:
    """3D pyramid wrenches through the fused numba kernel (same values as the numpy construction)."""
    from ._simplex import pyramid_wrenches_3d

    m = model.edges
    factor = 1.0 if model.side == "inscribed" else 1.0 / float(np.cos(np.pi / m))
    soft = contacts.model == "soft"
    W, F, T = pyramid_wrenches_3d(
        contacts.points, contacts.normals, contacts.mu, contacts.torsion, ref, rho, m, factor, soft
    )
    per = m * (2 if soft else 1)
    return PrimitiveWrenches(
        wrenches=W,
        contact_index=np.repeat(np.arange(contacts.count), per),
        edge_forces=F,
        edge_torsion=T,
        torque_reference=ref,
        torque_scale=rho,
        cone=model,
    )


def contact_wrench_bases(
    contacts: ContactArrays,
    torque_reference: FloatArray,
    torque_scale: FloatArray,
) -> FloatArray:
    """Per-contact linear maps from local force coordinates to wrenches (3D exact cones).

    Local coordinates are ``(f_n, f_t1, f_t2)`` for hard contacts and ``(f_n, f_t1, f_t2, m_n)`` for soft
    contacts, in the frame ``(n, t1, t2)`` of :func:`polydactyl.contact.tangent_basis`.

    Parameters
    ----------
    contacts : ContactArrays
        3D contacts.
    torque_reference : (B, 3) float
    torque_scale : (B,) float

    Returns
    -------
    (B, k, 6, r) float
        ``r`` = 3 (hard) or 4 (soft).
    """
    p, n = contacts.points, contacts.normals
    t1, t2 = tangent_basis(n)
    rel = p - torque_reference[:, None, :]
    cols = [n, t1, t2]
    mats = [
        np.concatenate([c, np.cross(rel, c) / torque_scale[:, None, None]], axis=-1) for c in cols
    ]
    if contacts.model == "soft":
        mats.append(np.concatenate([np.zeros_like(n), n / torque_scale[:, None, None]], axis=-1))
    return np.stack(mats, axis=-1)
