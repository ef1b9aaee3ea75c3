r"""Carathéodory, conic Carathéodory and Steinitz reductions, constructive (docs/theory.md, section 4).

Given points ``x_i`` with non-negative weights ``alpha_i`` (summing to 1), :func:`caratheodory` returns at
most ``r + 1`` of them (``r`` the dimension of their affine hull, at most ``D``) with new non-negative weights
summing to 1 and the same weighted sum ``sum alpha_i x_i``. :func:`conic_caratheodory` does the same for a
non-negative combination of vectors with at most ``r`` of them (``r`` their rank). :func:`steinitz`: if 0 is
in the interior of the convex hull of the points (given by a strictly positive balancing combination),
returns at most ``2D`` of them with 0 in the interior of *their* hull.

Two implementations:

``method="pivot"``
    Mishra's (1995) reduction algorithm: repeatedly take ``D + 2`` points with positive weight, find
    an affine dependency (an SVD null vector), move along it until a weight vanishes, drop that point.
    ``O(N D^3)``, a Python loop: the reference.
``method="fast"`` (default)
    a streaming simplex pivot in numba: keep a basis of ``r + 1`` affinely independent points and the inverse
    of their (lifted) coordinate matrix; each new point's affine coordinates ``lambda`` give the dependency,
    the ratio test picks who leaves, and a Sherman–Morrison update keeps the inverse: ``O(N D^2)``. Weights
    are re-solved from the exact target at the end, so rounding does not accumulate.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from ._jit import njit
from ._typing import ArrayLike, FloatArray, IntArray
from ._validate import real_array, real_scalar
from .errors import DegenerateGeometryError, InvalidInputError

__all__ = ["Reduction", "caratheodory", "conic_caratheodory", "steinitz"]

Method = Literal["fast", "pivot"]


@dataclass(frozen=True)
class Reduction:
    """A reduced combination.

    Attributes
    ----------
    indices : (m,) int
        Selected rows of the input.
    weights : (m,) float
        Their new weights (positive).
    residual : float
        ``|sum w x - sum alpha x|`` relative to the largest ``|x|``.
    rank : int
        Dimension of the (affine or linear) hull used.
    """

    indices: IntArray
    weights: FloatArray
    residual: float
    rank: int

    def __len__(self) -> int:
        return int(len(self.indices))


def _check(x: ArrayLike, w: ArrayLike | None, name: str, method: Any = "fast",
           tol: Any = 1e-10) -> tuple[FloatArray, FloatArray]:
    """Validated points scaled to largest magnitude 1 (reductions are invariant under it) and weights."""
    if method not in ("fast", "pivot"):
        raise InvalidInputError(f"{name}: method must be 'fast' or 'pivot', got {method!r}")
    real_scalar(tol, f"{name}: tol", lo=0.0, hi=1e-2, lo_open=True)
    X = np.ascontiguousarray(real_array(x, f"{name}: points", ndim=2, what="an (N, D) array of real numbers"))
    if len(X) == 0 or X.shape[1] == 0:
        raise InvalidInputError(f"{name}: points must have shape (N, D) with N, D >= 1, got {X.shape}")
    s = float(np.abs(X).max())
    if s > 0:
        X = X / s
    if w is None:
        raise InvalidInputError(f"{name}: weights are required (e.g. from polydactyl.equilibrium)")
    a = np.ascontiguousarray(real_array(w, f"{name}: weights", finite=False))
    if a.shape != (len(X),):
        raise InvalidInputError(f"{name}: weights must have shape ({len(X)},), got {a.shape}")
    if not np.all(np.isfinite(a)) or np.any(a < 0):
        raise InvalidInputError(f"{name}: weights must be finite and non-negative")
    if not np.any(a > 0):
        raise InvalidInputError(f"{name}: at least one weight must be positive")
    return X, a


@njit(inline="always")
def _ratio_step(wB: FloatArray, lam: FloatArray, a: float) -> tuple[int, float]:  # pragma: no cover - numba
    """Ratio test and weight update of one streaming pivot; return (leaving index or -1, theta).

    Coefficients that are zero up to rounding are not pivots (a degenerate pivot on one would make the
    basis singular and the rank-one update blow up); ties go to the largest ``|lambda|``.
    """
    r = wB.shape[0]
    theta = a
    leave = -1
    lmax = 0.0
    for j in range(r):
        lmax = max(lmax, abs(lam[j]))
    for j in range(r):
        if lam[j] < -1e-10 * lmax:
            t = wB[j] / (-lam[j])
            if t < theta or (leave >= 0 and t <= theta and -lam[j] > -lam[leave]):
                theta = t
                leave = j
    for j in range(r):
        wB[j] += theta * lam[j]
        if wB[j] < 0.0:  # rounding on a non-pivot coefficient
            wB[j] = 0.0
    return leave, theta


@njit(inline="always")
def _replace_column(Minv: FloatArray, lam: FloatArray, leave: int) -> None:  # pragma: no cover - numba
    """Sherman-Morrison: column ``leave`` of M replaced by c, where ``lam = Minv c``.

    M' = M + (c - M e_l) e_l^T, Minv (c - M e_l) = lam - e_l, so
    Minv' = Minv - (lam - e_l)(e_l^T Minv) / lam_l.
    """
    r = lam.shape[0]
    den = lam[leave]
    row = Minv[leave, :].copy()
    for j in range(r):
        mj = lam[j] - (1.0 if j == leave else 0.0)
        for k in range(r):
            Minv[j, k] -= mj * row[k] / den


@njit(inline="always")
def _y(Y: FloatArray, i: int, d: int, D: int) -> float:  # pragma: no cover - numba
    return 1.0 if d == D else Y[i, d]


@njit()
def _stream(
    Y: FloatArray, a: FloatArray, tol: float, lift: bool
) -> tuple[IntArray, FloatArray, int]:  # pragma: no cover - numba
    """Streaming reduction of sum a_i y_i to at most rank(Y) vectors.

    With ``lift`` the vectors are ``(x_i, 1)`` (affine, Carathéodory) without materialising them.
    """
    N, D = Y.shape
    E = D + 1 if lift else D
    # 1. an orthonormal basis Q of span{y_i : a_i > 0} and a first set of independent members
    Q = np.zeros((E, E))
    basis = np.empty(E, dtype=np.int64)
    r = 0
    scale = 0.0
    for i in range(N):
        for d in range(E):
            scale = max(scale, abs(_y(Y, i, d, D)))
    v = np.empty(E)
    for i in range(N):
        if a[i] <= 0.0 or r == E:
            continue
        for d in range(E):
            v[d] = _y(Y, i, d, D)
        for _ in range(2):
            for k in range(r):
                h = 0.0
                for d in range(E):
                    h += Q[d, k] * v[d]
                for d in range(E):
                    v[d] -= h * Q[d, k]
        nv = 0.0
        for d in range(E):
            nv += v[d] * v[d]
        nv = np.sqrt(nv)
        if nv > tol * scale:
            for d in range(E):
                Q[d, r] = v[d] / nv
            basis[r] = i
            r += 1
    Qr = np.ascontiguousarray(Q[:, :r])
    # 2. coordinates of the basis members, inverse of their matrix
    M = np.empty((r, r))
    for j in range(r):
        for k in range(r):
            s = 0.0
            for d in range(E):
                s += Qr[d, k] * _y(Y, basis[j], d, D)
            M[k, j] = s
    Minv = np.linalg.inv(M)
    # `done`: rows whose weight is already in the basis (initial members included), so that a member
    # that leaves the basis before the scan reaches its index is not counted twice
    in_basis = np.zeros(N, dtype=np.bool_)
    wB = np.zeros(r)
    for j in range(r):
        in_basis[basis[j]] = True
        wB[j] = a[basis[j]]
    c = np.empty(r)
    lam = np.empty(r)
    since = 0
    for i in range(N):
        if a[i] <= 0.0 or in_basis[i]:
            continue
        in_basis[i] = True
        for k in range(r):
            s = 0.0
            for d in range(E):
                s += Qr[d, k] * _y(Y, i, d, D)
            c[k] = s
        for j in range(r):
            s = 0.0
            for k in range(r):
                s += Minv[j, k] * c[k]
            lam[j] = s
        leave, theta = _ratio_step(wB, lam, a[i])
        if leave >= 0:
            # point i replaces basis member `leave`: column replacement, Sherman-Morrison on the inverse
            basis[leave] = i
            wB[leave] = a[i] - theta
            since += 1
            if since >= 512:
                for j in range(r):
                    for k in range(r):
                        s = 0.0
                        for d in range(E):
                            s += Qr[d, k] * _y(Y, basis[j], d, D)
                        M[k, j] = s
                Minv = np.linalg.inv(M)
                since = 0
            else:
                _replace_column(Minv, lam, leave)
    return basis[:r].copy(), wB, r


def _rows(Y: FloatArray, idx: IntArray, lift: bool) -> FloatArray:
    R = Y[idx]
    return np.hstack([R, np.ones((len(idx), 1))]) if lift else R


def _resolve(target: FloatArray, R: FloatArray) -> tuple[FloatArray, float]:
    """Re-solve the final weights from the exact target (least squares on the chosen rows)."""
    w = np.asarray(np.linalg.lstsq(R.T, target, rcond=None)[0], dtype=np.float64)
    return w, float(np.linalg.norm(w @ R - target))


def _finish(Y: FloatArray, a: FloatArray, idx: IntArray, r: int, scale: float, lift: bool) -> Reduction:
    target = a @ Y
    if lift:
        target = np.append(target, a.sum())
    w, resid = _resolve(target, _rows(Y, idx, lift))
    keep = w > 1e-15 * max(1.0, float(np.abs(w).max()))
    if np.any(w < -1e-9 * max(1.0, float(np.abs(w).max()))):
        raise DegenerateGeometryError(
            "the reduction lost non-negativity (numerically degenerate input); try method='pivot'"
        )
    idx, w = idx[keep], np.clip(w[keep], 0.0, None)
    w2, resid = _resolve(target, _rows(Y, idx, lift))
    w2 = np.clip(w2, 0.0, None)
    order = np.argsort(idx)
    return Reduction(idx[order].astype(np.int64), w2[order], resid / max(scale, 1e-300), r)


def _pivot(X: FloatArray, a: FloatArray, tol: float, lift: bool) -> tuple[IntArray, FloatArray, int]:
    """Mishra's (1995) reduction algorithm: SVD null vectors of D + 2 points at a time (reference, slow)."""
    Y = np.hstack([X, np.ones((len(X), 1))]) if lift else X
    s = np.linalg.svd(Y[a > 0], compute_uv=False)
    r = int(np.sum(s > tol * s[0]))
    act = [int(i) for i in np.flatnonzero(a > 0)]
    w = {i: float(a[i]) for i in act}
    cur: list[int] = []
    for i in act:
        cur.append(i)
        while len(cur) > r:
            A = Y[cur].T  # (E, m)
            _, _, vt = np.linalg.svd(A)
            beta = vt[-1]
            if not np.any(beta > 0):
                beta = -beta
            wc = np.array([w[j] for j in cur])
            pos = beta > 1e-14 * np.abs(beta).max()
            ratios = np.where(pos, wc / np.where(pos, beta, 1.0), np.inf)
            k = int(np.argmin(ratios))
            theta = ratios[k]
            wc = wc - theta * beta
            for j, val in zip(cur, wc, strict=True):
                w[j] = max(float(val), 0.0)
            del cur[k]
    return np.array(cur, dtype=np.int64), np.array([w[j] for j in cur]), r


