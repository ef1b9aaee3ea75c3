r"""Passive force closure of compliant grasps (docs/theory.md, section 9; read its warning).

The model, derived from first principles (docs/passive.md shows where it differs from Shapiro, Rimon
and Burdick 2001):

* a contact is a body-fixed point ``r_i`` of the object (its world position at the reference configuration
  ``q = 0``) with an inward unit normal ``n_i``, a friction coefficient ``mu_i`` and a force law of one of
  three kinds (Definition 2 of Shapiro et al. 2001):

  - ``compliant``: ``F_i(q) = F_i0 - K_i (x_i(q) - r_i)``, ``K_i`` symmetric positive semi-definite;
  - ``fixed`` (fixed-force): ``F_i(q) = F_i0``, constant in the world (a force-controlled finger);
  - ``rigid`` (frictionless, quasi-rigid): a stationary rigid surface normal to ``n_i`` pressed by the
    object with the Hertz law ``f = c (delta_0 + delta)^(3/2)`` along ``n_i``, ``delta = -n_i . u_i`` the
    extra penetration and ``delta_0 = (f_0 / c)^(2/3)`` the preload's;

* the object's configuration is ``q = (d, theta)`` in 2D and ``q = (d, phi)`` in 3D, ``phi`` a rotation vector
  applied on the left: ``x_i(q) = R(phi) r_i + d`` (rotation about the reference origin);
* every force law has a potential ``U_i(x_i)`` with ``F_i = -dU_i/dx_i``; ``U = sum U_i``; the generalised
  force ``-grad U = sum J_i^T F_i`` is the net contact wrench (force, torque about ``d``);
* the Hessian ``D^2 U = sum J_i^T K_i(x) J_i + G`` with ``K_i(x) = -dF_i/dx_i`` and the geometric term of the
  rotation: in 2D ``G_theta,theta = sum_i F_i . (x_i - d)``; in 3D (left-trivialised rotation coordinates)
  ``G_phi,phi = sum_i (F_i . s_i) I - (F_i s_i^T + s_i F_i^T) / 2`` with ``s_i = x_i - d``;
* the friction cone turns with the object: ``F_i(q)`` is feasible when ``F_i . N_i > 0`` and
  ``|F_i - (F_i . N_i) N_i| <= mu_i F_i . N_i``, ``N_i = R n_i``; a rigid contact is feasible while it touches
  (``delta_0 + delta > 0``).

For fingers that squeeze (``F_i`` pointing against ``s_i``) the geometric term is negative: preload
destabilises, like a column in compression. Two fingers squeezing at radius ``r`` with stiffness ``k`` are
stable only if the preload is below ``k r`` — Shapiro et al.'s printed Hessian misses this term.

The sets (:func:`passive_sets`): FQ (feasible), P (``D^2 U`` positive definite), the connected component of
``FQ ∩ P`` that contains ``q = 0``, sampled on a grid with its boundary cells refined, and its image
``W_passive = w(FQ ∩ P)`` under the contact wrench (Shapiro et al.'s definition; an external wrench
``w_ext`` is balanced where ``w(q) + w_ext = 0``, i.e. ``-w_ext`` in ``W_passive``). :func:`simulate`
integrates the damped dynamics ``M q'' + B q' = w(q) + w_ext`` as an independent check of the sets.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._typing import ArrayLike, FloatArray
from ._validate import integer, make_rng, real_array, real_scalar
from .errors import InvalidInputError
from .wrench import hat, rotation, rotations

__all__ = [
    "KINDS",
    "DynamicCheck",
    "PassiveSpec",
    "PassiveDecision",
    "PassiveGrasp",
    "PassiveSets",
    "Simulation",
    "decide",
    "dynamic_check",
    "mass_properties",
    "parse_spec",
    "passive_sets",
    "read_spec",
    "require_equilibrium",
    "rotation",
    "simulate",
]

KINDS = ("compliant", "fixed", "rigid")


@dataclass(frozen=True)
class _State:
    """Batch evaluation at configurations ``Q`` (N, n)."""

    R: FloatArray  # (N, d, d)
    s: FloatArray  # (N, k, d) x - d
    u: FloatArray  # (N, k, d) x - r
    F: FloatArray  # (N, k, d) forces on the object
    K: FloatArray  # (N, k, d, d) -dF/dx
    U: FloatArray  # (N,)
    margin: FloatArray  # (N, k) > 0 feasible (dimensionless)


@dataclass(frozen=True)
class PassiveGrasp:
    """Point contacts of three kinds on a rigid object: forces, potential, wrench, Hessian, friction cones.

    Use :meth:`create` (it validates). All arrays are per contact; ``stiffness`` is zero for fixed-force
    contacts and ``hertz`` is the Hertz constant ``c`` of rigid contacts (zero for the others).
    """

    points: FloatArray
    normals: FloatArray
    mu: FloatArray
    kinds: tuple[str, ...]
    stiffness: FloatArray
    preload: FloatArray
    hertz: FloatArray

    @classmethod
    def create(
        cls,
        points: ArrayLike,
        normals: ArrayLike,
        mu: ArrayLike,
        preload: ArrayLike,
        *,
        kinds: str | Sequence[str] = "compliant",
        stiffness: ArrayLike | None = None,
        hertz: ArrayLike | None = None,
    ) -> PassiveGrasp:
        """Validate and build.

        Parameters
        ----------
        points, normals : (k, d) float
            Contact points and inward unit normals at ``q = 0``, ``d`` = 2 or 3.
        mu : float or (k,) float
            Friction coefficients (0 for rigid contacts, which are frictionless).
        preload : (k, d) float
            Finger forces on the object at ``q = 0``.
        kinds : str or sequence of str
            ``"compliant"``, ``"fixed"`` or ``"rigid"`` per contact (one string for all).
        stiffness : (k, d, d) or (d, d) float
            Compliant contacts' symmetric positive semi-definite stiffness (ignored entries of other kinds
            must be zero or absent).
        hertz : float or (k,) float
            Rigid contacts' Hertz constant ``c > 0`` (force per length^1.5).

        Raises
        ------
        InvalidInputError
            Wrong shapes, NaN, a non-unit normal, a stiffness that is not symmetric positive semi-definite, a
            rigid contact with friction, a preload off its normal or not pushing, or no Hertz constant —
            each naming the contact.
        """
        p = np.array(points, dtype=np.float64)
        if p.ndim != 2 or p.shape[1] not in (2, 3) or len(p) < 1:
            raise InvalidInputError(f"points must have shape (k, 2) or (k, 3), got {p.shape}")
        k, d = p.shape
        n = np.array(normals, dtype=np.float64)
        F = np.array(preload, dtype=np.float64)
        if n.shape != (k, d) or F.shape != (k, d):
            raise InvalidInputError(f"normals and preload must be ({k}, {d}); got {n.shape} and {F.shape}")
        kd = (kinds,) * k if isinstance(kinds, str) else tuple(kinds)
        if len(kd) != k:
            raise InvalidInputError(f"kinds: one per contact ({k}), got {len(kd)}")
        for i, t in enumerate(kd):
            if t not in KINDS:
                raise InvalidInputError(f"contact {i}: unknown type {t!r}; use one of {', '.join(KINDS)}")
        try:
            m = np.array(np.broadcast_to(np.asarray(mu, dtype=np.float64), (k,)))
        except ValueError:
            raise InvalidInputError(f"mu must be one number or one per contact ({k})") from None
        K = np.zeros((k, d, d))
        if stiffness is not None:
            Ks = np.array(stiffness, dtype=np.float64)
            if Ks.shape == (d, d):
                Ks = np.broadcast_to(Ks, (k, d, d)).copy()
            if Ks.shape != (k, d, d):
                raise InvalidInputError(f"stiffness must be ({k}, {d}, {d}) or ({d}, {d}); got {Ks.shape}")
            K = Ks
        c = np.zeros(k)
        if hertz is not None:
            try:
                c = np.array(np.broadcast_to(np.asarray(hertz, dtype=np.float64), (k,)))
            except ValueError:
                raise InvalidInputError(f"hertz must be one number or one per contact ({k})") from None
        for name, a in (("points", p), ("normals", n), ("preload", F), ("mu", m), ("stiffness", K),
                        ("hertz", c)):
            if not np.all(np.isfinite(a)):
                raise InvalidInputError(f"{name} contain NaN or inf")
        for i in range(k):
            ln = float(np.linalg.norm(n[i]))
            if abs(ln - 1) > 1e-6:
                raise InvalidInputError(f"contact {i}: the normal is not a unit vector (length {ln:.6g})")
            if m[i] < 0:
                raise InvalidInputError(f"contact {i}: mu must be >= 0, got {m[i]}")
            if kd[i] == "compliant":
                scale = max(float(np.abs(K[i]).max()), 1e-300)
                if np.abs(K[i] - K[i].T).max() > 1e-12 * scale:
                    raise InvalidInputError(f"contact {i}: the stiffness matrix is not symmetric")
                if np.linalg.eigvalsh(K[i]).min() < -1e-12 * scale:
                    raise InvalidInputError(
                        f"contact {i}: the stiffness matrix is not positive semi-definite"
                    )
            elif np.any(K[i] != 0):
                raise InvalidInputError(
                    f"contact {i}: a {kd[i]} contact has no stiffness matrix (leave it out)"
                )
            if kd[i] == "rigid":
                if m[i] != 0:
                    raise InvalidInputError(f"contact {i}: rigid contacts are frictionless; give mu 0")
                fn = float(F[i] @ n[i])
                if fn <= 0 or np.linalg.norm(F[i] - fn * n[i]) > 1e-9 * max(abs(fn), 1e-300):
                    raise InvalidInputError(
                        f"contact {i}: a frictionless rigid contact pushes along its normal; give a preload "
                        f"f * normal with f > 0"
                    )
                if c[i] <= 0:
                    raise InvalidInputError(f"contact {i}: a rigid contact needs a Hertz constant hertz > 0")
            elif c[i] != 0:
                raise InvalidInputError(f"contact {i}: only rigid contacts take a Hertz constant")
        n = n / np.linalg.norm(n, axis=1, keepdims=True)
        return cls(p, n, m, kd, K, F, c)

    @property
    def dimension(self) -> int:
        """2 or 3."""
        return int(self.points.shape[1])

    @property
    def n_coords(self) -> int:
        """3 in 2D, 6 in 3D."""
        return 3 if self.dimension == 2 else 6

    @property
    def scale(self) -> float:
        """The grasp's length: the largest distance of a contact from the reference origin (torque scale)."""
        return max(float(np.linalg.norm(self.points, axis=1).max()), 1e-300)

    def _batch(self, q: ArrayLike) -> tuple[FloatArray, bool]:
        Q = np.asarray(q, dtype=np.float64)
        n = self.n_coords
        single = Q.ndim == 1
        Q = Q.reshape(1, -1) if single else Q
        if Q.ndim != 2 or Q.shape[1] != n or not np.all(np.isfinite(Q)):
            raise InvalidInputError(f"a configuration is a finite ({n},) vector (translation, rotation)")
        return Q, single

    def _state(self, Q: FloatArray, R: FloatArray | None = None) -> _State:
        d = self.dimension
        if R is None:
            R = rotations(Q[:, 2] if d == 2 else Q[:, 3:])
        s = np.einsum("nij,kj->nki", R, self.points)
        u = s + Q[:, None, :d] - self.points
        N = len(Q)
        F = self.preload - np.einsum("kij,nkj->nki", self.stiffness, u)
        U = 0.5 * np.einsum("nki,kij,nkj->n", u, self.stiffness, u) - np.einsum("nki,ki->n", u, self.preload)
        K = np.broadcast_to(self.stiffness, (N, *self.stiffness.shape))
        Nrm = np.einsum("nij,kj->nki", R, self.normals)
        fn = np.einsum("nki,nki->nk", F, Nrm)
        ft = np.linalg.norm(F - fn[..., None] * Nrm, axis=2)
        sc = np.maximum(np.linalg.norm(self.preload, axis=1), 1e-300)
        margin = np.where(fn > 0, self.mu * fn - ft, np.minimum(fn, -ft)) / sc
        rigid = [i for i, t in enumerate(self.kinds) if t == "rigid"]
        if rigid:
            K = K.copy()
            for i in rigid:
                c = self.hertz[i]
                n0 = self.normals[i]
                f0 = float(self.preload[i] @ n0)
                d0 = (f0 / c) ** (2 / 3)
                g = d0 - u[:, i] @ n0
                gp = np.maximum(g, 0.0)
                F[:, i] = (c * gp**1.5)[:, None] * n0
                K[:, i] = (1.5 * c * np.sqrt(gp))[:, None, None] * np.outer(n0, n0)
                U += 0.4 * c * (gp**2.5 - d0**2.5) + u[:, i] @ self.preload[i]  # undo the linear term above
                margin[:, i] = g / d0
        return _State(R, s, u, F, K, U, margin)

    # --- public evaluation (one configuration ``(n,)`` or a batch ``(N, n)``) -----------------------------

    def positions(self, q: ArrayLike) -> FloatArray:
        """World positions ``x_i = R r_i + d``: (k, d), or (N, k, d) for a batch."""
        Q, one = self._batch(q)
        st = self._state(Q)
        x = st.s + Q[:, None, : self.dimension]
        return np.asarray(x[0] if one else x)

    def forces(self, q: ArrayLike) -> FloatArray:
        """Finger forces on the object: (k, d), or (N, k, d)."""
        Q, one = self._batch(q)
        F = self._state(Q).F
        return np.asarray(F[0] if one else F)

    def potential(self, q: ArrayLike) -> Any:
        """``U(q)``: a float, or (N,) for a batch (zero at ``q = 0``)."""
        Q, one = self._batch(q)
        U = self._state(Q).U
        return float(U[0]) if one else np.asarray(U)

    def cone_margins(self, q: ArrayLike) -> FloatArray:
        """Per contact, > 0 where its force is feasible; (k,) or (N, k).

        ``(mu f_n - |f_t|) / |F_i0|`` (a pushing force inside the cone turned with the object),
        ``(delta_0 + delta) / delta_0`` for rigid contacts.
        """
        Q, one = self._batch(q)
        m = self._state(Q).margin
        return np.asarray(m[0] if one else m)

    def _wrench(self, Q: FloatArray, st: _State) -> FloatArray:
        f = st.F.sum(axis=1)
        if self.dimension == 2:
            tau = np.sum(st.s[..., 0] * st.F[..., 1] - st.s[..., 1] * st.F[..., 0], axis=1)[:, None]
        else:
            tau = np.cross(st.s, st.F).sum(axis=1)
        return np.asarray(np.concatenate([f, tau], axis=1))

    def wrench(self, q: ArrayLike) -> FloatArray:
        """Net contact wrench ``(f, torque about d)``, equal to ``-grad U``: (n,) or (N, n)."""
        Q, one = self._batch(q)
        w = self._wrench(Q, self._state(Q))
        return np.asarray(w[0] if one else w)

    def _jacobians(self, s: FloatArray) -> FloatArray:
        N, k, d = s.shape
        if d == 2:
            J = np.zeros((N, k, 2, 3))
            J[..., :2] = np.eye(2)
            J[..., 0, 2] = -s[..., 1]
            J[..., 1, 2] = s[..., 0]
            return J
        J = np.zeros((N, k, 3, 6))
        J[..., :3] = np.eye(3)
        J[..., 3:] = -hat(s.reshape(-1, 3)).reshape(N, k, 3, 3)
        return J

    def jacobians(self, q: ArrayLike) -> FloatArray:
        """``dx_i/dq`` (rotation coordinates left-trivialised in 3D): (k, d, n) or (N, k, d, n)."""
        Q, one = self._batch(q)
        J = self._jacobians(self._state(Q).s)
        return np.asarray(J[0] if one else J)

    def _hessian(self, st: _State) -> FloatArray:
        J = self._jacobians(st.s)
        H = np.einsum("nkia,nkij,nkjb->nab", J, st.K, J)
        FS = np.einsum("nki,nki->n", st.F, st.s)
        if self.dimension == 2:
            H[:, 2, 2] += FS
        else:
            M = np.einsum("nki,nkj->nij", st.F, st.s)
            H[:, 3:, 3:] += FS[:, None, None] * np.eye(3) - 0.5 * (M + M.transpose(0, 2, 1))
        return np.asarray(H)

    def hessian(self, q: ArrayLike) -> FloatArray:
        """``D^2 U`` in closed form (see the module docstring): (n, n) or (N, n, n)."""
        Q, one = self._batch(q)
        H = self._hessian(self._state(Q))
        return np.asarray(H[0] if one else H)

    def local_potential(self, q: ArrayLike, dq: ArrayLike) -> float:
        """``U`` at the configuration reached from ``q`` by ``dq`` in the Hessian's coordinates.

        2D: ``q + dq``. 3D: translation ``d + dd`` and rotation ``R(dphi) R(phi)`` (left-trivialised).
        """
        Q, _ = self._batch(q)
        dd = np.asarray(dq, dtype=np.float64)
        if self.dimension == 2:
            return float(self._state(Q + dd[None]).U[0])
        R = rotation(dd[3:]) @ rotation(Q[0, 3:])
        Q2 = Q.copy()
        Q2[0, :3] += dd[:3]
        return float(self._state(Q2, R[None]).U[0])

    def classify(self, q: ArrayLike) -> Any:
        """Membership of FQ and P: ``(feasible, stable)`` booleans (or (N,) arrays)."""
        Q, one = self._batch(q)
        st = self._state(Q)
        fe, sb = self._classify(st)
        return (bool(fe[0]), bool(sb[0])) if one else (fe, sb)

    def _classify(self, st: _State) -> tuple[Any, Any]:
        feasible = np.all(st.margin > 0, axis=1)
        H = self._hessian(st)
        ev = np.linalg.eigvalsh(H)
        top = np.maximum(np.abs(ev).max(axis=1), 1e-300)
        return feasible, ev[:, 0] > 1e-9 * top


