r"""Passive force closure of compliant grasps: the mechanics (THEORY.md section 9; read its warning).

This module is being built up issue by issue; what is here is the mechanics every later decision rests on,
derived from first principles and checked against finite differences in the tests:

* a contact is a body-fixed point ``r_i`` of the object (its world position at the reference configuration
  ``q = 0``) with stiffness ``K_i`` (symmetric positive semi-definite) and preload ``F_i0`` (the force the
  finger exerts on the object at ``q = 0``);
* the object's configuration is ``q = (d, theta)`` in 2D and ``q = (d, phi)`` in 3D, ``phi`` a rotation vector
  applied on the left: ``x_i(q) = R(phi) r_i + d`` (rotation about the reference origin);
* the finger force on the object is ``F_i(q) = F_i0 - K_i (x_i(q) - r_i)`` and the potential
  ``U(q) = sum_i 1/2 u_i^T K_i u_i - F_i0^T u_i`` with ``u_i = x_i(q) - r_i``, so ``F_i = -dU/dx_i``;
* the generalised force ``-grad U = sum_i J_i^T F_i`` is the net contact wrench (force, torque about ``d``);
* the Hessian ``D^2 U = sum_i J_i^T K_i J_i + G``, with the geometric term from the curvature of the
  rotation: in 2D ``G_theta,theta = sum_i F_i . (x_i - d)``; in 3D (left-trivialised rotation coordinates)
  ``G_phi,phi = sum_i (F_i . s_i) I - (F_i s_i^T + s_i F_i^T) / 2`` with ``s_i = x_i - d``.

For fingers that squeeze (``F_i`` pointing against ``s_i``) the geometric term is negative: preload
destabilises, like a column in compression. Two fingers squeezing at radius ``r`` with stiffness ``k`` are
stable only if the preload is below ``k r`` — the seed's printed Hessian misses this term (THEORY section 9).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._typing import ArrayLike, FloatArray
from .errors import InvalidInputError
from .wrench import hat

__all__ = ["CompliantGrasp", "PassiveDecision", "decide", "rotation"]


def rotation(phi: ArrayLike) -> FloatArray:
    """Rotation matrix of an angle (2D, scalar) or a rotation vector (3D, Rodrigues)."""
    p = np.asarray(phi, dtype=np.float64)
    if p.ndim == 0:
        c, s = np.cos(p), np.sin(p)
        return np.array([[c, -s], [s, c]])
    th = float(np.linalg.norm(p))
    Kx = hat(p)
    if th < 1e-8:
        return np.eye(3) + Kx + 0.5 * Kx @ Kx
    return np.eye(3) + np.sin(th) / th * Kx + (1 - np.cos(th)) / th**2 * Kx @ Kx


@dataclass(frozen=True)
class CompliantGrasp:
    """Compliant point fingers on a rigid object: forces, potential, wrench and Hessian.

    Parameters
    ----------
    points : (k, d) float
        Body-fixed contact points (their world positions at ``q = 0``), ``d`` = 2 or 3.
    stiffness : (k, d, d) float
        Symmetric positive semi-definite finger stiffnesses.
    preload : (k, d) float
        Finger forces on the object at ``q = 0``.

    Use :meth:`create` (it validates).
    """

    points: FloatArray
    stiffness: FloatArray
    preload: FloatArray

    @classmethod
    def create(cls, points: ArrayLike, stiffness: ArrayLike, preload: ArrayLike) -> CompliantGrasp:
        """Validate and build.

        Raises
        ------
        InvalidInputError
            Wrong shapes, NaN, or a stiffness that is not symmetric positive semi-definite (naming the
            contact).
        """
        p = np.array(points, dtype=np.float64)
        K = np.array(stiffness, dtype=np.float64)
        F = np.array(preload, dtype=np.float64)
        if p.ndim != 2 or p.shape[1] not in (2, 3) or len(p) < 1:
            raise InvalidInputError(f"points must have shape (k, 2) or (k, 3), got {p.shape}")
        k, d = p.shape
        if K.shape == (d, d):
            K = np.broadcast_to(K, (k, d, d)).copy()
        if K.shape != (k, d, d) or F.shape != (k, d):
            raise InvalidInputError(
                f"stiffness must be ({k}, {d}, {d}) (or one ({d}, {d})) and preload ({k}, {d}); got "
                f"{K.shape} and {F.shape}"
            )
        for name, a in (("points", p), ("stiffness", K), ("preload", F)):
            if not np.all(np.isfinite(a)):
                raise InvalidInputError(f"{name} contain NaN or inf")
        for i in range(k):
            scale = max(float(np.abs(K[i]).max()), 1e-300)
            if np.abs(K[i] - K[i].T).max() > 1e-12 * scale:
                raise InvalidInputError(f"contact {i}: the stiffness matrix is not symmetric")
            if np.linalg.eigvalsh(K[i]).min() < -1e-12 * scale:
                raise InvalidInputError(f"contact {i}: the stiffness matrix is not positive semi-definite")
        return cls(p, K, F)

    @property
    def dimension(self) -> int:
        """2 or 3."""
        return int(self.points.shape[1])

    def _q(self, q: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        qq = np.asarray(q, dtype=np.float64)
        d = self.dimension
        n = 3 if d == 2 else 6
        if qq.shape != (n,) or not np.all(np.isfinite(qq)):
            raise InvalidInputError(f"a configuration is a finite ({n},) vector (translation, rotation)")
        R = rotation(qq[2]) if d == 2 else rotation(qq[3:])
        return qq, qq[:d], R

    def positions(self, q: ArrayLike) -> FloatArray:
        """(k, d) world positions ``x_i = R r_i + d`` of the contacts."""
        _, t, R = self._q(q)
        return np.asarray(self.points @ R.T + t)

    def forces(self, q: ArrayLike) -> FloatArray:
        """(k, d) finger forces on the object, ``F_i0 - K_i (x_i - r_i)``."""
        u = self.positions(q) - self.points
        return np.asarray(self.preload - np.einsum("kij,kj->ki", self.stiffness, u))

    def potential(self, q: ArrayLike) -> float:
        """``U(q) = sum 1/2 u^T K u - F0^T u``."""
        u = self.positions(q) - self.points
        return float(0.5 * np.einsum("ki,kij,kj->", u, self.stiffness, u) - np.sum(self.preload * u))

    def wrench(self, q: ArrayLike) -> FloatArray:
        """Net contact wrench ``(f, torque about d)``: equal to ``-grad U`` in these coordinates."""
        _, t, _ = self._q(q)
        x = self.positions(q)
        F = self.forces(q)
        s = x - t
        f = F.sum(axis=0)
        if self.dimension == 2:
            tau = np.array([np.sum(s[:, 0] * F[:, 1] - s[:, 1] * F[:, 0])])
        else:
            tau = np.cross(s, F).sum(axis=0)
        return np.concatenate([f, tau])

    def jacobians(self, q: ArrayLike) -> FloatArray:
        """(k, d, n) ``dx_i/dq`` (rotation coordinates left-trivialised in 3D)."""
        _, t, _ = self._q(q)
        s = self.positions(q) - t
        k, d = s.shape
        if d == 2:
            J = np.zeros((k, 2, 3))
            J[:, :, :2] = np.eye(2)
            J[:, 0, 2] = -s[:, 1]
            J[:, 1, 2] = s[:, 0]
            return J
        J = np.zeros((k, 3, 6))
        J[:, :, :3] = np.eye(3)
        J[:, :, 3:] = -hat(s)
        return J

    def hessian(self, q: ArrayLike) -> FloatArray:
        """``D^2 U`` in closed form (see the module docstring)."""
        _, t, _ = self._q(q)
        J = self.jacobians(q)
        H = np.einsum("kia,kij,kjb->ab", J, self.stiffness, J)
        F = self.forces(q)
        s = self.positions(q) - t
        if self.dimension == 2:
            H[2, 2] += float(np.sum(F * s))
        else:
            G = np.eye(3) * float(np.sum(F * s)) - 0.5 * (F.T @ s + s.T @ F)
            H[3:, 3:] += G
        return np.asarray(H)

    def local_potential(self, q: ArrayLike, dq: ArrayLike) -> float:
        """``U`` at the configuration reached from ``q`` by ``dq`` in the Hessian's coordinates.

        2D: ``q + dq``. 3D: translation ``d + dd`` and rotation ``R(dphi) R(phi)`` (left-trivialised).
        """
        qq, t, R = self._q(q)
        dd = np.asarray(dq, dtype=np.float64)
        if self.dimension == 2:
            return self.potential(qq + dd)
        R2 = rotation(dd[3:]) @ R
        x = self.points @ R2.T + t + dd[:3]
        u = x - self.points
        return float(0.5 * np.einsum("ki,kij,kj->", u, self.stiffness, u) - np.sum(self.preload * u))


@dataclass(frozen=True)
class PassiveDecision:
    """Proposition 2.1 at the reference configuration ``q = 0``.

    Attributes
    ----------
    equilibrium : bool
        The preloads balance: ``|w(0)|`` at most ``tol`` times the preloads' scale.
    non_marginal : bool
        Every preload is non-zero and strictly inside its friction cone (and, in 3D, the contacts are not
        collinear): the active-closure condition.
    stable : bool
        ``D^2 U(0)`` is positive definite (a non-degenerate local minimum of the potential).
    passive_force_closure : bool
        All three (sufficient, and necessary for generic grasps).
    hessian : (n, n) float
    hessian_eigenvalues : (n,) float
    cone_margins : (k,) float
        ``atan(mu_i)`` minus the angle between preload and inward normal (radians; > 0 inside).
    residual : float
        ``|w(0)|``.
    """

    equilibrium: bool
    non_marginal: bool
    stable: bool
    passive_force_closure: bool
    hessian: FloatArray
    hessian_eigenvalues: FloatArray
    cone_margins: FloatArray
    residual: float


def decide(grasp: CompliantGrasp, normals: ArrayLike, mu: ArrayLike, *, tol: float = 1e-9) -> PassiveDecision:
    """Passive force closure of a compliant grasp at its reference configuration (Proposition 2.1).

    Parameters
    ----------
    grasp : CompliantGrasp
    normals : (k, d) float
        Inward unit normals at the contacts.
    mu : float or (k,) float
        Friction coefficients.
    tol : float
        Relative tolerance of the equilibrium and eigenvalue tests.

    Returns
    -------
    PassiveDecision
    """
    k, d = grasp.points.shape
    n = np.array(normals, dtype=np.float64)
    if n.shape != (k, d) or not np.all(np.isfinite(n)):
        raise InvalidInputError(f"normals must be a finite ({k}, {d}) array")
    ln = np.linalg.norm(n, axis=1)
    if np.any(np.abs(ln - 1) > 1e-6):
        bad = int(np.argmax(np.abs(ln - 1)))
        raise InvalidInputError(f"contact {bad}: the normal is not a unit vector (length {ln[bad]:.6g})")
    m = np.broadcast_to(np.asarray(mu, dtype=np.float64), (k,))
    if np.any(~np.isfinite(m)) or np.any(m < 0):
        raise InvalidInputError("mu must be finite and >= 0 for every contact")
    q0 = np.zeros(3 if d == 2 else 6)
    F = grasp.preload
    w = grasp.wrench(q0)
    scale = max(float(np.abs(F).max()), 1e-300) * max(1.0, float(np.abs(grasp.points).max()))
    residual = float(np.linalg.norm(w))
    fn = np.einsum("ij,ij->i", F, n)
    ft = np.linalg.norm(F - fn[:, None] * n, axis=1)
    ang = np.arctan2(ft, fn)
    margins = np.arctan(m) - ang
    non_marginal = bool(np.all(np.linalg.norm(F, axis=1) > 0) and np.all(margins > 0))
    if d == 3 and k >= 2:
        P = grasp.points - grasp.points.mean(axis=0)
        sv = np.linalg.svd(P, compute_uv=False)
        non_marginal = non_marginal and bool(len(sv) > 1 and sv[1] > 1e-9 * max(sv[0], 1e-300))
    H = grasp.hessian(q0)
    ev = np.asarray(np.linalg.eigvalsh(H), dtype=np.float64)
    stable = bool(ev.min() > tol * max(float(np.abs(ev).max()), 1e-300))
    eq = residual <= tol * scale
    return PassiveDecision(eq, non_marginal, stable, bool(eq and non_marginal and stable), H, ev, margins,
                           residual)