def caratheodory(
    points: ArrayLike, weights: ArrayLike, *, method: Method = "fast", tol: float = 1e-10
) -> Reduction:
    """Reduce a convex combination to at most ``r + 1`` points (Carathéodory).

    Parameters
    ----------
    points : (N, D) float
    weights : (N,) float
        Non-negative; normalised to sum 1.
    method : {"fast", "pivot"}
        See the module docstring.
    tol : float
        Relative tolerance of the rank decision.

    Returns
    -------
    Reduction
        At most ``r + 1 <= D + 1`` indices; weights positive, summing to 1, with the same weighted sum.

    Raises
    ------
    InvalidInputError
        Bad shapes, NaN, negative or all-zero weights.
    """
    X, a = _check(points, weights, "caratheodory", method, tol)
    a = a / a.sum()
    scale = float(np.abs(X).max()) if X.size else 1.0
    idx, _, r = _stream(X, a, tol, True) if method == "fast" else _pivot(X, a, tol, True)
    red = _finish(X, a, idx, r - 1, max(scale, 1.0), True)
    w = red.weights / red.weights.sum()
    return Reduction(red.indices, w, red.residual, red.rank)


def conic_caratheodory(
    vectors: ArrayLike, weights: ArrayLike, *, method: Method = "fast", tol: float = 1e-10
) -> Reduction:
    """Reduce a non-negative combination of vectors to at most ``r`` of them (conic Carathéodory).

    Parameters
    ----------
    vectors : (N, D) float
    weights : (N,) float
        Non-negative.
    method : {"fast", "pivot"}
    tol : float

    Returns
    -------
    Reduction
        At most ``r <= D`` indices with positive weights and the same weighted sum.
    """
    X, a = _check(vectors, weights, "conic_caratheodory", method, tol)
    scale = float(np.abs(X).max())
    idx, _, r = _stream(X, a, tol, False) if method == "fast" else _pivot(X, a, tol, False)
    return _finish(X, a, idx, r, max(scale, 1e-300), False)