@dataclass(frozen=True)
class PassiveDecision:
    """Proposition 2.1 at the reference configuration ``q = 0``.

    Attributes
    ----------
    equilibrium : bool
        The preloads balance: ``|w(0)|`` at most ``tol`` times the preloads' scale (torque over the grasp's
        length).
    non_marginal : bool
        Every frictional preload is non-zero and strictly inside its friction cone, every rigid contact pushes
        (and, in 3D, the contacts are not collinear): the active-closure condition.
    stable : bool
        ``D^2 U(0)`` is positive definite (a non-degenerate local minimum of the potential).
    passive_force_closure : bool
        All three (sufficient, and necessary for generic grasps).
    hessian : (n, n) float
    hessian_eigenvalues : (n,) float
    cone_margins : (k,) float
        ``atan(mu_i)`` minus the angle between preload and inward normal (radians; > 0 inside); 0 for rigid
        (frictionless) contacts.
    residual : float
        ``|w(0)|`` with the torque divided by the grasp's length.
    preload_limit : float
        The largest factor ``p`` such that scaling every preload by ``p`` keeps ``q = 0`` stable (``inf`` if
        none; ``nan`` with rigid contacts, whose stiffness depends on their preload). Stable iff > 1.
    stiffness_limit : float
        The smallest factor ``s`` such that scaling every stiffness by ``s`` makes ``q = 0`` stable (``nan``
        with rigid contacts or a singular stiffness part). Stable iff < 1.
    """

    equilibrium: bool
    non_marginal: bool
    stable: bool
    passive_force_closure: bool
    hessian: FloatArray
    hessian_eigenvalues: FloatArray
    cone_margins: FloatArray
    residual: float
    preload_limit: float
    stiffness_limit: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "equilibrium": self.equilibrium,
            "non_marginal": self.non_marginal,
            "stable": self.stable,
            "passive_force_closure": self.passive_force_closure,
            "hessian": self.hessian.tolist(),
            "hessian_eigenvalues": self.hessian_eigenvalues.tolist(),
            "cone_margins": self.cone_margins.tolist(),
            "residual": self.residual,
            "preload_limit": self.preload_limit,
            "stiffness_limit": self.stiffness_limit,
        }