def steinitz(
    points: ArrayLike, weights: ArrayLike, *, method: Method = "fast", tol: float = 1e-10
) -> Reduction:
    """At most ``2D`` points with the origin in the interior of their convex hull (Steinitz).

    The construction of Mishra–Schwartz–Sharir: pick ``D`` linearly independent points ``G_j``; with the given
    strictly positive balance ``sum alpha_i x_i = 0``, ``V = -sum G_j`` is a positive combination of all the
    points (``-G_j = sum_{i != j} (alpha_i / alpha_j) x_i``); reduce it conically to at most ``D`` points
    ``H_k``. Then ``sum G_j + sum beta_k H_k = 0`` with positive coefficients and the ``G_j`` span.

    Parameters
    ----------
    points : (N, D) float
        Spanning ``R^D``.
    weights : (N,) float
        Strictly positive, with ``sum alpha_i x_i = 0`` (0 in the interior of the hull).
    method : {"fast", "pivot"}
    tol : float

    Returns
    -------
    Reduction
        Indices of at most ``2D`` points and positive weights summing to 1 that balance them.

    Raises
    ------
    DegenerateGeometryError
        The points do not span ``R^D`` (0 cannot be interior) or the weights are not strictly positive.
    """
    X, a = _check(points, weights, "steinitz", method, tol)
    N, D = X.shape
    if np.any(a <= 0):
        raise DegenerateGeometryError("steinitz needs strictly positive balancing weights")
    scale = float(np.abs(X).max())
    if np.linalg.norm(a @ X) > 1e-8 * scale * a.sum():
        raise InvalidInputError("steinitz: the weights do not balance the points (sum w x != 0)")
    # D independent points (Gram-Schmidt on the points, largest weight first for stability)
    order = np.argsort(-a)
    G: list[int] = []
    Q = np.zeros((D, 0))
    for i in order:
        v = X[i] - Q @ (Q.T @ X[i])
        if np.linalg.norm(v) > tol * scale:
            G.append(int(i))
            Q = np.hstack([Q, (v / np.linalg.norm(v))[:, None]])
            if len(G) == D:
                break
    if len(G) < D:
        raise DegenerateGeometryError(
            f"the points span only {len(G)} of {D} dimensions: 0 cannot be interior to their hull"
        )
    inv = np.sum(1.0 / a[G])
    coef = a * inv
    coef[G] = a[G] * (inv - 1.0 / a[G])
    red = conic_caratheodory(X, coef, method=method, tol=tol)
    idx = np.concatenate([np.array(G), red.indices])
    w = np.concatenate([np.ones(D), red.weights])
    # merge repeated indices
    uniq, inv_idx = np.unique(idx, return_inverse=True)
    wu = np.bincount(inv_idx, weights=w)
    wu = wu / wu.sum()
    resid = float(np.linalg.norm(wu @ X[uniq])) / max(scale, 1e-300)
    return Reduction(uniq.astype(np.int64), wu, resid, D)