MAX_CELLS = 5e7
"""Most grid cells ``resolution^n`` one passive_sets call may ask for."""

def _limits(grasp: PassiveGrasp, H: FloatArray) -> tuple[float, float]:
    """Preload and stiffness scale limits of the stability of ``q = 0`` (generalised eigenvalues)."""
    if "rigid" in grasp.kinds:
        return math.nan, math.nan
    n = grasp.n_coords
    st = grasp._state(np.zeros((1, n)))
    J = grasp._jacobians(st.s)
    A = np.einsum("nkia,nkij,nkjb->ab", J, st.K, J)
    G = H - A
    ea, Va = np.linalg.eigh(A)
    if ea.min() <= 1e-12 * max(float(np.abs(ea).max()), 1e-300):
        lam_g = np.linalg.eigvalsh(G)
        return (math.inf if lam_g.min() >= 0 else 0.0), math.nan
    W = Va / np.sqrt(ea)
    lam = np.linalg.eigvalsh(W.T @ G @ W)
    lo = float(lam.min())
    if lo >= 0:
        return math.inf, 0.0
    return 1.0 / -lo, -lo


def decide(grasp: PassiveGrasp, *, tol: float = 1e-9) -> PassiveDecision:
    """Passive force closure of a grasp at its reference configuration (Proposition 2.1).

    Parameters
    ----------
    grasp : PassiveGrasp
    tol : float
        Relative tolerance of the equilibrium and eigenvalue tests.

    Returns
    -------
    PassiveDecision
    """
    k, d = grasp.points.shape
    F, n = grasp.preload, grasp.normals
    q0 = np.zeros(grasp.n_coords)
    w = grasp.wrench(q0)
    L = grasp.scale
    fscale = max(float(np.abs(F).max()), 1e-300)
    ws = w.copy()
    ws[d:] /= L
    residual = float(np.linalg.norm(ws))
    fn = np.einsum("ij,ij->i", F, n)
    ft = np.linalg.norm(F - fn[:, None] * n, axis=1)
    rigid = np.array([t == "rigid" for t in grasp.kinds])
    margins = np.where(rigid, 0.0, np.arctan(grasp.mu) - np.arctan2(ft, fn))
    non_marginal = bool(np.all(np.linalg.norm(F, axis=1) > 0) and np.all((margins > 0) | rigid)
                        and np.all(fn[rigid] > 0))
    if d == 3 and k >= 2:
        P = grasp.points - grasp.points.mean(axis=0)
        sv = np.linalg.svd(P, compute_uv=False)
        non_marginal = non_marginal and bool(len(sv) > 1 and sv[1] > 1e-9 * max(sv[0], 1e-300))
    H = grasp.hessian(q0)
    ev = np.asarray(np.linalg.eigvalsh(H), dtype=np.float64)
    stable = bool(ev.min() > tol * max(float(np.abs(ev).max()), 1e-300))
    eq = residual <= tol * fscale
    pl, sl = _limits(grasp, H)
    return PassiveDecision(eq, non_marginal, stable, bool(eq and non_marginal and stable), H, ev, margins,
                           residual, pl, sl)


def require_equilibrium(grasp: PassiveGrasp, *, tol: float = 1e-9) -> None:
    """Raise :class:`InvalidInputError` if the preloads do not balance at ``q = 0`` (the sets need it)."""
    d = grasp.dimension
    w = grasp.wrench(np.zeros(grasp.n_coords))
    fscale = max(float(np.abs(grasp.preload).max()), 1e-300)
    ws = w.copy()
    ws[d:] /= grasp.scale
    if np.linalg.norm(ws) > tol * fscale:
        names = ["fx", "fy", "torque"] if d == 2 else ["fx", "fy", "fz", "tx", "ty", "tz"]
        parts = ", ".join(f"{a} {b:.6g}" for a, b in zip(names, w, strict=True) if abs(b) > 0)
        raise InvalidInputError(
            f"the preloads are not in equilibrium (net wrench {parts}); change them so the forces and "
            f"torques sum to zero (e.g. change contact 0's preload by {(-w[:d]).round(12).tolist()} for the "
            f"force part)"
        )


def _chunked(grasp: PassiveGrasp, Q: FloatArray, chunk: int = 65536) -> tuple[Any, Any]:
    """(feasible, stable) at many configurations, evaluated in chunks."""
    fe = np.zeros(len(Q), dtype=bool)
    sb = np.zeros(len(Q), dtype=bool)
    for a in range(0, len(Q), chunk):
        f, s = grasp._classify(grasp._state(Q[a : a + chunk]))
        fe[a : a + chunk] = f
        sb[a : a + chunk] = s
    return fe, sb


def _inside(grasp: PassiveGrasp, Q: FloatArray) -> Any:
    fe, sb = _chunked(grasp, Q)
    return fe & sb


@dataclass(frozen=True)
class PassiveSets:
    """FQ, P and the passive closure set of a grasp, sampled on a grid (see :func:`passive_sets`).

    Attributes
    ----------
    grasp : PassiveGrasp
    lo, hi : (n,) float
        The sampled box of configurations (it contains the whole component, which touches none of its faces
        unless ``truncated`` names the axes).
    shape : tuple of int
        Grid cells per axis; ``cell`` (n,) their sizes: the resolution.
    component : (shape) bool
        Grid cells (by their centres) in the connected component of ``FQ ∩ P`` that contains ``q = 0``.
    feasible_fraction, stable_fraction : float
        Fractions of the box's cells in FQ and in P (both can be unbounded, so only their share of the box).
    volume : float
        Volume of the component (configuration units: length^d x radian^r), boundary cells refined by
        ``refine^n`` sub-samples; ``volume_bounds`` (interior cells only, interior plus all boundary cells).
    wrench_volume : float
        Volume of ``W_passive`` (force^d x torque^r): the integral of ``|det D^2 U|`` over the component (the
        map ``q -> w(q)`` has Jacobian ``-D^2 U``; counted with multiplicity where it is not one-to-one).
    boundary_q, boundary_w : (m, n) float
        Points on the component's boundary (bisected to 1e-6 of a cell along grid edges) and their wrenches.
    interior_q, interior_w : (c, n) float
        Component cell centres and their wrenches (the membership test's starting points).
    config_margin : float
        Smallest scaled displacement ``|(d / L, rotation)|`` on the boundary: how far the object can be
        pushed from ``q = 0`` and stay held.
    wrench_margin : float
        Smallest scaled wrench ``|(f, torque / L)|`` on the boundary: every contact wrench of smaller size is
        in ``W_passive`` (where ``w`` is one-to-one on the component), i.e. every external wrench of smaller
        size is passively balanced.
    wrench_lo, wrench_hi : (n,) float
        Bounding box of ``W_passive``.
    truncated : tuple of str
        Axes on which the component reached the sampling limit (rotation +-pi, or the size cap).
    """

    grasp: PassiveGrasp
    lo: FloatArray
    hi: FloatArray
    shape: tuple[int, ...]
    cell: FloatArray
    component: Any
    feasible_fraction: float
    stable_fraction: float
    volume: float
    volume_bounds: tuple[float, float]
    wrench_volume: float
    boundary_q: FloatArray
    boundary_w: FloatArray
    interior_q: FloatArray
    interior_w: FloatArray
    config_margin: float
    wrench_margin: float
    wrench_lo: FloatArray
    wrench_hi: FloatArray
    truncated: tuple[str, ...]
    refine: int
    _tree: Any = field(default=None, repr=False, compare=False)
    _near: Any = field(default=None, repr=False, compare=False)

    def _scaled(self, w: FloatArray) -> FloatArray:
        d = self.grasp.dimension
        s = np.array(w, dtype=np.float64)
        s[..., d:] /= self.grasp.scale
        return s

    def contains(self, w: ArrayLike) -> tuple[bool, FloatArray]:
        """Is the contact wrench ``w`` in ``W_passive``? Returns ``(inside, q)``.

        Solves ``w(q) = w`` by Newton's method from the nearest sampled wrench and accepts when it converges
        to a configuration in ``FQ ∩ P`` inside the sampled component (its cell, or a boundary cell). An
        external wrench ``w_ext`` is passively balanced iff ``contains(-w_ext)``.
        """
        from scipy.spatial import cKDTree

        g = self.grasp
        target = np.asarray(w, dtype=np.float64)
        n = g.n_coords
        if target.shape != (n,) or not np.all(np.isfinite(target)):
            raise InvalidInputError(f"a wrench is a finite ({n},) vector")
        tree = self._tree
        if tree is None:
            tree = cKDTree(self._scaled(self.interior_w))
            object.__setattr__(self, "_tree", tree)
        ts = self._scaled(target)
        wscale = max(float(np.abs(self._scaled(self.boundary_w)).max()), float(np.abs(ts).max()), 1e-300)
        _, idx = tree.query(ts, k=min(4, len(self.interior_w)))
        for j in np.atleast_1d(idx):
            q = _newton(g, self.interior_q[j].copy(), target, self.cell, wscale)
            if q is None:
                continue
            if not bool(np.all(g.cone_margins(q) > 0)) or not g.classify(q)[1]:
                continue
            if self._in_component(q):
                return True, q
        return False, np.full(n, np.nan)

    def reachable(self, w: ArrayLike, *, steps: int = 32) -> tuple[bool, FloatArray]:
        """Is ``w`` reached quasi-statically? Returns ``(reachable, q(1))``.

        Reachable: the path of equilibria ``w(q(lam)) = lam w``, ``lam`` from 0 to 1, stays in ``FQ ∩ P``.

        Continuation from ``q = 0`` (Newton from the previous solution, the step halved on failure, at least
        ``steps`` steps), checking feasibility and stability at every solution. This is what a slowly applied
        external wrench ``-w`` does; ``contains`` only asks whether a balancing configuration exists in the
        set, which a suddenly applied wrench need not reach (the basin question Shapiro et al. leave open).
        """
        g = self.grasp
        target = np.asarray(w, dtype=np.float64)
        n = g.n_coords
        if target.shape != (n,) or not np.all(np.isfinite(target)):
            raise InvalidInputError(f"a wrench is a finite ({n},) vector")
        wscale = max(float(np.abs(self._scaled(self.boundary_w)).max()),
                     float(np.abs(self._scaled(target)).max()), 1e-300)
        q = np.zeros(n)
        lam, h = 0.0, 1.0 / steps
        while lam < 1.0:
            nxt = min(1.0, lam + h)
            qn = _newton(g, q.copy(), nxt * target, self.cell, wscale)
            if qn is None or np.linalg.norm((qn - q) / self.cell) > 3.0:
                h *= 0.5
                if h < 1e-6:
                    return False, q
                continue
            if not bool(np.all(g.cone_margins(qn) > 0)) or not g.classify(qn)[1]:
                return False, qn
            q, lam = qn, nxt
            h = min(2 * h, 1.0 / steps)
        return True, q

    def _in_component(self, q: FloatArray) -> bool:
        from scipy import ndimage

        idx = np.floor((q - self.lo) / self.cell).astype(int)
        if np.any(idx < 0) or np.any(idx >= np.array(self.shape)):
            return False
        if self.component[tuple(idx)]:
            return True
        near = self._near
        if near is None:  # the component grown by one cell (its boundary cells), computed once
            near = ndimage.binary_dilation(self.component, iterations=1)
            object.__setattr__(self, "_near", near)
        return bool(near[tuple(idx)])

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary (the sets' sizes, resolution and margins)."""
        return {
            "resolution": {"cells": list(self.shape), "cell": self.cell.tolist(), "refine": self.refine},
            "box": {"lo": self.lo.tolist(), "hi": self.hi.tolist()},
            "feasible_fraction_of_box": self.feasible_fraction,
            "stable_fraction_of_box": self.stable_fraction,
            "fq_and_p": {
                "volume": self.volume,
                "volume_bounds": list(self.volume_bounds),
                "cells": int(self.component.sum()),
                "lo": self.interior_q.min(axis=0).tolist() if len(self.interior_q) else None,
                "hi": self.interior_q.max(axis=0).tolist() if len(self.interior_q) else None,
                "config_margin": self.config_margin,
                "truncated": list(self.truncated),
            },
            "w_passive": {
                "volume": self.wrench_volume,
                "lo": self.wrench_lo.tolist(),
                "hi": self.wrench_hi.tolist(),
                "wrench_margin": self.wrench_margin,
            },
        }


def _newton(g: PassiveGrasp, q: FloatArray, target: FloatArray, cell: FloatArray, wscale: float,
            iters: int = 40) -> FloatArray | None:
    """Damped Newton on ``w(q) = target`` with a finite-difference Jacobian; None if it does not converge."""
    n = len(q)
    d = g.dimension
    sc = np.ones(n)
    sc[d:] = g.scale

    def res(Q: FloatArray) -> FloatArray:
        return np.asarray((g.wrench(Q) - target) / sc)

    r = res(q[None])[0]
    for _ in range(iters):
        nr = float(np.linalg.norm(r))
        if nr <= 1e-10 * wscale:
            return q
        h = 1e-6 * np.maximum(cell, 1e-12)
        P = q[None] + np.diag(h)
        J = ((res(P) - r) / h[:, None]).T
        try:
            step = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            return None
        lam = 1.0
        for _ in range(30):
            qn = q + lam * step
            rn = res(qn[None])[0]
            if np.linalg.norm(rn) < (1 - 1e-4 * lam) * nr:
                break
            lam *= 0.5
        else:
            return None
        q, r = qn, rn
    return q if float(np.linalg.norm(r)) <= 1e-8 * wscale else None


def _ray_extent(g: PassiveGrasp, dirs: FloatArray, unit: FloatArray, limit: FloatArray) -> FloatArray:
    """Per direction, the distance (in units ``unit``) from ``q = 0`` to the boundary of ``FQ ∩ P``."""
    m = len(dirs)
    t_in = np.zeros(m)
    t_out = np.full(m, np.inf)
    t = np.full(m, 1e-3)
    for _ in range(40):  # expand geometrically
        open_ = np.isinf(t_out)
        if not open_.any():
            break
        Q = dirs[open_] * (t[open_, None] * unit)
        ins = _inside(g, np.clip(Q, -limit, limit))
        idx = np.flatnonzero(open_)
        capped = np.all(np.abs(Q) >= limit - 1e-12, axis=1) | np.any(np.abs(Q) > limit, axis=1)
        t_in[idx[ins]] = t[idx[ins]]
        t_out[idx[~ins]] = t[idx[~ins]]
        stop = ins & capped
        t_out[idx[stop]] = t[idx[stop]]
        t[idx[ins]] *= 2
    for _ in range(30):  # bisect
        mid = 0.5 * (t_in + t_out)
        ins = _inside(g, np.clip(dirs * (mid[:, None] * unit), -limit, limit))
        t_in = np.where(ins, mid, t_in)
        t_out = np.where(ins, t_out, mid)
    return t_out


def passive_sets(
    grasp: PassiveGrasp,
    *,
    resolution: int | None = None,
    refine: int | None = None,
    max_boundary: int = 20000,
    seed: int = 0,
) -> PassiveSets:
    """Sample FQ, P and the passive closure set ``W_passive = w(FQ ∩ P)`` of a grasp.

    The method, with its resolution stated in the result: rays from ``q = 0`` (along every axis and 64 random
    directions, bisected to the boundary of ``FQ ∩ P``) give a first box; a grid of ``resolution^n`` cells
    (default 40 in 2D, 9 in 3D) over it is classified at the cell centres; the connected component containing
    ``q = 0`` is kept, and the box grows wherever the component touches a face (and is fitted once to the
    component if much larger). Cells on the component's boundary are refined by ``refine^n`` sub-samples
    (default 4 in 2D, 2 in 3D) for the volume, and boundary points are bisected along grid edges (at most
    ``max_boundary`` of them). The wrench set's volume is the integral of ``|det D^2 U|`` over the component.

    Parameters
    ----------
    grasp : PassiveGrasp
        Its preloads must balance (``decide(grasp).equilibrium``), and ``q = 0`` must be in ``FQ ∩ P`` (else
        the set is empty: raised with the reason).
    resolution, refine : int
    max_boundary : int
    seed : int
        For the random ray directions and the boundary subsample.

    Raises
    ------
    InvalidInputError
        Preloads not in equilibrium; ``q = 0`` infeasible or unstable (naming which).
    """
    if not isinstance(grasp, PassiveGrasp):
        raise InvalidInputError(f"grasp must be a PassiveGrasp (PassiveGrasp.create or read_spec), got "
                                f"{type(grasp).__name__}")
    if resolution is not None:
        resolution = integer(resolution, "resolution", lo=4, hi=10_000)
    if refine is not None:
        refine = integer(refine, "refine", lo=1, hi=64)
    from scipy import ndimage

    require_equilibrium(grasp)
    g = grasp
    d, n = g.dimension, g.n_coords
    res = int(resolution if resolution is not None else (40 if d == 2 else 9))
    ref = int(refine if refine is not None else (4 if d == 2 else 2))
    if res < 4 or ref < 1:
        raise InvalidInputError("resolution must be >= 4 and refine >= 1")
    if float(res) ** n > MAX_CELLS:
        raise InvalidInputError(f"resolution {res} gives {res}^{n} grid cells, over the limit "
                                f"{MAX_CELLS:.0e}; use resolution <= {int(MAX_CELLS ** (1 / n))}")
    q0 = np.zeros(n)
    fe0, sb0 = g.classify(q0)
    if not fe0:
        bad = int(np.argmin(g.cone_margins(q0)))
        raise InvalidInputError(f"q = 0 is not feasible: contact {bad}'s preload is not strictly inside its "
                                f"friction cone, so FQ ∩ P is empty")
    if not sb0:
        raise InvalidInputError(
            "q = 0 is not stable (D^2 U has a non-positive eigenvalue), so the component of FQ ∩ P at q = 0 "
            "is empty; see decide(grasp).preload_limit / stiffness_limit"
        )
    L = g.scale
    unit = np.ones(n)
    unit[:d] = L
    rot_cap = np.pi if d == 2 else np.pi / math.sqrt(3)
    limit = np.concatenate([np.full(d, 1e3 * L), np.full(n - d, rot_cap)])
    rng = make_rng(seed)
    dirs = np.concatenate([np.eye(n), -np.eye(n), rng.normal(size=(64, n))])
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    t = _ray_extent(g, dirs, unit, limit)
    ext = dirs * (t[:, None] * unit)
    lo = np.maximum(ext.min(axis=0) * 1.2, -limit)
    hi = np.minimum(ext.max(axis=0) * 1.2, limit)
    names = ["x", "y", "theta"] if d == 2 else ["x", "y", "z", "phi_x", "phi_y", "phi_z"]
    truncated: set[str] = set()
    shrunk = False
    for _attempt in range(6):
        cell = (hi - lo) / res
        axes = [lo[a] + (np.arange(res) + 0.5) * cell[a] for a in range(n)]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, n)
        fe, sb = _chunked(g, grid)
        ins = (fe & sb).reshape((res,) * n)
        lab, _ = ndimage.label(ins, structure=ndimage.generate_binary_structure(n, 1))
        i0 = tuple(np.clip(np.floor((q0 - lo) / cell).astype(int), 0, res - 1))
        if lab[i0] == 0:  # q = 0 falls in a cell whose centre is outside: take the nearest inside cell
            cand = np.argwhere(ins)
            if len(cand) == 0:
                raise InvalidInputError("the grid found no feasible stable configuration near q = 0; raise "
                                        "the resolution")
            i0 = tuple(cand[np.argmin(np.abs(cand - np.array(i0)).sum(axis=1))])
        comp = lab == lab[i0]
        grow = False
        for a in range(n):
            for side, sl in ((0, 0), (1, res - 1)):
                face = np.take(comp, sl, axis=a)
                if not face.any():
                    continue
                span = hi[a] - lo[a]
                if side == 0:
                    if lo[a] <= -limit[a] + 1e-12:
                        truncated.add(names[a])
                        continue
                    lo[a] = max(lo[a] - 0.5 * span, -limit[a])
                else:
                    if hi[a] >= limit[a] - 1e-12:
                        truncated.add(names[a])
                        continue
                    hi[a] = min(hi[a] + 0.5 * span, limit[a])
                grow = True
        if not grow:
            cidx = np.argwhere(comp)
            cmin, cmax = cidx.min(axis=0), cidx.max(axis=0)
            if shrunk or np.all(cmax - cmin + 1 >= 0.7 * res):
                break
            # the box is much larger than the component: fit it (1.5 cells of slack) and sample again
            shrunk = True
            lo, hi = np.maximum(lo + (cmin - 1.5) * cell, -limit), np.minimum(lo + (cmax + 2.5) * cell, limit)
    else:
        truncated.add("size cap")
    # boundary cells: in the component with an outside face-neighbour, or outside with a component neighbour
    st1 = ndimage.generate_binary_structure(n, 1)
    inner = ndimage.binary_erosion(comp, st1, border_value=0)
    outer = ndimage.binary_dilation(comp, st1) & ~comp
    bcells = np.argwhere((comp & ~inner) | outer)
    cv = float(np.prod(cell))
    frac = np.zeros(len(bcells))
    if len(bcells):
        sub = (np.stack(np.meshgrid(*[(np.arange(ref) + 0.5) / ref] * n, indexing="ij"), -1).reshape(-1, n))
        for a in range(0, len(bcells), max(1, 65536 // len(sub))):
            blk = bcells[a : a + max(1, 65536 // len(sub))]
            Q = (lo + (blk[:, None, :] + sub[None]) * cell).reshape(-1, n)
            frac[a : a + len(blk)] = _inside(g, Q).reshape(len(blk), -1).mean(axis=1)
    n_inner = int(inner.sum())
    volume = (n_inner + float(frac.sum())) * cv
    bounds = (n_inner * cv, (n_inner + len(bcells)) * cv)
    cidx = np.argwhere(comp)
    Qc = lo + (cidx + 0.5) * cell
    st = g._state(Qc)
    Wc = g._wrench(Qc, st)
    dets = np.abs(np.linalg.det(g._hessian(st)))
    weight = np.ones(len(cidx))
    if len(bcells):
        bmap = {tuple(b): f for b, f in zip(bcells.tolist(), frac, strict=True)}
        weight = np.array([bmap.get(tuple(c), 1.0) for c in cidx.tolist()])
    wvol = float(np.sum(dets * weight) * cv)
    # boundary points: bisect grid edges between a component cell and an outside neighbour
    pairs = []
    for a in range(n):
        for sgn in (1, -1):
            nb = np.roll(comp, -sgn, axis=a)
            edge = comp & ~nb
            last = [slice(None)] * n
            last[a] = slice(res - 1, res) if sgn == 1 else slice(0, 1)
            edge[tuple(last)] = False
            for c in np.argwhere(edge):
                pairs.append((c, a, sgn))
    if len(pairs) > max_boundary:
        keep = rng.choice(len(pairs), size=max_boundary, replace=False)
        pairs = [pairs[i] for i in np.sort(keep)]
    if pairs:
        A = np.array([lo + (c + 0.5) * cell for c, _, _ in pairs])
        B = A.copy()
        for j, (_, a, sgn) in enumerate(pairs):
            B[j, a] += sgn * cell[a]
        ta, tb = np.zeros(len(A)), np.ones(len(A))
        for _ in range(20):
            mid = 0.5 * (ta + tb)
            ok = _inside(g, A + mid[:, None] * (B - A))
            ta = np.where(ok, mid, ta)
            tb = np.where(ok, tb, mid)
        bq = A + ta[:, None] * (B - A)
    else:
        bq = np.zeros((0, n))
    bw = g.wrench(bq) if len(bq) else np.zeros((0, n))
    sq = bq / unit
    sw = bw.copy()
    sw[:, d:] /= L
    cm = float(np.linalg.norm(sq, axis=1).min()) if len(bq) else math.inf
    wm = float(np.linalg.norm(sw, axis=1).min()) if len(bq) else math.inf
    allw = np.concatenate([Wc, bw]) if len(bw) else Wc
    return PassiveSets(
        g, lo, hi, (res,) * n, cell, comp, float(fe.mean()), float(sb.mean()), volume, bounds, wvol, bq, bw,
        Qc, Wc, cm, wm, allw.min(axis=0), allw.max(axis=0), tuple(sorted(truncated)), ref,
    )


@dataclass(frozen=True)
class Simulation:
    """One run of the damped dynamics (see :func:`simulate`).

    Attributes
    ----------
    outcome : str
        ``"held"`` (settled in ``FQ ∩ P`` with the contact forces balancing ``w_ext``, never leaving FQ),
        ``"slipped"`` (a frictional force left its cone), ``"separated"`` (a contact stopped pushing),
        ``"unstable"`` (settled where ``D^2 U`` is not positive definite, or ran off), ``"unsettled"``.
    q : (n,) float
        Final configuration (3D: translation and rotation vector).
    t : float
        Final time.
    residual : float
        Scaled ``|w(q) + w_ext|`` at the end.
    contact : int
        The contact that slipped or separated (-1 otherwise).
    """

    outcome: str
    q: FloatArray
    t: float
    residual: float
    contact: int


def _log_rotation(R: FloatArray) -> FloatArray:
    c = np.clip((np.trace(R) - 1) / 2, -1.0, 1.0)
    th = math.acos(c)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if th < 1e-8:
        return v / 2
    if math.pi - th < 1e-6:
        w, V = np.linalg.eigh(R + R.T)
        ax = V[:, -1]
        return np.asarray(ax * th)
    return np.asarray(v * th / (2 * math.sin(th)))


def simulate(
    grasp: PassiveGrasp,
    w_ext: ArrayLike,
    *,
    mass: float = 1.0,
    inertia: ArrayLike = 1.0,
    damping_ratio: float = 1.5,
    load: str = "ramp",
    max_time: float | None = None,
) -> Simulation:
    """Integrate ``M q'' + B q' = w(q) + w_ext(t)`` from rest at ``q = 0``.

    The object's centre of mass is at the reference origin.

    ``load="ramp"`` applies the wrench slowly, ``w_ext(t) = min(t / T, 1) w_ext`` with ``T`` 30 time constants
    of the slowest mode (quasi-static loading: the object follows its equilibria); ``load="step"`` applies it
    at once.

    ``M = diag(m, ..., inertia)`` (3D: the body inertia matrix about the centre of mass, ``inertia`` a number
    or 3x3), ``B = beta M`` with ``beta`` chosen so the stiffest mode at ``q = 0`` has the damping ratio
    ``damping_ratio`` (every other mode is damped more). In 3D the state is ``(d, R, v, omega)`` with
    ``R' = [omega] R`` and Euler's equations for ``omega`` (world frame). The run stops when a contact leaves
    FQ (an event of the integrator on the cone margins), when it has settled after the load is complete
    (velocity and net wrench below 1e-6 of their scales), or at ``max_time`` (default: the ramp plus 60 time
    constants of the slowest mode).
    """
    if not isinstance(grasp, PassiveGrasp):
        raise InvalidInputError(f"grasp must be a PassiveGrasp (PassiveGrasp.create or read_spec), got "
                                f"{type(grasp).__name__}")
    mass = real_scalar(mass, "mass", lo=0.0, lo_open=True)
    damping_ratio = real_scalar(damping_ratio, "damping_ratio", lo=0.0, lo_open=True)
    from scipy.integrate import solve_ivp

    g = grasp
    d, n = g.dimension, g.n_coords
    we = real_array(w_ext, "w_ext")
    if we.shape != (n,):
        raise InvalidInputError(f"w_ext must be a finite ({n},) wrench")
    if not (mass > 0 and damping_ratio > 0):
        raise InvalidInputError("mass and damping_ratio must be > 0")
    Ib = np.asarray(inertia, dtype=np.float64)
    if d == 2:
        if Ib.ndim != 0 or not Ib > 0:
            raise InvalidInputError("in 2D the inertia is one number > 0")
        Mdiag = np.array([mass, mass, float(Ib)])
    else:
        Ib = Ib * np.eye(3) if Ib.ndim == 0 else Ib
        if Ib.shape != (3, 3) or np.linalg.eigvalsh(0.5 * (Ib + Ib.T)).min() <= 0:
            raise InvalidInputError("in 3D the inertia is a number > 0 or a positive definite 3x3 matrix")
        Mdiag = np.concatenate([np.full(3, mass), np.diag(Ib)])
    H0 = g.hessian(np.zeros(n))
    Ms = 1 / np.sqrt(Mdiag)
    lam = np.linalg.eigvalsh(H0 * np.outer(Ms, Ms))
    lmax = max(float(lam.max()), 1e-300)
    beta = 2 * damping_ratio * math.sqrt(lmax)
    lpos = float(lam.min()) if lam.min() > 1e-12 * lmax else 1e-3 * lmax
    slow = beta / lpos  # time constant of the slowest overdamped mode
    if load not in ("ramp", "step"):
        raise InvalidInputError(f"load must be 'ramp' or 'step', got {load!r}")
    Tr = 30 * slow if load == "ramp" else 0.0
    if max_time is not None:
        max_time = real_scalar(max_time, "max_time", lo=0.0, lo_open=True)
        if not 1e-6 * slow <= max_time <= 1e6 * slow:
            raise InvalidInputError(f"max_time must be between 1e-6 and 1e6 times the slowest time constant "
                                    f"{slow:.3g} s of this grasp, got {max_time:g}")
    T = float(max_time) if max_time is not None else Tr + 60 * slow
    L = g.scale
    fsc = max(float(np.abs(g.preload).max()), float(np.linalg.norm(we[:d])),
              float(np.linalg.norm(we[d:])) / L, 1e-300)

    def unpack(y: FloatArray) -> tuple[FloatArray, FloatArray | None]:
        if d == 2:
            return y[:3], None
        R = y[3:12].reshape(3, 3)
        U_, _, Vt = np.linalg.svd(R)
        return y[:3], np.asarray(U_ @ Vt)

    def state(y: FloatArray) -> tuple[_State, FloatArray]:
        q, R = unpack(y)
        Q = np.zeros((1, n))
        Q[0, : len(q)] = q
        return g._state(Q, None if R is None else R[None]), Q

    def rhs(t: float, y: FloatArray) -> FloatArray:
        st, Q = state(y)
        w = g._wrench(Q, st)[0] + (we if t >= Tr else (t / Tr) * we)
        if d == 2:
            v = y[3:]
            return np.concatenate([v, w / Mdiag - beta * v])
        v, om = y[12:15], y[15:18]
        R = st.R[0]
        Iw = R @ Ib @ R.T
        dom = np.linalg.solve(Iw, w[3:] - np.cross(om, Iw @ om)) - beta * om
        dR = hat(om) @ R
        return np.concatenate([v, dR.ravel(), w[:3] / mass - beta * v, dom])

    def ev(_t: float, y: FloatArray) -> float:
        return float(state(y)[0].margin[0].min())

    ev.terminal = True  # type: ignore[attr-defined]
    ev.direction = -1  # type: ignore[attr-defined]

    y = np.zeros(6) if d == 2 else np.concatenate([np.zeros(3), np.eye(3).ravel(), np.zeros(6)])
    if d == 2:
        pos, vel = np.array([L, L, 1.0]), np.array([L, L, 1.0]) / slow
    else:
        pos = np.concatenate([np.full(3, L), np.ones(9)])
        vel = np.concatenate([np.full(3, L), np.ones(3)]) / slow
    atol = 1e-10 * np.concatenate([pos, vel])
    t0 = 0.0
    chunk = 3 * slow
    outcome, contact = "unsettled", -1
    while t0 < T:
        sol = solve_ivp(rhs, (t0, min(t0 + chunk, T)), y, method="LSODA", events=ev, rtol=1e-7, atol=atol)
        y, t0 = sol.y[:, -1], float(sol.t[-1])
        st, Q = state(y)
        if sol.status == 1:
            contact = int(np.argmin(st.margin[0]))
            pushing = np.dot(st.F[0, contact], st.R[0] @ g.normals[contact]) > 0
            fn_push = g.kinds[contact] != "rigid" and pushing
            outcome = "slipped" if fn_push else "separated"
            break
        if not sol.success:
            break
        if t0 < Tr:
            continue
        w = g._wrench(Q, st)[0] + we
        ws = w.copy()
        ws[d:] /= L
        vel = y[3:] if d == 2 else y[12:]
        vs = vel * (np.concatenate([np.full(d, 1 / L), np.ones(n - d)]))
        if np.linalg.norm(ws) <= 1e-6 * fsc and np.linalg.norm(vs) * slow <= 1e-6:
            outcome = "held" if g._classify(st)[1][0] else "unstable"
            break
        if np.any(np.abs(Q[0, :d]) > 1e3 * L):
            outcome = "unstable"
            break
    q, R = unpack(y)
    qf = q.copy() if d == 2 else np.concatenate([q, _log_rotation(R)])  # type: ignore[arg-type]
    st, Q = state(y)
    w = g._wrench(Q, st)[0] + we
    w[d:] /= L
    return Simulation(outcome, qf, t0, float(np.linalg.norm(w)) / fsc, contact)


@dataclass(frozen=True)
class DynamicCheck:
    """Agreement of the sets' predictions with :func:`simulate` on sampled external wrenches.

    Attributes
    ----------
    agreement : float
        Fraction of the samples (all at least ``margin`` from the set's boundary) where the prediction
        :meth:`PassiveSets.reachable` (the path of equilibria to ``-w_ext`` stays in ``FQ ∩ P``) equals the
        ramped simulation's outcome (``held``).
    agreement_image : float
        The same with the bare image test :meth:`PassiveSets.contains` (``-w_ext`` in ``W_passive``).
    agreement_step : float or None
        Path prediction against a suddenly applied wrench (``step=True`` only).
    n_inside, n_outside : int
        Samples predicted reachable / not.
    held_inside, held_outside : int
        Of those, how many the ramped simulation held.
    outcomes : dict
        Counts of the ramped simulation's outcomes (and ``step_outcomes`` of the step runs).
    max_q_error : float
        Samples held: largest scaled distance between the settled and the predicted configuration.
    samples : list of dict
        Per sample: ``w_ext``, ``reachable``, ``in_image``, ``outcome`` (and ``step_outcome``), ``distance``
        (from the boundary, in half-widths).
    """

    agreement: float
    agreement_image: float
    agreement_step: float | None
    n_inside: int
    n_outside: int
    held_inside: int
    held_outside: int
    outcomes: dict[str, int]
    step_outcomes: dict[str, int] | None
    max_q_error: float
    samples: list[dict[str, Any]]

    def to_dict(self, *, samples: bool = False) -> dict[str, Any]:
        """JSON-ready summary (per-sample detail with ``samples=True``)."""
        keys = ("agreement", "agreement_image", "agreement_step", "n_inside", "n_outside", "held_inside",
                "held_outside", "outcomes", "step_outcomes", "max_q_error")
        out = {k: getattr(self, k) for k in keys}
        if samples:
            out["samples"] = self.samples
        return out


def dynamic_check(
    sets: PassiveSets,
    *,
    samples: int = 100,
    margin: float = 0.05,
    mass: float = 1.0,
    inertia: ArrayLike = 1.0,
    damping_ratio: float = 1.5,
    step: bool = False,
    seed: int = 0,
    on_sample: Any = None,
) -> DynamicCheck:
    """Simulate external wrenches sampled inside and outside the passive closure set; compare.

    Candidates are wrenches ``w(q)`` of component configurations ``q`` and boundary wrenches scaled by
    1.2–2; one is kept only if it is at least ``margin`` from every sampled boundary wrench, each wrench axis
    measured in half-widths of the set's bounding box (away from the boundary, where a grid cannot decide),
    until half the samples are predicted reachable and half not. Every sample is simulated with the wrench
    ramped in (and, with ``step=True``, applied at once too). ``on_sample()`` is called after each sample.
    """
    from scipy.spatial import cKDTree

    g = sets.grasp
    d = g.dimension
    rng = make_rng(seed)
    if len(sets.boundary_w) == 0:
        raise InvalidInputError("the set has no sampled boundary (raise the resolution)")
    half = np.maximum(0.5 * (sets.wrench_hi - sets.wrench_lo), 1e-300)
    tree = cKDTree(sets.boundary_w / half)
    unit = np.ones(g.n_coords)
    unit[:d] = g.scale
    kept: list[dict[str, Any]] = []
    want_in = samples // 2
    n_in = n_out = 0
    for _ in range(50 * samples):
        if n_in >= want_in and n_out >= samples - want_in:
            break
        if n_in < want_in and (n_out >= samples - want_in or rng.random() < 0.5):
            j = rng.integers(len(sets.interior_q))
            wt = g.wrench(sets.interior_q[j] + (rng.random(g.n_coords) - 0.5) * sets.cell)
        else:
            wt = sets.boundary_w[rng.integers(len(sets.boundary_w))] * rng.uniform(1.2, 2.0)
        dist = float(tree.query(wt / half)[0])
        if dist < margin:
            continue
        ok, qpred = sets.reachable(wt)
        if ok and n_in >= want_in or not ok and n_out >= samples - want_in:
            continue
        n_in += ok
        n_out += not ok
        kept.append({"w_ext": (-wt).tolist(), "reachable": bool(ok), "in_image": sets.contains(wt)[0],
                     "distance": dist, "q_predicted": qpred.tolist()})
    outcomes: dict[str, int] = {}
    step_out: dict[str, int] | None = {} if step else None
    qerr = 0.0
    for s in kept:
        we = np.array(s["w_ext"])
        sim = simulate(g, we, load="ramp", mass=mass, inertia=inertia, damping_ratio=damping_ratio)
        s["outcome"] = sim.outcome
        s["q_final"] = sim.q.tolist()
        outcomes[sim.outcome] = outcomes.get(sim.outcome, 0) + 1
        if s["reachable"] and sim.outcome == "held":
            qerr = max(qerr, float(np.linalg.norm((sim.q - np.array(s["q_predicted"])) / unit)))
        if step_out is not None:
            so = simulate(g, we, load="step", mass=mass, inertia=inertia, damping_ratio=damping_ratio).outcome
            s["step_outcome"] = so
            step_out[so] = step_out.get(so, 0) + 1
        if on_sample is not None:
            on_sample()

    def frac(pred: str, out: str) -> float:
        a = [s[pred] == (s[out] == "held") for s in kept]
        return float(np.mean(a)) if a else math.nan

    return DynamicCheck(
        frac("reachable", "outcome"), frac("in_image", "outcome"), frac("reachable", "step_outcome") if step
        else None, n_in, n_out,
        sum(s["reachable"] and s["outcome"] == "held" for s in kept),
        sum(not s["reachable"] and s["outcome"] == "held" for s in kept),
        outcomes, step_out, qerr, kept,
    )


# --- specs: the JSON document of ``polydactyl passive`` ---------------------------------------------------


@dataclass(frozen=True)
class PassiveSpec:
    """A parsed passive-grasp document: the grasp, its object (or None) and the mass properties."""

    grasp: PassiveGrasp
    object: Any
    mass: float
    inertia: Any
    center_of_mass: FloatArray
    source: str


def _polyline(obj: Any) -> tuple[FloatArray, FloatArray]:
    """Boundary segments ``(a, b)`` of a 2D object (curves: 8,192 chords, refined by Newton afterwards)."""
    if hasattr(obj, "vertices"):
        V = obj.vertices
    else:
        V = obj.point(np.linspace(0, obj.period, 8192, endpoint=False))
    return V, np.roll(V, -1, axis=0)


def _check_on_object(obj: Any, points: FloatArray, normals: Sequence[FloatArray | None]) -> FloatArray:
    """Inward normals at the contacts (given ones checked, missing ones filled in).

    Raises naming the first contact that is off the object or whose normal is not the object's there.
    """
    from scipy.optimize import nnls

    k, d = points.shape
    if obj.dimension != d:
        raise InvalidInputError(f"the object is {obj.dimension}D but the contacts are {d}D")
    r = float(obj.largest_radius)
    out = np.zeros((k, d))
    if d == 2:
        A, B = _polyline(obj)
        E = B - A
        for i, x in enumerate(points):
            t = np.clip(np.einsum("ij,ij->i", x - A, E) / np.einsum("ij,ij->i", E, E), 0, 1)
            dist = np.linalg.norm(A + t[:, None] * E - x, axis=1)
            j = int(np.argmin(dist))
            if hasattr(obj, "vertices"):
                near = np.flatnonzero(dist <= 1e-9 * r + dist[j])
                cone = obj.inward_normals[near]
                gap = float(dist[j])
                tol = 1e-9 * r
            else:
                tt = obj.period * (j + t[j]) / len(A)
                for _ in range(30):  # Newton on (p(t) - x) . p'(t) = 0
                    p, d1, d2 = obj.derivatives(np.array(tt))
                    f = float((p - x) @ d1)
                    fp = float(d1 @ d1 + (p - x) @ d2)
                    tt -= f / fp if fp != 0 else 0.0
                gap = float(np.linalg.norm(obj.point(np.array(tt)) - x))
                cone = obj.normal(np.array(tt))[None]
                tol = 1e-7 * r
            if gap > tol:
                raise InvalidInputError(f"contact {i}: the point {x.tolist()} is off the object ({obj.name}) "
                                        f"by {gap:.3g}; put it on the boundary")
            out[i] = _normal_in_cone(i, cone, normals[i], nnls)
        return out
    if not hasattr(obj, "faces"):  # a smooth surface: nearest (u, v) on a grid, refined
        from scipy.optimize import minimize

        U, V = np.meshgrid(np.linspace(0, 2 * np.pi, 721), np.linspace(0, np.pi, 361))
        S = obj.point(U, V)
        for i, x in enumerate(points):
            ij = np.unravel_index(np.argmin(np.linalg.norm(S - x, axis=-1)), U.shape)

            def dist2(uv: FloatArray, x: FloatArray = x) -> float:
                return float(np.sum((obj.point(uv[0], uv[1]) - x) ** 2))

            res = minimize(dist2, np.array([U[ij], V[ij]]), method="Nelder-Mead",
                           options={"xatol": 1e-12, "fatol": 1e-24, "maxiter": 2000})
            gap = float(np.linalg.norm(obj.point(*res.x) - x))
            if gap > 1e-7 * r:
                raise InvalidInputError(f"contact {i}: the point {x.tolist()} is off the object ({obj.name}) "
                                        f"by {gap:.3g}; put it on the boundary")
            out[i] = _normal_in_cone(i, obj.normal(*res.x)[None], normals[i], nnls, angle=1e-5)
        return out
    tm = obj.trimesh
    from trimesh.triangles import closest_point

    tri = tm.triangles
    tol = 1e-9 * r
    for i, x in enumerate(points):
        cp = closest_point(tri, np.broadcast_to(x, (len(tri), 3)))
        dist = np.linalg.norm(cp - x, axis=1)
        j = int(np.argmin(dist))
        if dist[j] > tol:
            raise InvalidInputError(f"contact {i}: the point {x.tolist()} is off the object ({obj.name}) by "
                                    f"{dist[j]:.3g}; put it on the boundary")
        near = np.flatnonzero(dist <= dist[j] + tol)  # every face at the point (an edge or vertex: several)
        out[i] = _normal_in_cone(i, -tm.face_normals[near], normals[i], nnls)
    return out


def _normal_in_cone(
    i: int, cone: FloatArray, n: FloatArray | None, nnls: Any, angle: float = 1e-6
) -> FloatArray:
    # faces of one flat facet (a point on a triangle's edge inside it) are one normal, not a corner
    keep: list[FloatArray] = []
    for c_ in cone:
        if all(np.abs(c_ - k_).max() > 1e-9 for k_ in keep):
            keep.append(c_)
    cone = np.array(keep)
    if n is None:
        if len(cone) > 1:
            raise InvalidInputError(f"contact {i} is at a corner of the object: give its normal")
        return np.asarray(cone[0] / np.linalg.norm(cone[0]))
    coef, _ = nnls(cone.T, n)
    m = cone.T @ coef
    if np.linalg.norm(m) == 0 or np.arccos(np.clip(m @ n / np.linalg.norm(m), -1, 1)) > angle:
        raise InvalidInputError(f"contact {i}: the normal {n.tolist()} is not the object's inward normal "
                                f"there ({cone[0].round(6).tolist()})")
    return n


def mass_properties(obj: Any) -> tuple[float, Any, FloatArray]:
    """Mass (unit density), inertia about the centre of mass (2D: a number; 3D: 3x3), centre of mass."""
    if obj.dimension == 2:
        V = obj.vertices if hasattr(obj, "vertices") else obj.to_polygon(4096).vertices
        c = np.asarray(obj.centroid, dtype=np.float64)
        P = V - c
        Q = np.roll(P, -1, axis=0)
        cr = P[:, 0] * Q[:, 1] - Q[:, 0] * P[:, 1]
        area = 0.5 * cr.sum()
        Jz = np.sum(cr * (np.einsum("ij,ij->i", P, P) + np.einsum("ij,ij->i", P, Q)
                          + np.einsum("ij,ij->i", Q, Q))) / 12
        return float(area), float(Jz), c
    mesh = obj if hasattr(obj, "faces") else obj.to_mesh(5)
    tm = mesh.trimesh
    return float(tm.volume), np.asarray(tm.moment_inertia), np.asarray(tm.center_mass)


def parse_spec(data: Any, source: str = "<spec>") -> PassiveSpec:
    """Parse a passive-grasp document (see docs/passive.md) into a :class:`PassiveSpec`.

    ``{"dimension": 2, "object": "ellipse:2,1", "contacts": [{"point": [...], "normal": [...], "mu": 0.3,
    "type": "compliant", "stiffness": [[...]], "preload": [...]}, ...]}``; optional ``"mass"`` and
    ``"inertia"`` (default: the object's, at unit density, or 1). With an object, every contact must lie on it
    (the normal may then be left out where the boundary is smooth). Errors name the contact and the field.
    """
    from .objects import load

    if not isinstance(data, dict):
        raise InvalidInputError(f"{source}: a passive spec is a JSON object with 'dimension' and 'contacts'")
    unknown = set(data) - {"dimension", "object", "contacts", "mass", "inertia"}
    if unknown:
        raise InvalidInputError(f"{source}: unknown keys {sorted(unknown)}")
    d = data.get("dimension")
    if d not in (2, 3):
        raise InvalidInputError(f"{source}: 'dimension' must be 2 or 3")
    cs = data.get("contacts")
    if not isinstance(cs, list) or not cs:
        raise InvalidInputError(f"{source}: 'contacts' must be a non-empty list")
    obj = load(data["object"]) if data.get("object") is not None else None
    pts, nrm, mus, kinds, Ks, Fs, cs_h = [], [], [], [], [], [], []
    allowed = {"point", "normal", "mu", "type", "stiffness", "preload", "hertz"}

    def vec(i: int, key: str, v: Any, shape: tuple[int, ...]) -> FloatArray:
        try:
            a = np.array(v, dtype=np.float64)
        except (TypeError, ValueError):
            raise InvalidInputError(f"{source}: contact {i}: '{key}' must be numbers") from None
        if a.shape != shape or not np.all(np.isfinite(a)):
            raise InvalidInputError(f"{source}: contact {i}: '{key}' must be finite numbers of shape {shape}")
        return a

    for i, c in enumerate(cs):
        if not isinstance(c, dict):
            raise InvalidInputError(f"{source}: contact {i} must be an object")
        extra = set(c) - allowed
        if extra:
            raise InvalidInputError(f"{source}: contact {i}: unknown keys {sorted(extra)}")
        kind = c.get("type", "compliant")
        if kind not in KINDS:
            raise InvalidInputError(f"{source}: contact {i}: 'type' must be one of {', '.join(KINDS)}")
        for key in ("point", "preload"):
            if key not in c:
                raise InvalidInputError(f"{source}: contact {i}: '{key}' is required")
        pts.append(vec(i, "point", c["point"], (d,)))
        nrm.append(vec(i, "normal", c["normal"], (d,)) if "normal" in c else None)
        Fs.append(vec(i, "preload", c["preload"], (d,)))
        if kind == "compliant":
            if "stiffness" not in c:
                raise InvalidInputError(f"{source}: contact {i}: a compliant contact needs 'stiffness' "
                                        f"({d}x{d}, or one number for k I)")
            if isinstance(c["stiffness"], int | float) and not isinstance(c["stiffness"], bool):
                Ks.append(float(c["stiffness"]) * np.eye(d))
            else:
                Ks.append(vec(i, "stiffness", c["stiffness"], (d, d)))
        else:
            if "stiffness" in c:
                raise InvalidInputError(f"{source}: contact {i}: a {kind} contact takes no 'stiffness'")
            Ks.append(np.zeros((d, d)))
        if kind == "rigid":
            if "hertz" not in c:
                raise InvalidInputError(f"{source}: contact {i}: a rigid contact needs 'hertz' (its Hertz "
                                        f"constant c in f = c delta^1.5)")
            cs_h.append(float(c["hertz"]))
            mus.append(float(c.get("mu", 0.0)))
        else:
            if "hertz" in c:
                raise InvalidInputError(f"{source}: contact {i}: only rigid contacts take 'hertz'")
            cs_h.append(0.0)
            if "mu" not in c:
                raise InvalidInputError(f"{source}: contact {i}: 'mu' is required for a frictional contact")
            mus.append(float(c["mu"]))
        kinds.append(kind)
    P = np.array(pts)
    if obj is not None:
        normals = _check_on_object(obj, P, nrm)
    else:
        if any(n is None for n in nrm):
            bad = next(i for i, n in enumerate(nrm) if n is None)
            raise InvalidInputError(f"{source}: contact {bad}: 'normal' is required without an 'object'")
        normals = np.array(nrm)
    try:
        g = PassiveGrasp.create(P, normals, mus, np.array(Fs), kinds=kinds, stiffness=np.array(Ks),
                                hertz=np.array(cs_h))
    except InvalidInputError as e:
        raise InvalidInputError(f"{source}: {e}") from None
    if obj is not None:
        mass, inertia, com = mass_properties(obj)
    else:
        mass, inertia, com = 1.0, (1.0 if d == 2 else np.eye(3)), np.zeros(d)
    if "mass" in data:
        mass = float(data["mass"])
    if "inertia" in data:
        inertia = np.array(data["inertia"], dtype=np.float64)
        inertia = float(inertia) if inertia.ndim == 0 and d == 2 else inertia
    return PassiveSpec(g, obj, mass, inertia, com, source)


def read_spec(path: str) -> PassiveSpec:
    """Read a passive-grasp JSON file (see :func:`parse_spec`)."""
    from .io import read_json

    try:
        data = read_json(path, "a passive-grasp .json document")
    except OSError as e:
        raise InvalidInputError(f"{path}: cannot read ({e.strerror})") from None
    return parse_spec(data, path)
